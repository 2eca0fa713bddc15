// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file share.cpp
/// The join of a mesh made in parts by several processes (share.h).
///
/// Specificities of this implementation:
/// - The numbering is merge_parts' (parts in order, each part's vertices in its own
///   order, a node shared by parts where its first part has it), computed from the
///   decomposition, which every process holds, and two words per part.
/// - Each cut line's band is smoothed by smooth_band on every process that holds a
///   side of it, from the same triangles in the same order (increasing global id) and
///   the same vertex data, so every one of them computes the band smooth_cuts computes
///   on one process, bit for bit, and keeps its own triangles and nodes of it.
/// - The ghost layer goes through each shared vertex's home process (the one whose
///   parts number it): every process sends its cells at such vertices there, and the
///   home sends each the others' cells at the same vertex. A vertex two processes'
///   cells share is always a node shared by parts or a band vertex, so nothing is
///   missed, and nobody needs to know in advance who its neighbours are.

#include "pipeline/share.h"

#include <afd/core/errors.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace afd::detail
{
  namespace
  {
    constexpr std::uint64_t none = ~std::uint64_t(0);

    std::uint64_t bits(double x)
    {
      std::uint64_t u = 0;
      std::memcpy(&u, &x, 8);
      return u;
    }
    double real(std::uint64_t u)
    {
      double x = 0;
      std::memcpy(&x, &u, 8);
      return x;
    }

    /// An undirected edge between two points, exactly.
    struct PointPair
    {
      Point a, b;
      bool  operator==(const PointPair &o) const
      {
        return bits(a.x) == bits(o.a.x) && bits(a.y) == bits(o.a.y) && bits(b.x) == bits(o.b.x) &&
               bits(b.y) == bits(o.b.y);
      }
    };
    struct PointPairHash
    {
      std::size_t operator()(const PointPair &e) const { return PointHash()(e.a) * 31 ^ PointHash()(e.b); }
    };
    PointPair undirected(Point a, Point b)
    {
      const bool swap = bits(a.x) > bits(b.x) || (bits(a.x) == bits(b.x) && bits(a.y) > bits(b.y));
      return swap ? PointPair{b, a} : PointPair{a, b};
    }
    /// An undirected edge between two global vertex ids.
    struct GidPair
    {
      std::uint64_t lo, hi;
      bool          operator==(const GidPair &o) const { return lo == o.lo && hi == o.hi; }
    };
    struct GidPairHash
    {
      std::size_t operator()(const GidPair &e) const
      {
        return std::hash<std::uint64_t>()(e.lo * 0x9E3779B97F4A7C15ULL ^ e.hi);
      }
    };
    GidPair gid_pair(std::uint64_t a, std::uint64_t b)
    {
      return a < b ? GidPair{a, b} : GidPair{b, a};
    }
    /// A boundary or interface edge, by global ids, oriented as its segment (a → b).
    struct BoundaryInfo
    {
      std::uint64_t a, b;
      Index         segment;
      int           marker;
    };

    /// What one process tells another of a vertex.
    struct VertexRecord
    {
      std::uint64_t gid = none;
      Point         p;
      std::uint8_t  flags   = 0;
      bool          free    = false; ///< moves in its band (CutBands::is_free)
      Index         curve   = invalid_index;
      Index         input   = invalid_index; ///< the canonical input point it is
      Index         segment = invalid_index; ///< the canonical segment it lies inside
    };
    /// What one process tells another of a triangle.
    struct CellRecord
    {
      std::uint64_t gid    = none;
      int           region = 0;
      VertexRecord  v[3];
      std::uint8_t  constrained[3] = {0, 0, 0};
      /// The boundary edge on edge (v_k, v_k+1), if any: its segment, marker, and
      /// whether it runs v_k+1 → v_k.
      Index segment[3]  = {invalid_index, invalid_index, invalid_index};
      int   marker[3]   = {0, 0, 0};
      bool  reversed[3] = {false, false, false};
    };
    constexpr std::size_t vertex_words = 7, cell_words = 12 + 3 * vertex_words;

    void write(std::vector<std::uint64_t> &w, const VertexRecord &v)
    {
      w.push_back(v.gid);
      w.push_back(bits(v.p.x));
      w.push_back(bits(v.p.y));
      w.push_back(std::uint64_t(v.flags) | (v.free ? 0x100u : 0u));
      w.push_back(v.curve);
      w.push_back(v.input);
      w.push_back(v.segment);
    }
    void write(std::vector<std::uint64_t> &w, const CellRecord &c)
    {
      w.push_back(c.gid);
      w.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(c.region)));
      std::uint64_t packed = 0;
      for (int k = 0; k < 3; ++k)
        packed |= (std::uint64_t(c.constrained[k]) << (8 * k)) | (std::uint64_t(c.reversed[k]) << (24 + k));
      w.push_back(packed);
      for (int k = 0; k < 3; ++k)
        {
          w.push_back(c.segment[k]);
          w.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(c.marker[k])));
        }
      for (int k = 0; k < 3; ++k)
        write(w, c.v[k]);
      // 3 words of padding keep the record a fixed size with room to grow.
      w.insert(w.end(), 3, 0);
    }
    /// Reads records from a message, checking its length (a message cut short is an
    /// error of the transport, reported, never read past).
    class Reader
    {
    public:
      Reader(const std::vector<std::uint64_t> &w, const char *what)
          : w_(w)
          , what_(what)
      {
      }
      bool          done() const { return at_ == w_.size(); }
      std::uint64_t word()
      {
        if (at_ >= w_.size())
          throw Error(std::string("generate_share: a message of ") + what_ + " ends early (" +
                      std::to_string(w_.size()) + " words)");
        return w_[at_++];
      }
      VertexRecord vertex()
      {
        VertexRecord v;
        v.gid                 = word();
        v.p.x                 = real(word());
        v.p.y                 = real(word());
        const std::uint64_t f = word();
        v.flags               = static_cast<std::uint8_t>(f & 0xFF);
        v.free                = (f & 0x100) != 0;
        v.curve               = static_cast<Index>(word());
        v.input               = static_cast<Index>(word());
        v.segment             = static_cast<Index>(word());
        return v;
      }
      CellRecord cell()
      {
        CellRecord c;
        c.gid                      = word();
        c.region                   = static_cast<int>(static_cast<std::int64_t>(word()));
        const std::uint64_t packed = word();
        for (int k = 0; k < 3; ++k)
          {
            c.constrained[k] = static_cast<std::uint8_t>((packed >> (8 * k)) & 0xFF);
            c.reversed[k]    = ((packed >> (24 + k)) & 1) != 0;
          }
        for (int k = 0; k < 3; ++k)
          {
            c.segment[k] = static_cast<Index>(word());
            c.marker[k]  = static_cast<int>(static_cast<std::int64_t>(word()));
          }
        for (int k = 0; k < 3; ++k)
          c.v[k] = vertex();
        for (int k = 0; k < 3; ++k)
          word();
        return c;
      }

    private:
      const std::vector<std::uint64_t> &w_;
      const char                       *what_;
      std::size_t                       at_ = 0;
    };

    /// The collectives of the join with failures made collective: every all_gather
    /// carries a leading flag word, every exchange is preceded by one such all_gather,
    /// so that a process that fails between two collectives (fail()) makes every
    /// process throw at the next one instead of leaving them waiting in it.
    class Collectives
    {
    public:
      explicit Collectives(MeshComm &comm)
          : comm_(comm)
      {
      }
      std::vector<std::vector<std::uint64_t>> all_gather(std::vector<std::uint64_t> local)
      {
        local.insert(local.begin(), 0);
        std::vector<std::vector<std::uint64_t>> all = comm_.all_gather(local);
        check(all);
        for (std::vector<std::uint64_t> &w : all)
          w.erase(w.begin());
        return all;
      }
      std::map<unsigned, std::vector<std::uint64_t>>
      exchange(const std::map<unsigned, std::vector<std::uint64_t>> &out)
      {
        check(comm_.all_gather({0}));
        return comm_.exchange(out);
      }
      /// This process failed outside a collective: the others learn it at their next.
      void fail()
      {
        if (!seen_)
          comm_.all_gather({1});
      }

    private:
      void check(const std::vector<std::vector<std::uint64_t>> &all)
      {
        for (unsigned q = 0; q < all.size(); ++q)
          if (all[q].empty() || all[q][0] != 0)
            {
              seen_ = true;
              throw Error("generate_share: process " + std::to_string(q) +
                          " failed in the join (its own error says why)");
            }
        if (all.size() != comm_.size())
          {
            seen_ = true;
            throw Error("generate_share: all_gather returned " + std::to_string(all.size()) + " parts for " +
                        std::to_string(comm_.size()) + " processes");
          }
      }
      MeshComm &comm_;
      bool      seen_ = false;
    };

    /// The index i with offsets[i] <= x < offsets[i+1] (offsets increasing, x below the last).
    std::size_t range_of(const std::vector<std::uint64_t> &offsets, std::uint64_t x)
    {
      return static_cast<std::size_t>(std::upper_bound(offsets.begin(), offsets.end(), x) - offsets.begin() -
                                      1);
    }
    unsigned process_of_part(const std::vector<std::size_t> &blocks, std::size_t k)
    {
      return static_cast<unsigned>(std::upper_bound(blocks.begin(), blocks.end(), k) - blocks.begin() - 1);
    }
  } // namespace

  std::vector<std::size_t> part_blocks(const Decomposition &d, unsigned n_processes)
  {
    const std::size_t        n = d.parts.size(), R = std::max(1u, n_processes);
    std::vector<double>      cumulative(n + 1, 0.0);
    std::vector<std::size_t> blocks(R + 1, n);
    blocks[0] = 0;
    for (std::size_t k = 0; k < n; ++k)
      cumulative[k + 1] = cumulative[k] + d.parts[k].expected_triangles;
    for (std::size_t r = 1; r < R; ++r)
      {
        // The first part whose middle lies beyond r/R of the total.
        const double target = cumulative[n] * double(r) / double(R);
        std::size_t  k      = 0;
        while (k < n && 0.5 * (cumulative[k] + cumulative[k + 1]) < target)
          ++k;
        // At least one part for each process while there are parts enough.
        const std::size_t lo = std::min(n, blocks[r - 1] + 1), hi = n >= R ? n - (R - r) : n;
        blocks[r] = std::clamp(k, std::min(lo, hi), std::max(lo, hi));
        if (n < R)
          blocks[r] = std::min(r, n);
      }
    return blocks;
  }

  namespace
  {
    MeshShare join(std::vector<Mesh> &own, const Decomposition &d, const std::vector<std::size_t> &blocks,
                   std::size_t n_segments, std::size_t n_input_points, const SmoothingOptions &smoothing,
                   unsigned threads, const MeshComm &comm_info, Collectives &comm,
                   std::vector<Index> &snap_segment)
    {
      const unsigned    R = comm_info.size(), me = comm_info.rank();
      const std::size_t n_parts = d.parts.size(), b = blocks[me], e = blocks[me + 1];
      AFD_ASSERT(own.size() == e - b && blocks.size() == R + 1u);
      MeshShare share;
      share.first_part = b;
      share.last_part  = e;
      share.n_parts    = n_parts;

      // 1. Every part's vertex and triangle counts.
      std::vector<std::uint64_t> counts;
      for (const Mesh &m : own)
        counts.insert(counts.end(), {m.n_vertices(), m.n_triangles()});
      const std::vector<std::vector<std::uint64_t>> all_counts = comm.all_gather(counts);
      std::vector<std::uint64_t>                    nv(n_parts), nt(n_parts);
      for (unsigned q = 0; q < R; ++q)
        {
          if (all_counts.size() != R || all_counts[q].size() != 2 * (blocks[q + 1] - blocks[q]))
            throw Error("generate_share: process " + std::to_string(q) +
                        " meshed another number of parts than the decomposition gives it (the processes "
                        "must run the same domain, options and size field)");
          for (std::size_t i = 0; blocks[q] + i < blocks[q + 1]; ++i)
            nv[blocks[q] + i] = all_counts[q][2 * i], nt[blocks[q] + i] = all_counts[q][2 * i + 1];
        }

      // 2. The nodes that parts share (every part node is a boundary node: the first
      // part that has one numbers it), as merge_parts finds them.
      struct First
      {
        std::size_t part;
        Index       shared;
      };
      std::unordered_map<Point, First, PointHash> first;
      std::vector<std::uint64_t>                  n_before(n_parts, 0);
      std::vector<Point>                          shared_point;
      for (std::size_t k = 0; k < n_parts; ++k)
        for (const Point &p : d.parts[k].points)
          if (auto [it, fresh] = first.emplace(p, First{k, invalid_index}); !fresh)
            {
              ++n_before[k];
              if (it->second.shared == invalid_index)
                {
                  it->second.shared = static_cast<Index>(shared_point.size());
                  shared_point.push_back(p);
                }
            }
      std::vector<std::uint64_t> voff(n_parts + 1, 0), toff(n_parts + 1, 0);
      for (std::size_t k = 0; k < n_parts; ++k)
        {
          voff[k + 1] = voff[k] + nv[k] - n_before[k];
          toff[k + 1] = toff[k] + nt[k];
        }
      share.n_global_vertices  = voff[n_parts];
      share.n_global_triangles = toff[n_parts];

      // 3. The global ids of the own parts' vertices; those of nodes an earlier part
      // numbers come from that part's process.
      std::vector<std::vector<std::uint64_t>> gid(e - b);
      std::vector<std::uint64_t>              my_shared;
      for (std::size_t k = b; k < e; ++k)
        {
          const Mesh   &m          = own[k - b];
          std::uint64_t next       = voff[k];
          std::size_t   n_boundary = 0;
          gid[k - b].assign(m.n_vertices(), none);
          for (VertexId v = 0; v < m.n_vertices(); ++v)
            {
              if (m.vertex_flags[v] & vertex_boundary)
                {
                  ++n_boundary;
                  // Nodes that parts share never move; the others may have slid along
                  // their segment, and are this part's own.
                  const auto it = first.find(m.points[v]);
                  if (it != first.end() && it->second.part != k)
                    continue; // numbered by an earlier part
                  if (it != first.end() && it->second.shared != invalid_index)
                    my_shared.insert(my_shared.end(), {it->second.shared, next});
                }
              gid[k - b][v] = next++;
            }
          if (next != voff[k + 1] || n_boundary != d.parts[k].points.size())
            throw Error("generate_share: part " + std::to_string(k) + " has " + std::to_string(n_boundary) +
                        " boundary nodes, its decomposition " + std::to_string(d.parts[k].points.size()));
        }
      std::vector<std::uint64_t> shared_gid(shared_point.size(), none);
      for (const std::vector<std::uint64_t> &w : comm.all_gather(my_shared))
        for (std::size_t i = 0; i + 1 < w.size(); i += 2)
          if (w[i] < shared_gid.size())
            shared_gid[w[i]] = w[i + 1];
      for (const std::uint64_t g : shared_gid)
        if (g == none)
          throw Error("generate_share: a node shared by parts got no global id");
      for (std::size_t k = b; k < e; ++k)
        for (VertexId v = 0; v < own[k - b].n_vertices(); ++v)
          if (gid[k - b][v] == none)
            gid[k - b][v] = shared_gid[first.at(own[k - b].points[v]).shared];

      // 4. The own parts merged (merge_parts' numbering within the block: a node the
      // block's parts share where its first own part has it) and the global id of each
      // of their vertices.
      std::vector<std::uint64_t> local_gid;
      {
        std::unordered_set<Point, PointHash> seen;
        for (std::size_t k = b; k < e; ++k)
          for (VertexId v = 0; v < own[k - b].n_vertices(); ++v)
            if (!(own[k - b].vertex_flags[v] & vertex_boundary) || seen.insert(own[k - b].points[v]).second)
              local_gid.push_back(gid[k - b][v]);
      }
      std::unordered_set<PointPair, PointPairHash> cut_edges;
      for (std::size_t k = b; k < e; ++k)
        for (const BoundaryNodes::Piece &piece : d.parts[k].pieces)
          if (piece.segment >= n_segments)
            cut_edges.insert(undirected(d.parts[k].points[piece.a], d.parts[k].points[piece.b]));
      std::vector<VertexId> cut_vertices;
      std::vector<Index>    cut_line;
      Mesh local = merge_parts(own, d, n_segments, n_input_points, cut_vertices, cut_line, threads);
      std::vector<std::vector<std::uint64_t>>().swap(gid);
      const std::size_t   n_local  = local.n_vertices();
      const std::size_t   n_own    = local.n_triangles();
      const std::uint64_t tri_base = toff[b];
      if (n_local != local_gid.size() || n_own != toff[e] - toff[b])
        throw Error("generate_share: the merged parts do not match their counts");
      share.n_owned_triangles = n_own;
      // A cut edge to another process's part is interior, as merge_parts makes it.
      for (std::size_t s = 0; s < local.triangles.size(); ++s)
        if (local.neighbors[s] == invalid_index && local.constrained_edge[s] &&
            cut_edges.count(undirected(local.points[local.triangles[s]],
                                       local.points[local.triangles[s - s % 3 + (s % 3 + 1) % 3]])))
          local.constrained_edge[s] = 0;

      // What this process knows of its vertices.
      std::vector<Index> input_of(n_local, invalid_index), vertex_segment(n_local, invalid_index);
      for (std::size_t i = 0; i < local.input_vertex.size(); ++i)
        if (local.input_vertex[i] != invalid_index)
          input_of[local.input_vertex[i]] = static_cast<Index>(i);
      // The boundary and interface edges by global ids: an edge goes with whichever
      // triangle has it after the smoothing across the cuts, which may flip it into a
      // triangle of the other side (the bands' edges from there are added below).
      std::unordered_map<GidPair, BoundaryInfo, GidPairHash> boundary_of;
      for (const BoundaryEdge &be : local.boundary_edges)
        {
          boundary_of.emplace(gid_pair(local_gid[be.a], local_gid[be.b]),
                              BoundaryInfo{local_gid[be.a], local_gid[be.b], be.segment, be.marker});
          for (const VertexId v : {be.a, be.b})
            if (!(local.vertex_flags[v] & vertex_input))
              vertex_segment[v] = be.segment;
        }
      const auto add_boundary_of = [&](const CellRecord &c) {
        for (int k = 0; k < 3; ++k)
          if (c.segment[k] != invalid_index)
            {
              std::uint64_t a = c.v[k].gid, z = c.v[(k + 1) % 3].gid;
              if (c.reversed[k])
                std::swap(a, z);
              boundary_of.emplace(gid_pair(a, z), BoundaryInfo{a, z, c.segment[k], c.marker[k]});
            }
      };
      // Both ends of a boundary edge are boundary nodes: only those pairs are looked up.
      const auto boundary_at = [&](const VertexRecord &x, const VertexRecord &y) -> const BoundaryInfo * {
        if (!(x.flags & vertex_boundary) || !(y.flags & vertex_boundary))
          return nullptr;
        const auto it = boundary_of.find(gid_pair(x.gid, y.gid));
        return it == boundary_of.end() ? nullptr : &it->second;
      };
      // Own vertices by global id: the own parts number one range; the few others are
      // nodes that an earlier process's part numbers.
      const std::uint64_t                         v_lo = voff[b], v_hi = voff[e];
      std::vector<VertexId>                       fresh_local(v_hi - v_lo, invalid_index);
      std::unordered_map<std::uint64_t, VertexId> other_local;
      for (VertexId v = 0; v < n_local; ++v)
        if (local_gid[v] >= v_lo && local_gid[v] < v_hi)
          fresh_local[local_gid[v] - v_lo] = v;
        else
          other_local.emplace(local_gid[v], v);
      // Vertices of other processes' parts that own triangles have after the band
      // smoothing: reference n_local + i in local.triangles.
      std::vector<VertexRecord>                foreign;
      std::unordered_map<std::uint64_t, Index> foreign_of;
      const auto                               ref_of = [&](std::uint64_t g) -> Index {
        if (g >= v_lo && g < v_hi)
          return fresh_local[g - v_lo];
        if (const auto it = other_local.find(g); it != other_local.end())
          return it->second;
        if (const auto it = foreign_of.find(g); it != foreign_of.end())
          return static_cast<Index>(n_local + it->second);
        return invalid_index;
      };
      const bool        curves = std::any_of(d.parts.begin(), d.parts.end(), [](const Part &p) {
        return std::any_of(p.curve.begin(), p.curve.end(), [](Index c) { return c != invalid_index; });
      });
      std::vector<char> is_free; // filled by the bands below
      const auto        record_of = [&](Index ref) {
        if (ref >= n_local)
          return foreign[ref - n_local];
        VertexRecord r;
        r.gid     = local_gid[ref];
        r.p       = local.points[ref];
        r.flags   = local.vertex_flags[ref];
        r.free    = ref < is_free.size() && is_free[ref];
        r.curve   = local.vertex_curve.empty() ? invalid_index : local.vertex_curve[ref];
        r.input   = input_of[ref];
        r.segment = vertex_segment[ref];
        return r;
      };
      const auto cell_of = [&](std::size_t t) {
        CellRecord c;
        c.gid    = tri_base + t;
        c.region = local.triangle_region[t];
        for (int k = 0; k < 3; ++k)
          {
            c.v[k]           = record_of(local.triangles[3 * t + k]);
            c.constrained[k] = local.constrained_edge[3 * t + k];
          }
        for (int k = 0; k < 3; ++k)
          if (const BoundaryInfo *be = boundary_at(c.v[k], c.v[(k + 1) % 3]))
            {
              c.segment[k]  = be->segment;
              c.marker[k]   = be->marker;
              c.reversed[k] = be->a != c.v[k].gid;
            }
        return c;
      };
      // What other processes send must name cells and vertices of the mesh.
      const auto check_cell = [&](const CellRecord &c, unsigned from) {
        bool ok = c.gid < share.n_global_triangles;
        for (int k = 0; k < 3; ++k)
          ok = ok && c.v[k].gid < share.n_global_vertices;
        if (!ok)
          throw Error("generate_share: process " + std::to_string(from) + " sent triangle " +
                      std::to_string(c.gid) + ", which is not one of the mesh's " +
                      std::to_string(share.n_global_triangles) + " (or a vertex beyond its " +
                      std::to_string(share.n_global_vertices) + ")");
        return c;
      };

      // 5. The bands along the cuts, each assembled from its sides and smoothed.
      CutBands bands = cut_bands(local, cut_vertices, cut_line, 2);
      is_free        = std::move(bands.is_free);
      {
        // Bands touch across a cut edge to another process too (smooth_cuts sees that
        // on the merged mesh): each side tells the other the band of its triangle there.
        std::vector<Index> triangle_line(n_own, invalid_index);
        for (std::size_t l = 0; l < bands.triangles.size(); ++l)
          for (const TriangleId t : bands.triangles[l])
            triangle_line[t] = static_cast<Index>(l);
        std::unordered_map<PointPair, unsigned, PointPairHash>
            across; // own open cut edge → the other side's process
        for (std::size_t k = 0; k < n_parts; ++k)
          if (k < b || k >= e)
            for (const BoundaryNodes::Piece &piece : d.parts[k].pieces)
              if (piece.segment >= n_segments)
                if (const PointPair edge = undirected(d.parts[k].points[piece.a], d.parts[k].points[piece.b]);
                    cut_edges.count(edge))
                  across.emplace(edge, process_of_part(blocks, k));
        std::map<unsigned, std::vector<std::uint64_t>>       tell;
        std::unordered_map<GidPair, TriangleId, GidPairHash> open_slot;
        for (std::size_t slot = 0; slot < local.triangles.size(); ++slot)
          if (local.neighbors[slot] == invalid_index)
            {
              const VertexId a = local.triangles[slot],
                             z = local.triangles[slot - slot % 3 + (slot % 3 + 1) % 3];
              const auto it    = across.find(undirected(local.points[a], local.points[z]));
              if (it == across.end())
                continue;
              open_slot.emplace(gid_pair(local_gid[a], local_gid[z]), static_cast<TriangleId>(slot / 3));
              if (const Index l = triangle_line[slot / 3]; l != invalid_index)
                tell[it->second].insert(tell[it->second].end(), {local_gid[a], local_gid[z], l});
            }
        for (const auto &[q, w] : comm.exchange(tell))
          for (std::size_t i = 0; i + 2 < w.size(); i += 3)
            if (const auto it = open_slot.find(gid_pair(w[i], w[i + 1])); it != open_slot.end())
              if (const Index l = triangle_line[it->second]; l != invalid_index && l != w[i + 2])
                bands.apart = false;
      }
      for (const std::vector<std::uint64_t> &w : comm.all_gather({bands.apart ? 1u : 0u}))
        if (w.empty() || w[0] == 0)
          throw Error("generate_share: the bands along two cut lines touch, so that only one process can "
                      "smooth them (as one band); mesh this domain on one process or with larger parts "
                      "(part_triangles)");
      std::vector<std::uint64_t> my_lines;
      for (std::size_t l = 0; l < bands.triangles.size(); ++l)
        if (!bands.triangles[l].empty())
          my_lines.push_back(l);
      std::map<std::uint64_t, std::vector<unsigned>> sides;
      {
        const std::vector<std::vector<std::uint64_t>> lines = comm.all_gather(my_lines);
        for (unsigned q = 0; q < R && q < lines.size(); ++q)
          for (const std::uint64_t l : lines[q])
            sides[l].push_back(q);
      }
      std::map<unsigned, std::vector<std::uint64_t>> out;
      for (const std::uint64_t l : my_lines)
        for (const unsigned q : sides[l])
          if (q != me)
            {
              std::vector<std::uint64_t> &w = out[q];
              w.push_back(l);
              w.push_back(bands.triangles[l].size());
              for (const TriangleId t : bands.triangles[l])
                write(w, cell_of(t));
            }
      std::map<std::uint64_t, std::vector<CellRecord>> band_cells;
      for (const std::uint64_t l : my_lines)
        for (const TriangleId t : bands.triangles[l])
          band_cells[l].push_back(cell_of(t));
      for (const auto &[q, w] : out)
        share.words_sent += w.size();
      for (const auto &[q, w] : comm.exchange(out))
        {
          Reader in(w, "band halves");
          while (!in.done())
            {
              const std::uint64_t l = in.word(), n = in.word();
              if (!band_cells.count(l))
                throw Error("generate_share: process " + std::to_string(q) + " sent the band of cut line " +
                            std::to_string(l) + ", which this process has no side of");
              for (std::uint64_t i = 0; i < n; ++i)
                {
                  band_cells[l].push_back(check_cell(in.cell(), q));
                  add_boundary_of(band_cells[l].back());
                }
            }
        }
      std::unordered_set<std::uint64_t> candidates(shared_gid.begin(), shared_gid.end());
      for (auto &[l, cells] : band_cells)
        {
          // The band as smooth_cuts builds it: triangles by increasing id, vertices in
          // the order they first appear.
          std::sort(cells.begin(), cells.end(),
                    [](const CellRecord &x, const CellRecord &y) { return x.gid < y.gid; });
          Mesh                                        t;
          std::vector<char>                           t_free;
          std::vector<VertexRecord>                   t_vertex;
          std::unordered_map<std::uint64_t, VertexId> t_of;
          for (const CellRecord &c : cells)
            {
              for (int k = 0; k < 3; ++k)
                {
                  const auto [it, fresh] = t_of.emplace(c.v[k].gid, static_cast<VertexId>(t_vertex.size()));
                  if (fresh)
                    {
                      t_vertex.push_back(c.v[k]);
                      t.points.push_back(c.v[k].p);
                      t.vertex_flags.push_back(c.v[k].flags);
                      t_free.push_back(c.v[k].free);
                      candidates.insert(c.v[k].gid);
                    }
                  t.triangles.push_back(it->second);
                  t.constrained_edge.push_back(c.constrained[k]);
                }
              t.triangle_region.push_back(c.region);
            }
          t.neighbors.assign(t.triangles.size(), invalid_index);
          Band band;
          band.triangles.resize(cells.size());
          std::iota(band.triangles.begin(), band.triangles.end(), TriangleId(0));
          smooth_band(t, band, t_free, smoothing);
          ++share.n_bands;
          // This process's nodes and triangles of it back.
          const Mesh &s = band.mesh;
          for (std::size_t i = 0; i < band.from_band.size(); ++i)
            {
              VertexRecord &r = t_vertex[band.from_band[i]];
              r.p             = s.points[i];
              const Index ref = ref_of(r.gid);
              if (ref != invalid_index && ref < n_local)
                local.points[ref] = r.p;
              else if (ref != invalid_index)
                foreign[ref - n_local].p = r.p;
            }
          for (std::size_t i = 0; i < cells.size(); ++i)
            {
              if (cells[i].gid < tri_base || cells[i].gid >= tri_base + n_own)
                continue;
              const std::size_t tr = cells[i].gid - tri_base;
              for (int k = 0; k < 3; ++k)
                {
                  const VertexRecord &r   = t_vertex[band.from_band[s.triangles[3 * i + k]]];
                  Index               ref = ref_of(r.gid);
                  if (ref == invalid_index)
                    {
                      foreign_of.emplace(r.gid, static_cast<Index>(foreign.size()));
                      foreign.push_back(r);
                      ref = static_cast<Index>(n_local + foreign.size() - 1);
                    }
                  local.triangles[3 * tr + k]        = ref;
                  local.constrained_edge[3 * tr + k] = s.constrained_edge[3 * i + k];
                }
            }
        }
      share.n_taken_vertices = foreign.size();
      std::vector<TriangleId>().swap(local.neighbors); // stale after the flips; not needed below

      // 6. The ghost layer, through the home process of every vertex that cells of two
      // processes may share (nodes shared by parts, band vertices).
      const auto home_of = [&](std::uint64_t g) { return process_of_part(blocks, range_of(voff, g)); };
      std::map<unsigned, std::vector<std::uint64_t>>    to_home;
      std::vector<std::pair<std::uint64_t, CellRecord>> at_home; // (vertex, cell) from this process
      for (std::size_t tr = 0; tr < n_own; ++tr)
        {
          CellRecord c;
          bool       made = false;
          for (int k = 0; k < 3; ++k)
            {
              const Index         ref = local.triangles[3 * tr + k];
              const std::uint64_t g   = ref < n_local ? local_gid[ref] : foreign[ref - n_local].gid;
              if (!candidates.count(g))
                continue;
              if (!made)
                c = cell_of(tr), made = true;
              if (const unsigned h = home_of(g); h == me)
                at_home.emplace_back(g, c);
              else
                {
                  to_home[h].push_back(g);
                  write(to_home[h], c);
                }
            }
        }
      for (const auto &[q, w] : to_home)
        share.words_sent += w.size();
      // At home: each vertex's cells by process.
      std::map<std::uint64_t, std::vector<std::pair<unsigned, CellRecord>>> at_vertex;
      for (auto &[g, c] : at_home)
        at_vertex[g].emplace_back(me, c);
      for (const auto &[q, w] : comm.exchange(to_home))
        {
          Reader in(w, "cells at shared vertices");
          while (!in.done())
            {
              const std::uint64_t g = in.word();
              at_vertex[g].emplace_back(q, check_cell(in.cell(), q));
            }
        }
      std::map<std::uint64_t, CellRecord>                   ghosts;
      std::map<unsigned, std::unordered_set<std::uint64_t>> sent;
      std::map<unsigned, std::vector<std::uint64_t>>        phase2;
      for (const auto &[g, cells] : at_vertex)
        for (const auto &[to, mine] : cells)
          for (const auto &[from, c] : cells)
            if (from != to && sent[to].insert(c.gid).second)
              {
                if (to == me)
                  {
                    add_boundary_of(c);
                    ghosts.emplace(c.gid, c);
                  }
                else
                  write(phase2[to], c);
              }
      for (const auto &[q, w] : phase2)
        share.words_sent += w.size();
      for (const auto &[q, w] : comm.exchange(phase2))
        {
          Reader in(w, "ghost cells");
          while (!in.done())
            {
              CellRecord c = check_cell(in.cell(), q);
              if (c.gid < tri_base || c.gid >= tri_base + n_own)
                {
                  add_boundary_of(c);
                  ghosts.emplace(c.gid, c);
                }
            }
        }

      // 7. The share: own and ghost triangles by global id, their vertices by global id.
      // The own cells straight from the merged arrays (most of the share), the ghosts
      // from their records.
      const std::size_t n_refs = n_local + foreign.size();
      std::vector<char> used(n_refs, 0);
      for (std::size_t s = 0; s < 3 * n_own; ++s)
        used[local.triangles[s]] = 1;
      std::vector<std::pair<std::uint64_t, Index>>
                                               order; // (gid, ref), or ref = n_refs + i for ghost_vertex[i]
      std::vector<VertexRecord>                ghost_vertex;
      std::unordered_map<std::uint64_t, Index> ghost_vertex_of;
      for (const auto &[g, c] : ghosts)
        for (int k = 0; k < 3; ++k)
          {
            const Index ref = ref_of(c.v[k].gid);
            if (ref != invalid_index)
              used[ref] = 1;
            else if (ghost_vertex_of.emplace(c.v[k].gid, static_cast<Index>(ghost_vertex.size())).second)
              ghost_vertex.push_back(c.v[k]);
          }
      for (Index ref = 0; ref < n_refs; ++ref)
        if (used[ref])
          order.emplace_back(ref < n_local ? local_gid[ref] : foreign[ref - n_local].gid, ref);
      for (std::size_t i = 0; i < ghost_vertex.size(); ++i)
        order.emplace_back(ghost_vertex[i].gid, static_cast<Index>(n_refs + i));
      std::sort(order.begin(), order.end());
      Mesh                 &m                = share.mesh;
      const std::size_t     n_share_vertices = order.size();
      std::vector<VertexId> new_of_ref(n_refs + ghost_vertex.size(), invalid_index);
      m.points.resize(n_share_vertices);
      m.vertex_flags.resize(n_share_vertices);
      if (curves)
        m.vertex_curve.assign(n_share_vertices, invalid_index);
      m.input_vertex.assign(n_input_points, invalid_index);
      snap_segment.assign(n_share_vertices, invalid_index);
      share.global_vertex.resize(n_share_vertices);
      for (VertexId i = 0; i < n_share_vertices; ++i)
        {
          const Index ref        = order[i].second;
          new_of_ref[ref]        = i;
          share.global_vertex[i] = order[i].first;
          const VertexRecord r   = ref < n_refs ? record_of(ref) : ghost_vertex[ref - n_refs];
          m.points[i]            = r.p;
          m.vertex_flags[i]      = r.flags;
          snap_segment[i]        = r.segment;
          if (curves)
            m.vertex_curve[i] = r.curve;
          if (r.input < n_input_points)
            m.input_vertex[r.input] = i;
        }
      const auto new_of_gid = [&](std::uint64_t g) {
        const Index ref = ref_of(g);
        return new_of_ref[ref != invalid_index ? ref : n_refs + ghost_vertex_of.at(g)];
      };
      const std::size_t n_share_triangles = n_own + ghosts.size();
      m.triangles.reserve(3 * n_share_triangles);
      m.constrained_edge.reserve(3 * n_share_triangles);
      m.triangle_region.reserve(n_share_triangles);
      share.global_triangle.reserve(n_share_triangles);
      share.owner.reserve(n_share_triangles);
      // Each triangle's boundary and interface edges by global ids (an edge once).
      std::unordered_set<GidPair, GidPairHash> boundary_seen;
      const auto add_triangle = [&](const std::uint64_t(&g)[3], const std::uint8_t(&flags)[3], int region,
                                    std::uint64_t triangle, unsigned owner) {
        VertexId id[3];
        for (int k = 0; k < 3; ++k)
          id[k] = new_of_gid(g[k]);
        for (int k = 0; k < 3; ++k)
          {
            const int           n  = (k + 1) % 3;
            const BoundaryInfo *be = nullptr;
            if ((flags[k] & vertex_boundary) && (flags[n] & vertex_boundary))
              if (const auto it = boundary_of.find(gid_pair(g[k], g[n])); it != boundary_of.end())
                be = &it->second;
            m.triangles.push_back(id[k]);
            m.constrained_edge.push_back(be != nullptr);
            if (be != nullptr && boundary_seen.insert(gid_pair(g[k], g[n])).second)
              m.boundary_edges.push_back(
                  {be->a == g[k] ? id[k] : id[n], be->a == g[k] ? id[n] : id[k], be->segment, be->marker});
          }
        m.triangle_region.push_back(region);
        share.global_triangle.push_back(triangle);
        share.owner.push_back(owner);
      };
      const auto add_ghost = [&](const CellRecord &c) {
        const std::uint64_t g[3]     = {c.v[0].gid, c.v[1].gid, c.v[2].gid};
        const std::uint8_t  flags[3] = {c.v[0].flags, c.v[1].flags, c.v[2].flags};
        add_triangle(g, flags, c.region, c.gid, process_of_part(blocks, range_of(toff, c.gid)));
      };
      const auto flags_of = [&](Index ref) {
        return ref < n_local ? local.vertex_flags[ref] : foreign[ref - n_local].flags;
      };
      const auto gid_of = [&](Index ref) {
        return ref < n_local ? local_gid[ref] : foreign[ref - n_local].gid;
      };
      auto g_it = ghosts.begin();
      for (; g_it != ghosts.end() && g_it->first < tri_base; ++g_it)
        add_ghost(g_it->second);
      for (std::size_t tr = 0; tr < n_own; ++tr)
        {
          const Index        *ref      = &local.triangles[3 * tr];
          const std::uint64_t g[3]     = {gid_of(ref[0]), gid_of(ref[1]), gid_of(ref[2])};
          const std::uint8_t  flags[3] = {flags_of(ref[0]), flags_of(ref[1]), flags_of(ref[2])};
          add_triangle(g, flags, local.triangle_region[tr], tri_base + tr, me);
        }
      for (; g_it != ghosts.end(); ++g_it)
        add_ghost(g_it->second);
      // Nobody returns before everybody got here: a failure above reaches all.
      comm.all_gather({});
      compute_neighbors(m);
      return share;
    }
  } // namespace

  MeshShare join_share(std::vector<Mesh> &own, const Decomposition &d, const std::vector<std::size_t> &blocks,
                       std::size_t n_segments, std::size_t n_input_points, const SmoothingOptions &smoothing,
                       unsigned threads, MeshComm &comm, std::vector<Index> &snap_segment)
  {
    Collectives collectives(comm);
    try
      {
        return join(own, d, blocks, n_segments, n_input_points, smoothing, threads, comm, collectives,
                    snap_segment);
      }
    catch (...)
      {
        collectives.fail();
        throw;
      }
  }
} // namespace afd::detail
