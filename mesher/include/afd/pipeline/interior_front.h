// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file interior_front.h
/// Stage 3 of the pipeline (§3.3): interior nodes by an advancing front of points.
#pragma once

#include <afd/core/progress.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <vector>

namespace afd
{
  struct FrontOptions
  {
    /// A candidate closer than spacing·h to an interior node is merged with it
    /// (moved to the average position); closer than spacing·h to a boundary node or
    /// boundary segment, it is discarded (§3.3).
    double spacing = 0.75;
    /// How far a merged node moves towards the candidate: 0.5 is the paper's average
    /// position (§3.3); 0 (the default) keeps the node where it is. Averaging perturbs
    /// every lattice node a little, the perturbations add up layer after layer and the
    /// rows of a uniform field melt after some layers.
    double merge_move = 0.0;
    /// Where the candidate goes on the bisector of AB. false: eq. (5), the triangle
    /// whose circumscribed circle has the paper's diameter h. true (the default): the
    /// isosceles triangle whose two new edges have length h (at most a right angle at
    /// the candidate). Equal for |AB| = h; they differ in how an error in |AB| moves
    /// the candidate: with eq. (5) a longer AB gives a lower apex (∂d/∂|AB| ≈ −0.89),
    /// which makes the row-by-row growth of a uniform front unstable — a zig-zag
    /// perturbation grows by ≈ 1.75 per layer, so round-off becomes visible after
    /// enough layers and the lattice melts in the middle of large domains; with equal
    /// legs (∂d/∂|AB| = −1/(2√3)) the linearised growth factor is exactly 1.
    bool equal_legs = true;
    /// Iteration budget: front segments processed at most this many times the
    /// estimated node count, plus a fixed allowance (BudgetError beyond).
    double budget_factor = 50.0;
    /// Where input vertices make boundary pieces shorter than h, the size grows away
    /// from them at this rate (|∇h| ≤ boundary_growth); see boundary_size.h.
    double boundary_growth = 0.3;
    /// Whether the size is pulled down next to such input vertices at all (the
    /// boundary-graded field of boundary_size.h); false = the size field as given, as
    /// in the paper.
    bool boundary_grading = true;
  };

  /// A front segment a → b with the domain on its left.
  struct FrontSegment
  {
    VertexId a, b;
  };

  /// Generates the interior nodes of the labelled part of `boundary_cdt` (the
  /// constrained triangulation of the boundary nodes, labelled by region), starting
  /// from the constrained edges as the initial front. Returns the new points.
  /// `progress` gets the nodes made over the estimated count, about every 1 %.
  /// @throws BudgetError when the front processes more segments than its budget.
  std::vector<Point> generate_interior_nodes(const Triangulation &boundary_cdt, const SizeField &size,
                                             const FrontOptions &options, const StageProgress &progress = {});
} // namespace afd
