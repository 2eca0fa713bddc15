// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The element size h(x) of the paper's §3.1, which every stage of the pipeline reads.
//
// Reference: El-Hamalawi's §3.1, eqs. (1) and (2): inverse-distance weighting of the
// n nearest density points (n = 4 in the paper), optionally with the weights ω_j of
// Cescotto and Wu.
//
// Specificities of this implementation:
// - The nearest density points come from a kd-tree (nanoflann); queries are const and
//   thread-safe (nanoflann keeps its search state on the caller's stack).
// - The inverse squared distances are scaled by the smallest one, so that a query very
//   close to a density point neither overflows nor loses the other points' digits; a
//   query exactly at a density point returns that point's h.
// - The optional gradation limit |∇h| ≤ g (Borouchaki, Hecht, Frey 1998, "Mesh
//   gradation control") is computed once on a background Cartesian grid: the IDW field
//   is sampled at the nodes and h_i ← min(h_i, h_j + g·|x_i − x_j|) is applied by
//   forward/backward sweeps over the 8-neighbourhood until nothing changes (fast
//   sweeping). Instead of the neighbour's value, each node propagates the node j that
//   realises its minimum (vector propagation, as in Danielsson's 1980 Euclidean distance
//   transform), so the limit uses the Euclidean distance and not the 8-neighbour path
//   length, which would let h grow up to 8 % faster than g. Queries then interpolate the
//   limited grid bilinearly.
#include <afd/core/errors.h>
#include <afd/sizing/size_field.h>

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

namespace afd
{
  double add_expected_triangles(double n, Point a, Point b, Point c, const SizeField &size)
  {
    const double area = 0.5 * std::abs(cross(b - a, c - a));
    const Point  ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
    const Point  sub[4] = {(1.0 / 3.0) * (a + ab + ca), (1.0 / 3.0) * (ab + b + bc),
                           (1.0 / 3.0) * (ca + bc + c), (1.0 / 3.0) * (ab + bc + ca)};
    for (const Point &p : sub)
      {
        const double h = size.h(p);
        n += 0.25 * area / (equilateral_area_per_edge2 * h * h);
      }
    return n;
  }

  UniformSizeField::UniformSizeField(double h)
      : h_(h)
  {
    if (!(std::isfinite(h) && h > 0.0))
      {
        std::ostringstream out;
        out.precision(17);
        out << "uniform element size h = " << h << " is invalid; h must be positive and finite";
        throw SizeFieldError(out.str());
      }
  }

  namespace
  {
    // The dataset adaptor nanoflann reads the scattered points through.
    struct PointCloud
    {
      const std::vector<Point> *points = nullptr;

      std::size_t kdtree_get_point_count() const { return points->size(); }
      double      kdtree_get_pt(std::size_t i, std::size_t dim) const
      {
        const Point &p = (*points)[i];
        return dim == 0 ? p.x : p.y;
      }
      template <class BBox> bool kdtree_get_bbox(BBox &) const
      {
        return false; // let nanoflann compute it
      }
    };

    using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                       PointCloud, 2, std::uint32_t>;

    std::string number(double x)
    {
      std::ostringstream out;
      out.precision(17);
      out << x;
      return out.str();
    }

    // Neighbour counts up to this use stack buffers in the query (no allocation).
    constexpr unsigned max_stack_neighbours = 32;
    // Cap of the gradation grid, per direction (memory ~ 20 bytes per node).
    constexpr std::size_t max_grid_cells = 2048;
  } // namespace

  struct NearestPointWeights::Impl
  {
    std::vector<Point>      points;
    PointCloud              cloud;
    std::unique_ptr<KdTree> tree;
    unsigned                n_nearest = 4;
  };

  NearestPointWeights::NearestPointWeights(std::vector<Point> points, unsigned n_nearest)
      : impl_(std::make_unique<Impl>())
  {
    if (points.empty())
      throw SizeFieldError("eq. (1) needs at least one scattered point to interpolate from");
    if (n_nearest == 0)
      throw SizeFieldError("n_nearest = 0: the interpolation of eq. (1) needs at least one nearest point");
    Impl &m        = *impl_;
    m.points       = std::move(points);
    m.n_nearest    = static_cast<unsigned>(std::min<std::size_t>(n_nearest, m.points.size()));
    m.cloud.points = &m.points;
    // Leaf size 8: a 4-NN query then touches one or two leaves.
    m.tree = std::make_unique<KdTree>(2, m.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(8));
  }

  NearestPointWeights::~NearestPointWeights()                                          = default;
  NearestPointWeights::NearestPointWeights(NearestPointWeights &&) noexcept            = default;
  NearestPointWeights &NearestPointWeights::operator=(NearestPointWeights &&) noexcept = default;

  unsigned NearestPointWeights::n_nearest() const
  {
    return impl_->n_nearest;
  }
  const std::vector<Point> &NearestPointWeights::points() const
  {
    return impl_->points;
  }

