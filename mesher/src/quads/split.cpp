// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Part of stage 7 of the pipeline (quadrilaterals, the paper's §5, last paragraph): the
// split of all-quad regions.
//
// Every edge of an all-quad element gets a midpoint: each quad becomes four through its
// edge midpoints and centroid, each triangle left over three. Triangles of other regions
// that share such an edge are split into two to four triangles so the mesh stays
// conforming. Midpoints are found by triangle edge slot rather than in a hash map of
// edge keys; only the spokes of patches, which are no triangle edges, go by key. The
// midpoint of a boundary edge on a curve (its segment's, given the domain, else its
// ends' curve) comes from
// QuadOptions::curve_midpoint (straight by default; curve_midpoints(domain) puts it on
// the curve halfway in arc length), back on the chord if the curve would make a quad
// non-convex.
#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/pipeline/quality.h>
#include <afd/pipeline/smoothing.h>

#include "core/huge_pages.h"
#include "quads/conversion.h"

#include <algorithm>
#include <unordered_map>
#include <utility>

namespace afd::detail
{
  namespace
  {
    // The split of a merged mesh: the midpoints made so far and the new elements.
    class Splitter
    {
    public:
      explicit Splitter(QuadConversion &c);

      // Quads of all-quad regions into four: (p_k, m_k, g, m_{k-1}); the others kept.
      void split_quads();
      // The triangles left over: into three quads (all-quad regions), bisected (a split
      // edge elsewhere) or kept.
      void split_triangles();
      // Curve midpoints that make a quad non-convex (or a triangle inverted) back on
      // their chord.
      void restore_chords();
      // Boundary edges through a midpoint become two, oriented as before.
      void split_boundary_edges();

    private:
      // A new midpoint of a → b; `boundary` the index of its boundary edge or
      // invalid_index.
      VertexId new_mid(VertexId a, VertexId b, Index boundary);
      // The midpoint of the triangle edge at slot s, made on first use.
      VertexId mid_of_slot(Index s);
      // The midpoint of a patch's spoke a → b, made on first use.
      VertexId mid_of_spoke(VertexId a, VertexId b);
      // A new node at the centroid (eq. (11)) of the polygon v[0..n).
      VertexId centre(const VertexId *v, std::size_t n);
      void     add_quad(VertexId a, VertexId b, VertexId c, VertexId d, int region);
      void     add_triangle(VertexId a, VertexId b, VertexId c, int region);
      // Some corner of v[0..n) is a near node (QuadConversion::near).
      bool is_near(const VertexId *v, int n) const;
      // Triangle edge slots of merged quad q's edges v_k → v_k+1 (invalid_index for a
      // patch's spokes).
      void quad_edge_slots(std::size_t q, Index slots[4]) const;
      // The elements triangle t becomes, listed for the smoothing after the split.
      void list_near_triangle(TriangleId t, int n_split);
      // §5: triangle t into three quads through its centroid and edge midpoints.
      void triangle_into_quads(TriangleId t);
      // Triangle t with one, two or three split edges into two, three or four.
      void bisect_triangle(TriangleId t, int n_split);

      QuadConversion &c_;
      Mesh           &mesh_;
      // Boundary edges by key, to split them and flag their midpoints.
      std::unordered_map<std::uint64_t, Index> boundary_of_;
      std::vector<VertexId>                    boundary_mid_;
      // Midpoints by triangle edge slot (both slots of an interior edge), in the
      // matching's scratch buffer; the spokes of patches by key.
      std::vector<VertexId>                       slot_mid_;
      std::unordered_map<std::uint64_t, VertexId> spoke_mid_;
      // Midpoints put on their curve, with their chord midpoint, curve and edge ends.
      struct Curved
      {
        VertexId m;
        Point    chord;
        Index    curve;
        VertexId a, b;
      };
      std::vector<Curved> curved_;
      // The centres of split elements with a midpoint on a curve: the first of the n
      // quads around centre g, and the element's corners and midpoints in turn.
      struct Centre
      {
        VertexId g;
        Index    first_quad;
        int      n;
        VertexId ring[8];
      };
      std::vector<Centre> centres_;
      // Records the centre g of a split element with corners v and midpoints m.
      void note_centre(VertexId g, Index first_quad, const VertexId *v, const VertexId *m, int n);
      // Moves the centres of the elements whose quads the curved midpoints made
      // non-convex to the centroid of the element's corners and midpoints.
      void move_centres();
      // Slides the curved midpoints that still make an element non-convex along their
      // curve, off the halfway point.
      void slide_midpoints();
      // The merged quads, their regions and slots (the new ones go to c_.new_quads).
      std::vector<VertexId> merged_;
      std::vector<int>      merged_region_;
      std::vector<Index>    merged_slots_;
    };

