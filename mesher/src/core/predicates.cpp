// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file predicates.cpp
/// Exact orient2d and incircle (the paper's eqs. (A1) and (A3), A.6), after
/// J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust
/// Geometric Predicates", Discrete Comput. Geom. 18 (1997) 305–363.
///
/// Specificities of this implementation:
/// - Two stages instead of Shewchuk's four: the floating-point evaluation with his
///   a-priori error bound (ccwerrboundA, iccerrboundA) decides almost every call; when
///   it is inconclusive the determinant is evaluated exactly as a nonoverlapping
///   expansion, starting from the exact differences of the coordinates (Two-Diff), so
///   the result is exact for every finite input that does not overflow. The filters
///   are inline in predicates.h (hot loops of the triangulation); this file holds the
///   exact stage and the predicates built on the two signs.
/// - Zero elimination keeps the expansions short: when the coordinate differences are
///   exact (grids, integer-like data, the usual co-circular cases) the tails vanish and
///   the exact stage costs a few dozen flops.
/// - Two-Product uses a hardware fused multiply-add when the target has one and
///   Dekker's splitting otherwise; floating-point contraction is switched off for this
///   file because the error-free transformations rely on every operation rounding.
/// This is the only file that compares a determinant with zero.

#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <afd/core/predicates.h>

#include <cmath>

namespace afd
{
  namespace
  {
    // Dekker's splitter 2^27 + 1 (splits a double into two 26-bit halves).
    constexpr double splitter = 134217729.0;

    // ---- error-free transformations (Shewchuk §2) -----------------------------------

    /// x + y == a + b exactly, x = fl(a + b) (Knuth's Two-Sum).
    inline void two_sum(double a, double b, double &x, double &y)
    {
      x               = a + b;
      const double bv = x - a;
      const double av = x - bv;
      y               = (a - av) + (b - bv);
    }

    /// x + y == a - b exactly.
    inline void two_diff(double a, double b, double &x, double &y)
    {
      x               = a - b;
      const double bv = a - x;
      const double av = x + bv;
      y               = (a - av) + (bv - b);
    }

    /// x + y == a * b exactly.
    inline void two_product(double a, double b, double &x, double &y)
    {
      x = a * b;
#ifdef FP_FAST_FMA
      // A hardware FMA computes the rounding error of the product in one operation.
      y = std::fma(a, b, -x);
#else
      // Dekker: split both factors into halves whose products are exact.
      double       c    = splitter * a;
      const double ahi  = c - (c - a);
      const double alo  = a - ahi;
      c                 = splitter * b;
      const double bhi  = c - (c - b);
      const double blo  = b - bhi;
      const double err1 = x - (ahi * bhi);
      const double err2 = err1 - (alo * bhi);
      const double err3 = err2 - (ahi * blo);
      y                 = (alo * blo) - err3;
#endif
    }

    // ---- expansion arithmetic (Shewchuk §2.8); components increasing in magnitude ---

    /// h = e + f with zero elimination (Fast-Expansion-Sum, Shewchuk Theorem 13: merge
    /// by magnitude, then sweep with Two-Sum; needs round-to-nearest-even, the IEEE
    /// default). Returns the length of h. h must not alias e or f.
    int expansion_sum(int elen, const double *e, int flen, const double *f, double *h)
    {
      // Merge e and f by magnitude, then sweep with Two-Sum: the running sum Q stays
      // exact as Q + (emitted components).
      int    ei = 0, fi = 0, hn = 0;
      double q, qnew, hh;
      auto   next = [&]() -> double {
        if (fi >= flen || (ei < elen && std::fabs(e[ei]) < std::fabs(f[fi])))
          return e[ei++];
        return f[fi++];
      };
      if (elen + flen == 0)
        return 0;
      q = next();
      while (ei < elen || fi < flen)
        {
          const double g = next();
          two_sum(q, g, qnew, hh);
          q = qnew;
          if (hh != 0.0)
            h[hn++] = hh;
        }
      if (q != 0.0 || hn == 0)
        h[hn++] = q;
      return hn;
    }

    /// h = b * e with zero elimination (Scale-Expansion). h must not alias e.
    int scale_expansion(int elen, const double *e, double b, double *h)
    {
      if (elen == 0)
        return 0;
      double q, hh, product1, product0, sum;
      int    hn = 0;
      two_product(e[0], b, q, hh);
      if (hh != 0.0)
        h[hn++] = hh;
      for (int i = 1; i < elen; ++i)
        {
          two_product(e[i], b, product1, product0);
          two_sum(q, product0, sum, hh);
          if (hh != 0.0)
            h[hn++] = hh;
          two_sum(product1, sum, q, hh);
          if (hh != 0.0)
            h[hn++] = hh;
        }
      if (q != 0.0 || hn == 0)
        h[hn++] = q;
      return hn;
    }

    /// h = e * f: sum of f_j * e over the components of f. `scratch` holds at least
    /// 2*elen*flen doubles twice over.
    int expansion_product(int elen, const double *e, int flen, const double *f, double *h, double *scratch)
    {
      double *part = scratch;
      double *acc  = scratch + 2 * elen;
      int     hn   = 0;
      for (int j = 0; j < flen; ++j)
        {
          const int pn = scale_expansion(elen, e, f[j], part);
          const int n  = expansion_sum(hn, h, pn, part, acc);
          for (int i = 0; i < n; ++i)
            h[i] = acc[i];
          hn = n;
        }
      return hn;
    }

    /// Sign of an expansion: the sign of its largest (last nonzero) component.
    int expansion_sign(int n, const double *e)
    {
      for (int i = n - 1; i >= 0; --i)
        if (e[i] != 0.0)
          return e[i] > 0.0 ? 1 : -1;
      return 0;
    }

