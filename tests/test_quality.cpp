// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the quality measures (§5, eqs. (6)–(8)) and of the size conformity.
#include <afd/core/mesh.h>
#include <afd/pipeline/quality.h>
#include <afd/sizing/size_field.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace afd;

namespace
{
  constexpr double pi = 3.14159265358979323846;

  Mesh two_triangle_square()
  {
    Mesh m;
    m.points       = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    m.vertex_flags = {3, 3, 3, 3};
    m.triangles    = {0, 1, 2, 0, 2, 3};
    compute_neighbors(m);
    return m;
  }
} // namespace

TEST(TriangleQuality, HandComputedValues)
{
  const double s3 = std::sqrt(3.0);
  EXPECT_NEAR(triangle_quality({0, 0}, {1, 0}, {0.5, s3 / 2}), 0.0, 1e-15);
  // 90°, 45°, 45°: δ = π/6, π/12, π/12 → f = π/√24.
  EXPECT_NEAR(triangle_quality({0, 0}, {1, 0}, {0, 1}), pi / std::sqrt(24.0), 1e-15);
  // 30°, 60°, 90°: δ = π/6, 0, π/6 → f = π√2/6.
  EXPECT_NEAR(triangle_quality({0, 0}, {s3, 0}, {0, 1}), pi * std::sqrt(2.0) / 6, 1e-15);
  // Orientation does not matter: the interior angles are the same.
  EXPECT_NEAR(triangle_quality({0, 0}, {0, 1}, {s3, 0}), pi * std::sqrt(2.0) / 6, 1e-15);
}

TEST(TriangleQuality, DegenerateAnglesAreAccurate)
{
  // Angles ≈ 0, 0, π: f = sqrt(2(π/3)² + (2π/3)²) = π√6/3, up to the 2e-12 rad angles.
  EXPECT_NEAR(triangle_quality({0, 0}, {1, 0}, {0.5, 1e-12}), pi * std::sqrt(6.0) / 3, 1e-11);
  // A needle: angles ≈ 0, π/2, π/2.
  const double f = triangle_quality({0, 0}, {1e6, 0}, {1e6, 1e-6});
  EXPECT_NEAR(f, std::sqrt(pi * pi / 9 + 2 * pi * pi / 36), 1e-11);
}

TEST(QuadQuality, HandComputedValues)
{
  EXPECT_NEAR(quad_quality({0, 0}, {1, 0}, {1, 1}, {0, 1}), 0.0, 1e-15);
  EXPECT_NEAR(quad_quality({0, 0}, {3, 0}, {3, 1}, {0, 1}), 0.0, 1e-15);
  // Rhombus 60°/120°: every δ = π/6 → f = π/3.
  const double s3 = std::sqrt(3.0);
  EXPECT_NEAR(quad_quality({0, 0}, {1, 0}, {1.5, s3 / 2}, {0.5, s3 / 2}), pi / 3, 1e-14);
}

TEST(QuadQuality, ReflexAngleCounts)
{
  // Counter-clockwise non-convex quad; its reflex angle at d is 2π minus the others.
  const double ta = std::atan(0.5), tb = pi / 2, tc = std::atan2(2.0, 3.0);
  const double td = 2 * pi - ta - tb - tc;
  ASSERT_GT(td, pi);
  const double expected = std::sqrt((pi / 2 - ta) * (pi / 2 - ta) + (pi / 2 - tb) * (pi / 2 - tb) +
                                    (pi / 2 - tc) * (pi / 2 - tc) + (pi / 2 - td) * (pi / 2 - td));
  EXPECT_NEAR(quad_quality({0, 0}, {2, 0}, {2, 2}, {1, 0.5}), expected, 1e-14);
}

TEST(EquivalentAngle, PaperTable1Values)
{
  // §6 and Table 1: f_T 0.376 ↔ ±12.4°, 1.013 ↔ ±33.5°, 0.421 ↔ ±13.9°, 1.050 ↔ ±34.7°;
  // f_Q 1.523 ↔ ±43.6°, 0.815 ↔ ±23.3°.
  EXPECT_NEAR(equivalent_angle_deviation_deg(0.376, 3), 12.4, 0.05);
  EXPECT_NEAR(equivalent_angle_deviation_deg(1.013, 3), 33.5, 0.05);
  EXPECT_NEAR(equivalent_angle_deviation_deg(0.421, 3), 13.9, 0.05);
  EXPECT_NEAR(equivalent_angle_deviation_deg(1.050, 3), 34.7, 0.05);
  EXPECT_NEAR(equivalent_angle_deviation_deg(1.523, 4), 43.6, 0.05);
  EXPECT_NEAR(equivalent_angle_deviation_deg(0.815, 4), 23.3, 0.06);
  // §5: the limits π/√12 (triangles) and π/2 (quads) are ±30° and ±45°.
  EXPECT_NEAR(equivalent_angle_deviation_deg(pi / std::sqrt(12.0), 3), 30.0, 1e-12);
  EXPECT_NEAR(equivalent_angle_deviation_deg(pi / 2, 4), 45.0, 1e-12);
}

