// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file remesh_transfer_distributed.cpp
/// RemeshTransfer on parallel::fullydistributed triangulations: the cell error
/// gathered by coarse cell id, the check that a triangulation is a mesh this object
/// made, and the transfer of distributed vectors (see remesh_transfer.h).
///
/// Specificities of this implementation:
/// - Every rank holds the whole afd::Mesh (old and new), so each locates its own new
///   support points in the old mesh itself; what it lacks is the old vector outside its
///   cells. A located point goes to the owner of its old cell as (coarse cell id, the
///   locator's four weights, component) and comes back as one value: two rounds of
///   Utilities::MPI::some_to_some, whose sizes are those of the points along the
///   partition boundaries' mismatch between the old and the new mesh, not of the mesh.
/// - The owner of each old cell is one MPI_Allreduce of an int per cell: cheap next to
///   the whole afd::Mesh every rank already holds.
/// - A rank's own points are evaluated at once, without a message.

#include <afd/core/errors.h>
#include <afd/solver_bridge/field_transfer.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include "lagrange_evaluation.h"
#include "transfer_support.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_accessor.h>

#include <algorithm>
#include <array>
#include <map>
#include <string>
#include <vector>

namespace afd
{
  using namespace transfer_support;
  using FullyDistributed = dealii::parallel::fullydistributed::Triangulation<2>;

  namespace transfer_support
  {
    bool same_distributed_mesh(const Mesh &mesh, const FullyDistributed &tria)
    {
      const std::size_t n_cells = mesh.n_triangles() + mesh.n_quads();
      bool              same    = tria.n_global_active_cells() == n_cells && tria.n_levels() == 1;
      for (const auto &cell : tria.active_cell_iterators())
        {
          if (!same)
            break;
          if (cell->is_artificial())
            continue;
          const std::size_t c = cell->id().get_coarse_cell_id();
          const unsigned    n = cell->n_vertices();
          if (c >= n_cells || (n == 3) != (c < mesh.n_triangles()))
            {
              same = false;
              break;
            }
          const VertexId *v = cell_vertices(mesh, Index(c));
          for (unsigned k = 0; k < n && same; ++k)
            {
              const dealii::Point<2> &x     = cell->vertex(k);
              bool                    found = false;
              for (unsigned j = 0; j < n; ++j)
                found = found || (mesh.points[v[j]].x == x[0] && mesh.points[v[j]].y == x[1]);
              same = found;
            }
        }
      return dealii::Utilities::MPI::logical_or(!same, tria.get_communicator()) == false;
    }

    std::vector<double> gathered_cell_error(const FullyDistributed &tria, const std::vector<double> &local,
                                            std::size_t n_cells)
    {
      const MPI_Comm comm = tria.get_communicator();
      const bool     bad  = local.size() != tria.n_active_cells();
      if (dealii::Utilities::MPI::logical_or(bad, comm))
        throw ContractError("RemeshTransfer::remesh: " + std::to_string(local.size()) + " cell errors for " +
                            std::to_string(tria.n_active_cells()) +
                            " locally stored cells on this rank (give one per active cell of the rank, "
                            "as KellyErrorEstimator does)");
      std::vector<double> error(n_cells, 0.0);
      for (const auto &cell : tria.active_cell_iterators())
        if (cell->is_locally_owned() && cell->id().get_coarse_cell_id() < n_cells)
          error[cell->id().get_coarse_cell_id()] = local[cell->active_cell_index()];
      // Each cell has one owner: the sum over ranks is its value (NaN stays NaN).
      dealii::Utilities::MPI::sum(error, comm, error);
      return error;
    }
  } // namespace transfer_support

  namespace
  {
    /// A point's request to the owner of its old cell: coarse cell id, the locator's
    /// weights in afd's vertex order, component (all as doubles: one message type).
    constexpr std::size_t request_size = 6;

    /// What a rank reads of its own old cells, by coarse cell id: fe index, dofs as
    /// positions in the locally relevant values, and for each deal.II vertex k the
    /// afd vertex slot j at the same place (the weights' order).
    struct OwnedOldCells
    {
      std::vector<int>                             local; ///< coarse id → row, or −1
      std::vector<unsigned>                        fe_index;
      std::vector<std::size_t>                     offset{0};
      std::vector<dealii::types::global_dof_index> dofs;
      std::vector<std::array<unsigned char, 4>>    slot;
      std::vector<unsigned char>                   n_vertices;