  NearestPointWeights::Found NearestPointWeights::nearest(Point p, std::uint32_t *index, double *weight) const
  {
    const double q[2] = {p.x, p.y};
    Found        found;
    found.count = static_cast<unsigned>(impl_->tree->knnSearch(q, impl_->n_nearest, index, weight));
    // Results are sorted by distance: weight[0] holds the smallest r². A query at a
    // point takes its value (the limit of eq. (1) as r → 0).
    if (!(weight[0] > 0.0))
      {
        found.count    = 1;
        found.at_point = true;
        weight[0]      = 1.0;
        return found;
      }
    // eq. (1): 1/r_j² times r_min², from the last so that weight[0] is read before
    // it becomes 1.
    const double d0 = weight[0];
    for (unsigned j = found.count; j-- > 0;)
      weight[j] = d0 / weight[j];
    return found;
  }

  struct DensitySizeField::Impl
  {
    std::vector<DensityPoint> points;
    /// 1/(1+ω_j) for eq. (2), 1 for eq. (1).
    std::vector<double>                  inv_weight;
    DensityFieldOptions                  options;
    std::unique_ptr<NearestPointWeights> nearest;
    double                               lower = 0, upper = 0; // bounds of h over the plane

    // Gradation grid (empty when no limit): nodes (x0 + i·cell, y0 + j·cell).
    std::size_t         nx = 0, ny = 0;
    double              x0 = 0, y0 = 0, cell = 0, inv_cell = 0;
    std::vector<double> grid;

    double clamp(double h) const
    {
      if (options.h_min > 0.0)
        h = std::max(h, options.h_min);
      if (options.h_max > 0.0)
        h = std::min(h, options.h_max);
      return h;
    }

    // eqs. (1)–(2) over the n nearest points, then the clamps.
    double idw(Point p) const
    {
      std::array<std::uint32_t, max_stack_neighbours> idx_buf;
      std::array<double, max_stack_neighbours>        w_buf;
      std::vector<std::uint32_t>                      idx_heap;
      std::vector<double>                             w_heap;
      std::uint32_t                                  *idx = idx_buf.data();
      double                                         *w   = w_buf.data();
      if (nearest->n_nearest() > max_stack_neighbours)
        {
          idx_heap.resize(nearest->n_nearest());
          w_heap.resize(nearest->n_nearest());
          idx = idx_heap.data();
          w   = w_heap.data();
        }
      const NearestPointWeights::Found f = nearest->nearest(p, idx, w);
      if (f.at_point)
        return clamp(points[idx[0]].h);
      // eq. (2): the weights of eq. (1) divided by 1 + ω_j (1 for eq. (1)).
      double num = 0.0, den = 0.0;
      for (unsigned j = 0; j < f.count; ++j)
        {
          const double wj = inv_weight[idx[j]] * w[j];
          num += wj * points[idx[j]].h;
          den += wj;
        }
      return clamp(num / den);
    }

    double interpolate(Point p) const
    {
      // Outside the grid the value of the nearest border point is used.
      const double      fx = std::clamp((p.x - x0) * inv_cell, 0.0, static_cast<double>(nx - 1));
      const double      fy = std::clamp((p.y - y0) * inv_cell, 0.0, static_cast<double>(ny - 1));
      const std::size_t i  = std::min(static_cast<std::size_t>(fx), nx - 2);
      const std::size_t j  = std::min(static_cast<std::size_t>(fy), ny - 2);
      const double      s = fx - static_cast<double>(i), t = fy - static_cast<double>(j);
      const double     *g = grid.data() + j * nx + i;
      return (1 - t) * ((1 - s) * g[0] + s * g[1]) + t * ((1 - s) * g[nx] + s * g[nx + 1]);
    }

    void build_gradation_grid();
  };

  void DensitySizeField::Impl::build_gradation_grid()
  {
    const BoundingBox &box = options.bounds;
    // Enlarged so that the boundary of the domain is never on the clamped border.
    const double pad = 0.02 * std::max(box.diagonal(), lower) + lower;
    const double w = box.width() + 2 * pad, hgt = box.height() + 2 * pad;
    cell     = std::max({0.5 * lower, w / max_grid_cells, hgt / max_grid_cells});
    inv_cell = 1.0 / cell;
    nx       = static_cast<std::size_t>(std::ceil(w / cell)) + 1;
    ny       = static_cast<std::size_t>(std::ceil(hgt / cell)) + 1;
    nx       = std::max<std::size_t>(nx, 2);
    ny       = std::max<std::size_t>(ny, 2);
    x0       = box.lo.x - pad;
    y0       = box.lo.y - pad;

    const std::size_t   n = nx * ny;
    std::vector<double> h0(n);
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i)
        h0[j * nx + i] = idw({x0 + i * cell, y0 + j * cell});

    // Vector propagation: src[k] is the node whose cone h0[src] + g·|x_k − x_src|
    // currently bounds node k. Every update strictly decreases h[k] and picks one of
    // finitely many cones, so the sweeps terminate.
    grid = h0;
    std::vector<std::uint32_t> src(n);
    for (std::size_t k = 0; k < n; ++k)
      src[k] = static_cast<std::uint32_t>(k);
    const double g_cell = options.gradation * cell;

