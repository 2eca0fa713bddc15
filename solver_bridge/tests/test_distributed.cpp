// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of distributed.h, run under MPI (ctest runs them with 1, 2 and 4 processes):
// the partition covers the mesh, the Trilinos solve agrees with the serial direct
// solve, and the adaptive loop with distributed solves gives the serial loop's
// meshes and errors; RemeshTransfer on fully distributed triangulations carries P2 and
// Q2 (FESystem) polynomials exactly in LinearAlgebra::distributed, Trilinos and PETSc
// vectors and refuses bad vectors on every rank alike.
//
// Its own main (MPI must be initialised before any test): every rank runs every
// test; only rank 0 prints, every rank's result goes into the exit code.

#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/problems/l_shape_solution.h>
#include <afd/solver_bridge/distributed.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/vector_tools.h>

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

  /// A quadratic per component, different in each (FE_SimplexP(2) and FE_Q(2) hold it).
  class Quadratic : public dealii::Function<2>
  {
  public:
    explicit Quadratic(unsigned n_components)
        : dealii::Function<2>(n_components)
    {
    }
    double value(const dealii::Point<2> &p, unsigned c) const override
    {
      return 1.0 + (2.0 + c) * p[0] - 3.0 * p[1] + 0.5 * p[0] * p[0] - (1.0 + c) * p[0] * p[1] +
             2.0 * p[1] * p[1];
    }
  };

  using FullyDistributed = dealii::parallel::fullydistributed::Triangulation<2>;
  using LAVector         = dealii::LinearAlgebra::distributed::Vector<double>;

  /// Large near the re-entrant corner, on the locally owned cells (as Kelly gives it).
  dealii::Vector<float> corner_error(const FullyDistributed &tria)
  {
    dealii::Vector<float> error(tria.n_active_cells());
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        error[cell->active_cell_index()] = float(cell->measure() / (0.05 + cell->center().norm()));
    return error;
  }

  struct DistributedCase
  {
    ElementKind                               kind;
    std::unique_ptr<dealii::FiniteElement<2>> fe;
    std::unique_ptr<dealii::Mapping<2>>       mapping;
  };

  DistributedCase distributed_case(bool simplex)
  {
    if (simplex)
      return {ElementKind::triangles, std::make_unique<dealii::FE_SimplexP<2>>(2),
              std::make_unique<dealii::MappingFE<2>>(dealii::FE_SimplexP<2>(1))};
    return {ElementKind::quads, std::make_unique<dealii::FESystem<2>>(dealii::FE_Q<2>(2), 2),
            std::make_unique<dealii::MappingQ<2>>(1)};
  }

  /// A remesher with one remesh done on fully distributed triangulations t[0] → t[1].
  std::unique_ptr<RemeshTransfer> remeshed(ElementKind kind, FullyDistributed &old_tria,
                                           FullyDistributed &new_tria)
  {
    RemeshParameters parameters;
    parameters.element_kind = kind;
    parameters.sizing.order = 2;
    parameters.initial_h    = 0.25;
    auto remesher           = std::make_unique<RemeshTransfer>(l_shape_domain(), parameters);
    remesher->make_initial_mesh(old_tria);
    EXPECT_EQ(old_tria.n_global_active_cells(), remesher->mesh().n_triangles() + remesher->mesh().n_quads());
    remesher->remesh(old_tria, corner_error(old_tria), new_tria);
    EXPECT_EQ(new_tria.n_global_active_cells(), remesher->mesh().n_triangles() + remesher->mesh().n_quads());
    EXPECT_GT(new_tria.n_global_active_cells(), old_tria.n_global_active_cells());
    for (const std::string &problem : check_mesh(remesher->mesh(), remesher->domain()))
      ADD_FAILURE() << problem;
    return remesher;
  }

  TEST(DistributedRemeshTransfer, CarriesP2AndQ2SystemsExactlyInDistributedVectors)
  {
    for (const bool simplex : {true, false})
      {
        const DistributedCase c = distributed_case(simplex);
        FullyDistributed      old_tria(world()), new_tria(world());
        const auto            remesher = remeshed(c.kind, old_tria, new_tria);
        dealii::DoFHandler<2> old_dof(old_tria), new_dof(new_tria);
        old_dof.distribute_dofs(*c.fe);
        new_dof.distribute_dofs(*c.fe);
        const Quadratic        field(c.fe->n_components());
        const dealii::IndexSet old_relevant = dealii::DoFTools::extract_locally_relevant_dofs(old_dof);

        // LinearAlgebra::distributed::Vector, ghosts updated.
        LAVector old_vector(old_dof.locally_owned_dofs(), old_relevant, world());
        dealii::VectorTools::interpolate(*c.mapping, old_dof, field, old_vector);
        old_vector.update_ghost_values();
        // VectorTools::interpolate writes every dof of the owned cells: ghosts needed.
        const dealii::IndexSet new_relevant = dealii::DoFTools::extract_locally_relevant_dofs(new_dof);
        LAVector               transferred(new_dof.locally_owned_dofs(), world());
        LAVector               expected(new_dof.locally_owned_dofs(), new_relevant, world());
        remesher->interpolate(old_dof, old_vector, new_dof, transferred);
        dealii::VectorTools::interpolate(*c.mapping, new_dof, field, expected);
        double max_difference = 0.0;
        for (const auto i : new_dof.locally_owned_dofs())
          max_difference = std::max(max_difference, std::abs(transferred[i] - expected[i]));
        EXPECT_LT(dealii::Utilities::MPI::max(max_difference, world()), 1e-10 * expected.linfty_norm())
            << c.fe->get_name();
        EXPECT_GT(transferred.linfty_norm(), 0.5);

        // Trilinos, a ghosted copy as the old vector.
        dealii::TrilinosWrappers::MPI::Vector owned_old(old_dof.locally_owned_dofs(), world());
        for (const auto i : old_dof.locally_owned_dofs())
          owned_old[i] = old_vector[i];
        owned_old.compress(dealii::VectorOperation::insert);
        dealii::TrilinosWrappers::MPI::Vector ghosted_old(old_dof.locally_owned_dofs(), old_relevant,
                                                          world());
        ghosted_old = owned_old;
        dealii::TrilinosWrappers::MPI::Vector trilinos_new(new_dof.locally_owned_dofs(), world());
        remesher->interpolate(old_dof, ghosted_old, new_dof, trilinos_new);
        max_difference = 0.0;
        for (const auto i : new_dof.locally_owned_dofs())
          max_difference = std::max(max_difference, std::abs(trilinos_new[i] - expected[i]));
        EXPECT_LT(dealii::Utilities::MPI::max(max_difference, world()), 1e-10 * expected.linfty_norm());

        // PETSc, the same way.
        dealii::PETScWrappers::MPI::Vector petsc_owned(old_dof.locally_owned_dofs(), world());
        for (const auto i : old_dof.locally_owned_dofs())
          petsc_owned[i] = old_vector[i];
        petsc_owned.compress(dealii::VectorOperation::insert);
        dealii::PETScWrappers::MPI::Vector petsc_old(old_dof.locally_owned_dofs(), old_relevant, world());
        petsc_old = petsc_owned;
        dealii::PETScWrappers::MPI::Vector petsc_new(new_dof.locally_owned_dofs(), world());
        remesher->interpolate(old_dof, petsc_old, new_dof, petsc_new);
        max_difference = 0.0;
        for (const auto i : new_dof.locally_owned_dofs())
          max_difference = std::max(max_difference, std::abs(petsc_new[i] - expected[i]));
        EXPECT_LT(dealii::Utilities::MPI::max(max_difference, world()), 1e-10 * expected.linfty_norm());
        old_dof.clear();
        new_dof.clear();
      }
  }

  TEST(DistributedRemeshTransferBadInput, RefusedOnEveryRankWithNothingChanged)
  {
    const DistributedCase c = distributed_case(true);
    FullyDistributed      old_tria(world()), new_tria(world());
    const auto            remesher = remeshed(c.kind, old_tria, new_tria);
    dealii::DoFHandler<2> old_dof(old_tria), new_dof(new_tria);
    old_dof.distribute_dofs(*c.fe);
    new_dof.distribute_dofs(*c.fe);
    const dealii::IndexSet old_relevant = dealii::DoFTools::extract_locally_relevant_dofs(old_dof);
    LAVector               old_vector(old_dof.locally_owned_dofs(), old_relevant, world());
    dealii::VectorTools::interpolate(*c.mapping, old_dof, Quadratic(1), old_vector);
    LAVector new_vector(new_dof.locally_owned_dofs(), world());
    new_vector = 7.0;
    // Ghosts not updated: an owner could not read its neighbours' dofs (on one rank
    // there are none to read).
    old_vector.zero_out_ghost_values();
    if (n_ranks() > 1)
      {
        EXPECT_THROW(remesher->interpolate(old_dof, old_vector, new_dof, new_vector), ContractError);
        EXPECT_EQ(new_vector.linfty_norm(), 7.0);
      }
    // A new vector with ghosts cannot be written.
    old_vector.update_ghost_values();
    LAVector ghosted_new(new_dof.locally_owned_dofs(),
                         dealii::DoFTools::extract_locally_relevant_dofs(new_dof), world());
    ghosted_new.update_ghost_values();
    EXPECT_THROW(remesher->interpolate(old_dof, old_vector, new_dof, ghosted_new), ContractError);
    // Handlers swapped: the old one is not on the new triangulation.
    EXPECT_THROW(remesher->interpolate(new_dof, new_vector, old_dof, new_vector), ContractError);
    // A serial vector on a distributed triangulation.
    dealii::Vector<double> serial_old(old_dof.n_dofs()), serial_new(new_dof.n_dofs());
    EXPECT_THROW(remesher->interpolate(old_dof, serial_old, new_dof, serial_new), ContractError);
    // A cell error of the wrong length on one rank only: every rank throws.
    dealii::Vector<float> error = corner_error(new_tria);
    if (dealii::Utilities::MPI::this_mpi_process(world()) == 0)
      error.reinit(error.size() + 1);
    FullyDistributed next(world());
    EXPECT_THROW(remesher->remesh(new_tria, error, next), ContractError);
    EXPECT_EQ(next.n_active_cells(), 0u);
    // A serial new triangulation for a distributed old one.
    dealii::Triangulation<2> serial;
    EXPECT_THROW(remesher->remesh(new_tria, corner_error(new_tria), serial), ContractError);
    EXPECT_EQ(serial.n_active_cells(), 0u);
    old_dof.clear();
    new_dof.clear();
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