    Splitter::Splitter(QuadConversion &c)
        : c_(c)
        , mesh_(c.mesh)
    {
      boundary_of_.reserve(2 * mesh_.boundary_edges.size());
      for (Index i = 0; i < mesh_.boundary_edges.size(); ++i)
        boundary_of_.emplace(edge_key(mesh_.boundary_edges[i].a, mesh_.boundary_edges[i].b), i);
      boundary_mid_.assign(mesh_.boundary_edges.size(), invalid_index);
      slot_mid_.swap(c.scratch);
      slot_mid_.resize(mesh_.triangles.size());
      std::fill(slot_mid_.begin(), slot_mid_.end(), invalid_index);
    }

    VertexId Splitter::new_mid(VertexId a, VertexId b, Index boundary)
    {
      const Point pa = mesh_.points[a], pb = mesh_.points[b];
      Point       p     = 0.5 * (pa + pb);
      Index       curve = invalid_index;
      // The edge's curve: its ends', or where one end is an input point (which may end
      // two curves, and names at most one of them), the other end's.
      auto curve_of = [&](VertexId v) {
        return c_.has_curves && !(mesh_.vertex_flags[v] & vertex_input) ? mesh_.vertex_curve[v]
                                                                        : invalid_index;
      };
      // With the domain, the edge's segment's curve: a curved segment meshed as one edge
      // has two input points for ends, and they may name other curves or none.
      const Index ca = curve_of(a), cb = curve_of(b);
      if (boundary != invalid_index && c_.has_curves && c_.domain &&
          mesh_.boundary_edges[boundary].segment < c_.domain->segments.size())
        curve = c_.domain->segments[mesh_.boundary_edges[boundary].segment].curve;
      else if (boundary != invalid_index && (ca != invalid_index || cb != invalid_index) &&
               (ca == cb || ca == invalid_index || cb == invalid_index))
        curve = ca != invalid_index ? ca : cb;
      if (curve != invalid_index)
        {
          if (c_.options.curve_midpoint)
            {
              curved_.push_back({static_cast<VertexId>(mesh_.points.size()), p, curve, a, b});
              p = c_.options.curve_midpoint(curve, pa, pb);
            }
        }
      const VertexId m = static_cast<VertexId>(mesh_.points.size());
      mesh_.points.push_back(p);
      mesh_.vertex_flags.push_back(boundary != invalid_index ? vertex_boundary : 0);
      if (c_.has_curves)
        mesh_.vertex_curve.push_back(curve);
      if (boundary != invalid_index)
        boundary_mid_[boundary] = m;
      return m;
    }

    VertexId Splitter::mid_of_slot(Index s)
    {
      if (slot_mid_[s] != invalid_index)
        return slot_mid_[s];
      const VertexId   a = mesh_.triangles[s], b = mesh_.triangles[next_triangle_slot(s)];
      const TriangleId u        = mesh_.neighbors[s];
      Index            boundary = invalid_index;
      // Boundary edges by key; only where the edge can be one (a constrained_edge flag
      // may be missing where an input segment runs inside a region).
      if (u == invalid_index || mesh_.constrained_edge[s] || !c_.constraints_known ||
          ((mesh_.vertex_flags[a] & vertex_boundary) && (mesh_.vertex_flags[b] & vertex_boundary)))
        if (const auto it = boundary_of_.find(edge_key(a, b)); it != boundary_of_.end())
          boundary = it->second;
      const VertexId m = new_mid(a, b, boundary);
      slot_mid_[s]     = m;
      if (u != invalid_index)
        slot_mid_[twin_slot(mesh_, u, a, b)] = m;
      return m;
    }

