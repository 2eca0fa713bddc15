// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file size_from_error.h
/// From a per-cell error estimate to the element sizes of the next mesh, given to the
/// mesher as density points (the paper's §7: "the element densities h_i are generated
/// using an error criterion from an adaptive finite element program").
///
/// References:
/// - O. C. Zienkiewicz, J. Z. Zhu, "A simple error estimator and adaptive procedure
///   for practical engineering analysis", Int. J. Numer. Meth. Engng 24 (1987)
///   337–357 (the rule @f$h_{new} = h_K (\bar e / \eta_K)^{1/p}@f$ with
///   @f$\bar e = \eta_{tol}/\sqrt{N}@f$: SizeRule::zienkiewicz_zhu_1987).
/// - L.-Y. Li, P. Bettess, "Notes on mesh optimal criteria in adaptive finite element
///   computations", Commun. Numer. Meth. Engng 11 (1995) 911–915 (the error is to be
///   equidistributed over the cells of the NEW mesh, whose number in the region of
///   cell K grows as @f$(h_K/h_{new})^2@f$: SizeRule::equidistribution).
///
/// The model behind both: on a mesh of local size h the squared error density behaves
/// as @f$h^{2p}@f$ (the gradient error of elements of order p), so remeshing the
/// region of cell K with size @f$h'@f$ leaves the squared error
/// @f[ E_K(h') = \eta_K^2 \, (h'/h_K)^{2p} @f]
/// spread over @f$n_K(h') = A_K / (c\,h'^2)@f$ new cells, @f$c = \sqrt3/4@f$ (the area
/// of the equilateral triangle of edge 1, as afdmesh's h is a target edge length).
#pragma once

#include <afd/error_estimators/cell_mesh.h>
#include <afd/sizing/size_field.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace afd
{
  // c = equilateral_area_per_edge2 (√3/4, in <afd/sizing/size_field.h>): a new cell of
  // edge h has area c h².

  enum class SizeRule : std::uint8_t
  {
    /// Every cell of the new mesh carries the same squared error @f$\lambda@f$:
    /// @f$E_K(h')/n_K(h') = \lambda@f$, i.e.
    /// @f[ h'_K = h_K \Big(\frac{\lambda A_K}{c\,h_K^2\,\eta_K^2}\Big)^{1/(2p+2)} , @f]
    /// with @f$\lambda@f$ such that the predicted total error
    /// @f$\sum_K E_K(h'_K)@f$ equals @f$\eta_{tol}^2@f$. Without active bounds this is
    /// @f$\lambda = \eta_{tol}^2 / N_{new}@f$, @f$N_{new} = \sum_K n_K(h'_K)@f$ (Li &
    /// Bettess 1995), and the sizes minimising @f$N_{new}@f$ for the given predicted
    /// error. When the tolerance cannot be reached within the bounds, every cell takes
    /// the size closest to it (all at their lower bound, or all at their upper one).
    /// The equation is solved for @f$\lambda@f$ by bisection on
    /// @f$\log\lambda@f$ (the predicted error is monotone in @f$\lambda@f$), which
    /// stays exact when clamps and step bounds are active.
    equidistribution,
    /// Zienkiewicz & Zhu 1987: @f$h'_K = h_K (\bar e/\eta_K)^{1/p}@f$ with
    /// @f$\bar e = \eta_{tol}/\sqrt{N}@f$, N the number of cells of the CURRENT mesh.
    /// Under the model every old cell's region then carries @f$\bar e^2@f$, so the
    /// tolerance is met, but the error is equal per OLD cell rather than per new one:
    /// where a cell is refined into many it spends more cells than needed for the
    /// same error (equidistribution minimises @f$N_{new}@f$ at fixed predicted error,
    /// by a Lagrange-multiplier argument). Kept for comparison.
    zienkiewicz_zhu_1987
  };

  struct SizeFromErrorOptions
  {
    SizeRule rule = SizeRule::equidistribution;
    /// Polynomial order p of the elements (1 for P1/Q1).
    unsigned order = 1;
    /// Global tolerance @f$\eta_{tol}@f$ on @f$\eta = (\sum_K \eta_K^2)^{1/2}@f$ of the
    /// new mesh. Exactly one of `tolerance` and `target_n_cells` must be set (> 0).
    double tolerance = 0.0;
    /// Alternatively a budget: the parameter (@f$\lambda@f$ or @f$\bar e@f$) is chosen
    /// so that the predicted number of new cells @f$\sum_K n_K(h'_K)@f$ equals it.
    double target_n_cells = 0.0;
    /// Absolute clamps of the new size (0 = none); they win over the step bounds.
    double h_min = 0.0;
    double h_max = 0.0;
    /// Step bounds: @f$h_K / r_{refine} \le h'_K \le r_{coarsen}\,h_K@f$ (each ≥ 1).
    double max_refine  = 4.0;
    double max_coarsen = 2.0;
  };

  struct SizeFromErrorResult
  {
    /// @f$h'_K@f$ for every cell of the current mesh.
    std::vector<double> h;
    /// (centroid of K, @f$h'_K@f$, weight 0) for the mesher's DensitySizeField.
    std::vector<DensityPoint> density_points;
    /// The parameter found: @f$\sqrt\lambda@f$ (equidistribution), the target error of
    /// one new cell; @f$\bar e@f$ for zienkiewicz_zhu_1987.
    double cell_target = 0.0;
    /// Predicted @f$\big(\sum_K \eta_K^2 (h'_K/h_K)^{2p}\big)^{1/2}@f$.
    double predicted_error = 0.0;
    /// Predicted @f$\sum_K A_K / (c\,h_K'^2)@f$.
    double predicted_n_cells = 0.0;
    /// False when the clamps or step bounds make the tolerance (or budget)
    /// unreachable in one step; `h` is then the closest admissible sizes.
    bool target_met = true;
    /// Number of cells whose size was limited by a clamp or a step bound.
    std::size_t n_limited = 0;
  };

  /// New element sizes from per-cell errors (see SizeRule for the formulas).
  /// @param cell_error @f$\eta_K \ge 0@f$.
  /// @param cell_size current @f$h_K > 0@f$ (e.g. cell_sizes(), the mean edge length).
  /// @param cell_area @f$A_K > 0@f$.
  /// @param cell_centre where each density point goes (e.g. cell_centroids()).
  /// @pre all four arrays have the same length ≥ 1 (throws InputError otherwise);
  ///      options consistent (throws OptionError otherwise).
  /// @post every h'_K lies within the clamps, and within the step bounds unless a
  ///       clamp overrides them.
  SizeFromErrorResult size_from_error(const std::vector<double>  &cell_error,
                                      const std::vector<double>  &cell_size,
                                      const std::vector<double>  &cell_area,
                                      const std::vector<Point>   &cell_centre,
                                      const SizeFromErrorOptions &options);

  /// The same with @f$h_K@f$, @f$A_K@f$ and the centres computed from `mesh`.
  SizeFromErrorResult size_from_error(const CellMesh &mesh, const std::vector<double> &cell_error,
                                      const SizeFromErrorOptions &options);
} // namespace afd
