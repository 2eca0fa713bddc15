// Stage 7 of the paper's Figure 1: triangles into quadrilaterals (§5, Figure 7).
//
// Reference: El-Hamalawi §5: adjacent triangles are merged into quadrilaterals when the
// quad's factor f_Q (eq. (7)) is within a limit (Figure 7(a)); a patch of four
// triangles becomes three quads around a centroidal node (Figure 7(b)); a pure quad
// mesh comes from splitting every remaining triangle into three through its centroid
// and edge midpoints (§5, last paragraph). The mixed mesh is smoothed again.
//
// Specificities of this implementation:
// - The pairs are a matching on the triangle dual graph, in the spirit of Gmsh's
//   Blossom recombination (J.-F. Remacle et al., "Blossom-Quad: a non-uniform
//   quadrilateral mesh generator using a minimum-cost perfect-matching algorithm",
//   IJNME 89 (2012)): greedy by best f_Q first, then augmenting paths (alternating
//   unmatched / matched dual edges from one free triangle to another, at most
//   `max_augmenting_depth` matched pairs long) each add one pair. Bounded-length
//   augmenting paths reach a maximum matching up to the rare long paths and blossoms;
//   on meshes the remaining free triangles are a few per cent.
// - The limit is per angle (every interior angle in 90° ± δ), which implies the paper's
//   f_Q ≤ 2δ, optionally with f_Q itself bounded. Quads are strictly convex by exact
//   orient2d.
// - Pairs are never merged across an input segment (boundary, interface or
//   constraint), so region interfaces and constraints stay mesh edges.
// - All-quad regions: every edge of their elements gets a midpoint; triangles of other
//   regions that share such an edge are split into two to four triangles so the mesh
//   stays conforming; they are kept out of the matching, since a quad with a hanging
//   node is no element. Merging first halves the number of split triangles, so the
//   all-quad mesh has about 2 quads per triangle instead of 3. Their pairs may be
//   within the looser split_max_angle_deviation_deg (75°): the smoothing straightens
//   them, while each triangle left over gives three quads with inner edges of 0.58 h
//   (tunnel example: ± 45° left 23 % of the triangles over, ± 60° 7 %, ± 75° 3 %).
// - Re-smoothing: eq. (9) over triangles and quads (smooth_mixed), then shape passes
//   towards each element's ideal corner (smooth_mixed_shapes, smoothing.cpp), both on
//   one vertex adjacency and visiting only vertices whose star changed. With all-quad
//   regions, the merged mesh is smoothed before the split (a fifth of the nodes; the
//   split of a smoothed quad is smooth), and after it only the elements made from a
//   merged element with a corner at a triangle left over, a bisected triangle, a curve
//   or a quad still outside 90° ± 37° (smooth_mixed_region: a sub-mesh, whose cut
//   nodes stay). Measured on the shipped examples against smoothing the whole split
//   mesh: quads within ± 45° as many or more (tunnel 99.27 → 99.81 %), worst angle
//   better (tunnel ± 52.9° → ± 47.7°), edges in [0.7, 1.4] h as many or more; at 10⁶
//   triangles the re-smoothing takes 0.17–0.20 s where the split mesh's took 0.64 s.
// - Speed (the conversion is meant to stay small next to the triangulation): the
//   acceptance test needs no trigonometry (|cos θ| ≤ tan δ · sin θ), the candidates'
//   f_Q uses a polynomial arctangent (2·10⁻⁸ rad) and a radix sort, and midpoints are
//   found by triangle edge slot rather than in a hash map of edge keys.
// - Curved boundaries: the midpoint of an edge whose ends lie on the same curve comes
//   from QuadOptions::curve_midpoint (straight by default; curve_midpoints(domain) puts
//   it on the curve halfway in arc length), back on the chord if the curve would make
//   a quad non-convex.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/domain/geometry.h>
#include <afd/pipeline/quality.h>
#include <afd/quads/quads.h>

#include "core/huge_pages.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

namespace afd
{
  namespace
  {
    constexpr double pi = 3.14159265358979323846;
    inline Index     next3(Index k)
    {
      return k == 2 ? 0 : k + 1;
    }
    inline Index prev3(Index k)
    {
      return k == 0 ? 2 : k - 1;
    }

    // The slot (3t + k) of triangle u whose edge joins a and b, or invalid_index.
    Index twin_slot(const Mesh &mesh, TriangleId u, VertexId a, VertexId b)
    {
      for (Index k = 0; k < 3; ++k)
        {
          const VertexId p = mesh.triangles[3 * u + k], q = mesh.triangles[3 * u + next3(k)];
          if ((p == a && q == b) || (p == b && q == a))
            return 3 * u + k;
        }
      return invalid_index;
    }

    // A candidate pair is one 64-bit key: the bits of its f_Q (≥ 0, so they order like
    // the values) above, with the low `slot_bits` replaced by the slot 3t + k of the
    // shared edge in the lower triangle t. Sorting the keys orders the candidates by
    // f_Q, ties (to 2⁻³⁰ relative at 10⁶ triangles) by slot. Eight bytes a candidate
    // where (f, t, u) took sixteen: on a virtual machine whose fresh pages cost
    // 2–3 ms a megabyte, the candidates and the sort's buffer were a fifth of the
    // matching. (With f rounded to float, the many near-ties of a regular mesh fell
    // back to index order and the smoothed quads came out 1.5 % worse in mean f_Q: the
    // key keeps 2⁷ times float's precision.)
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
    // exponent, mostly): at 1.5 million candidates std::sort was a tenth of the
    // conversion. The digits below bit `from` are not sorted on: keys already in their
    // order there (candidates are made in slot order) keep it.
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

