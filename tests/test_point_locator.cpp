// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of PointLocator on meshes built by the triangulation: a square with a
// square hole (so walks get blocked) and random interior nodes.
#include <afd/core/point_locator.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/triangulation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace afd;

namespace
{
  /// [0,4]^2 minus the hole [1.5,2.5]^2, with random interior nodes.
  Mesh square_with_hole(std::size_t n_interior, unsigned seed)
  {
    auto ring = [](double lo, double hi, int n) {
      std::vector<Point> r;
      const double       h = (hi - lo) / n;
      for (int i = 0; i < n; ++i)
        r.push_back({lo + i * h, lo});
      for (int i = 0; i < n; ++i)
        r.push_back({hi, lo + i * h});
      for (int i = 0; i < n; ++i)
        r.push_back({hi - i * h, hi});
      for (int i = 0; i < n; ++i)
        r.push_back({lo, hi - i * h});
      return r;
    };
    const auto  outer = ring(0, 4, 40), hole = ring(1.5, 2.5, 10);
    BoundingBox box;
    box.add({0, 0});
    box.add({4, 4});
    Triangulation tri(box);
    const auto    a = tri.insert_points(outer);
    const auto    b = tri.insert_points(hole);
    for (std::size_t i = 0; i < a.size(); ++i)
      tri.insert_constraint(a[i], a[(i + 1) % a.size()], 0);
    for (std::size_t i = 0; i < b.size(); ++i)
      tri.insert_constraint(b[i], b[(i + 1) % b.size()], 1);
    std::vector<int>   depth;
    std::vector<Index> comp = tri.components(&depth);
    for (TriangleId t = 0; t < tri.n_triangles(); ++t)
      tri.set_label(t, depth[comp[t]] == 1 ? 0 : Triangulation::no_label);
    std::mt19937_64                        rng(seed);
    std::uniform_real_distribution<double> u(0.01, 3.99);
    std::vector<Point>                     inside;
    while (inside.size() < n_interior)
      {
        const Point p{u(rng), u(rng)};
        if (std::max(std::fabs(p.x - 2), std::fabs(p.y - 2)) > 0.52)
          inside.push_back(p);
      }
    tri.insert_points(inside);
    return tri.extract({});
  }

  double f(Point p)
  {
    return 2.0 * p.x - 3.0 * p.y + 0.5;
  }

  double interpolate(const Mesh &mesh, const Location2D &loc)
  {
    double v = 0;
    for (int k = 0; k < 3; ++k)
      v += loc.barycentric[k] * f(mesh.vertex(loc.triangle, k));
    return v;
  }

  /// Squared distance from p to the mesh, by brute force.
  double brute_distance2(const Mesh &mesh, Point p)
  {
    double best = INFINITY;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      for (int k = 0; k < 3; ++k)
        {
          const Point  a = mesh.vertex(t, k), b = mesh.vertex(t, (k + 1) % 3), ab = b - a;
          const double s = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
          best           = std::min(best, squared_distance(p, a + s * ab));
        }
    return best;
  }
} // namespace

TEST(PointLocator, CentroidsLocateIntoTheirOwnTriangle)
{
  const Mesh   mesh = square_with_hole(3000, 1);
  PointLocator locator(mesh);
  ASSERT_GT(mesh.n_triangles(), 5000u);
  for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
    {
      const Point c = (1.0 / 3.0) * (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2));
      // Without hint, and with a hint far away (other side of the hole).
      for (TriangleId hint : {invalid_index, TriangleId(0), TriangleId(mesh.n_triangles() / 2)})
        {
          const Location2D loc = locator.locate(c, hint);
          ASSERT_TRUE(loc.inside);
          ASSERT_EQ(loc.triangle, t);
          for (double l : loc.barycentric)
            EXPECT_NEAR(l, 1.0 / 3.0, 1e-9);
        }
    }
}

TEST(PointLocator, BarycentricsReproduceLinearFunctions)
{
  const Mesh                             mesh = square_with_hole(2000, 2);
  PointLocator                           locator(mesh);
  std::mt19937_64                        rng(3);
  std::uniform_real_distribution<double> u(0.0, 4.0);
  TriangleId                             hint     = invalid_index;
  int                                    n_inside = 0;
  for (int n = 0; n < 20000; ++n)
    {
      const Point      p{u(rng), u(rng)};
      const Location2D loc = locator.locate(p, hint);
      ASSERT_NE(loc.triangle, invalid_index);
      const bool in_hole = std::max(std::fabs(p.x - 2), std::fabs(p.y - 2)) < 0.5;
      ASSERT_EQ(loc.inside, !in_hole) << p.x << ' ' << p.y;
      if (!loc.inside)
        continue;
      ++n_inside;
      EXPECT_NEAR(interpolate(mesh, loc), f(p), 1e-12);
      EXPECT_NEAR(loc.barycentric[0] + loc.barycentric[1] + loc.barycentric[2], 1.0, 1e-14);
      hint = loc.triangle;
    }
  EXPECT_GT(n_inside, 18000);
}

TEST(PointLocator, OutsidePointsGetTheNearestTriangle)
{
  const Mesh                             mesh = square_with_hole(500, 4);
  PointLocator                           locator(mesh);
  std::mt19937_64                        rng(5);
  std::uniform_real_distribution<double> u(-3.0, 7.0), hole(1.51, 2.49);
  for (int n = 0; n < 400; ++n)
    {
      Point p{u(rng), u(rng)};
      if (n % 2 == 1)
        p = {hole(rng), hole(rng)}; // inside the hole
      if (p.x >= 0 && p.x <= 4 && p.y >= 0 && p.y <= 4 && n % 2 == 0)
        continue;
      const Location2D loc = locator.locate(p);
      ASSERT_FALSE(loc.inside) << p.x << ' ' << p.y;
      ASSERT_NE(loc.triangle, invalid_index);
      Point q{0, 0};
      for (int k = 0; k < 3; ++k)
        {
          EXPECT_GE(loc.barycentric[k], 0.0);
          q = q + loc.barycentric[k] * mesh.vertex(loc.triangle, k);
        }
      EXPECT_NEAR(loc.barycentric[0] + loc.barycentric[1] + loc.barycentric[2], 1.0, 1e-14);
      // The clamped coordinates give the nearest point of the mesh.
      EXPECT_NEAR(squared_distance(p, q), brute_distance2(mesh, p), 1e-12);
    }
}

TEST(PointLocator, VerticesAndEdgePointsAreInside)
{
  const Mesh   mesh = square_with_hole(300, 6);
  PointLocator locator(mesh);
  for (VertexId v = 0; v < mesh.n_vertices(); ++v)
    {
      const Location2D loc = locator.locate(mesh.points[v]);
      ASSERT_TRUE(loc.inside);
      bool has_v = false;
      for (int k = 0; k < 3; ++k)
        has_v = has_v || mesh.triangles[3 * loc.triangle + k] == v;
      EXPECT_TRUE(has_v);
    }
}
