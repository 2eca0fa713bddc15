// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file region_size.cpp
/// The size field bounded per region (region_size.h).
///
/// Specificities of this implementation: the parts of each region are the labelled
/// triangles of the boundary triangulation (stage 2), so a bound follows the same
/// parts as the regions themselves (loops, seeds, fill rule). Inside a part the bound
/// is read off the triangle that holds the point (a walk from the last one found);
/// around it the bound grows with the distance to points along the part's outline
/// (a k-d tree, nanoflann, as the boundary-graded field), so the size jumps nowhere and
/// the boundary nodes on the outline itself are placed at the bound.

#include <afd/sizing/region_size.h>

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace afd
{
  namespace
  {
    struct Source
    {
      Point  at;
      double h;
    };

    struct SourceCloud
    {
      const std::vector<Source> *sources = nullptr;
      std::size_t                kdtree_get_point_count() const { return sources->size(); }
      double                     kdtree_get_pt(std::size_t i, std::size_t dim) const
      {
        return dim == 0 ? (*sources)[i].at.x : (*sources)[i].at.y;
      }
      template <class BBox> bool kdtree_get_bbox(BBox &) const { return false; }
    };

    using SourceTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, SourceCloud>,
                                                           SourceCloud, 2, std::uint32_t>;
    constexpr std::size_t n_nearest = 8;
  } // namespace

  struct RegionBoundedSizeField::Impl
  {
    const Triangulation        *regions = nullptr;
    std::map<int, double>       h_max;
    std::vector<Source>         sources;
    SourceCloud                 cloud;
    std::unique_ptr<SourceTree> tree;
    double                      growth = 0.3;
    double                      lower  = std::numeric_limits<double>::infinity();
    /// The triangle the last query found: the next walk starts there (queries come in
    /// runs of nearby points). Not thread-safe, as Triangulation::locate.
    mutable TriangleId hint = invalid_index;

    /// The bound of the region holding p, or infinity.
    double inside(Point p) const
    {
      const TriangleId t = regions->locate(p, hint);
      if (t == invalid_index || regions->touches_super(t))
        return std::numeric_limits<double>::infinity();
      hint             = t;
      const auto bound = h_max.find(regions->label(t));
      return bound == h_max.end() ? std::numeric_limits<double>::infinity() : bound->second;
    }
  };

  RegionBoundedSizeField::RegionBoundedSizeField(const SizeField &base, const Triangulation &regions,
                                                 const std::map<int, double> &h_max, double growth)
      : base_(base)
      , impl_(std::make_unique<Impl>())
  {
    impl_->regions = &regions;
    impl_->h_max   = h_max;
    impl_->growth  = growth;
    impl_->lower   = base.h_min();
    // Sources along every edge between a bounded part and anything else (another
    // region, a hole, the outside), at most half the bound apart.
    for (TriangleId t = 0; t < regions.n_triangles(); ++t)
      {
        if (!regions.is_live(t) || regions.touches_super(t))
          continue;
        const auto bound = impl_->h_max.find(regions.label(t));
        if (bound == impl_->h_max.end())
          continue;
        const double b = bound->second;
        impl_->lower   = std::min(impl_->lower, b);
        for (int k = 0; k < 3; ++k)
          {
            const TriangleId u = regions.neighbor(t, k);
            if (u != invalid_index && !regions.touches_super(u) && regions.label(u) == regions.label(t))
              continue;
            const Point p       = regions.point(regions.vertex(t, k)),
                        q       = regions.point(regions.vertex(t, (k + 1) % 3));
            const std::size_t n = static_cast<std::size_t>(std::ceil(2.0 * distance(p, q) / b));
            for (std::size_t i = 0; i <= n; ++i)
              impl_->sources.push_back({p + (double(i) / double(std::max<std::size_t>(n, 1))) * (q - p), b});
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

  RegionBoundedSizeField::~RegionBoundedSizeField() = default;

  double RegionBoundedSizeField::h_min() const
  {
    return impl_->lower;
  }

  double RegionBoundedSizeField::h(Point p) const
  {
    double h = std::min(base_.h(p), impl_->inside(p));
    if (!impl_->tree)
      return h;
    std::array<std::uint32_t, n_nearest> idx;
    std::array<double, n_nearest>        d2;
    const double                         q[2] = {p.x, p.y};
    const std::size_t                    n =
        impl_->tree->knnSearch(q, std::min(n_nearest, impl_->sources.size()), idx.data(), d2.data());
    for (std::size_t i = 0; i < n; ++i)
      h = std::min(h, impl_->sources[idx[i]].h + impl_->growth * std::sqrt(d2[i]));
    return h;
  }
} // namespace afd
