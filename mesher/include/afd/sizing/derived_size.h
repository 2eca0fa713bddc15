// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file derived_size.h
/// Size fields made from another size field, which must outlive them: a scaled copy
/// (ScaledSizeField), the input's field seen from the canonical frame
/// (CanonicalSizeField). The third such wrapper, the field as the boundary nodes
/// leave it, is BoundaryGradedSizeField in boundary_size.h.
#pragma once

#include <afd/pipeline/canonical_frame.h>
#include <afd/sizing/size_field.h>

#include <string>

namespace afd
{
  /// factor · h(x) of another size field (the field outlives this object).
  class ScaledSizeField : public SizeField
  {
  public:
    ScaledSizeField(const SizeField &base, double factor)
        : base_(base)
        , factor_(factor)
    {
    }
    double h(Point p) const override { return factor_ * base_.h(p); }
    double h_min() const override { return factor_ * base_.h_min(); }
    double h_max() const override { return factor_ * base_.h_max(); }
    bool   thread_safe() const override { return base_.thread_safe(); }
    double factor() const { return factor_; }

  private:
    const SizeField &base_;
    double           factor_;
  };

  /// The input's size field seen from the canonical frame: h_c(q) = 2^-e h(x(q)).
  /// Checks every value, so a bad one is reported where the user's field gave it.
  /// `input`, `frame` and `source` must outlive this object.
  class CanonicalSizeField : public SizeField
  {
  public:
    CanonicalSizeField(const SizeField &input, const CoordinateFrame &frame, const std::string &source)
        : input_(input)
        , frame_(frame)
        , source_(source)
    {
    }
    /// @throws SizeFieldError (naming the input point and `source`) when the input
    /// field's h is not positive and finite there.
    double h(Point q) const override;
    double h_min() const override { return frame_.length_to_canonical(input_.h_min()); }
    double h_max() const override { return frame_.length_to_canonical(input_.h_max()); }
    bool   thread_safe() const override { return input_.thread_safe(); }

  private:
    const SizeField       &input_;
    const CoordinateFrame &frame_;
    const std::string     &source_;
  };
} // namespace afd
