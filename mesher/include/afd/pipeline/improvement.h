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
    std::size_t n_input_angles    = 0; ///< bad triangles left alone: the domain's own angle
    std::size_t n_attempts        = 0; ///< bad triangles tried (in all sweeps)
    std::size_t n_repairs         = 0; ///< attempts that changed the mesh
    std::size_t n_steiner_points  = 0; ///< vertices added (edge splits kept)
    std::size_t n_boundary_splits = 0; ///< of them, boundary nodes splitting a border edge
  };

  /// Local surgery on the triangles whose smallest angle is below `min_angle_deg`,
  /// except where that angle is the domain's own (the corner lies in a sector between
  /// input segments, or the border of the mesh, narrower than the target): moves of
  /// their free vertices (the smallest angles of the star as far above the target as a
  /// compass search finds), edge flips, and a Steiner point splitting the longest edge.
  /// A change is kept only if it lowers the total shortfall below the target of the
  /// triangles it touches without lowering their worst angle (unless that stays at
  /// the target). Input segments, boundary nodes and regions are kept; new vertices
  /// are interior (flags 0, no curve), but for the boundary splits below. The mesh need not have neighbours
  /// (they are computed); it is left with consistent neighbours and constraint flags. With `split_boundary`,
  /// a triangle still below the target may also get a boundary node at the midpoint of its longest edge on
  /// the border of the mesh (straight input segments only; Mesh::boundary_edges split with it), with flips
  /// and moves round it: not for the parts of a decomposed domain, whose borders must
  /// keep matching.
  AngleRepairReport repair_small_angles(Mesh &mesh, double min_angle_deg, bool split_boundary = false);
} // namespace afd
