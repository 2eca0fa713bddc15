// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Benchmark of the whole pipeline on the unit square at uniform h, from 10^4 to 10^6
// triangles: median stage times over repeated runs, triangles per second and peak
// memory per triangle. Each size runs in its own child process, so the peak resident
// set size (getrusage) belongs to that size alone.
//
// Usage: bench_pipeline [--repeat R] [N1 N2 ...]   (N = target triangle counts)
//
// After each run the triangle mesh is also converted to quadrilaterals (convert_to_quads,
// re-smoothing included), mixed and all-quad, right after the run it is compared with:
// on a shared machine the ratio of neighbouring runs is steadier than either time.

#include "rules.h"

#include <afd/domain/geometry.h>
#include <afd/mesher.h>
#include <afd/quads/quads.h>
#include <afd/sizing/size_field.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace
{
  double median(std::vector<double> v)
  {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

  void run_size(double target, int repeat)
  {
    afd::DomainBuilder b("unit square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, afd::LoopKind::region, 1);
    const afd::Mesher mesher(b.build());
    // Area per equilateral triangle of edge h: √3/4 h².
    const double          h = std::sqrt(1.0 / (0.4330127018922193 * target));
    afd::UniformSizeField size(h);
    std::vector<double>   total, bnd, btri, front, tri, smooth, qual;
    // Conversion times (mixed, all-quad) and their ratios to the CDT stage and to the
    // whole triangle pipeline of the same repetition.
    std::vector<double> conv[2], per_cdt[2], per_total[2];
    std::vector<double> matching[2], assembly[2], resmoothing[2]; // the conversion's stages
    std::size_t         n_quads[2] = {0, 0};
    std::size_t         n_tri      = 0;
    double              mean_ft = 0, min_angle = 0;
    rusage              usage{};
    for (int r = 0; r < repeat; ++r)
      {
        const afd::MeshResult res = mesher.generate(size);
        n_tri                     = res.mesh.n_triangles();
        mean_ft                   = res.quality.triangles.mean;
        min_angle                 = res.quality.min_angle_deg;
        total.push_back(res.times.total);
        bnd.push_back(res.times.boundary_nodes);
        btri.push_back(res.times.boundary_triangulation);
        front.push_back(res.times.interior_nodes);
        tri.push_back(res.times.triangulation);
        smooth.push_back(res.times.smoothing);
        qual.push_back(res.times.quality);
        // The peak of the triangle pipeline alone, before the conversions copy the mesh.
        if (r == 0)
          getrusage(RUSAGE_SELF, &usage);
        for (int k = 0; k < 2; ++k)
          {
            afd::Mesh        m = res.mesh;
            afd::QuadOptions o;
            o.kind                      = k == 0 ? afd::ElementKind::mixed : afd::ElementKind::quads;
            const auto            start = std::chrono::steady_clock::now();
            const afd::QuadReport qr    = afd::convert_to_quads(m, o);
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            matching[k].push_back(qr.seconds_matching);
            assembly[k].push_back(qr.seconds_assembly);
            resmoothing[k].push_back(qr.seconds_smoothing);
            n_quads[k] = m.n_quads();
            conv[k].push_back(s);
            per_cdt[k].push_back(s / res.times.triangulation);
            per_total[k].push_back(s / res.times.total);
          }
      }
    const double peak_bytes = 1024.0 * static_cast<double>(usage.ru_maxrss);
    const double t          = median(total);
    std::printf("%9zu %8.4f %9.0f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %9.3f %8.1f %7.4f %6.1f\n", n_tri, t,
                static_cast<double>(n_tri) / t, median(bnd), median(btri), median(front), median(tri),
                median(smooth), median(qual),
                t / (static_cast<double>(n_tri) * std::log(static_cast<double>(n_tri))) * 1e9,
                peak_bytes / static_cast<double>(n_tri), mean_ft, min_angle);
    for (int k = 0; k < 2; ++k)
      std::printf("#   %s: %zu quads in %.4f s = %.2f x cdt, %.3f x total (medians of the per-run ratios); "
                  "matching %.4f, assembly %.4f, re-smoothing %.4f s\n",
                  k == 0 ? "mixed   " : "all-quad", n_quads[k], median(conv[k]), median(per_cdt[k]),
                  median(per_total[k]), median(matching[k]), median(assembly[k]), median(resmoothing[k]));
    std::fflush(stdout);
  }
} // namespace

int main(int argc, char **argv)
{
  int                 repeat = 5;
  std::vector<double> sizes;
  CLI::App app{"bench_pipeline: the whole pipeline on the unit square at uniform h, stage by stage, "
               "one child process a size"};
  app.add_option("--repeat", repeat, "runs per size (the median is reported)")
      ->check(afd::must_be<int>("> 0", [](int n) { return n > 0; }));
  app.add_option("sizes", sizes, "target numbers of triangles (default 1e4 3e4 1e5 3e5 1e6)")
      ->check(afd::positive_number());
  CLI11_PARSE(app, argc, argv);
  if (sizes.empty())
    sizes = {1e4, 3e4, 1e5, 3e5, 1e6};
  std::printf("# unit square, uniform h; medians of %d runs; seconds per stage\n", repeat);
  std::printf("%9s %8s %9s %8s %8s %8s %8s %8s %8s %9s %8s %7s %6s\n", "triangles", "total", "tri/s",
              "bnodes", "btri", "front", "cdt", "smooth", "quality", "ns/nlogn", "B/tri", "meanFT", "minAng");
  std::fflush(stdout); // or each child flushes the header again with its own lines
  for (double n : sizes)
    {
      const pid_t pid = fork();
      if (pid == 0)
        {
          run_size(n, repeat);
          std::_Exit(0);
        }
      int status = 0;
      waitpid(pid, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        std::printf("# size %.0f failed (status %d)\n", n, status);
    }
  return 0;
}
