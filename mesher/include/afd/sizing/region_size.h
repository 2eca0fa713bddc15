// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file region_size.h
/// The size field bounded per region (MeshOptions::region_h_max): what a Triangle
/// .poly file's regional maximum areas ask for, as edge lengths.
#pragma once

#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <map>
#include <memory>

namespace afd
{
  class RegionBoundedSizeField : public SizeField
  {
  public:
    /// h_eff(x) = min(h(x), H_r if x lies in a part of region r, min_j (H_j + g |x − s_j|)),
    /// with H_r = `h_max`[r], and s_j points along the outlines of the bounded regions
    /// (at most H_j / 2 apart, so the field on an outline is within 1.075 H_j of the bound
    /// for g = 0.3: the boundary nodes there follow it), taken over the 8 nearest.
    /// `regions` is a triangulation whose triangles are labelled with region ids (the
    /// boundary triangulation, regions.h); `base` and `regions` must outlive this object.
    /// @pre every bound positive and finite.
    RegionBoundedSizeField(const SizeField &base, const Triangulation &regions,
                           const std::map<int, double> &h_max, double growth = 0.3);
    ~RegionBoundedSizeField() override;
    double h(Point p) const override;
    double h_min() const override;
    double h_max() const override { return base_.h_max(); }

  private:
    struct Impl;
    const SizeField      &base_;
    std::unique_ptr<Impl> impl_;
  };
} // namespace afd
