// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file distributed.cpp
/// The bridge over MPI (see distributed.h): METIS-partitioned fully distributed
/// triangulations, the distributed nodal space, the Trilinos Poisson solve, error
/// norms and the adaptive loop with distributed solves. The one translation unit of
/// the library that includes deal.II's parallel headers.

#include <afd/core/errors.h>
#include <afd/solver_bridge/distributed.h>

#include "nodal_assembly.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/distributed/tria_base.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria_description.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>

namespace afd
{
  namespace
  {
    /// Exact coordinates as a key: the triangulation's vertices are bit-for-bit copies
    /// of the mesh's points.
    struct PointKey
    {
      std::uint64_t x, y;
      bool          operator==(const PointKey &o) const { return x == o.x && y == o.y; }
    };
    struct PointKeyHash
    {
      std::size_t operator()(const PointKey &k) const
      {
        return std::size_t(k.x * 0x9E3779B97F4A7C15ull ^ k.y);
      }
    };
    PointKey key_of(double x, double y)
    {
      PointKey k;
      std::memcpy(&k.x, &x, sizeof x);
      std::memcpy(&k.y, &y, sizeof y);
      return k;
    }

    /// FNV-1a over the mesh's points and cells: equal meshes give equal fingerprints.
    std::uint64_t fingerprint(const Mesh &mesh)
    {
      std::uint64_t h   = 1469598103934665603ull;
      auto          mix = [&h](const void *data, std::size_t n) {
        const auto *b = static_cast<const unsigned char *>(data);
        for (std::size_t i = 0; i < n; ++i)
          h = (h ^ b[i]) * 1099511628211ull;
      };
      mix(mesh.points.data(), mesh.points.size() * sizeof(Point));
      mix(mesh.triangles.data(), mesh.triangles.size() * sizeof(VertexId));
      mix(mesh.quads.data(), mesh.quads.size() * sizeof(VertexId));
      return h;
    }

    /// Throws on every rank if the ranks of `comm` hold different meshes (the
    /// replicated loop relies on every rank remeshing identically).
    void check_same_mesh(const Mesh &mesh, MPI_Comm comm, unsigned cycle)
    {
      std::uint64_t local = fingerprint(mesh), lo = 0, hi = 0;
      MPI_Allreduce(&local, &lo, 1, MPI_UINT64_T, MPI_MIN, comm);
      MPI_Allreduce(&local, &hi, 1, MPI_UINT64_T, MPI_MAX, comm);
      if (lo != hi)
        throw Error("run_poisson_loop: the ranks hold different meshes in cycle " + std::to_string(cycle) +
                    " (the mesher or the estimate is not reproducible across processes)");
    }
  } // namespace

  MpiMeshComm::MpiMeshComm(MPI_Comm comm)
      : comm_(comm)
      , rank_(dealii::Utilities::MPI::this_mpi_process(comm))
      , size_(dealii::Utilities::MPI::n_mpi_processes(comm))
  {
  }

  namespace
  {
    /// Word counts as MPI's int counts and displacements.
    /// @throws Error when they do not fit (more than 2^31 words in one operation).
    std::vector<int> displacements(const std::vector<std::uint64_t> &counts, const char *what)
    {
      std::vector<int> at(counts.size() + 1, 0);
      std::uint64_t    total = 0;
      for (std::size_t i = 0; i < counts.size(); ++i)
        {
          total += counts[i];
          if (total > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
            throw Error(std::string("MpiMeshComm: more than 2^31 words in one ") + what);
          at[i + 1] = static_cast<int>(total);
        }
      return at;
    }
  } // namespace

  std::vector<std::vector<std::uint64_t>> MpiMeshComm::all_gather(const std::vector<std::uint64_t> &local)
  {
    std::uint64_t              n = local.size();
    std::vector<std::uint64_t> counts(size_);
    MPI_Allgather(&n, 1, MPI_UINT64_T, counts.data(), 1, MPI_UINT64_T, comm_);
    const std::vector<int>     at = displacements(counts, "all_gather");
    std::vector<int>           count(size_);
    std::vector<std::uint64_t> all(static_cast<std::size_t>(at[size_]));
    for (unsigned q = 0; q < size_; ++q)
      count[q] = at[q + 1] - at[q];
    MPI_Allgatherv(local.data(), static_cast<int>(n), MPI_UINT64_T, all.data(), count.data(), at.data(),
                   MPI_UINT64_T, comm_);
    std::vector<std::vector<std::uint64_t>> out(size_);
    for (unsigned q = 0; q < size_; ++q)
      out[q].assign(all.begin() + at[q], all.begin() + at[q + 1]);
    return out;
  }

