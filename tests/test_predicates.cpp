// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the exact predicates against exact integer arithmetic on inputs that
// are integers times a power of two (so __int128 evaluates the determinants exactly).
#include <afd/core/predicates.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace afd;

namespace
{
  __extension__ typedef __int128 i128; // exact reference arithmetic (GCC/Clang)

  int sign(i128 v)
  {
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
  }
  int sign(double v)
  {
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
  }

  /// Integer coordinates of p scaled by 2^e (must be exact integers).
  i128 scaled(double v, int e)
  {
    const double s = std::ldexp(v, e);
    EXPECT_EQ(s, std::nearbyint(s));
    return static_cast<i128>(s);
  }

  int orient_reference(Point a, Point b, Point c, int e)
  {
    const i128 ax = scaled(a.x, e), ay = scaled(a.y, e), bx = scaled(b.x, e), by = scaled(b.y, e),
               cx = scaled(c.x, e), cy = scaled(c.y, e);
    return sign((ax - cx) * (by - cy) - (ay - cy) * (bx - cx));
  }

  int incircle_reference(Point a, Point b, Point c, Point d, int e)
  {
    const i128 adx = scaled(a.x, e) - scaled(d.x, e), ady = scaled(a.y, e) - scaled(d.y, e);
    const i128 bdx = scaled(b.x, e) - scaled(d.x, e), bdy = scaled(b.y, e) - scaled(d.y, e);
    const i128 cdx = scaled(c.x, e) - scaled(d.x, e), cdy = scaled(c.y, e) - scaled(d.y, e);
    const i128 al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
    return sign(al * (bdx * cdy - cdx * bdy) + bl * (cdx * ady - adx * cdy) + cl * (adx * bdy - bdx * ady));
  }

  int orient_naive(Point a, Point b, Point c)
  {
    return sign((a.x - c.x) * (b.y - c.y) - (a.y - c.y) * (b.x - c.x));
  }

  int incircle_naive(Point a, Point b, Point c, Point d)
  {
    const double adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y, cdx = c.x - d.x,
                 cdy = c.y - d.y;
    return sign((adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) +
                (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy) +
                (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady));
  }
} // namespace

// Shewchuk's Figure 1 experiment: a 256x256 grid of points one ulp apart near
// (0.5, 0.5) tested against the line through (12, 12) and (24, 24).
TEST(Predicates, Orient2dUlpGridMatchesExactReference)
{
  const double ulp = std::ldexp(1.0, -53);
  const Point  b{12.0, 12.0}, c{24.0, 24.0};
  int          naive_wrong = 0, zeros = 0;
  for (int i = 0; i < 256; ++i)
    for (int j = 0; j < 256; ++j)
      {
        const Point a{0.5 + i * ulp, 0.5 + j * ulp};
        const int   expected = orient_reference(a, b, c, 53);
        ASSERT_EQ(orient2d(a, b, c), expected) << i << ' ' << j;
        ASSERT_EQ(orient2d(b, c, a), expected);
        ASSERT_EQ(orient2d(b, a, c), -expected);
        naive_wrong += orient_naive(a, b, c) != expected;
        zeros += expected == 0;
      }
  // The experiment is only meaningful if naive evaluation actually fails here.
  EXPECT_GT(naive_wrong, 1000);
  EXPECT_EQ(zeros, 256); // the diagonal i == j is collinear
}

TEST(Predicates, Orient2dPerturbedDiagonal)
{
  // Points on y = x with one coordinate moved by one ulp: exact sign of the move.
  const Point a{0.1, 0.1}, b{0.7, 0.7};
  for (double t : {0.3, 0.45, 1e-3, 123.0})
    {
      const Point on{t, t};
      EXPECT_EQ(orient2d(a, b, on), 0) << t;
      EXPECT_EQ(orient2d(a, b, {t, std::nextafter(t, 1e300)}), 1) << t;
      EXPECT_EQ(orient2d(a, b, {t, std::nextafter(t, -1e300)}), -1) << t;
      EXPECT_EQ(orient2d(a, b, {std::nextafter(t, 1e300), t}), -1) << t;
    }
}

