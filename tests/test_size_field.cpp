// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the size field (§3.1): eqs. (1)–(2), clamps, gradation limit, errors.
#include <afd/core/errors.h>
#include <afd/sizing/size_field.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <thread>

using namespace afd;

namespace
{
  // Four points around the query (0.5, 0.5) plus a far one that the 4-NN must ignore.
  std::vector<DensityPoint> square_points()
  {
    return {{{0, 0}, 1.0, 0.0},
            {{2, 0}, 2.0, 1.0},
            {{0, 2}, 3.0, 0.0},
            {{2, 2}, 4.0, 3.0},
            {{10, 10}, 100.0, 0.0}};
  }
} // namespace

TEST(UniformSizeField, ReturnsItsValue)
{
  const UniformSizeField f(0.25);
  EXPECT_EQ(f.h({3, -7}), 0.25);
  EXPECT_EQ(f.h_min(), 0.25);
  EXPECT_EQ(f.h_max(), 0.25);
}

TEST(UniformSizeField, RejectsBadValues)
{
  EXPECT_THROW(UniformSizeField(0.0), SizeFieldError);
  EXPECT_THROW(UniformSizeField(-1.0), SizeFieldError);
  EXPECT_THROW(UniformSizeField(std::numeric_limits<double>::quiet_NaN()), SizeFieldError);
  EXPECT_THROW(UniformSizeField(std::numeric_limits<double>::infinity()), SizeFieldError);
}

TEST(DensitySizeField, Equation1AtAHandComputedPoint)
{
  // r² = 0.5, 2.5, 2.5, 4.5 → 1/r² = 2, 0.4, 0.4, 2/9:
  // h = (2·1 + 0.4·2 + 0.4·3 + 2/9·4) / (2 + 0.4 + 0.4 + 2/9) = 55/34.
  const DensitySizeField f(square_points());
  EXPECT_NEAR(f.h({0.5, 0.5}), 55.0 / 34.0, 1e-14);
}

TEST(DensitySizeField, Equation2AtAHandComputedPoint)
{
  // As above with 1/(1+ω) = 1, 1/2, 1, 1/4: h = (2 + 0.4 + 1.2 + 2/9) / (2 + 0.2 + 0.4 + 1/18)
  // = 344/239.
  DensityFieldOptions options;
  options.weighted = true;
  const DensitySizeField f(square_points(), options);
  EXPECT_NEAR(f.h({0.5, 0.5}), 344.0 / 239.0, 1e-14);
}

TEST(DensitySizeField, AllPointsWhenFewerThanNNearest)
{
  // Two points, n = 4: both are used. Midpoint → mean.
  const DensitySizeField f({{{0, 0}, 1.0}, {{1, 0}, 3.0}});
  EXPECT_NEAR(f.h({0.5, 0.0}), 2.0, 1e-15);
}

TEST(DensitySizeField, ExactAtADensityPointAndContinuousNearIt)
{
  const DensitySizeField f(square_points());
  EXPECT_EQ(f.h({2, 0}), 2.0);
  EXPECT_EQ(f.h({0, 2}), 3.0);
  EXPECT_NEAR(f.h({2 + 1e-9, 0}), 2.0, 1e-12);
  // Tiny distances (1/r² would overflow without scaling) stay finite and exact.
  EXPECT_NEAR(f.h({2 + 1e-200, 0}), 2.0, 1e-12);
}

TEST(DensitySizeField, Clamps)
{
  DensityFieldOptions options;
  options.h_min = 1.5;
  options.h_max = 3.5;
  const DensitySizeField f(square_points(), options);
  EXPECT_EQ(f.h({0, 0}), 1.5);
  EXPECT_EQ(f.h({2, 2}), 3.5);
  EXPECT_NEAR(f.h({0.5, 0.5}), 55.0 / 34.0, 1e-14);
  EXPECT_EQ(f.h_min(), 1.5);
  EXPECT_EQ(f.h_max(), 3.5);
}

TEST(DensitySizeField, BoundsEnclosesTheField)
{
  const DensitySizeField f(square_points());
  EXPECT_EQ(f.h_min(), 1.0);
  EXPECT_EQ(f.h_max(), 100.0);
  std::mt19937                           rng(3);
  std::uniform_real_distribution<double> u(-5, 15);
  for (int i = 0; i < 1000; ++i)
    {
      const double h = f.h({u(rng), u(rng)});
      EXPECT_GE(h, f.h_min());
      EXPECT_LE(h, f.h_max());
    }
}

