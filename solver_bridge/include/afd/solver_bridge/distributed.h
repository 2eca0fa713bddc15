// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file distributed.h
/// The bridge over MPI: an afd::Mesh handed to a
/// dealii::parallel::fullydistributed::Triangulation<2> partitioned with METIS, the
/// nodal P1/Q1 space on it, a Poisson solve with Trilinos (CG with algebraic multigrid
/// or Jacobi), error norms, and the adaptive remeshing loop with distributed solves,
/// so that an analysis runs with `mpirun -np N`.
///
/// Meshing itself can be distributed too: mesh_distributed makes each rank mesh its
/// own parts of the domain (Mesher::generate_share) and builds its fully distributed
/// triangulation from that share alone; no rank holds the whole mesh.
///
/// Specificities of this implementation:
/// - For the adaptive loop below, meshes are cheap next to the systems solved on them,
///   so every rank holds the whole afd::Mesh: every rank builds the
///   serial triangulation (to_dealii), partitions it with METIS
///   (GridTools::partition_triangulation) and keeps its own part
///   (TriangulationDescription::Utilities::create_description_from_triangulation).
///   Coarse cell ids are the serial cells' indices, i.e. the mesh's cell numbering
///   (triangles, then quads), and boundary, material and manifold ids carry over.
/// - Field transfer across ranks, the simplest correct scheme: the solution is
///   gathered on every rank as one value per mesh vertex (gather_nodal, one
///   MPI_Allreduce), and the existing serial FieldEvaluator interpolates it at the
///   next mesh's vertices on every rank. The error estimate (Zienkiewicz–Zhu on the
///   gathered field) and the remesh then run on every rank on identical data, so
///   every rank makes the same next mesh; run_poisson_loop checks this every cycle
///   (a fingerprint of the mesh compared over the communicator) instead of trusting
///   it.
#pragma once

#include <afd/core/mesh.h>
#include <afd/mesh_share.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>

#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/hp/mapping_collection.h>
#include <deal.II/hp/q_collection.h>
#include <deal.II/lac/trilinos_vector.h>

#include <cstdint>
#include <map>
#include <set>
#include <vector>

namespace afd
{
  /// MeshComm (mesh_share.h) on an MPI communicator: all_gather by MPI_Allgatherv,
  /// exchange by MPI_Alltoallv. Collective on `comm` as MPI's collectives are.
  class MpiMeshComm : public MeshComm
  {
  public:
    explicit MpiMeshComm(MPI_Comm comm);
    unsigned                                rank() const override { return rank_; }
    unsigned                                size() const override { return size_; }
    std::vector<std::vector<std::uint64_t>> all_gather(const std::vector<std::uint64_t> &local) override;
    std::map<unsigned, std::vector<std::uint64_t>>
    exchange(const std::map<unsigned, std::vector<std::uint64_t>> &out) override;

  private:
    MPI_Comm comm_;
    unsigned rank_ = 0, size_ = 1;
  };

  /// Builds `tria` from this rank's share of a mesh (Mesher::generate_share on tria's
  /// communicator), without any rank holding the whole mesh: the locally owned cells
  /// and the ghost layer of the share, coarse cell ids the global triangle ids (those
  /// of the serial mesh, as to_distributed(mesh) numbers them), vertex i of `tria`
  /// the share's vertex i (global id share.global_vertex[i]); material, boundary and
  /// manifold ids as to_dealii() sets them. A share of a domain meshed whole
  /// (MeshShare::whole) goes to to_distributed(share.mesh) (METIS).
  /// @throws OptionError on every rank if the domain has fewer parts than tria's
  ///         communicator has ranks (lower MeshOptions::part_triangles); InputError as
  ///         to_dealii().
  void to_distributed(const MeshShare &share, dealii::parallel::fullydistributed::Triangulation<2> &tria,
                      const DealiiMeshOptions &options = {});

  /// Meshes `mesher`'s domain at `size` on every rank of tria's communicator together
  /// (Mesher::generate_share over MpiMeshComm: each rank meshes its parts) and builds
  /// `tria` from this rank's share (to_distributed above). Returns the share (its
  /// global ids, timings, what crossed the network). Collective.
  MeshShare mesh_distributed(const Mesher &mesher, const SizeField &size,
                             dealii::parallel::fullydistributed::Triangulation<2> &tria,
                             const DealiiMeshOptions                              &options = {});

  /// Builds `tria` (on its communicator) from `mesh`, which every rank of that
  /// communicator must hold identically: the serial triangulation of to_dealii(),
  /// partitioned by METIS into one part per rank. Manifold ids are set as to_dealii()
  /// sets them; attach the manifolds to `tria` afterwards (attach_curve_manifolds).
  /// @throws InputError as to_dealii() does (on every rank alike).
  void to_distributed(const Mesh &mesh, dealii::parallel::fullydistributed::Triangulation<2> &tria,
                      const DealiiMeshOptions &options = {});

  /// The continuous P1/Q1 space on a fully distributed triangulation made by
  /// to_distributed(), with the map between its degrees of freedom and the vertices of
  /// the afd::Mesh it was made from.
  class DistributedNodalSpace
  {
  public:
    /// @param mesh the mesh `tria` was made from (every rank holds it).
    /// @throws InputError if a vertex of `tria` is not a vertex of `mesh`.
    DistributedNodalSpace(const dealii::parallel::fullydistributed::Triangulation<2> &tria, const Mesh &mesh,
                          unsigned quadrature_points_1d = 2);

