// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Higher-order elements (§7): 6-node triangles and 8-node quadrilaterals from a linear
// mesh, by one midside node per edge.
//
// Specificities of this implementation:
// - Edges are found through a hash of their sorted end points, so a midside node is
//   made once and shared by both elements of the edge (the mesh stays conforming).
// - A midside node on an input segment that follows a curve goes on the curve at the
//   arc-length midpoint of the edge's ends (their arc lengths by projection), so the
//   element edge interpolates the true boundary; elsewhere it is the chord midpoint.
// - Regions choose their order (AnalysisInput::order_of). Where a linear element meets
//   a quadratic one, the order of the shared edge is raised on the linear side too: the
//   linear element takes the quadratic neighbour's midside node on that edge and
//   becomes a transition element (order 1 with midside nodes on some edges: 4- or
//   5-node triangles, 5- to 7-node quads), the variable-number-of-nodes elements of
//   Bathe, Finite Element Procedures (1996), §5.3.1. Their shape functions are the
//   linear ones with N_m = 4 λ_a λ_b (triangles) or the serendipity midside function
//   (quads) for each midside node m of edge (a, b), and N_a, N_b each less N_m / 2, so
//   the field along the shared edge is the quadratic one on both sides: the mesh is
//   conforming, with the same nodes on both sides of every interface.
#include <afd/analysis/analysis.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <unordered_map>

namespace afd
{
  namespace
  {
    bool has_midside(const std::vector<std::uint8_t> &order, const std::vector<VertexId> &midside,
                     std::size_t c, std::size_t corners)
    {
      if (c >= order.size() || order[c] != 1 || midside.size() < corners * (c + 1))
        return false;
      for (std::size_t k = 0; k < corners; ++k)
        if (midside[corners * c + k] != invalid_index)
          return true;
      return false;
    }
  } // namespace

  bool is_transition_triangle(const Mesh &mesh, std::size_t t)
  {
    return has_midside(mesh.element_order, mesh.triangle_midside, t, 3);
  }

  bool is_transition_quad(const Mesh &mesh, std::size_t q)
  {
    return has_midside(mesh.quad_order, mesh.quad_midside, q, 4);
  }

  int AnalysisInput::order_of(int region) const
  {
    for (const MaterialSpec &m : materials)
      if (m.region == region)
        return m.order;
    return default_order;
  }

  /// Arc length of point p along segment s from its a (p is on the segment).
  double arc_length_on_segment(const Domain &domain, SegmentId s, Point p)
  {
    const Segment &sg = domain.segments[s];
    const Point    A = domain.points[sg.a], B = domain.points[sg.b];
    if (p == A)
      return 0.0;
    const double L = domain.segment_length(s);
    if (p == B)
      return L;
    if (sg.curve != invalid_index)
      return domain.curves[sg.curve].project(p);
    return std::clamp(dot(p - A, B - A) / distance(A, B), 0.0, L);
  }

  void make_higher_order(Mesh &mesh, const Domain &domain, const AnalysisInput &input)
  {
    const std::size_t n_tri = mesh.n_triangles(), n_quad = mesh.n_quads();
    bool              any = false;
    for (std::size_t t = 0; t < n_tri && !any; ++t)
      any = input.order_of(mesh.triangle_region.empty() ? 0 : mesh.triangle_region[t]) == 2;
    for (std::size_t q = 0; q < n_quad && !any; ++q)
      any = input.order_of(mesh.quad_region.empty() ? 0 : mesh.quad_region[q]) == 2;
    if (!any)
      return;

    std::unordered_map<std::uint64_t, SegmentId> edge_segment;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      edge_segment.emplace(edge_key(e.a, e.b), e.segment);
    std::unordered_map<std::uint64_t, VertexId> midside;
    midside.reserve(3 * n_tri + 4 * n_quad);
    const bool curves = !domain.curves.empty();
    if (curves && mesh.vertex_curve.size() != mesh.points.size())
      mesh.vertex_curve.resize(mesh.points.size(), invalid_index);
    if (mesh.vertex_flags.size() != mesh.points.size())
      mesh.vertex_flags.resize(mesh.points.size(), 0);

    auto node_on = [&](VertexId a, VertexId b) {
      const std::uint64_t key = edge_key(a, b);
      if (const auto it = midside.find(key); it != midside.end())
        return it->second;
      Point        p     = 0.5 * (mesh.points[a] + mesh.points[b]);
      Index        curve = invalid_index;
      std::uint8_t flags = 0;
      if (const auto it = edge_segment.find(key); it != edge_segment.end())
        {
          flags             = vertex_boundary;
          const SegmentId s = it->second;
          if (s < domain.segments.size() && domain.segments[s].curve != invalid_index)
            {
              curve           = domain.segments[s].curve;
              const double sa = arc_length_on_segment(domain, s, mesh.points[a]);
              const double sb = arc_length_on_segment(domain, s, mesh.points[b]);
              p               = domain.curves[curve].point_at(0.5 * (sa + sb));
            }
        }
      const VertexId v = static_cast<VertexId>(mesh.points.size());
      mesh.points.push_back(p);
      mesh.vertex_flags.push_back(flags);
      if (curves)
        mesh.vertex_curve.push_back(curve);
      midside.emplace(key, v);
      return v;
    };

    // Order 2 where the cell's region asks for it: the order, and one node on each
    // edge (v_k, v_{k+1}) of the cells with `corners` corners.
    auto make_quadratic = [&](std::size_t n, std::size_t corners, const std::vector<VertexId> &cells,
                              const std::vector<int> &region, std::vector<std::uint8_t> &order,
                              std::vector<VertexId> &midsides) {
      for (std::size_t c = 0; c < n; ++c)
        if (input.order_of(region.empty() ? 0 : region[c]) == 2)
          {
            order[c] = 2;
            for (std::size_t k = 0; k < corners; ++k)
              midsides[corners * c + k] =
                  node_on(cells[corners * c + k], cells[corners * c + (k + 1) % corners]);
          }
    };
    mesh.element_order.assign(n_tri, 1);
    mesh.triangle_midside.assign(3 * n_tri, invalid_index);
    make_quadratic(n_tri, 3, mesh.triangles, mesh.triangle_region, mesh.element_order, mesh.triangle_midside);
    if (n_quad > 0)
      {
        mesh.quad_order.assign(n_quad, 1);
        mesh.quad_midside.assign(4 * n_quad, invalid_index);
        mesh.quad_centre.assign(n_quad, invalid_index);
        make_quadratic(n_quad, 4, mesh.quads, mesh.quad_region, mesh.quad_order, mesh.quad_midside);
      }
    // Transition elements: a linear element takes the node of each of its edges that a
    // quadratic element made (the map holds only those).
    auto raise_interface_edges = [&](std::size_t n, std::size_t corners, const std::vector<VertexId> &cells,
                                     const std::vector<std::uint8_t> &order,
                                     std::vector<VertexId>           &midsides) {
      for (std::size_t c = 0; c < n; ++c)
        if (order[c] == 1)
          for (std::size_t k = 0; k < corners; ++k)
            if (const auto it =
                    midside.find(edge_key(cells[corners * c + k], cells[corners * c + (k + 1) % corners]));
                it != midside.end())
              midsides[corners * c + k] = it->second;
    };
    raise_interface_edges(n_tri, 3, mesh.triangles, mesh.element_order, mesh.triangle_midside);
    if (n_quad > 0)
      raise_interface_edges(n_quad, 4, mesh.quads, mesh.quad_order, mesh.quad_midside);
  }
} // namespace afd
