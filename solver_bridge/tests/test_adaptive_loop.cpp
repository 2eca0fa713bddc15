// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The adaptive loop with a stand-in solver (the interpolant of the L-shape's singular
// function), so the driver is tested without deal.II; test_dealii_mesh.cpp runs it
// with a deal.II solve.
#include <afd/core/errors.h>
#include <afd/problems/l_shape_domain.h>
#include <afd/solver_bridge/adaptive_loop.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace afd;

namespace
{
  /// r^{2/3} sin(2θ/3), θ ∈ [0, 3π/2) measured from the positive x axis.
  double singular(Point p)
  {
    double theta = std::atan2(p.y, p.x);
    if (theta < 0)
      theta += 2 * M_PI;
    return std::pow(norm(p), 2.0 / 3.0) * std::sin(2.0 * theta / 3.0);
  }

  struct LoopRun
  {
    std::vector<CycleReport> reports;
    std::vector<double>      smallest_cell_near_corner; // per cycle
    std::vector<double>      transfer_error;            // per cycle from cycle 1
  };

  LoopRun run_loop(bool quads)
  {
    AdaptiveLoopOptions options;
    options.initial_h  = 0.25;
    options.max_cycles = 5;
    options.growth     = 2.0;
    options.max_cells  = 4000;
    if (quads)
      options.post_process = [](Mesh m) { return split_into_quads(m); };
    AdaptiveLoop loop(l_shape_domain(), options);
    LoopRun      run;
    run.reports = loop.run(
        [&](const CycleInput &in) {
          if (in.cycle > 0)
            {
              double e = 0.0;
              for (std::size_t v = 0; v < in.mesh->n_vertices(); ++v)
                e = std::max(e, std::abs((*in.transferred)[v] - singular(in.mesh->points[v])));
              run.transfer_error.push_back(e);
            }
          CycleSolution sol;
          sol.nodal.resize(in.mesh->n_vertices());
          for (std::size_t v = 0; v < sol.nodal.size(); ++v)
            sol.nodal[v] = singular(in.mesh->points[v]);
          return sol;
        },
        [&](const CycleReport &, const Mesh &mesh, const CycleSolution &) {
          const CellMesh cm   = make_mixed_cell_mesh(mesh);
          const auto     area = cell_areas(cm);
          double         a    = 1e300;
          for (std::size_t c = 0; c < area.size(); ++c)
            a = std::min(a, area[c]);
          run.smallest_cell_near_corner.push_back(a);
        });
    return run;
  }
} // namespace

TEST(AdaptiveLoop, RefinesTowardsTheSingularityWithinTheBudget)
{
  for (const bool quads : {false, true})
    {
      SCOPED_TRACE(quads ? "quads" : "triangles");
      const LoopRun run = run_loop(quads);
      ASSERT_GE(run.reports.size(), 3u);
      for (std::size_t c = 1; c < run.reports.size(); ++c)
        {
          const CycleReport &prev = run.reports[c - 1], &cur = run.reports[c];
          // Growth 2 per cycle: the mesher meets the predicted count within ±40%.
          const double ratio = double(cur.n_cells) / double(prev.n_cells);
          EXPECT_GT(ratio, 1.2) << "cycle " << c;
          EXPECT_LT(ratio, 2.8) << "cycle " << c;
          EXPECT_LT(cur.estimate, prev.estimate) << "cycle " << c;
          // The smallest cells shrink much faster than the average (grading).
          EXPECT_LT(run.smallest_cell_near_corner[c], 0.4 * run.smallest_cell_near_corner[c - 1]);
        }
      // The budget: the loop stops once a mesh reaches it, and no step overshoots
      // the budget by more than the mesher's count error.
      EXPECT_LT(run.reports.back().n_cells, 1.4 * 4000);
      // Transferred values of the previous interpolant: within its interpolation
      // error (largest at the corner, about (2/3)·h^{2/3}/4 on the first mesh), and
      // falling as the old meshes get finer there.
      ASSERT_EQ(run.transfer_error.size(), run.reports.size() - 1);
      EXPECT_LT(run.transfer_error.front(), 0.1);
      EXPECT_GT(run.transfer_error.front(), 0.0);
      EXPECT_LT(run.transfer_error.back(), 0.5 * run.transfer_error.front());
    }
}

TEST(AdaptiveLoop, StopsAtTheTolerance)
{
  AdaptiveLoopOptions options;
  options.initial_h  = 0.3;
  options.max_cycles = 12;
  options.tolerance  = 0.05;
  options.growth     = 3.0;
  AdaptiveLoop loop(l_shape_domain(), options);
  const auto   reports = loop.run([](const CycleInput &in) {
    CycleSolution sol;
    for (const Point &p : in.mesh->points)
      sol.nodal.push_back(singular(p));
    return sol;
  });
  ASSERT_FALSE(reports.empty());
  EXPECT_LE(reports.back().estimate, 0.05);
  EXPECT_LT(reports.size(), 12u);
  for (std::size_t c = 0; c + 1 < reports.size(); ++c)
    EXPECT_GT(reports[c].estimate, 0.05);
}

TEST(AdaptiveLoop, RejectsBadOptionsAndWrongErrorCounts)
{
  AdaptiveLoopOptions options;
  EXPECT_THROW(AdaptiveLoop(l_shape_domain(), options), OptionError);
  options.initial_h = 0.3;
  options.growth    = 1.0;
  EXPECT_THROW(AdaptiveLoop(l_shape_domain(), options), OptionError);
  options.growth = 2.0;
  AdaptiveLoop loop(l_shape_domain(), options);
  EXPECT_THROW(loop.run([](const CycleInput &in) {
    CycleSolution sol;
    sol.nodal.assign(in.mesh->n_vertices(), 0.0);
    sol.cell_error = {1.0};
    return sol;
  }),
               ContractError);
}