    auto relax = [&](std::size_t i, std::size_t j) {
      const std::size_t k       = j * nx + i;
      bool              changed = false;
      const std::size_t ilo = i > 0 ? i - 1 : i, ihi = i + 1 < nx ? i + 1 : i;
      const std::size_t jlo = j > 0 ? j - 1 : j, jhi = j + 1 < ny ? j + 1 : j;
      for (std::size_t jj = jlo; jj <= jhi; ++jj)
        for (std::size_t ii = ilo; ii <= ihi; ++ii)
          {
            const std::uint32_t s = src[jj * nx + ii];
            if (s == src[k])
              continue;
            const double di   = static_cast<double>(i) - static_cast<double>(s % nx);
            const double dj   = static_cast<double>(j) - static_cast<double>(s / nx);
            const double cand = h0[s] + g_cell * std::sqrt(di * di + dj * dj);
            if (cand < grid[k])
              {
                grid[k] = cand;
                src[k]  = s;
                changed = true;
              }
          }
      return changed;
    };

    for (bool changed = true; changed;)
      {
        changed = false;
        for (std::size_t j = 0; j < ny; ++j)
          for (std::size_t i = 0; i < nx; ++i)
            changed |= relax(i, j);
        for (std::size_t j = ny; j-- > 0;)
          for (std::size_t i = nx; i-- > 0;)
            changed |= relax(i, j);
      }
  }

  DensitySizeField::DensitySizeField(std::vector<DensityPoint> points, DensityFieldOptions options)
      : impl_(std::make_unique<Impl>())
  {
    Impl &m   = *impl_;
    m.options = options;
    if (points.empty())
      throw SizeFieldError("the density field has no density points; give at least one point with its h");
    if (options.n_nearest == 0)
      throw SizeFieldError("n_nearest = 0: the interpolation of eq. (1) needs at least one nearest point");
    if (!(std::isfinite(options.h_min) && options.h_min >= 0.0))
      throw SizeFieldError("h_min = " + number(options.h_min) +
                           " is invalid; use 0 (none) or a positive value");
    if (!(std::isfinite(options.h_max) && options.h_max >= 0.0))
      throw SizeFieldError("h_max = " + number(options.h_max) +
                           " is invalid; use 0 (none) or a positive value");
    if (options.h_min > 0.0 && options.h_max > 0.0 && options.h_min > options.h_max)
      throw SizeFieldError("h_min = " + number(options.h_min) + " exceeds h_max = " + number(options.h_max));
    if (!(std::isfinite(options.gradation) && options.gradation >= 0.0))
      throw SizeFieldError("gradation = " + number(options.gradation) +
                           " is invalid; use 0 (no limit) or a positive growth of h per unit length");
    if (options.gradation > 0.0 && !(options.bounds.width() >= 0.0 && options.bounds.height() >= 0.0 &&
                                     is_finite(options.bounds.lo) && is_finite(options.bounds.hi)))
      throw SizeFieldError("a gradation limit needs the bounds of the domain (DensityFieldOptions::bounds)");

    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    m.inv_weight.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        const DensityPoint &d = points[i];
        Location            where;
        where.vertex = static_cast<int>(i);
        where.where  = d.point;
        if (!is_finite(d.point))
          throw SizeFieldError("density point has non-finite coordinates", where);
        if (!(std::isfinite(d.h) && d.h > 0.0))
          throw SizeFieldError("density point has h = " + number(d.h) + "; h must be positive and finite",
                               where);
        if (options.weighted && !(std::isfinite(d.weight) && d.weight > -1.0))
          throw SizeFieldError("density point has weight = " + number(d.weight) +
                                   "; eq. (2) needs a finite weight > -1",
                               where);
        m.inv_weight[i] = options.weighted ? 1.0 / (1.0 + d.weight) : 1.0;
        lo              = std::min(lo, d.h);
        hi              = std::max(hi, d.h);
      }
    m.points = std::move(points);
    std::vector<Point> at;
    at.reserve(m.points.size());
    for (const DensityPoint &d : m.points)
      at.push_back(d.point);
    m.nearest = std::make_unique<NearestPointWeights>(std::move(at), options.n_nearest);
    // eqs. (1)–(2) are convex combinations, so h stays within the clamped extremes;
    // the gradation limit only lowers values and never below the smallest sample.
    m.lower = m.clamp(lo);
    m.upper = m.clamp(hi);
    if (options.gradation > 0.0)
      m.build_gradation_grid();
  }

  DensitySizeField::~DensitySizeField() = default;

  double DensitySizeField::h(Point p) const
  {
    return impl_->grid.empty() ? impl_->idw(p) : impl_->interpolate(p);
  }

  double DensitySizeField::h_min() const
  {
    return impl_->lower;
  }
  double DensitySizeField::h_max() const
  {
    return impl_->upper;
  }

  double DensitySizeField::gradation_grid_spacing() const
  {
    return impl_->cell;
  }
} // namespace afd