    // arctan on [0, ∞): Abramowitz & Stegun 4.4.49 on [0, 1] (|error| ≤ 2·10⁻⁸) and
    // atan x = π/2 − atan(1/x) above; several times cheaper than std::atan2, for
    // ranking the candidates.
    inline double fast_atan(double x)
    {
      const bool   inv = x > 1.0;
      const double t = inv ? 1.0 / x : x, t2 = t * t;
      const double p =
          t *
          (1.0 +
           t2 * (-0.3333314528 +
                 t2 * (0.1999355085 +
                       t2 * (-0.1420889944 +
                             t2 * (0.1065626393 +
                                   t2 * (-0.0752896400 +
                                         t2 * (0.0429096138 + t2 * (-0.0161657367 + t2 * 0.0028662257))))))));
      return inv ? pi / 2 - p : p;
    }

    // The interior-angle limit of a quad: every angle within 90° ± `rad`.
    struct AngleLimit
    {
      double rad = pi / 4, tan = 1.0;
      explicit AngleLimit(double radians)
          : rad(radians)
          , tan(radians >= pi / 2 ? std::numeric_limits<double>::infinity() : std::tan(radians))
      {
      }
    };

    // The quad abcd is strictly convex (exact orient2d where the floating cross product
    // is near round-off), every interior angle θ is within 90° ± limit (tested as
    // |cos θ| ≤ tan(limit) sin θ, no trigonometry) and, if max_quality > 0, f_Q ≤
    // max_quality; f receives f_Q (eq. (7)) of the deviations |90° − θ| = atan(|u·w| /
    // (u × w)), by std::atan if `exact`, else by fast_atan (not computed if f is null and
    // max_quality ≤ 0).
    bool quad_within(Point a, Point b, Point c, Point d, const AngleLimit &limit, double max_quality,
                     bool exact, double *f)
    {
      const Point v[4] = {a, b, c, d};
      double      ratio[4];
      for (int k = 0; k < 4; ++k)
        {
          const Point  u = v[(k + 1) % 4] - v[k], w = v[(k + 3) % 4] - v[k];
          const double cr = cross(u, w), dt = std::abs(dot(u, w));
          if (!(cr > 1e-10 * (dot(u, u) + dot(w, w))) && orient2d(v[(k + 3) % 4], v[k], v[(k + 1) % 4]) <= 0)
            return false;
          if (!(dt <= limit.tan * cr))
            return false;
          ratio[k] = dt / cr;
        }
      if (!f && max_quality <= 0.0)
        return true;
      double sum = 0.0;
      for (int k = 0; k < 4; ++k)
        {
          const double dev = exact ? std::atan(ratio[k]) : fast_atan(ratio[k]); // eq. (6)
          sum += dev * dev;
        }
      const double f_q = std::sqrt(sum); // eq. (7)
      if (f)
        *f = f_q;
      return max_quality <= 0.0 || f_q <= max_quality;
    }
  } // namespace

  bool parse_element_kind(const std::string &text, ElementKind &kind)
  {
    if (text == "tri" || text == "triangles")
      kind = ElementKind::triangles;
    else if (text == "mixed")
      kind = ElementKind::mixed;
    else if (text == "quad" || text == "quads")
      kind = ElementKind::quads;
    else
      return false;
    return true;
  }

  const char *element_kind_name(ElementKind kind)
  {
    switch (kind)
      {
      case ElementKind::triangles:
        return "tri";
      case ElementKind::mixed:
        return "mixed";
      case ElementKind::quads:
        return "quad";
      }
    return "tri";
  }

  bool QuadOptions::any_quads() const
  {
    if (kind != ElementKind::triangles)
      return true;
    for (const auto &rk : region_kind)
      if (rk.second != ElementKind::triangles)
        return true;
    return false;
  }

  double QuadOptions::triangle_size_factor() const
  {
    if (kind != ElementKind::quads)
      return 1.0;
    for (const auto &rk : region_kind)
      if (rk.second != ElementKind::quads)
        return 1.0;
    return all_quad_size_factor > 0.0 ? all_quad_size_factor : 1.0;
  }

  bool acceptable_quad(Point a, Point b, Point c, Point d, const QuadOptions &options, double &f)
  {
    return quad_within(a, b, c, d, AngleLimit(options.max_angle_deviation_deg * (pi / 180.0)),
                       options.max_quality, true, &f);
  }

  std::function<Point(Index, Point, Point)> curve_midpoints(const Domain &domain)
  {
    return [&domain](Index curve, Point a, Point b) {
      if (curve >= domain.curves.size())
        return 0.5 * (a + b);
      const Curve &c = domain.curves[curve];
      return c.point_at(0.5 * (c.project(a) + c.project(b)));
    };
  }

