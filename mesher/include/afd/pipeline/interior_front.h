// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file interior_front.h
/// Stage 3 of the pipeline (§3.3): interior nodes by an advancing front of points.
#pragma once

#include <afd/core/progress.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <string>
#include <vector>

namespace afd
{
  /// How stage 3 places the interior nodes.
  enum class FrontMethod
  {
    /// The paper's advancing front of points (§3.3, eq. (5)), then one triangulation
    /// of all nodes (stage 4).
    advancing_front,
    /// Frontal Delaunay insertion (Rebay 1993, as Gmsh's Frontal-Delaunay): each node
    /// placed on the Voronoi segment of a front edge of the triangulation so far and
    /// inserted at once (frontal_delaunay.cpp).
    frontal_delaunay
  };

  /// The method's name as the command line, the JSON input and Python spell it:
  /// "advancing-front" or "frontal-delaunay"; false (and `method` unchanged) for any other.
  inline bool parse_front_method(const std::string &name, FrontMethod &method)
  {
    if (name != "advancing-front" && name != "frontal-delaunay")
      return false;
    method = name == "frontal-delaunay" ? FrontMethod::frontal_delaunay : FrontMethod::advancing_front;
    return true;
  }

  inline const char *front_method_name(FrontMethod method)
  {
    return method == FrontMethod::frontal_delaunay ? "frontal-delaunay" : "advancing-front";
  }

  struct FrontOptions
  {
    /// How the interior nodes are placed (advancing_front: the paper's).
    FrontMethod method = FrontMethod::advancing_front;
    /// frontal_delaunay only: a triangle is done when its circumradius is below this
    /// times that of the equilateral triangle of edge h (Gmsh's 0.5·√2 h is 1.22×).
    double accept_ratio = 1.22;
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
    /// Where such a piece is at least 0.85 h / boundary_step long, the size next to it
    /// steps straight to 0.85 h instead of growing from the piece's length: the edges
    /// of the first layer are then already within [0.7, 1.4] h of the user's field (the
    /// layered tunnel: 88 % → 95 % of the edges). 1 = always grade; in [1, 10]. Not
    /// for the boundary nodes next to such pieces (they grade, or the junction gets a
    /// sliver) and not where the triangles are made coarser to be split into quads
    /// (QuadOptions::triangle_size_factor: all-quad plate f_Q 0.615 → 0.629 with it).
    double boundary_step = 2.0;
    /// Whether the size is pulled down next to such input vertices at all (the
    /// boundary-graded field of boundary_size.h); false = the size field as given, as
    /// in the paper.
    bool boundary_grading = true;
    /// Where an input segment faces another across a gap of width d narrower than h
    /// (holes close together or touching, a hole close to the outer boundary, a wedge
    /// between segments meeting at less than 35°), its boundary nodes are placed at
    /// most gap_factor · d apart (narrow_gaps.h), so that the triangles across the gap
    /// can keep 30°; the interior then follows them (boundary_grading). 0 = off (as in
    /// the paper); else in [0.25, 4].
    double gap_factor = 1.0;
    /// The budget of that bound: it is applied only if it adds at most gap_budget
    /// times the boundary nodes placed without it, else refused and reported
    /// (MeshResult::n_gap_nodes_refused): an input full of near-touching constraints
    /// would otherwise multiply the mesh (a random PSLG of 10^4 segments: 16 times the
    /// triangles). 0 = no budget; else > 0.
    double gap_budget = 4.0;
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