  std::map<unsigned, std::vector<std::uint64_t>>
  MpiMeshComm::exchange(const std::map<unsigned, std::vector<std::uint64_t>> &out)
  {
    std::vector<std::uint64_t> send_counts(size_, 0), recv_counts(size_, 0);
    for (const auto &[q, w] : out)
      if (q < size_ && q != rank_)
        send_counts[q] = w.size();
    MPI_Alltoall(send_counts.data(), 1, MPI_UINT64_T, recv_counts.data(), 1, MPI_UINT64_T, comm_);
    // Counts beyond MPI's int on one rank are refused on all (none is left waiting).
    std::vector<int> send_at, recv_at;
    int              too_many = 0;
    try
      {
        send_at = displacements(send_counts, "exchange");
        recv_at = displacements(recv_counts, "exchange");
      }
    catch (const Error &)
      {
        too_many = 1;
      }
    int any_too_many = 0;
    MPI_Allreduce(&too_many, &any_too_many, 1, MPI_INT, MPI_MAX, comm_);
    if (any_too_many)
      throw Error("MpiMeshComm: more than 2^31 words to or from one rank in one exchange");
    std::vector<std::uint64_t> send(static_cast<std::size_t>(send_at[size_])),
        recv(static_cast<std::size_t>(recv_at[size_]));
    std::vector<int> send_n(size_), recv_n(size_);
    for (unsigned q = 0; q < size_; ++q)
      {
        send_n[q] = send_at[q + 1] - send_at[q];
        recv_n[q] = recv_at[q + 1] - recv_at[q];
      }
    for (const auto &[q, w] : out)
      if (q < size_ && q != rank_)
        std::copy(w.begin(), w.end(), send.begin() + send_at[q]);
    MPI_Alltoallv(send.data(), send_n.data(), send_at.data(), MPI_UINT64_T, recv.data(), recv_n.data(),
                  recv_at.data(), MPI_UINT64_T, comm_);
    std::map<unsigned, std::vector<std::uint64_t>> in;
    for (unsigned q = 0; q < size_; ++q)
      if (recv_n[q] > 0)
        in[q].assign(recv.begin() + recv_at[q], recv.begin() + recv_at[q + 1]);
    return in;
  }

