/// @file predicates.h
/// Exact geometric predicates (A.1, A.3, A.6 of the paper, made exact): adaptive
/// floating-point expansions after J. R. Shewchuk, "Adaptive Precision Floating-Point
/// Arithmetic and Fast Robust Geometric Predicates", Discrete Comput. Geom. 18 (1997).
/// This is the only file that compares a determinant with zero.
#pragma once

#include <afd/types.h>

namespace afd
{
  /// Sign of the area of triangle abc (eq. (A1)): +1 if c is left of a→b
  /// (counter-clockwise), −1 if right, 0 if collinear. Exact.
  int orient2d(Point a, Point b, Point c);

  /// Exact value-free form of eq. (A3): +1 if d lies inside the circumcircle of the
  /// counter-clockwise triangle abc, −1 outside, 0 on it. For a clockwise abc the sign
  /// flips.
  int incircle(Point a, Point b, Point c, Point d);

  /// How two closed segments ab and cd meet (A.3, including the special cases of
  /// Figure A.1). Exact.
  enum class SegmentIntersection
  {
    none,        ///< disjoint
    proper,      ///< cross at one point interior to both
    touch,       ///< meet at one point that is an endpoint of at least one of them
    overlap      ///< collinear and share more than one point
  };
  SegmentIntersection intersect_segments(Point a, Point b, Point c, Point d);

  /// True if p lies on the closed segment ab (collinear and between). Exact.
  bool on_segment(Point a, Point b, Point p);
} // namespace afd
