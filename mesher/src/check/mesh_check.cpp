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
//   at the chord midpoint or on the curve halfway in arc length).
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <cmath>
#include <limits>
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
    /// Collects messages, at most `cap` per category, then a count of the rest.
    class Report
    {
    public:
      explicit Report(std::vector<std::string> &out)
          : out_(out)
      {
      }

      template <class F> void add(int category, F &&make_message)
      {
        if (category >= static_cast<int>(counts_.size()))
          counts_.resize(category + 1, 0);
        if (counts_[category]++ < cap_)
          out_.push_back(make_message());
      }

      void finish(const std::vector<std::string> &names)
      {
        for (std::size_t c = 0; c < counts_.size(); ++c)
          if (counts_[c] > cap_)
            out_.push_back("... and " + std::to_string(counts_[c] - cap_) + " more " +
                           (c < names.size() ? names[c] : std::string("other")) + " problems");
      }

      std::size_t count(int category) const
      {
        return category < static_cast<int>(counts_.size()) ? counts_[category] : 0;
      }

    private:
      std::vector<std::string> &out_;
      std::vector<std::size_t>  counts_;
      std::size_t               cap_ = 10;
    };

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

    Index next_slot(Index i)
    {
      return i % 3 == 2 ? i - 2 : i + 1;
    }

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
  } // namespace

  namespace
  {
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

    /// The scale of curve_tolerance for segment s: its length or its ends' magnitude.
    double curve_scale(const Domain &domain, SegmentId s)
    {
      const Point a = domain.points[domain.segments[s].a], b = domain.points[domain.segments[s].b];
      return std::max({domain.segment_length(s), std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y)});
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

    /// The midside nodes of 6-node triangles and 8-node quads (§7): array sizes, one
    /// node per edge shared by the edge's elements and by no other edge, never an
    /// element corner, at the chord midpoint, or on a curved segment on the curve at the
    /// mean of the ends' arc lengths (make_higher_order); boundary flag and curve id.
    std::vector<std::string> check_midside_nodes(const Mesh &mesh, const Domain &domain,
                                                 const MeshCheckOptions &options)
    {
      std::vector<std::string> problems;
      Report                   report(problems);
      const std::size_t        n_t = mesh.n_triangles(), n_q = mesh.n_quads(), n_v = mesh.n_vertices();
      auto                     sizes = [&](const char *name, std::size_t have, std::size_t want) {
        if (have == want)
          return true;
        problems.push_back(std::string(name) + " has " + std::to_string(have) + " entries, expected " +
                                               std::to_string(want));
        return false;
      };
      const bool tri  = !mesh.element_order.empty() || !mesh.triangle_midside.empty();
      const bool quad = !mesh.quad_order.empty() || !mesh.quad_midside.empty();
      // Both sizes of a kind are checked (and reported) before giving up.
      const bool tri_ok  = !tri || (int(sizes("element_order", mesh.element_order.size(), n_t)) &
                                   int(sizes("triangle_midside", mesh.triangle_midside.size(), 3 * n_t)));
      const bool quad_ok = !quad || (int(sizes("quad_order", mesh.quad_order.size(), n_q)) &
                                     int(sizes("quad_midside", mesh.quad_midside.size(), 4 * n_q)));
      if (!tri_ok || !quad_ok)
        return problems;

      std::vector<std::uint8_t> corner(n_v, 0);
      for (VertexId v : mesh.triangles)
        if (v < n_v)
          corner[v] = 1;
      for (VertexId v : mesh.quads)
        if (v < n_v)
          corner[v] = 1;
      std::vector<std::pair<std::uint64_t, SegmentId>> on_segment;
      for (const BoundaryEdge &e : mesh.boundary_edges)
        on_segment.emplace_back(edge_key(e.a, e.b), e.segment);
      std::sort(on_segment.begin(), on_segment.end());

      struct Use
      {
        std::uint64_t key;
        VertexId      node, a, b;
        std::string   element; ///< "triangle 7", "quad 3"
      };
      std::vector<Use> uses;
      auto             element = [&](const char *kind, std::size_t n_corners, const VertexId *corners,
                         const VertexId *midside, std::uint8_t order, std::size_t id) {
        auto name = [&] { return std::string(kind) + " " + std::to_string(id); };
        if (order != 1 && order != 2)
          {
            report.add(0,
                                   [&] { return name() + " has order " + std::to_string(order) + " (1 or 2 expected)"; });
            return;
          }
        for (std::size_t k = 0; k < n_corners; ++k)
          {
            const VertexId m = midside[k], a = corners[k], b = corners[(k + 1) % n_corners];
            if (order == 1 && m != invalid_index)
              report.add(0, [&] { return name() + " is linear but has midside node " + std::to_string(m); });
            else if (order == 2 && m >= n_v)
              report.add(0, [&] {
                return name() + " is quadratic but the midside node of its edge " + std::to_string(k) +
                       " is " +
                       (m == invalid_index ? std::string("missing") : std::to_string(m) + " (out of range)");
              });
            else if (order == 2 && corner[m])
              report.add(0, [&] {
                return "midside node " + std::to_string(m) + " of " + name() + " at " +
                       format_point(mesh.points[m]) + " is also an element corner";
              });
            else if (order == 2 && a < n_v && b < n_v)
              uses.push_back({edge_key(a, b), m, a, b, name()});
          }
      };
      if (tri)
        for (std::size_t t = 0; t < n_t; ++t)
          element("triangle", 3, &mesh.triangles[3 * t], &mesh.triangle_midside[3 * t], mesh.element_order[t],
                  t);
      if (quad)
        for (std::size_t q = 0; q < n_q; ++q)
          element("quad", 4, &mesh.quads[4 * q], &mesh.quad_midside[4 * q], mesh.quad_order[q], q);

      // Shared: the elements of an edge agree; a node serves one edge only.
      std::sort(uses.begin(), uses.end(), [](const Use &x, const Use &y) { return x.key < y.key; });
      std::vector<std::pair<VertexId, std::uint64_t>> node_edge;
      for (std::size_t i = 0; i < uses.size(); ++i)
        {
          const Use &u = uses[i];
          if (i > 0 && uses[i - 1].key == u.key)
            {
              if (uses[i - 1].node != u.node)
                report.add(1, [&] {
                  return "edge (" + std::to_string(u.a) + ", " + std::to_string(u.b) + ") has midside node " +
                         std::to_string(uses[i - 1].node) + " in " + uses[i - 1].element + " but " +
                         std::to_string(u.node) + " in " + u.element + " (not shared)";
                });
              continue;
            }
          node_edge.emplace_back(u.node, u.key);
          // Where the node must be.
          const Point pa = mesh.points[u.a], pb = mesh.points[u.b], pm = mesh.points[u.node];
          const auto  it =
              std::lower_bound(on_segment.begin(), on_segment.end(), std::make_pair(u.key, SegmentId(0)));
          const bool      boundary = it != on_segment.end() && it->first == u.key;
          const SegmentId sg       = boundary ? it->second : invalid_index;
          const Index     curve =
              boundary && sg < domain.segments.size() ? domain.segments[sg].curve : invalid_index;
          if (curve < domain.curves.size())
            {
              const Curve &c   = domain.curves[curve];
              const double tol = options.curve_tolerance * curve_scale(domain, sg);
              const double sa  = arc_length_on_segment(domain, sg, pa),
                           sb  = arc_length_on_segment(domain, sg, pb);
              const double sm  = arc_length_on_segment(domain, sg, pm);
              const double off = c.distance_to(pm);
              if (!(off <= tol) || !(std::abs(sm - 0.5 * (sa + sb)) <= tol))
                report.add(2, [&] {
                  std::ostringstream out;
                  out.precision(6);
                  out << "midside node " << u.node << " at " << format_point(pm) << " of edge (" << u.a
                      << ", " << u.b << ") on curved segment " << sg << " is " << off
                      << " from the curve at arc length " << sm << ", the edge's ends at " << sa << " and "
                      << sb << " put it at " << 0.5 * (sa + sb);
                  return out.str();
                });
              if (mesh.vertex_curve.size() == n_v && mesh.vertex_curve[u.node] != curve)
                report.add(2, [&] {
                  return "midside node " + std::to_string(u.node) + " on curved segment " +
                         std::to_string(sg) + " has vertex_curve " +
                         (mesh.vertex_curve[u.node] == invalid_index
                              ? std::string("none")
                              : std::to_string(mesh.vertex_curve[u.node])) +
                         ", expected " + std::to_string(curve);
                });
            }
          else
            {
              const Point  mid   = 0.5 * (pa + pb);
              const double scale = std::max(
                  {std::abs(pa.x), std::abs(pa.y), std::abs(pb.x), std::abs(pb.y), distance(pa, pb)});
              if (!(distance(pm, mid) <= options.collinear_tolerance * scale))
                report.add(2, [&] {
                  return "midside node " + std::to_string(u.node) + " at " + format_point(pm) +
                         " of straight edge (" + std::to_string(u.a) + ", " + std::to_string(u.b) + ") in " +
                         u.element + " is not at the edge's midpoint " + format_point(mid);
                });
            }
          if (mesh.vertex_flags.size() == n_v &&
              ((mesh.vertex_flags[u.node] & vertex_boundary) != 0) != boundary)
            report.add(2, [&] {
              return "midside node " + std::to_string(u.node) + " at " + format_point(pm) + " of edge (" +
                     std::to_string(u.a) + ", " + std::to_string(u.b) + ") " + (boundary ? "lacks" : "has") +
                     " the boundary flag, but its edge is " + (boundary ? "" : "not ") +
                     "on an input segment";
            });
        }
      std::sort(node_edge.begin(), node_edge.end());
      for (std::size_t i = 1; i < node_edge.size(); ++i)
        if (node_edge[i].first == node_edge[i - 1].first)
          report.add(1, [&] {
            return "midside node " + std::to_string(node_edge[i].first) + " at " +
                   format_point(mesh.points[node_edge[i].first]) + " serves two different edges";
          });
      report.finish({"element order", "midside sharing", "midside position"});
      return problems;
    }

    std::vector<std::string> check_triangles(const Mesh &mesh, const Domain &domain,
                                             const MeshCheckOptions &options);

    /// Meshes with quads: the quads' own checks (indices, strictly convex and
    /// counter-clockwise, regions), then every other check on the triangulation made by
    /// cutting each quad along its diagonal 0–2. A convex quad gives two positive
    /// triangles, and a hanging node on a triangle–quad or quad–quad edge leaves an edge
    /// without its twin, which the conformity, boundary and Euler checks report.
    std::vector<std::string> check_mixed(const Mesh &mesh, const Domain &domain,
                                         const MeshCheckOptions &options)
    {
      std::vector<std::string> problems;
      Report                   report(problems);
      if (mesh.quads.size() % 4 != 0)
        {
          problems.push_back("quads has " + std::to_string(mesh.quads.size()) +
                             " entries, not a multiple of 4");
          return problems;
        }
      const std::size_t n_q = mesh.n_quads(), n_t = mesh.n_triangles(), n_v = mesh.n_vertices();
      if (mesh.quad_region.size() != n_q)
        {
          problems.push_back("quad_region has " + std::to_string(mesh.quad_region.size()) +
                             " entries, expected " + std::to_string(n_q));
          return problems;
        }
      for (std::size_t i = 0; i < mesh.quads.size(); ++i)
        if (mesh.quads[i] >= n_v)
          {
            problems.push_back("quad " + std::to_string(i / 4) + " refers to vertex " +
                               std::to_string(mesh.quads[i]) + " of " + std::to_string(n_v));
            return problems;
          }
      if (mesh.triangles.size() % 3 != 0)
        {
          problems.push_back("triangles has " + std::to_string(mesh.triangles.size()) +
                             " entries, not a multiple of 3");
          return problems;
        }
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

      std::vector<std::uint64_t> on_segment_keys;
      for (const BoundaryEdge &e : mesh.boundary_edges)
        on_segment_keys.push_back(edge_key(e.a, e.b));
      std::sort(on_segment_keys.begin(), on_segment_keys.end());
      auto constrained = [&](VertexId a, VertexId b) -> std::uint8_t {
        return std::binary_search(on_segment_keys.begin(), on_segment_keys.end(), edge_key(a, b)) ? 1 : 0;
      };

      Mesh cut;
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

      // The triangles' own neighbours: as in the cut mesh, invalid_index across a quad.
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
              constrained(mesh.triangles[i], mesh.triangles[i % 3 == 2 ? i - 2 : i + 1]))
            report.add(2, [&] {
              return "triangle " + std::to_string(i / 3) + " edge " + std::to_string(i % 3) +
                     " constrained flag disagrees with the boundary edges";
            });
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
      for (std::string &p : check_midside_nodes(mesh, domain, options))
        problems.push_back(std::move(p));
    return problems;
  }

  namespace
  {
    std::vector<std::string> check_triangles(const Mesh &mesh, const Domain &domain,
                                             const MeshCheckOptions &options)
    {
      std::vector<std::string> problems;
      Report                   report(problems);
      const std::size_t        n_v = mesh.n_vertices();

      // ----- array sizes: without them nothing else can be read --------------------------
      if (mesh.triangles.size() % 3 != 0)
        {
          problems.push_back("triangles has " + std::to_string(mesh.triangles.size()) +
                             " entries, not a multiple of 3");
          return problems;
        }
      const std::size_t n_t        = mesh.n_triangles();
      auto              size_check = [&](const char *name, std::size_t have, std::size_t want) {
        if (have != want)
          report.add(c_arrays, [&] {
            return std::string(name) + " has " + std::to_string(have) + " entries, expected " +
                   std::to_string(want);
          });
      };
      size_check("neighbors", mesh.neighbors.size(), 3 * n_t);
      size_check("constrained_edge", mesh.constrained_edge.size(), 3 * n_t);
      size_check("triangle_region", mesh.triangle_region.size(), n_t);
      size_check("vertex_flags", mesh.vertex_flags.size(), n_v);
      size_check("input_vertex", mesh.input_vertex.size(), domain.points.size());
      if (n_t == 0)
        problems.push_back("the mesh has no triangles");

      // ----- vertex indices -------------------------------------------------------------
      bool indices_ok = true;
      for (TriangleId t = 0; t < n_t; ++t)
        for (int k = 0; k < 3; ++k)
          if (mesh.triangles[3 * t + k] >= n_v)
            {
              indices_ok = false;
              report.add(c_index, [&] {
                return "triangle " + std::to_string(t) + " refers to vertex " +
                       std::to_string(mesh.triangles[3 * t + k]) + ", but the mesh has " +
                       std::to_string(n_v) + " vertices";
              });
            }
      if (!indices_ok)
        {
          report.finish(category_names);
          return problems; // the geometric checks below would read out of range
        }

      // ----- orientation (exact) --------------------------------------------------------
      for (TriangleId t = 0; t < n_t; ++t)
        {
          const int o = orient2d(mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2));
          if (o <= 0)
            report.add(c_orientation, [&] {
              return "triangle " + std::to_string(t) + " (" + std::to_string(mesh.triangles[3 * t]) + ", " +
                     std::to_string(mesh.triangles[3 * t + 1]) + ", " +
                     std::to_string(mesh.triangles[3 * t + 2]) + ") at " + format_point(centroid(mesh, t)) +
                     " is " + (o < 0 ? "clockwise" : "degenerate (zero area)");
            });
        }

      // ----- duplicate vertices ---------------------------------------------------------
      {
        std::vector<VertexId> order(n_v);
        std::iota(order.begin(), order.end(), VertexId(0));
        std::sort(order.begin(), order.end(), [&](VertexId a, VertexId b) {
          const Point p = mesh.points[a], q = mesh.points[b];
          return p.x != q.x ? p.x < q.x : p.y < q.y;
        });
        for (std::size_t i = 1; i < n_v; ++i)
          if (mesh.points[order[i]] == mesh.points[order[i - 1]])
            report.add(c_duplicate, [&] {
              return "vertices " + std::to_string(std::min(order[i], order[i - 1])) + " and " +
                     std::to_string(std::max(order[i], order[i - 1])) + " are both at " +
                     format_point(mesh.points[order[i]]);
            });
      }

      // ----- edges: conformity, neighbours ----------------------------------------------
      std::vector<HalfEdge> edges(3 * n_t);
      for (Index i = 0; i < 3 * n_t; ++i)
        {
          const VertexId a = mesh.triangles[i], b = mesh.triangles[next_slot(i)];
          edges[i] = {std::min(a, b), std::max(a, b), i};
        }
      std::sort(edges.begin(), edges.end(), [](const HalfEdge &x, const HalfEdge &y) {
        return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.slot < y.slot;
      });
      std::vector<TriangleId> twin(3 * n_t, invalid_index); // the neighbour across each slot
      std::vector<Index>      unique_edges;                 // first half-edge of each edge
      std::vector<Index>      mesh_boundary;                // slots of edges used once
      bool                    manifold = true;
      for (std::size_t i = 0; i < edges.size();)
        {
          std::size_t j = i + 1;
          while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi)
            ++j;
          unique_edges.push_back(edges[i].slot);
          const std::size_t n_use = j - i;
          if (n_use == 1)
            mesh_boundary.push_back(edges[i].slot);
          else if (n_use == 2)
            {
              const Index s = edges[i].slot, r = edges[i + 1].slot;
              if (mesh.triangles[s] == mesh.triangles[r])
                {
                  manifold = false;
                  report.add(c_edge, [&] {
                    return "edge (" + std::to_string(edges[i].lo) + ", " + std::to_string(edges[i].hi) +
                           ") is used by triangles " + std::to_string(s / 3) + " and " +
                           std::to_string(r / 3) + " in the same direction (they overlap or one is flipped)";
                  });
                }
              else
                {
                  twin[s] = r / 3;
                  twin[r] = s / 3;
                }
            }
          else
            {
              manifold = false;
              report.add(c_edge, [&] {
                return "edge (" + std::to_string(edges[i].lo) + ", " + std::to_string(edges[i].hi) +
                       ") is used by " + std::to_string(n_use) + " triangles (at most 2 allowed)";
              });
            }
          i = j;
        }
      if (mesh.neighbors.size() == 3 * n_t)
        for (Index i = 0; i < 3 * n_t; ++i)
          if (mesh.neighbors[i] != twin[i])
            report.add(c_neighbor, [&] {
              auto name = [](TriangleId t) {
                return t == invalid_index ? std::string("none") : std::to_string(t);
              };
              return "neighbors[" + std::to_string(i) + "] (triangle " + std::to_string(i / 3) + ", edge " +
                     std::to_string(i % 3) + ") is " + name(mesh.neighbors[i]) + ", the triangles say " +
                     name(twin[i]);
            });

      // ----- hanging nodes: a vertex inside an edge -------------------------------------
      if (n_t > 0)
        {
          // Only element corners can hang: midside nodes of 6-node triangles lie inside
          // their edge by construction (checked in check_midside_nodes).
          std::vector<std::uint8_t> corner(n_v, 0);
          for (VertexId v : mesh.triangles)
            corner[v] = 1;
          BoundingBox box;
          double      total = 0.0;
          for (const Point &p : mesh.points)
            box.add(p);
          for (Index s : unique_edges)
            total += distance(mesh.points[mesh.triangles[s]], mesh.points[mesh.triangles[next_slot(s)]]);
          // Grid of vertices, cells of the mean edge length, at most ~2 cells per vertex.
          double cell = std::max(total / unique_edges.size(), 1e-300);
          while ((box.width() / cell + 1.0) * (box.height() / cell + 1.0) > 2.0 * n_v + 16.0)
            cell *= 2.0;
          const long nx = static_cast<long>(box.width() / cell) + 1,
                     ny = static_cast<long>(box.height() / cell) + 1;
          auto cx       = [&](double x) {
            return std::clamp(static_cast<long>(std::floor((x - box.lo.x) / cell)), 0L, nx - 1);
          };
          auto cy = [&](double y) {
            return std::clamp(static_cast<long>(std::floor((y - box.lo.y) / cell)), 0L, ny - 1);
          };
          std::vector<Index> start(static_cast<std::size_t>(nx * ny) + 1, 0), items(n_v);
          for (const Point &p : mesh.points)
            ++start[cy(p.y) * nx + cx(p.x) + 1];
          for (std::size_t c = 0; c + 1 < start.size(); ++c)
            start[c + 1] += start[c];
          std::vector<Index> fill(start.begin(), start.end() - 1);
          for (VertexId v = 0; v < n_v; ++v)
            items[fill[cy(mesh.points[v].y) * nx + cx(mesh.points[v].x)]++] = v;
          for (Index s : unique_edges)
            {
              const VertexId a = mesh.triangles[s], b = mesh.triangles[next_slot(s)];
              const Point    p = mesh.points[a], q = mesh.points[b];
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
                      if (v == a || v == b || !corner[v] || mesh.points[v] == p || mesh.points[v] == q)
                        continue;
                      if (on_segment(p, q, mesh.points[v]))
                        report.add(c_hanging, [&] {
                          return "vertex " + std::to_string(v) + " at " + format_point(mesh.points[v]) +
                                 " lies inside edge (" + std::to_string(a) + ", " + std::to_string(b) +
                                 ") of triangle " + std::to_string(s / 3) + " (hanging node)";
                        });
                    }
            }
        }

      // ----- input points ---------------------------------------------------------------
      const bool inputs_ok = mesh.input_vertex.size() == domain.points.size();
      // Outside the meshed part of a bare PSLG (even-odd or exterior rule) or in a part
      // hole seeds remove, a point may lie in no element: it then has no vertex, and no
      // element may hold it.
      const bool may_be_left_out = domain.fill_rule != FillRule::loops || !domain.hole_seeds.empty();
      if (inputs_ok && may_be_left_out)
        {
          std::vector<Point>       left_out;
          std::vector<std::size_t> which;
          for (std::size_t i = 0; i < domain.points.size(); ++i)
            if (mesh.input_vertex[i] == invalid_index)
              left_out.push_back(domain.points[i]), which.push_back(i);
          const std::vector<TriangleId> held = holders(mesh, left_out);
          for (std::size_t k = 0; k < held.size(); ++k)
            if (held[k] != invalid_index)
              report.add(c_input_point, [&] {
                return "input point " + std::to_string(which[k]) + " at " + format_point(left_out[k]) +
                       " has no mesh vertex, but triangle " + std::to_string(held[k]) + " holds it";
              });
        }
      if (inputs_ok)
        for (std::size_t i = 0; i < domain.points.size(); ++i)
          {
            const VertexId v = mesh.input_vertex[i];
            if (v == invalid_index && may_be_left_out)
              continue;
            if (v >= n_v)
              report.add(c_input_point, [&] {
                return "input point " + std::to_string(i) + " at " + format_point(domain.points[i]) +
                       " has no mesh vertex";
              });
            else if (mesh.points[v] != domain.points[i])
              report.add(c_input_point, [&] {
                return "input point " + std::to_string(i) + " at " + format_point(domain.points[i]) +
                       " is mesh vertex " + std::to_string(v) + " at " + format_point(mesh.points[v]) +
                       " (moved)";
              });
          }

      // ----- input segments as chains of boundary edges ---------------------------------
      // Sorted (segment, a, b) so each segment's edges are a range, searched by `a`.
      struct Piece
      {
        SegmentId segment;
        VertexId  a, b;
        int       marker;
      };
      std::vector<Piece> pieces;
      pieces.reserve(mesh.boundary_edges.size());
      std::vector<std::pair<VertexId, VertexId>> constrained; // (min, max) of each boundary edge
      for (std::size_t e = 0; e < mesh.boundary_edges.size(); ++e)
        {
          const BoundaryEdge &be = mesh.boundary_edges[e];
          if (be.segment >= domain.segments.size() || be.a >= n_v || be.b >= n_v)
            {
              report.add(c_segment, [&] {
                return "boundary_edges[" + std::to_string(e) + "] refers to segment " +
                       std::to_string(be.segment) + " / vertices " + std::to_string(be.a) + ", " +
                       std::to_string(be.b) + " out of range";
              });
              continue;
            }
          const Segment &seg = domain.segments[be.segment];
          if (be.marker != seg.marker)
            report.add(c_segment, [&] {
              return "boundary_edges[" + std::to_string(e) + "] on segment " + std::to_string(be.segment) +
                     " has marker " + std::to_string(be.marker) + ", the segment has " +
                     std::to_string(seg.marker);
            });
          const Point sa = domain.points[seg.a], sb = domain.points[seg.b];
          if (seg.curve != invalid_index)
            {
              if (seg.curve >= domain.curves.size())
                report.add(c_curve, [&] {
                  return "segment " + std::to_string(be.segment) + " refers to curve " +
                         std::to_string(seg.curve) + " of " + std::to_string(domain.curves.size());
                });
              else
                for (VertexId v : {be.a, be.b})
                  {
                    // eqs. (3)–(4) march the boundary nodes along the true curve.
                    const Curve &c = domain.curves[seg.curve];
                    const double d = c.distance_to(mesh.points[v]);
                    if (!(d <= curve_scale(domain, be.segment) * options.curve_tolerance))
                      report.add(c_curve, [&] {
                        std::ostringstream out;
                        out.precision(3);
                        out << "vertex " << v << " at " << format_point(mesh.points[v])
                            << " of boundary_edges[" << e << "] is " << d
                            << " away from the curve of segment " << be.segment;
                        return out.str();
                      });
                  }
            }
          else if (!near_segment(sa, sb, mesh.points[be.a], options.collinear_tolerance) ||
                   !near_segment(sa, sb, mesh.points[be.b], options.collinear_tolerance))
            report.add(c_segment, [&] {
              return "boundary_edges[" + std::to_string(e) + "] (" + format_point(mesh.points[be.a]) +
                     " to " + format_point(mesh.points[be.b]) + ") is not on segment " +
                     std::to_string(be.segment) + " (" + format_point(sa) + " to " + format_point(sb) + ")";
            });
          pieces.push_back({be.segment, be.a, be.b, be.marker});
          constrained.push_back({std::min(be.a, be.b), std::max(be.a, be.b)});
        }
      std::sort(pieces.begin(), pieces.end(), [](const Piece &x, const Piece &y) {
        return x.segment != y.segment ? x.segment < y.segment : x.a < y.a;
      });
      std::sort(constrained.begin(), constrained.end());
      auto is_constrained = [&](VertexId a, VertexId b) {
        return std::binary_search(constrained.begin(), constrained.end(),
                                  std::make_pair(std::min(a, b), std::max(a, b)));
      };
      // Every boundary edge must be a mesh edge.
      for (const Piece &p : pieces)
        {
          const HalfEdge key{std::min(p.a, p.b), std::max(p.a, p.b), 0};
          const auto     it =
              std::lower_bound(edges.begin(), edges.end(), key, [](const HalfEdge &x, const HalfEdge &y) {
                return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
              });
          if (it == edges.end() || it->lo != key.lo || it->hi != key.hi)
            report.add(c_segment, [&] {
              return "boundary edge (" + std::to_string(p.a) + ", " + std::to_string(p.b) + ") of segment " +
                     std::to_string(p.segment) + " is not an edge of any triangle";
            });
        }
      // The mesh vertices along each curved segment, from its a to its b (when they form
      // a chain): the loops' chords for classification, the chords for the area.
      std::vector<std::vector<VertexId>> curved_chain(domain.segments.size());
      std::vector<SegmentId>             edgeless; // segments with no edge, where that may be
      if (inputs_ok)
        {
          std::size_t first = 0;
          for (SegmentId s = 0; s < domain.segments.size(); ++s)
            {
              while (first < pieces.size() && pieces[first].segment < s)
                ++first;
              std::size_t last = first;
              while (last < pieces.size() && pieces[last].segment == s)
                ++last;
              const VertexId from = mesh.input_vertex[domain.segments[s].a],
                             to   = mesh.input_vertex[domain.segments[s].b];
              if (from >= n_v || to >= n_v)
                continue; // reported with the input points
              // A segment of a bare PSLG may run outside the meshed part (between two
              // exterior components), one between two parts that hole seeds remove
              // lies in no meshed part: it then has no edge, and no element may hold
              // its midpoint.
              if (last == first && may_be_left_out)
                {
                  edgeless.push_back(s);
                  continue;
                }
              VertexId              v     = from;
              std::size_t           steps = 0;
              std::vector<VertexId> walk{from};
              while (v != to && steps <= last - first)
                {
                  const auto it = std::lower_bound(pieces.begin() + first, pieces.begin() + last, v,
                                                   [](const Piece &p, VertexId x) { return p.a < x; });
                  if (it == pieces.begin() + last || it->a != v)
                    break;
                  v = it->b;
                  walk.push_back(v);
                  ++steps;
                }
              const Index curve = domain.segments[s].curve;
              if (v == to && steps == last - first && curve < domain.curves.size())
                {
                  // The chain follows the curve: arc lengths increase from a to b, and
                  // the nodes inside it know their curve (Mesh::vertex_curve).
                  double previous = -1.0;
                  for (std::size_t i = 0; i < walk.size(); ++i)
                    {
                      const VertexId w  = walk[i];
                      const double   at = arc_length_on_segment(domain, s, mesh.points[w]);
                      if (!(at > previous))
                        report.add(c_curve, [&] {
                          return "the boundary edges of curved segment " + std::to_string(s) +
                                 " do not follow the curve: vertex " + std::to_string(w) + " at " +
                                 format_point(mesh.points[w]) + " is at arc length " + std::to_string(at) +
                                 ", not beyond the previous vertex's " + std::to_string(previous);
                        });
                      previous = at;
                      if (i > 0 && i + 1 < walk.size() && mesh.vertex_curve.size() == n_v &&
                          mesh.vertex_curve[w] != curve)
                        report.add(c_curve, [&] {
                          return "vertex " + std::to_string(w) + " at " + format_point(mesh.points[w]) +
                                 " inside curved segment " + std::to_string(s) + " has vertex_curve " +
                                 (mesh.vertex_curve[w] == invalid_index
                                      ? std::string("none")
                                      : std::to_string(mesh.vertex_curve[w])) +
                                 ", expected " + std::to_string(curve);
                        });
                    }
                  curved_chain[s] = std::move(walk);
                }
              if (v != to || steps != last - first)
                report.add(c_segment, [&] {
                  return "input segment " + std::to_string(s) + " (" +
                         format_point(domain.points[domain.segments[s].a]) + " to " +
                         format_point(domain.points[domain.segments[s].b]) + ", marker " +
                         std::to_string(domain.segments[s].marker) + ") is not a chain of " +
                         std::to_string(last - first) + " boundary edges from its first to its last point";
                });
            }
        }
      // A segment with no edge lies in no meshed part: no element holds its midpoint.
      {
        std::vector<Point> mids;
        for (const SegmentId s : edgeless)
          mids.push_back(domain.segment_point(s, 0.5 * domain.segment_length(s)));
        const std::vector<TriangleId> held = holders(mesh, mids);
        for (std::size_t k = 0; k < held.size(); ++k)
          if (held[k] != invalid_index)
            report.add(c_segment, [&] {
              return "input segment " + std::to_string(edgeless[k]) + " has no boundary edge, but triangle " +
                     std::to_string(held[k]) + " holds its midpoint " + format_point(mids[k]);
            });
      }
      // constrained_edge flags agree with boundary_edges.
      if (mesh.constrained_edge.size() == 3 * n_t)
        for (Index i = 0; i < 3 * n_t; ++i)
          {
            const bool on = is_constrained(mesh.triangles[i], mesh.triangles[next_slot(i)]);
            if (on != (mesh.constrained_edge[i] != 0))
              report.add(c_segment, [&] {
                return "constrained_edge[" + std::to_string(i) + "] (triangle " + std::to_string(i / 3) +
                       ", edge " + std::to_string(i % 3) + ") is " +
                       (on ? "0 but the edge is" : "set but the edge is not") + " in boundary_edges";
              });
          }
      // The mesh's own boundary must run along input segments: elsewhere it is a gap.
      for (Index s : mesh_boundary)
        if (!is_constrained(mesh.triangles[s], mesh.triangles[next_slot(s)]))
          report.add(c_boundary, [&] {
            return "edge (" + std::to_string(mesh.triangles[s]) + ", " +
                   std::to_string(mesh.triangles[next_slot(s)]) + ") of triangle " + std::to_string(s / 3) +
                   " at " + format_point(mesh.points[mesh.triangles[s]]) +
                   " is on the mesh boundary but on no input segment (a gap in the mesh)";
          });

      // ----- components separated by input segments: regions, holes ---------------------
      std::vector<Index> part(n_t);
      std::iota(part.begin(), part.end(), Index(0));
      for (Index i = 0; i < 3 * n_t; ++i)
        if (twin[i] != invalid_index && !is_constrained(mesh.triangles[i], mesh.triangles[next_slot(i)]))
          unite(part, i / 3, twin[i]);
      std::vector<std::vector<TriangleId>> parts;
      {
        std::vector<Index> part_of(n_t, invalid_index);
        for (TriangleId t = 0; t < n_t; ++t)
          {
            const Index r = find_root(part, t);
            if (part_of[r] == invalid_index)
              {
                part_of[r] = static_cast<Index>(parts.size());
                parts.emplace_back();
              }
            parts[part_of[r]].push_back(t);
          }
      }
      const bool regions_ok = mesh.triangle_region.size() == n_t;
      if (regions_ok)
        for (const auto &p : parts)
          for (TriangleId t : p)
            if (mesh.triangle_region[t] != mesh.triangle_region[p.front()])
              {
                report.add(c_region, [&] {
                  return "triangle " + std::to_string(t) + " at " + format_point(centroid(mesh, t)) +
                         " has region " + std::to_string(mesh.triangle_region[t]) + ", but triangle " +
                         std::to_string(p.front()) + " of the same part (not separated by a segment) has " +
                         std::to_string(mesh.triangle_region[p.front()]);
                });
                break;
              }
      if (domain.fill_rule == FillRule::loops && !domain.loops.empty())
        {
          std::vector<double>      loop_area(domain.loops.size());
          std::vector<BoundingBox> loop_box(domain.loops.size());
          // A loop with curved segments is tested as the polygon of the mesh's chords
          // along them, so that the test agrees with the elements, which lie on the
          // chords' side of the curve.
          const auto curved_loops = chord_polygons(domain, curved_chain, mesh);
          for (std::size_t l = 0; l < domain.loops.size(); ++l)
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
              loop_area[l] = std::abs(domain.loop_signed_area(l));
              for (VertexId v : domain.loops[l].vertices)
                loop_box[l].add(domain.points[v]);
            }
          for (const auto &p : parts)
            {
              // The innermost loop holding the part's first triangle whose centroid is
              // off every loop (a valid mesh's centroids are: triangles do not cross segments).
              for (TriangleId t : p)
                {
                  const Point c         = centroid(mesh, t);
                  int         innermost = -1;
                  bool        on        = false;
                  for (std::size_t l = 0; l < domain.loops.size() && !on; ++l)
                    {
                      const BoundingBox &b = loop_box[l];
                      if (c.x < b.lo.x || c.x > b.hi.x || c.y < b.lo.y || c.y > b.hi.y)
                        continue;
                      const Side side = curved_loops[l].empty() ? point_in_loop(domain, domain.loops[l], c)
                                                                : locate_in_loop(curved_loops[l], c);
                      on              = side == Side::on;
                      if (side == Side::inside && (innermost < 0 || loop_area[l] < loop_area[innermost]))
                        innermost = static_cast<int>(l);
                    }
                  if (on)
                    continue;
                  if (innermost < 0)
                    report.add(c_region, [&] {
                      return "triangle " + std::to_string(t) + " at " + format_point(c) +
                             " (and its part of " + std::to_string(p.size()) +
                             " triangles) lies outside every loop of the domain";
                    });
                  else if (domain.loops[innermost].kind == LoopKind::hole)
                    report.add(c_region, [&] {
                      return "triangle " + std::to_string(t) + " at " + format_point(c) +
                             " (and its part of " + std::to_string(p.size()) +
                             " triangles) lies inside hole loop " + std::to_string(innermost);
                    });
                  else if (options.check_regions && regions_ok && domain.region_seeds.empty() &&
                           mesh.triangle_region[t] != domain.loops[innermost].region_id)
                    report.add(c_region, [&] {
                      return "triangle " + std::to_string(t) + " at " + format_point(c) + " has region " +
                             std::to_string(mesh.triangle_region[t]) + ", but it lies in loop " +
                             std::to_string(innermost) + " of region " +
                             std::to_string(domain.loops[innermost].region_id);
                    });
                  break;
                }
            }
        }
      // Seeds: no triangle over a hole seed; a region seed's triangle has its region.
      if (!domain.hole_seeds.empty() || (!domain.region_seeds.empty() && options.check_regions && regions_ok))
        for (TriangleId t = 0; t < n_t; ++t)
          {
            for (std::size_t h = 0; h < domain.hole_seeds.size(); ++h)
              if (triangle_contains(mesh, t, domain.hole_seeds[h]))
                report.add(c_region, [&] {
                  return "triangle " + std::to_string(t) + " covers hole seed " + std::to_string(h) + " at " +
                         format_point(domain.hole_seeds[h]);
                });
            if (options.check_regions && regions_ok)
              for (const RegionSeed &r : domain.region_seeds)
                if (triangle_contains(mesh, t, r.point) && mesh.triangle_region[t] != r.region_id)
                  report.add(c_region, [&] {
                    return "triangle " + std::to_string(t) + " covers the seed of region " +
                           std::to_string(r.region_id) + " at " + format_point(r.point) + " but has region " +
                           std::to_string(mesh.triangle_region[t]);
                  });
          }

      // ----- area -----------------------------------------------------------------------
      if (!domain.loops.empty() && domain.hole_seeds.empty() && domain.fill_rule != FillRule::exterior)
        {
          const bool curved = !domain.curves.empty();
          // Curved segments: each chord a→b of the mesh (a, b on the curve) loses the area
          // between it and its piece of curve when only its left side is meshed (the
          // piece bulges outwards), gains it when only its right side is; interfaces and
          // constraints, meshed on both sides, change nothing. The sides are read off the
          // triangles' directed edges.
          double chord_correction = 0.0;
          if (curved)
            for (SegmentId sg = 0; sg < domain.segments.size(); ++sg)
              {
                const Index c = domain.segments[sg].curve;
                if (c >= domain.curves.size() || curved_chain[sg].size() < 2)
                  continue; // straight, or broken (reported above)
                const auto &chain = curved_chain[sg];
                for (std::size_t i = 0; i + 1 < chain.size(); ++i)
                  {
                    const VertexId a = chain[i], b = chain[i + 1];
                    bool           left = false, right = false;
                    const HalfEdge key{std::min(a, b), std::max(a, b), 0};
                    for (auto it = std::lower_bound(edges.begin(), edges.end(), key,
                                                    [](const HalfEdge &x, const HalfEdge &y) {
                                                      return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
                                                    });
                         it != edges.end() && it->lo == key.lo && it->hi == key.hi; ++it)
                      (mesh.triangles[it->slot] == a ? left : right) = true;
                    if (left == right)
                      continue;
                    const double bulge =
                        curve_piece_bulge(domain.curves[c], arc_length_on_segment(domain, sg, mesh.points[a]),
                                          arc_length_on_segment(domain, sg, mesh.points[b]));
                    chord_correction += left ? -bulge : bulge;
                  }
              }
          const double want =
              curved ? domain.curved_area_from_loops() + chord_correction : domain.area_from_loops();
          const double have = mesh.total_area();
          if (!(std::abs(have - want) <= options.area_tolerance * std::abs(want)))
            report.add(c_area, [&] {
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

      // ----- Euler characteristic: V − E + F = 2C − B ------------------------------------
      if (manifold && n_t > 0)
        {
          // Fans: corners (slots) of one vertex joined through the edges they share.
          std::vector<Index> fan(3 * n_t);
          std::iota(fan.begin(), fan.end(), Index(0));
          std::vector<Index> comp(n_t);
          std::iota(comp.begin(), comp.end(), Index(0));
          for (Index i = 0; i < 3 * n_t; ++i)
            {
              const TriangleId u = twin[i];
              if (u == invalid_index)
                continue;
              unite(comp, i / 3, u);
              // Edge i is (v_k, v_{k+1}); find the same vertices' corners in u.
              const VertexId a = mesh.triangles[i], b = mesh.triangles[next_slot(i)];
              for (int k = 0; k < 3; ++k)
                {
                  if (mesh.triangles[3 * u + k] == a)
                    unite(fan, i, 3 * u + k);
                  if (mesh.triangles[3 * u + k] == b)
                    unite(fan, next_slot(i), 3 * u + k);
                }
            }
          std::size_t n_fans = 0, n_comp = 0;
          for (Index i = 0; i < 3 * n_t; ++i)
            n_fans += find_root(fan, i) == i;
          for (TriangleId t = 0; t < n_t; ++t)
            n_comp += find_root(comp, t) == t;
          // Boundary cycles: from a boundary half-edge a→b in triangle t, the next one
          // leaves b within b's fan in t; each fan on the boundary has one outgoing edge.
          std::vector<Index> out_of_fan(3 * n_t, invalid_index);
          for (Index s : mesh_boundary)
            out_of_fan[find_root(fan, s)] = s;
          std::vector<bool> visited(3 * n_t, false);
          std::size_t       n_cycles = 0;
          bool              broken   = false;
          for (Index s0 : mesh_boundary)
            {
              if (visited[s0])
                continue;
              ++n_cycles;
              Index s = s0;
              while (!visited[s])
                {
                  visited[s]     = true;
                  const Index nx = out_of_fan[find_root(fan, next_slot(s))];
                  if (nx == invalid_index)
                    {
                      broken = true;
                      break;
                    }
                  s = nx;
                }
            }
          const long chi =
              static_cast<long>(n_fans) - static_cast<long>(unique_edges.size()) + static_cast<long>(n_t);
          const long want = 2 * static_cast<long>(n_comp) - static_cast<long>(n_cycles);
          if (broken || chi != want)
            report.add(c_euler, [&] {
              return "Euler characteristic V - E + F = " + std::to_string(chi) +
                     " (V counted per vertex fan), but " + std::to_string(n_comp) + " components with " +
                     std::to_string(n_cycles) + " boundary cycles need 2C - B = " + std::to_string(want) +
                     (broken ? " (a boundary cycle breaks)" : "");
            });
        }

      report.finish(category_names);
      return problems;
    }
  } // namespace
} // namespace afd
