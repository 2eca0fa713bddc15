// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the smoothing (§5, eqs. (9)–(11)) and of the Delaunay flips between passes.
#include <afd/core/mesh.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/quality.h>
#include <afd/pipeline/smoothing.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

using namespace afd;

namespace
{
  // The paper's smoothing alone (eq. (9) passes, no equilateral passes, boundary nodes
  // fixed): what most tests here examine.
  SmoothingOptions paper_options()
  {
    SmoothingOptions o;
    o.equilateral_iterations = 0;
    o.slide_boundary         = false;
    return o;
  }

  /// n × n cells on the unit square, each cut along a diagonal (alternating, so
  /// that the mesh is not trivially Delaunay after perturbation); border edges
  /// constrained, border vertices flagged. Interior vertices moved by up to
  /// ±`jitter` cells in each direction.
  Mesh perturbed_grid(int n, double jitter, unsigned seed)
  {
    Mesh         m;
    const double h  = 1.0 / n;
    auto         id = [n](int i, int j) { return static_cast<VertexId>(j * (n + 1) + i); };
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        {
          const bool border = i == 0 || j == 0 || i == n || j == n;
          Point      p{i * h, j * h};
          if (!border)
            p = p + Point{u(rng), u(rng)};
          m.points.push_back(p);
          m.vertex_flags.push_back(border ? vertex_boundary : 0);
        }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        {
          const VertexId a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
          if ((i + j) % 2 == 0)
            m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
          else
            m.triangles.insert(m.triangles.end(), {a, b, d, b, c, d});
        }
    compute_neighbors(m);
    m.constrained_edge.assign(m.triangles.size(), 0);
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
      m.constrained_edge[i] = m.neighbors[i] == invalid_index ? 1 : 0;
    m.triangle_region.assign(m.n_triangles(), 0);
    return m;
  }

  double mean_quality(const Mesh &m)
  {
    return measure_quality(m).triangles.mean;
  }

  void expect_positive(const Mesh &m)
  {
    for (TriangleId t = 0; t < m.n_triangles(); ++t)
      EXPECT_GT(orient2d(m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2)), 0) << "triangle " << t;
  }

  // neighbors as compute_neighbors would make them, and constrained flags equal on
  // both sides of every edge.
  void expect_consistent(const Mesh &m)
  {
    Mesh copy = m;
    compute_neighbors(copy);
    EXPECT_EQ(copy.neighbors, m.neighbors);
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
      {
        const TriangleId u = m.neighbors[i];
        if (u == invalid_index)
          continue;
        const VertexId a = m.triangles[i], b = m.triangles[i % 3 == 2 ? i - 2 : i + 1];
        int            twins = 0;
        for (int k = 0; k < 3; ++k)
          if (m.triangles[3 * u + k] == b && m.triangles[3 * u + (k + 1) % 3] == a)
            {
              ++twins;
              EXPECT_EQ(m.constrained_edge[3 * u + k], m.constrained_edge[i]);
            }
        EXPECT_EQ(twins, 1);
      }
  }

  // Every unconstrained interior edge between triangles of one region is locally
  // Delaunay.
  void expect_delaunay(const Mesh &m)
  {
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
      {
        const TriangleId t = static_cast<TriangleId>(i / 3), u = m.neighbors[i];
        if (u == invalid_index || m.constrained_edge[i] || m.triangle_region[t] != m.triangle_region[u])
          continue;
        const VertexId a = m.triangles[i], b = m.triangles[i % 3 == 2 ? i - 2 : i + 1];
        const VertexId c = m.triangles[3 * t + (i % 3 + 2) % 3];
        VertexId       d = invalid_index;
        for (int k = 0; k < 3; ++k)
          if (m.triangles[3 * u + k] != a && m.triangles[3 * u + k] != b)
            d = m.triangles[3 * u + k];
        ASSERT_NE(d, invalid_index);
        EXPECT_LE(incircle(m.points[a], m.points[b], m.points[c], m.points[d]), 0)
            << "edge " << a << "-" << b;
      }
  }

  std::set<std::pair<VertexId, VertexId>> constrained_pairs(const Mesh &m)
  {
    std::set<std::pair<VertexId, VertexId>> pairs;
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
      if (m.constrained_edge[i])
        {
          const VertexId a = m.triangles[i], b = m.triangles[i % 3 == 2 ? i - 2 : i + 1];
          pairs.insert({std::min(a, b), std::max(a, b)});
        }
    return pairs;
  }
} // namespace

