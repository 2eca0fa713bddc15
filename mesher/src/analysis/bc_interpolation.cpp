// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Boundary conditions, loads and initial stresses from the geometry onto the mesh
// (§2, §7): the step between the mesh and the analysis.
//
// Specificities of this implementation:
// - Distributed loads vary linearly with arc length along each input segment, so on
//   each mesh edge they are linear in the edge's arc-length coordinate; the
//   consistent nodal forces are ∫ N_i t ds with the edge's shape functions: for a
//   2-node edge L(2t_a + t_b)/6 and L(t_a + 2t_b)/6, for a 3-node edge L t_a/6,
//   L t_b/6 and L(t_a + t_b)/3 at the midside node. The edge lengths are arc-length
//   differences along the curve and telescope to the segment's length, so the sum of
//   the nodal forces equals the exact integral of the load.
// - A point load inside a mesh edge is split by the edge's shape functions (force
//   preserved), otherwise it goes to the nearest node.
// - Initial stresses come from InitialStressField (initial_stress.cpp) at the
//   centroid and the integration points of each element.
#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace afd
{
  namespace
  {

    VertexId nearest_node(const Mesh &mesh, Point p)
    {
      VertexId best   = invalid_index;
      double   best_d = std::numeric_limits<double>::infinity();
      // Only nodes used by elements (corners and midside nodes) count.
      std::vector<std::uint8_t> used(mesh.n_vertices(), 0);
      for (VertexId v : mesh.triangles)
        used[v] = 1;
      for (VertexId v : mesh.quads)
        used[v] = 1;
      for (VertexId v : mesh.triangle_midside)
        if (v != invalid_index)
          used[v] = 1;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        if (used[v])
          if (const double d = squared_distance(p, mesh.points[v]); d < best_d)
            {
              best_d = d;
              best   = v;
            }
      return best;
    }
  } // namespace

  double LoadSpec::pressure_at(Point p, double s, double length) const
  {
    const double linear =
        length > 0.0 ? pressure_start + (s / length) * (pressure_end - pressure_start) : pressure_start;
    return linear + (water_unit_weight > 0.0 ? water_unit_weight * std::max(0.0, water_level - p.y) : 0.0);
  }

  namespace
  {
    using EdgeMidside = std::unordered_map<std::uint64_t, VertexId>;

    /// The midside node of each element edge that has one, by edge key.
    EdgeMidside edge_midside(const Mesh &mesh)
    {
      const std::size_t n_tri = mesh.n_triangles();
      EdgeMidside       edge_mid;
      if (!mesh.triangle_midside.empty())
        for (TriangleId t = 0; t < n_tri; ++t)
          for (int k = 0; k < 3; ++k)
            if (mesh.triangle_midside[3 * t + k] != invalid_index)
              edge_mid.emplace(
                  edge_key(mesh.triangles[3 * t + k], mesh.triangles[next_triangle_slot(3 * t + k)]),
                  mesh.triangle_midside[3 * t + k]);
      if (!mesh.quad_midside.empty())
        for (std::size_t q = 0; q < mesh.n_quads(); ++q)
          for (int k = 0; k < 4; ++k)
            if (mesh.quad_midside[4 * q + k] != invalid_index)
              edge_mid.emplace(edge_key(mesh.quads[4 * q + k], mesh.quads[next_quad_slot(4 * q + k)]),
                               mesh.quad_midside[4 * q + k]);
      return edge_mid;
    }

    /// The midside node of edge {a, b}, or invalid_index.
    VertexId midside_of(const EdgeMidside &edge_mid, VertexId a, VertexId b)
    {
      const auto it = edge_mid.find(edge_key(a, b));
      return it == edge_mid.end() ? invalid_index : it->second;
    }

    /// Fixities: every node of the marked segments' edges, or the nearest node.
    void interpolate_fixities(const Mesh &mesh, const AnalysisInput &input, const EdgeMidside &mids,
                              AnalysisModel &model)
    {
      std::map<VertexId, NodalFixity> fix;
      auto                            add_fix = [&](VertexId v, const FixitySpec &f) {
        NodalFixity &n = fix[v];
        n.node         = v;
        n.components |= f.components;
        if (f.components & fix_x)
          n.value.x = f.value.x;
        if (f.components & fix_y)
          n.value.y = f.value.y;
      };
      for (const FixitySpec &f : input.fixities)
        {
          if (f.point)
            {
              add_fix(nearest_node(mesh, *f.point), f);
              continue;
            }
          bool found = false;
          for (const BoundaryEdge &e : mesh.boundary_edges)
            if (e.marker == f.marker)
              {
                found = true;
                add_fix(e.a, f);
                add_fix(e.b, f);
                if (const VertexId m = midside_of(mids, e.a, e.b); m != invalid_index)
                  add_fix(m, f);
              }
          if (!found)
            throw InputError("a boundary condition names marker " + std::to_string(f.marker) +
                             ", but no segment of the domain carries it");
        }
      for (const auto &[v, n] : fix)
        model.fixities.push_back(n);
    }

    /// Where a point of segment s is along the input's segment it is a piece of: the
    /// repairs split segments (Domain::segment_origins), and a load varies linearly
    /// along the segment as given, not along each piece.
    class AlongInputSegments
    {
    public:
      explicit AlongInputSegments(const Domain &d)
          : d_(d)
          , start_(d.segments.size())
          , dir_(d.segments.size())
          , length_(d.segments.size(), -1.0)
      {
        if (d.segment_origins.size() != d.segments.size())
          return;
        // The pieces of one input segment are collinear and keep its direction; its
        // start is the first of their ends along it.
        std::map<SegmentId, std::vector<SegmentId>> pieces;
        for (SegmentId s = 0; s < d.segments.size(); ++s)
          if (!d.segment_origins[s].empty() && d.segments[s].curve == invalid_index)
            pieces[d.segment_origins[s].front()].push_back(s);
        for (const auto &[origin, group] : pieces)
          {
            if (group.size() < 2)
              continue;
            const Point  a0 = d.points[d.segments[group[0]].a], b0 = d.points[d.segments[group[0]].b];
            const double l0 = distance(a0, b0);
            if (!(l0 > 0.0))
              continue;
            const Point dir = (1.0 / l0) * (b0 - a0);
            double      lo = std::numeric_limits<double>::infinity(), hi = -lo;
            Point       start;
            for (SegmentId s : group)
              for (VertexId v : {d.segments[s].a, d.segments[s].b})
                {
                  const double t = dot(d.points[v] - a0, dir);
                  if (t < lo)
                    lo = t, start = d.points[v];
                  hi = std::max(hi, t);
                }
            for (SegmentId s : group)
              start_[s] = start, dir_[s] = dir, length_[s] = hi - lo;
          }
      }
      /// Arc length from the input segment's start to p (a point of segment s).
      double at(SegmentId s, Point p) const
      {
        return length_[s] < 0.0 ? arc_length_on_segment(d_, s, p)
                                : std::clamp(dot(p - start_[s], dir_[s]), 0.0, length_[s]);
      }
      /// Length of the input segment that s is a piece of.
      double length(SegmentId s) const { return length_[s] < 0.0 ? d_.segment_length(s) : length_[s]; }

    private:
      const Domain       &d_;
      std::vector<Point>  start_, dir_;
      std::vector<double> length_;
    };

    /// The left normal of d, of d's length: a pressure p pushes with p · left(d) per unit
    /// of d's length on a piece running along d.
    Point left(Point d)
    {
      return {-d.y, d.x};
    }

    /// ∫ of the load's normal pressure over segment s: exact on a straight segment (split
    /// at the water level, where the hydrostatic pressure has its kink), on a fine
    /// polyline of a curved one.
    Point pressure_integral(const Domain &d, SegmentId s, const LoadSpec &l, const AlongInputSegments &along)
    {
      const Segment     &g = d.segments[s];
      std::vector<Point> line;
      if (g.curve < d.curves.size())
        line = d.curves[g.curve].polyline(1e-7 * std::max(d.bounding_box().diagonal(), 1e-300), 64);
      else
        {
          line            = {d.points[g.a], d.points[g.b]};
          const double ya = line[0].y - l.water_level, yb = line[1].y - l.water_level;
          if (l.water_unit_weight > 0.0 && (ya < 0) != (yb < 0) && ya != 0 && yb != 0)
            line.insert(line.begin() + 1, line[0] + (ya / (ya - yb)) * (line[1] - line[0]));
        }
      Point  sum{0, 0};
      double pa = l.pressure_at(line[0], along.at(s, line[0]), along.length(s));
      for (std::size_t k = 0; k + 1 < line.size(); ++k)
        {
          const double pb = l.pressure_at(line[k + 1], along.at(s, line[k + 1]), along.length(s));
          sum             = sum + (0.5 * (pa + pb)) * left(line[k + 1] - line[k]);
          pa              = pb;
        }
      return sum;
    }

    /// Distributed loads: consistent nodal forces edge by edge.
    void interpolate_distributed_loads(const Mesh &mesh, const Domain &domain, const AnalysisInput &input,
                                       const EdgeMidside &mids, AnalysisModel &model)
    {
      const AlongInputSegments along(domain);
      // The side a pressure pushes to, per segment: +1 the left of its direction a → b,
      // −1 the right. Into the elements where they are on one side only (the mesh's
      // boundary: loops keep the direction their segments were given, which need not
      // be the loop's); the left where they are on both (an interior constraint).
      std::vector<int> side(domain.segments.size(), 0);
      {
        std::unordered_set<std::uint64_t> directed; // (u << 32) | v for each element edge u → v
        auto key = [](VertexId u, VertexId v) { return (std::uint64_t(u) << 32) | v; };
        for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
          directed.insert(key(mesh.triangles[i], mesh.triangles[next_triangle_slot(i)]));
        for (std::size_t i = 0; i < mesh.quads.size(); ++i)
          directed.insert(key(mesh.quads[i], mesh.quads[next_quad_slot(i)]));
        for (const BoundaryEdge &e : mesh.boundary_edges)
          {
            if (e.segment >= side.size() || side[e.segment] != 0)
              continue;
            const bool ab = directed.count(key(e.a, e.b)) > 0, ba = directed.count(key(e.b, e.a)) > 0;
            const bool forward = arc_length_on_segment(domain, e.segment, mesh.points[e.b]) >
                                 arc_length_on_segment(domain, e.segment, mesh.points[e.a]);
            side[e.segment] = ab == ba ? 1 : (ab == forward ? 1 : -1);
          }
      }
      for (const LoadSpec &l : input.loads)
        {
          if (l.point)
            continue;
          auto traction = [&](SegmentId s, Point p) {
            return l.traction_start +
                   (along.at(s, p) / along.length(s)) * (l.traction_end - l.traction_start);
          };
          const bool normal = l.pressure_start != 0.0 || l.pressure_end != 0.0 || l.water_unit_weight > 0.0;
          bool       found  = false;
          for (SegmentId s = 0; s < domain.segments.size(); ++s)
            if (domain.segments[s].marker == l.marker)
              {
                found                   = true;
                const Segment g         = domain.segments[s];
                model.distributed_total = model.distributed_total + (0.5 * domain.segment_length(s)) *
                                                                        (traction(s, domain.points[g.a]) +
                                                                         traction(s, domain.points[g.b]));
                if (normal)
                  model.distributed_total =
                      model.distributed_total +
                      double(side[s] < 0 ? -1 : 1) * pressure_integral(domain, s, l, along);
              }
          if (!found)
            throw InputError("a load names marker " + std::to_string(l.marker) +
                             ", but no segment of the domain carries it");
          for (const BoundaryEdge &e : mesh.boundary_edges)
            {
              if (e.marker != l.marker || e.segment >= domain.segments.size())
                continue;
              const Point  pa = mesh.points[e.a], pb = mesh.points[e.b];
              const double sa = arc_length_on_segment(domain, e.segment, pa);
              const double sb = arc_length_on_segment(domain, e.segment, pb);
              Point        ta = traction(e.segment, pa);
              Point        tb = traction(e.segment, pb);
              const double le = sb - sa; // signed: edges run a → b along the segment
              if (normal)
                {
                  // On the chord: p · (its unit normal to the side above) per unit chord
                  // length, scaled to the arc length le the formulas below use.
                  const Point n = (double(side[e.segment] < 0 ? -1 : 1) / le) * left(pb - pa);
                  ta = ta + l.pressure_at(pa, along.at(e.segment, pa), along.length(e.segment)) * n;
                  tb = tb + l.pressure_at(pb, along.at(e.segment, pb), along.length(e.segment)) * n;
                }
              LoadedEdge edge;
              edge.marker     = l.marker;
              edge.traction_a = ta;
              edge.traction_b = tb;
              edge.length     = std::abs(le);
              edge.nodes      = {e.a, e.b};
              if (const VertexId m = midside_of(mids, e.a, e.b); m != invalid_index)
                {
                  edge.nodes.push_back(m);
                  model.nodal_forces[e.a] = model.nodal_forces[e.a] + (le / 6.0) * ta;
                  model.nodal_forces[e.b] = model.nodal_forces[e.b] + (le / 6.0) * tb;
                  model.nodal_forces[m]   = model.nodal_forces[m] + (le / 3.0) * (ta + tb);
                }
              else
                {
                  model.nodal_forces[e.a] = model.nodal_forces[e.a] + (le / 6.0) * (2.0 * ta + tb);
                  model.nodal_forces[e.b] = model.nodal_forces[e.b] + (le / 6.0) * (ta + 2.0 * tb);
                }
              model.loaded_edges.push_back(std::move(edge));
            }
        }
    }

    /// Point loads: split inside a mesh edge on an input segment, else the nearest node.
    void interpolate_point_loads(const Mesh &mesh, const Domain &domain, const AnalysisInput &input,
                                 const EdgeMidside &mids, AnalysisModel &model)
    {
      const double tol = 1e-9 * std::max(domain.bounding_box().diagonal(), 1e-300);
      for (const LoadSpec &l : input.loads)
        {
          if (!l.point)
            continue;
          const Point p     = *l.point;
          model.point_total = model.point_total + l.force;
          bool split        = false;
          for (const BoundaryEdge &e : mesh.boundary_edges)
            {
              const Point  a = mesh.points[e.a], b = mesh.points[e.b], ab = b - a;
              const double len2 = dot(ab, ab);
              if (!(len2 > 0))
                continue;
              const double xi = dot(p - a, ab) / len2;
              if (xi <= 0.0 || xi >= 1.0 || std::abs(cross(ab, p - a)) / std::sqrt(len2) > tol)
                continue;
              if (distance(p, a) <= tol || distance(p, b) <= tol)
                break; // at a node: the nearest node takes it
              if (const VertexId m = midside_of(mids, e.a, e.b); m != invalid_index)
                {
                  model.nodal_forces[e.a] = model.nodal_forces[e.a] + ((1 - xi) * (1 - 2 * xi)) * l.force;
                  model.nodal_forces[e.b] = model.nodal_forces[e.b] + (xi * (2 * xi - 1)) * l.force;
                  model.nodal_forces[m]   = model.nodal_forces[m] + (4 * xi * (1 - xi)) * l.force;
                }
              else
                {
                  model.nodal_forces[e.a] = model.nodal_forces[e.a] + (1 - xi) * l.force;
                  model.nodal_forces[e.b] = model.nodal_forces[e.b] + xi * l.force;
                }
              split = true;
              break;
            }
          if (!split)
            {
              const VertexId v = nearest_node(mesh, p);
              if (v == invalid_index)
                throw InputError("a point load at " + format_point(p) + " has no mesh node to go to");
              model.nodal_forces[v] = model.nodal_forces[v] + l.force;
            }
        }
    }

    /// Element e's stress (and pore pressure, when there is water) at its centre.
    void put_state(const InitialStressField::State &s, std::size_t e, AnalysisModel &model)
    {
      model.element_stress[e] = s.stress;
      if (!model.element_pore_pressure.empty())
        model.element_pore_pressure[e] = s.pore_pressure;
    }
    /// The same at element e's next integration point.
    void put_gauss_state(const InitialStressField::State &s, std::size_t e, AnalysisModel &model)
    {
      model.gauss_stress[e].push_back(s.stress);
      if (!model.gauss_pore_pressure.empty())
        model.gauss_pore_pressure[e].push_back(s.pore_pressure);
    }

    /// Triangle t (quad q) has midside nodes: quadratic, or a transition element.
    bool quadratic_or_transition_triangle(const Mesh &mesh, std::size_t t)
    {
      return (t < mesh.element_order.size() && mesh.element_order[t] == 2) || is_transition_triangle(mesh, t);
    }
    bool quadratic_or_transition_quad(const Mesh &mesh, std::size_t q)
    {
      return (q < mesh.quad_order.size() && mesh.quad_order[q] == 2) || is_transition_quad(mesh, q);
    }

    /// Initial stresses of the triangles at centroids and integration points
    /// (isoparametric mapping).
    void triangle_initial_stress(const Mesh &mesh, const InitialStressField &field, AnalysisModel &model)
    {
      const std::size_t n_tri = mesh.n_triangles();
      model.element_stress.resize(n_tri);
      model.gauss_stress.resize(n_tri);
      model.gauss_points.resize(n_tri);
      if (field.has_water())
        {
          model.element_pore_pressure.resize(n_tri);
          model.gauss_pore_pressure.resize(n_tri);
        }
      for (TriangleId t = 0; t < n_tri; ++t)
        {
          const Point a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
          put_state(field.at((1.0 / 3.0) * (a + b + c)), t, model);
          // Linear: one point. With midside nodes (6-node or transition): three, mapped
          // with the variable-number-of-nodes shape functions (Bathe §5.3.1): N_m =
          // 4 l_a l_b per midside node of edge (a, b), each corner l_i less half the N_m
          // of its edges' nodes (for all three nodes, l_i (2 l_i − 1)).
          const bool curved = quadratic_or_transition_triangle(mesh, t);
          if (!curved)
            model.gauss_points[t] = {(1.0 / 3.0) * (a + b + c)};
          else
            {
              const Point  corner[3] = {a, b, c};
              const double gp[3][2]  = {{1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6}, {1.0 / 6, 2.0 / 3}};
              for (const auto &g : gp)
                {
                  const double l[3] = {1 - g[0] - g[1], g[0], g[1]};
                  double       n[3] = {l[0], l[1], l[2]};
                  Point        x{0, 0};
                  for (int k = 0; k < 3; ++k)
                    if (const VertexId m = mesh.triangle_midside[3 * t + k]; m != invalid_index)
                      {
                        const double nm = 4 * l[k] * l[(k + 1) % 3];
                        x               = x + nm * mesh.points[m];
                        n[k] -= 0.5 * nm;
                        n[(k + 1) % 3] -= 0.5 * nm;
                      }
                  for (int k = 0; k < 3; ++k)
                    x = x + n[k] * corner[k];
                  model.gauss_points[t].push_back(x);
                }
            }
          for (const Point &x : model.gauss_points[t])
            put_gauss_state(field.at(x), t, model);
        }
    }

    // Quads: the bilinear (4-node) or serendipity (8-node) map of the Gauss–Legendre
    // points of [−1, 1]², corners (−1, −1), (1, −1), (1, 1), (−1, 1) in order, the
    // midside node k on the edge from corner k to k + 1.
    void quad_initial_stress(const Mesh &mesh, const InitialStressField &field, AnalysisModel &model)
    {
      const std::size_t n_tri  = mesh.n_triangles();
      const std::size_t n_quad = mesh.n_quads();
      model.element_stress.resize(n_tri + n_quad);
      model.gauss_stress.resize(n_tri + n_quad);
      model.gauss_points.resize(n_tri + n_quad);
      if (field.has_water())
        {
          model.element_pore_pressure.resize(n_tri + n_quad);
          model.gauss_pore_pressure.resize(n_tri + n_quad);
        }
      static const double xi_c[4] = {-1, 1, 1, -1}, eta_c[4] = {-1, -1, 1, 1};
      static const double xi_m[4] = {0, 1, 0, -1}, eta_m[4] = {-1, 0, 1, 0};
      for (std::size_t q = 0; q < n_quad; ++q)
        {
          // Bilinear, or with midside nodes (8-node or transition) the variable-number-
          // of-nodes serendipity functions (Bathe §5.3.1): each midside node's function,
          // each corner's bilinear one less half those of its edges' nodes.
          const bool quadratic = quadratic_or_transition_quad(mesh, q);
          auto       map       = [&](double xi, double eta) {
            Point  x{0, 0};
            double n[4];
            for (int k = 0; k < 4; ++k)
              n[k] = 0.25 * (1 + xi * xi_c[k]) * (1 + eta * eta_c[k]);
            if (quadratic)
              for (int k = 0; k < 4; ++k)
                if (const VertexId v = mesh.quad_midside[4 * q + k]; v != invalid_index)
                  {
                    const double m = xi_m[k] == 0 ? 0.5 * (1 - xi * xi) * (1 + eta * eta_m[k])
                                                              : 0.5 * (1 + xi * xi_m[k]) * (1 - eta * eta);
                    x              = x + m * mesh.points[v];
                    n[k] -= 0.5 * m;
                    n[(k + 1) % 4] -= 0.5 * m;
                  }
            for (int k = 0; k < 4; ++k)
              x = x + n[k] * mesh.points[mesh.quads[4 * q + k]];
            return x;
          };
          const std::size_t e = n_tri + q;
          put_state(field.at(map(0, 0)), e, model);
          const std::vector<double> g = quadratic
                                            ? std::vector<double>{-std::sqrt(0.6), 0.0, std::sqrt(0.6)}
                                            : std::vector<double>{-1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};
          for (const double eta : g)
            for (const double xi : g)
              model.gauss_points[e].push_back(map(xi, eta));
          for (const Point &x : model.gauss_points[e])
            put_gauss_state(field.at(x), e, model);
        }
    }

    /// A material must select something: its region has elements, or a construct
    /// stage makes elements of it (a lining where ground was).
    void check_materials_have_elements(const Mesh &mesh, const AnalysisInput &input)
    {
      for (std::size_t i = 0; i < input.materials.size(); ++i)
        {
          const MaterialSpec &m = input.materials[i];
          bool                any =
              std::find(mesh.triangle_region.begin(), mesh.triangle_region.end(), m.region) !=
                  mesh.triangle_region.end() ||
              std::find(mesh.quad_region.begin(), mesh.quad_region.end(), m.region) != mesh.quad_region.end();
          for (const StageSpec &st : input.stages)
            any = any || (st.action == StageSpec::Action::construct && st.material == m.region);
          if (!any)
            throw InputError(
                "material " + std::to_string(i) + (m.name.empty() ? "" : " (\"" + m.name + "\")") +
                " is for region " + std::to_string(m.region) +
                ", but no element of the mesh is in that region and no construct stage makes one; "
                "check the region ids of the loops and of the materials");
        }
    }

    /// Stages: the sets, and the first stage that removes (adds) each element.
    void assign_stages(const Mesh &mesh, const Domain &domain, const AnalysisInput &input,
                       AnalysisModel &model)
    {
      const std::size_t n_tri = mesh.n_triangles();
      model.stages            = compute_stage_sets(mesh, domain, input.stages);
      model.removed_by.assign(n_tri, -1);
      model.added_by.assign(n_tri, -1);
      model.quad_removed_by.assign(mesh.n_quads(), -1);
      model.quad_added_by.assign(mesh.n_quads(), -1);
      for (std::size_t s = 0; s < model.stages.size(); ++s)
        {
          // The first stage that removes (adds) an element is the one that does.
          const bool excavate = model.stages[s].action == StageSpec::Action::excavate;
          auto       first    = [&](int &slot) {
            if (slot < 0)
              slot = static_cast<int>(s);
          };
          for (TriangleId t : model.stages[s].elements)
            first(excavate ? model.removed_by[t] : model.added_by[t]);
          for (Index q : model.stages[s].quads)
            first(excavate ? model.quad_removed_by[q] : model.quad_added_by[q]);
        }
    }
  } // namespace

  AnalysisModel interpolate_analysis(const Mesh &mesh, const Domain &domain, const AnalysisInput &input)
  {
    AnalysisModel model;
    model.nodal_forces.assign(mesh.n_vertices(), Point{});
    const EdgeMidside mids = edge_midside(mesh);
    interpolate_fixities(mesh, input, mids, model);
    interpolate_distributed_loads(mesh, domain, input, mids, model);
    interpolate_point_loads(mesh, domain, input, mids, model);
    for (const Point &f : model.nodal_forces)
      model.nodal_total = model.nodal_total + f;
    if (input.initial_stress.kind != InitialStressSpec::Kind::none)
      {
        if (const auto problem = check_initial_stress(input.initial_stress, input.materials, domain))
          {
            Location loc;
            loc.where = problem->where;
            throw InputError(problem->path + ": " + problem->message, loc);
          }
        const InitialStressField field(input.initial_stress, mesh, input.materials);
        triangle_initial_stress(mesh, field, model);
        quad_initial_stress(mesh, field, model);
      }
    assign_stages(mesh, domain, input, model);
    check_materials_have_elements(mesh, input);
    return model;
  }
} // namespace afd