    /// Difference a - b as a (length ≤ 2, zero-eliminated) expansion.
    int exact_difference(double a, double b, double *h)
    {
      double x, y;
      two_diff(a, b, x, y);
      int n = 0;
      if (y != 0.0)
        h[n++] = y;
      if (x != 0.0 || n == 0)
        h[n++] = x;
      return n;
    }
  } // namespace

  /// Exact sign of (a.x-c.x)(b.y-c.y) - (a.y-c.y)(b.x-c.x).
  int detail::orient2d_exact(Point a, Point b, Point c)
  {
    double    acx[2], acy[2], bcx[2], bcy[2];
    const int nacx = exact_difference(a.x, c.x, acx);
    const int nacy = exact_difference(a.y, c.y, acy);
    const int nbcx = exact_difference(b.x, c.x, bcx);
    const int nbcy = exact_difference(b.y, c.y, bcy);
    double    left[8], right[8], scratch[16], det[16];
    const int nl = expansion_product(nacx, acx, nbcy, bcy, left, scratch);
    int       nr = expansion_product(nacy, acy, nbcx, bcx, right, scratch);
    for (int i = 0; i < nr; ++i)
      right[i] = -right[i];
    const int nd = expansion_sum(nl, left, nr, right, det);
    return expansion_sign(nd, det);
  }

  /// Exact incircle determinant of eq. (A3) reduced to 3×3 by subtracting d:
  /// lift(a) * cross(b, c) + lift(b) * cross(c, a) + lift(c) * cross(a, b).
  int detail::incircle_exact(Point a, Point b, Point c, Point d)
  {
    double      dx[3][2], dy[3][2];
    int         ndx[3], ndy[3];
    const Point p[3] = {a, b, c};
    for (int i = 0; i < 3; ++i)
      {
        ndx[i] = exact_difference(p[i].x, d.x, dx[i]);
        ndy[i] = exact_difference(p[i].y, d.y, dy[i]);
      }
    // Bounds: squares 8, lift 16, cross 16, term 512, total 1536.
    double scratch[2 * 2 * 16 * 16 + 64];
    double total[1536], acc[1536];
    int    ntotal = 0;
    for (int i = 0; i < 3; ++i)
      {
        const int j = (i + 1) % 3, k = (i + 2) % 3;
        double    xx[8], yy[8], lift[16];
        const int nxx   = expansion_product(ndx[i], dx[i], ndx[i], dx[i], xx, scratch);
        const int nyy   = expansion_product(ndy[i], dy[i], ndy[i], dy[i], yy, scratch);
        const int nlift = expansion_sum(nxx, xx, nyy, yy, lift);

        double    l[8], r[8], cr[16];
        const int nl = expansion_product(ndx[j], dx[j], ndy[k], dy[k], l, scratch);
        const int nr = expansion_product(ndy[j], dy[j], ndx[k], dx[k], r, scratch);
        for (int m = 0; m < nr; ++m)
          r[m] = -r[m];
        const int ncr = expansion_sum(nl, l, nr, r, cr);

        double    term[512];
        const int nterm = expansion_product(nlift, lift, ncr, cr, term, scratch);
        const int n     = expansion_sum(ntotal, total, nterm, term, acc);
        for (int m = 0; m < n; ++m)
          total[m] = acc[m];
        ntotal = n;
      }
    return expansion_sign(ntotal, total);
  }

  bool on_segment(Point a, Point b, Point p)
  {
    if (orient2d(a, b, p) != 0)
      return false;
    // Collinear: between a and b iff inside their bounding box (coordinate comparisons).
    return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
           p.y <= std::max(a.y, b.y);
  }

  SegmentIntersection intersect_segments(Point a, Point b, Point c, Point d)
  {
    // A.3: [(C left of AB) xor (D left of AB)] and [(A left of CD) xor (B left of CD)],
    // with the collinear cases of Figure A.1 decided exactly.
    const int o1 = orient2d(a, b, c), o2 = orient2d(a, b, d);
    const int o3 = orient2d(c, d, a), o4 = orient2d(c, d, b);

    if (o1 == 0 && o2 == 0)
      {
        // All four collinear (or a degenerate segment): compare along the line.
        const bool ab_point = a == b, cd_point = c == d;
        if (ab_point && cd_point)
          return a == c ? SegmentIntersection::touch : SegmentIntersection::none;
        if (ab_point)
          return on_segment(c, d, a) ? SegmentIntersection::touch : SegmentIntersection::none;
        if (cd_point)
          return on_segment(a, b, c) ? SegmentIntersection::touch : SegmentIntersection::none;
        // Project on the dominant axis of ab (exact: coordinate comparisons only).
        const bool use_x = std::fabs(b.x - a.x) >= std::fabs(b.y - a.y);
        auto       key   = [use_x](Point p) { return use_x ? p.x : p.y; };
        double     lo1 = key(a), hi1 = key(b), lo2 = key(c), hi2 = key(d);
        if (lo1 > hi1)
          std::swap(lo1, hi1);
        if (lo2 > hi2)
          std::swap(lo2, hi2);
        const double lo = std::max(lo1, lo2), hi = std::min(hi1, hi2);
        if (lo > hi)
          return SegmentIntersection::none;
        if (lo == hi)
          return SegmentIntersection::touch;
        return SegmentIntersection::overlap;
      }
    if (o1 * o2 > 0 || o3 * o4 > 0)
      return SegmentIntersection::none;
    if (o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0)
      return SegmentIntersection::proper;
    return SegmentIntersection::touch;
  }
} // namespace afd