TEST(Predicates, Orient2dRandomNearDegenerateVsReference)
{
  // Random integer points scaled by 2^-40 plus an offset, third point on the line
  // through the first two up to a few units in the last place.
  std::mt19937_64                          rng(42);
  std::uniform_int_distribution<long long> coord(-(1LL << 30), 1LL << 30);
  std::uniform_int_distribution<int>       jitter(-2, 2);
  for (int n = 0; n < 20000; ++n)
    {
      const double    s = std::ldexp(1.0, -40);
      const Point     a{coord(rng) * s, coord(rng) * s};
      const Point     b{coord(rng) * s, coord(rng) * s};
      const long long k = coord(rng) % 64;
      // c = a + k (b - a) / 64 + jitter: integer coordinates times s/64
      const double s64 = s / 64;
      const Point  c{a.x + (k * ((b.x - a.x) / s)) * s64 + jitter(rng) * s64,
                    a.y + (k * ((b.y - a.y) / s)) * s64 + jitter(rng) * s64};
      ASSERT_EQ(orient2d(a, b, c), orient_reference(a, b, c, 46)) << n;
    }
}

TEST(Predicates, Orient2dLargeOffsetAndTinyScale)
{
  for (double offset : {0.0, 1e8, -3.3e8})
    for (double scale : {1.0, 1e-6, 1e-12})
      {
        // Points with x == y lie exactly on the line y = x, whatever the rounding.
        const double ax = offset, bx = offset + 3e3 * scale, px = offset + 2e3 * scale;
        if (ax == bx)
          continue;
        const Point a{ax, ax}, b{bx, bx}, on{px, px};
        EXPECT_EQ(orient2d(a, b, on), 0);
        EXPECT_EQ(orient2d(a, b, {px, std::nextafter(px, 1e300)}), 1);
        EXPECT_EQ(orient2d(a, b, {px, std::nextafter(px, -1e300)}), -1);
        EXPECT_EQ(orient2d(a, b, {std::nextafter(px, 1e300), px}), -1);
      }
  // Tiny triangle far from the origin.
  const Point a{1e8, 1e8}, b{1e8 + 1e-8, 1e8}, c{1e8, 1e8 + 1e-8};
  EXPECT_EQ(orient2d(a, b, c), 1);
  EXPECT_EQ(orient2d(a, c, b), -1);
}

TEST(Predicates, IncircleCocircularIsExactlyZero)
{
  // Integer points on the circle of radius 5 (3-4-5 triangles), at several offsets
  // and scales that keep them representable.
  const Point circle[] = {{5, 0}, {4, 3}, {3, 4}, {0, 5}, {-3, 4}, {-4, -3}, {0, -5}, {3, -4}};
  for (double offset : {0.0, 1e8, std::ldexp(1.0, 27)})
    for (double scale : {1.0, std::ldexp(1.0, -40), 1024.0})
      {
        auto p = [&](int i) { return Point{offset + scale * circle[i].x, offset + scale * circle[i].y}; };
        for (int i = 0; i < 8; ++i)
          for (int j = i + 1; j < 8; ++j)
            for (int k = j + 1; k < 8; ++k)
              for (int l = 0; l < 8; ++l)
                {
                  if (l == i || l == j || l == k)
                    continue;
                  // Skip scales whose offset sum rounds (then the points are not co-circular).
                  if (offset + scale * 5 - offset != scale * 5)
                    continue;
                  EXPECT_EQ(incircle(p(i), p(j), p(k), p(l)), 0);
                }
      }
}

TEST(Predicates, IncircleBasicOrientation)
{
  const Point a{0, 0}, b{1, 0}, c{0, 1};
  EXPECT_EQ(incircle(a, b, c, {0.4, 0.4}), 1);
  EXPECT_EQ(incircle(a, b, c, {2, 2}), -1);
  EXPECT_EQ(incircle(a, c, b, {0.4, 0.4}), -1); // clockwise flips the sign
  EXPECT_EQ(incircle(a, b, c, {1, 1}), 0);
}

