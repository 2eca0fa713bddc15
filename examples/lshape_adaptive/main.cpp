// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file main.cpp
/// Poisson's equation on the L-shaped domain Ω = (−1,1)² \ [0,1)×(−1,0] with the exact
/// singular solution u = r^{2/3} sin(2θ/3): adaptive REMESHING with afdmesh against
/// deal.II's own adaptive refinement.
///
/// The story. −Δu = 0 in Ω, u = r^{2/3} sin(2θ/3) on ∂Ω. The gradient of u is infinite
/// at the re-entrant corner, so uniform meshes converge slowly: the H1 error falls
/// like n_dofs^{-1/3} instead of the n_dofs^{-1/2} linear elements achieve on smooth
/// solutions. Adaptivity restores the optimal rate by grading the mesh towards the
/// corner. The program is the class LShapeAdaptive; its run() runs each method asked
/// for, then writes the results. The methods:
///
/// - `remesh_tri`: afd::AdaptiveLoop (run_remesh()). Each cycle solves on a fresh
///   triangle mesh (afdmesh's advancing front / Delaunay mesher), estimates the error
///   with the Zienkiewicz–Zhu recovery estimator, turns the per-cell errors into new
///   element sizes at the cell centroids (equidistribution, Li & Bettess), and remeshes
///   the whole domain from those density points. Boundary values are rebuilt from the
///   geometry's markers on every mesh; the previous solution is transferred.
/// - `remesh_quad`: the same loop on the mesher's all-quad meshes (§5: triangles
///   merged into quads by a matching, then every cell split through its midpoints).
/// - `remesh_quad_split`: all-quad meshes made by splitting each triangle into three
///   quads (afd::split_into_quads), for comparison.
/// - deal.II's own refinement on quads with hanging nodes (run_dealii_refine()),
///   Kelly's estimator and one of GridRefinement's markings (refine_grid()):
///   `dealii_fixed_number` (refine_and_coarsen_fixed_number 0.3/0.03, step-6's),
///   `dealii_fixed_fraction_0.3` and `dealii_fixed_fraction_0.6`
///   (refine_and_coarsen_fixed_fraction 0.3/0.03 and 0.6/0.03), `dealii_optimize`
///   (refine_and_coarsen_optimize). `dealii_refine` is the older name of
///   `dealii_fixed_fraction_0.6` on Q1, kept for readers of earlier tables.
/// - `uniform`: afdmesh's triangle meshes of uniform size, h/√2 per cycle
///   (run_uniform()), P1.
///
/// `--degrees 1,2` (default both) runs the remeshing and deal.II methods with linear
/// elements (P1 triangles, Q1 quads: the bridge's NodalSpace) and quadratic ones (P2,
/// Q2: QuadraticSolution). Quadratic remeshing sizes from Kelly's estimator (the
/// loop's own recovery works on vertex values) with the size rule's order p = 2.
///
/// Output (in --out DIR): convergence.csv with the columns
/// `method,cycle,n_cells,n_dofs,h1_error,l2_error,estimate,seconds,element`
/// (element P1, P2, Q1 or Q2), comparison.csv (at H1 errors from 3e-2 down to
/// 3e-5, the DoFs each method needs against the best deal.II marking on quads of the
/// same degree: log(n_dofs) interpolated linearly in log(H1 error)), summary.txt
/// (fitted rates and the comparison), convergence.svg (log–log H1 error against
/// n_dofs, degree 2 dashed), and mesh_<method>.svg, the mesh of a cycle with about
/// 3000 cells (mesh_<method>_deg2.svg for degree 2). The adaptive methods should fit
/// slopes near the optimal −1/2 (degree 1) and −1 (degree 2), uniform meshes near
/// −1/3; the README lists the figures.
///
/// `--estimator zz|kelly|exact` picks the per-cell error the remeshing loops size
/// from: the loop's Zienkiewicz–Zhu estimate (default), deal.II's Kelly estimator, or
/// the true error of each cell. The last is a diagnostic: it shows what the size rule
/// does with a perfect estimator (on triangles, the same as with the other two).
///
/// `--benchmark-transfer` times the transfer of a field to scattered points:
/// afd::FieldEvaluator against deal.II's RemotePointEvaluation + VectorTools::point_values.
///
/// Exit status: 0 on success, 2 for bad arguments, 1 when the library reports an
/// error (afd::Error), 4 for any other exception.

#include <afd/core/errors.h>
#include <afd/core/timer.h>
#include <afd/error_estimators/recovery_estimator.h>
#include <afd/problems/l_shape_solution.h>
#include <afd/quads/quads.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/field_transfer.h>

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi_remote_point_evaluation.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_refinement.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/precondition.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools_boundary.h>
#include <deal.II/numerics/vector_tools_evaluate.h>
#include <deal.II/numerics/vector_tools_integrate_difference.h>

