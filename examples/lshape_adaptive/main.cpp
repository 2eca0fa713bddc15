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
/// - `dealii_refine`: deal.II's step-6 recipe on quads (run_dealii_refine()): Kelly's
///   estimator, GridRefinement::refine_and_coarsen_fixed_fraction, hanging nodes.
/// - `uniform`: afdmesh's triangle meshes of uniform size, h/√2 per cycle
///   (run_uniform()).
///
/// Output (in --out DIR): convergence.csv with the columns
/// `method,cycle,n_cells,n_dofs,h1_error,l2_error,estimate,seconds`, summary.txt
/// (fitted rates and the degrees of freedom each method needs for a given error),
/// convergence.svg (log–log H1 error against n_dofs), and mesh_<method>.svg, the
/// mesh of a cycle with about 3000 cells. The adaptive methods should fit slopes near
/// the optimal −1/2, uniform meshes near −1/3; the README lists the figures.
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
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_refinement.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/numerics/vector_tools_evaluate.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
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

  /// The methods, in the order they run.
  const std::vector<std::string> all_methods = {"remesh_tri", "remesh_quad", "remesh_quad_split",
                                                "dealii_refine", "uniform"};

  /// The parameters of a run (the command line sets them).
  struct Settings
  {
    std::string out_dir   = "lshape_out";
    std::size_t max_cells = 60000;
    /// Comma-separated names of all_methods.
    std::string methods = "remesh_tri,remesh_quad,remesh_quad_split,dealii_refine,uniform";
    // The remeshing loops' size rule.
    double   growth     = 1.8;
    unsigned n_nearest  = 4;
    double   max_refine = 4.0;
    /// Per-cell error the sizes come from: "zz" (the loop's Zienkiewicz–Zhu
    /// recovery), "kelly" (deal.II's KellyErrorEstimator, triangle or quad meshes) or
    /// "exact" (the true H1 error of each cell: a diagnostic of the size rule alone).
    std::string estimator = "zz";

    bool wanted(const std::string &method) const
    {
      return ("," + methods + ",").find("," + method + ",") != std::string::npos;
    }
  };

  struct Row
  {
    std::string method;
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

  /// Refine the cells holding 60% of the estimated error, coarsen those holding the
  /// last 3% (Dörfler marking; step-6's fractions are 0.3/0.03 of the cells).
  void refine_fixed_fraction(dealii::Triangulation<2> &tria, const std::vector<double> &kelly)
  {
    dealii::Vector<float> indicators(kelly.begin(), kelly.end());
    dealii::GridRefinement::refine_and_coarsen_fixed_fraction(tria, indicators, 0.6, 0.03);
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
    const double  W = 720, H = 520, L = 80, R = 180, T = 30, B = 60;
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
                                                       {"uniform", "#7f7f7f"}};
    int                                      legend = 0;
    for (const auto &[name, rows] : runs)
      {
        const std::string c = colour.count(name) ? colour.at(name) : "black";
        out << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"";
        for (const Row &r : rows)
          out << px(double(r.n_dofs)) << ',' << py(r.h1) << ' ';
        out << "\"/>\n";
        for (const Row &r : rows)
          out << "<circle cx=\"" << px(double(r.n_dofs)) << "\" cy=\"" << py(r.h1) << "\" r=\"3\" fill=\""
              << c << "\"/>\n";
        out << "<line x1=\"" << W - R + 15 << "\" y1=\"" << T + 20 + 20 * legend << "\" x2=\"" << W - R + 40
            << "\" y2=\"" << T + 20 + 20 * legend << "\" stroke=\"" << c
            << "\" stroke-width=\"2\"/><text x=\"" << W - R + 45 << "\" y=\"" << T + 24 + 20 * legend << "\">"
            << name << "</text>\n";
        ++legend;
      }
    // Reference slopes −1/2 and −1/3 through the first point of the first method.
    const Row &r0 = runs.begin()->second.front();
    for (const double s : {-0.5, -1.0 / 3.0})
      {
        const double x1 = xmax, y1 = r0.h1 * std::pow(x1 / double(r0.n_dofs), s);
        out << "<line x1=\"" << px(double(r0.n_dofs)) << "\" y1=\"" << py(r0.h1) << "\" x2=\"" << px(x1)
            << "\" y2=\"" << py(y1) << "\" stroke=\"black\" stroke-dasharray=\"5,4\"/><text x=\""
            << px(x1) + 4 << "\" y=\"" << py(y1) + 4 << "\">slope " << (s == -0.5 ? "-1/2" : "-1/3")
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
    /// Our loop: remesh from density points each cycle.
    std::vector<Row> run_remesh(const std::string &method, Cells cells) const;
    /// deal.II's step-6 recipe: Kelly + fixed-fraction marking + hanging nodes.
    std::vector<Row> run_dealii_refine() const;
    /// Uniform afdmesh triangle meshes, h divided by √2 each cycle.
    std::vector<Row> run_uniform() const;
    /// A row of the table: the cell and dof counts and the errors of a solution.
    Row error_row(const std::string &method, unsigned cycle, const dealii::Triangulation<2> &tria,
                  const PoissonSolution &solution) const;
    /// convergence.csv and convergence.svg.
    void output_results() const;
    /// summary.txt: fitted slopes, degrees of freedom at given errors.
    void write_summary() const;

    const Settings                          settings_;
    const afd::LShapeSolution               exact_;
    std::map<std::string, std::vector<Row>> runs_;
  };

  LShapeAdaptive::LShapeAdaptive(const Settings &settings)
      : settings_(settings)
  {
  }

  Row LShapeAdaptive::error_row(const std::string &method, unsigned cycle,
                                const dealii::Triangulation<2> &tria, const PoissonSolution &solution) const
  {
    const auto e = afd::compute_errors(solution.space, solution.u, exact_);
    Row        row;
    row.method  = method;
    row.cycle   = cycle;
    row.n_cells = tria.n_active_cells();
    row.n_dofs  = solution.space.n_dofs();
    row.h1      = e.h1;
    row.l2      = e.l2;
    return row;
  }

  std::vector<Row> LShapeAdaptive::run_remesh(const std::string &method, Cells cells) const
  {
    afd::AdaptiveLoopOptions options;
    options.initial_h         = 0.25;
    options.max_cycles        = 30;
    options.growth            = settings_.growth;
    options.density.n_nearest = settings_.n_nearest;
    options.sizing.max_refine = settings_.max_refine;
    options.max_cells         = settings_.max_cells;
    if (cells == Cells::split_quads)
      options.post_process = [](afd::Mesh m) { return afd::split_into_quads(m); };
    afd::MeshOptions mesh_options;
    if (cells == Cells::mesher_quads)
      mesh_options.quads.kind = afd::ElementKind::quads;
    afd::AdaptiveLoop loop(afd::l_shape_domain(), options, mesh_options);

    std::vector<Row> rows;
    MeshPicture      picture(settings_.out_dir, method);
    loop.run(
        [&](const afd::CycleInput &in) {
          // Boundary ids come from the geometry's markers, so the Dirichlet data are
          // exact on every new mesh; nothing is interpolated from the old one.
          dealii::Triangulation<2> tria;
          afd::to_dealii(*in.mesh, tria);
          const PoissonSolution solution(tria, exact_);
          rows.push_back(error_row(method, in.cycle, tria, solution));
          picture.offer(tria, in.cycle);
          afd::CycleSolution sol;
          sol.nodal = solution.space.to_nodal(solution.u);
          if (settings_.estimator == "kelly")
            sol.cell_error = afd::kelly_cell_error(solution.space, solution.u);
          else if (settings_.estimator == "exact")
            sol.cell_error = exact_cell_errors(solution.space, solution.u, exact_);
          return sol;
        },
        [&](const afd::CycleReport &report, const afd::Mesh &, const afd::CycleSolution &) {
          rows.back().estimate = report.estimate;
          rows.back().seconds =
              report.mesh_seconds + report.solve_seconds + report.estimate_seconds + report.transfer_seconds;
        });
    return rows;
  }

  std::vector<Row> LShapeAdaptive::run_dealii_refine() const
  {
    dealii::Triangulation<2> tria;
    coarse_l_shape(tria);
    tria.refine_global(2);
    std::vector<Row> rows;
    MeshPicture      picture(settings_.out_dir, "dealii_refine");
    for (unsigned cycle = 0; cycle < 40; ++cycle)
      {
        const auto            t0 = afd::Clock::now();
        const PoissonSolution solution(tria, exact_);
        const auto            kelly   = afd::kelly_cell_error(solution.space, solution.u);
        const double          seconds = afd::seconds_since(t0);
        double                sum     = 0;
        for (const double k : kelly)
          sum += k * k;
        rows.push_back(error_row("dealii_refine", cycle, tria, solution));
        rows.back().estimate = std::sqrt(sum);
        picture.offer(tria, cycle);
        if (tria.n_active_cells() >= settings_.max_cells)
          {
            rows.back().seconds = seconds;
            break;
          }
        const auto t1 = afd::Clock::now();
        refine_fixed_fraction(tria, kelly);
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
        const PoissonSolution solution(tria, exact_);
        const double          estimate = afd::zienkiewicz_zhu_estimate(afd::make_mixed_cell_mesh(mesh),
                                                                       solution.space.to_nodal(solution.u))
                                    .global_error;
        const double seconds = afd::seconds_since(t0);
        rows.push_back(error_row("uniform", cycle, tria, solution));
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
    csv << "method,cycle,n_cells,n_dofs,h1_error,l2_error,estimate,seconds\n" << std::setprecision(8);
    for (const auto &[name, rows] : runs_)
      for (const Row &r : rows)
        csv << r.method << ',' << r.cycle << ',' << r.n_cells << ',' << r.n_dofs << ',' << r.h1 << ',' << r.l2
            << ',' << r.estimate << ',' << r.seconds << '\n';
    write_convergence_svg(runs_, settings_.out_dir + "/convergence.svg");
  }

  void LShapeAdaptive::write_summary() const
  {
    std::ostringstream summary;
    summary << std::setprecision(4);
    summary << "fitted slope of log(H1 error) against log(n_dofs), last 4 cycles (optimal -0.5):\n";
    for (const auto &[name, rows] : runs_)
      summary << "  " << std::setw(18) << std::left << name << fitted_slope(rows, 4) << "   (" << rows.size()
              << " cycles, last: " << rows.back().n_dofs << " dofs, H1 error " << rows.back().h1 << ")\n";
    summary << "n_dofs needed for a given H1 error (ratio to dealii_refine):\n";
    const std::vector<Row> ref =
        runs_.count("dealii_refine") ? runs_.at("dealii_refine") : std::vector<Row>{};
    for (const double e : {3e-2, 2e-2, 1e-2, 7e-3, 5e-3})
      {
        summary << "  error " << e << ":";
        const double base = dofs_at_error(ref, e);
        for (const auto &[name, rows] : runs_)
          {
            const double n = dofs_at_error(rows, e);
            summary << "  " << name << " " << (std::isnan(n) ? std::string("-") : std::to_string(long(n)));
            if (!std::isnan(n) && !std::isnan(base))
              summary << " (" << std::setprecision(3) << n / base << std::setprecision(4) << ")";
          }
        summary << "\n";
      }
    std::ofstream(settings_.out_dir + "/summary.txt") << summary.str();
    std::cout << summary.str() << "wrote " << settings_.out_dir
              << "/convergence.csv, convergence.svg, summary.txt, mesh_*.svg\n";
  }

  void LShapeAdaptive::run()
  {
    std::filesystem::create_directories(settings_.out_dir);
    if (settings_.wanted("remesh_tri"))
      runs_["remesh_tri"] = run_remesh("remesh_tri", Cells::triangles);
    if (settings_.wanted("remesh_quad"))
      runs_["remesh_quad"] = run_remesh("remesh_quad", Cells::mesher_quads);
    if (settings_.wanted("remesh_quad_split"))
      runs_["remesh_quad_split"] = run_remesh("remesh_quad_split", Cells::split_quads);
    if (settings_.wanted("dealii_refine"))
      runs_["dealii_refine"] = run_dealii_refine();
    if (settings_.wanted("uniform"))
      runs_["uniform"] = run_uniform();
    output_results();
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
  app.add_option("--methods", settings.methods,
                 "Comma-separated methods: remesh_tri, remesh_quad, remesh_quad_split, dealii_refine, "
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
                         " (known: remesh_tri, remesh_quad, remesh_quad_split, "
                         "dealii_refine, uniform)";
                any = true;
              }
            return any ? std::string() : std::string("no method given");
          },
          "METHOD,...");
  app.add_option("--growth", settings.growth,
                 "Largest factor of the cell count from one cycle to the next (default 1.8)")
      ->check(CLI::PositiveNumber);
  app.add_option("--n-nearest", settings.n_nearest, "Density points used by eq. (1) (default 4)")
      ->check(CLI::Range(1u, 64u));
  app.add_option("--max-refine", settings.max_refine,
                 "Largest factor by which a cell size shrinks per cycle (default 4)")
      ->check(CLI::PositiveNumber);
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