TEST(MeasureQuality, StatisticsAndHistograms)
{
  Mesh         m;
  const double s3       = std::sqrt(3.0);
  m.points              = {{0, 0}, {1, 0}, {0.5, s3 / 2}, {2, 0}, {3, 0}, {2, 1}};
  m.triangles           = {0, 1, 2, 3, 4, 5}; // equilateral, right isosceles
  const QualityReport r = measure_quality(m);
  EXPECT_EQ(r.triangles.n, 2u);
  EXPECT_NEAR(r.triangles.min, 0.0, 1e-15);
  EXPECT_NEAR(r.triangles.max, pi / std::sqrt(24.0), 1e-15);
  EXPECT_NEAR(r.triangles.mean, pi / std::sqrt(24.0) / 2, 1e-15);
  EXPECT_NEAR(r.min_angle_deg, 45.0, 1e-12);
  EXPECT_NEAR(r.max_angle_deg, 90.0, 1e-12);
  EXPECT_EQ(r.quads.n, 0u);
  // f = 0 → bin 0; f = 0.641 → bin 6. Minimum angles 60° → last bin, 45° → bin 4.
  for (std::size_t i = 0; i < r.histogram.size(); ++i)
    EXPECT_EQ(r.histogram[i], (i == 0 || i == 6) ? 1u : 0u) << "bin " << i;
  for (std::size_t i = 0; i < r.min_angle_histogram.size(); ++i)
    EXPECT_EQ(r.min_angle_histogram[i], (i == 4 || i == 5) ? 1u : 0u) << "bin " << i;
}

TEST(MeasureQuality, EmptyMesh)
{
  const QualityReport r = measure_quality(Mesh{});
  EXPECT_EQ(r.triangles.n, 0u);
}

TEST(SizeConformity, EachEdgeOnce)
{
  // Four sides of length 1 and a diagonal of √2 against h = 1: ratios 1, 1, 1, 1, √2.
  Mesh m = two_triangle_square();
  for (const bool with_neighbors : {true, false})
    {
      if (!with_neighbors)
        m.neighbors.clear();
      const SizeConformity c = measure_size_conformity(m, UniformSizeField(1.0));
      EXPECT_EQ(c.n_edges, 5u);
      EXPECT_NEAR(c.median, 1.0, 1e-15);
      EXPECT_NEAR(c.p05, 1.0, 1e-15);
      EXPECT_NEAR(c.p95, std::sqrt(2.0), 1e-15);
      EXPECT_NEAR(c.share_in_range, 0.8, 1e-15);
    }
  // h = 2: every ratio halves; only the diagonal (0.707) stays in range.
  const SizeConformity half = measure_size_conformity(m, UniformSizeField(2.0));
  EXPECT_NEAR(half.median, 0.5, 1e-15);
  EXPECT_NEAR(half.share_in_range, 0.2, 1e-15);
}

TEST(MeasureQuality, TheSameOnEveryThreadCountAndExactPercentiles)
{
  // A jittered grid of 2 · 150² = 45 000 triangles: several chunks of the measures.
  Mesh      m;
  const int n = 151;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      {
        const double jitter =
            (i > 0 && j > 0 && i < n - 1 && j < n - 1) ? 0.2 * std::sin(7.0 * i + 3.0 * j) : 0.0;
        m.points.push_back({i + jitter, j + 0.5 * jitter});
      }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i)
      {
        const VertexId a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
        m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
      }
  m.vertex_flags.assign(m.points.size(), 0);
  compute_neighbors(m);
  const UniformSizeField size(1.1);
  const QualityReport    q1 = measure_quality(m, {}, 1);
  const SizeConformity   c1 = measure_size_conformity(m, size, {}, 1);
  for (const unsigned threads : {2u, 3u, 0u})
    {
      const QualityReport  q = measure_quality(m, {}, threads);
      const SizeConformity c = measure_size_conformity(m, size, {}, threads);
      EXPECT_EQ(q.triangles.mean, q1.triangles.mean);
      EXPECT_EQ(q.triangles.min, q1.triangles.min);
      EXPECT_EQ(q.triangles.max, q1.triangles.max);
      EXPECT_EQ(q.min_angle_deg, q1.min_angle_deg);
      EXPECT_EQ(q.histogram, q1.histogram);
      EXPECT_EQ(q.min_angle_histogram, q1.min_angle_histogram);
      EXPECT_EQ(c.median, c1.median);
      EXPECT_EQ(c.p05, c1.p05);
      EXPECT_EQ(c.p95, c1.p95);
      EXPECT_EQ(c.share_in_range, c1.share_in_range);
    }
  // The percentiles are the nearest-rank ones of all edges, each edge once.
  std::vector<double> ratio;
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    if (m.neighbors[i] == invalid_index || i / 3 < m.neighbors[i])
      {
        const Point p = m.points[m.triangles[i]], q = m.points[m.triangles[i % 3 == 2 ? i - 2 : i + 1]];
        ratio.push_back(distance(p, q) / 1.1);
      }
  std::sort(ratio.begin(), ratio.end());
  ASSERT_EQ(c1.n_edges, ratio.size());
  const auto at = [&](double q) { return ratio[std::size_t(std::lround(q * double(ratio.size() - 1)))]; };
  EXPECT_EQ(c1.median, at(0.5));
  EXPECT_EQ(c1.p05, at(0.05));
  EXPECT_EQ(c1.p95, at(0.95));
  // The mean against a plain sum (chunk sums differ from it by round-off only).
  double sum = 0;
  for (TriangleId t = 0; t < m.n_triangles(); ++t)
    sum += triangle_quality(m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2));
  EXPECT_NEAR(q1.triangles.mean, sum / double(m.n_triangles()), 1e-14);
}