  void to_distributed(const MeshShare &share, dealii::parallel::fullydistributed::Triangulation<2> &tria,
                      const DealiiMeshOptions &options)
  {
    if (share.whole)
      {
        to_distributed(share.mesh, tria, options);
        return;
      }
    const MPI_Comm comm    = tria.get_communicator();
    const unsigned n_ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
    if (share.n_parts < n_ranks)
      throw OptionError("the domain is cut into " + std::to_string(share.n_parts) +
                        " parts, fewer than the " + std::to_string(n_ranks) +
                        " ranks that would each own some: lower MeshOptions::part_triangles (" +
                        "about expected triangles / ranks), or use fewer ranks");
    // The share as a serial triangulation of its own (cells in the order of its
    // triangles), owners as subdomain ids, and deal.II's description of this rank's
    // part of it with the global ids put in.
    // (The serial triangulation is freed before the distributed one is built.) A
    // failure on one rank is told to all before the collective construction.
    std::exception_ptr                                  failed;
    dealii::TriangulationDescription::Description<2, 2> description;
    try
      {
        dealii::Triangulation<2> local;
        to_dealii(share.mesh, local, options);
        // The faces on the rim of the ghost layer are boundary faces of `local` only:
        // straight, as inside the whole mesh (a manifold for marker 0 would curve them).
        std::set<std::pair<unsigned, unsigned>> boundary_edge;
        for (const BoundaryEdge &e : share.mesh.boundary_edges)
          boundary_edge.emplace(std::min(e.a, e.b), std::max(e.a, e.b));
        for (const auto &cell : local.active_cell_iterators())
          {
            cell->set_subdomain_id(share.owner[cell->active_cell_index()]);
            for (const unsigned f : cell->face_indices())
              if (cell->at_boundary(f))
                {
                  const unsigned a = cell->face(f)->vertex_index(0), b = cell->face(f)->vertex_index(1);
                  if (!boundary_edge.count({std::min(a, b), std::max(a, b)}))
                    cell->face(f)->set_manifold_id(dealii::numbers::flat_manifold_id);
                }
          }
        description =
            dealii::TriangulationDescription::Utilities::create_description_from_triangulation(local, comm);
        if (description.coarse_cell_vertices.size() != share.mesh.n_vertices() ||
            description.coarse_cells.size() != share.mesh.n_triangles())
          throw Error("to_distributed: the share holds cells that touch no cell this rank owns (" +
                      std::to_string(share.mesh.n_triangles()) + " cells, " +
                      std::to_string(description.coarse_cells.size()) + " relevant)");
        for (auto &id : description.coarse_cell_index_to_coarse_cell_id)
          id = share.global_triangle[id];
        for (auto &info : description.cell_infos[0])
          {
            const dealii::CellId cell(info.id);
            info.id =
                dealii::CellId(share.global_triangle[cell.get_coarse_cell_id()], std::vector<std::uint8_t>{})
                    .to_binary<2>();
          }
      }
    catch (...)
      {
        failed = std::current_exception();
      }
    if (dealii::Utilities::MPI::max(failed ? 1u : 0u, comm) != 0)
      {
        if (failed)
          std::rethrow_exception(failed);
        throw Error("to_distributed: another rank failed to build its part (its own error says why)");
      }
    tria.create_triangulation(description);
    // Vertex i of the triangulation is the share's vertex i (global_vertex[i]).
    const std::vector<dealii::Point<2>> &v = tria.get_vertices();
    if (v.size() != share.mesh.n_vertices())
      throw Error("to_distributed: the triangulation has " + std::to_string(v.size()) +
                  " vertices, the share " + std::to_string(share.mesh.n_vertices()));
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i][0] != share.mesh.points[i].x || v[i][1] != share.mesh.points[i].y)
        throw Error("to_distributed: deal.II numbered the vertices otherwise than the share (vertex " +
                    std::to_string(i) + ")");
  }

  MeshShare mesh_distributed(const Mesher &mesher, const SizeField &size,
                             dealii::parallel::fullydistributed::Triangulation<2> &tria,
                             const DealiiMeshOptions                              &options)
  {
    MpiMeshComm comm(tria.get_communicator());
    MeshShare   share = mesher.generate_share(size, comm);
    to_distributed(share, tria, options);
    return share;
  }

  void to_distributed(const Mesh &mesh, dealii::parallel::fullydistributed::Triangulation<2> &tria,
                      const DealiiMeshOptions &options)
  {
    const MPI_Comm           comm    = tria.get_communicator();
    const unsigned           n_ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
    dealii::Triangulation<2> serial;
    to_dealii(mesh, serial, options);
    // METIS runs on rank 0 only and its partition is broadcast, so that every rank
    // cuts the same serial triangulation the same way whatever METIS does internally.
    std::vector<unsigned> owner(serial.n_active_cells(), 0);
    if (dealii::Utilities::MPI::this_mpi_process(comm) == 0 && n_ranks > 1)
      {
        dealii::GridTools::partition_triangulation(n_ranks, serial,
                                                   dealii::SparsityTools::Partitioner::metis);
        for (const auto &cell : serial.active_cell_iterators())
          owner[cell->active_cell_index()] = cell->subdomain_id();
      }
    MPI_Bcast(owner.data(), int(owner.size()), MPI_UNSIGNED, 0, comm);
    for (const auto &cell : serial.active_cell_iterators())
      cell->set_subdomain_id(owner[cell->active_cell_index()]);
    const auto description =
        dealii::TriangulationDescription::Utilities::create_description_from_triangulation(serial, comm);
    tria.create_triangulation(description);
  }

  DistributedNodalSpace::DistributedNodalSpace(
      const dealii::parallel::fullydistributed::Triangulation<2> &tria, const Mesh &mesh,
      unsigned quadrature_points_1d)
      : comm_(tria.get_communicator())
      , dof_handler_(tria)
      , n_mesh_vertices_(mesh.points.size())
  {
    // Both kinds are decided over all ranks: the collections must agree everywhere.
    bool local_tri = false, local_quad = false;
    for (const auto &cell : tria.active_cell_iterators())
      (cell->reference_cell() == dealii::ReferenceCells::Triangle ? local_tri : local_quad) = true;
    has_triangles_ = dealii::Utilities::MPI::logical_or(local_tri, comm_);
    has_quads_     = dealii::Utilities::MPI::logical_or(local_quad, comm_);
    internal::setup_nodal_space(has_triangles_, has_quads_, quadrature_points_1d, fe_, mapping_, quadrature_,
                                dof_handler_);
    owned_ = dof_handler_.locally_owned_dofs();
    dealii::DoFTools::extract_locally_relevant_dofs(dof_handler_, relevant_);

    std::unordered_map<PointKey, VertexId, PointKeyHash> vertex_of;
    vertex_of.reserve(mesh.points.size());
    for (std::size_t v = 0; v < mesh.points.size(); ++v)
      vertex_of.emplace(key_of(mesh.points[v].x, mesh.points[v].y), VertexId(v));
    // A DoF this rank owns sits on a vertex of one of its own cells.
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        for (const unsigned k : cell->vertex_indices())
          {
            const auto dof = cell->vertex_dof_index(k, 0, cell->active_fe_index());
            if (!owned_.is_element(dof))
              continue;
            const auto p  = cell->vertex(k);
            const auto it = vertex_of.find(key_of(p[0], p[1]));
            if (it == vertex_of.end())
              {
                Location loc;
                loc.where = Point{p[0], p[1]};
                throw InputError(
                    "DistributedNodalSpace: a vertex of the triangulation is not a vertex of the "
                    "mesh (was the triangulation made from this mesh by to_distributed?)",
                    loc);
              }
            owned_vertex_dof_.emplace_back(it->second, dof);
          }
      }
    std::sort(owned_vertex_dof_.begin(), owned_vertex_dof_.end());
    owned_vertex_dof_.erase(std::unique(owned_vertex_dof_.begin(), owned_vertex_dof_.end()),
                            owned_vertex_dof_.end());
  }

  std::vector<double>
  DistributedNodalSpace::gather_nodal(const dealii::TrilinosWrappers::MPI::Vector &solution) const
  {
    // Each DoF has one owner and each vertex one DoF: the sum over the ranks puts
    // every value in place exactly (the others add zeros), bitwise equal everywhere.
    std::vector<double> nodal(n_mesh_vertices_, 0.0);
    for (const auto &[v, dof] : owned_vertex_dof_)
      nodal[v] = solution[dof];
    MPI_Allreduce(MPI_IN_PLACE, nodal.data(), int(nodal.size()), MPI_DOUBLE, MPI_SUM, comm_);
    return nodal;
  }

  dealii::TrilinosWrappers::MPI::Vector
  DistributedNodalSpace::from_nodal(const std::vector<double> &nodal) const
  {
    if (nodal.size() != n_mesh_vertices_)
      throw InputError("DistributedNodalSpace::from_nodal: " + std::to_string(nodal.size()) + " values for " +
                       std::to_string(n_mesh_vertices_) + " mesh vertices");
    dealii::TrilinosWrappers::MPI::Vector vector(owned_, comm_);
    for (const auto &[v, dof] : owned_vertex_dof_)
      vector[dof] = nodal[v];
    vector.compress(dealii::VectorOperation::insert);
    return vector;
  }

  dealii::TrilinosWrappers::MPI::Vector
  solve_poisson(const DistributedNodalSpace &space, const dealii::Function<2> &f,
                const dealii::Function<2> &g, const std::set<dealii::types::boundary_id> &dirichlet_ids,
                const DistributedSolveOptions &options, unsigned *iterations)
  {
    const auto    &dof_handler = space.dof_handler();
    const MPI_Comm comm        = space.mpi_communicator();
    // Boundary values from the geometry's boundary ids, as in the serial solve.
    dealii::AffineConstraints<double> constraints;
    constraints.reinit(space.locally_relevant_dofs());
    internal::make_poisson_constraints(space, g, dirichlet_ids, constraints);

    dealii::DynamicSparsityPattern dsp(space.locally_relevant_dofs());
    dealii::DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
    dealii::SparsityTools::distribute_sparsity_pattern(dsp, space.locally_owned_dofs(), comm,
                                                       space.locally_relevant_dofs());
    dealii::TrilinosWrappers::SparseMatrix matrix;
    matrix.reinit(space.locally_owned_dofs(), space.locally_owned_dofs(), dsp, comm);
    dealii::TrilinosWrappers::MPI::Vector rhs(space.locally_owned_dofs(), comm);
    dealii::TrilinosWrappers::MPI::Vector solution(space.locally_owned_dofs(), comm);

    internal::assemble_poisson(space, f, constraints, matrix, rhs);
    matrix.compress(dealii::VectorOperation::add);
    rhs.compress(dealii::VectorOperation::add);

    dealii::SolverControl control(options.max_iterations, options.relative_tolerance * rhs.l2_norm());
    dealii::SolverCG<dealii::TrilinosWrappers::MPI::Vector> cg(control);
    if (options.preconditioner == DistributedPreconditioner::amg)
      {
        dealii::TrilinosWrappers::PreconditionAMG                 amg;
        dealii::TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic = true; // −Δ: smoothed aggregation for a symmetric positive operator
        amg.initialize(matrix, data);
        cg.solve(matrix, solution, rhs, amg);
      }
    else
      {
        dealii::TrilinosWrappers::PreconditionJacobi jacobi;
        jacobi.initialize(matrix);
        cg.solve(matrix, solution, rhs, jacobi);
      }
    if (iterations)
      *iterations = control.last_step();
    constraints.distribute(solution);

    dealii::TrilinosWrappers::MPI::Vector ghosted(space.locally_owned_dofs(), space.locally_relevant_dofs(),
                                                  comm);
    ghosted = solution;
    return ghosted;
  }

  ErrorNorms compute_errors(const DistributedNodalSpace                 &space,
                            const dealii::TrilinosWrappers::MPI::Vector &solution,
                            const dealii::Function<2> &exact, unsigned quadrature_points_1d)
  {
    auto sums = internal::squared_errors(space, solution, exact, quadrature_points_1d);
    MPI_Allreduce(MPI_IN_PLACE, sums.data(), 2, MPI_DOUBLE, MPI_SUM, space.mpi_communicator());
    return {std::sqrt(sums[0]), std::sqrt(sums[1])};
  }

  namespace
  {
    /// The loop around each cycle's solve, the same serial and distributed:
    /// `solve(in, cycle)` fills the cycle's counts, errors and CG iterations and
    /// returns the solution as one value per mesh vertex.
    template <typename Solve>
    std::vector<PoissonCycle> run_cycles(AdaptiveLoop &loop, const PoissonProblem &problem,
                                         const Solve &solve)
    {
      if (!problem.rhs || !problem.boundary_values)
        throw OptionError("run_poisson_loop: PoissonProblem needs a right-hand side and boundary values");
      std::vector<PoissonCycle> cycles;
      loop.run(
          [&](const CycleInput &in) {
            PoissonCycle c;
            c.cycle = in.cycle;
            CycleSolution sol;
            sol.nodal = solve(in, c);
            cycles.push_back(c);
            return sol;
          },
          [&](const CycleReport &report, const Mesh &, const CycleSolution &) {
            cycles.back().estimate = report.estimate;
          });
      return cycles;
    }

    /// The sizes of a cycle solved in `space`, and its errors if the problem has an
    /// exact solution.
    template <typename Space, typename VectorType>
    void record(const Space &space, std::size_t n_cells, const VectorType &u, const PoissonProblem &problem,
                PoissonCycle &c)
    {
      c.n_cells = n_cells;
      c.n_dofs  = space.n_dofs();
      if (problem.exact)
        c.errors = compute_errors(space, u, *problem.exact);
    }
  } // namespace

  std::vector<PoissonCycle> run_poisson_loop(AdaptiveLoop &loop, const PoissonProblem &problem, MPI_Comm comm,
                                             const DistributedSolveOptions &options)
  {
    return run_cycles(loop, problem, [&](const CycleInput &in, PoissonCycle &c) {
      check_same_mesh(*in.mesh, comm, in.cycle);
      dealii::parallel::fullydistributed::Triangulation<2> tria(comm);
      to_distributed(*in.mesh, tria);
      const DistributedNodalSpace space(tria, *in.mesh);
      const auto u = solve_poisson(space, *problem.rhs, *problem.boundary_values, problem.dirichlet_ids,
                                   options, &c.cg_iterations);
      record(space, tria.n_global_active_cells(), u, problem, c);
      return space.gather_nodal(u);
    });
  }

  std::vector<PoissonCycle> run_poisson_loop(AdaptiveLoop &loop, const PoissonProblem &problem)
  {
    return run_cycles(loop, problem, [&](const CycleInput &in, PoissonCycle &c) {
      dealii::Triangulation<2> tria;
      to_dealii(*in.mesh, tria);
      const NodalSpace space(tria);
      const auto u = solve_poisson(space, *problem.rhs, *problem.boundary_values, problem.dirichlet_ids);
      record(space, tria.n_active_cells(), u, problem, c);
      return space.to_nodal(u);
    });
  }
} // namespace afd