TEST(PolygonAreaCentroid, Equations10And11)
{
  const Point  square[4] = {{1, 1}, {3, 1}, {3, 3}, {1, 3}};
  AreaCentroid r         = polygon_area_centroid(square, 4);
  EXPECT_NEAR(r.area, 4.0, 1e-14);
  EXPECT_NEAR(r.centroid.x, 2.0, 1e-14);
  EXPECT_NEAR(r.centroid.y, 2.0, 1e-14);
  // A triangle: the vertex mean.
  const Point tri[3] = {{0, 0}, {4, 0}, {1, 3}};
  r                  = polygon_area_centroid(tri, 3);
  EXPECT_NEAR(r.area, 6.0, 1e-14);
  EXPECT_NEAR(r.centroid.x, 5.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.centroid.y, 1.0, 1e-14);
  // An L of three unit squares: centroid (5/6, 5/6), far from the origin too.
  for (const double shift : {0.0, 1e6})
    {
      Point l[6] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
      for (Point &p : l)
        p = p + Point{shift, shift};
      r = polygon_area_centroid(l, 6);
      EXPECT_NEAR(r.area, 3.0, 1e-8);
      EXPECT_NEAR(r.centroid.x - shift, 5.0 / 6.0, 1e-8);
      EXPECT_NEAR(r.centroid.y - shift, 5.0 / 6.0, 1e-8);
    }
}

TEST(Smooth, ImprovesAPerturbedGrid)
{
  for (const bool flips : {false, true})
    {
      Mesh m = perturbed_grid(12, 0.3, 42);
      expect_positive(m);
      const Mesh       before      = m;
      const double     q_before    = mean_quality(m);
      SmoothingOptions options     = paper_options();
      options.flips                = flips;
      const SmoothingReport report = smooth(m, options);
      EXPECT_GE(report.iterations, 1u);
      EXPECT_LE(report.iterations, options.max_iterations);
      expect_positive(m);
      expect_consistent(m);
      EXPECT_LT(mean_quality(m), q_before);
      if (flips) // flips undo the alternating diagonals of the perturbed grid
        {
          EXPECT_LT(mean_quality(m), 0.6 * q_before);
        }
      else // the regular grid is the fixed point: right isosceles triangles, f = π/√24
        {
          EXPECT_NEAR(mean_quality(m), 3.14159265358979 / std::sqrt(24.0), 0.005);
        }
      EXPECT_NEAR(m.total_area(), 1.0, 1e-12);
      for (VertexId v = 0; v < m.n_vertices(); ++v)
        if (m.vertex_flags[v] & vertex_boundary)
          {
            EXPECT_EQ(m.points[v], before.points[v]);
          }
      if (!flips)
        {
          EXPECT_EQ(report.n_flips, 0u);
          EXPECT_EQ(m.triangles, before.triangles);
        }
    }
}

TEST(Smooth, StopsWhenTheNodesStopMoving)
{
  // Run to convergence; a second call then finds nothing to do after one pass.
  Mesh             m          = perturbed_grid(8, 0.25, 1);
  SmoothingOptions options    = paper_options();
  options.flips               = false; // the converged grid has co-circular quads
  options.max_iterations      = 500;
  options.tolerance           = 1e-6;
  const SmoothingReport first = smooth(m, options);
  EXPECT_LT(first.last_max_move, 1e-6);
  EXPECT_LT(first.iterations, 500u);
  EXPECT_GT(first.iterations, 3u);
  const SmoothingReport second = smooth(m, options);
  EXPECT_EQ(second.iterations, 1u);
  EXPECT_LT(second.last_max_move, 1e-6);
}

TEST(Smooth, RejectsAMoveThatWouldInvert)
{
  // One free vertex v inside a dart (non-convex, star-shaped from v). The dart's
  // centroid, where eq. (9) sends v, lies in the notch, outside the kernel.
  Mesh m;
  m.points       = {{0, 1.2}, {0, 2}, {-2, -2}, {0, 0.9}, {2, -2}};
  m.vertex_flags = {0, vertex_boundary, vertex_boundary, vertex_boundary, vertex_boundary};
  m.triangles    = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};
  compute_neighbors(m);
  m.constrained_edge.assign(12, 0);
  m.triangle_region.assign(4, 0);
  expect_positive(m);

  const Point        dart[4] = {m.points[1], m.points[2], m.points[3], m.points[4]};
  const AreaCentroid c       = polygon_area_centroid(dart, 4);
  ASSERT_LT(orient2d(c.centroid, m.points[2], m.points[3]), 0) << "the naive move would not invert";

  SmoothingOptions options     = paper_options();
  options.flips                = false;
  const SmoothingReport report = smooth(m, options);
  EXPECT_GE(report.n_rejected, 1u);
  EXPECT_EQ(m.points[0], (Point{0, 1.2}));
  expect_positive(m);
}

