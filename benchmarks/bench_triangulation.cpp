// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// bench_triangulation: timings of the geometric kernel, medians of several runs.
//
//   bench_triangulation [max_points]     (default 1000000)
//
// 1. Random points in the unit square, 10^4 .. max_points: insertion rate.
// 2. The pipeline's pattern: 4,000 boundary nodes on a circle inserted and constrained,
//    components labelled, then 250,000 interior points inserted as a second batch.
// 3. PointLocator on the resulting mesh: coherent (row by row) and random queries.
#include "rules.h"

#include <afd/core/point_locator.h>
#include <afd/core/timer.h>
#include <afd/pipeline/triangulation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using namespace afd;

namespace
{
  double median(std::vector<double> v)
  {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }

  std::vector<Point> random_points(std::size_t n, unsigned seed)
  {
    std::mt19937_64                        rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Point>                     points(n);
    for (Point &p : points)
      p = {u(rng), u(rng)};
    return points;
  }

  BoundingBox unit_box()
  {
    BoundingBox box;
    box.add({0, 0});
    box.add({1, 1});
    return box;
  }

  void bench_random(std::size_t max_points)
  {
    std::printf("random points in the unit square (median of runs)\n");
    std::printf("%10s %6s %12s %14s\n", "points", "runs", "seconds", "points/s");
    for (std::size_t n = 10'000; n <= max_points; n *= 10)
      {
        const auto          points = random_points(n, 1);
        const int           runs   = n >= 1'000'000 ? 5 : 9;
        std::vector<double> times;
        for (int r = 0; r < runs; ++r)
          {
            const auto    t0 = Clock::now();
            Triangulation tri(unit_box(), n);
            tri.insert_points(points);
            times.push_back(seconds_since(t0));
          }
        const double t = median(times);
        std::printf("%10zu %6d %12.4f %14.0f\n", n, runs, t, double(n) / t);
      }
  }

  Mesh bench_constrained()
  {
    const std::size_t  n_boundary = 4000, n_interior = 250'000;
    std::vector<Point> boundary(n_boundary);
    for (std::size_t i = 0; i < n_boundary; ++i)
      {
        const double a = 2 * M_PI * double(i) / double(n_boundary);
        boundary[i]    = {0.5 + 0.5 * std::cos(a), 0.5 + 0.5 * std::sin(a)};
      }
    std::vector<Point> interior;
    for (const Point &p : random_points(n_interior * 4 / 3, 2))
      if (squared_distance(p, {0.5, 0.5}) < 0.24 && interior.size() < n_interior)
        interior.push_back(p);

    std::vector<double> t_first, t_second;
    Mesh                mesh;
    for (int r = 0; r < 5; ++r)
      {
        auto          t0 = Clock::now();
        Triangulation tri(unit_box(), n_boundary + interior.size());
        const auto    ids = tri.insert_points(boundary);
        for (std::size_t i = 0; i < n_boundary; ++i)
          tri.insert_constraint(ids[i], ids[(i + 1) % n_boundary], Index(i));
        std::vector<int>   depth;
        std::vector<Index> comp = tri.components(&depth);
        for (TriangleId t = 0; t < tri.n_triangles(); ++t)
          tri.set_label(t, depth[comp[t]] == 1 ? 0 : Triangulation::no_label);
        t_first.push_back(seconds_since(t0));
        t0 = Clock::now();
        tri.insert_points(interior);
        t_second.push_back(seconds_since(t0));
        if (r == 0)
          mesh = tri.extract({});
      }
    std::printf("\n%zu boundary nodes + constraints + labels: %.4f s\n", n_boundary, median(t_first));
    std::printf("then %zu interior points:            %.4f s (%.0f points/s)\n", interior.size(),
                median(t_second), double(interior.size()) / median(t_second));
    return mesh;
  }

  void bench_locator(const Mesh &mesh)
  {
    const auto   t0 = Clock::now();
    PointLocator locator(mesh);
    std::printf("\nPointLocator on %zu triangles: build %.4f s\n", mesh.n_triangles(), seconds_since(t0));

    // Coherent: a 1000 x 1000 raster scanned row by row, each query hinted by the last.
    std::vector<Point> raster;
    for (int j = 0; j < 1000; ++j)
      for (int i = 0; i < 1000; ++i)
        raster.push_back({(i + 0.5) / 1000.0, (j + 0.5) / 1000.0});
    const auto          random = random_points(1'000'000, 3);
    std::vector<double> coherent_t, random_t;
    std::size_t         n_inside = 0;
    for (int r = 0; r < 5; ++r)
      {
        auto       t1   = Clock::now();
        TriangleId hint = invalid_index;
        n_inside        = 0;
        for (const Point &p : raster)
          {
            const Location2D loc = locator.locate(p, hint);
            n_inside += loc.inside;
            hint = loc.triangle;
          }
        coherent_t.push_back(seconds_since(t1));
        t1 = Clock::now();
        for (const Point &p : random)
          n_inside += locator.locate(p).inside;
        random_t.push_back(seconds_since(t1));
      }
    std::printf("coherent queries: %.3f us/query\n", median(coherent_t) / raster.size() * 1e6);
    std::printf("random queries:   %.3f us/query (%zu of %zu inside)\n",
                median(random_t) / random.size() * 1e6, n_inside, raster.size() + random.size());
  }
} // namespace

int main(int argc, char **argv)
{
  std::size_t max_points = 1'000'000;
  CLI::App    app{"bench_triangulation: incremental CDT insertion, constrained insertion and point location"};
  app.add_option("max_points", max_points, "largest number of random points inserted")
      ->check(afd::must_be<std::size_t>("> 0", [](std::size_t n) { return n > 0; }));
  CLI11_PARSE(app, argc, argv);
  bench_random(max_points);
  const Mesh mesh = bench_constrained();
  bench_locator(mesh);
  return 0;
}
