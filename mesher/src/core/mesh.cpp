// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
#include <afd/core/mesh.h>

#include <algorithm>

namespace afd
{
  double Mesh::triangle_area(TriangleId t) const
  {
    const Point a = vertex(t, 0), b = vertex(t, 1), c = vertex(t, 2);
    return 0.5 * cross(b - a, c - a);
  }

  double Mesh::total_area() const
  {
    // Compensated (Kahan) sum: a million small areas otherwise lose digits.
    double sum = 0.0, carry = 0.0;
    for (TriangleId t = 0; t < n_triangles(); ++t)
      {
        const double y = triangle_area(t) - carry;
        const double s = sum + y;
        carry          = (s - sum) - y;
        sum            = s;
      }
    return sum;
  }

  void compute_neighbors(Mesh &mesh)
  {
    const std::size_t n_half = mesh.triangles.size();
    mesh.neighbors.assign(n_half, invalid_index);
    // Sort half-edges by (min, max) vertex so twins are adjacent: O(n log n), no hashing.
    struct HalfEdge
    {
      VertexId lo, hi;
      Index    slot;
    };
    std::vector<HalfEdge> edges(n_half);
    for (Index i = 0; i < n_half; ++i)
      {
        const VertexId a = mesh.triangles[i];
        const VertexId b = mesh.triangles[i % 3 == 2 ? i - 2 : i + 1];
        edges[i]         = {std::min(a, b), std::max(a, b), i};
      }
    std::sort(edges.begin(), edges.end(),
              [](const HalfEdge &x, const HalfEdge &y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
    for (std::size_t i = 0; i + 1 < edges.size(); ++i)
      if (edges[i].lo == edges[i + 1].lo && edges[i].hi == edges[i + 1].hi)
        {
          mesh.neighbors[edges[i].slot]     = edges[i + 1].slot / 3;
          mesh.neighbors[edges[i + 1].slot] = edges[i].slot / 3;
          ++i;
        }
  }

  std::size_t drop_unused_vertices(Mesh &mesh)
  {
    std::vector<VertexId> map(mesh.n_vertices(), invalid_index);
    const auto            mark = [&](const std::vector<VertexId> &ids) {
      for (const VertexId v : ids)
        if (v != invalid_index)
          map[v] = 0;
    };
    for (const auto *ids :
         {&mesh.triangles, &mesh.quads, &mesh.triangle_midside, &mesh.quad_midside, &mesh.quad_centre})
      mark(*ids);
    VertexId next = 0;
    for (VertexId &m : map)
      if (m == 0)
        m = next++;
    const std::size_t n_removed = mesh.n_vertices() - next;
    if (n_removed == 0)
      return 0;
    for (VertexId v = 0; v < mesh.n_vertices(); ++v)
      if (map[v] != invalid_index)
        {
          mesh.points[map[v]]       = mesh.points[v];
          mesh.vertex_flags[map[v]] = mesh.vertex_flags[v];
          if (!mesh.vertex_curve.empty())
            mesh.vertex_curve[map[v]] = mesh.vertex_curve[v];
        }
    mesh.points.resize(next);
    mesh.vertex_flags.resize(next);
    if (!mesh.vertex_curve.empty())
      mesh.vertex_curve.resize(next);
    for (auto *ids : {&mesh.triangles, &mesh.quads, &mesh.triangle_midside, &mesh.quad_midside,
                      &mesh.quad_centre, &mesh.input_vertex})
      for (VertexId &v : *ids)
        if (v != invalid_index)
          v = map[v];
    for (BoundaryEdge &e : mesh.boundary_edges)
      e.a = map[e.a], e.b = map[e.b];
    return n_removed;
  }
} // namespace afd
