// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Part of stage 7 of the pipeline (quadrilaterals, the paper's §5): the pairs of
// triangles merged into quads, Figure 7(a).
//
// The pairs are a matching on the triangle dual graph, in the spirit of Gmsh's Blossom
// recombination (J.-F. Remacle et al., "Blossom-Quad: a non-uniform quadrilateral mesh
// generator using a minimum-cost perfect-matching algorithm", IJNME 89 (2012)): the
// candidates are the dual edges whose quad is within the limit, matched greedily by
// best f_Q first; then augmenting paths (alternating unmatched / matched dual edges from
// one free triangle to another, at most `max_augmenting_depth` matched pairs long) each
// add one pair. Bounded-length augmenting paths reach a maximum matching up to the rare
// long paths and blossoms. Pairs are never merged across an input segment (boundary,
// interface or constraint), so region interfaces and constraints stay mesh edges.
#include <afd/core/errors.h>
#include <afd/core/topology.h>

#include "core/huge_pages.h"
#include "quads/conversion.h"

#include <algorithm>
#include <cstring>

namespace afd::detail
{
  namespace
  {
    // A candidate pair is one 64-bit key: the bits of its f_Q (≥ 0, so they order like
    // the values) above, with the low `slot_bits` replaced by the slot 3t + k of the
    // shared edge in the lower triangle t. Sorting the keys orders the candidates by
    // f_Q, ties by slot. Eight bytes a candidate where (f, t, u) would take sixteen.
    // (With f rounded to float, the many near-ties of a regular mesh would fall back to
    // index order and the smoothed quads come out worse: the key keeps 2⁷ times float's
    // precision.)
    struct CandidateKeys
    {
      unsigned      slot_bits = 1;
      std::uint64_t slot_mask = 1;

      explicit CandidateKeys(std::size_t n_slots)
      {
        while ((std::uint64_t(1) << slot_bits) < n_slots)
          ++slot_bits;
        slot_mask = (std::uint64_t(1) << slot_bits) - 1;
      }
      std::uint64_t key(double f, Index slot) const
      {
        std::uint64_t k;
        std::memcpy(&k, &f, sizeof k);
        return (k & ~slot_mask) | slot;
      }
      Index slot(std::uint64_t key) const { return static_cast<Index>(key & slot_mask); }
    };

    // Stable LSD radix sort, 16 bits a pass, skipping the digits all keys share (the
    // exponent, mostly): cheaper than std::sort on many candidates. The digits below bit
    // `from` are not sorted on: keys already in their order there (candidates are made
    // in slot order) keep it.
    // The buffer is `scratch` (at least 2 Index a key; bytes copied, so that the same
    // storage can serve as Index afterwards).
    void radix_sort(std::vector<std::uint64_t> &keys, unsigned from, std::vector<Index> &scratch)
    {
      AFD_ASSERT(scratch.size() >= 2 * keys.size());
      unsigned char *buffer    = reinterpret_cast<unsigned char *>(scratch.data());
      bool           in_buffer = false; // where the keys are now
      auto           get       = [&](std::size_t i) {
        std::uint64_t k;
        if (in_buffer)
          std::memcpy(&k, buffer + 8 * i, 8);
        else
          k = keys[i];
        return k;
      };
      std::vector<std::size_t> count(65537);
      const std::size_t        n = keys.size();
      for (unsigned shift = from / 16 * 16; shift < 64; shift += 16)
        {
          std::fill(count.begin(), count.end(), 0);
          for (std::size_t i = 0; i < n; ++i)
            ++count[((get(i) >> shift) & 0xffffu) + 1];
          if (std::any_of(count.begin(), count.end(), [&](std::size_t c) { return c == n; }))
            continue; // one digit for all
          for (std::size_t i = 1; i < count.size(); ++i)
            count[i] += count[i - 1];
          for (std::size_t i = 0; i < n; ++i)
            {
              const std::uint64_t k = get(i);
              const std::size_t   j = count[(k >> shift) & 0xffffu]++;
              if (in_buffer)
                keys[j] = k;
              else
                std::memcpy(buffer + 8 * j, &k, 8);
            }
          in_buffer = !in_buffer;
        }
      if (in_buffer)
        std::memcpy(keys.data(), buffer, 8 * n);
    }

    // The candidates: the dual edges within a region, across no input segment, whose
    // quad is acceptable, as sorted keys; their edges flagged in cand_edges.
    std::vector<std::uint64_t> find_candidates(QuadConversion &c, const CandidateKeys &keys)
    {
      const Mesh                &mesh = c.mesh;
      std::vector<std::uint64_t> cand;
      detail::reserve_huge(cand, 3 * c.n_t / 2);
      detail::assign_huge(c.cand_edges, c.n_t, std::uint8_t(0));
      for (TriangleId t = 0; t < c.n_t; ++t)
        {
          if (!c.mergeable(t))
            continue;
          for (Index k = 0; k < 3; ++k)
            {
              const TriangleId u = mesh.neighbors[3 * t + k];
              if (u == invalid_index || u < t || !c.mergeable(u) || mesh.constrained_edge[3 * t + k] ||
                  mesh.triangle_region[u] != mesh.triangle_region[t])
                continue;
              VertexId    q[4];
              const Index s = c.quad_of(t, k, u, q);
              double      f;
              if (!c.acceptable(c.kind[t], mesh.points[q[0]], mesh.points[q[1]], mesh.points[q[2]],
                                mesh.points[q[3]], f))
                continue;
              cand.push_back(keys.key(f, 3 * t + k));
              c.cand_edges[t] |= std::uint8_t(1u << k);
              c.cand_edges[u] |= std::uint8_t(1u << (s % 3));
            }
        }
      return cand;
    }