    VertexId Splitter::mid_of_spoke(VertexId a, VertexId b)
    {
      const auto [it, inserted] = spoke_mid_.emplace(edge_key(a, b), invalid_index);
      if (inserted)
        it->second = new_mid(a, b, invalid_index);
      return it->second;
    }

    VertexId Splitter::centre(const VertexId *v, std::size_t n)
    {
      Point p[4];
      for (std::size_t k = 0; k < n; ++k)
        p[k] = mesh_.points[v[k]];
      const VertexId g = static_cast<VertexId>(mesh_.points.size());
      mesh_.points.push_back(polygon_area_centroid(p, n).centroid); // eq. (11)
      mesh_.vertex_flags.push_back(0);
      if (c_.has_curves)
        mesh_.vertex_curve.push_back(invalid_index);
      return g;
    }

    void Splitter::note_centre(VertexId g, Index first_quad, const VertexId *v, const VertexId *m, int n)
    {
      if (!c_.has_curves || !c_.options.curve_midpoint ||
          std::none_of(m, m + n, [&](VertexId x) { return mesh_.vertex_curve[x] != invalid_index; }))
        return;
      Centre centre{g, first_quad, n, {}};
      for (int k = 0; k < n; ++k)
        centre.ring[2 * k] = v[k], centre.ring[2 * k + 1] = m[k];
      centres_.push_back(centre);
    }

    void Splitter::add_quad(VertexId a, VertexId b, VertexId c, VertexId d, int region)
    {
      c_.new_quads.push_back(a), c_.new_quads.push_back(b), c_.new_quads.push_back(c),
          c_.new_quads.push_back(d);
      c_.new_quad_region.push_back(region);
    }

    void Splitter::add_triangle(VertexId a, VertexId b, VertexId c, int region)
    {
      c_.new_triangles.push_back(a), c_.new_triangles.push_back(b), c_.new_triangles.push_back(c);
      c_.new_triangle_region.push_back(region);
    }

    bool Splitter::is_near(const VertexId *v, int n) const
    {
      if (!c_.presmooth)
        return false;
      for (int k = 0; k < n; ++k)
        if (c_.near[v[k]])
          return true;
      return false;
    }

    // A pair (a, d, b, c) from t = (a, b, c) sharing slot j = 3t + k with u = (b, a, d)
    // at slot s: a → d, d → b are u's, b → c, c → a t's. A patch quad (v_k, apex, v_k+1,
    // g) from its outer triangle's slot s: two of its edges, then two spokes.
    void Splitter::quad_edge_slots(std::size_t q, Index slots[4]) const
    {
      if (q < c_.report.n_merged)
        {
          const Index j = merged_slots_[q];
          const Index s = twin_slot(mesh_, mesh_.neighbors[j], mesh_.triangles[j],
                                    mesh_.triangles[next_triangle_slot(j)]);
          slots[0] = next_triangle_slot(s), slots[1] = previous_triangle_slot(s);
          slots[2] = next_triangle_slot(j), slots[3] = previous_triangle_slot(j);
        }
      else
        {
          const Index s = merged_slots_[q];
          slots[0] = next_triangle_slot(s), slots[1] = previous_triangle_slot(s);
          slots[2] = slots[3] = invalid_index;
        }
    }

    void Splitter::split_quads()
    {
      merged_.swap(c_.new_quads);
      merged_region_.swap(c_.new_quad_region);
      merged_slots_.swap(c_.quad_slots);
      // At most four quads from each quad and three from each triangle left over
      // (reserved once: growing millions of quads by doubling would copy them twice).
      std::size_t n_left = 0;
      for (TriangleId t = 0; t < c_.n_t; ++t)
        n_left += !c_.used[t] && c_.kind[t] == ElementKind::quads;
      detail::reserve_huge(c_.new_quads, 4 * (merged_.size() + 3 * n_left));
      detail::reserve_huge(c_.new_quad_region, merged_.size() + 3 * n_left);
      for (std::size_t q = 0; q < merged_region_.size(); ++q)
        {
          const VertexId   *v      = &merged_[4 * q];
          const ElementKind kind_q = c_.options.kind_of(merged_region_[q]);
          if (is_near(v, 4))
            for (Index k = 0, first = static_cast<Index>(c_.new_quad_region.size()),
                       n = kind_q == ElementKind::quads ? 4 : 1;
                 k < n; ++k)
              c_.region_quads.push_back(first + k);
          if (kind_q != ElementKind::quads)
            {
              add_quad(v[0], v[1], v[2], v[3], merged_region_[q]);
              continue;
            }
          Index slots[4];
          quad_edge_slots(q, slots);
          VertexId m[4];
          for (int k = 0; k < 4; ++k)
            m[k] = slots[k] != invalid_index ? mid_of_slot(slots[k]) : mid_of_spoke(v[k], v[(k + 1) % 4]);
          const VertexId g = centre(v, 4);
          note_centre(g, static_cast<Index>(c_.new_quad_region.size()), v, m, 4);
          for (int k = 0; k < 4; ++k)
            add_quad(v[k], m[k], g, m[(k + 3) % 4], merged_region_[q]);
          ++c_.report.n_split_quads;
        }
    }