#include "rules.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  /// Process CPU time (all threads): the benchmark's measure, robust to other load on
  /// the machine.
  double cpu_seconds()
  {
    return double(std::clock()) / CLOCKS_PER_SEC;
  }

  // The exact solution u = r^{2/3} sin(2θ/3) and the L-shape with one boundary marker
  // per side (1..6): afd::LShapeSolution and afd::l_shape_domain() (l_shape_solution.h).
  const std::set<dealii::types::boundary_id> all_sides = {0, 1, 2, 3, 4, 5, 6};

  /// The methods, in the order they run. `dealii_refine` is the historical name of
  /// `dealii_fixed_fraction_0.6` on Q1 (the same rows under both names).
  const std::vector<std::string> all_methods = {"remesh_tri",
                                                "remesh_quad",
                                                "remesh_quad_split",
                                                "dealii_refine",
                                                "dealii_fixed_number",
                                                "dealii_fixed_fraction_0.3",
                                                "dealii_fixed_fraction_0.6",
                                                "dealii_optimize",
                                                "uniform"};

  /// How deal.II's own refinement marks cells (GridRefinement, deal.II 9.4).
  enum class Marking
  {
    fixed_number_03,   ///< refine_and_coarsen_fixed_number(0.3, 0.03): step-6's
    fixed_fraction_03, ///< refine_and_coarsen_fixed_fraction(0.3, 0.03)
    fixed_fraction_06, ///< refine_and_coarsen_fixed_fraction(0.6, 0.03)
    optimize           ///< refine_and_coarsen_optimize (Richter's N^{order/d} η)
  };

  /// The deal.II methods and their marking.
  const std::vector<std::pair<std::string, Marking>> dealii_methods = {
      {"dealii_fixed_number", Marking::fixed_number_03},
      {"dealii_fixed_fraction_0.3", Marking::fixed_fraction_03},
      {"dealii_fixed_fraction_0.6", Marking::fixed_fraction_06},
      {"dealii_optimize", Marking::optimize}};

  /// The parameters of a run (the command line sets them).
  struct Settings
  {
    std::string out_dir   = "lshape_out";
    std::size_t max_cells = 60000;
    /// Comma-separated names of all_methods.
    std::string methods = "remesh_tri,remesh_quad,remesh_quad_split,dealii_refine,dealii_fixed_number,"
                          "dealii_fixed_fraction_0.3,dealii_fixed_fraction_0.6,dealii_optimize,uniform";
    /// Polynomial degrees of the remeshing and deal.II methods (`uniform` is P1 only):
    /// 1 gives P1 triangles and Q1 quads, 2 gives P2 and Q2.
    std::vector<unsigned> degrees = {1, 2};
    // The remeshing loops' size rule.
    double   growth     = 1.8;
    unsigned n_nearest  = 4;
    double   max_refine = 4.0;
    /// Per-cell error the sizes come from: "zz" (the loop's Zienkiewicz–Zhu
    /// recovery), "kelly" (deal.II's KellyErrorEstimator, triangle or quad meshes) or
    /// "exact" (the true H1 error of each cell: a diagnostic of the size rule alone).
    /// The loop's recovery works on vertex values, so degree 2 sizes from Kelly with
    /// "zz" too.
    std::string estimator = "zz";

    bool wanted(const std::string &method) const
    {
      return ("," + methods + ",").find("," + method + ",") != std::string::npos;
    }
  };

  struct Row
  {
    std::string method;
    /// P1, P2 (triangles), Q1, Q2 (quads).
    std::string element;
    unsigned    cycle   = 0;
    std::size_t n_cells = 0, n_dofs = 0;
    double      h1 = 0, l2 = 0, estimate = 0, seconds = 0;
  };

  /// The mesh as an SVG picture (cells outlined, triangles and quads alike). Not
  /// afd::write_svg: that draws an afd::Mesh, and dealii_refine's meshes are deal.II
  /// triangulations with hanging nodes.
  void write_mesh_svg(const dealii::Triangulation<2> &tria, const std::string &path, const std::string &title)
  {
    const double  size = 800, margin = 20, scale = (size - 2 * margin) / 2.0;
    std::ofstream out(path);
    out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size << "\" height=\"" << size + 30
        << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"" << margin
        << "\" y=\"20\" font-family=\"sans-serif\" font-size=\"16\">" << title << "</text>\n"
        << "<g transform=\"translate(0,30)\" fill=\"#dde8f4\" stroke=\"#1f3b5a\" stroke-width=\"0.4\">\n";
    out << std::fixed << std::setprecision(2);
    for (const auto &cell : tria.active_cell_iterators())
      {
        // deal.II's quad vertices are lexicographic: draw them in the order 0 1 3 2.
        const std::vector<unsigned> order =
            cell->n_vertices() == 3 ? std::vector<unsigned>{0, 1, 2} : std::vector<unsigned>{0, 1, 3, 2};
        out << "<polygon points=\"";
        for (const unsigned v : order)
          out << margin + (cell->vertex(v)[0] + 1) * scale << ',' << margin + (1 - cell->vertex(v)[1]) * scale
              << ' ';
        out << "\"/>\n";
      }
    out << "</g>\n</svg>\n";
  }

  /// Writes the picture of the cycle whose mesh is closest to 3000 cells (each
  /// offer closer than the ones before overwrites the file).
  class MeshPicture
  {
  public:
    MeshPicture(const std::string &out_dir, const std::string &method)
        : path_(out_dir + "/mesh_" + method + ".svg")
        , method_(method)
    {
    }
    void offer(const dealii::Triangulation<2> &tria, unsigned cycle)
    {
      const double n_cells = double(tria.n_active_cells());
      if (std::abs(n_cells - 3000) < std::abs(picture_cells_ - 3000))
        {
          picture_cells_ = n_cells;
          write_mesh_svg(tria, path_,
                         method_ + ", cycle " + std::to_string(cycle) + ", " +
                             std::to_string(tria.n_active_cells()) + " cells");
        }
    }

  private:
    std::string path_, method_;
    double      picture_cells_ = 0;
  };

  /// The P1/Q1 solution of the Poisson problem on a triangulation, u = the exact
  /// solution on every side.
  struct PoissonSolution
  {
    PoissonSolution(const dealii::Triangulation<2> &tria, const afd::LShapeSolution &exact)
        : space(tria)
        , u(afd::solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, all_sides))
    {
    }
    const afd::NodalSpace        space;
    const dealii::Vector<double> u;
  };

  /// Least-squares slope of log(h1) against log(n_dofs) over the last `n` rows.
  double fitted_slope(const std::vector<Row> &rows, std::size_t n)
  {
    n         = std::min(n, rows.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = rows.size() - n; i < rows.size(); ++i)
      {
        const double x = std::log(double(rows[i].n_dofs)), y = std::log(rows[i].h1);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
      }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
  }

  /// n_dofs a method needs for H1 error e (log–log interpolation; NaN outside its range).
  double dofs_at_error(const std::vector<Row> &rows, double e)
  {
    for (std::size_t i = 1; i < rows.size(); ++i)
      {
        const double e0 = rows[i - 1].h1, e1 = rows[i].h1;
        if ((e0 - e) * (e1 - e) <= 0 && e0 != e1)
          {
            const double s = (std::log(e) - std::log(e0)) / (std::log(e1) - std::log(e0));
            return std::exp(std::log(double(rows[i - 1].n_dofs)) +
                            s * (std::log(double(rows[i].n_dofs)) - std::log(double(rows[i - 1].n_dofs))));
          }
      }
    return std::nan("");
  }

  /// The true |u − u_h|_{H1(K)} of every active cell (a diagnostic, not an estimate).
  std::vector<double> exact_cell_errors(const afd::NodalSpace &space, const dealii::Vector<double> &u,
                                        const dealii::Function<2> &exact)
  {
    dealii::hp::QCollection<2> quadrature;
    if (space.has_triangles())
      quadrature.push_back(dealii::QGaussSimplex<2>(4));
    if (space.has_quads())
      quadrature.push_back(dealii::QGauss<2>(4));
    dealii::hp::FEValues<2>           hp_values(space.mapping(), space.fe(), quadrature,
                                                dealii::update_gradients | dealii::update_quadrature_points |
                                                    dealii::update_JxW_values);
    std::vector<double>               error(space.dof_handler().get_triangulation().n_active_cells());
    std::vector<dealii::Tensor<1, 2>> gradients;
    for (const auto &cell : space.dof_handler().active_cell_iterators())
      {
        hp_values.reinit(cell);
        const auto &fv = hp_values.get_present_fe_values();
        gradients.resize(fv.n_quadrature_points);
        fv.get_function_gradients(u, gradients);
        double sum = 0;
        for (const unsigned q : fv.quadrature_point_indices())
          sum += (exact.gradient(fv.quadrature_point(q)) - gradients[q]).norm_square() * fv.JxW(q);
        error[cell->active_cell_index()] = std::sqrt(sum);
      }
    return error;
  }

  /// The P2/Q2 solution of the same problem (NodalSpace is P1/Q1 only): FE_SimplexP(2)
  /// on triangles, FE_Q(2) on quads, straight-sided mappings (the domain is a
  /// polygon), hanging nodes constrained for deal.II's refined meshes. deal.II's
  /// step-6 in a few lines: set up, assemble, solve.
  class QuadraticSolution
  {
  public:
    QuadraticSolution(const dealii::Triangulation<2> &tria, const dealii::Function<2> &exact);
    std::size_t n_dofs() const { return dof_handler_.n_dofs(); }
    /// |u − u_h|_{H1} and ‖u − u_h‖_{L2}; with cell_h1, |u − u_h|_{H1(K)} per cell.
    afd::ErrorNorms errors(const dealii::Function<2> &exact, std::vector<double> *cell_h1 = nullptr) const;
    /// deal.II's KellyErrorEstimator, one value per active cell.
    std::vector<double> kelly() const;
    /// u_h at every triangulation vertex (what the remeshing loop transfers).
    std::vector<double> vertex_values() const;

  private:
    /// Degrees of freedom, hanging-node and Dirichlet constraints (u = exact on every side).
    void setup_system(const dealii::Function<2> &exact);
    /// The Laplace matrix (f = 0) with the constraints eliminated, solved directly.
    void assemble_and_solve();

    const bool                                      triangles_;
    const std::unique_ptr<dealii::FiniteElement<2>> fe_;
    const std::unique_ptr<dealii::Mapping<2>>       mapping_;
    const std::unique_ptr<dealii::Quadrature<2>>    quadrature_;
    dealii::DoFHandler<2>                           dof_handler_;
    dealii::AffineConstraints<double>               constraints_;
    dealii::Vector<double>                          u_;
  };

  QuadraticSolution::QuadraticSolution(const dealii::Triangulation<2> &tria, const dealii::Function<2> &exact)
      : triangles_(tria.begin_active()->n_vertices() == 3)
      , fe_(triangles_ ? std::unique_ptr<dealii::FiniteElement<2>>(new dealii::FE_SimplexP<2>(2))
                       : std::unique_ptr<dealii::FiniteElement<2>>(new dealii::FE_Q<2>(2)))
      , mapping_(triangles_ ? std::unique_ptr<dealii::Mapping<2>>(
                                  new dealii::MappingFE<2>(dealii::FE_SimplexP<2>(1)))
                            : std::unique_ptr<dealii::Mapping<2>>(new dealii::MappingQ<2>(1)))
      // Four points per direction: exact for the degree-2 stiffness, and the error
      // integrals of the singular solution use the same rule.
      , quadrature_(triangles_ ? std::unique_ptr<dealii::Quadrature<2>>(new dealii::QGaussSimplex<2>(4))
                               : std::unique_ptr<dealii::Quadrature<2>>(new dealii::QGauss<2>(4)))
      , dof_handler_(tria)
  {
    setup_system(exact);
    assemble_and_solve();
  }

  void QuadraticSolution::setup_system(const dealii::Function<2> &exact)
  {
    dof_handler_.distribute_dofs(*fe_);
    dealii::DoFTools::make_hanging_node_constraints(dof_handler_, constraints_);
    for (const auto id : all_sides)
      dealii::VectorTools::interpolate_boundary_values(*mapping_, dof_handler_, id, exact, constraints_);
    constraints_.close();
  }

  void QuadraticSolution::assemble_and_solve()
  {
    dealii::DynamicSparsityPattern dsp(dof_handler_.n_dofs());
    dealii::DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
    dealii::SparsityPattern pattern;
    pattern.copy_from(dsp);
    dealii::SparseMatrix<double>                 matrix(pattern);
    dealii::Vector<double>                       rhs(dof_handler_.n_dofs());
    dealii::FEValues<2>                          fe_values(*mapping_, *fe_, *quadrature_,
                                                           dealii::update_gradients | dealii::update_JxW_values);
    const unsigned                               n = fe_->n_dofs_per_cell();
    dealii::FullMatrix<double>                   cell_matrix(n, n);
    dealii::Vector<double>                       cell_rhs(n);
    std::vector<dealii::types::global_dof_index> dofs(n);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        fe_values.reinit(cell);
        cell_matrix = 0;
        cell_rhs    = 0;
        for (const unsigned q : fe_values.quadrature_point_indices())
          for (unsigned i = 0; i < n; ++i)
            for (unsigned j = 0; j < n; ++j)
              cell_matrix(i, j) += fe_values.shape_grad(i, q) * fe_values.shape_grad(j, q) * fe_values.JxW(q);
        cell->get_dof_indices(dofs);
        constraints_.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix, rhs);
      }
    u_.reinit(dof_handler_.n_dofs());
