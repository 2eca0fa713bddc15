// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file nodal_assembly.h
/// What the serial nodal space (dealii_mesh.cpp) and the distributed one
/// (distributed.cpp) share: the element, mapping and quadrature collections, the
/// constraints and cell loop of the Poisson solve, and the cell loop of the error
/// norms. Internal to the library, not installed.
///
/// The functions take either space (NodalSpace or DistributedNodalSpace: the same
/// accessors) and visit the locally owned cells only, which on a serial
/// triangulation are all of them, in the same order, so the serial results are
/// those of a loop over every cell.
#pragma once

#include <deal.II/base/function.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/hp/mapping_collection.h>
#include <deal.II/hp/q_collection.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/vector_tools.h>

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace afd::internal
{
  /// Fills the collections of the P1/Q1 space (FE_SimplexP(1) / FE_Q(1), their
  /// mappings, Gauss rules of `quadrature_points_1d` points per direction; index 0
  /// for triangles, the next for quads), gives every locally owned cell its index and
  /// distributes the degrees of freedom.
  /// @pre `has_triangles` and `has_quads` are the same on every rank.
  inline void setup_nodal_space(bool has_triangles, bool has_quads, unsigned quadrature_points_1d,
                                dealii::hp::FECollection<2> &fe, dealii::hp::MappingCollection<2> &mapping,
                                dealii::hp::QCollection<2> &quadrature, dealii::DoFHandler<2> &dof_handler)
  {
    if (has_triangles)
      {
        fe.push_back(dealii::FE_SimplexP<2>(1));
        mapping.push_back(dealii::MappingFE<2>(dealii::FE_SimplexP<2>(1)));
        quadrature.push_back(dealii::QGaussSimplex<2>(quadrature_points_1d));
      }
    if (has_quads)
      {
        fe.push_back(dealii::FE_Q<2>(1));
        mapping.push_back(dealii::MappingQ<2>(1));
        quadrature.push_back(dealii::QGauss<2>(quadrature_points_1d));
      }
    const unsigned quad_index = has_triangles ? 1 : 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const bool triangle = cell->reference_cell() == dealii::ReferenceCells::Triangle;
          cell->set_active_fe_index(triangle ? 0 : quad_index);
        }
    dof_handler.distribute_dofs(fe);
  }

  /// Adds to `constraints` the hanging nodes and u = g on the faces with the given
  /// boundary ids (the geometry's: exact on every mesh), and closes it.
  template <typename Space>
  void make_poisson_constraints(const Space &space, const dealii::Function<2> &g,
                                const std::set<dealii::types::boundary_id> &dirichlet_ids,
                                dealii::AffineConstraints<double>          &constraints)
  {
    dealii::DoFTools::make_hanging_node_constraints(space.dof_handler(), constraints);
    std::map<dealii::types::boundary_id, const dealii::Function<2> *> boundary;
    for (const auto id : dirichlet_ids)
      boundary[id] = &g;
    dealii::VectorTools::interpolate_boundary_values(space.mapping(), space.dof_handler(), boundary,
                                                     constraints);
    constraints.close();
  }

  /// Adds the stiffness matrix of −Δ and the load vector of f over the locally owned
  /// cells to `matrix` and `rhs`, through `constraints` (not compressed).
  template <typename Space, typename MatrixType, typename VectorType>
  void assemble_poisson(const Space &space, const dealii::Function<2> &f,
                        const dealii::AffineConstraints<double> &constraints, MatrixType &matrix,
                        VectorType &rhs)
  {
    dealii::hp::FEValues<2>                      hp_values(space.mapping(), space.fe(), space.quadrature(),
                                                           dealii::update_values | dealii::update_gradients |
                                                               dealii::update_quadrature_points | dealii::update_JxW_values);
    dealii::FullMatrix<double>                   cell_matrix;
    dealii::Vector<double>                       cell_rhs;
    std::vector<dealii::types::global_dof_index> dofs;
    for (const auto &cell : space.dof_handler().active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        hp_values.reinit(cell);
        const auto    &fv = hp_values.get_present_fe_values();
        const unsigned n  = fv.dofs_per_cell;
        cell_matrix.reinit(n, n);
        cell_rhs.reinit(n);
        for (const unsigned q : fv.quadrature_point_indices())
          {
            const double fq = f.value(fv.quadrature_point(q));
            for (unsigned i = 0; i < n; ++i)
              {
                for (unsigned j = 0; j < n; ++j)
                  cell_matrix(i, j) += fv.shape_grad(i, q) * fv.shape_grad(j, q) * fv.JxW(q);
                cell_rhs(i) += fv.shape_value(i, q) * fq * fv.JxW(q);
              }
          }
        dofs.resize(n);
        cell->get_dof_indices(dofs);
        constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix, rhs);
      }
  }

  /// @f$\|u - u_h\|^2_{L^2}@f$ and @f$|u - u_h|^2_{H^1}@f$ over the locally owned
  /// cells, with a Gauss rule of `quadrature_points_1d` points per direction.
  /// @param solution readable on the locally owned cells (ghosted if distributed).
  template <typename Space, typename VectorType>
  std::array<double, 2> squared_errors(const Space &space, const VectorType &solution,
                                       const dealii::Function<2> &exact, unsigned quadrature_points_1d)
  {
    dealii::hp::QCollection<2> quadrature;
    if (space.has_triangles())
      quadrature.push_back(dealii::QGaussSimplex<2>(quadrature_points_1d));
    if (space.has_quads())
      quadrature.push_back(dealii::QGauss<2>(quadrature_points_1d));
    dealii::hp::FEValues<2>           hp_values(space.mapping(), space.fe(), quadrature,
                                                dealii::update_values | dealii::update_gradients |
                                                    dealii::update_quadrature_points | dealii::update_JxW_values);
    std::vector<double>               values;
    std::vector<dealii::Tensor<1, 2>> gradients;
    std::array<double, 2>             sums{}; // L2, H1
    for (const auto &cell : space.dof_handler().active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        hp_values.reinit(cell);
        const auto &fv = hp_values.get_present_fe_values();
        values.resize(fv.n_quadrature_points);
        gradients.resize(fv.n_quadrature_points);
        fv.get_function_values(solution, values);
        fv.get_function_gradients(solution, gradients);
        for (const unsigned q : fv.quadrature_point_indices())
          {
            const auto &x = fv.quadrature_point(q);
            sums[0] += std::pow(exact.value(x) - values[q], 2) * fv.JxW(q);
            sums[1] += (exact.gradient(x) - gradients[q]).norm_square() * fv.JxW(q);
          }
      }
    return sums;
  }
} // namespace afd::internal