    void Splitter::list_near_triangle(TriangleId t, int n_split)
    {
      // What t becomes: quads (three) or triangles (one to four).
      const bool  quads = c_.kind[t] == ElementKind::quads;
      const Index q0    = static_cast<Index>(c_.new_quad_region.size()),
                  t0    = static_cast<Index>(c_.new_triangle_region.size());
      for (Index k = 0; k < (quads ? 3u : 0u); ++k)
        c_.region_quads.push_back(q0 + k);
      for (Index k = 0, n = quads ? 0u : (n_split == 3 ? 4u : 1u + n_split); k < n; ++k)
        c_.region_triangles.push_back(t0 + k);
    }

    void Splitter::triangle_into_quads(TriangleId t)
    {
      const VertexId *v = &mesh_.triangles[3 * t];
      VertexId        m[3];
      for (Index k = 0; k < 3; ++k)
        m[k] = mid_of_slot(3 * t + k);
      const VertexId g = centre(v, 3);
      note_centre(g, static_cast<Index>(c_.new_quad_region.size()), v, m, 3);
      for (Index k = 0; k < 3; ++k)
        add_quad(v[k], m[k], g, m[(k + 2) % 3], mesh_.triangle_region[t]);
      ++c_.report.n_split_triangles;
    }

    void Splitter::bisect_triangle(TriangleId t, int n_split)
    {
      const VertexId *v      = &mesh_.triangles[3 * t];
      const int       region = mesh_.triangle_region[t];
      const auto     &split  = c_.split;
      if (n_split == 3)
        {
          VertexId m[3];
          for (Index k = 0; k < 3; ++k)
            m[k] = mid_of_slot(3 * t + k);
          for (Index k = 0; k < 3; ++k)
            add_triangle(v[k], m[k], m[(k + 2) % 3], region);
          add_triangle(m[0], m[1], m[2], region);
        }
      else if (n_split == 1)
        {
          Index i = 3 * t;
          while (!split[i])
            ++i;
          const VertexId a = mesh_.triangles[i], b = mesh_.triangles[next_triangle_slot(i)],
                         c = mesh_.triangles[previous_triangle_slot(i)], m = mid_of_slot(i);
          add_triangle(a, m, c, region);
          add_triangle(m, b, c, region);
        }
      else
        {
          // Two split edges: the unsplit one is (c, a); edges (a, b) → m1 and (b, c) →
          // m2. Triangle (m1, b, m2) and the trapezoid (a, m1, m2, c) cut by the
          // diagonal that keeps the larger smallest angle.
          Index i = 3 * t;
          while (split[i])
            ++i;
          const Index    i_ab = next_triangle_slot(i), i_bc = previous_triangle_slot(i);
          const VertexId c = mesh_.triangles[i], a = mesh_.triangles[i_ab], b = mesh_.triangles[i_bc];
          const VertexId m1 = mid_of_slot(i_ab), m2 = mid_of_slot(i_bc);
          add_triangle(m1, b, m2, region);
          const Point pa = mesh_.points[a], p1 = mesh_.points[m1], p2 = mesh_.points[m2],
                      pc  = mesh_.points[c];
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
        }
      ++c_.report.n_bisected;
    }

