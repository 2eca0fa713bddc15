// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file mixed_smoothing.h
/// Part of stage 7 of the pipeline (quadrilaterals, the paper's §5): the smoothing of
/// eq. (9) for mixed meshes of triangles and quads, which the paper applies a second
/// time after the conversion, and shape passes towards right-angled quads.
#pragma once

#include <afd/core/mesh.h>
#include <afd/pipeline/smoothing.h>

#include <vector>

namespace afd
{
  /// The smoothing of eq. (9) for a mixed mesh (triangles and quads), as the paper
  /// applies it a second time after converting to quadrilaterals (§5): every free vertex
  /// (not vertex_boundary, not on the mesh border) moves to the area-weighted centroid of
  /// its elements, never inverting a triangle nor making a quad non-convex (exact
  /// orient2d); with `keep_worst_shape`, never making the worst element of its star
  /// worse unless it stays good. No flips (`flips` and `equilateral_iterations` are
  /// ignored). Topology is unchanged.
  SmoothingReport smooth_mixed(Mesh &mesh, const SmoothingOptions &options = {});

  /// Shape passes for a mixed mesh, after smooth_mixed (what the equilateral passes are
  /// to smooth()): every free vertex moves to the mean of its elements' ideal positions
  /// for it — for a triangle the apex of the equilateral triangle on the opposite edge,
  /// for a quad the corner of the square whose diagonal joins the vertex's two
  /// neighbours in the quad, blended 0.55 : 0.45 with the corner that makes the quad a
  /// parallelogram (which keeps its size). With `slide_boundary`, nodes strictly inside
  /// straight input segments slide along them. Never inverts a triangle nor makes a quad non-convex
  /// (exact orient2d); with `keep_worst_shape`, a move never makes the worst element of
  /// the star worse (quads by their worst angle, min sin θ; triangles by mean ratio)
  /// unless it stays ≥ 0.8. `n_passes` passes at most, fewer once the largest move is
  /// below `tolerance`; `max_iterations`, `flips` and `equilateral_iterations` are
  /// ignored. Topology is unchanged.
  SmoothingReport smooth_mixed_shapes(Mesh &mesh, unsigned n_passes, const SmoothingOptions &options = {});

  /// smooth_mixed, then smooth_mixed_shapes with `n_shape_passes` passes, on one vertex
  /// adjacency (what convert_to_quads re-smooths with). Both visit only the vertices
  /// whose star changed since their last visit, which gives the same result as
  /// visiting all of them.
  SmoothingReport smooth_mixed_all(Mesh &mesh, unsigned n_shape_passes, const SmoothingOptions &options = {});

  /// smooth_mixed_all on the sub-mesh of the listed quads and triangles: for a
  /// smoothed mesh after a local change. Vertices with an element outside the list stay
  /// where they are; the cost is that of the list, not of the mesh.
  SmoothingReport smooth_mixed_region(Mesh &mesh, const std::vector<Index> &quads,
                                      const std::vector<TriangleId> &triangles, unsigned n_shape_passes,
                                      const SmoothingOptions &options = {});
} // namespace afd
