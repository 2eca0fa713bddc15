// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file improvement.h
/// Stage 6 of the pipeline: the quality-improvement rounds. After a triangulation
/// (stage 4) and smoothing (stage 5), the free nodes that make triangles with a
/// smallest angle below the target are merged or removed, and the pipeline
/// triangulates and smooths the remaining nodes again.
#pragma once

#include <afd/core/mesh.h>

#include <vector>

namespace afd
{
  /// Number of triangles whose smallest angle is below `min_angle_deg` degrees.
  std::size_t count_bad_triangles(const Mesh &mesh, double min_angle_deg);

  /// The free (non-boundary) nodes for the next round: for each triangle whose
  /// smallest angle is below `min_angle_deg`, the short edge opposite it loses a free
  /// end (two free ends merge at the midpoint, one free end goes); a triangle whose
  /// short edge has two boundary ends loses its apex if that is free. Each node is
  /// changed at most once a round. `interior` receives the free nodes kept (moved ones
  /// at their new position), in vertex order.
  /// @return the number of changes (merges and removals).
  std::size_t remove_bad_nodes(const Mesh &mesh, double min_angle_deg, std::vector<Point> &interior);
} // namespace afd
