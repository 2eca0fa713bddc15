// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file recovery_estimator.h
/// The Zienkiewicz–Zhu recovery error estimator with superconvergent patch recovery
/// (SPR) for nodal P1/Q1 fields on mixed triangle/quadrilateral meshes.
///
/// References:
/// - O. C. Zienkiewicz, J. Z. Zhu, "The superconvergent patch recovery and a
///   posteriori error estimates. Part 1: The recovery technique", Int. J. Numer.
///   Meth. Engng 33 (1992) 1331–1364 (the patch fit, boundary nodes recovered from
///   interior patches).
/// - O. C. Zienkiewicz, J. Z. Zhu, "... Part 2: Error estimates and adaptivity",
///   Int. J. Numer. Meth. Engng 33 (1992) 1365–1382 (the estimate
///   @f$\|G^* - \nabla u_h\|@f$ and its effectivity).
///
/// Specificities of this implementation: the estimator works on plain arrays (as
/// deal.II's KellyErrorEstimator returns a per-cell vector), measures the error of the
/// gradient in @f$L^2@f$ (the energy norm of the Laplacian; scale by the material
/// law elsewhere if needed) and fits the recovered gradient in local coordinates
/// scaled by the patch radius so that the least-squares problem is well conditioned
/// whatever the units.
#pragma once

#include <afd/error_estimators/cell_mesh.h>

#include <cstdint>
#include <vector>

namespace afd
{
  /// Where the gradient of a quadrilateral is sampled for the patch fit.
  enum class QuadSampling : std::uint8_t
  {
    /// The centre (1×1 Gauss point): the superconvergent (Barlow) point of the
    /// bilinear element (Zienkiewicz & Zhu 1992, Part 1).
    centroid,
    /// The 2×2 Gauss points: more samples per patch, no longer superconvergent for
    /// Q1 but smoother on distorted meshes.
    gauss_2x2
  };

  /// How a boundary vertex gets its recovered gradient.
  enum class BoundaryRecovery : std::uint8_t
  {
    /// Evaluate the polynomials fitted on the patches of the interior vertices that
    /// share a cell with it, and average them (Zienkiewicz & Zhu 1992, Part 1:
    /// boundary values from interior patches, which are more accurate than a fit on
    /// the one-sided boundary patch).
    interior_patches,
    /// Fit on the vertex's own patch when it has enough sampling points.
    own_patch
  };

  /// How the recovered gradient at a vertex was obtained (for diagnostics and tests).
  enum class VertexRecovery : std::uint8_t
  {
    own_patch,          ///< least-squares fit over the vertex's own patch
    interior_neighbors, ///< average of neighbouring interior patch polynomials
    area_average        ///< fallback: area-weighted average of the sampled gradients
  };

  struct RecoveryOptions
  {
    QuadSampling     quad_sampling = QuadSampling::centroid;
    BoundaryRecovery boundary      = BoundaryRecovery::interior_patches;
  };

  /// Result of the estimator.
  struct ErrorEstimate
  {
    /// @f$\eta_K@f$ per cell, in the order of the cells.
    std::vector<double> cell_error;
    /// @f$\eta = \big(\sum_K \eta_K^2\big)^{1/2}@f$.
    double global_error = 0.0;
    /// Number of field components @f$n_c@f$.
    unsigned n_components = 1;
    /// The recovered gradient @f$G^*@f$ at each point: entry
    /// `recovered_gradient[(2*n_c)*i + 2*j + d]` is @f$\partial u_j / \partial x_d@f$
    /// at point i.
    std::vector<double> recovered_gradient;
    /// How each point's recovered gradient was obtained.
    std::vector<VertexRecovery> vertex_recovery;
  };

  /// Zienkiewicz–Zhu estimate of @f$\|\nabla u - \nabla u_h\|_{L^2}@f$ for a nodal
  /// scalar field.
  ///
  /// 1. The finite element gradient @f$\nabla u_h@f$ is sampled in every cell (the
  ///    centroid of a triangle, see QuadSampling for a quadrilateral).
  /// 2. At every vertex @f$v@f$ with a patch (the cells around it) holding at least
  ///    three non-collinear samples @f$x_s@f$, each gradient component is fitted by
  ///    least squares with a linear polynomial
  ///    @f[ p(x) = a_0 + a_1 \tfrac{x - x_v}{r} + a_2 \tfrac{y - y_v}{r}, \quad
  ///        \min_a \sum_s \big(p(x_s) - \partial_d u_h(x_s)\big)^2 , @f]
  ///    @f$r@f$ the patch radius, and @f$G^*(x_v) = p(x_v)@f$. Boundary vertices
  ///    follow RecoveryOptions::boundary; a vertex without any usable patch falls
  ///    back to the area-weighted average of the samples around it.
  /// 3. @f$G^*@f$ is interpolated with the cell's shape functions (linear on a
  ///    triangle, bilinear on a quadrilateral) and
  ///    @f[ \eta_K^2 = \int_K |G^* - \nabla u_h|^2 \, dx @f]
  ///    is integrated exactly for straight-sided triangles and parallelograms
  ///    (edge-midpoint rule, 3×3 Gauss).
  ///
  /// The recovery reproduces linear fields exactly, so @f$\eta = 0@f$ (to round-off)
  /// when @f$u@f$ is linear.
  ///
  /// @param mesh the cells (validated with validate_cell_mesh).
  /// @param u one value per point.
  /// @throws InputError if the mesh is invalid, `u` has the wrong size or a
  ///         non-finite value.
  ErrorEstimate zienkiewicz_zhu_estimate(const CellMesh &mesh, const std::vector<double> &u,
                                         const RecoveryOptions &options = {});

  /// The same for a vector field of `n_components` components stored interleaved
  /// (`u[n_components*i + j]` is component j at point i); the cell error sums the
  /// components: @f$\eta_K^2 = \sum_j \int_K |G_j^* - \nabla u_{h,j}|^2 dx@f$.
  /// @pre n_components ≥ 1 (throws InputError otherwise).
  ErrorEstimate zienkiewicz_zhu_estimate(const CellMesh &mesh, const std::vector<double> &u,
                                         unsigned n_components, const RecoveryOptions &options = {});
} // namespace afd
