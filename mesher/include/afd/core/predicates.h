// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file predicates.h
/// Exact geometric predicates (A.1, A.3, A.6 of the paper, made exact): adaptive
/// floating-point expansions after J. R. Shewchuk, "Adaptive Precision Floating-Point
/// Arithmetic and Fast Robust Geometric Predicates", Discrete Comput. Geom. 18 (1997).
/// This is the only file that compares a determinant with zero.
#pragma once

#include <afd/core/types.h>

#include <cmath>

namespace afd
{
  /// Sign of the area of triangle abc (eq. (A1)): +1 if c is left of a→b
  /// (counter-clockwise), −1 if right, 0 if collinear. Exact.
  inline int orient2d(Point a, Point b, Point c);

  /// Exact value-free form of eq. (A3): +1 if d lies inside the circumcircle of the
  /// counter-clockwise triangle abc, −1 outside, 0 on it. For a clockwise abc the sign
  /// flips.
  inline int incircle(Point a, Point b, Point c, Point d);

  /// How two closed segments ab and cd meet (A.3, including the special cases of
  /// Figure A.1). Exact.
  enum class SegmentIntersection
  {
    none,   ///< disjoint
    proper, ///< cross at one point interior to both
    touch,  ///< meet at one point that is an endpoint of at least one of them
    overlap ///< collinear and share more than one point
  };
  SegmentIntersection intersect_segments(Point a, Point b, Point c, Point d);

  /// True if p lies on the closed segment ab (collinear and between). Exact.
  bool on_segment(Point a, Point b, Point p);

  // ---- implementation ---------------------------------------------------------------
  // The floating-point filters are inline because the triangulation calls them in
  // its innermost loops; only the rare exact evaluations are out of line.
  namespace detail
  {
    /// Shewchuk's epsilon: half an ulp of 1 (2^-53).
    inline constexpr double epsilon = 1.1102230246251565e-16;
    /// A-priori relative error bounds of the filters (Shewchuk 1997, §4.3).
    inline constexpr double ccw_error_bound_a = (3.0 + 16.0 * epsilon) * epsilon;
    inline constexpr double icc_error_bound_a = (10.0 + 96.0 * epsilon) * epsilon;

    /// Exact signs by expansion arithmetic (predicates.cpp).
    int orient2d_exact(Point a, Point b, Point c);
    int incircle_exact(Point a, Point b, Point c, Point d);
  } // namespace detail

  inline int orient2d(Point a, Point b, Point c)
  {
    // eq. (A1): twice the signed area of abc.
    const double detleft  = (a.x - c.x) * (b.y - c.y);
    const double detright = (a.y - c.y) * (b.x - c.x);
    const double det      = detleft - detright;
    // Terms of opposite signs (or a zero term) cannot cancel: the rounded sign is exact.
    if ((detleft > 0.0 && detright <= 0.0) || (detleft < 0.0 && detright >= 0.0) || detleft == 0.0)
      return (det > 0.0) - (det < 0.0);
    const double errbound = detail::ccw_error_bound_a * std::fabs(detleft + detright);
    if (det > errbound)
      return 1;
    if (-det > errbound)
      return -1;
    return detail::orient2d_exact(a, b, c);
  }

  inline int incircle(Point a, Point b, Point c, Point d)
  {
    // eq. (A3) with d subtracted from every row (translation leaves it unchanged).
    const double adx = a.x - d.x, ady = a.y - d.y;
    const double bdx = b.x - d.x, bdy = b.y - d.y;
    const double cdx = c.x - d.x, cdy = c.y - d.y;

    const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    const double alift  = adx * adx + ady * ady;
    const double cdxady = cdx * ady, adxcdy = adx * cdy;
    const double blift  = bdx * bdx + bdy * bdy;
    const double adxbdy = adx * bdy, bdxady = bdx * ady;
    const double clift = cdx * cdx + cdy * cdy;

    const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    const double permanent = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * alift +
                             (std::fabs(cdxady) + std::fabs(adxcdy)) * blift +
                             (std::fabs(adxbdy) + std::fabs(bdxady)) * clift;
    const double errbound = detail::icc_error_bound_a * permanent;
    if (det > errbound)
      return 1;
    if (-det > errbound)
      return -1;
    return detail::incircle_exact(a, b, c, d);
  }
} // namespace afd
