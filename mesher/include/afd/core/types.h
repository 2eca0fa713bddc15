// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file types.h
/// Index types and the 2D point shared by every stage of the pipeline.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace afd
{
  using Index      = std::uint32_t;
  using VertexId   = Index;
  using TriangleId = Index;
  using SegmentId  = Index;

  /// The one "no such item" value for every index type.
  inline constexpr Index invalid_index = std::numeric_limits<Index>::max();

  struct Point
  {
    double x = 0.0;
    double y = 0.0;
  };

  inline Point operator+(Point a, Point b)
  {
    return {a.x + b.x, a.y + b.y};
  }
  inline Point operator-(Point a, Point b)
  {
    return {a.x - b.x, a.y - b.y};
  }
  inline Point operator*(double s, Point a)
  {
    return {s * a.x, s * a.y};
  }
  inline bool operator==(Point a, Point b)
  {
    return a.x == b.x && a.y == b.y;
  }
  inline bool operator!=(Point a, Point b)
  {
    return !(a == b);
  }
  inline double dot(Point a, Point b)
  {
    return a.x * b.x + a.y * b.y;
  }
  inline double cross(Point a, Point b)
  {
    return a.x * b.y - a.y * b.x;
  }
  /// |a|: the plain square root where x² + y² neither overflows nor underflows
  /// (std::hypot is much dearer, and the front and the quality stage call this per
  /// edge), hypot beyond that.
  inline double norm(Point a)
  {
    const double s = a.x * a.x + a.y * a.y;
    return (s > 1e-290 && s < 1e290) ? std::sqrt(s) : std::hypot(a.x, a.y);
  }
  inline double distance(Point a, Point b)
  {
    return norm(a - b);
  }
  inline double squared_distance(Point a, Point b)
  {
    const double dx = a.x - b.x, dy = a.y - b.y;
    return dx * dx + dy * dy;
  }
  inline bool is_finite(Point a)
  {
    return std::isfinite(a.x) && std::isfinite(a.y);
  }

  /// Axis-aligned bounding box; empty until a point is added.
  struct BoundingBox
  {
    Point lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    Point hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};

    void add(Point p)
    {
      lo.x = std::min(lo.x, p.x);
      lo.y = std::min(lo.y, p.y);
      hi.x = std::max(hi.x, p.x);
      hi.y = std::max(hi.y, p.y);
    }
    bool   empty() const { return lo.x > hi.x; }
    double width() const { return hi.x - lo.x; }
    double height() const { return hi.y - lo.y; }
    double diagonal() const { return empty() ? 0.0 : std::hypot(width(), height()); }
    Point  center() const { return 0.5 * (lo + hi); }
  };
} // namespace afd
