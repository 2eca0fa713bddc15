// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file size_field.h
/// The element size h(x) of the paper's §3.1, which every stage of the pipeline reads.
///
/// Convention: in afdmesh, h is the target EDGE LENGTH of the elements. The paper's h
/// is the diameter of the smallest circle containing the element; for an equilateral
/// triangle of edge a that circle is the circumcircle, of diameter 2a/√3 ≈ 1.155 a.
/// `paper_h_to_edge_length` converts paper-h values given by a user.
#pragma once

#include <afd/core/types.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace afd
{
  /// Circumscribed-circle diameter of the equilateral triangle of edge 1.
  inline constexpr double paper_h_per_edge = 1.1547005383792515; // 2/sqrt(3)
  inline double           paper_h_to_edge_length(double h_paper)
  {
    return h_paper / paper_h_per_edge;
  }

  /// √3/4, the area of the equilateral triangle of unit edge: an element of edge h
  /// covers about equilateral_area_per_edge2 · h² (the "triangles per h²" model).
  inline constexpr double equilateral_area_per_edge2 = 0.4330127018922193;

  /// A size field answers h(x), the target edge length at x.
  class SizeField
  {
  public:
    virtual ~SizeField()            = default;
    virtual double h(Point p) const = 0;
    /// A lower bound of h over the plane (used to size search grids and budgets).
    virtual double h_min() const = 0;
    /// An upper bound of h over the plane.
    virtual double h_max() const = 0;
    /// Whether h() may be called from several threads at once. The mesher meshes the
    /// parts of a decomposed domain concurrently only with such a field (MeshOptions::
    /// threads), one after the other otherwise (the same mesh, bit for bit). false
    /// unless a field says so: a field of one's own may keep a cache.
    virtual bool thread_safe() const { return false; }
  };

  /// Adds to `n` the expected number of triangles of the field over the triangle abc,
  /// \f$\int dA / (\frac{\sqrt3}{4} h^2)\f$ sampled at the centroids of its four
  /// midpoint sub-triangles, and returns the sum. The four terms are added to `n` one
  /// by one, so a sum over many triangles is one running sum.
  double add_expected_triangles(double n, Point a, Point b, Point c, const SizeField &size);

  /// The special case of one value everywhere.
  class UniformSizeField : public SizeField
  {
  public:
    /// @pre h > 0 and finite (throws SizeFieldError otherwise).
    explicit UniformSizeField(double h);
    double h(Point) const override { return h_; }
    double h_min() const override { return h_; }
    double h_max() const override { return h_; }
    bool   thread_safe() const override { return true; }

  private:
    double h_;
  };

  /// The inverse-distance weights of eq. (1) over the n nearest of a set of scattered
  /// points, found with a kd-tree (nanoflann): what the density field interpolates h
  /// with, and what any other field given at scattered points (initial stresses)
  /// interpolates its values with, so that both follow the paper's §3.1 alike.
  /// Queries are const and thread-safe.
  class NearestPointWeights
  {
  public:
    /// What a query found: `count` nearest points (sorted by distance), and whether
    /// the query is at the first of them (then count is 1 and its weight 1).
    struct Found
    {
      unsigned count    = 0;
      bool     at_point = false;
    };

    /// @pre at least one point, n_nearest ≥ 1 (throws SizeFieldError otherwise);
    /// finite coordinates (the caller checks them, naming its own entity).
    NearestPointWeights(std::vector<Point> points, unsigned n_nearest = 4);
    ~NearestPointWeights();
    NearestPointWeights(NearestPointWeights &&) noexcept;
    NearestPointWeights &operator=(NearestPointWeights &&) noexcept;

    /// min(n_nearest, number of points): the most a query returns.
    unsigned                  n_nearest() const;
    const std::vector<Point> &points() const;

    /// The nearest points of p into index[0..count) and the weights of eq. (1) into
    /// weight[0..count): $w_j = r_{min}^2 / r_j^2$, the paper's $1/r_j^2$
    /// scaled by the smallest $r^2$ (it cancels in $\sum w_j h_j / \sum w_j$
    /// and keeps every term in (0, 1], so a query very close to a point neither
    /// overflows nor loses the other points' digits). The arrays hold n_nearest().
    Found nearest(Point p, std::uint32_t *index, double *weight) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };

  /// A scattered density point: at `point` the target edge length is `h`, and `weight`
  /// is the ω_j of eq. (2) (0 for eq. (1)).
  struct DensityPoint
  {
    Point  point;
    double h      = 0.0;
    double weight = 0.0;
  };

  struct DensityFieldOptions
  {
    /// Number of nearest density points in eq. (1)/(2); the paper uses 4.
    unsigned n_nearest = 4;
    /// Use eq. (2) (weights ω_j) instead of eq. (1).
    bool weighted = false;
    /// Clamps applied after interpolation (0 = none).
    double h_min = 0.0;
    double h_max = 0.0;
    /// Gradation limit: |∇h| ≤ gradation (how much h may grow per unit length);
    /// 0 = no limit. Applied on a background grid over `bounds` (must then be set).
    double      gradation = 0.0;
    BoundingBox bounds;
  };

  /// Inverse-distance weighting of the n nearest density points, eqs. (1)–(2), with a
  /// kd-tree (nanoflann) for the nearest-point search.
  class DensitySizeField : public SizeField
  {
  public:
    /// @pre at least one point; every h > 0 and finite; coordinates finite
    /// (throws SizeFieldError naming the offending point otherwise).
    DensitySizeField(std::vector<DensityPoint> points, DensityFieldOptions options = {});
    ~DensitySizeField() override;
    double h(Point p) const override;
    double h_min() const override;
    double h_max() const override;
    /// Queries are const (nanoflann's search state is on the caller's stack).
    bool thread_safe() const override { return true; }

    /// Node spacing of the background grid of the gradation limit (0 without a limit).
    /// Between nodes h is bilinear, so |h(x) − h(y)| ≤ g·|x − y| holds up to O(g·spacing).
    double gradation_grid_spacing() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };
} // namespace afd
