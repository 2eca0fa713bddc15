// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The mesh invariant checker (after artem-ogre/CDT's VerifyTopology), run by the tests
// on every mesh they make. Each check reports in words, with ids and coordinates.
//
// Specificities of this implementation:
// - Geometry is judged with the exact orient2d / on_segment, so a valid mesh never
//   fails by rounding and an invalid one cannot hide behind it. The one exception:
//   mesh vertices placed along an input segment by interpolation are on it only up
//   to rounding, so that test allows MeshCheckOptions::collinear_tolerance.
// - Edges are found by sorting half-edges (no hashing); the same list gives the
//   neighbours to compare with, the mesh boundary and the Euler characteristic.
// - Region ids are checked once per connected set of triangles bounded by input
//   segments (all triangles of such a set must then agree), which keeps the check
//   linear in the number of triangles times the number of such sets.
// - Meshes with quads are checked as the triangulation made by cutting each quad along
//   a diagonal, after the quads' own checks (strictly convex, counter-clockwise).
// - The Euler characteristic is counted with a vertex split into its fans (the
//   triangles around it connected through edges), so a domain whose boundary touches
//   itself at a vertex is a surface with boundary and V − E + F = 2C − B holds, with
//   C edge-connected components and B boundary cycles (one per component plus one per
//   hole).
// - Curved segments (§2, §3.2: boundary nodes marched along the true curve by eqs.
//   (3)–(4)) are judged against the curve, not its chord: the vertices of their edges
//   are on the curve within MeshCheckOptions::curve_tolerance, the chain of edges runs
//   with increasing arc length, loops are classified on the mesh's own chords (a
//   triangle's centroid can never be on them), and the total area is the curved area
//   less the area between each boundary chord and its piece of curve, which the
//   check computes (curve_piece_bulge) and allows, nothing more.
// - Higher-order elements (§7): midside nodes are not element corners, so they are
//   left out of the hanging-node test and checked on their own (one per edge, shared,
//   at the chord midpoint or on the curve halfway in arc length). An edge with a node
//   must have it in every element of the edge: a transition element (order 1) carries
//   the node of each edge it shares with a quadratic element, so mixed orders conform.
#include "check/check_support.h"

