// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The C++ side of benchmarks/python_vs_cpp.py: what afdmesh.mesh(points, segments, h=H)
// of the Python module does, called from C++. The unit square's four corners and four
// segments as a Domain (Triangle's fill rule, as the module builds it from arrays), a
// Mesher, one generate() at uniform h, the (empty) stage sets; the wall time of those
// steps per call (wall and CPU seconds), one line per repetition.
//
// Usage: bench_mesh_call [--repeat R] [--triangles N]

#include "rules.h"

#include <afd/analysis/analysis.h>
#include <afd/domain/geometry.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

int main(int argc, char **argv)
{
  CLI::App app{"afdmesh.mesh(points, segments, h) of the Python module, in C++"};
  int      repeat    = 1;
  double   triangles = 1e6;
  app.add_option("--repeat", repeat, "Calls, each timed")->check(afd::must_be<int>(">= 1", [](int r) {
    return r >= 1;
  }));
  app.add_option("--triangles", triangles, "Target number of triangles (h from it)")
      ->check(afd::must_be<double>(">= 10", [](double n) { return n >= 10; }));
  CLI11_PARSE(app, argc, argv);
  // The same h as the Python script: the equilateral triangle of edge h has area √3/4 h².
  const double h = std::sqrt(1.0 / (0.4330127018922193 * triangles));
  for (int r = 0; r < repeat; ++r)
    {
      const auto    t0  = std::chrono::steady_clock::now();
      const clock_t cpu = std::clock();
      afd::Domain   d;
      d.source    = "<arrays>";
      d.fill_rule = afd::FillRule::exterior;
      d.points    = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (afd::VertexId i = 0; i < 4; ++i)
        {
          d.segments.push_back({i, (i + 1) % 4, int(i) + 1});
          d.segment_loop.push_back(-1);
          d.segment_index.push_back(int(i));
        }
      d.point_line.assign(4, -1);
      const afd::UniformSizeField size(h);
      const afd::Mesher           mesher(std::move(d));
      afd::MeshResult             result = mesher.generate(size);
      afd::AnalysisInput          analysis;
      afd::make_higher_order(result.mesh, mesher.domain(), analysis);
      const std::vector<afd::StageSet> stages =
          afd::compute_stage_sets(result.mesh, mesher.domain(), analysis.stages);
      const double seconds     = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu_seconds = double(std::clock() - cpu) / CLOCKS_PER_SEC;
      std::printf("%zu %.6f %.6f\n", result.mesh.n_triangles(), seconds, cpu_seconds);
      std::fflush(stdout);
    }
  return 0;
}
