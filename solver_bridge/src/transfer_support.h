// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file transfer_support.h
/// What the serial and the distributed transfer of RemeshTransfer share (private to
/// the bridge): the straight-sided map of a new cell, the Lagrange test, the distinct
/// support points of an element, the Morton order of the points to locate.

#pragma once

#include <afd/core/mesh.h>
#include <afd/core/types.h>

#include "morton_order.h"

#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_accessor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe.h>
#include <deal.II/hp/fe_collection.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace afd
{
  namespace transfer_support
  {
    using DofCell = dealii::DoFHandler<2>::active_cell_iterator;

    /// Unit point `u` of `cell` in real space by the straight-sided map: affine on
    /// deal.II's simplex (vertices at (0,0), (1,0), (0,1)), bilinear on the quad
    /// (vertices lexicographic: (0,0), (1,0), (0,1), (1,1)).
    inline Point map_to_real(const DofCell &cell, const dealii::Point<2> &u)
    {
      const dealii::Point<2> v0 = cell->vertex(0), v1 = cell->vertex(1), v2 = cell->vertex(2);
      dealii::Point<2>       x;
      if (cell->n_vertices() == 3)
        x = v0 + u[0] * (v1 - v0) + u[1] * (v2 - v0);
      else
        x = (1 - u[0]) * (1 - u[1]) * v0 + u[0] * (1 - u[1]) * v1 + (1 - u[0]) * u[1] * v2 +
            u[0] * u[1] * cell->vertex(3);
      return {x[0], x[1]};
    }

    /// The vertices of cell c of `mesh` in the order of Mesh::triangles / quads (the
    /// order of CellLocation::weights).
    inline const VertexId *cell_vertices(const Mesh &mesh, Index c)
    {
      const std::size_t nt = mesh.n_triangles();
      return c < nt ? &mesh.triangles[3 * c] : &mesh.quads[4 * (c - nt)];
    }

    /// True when every element of `fe` is a Lagrange element in the sense the fast
    /// transfer needs: support points, and every shape function in one component (its
    /// dof value is then the function's value at its support point).
    inline bool nodal_elements(const dealii::hp::FECollection<2> &fe)
    {
      for (unsigned f = 0; f < fe.size(); ++f)
        {
          if (fe[f].n_dofs_per_cell() == 0)
            continue;
          if (!fe[f].has_support_points())
            return false;
          for (unsigned i = 0; i < fe[f].n_dofs_per_cell(); ++i)
            if (!fe[f].is_primitive(i))
              return false;
        }
      return true;
    }

    /// The support points of an element with the dofs at each (a vector-valued
    /// element has one dof per component at the same point): (dof, component).
    struct SupportPoint
    {
      dealii::Point<2>                           unit;
      std::vector<std::pair<unsigned, unsigned>> dofs;
    };

    inline std::vector<SupportPoint> support_points(const dealii::FiniteElement<2> &fe)
    {
      std::vector<SupportPoint> points;
      for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
        {
          const dealii::Point<2> &u = fe.unit_support_point(i);
          auto                    it =
              std::find_if(points.begin(), points.end(), [&](const SupportPoint &s) { return s.unit == u; });
          if (it == points.end())
            {
              points.push_back({u, {}});
              it = points.end() - 1;
            }
          it->dofs.emplace_back(i, fe.system_to_component_index(i).first);
        }
      return points;
    }

    /// The distinct support points of the new dofs that `position` keeps (dof → its
    /// place in the result, or invalid_position to leave it to another rank), each once
    /// however many cells and components share it: x[k], with the (place, component)
    /// pairs dofs[first[k]] .. dofs[first[k + 1] − 1]. A vertex dof is shared by ~6
    /// triangles or 4 quads, so this is what makes each point located once.
    struct DistinctSupportPoints
    {
      static constexpr std::size_t                  invalid_position = std::size_t(-1);
      std::vector<Point>                            x;
      std::vector<std::size_t>                      first{0};
      std::vector<std::pair<std::size_t, unsigned>> dofs;

      template <class Position>
      DistinctSupportPoints(const dealii::DoFHandler<2> &dof, std::size_t n_positions, Position position)
      {
        const auto                            &fe = dof.get_fe_collection();
        std::vector<std::vector<SupportPoint>> unit_points(fe.size());
        for (unsigned f = 0; f < fe.size(); ++f)
          unit_points[f] = support_points(fe[f]);
        std::vector<unsigned char>                   done(n_positions, 0);
        std::vector<dealii::types::global_dof_index> cell_dofs;
        x.reserve(n_positions);
        first.reserve(n_positions + 1);
        dofs.reserve(n_positions);
        for (const auto &cell : dof.active_cell_iterators())
          {
            if (cell->is_artificial())
              continue;
            cell_dofs.resize(cell->get_fe().n_dofs_per_cell());
            cell->get_dof_indices(cell_dofs);
            for (const SupportPoint &s : unit_points[cell->active_fe_index()])
              {
                for (const auto &[i, component] : s.dofs)
                  {
                    const std::size_t k = position(cell_dofs[i]);
                    if (k != invalid_position && !done[k])
                      {
                        done[k] = 1;
                        dofs.emplace_back(k, component);
                      }
                  }
                if (dofs.size() > first.back())
                  {
                    x.push_back(map_to_real(cell, s.unit));
                    first.push_back(dofs.size());
                  }
              }
          }
      }
    };

    /// Whether the fully distributed `tria` is `mesh` as to_distributed made it: as
    /// many cells in all, and every locally stored cell with the vertices (compared
    /// exactly) of the mesh cell of its coarse cell id. Collective: the same answer on
    /// every rank (remesh_transfer_distributed.cpp).
    bool same_distributed_mesh(const Mesh                                                 &mesh,
                               const dealii::parallel::fullydistributed::Triangulation<2> &tria);

    /// The cell error of the whole mesh from each rank's `local` (one entry per
    /// locally stored cell of `tria`, the locally owned ones read), by coarse cell id.
    /// Collective. @throws ContractError (on every rank) for a `local` of the wrong size.
    std::vector<double> gathered_cell_error(const dealii::parallel::fullydistributed::Triangulation<2> &tria,
                                            const std::vector<double> &local, std::size_t n_cells);
  } // namespace transfer_support
} // namespace afd