#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace afd
{
  namespace check_detail
  {
    /// The scale of curve_tolerance for segment s: its length or its ends' magnitude.
    double curve_scale(const Domain &domain, SegmentId s)
    {
      const Point a = domain.points[domain.segments[s].a], b = domain.points[domain.segments[s].b];
      return std::max({domain.segment_length(s), std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y)});
    }

  } // namespace check_detail

  namespace
  {
    using check_detail::check_triangles;
    using check_detail::curve_scale;
    using check_detail::Report;

    /// The midside nodes of 6-node triangles and 8-node quads (§7): array sizes, one
    /// node per edge shared by the edge's elements and by no other edge, never an
    /// element corner, at the chord midpoint, or on a curved segment on the curve at the
    /// mean of the ends' arc lengths (make_higher_order); boundary flag and curve id.
    /// One member function per phase, in the order run() calls them.
    class MidsideCheck : private check_detail::CheckState
    {
    public:
      MidsideCheck(const Mesh &mesh, const Domain &domain, const MeshCheckOptions &options)
          : CheckState(mesh, domain, options)
          , n_t_(mesh.n_triangles())
          , n_q_(mesh.n_quads())
          , n_v_(mesh.n_vertices())
          , tri_(!mesh.element_order.empty() || !mesh.triangle_midside.empty())
          , quad_(!mesh.quad_order.empty() || !mesh.quad_midside.empty())
      {
      }

      std::vector<std::string> run()
      {
        if (!check_array_sizes())
          return std::move(problems_);
        collect_corners_and_boundary_edges();
        collect_uses();
        check_sharing_and_positions();
        check_nodes_serve_one_edge();
        report_.finish({"element order", "midside sharing", "midside position"});
        return std::move(problems_);
      }

    private:
      /// A use of a midside node by one edge of one element.
      struct Use
      {
        std::uint64_t key;
        VertexId      node, a, b;
        std::string   element; ///< "triangle 7", "quad 3"
      };

      /// The order and midside arrays have one entry per element (per edge); false when
      /// not. Both sizes of a kind are checked (and reported) before giving up.
      bool check_array_sizes()
      {
        auto sizes = [&](const char *name, std::size_t have, std::size_t want) {
          if (have == want)
            return true;
          problems_.push_back(std::string(name) + " has " + std::to_string(have) + " entries, expected " +
                              std::to_string(want));
          return false;
        };
        const bool tri_ok =
            !tri_ || (int(sizes("element_order", mesh_.element_order.size(), n_t_)) &
                      int(sizes("triangle_midside", mesh_.triangle_midside.size(), 3 * n_t_)));
        const bool quad_ok = !quad_ || (int(sizes("quad_order", mesh_.quad_order.size(), n_q_)) &
                                        int(sizes("quad_midside", mesh_.quad_midside.size(), 4 * n_q_)));
        return tri_ok && quad_ok;
      }

      /// Which vertices are element corners, and the sorted keys of the boundary edges
      /// with their segments.
      void collect_corners_and_boundary_edges()
      {
        corner_.assign(n_v_, 0);
        for (VertexId v : mesh_.triangles)
          if (v < n_v_)
            corner_[v] = 1;
        for (VertexId v : mesh_.quads)
          if (v < n_v_)
            corner_[v] = 1;
        for (const BoundaryEdge &e : mesh_.boundary_edges)
          edge_segment_.emplace_back(edge_key(e.a, e.b), e.segment);
        std::sort(edge_segment_.begin(), edge_segment_.end());
      }

      /// Every element's order and midside nodes; the valid uses into uses_, the edges
      /// without a node into bare_ (of elements without midside arrays: all of them).
      void collect_uses()
      {
        for (std::size_t t = 0; t < n_t_; ++t)
          if (tri_)
            check_element("triangle", 3, &mesh_.triangles[3 * t], &mesh_.triangle_midside[3 * t],
                          mesh_.element_order[t], t);
          else
            add_bare_edges("triangle", 3, &mesh_.triangles[3 * t], t);
        for (std::size_t q = 0; q < n_q_; ++q)
          if (quad_)
            check_element("quad", 4, &mesh_.quads[4 * q], &mesh_.quad_midside[4 * q], mesh_.quad_order[q], q);
          else
            add_bare_edges("quad", 4, &mesh_.quads[4 * q], q);
      }

      void add_bare_edges(const char *kind, std::size_t n_corners, const VertexId *corners, std::size_t id)
      {
        for (std::size_t k = 0; k < n_corners; ++k)
          bare_.push_back({edge_key(corners[k], corners[(k + 1) % n_corners]), invalid_index, corners[k],
                           corners[(k + 1) % n_corners], std::string(kind) + " " + std::to_string(id)});
      }

      /// One element: its order is 1 or 2, a quadratic one has a node in range on each
      /// edge, a linear one on none or on some (a transition element: the edges it
      /// shares with quadratic elements), never an element corner.
      void check_element(const char *kind, std::size_t n_corners, const VertexId *corners,
                         const VertexId *midside, std::uint8_t order, std::size_t id)
      {
        auto name = [&] { return std::string(kind) + " " + std::to_string(id); };
        if (order != 1 && order != 2)
          {
            report_.add(
                0, [&] { return name() + " has order " + std::to_string(order) + " (1 or 2 expected)"; });
            return;
          }
        for (std::size_t k = 0; k < n_corners; ++k)
          {
            const VertexId m = midside[k], a = corners[k], b = corners[(k + 1) % n_corners];
            if (order == 1 && m == invalid_index)
              bare_.push_back({edge_key(a, b), m, a, b, name()});
            else if (order == 1 && m >= n_v_)
              report_.add(0, [&] {
                return name() + " (transition) has midside node " + std::to_string(m) +
                       " (out of range) on edge " + std::to_string(k);
              });
            else if (order == 2 && m >= n_v_)
              report_.add(0, [&] {
                return name() + " is quadratic but the midside node of its edge " + std::to_string(k) +
                       " is " +
                       (m == invalid_index ? std::string("missing") : std::to_string(m) + " (out of range)");
              });
            else if (corner_[m])
              report_.add(0, [&] {
                return "midside node " + std::to_string(m) + " of " + name() + " at " +
                       format_point(mesh_.points[m]) + " is also an element corner";
              });
            else if (a < n_v_ && b < n_v_)
              uses_.push_back({edge_key(a, b), m, a, b, name()});
          }
      }

      /// Shared: the elements of an edge agree; the first use of each edge places its node.
      void check_sharing_and_positions()
      {
        std::sort(uses_.begin(), uses_.end(), [](const Use &x, const Use &y) { return x.key < y.key; });
        for (std::size_t i = 0; i < uses_.size(); ++i)
          {
            const Use &u = uses_[i];
            if (i > 0 && uses_[i - 1].key == u.key)
              {
                if (uses_[i - 1].node != u.node)
                  report_.add(1, [&] {
                    return "edge (" + std::to_string(u.a) + ", " + std::to_string(u.b) +
                           ") has midside node " + std::to_string(uses_[i - 1].node) + " in " +
                           uses_[i - 1].element + " but " + std::to_string(u.node) + " in " + u.element +
                           " (not shared)";
                  });
                continue;
              }
            node_edge_.emplace_back(u.node, u.key);
            check_position(u);
          }
        // An edge with a node in one element and none in another: a crack where the
        // field is quadratic on one side and linear on the other.
        for (const Use &b : bare_)
          {
            const auto it = std::lower_bound(uses_.begin(), uses_.end(), b.key,
                                             [](const Use &x, std::uint64_t key) { return x.key < key; });
            if (it != uses_.end() && it->key == b.key)
              report_.add(1, [&] {
                return "edge (" + std::to_string(b.a) + ", " + std::to_string(b.b) + ") has midside node " +
                       std::to_string(it->node) + " in " + it->element + " but none in " + b.element +
                       " (not conforming)";
              });
          }
      }

      /// Where the node must be: on the curve halfway in arc length (curved segment) or
      /// at the chord midpoint, with the boundary flag when its edge is on a segment.
      void check_position(const Use &u)
      {
        const Point pa = mesh_.points[u.a], pb = mesh_.points[u.b], pm = mesh_.points[u.node];
        const auto  it =
            std::lower_bound(edge_segment_.begin(), edge_segment_.end(), std::make_pair(u.key, SegmentId(0)));
        const bool      boundary = it != edge_segment_.end() && it->first == u.key;
        const SegmentId sg       = boundary ? it->second : invalid_index;
        const Index     curve =
            boundary && sg < domain_.segments.size() ? domain_.segments[sg].curve : invalid_index;
        if (curve < domain_.curves.size())
          {
            const Curve &c   = domain_.curves[curve];
            const double tol = options_.curve_tolerance * curve_scale(domain_, sg);
            const double sa  = arc_length_on_segment(domain_, sg, pa),
                         sb  = arc_length_on_segment(domain_, sg, pb);
            const double sm  = arc_length_on_segment(domain_, sg, pm);
            const double off = c.distance_to(pm);
            if (!(off <= tol) || !(std::abs(sm - 0.5 * (sa + sb)) <= tol))
              report_.add(2, [&] {
                std::ostringstream out;
                out.precision(6);
                out << "midside node " << u.node << " at " << format_point(pm) << " of edge (" << u.a << ", "
                    << u.b << ") on curved segment " << sg << " is " << off
                    << " from the curve at arc length " << sm << ", the edge's ends at " << sa << " and "
                    << sb << " put it at " << 0.5 * (sa + sb);
                return out.str();
              });
            if (mesh_.vertex_curve.size() == n_v_ && mesh_.vertex_curve[u.node] != curve)
              report_.add(2, [&] {
                return "midside node " + std::to_string(u.node) + " on curved segment " + std::to_string(sg) +
                       " has vertex_curve " +
                       (mesh_.vertex_curve[u.node] == invalid_index
                            ? std::string("none")
                            : std::to_string(mesh_.vertex_curve[u.node])) +
                       ", expected " + std::to_string(curve);
              });
          }
        else
          {
            const Point  mid = 0.5 * (pa + pb);
            const double scale =
                std::max({std::abs(pa.x), std::abs(pa.y), std::abs(pb.x), std::abs(pb.y), distance(pa, pb)});
            if (!(distance(pm, mid) <= options_.collinear_tolerance * scale))
              report_.add(2, [&] {
                return "midside node " + std::to_string(u.node) + " at " + format_point(pm) +
                       " of straight edge (" + std::to_string(u.a) + ", " + std::to_string(u.b) + ") in " +
                       u.element + " is not at the edge's midpoint " + format_point(mid);
              });
          }
        if (mesh_.vertex_flags.size() == n_v_ &&
            ((mesh_.vertex_flags[u.node] & vertex_boundary) != 0) != boundary)
          report_.add(2, [&] {
            return "midside node " + std::to_string(u.node) + " at " + format_point(pm) + " of edge (" +
                   std::to_string(u.a) + ", " + std::to_string(u.b) + ") " + (boundary ? "lacks" : "has") +
                   " the boundary flag, but its edge is " + (boundary ? "" : "not ") + "on an input segment";
          });
      }

      /// A node serves one edge only.
      void check_nodes_serve_one_edge()
      {
        std::sort(node_edge_.begin(), node_edge_.end());
        for (std::size_t i = 1; i < node_edge_.size(); ++i)
          if (node_edge_[i].first == node_edge_[i - 1].first)
            report_.add(1, [&] {
              return "midside node " + std::to_string(node_edge_[i].first) + " at " +
                     format_point(mesh_.points[node_edge_[i].first]) + " serves two different edges";
            });
      }

      const std::size_t         n_t_, n_q_, n_v_;
      const bool                tri_, quad_; ///< the mesh has quadratic triangles / quads
      std::vector<std::uint8_t> corner_;
      std::vector<std::pair<std::uint64_t, SegmentId>> edge_segment_;
      std::vector<Use>                                 uses_, bare_;
      std::vector<std::pair<VertexId, std::uint64_t>>  node_edge_;
    };

    /// The sorted edge keys of Mesh::boundary_edges: which edges lie on an input segment.
    class ConstrainedEdges
    {
    public:
      explicit ConstrainedEdges(const Mesh &mesh)
      {
        for (const BoundaryEdge &e : mesh.boundary_edges)
          keys_.push_back(edge_key(e.a, e.b));
        std::sort(keys_.begin(), keys_.end());
      }

      /// 1 when {a, b} is a boundary edge, else 0 (a Mesh::constrained_edge flag).
      std::uint8_t operator()(VertexId a, VertexId b) const
      {
        return std::binary_search(keys_.begin(), keys_.end(), edge_key(a, b)) ? 1 : 0;
      }

    private:
      std::vector<std::uint64_t> keys_;
    };

    /// The quad and triangle arrays of a mixed mesh can be read: whole quads with a
    /// region each and vertices in range, whole triangles. False (with the problem)
    /// when not.
    bool check_quad_arrays(const Mesh &mesh, std::vector<std::string> &problems)
    {
      if (mesh.quads.size() % 4 != 0)
        {
          problems.push_back("quads has " + std::to_string(mesh.quads.size()) +
                             " entries, not a multiple of 4");
          return false;
        }
      const std::size_t n_q = mesh.n_quads(), n_v = mesh.n_vertices();
      if (mesh.quad_region.size() != n_q)
        {
          problems.push_back("quad_region has " + std::to_string(mesh.quad_region.size()) +
                             " entries, expected " + std::to_string(n_q));
          return false;
        }
      for (std::size_t i = 0; i < mesh.quads.size(); ++i)
        if (mesh.quads[i] >= n_v)
          {
            problems.push_back("quad " + std::to_string(i / 4) + " refers to vertex " +
                               std::to_string(mesh.quads[i]) + " of " + std::to_string(n_v));
            return false;
          }
      if (mesh.triangles.size() % 3 != 0)
        {
          problems.push_back("triangles has " + std::to_string(mesh.triangles.size()) +
                             " entries, not a multiple of 3");
          return false;
        }
      return true;
    }

    /// Every quad strictly convex and counter-clockwise.
    void check_quad_shapes(const Mesh &mesh, Report &report)
    {
      const std::size_t n_q = mesh.n_quads();
      for (std::size_t q = 0; q < n_q; ++q)
        {
          const VertexId *v = &mesh.quads[4 * q];
          for (int k = 0; k < 4; ++k)
            if (orient2d(mesh.points[v[(k + 3) % 4]], mesh.points[v[k]], mesh.points[v[(k + 1) % 4]]) <= 0)
              {
                report.add(0, [&] {
                  return "quad " + std::to_string(q) + " (" + std::to_string(v[0]) + ", " +
                         std::to_string(v[1]) + ", " + std::to_string(v[2]) + ", " + std::to_string(v[3]) +
                         ") is not strictly convex and " + "counter-clockwise at its corner " +
                         std::to_string(k) + " " + format_point(mesh.points[v[k]]);
                });
                break;
              }
        }
    }

    /// The mesh's triangles, then each quad cut along its diagonal 0–2 into two
    /// triangles of its region, with constrained flags from the boundary edges and the
    /// neighbours computed.
    Mesh cut_quads(const Mesh &mesh, const ConstrainedEdges &constrained)
    {
      const std::size_t n_q = mesh.n_quads(), n_t = mesh.n_triangles();
      Mesh              cut;
      cut.points           = mesh.points;
      cut.vertex_flags     = mesh.vertex_flags;
      cut.vertex_curve     = mesh.vertex_curve;
      cut.boundary_edges   = mesh.boundary_edges;
      cut.input_vertex     = mesh.input_vertex;
      cut.triangles        = mesh.triangles;
      cut.triangle_region  = mesh.triangle_region;
      cut.constrained_edge = mesh.constrained_edge;
      cut.triangle_region.resize(n_t, 0);
      cut.constrained_edge.resize(3 * n_t, 0);
      for (std::size_t q = 0; q < n_q; ++q)
        {
          const VertexId *v         = &mesh.quads[4 * q];
          const VertexId  halves[6] = {v[0], v[1], v[2], v[0], v[2], v[3]};
          for (int h = 0; h < 2; ++h)
            {
              const VertexId *t = halves + 3 * h;
              cut.triangles.insert(cut.triangles.end(), t, t + 3);
              cut.triangle_region.push_back(mesh.quad_region[q]);
              for (int k = 0; k < 3; ++k)
                cut.constrained_edge.push_back(constrained(t[k], t[(k + 1) % 3]));
            }
        }
      compute_neighbors(cut);
      return cut;
    }

    /// The triangles' own neighbours (as in the cut mesh, invalid_index across a quad)
    /// and constrained flags (as the boundary edges say).
    void check_triangle_links(const Mesh &mesh, const Mesh &cut, const ConstrainedEdges &constrained,
                              Report &report)
    {
      const std::size_t n_t = mesh.n_triangles();
      if (mesh.neighbors.size() == 3 * n_t)
        for (std::size_t i = 0; i < 3 * n_t; ++i)
          {
            const TriangleId want = cut.neighbors[i] < n_t ? cut.neighbors[i] : invalid_index;
            if (mesh.neighbors[i] != want)
              report.add(1, [&] {
                return "triangle " + std::to_string(i / 3) + " has neighbour " +
                       (mesh.neighbors[i] == invalid_index ? std::string("none")
                                                           : std::to_string(mesh.neighbors[i])) +
                       " across its edge " + std::to_string(i % 3) + ", expected " +
                       (want == invalid_index ? std::string("none") : std::to_string(want));
              });
          }
      if (mesh.constrained_edge.size() == 3 * n_t)
        for (std::size_t i = 0; i < 3 * n_t; ++i)
          if (mesh.constrained_edge[i] !=
              constrained(mesh.triangles[i], mesh.triangles[next_triangle_slot(i)]))
            report.add(2, [&] {
              return "triangle " + std::to_string(i / 3) + " edge " + std::to_string(i % 3) +
                     " constrained flag disagrees with the boundary edges";
            });
    }

    /// Meshes with quads: the quads' own checks (indices, strictly convex and
    /// counter-clockwise, regions), then every other check on the triangulation made by
    /// cutting each quad along its diagonal 0–2. A convex quad gives two positive
    /// triangles, and a hanging node on a triangle–quad or quad–quad edge leaves an edge
    /// without its twin, which the conformity, boundary and Euler checks report.
    std::vector<std::string> check_mixed(const Mesh &mesh, const Domain &domain,
                                         const MeshCheckOptions &options)
    {
      std::vector<std::string> problems;
      if (!check_quad_arrays(mesh, problems))
        return problems;
      Report report(problems);
      check_quad_shapes(mesh, report);
      const ConstrainedEdges constrained(mesh);
      const Mesh             cut = cut_quads(mesh, constrained);
      check_triangle_links(mesh, cut, constrained, report);
      const std::size_t n_q = mesh.n_quads(), n_t = mesh.n_triangles();
      report.finish({"quad shape", "neighbour", "constrained flag"});
      for (std::string &p : check_triangles(cut, domain, options))
        problems.push_back(p + (n_q > 0
                                    ? " [triangles from " + std::to_string(n_t) +
                                          " on are quad halves: quad (t - " + std::to_string(n_t) + ") / 2]"
                                    : std::string()));
      return problems;
    }
  } // namespace

  namespace
  {
    /// ½∫ (P(s) − P(s0)) × P'(s) ds over [a, b] by five-point Gauss–Legendre.
    double bulge_gauss(const Curve &curve, Point p0, double a, double b)
    {
      static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                  0.9061798459386640};
      static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                  0.4786286704993665, 0.2369268850561891};
      double              sum  = 0.0;
      for (int q = 0; q < 5; ++q)
        {
          const double s = 0.5 * (a + b) + 0.5 * (b - a) * x[q];
          sum += w[q] * cross(curve.point_at(s) - p0, curve.tangent_at(s));
        }
      return 0.25 * (b - a) * sum;
    }

    /// Adaptive bisection: a spline's curvature jumps where its spans meet, which a
    /// fixed rule would not see; halves are accepted when they agree with the whole.
    double bulge_adaptive(const Curve &curve, Point p0, double a, double b, double whole, double tol,
                          int depth)
    {
      const double m = 0.5 * (a + b), left = bulge_gauss(curve, p0, a, m),
                   right = bulge_gauss(curve, p0, m, b);
      if (depth == 0 || std::abs(left + right - whole) <= tol)
        return left + right;
      return bulge_adaptive(curve, p0, a, m, left, 0.5 * tol, depth - 1) +
             bulge_adaptive(curve, p0, m, b, right, 0.5 * tol, depth - 1);
    }
  } // namespace

  double curve_piece_bulge(const Curve &curve, double s0, double s1)
  {
    const Point p0 = curve.point_at(s0);
    // Tolerance relative to the piece's chord squared (the scale of its area).
    const double tol = 1e-14 * std::max(squared_distance(p0, curve.point_at(s1)), 1e-300);
    double       sum = 0.0;
    for (int i = 0; i < 8; ++i)
      {
        const double a = s0 + (s1 - s0) * i / 8, b = s0 + (s1 - s0) * (i + 1) / 8;
        sum += bulge_adaptive(curve, p0, a, b, bulge_gauss(curve, p0, a, b), tol / 8, 20);
      }
    return sum;
  }

  std::vector<std::string> check_mesh(const Mesh &mesh, const Domain &domain, const MeshCheckOptions &options)
  {
    std::vector<std::string> problems = !mesh.quads.empty() || !mesh.quad_region.empty()
                                            ? check_mixed(mesh, domain, options)
                                            : check_triangles(mesh, domain, options);
    if (!mesh.element_order.empty() || !mesh.triangle_midside.empty() || !mesh.quad_order.empty() ||
        !mesh.quad_midside.empty())
      for (std::string &p : MidsideCheck(mesh, domain, options).run())
        problems.push_back(std::move(p));
    return problems;
  }
} // namespace afd
