// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file boundary_nodes.h
/// Stage 2 of the pipeline (§3.2): nodes along every input segment, by the
/// predictor–corrector of eq. (3) and the discrepancy distribution of eq. (4).
/// Input vertices are kept; a segment shared by two sub-domains is discretised once.
#pragma once

#include <afd/domain/geometry.h>
#include <afd/sizing/size_field.h>

#include <vector>

namespace afd
{
  class NarrowGaps;

  struct BoundaryNodes
  {
    /// Domain::points first (same ids), then the new nodes.
    std::vector<Point> points;
    /// For each point: the input segment it lies inside, or invalid_index for input points.
    std::vector<SegmentId> point_segment;
    /// For each point: the curve (Domain::curves index) it lies on, or invalid_index
    /// (straight segments; an input point gets the curve of the first curved segment
    /// that ends at it). Empty when the domain has no curves. Mesh::vertex_curve.
    std::vector<Index> point_curve;

    /// The pieces between consecutive nodes of each input segment, in segment order and
    /// along each segment from its a to its b.
    struct Piece
    {
      VertexId  a, b;
      SegmentId segment;
    };
    std::vector<Piece> pieces;
    /// True if BoundaryNodeOptions::max_nodes stopped the placement: incomplete.
    bool over_budget = false;
  };

  struct BoundaryNodeOptions
  {
    /// Safety cap on the nodes of one segment (iteration budget); exceeding it throws
    /// BudgetError naming the segment.
    std::size_t max_nodes_per_segment = 50'000'000;
    /// If > 0, a curved segment gets at least as many pieces as its total turning
    /// (the angle its tangent sweeps) divided by this, equal in arc length when the
    /// sizes ask for fewer: the coarse triangles of all-quad regions (twice h) would
    /// otherwise mesh a small circle with chords of 120° whose split into quads has no
    /// convex place for the arc's midpoint. 0 = the sizes alone (§3.2).
    double max_turn_deg = 0.0;
    /// If set, the segments it affects() are marched with the smaller of h and its
    /// bound() (narrow_gaps.h: pieces as short as the gaps they face); the others as
    /// without it. Must outlive the call.
    const NarrowGaps *gaps = nullptr;
    /// If > 0, the placement stops once it has more nodes than this and returns
    /// what it has with BoundaryNodes::over_budget set (the caller discards it).
    std::size_t max_nodes = 0;
  };

  /// Loop l of the domain as the polygon of its boundary nodes (the chords the
  /// triangulation holds): the inside test that agrees exactly with the boundary
  /// triangulation's components when segments are curved.
  std::vector<Point> loop_node_polygon(const Domain &domain, const BoundaryNodes &nodes, std::size_t l);

  BoundaryNodes place_boundary_nodes(const Domain &domain, const SizeField &size,
                                     const BoundaryNodeOptions &options = {});
} // namespace afd