    // Greedy matching: the candidates by best f_Q first, each taken if both triangles
    // are free.
    void match_greedily(QuadConversion &c, std::vector<std::uint64_t> &cand, const CandidateKeys &keys)
    {
      detail::assign_huge(c.mate, c.n_t, invalid_index);
      detail::assign_huge(c.scratch, std::max(c.mesh.triangles.size(), 2 * cand.size()), Index(0));
      radix_sort(cand, keys.slot_bits, c.scratch);
      for (const std::uint64_t key : cand)
        {
          const Index      slot = keys.slot(key);
          const TriangleId t = slot / 3, u = c.mesh.neighbors[slot];
          if (c.mate[t] == invalid_index && c.mate[u] == invalid_index)
            {
              c.mate[t] = u;
              c.mate[u] = t;
              ++c.report.n_greedy;
            }
        }
    }

    // Augmenting paths: depth-first search for u0 – v1 = w1 – v2 = w2 – … – x with x
    // free: the path alternates candidate (not matched) and matched edges; flipping it
    // adds a pair. Marks keep the path simple; they are per sweep, not per search, so
    // that a triangle from which a search failed is not searched through again in the
    // same sweep (as in Hopcroft–Karp phases): each sweep is then linear, where
    // per-search marks cost 2^depth random accesses per free triangle.
    class Augmenter
    {
    public:
      explicit Augmenter(QuadConversion &c)
          : c_(c)
      {
        detail::assign_huge(stamp_, c.n_t, std::uint8_t(0));
      }

      // Up to four sweeps over the free triangles, until one finds no path.
      void run()
      {
        for (unsigned sweep = 0; sweep < 4; ++sweep)
          {
            std::size_t found = 0;
            ++current_;
            for (TriangleId u0 = 0; u0 < c_.n_t; ++u0)
              {
                if (c_.mate[u0] != invalid_index || !c_.mergeable(u0))
                  continue;
                if (c_.cand_edges[u0] == 0 || stamp_[u0] == current_)
                  continue;
                if (search(u0))
                  {
                    flip_path();
                    ++found;
                  }
              }
            c_.report.n_augmentations += found;
            if (found == 0)
              break;
          }
      }

    private:
      struct Frame
      {
        TriangleId w; // the triangle whose candidate edges are tried (u0 or a w_i)
        Index      k; // next edge to try
      };

      // The partner of t across its edge k if that edge is a candidate.
      TriangleId partner(TriangleId t, Index k) const
      {
        return (c_.cand_edges[t] >> k) & 1u ? c_.mesh.neighbors[3 * t + k] : invalid_index;
      }

      // The search from the free triangle u0; true if it found a path (in path_).
      bool search(TriangleId u0)
      {
        stamp_[u0] = current_;
        path_.assign(1, u0);
        stack_.assign(1, Frame{u0, 0});
        while (!stack_.empty())
          {
            Frame &fr = stack_.back();
            if (fr.k == 3)
              {
                stack_.pop_back();
                if (path_.size() >= 3)
                  path_.resize(path_.size() - 2);
                continue;
              }
            const TriangleId v = partner(fr.w, fr.k++);
            if (v == invalid_index || stamp_[v] == current_ || v == c_.mate[fr.w])
              continue;
            if (c_.mate[v] == invalid_index)
              {
                path_.push_back(v);
                return true;
              }
            const TriangleId w = c_.mate[v];
            if (stamp_[w] == current_ || stack_.size() > c_.options.max_augmenting_depth)
              continue;
            stamp_[v] = stamp_[w] = current_;
            path_.push_back(v);
            path_.push_back(w);
            stack_.push_back(Frame{w, 0});
          }
        return false;
      }

      // path = u0, v1, w1, ..., v_m, w_m, x: pair (u0, v1), (w1, v2), ..., (w_m, x).
      void flip_path()
      {
        for (std::size_t i = 0; i + 1 < path_.size(); i += 2)
          {
            c_.mate[path_[i]]     = path_[i + 1];
            c_.mate[path_[i + 1]] = path_[i];
          }
      }

      QuadConversion           &c_;
      std::vector<std::uint8_t> stamp_; // the sweep (1–4) that last marked a triangle
      std::uint8_t              current_ = 0;
      std::vector<TriangleId>   path_; // u0, v1, w1, v2, w2, ..., x
      std::vector<Frame>        stack_;
    };
  } // namespace

  void QuadConversion::match()
  {
    const CandidateKeys keys(mesh.triangles.size());
    {
      std::vector<std::uint64_t> cand = find_candidates(*this, keys);
      report.n_candidates             = cand.size();
      match_greedily(*this, cand, keys);
    }
    if (options.augment && options.max_augmenting_depth > 0)
      Augmenter(*this).run();
  }
} // namespace afd::detail