    void Splitter::split_triangles()
    {
      const auto &split = c_.split;
      for (TriangleId t = 0; t < c_.n_t; ++t)
        {
          if (c_.used[t])
            continue;
          const int n_split = split[3 * t] + split[3 * t + 1] + split[3 * t + 2];
          if (is_near(&mesh_.triangles[3 * t], 3))
            list_near_triangle(t, n_split);
          if (c_.kind[t] == ElementKind::quads)
            triangle_into_quads(t);
          else if (n_split == 0)
            add_triangle(mesh_.triangles[3 * t], mesh_.triangles[3 * t + 1], mesh_.triangles[3 * t + 2],
                         mesh_.triangle_region[t]);
          else
            bisect_triangle(t, n_split);
        }
    }

    // Where a curve bends strongly over one element (a small hole's arc as one edge:
    // its midpoint 0.29 r into the element for a quarter circle, r/2 for a third), the
    // midpoint on the curve can reach the element's centroid. The centre then goes to
    // the centroid of the element's corners and midpoints, away from the curve, if that
    // makes its quads convex.
    void Splitter::move_centres()
    {
      auto convex = [&](Index q) {
        const VertexId *v = &c_.new_quads[4 * q];
        for (int k = 0; k < 4; ++k)
          if (orient2d(mesh_.points[v[(k + 3) % 4]], mesh_.points[v[k]], mesh_.points[v[(k + 1) % 4]]) <= 0)
            return false;
        return true;
      };
      auto all_convex = [&](const Centre &c) {
        for (Index q = c.first_quad; q < c.first_quad + static_cast<Index>(c.n); ++q)
          if (!convex(q))
            return false;
        return true;
      };
      for (const Centre &c : centres_)
        {
          if (all_convex(c))
            continue;
          Point ring[8];
          for (int k = 0; k < 2 * c.n; ++k)
            ring[k] = mesh_.points[c.ring[k]];
          const Point before = mesh_.points[c.g];
          mesh_.points[c.g]  = polygon_area_centroid(ring, static_cast<std::size_t>(2 * c.n)).centroid;
          if (!all_convex(c))
            mesh_.points[c.g] = before;
        }
    }

    // A midpoint halfway along a curve may still lie outside its element where the
    // element's angle at an end of the edge is smaller than the curve's turn there (the
    // chord to the halfway point leaves the edge at a quarter of the arc's angle). Any
    // point of the curve between the edge's ends will do for a corner node: the
    // midpoint is tried at 3/8, 5/8, 1/4, 3/4, 1/8 and 7/8 of the way (halving with
    // curve_midpoint), the first that makes every element at it convex kept.
    void Splitter::slide_midpoints()
    {
      std::unordered_map<VertexId, std::vector<std::pair<int, Index>>> elements; // (corners, element)
      for (const Curved &c : curved_)
        elements.emplace(c.m, std::vector<std::pair<int, Index>>{});
      const auto &quads = c_.new_quads, &triangles = c_.new_triangles;
      for (Index q = 0; q < quads.size() / 4; ++q)
        for (int k = 0; k < 4; ++k)
          if (const auto it = elements.find(quads[4 * q + k]); it != elements.end())
            it->second.push_back({4, q});
      for (Index t = 0; t < triangles.size() / 3; ++t)
        for (int k = 0; k < 3; ++k)
          if (const auto it = elements.find(triangles[3 * t + k]); it != elements.end())
            it->second.push_back({3, t});
      auto convex = [&](const std::vector<std::pair<int, Index>> &list) {
        for (const auto &[n, e] : list)
          {
            const VertexId *v = n == 4 ? &quads[4 * e] : &triangles[3 * e];
            for (int k = 0; k < n; ++k)
              if (orient2d(mesh_.points[v[(k + n - 1) % n]], mesh_.points[v[k]],
                           mesh_.points[v[(k + 1) % n]]) <= 0)
                return false;
          }
        return true;
      };
      for (const Curved &c : curved_)
        {
          const auto &list = elements[c.m];
          if (convex(list))
            continue;
          const auto  mid = [&](Point p, Point q) { return c_.options.curve_midpoint(c.curve, p, q); };
          const Point pa = mesh_.points[c.a], pb = mesh_.points[c.b], half = mesh_.points[c.m];
          const Point quarter = mid(pa, half), three_quarters = mid(half, pb);
          const Point candidates[] = {mid(quarter, half), mid(half, three_quarters), quarter,
                                      three_quarters,     mid(pa, quarter),          mid(three_quarters, pb)};
          bool        found        = false;
          for (const Point &p : candidates)
            {
              mesh_.points[c.m] = p;
              if ((found = convex(list)))
                break;
            }
          if (!found)
            mesh_.points[c.m] = half;
        }
    }