  QuadReport convert_to_quads(Mesh &mesh, const QuadOptions &options)
  {
    const auto start = std::chrono::steady_clock::now();
    QuadReport report;
    AFD_ASSERT(mesh.quads.empty());
    const std::size_t n_t = mesh.n_triangles();
    if (n_t == 0 || !options.any_quads())
      return report;
    if (mesh.neighbors.size() != mesh.triangles.size())
      compute_neighbors(mesh);
    // Without constrained_edge, an interface edge is known by its boundary edge only.
    const bool constraints_known = mesh.constrained_edge.size() == mesh.triangles.size();
    if (!constraints_known)
      mesh.constrained_edge.assign(mesh.triangles.size(), 0);
    if (mesh.triangle_region.size() != n_t)
      mesh.triangle_region.resize(n_t, 0);
    if (mesh.vertex_flags.size() != mesh.n_vertices())
      mesh.vertex_flags.resize(mesh.n_vertices(), 0);
    const bool has_curves = !mesh.vertex_curve.empty();
    if (has_curves)
      mesh.vertex_curve.resize(mesh.n_vertices(), invalid_index);

    // ---- kinds, split edges and interface triangles ----------------------------------
    std::vector<ElementKind> kind;
    detail::assign_huge(kind, n_t, ElementKind::triangles);
    {
      std::map<int, ElementKind> cache;
      for (TriangleId t = 0; t < n_t; ++t)
        {
          const int r  = mesh.triangle_region[t];
          auto      it = cache.find(r);
          if (it == cache.end())
            it = cache.emplace(r, options.kind_of(r)).first;
          kind[t] = it->second;
        }
    }
    // split[3t+k]: edge k of t gets a midpoint (an edge of an all-quad element).
    std::vector<std::uint8_t> split;
    detail::assign_huge(split, mesh.triangles.size(), std::uint8_t(0));
    bool any_split = false;
    for (TriangleId t = 0; t < n_t; ++t)
      if (kind[t] == ElementKind::quads)
        for (Index k = 0; k < 3; ++k)
          {
            any_split          = true;
            split[3 * t + k]   = 1;
            const TriangleId u = mesh.neighbors[3 * t + k];
            if (u != invalid_index && kind[u] != ElementKind::quads)
              {
                const Index s =
                    twin_slot(mesh, u, mesh.triangles[3 * t + k], mesh.triangles[3 * t + next3(k)]);
                AFD_ASSERT(s != invalid_index);
                split[s] = 1;
              }
          }
    // Triangles outside all-quad regions with a split edge: split into triangles later,
    // never merged.
    std::vector<std::uint8_t> interface;
    detail::assign_huge(interface, n_t, std::uint8_t(0));
    for (TriangleId t = 0; t < n_t; ++t)
      if (kind[t] != ElementKind::quads)
        interface[t] = split[3 * t] | split[3 * t + 1] | split[3 * t + 2];

    auto mergeable = [&](TriangleId t) { return kind[t] != ElementKind::triangles && !interface[t]; };
    // Mixed regions keep their quads as merged: the user's limit. All-quad regions smooth
    // them and split them into four, and a triangle left over costs three quads with
    // inner edges of 0.58 h, so they merge within the looser split limit.
    const AngleLimit mixed_limit(options.max_angle_deviation_deg * (pi / 180.0));
    const AngleLimit split_limit(options.split_max_angle_deviation_deg * (pi / 180.0));
    // A quad with a corner outside 90° ± this after the smoothing before the split gets
    // its four quads smoothed again after it.
    const AngleLimit resmooth_limit(options.resmooth_angle_deviation_deg * (pi / 180.0));
    auto             acceptable = [&](ElementKind k, Point a, Point b, Point c, Point d, double &f) {
      return k == ElementKind::quads ? quad_within(a, b, c, d, split_limit, 0.0, false, &f)
                                                 : quad_within(a, b, c, d, mixed_limit, options.max_quality, false, &f);
    };

    // ---- candidates: the dual edges whose quad is acceptable --------------------------
    // The quad of t = (a, b, c) and its neighbour across a→b with apex d is (a, d, b, c).
    // Returns u's slot of the shared edge.
    auto quad_of = [&](TriangleId t, Index k, TriangleId u, VertexId q[4]) {
      const VertexId a = mesh.triangles[3 * t + k], b = mesh.triangles[3 * t + next3(k)],
                     c = mesh.triangles[3 * t + prev3(k)];
      const Index s    = twin_slot(mesh, u, a, b);
      AFD_ASSERT(s != invalid_index);
      const VertexId d = mesh.triangles[s - s % 3 + prev3(s % 3)];
      q[0] = a, q[1] = d, q[2] = b, q[3] = c;
      return s;
    };
    const CandidateKeys        keys(mesh.triangles.size());
    std::vector<std::uint64_t> cand;
    detail::reserve_huge(cand, 3 * n_t / 2);
    // Bit k of cand_edges[t]: edge k of t is a candidate (its partner the neighbour
    // there). A byte a triangle, where a partner a slot took twelve: fresh pages are
    // dear on virtual machines (2–3 ms a megabyte).
    std::vector<std::uint8_t> cand_edges;
    detail::assign_huge(cand_edges, n_t, std::uint8_t(0));
    auto partner = [&](TriangleId t, Index k) {
      return (cand_edges[t] >> k) & 1u ? mesh.neighbors[3 * t + k] : invalid_index;
    };
    for (TriangleId t = 0; t < n_t; ++t)
      {
        if (!mergeable(t))
          continue;
        for (Index k = 0; k < 3; ++k)
          {
            const TriangleId u = mesh.neighbors[3 * t + k];
            if (u == invalid_index || u < t || !mergeable(u) || mesh.constrained_edge[3 * t + k] ||
                mesh.triangle_region[u] != mesh.triangle_region[t])
              continue;
            VertexId    q[4];
            const Index s = quad_of(t, k, u, q);
            double      f;
            if (!acceptable(kind[t], mesh.points[q[0]], mesh.points[q[1]], mesh.points[q[2]],
                            mesh.points[q[3]], f))
              continue;
            cand.push_back(keys.key(f, 3 * t + k));
            cand_edges[t] |= std::uint8_t(1u << k);
            cand_edges[u] |= std::uint8_t(1u << (s % 3));
          }
      }
    report.n_candidates = cand.size();

    // ---- matching: greedy by best f_Q, then augmenting paths ---------------------------
    std::vector<TriangleId> mate;
    detail::assign_huge(mate, n_t, invalid_index);
    // One Index a triangle edge slot of scratch: the sort's buffer now, the midpoints'
    // slots in the split.
    std::vector<Index> scratch;
    detail::assign_huge(scratch, std::max(mesh.triangles.size(), 2 * cand.size()), Index(0));
    radix_sort(cand, keys.slot_bits, scratch);
    for (const std::uint64_t key : cand)
      {
        const Index      slot = keys.slot(key);
        const TriangleId t = slot / 3, u = mesh.neighbors[slot];
        if (mate[t] == invalid_index && mate[u] == invalid_index)
          {
            mate[t] = u;
            mate[u] = t;
            ++report.n_greedy;
          }
      }
    std::vector<std::uint64_t>().swap(cand);
    if (options.augment && options.max_augmenting_depth > 0)
      {
        // Depth-first search for u0 – v1 = w1 – v2 = w2 – … – x with x free: the path
        // alternates candidate (not matched) and matched edges; flipping it adds a pair.
        // Marks keep the path simple; they are per sweep, not per search, so that a
        // triangle from which a search failed is not searched through again in the same
        // sweep (as in Hopcroft–Karp phases): each sweep is then linear, where per-search
        // marks cost 2^depth random accesses per free triangle.
        std::vector<std::uint8_t> stamp; // the sweep (1–4) that last marked a triangle
        detail::assign_huge(stamp, n_t, std::uint8_t(0));
        std::uint8_t            current = 0;
        std::vector<TriangleId> path; // u0, v1, w1, v2, w2, ..., x
        struct Frame
        {
          TriangleId w; // the triangle whose candidate edges are tried (u0 or a w_i)
          Index      k; // next edge to try
        };
        std::vector<Frame> stack;
        for (unsigned sweep = 0; sweep < 4; ++sweep)
          {
            std::size_t found = 0;
            ++current;
            for (TriangleId u0 = 0; u0 < n_t; ++u0)
              {
                if (mate[u0] != invalid_index || !mergeable(u0))
                  continue;
                if (cand_edges[u0] == 0 || stamp[u0] == current)
                  continue;
                stamp[u0] = current;
                path.assign(1, u0);
                stack.assign(1, Frame{u0, 0});
                bool success = false;
                while (!stack.empty() && !success)
                  {
                    Frame &fr = stack.back();
                    if (fr.k == 3)
                      {
                        stack.pop_back();
                        if (path.size() >= 3)
                          path.resize(path.size() - 2);
                        continue;
                      }
                    const TriangleId v = partner(fr.w, fr.k++);
                    if (v == invalid_index || stamp[v] == current || v == mate[fr.w])
                      continue;
                    if (mate[v] == invalid_index)
                      {
                        path.push_back(v);
                        success = true;
                        break;
                      }
                    const TriangleId w = mate[v];
                    if (stamp[w] == current || stack.size() > options.max_augmenting_depth)
                      continue;
                    stamp[v] = stamp[w] = current;
                    path.push_back(v);
                    path.push_back(w);
                    stack.push_back(Frame{w, 0});
                  }
                if (!success)
                  continue;
                // path = u0, v1, w1, ..., v_m, w_m, x: pair (u0, v1), (w1, v2), ..., (w_m, x).
                for (std::size_t i = 0; i + 1 < path.size(); i += 2)
                  {
                    mate[path[i]]     = path[i + 1];
                    mate[path[i + 1]] = path[i];
                  }
                ++found;
              }
            report.n_augmentations += found;
            if (found == 0)
              break;
          }
      }

    const auto matched      = std::chrono::steady_clock::now();
    report.seconds_matching = std::chrono::duration<double>(matched - start).count();

    // ---- assemble: quads from pairs, patches, remaining triangles ----------------------
    std::vector<VertexId>     new_quads;
    std::vector<int>          new_quad_region;
    std::vector<std::uint8_t> used;
    detail::assign_huge(used, n_t, std::uint8_t(0));
    detail::reserve_huge(new_quads, 4 * (n_t / 2 + 1));
    // With a split, one triangle edge slot a quad, from which the split finds the slots
    // of its edges (where the midpoints are looked up): a pair's shared edge in its
    // lower triangle t (3t + k), a patch quad's in its outer triangle.
    std::vector<Index> quad_slots;
    if (any_split)
      detail::reserve_huge(quad_slots, n_t / 2 + 1);
    // New nodes: at most one per edge and one per element (a reallocation of a
    // million points otherwise shows in the profile).
    detail::reserve_huge(mesh.points, mesh.points.size() + (any_split ? 3 * n_t : n_t / 4));
    detail::reserve_huge(mesh.vertex_flags, mesh.points.capacity());
    for (TriangleId t = 0; t < n_t; ++t)
      {
        const TriangleId u = mate[t];
        if (u == invalid_index || u < t)
          continue;
        Index k = 0;
        while (k < 3 && mesh.neighbors[3 * t + k] != u)
          ++k;
        AFD_ASSERT(k < 3);
        VertexId q[4];
        quad_of(t, k, u, q);
        new_quads.insert(new_quads.end(), q, q + 4);
        new_quad_region.push_back(mesh.triangle_region[t]);
        used[t] = used[u] = 1;
        if (any_split)
          quad_slots.push_back(3 * t + k);
        ++report.n_merged;
      }
    // Figure 7(b): triangle t = (a, b, c) with free neighbours apexes d (across ab),
    // e (bc), f (ca) and the centroid g of the hexagon adbecf → quads (a, d, b, g),
    // (b, e, c, g), (c, f, a, g).
    if (options.patches)
      for (TriangleId t = 0; t < n_t; ++t)
        {
          if (used[t] || !mergeable(t))
            continue;
          TriangleId nb[3];
          VertexId   apex[3];
          Index      nb_slot[3]; // nb[k]'s slot of the edge it shares with t
          bool       ok = true;
          for (Index k = 0; k < 3 && ok; ++k)
            {
              nb[k] = mesh.neighbors[3 * t + k];
              ok    = nb[k] != invalid_index && !used[nb[k]] && mergeable(nb[k]) &&
                   !mesh.constrained_edge[3 * t + k] &&
                   mesh.triangle_region[nb[k]] == mesh.triangle_region[t];
              if (ok)
                {
                  const Index s =
                      twin_slot(mesh, nb[k], mesh.triangles[3 * t + k], mesh.triangles[3 * t + next3(k)]);
                  nb_slot[k] = s;
                  apex[k]    = mesh.triangles[s - s % 3 + prev3(s % 3)];
                }
            }
          if (!ok || nb[0] == nb[1] || nb[1] == nb[2] || nb[0] == nb[2])
            continue;
          const VertexId *v = &mesh.triangles[3 * t];
          Point           hex[6];
          for (Index k = 0; k < 3; ++k)
            {
              hex[2 * k]     = mesh.points[v[k]];
              hex[2 * k + 1] = mesh.points[apex[k]];
            }
          const AreaCentroid ac = polygon_area_centroid(hex, 6);
          const Point        g  = ac.centroid;
          if (!is_finite(g))
            continue;
          double f;
          for (Index k = 0; k < 3 && ok; ++k)
            ok = acceptable(kind[t], hex[2 * k], hex[2 * k + 1], hex[(2 * k + 2) % 6], g, f);
          if (!ok)
            continue;
          const VertexId gi = static_cast<VertexId>(mesh.points.size());
          mesh.points.push_back(g);
          mesh.vertex_flags.push_back(0);
          if (has_curves)
            mesh.vertex_curve.push_back(invalid_index);
          for (Index k = 0; k < 3; ++k)
            {
              const VertexId q[4] = {v[k], apex[k], v[next3(k)], gi};
              new_quads.insert(new_quads.end(), q, q + 4);
              new_quad_region.push_back(mesh.triangle_region[t]);
              used[nb[k]] = 1;
              if (any_split)
                quad_slots.push_back(nb_slot[k]);
            }
          used[t] = 1;
          ++report.n_patches;
        }
    // ---- smoothing before the split ------------------------------------------------------
    // The merged mesh (quads, patches, the triangles left over) has a fifth of the nodes
    // the split one has; smoothed here, the split of its quads is already smooth, and
    // after the split only the neighbourhood of what the split makes anew (a triangle's
    // three quads, bisected triangles, midpoints on curves, quads split from a poor
    // one) is smoothed again.
    double     seconds_presmoothing = 0.0;
    const bool presmooth            = any_split && options.smooth_before_split;
    if (presmooth)
      {
        const auto t0 = std::chrono::steady_clock::now();
        Mesh       coarse;
        coarse.points.swap(mesh.points);
        coarse.vertex_flags.swap(mesh.vertex_flags);
        coarse.vertex_curve.swap(mesh.vertex_curve);
        coarse.boundary_edges.swap(mesh.boundary_edges);
        coarse.quads.swap(new_quads);
        coarse.triangles.reserve(3 * (n_t - 2 * report.n_merged - 4 * report.n_patches));
        for (TriangleId t = 0; t < n_t; ++t)
          if (!used[t])
            coarse.triangles.insert(coarse.triangles.end(), &mesh.triangles[3 * t],
                                    &mesh.triangles[3 * t] + 3);
        report.smoothing = smooth_mixed_all(
            coarse, std::min(options.shape_iterations, options.presplit_shape_iterations), options.smoothing);
        coarse.points.swap(mesh.points);
        coarse.vertex_flags.swap(mesh.vertex_flags);
        coarse.vertex_curve.swap(mesh.vertex_curve);
        coarse.boundary_edges.swap(mesh.boundary_edges);
        coarse.quads.swap(new_quads);
        seconds_presmoothing = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    // The nodes of the merged mesh around which the split makes something anew: the
    // corners of a triangle left over (three quads) or bisected, of a quad with a
    // corner outside resmooth_angle_deviation_deg, nodes on curves (their midpoints
    // go on the curve). The elements made from a merged element with such a corner,
    // and only they, are smoothed again after the split.
    std::vector<std::uint8_t> near;
    std::vector<Index>        region_quads, region_triangles;
    if (presmooth)
      {
        near.assign(mesh.n_vertices(), 0);
        auto mark = [&](const VertexId *v, int n) {
          for (int k = 0; k < n; ++k)
            near[v[k]] = 1;
        };
        for (TriangleId t = 0; t < n_t; ++t)
          if (!used[t] && (kind[t] == ElementKind::quads || interface[t]))
            mark(&mesh.triangles[3 * t], 3);
        for (std::size_t q = 0; q < new_quad_region.size(); ++q)
          {
            const VertexId *v = &new_quads[4 * q];
            if (options.kind_of(new_quad_region[q]) == ElementKind::quads &&
                !quad_within(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]],
                             resmooth_limit, 0.0, false, nullptr))
              mark(v, 4);
          }
        if (has_curves)
          for (VertexId v = 0; v < near.size(); ++v)
            near[v] |= mesh.vertex_curve[v] != invalid_index;
      }
    auto is_near = [&](const VertexId *v, int n) {
      if (!presmooth)
        return false;
      for (int k = 0; k < n; ++k)
        if (near[v[k]])
          return true;
      return false;
    };
    // ---- split: midpoints of every split edge -----------------------------------------
    std::vector<VertexId> new_triangles;
    std::vector<int>      new_triangle_region;
    new_triangles.reserve(3 * n_t);
    if (!any_split)
      {
        for (TriangleId t = 0; t < n_t; ++t)
          if (!used[t])
            {
              new_triangles.insert(new_triangles.end(), &mesh.triangles[3 * t], &mesh.triangles[3 * t] + 3);
              new_triangle_region.push_back(mesh.triangle_region[t]);
            }
      }
    else
      {
        // Boundary edges by key, to split them and flag their midpoints.
        std::unordered_map<std::uint64_t, Index> boundary_of;
        boundary_of.reserve(2 * mesh.boundary_edges.size());
        for (Index i = 0; i < mesh.boundary_edges.size(); ++i)
          boundary_of.emplace(edge_key(mesh.boundary_edges[i].a, mesh.boundary_edges[i].b), i);
        std::vector<VertexId> boundary_mid(mesh.boundary_edges.size(), invalid_index);
        // Midpoints by triangle edge slot (both slots of an interior edge): a hash map
        // of a million edge keys was the largest item of the split in the profile. The
        // spokes of patches, which are no triangle edges, by key.
        // (In the sort's buffer: fresh pages are dear.)
        std::vector<VertexId> slot_mid;
        slot_mid.swap(scratch);
        slot_mid.resize(mesh.triangles.size());
        std::fill(slot_mid.begin(), slot_mid.end(), invalid_index);
        std::unordered_map<std::uint64_t, VertexId> spoke_mid;
        // Midpoints put on their curve, with their chord midpoint.
        std::vector<std::pair<VertexId, Point>> curved;
        // A new midpoint of a → b; `boundary` the index of its boundary edge or invalid_index.
        auto new_mid = [&](VertexId a, VertexId b, Index boundary) -> VertexId {
          const Point pa = mesh.points[a], pb = mesh.points[b];
          Point       p     = 0.5 * (pa + pb);
          Index       curve = invalid_index;
          // The edge's curve: its ends', or where one end is an input point (which may
          // end two curves, and names at most one of them), the other end's.
          auto curve_of = [&](VertexId v) {
            return has_curves && !(mesh.vertex_flags[v] & vertex_input) ? mesh.vertex_curve[v]
                                                                        : invalid_index;
          };
          const Index ca = curve_of(a), cb = curve_of(b);
          if (boundary != invalid_index && (ca != invalid_index || cb != invalid_index) &&
              (ca == cb || ca == invalid_index || cb == invalid_index))
            {
              curve = ca != invalid_index ? ca : cb;
              if (options.curve_midpoint)
                {
                  curved.push_back({static_cast<VertexId>(mesh.points.size()), p});
                  p = options.curve_midpoint(curve, pa, pb);
                }
            }
          const VertexId m = static_cast<VertexId>(mesh.points.size());
          mesh.points.push_back(p);
          mesh.vertex_flags.push_back(boundary != invalid_index ? vertex_boundary : 0);
          if (has_curves)
            mesh.vertex_curve.push_back(curve);
          if (boundary != invalid_index)
            boundary_mid[boundary] = m;
          return m;
        };
        // The midpoint of the triangle edge at slot s, made on first use.
        auto mid_of_slot = [&](Index s) -> VertexId {
          if (slot_mid[s] != invalid_index)
            return slot_mid[s];
          const VertexId   a = mesh.triangles[s], b = mesh.triangles[s - s % 3 + next3(s % 3)];
          const TriangleId u        = mesh.neighbors[s];
          Index            boundary = invalid_index;
          // Boundary edges by key; only where the edge can be one (a constrained_edge
          // flag may be missing where an input segment runs inside a region).
          if (u == invalid_index || mesh.constrained_edge[s] || !constraints_known ||
              ((mesh.vertex_flags[a] & vertex_boundary) && (mesh.vertex_flags[b] & vertex_boundary)))
            if (const auto it = boundary_of.find(edge_key(a, b)); it != boundary_of.end())
              boundary = it->second;
          const VertexId m = new_mid(a, b, boundary);
          slot_mid[s]      = m;
          if (u != invalid_index)
            slot_mid[twin_slot(mesh, u, a, b)] = m;
          return m;
        };
        auto mid_of_spoke = [&](VertexId a, VertexId b) -> VertexId {
          const auto [it, inserted] = spoke_mid.emplace(edge_key(a, b), invalid_index);
          if (inserted)
            it->second = new_mid(a, b, invalid_index);
          return it->second;
        };
        auto add_quad = [&](VertexId a, VertexId b, VertexId c, VertexId d, int region) {
          new_quads.push_back(a), new_quads.push_back(b), new_quads.push_back(c), new_quads.push_back(d);
          new_quad_region.push_back(region);
        };
        auto add_triangle = [&](VertexId a, VertexId b, VertexId c, int region) {
          new_triangles.push_back(a), new_triangles.push_back(b), new_triangles.push_back(c);
          new_triangle_region.push_back(region);
        };
        auto centre = [&](const VertexId *v, std::size_t n) {
          Point p[4];
          for (std::size_t k = 0; k < n; ++k)
            p[k] = mesh.points[v[k]];
          const VertexId g = static_cast<VertexId>(mesh.points.size());
          mesh.points.push_back(polygon_area_centroid(p, n).centroid); // eq. (11)
          mesh.vertex_flags.push_back(0);
          if (has_curves)
            mesh.vertex_curve.push_back(invalid_index);
          return g;
        };
        // Quads of all-quad regions into four: (p_k, m_k, g, m_{k-1}).
        std::vector<VertexId> merged;
        merged.swap(new_quads);
        std::vector<int> merged_region;
        merged_region.swap(new_quad_region);
        std::vector<Index> merged_slots;
        merged_slots.swap(quad_slots);
        // At most four quads from each quad and three from each triangle left over
        // (growing 2 million quads by doubling copied them twice in the profile).
        std::size_t n_left = 0;
        for (TriangleId t = 0; t < n_t; ++t)
          n_left += !used[t] && kind[t] == ElementKind::quads;
        detail::reserve_huge(new_quads, 4 * (merged.size() + 3 * n_left));
        detail::reserve_huge(new_quad_region, merged.size() + 3 * n_left);
        for (std::size_t q = 0; q < merged_region.size(); ++q)
          {
            const VertexId *v = &merged[4 * q];
            if (is_near(v, 4))
              for (Index k = 0, first = static_cast<Index>(new_quad_region.size()),
                         n = options.kind_of(merged_region[q]) == ElementKind::quads ? 4 : 1;
                   k < n; ++k)
                region_quads.push_back(first + k);
            if (options.kind_of(merged_region[q]) != ElementKind::quads)
              {
                add_quad(v[0], v[1], v[2], v[3], merged_region[q]);
                continue;
              }
            // The triangle edge slot of each quad edge v_k → v_k+1. A pair (a, d, b, c)
            // from t = (a, b, c) sharing slot j = 3t + k with u = (b, a, d) at slot s:
            // a → d, d → b are u's, b → c, c → a t's. A patch quad (v_k, apex, v_k+1,
            // g) from its outer triangle's slot s: two of its edges, then two spokes.
            Index slots[4];
            if (q < report.n_merged)
              {
                const Index j = merged_slots[q], t = j / 3, k = j % 3;
                const Index s =
                    twin_slot(mesh, mesh.neighbors[j], mesh.triangles[j], mesh.triangles[3 * t + next3(k)]);
                slots[0] = s - s % 3 + next3(s % 3), slots[1] = s - s % 3 + prev3(s % 3);
                slots[2] = 3 * t + next3(k), slots[3] = 3 * t + prev3(k);
              }
            else
              {
                const Index s = merged_slots[q];
                slots[0] = s - s % 3 + next3(s % 3), slots[1] = s - s % 3 + prev3(s % 3);
                slots[2] = slots[3] = invalid_index;
              }
            VertexId m[4];
            for (int k = 0; k < 4; ++k)
              m[k] = slots[k] != invalid_index ? mid_of_slot(slots[k]) : mid_of_spoke(v[k], v[(k + 1) % 4]);
            const VertexId g = centre(v, 4);
            for (int k = 0; k < 4; ++k)
              add_quad(v[k], m[k], g, m[(k + 3) % 4], merged_region[q]);
            ++report.n_split_quads;
          }
        for (TriangleId t = 0; t < n_t; ++t)
          {
            if (used[t])
              continue;
            const VertexId *v       = &mesh.triangles[3 * t];
            const int       region  = mesh.triangle_region[t];
            const int       n_split = split[3 * t] + split[3 * t + 1] + split[3 * t + 2];
            if (is_near(v, 3))
              {
                // What t becomes: quads (three) or triangles (one to four).
                const Index q0 = static_cast<Index>(new_quad_region.size()),
                            t0 = static_cast<Index>(new_triangle_region.size());
                for (Index k = 0; k < (kind[t] == ElementKind::quads ? 3u : 0u); ++k)
                  region_quads.push_back(q0 + k);
                for (Index k = 0, n = kind[t] == ElementKind::quads ? 0u : (n_split == 3 ? 4u : 1u + n_split);
                     k < n; ++k)
                  region_triangles.push_back(t0 + k);
              }
            if (kind[t] == ElementKind::quads)
              {
                // §5: into three quads through the centroid and edge midpoints.
                VertexId m[3];
                for (int k = 0; k < 3; ++k)
                  m[k] = mid_of_slot(3 * t + k);
                const VertexId g = centre(v, 3);
                for (int k = 0; k < 3; ++k)
                  add_quad(v[k], m[k], g, m[prev3(k)], region);
                ++report.n_split_triangles;
              }
            else if (n_split == 0)
              add_triangle(v[0], v[1], v[2], region);
            else if (n_split == 3)
              {
                VertexId m[3];
                for (int k = 0; k < 3; ++k)
                  m[k] = mid_of_slot(3 * t + k);
                for (int k = 0; k < 3; ++k)
                  add_triangle(v[k], m[k], m[prev3(k)], region);
                add_triangle(m[0], m[1], m[2], region);
                ++report.n_bisected;
              }
            else if (n_split == 1)
              {
                Index k = 0;
                while (!split[3 * t + k])
                  ++k;
                const VertexId a = v[k], b = v[next3(k)], c = v[prev3(k)], m = mid_of_slot(3 * t + k);
                add_triangle(a, m, c, region);
                add_triangle(m, b, c, region);
                ++report.n_bisected;
              }
            else
              {
                // Two split edges: the unsplit one is (c, a); edges (a, b) → m1 and
                // (b, c) → m2. Triangle (m1, b, m2) and the trapezoid (a, m1, m2, c) cut
                // by the diagonal that keeps the larger smallest angle.
                Index k = 0;
                while (split[3 * t + k])
                  ++k;
                const VertexId c = v[k], a = v[next3(k)], b = v[prev3(k)];
                const VertexId m1 = mid_of_slot(3 * t + next3(k)), m2 = mid_of_slot(3 * t + prev3(k));
                add_triangle(m1, b, m2, region);
                const Point pa = mesh.points[a], p1 = mesh.points[m1], p2 = mesh.points[m2],
                            pc  = mesh.points[c];
                const double q1 = std::max(triangle_quality(pa, p1, p2), triangle_quality(pa, p2, pc));
                const double q2 = std::max(triangle_quality(pa, p1, pc), triangle_quality(p1, p2, pc));
                if (q1 <= q2)
                  {
                    add_triangle(a, m1, m2, region);
                    add_triangle(a, m2, c, region);
                  }
                else
                  {
                    add_triangle(a, m1, c, region);
                    add_triangle(m1, m2, c, region);
                  }
                ++report.n_bisected;
              }
          }
        // A midpoint on a curve can make a quad non-convex (or a bisected triangle
        // inverted) where the curve bends strongly over one element: such a node goes
        // back to its chord midpoint, where the split is convex. Rounds, since a quad
        // may hold two of them.
        if (!curved.empty())
          {
            std::unordered_map<VertexId, Point> chord(curved.begin(), curved.end());
            auto                                convex = [&](const VertexId *v, int n) {
              for (int k = 0; k < n; ++k)
                if (orient2d(mesh.points[v[(k + n - 1) % n]], mesh.points[v[k]],
                                                            mesh.points[v[(k + 1) % n]]) <= 0)
                  return false;
              return true;
            };
            for (bool changed = true; changed;)
              {
                changed      = false;
                auto restore = [&](const VertexId *v, int n) {
                  if (convex(v, n))
                    return;
                  for (int k = 0; k < n; ++k)
                    if (const auto it = chord.find(v[k]);
                        it != chord.end() && !(mesh.points[v[k]] == it->second))
                      {
                        mesh.points[v[k]] = it->second;
                        changed           = true;
                      }
                };
                for (std::size_t q = 0; q < new_quads.size() / 4; ++q)
                  if (std::any_of(&new_quads[4 * q], &new_quads[4 * q] + 4,
                                  [&](VertexId v) { return chord.count(v) > 0; }))
                    restore(&new_quads[4 * q], 4);
                for (std::size_t t = 0; t < new_triangles.size() / 3; ++t)
                  if (std::any_of(&new_triangles[3 * t], &new_triangles[3 * t] + 3,
                                  [&](VertexId v) { return chord.count(v) > 0; }))
                    restore(&new_triangles[3 * t], 3);
              }
          }
        // Boundary edges through a midpoint become two, oriented as before.
        std::vector<BoundaryEdge> edges;
        edges.reserve(mesh.boundary_edges.size() * 2);
        for (Index i = 0; i < mesh.boundary_edges.size(); ++i)
          {
            const BoundaryEdge &e = mesh.boundary_edges[i];
            VertexId            m = boundary_mid[i];
            if (m == invalid_index) // an edge listed twice has its midpoint at the first
              if (const auto it = boundary_of.find(edge_key(e.a, e.b)); it != boundary_of.end())
                m = boundary_mid[it->second];
            if (m == invalid_index)
              {
                edges.push_back(e);
                continue;
              }
            edges.push_back(BoundaryEdge{e.a, m, e.segment, e.marker});
            edges.push_back(BoundaryEdge{m, e.b, e.segment, e.marker});
          }
        mesh.boundary_edges.swap(edges);
      }
    // ---- write back --------------------------------------------------------------------
    mesh.triangles.swap(new_triangles);
    mesh.triangle_region.swap(new_triangle_region);
    mesh.quads.swap(new_quads);
    mesh.quad_region.swap(new_quad_region);
    // Constrained edges: those on boundary edges (sorted keys, binary search).
    std::vector<std::uint64_t> constrained;
    constrained.reserve(mesh.boundary_edges.size());
    for (const BoundaryEdge &e : mesh.boundary_edges)
      constrained.push_back(edge_key(e.a, e.b));
    std::sort(constrained.begin(), constrained.end());
    mesh.constrained_edge.assign(mesh.triangles.size(), 0);
    for (Index i = 0; i < mesh.triangles.size(); ++i)
      mesh.constrained_edge[i] =
          std::binary_search(constrained.begin(), constrained.end(),
                             edge_key(mesh.triangles[i], mesh.triangles[i - i % 3 + next3(i % 3)]))
              ? 1
              : 0;
    compute_neighbors(mesh);

    const auto assembled = std::chrono::steady_clock::now();
    report.seconds_assembly =
        std::chrono::duration<double>(assembled - matched).count() - seconds_presmoothing;
    // §5: the mixed mesh is smoothed again: where it was smoothed before the split,
    // only what the split made anew.
    if (!presmooth)
      report.smoothing = smooth_mixed_all(mesh, options.shape_iterations, options.smoothing);
    else
      {
        const SmoothingReport again = smooth_mixed_region(
            mesh, region_quads, region_triangles,
            std::min(options.shape_iterations, options.resmooth_shape_iterations), options.smoothing);
        report.smoothing.iterations += again.iterations;
        report.smoothing.last_max_move = again.last_max_move;
        report.smoothing.n_rejected += again.n_rejected;
        report.smoothing.n_not_improving += again.n_not_improving;
      }
    report.seconds_smoothing =
        seconds_presmoothing +
        std::chrono::duration<double>(std::chrono::steady_clock::now() - assembled).count();
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }
} // namespace afd
