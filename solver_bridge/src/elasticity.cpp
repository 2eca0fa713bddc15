// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file elasticity.cpp
/// Plane-strain linear elasticity with initial stresses (see elasticity.h): deal.II's
/// step-8 assembly with the σ0 term of step-18, the analysis model's nodal fixities
/// and forces mapped to degrees of freedom by topology, reactions from the internal
/// forces of the stresses.

#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/solver_bridge/elasticity.h>

#include <deal.II/base/function.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/fe_values_extractors.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/numerics/vector_tools.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace afd
{
  namespace
  {
    using dealii::types::global_dof_index;
    constexpr global_dof_index no_dof = dealii::numbers::invalid_dof_index;

    Point to_point(const dealii::Point<2> &p)
    {
      return {p[0], p[1]};
    }

    /// Voigt form of a symmetric tensor.
    Stress voigt(const dealii::SymmetricTensor<2, 2> &t)
    {
      return {{t[0][0], t[1][1], t[0][1]}};
    }
    dealii::SymmetricTensor<2, 2> tensor(const Stress &s)
    {
      dealii::SymmetricTensor<2, 2> t;
      t[0][0] = s[0], t[1][1] = s[1], t[0][1] = s[2];
      return t;
    }

    dealii::Tensor<1, 2> tensor1(const Point &p)
    {
      dealii::Tensor<1, 2> t;
      t[0] = p.x, t[1] = p.y;
      return t;
    }

    /// A constant displacement for interpolate_boundary_values.
    class ConstantVector : public dealii::Function<2>
    {
    public:
      explicit ConstantVector(Point v)
          : dealii::Function<2>(2)
          , v_(v)
      {
      }
      double value(const dealii::Point<2> &, unsigned c) const override { return c == 0 ? v_.x : v_.y; }

    private:
      Point v_;
    };
  } // namespace

  Stress ElasticMaterial::stress(const Stress &e) const
  {
    const double l = lame_lambda(), m = shear_modulus(), tr = e[0] + e[1];
    return {{l * tr + 2 * m * e[0], l * tr + 2 * m * e[1], 2 * m * e[2]}};
  }

  double ElasticMaterial::energy_product(const Stress &s) const
  {
    // Plane-strain compliance: ε_xx = ((1−ν²)σ_xx − ν(1+ν)σ_yy)/E, ε_xy = (1+ν)σ_xy/E.
    const double E = youngs_modulus, nu = poisson_ratio;
    return ((1 - nu * nu) * (s[0] * s[0] + s[1] * s[1]) - 2 * nu * (1 + nu) * s[0] * s[1] +
            2 * (1 + nu) * s[2] * s[2]) /
           E;
  }

  void ElasticMaterial::validate(int region) const
  {
    if (!(youngs_modulus > 0 && std::isfinite(youngs_modulus)) ||
        !(poisson_ratio > -1 && poisson_ratio < 0.5))
      throw InputError("material of region " + std::to_string(region) +
                       ": need E > 0 and -1 < nu < 0.5 (got E = " + std::to_string(youngs_modulus) +
                       ", nu = " + std::to_string(poisson_ratio) + ")");
  }

  std::map<int, ElasticMaterial> elastic_materials(const AnalysisInput &input)
  {
    std::map<int, ElasticMaterial> out;
    for (const MaterialSpec &m : input.materials)
      {
        const auto props  = nlohmann::json::parse(m.properties_json, nullptr, false);
        auto       number = [&](const char *key) {
          if (!props.is_object() || !props.contains(key) || !props[key].is_number())
            throw InputError("material \"" + m.name + "\" of region " + std::to_string(m.region) +
                                   ": \"properties\" needs a number \"" + key + "\" for elasticity");
          return props[key].get<double>();
        };
        ElasticMaterial e{number("E"), number("nu")};
        e.validate(m.region);
        out[m.region] = e;
      }
    return out;
  }

  ElasticityProblem problem_from_analysis(const AnalysisInput &input, const AnalysisModel &model)
  {
    ElasticityProblem p;
    p.materials      = elastic_materials(input);
    p.nodal_fixities = model.fixities;
    p.nodal_forces   = model.nodal_forces;
    return p;
  }

  ElasticitySolver::ElasticitySolver(const dealii::Triangulation<2> &tria, unsigned degree, const Mesh *mesh)
      : degree_(degree)
      , mesh_(mesh)
      , dof_handler_(tria)
  {
    if (degree < 1 || degree > 2)
      throw OptionError("ElasticitySolver: degree must be 1 or 2 (got " + std::to_string(degree) + ")");
    setup([degree](int) { return degree; });
  }

  ElasticitySolver::ElasticitySolver(const dealii::Triangulation<2> &tria, const AnalysisInput &orders,
                                     const Mesh *mesh)
      : degree_(1)
      , mesh_(mesh)
      , dof_handler_(tria)
  {
    for (const auto &cell : tria.active_cell_iterators())
      {
        const int order = orders.order_of(int(cell->material_id()));
        if (order < 1 || order > 2)
          {
            Location loc;
            loc.where = to_point(cell->center());
            throw InputError("ElasticitySolver: region " + std::to_string(cell->material_id()) +
                                 " has order " + std::to_string(order) + " (1 or 2 expected)",
                             loc);
          }
        degree_ = std::max(degree_, unsigned(order));
      }
    setup([&orders](int region) { return unsigned(orders.order_of(region)); });
  }

  void ElasticitySolver::setup(const std::function<unsigned(int)> &degree_of)
  {
    const dealii::Triangulation<2> &tria = dof_handler_.get_triangulation();
    // One element per (reference cell, degree) present. Every cell is mapped with the
    // highest degree of its kind, so a curved interface is the same curve on both
    // sides; where degrees differ, DoFTools::make_hanging_node_constraints (in
    // make_constraints) ties the higher degree's interface dofs to the lower one's
    // trace (deal.II's hp domination), so the space is conforming.
    std::map<std::pair<bool, unsigned>, unsigned> index; // (triangle, degree) → fe index
    unsigned                                      max_tri = 0, max_quad = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        const bool     tri = cell->reference_cell() == dealii::ReferenceCells::Triangle;
        const unsigned p   = degree_of(int(cell->material_id()));
        index.emplace(std::make_pair(tri, p), 0);
        (tri ? max_tri : max_quad) = std::max(tri ? max_tri : max_quad, p);
      }
    // Gauss rules exact for the stiffness of straight-sided cells (degree 2p − 2) and
    // one order more, so that the initial-stress term of a linear σ0 is exact too.
    for (auto &[key, i] : index)
      {
        const auto [tri, p] = key;
        i                   = fe_.size();
        if (tri)
          {
            fe_.push_back(dealii::FESystem<2>(dealii::FE_SimplexP<2>(p), 2));
            mapping_.push_back(dealii::MappingFE<2>(dealii::FE_SimplexP<2>(max_tri)));
            quadrature_.push_back(dealii::QGaussSimplex<2>(p + 1));
          }
        else
          {
            fe_.push_back(dealii::FESystem<2>(dealii::FE_Q<2>(p), 2));
            mapping_.push_back(dealii::MappingQ<2>(max_quad));
            quadrature_.push_back(dealii::QGauss<2>(p + 1));
          }
        face_quadrature_.push_back(dealii::QGauss<1>(p + 2));
      }
    for (const auto &cell : dof_handler_.active_cell_iterators())
      cell->set_active_fe_index(index.at(std::make_pair(
          cell->reference_cell() == dealii::ReferenceCells::Triangle, degree_of(int(cell->material_id())))));
    dof_handler_.distribute_dofs(fe_);

    // Quadrature points and weights once: the layout of initial and computed stresses.
    points_.resize(tria.n_active_cells());
    weights_.resize(tria.n_active_cells());
    dealii::hp::FEValues<2> hp_values(mapping_, fe_, quadrature_,
                                      dealii::update_quadrature_points | dealii::update_JxW_values);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        hp_values.reinit(cell);
        const auto &fv  = hp_values.get_present_fe_values();
        auto       &pts = points_[cell->active_cell_index()];
        auto       &w   = weights_[cell->active_cell_index()];
        for (const unsigned q : fv.quadrature_point_indices())
          {
            pts.push_back(to_point(fv.quadrature_point(q)));
            w.push_back(fv.JxW(q));
          }
      }

    // Mesh node → dofs: vertex v of the mesh is vertex v of the triangulation; a
    // midside node is the dof of its edge's line (FESystem orders a line's dofs by
    // component; one dof per component and line, so line orientation is irrelevant).
    node_dofs_.assign(mesh_ ? mesh_->n_vertices() : tria.n_vertices(), {{no_dof, no_dof}});
    std::unordered_map<std::uint64_t, std::array<global_dof_index, 2>> line_dofs;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        const unsigned fi = cell->active_fe_index();
        for (const unsigned v : cell->vertex_indices())
          if (cell->vertex_index(v) < node_dofs_.size())
            node_dofs_[cell->vertex_index(v)] = {
                {cell->vertex_dof_index(v, 0, fi), cell->vertex_dof_index(v, 1, fi)}};
        if (cell->get_fe().degree == 2)
          for (const unsigned f : cell->face_indices())
            {
              const auto face                                                   = cell->face(f);
              line_dofs[edge_key(face->vertex_index(0), face->vertex_index(1))] = {
                  {face->dof_index(0, fi), face->dof_index(1, fi)}};
            }
      }
    // Midside node of edge (v_k, v_{k+1}) of each cell of `n` corners: the dofs of that line.
    auto map_midsides = [&](const std::vector<VertexId> &cells, const std::vector<VertexId> &midside,
                            std::size_t n) {
      for (std::size_t c = 0; c < cells.size() / n; ++c)
        for (std::size_t k = 0; k < n; ++k)
          {
            const VertexId m  = midside[n * c + k];
            const auto     it = line_dofs.find(edge_key(cells[n * c + k], cells[n * c + (k + 1) % n]));
            if (m != invalid_index && m < node_dofs_.size() && it != line_dofs.end())
              node_dofs_[m] = it->second;
          }
    };
    if (mesh_ && !mesh_->triangle_midside.empty())
      map_midsides(mesh_->triangles, mesh_->triangle_midside, 3);
    if (mesh_ && !mesh_->quad_midside.empty())
      map_midsides(mesh_->quads, mesh_->quad_midside, 4);
  }

  std::array<global_dof_index, 2> ElasticitySolver::node_dofs(VertexId n) const
  {
    if (n >= node_dofs_.size() || node_dofs_[n][0] == no_dof)
      throw InputError(
          "elasticity: mesh node " + std::to_string(n) +
          " has no degree of freedom (a midside node with linear elements, or not a node of a cell)");
    return node_dofs_[n];
  }

  void ElasticitySolver::check_materials(const ElasticityProblem &problem) const
  {
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (!problem.materials.count(int(cell->material_id())))
        {
          Location loc;
          loc.where = to_point(cell->center());
          throw InputError("elasticity: no material for region " + std::to_string(cell->material_id()), loc);
        }
    for (const auto &[region, m] : problem.materials)
      m.validate(region);
    if (!problem.initial_stress.empty() && problem.initial_stress.size() != points_.size())
      throw InputError("elasticity: initial stress given for " +
                       std::to_string(problem.initial_stress.size()) + " cells, the mesh has " +
                       std::to_string(points_.size()));
    for (std::size_t c = 0; c < problem.initial_stress.size(); ++c)
      if (problem.initial_stress[c].size() != points_[c].size())
        throw InputError("elasticity: initial stress of cell " + std::to_string(c) + " has " +
                         std::to_string(problem.initial_stress[c].size()) + " values for " +
                         std::to_string(points_[c].size()) + " quadrature points");
    if (!problem.nodal_forces.empty() && problem.nodal_forces.size() != node_dofs_.size())
      throw InputError("elasticity: " + std::to_string(problem.nodal_forces.size()) + " nodal forces for " +
                       std::to_string(node_dofs_.size()) + " mesh nodes");
  }

  namespace
  {
    /// The constraints of a problem: hanging nodes, boundary fixities, nodal fixities
    /// (the first one wins where they meet).
    template <typename NodeDofs>
    void make_constraints(const dealii::DoFHandler<2>            &dof_handler,
                          const dealii::hp::MappingCollection<2> &mapping, const ElasticityProblem &problem,
                          const NodeDofs &node_dofs, dealii::AffineConstraints<double> &constraints)
    {
      constraints.clear();
      dealii::DoFTools::make_hanging_node_constraints(dof_handler, constraints);
      for (const BoundaryFixity &f : problem.boundary_fixities)
        {
          const ConstantVector                                              value(f.value);
          std::map<dealii::types::boundary_id, const dealii::Function<2> *> boundary{{f.boundary, &value}};
          const dealii::ComponentMask                                       mask(
                                                    std::vector<bool>{(f.components & fix_x) != 0, (f.components & fix_y) != 0});
          dealii::VectorTools::interpolate_boundary_values(mapping, dof_handler, boundary, constraints, mask);
        }
      for (const NodalFixity &f : problem.nodal_fixities)
        {
          const auto dofs = node_dofs(f.node);
          for (int c = 0; c < 2; ++c)
            if ((f.components & (c == 0 ? fix_x : fix_y)) && !constraints.is_constrained(dofs[c]))
              {
                constraints.add_line(dofs[c]);
                constraints.set_inhomogeneity(dofs[c], c == 0 ? f.value.x : f.value.y);
              }
        }
      constraints.close();
    }
  } // namespace

  EquilibriumReport ElasticitySolver::equilibrium(const ElasticityProblem                &problem,
                                                  const std::vector<std::vector<Stress>> &stress) const
  {
    check_materials(problem);
    if (stress.size() != points_.size())
      throw InputError("elasticity: stress given for " + std::to_string(stress.size()) +
                       " cells, the mesh has " + std::to_string(points_.size()));
    const global_dof_index n = dof_handler_.n_dofs();
    dealii::Vector<double> internal(n), applied(n);

    // Internal forces ∫ B^T σ, and the body forces ∫ N^T b with them.
    dealii::hp::FEValues<2>                  hp_values(mapping_, fe_, quadrature_,
                                                       dealii::update_values | dealii::update_gradients |
                                                           dealii::update_JxW_values);
    const dealii::FEValuesExtractors::Vector u(0);
    std::vector<global_dof_index>            dofs;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        hp_values.reinit(cell);
        const auto &fv = hp_values.get_present_fe_values();
        const auto &s  = stress[cell->active_cell_index()];
        if (s.size() != fv.n_quadrature_points)
          throw InputError("elasticity: stress of cell " + std::to_string(cell->active_cell_index()) +
                           " has the wrong number of quadrature points");
        dofs.resize(fv.dofs_per_cell);
        cell->get_dof_indices(dofs);
        const auto body = problem.body_forces.find(int(cell->material_id()));
        for (const unsigned q : fv.quadrature_point_indices())
          {
            const auto sigma = tensor(s[q]);
            for (unsigned i = 0; i < fv.dofs_per_cell; ++i)
              internal[dofs[i]] += (fv[u].symmetric_gradient(i, q) * sigma) * fv.JxW(q);
            if (body != problem.body_forces.end())
              for (unsigned i = 0; i < fv.dofs_per_cell; ++i)
                applied[dofs[i]] += (fv[u].value(i, q) * tensor1(body->second)) * fv.JxW(q);
          }
      }

    // Applied loads: tractions on faces, then nodal forces.
    dealii::hp::FEFaceValues<2> hp_face(mapping_, fe_, face_quadrature_,
                                        dealii::update_values | dealii::update_quadrature_points |
                                            dealii::update_normal_vectors | dealii::update_JxW_values);
    if (!problem.tractions.empty())
      for (const auto &cell : dof_handler_.active_cell_iterators())
        for (const unsigned f : cell->face_indices())
          {
            if (!cell->face(f)->at_boundary())
              continue;
            for (const BoundaryTraction &t : problem.tractions)
              {
                if (cell->face(f)->boundary_id() != t.boundary)
                  continue;
                hp_face.reinit(cell, f);
                const auto &fv = hp_face.get_present_fe_values();
                dofs.resize(fv.dofs_per_cell);
                cell->get_dof_indices(dofs);
                for (const unsigned q : fv.quadrature_point_indices())
                  {
                    const Point          tq = t.traction(to_point(fv.quadrature_point(q)),
                                                         to_point(dealii::Point<2>(fv.normal_vector(q))));
                    dealii::Tensor<1, 2> tv;
                    tv[0] = tq.x, tv[1] = tq.y;
                    for (unsigned i = 0; i < fv.dofs_per_cell; ++i)
                      applied[dofs[i]] += (fv[u].value(i, q) * tv) * fv.JxW(q);
                  }
              }
          }
    for (std::size_t node = 0; node < problem.nodal_forces.size(); ++node)
      {
        const Point F = problem.nodal_forces[node];
        if (F.x == 0 && F.y == 0)
          continue;
        const auto d = node_dofs(VertexId(node));
        applied[d[0]] += F.x;
        applied[d[1]] += F.y;
      }

    dealii::AffineConstraints<double> constraints;
    make_constraints(
        dof_handler_, mapping_, problem, [this](VertexId v) { return node_dofs(v); }, constraints);
    // x or y component of each dof, for the totals.
    std::vector<unsigned> component(n, 0);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        dofs.resize(cell->get_fe().n_dofs_per_cell());
        cell->get_dof_indices(dofs);
        for (unsigned i = 0; i < dofs.size(); ++i)
          component[dofs[i]] = cell->get_fe().system_to_component_index(i).first;
      }
    EquilibriumReport report;
    double            max_force = 0, max_free = 0, r2 = 0, f2 = 0;
    for (global_dof_index i = 0; i < n; ++i)
      {
        const double r = internal[i] - applied[i];
        max_force      = std::max({max_force, std::abs(internal[i]), std::abs(applied[i])});
        (component[i] == 0 ? report.applied_total.x : report.applied_total.y) += applied[i];
        f2 += applied[i] * applied[i];
        if (constraints.is_constrained(i))
          (component[i] == 0 ? report.reaction_total.x : report.reaction_total.y) += r;
        else
          {
            max_free = std::max(max_free, std::abs(r));
            r2 += r * r;
          }
      }
    report.relative_residual = max_force > 0 ? max_free / max_force : 0.0;
    report.residual_norm     = std::sqrt(r2);
    report.load_norm         = std::sqrt(f2);
    return report;
  }

  ElasticSolution ElasticitySolver::solve(const ElasticityProblem &problem) const
  {
    check_materials(problem);
    const global_dof_index            n = dof_handler_.n_dofs();
    dealii::AffineConstraints<double> constraints;
    make_constraints(
        dof_handler_, mapping_, problem, [this](VertexId v) { return node_dofs(v); }, constraints);

    dealii::DynamicSparsityPattern dsp(n);
    dealii::DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints, false);
    dealii::SparsityPattern pattern;
    pattern.copy_from(dsp);
    dealii::SparseMatrix<double> matrix(pattern);
    dealii::Vector<double>       rhs(n);

    dealii::hp::FEValues<2>                    hp_values(mapping_, fe_, quadrature_,
                                                         dealii::update_values | dealii::update_gradients |
                                                             dealii::update_JxW_values);
    dealii::hp::FEFaceValues<2>                hp_face(mapping_, fe_, face_quadrature_,
                                                       dealii::update_values | dealii::update_quadrature_points |
                                                           dealii::update_normal_vectors | dealii::update_JxW_values);
    const dealii::FEValuesExtractors::Vector   u(0);
    dealii::FullMatrix<double>                 cell_matrix;
    dealii::Vector<double>                     cell_rhs;
    std::vector<global_dof_index>              dofs;
    std::vector<dealii::SymmetricTensor<2, 2>> eps;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        hp_values.reinit(cell);
        const auto            &fv     = hp_values.get_present_fe_values();
        const unsigned         nd     = fv.dofs_per_cell;
        const ElasticMaterial &mat    = problem.materials.at(int(cell->material_id()));
        const double           lambda = mat.lame_lambda(), mu = mat.shear_modulus();
        cell_matrix.reinit(nd, nd);
        cell_rhs.reinit(nd);
        eps.resize(nd);
        const auto *sigma0 =
            problem.initial_stress.empty() ? nullptr : &problem.initial_stress[cell->active_cell_index()];
        const auto body = problem.body_forces.find(int(cell->material_id()));
        for (const unsigned q : fv.quadrature_point_indices())
          {
            if (body != problem.body_forces.end())
              for (unsigned i = 0; i < nd; ++i)
                cell_rhs(i) += (fv[u].value(i, q) * tensor1(body->second)) * fv.JxW(q);
            for (unsigned i = 0; i < nd; ++i)
              eps[i] = fv[u].symmetric_gradient(i, q);
            for (unsigned i = 0; i < nd; ++i)
              for (unsigned j = 0; j < nd; ++j)
                cell_matrix(i, j) +=
                    (lambda * dealii::trace(eps[i]) * dealii::trace(eps[j]) + 2 * mu * (eps[i] * eps[j])) *
                    fv.JxW(q);
            // step-18: the initial stress enters as the internal force −∫ ε(v) : σ0.
            if (sigma0)
              {
                const auto s0 = tensor((*sigma0)[q]);
                for (unsigned i = 0; i < nd; ++i)
                  cell_rhs(i) -= (eps[i] * s0) * fv.JxW(q);
              }
          }
        for (const unsigned f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            for (const BoundaryTraction &t : problem.tractions)
              if (cell->face(f)->boundary_id() == t.boundary)
                {
                  hp_face.reinit(cell, f);
                  const auto &ff = hp_face.get_present_fe_values();
                  for (const unsigned q : ff.quadrature_point_indices())
                    {
                      const Point          tq = t.traction(to_point(ff.quadrature_point(q)),
                                                           to_point(dealii::Point<2>(ff.normal_vector(q))));
                      dealii::Tensor<1, 2> tv;
                      tv[0] = tq.x, tv[1] = tq.y;
                      for (unsigned i = 0; i < nd; ++i)
                        cell_rhs(i) += (ff[u].value(i, q) * tv) * ff.JxW(q);
                    }
                }
        dofs.resize(nd);
        cell->get_dof_indices(dofs);
        constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix, rhs);
      }
    // Nodal forces: a one-dof "element" each, so constrained dofs drop them (they go
    // to the reactions) exactly as cell contributions do.
    for (std::size_t node = 0; node < problem.nodal_forces.size(); ++node)
      {
        const Point F = problem.nodal_forces[node];
        if (F.x == 0 && F.y == 0)
          continue;
        const auto d = node_dofs(VertexId(node));
        for (int c = 0; c < 2; ++c)
          {
            dealii::Vector<double>        local(1);
            std::vector<global_dof_index> index{d[c]};
            local(0) = c == 0 ? F.x : F.y;
            constraints.distribute_local_to_global(local, index, rhs);
          }
      }

    ElasticSolution out;
    out.displacement.reinit(n);
    dealii::SparseDirectUMFPACK direct;
    direct.initialize(matrix);
    direct.vmult(out.displacement, rhs);
    constraints.distribute(out.displacement);

    // Stresses at the quadrature points and the strain energy of the increment.
    dealii::hp::FEValues<2>                    hp_grad(mapping_, fe_, quadrature_,
                                                       dealii::update_gradients | dealii::update_JxW_values);
    std::vector<dealii::SymmetricTensor<2, 2>> strain;
    out.stress.resize(points_.size());
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        hp_grad.reinit(cell);
        const auto            &fv  = hp_grad.get_present_fe_values();
        const ElasticMaterial &mat = problem.materials.at(int(cell->material_id()));
        strain.resize(fv.n_quadrature_points);
        fv[u].get_function_symmetric_gradients(out.displacement, strain);
        auto &s = out.stress[cell->active_cell_index()];
        s.resize(fv.n_quadrature_points);
        for (const unsigned q : fv.quadrature_point_indices())
          {
            const Stress ds = mat.stress(voigt(strain[q]));
            out.strain_energy +=
                0.5 * (ds[0] * strain[q][0][0] + ds[1] * strain[q][1][1] + 2 * ds[2] * strain[q][0][1]) *
                fv.JxW(q);
            s[q] = ds;
            if (!problem.initial_stress.empty())
              for (int k = 0; k < 3; ++k)
                s[q][k] += problem.initial_stress[cell->active_cell_index()][q][k];
          }
      }
    const EquilibriumReport eq = equilibrium(problem, out.stress);
    out.reaction_total         = eq.reaction_total;
    out.applied_total          = eq.applied_total;
    out.relative_residual      = eq.relative_residual;
    return out;
  }

  std::vector<double> ElasticitySolver::vertex_displacements(const dealii::Vector<double> &displacement) const
  {
    const auto         &tria = dof_handler_.get_triangulation();
    std::vector<double> out(2 * tria.n_vertices(), 0.0);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      for (const unsigned v : cell->vertex_indices())
        for (unsigned c = 0; c < 2; ++c)
          out[2 * cell->vertex_index(v) + c] =
              displacement[cell->vertex_dof_index(v, c, cell->active_fe_index())];
    return out;
  }

  Point ElasticitySolver::node_displacement(const dealii::Vector<double> &displacement, VertexId node) const
  {
    const auto d = node_dofs(node);
    return {displacement[d[0]], displacement[d[1]]};
  }

  double ElasticitySolver::energy_error(const ElasticityProblem                &problem,
                                        const std::vector<std::vector<Stress>> &stress,
                                        const std::function<Stress(Point)>     &exact) const
  {
    check_materials(problem);
    double e2 = 0;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        const std::size_t      c   = cell->active_cell_index();
        const ElasticMaterial &mat = problem.materials.at(int(cell->material_id()));
        for (std::size_t q = 0; q < points_[c].size(); ++q)
          {
            const Stress ex = exact(points_[c][q]);
            e2 += mat.energy_product(
                      {{stress[c][q][0] - ex[0], stress[c][q][1] - ex[1], stress[c][q][2] - ex[2]}}) *
                  weights_[c][q];
          }
      }
    return std::sqrt(e2);
  }

  std::vector<std::vector<Stress>> initial_stress_from(const ElasticitySolver             &solver,
                                                       const std::function<Stress(Point)> &sigma0)
  {
    std::vector<std::vector<Stress>> out(solver.quadrature_points().size());
    for (std::size_t c = 0; c < out.size(); ++c)
      for (const Point &p : solver.quadrature_points()[c])
        out[c].push_back(sigma0(p));
    return out;
  }
} // namespace afd
