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
    /// h_eff(x) = min(h(x), min_j (ℓ_j + g |x − m_j|)) over the boundary pieces j
    /// shorter than h at their midpoint m_j (ℓ_j their length), taken over the
    /// `n_nearest` such pieces, with g = `growth`. `base` must outlive this object.
    BoundaryGradedSizeField(const SizeField &base, const BoundaryNodes &nodes, double growth = 0.3,
                            unsigned n_nearest = 8);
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
