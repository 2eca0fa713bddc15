// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file smoothing.h
/// Stage 5 of the pipeline (the paper's §5): area-weighted centroid smoothing of the
/// interior nodes, eqs. (9)–(11), with Delaunay edge flips between passes. The smoothing
/// of mixed meshes after the quad conversion is in <afd/quads/mixed_smoothing.h>.
#pragma once

#include <afd/core/mesh.h>
#include <afd/core/progress.h>

#include <vector>

namespace afd
{
  struct SmoothingOptions
  {
    /// Passes of eq. (9) (the paper found three to four sufficient). Followed by the
    /// equilateral passes below, two are enough: more of eq. (9) only drifts nodes of
    /// graded meshes towards the larger elements.
    unsigned max_iterations = 2;
    /// Stop when the largest move is below this fraction of the local edge length.
    double tolerance = 1e-3;
    /// Restore the (constrained) Delaunay property by edge flips between passes, and
    /// after the passes clean the topology up: flips towards six triangles at every
    /// interior vertex, each round followed by equilateral passes around the flips
    /// (smoothing.cpp; the mesh is then not Delaunay everywhere). false keeps the
    /// triangulation's topology.
    bool flips = true;
    /// Accept a move only if the worst triangle around the node does not get worse
    /// (mean ratio 4√3·A/Σl²), unless it stays above 0.8. Plain centroid smoothing
    /// (false: the paper's eq. (9) alone) drifts nodes towards the larger elements of
    /// graded meshes and can lower the minimum angle after a few passes.
    bool keep_worst_shape = true;
    /// Passes after those of eq. (9) that move each node to the mean of the apexes of
    /// the equilateral triangles on the opposite edges of its star (0 = the paper's
    /// smoothing alone).
    unsigned equilateral_iterations = 8;
    /// Boundary nodes strictly inside straight input segments slide along their
    /// segment (input points and nodes on curves never move).
    bool slide_boundary = true;
    /// Mixed meshes only (smooth_mixed and friends; smooth() ignores them): the quad
    /// merge's limits held through the re-smoothing. A move is refused if it takes a
    /// quad that is strictly convex with every angle within 90° ± quad_max_angle_deviation_deg
    /// (and f_Q ≤ quad_max_quality, eq. (7), when that is > 0) out of it; 0 = no limit.
    /// convert_to_quads sets them from QuadOptions for the quads of mixed regions.
    double quad_max_angle_deviation_deg = 0.0;
    double quad_max_quality             = 0.0;
    /// The regions (Mesh::quad_region, sorted) whose quads the limit holds for; empty =
    /// every quad.
    std::vector<int> quad_limit_regions = {};
  };

  struct SmoothingReport
  {
    unsigned    iterations    = 0;
    double      last_max_move = 0.0; ///< relative to the local mean edge length
    std::size_t n_flips       = 0;
    std::size_t n_rejected    = 0; ///< moves refused because they would invert an element
    /// Moves refused because they would worsen the worst triangle (keep_worst_shape).
    std::size_t n_not_improving = 0;
    /// Edge flips of the topological clean-up (valence_rounds).
    std::size_t n_valence_flips = 0;
  };

  /// Moves every vertex without vertex_boundary to the area-weighted centroid of its
  /// surrounding elements (eq. (9)), never inverting an element. Keeps topology except
  /// for flips of unconstrained edges; keeps `neighbors` valid.
  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options = {});
  /// As above, with the topological clean-up after the passes (SmoothingOptions::flips)
  /// only if `clean_up_topology`. The pipeline leaves it out when quads follow: the
  /// conversion pairs the Delaunay triangles better (all-quad plate: mean f_Q 0.615
  /// without, 0.633 with it). `progress` gets the fraction of the passes done, about
  /// every 1 % (a pass counts its vertices; the clean-up is the last share).
  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options, bool clean_up_topology,
                         const StageProgress &progress = {});

  /// Area and centroid of a simple polygon.
  struct AreaCentroid
  {
    double area = 0.0; ///< positive for counter-clockwise vertices
    Point  centroid;
  };

  /// eqs. (10)–(11): area and centroid of the polygon with `n` vertices, for any n ≥ 3
  /// (triangles and quads alike). @pre the vertices are counter-clockwise and the area
  /// is not zero (the centroid is not finite otherwise).
  AreaCentroid polygon_area_centroid(const Point *vertices, std::size_t n);

  /// Lawson flips until every unconstrained interior edge (constrained_edge == 0, a
  /// neighbour on both sides, both triangles in the same region) is locally Delaunay
  /// (exact incircle). Never flips into an inverted triangle. Keeps `triangles`
  /// counter-clockwise and `neighbors` and `constrained_edge` consistent.
  /// @pre `neighbors` is valid. @return the number of flips.
  std::size_t flip_to_delaunay(Mesh &mesh);
} // namespace afd