    // A midpoint on a curve that still makes a quad non-convex (or a bisected triangle
    // inverted) goes back to its chord midpoint, where the split is convex. Rounds,
    // since a quad may hold two of them.
    void Splitter::restore_chords()
    {
      if (curved_.empty())
        return;
      move_centres();
      slide_midpoints();
      std::unordered_map<VertexId, Point> chord;
      for (const Curved &c : curved_)
        chord.emplace(c.m, c.chord);
      auto convex = [&](const VertexId *v, int n) {
        for (int k = 0; k < n; ++k)
          if (orient2d(mesh_.points[v[(k + n - 1) % n]], mesh_.points[v[k]], mesh_.points[v[(k + 1) % n]]) <=
              0)
            return false;
        return true;
      };
      auto on_chord = [&](VertexId v) { return chord.count(v) > 0; };
      for (bool changed = true; changed;)
        {
          changed      = false;
          auto restore = [&](const VertexId *v, int n) {
            if (convex(v, n))
              return;
            for (int k = 0; k < n; ++k)
              if (const auto it = chord.find(v[k]); it != chord.end() && !(mesh_.points[v[k]] == it->second))
                {
                  mesh_.points[v[k]] = it->second;
                  changed            = true;
                }
          };
          const auto &quads = c_.new_quads, &triangles = c_.new_triangles;
          for (std::size_t q = 0; q < quads.size() / 4; ++q)
            if (std::any_of(&quads[4 * q], &quads[4 * q] + 4, on_chord))
              restore(&quads[4 * q], 4);
          for (std::size_t t = 0; t < triangles.size() / 3; ++t)
            if (std::any_of(&triangles[3 * t], &triangles[3 * t] + 3, on_chord))
              restore(&triangles[3 * t], 3);
        }
    }

    void Splitter::split_boundary_edges()
    {
      std::vector<BoundaryEdge> edges;
      edges.reserve(mesh_.boundary_edges.size() * 2);
      for (Index i = 0; i < mesh_.boundary_edges.size(); ++i)
        {
          const BoundaryEdge &e = mesh_.boundary_edges[i];
          VertexId            m = boundary_mid_[i];
          if (m == invalid_index) // an edge listed twice has its midpoint at the first
            if (const auto it = boundary_of_.find(edge_key(e.a, e.b)); it != boundary_of_.end())
              m = boundary_mid_[it->second];
          if (m == invalid_index)
            {
              edges.push_back(e);
              continue;
            }
          edges.push_back(BoundaryEdge{e.a, m, e.segment, e.marker});
          edges.push_back(BoundaryEdge{m, e.b, e.segment, e.marker});
        }
      mesh_.boundary_edges.swap(edges);
    }
  } // namespace

  // The nodes of the merged mesh around which the split makes something anew: the
  // corners of a triangle left over (three quads) or bisected, of a quad with a corner
  // outside resmooth_angle_deviation_deg, nodes on curves (their midpoints go on the
  // curve). The elements made from a merged element with such a corner, and only they,
  // are smoothed again after the split.
  void QuadConversion::mark_near_nodes()
  {
    if (!presmooth)
      return;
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

  void QuadConversion::keep_triangles()
  {
    for (TriangleId t = 0; t < n_t; ++t)
      if (!used[t])
        {
          new_triangles.insert(new_triangles.end(), &mesh.triangles[3 * t], &mesh.triangles[3 * t] + 3);
          new_triangle_region.push_back(mesh.triangle_region[t]);
        }
  }

  void QuadConversion::split_elements()
  {
    Splitter splitter(*this);
    splitter.split_quads();
    splitter.split_triangles();
    splitter.restore_chords();
    splitter.split_boundary_edges();
  }
} // namespace afd::detail
