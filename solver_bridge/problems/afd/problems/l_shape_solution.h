// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file l_shape_solution.h
/// The L-shape benchmark of adaptive finite elements: the domain
/// Ω = (−1,1)² \ [0,1)×(−1,0] and the singular harmonic function
/// @f$u = r^{2/3} \sin(2\theta/3)@f$, @f$\theta \in [0, 3\pi/2]@f$ from the positive
/// x axis, whose gradient is infinite at the re-entrant corner. −Δu = 0 in Ω and u
/// vanishes on the two sides that meet at the corner, so u is the exact solution of
/// the Dirichlet problem with its own boundary values. (deal.II's
/// Functions::LSingularityFunction is its counterpart on GridGenerator::hyper_L's L,
/// (−1,1)² \ [0,1]², with the angle measured clockwise.) A test problem of the
/// bridge's tests and examples/lshape_adaptive, not part of the installed API.
#pragma once

#include <afd/domain/geometry.h>
#include <afd/problems/l_shape_domain.h>

#include <deal.II/base/function.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <algorithm>
#include <cmath>

namespace afd
{
  /// u = r^{2/3} sin(2θ/3): value() and gradient() (see the file comment).
  class LShapeSolution : public dealii::Function<2>
  {
  public:
    /// θ ∈ [0, 2π) of p from the positive x axis.
    static double angle(const dealii::Point<2> &p)
    {
      const double t = std::atan2(p[1], p[0]);
      return t < 0 ? t + 2 * M_PI : t;
    }
    double value(const dealii::Point<2> &p, unsigned = 0) const override
    {
      return std::pow(p.norm(), 2.0 / 3.0) * std::sin(2.0 * angle(p) / 3.0);
    }
    dealii::Tensor<1, 2> gradient(const dealii::Point<2> &p, unsigned = 0) const override
    {
      const double t = angle(p), r = std::max(p.norm(), 1e-300);
      // ∂u/∂r and (1/r) ∂u/∂θ, both (2/3) r^{-1/3} times a sine or cosine.
      const double         ur = 2.0 / 3.0 * std::pow(r, -1.0 / 3.0) * std::sin(2 * t / 3);
      const double         ut = 2.0 / 3.0 * std::pow(r, -1.0 / 3.0) * std::cos(2 * t / 3);
      dealii::Tensor<1, 2> g;
      g[0] = ur * std::cos(t) - ut * std::sin(t);
      g[1] = ur * std::sin(t) + ut * std::cos(t);
      return g;
    }
  };

} // namespace afd