TEST(Predicates, IncirclePerturbedCocircularVsReference)
{
  // Co-circular points at offset 2^27 moved by a few ulps (2^-25 there): the exact sign
  // comes from an __int128 evaluation on coordinates scaled by 2^25.
  const Point                        circle[] = {{5, 0}, {3, 4}, {-4, 3}, {0, -5}, {-3, -4}, {4, -3}};
  const double                       offset   = std::ldexp(1.0, 27);
  const double                       u        = std::ldexp(1.0, -25);
  std::mt19937_64                    rng(7);
  std::uniform_int_distribution<int> jitter(-3, 3);
  std::uniform_int_distribution<int> pick(0, 5);
  int                                naive_wrong = 0, n_zero = 0;
  for (int n = 0; n < 20000; ++n)
    {
      Point p[4];
      int   idx[4];
      for (int m = 0; m < 4; ++m)
        {
          bool again;
          do
            {
              idx[m] = pick(rng);
              again  = false;
              for (int q = 0; q < m; ++q)
                again = again || idx[q] == idx[m];
            }
          while (again);
          p[m] = {offset + circle[idx[m]].x + jitter(rng) * u, offset + circle[idx[m]].y + jitter(rng) * u};
        }
      const int expected = incircle_reference(p[0], p[1], p[2], p[3], 25);
      ASSERT_EQ(incircle(p[0], p[1], p[2], p[3]), expected) << n;
      naive_wrong += incircle_naive(p[0], p[1], p[2], p[3]) != expected;
      n_zero += expected == 0;
    }
  EXPECT_GT(naive_wrong, 0);
  EXPECT_GT(n_zero, 0);
}

TEST(Predicates, IncircleTinyScale)
{
  const double s = 1e-12;
  const Point  a{0, 0}, b{s, 0}, c{0, s};
  EXPECT_EQ(incircle(a, b, c, {s, s}), 0);
  EXPECT_EQ(incircle(a, b, c, {s, std::nextafter(s, 0.0)}), 1);
  EXPECT_EQ(incircle(a, b, c, {s, std::nextafter(s, 1.0)}), -1);
}

TEST(Predicates, SegmentIntersectionCases)
{
  using SI = SegmentIntersection;
  EXPECT_EQ(intersect_segments({0, 0}, {2, 2}, {0, 2}, {2, 0}), SI::proper);
  EXPECT_EQ(intersect_segments({0, 0}, {1, 1}, {0, 2}, {2, 0}), SI::touch); // endpoint on cd
  EXPECT_EQ(intersect_segments({0, 0}, {1, 0}, {1, 0}, {2, 5}), SI::touch); // shared endpoint
  EXPECT_EQ(intersect_segments({0, 0}, {1, 0}, {2, 0}, {3, 0}), SI::none);  // collinear apart
  EXPECT_EQ(intersect_segments({0, 0}, {2, 0}, {2, 0}, {3, 0}), SI::touch); // collinear, one point
  EXPECT_EQ(intersect_segments({0, 0}, {2, 0}, {1, 0}, {3, 0}), SI::overlap);
  EXPECT_EQ(intersect_segments({0, 0}, {0, 2}, {0, 3}, {0, 1}), SI::overlap); // vertical
  EXPECT_EQ(intersect_segments({0, 0}, {1, 0}, {0, 1}, {1, 1}), SI::none);
  EXPECT_EQ(intersect_segments({0, 0}, {1, 1}, {0.5, 0.6}, {2, 3}), SI::none);
  // One ulp decides between proper crossing and a miss.
  const double t = 0.3;
  EXPECT_EQ(intersect_segments({0, 0}, {1, 1}, {t, std::nextafter(t, 1.0)}, {1, 0}), SI::proper);
  EXPECT_EQ(intersect_segments({0, 0}, {1, 1}, {t, t}, {1, 0}), SI::touch);
  EXPECT_EQ(intersect_segments({0, 0}, {1, 1}, {t, std::nextafter(t, 0.0)}, {1, 0}), SI::none);
}

TEST(Predicates, OnSegment)
{
  EXPECT_TRUE(on_segment({0, 0}, {1, 1}, {0.25, 0.25}));
  EXPECT_TRUE(on_segment({0, 0}, {1, 1}, {1, 1}));
  EXPECT_FALSE(on_segment({0, 0}, {1, 1}, {2, 2}));
  EXPECT_FALSE(on_segment({0, 0}, {1, 1}, {0.25, std::nextafter(0.25, 1.0)}));
  EXPECT_TRUE(on_segment({1e8, 1e8}, {1e8 + 4, 1e8 + 4}, {1e8 + 1, 1e8 + 1}));
}
