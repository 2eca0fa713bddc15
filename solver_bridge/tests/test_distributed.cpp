// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of distributed.h, run under MPI (ctest runs them with 1 and 2 processes):
// the partition covers the mesh, the Trilinos solve agrees with the serial direct
// solve, and the adaptive loop with distributed solves gives the serial loop's
// meshes and errors.
//
// Its own main (MPI must be initialised before any test): every rank runs every
// test; only rank 0 prints, every rank's result goes into the exit code.

#include <afd/core/errors.h>
#include <afd/problems/l_shape_solution.h>
#include <afd/solver_bridge/distributed.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace
{
  using namespace afd;

  /// u = 1 + 2x − 3y: P1 and Q1 reproduce it exactly.
  class Linear : public dealii::Function<2>
  {
  public:
    double value(const dealii::Point<2> &p, unsigned = 0) const override { return 1 + 2 * p[0] - 3 * p[1]; }
    dealii::Tensor<1, 2> gradient(const dealii::Point<2> &, unsigned = 0) const override
    {
      dealii::Tensor<1, 2> g;
      g[0] = 2, g[1] = -3;
      return g;
    }
  };

  const std::set<dealii::types::boundary_id> all_sides = {0, 1, 2, 3, 4, 5, 6};

  MPI_Comm world()
  {
    return MPI_COMM_WORLD;
  }
  unsigned n_ranks()
  {
    return dealii::Utilities::MPI::n_mpi_processes(world());
  }

  double relative_difference(double a, double b)
  {
    return std::abs(a - b) / std::max(std::abs(b), 1e-300);
  }

  TEST(Distributed, PartitionCoversTheMesh)
  {
    const Mesh mesh = Mesher(l_shape_domain()).generate(UniformSizeField(0.1)).mesh;
    dealii::parallel::fullydistributed::Triangulation<2> tria(world());
    to_distributed(mesh, tria);
    EXPECT_EQ(tria.n_global_active_cells(), mesh.n_triangles());
    unsigned owned = 0;
    double   area  = 0.0;
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          ++owned;
          area += cell->measure();
          // Boundary ids are the geometry's markers (1..6 on the L-shape).
          for (const unsigned f : cell->face_indices())
            {
              if (cell->face(f)->at_boundary())
                {
                  EXPECT_GE(cell->face(f)->boundary_id(), 1u);
                }
            }
        }
    // METIS gives every rank a share, and the shares add up to the mesh.
    EXPECT_GT(owned, mesh.n_triangles() / (4 * n_ranks()));
    EXPECT_EQ(dealii::Utilities::MPI::sum(owned, world()), mesh.n_triangles());
    EXPECT_NEAR(dealii::Utilities::MPI::sum(area, world()), 3.0, 1e-12);
  }

  TEST(Distributed, NodalRoundTrip)
  {
    const Mesh mesh = Mesher(l_shape_domain()).generate(UniformSizeField(0.15)).mesh;
    dealii::parallel::fullydistributed::Triangulation<2> tria(world());
    to_distributed(mesh, tria);
    const DistributedNodalSpace space(tria, mesh);
    EXPECT_EQ(space.n_dofs(), mesh.n_vertices());
    std::vector<double> nodal(mesh.n_vertices());
    for (std::size_t v = 0; v < nodal.size(); ++v)
      nodal[v] = std::sin(3 * mesh.points[v].x) + mesh.points[v].y;
    EXPECT_EQ(space.gather_nodal(space.from_nodal(nodal)), nodal);
    EXPECT_THROW(space.from_nodal(std::vector<double>(3)), InputError);
  }

  TEST(Distributed, LinearSolutionIsExactWithBothPreconditioners)
  {
    const Mesh mesh = Mesher(l_shape_domain()).generate(UniformSizeField(0.08)).mesh;
    dealii::parallel::fullydistributed::Triangulation<2> tria(world());
    to_distributed(mesh, tria);
    const DistributedNodalSpace space(tria, mesh);
    const Linear                exact;
    for (const auto preconditioner : {DistributedPreconditioner::amg, DistributedPreconditioner::jacobi})
      {
        DistributedSolveOptions options;
        options.preconditioner = preconditioner;
        unsigned   iterations  = 0;
        const auto u = solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, all_sides, options,
                                     &iterations);
        const auto e = compute_errors(space, u, exact);
        EXPECT_LT(e.l2, 1e-9);
        EXPECT_LT(e.h1, 1e-8);
        EXPECT_GT(iterations, 0u);
      }
  }

  TEST(Distributed, PoissonMatchesTheSerialSolve)
  {
    const Mesh           mesh = Mesher(l_shape_domain()).generate(UniformSizeField(0.06)).mesh;
    const LShapeSolution exact;
    dealii::parallel::fullydistributed::Triangulation<2> tria(world());
    to_distributed(mesh, tria);
    const DistributedNodalSpace space(tria, mesh);
    const auto u     = solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, all_sides);
    const auto e     = compute_errors(space, u, exact);
    const auto nodal = space.gather_nodal(u);

    dealii::Triangulation<2> serial_tria;
    to_dealii(mesh, serial_tria);
    const NodalSpace serial(serial_tria);
    const auto       us = solve_poisson(serial, dealii::Functions::ZeroFunction<2>(), exact, all_sides);
    const auto       es = compute_errors(serial, us, exact);
    const auto       nodal_serial = serial.to_nodal(us);
    ASSERT_EQ(nodal.size(), nodal_serial.size());
    double worst = 0.0;
    for (std::size_t v = 0; v < nodal.size(); ++v)
      worst = std::max(worst, std::abs(nodal[v] - nodal_serial[v]));
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(relative_difference(e.h1, es.h1), 1e-8);
    EXPECT_LT(relative_difference(e.l2, es.l2), 1e-8);
  }

  TEST(Distributed, AdaptiveLoopMatchesTheSerialLoop)
  {
    AdaptiveLoopOptions options;
    options.initial_h  = 0.25;
    options.max_cycles = 8;
    options.growth     = 1.8;
    options.max_cells  = 6000;
    const LShapeSolution                     exact;
    const dealii::Functions::ZeroFunction<2> zero;
    PoissonProblem                           problem;
    problem.rhs             = &zero;
    problem.boundary_values = &exact;
    problem.dirichlet_ids   = all_sides;
    problem.exact           = &exact;

    AdaptiveLoop distributed_loop(l_shape_domain(), options);
    const auto   distributed = run_poisson_loop(distributed_loop, problem, world());
    AdaptiveLoop serial_loop(l_shape_domain(), options);
    const auto   serial = run_poisson_loop(serial_loop, problem);

    ASSERT_EQ(distributed.size(), serial.size());
    ASSERT_GE(serial.size(), 5u); // the loop really adapts
    for (std::size_t c = 0; c < serial.size(); ++c)
      {
        SCOPED_TRACE("cycle " + std::to_string(c));
        EXPECT_EQ(distributed[c].n_cells, serial[c].n_cells);
        EXPECT_EQ(distributed[c].n_dofs, serial[c].n_dofs);
        EXPECT_LT(relative_difference(distributed[c].errors.h1, serial[c].errors.h1), 1e-8);
        EXPECT_LT(relative_difference(distributed[c].errors.l2, serial[c].errors.l2), 1e-8);
        EXPECT_LT(relative_difference(distributed[c].estimate, serial[c].estimate), 1e-6);
        EXPECT_GT(distributed[c].cg_iterations, 0u);
      }
    if (dealii::Utilities::MPI::this_mpi_process(world()) == 0)
      for (const PoissonCycle &c : distributed)
        std::cout << "  cycle " << c.cycle << ": " << c.n_dofs << " dofs, H1 error " << c.errors.h1
                  << " (serial " << serial[c.cycle].errors.h1 << "), " << c.cg_iterations
                  << " CG iterations\n";
    // Adaptivity pays: the error falls at about the optimal rate n_dofs^{-1/2}.
    const double slope = std::log(serial.back().errors.h1 / serial[1].errors.h1) /
                         std::log(double(serial.back().n_dofs) / double(serial[1].n_dofs));
    EXPECT_LT(slope, -0.4);
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ::testing::InitGoogleTest(&argc, argv);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
    delete ::testing::UnitTest::GetInstance()->listeners().Release(
        ::testing::UnitTest::GetInstance()->listeners().default_result_printer());
  const int local  = RUN_ALL_TESTS();
  const int global = int(dealii::Utilities::MPI::max(unsigned(local), MPI_COMM_WORLD));
  return global;
}
