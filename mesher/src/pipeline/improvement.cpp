// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file improvement.cpp
/// Stage 6 of the pipeline: the quality-improvement rounds (improvement.h).
///
/// Specificities of this implementation: a round does no local surgery on the mesh;
/// it only chooses the free nodes of the next round, and the pipeline triangulates and
/// smooths them again from the boundary triangulation. A round is kept only if it
/// leaves fewer bad triangles than the best so far (mesher.cpp). The smallest angle is
/// smallest_angle() of quality.h, the same atan2 of every corner as the quality
/// measures.

#include <afd/pipeline/improvement.h>
#include <afd/pipeline/quality.h>

#include <cmath>
#include <cstdint>

namespace afd
{
  std::size_t count_bad_triangles(const Mesh &m, double min_angle_deg)
  {
    const double limit = min_angle_deg * M_PI / 180.0;
    std::size_t  n     = 0;
    for (TriangleId t = 0; t < m.n_triangles(); ++t)
      {
        int k = 0;
        if (smallest_angle(m, t, k) < limit)
          ++n;
      }
    return n;
  }

  std::size_t remove_bad_nodes(const Mesh &mesh, double min_angle_deg, std::vector<Point> &interior)
  {
    // A triangle whose smallest angle is below the target has a short edge opposite
    // that angle. If both ends of the edge are free nodes, they merge at its midpoint;
    // if one is, that node goes (it sits too close to the boundary). A triangle of
    // boundary nodes only is left alone: its angle comes from the input (a small
    // input angle or a narrow passage).
    const double              limit = min_angle_deg * M_PI / 180.0;
    const std::size_t         n     = mesh.n_vertices();
    std::vector<std::uint8_t> state(n, 0); // 1 = removed, 2 = moved (fixed this round)
    std::vector<Point>        pos       = mesh.points;
    std::size_t               n_changed = 0;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        int          k     = 0;
        const double angle = smallest_angle(mesh, t, k);
        if (angle >= limit)
          continue;
        // The short edge is opposite vertex k: (k+1, k+2).
        const VertexId p = mesh.triangles[3 * t + (k + 1) % 3], q = mesh.triangles[3 * t + (k + 2) % 3];
        const bool     p_free = !(mesh.vertex_flags[p] & vertex_boundary),
                   q_free     = !(mesh.vertex_flags[q] & vertex_boundary);
        if (state[p] || state[q])
          continue;
        if (p_free && q_free)
          {
            pos[p]   = 0.5 * (mesh.points[p] + mesh.points[q]);
            state[p] = 2;
            state[q] = 1;
            ++n_changed;
          }
        else if (p_free || q_free)
          {
            state[p_free ? p : q] = 1;
            ++n_changed;
          }
        else
          {
            // Both ends on the boundary: the apex is the free node that is too close
            // to the boundary edge, if it is free.
            const VertexId apex = mesh.triangles[3 * t + k];
            if (!(mesh.vertex_flags[apex] & vertex_boundary) && !state[apex])
              {
                state[apex] = 1;
                ++n_changed;
              }
          }
      }
    interior.clear();
    for (VertexId v = 0; v < n; ++v)
      if (!(mesh.vertex_flags[v] & vertex_boundary) && state[v] != 1)
        interior.push_back(pos[v]);
    return n_changed;
  }
} // namespace afd
