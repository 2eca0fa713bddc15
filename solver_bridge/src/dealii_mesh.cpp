// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file dealii_mesh.cpp
/// afd::Mesh → dealii::Triangulation<2>, the nodal P1/Q1 space, a Poisson solve, error
/// norms and the Kelly wrapper (see dealii_mesh.h). With elasticity.cpp and
/// distributed.cpp one of the few translation units of the bridge that include
/// deal.II (they are slow to compile, so deal.II stays out of the other sources).

#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/solver_bridge/dealii_mesh.h>

#include "nodal_assembly.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/precondition.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

namespace afd
{
  namespace
  {
    Point to_point(const dealii::Point<2> &p)
    {
      return {p[0], p[1]};
    }

  } // namespace

  void to_dealii(const Mesh &mesh, dealii::Triangulation<2> &tria, const DealiiMeshOptions &options)
  {
    const std::size_t nt = mesh.n_triangles(), nq = mesh.n_quads();
    if (nt + nq == 0)
      throw InputError("to_dealii: the mesh has no cell");
    std::vector<dealii::Point<2>> vertices(mesh.points.size());
    for (std::size_t v = 0; v < mesh.points.size(); ++v)
      vertices[v] = dealii::Point<2>(mesh.points[v].x, mesh.points[v].y);

    auto material = [&](const std::vector<int> &region, std::size_t i, Point where) {
      const int r = region.empty() ? 0 : region[i];
      if (r < 0)
        {
          Location loc;
          loc.where = where;
          throw InputError("to_dealii: region id " + std::to_string(r) +
                               " cannot be a deal.II material id (must be ≥ 0)",
                           loc);
        }
      return dealii::types::material_id(r);
    };

    std::vector<dealii::CellData<2>> cells;
    cells.reserve(nt + nq);
    for (std::size_t t = 0; t < nt; ++t)
      {
        dealii::CellData<2> cell(3);
        for (unsigned k = 0; k < 3; ++k)
          cell.vertices[k] = mesh.triangles[3 * t + k];
        cell.material_id = material(mesh.triangle_region, t, mesh.points[cell.vertices[0]]);
        cells.push_back(cell);
      }
    for (std::size_t q = 0; q < nq; ++q)
      {
        // Counter-clockwise (a,b,c,d) → deal.II's lexicographic (a,b,d,c).
        dealii::CellData<2> cell(4);
        const VertexId     *v = &mesh.quads[4 * q];
        cell.vertices[0]      = v[0];
        cell.vertices[1]      = v[1];
        cell.vertices[2]      = v[3];
        cell.vertices[3]      = v[2];
        cell.material_id      = material(mesh.quad_region, q, mesh.points[v[0]]);
        cells.push_back(cell);
      }
    // 2D quads need consistently oriented lines in deal.II; the reordering only
    // rotates each cell's vertex list, so orientations and cell order are kept.
    if (nt == 0)
      dealii::GridTools::consistently_order_cells(cells);

    tria.clear();
    tria.create_triangulation(vertices, cells, dealii::SubCellData());
    check_cell_orientation(tria);

    std::unordered_map<std::uint64_t, int> edge_marker;
    edge_marker.reserve(2 * mesh.boundary_edges.size());
    for (const BoundaryEdge &e : mesh.boundary_edges)
      edge_marker[edge_key(e.a, e.b)] = e.marker;
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned f : cell->face_indices())
        {
          const auto face = cell->face(f);
          if (!face->at_boundary())
            continue;
          const auto it     = edge_marker.find(edge_key(face->vertex_index(0), face->vertex_index(1)));
          const int  marker = it == edge_marker.end() ? 0 : it->second;
          if (marker < 0)
            {
              Location loc;
              loc.where = to_point(face->center());
              throw InputError("to_dealii: boundary marker " + std::to_string(marker) +
                                   " cannot be a deal.II boundary id (must be ≥ 0)",
                               loc);
            }
          face->set_boundary_id(dealii::types::boundary_id(marker));
          const auto m = options.marker_manifold.find(marker);
          if (m != options.marker_manifold.end())
            face->set_manifold_id(m->second);
        }
    if (options.curve_manifolds && !mesh.vertex_curve.empty())
      {
        auto is_input = [&](unsigned v) {
          return v < mesh.vertex_flags.size() && (mesh.vertex_flags[v] & vertex_input) != 0;
        };
        for (const auto &cell : tria.active_cell_iterators())
          for (const unsigned f : cell->face_indices())
            {
              const auto     face = cell->face(f);
              const unsigned a = face->vertex_index(0), b = face->vertex_index(1);
              // Only edges on input segments: two vertices of one curve may also be
              // joined by a chord through the domain.
              if (edge_marker.count(edge_key(a, b)) == 0)
                continue;
              const Index ca = mesh.vertex_curve[a], cb = mesh.vertex_curve[b];
              Index       curve = invalid_index;
              if (ca != invalid_index && ca == cb && !(is_input(a) && is_input(b)))
                curve = ca;
              else if (ca != invalid_index && cb != ca && is_input(b) && !is_input(a))
                curve = ca; // b ends curve ca (and is recorded on the next curve)
              else if (cb != invalid_index && ca != cb && is_input(a) && !is_input(b))
                curve = cb;
              if (curve != invalid_index)
                face->set_manifold_id(dealii::types::manifold_id(options.first_curve_manifold + curve));
            }
      }
  }

  namespace
  {
    /// A curve of the geometry as a deal.II manifold: the weighted mean of the
    /// points, projected onto the curve. For the short faces of a mesh the mean lies
    /// close to the curve and its projection is the point a chart would give.
    class CurveManifold : public dealii::Manifold<2>
    {
    public:
      explicit CurveManifold(Curve curve)
          : curve_(std::move(curve))
      {
      }
      std::unique_ptr<dealii::Manifold<2>> clone() const override
      {
        return std::make_unique<CurveManifold>(curve_);
      }
      dealii::Point<2> get_new_point(const dealii::ArrayView<const dealii::Point<2>> &points,
                                     const dealii::ArrayView<const double>           &weights) const override
      {
        dealii::Point<2> mean;
        for (unsigned i = 0; i < points.size(); ++i)
          mean += weights[i] * points[i];
        const Point on = curve_.point_at(curve_.project({mean[0], mean[1]}));
        return {on.x, on.y};
      }

    private:
      Curve curve_;
    };
  } // namespace

  void attach_curve_manifolds(const Domain &domain, dealii::Triangulation<2> &tria,
                              dealii::types::manifold_id first_curve_manifold)
  {
    for (std::size_t c = 0; c < domain.curves.size(); ++c)
      {
        const Curve &curve = domain.curves[c];
        const auto   id    = dealii::types::manifold_id(first_curve_manifold + c);
        if (curve.kind() == Curve::Kind::arc)
          tria.set_manifold(
              id, dealii::SphericalManifold<2>(dealii::Point<2>(curve.centre().x, curve.centre().y)));
        else
          tria.set_manifold(id, CurveManifold(curve));
      }
  }

  void check_cell_orientation(const dealii::Triangulation<2> &tria)
  {
    for (const auto &cell : tria.active_cell_iterators())
      {
        bool ok = true;
        if (cell->n_vertices() == 3)
          ok = orient2d(to_point(cell->vertex(0)), to_point(cell->vertex(1)), to_point(cell->vertex(2))) > 0;
        else
          {
            // The Jacobian of the bilinear map at a corner is the orientation of the
            // corner's two neighbours around it (counter-clockwise order p0 p1 p3 p2).
            const Point q[4] = {to_point(cell->vertex(0)), to_point(cell->vertex(1)),
                                to_point(cell->vertex(3)), to_point(cell->vertex(2))};
            for (int k = 0; k < 4; ++k)
              ok = ok && orient2d(q[(k + 3) % 4], q[k], q[(k + 1) % 4]) > 0;
          }
        ok = ok && cell->measure() > 0.0;
        if (!ok)
          {
            Location loc;
            loc.where = to_point(cell->center());
            throw InputError("deal.II cell " + std::to_string(cell->active_cell_index()) +
                                 (cell->n_vertices() == 3 ? " (triangle)" : " (quadrilateral)") +
                                 " is inverted or not convex: its Jacobian is not positive at every vertex",
                             loc);
          }
      }
  }

  NodalSpace::NodalSpace(const dealii::Triangulation<2> &tria, unsigned quadrature_points_1d)
      : dof_handler_(tria)
  {
    for (const auto &cell : tria.active_cell_iterators())
      (cell->reference_cell() == dealii::ReferenceCells::Triangle ? has_triangles_ : has_quads_) = true;
    internal::setup_nodal_space(has_triangles_, has_quads_, quadrature_points_1d, fe_, mapping_, quadrature_,
                                dof_handler_);
    for (unsigned i = 0; i < fe_.size(); ++i) // one face rule per element (Kelly's)
      face_quadrature_.push_back(dealii::QGauss<1>(quadrature_points_1d));
    dealii::DoFTools::make_hanging_node_constraints(dof_handler_, hanging_);
    hanging_.close();

    vertex_dof_.assign(tria.n_vertices(), dealii::numbers::invalid_dof_index);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      for (const unsigned v : cell->vertex_indices())
        vertex_dof_[cell->vertex_index(v)] = cell->vertex_dof_index(v, 0, cell->active_fe_index());
  }

  std::vector<double> NodalSpace::to_nodal(const dealii::Vector<double> &solution) const
  {
    std::vector<double> nodal(vertex_dof_.size(), 0.0);
    for (std::size_t v = 0; v < vertex_dof_.size(); ++v)
      if (vertex_dof_[v] != dealii::numbers::invalid_dof_index)
        nodal[v] = solution[vertex_dof_[v]];
    return nodal;
  }

  dealii::Vector<double> NodalSpace::from_nodal(const std::vector<double> &nodal) const
  {
    if (nodal.size() != vertex_dof_.size())
      throw InputError("NodalSpace::from_nodal: " + std::to_string(nodal.size()) + " values for " +
                       std::to_string(vertex_dof_.size()) + " vertices");
    dealii::Vector<double> solution(dof_handler_.n_dofs());
    for (std::size_t v = 0; v < vertex_dof_.size(); ++v)
      if (vertex_dof_[v] != dealii::numbers::invalid_dof_index)
        solution[vertex_dof_[v]] = nodal[v];
    return solution;
  }

  dealii::Vector<double> solve_poisson(const NodalSpace &space, const dealii::Function<2> &f,
                                       const dealii::Function<2>                  &g,
                                       const std::set<dealii::types::boundary_id> &dirichlet_ids)
  {
    const auto &dof_handler = space.dof_handler();
    // Built afresh: a closed AffineConstraints (the space's) takes no new lines.
    dealii::AffineConstraints<double> constraints;
    internal::make_poisson_constraints(space, g, dirichlet_ids, constraints);

    dealii::DynamicSparsityPattern dsp(dof_handler.n_dofs());
    dealii::DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
    dealii::SparsityPattern pattern;
    pattern.copy_from(dsp);
    dealii::SparseMatrix<double> matrix(pattern);
    dealii::Vector<double>       rhs(dof_handler.n_dofs()), solution(dof_handler.n_dofs());
    internal::assemble_poisson(space, f, constraints, matrix, rhs);

#ifdef DEAL_II_WITH_UMFPACK
    dealii::SparseDirectUMFPACK direct;
    direct.initialize(matrix);
    direct.vmult(solution, rhs);
#else
    dealii::SolverControl                    control(10 * dof_handler.n_dofs() + 100, 1e-12 * rhs.l2_norm());
    dealii::SolverCG<dealii::Vector<double>> cg(control);
    dealii::PreconditionSSOR<dealii::SparseMatrix<double>> ssor;
    ssor.initialize(matrix, 1.2);
    cg.solve(matrix, solution, rhs, ssor);
#endif
    constraints.distribute(solution);
    return solution;
  }

  ErrorNorms compute_errors(const NodalSpace &space, const dealii::Vector<double> &solution,
                            const dealii::Function<2> &exact, unsigned quadrature_points_1d)
  {
    const auto sums = internal::squared_errors(space, solution, exact, quadrature_points_1d);
    return {std::sqrt(sums[0]), std::sqrt(sums[1])};
  }

  std::vector<double> kelly_cell_error(const NodalSpace &space, const dealii::Vector<double> &solution)
  {
    if (space.has_triangles() && space.has_quads())
      throw InputError("kelly_cell_error: deal.II 9.4's KellyErrorEstimator takes one mapping, which "
                       "cannot map both triangles and quadrilaterals; use zienkiewicz_zhu_estimate "
                       "on mixed meshes");
    const auto           &tria = space.dof_handler().get_triangulation();
    dealii::Vector<float> error(tria.n_active_cells());
    dealii::KellyErrorEstimator<2>::estimate(space.mapping()[0], space.dof_handler(), space.face_quadrature(),
                                             {}, solution, error);
    return std::vector<double>(error.begin(), error.end());
  }
} // namespace afd
