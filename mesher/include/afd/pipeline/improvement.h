// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file improvement.h
/// Stage 6 of the pipeline: the quality-improvement rounds. After a triangulation
/// (stage 4) and smoothing (stage 5), the free nodes that make triangles with a
/// smallest angle below the target are merged or removed, and the pipeline
/// triangulates and smooths the remaining nodes again. After the rounds, a local
/// repair of the triangles still below the target (repair_small_angles).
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

  /// What repair_small_angles() did.
  struct AngleRepairReport
  {
    std::size_t n_input_angles      = 0; ///< bad triangles left alone: the domain's own angle
    std::size_t n_attempts          = 0; ///< bad triangles tried (in all sweeps)
    std::size_t n_repairs           = 0; ///< attempts that changed the mesh
    std::size_t n_steiner_points    = 0; ///< vertices added (edge splits kept)
    std::size_t n_boundary_splits   = 0; ///< of them, boundary nodes splitting a border edge
    std::size_t n_boundary_slides   = 0; ///< kept moves of boundary nodes along their segments
    std::size_t n_boundary_removals = 0; ///< boundary nodes removed (an edge on the segment collapsed)
  };

  /// Local surgery on the triangles whose smallest angle is below `min_angle_deg`,
  /// except where that angle is the domain's own (the corner lies in a sector between
  /// input segments, or the border of the mesh, narrower than the target): moves of
  /// their free vertices (the smallest angles of the star as far above the target as a
  /// compass search finds), edge flips, and Steiner points (the longest edge split, up
  /// to three in one attempt). A change is kept only if it lowers the total shortfall
  /// below the target of the triangles it touches without lowering their worst angle
  /// (unless that stays at the target). The mesh need not have neighbours (they are
  /// computed); it is left with consistent neighbours and constraint flags. Without
  /// `split_boundary`, input segments, boundary nodes and regions are kept and new
  /// vertices are interior (flags 0, no curve). With it, the boundary nodes inside
  /// straight input segments may also change: slid along the segment, removed (the
  /// edge to a neighbour on the segment collapsed; the vertices and triangles are then
  /// numbered anew) or added at the midpoint of a triangle's longest border edge, with
  /// Mesh::boundary_edges following; input points never move. Not for the parts of a
  /// decomposed domain, whose borders must keep matching.
  AngleRepairReport repair_small_angles(Mesh &mesh, double min_angle_deg, bool split_boundary = false);
} // namespace afd