#ifdef DEAL_II_WITH_UMFPACK
    dealii::SparseDirectUMFPACK direct;
    direct.initialize(matrix);
    direct.vmult(u_, rhs);
#else
    dealii::SolverControl                    control(10 * dof_handler_.n_dofs() + 100, 1e-12 * rhs.l2_norm());
    dealii::SolverCG<dealii::Vector<double>> cg(control);
    dealii::PreconditionSSOR<dealii::SparseMatrix<double>> ssor;
    ssor.initialize(matrix, 1.2);
    cg.solve(matrix, u_, rhs, ssor);
#endif
    constraints_.distribute(u_);
  }

  afd::ErrorNorms QuadraticSolution::errors(const dealii::Function<2> &exact,
                                            std::vector<double>       *cell_h1) const
  {
    const auto           &tria = dof_handler_.get_triangulation();
    dealii::Vector<float> cells(tria.n_active_cells());
    afd::ErrorNorms       norms;
    dealii::VectorTools::integrate_difference(*mapping_, dof_handler_, u_, exact, cells, *quadrature_,
                                              dealii::VectorTools::L2_norm);
    norms.l2 = dealii::VectorTools::compute_global_error(tria, cells, dealii::VectorTools::L2_norm);
    dealii::VectorTools::integrate_difference(*mapping_, dof_handler_, u_, exact, cells, *quadrature_,
                                              dealii::VectorTools::H1_seminorm);
    norms.h1 = dealii::VectorTools::compute_global_error(tria, cells, dealii::VectorTools::H1_seminorm);
    if (cell_h1)
      cell_h1->assign(cells.begin(), cells.end());
    return norms;
  }

  std::vector<double> QuadraticSolution::kelly() const
  {
    dealii::Vector<float> error(dof_handler_.get_triangulation().n_active_cells());
    dealii::KellyErrorEstimator<2>::estimate(*mapping_, dof_handler_, dealii::QGauss<1>(3), {}, u_, error);
    return std::vector<double>(error.begin(), error.end());
  }

  std::vector<double> QuadraticSolution::vertex_values() const
  {
    std::vector<double> nodal(dof_handler_.get_triangulation().n_vertices(), 0.0);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      for (const unsigned v : cell->vertex_indices())
        nodal[cell->vertex_index(v)] = u_[cell->vertex_dof_index(v, 0)];
    return nodal;
  }

  /// The solution of either degree, and what the methods read off it: the degree-1
  /// path is the bridge's NodalSpace (PoissonSolution), the degree-2 path
  /// QuadraticSolution.
  class Solution
  {
  public:
    Solution(const dealii::Triangulation<2> &tria, unsigned degree, const afd::LShapeSolution &exact)
        : exact_(exact)
    {
      if (degree == 1)
        linear_.emplace(tria, exact);
      else
        quadratic_.emplace(tria, exact);
    }
    std::size_t     n_dofs() const { return linear_ ? linear_->space.n_dofs() : quadratic_->n_dofs(); }
    afd::ErrorNorms errors() const
    {
      return linear_ ? afd::compute_errors(linear_->space, linear_->u, exact_) : quadratic_->errors(exact_);
    }
    std::vector<double> kelly() const
    {
      return linear_ ? afd::kelly_cell_error(linear_->space, linear_->u) : quadratic_->kelly();
    }
    /// The true |u − u_h|_{H1(K)} of every active cell.
    std::vector<double> exact_cell_errors() const
    {
      if (linear_)
        return ::exact_cell_errors(linear_->space, linear_->u, exact_);
      std::vector<double> cells;
      quadratic_->errors(exact_, &cells);
      return cells;
    }
    /// u_h at every triangulation vertex.
    std::vector<double> nodal() const
    {
      return linear_ ? linear_->space.to_nodal(linear_->u) : quadratic_->vertex_values();
    }

  private:
    const afd::LShapeSolution       &exact_;
    std::optional<PoissonSolution>   linear_;
    std::optional<QuadraticSolution> quadratic_;
  };

  /// P1/P2 on triangles, Q1/Q2 on quads.
  std::string element_name(const dealii::Triangulation<2> &tria, unsigned degree)
  {
    return (tria.begin_active()->n_vertices() == 3 ? "P" : "Q") + std::to_string(degree);
  }

  /// How the remeshing loop makes its cells.
  enum class Cells
  {
    triangles,    ///< the mesher's triangles
    mesher_quads, ///< the mesher's all-quad meshes (§5: merged pairs, then every cell split)
    split_quads   ///< the mesher's triangles, each split into three quads
  };

  /// The L-shape as three unit squares for deal.II.
  void coarse_l_shape(dealii::Triangulation<2> &tria)
  {
    const std::vector<dealii::Point<2>> v = {{-1, -1}, {0, -1}, {-1, 0}, {0, 0},
                                             {1, 0},   {-1, 1}, {0, 1},  {1, 1}};
    std::vector<dealii::CellData<2>>    cells(3);
    const unsigned                      ids[3][4] = {{0, 1, 2, 3}, {2, 3, 5, 6}, {3, 4, 6, 7}};
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 4; ++k)
        cells[c].vertices[k] = ids[c][k];
    tria.create_triangulation(v, cells, dealii::SubCellData());
  }

  /// Marks and refines (and coarsens) the cells by Kelly's indicators η_K:
  /// - fixed_number: the 30% of the cells with the largest η_K refined, the 3% with
  ///   the smallest coarsened (step-6);
  /// - fixed_fraction: the cells holding the first 30% or 60% of Σ η_K refined, those
  ///   holding the last 3% coarsened (Dörfler marking);
  /// - optimize: the number of refined cells that minimises N^{order/d} Σ η_K^2 under
  ///   the model that refining a cell multiplies its η_K^2 by 2^{-order}. With η_K^2
  ///   of elements of degree p, the H1 error squared falls like N^{-p} (d = 2), so
  ///   order = 2p (deal.II's default order 2 for p = 1).
  void refine_grid(dealii::Triangulation<2> &tria, const std::vector<double> &kelly, Marking marking,
                   unsigned degree)
  {
    dealii::Vector<float> indicators(kelly.begin(), kelly.end());
    switch (marking)
      {
      case Marking::fixed_number_03:
        dealii::GridRefinement::refine_and_coarsen_fixed_number(tria, indicators, 0.3, 0.03);
        break;
      case Marking::fixed_fraction_03:
        dealii::GridRefinement::refine_and_coarsen_fixed_fraction(tria, indicators, 0.3, 0.03);
        break;
      case Marking::fixed_fraction_06:
        dealii::GridRefinement::refine_and_coarsen_fixed_fraction(tria, indicators, 0.6, 0.03);
        break;
      case Marking::optimize:
        for (float &eta : indicators)
          eta *= eta;
        dealii::GridRefinement::refine_and_coarsen_optimize(tria, indicators, 2 * degree);
        break;
      }
    tria.execute_coarsening_and_refinement();
  }

  // --- the convergence plot ----------------------------------------------------------

  void write_convergence_svg(const std::map<std::string, std::vector<Row>> &runs, const std::string &path)
  {
    double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
    for (const auto &[name, rows] : runs)
      for (const Row &r : rows)
        {
          xmin = std::min(xmin, double(r.n_dofs)), xmax = std::max(xmax, double(r.n_dofs));
          ymin = std::min(ymin, r.h1), ymax = std::max(ymax, r.h1);
        }
    const double  lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax));
    const double  ly0 = std::floor(std::log10(ymin)), ly1 = std::ceil(std::log10(ymax));
    const double  W = 780, H = 520, L = 80, R = 240, T = 30, B = 60;
    auto          px = [&](double x) { return L + (std::log10(x) - lx0) / (lx1 - lx0) * (W - L - R); };
    auto          py = [&](double y) { return T + (ly1 - std::log10(y)) / (ly1 - ly0) * (H - T - B); };
    std::ofstream out(path);
    out << std::fixed << std::setprecision(2);
    out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
        << "\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" "
           "fill=\"white\"/>\n";
    for (double e = lx0; e <= lx1; ++e)
      out << "<line x1=\"" << px(std::pow(10, e)) << "\" y1=\"" << T << "\" x2=\"" << px(std::pow(10, e))
          << "\" y2=\"" << H - B << "\" stroke=\"#ddd\"/><text x=\"" << px(std::pow(10, e)) - 14 << "\" y=\""
          << H - B + 18 << "\">1e" << int(e) << "</text>\n";
    for (double e = ly0; e <= ly1; ++e)
      out << "<line x1=\"" << L << "\" y1=\"" << py(std::pow(10, e)) << "\" x2=\"" << W - R << "\" y2=\""
          << py(std::pow(10, e)) << "\" stroke=\"#ddd\"/><text x=\"" << L - 40 << "\" y=\""
          << py(std::pow(10, e)) + 4 << "\">1e" << int(e) << "</text>\n";
    out << "<text x=\"" << (W - R) / 2 << "\" y=\"" << H - 15 << "\">n_dofs</text>\n<text x=\"10\" y=\""
        << T - 10 << "\">H1 error |u - u_h|</text>\n";
    const std::map<std::string, std::string> colour = {{"remesh_tri", "#d62728"},
                                                       {"remesh_quad", "#ff7f0e"},
                                                       {"remesh_quad_split", "#2ca02c"},
                                                       {"dealii_refine", "#1f77b4"},
                                                       {"dealii_fixed_number", "#9467bd"},
                                                       {"dealii_fixed_fraction_0.3", "#17becf"},
                                                       {"dealii_fixed_fraction_0.6", "#1f77b4"},
                                                       {"dealii_optimize", "#8c564b"},
                                                       {"uniform", "#7f7f7f"}};
    int                                      legend = 0;
    for (const auto &[name, rows] : runs)
      {
        // One colour per method; degree 2 dashed.
        const std::string &method = rows.front().method;
        const std::string  c      = colour.count(method) ? colour.at(method) : "black";
        const std::string  dash   = rows.front().element.back() == '2' ? "\" stroke-dasharray=\"6,3" : "";
        out << "<polyline fill=\"none\" stroke=\"" << c << dash << "\" stroke-width=\"2\" points=\"";
        for (const Row &r : rows)
          out << px(double(r.n_dofs)) << ',' << py(r.h1) << ' ';
        out << "\"/>\n";
        for (const Row &r : rows)
          out << "<circle cx=\"" << px(double(r.n_dofs)) << "\" cy=\"" << py(r.h1) << "\" r=\"3\" fill=\""
              << c << "\"/>\n";
        out << "<line x1=\"" << W - R + 15 << "\" y1=\"" << T + 20 + 20 * legend << "\" x2=\"" << W - R + 40
            << "\" y2=\"" << T + 20 + 20 * legend << "\" stroke=\"" << c << dash
            << "\" stroke-width=\"2\"/><text x=\"" << W - R + 45 << "\" y=\"" << T + 24 + 20 * legend << "\">"
            << name << "</text>\n";
        ++legend;
      }
    // Reference slopes −1/2, −1/3 and −1 through the first point of the first method.
    const Row &r0 = runs.begin()->second.front();
    for (const double s : {-0.5, -1.0 / 3.0, -1.0})
      {
        const double x1 = xmax, y1 = r0.h1 * std::pow(x1 / double(r0.n_dofs), s);
        out << "<line x1=\"" << px(double(r0.n_dofs)) << "\" y1=\"" << py(r0.h1) << "\" x2=\"" << px(x1)
            << "\" y2=\"" << py(y1) << "\" stroke=\"black\" stroke-dasharray=\"5,4\"/><text x=\""
            << px(x1) + 4 << "\" y=\"" << py(y1) + 4 << "\">slope "
            << (s == -0.5   ? "-1/2"
                : s == -1.0 ? "-1"
                            : "-1/3")
            << "</text>\n";
      }
    out << "</svg>\n";
  }

  // --- the transfer benchmark --------------------------------------------------------

  /// Times one transfer to `points`: deal.II's RemotePointEvaluation (set-up and
  /// evaluation, then evaluation alone with the cache reused) against
  /// afd::FieldEvaluator (locator set-up and evaluation), on an all-quad mesh with
  /// FE_Q(1) and MappingQ(1), the case RemotePointEvaluation covers.
  void time_transfer(const afd::Mesh &mesh, const std::vector<afd::Point> &points, const std::string &what)
  {
    std::vector<dealii::Point<2>> dpoints(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      dpoints[i] = dealii::Point<2>(points[i].x, points[i].y);
    dealii::Triangulation<2> tria;
    afd::to_dealii(mesh, tria);
    dealii::DoFHandler<2> dof_handler(tria);
    const dealii::FE_Q<2> fe(1);
    dof_handler.distribute_dofs(fe);
    const dealii::MappingQ<2> mapping(1);
    std::vector<double>       nodal(mesh.n_vertices());
    for (std::size_t v = 0; v < nodal.size(); ++v)
      nodal[v] = std::sin(3 * mesh.points[v].x) * mesh.points[v].y;
    // The same nodal values in dof_handler's numbering.
    dealii::Vector<double> vec(dof_handler.n_dofs());
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (const unsigned v : cell->vertex_indices())
        vec[cell->vertex_dof_index(v, 0)] = nodal[cell->vertex_index(v)];

    double                                           t0 = cpu_seconds();
    dealii::Utilities::MPI::RemotePointEvaluation<2> rpe;
    const auto   ref        = dealii::VectorTools::point_values<1>(mapping, dof_handler, vec, dpoints, rpe);
    const double t_rpe      = cpu_seconds() - t0;
    t0                      = cpu_seconds();
    const auto   again      = dealii::VectorTools::point_values<1>(rpe, dof_handler, vec);
    const double t_rpe_eval = cpu_seconds() - t0;

    t0 = cpu_seconds();
    const afd::FieldEvaluator evaluator(mesh);
    const double              t_build = cpu_seconds() - t0;
    t0                                = cpu_seconds();
    const auto   ours                 = evaluator.values(nodal, points);
    const double t_ours               = cpu_seconds() - t0;
    double       diff                 = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      diff = std::max({diff, std::abs(ours[i] - ref[i]), std::abs(again[i] - ref[i])});
    const double us = 1e6 / double(points.size());
    std::cout << "  " << tria.n_active_cells() << " quads, " << points.size() << " " << what
              << ": RemotePointEvaluation " << t_rpe * us << " (cache reused: " << t_rpe_eval * us
              << "); afd::FieldEvaluator " << (t_build + t_ours) * us << " (set-up " << t_build * us
              << " + evaluation " << t_ours * us << "); speed-up " << t_rpe / (t_build + t_ours)
              << "x; max |difference| " << diff << "\n";
  }

  int benchmark_transfer(std::size_t n_points)
  {
    const afd::Mesher                      mesher(afd::l_shape_domain());
    std::mt19937                           rng(5);
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    std::vector<afd::Point>                random;
    while (random.size() < n_points)
      {
        const afd::Point p{d(rng), d(rng)};
        if (!(p.x > 0 && p.y < 0))
          random.push_back(p);
      }
    std::cout << "transfer of a nodal field to points (CPU microseconds per point)\n";
    for (const double h : {0.02, 0.01})
      {
        const afd::Mesh mesh = afd::split_into_quads(mesher.generate(afd::UniformSizeField(2 * h)).mesh);
        time_transfer(mesh, random, "random points");
        // The case of remeshing: the vertices of another mesh, in the mesher's order.
        time_transfer(mesh, mesher.generate(afd::UniformSizeField(0.9 * h)).mesh.points,
                      "vertices of a new mesh");
      }
    return 0;
  }
  /// The L-shape program: the convergence of each method, the table, the plot, the
  /// summary.
  class LShapeAdaptive
  {
  public:
    explicit LShapeAdaptive(const Settings &settings);
    void run();

  private:
    /// Our loop with elements of the given degree: remesh from density points each cycle.
    std::vector<Row> run_remesh(const std::string &method, Cells cells, unsigned degree) const;
    /// deal.II's step-6 recipe on quads of the given degree: Kelly, the marking,
    /// hanging nodes.
    std::vector<Row> run_dealii_refine(const std::string &method, Marking marking, unsigned degree) const;
    /// Uniform afdmesh triangle meshes, h divided by √2 each cycle.
    std::vector<Row> run_uniform() const;
    /// A row of the table: the cell and dof counts and the errors of a solution.
    Row error_row(const std::string &method, unsigned cycle, const dealii::Triangulation<2> &tria,
                  unsigned degree, const Solution &solution) const;
    /// Runs `method` for every degree asked for, each under its key in runs_.
    void run_degrees(const std::string &method, const std::function<std::vector<Row>(unsigned)> &run_one);
    /// convergence.csv and convergence.svg.
    void output_results() const;
    /// comparison.csv: at given H1 errors, the DoFs of each remeshing method against
    /// the best deal.II method on the same element.
    void write_comparison() const;
    /// summary.txt: fitted slopes, degrees of freedom at given errors.
    void write_summary() const;

    const Settings            settings_;
    const afd::LShapeSolution exact_;
    /// Rows of each run, keyed "method" for degree 1 and "method Q2" (or P2) for degree 2.
    std::map<std::string, std::vector<Row>> runs_;
  };

  LShapeAdaptive::LShapeAdaptive(const Settings &settings)
      : settings_(settings)
  {
  }

  Row LShapeAdaptive::error_row(const std::string &method, unsigned cycle,
                                const dealii::Triangulation<2> &tria, unsigned degree,
                                const Solution &solution) const
  {
    const auto e = solution.errors();
    Row        row;
    row.method  = method;
    row.element = element_name(tria, degree);
    row.cycle   = cycle;
    row.n_cells = tria.n_active_cells();
    row.n_dofs  = solution.n_dofs();
    row.h1      = e.h1;
    row.l2      = e.l2;
    return row;
  }

  std::vector<Row> LShapeAdaptive::run_remesh(const std::string &method, Cells cells, unsigned degree) const
  {
    afd::AdaptiveLoopOptions options;
    options.initial_h         = 0.25;
    options.max_cycles        = 30;
    options.growth            = settings_.growth;
    options.density.n_nearest = settings_.n_nearest;
    options.sizing.max_refine = settings_.max_refine;
    // The error model of the size rule: the H1 error density of degree p falls like h^p.
    options.sizing.order = degree;
    options.max_cells    = settings_.max_cells;
    if (cells == Cells::split_quads)
      options.post_process = [](afd::Mesh m) { return afd::split_into_quads(m); };
    afd::MeshOptions mesh_options;
    if (cells == Cells::mesher_quads)
      mesh_options.quads.kind = afd::ElementKind::quads;
    afd::AdaptiveLoop loop(afd::l_shape_domain(), options, mesh_options);

    std::vector<Row> rows;
    MeshPicture picture(settings_.out_dir, degree == 1 ? method : method + "_deg" + std::to_string(degree));
    loop.run(
        [&](const afd::CycleInput &in) {
          // Boundary ids come from the geometry's markers, so the Dirichlet data are
          // exact on every new mesh; nothing is interpolated from the old one.
          dealii::Triangulation<2> tria;
          afd::to_dealii(*in.mesh, tria);
          const Solution solution(tria, degree, exact_);
          rows.push_back(error_row(method, in.cycle, tria, degree, solution));
          picture.offer(tria, in.cycle);
          afd::CycleSolution sol;
          sol.nodal = solution.nodal();
          // Without a cell error the loop recovers one from the vertex values, which
          // suits degree 1 only.
          if (settings_.estimator == "exact")
            sol.cell_error = solution.exact_cell_errors();
          else if (settings_.estimator == "kelly" || degree > 1)
            sol.cell_error = solution.kelly();
          return sol;
        },
        [&](const afd::CycleReport &report, const afd::Mesh &, const afd::CycleSolution &) {
          rows.back().estimate = report.estimate;
          rows.back().seconds =
              report.mesh_seconds + report.solve_seconds + report.estimate_seconds + report.transfer_seconds;
        });
    return rows;
  }

  std::vector<Row> LShapeAdaptive::run_dealii_refine(const std::string &method, Marking marking,
                                                     unsigned degree) const
  {
    dealii::Triangulation<2> tria;
    coarse_l_shape(tria);
    tria.refine_global(2);
    std::vector<Row> rows;
    MeshPicture picture(settings_.out_dir, degree == 1 ? method : method + "_deg" + std::to_string(degree));
    for (unsigned cycle = 0; cycle < 40; ++cycle)
      {
        const auto     t0 = afd::Clock::now();
        const Solution solution(tria, degree, exact_);
        const auto     kelly   = solution.kelly();
        const double   seconds = afd::seconds_since(t0);
        double         sum     = 0;
        for (const double k : kelly)
          sum += k * k;
        rows.push_back(error_row(method, cycle, tria, degree, solution));
        rows.back().estimate = std::sqrt(sum);
        picture.offer(tria, cycle);
        if (tria.n_active_cells() >= settings_.max_cells)
          {
            rows.back().seconds = seconds;
            break;
          }
        const auto t1 = afd::Clock::now();
        refine_grid(tria, kelly, marking, degree);
        rows.back().seconds = seconds + afd::seconds_since(t1);
      }
    return rows;
  }

  std::vector<Row> LShapeAdaptive::run_uniform() const
  {
    const afd::Mesher mesher(afd::l_shape_domain());
    std::vector<Row>  rows;
    double            h = 0.25;
    for (unsigned cycle = 0;; ++cycle, h /= std::sqrt(2.0))
      {
        const auto               t0   = afd::Clock::now();
        const afd::Mesh          mesh = mesher.generate(afd::UniformSizeField(h)).mesh;
        dealii::Triangulation<2> tria;
        afd::to_dealii(mesh, tria);
        const Solution solution(tria, 1, exact_);
        const double   estimate =
            afd::zienkiewicz_zhu_estimate(afd::make_mixed_cell_mesh(mesh), solution.nodal()).global_error;
        const double seconds = afd::seconds_since(t0);
        rows.push_back(error_row("uniform", cycle, tria, 1, solution));
        rows.back().estimate = estimate;
        rows.back().seconds  = seconds;
        if (tria.n_active_cells() >= settings_.max_cells)
          break;
      }
    return rows;
  }

  void LShapeAdaptive::output_results() const
  {
    std::ofstream csv(settings_.out_dir + "/convergence.csv");
    // `element` is the last column so that readers of the older eight columns still work.
    csv << "method,cycle,n_cells,n_dofs,h1_error,l2_error,estimate,seconds,element\n" << std::setprecision(8);
    for (const auto &[name, rows] : runs_)
      for (const Row &r : rows)
        csv << r.method << ',' << r.cycle << ',' << r.n_cells << ',' << r.n_dofs << ',' << r.h1 << ',' << r.l2
            << ',' << r.estimate << ',' << r.seconds << ',' << r.element << '\n';
    write_convergence_svg(runs_, settings_.out_dir + "/convergence.svg");
  }

  /// One line of the comparison: a method's DoFs at an H1 error against the fewest
  /// any deal.II marking needs there on quads of the same degree.
  struct Comparison
  {
    std::string element, method, dealii_element, best_dealii;
    double      h1 = 0, n_dofs = 0, best_dealii_n_dofs = 0;
  };

  /// The comparisons at the H1 errors `levels` of every run that is not deal.II's.
  std::vector<Comparison> compare_with_dealii(const std::map<std::string, std::vector<Row>> &runs,
                                              const std::vector<double>                     &levels)
  {
    std::vector<Comparison> table;
    for (const auto &[name, rows] : runs)
      {
        if (rows.empty() || rows.front().method.rfind("dealii_", 0) == 0)
          continue;
        const std::string quads = "Q" + rows.front().element.substr(1);
        for (const double e : levels)
          {
            Comparison c;
            c.element = rows.front().element, c.method = rows.front().method, c.dealii_element = quads;
            c.h1 = e, c.n_dofs = dofs_at_error(rows, e), c.best_dealii_n_dofs = std::nan("");
            for (const auto &[peer, peer_rows] : runs)
              if (peer_rows.front().method.rfind("dealii_", 0) == 0 && peer_rows.front().element == quads)
                {
                  const double n = dofs_at_error(peer_rows, e);
                  if (!std::isnan(n) && !(n >= c.best_dealii_n_dofs))
                    c.best_dealii_n_dofs = n, c.best_dealii = peer_rows.front().method;
                }
            if (!std::isnan(c.n_dofs) && !std::isnan(c.best_dealii_n_dofs))
              table.push_back(c);
          }
      }
    return table;
  }

  /// H1 errors the comparison is made at (each where both sides reach it).
  const std::vector<double> comparison_levels = {3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5};

  void LShapeAdaptive::write_comparison() const
  {
    std::ofstream csv(settings_.out_dir + "/comparison.csv");
    csv << "element,h1_error,method,n_dofs,dealii_element,best_dealii_method,best_dealii_n_dofs,ratio\n";
    for (const Comparison &c : compare_with_dealii(runs_, comparison_levels))
      csv << c.element << ',' << c.h1 << ',' << c.method << ',' << long(c.n_dofs) << ',' << c.dealii_element
          << ',' << c.best_dealii << ',' << long(c.best_dealii_n_dofs) << ',' << std::setprecision(3)
          << c.n_dofs / c.best_dealii_n_dofs << std::setprecision(6) << '\n';
  }

  void LShapeAdaptive::write_summary() const
  {
    std::ostringstream summary;
    summary << std::setprecision(4);
    summary << "fitted slope of log(H1 error) against log(n_dofs), last 4 cycles (optimal -0.5 for degree 1, "
               "-1 for degree 2):\n";
    for (const auto &[name, rows] : runs_)
      summary << "  " << std::setw(30) << std::left << name << fitted_slope(rows, 4) << "   (" << rows.size()
              << " cycles, last: " << rows.back().n_dofs << " dofs, H1 error " << rows.back().h1 << ")\n";
    summary << "n_dofs needed for a given H1 error, against the best deal.II marking on quads of the same "
               "degree (log-log interpolation):\n";
    for (const Comparison &c : compare_with_dealii(runs_, comparison_levels))
      summary << "  " << c.element << " error " << std::setw(7) << c.h1 << std::setw(18) << c.method << " "
              << std::setw(8) << long(c.n_dofs) << " vs " << std::setw(32)
              << c.best_dealii + " (" + c.dealii_element + ")" << std::setw(8) << long(c.best_dealii_n_dofs)
              << "  ratio " << std::setprecision(3) << c.n_dofs / c.best_dealii_n_dofs << std::setprecision(4)
              << "\n";
    std::ofstream(settings_.out_dir + "/summary.txt") << summary.str();
    std::cout << summary.str() << "wrote " << settings_.out_dir
              << "/convergence.csv, comparison.csv, convergence.svg, summary.txt, mesh_*.svg\n";
  }

  void LShapeAdaptive::run_degrees(const std::string                               &method,
                                   const std::function<std::vector<Row>(unsigned)> &run_one)
  {
    if (!settings_.wanted(method))
      return;
    for (const unsigned degree : settings_.degrees)
      {
        std::vector<Row> rows                                             = run_one(degree);
        runs_[degree == 1 ? method : method + " " + rows.front().element] = std::move(rows);
      }
  }

  void LShapeAdaptive::run()
  {
    std::filesystem::create_directories(settings_.out_dir);
    run_degrees("remesh_tri", [&](unsigned p) { return run_remesh("remesh_tri", Cells::triangles, p); });
    run_degrees("remesh_quad", [&](unsigned p) { return run_remesh("remesh_quad", Cells::mesher_quads, p); });
    run_degrees("remesh_quad_split",
                [&](unsigned p) { return run_remesh("remesh_quad_split", Cells::split_quads, p); });
    for (const auto &[method, marking] : dealii_methods)
      run_degrees(method, [&](unsigned p) { return run_dealii_refine(method, marking, p); });
    // dealii_refine: the older name of fixed_fraction 0.6/0.03 on Q1, kept for its readers.
    if (settings_.wanted("dealii_refine"))
      {
        std::vector<Row> rows = runs_.count("dealii_fixed_fraction_0.6")
                                    ? runs_.at("dealii_fixed_fraction_0.6")
                                    : run_dealii_refine("dealii_refine", Marking::fixed_fraction_06, 1);
        for (Row &r : rows)
          r.method = "dealii_refine";
        runs_["dealii_refine"] = std::move(rows);
        const std::string dir  = settings_.out_dir + "/";
        if (std::filesystem::exists(dir + "mesh_dealii_fixed_fraction_0.6.svg"))
          std::filesystem::copy_file(dir + "mesh_dealii_fixed_fraction_0.6.svg",
                                     dir + "mesh_dealii_refine.svg",
                                     std::filesystem::copy_options::overwrite_existing);
      }
    if (settings_.wanted("uniform"))
      runs_["uniform"] = run_uniform();
    output_results();
    write_comparison();
    write_summary();
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  Settings                                 settings;
  std::size_t                              n_benchmark_points = 200000;
  CLI::App app{"lshape_adaptive: Poisson on the L-shape, afdmesh's adaptive remeshing against deal.II's "
               "adaptive refinement"};
  app.add_option("--out", settings.out_dir, "Output directory (default lshape_out)");
  app.add_option("--max-cells", settings.max_cells, "Cell budget of every method (default 60000)");
  app.add_option(
         "--methods", settings.methods,
         "Comma-separated methods: remesh_tri, remesh_quad, remesh_quad_split, dealii_refine, "
         "dealii_fixed_number, dealii_fixed_fraction_0.3, dealii_fixed_fraction_0.6, dealii_optimize, "
         "uniform (default all)")
      ->check(
          [](const std::string &methods) {
            std::stringstream list(methods);
            std::string       name;
            bool              any = false;
            while (std::getline(list, name, ','))
              {
                if (std::find(all_methods.begin(), all_methods.end(), name) == all_methods.end())
                  return "no method " + name +
                         " (known: remesh_tri, remesh_quad, remesh_quad_split, dealii_refine, "
                         "dealii_fixed_number, dealii_fixed_fraction_0.3, dealii_fixed_fraction_0.6, "
                         "dealii_optimize, uniform)";
                any = true;
              }
            return any ? std::string() : std::string("no method given");
          },
          "METHOD,...");
  app.add_option("--degrees", settings.degrees,
                 "Comma-separated element degrees of the remeshing and deal.II methods: 1 (P1, Q1), "
                 "2 (P2, Q2) (default 1,2)")
      ->delimiter(',')
      ->check(afd::must_be<unsigned>("1 or 2", [](unsigned d) { return d == 1 || d == 2; }));
  app.add_option("--growth", settings.growth,
                 "Largest factor of the cell count from one cycle to the next (default 1.8)")
      ->check(afd::positive_number());
  app.add_option("--n-nearest", settings.n_nearest, "Density points used by eq. (1) (default 4)")
      ->check(afd::must_be<unsigned>("from 1 to 64", [](unsigned n) { return n >= 1 && n <= 64; }));
  app.add_option("--max-refine", settings.max_refine,
                 "Largest factor by which a cell size shrinks per cycle (default 4)")
      ->check(afd::positive_number());
  app.add_option("--estimator", settings.estimator,
                 "Per-cell error the remeshing sizes come from (default zz)")
      ->check(CLI::IsMember({"zz", "kelly", "exact"}));
  auto *benchmark = app.add_option("--benchmark-transfer", n_benchmark_points,
                                   "Only time the field transfer to N_POINTS points (default 200000)")
                        ->expected(0, 1)
                        ->default_str("200000");
  try
    {
      app.parse(argc, argv);
    }
  catch (const CLI::ParseError &e)
    {
      const int code = app.exit(e);
      return code == 0 ? 0 : 2;
    }
  try
    {
      if (benchmark->count() > 0)
        return benchmark_transfer(n_benchmark_points);
      LShapeAdaptive(settings).run();
      return 0;
    }
  catch (const afd::Error &e)
    {
      std::cerr << "lshape_adaptive: error: " << e.what() << '\n';
      return 1;
    }
  catch (const std::exception &e)
    {
      std::cerr << "lshape_adaptive: internal error: " << e.what() << '\n';
      return 4;
    }
}
