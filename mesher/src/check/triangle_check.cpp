// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The checker's checks on a triangle mesh (check_triangles, see check_support.h): one
// phase per invariant, run in order by TriangleCheck::run on state they share (the
// mesh, its sorted half-edges, the report). The approach is described at the top of
// mesh_check.cpp.
#include "check/check_support.h"

#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace afd
{
  namespace
  {
    using check_detail::curve_scale;
    using check_detail::Report;

    enum Category
    {
      c_arrays,
      c_index,
      c_orientation,
      c_duplicate,
      c_edge,
      c_neighbor,
      c_hanging,
      c_input_point,
      c_segment,
      c_boundary,
      c_region,
      c_area,
      c_euler,
      c_curve,
    };
    const std::vector<std::string> category_names = {
        "array size", "vertex index", "orientation", "duplicate vertex", "edge",
        "neighbour",  "hanging node", "input point", "input segment",    "mesh boundary",
        "region",     "area",         "Euler",       "curved segment"};

    struct HalfEdge
    {
      VertexId lo, hi;
      Index    slot; ///< 3t + k: edge (v_k, v_{k+1}) of triangle t
    };

    Index find_root(std::vector<Index> &parent, Index v)
    {
      while (parent[v] != v)
        {
          parent[v] = parent[parent[v]];
          v         = parent[v];
        }
      return v;
    }

    void unite(std::vector<Index> &parent, Index a, Index b)
    {
      a = find_root(parent, a);
      b = find_root(parent, b);
      if (a != b)
        parent[std::max(a, b)] = std::min(a, b);
    }

    using Side = LoopSide;
    Side point_in_loop(const Domain &d, const Loop &loop, Point p)
    {
      return locate_in_loop(d, loop, p);
    }

    /// True when p is inside or on the triangle t (counter-clockwise assumed).
    bool triangle_contains(const Mesh &m, TriangleId t, Point p)
    {
      const Point a = m.vertex(t, 0), b = m.vertex(t, 1), c = m.vertex(t, 2);
      return orient2d(a, b, p) >= 0 && orient2d(b, c, p) >= 0 && orient2d(c, a, p) >= 0;
    }

    /// For each point, a triangle that holds it (inside or on), or invalid_index: the
    /// points sorted by x, each triangle tests those in its bounding box. For the few
    /// points a mesh may leave out (in holes, outside a bare PSLG).
    std::vector<TriangleId> holders(const Mesh &m, const std::vector<Point> &points)
    {
      std::vector<TriangleId>  out(points.size(), invalid_index);
      std::vector<std::size_t> order(points.size());
      for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
      std::sort(order.begin(), order.end(),
                [&](std::size_t i, std::size_t j) { return points[i].x < points[j].x; });
      for (TriangleId t = 0; t < m.n_triangles() && !points.empty(); ++t)
        {
          const Point  a = m.vertex(t, 0), b = m.vertex(t, 1), c = m.vertex(t, 2);
          const double x0 = std::min({a.x, b.x, c.x}), x1 = std::max({a.x, b.x, c.x});
          const double y0 = std::min({a.y, b.y, c.y}), y1 = std::max({a.y, b.y, c.y});
          auto         it = std::lower_bound(order.begin(), order.end(), x0,
                                             [&](std::size_t i, double x) { return points[i].x < x; });
          for (; it != order.end() && points[*it].x <= x1; ++it)
            if (out[*it] == invalid_index && points[*it].y >= y0 && points[*it].y <= y1 &&
                triangle_contains(m, t, points[*it]))
              out[*it] = t;
        }
      return out;
    }

    /// The triangle's centroid, for classification against the loops.
    Point centroid(const Mesh &m, TriangleId t)
    {
      return (1.0 / 3.0) * (m.vertex(t, 0) + m.vertex(t, 1) + m.vertex(t, 2));
    }
    /// Nodes placed along a segment at a + t (b − a) are on it only up to rounding: a
    /// few units in the last place of the coordinates. Accept that, nothing more.
    /// Distance to the line by eq. (A2b), and the projection within [a, b].
    bool near_segment(Point a, Point b, Point p, double relative_tolerance)
    {
      if (on_segment(a, b, p))
        return true;
      const Point  ab  = b - a;
      const double len = norm(ab);
      if (len == 0.0)
        return false;
      const double scale = std::max({std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y), len});
      const double tol   = relative_tolerance * scale;
      const double t     = dot(p - a, ab) / (len * len);
      const double off   = std::abs(cross(ab, p - a)) / len;
      return off <= tol && t * len >= -tol && (t - 1.0) * len <= tol;
    }

    /// For each loop with a curved segment, its polygon with every curved segment
    /// replaced by the mesh's chain of vertices along it (by a fine polyline of the curve
    /// where the chain is broken, which is reported elsewhere); empty for straight loops.
    std::vector<std::vector<Point>>
    chord_polygons(const Domain &domain, const std::vector<std::vector<VertexId>> &chain, const Mesh &mesh)
    {
      std::vector<std::vector<Point>> out(domain.loops.size());
      if (domain.curves.empty())
        return out;
      std::map<std::pair<VertexId, VertexId>, SegmentId> segment_of;
      for (SegmentId sg = 0; sg < domain.segments.size(); ++sg)
        {
          const Segment &x = domain.segments[sg];
          segment_of.emplace(std::make_pair(std::min(x.a, x.b), std::max(x.a, x.b)), sg);
        }
      const double fine = 1e-6 * std::max(domain.bounding_box().diagonal(), 1e-300);
      for (std::size_t l = 0; l < domain.loops.size(); ++l)
        {
          const auto        &v = domain.loops[l].vertices;
          std::vector<Point> polygon;
          bool               curved = false;
          for (std::size_t i = 0; i < v.size(); ++i)
            {
              const VertexId a = v[i], b = v[(i + 1) % v.size()];
              polygon.push_back(domain.points[a]);
              const auto it = segment_of.find({std::min(a, b), std::max(a, b)});
              if (it == segment_of.end() || domain.segments[it->second].curve >= domain.curves.size())
                continue;
              curved                     = true;
              const bool         forward = domain.segments[it->second].a == a;
              std::vector<Point> inner;
              if (chain[it->second].size() >= 2)
                for (std::size_t k = 1; k + 1 < chain[it->second].size(); ++k)
                  inner.push_back(mesh.points[chain[it->second][k]]);
              else
                {
                  inner = domain.curves[domain.segments[it->second].curve].polyline(fine);
                  inner.erase(inner.begin());
                  inner.pop_back();
                }
              if (!forward)
                std::reverse(inner.begin(), inner.end());
              polygon.insert(polygon.end(), inner.begin(), inner.end());
            }
          if (curved)
            out[l] = std::move(polygon);
        }
      return out;
    }

    /// Sorted (segment, a, b) so each segment's edges are a range, searched by `a`.
    struct Piece
    {
      SegmentId segment;
      VertexId  a, b;
      int       marker;
    };

    /// One run of the checks on a triangle mesh: the state the phases share, and one
    /// member function per phase, in the order run() calls them.
    class TriangleCheck : private check_detail::CheckState
    {
    public:
      TriangleCheck(const Mesh &mesh, const Domain &domain, const MeshCheckOptions &options)
          : CheckState(mesh, domain, options)
          , n_v_(mesh.n_vertices())
          , curved_chain_(domain.segments.size())
      {
      }

      /// Every phase in turn; stops early where later phases could not read the arrays.
      std::vector<std::string> run()
      {
        if (!check_array_sizes())
          return std::move(problems_);
        if (!check_vertex_indices())
          {
            report_.finish(category_names);
            return std::move(problems_); // the geometric checks below would read out of range
          }
        check_orientation();
        check_duplicate_vertices();
        check_edges_and_neighbours();
        check_hanging_nodes();
        check_input_points();
        collect_boundary_edges();
        check_boundary_edges_are_mesh_edges();
        check_segment_chains();
        check_edgeless_segments();
        check_constrained_flags();
        check_mesh_boundary();
        find_parts();
        check_part_regions();
        check_parts_against_loops();
        check_seeds();
        check_area();
        check_euler_characteristic();
        report_.finish(category_names);
        return std::move(problems_);
      }

    private:
      /// Array sizes: without them nothing else can be read. False when the triangle
      /// array itself is not a whole number of triangles.
      bool check_array_sizes()
      {
        if (mesh_.triangles.size() % 3 != 0)
          {
            problems_.push_back("triangles has " + std::to_string(mesh_.triangles.size()) +
                                " entries, not a multiple of 3");
            return false;
          }
        n_t_            = mesh_.n_triangles();
        auto size_check = [&](const char *name, std::size_t have, std::size_t want) {
          if (have != want)
            report_.add(c_arrays, [&] {
              return std::string(name) + " has " + std::to_string(have) + " entries, expected " +
                     std::to_string(want);
            });
        };
        size_check("neighbors", mesh_.neighbors.size(), 3 * n_t_);
        size_check("constrained_edge", mesh_.constrained_edge.size(), 3 * n_t_);
        size_check("triangle_region", mesh_.triangle_region.size(), n_t_);
        size_check("vertex_flags", mesh_.vertex_flags.size(), n_v_);
        size_check("input_vertex", mesh_.input_vertex.size(), domain_.points.size());
        if (n_t_ == 0)
          problems_.push_back("the mesh has no triangles");
        return true;
      }

      /// Vertex indices in range; false when one is not.
      bool check_vertex_indices()
      {
        bool indices_ok = true;
        for (TriangleId t = 0; t < n_t_; ++t)
          for (int k = 0; k < 3; ++k)
            if (mesh_.triangles[3 * t + k] >= n_v_)
              {
                indices_ok = false;
                report_.add(c_index, [&] {
                  return "triangle " + std::to_string(t) + " refers to vertex " +
                         std::to_string(mesh_.triangles[3 * t + k]) + ", but the mesh has " +
                         std::to_string(n_v_) + " vertices";
                });
              }
        return indices_ok;
      }

      /// Orientation (exact): every triangle counter-clockwise with a positive area.
      void check_orientation()
      {
        for (TriangleId t = 0; t < n_t_; ++t)
          {
            const int o = orient2d(mesh_.vertex(t, 0), mesh_.vertex(t, 1), mesh_.vertex(t, 2));
            if (o <= 0)
              report_.add(c_orientation, [&] {
                return "triangle " + std::to_string(t) + " (" + std::to_string(mesh_.triangles[3 * t]) +
                       ", " + std::to_string(mesh_.triangles[3 * t + 1]) + ", " +
                       std::to_string(mesh_.triangles[3 * t + 2]) + ") at " +
                       format_point(centroid(mesh_, t)) + " is " +
                       (o < 0 ? "clockwise" : "degenerate (zero area)");
              });
          }
      }

      /// No two vertices at the same place.
      void check_duplicate_vertices()
      {
        {
          std::vector<VertexId> order(n_v_);
          std::iota(order.begin(), order.end(), VertexId(0));
          std::sort(order.begin(), order.end(), [&](VertexId a, VertexId b) {
            const Point p = mesh_.points[a], q = mesh_.points[b];
            return p.x != q.x ? p.x < q.x : p.y < q.y;
          });
          for (std::size_t i = 1; i < n_v_; ++i)
            if (mesh_.points[order[i]] == mesh_.points[order[i - 1]])
              report_.add(c_duplicate, [&] {
                return "vertices " + std::to_string(std::min(order[i], order[i - 1])) + " and " +
                       std::to_string(std::max(order[i], order[i - 1])) + " are both at " +
                       format_point(mesh_.points[order[i]]);
              });
        }
      }

      /// Edges: conformity (at most two triangles, in opposite directions) and the
      /// neighbours the triangles imply against Mesh::neighbors.
      void check_edges_and_neighbours()
      {
        edges_.resize(3 * n_t_);
        for (Index i = 0; i < 3 * n_t_; ++i)
          {
            const VertexId a = mesh_.triangles[i], b = mesh_.triangles[next_triangle_slot(i)];
            edges_[i] = {std::min(a, b), std::max(a, b), i};
          }
        std::sort(edges_.begin(), edges_.end(), [](const HalfEdge &x, const HalfEdge &y) {
          return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.slot < y.slot;
        });
        twin_.assign(3 * n_t_, invalid_index);
        for (std::size_t i = 0; i < edges_.size();)
          {
            std::size_t j = i + 1;
            while (j < edges_.size() && edges_[j].lo == edges_[i].lo && edges_[j].hi == edges_[i].hi)
              ++j;
            unique_edges_.push_back(edges_[i].slot);
            const std::size_t n_use = j - i;
            if (n_use == 1)
              mesh_boundary_.push_back(edges_[i].slot);
            else if (n_use == 2)
              {
                const Index s = edges_[i].slot, r = edges_[i + 1].slot;
                if (mesh_.triangles[s] == mesh_.triangles[r])
                  {
                    manifold_ = false;
                    report_.add(c_edge, [&] {
                      return "edge (" + std::to_string(edges_[i].lo) + ", " + std::to_string(edges_[i].hi) +
                             ") is used by triangles " + std::to_string(s / 3) + " and " +
                             std::to_string(r / 3) +
                             " in the same direction (they overlap or one is flipped)";
                    });
                  }
                else
                  {
                    twin_[s] = r / 3;
                    twin_[r] = s / 3;
                  }
              }
            else
              {
                manifold_ = false;
                report_.add(c_edge, [&] {
                  return "edge (" + std::to_string(edges_[i].lo) + ", " + std::to_string(edges_[i].hi) +
                         ") is used by " + std::to_string(n_use) + " triangles (at most 2 allowed)";
                });
              }
            i = j;
          }
        if (mesh_.neighbors.size() == 3 * n_t_)
          for (Index i = 0; i < 3 * n_t_; ++i)
            if (mesh_.neighbors[i] != twin_[i])
              report_.add(c_neighbor, [&] {
                auto name = [](TriangleId t) {
                  return t == invalid_index ? std::string("none") : std::to_string(t);
                };
                return "neighbors[" + std::to_string(i) + "] (triangle " + std::to_string(i / 3) + ", edge " +
                       std::to_string(i % 3) + ") is " + name(mesh_.neighbors[i]) + ", the triangles say " +
                       name(twin_[i]);
              });
      }

      /// Hanging nodes: an element corner inside an edge.
      void check_hanging_nodes()
      {
        if (n_t_ > 0)
          {
            // Only element corners can hang: midside nodes of 6-node triangles lie inside
            // their edge by construction (checked in check_midside_nodes).
            std::vector<std::uint8_t> corner(n_v_, 0);
            for (VertexId v : mesh_.triangles)
              corner[v] = 1;
            BoundingBox box;
            double      total = 0.0;
            for (const Point &p : mesh_.points)
              box.add(p);
            for (Index s : unique_edges_)
              total += distance(mesh_.points[mesh_.triangles[s]],
                                mesh_.points[mesh_.triangles[next_triangle_slot(s)]]);
            // Grid of vertices, cells of the mean edge length, at most ~2 cells per vertex.
            double cell = std::max(total / unique_edges_.size(), 1e-300);
            while ((box.width() / cell + 1.0) * (box.height() / cell + 1.0) > 2.0 * n_v_ + 16.0)
              cell *= 2.0;
            const long nx = static_cast<long>(box.width() / cell) + 1,
                       ny = static_cast<long>(box.height() / cell) + 1;
            auto cx       = [&](double x) {
              return std::clamp(static_cast<long>(std::floor((x - box.lo.x) / cell)), 0L, nx - 1);
            };
            auto cy = [&](double y) {
              return std::clamp(static_cast<long>(std::floor((y - box.lo.y) / cell)), 0L, ny - 1);
            };
            std::vector<Index> start(static_cast<std::size_t>(nx * ny) + 1, 0), items(n_v_);
            for (const Point &p : mesh_.points)
              ++start[cy(p.y) * nx + cx(p.x) + 1];
            for (std::size_t c = 0; c + 1 < start.size(); ++c)
              start[c + 1] += start[c];
            std::vector<Index> fill(start.begin(), start.end() - 1);
            for (VertexId v = 0; v < n_v_; ++v)
              items[fill[cy(mesh_.points[v].y) * nx + cx(mesh_.points[v].x)]++] = v;
            for (Index s : unique_edges_)
              {
                const VertexId a = mesh_.triangles[s], b = mesh_.triangles[next_triangle_slot(s)];
                const Point    p = mesh_.points[a], q = mesh_.points[b];
                // Bounding-box cells widened by one: a point exactly on a cell border.
                const long x0 = std::max(0L, cx(std::min(p.x, q.x)) - 1),
                           x1 = std::min(nx - 1, cx(std::max(p.x, q.x)) + 1);
                const long y0 = std::max(0L, cy(std::min(p.y, q.y)) - 1),
                           y1 = std::min(ny - 1, cy(std::max(p.y, q.y)) + 1);
                for (long y = y0; y <= y1; ++y)
                  for (long x = x0; x <= x1; ++x)
                    for (Index i = start[y * nx + x]; i < start[y * nx + x + 1]; ++i)
                      {
                        const VertexId v = items[i];
                        if (v == a || v == b || !corner[v] || mesh_.points[v] == p || mesh_.points[v] == q)
                          continue;
                        if (on_segment(p, q, mesh_.points[v]))
                          report_.add(c_hanging, [&] {
                            return "vertex " + std::to_string(v) + " at " + format_point(mesh_.points[v]) +
                                   " lies inside edge (" + std::to_string(a) + ", " + std::to_string(b) +
                                   ") of triangle " + std::to_string(s / 3) + " (hanging node)";
                          });
                      }
              }
          }
      }

      /// Input points: each is a mesh vertex at the same place, or, where the domain
      /// may leave it out, held by no triangle.
      void check_input_points()
      {
        if (inputs_ok() && may_be_left_out())
          {
            std::vector<Point>       left_out;
            std::vector<std::size_t> which;
            for (std::size_t i = 0; i < domain_.points.size(); ++i)
              if (mesh_.input_vertex[i] == invalid_index)
                left_out.push_back(domain_.points[i]), which.push_back(i);
            const std::vector<TriangleId> held = holders(mesh_, left_out);
            for (std::size_t k = 0; k < held.size(); ++k)
              if (held[k] != invalid_index)
                report_.add(c_input_point, [&] {
                  return "input point " + std::to_string(which[k]) + " at " + format_point(left_out[k]) +
                         " has no mesh vertex, but triangle " + std::to_string(held[k]) + " holds it";
                });
          }
        if (inputs_ok())
          for (std::size_t i = 0; i < domain_.points.size(); ++i)
            {
              const VertexId v = mesh_.input_vertex[i];
              if (v == invalid_index && may_be_left_out())
                continue;
              if (v >= n_v_)
                report_.add(c_input_point, [&] {
                  return "input point " + std::to_string(i) + " at " + format_point(domain_.points[i]) +
                         " has no mesh vertex";
                });
              else if (mesh_.points[v] != domain_.points[i])
                report_.add(c_input_point, [&] {
                  return "input point " + std::to_string(i) + " at " + format_point(domain_.points[i]) +
                         " is mesh vertex " + std::to_string(v) + " at " + format_point(mesh_.points[v]) +
                         " (moved)";
                });
            }
      }

      /// The boundary edges: in range, on their segment (or its curve), with its
      /// marker; gathered into pieces_ and constrained_.
      void collect_boundary_edges()
      {
        pieces_.reserve(mesh_.boundary_edges.size());
        for (std::size_t e = 0; e < mesh_.boundary_edges.size(); ++e)
          {
            const BoundaryEdge &be = mesh_.boundary_edges[e];
            if (be.segment >= domain_.segments.size() || be.a >= n_v_ || be.b >= n_v_)
              {
                report_.add(c_segment, [&] {
                  return "boundary_edges[" + std::to_string(e) + "] refers to segment " +
                         std::to_string(be.segment) + " / vertices " + std::to_string(be.a) + ", " +
                         std::to_string(be.b) + " out of range";
                });
                continue;
              }
            const Segment &seg = domain_.segments[be.segment];
            if (be.marker != seg.marker)
              report_.add(c_segment, [&] {
                return "boundary_edges[" + std::to_string(e) + "] on segment " + std::to_string(be.segment) +
                       " has marker " + std::to_string(be.marker) + ", the segment has " +
                       std::to_string(seg.marker);
              });
            const Point sa = domain_.points[seg.a], sb = domain_.points[seg.b];
            if (seg.curve != invalid_index)
              {
                if (seg.curve >= domain_.curves.size())
                  report_.add(c_curve, [&] {
                    return "segment " + std::to_string(be.segment) + " refers to curve " +
                           std::to_string(seg.curve) + " of " + std::to_string(domain_.curves.size());
                  });
                else
                  for (VertexId v : {be.a, be.b})
                    {
                      // eqs. (3)–(4) march the boundary nodes along the true curve.
                      const Curve &c = domain_.curves[seg.curve];
                      const double d = c.distance_to(mesh_.points[v]);
                      if (!(d <= curve_scale(domain_, be.segment) * options_.curve_tolerance))
                        report_.add(c_curve, [&] {
                          std::ostringstream out;
                          out.precision(3);
                          out << "vertex " << v << " at " << format_point(mesh_.points[v])
                              << " of boundary_edges[" << e << "] is " << d
                              << " away from the curve of segment " << be.segment;
                          return out.str();
                        });
                    }
              }
            else if (!near_segment(sa, sb, mesh_.points[be.a], options_.collinear_tolerance) ||
                     !near_segment(sa, sb, mesh_.points[be.b], options_.collinear_tolerance))
              report_.add(c_segment, [&] {
                return "boundary_edges[" + std::to_string(e) + "] (" + format_point(mesh_.points[be.a]) +
                       " to " + format_point(mesh_.points[be.b]) + ") is not on segment " +
                       std::to_string(be.segment) + " (" + format_point(sa) + " to " + format_point(sb) + ")";
              });
            pieces_.push_back({be.segment, be.a, be.b, be.marker});
            constrained_.push_back({std::min(be.a, be.b), std::max(be.a, be.b)});
          }
        std::sort(pieces_.begin(), pieces_.end(), [](const Piece &x, const Piece &y) {
          return x.segment != y.segment ? x.segment < y.segment : x.a < y.a;
        });
        std::sort(constrained_.begin(), constrained_.end());
      }

      /// Every boundary edge must be a mesh edge.
      void check_boundary_edges_are_mesh_edges()
      {
        for (const Piece &p : pieces_)
          {
            const auto it = first_half_edge(p.a, p.b);
            if (it == edges_.end() || it->lo != std::min(p.a, p.b) || it->hi != std::max(p.a, p.b))
              report_.add(c_segment, [&] {
                return "boundary edge (" + std::to_string(p.a) + ", " + std::to_string(p.b) +
                       ") of segment " + std::to_string(p.segment) + " is not an edge of any triangle";
              });
          }
      }

      /// Input segments as chains of boundary edges from their first to their last
      /// point; the chains of curved segments follow the curve and are kept in
      /// curved_chain_.
      void check_segment_chains()
      {
        if (inputs_ok())
          {
            std::size_t first = 0;
            for (SegmentId s = 0; s < domain_.segments.size(); ++s)
              {
                while (first < pieces_.size() && pieces_[first].segment < s)
                  ++first;
                std::size_t last = first;
                while (last < pieces_.size() && pieces_[last].segment == s)
                  ++last;
                const VertexId from = mesh_.input_vertex[domain_.segments[s].a],
                               to   = mesh_.input_vertex[domain_.segments[s].b];
                if (from >= n_v_ || to >= n_v_)
                  continue; // reported with the input points
                // A segment of a bare PSLG may run outside the meshed part (between two
                // exterior components), one between two parts that hole seeds remove
                // lies in no meshed part: it then has no edge, and no element may hold
                // its midpoint.
                if (last == first && may_be_left_out())
                  {
                    edgeless_.push_back(s);
                    continue;
                  }
                VertexId              v     = from;
                std::size_t           steps = 0;
                std::vector<VertexId> walk{from};
                while (v != to && steps <= last - first)
                  {
                    const auto it = std::lower_bound(pieces_.begin() + first, pieces_.begin() + last, v,
                                                     [](const Piece &p, VertexId x) { return p.a < x; });
                    if (it == pieces_.begin() + last || it->a != v)
                      break;
                    v = it->b;
                    walk.push_back(v);
                    ++steps;
                  }
                const Index curve = domain_.segments[s].curve;
                if (v == to && steps == last - first && curve < domain_.curves.size())
                  {
                    // The chain follows the curve: arc lengths increase from a to b, and
                    // the nodes inside it know their curve (Mesh::vertex_curve).
                    double previous = -1.0;
                    for (std::size_t i = 0; i < walk.size(); ++i)
                      {
                        const VertexId w  = walk[i];
                        const double   at = arc_length_on_segment(domain_, s, mesh_.points[w]);
                        if (!(at > previous))
                          report_.add(c_curve, [&] {
                            return "the boundary edges of curved segment " + std::to_string(s) +
                                   " do not follow the curve: vertex " + std::to_string(w) + " at " +
                                   format_point(mesh_.points[w]) + " is at arc length " + std::to_string(at) +
                                   ", not beyond the previous vertex's " + std::to_string(previous);
                          });
                        previous = at;
                        if (i > 0 && i + 1 < walk.size() && mesh_.vertex_curve.size() == n_v_ &&
                            mesh_.vertex_curve[w] != curve)
                          report_.add(c_curve, [&] {
                            return "vertex " + std::to_string(w) + " at " + format_point(mesh_.points[w]) +
                                   " inside curved segment " + std::to_string(s) + " has vertex_curve " +
                                   (mesh_.vertex_curve[w] == invalid_index
                                        ? std::string("none")
                                        : std::to_string(mesh_.vertex_curve[w])) +
                                   ", expected " + std::to_string(curve);
                          });
                      }
                    curved_chain_[s] = std::move(walk);
                  }
                if (v != to || steps != last - first)
                  report_.add(c_segment, [&] {
                    return "input segment " + std::to_string(s) + " (" +
                           format_point(domain_.points[domain_.segments[s].a]) + " to " +
                           format_point(domain_.points[domain_.segments[s].b]) + ", marker " +
                           std::to_string(domain_.segments[s].marker) + ") is not a chain of " +
                           std::to_string(last - first) + " boundary edges from its first to its last point";
                  });
              }
          }
      }

      /// A segment with no edge lies in no meshed part: no element holds its midpoint.
      void check_edgeless_segments()
      {
        {
          std::vector<Point> mids;
          for (const SegmentId s : edgeless_)
            mids.push_back(domain_.segment_point(s, 0.5 * domain_.segment_length(s)));
          const std::vector<TriangleId> held = holders(mesh_, mids);
          for (std::size_t k = 0; k < held.size(); ++k)
            if (held[k] != invalid_index)
              report_.add(c_segment, [&] {
                return "input segment " + std::to_string(edgeless_[k]) +
                       " has no boundary edge, but triangle " + std::to_string(held[k]) +
                       " holds its midpoint " + format_point(mids[k]);
              });
        }
      }

      /// constrained_edge flags agree with boundary_edges.
      void check_constrained_flags()
      {
        if (mesh_.constrained_edge.size() == 3 * n_t_)
          for (Index i = 0; i < 3 * n_t_; ++i)
            {
              const bool on = is_constrained(mesh_.triangles[i], mesh_.triangles[next_triangle_slot(i)]);
              if (on != (mesh_.constrained_edge[i] != 0))
                report_.add(c_segment, [&] {
                  return "constrained_edge[" + std::to_string(i) + "] (triangle " + std::to_string(i / 3) +
                         ", edge " + std::to_string(i % 3) + ") is " +
                         (on ? "0 but the edge is" : "set but the edge is not") + " in boundary_edges";
                });
            }
      }

      /// The mesh's own boundary must run along input segments: elsewhere it is a gap.
      void check_mesh_boundary()
      {
        for (Index s : mesh_boundary_)
          if (!is_constrained(mesh_.triangles[s], mesh_.triangles[next_triangle_slot(s)]))
            report_.add(c_boundary, [&] {
              return "edge (" + std::to_string(mesh_.triangles[s]) + ", " +
                     std::to_string(mesh_.triangles[next_triangle_slot(s)]) + ") of triangle " +
                     std::to_string(s / 3) + " at " + format_point(mesh_.points[mesh_.triangles[s]]) +
                     " is on the mesh boundary but on no input segment (a gap in the mesh)";
            });
      }

      /// Components separated by input segments (parts_), each in the order of its
      /// triangles.
      void find_parts()
      {
        std::vector<Index> part(n_t_);
        std::iota(part.begin(), part.end(), Index(0));
        for (Index i = 0; i < 3 * n_t_; ++i)
          if (twin_[i] != invalid_index &&
              !is_constrained(mesh_.triangles[i], mesh_.triangles[next_triangle_slot(i)]))
            unite(part, i / 3, twin_[i]);
        {
          std::vector<Index> part_of(n_t_, invalid_index);
          for (TriangleId t = 0; t < n_t_; ++t)
            {
              const Index r = find_root(part, t);
              if (part_of[r] == invalid_index)
                {
                  part_of[r] = static_cast<Index>(parts_.size());
                  parts_.emplace_back();
                }
              parts_[part_of[r]].push_back(t);
            }
        }
      }

      /// All triangles of a part have one region.
      void check_part_regions()
      {
        if (regions_ok())
          for (const auto &p : parts_)
            for (TriangleId t : p)
              if (mesh_.triangle_region[t] != mesh_.triangle_region[p.front()])
                {
                  report_.add(c_region, [&] {
                    return "triangle " + std::to_string(t) + " at " + format_point(centroid(mesh_, t)) +
                           " has region " + std::to_string(mesh_.triangle_region[t]) + ", but triangle " +
                           std::to_string(p.front()) + " of the same part (not separated by a segment) has " +
                           std::to_string(mesh_.triangle_region[p.front()]);
                  });
                  break;
                }
      }

      /// Each part lies inside the domain's loops, in no hole, in its loop's region.
      void check_parts_against_loops()
      {
        if (domain_.fill_rule == FillRule::loops && !domain_.loops.empty())
          {
            std::vector<double>      loop_area(domain_.loops.size());
            std::vector<BoundingBox> loop_box(domain_.loops.size());
            // A loop with curved segments is tested as the polygon of the mesh's chords
            // along them, so that the test agrees with the elements, which lie on the
            // chords' side of the curve.
            const auto curved_loops = chord_polygons(domain_, curved_chain_, mesh_);
            for (std::size_t l = 0; l < domain_.loops.size(); ++l)
              {
                if (!curved_loops[l].empty())
                  {
                    // Shoelace relative to the first point (as Domain::loop_signed_area).
                    const auto &poly = curved_loops[l];
                    double      sum  = 0.0;
                    for (std::size_t i = 1; i + 1 < poly.size(); ++i)
                      sum += cross(poly[i] - poly[0], poly[i + 1] - poly[0]);
                    loop_area[l] = 0.5 * std::abs(sum);
                    for (const Point &p : poly)
                      loop_box[l].add(p);
                    continue;
                  }
                loop_area[l] = std::abs(domain_.loop_signed_area(l));
                for (VertexId v : domain_.loops[l].vertices)
                  loop_box[l].add(domain_.points[v]);
              }
            for (const auto &p : parts_)
              {
                // The innermost loop holding the part's first triangle whose centroid is
                // off every loop (a valid mesh's centroids are: triangles do not cross segments).
                for (TriangleId t : p)
                  {
                    const Point c         = centroid(mesh_, t);
                    int         innermost = -1;
                    bool        on        = false;
                    for (std::size_t l = 0; l < domain_.loops.size() && !on; ++l)
                      {
                        const BoundingBox &b = loop_box[l];
                        if (c.x < b.lo.x || c.x > b.hi.x || c.y < b.lo.y || c.y > b.hi.y)
                          continue;
                        const Side side = curved_loops[l].empty()
                                              ? point_in_loop(domain_, domain_.loops[l], c)
                                              : locate_in_loop(curved_loops[l], c);
                        on              = side == Side::on;
                        if (side == Side::inside && (innermost < 0 || loop_area[l] < loop_area[innermost]))
                          innermost = static_cast<int>(l);
                      }
                    if (on)
                      continue;
                    if (innermost < 0)
                      report_.add(c_region, [&] {
                        return "triangle " + std::to_string(t) + " at " + format_point(c) +
                               " (and its part of " + std::to_string(p.size()) +
                               " triangles) lies outside every loop of the domain";
                      });
                    else if (domain_.loops[innermost].kind == LoopKind::hole)
                      report_.add(c_region, [&] {
                        return "triangle " + std::to_string(t) + " at " + format_point(c) +
                               " (and its part of " + std::to_string(p.size()) +
                               " triangles) lies inside hole loop " + std::to_string(innermost);
                      });
                    else if (options_.check_regions && regions_ok() && domain_.region_seeds.empty() &&
                             mesh_.triangle_region[t] != domain_.loops[innermost].region_id)
                      report_.add(c_region, [&] {
                        return "triangle " + std::to_string(t) + " at " + format_point(c) + " has region " +
                               std::to_string(mesh_.triangle_region[t]) + ", but it lies in loop " +
                               std::to_string(innermost) + " of region " +
                               std::to_string(domain_.loops[innermost].region_id);
                      });
                    break;
                  }
              }
          }
      }

      /// Seeds: no triangle over a hole seed; a region seed's triangle has its region.
      void check_seeds()
      {
        if (!domain_.hole_seeds.empty() ||
            (!domain_.region_seeds.empty() && options_.check_regions && regions_ok()))
          for (TriangleId t = 0; t < n_t_; ++t)
            {
              for (std::size_t h = 0; h < domain_.hole_seeds.size(); ++h)
                if (triangle_contains(mesh_, t, domain_.hole_seeds[h]))
                  report_.add(c_region, [&] {
                    return "triangle " + std::to_string(t) + " covers hole seed " + std::to_string(h) +
                           " at " + format_point(domain_.hole_seeds[h]);
                  });
              if (options_.check_regions && regions_ok())
                for (const RegionSeed &r : domain_.region_seeds)
                  if (triangle_contains(mesh_, t, r.point) && mesh_.triangle_region[t] != r.region_id)
                    report_.add(c_region, [&] {
                      return "triangle " + std::to_string(t) + " covers the seed of region " +
                             std::to_string(r.region_id) + " at " + format_point(r.point) +
                             " but has region " + std::to_string(mesh_.triangle_region[t]);
                    });
            }
      }

      /// The total area equals the domain's (curved segments: less the chords' bulges).
      void check_area()
      {
        if (!domain_.loops.empty() && domain_.hole_seeds.empty() && domain_.fill_rule != FillRule::exterior)
          {
            const bool curved = !domain_.curves.empty();
            // Curved segments: each chord a→b of the mesh (a, b on the curve) loses the area
            // between it and its piece of curve when only its left side is meshed (the
            // piece bulges outwards), gains it when only its right side is; interfaces and
            // constraints, meshed on both sides, change nothing. The sides are read off the
            // triangles' directed edges.
            double chord_correction = 0.0;
            if (curved)
              for (SegmentId sg = 0; sg < domain_.segments.size(); ++sg)
                {
                  const Index c = domain_.segments[sg].curve;
                  if (c >= domain_.curves.size() || curved_chain_[sg].size() < 2)
                    continue; // straight, or broken (reported above)
                  const auto &chain = curved_chain_[sg];
                  for (std::size_t i = 0; i + 1 < chain.size(); ++i)
                    {
                      const VertexId a = chain[i], b = chain[i + 1];
                      bool           left = false, right = false;
                      const VertexId lo = std::min(a, b), hi = std::max(a, b);
                      for (auto it = first_half_edge(a, b);
                           it != edges_.end() && it->lo == lo && it->hi == hi; ++it)
                        (mesh_.triangles[it->slot] == a ? left : right) = true;
                      if (left == right)
                        continue;
                      const double bulge = curve_piece_bulge(
                          domain_.curves[c], arc_length_on_segment(domain_, sg, mesh_.points[a]),
                          arc_length_on_segment(domain_, sg, mesh_.points[b]));
                      chord_correction += left ? -bulge : bulge;
                    }
                }
            const double want =
                curved ? domain_.curved_area_from_loops() + chord_correction : domain_.area_from_loops();
            const double have = mesh_.total_area();
            if (!(std::abs(have - want) <= options_.area_tolerance * std::abs(want)))
              report_.add(c_area, [&] {
                std::ostringstream out;
                out.precision(17);
                out << "total area " << have << " differs from the domain's area " << want
                    << " (relative difference " << std::abs(have - want) / std::abs(want);
                if (curved)
                  out << "; the curved area " << want - chord_correction
                      << (chord_correction > 0 ? " plus " : " less ") << std::abs(chord_correction)
                      << " for the boundary chords";
                out << ")";
                return out.str();
              });
          }
      }

      /// Euler characteristic: V − E + F = 2C − B.
      void check_euler_characteristic()
      {
        if (manifold_ && n_t_ > 0)
          {
            // Fans: corners (slots) of one vertex joined through the edges they share.
            std::vector<Index> fan(3 * n_t_);
            std::iota(fan.begin(), fan.end(), Index(0));
            std::vector<Index> comp(n_t_);
            std::iota(comp.begin(), comp.end(), Index(0));
            for (Index i = 0; i < 3 * n_t_; ++i)
              {
                const TriangleId u = twin_[i];
                if (u == invalid_index)
                  continue;
                unite(comp, i / 3, u);
                // Edge i is (v_k, v_{k+1}); find the same vertices' corners in u.
                const VertexId a = mesh_.triangles[i], b = mesh_.triangles[next_triangle_slot(i)];
                for (int k = 0; k < 3; ++k)
                  {
                    if (mesh_.triangles[3 * u + k] == a)
                      unite(fan, i, 3 * u + k);
                    if (mesh_.triangles[3 * u + k] == b)
                      unite(fan, next_triangle_slot(i), 3 * u + k);
                  }
              }
            std::size_t n_fans = 0, n_comp = 0;
            for (Index i = 0; i < 3 * n_t_; ++i)
              n_fans += find_root(fan, i) == i;
            for (TriangleId t = 0; t < n_t_; ++t)
              n_comp += find_root(comp, t) == t;
            // Boundary cycles: from a boundary half-edge a→b in triangle t, the next one
            // leaves b within b's fan in t; each fan on the boundary has one outgoing edge.
            std::vector<Index> out_of_fan(3 * n_t_, invalid_index);
            for (Index s : mesh_boundary_)
              out_of_fan[find_root(fan, s)] = s;
            std::vector<bool> visited(3 * n_t_, false);
            std::size_t       n_cycles = 0;
            bool              broken   = false;
            for (Index s0 : mesh_boundary_)
              {
                if (visited[s0])
                  continue;
                ++n_cycles;
                Index s = s0;
                while (!visited[s])
                  {
                    visited[s]     = true;
                    const Index nx = out_of_fan[find_root(fan, next_triangle_slot(s))];
                    if (nx == invalid_index)
                      {
                        broken = true;
                        break;
                      }
                    s = nx;
                  }
              }
            const long chi =
                static_cast<long>(n_fans) - static_cast<long>(unique_edges_.size()) + static_cast<long>(n_t_);
            const long want = 2 * static_cast<long>(n_comp) - static_cast<long>(n_cycles);
            if (broken || chi != want)
              report_.add(c_euler, [&] {
                return "Euler characteristic V - E + F = " + std::to_string(chi) +
                       " (V counted per vertex fan), but " + std::to_string(n_comp) + " components with " +
                       std::to_string(n_cycles) + " boundary cycles need 2C - B = " + std::to_string(want) +
                       (broken ? " (a boundary cycle breaks)" : "");
              });
          }
      }

      /// The input_vertex array has one entry per input point.
      bool inputs_ok() const { return mesh_.input_vertex.size() == domain_.points.size(); }

      /// Outside the meshed part of a bare PSLG (even-odd or exterior rule) or in a part
      /// hole seeds remove, a point may lie in no element: it then has no vertex, and no
      /// element may hold it.
      bool may_be_left_out() const
      {
        return domain_.fill_rule != FillRule::loops || !domain_.hole_seeds.empty();
      }

      /// The triangle_region array has one entry per triangle.
      bool regions_ok() const { return mesh_.triangle_region.size() == n_t_; }

      /// True when {a, b} is a boundary edge.
      bool is_constrained(VertexId a, VertexId b) const
      {
        return std::binary_search(constrained_.begin(), constrained_.end(),
                                  std::make_pair(std::min(a, b), std::max(a, b)));
      }

      /// The first of the sorted half-edges of {a, b}, or where it would be.
      std::vector<HalfEdge>::const_iterator first_half_edge(VertexId a, VertexId b) const
      {
        const HalfEdge key{std::min(a, b), std::max(a, b), 0};
        return std::lower_bound(edges_.begin(), edges_.end(), key, [](const HalfEdge &x, const HalfEdge &y) {
          return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
        });
      }

      const std::size_t                          n_v_;
      std::size_t                                n_t_ = 0;
      std::vector<HalfEdge>                      edges_;         ///< all half-edges, sorted by (lo, hi, slot)
      std::vector<TriangleId>                    twin_;          ///< the neighbour across each slot
      std::vector<Index>                         unique_edges_;  ///< first half-edge of each edge
      std::vector<Index>                         mesh_boundary_; ///< slots of edges used once
      bool                                       manifold_ = true;
      std::vector<Piece>                         pieces_;
      std::vector<std::pair<VertexId, VertexId>> constrained_; ///< (min, max) of each boundary edge, sorted
      /// The mesh vertices along each curved segment, from its a to its b (when they form
      /// a chain): the loops' chords for classification, the chords for the area.
      std::vector<std::vector<VertexId>>   curved_chain_;
      std::vector<SegmentId>               edgeless_; ///< segments with no edge, where that may be
      std::vector<std::vector<TriangleId>> parts_;
    };
  } // namespace

  namespace check_detail
  {
    std::vector<std::string> check_triangles(const Mesh &mesh, const Domain &domain,
                                             const MeshCheckOptions &options)
    {
      return TriangleCheck(mesh, domain, options).run();
    }
  } // namespace check_detail
} // namespace afd
