// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file quality.h
/// Stage 8 of the pipeline (the paper's §5): the shape factors f_T (eq. (8)) and f_Q (eq. (7)) built
/// from the angle deviations of eq. (6), their statistics as in the paper's Table 1,
/// angles, a histogram, and size conformity against the size field.
#pragma once

#include <afd/core/mesh.h>
#include <afd/core/progress.h>
#include <afd/sizing/size_field.h>

#include <array>
#include <vector>

namespace afd
{
  /// eq. (8): sqrt(Σ (π/3 − θ_i)²) over the three interior angles. 0 for an
  /// equilateral triangle.
  double triangle_quality(Point a, Point b, Point c);
  /// eq. (7): sqrt(Σ (π/2 − θ_i)²) over the four interior angles of the quad abcd.
  double quad_quality(Point a, Point b, Point c, Point d);

  /// The smallest interior angle (radians) of triangle t, each angle atan2(|u × v|,
  /// u · v) of its two edge vectors; `k_min` receives the slot of its vertex (the first
  /// one on ties). The improvement rounds (stage 6) judge triangles by it.
  double smallest_angle(const Mesh &mesh, TriangleId t, int &k_min);

  /// The angle range ±δ (degrees) equivalent to a factor f: the δ for which every
  /// angle deviating by δ gives f, i.e. δ = f/√n (n = 3 triangles, 4 quads), as the
  /// paper reports ranges such as 0.376 ↔ 60° ± 12.4°.
  double equivalent_angle_deviation_deg(double f, int n_angles);

  struct QualityStats
  {
    std::size_t n   = 0;
    double      min = 0, mean = 0, max = 0; ///< of f
  };

  struct QualityReport
  {
    QualityStats triangles; ///< f_T
    QualityStats quads;     ///< f_Q (empty until quads exist)
    double       min_angle_deg = 0, max_angle_deg = 0;
    /// Counts of f_T in [0, 0.1), [0.1, 0.2), ... [0.9, 1.0), [1.0, ∞).
    std::array<std::size_t, 11> histogram{};
    /// Counts of triangles by minimum angle in [0,10), [10,20), ..., [50,60] degrees.
    std::array<std::size_t, 6> min_angle_histogram{};
    /// Quads: smallest and largest interior angle (degrees).
    double quad_min_angle_deg = 0, quad_max_angle_deg = 0;
    /// Counts of quads by their largest angle deviation max|θ − 90°| in [0, 15),
    /// [15, 30), [30, 45), [45, 60), [60, 75), [75, 90), [90, ∞) degrees.
    std::array<std::size_t, 7> quad_deviation_histogram{};
  };

  /// f_T over the triangles and f_Q over the quads (eqs. (6)–(8)). `progress` gets
  /// the fraction of the triangles measured, about every 1 % (from the calling thread
  /// only). The triangles are measured in chunks of a fixed size on up to `threads`
  /// threads (0 = every core): the figures are the same for every count.
  QualityReport measure_quality(const Mesh &mesh, const StageProgress &progress = {}, unsigned threads = 1);

  /// Edge length / h(midpoint) over all edges (of triangles and quads).
  struct SizeConformity
  {
    std::size_t n_edges = 0;
    double      median = 0, p05 = 0, p95 = 0;
    double      share_in_range = 0; ///< fraction of edges with ratio in [0.7, 1.4]
  };
  /// `progress` gets the fraction of the edges measured (the percentiles follow).
  /// Triangle meshes with neighbours are measured on up to `threads` threads (0 = every
  /// core) when the size field is thread_safe(); the figures are the same for every count.
  SizeConformity measure_size_conformity(const Mesh &mesh, const SizeField &size,
                                         const StageProgress &progress = {}, unsigned threads = 1);
} // namespace afd