      OwnedOldCells(const dealii::DoFHandler<2> &dof, const dealii::IndexSet &relevant, const Mesh &mesh)
          : local(mesh.n_triangles() + mesh.n_quads(), -1)
      {
        std::vector<dealii::types::global_dof_index> cell_dofs;
        for (const auto &cell : dof.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            const std::size_t c = cell->id().get_coarse_cell_id();
            local[c]            = int(fe_index.size());
            fe_index.push_back(cell->active_fe_index());
            cell_dofs.resize(cell->get_fe().n_dofs_per_cell());
            cell->get_dof_indices(cell_dofs);
            for (const auto g : cell_dofs)
              dofs.push_back(relevant.index_within_set(g));
            offset.push_back(dofs.size());
            const VertexId              *v = cell_vertices(mesh, Index(c));
            std::array<unsigned char, 4> s{};
            for (unsigned k = 0; k < cell->n_vertices(); ++k)
              for (unsigned j = 0; j < cell->n_vertices(); ++j)
                if (mesh.points[v[j]].x == cell->vertex(k)[0] && mesh.points[v[j]].y == cell->vertex(k)[1])
                  s[k] = static_cast<unsigned char>(j);
            slot.push_back(s);
            n_vertices.push_back(static_cast<unsigned char>(cell->n_vertices()));
          }
      }

      /// The old function's component at the point with afd weights w in cell c.
      double value(const ComponentEvaluation &evaluation, std::size_t c, const double *w, unsigned component,
                   const std::vector<double> &values) const
      {
        const std::size_t      row    = std::size_t(local[c]);
        const auto            &s      = slot[row];
        const auto             weight = [&](unsigned k) { return w[s[k]]; };
        const dealii::Point<2> ref    = n_vertices[row] == 3
                                            ? dealii::Point<2>(weight(1), weight(2))
                                            : dealii::Point<2>(weight(1) + weight(3), weight(2) + weight(3));
        return evaluation.value(fe_index[row], component, ref, &dofs[offset[row]], values);
      }
    };
  } // namespace

  void RemeshTransfer::check_distributed_vectors(const dealii::DoFHandler<2>    &old_dof,
                                                 dealii::types::global_dof_index old_size, bool old_readable,
                                                 const dealii::DoFHandler<2>    &new_dof,
                                                 dealii::types::global_dof_index new_size,
                                                 const dealii::IndexSet &new_owned, bool new_has_ghosts) const
  {
    const std::string what     = "RemeshTransfer::interpolate: ";
    const auto       *old_tria = dynamic_cast<const FullyDistributed *>(&old_dof.get_triangulation());
    const auto       *new_tria = dynamic_cast<const FullyDistributed *>(&new_dof.get_triangulation());
    // Decided alike on every rank: the triangulation types are the same everywhere.
    if (old_tria == nullptr || new_tria == nullptr)
      throw ContractError(what + "a distributed vector needs DoFHandlers on parallel::fullydistributed::"
                                 "Triangulation<2> (use dealii::Vector<double> on a serial triangulation)");
    if (!old_evaluator_)
      throw ContractError(what + "no remesh yet");
    if (!same_distributed_mesh(*old_mesh_, *old_tria))
      throw ContractError(what + "the old DoFHandler is not on the old triangulation of the last remesh");
    if (!same_distributed_mesh(*mesh_, *new_tria))
      throw ContractError(what + "the new DoFHandler is not on the new triangulation of the last remesh");
    const MPI_Comm comm = new_tria->get_communicator();
    std::string    problem;
    if (old_dof.get_fe_collection().n_components() != new_dof.get_fe_collection().n_components())
      problem = "the old and new elements have different numbers of components";
    else if (old_size != old_dof.n_dofs() || new_size != new_dof.n_dofs())
      problem = "the vectors have " + std::to_string(old_size) + " old / " + std::to_string(new_size) +
                " new entries for " + std::to_string(old_dof.n_dofs()) + " / " +
                std::to_string(new_dof.n_dofs()) + " degrees of freedom";
    else if (!old_readable)
      problem =
          "the old vector has no ghost entries (call update_ghost_values(), or make it with the locally "
          "relevant dofs as ghosts)";
    else if (new_has_ghosts)
      problem = "the new vector has ghost entries (it must be writable: locally owned dofs only)";
    else if (new_owned != new_dof.locally_owned_dofs())
      problem = "the new vector does not own the new DoFHandler's locally owned dofs";
    else if (!ComponentEvaluation::make(old_dof.get_fe_collection()) ||
             !nodal_elements(new_dof.get_fe_collection()))
      problem =
          "a distributed transfer takes Lagrange elements (FE_Q, FE_SimplexP, FE_DGQ, FESystem of them)";
    // Thrown on every rank if on one: a rank alone would leave the others waiting.
    const bool here = !problem.empty();
    if (dealii::Utilities::MPI::logical_or(here, comm))
      throw ContractError(what + (here ? problem : std::string("bad arguments on another rank")));
  }