TEST(DensitySizeField, GradationLimitsTheGrowth)
{
  // A fine spot in a coarse field: without a limit h jumps from 0.01 to ~1 within a
  // short distance.
  std::vector<DensityPoint> pts = {
      {{0.5, 0.5}, 0.01}, {{0, 0}, 1.0}, {{1, 0}, 1.0}, {{0, 1}, 1.0}, {{1, 1}, 1.0}};
  DensityFieldOptions    options;
  const DensitySizeField raw(pts, options);
  options.gradation = 0.3;
  options.bounds.add({0, 0});
  options.bounds.add({1, 1});
  const DensitySizeField limited(pts, options);

  const double g = options.gradation, cell = limited.gradation_grid_spacing();
  ASSERT_GT(cell, 0.0);
  EXPECT_LE(cell, 0.01); // ≈ min h / 2
  // Bilinear interpolation of node values from a g-Lipschitz cone errs by ≤ g·√2·cell.
  const double slack = 2 * std::sqrt(2.0) * g * cell;

  std::mt19937                           rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  double                                 worst = 0.0;
  for (int i = 0; i < 20000; ++i)
    {
      const Point  x{u(rng), u(rng)}, y{u(rng), u(rng)};
      const double excess = std::abs(limited.h(x) - limited.h(y)) - g * distance(x, y);
      worst               = std::max(worst, excess);
      // Never larger than the unlimited field (up to the interpolation error).
      EXPECT_LE(limited.h(x), raw.h(x) + slack);
    }
  EXPECT_LE(worst, slack);
  // The limit is active: 0.3 away from the spot h ≤ 0.01 + 0.3·0.3, far below raw.
  EXPECT_LE(limited.h({0.8, 0.5}), 0.01 + g * 0.3 + slack);
  EXPECT_LT(limited.h({0.8, 0.5}), 0.5 * raw.h({0.8, 0.5}));
  EXPECT_NEAR(limited.h({0.5, 0.5}), 0.01, slack);
  EXPECT_GE(limited.h_min(), 0.01 - 1e-15);
  EXPECT_LE(limited.h_max(), 1.0);
}

TEST(DensitySizeField, GradationLeavesASlowFieldAlone)
{
  // A field whose slope stays far below the limit: the limit changes nothing (up to
  // the bilinear interpolation of the grid).
  std::vector<DensityPoint> pts = {{{0, 0}, 1.0}, {{10, 0}, 2.0}};
  DensityFieldOptions       options;
  const DensitySizeField    raw(pts, options);
  options.gradation = 5.0;
  options.bounds.add({0, 0});
  options.bounds.add({10, 1});
  const DensitySizeField limited(pts, options);
  for (double x = 0; x <= 10; x += 0.37)
    EXPECT_NEAR(limited.h({x, 0.5}), raw.h({x, 0.5}), 0.02);
}

TEST(DensitySizeField, ConcurrentQueriesAgree)
{
  const DensitySizeField f(square_points());
  std::vector<double>    a(5000), b(5000);
  auto                   run = [&](std::vector<double> &out) {
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = f.h({0.001 * i, 0.002 * i});
  };
  std::thread t1(run, std::ref(a)), t2(run, std::ref(b));
  t1.join();
  t2.join();
  EXPECT_EQ(a, b);
}

TEST(DensitySizeField, ErrorsNameThePoint)
{
  try
    {
      DensitySizeField({{{0, 0}, 1.0}, {{1.5, 2.5}, -2.0}});
      FAIL() << "negative h accepted";
    }
  catch (const SizeFieldError &e)
    {
      EXPECT_EQ(e.location().vertex, 1);
      ASSERT_TRUE(e.location().where.has_value());
      EXPECT_EQ(e.location().where->x, 1.5);
      EXPECT_EQ(e.location().where->y, 2.5);
      EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos);
    }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DensitySizeField({}), SizeFieldError);
  EXPECT_THROW(DensitySizeField({{{0, 0}, 0.0}}), SizeFieldError);
  EXPECT_THROW(DensitySizeField({{{0, 0}, nan}}), SizeFieldError);
  EXPECT_THROW(DensitySizeField({{{nan, 0}, 1.0}}), SizeFieldError);

  DensityFieldOptions bad_clamps;
  bad_clamps.h_min = 2.0;
  bad_clamps.h_max = 1.0;
  EXPECT_THROW(DensitySizeField({{{0, 0}, 1.0}}, bad_clamps), SizeFieldError);

  DensityFieldOptions no_bounds;
  no_bounds.gradation = 0.2;
  EXPECT_THROW(DensitySizeField({{{0, 0}, 1.0}}, no_bounds), SizeFieldError);

  DensityFieldOptions bad_weight;
  bad_weight.weighted = true;
  EXPECT_THROW(DensitySizeField({{{0, 0}, 1.0, -1.0}}, bad_weight), SizeFieldError);

  DensityFieldOptions no_neighbours;
  no_neighbours.n_nearest = 0;
  EXPECT_THROW(DensitySizeField({{{0, 0}, 1.0}}, no_neighbours), SizeFieldError);
}