TEST(Smooth, HalfMoveIsTriedBeforeGivingUp)
{
  // As above with a shallower notch (reflex vertex at y = 0.5): the full move to the
  // centroid at y = 1/6 inverts, half of it (y ≈ 0.68) keeps every triangle positive.
  Mesh m;
  m.points       = {{0, 1.2}, {0, 2}, {-2, -2}, {0, 0.5}, {2, -2}};
  m.vertex_flags = {0, vertex_boundary, vertex_boundary, vertex_boundary, vertex_boundary};
  m.triangles    = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};
  compute_neighbors(m);
  SmoothingOptions options     = paper_options();
  options.flips                = false;
  options.max_iterations       = 1;
  options.keep_worst_shape     = false; // the half move is valid but narrows the notch triangles
  const SmoothingReport report = smooth(m, options);
  EXPECT_EQ(report.n_rejected, 0u);
  EXPECT_NEAR(m.points[0].x, 0.0, 1e-12);
  EXPECT_NEAR(m.points[0].y, 0.5 * (1.2 + 1.0 / 6.0), 1e-12);
  expect_positive(m);
}

TEST(FlipToDelaunay, RestoresTheDelaunayProperty)
{
  Mesh m = perturbed_grid(15, 0.3, 7);
  // Constrain a vertical grid line through the middle as an interior input segment.
  const int n = 15;
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    {
      const VertexId a = m.triangles[i], b = m.triangles[i % 3 == 2 ? i - 2 : i + 1];
      const bool     on_line = static_cast<int>(a % (n + 1)) == 7 && static_cast<int>(b % (n + 1)) == 7;
      if (on_line)
        {
          m.constrained_edge[i] = 1;
        }
    }
  const auto constrained = constrained_pairs(m);
  ASSERT_EQ(constrained.size(), 4u * n + n);

  const std::size_t n_flips = flip_to_delaunay(m);
  EXPECT_GT(n_flips, 0u);
  expect_positive(m);
  expect_consistent(m);
  expect_delaunay(m);
  EXPECT_EQ(constrained_pairs(m), constrained);
  EXPECT_NEAR(m.total_area(), 1.0, 1e-12);
  // Idempotent.
  EXPECT_EQ(flip_to_delaunay(m), 0u);
}

TEST(FlipToDelaunay, RegionsAreNotMixed)
{
  // Two triangles of different regions forming a non-Delaunay quad: no flip.
  Mesh m;
  m.points          = {{0, 0}, {1, 0}, {0.5, 0.1}, {0.5, -0.1}};
  m.triangles       = {0, 1, 2, 1, 0, 3};
  m.triangle_region = {1, 2};
  compute_neighbors(m);
  m.constrained_edge.assign(6, 0);
  ASSERT_GT(incircle(m.points[0], m.points[1], m.points[2], m.points[3]), 0);
  EXPECT_EQ(flip_to_delaunay(m), 0u);
  m.triangle_region = {1, 1};
  EXPECT_EQ(flip_to_delaunay(m), 1u);
  expect_positive(m);
  expect_consistent(m);
}

TEST(Smooth, FlipsKeepConstraintsAndDelaunay)
{
  Mesh             m       = perturbed_grid(20, 0.3, 11);
  const auto       before  = constrained_pairs(m);
  SmoothingOptions options = paper_options();
  // Without the valence clean-up, which gives up the Delaunay property on purpose.
  const SmoothingReport report = smooth(m, options, false);
  EXPECT_GT(report.n_flips, 0u);
  EXPECT_EQ(report.n_valence_flips, 0u);
  expect_positive(m);
  expect_consistent(m);
  expect_delaunay(m);
  EXPECT_EQ(constrained_pairs(m), before);
}

