// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file boundary_size.h
/// The size field as the boundary nodes leave it: where the input puts boundary
/// vertices closer than h (fine polygons of curves, small features), the elements next
/// to them must be that small too, and grow away from them at a bounded rate. Without
/// this, eq. (5) raises tall isosceles triangles on the short pieces. (Gmsh's
/// Mesh.MeshSizeExtendFromBoundary does the same for its meshers.)
#pragma once

#include <afd/pipeline/boundary_nodes.h>
#include <afd/sizing/size_field.h>

#include <memory>

namespace afd
{
  class BoundaryGradedSizeField : public SizeField
  {
  public:
    /// h_eff(x) = min(h(x), min_j max(ℓ_j + g |x − m_j|, s_j(x))) over the boundary
    /// pieces j shorter than 0.8 h at their midpoint m_j (ℓ_j their length), taken over
    /// the `n_nearest` such pieces, with g = `growth`. s_j(x) = step_to · h(x) where
    /// `step` · ℓ_j ≥ step_to · h(x), else 0: a piece that one step of at most `step`
    /// times its length brings to step_to · h pulls the size down to step_to · h only
    /// (the first layer of elements then already has about the size the user asked
    /// for), while finer pieces grade from their own length. step = 1 (the default)
    /// turns that off (sources are shorter than 0.8 h < step_to · h). `base` must
    /// outlive this object. OptionError unless growth ≥ 0 and 1 ≤ step ≤ 10 (finite).
    BoundaryGradedSizeField(const SizeField &base, const BoundaryNodes &nodes, double growth = 0.3,
                            double step = 1.0, unsigned n_nearest = 8);
    /// OptionError (naming FrontOptions' front.boundary_growth / front.boundary_step)
    /// unless growth is finite and ≥ 0 and 1 ≤ step ≤ 10; the constructor calls it, and
    /// the Mesher too, since the field only exists for inputs with vertices closer than h.
    static void check_parameters(double growth, double step);
    /// The size the step goes to, as a share of h: 0.85 leaves every edge of the first
    /// layer in the range [0.7, 1.4] h that size conformity is judged by.
    static constexpr double step_to = 0.85;
    ~BoundaryGradedSizeField() override;
    double h(Point p) const override;
    double h_min() const override;
    double h_max() const override { return base_.h_max(); }
    /// Its own kd-tree queries are const; the rest is the base field's.
    bool thread_safe() const override { return base_.thread_safe(); }
    /// Number of boundary pieces shorter than the base field asks for.
    std::size_t n_sources() const;

  private:
    struct Impl;
    const SizeField      &base_;
    std::unique_ptr<Impl> impl_;
  };
} // namespace afd