    const dealii::DoFHandler<2>            &dof_handler() const { return dof_handler_; }
    const dealii::hp::FECollection<2>      &fe() const { return fe_; }
    const dealii::hp::MappingCollection<2> &mapping() const { return mapping_; }
    const dealii::hp::QCollection<2>       &quadrature() const { return quadrature_; }
    const dealii::IndexSet                 &locally_owned_dofs() const { return owned_; }
    const dealii::IndexSet                 &locally_relevant_dofs() const { return relevant_; }
    MPI_Comm                                mpi_communicator() const { return comm_; }
    bool                                    has_triangles() const { return has_triangles_; }
    bool                                    has_quads() const { return has_quads_; }
    dealii::types::global_dof_index         n_dofs() const { return dof_handler_.n_dofs(); }
    std::size_t                             n_mesh_vertices() const { return n_mesh_vertices_; }

    /// The whole solution as one value per mesh vertex, the same on every rank.
    /// Collective. `solution` may be ghosted or not.
    std::vector<double> gather_nodal(const dealii::TrilinosWrappers::MPI::Vector &solution) const;
    /// The locally owned entries from one value per mesh vertex (not ghosted).
    /// @pre nodal.size() == n_mesh_vertices().
    dealii::TrilinosWrappers::MPI::Vector from_nodal(const std::vector<double> &nodal) const;

  private:
    MPI_Comm                         comm_;
    dealii::hp::FECollection<2>      fe_;
    dealii::hp::MappingCollection<2> mapping_;
    dealii::hp::QCollection<2>       quadrature_;
    dealii::DoFHandler<2>            dof_handler_;
    dealii::IndexSet                 owned_, relevant_;
    /// (mesh vertex, its DoF) for the locally owned DoFs.
    std::vector<std::pair<VertexId, dealii::types::global_dof_index>> owned_vertex_dof_;
    std::size_t                                                       n_mesh_vertices_ = 0;
    bool has_triangles_ = false, has_quads_ = false;
  };

  enum class DistributedPreconditioner
  {
    amg,   ///< Trilinos ML algebraic multigrid (TrilinosWrappers::PreconditionAMG)
    jacobi ///< diagonal scaling
  };

  struct DistributedSolveOptions
  {
    DistributedPreconditioner preconditioner = DistributedPreconditioner::amg;
    /// CG stops at ‖r‖ ≤ relative_tolerance · ‖b‖.
    double   relative_tolerance = 1e-12;
    unsigned max_iterations     = 10000;
  };

  /// Solves −Δu = f with u = g on the faces with the given boundary ids (∂u/∂n = 0
  /// elsewhere), distributed: Trilinos matrix and vectors, CG with the chosen
  /// preconditioner. Collective.
  /// @param iterations if not null, receives the number of CG iterations.
  /// @return the solution, ghosted (locally relevant entries readable).
  dealii::TrilinosWrappers::MPI::Vector
  solve_poisson(const DistributedNodalSpace &space, const dealii::Function<2> &f,
                const dealii::Function<2> &g, const std::set<dealii::types::boundary_id> &dirichlet_ids,
                const DistributedSolveOptions &options = {}, unsigned *iterations = nullptr);

  /// Errors against an exact solution, summed over the locally owned cells of every
  /// rank (the same on every rank). Collective.
  /// @param solution ghosted, as solve_poisson returns it.
  ErrorNorms compute_errors(const DistributedNodalSpace                 &space,
                            const dealii::TrilinosWrappers::MPI::Vector &solution,
                            const dealii::Function<2> &exact, unsigned quadrature_points_1d = 4);

  /// A Poisson problem for run_poisson_loop: −Δu = rhs, u = boundary_values on the
  /// faces with the given ids (from the geometry's markers), errors against `exact`
  /// when it is given (it must implement value() and gradient()).
  struct PoissonProblem
  {
    const dealii::Function<2>           *rhs             = nullptr;
    const dealii::Function<2>           *boundary_values = nullptr;
    std::set<dealii::types::boundary_id> dirichlet_ids;
    const dealii::Function<2>           *exact = nullptr;
  };

  /// One cycle of run_poisson_loop.
  struct PoissonCycle
  {
    unsigned                        cycle   = 0;
    std::size_t                     n_cells = 0;
    dealii::types::global_dof_index n_dofs  = 0;
    ErrorNorms                      errors;              ///< zero without PoissonProblem::exact
    double                          estimate      = 0.0; ///< the loop's estimate
    unsigned                        cg_iterations = 0;   ///< 0 for the serial direct solve
  };

  /// Runs `loop` with each cycle's Poisson solve distributed over `comm`
  /// (to_distributed, DistributedNodalSpace, the Trilinos solve), every rank running
  /// the loop itself on the gathered solution (see the file comment). Collective: every
  /// rank of `comm` calls it with the same loop and problem.
  /// @throws Error if the ranks ever hold different meshes.
  std::vector<PoissonCycle> run_poisson_loop(AdaptiveLoop &loop, const PoissonProblem &problem, MPI_Comm comm,
                                             const DistributedSolveOptions &options = {});

  /// The same loop with serial solves (to_dealii, NodalSpace, the direct
  /// solve_poisson of dealii_mesh.h): the reference the distributed runs must match.
  std::vector<PoissonCycle> run_poisson_loop(AdaptiveLoop &loop, const PoissonProblem &problem);
} // namespace afd