TEST(Smooth, ValenceCleanUpBringsTrianglesPerVertexTowardsSix)
{
  // Σ (n − 6)² over the interior vertices, n the number of their triangles.
  auto excess = [](const Mesh &m) {
    std::vector<int> n(m.n_vertices(), 0);
    for (const VertexId v : m.triangles)
      ++n[v];
    long sum = 0;
    for (VertexId v = 0; v < m.n_vertices(); ++v)
      if (!(m.vertex_flags[v] & vertex_boundary))
        sum += (n[v] - 6) * (n[v] - 6);
    return sum;
  };
  for (const unsigned seed : {3u, 4u, 5u})
    {
      const Mesh            start = perturbed_grid(20, 0.3, seed);
      Mesh                  plain = start, clean = start;
      const SmoothingReport r0 = smooth(plain, SmoothingOptions{}, false);
      const SmoothingReport r1 = smooth(clean, SmoothingOptions{}, true);
      EXPECT_EQ(r0.n_valence_flips, 0u);
      EXPECT_GT(r1.n_valence_flips, 0u) << "seed " << seed;
      // (The three seeds: 201 → 105, 216 → 110, and about as much on the third.)
      EXPECT_LT(5 * excess(clean), 3 * excess(plain)) << "seed " << seed;
      EXPECT_LT(mean_quality(clean), mean_quality(plain)) << "seed " << seed;
      expect_positive(clean);
      expect_consistent(clean);
      EXPECT_EQ(constrained_pairs(clean), constrained_pairs(start));
    }
}

TEST(Smooth, WorstShapeNeverGetsWorse)
{
  // With keep_worst_shape no accepted move takes a triangle below both its star's
  // worst mean ratio and 0.8, so the mesh's worst mean ratio cannot drop below
  // min(before, 0.8) (flips off: they optimise angles instead).
  auto worst = [](const Mesh &m) {
    double w = 1.0;
    for (TriangleId t = 0; t < m.n_triangles(); ++t)
      {
        const Point u = m.vertex(t, 1) - m.vertex(t, 0), v = m.vertex(t, 2) - m.vertex(t, 0);
        const Point e = m.vertex(t, 2) - m.vertex(t, 1);
        w = std::min(w, 4 * std::sqrt(3.0) * 0.5 * cross(u, v) / (dot(u, u) + dot(v, v) + dot(e, e)));
      }
    return w;
  };
  for (const unsigned seed : {3u, 4u, 5u})
    {
      Mesh             m       = perturbed_grid(10, 0.35, seed);
      const double     before  = worst(m);
      SmoothingOptions options = paper_options();
      options.flips            = false;
      smooth(m, options);
      ASSERT_LT(before, 0.8);
      EXPECT_GE(worst(m), before);
      expect_positive(m);
    }
}

TEST(Smooth, EquilateralPassesImproveOnThePaperSmoothing)
{
  Mesh                   paper = perturbed_grid(16, 0.35, 7);
  Mesh                   both  = paper;
  const SmoothingOptions p     = paper_options();
  SmoothingOptions       e     = paper_options();
  e.equilateral_iterations     = 8;
  // The two smoothing rules alone, without the valence clean-up after them.
  smooth(paper, p, false);
  const SmoothingReport r = smooth(both, e, false);
  EXPECT_GT(r.iterations, p.max_iterations);
  expect_positive(both);
  expect_consistent(both);
  EXPECT_LT(mean_quality(both), mean_quality(paper));
}

TEST(Smooth, BoundaryNodesSlideAlongTheirSegmentOnly)
{
  // The bottom edge (y = 0) of the grid is one input segment from (0,0) to (1,0),
  // with its inner nodes bunched to the left: sliding spreads them out, on the line.
  Mesh      m = perturbed_grid(8, 0.0, 1);
  const int n = 8;
  for (int i = 1; i < n; ++i)
    m.points[i].x = 0.5 * i / n + 0.02 * i * i / n;
  m.vertex_flags[0] |= vertex_input;
  m.vertex_flags[n] |= vertex_input;
  for (int i = 0; i < n; ++i)
    m.boundary_edges.push_back({VertexId(i), VertexId(i + 1), 0, 1});
  const std::vector<Point> before = m.points;
  SmoothingOptions         o      = paper_options();
  o.slide_boundary                = true;
  o.equilateral_iterations        = 4;
  smooth(m, o);
  expect_positive(m);
  double moved = 0.0;
  for (int i = 1; i < n; ++i)
    {
      EXPECT_EQ(m.points[i].y, 0.0) << "node " << i << " left its segment";
      EXPECT_GT(m.points[i].x, m.points[i - 1].x);
      moved += std::abs(m.points[i].x - before[i].x);
    }
  EXPECT_GT(moved, 0.01);
  EXPECT_EQ(m.points[0], before[0]);
  EXPECT_EQ(m.points[n], before[n]);
  // The other sides are not segments of the list: their nodes stay.
  for (VertexId v = n + 1; v < m.n_vertices(); ++v)
    {
      if (m.vertex_flags[v] & vertex_boundary)
        {
          EXPECT_EQ(m.points[v], before[v]);
        }
    }
}