  std::vector<double> RemeshTransfer::interpolate_distributed(const dealii::DoFHandler<2> &old_dof,
                                                              const dealii::IndexSet      &old_relevant,
                                                              const std::vector<double>   &old_values,
                                                              const dealii::DoFHandler<2> &new_dof) const
  {
    const auto    &old_tria   = dynamic_cast<const FullyDistributed &>(old_dof.get_triangulation());
    const MPI_Comm comm       = old_tria.get_communicator();
    const unsigned me         = dealii::Utilities::MPI::this_mpi_process(comm);
    const auto     evaluation = ComponentEvaluation::make(old_dof.get_fe_collection());

    // The owner of every old cell.
    const std::size_t n_old = old_mesh_->n_triangles() + old_mesh_->n_quads();
    std::vector<int>  owner(n_old, -1);
    for (const auto &cell : old_tria.active_cell_iterators())
      if (cell->is_locally_owned())
        owner[cell->id().get_coarse_cell_id()] = int(me);
    dealii::Utilities::MPI::max(owner, comm, owner);
    const OwnedOldCells old(old_dof, old_relevant, *old_mesh_);

    // The distinct support points of the locally owned new dofs.
    const dealii::IndexSet     &owned = new_dof.locally_owned_dofs();
    const DistinctSupportPoints points(new_dof, owned.n_elements(), [&](dealii::types::global_dof_index g) {
      return owned.is_element(g) ? std::size_t(owned.index_within_set(g))
                                 : DistinctSupportPoints::invalid_position;
    });

    // Located here; evaluated here or by the old cell's owner.
    std::vector<double>                          result(owned.n_elements(), 0.0);
    std::map<unsigned, std::vector<double>>      requests;
    std::map<unsigned, std::vector<std::size_t>> asked; // rank → result positions, in request order
    TriangleId                                   hint = invalid_index;
    for (const std::size_t k : morton_order(points.x))
      {
        const CellLocation loc = old_evaluator_->locate(points.x[k], hint);
        hint                   = loc.hint;
        const int rank         = owner[loc.cell];
        for (std::size_t d = points.first[k]; d < points.first[k + 1]; ++d)
          {
            if (rank == int(me))
              result[points.dofs[d].first] =
                  old.value(*evaluation, loc.cell, loc.weights.data(), points.dofs[d].second, old_values);
            else
              {
                auto &r = requests[unsigned(rank)];
                r.insert(r.end(), {double(loc.cell), loc.weights[0], loc.weights[1], loc.weights[2],
                                   loc.weights[3], double(points.dofs[d].second)});
                asked[unsigned(rank)].push_back(points.dofs[d].first);
              }
          }
      }
    const std::map<unsigned, std::vector<double>> received =
        dealii::Utilities::MPI::some_to_some(comm, requests);
    std::map<unsigned, std::vector<double>> replies;
    for (const auto &[rank, r] : received)
      {
        std::vector<double> &reply = replies[rank];
        for (std::size_t i = 0; i + request_size <= r.size(); i += request_size)
          reply.push_back(
              old.value(*evaluation, std::size_t(r[i]), &r[i + 1], unsigned(r[i + 5]), old_values));
      }
    const std::map<unsigned, std::vector<double>> answers =
        dealii::Utilities::MPI::some_to_some(comm, replies);
    for (const auto &[rank, values] : answers)
      {
        const std::vector<std::size_t> &positions = asked.at(rank);
        for (std::size_t i = 0; i < values.size() && i < positions.size(); ++i)
          result[positions[i]] = values[i];
      }
    return result;
  }
} // namespace afd
