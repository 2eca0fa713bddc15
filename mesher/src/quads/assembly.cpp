// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Part of stage 7 of the pipeline (quadrilaterals, the paper's §5): the merged mesh.
// Each matched pair becomes a quad (Figure 7(a)); a triangle whose three neighbours are
// all free becomes, with them, three quads around the centroid of their hexagon
// (Figure 7(b)), if those quads are within the limit.
#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/pipeline/smoothing.h>

#include "core/huge_pages.h"
#include "quads/conversion.h"

namespace afd::detail
{
  void QuadConversion::merge_pairs()
  {
    detail::assign_huge(used, n_t, std::uint8_t(0));
    detail::reserve_huge(new_quads, 4 * (n_t / 2 + 1));
    if (any_split)
      detail::reserve_huge(quad_slots, n_t / 2 + 1);
    // New nodes: at most one per edge and one per element (reserved once rather than
    // grown by reallocation).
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
  }

  // Triangle t = (a, b, c) with free neighbours apexes d (across ab), e (bc), f (ca) and
  // the centroid g of the hexagon adbecf → quads (a, d, b, g), (b, e, c, g), (c, f, a, g).
  void QuadConversion::make_patches()
  {
    if (!options.patches)
      return;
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
                 !mesh.constrained_edge[3 * t + k] && mesh.triangle_region[nb[k]] == mesh.triangle_region[t];
            if (ok)
              {
                const Index s = twin_slot(mesh, nb[k], mesh.triangles[3 * t + k],
                                          mesh.triangles[next_triangle_slot(3 * t + k)]);
                nb_slot[k]    = s;
                apex[k]       = mesh.triangles[previous_triangle_slot(s)];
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
            const VertexId q[4] = {v[k], apex[k], mesh.triangles[next_triangle_slot(3 * t + k)], gi};
            new_quads.insert(new_quads.end(), q, q + 4);
            new_quad_region.push_back(mesh.triangle_region[t]);
            used[nb[k]] = 1;
            if (any_split)
              quad_slots.push_back(nb_slot[k]);
          }
        used[t] = 1;
        ++report.n_patches;
      }
  }
} // namespace afd::detail
