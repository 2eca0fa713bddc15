// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file boundary_size.cpp
/// The size field extended from the boundary nodes (boundary_size.h).

#include <afd/core/errors.h>
#include <afd/sizing/boundary_size.h>

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace afd
{
  namespace
  {
    struct Source
    {
      Point  mid;
      double length;
    };

    struct SourceCloud
    {
      const std::vector<Source> *sources = nullptr;
      std::size_t                kdtree_get_point_count() const { return sources->size(); }
      double                     kdtree_get_pt(std::size_t i, std::size_t dim) const
      {
        return dim == 0 ? (*sources)[i].mid.x : (*sources)[i].mid.y;
      }
      template <class BBox> bool kdtree_get_bbox(BBox &) const { return false; }
    };

    using SourceTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, SourceCloud>,
                                                           SourceCloud, 2, std::uint32_t>;
    constexpr unsigned max_neighbours = 32;
  } // namespace

  struct BoundaryGradedSizeField::Impl
  {
    std::vector<Source>         sources;
    SourceCloud                 cloud;
    std::unique_ptr<SourceTree> tree;
    double                      growth    = 0.3;
    double                      step      = 1.0;
    unsigned                    n_nearest = 8;
    double                      lower     = 0.0;
  };

  BoundaryGradedSizeField::BoundaryGradedSizeField(const SizeField &base, const BoundaryNodes &nodes,
                                                   double growth, double step, unsigned n_nearest)
      : base_(base)
      , impl_(std::make_unique<Impl>())
  {
    check_parameters(growth, step);
    impl_->growth    = growth;
    impl_->step      = step;
    impl_->n_nearest = std::clamp(n_nearest, 1u, max_neighbours);
    impl_->lower     = base.h_min();
    for (const BoundaryNodes::Piece &piece : nodes.pieces)
      {
        const Point  a = nodes.points[piece.a], b = nodes.points[piece.b];
        const Point  m = 0.5 * (a + b);
        const double l = distance(a, b);
        // Pieces close to h are what eq. (3)-(4) made: no source. Only pieces the input
        // forced below h (by its own vertices) pull the size down.
        if (l > 0.0 && l < 0.8 * base.h(m))
          {
            impl_->sources.push_back({m, l});
            impl_->lower = std::min(impl_->lower, l);
          }
      }
    if (!impl_->sources.empty())
      {
        impl_->cloud.sources = &impl_->sources;
        impl_->tree =
            std::make_unique<SourceTree>(2, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        impl_->tree->buildIndex();
      }
  }

  BoundaryGradedSizeField::~BoundaryGradedSizeField() = default;

  void BoundaryGradedSizeField::check_parameters(double growth, double step)
  {
    if (!(growth >= 0.0 && std::isfinite(growth)))
      throw OptionError("front.boundary_growth is " + std::to_string(growth) +
                        "; it must be finite and >= 0");
    if (!(step >= 1.0 && step <= 10.0))
      throw OptionError("front.boundary_step is " + std::to_string(step) +
                        "; it must lie in [1, 10] (1 = always grade from the fine input's length)");
  }

  std::size_t BoundaryGradedSizeField::n_sources() const
  {
    return impl_->sources.size();
  }

  double BoundaryGradedSizeField::h_min() const
  {
    return impl_->lower;
  }

  double BoundaryGradedSizeField::h(Point p) const
  {
    const double base_h = base_.h(p);
    double       h      = base_h;
    if (!impl_->tree)
      return h;
    const double to    = step_to * base_h;
    const double reach = to / impl_->step; // pieces at least this long step to `to`
    std::array<std::uint32_t, max_neighbours> idx;
    std::array<double, max_neighbours>        d2;
    const double                              q[2] = {p.x, p.y};
    const std::size_t                         n    = impl_->tree->knnSearch(
                                   q, std::min<std::size_t>(impl_->n_nearest, impl_->sources.size()), idx.data(), d2.data());
    for (std::size_t i = 0; i < n; ++i)
      {
        const double l      = impl_->sources[idx[i]].length;
        const double graded = l + impl_->growth * std::sqrt(d2[i]);
        h                   = std::min(h, l >= reach ? std::max(to, graded) : graded);
      }
    return h;
  }
} // namespace afd
