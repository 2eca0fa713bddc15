// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file main.cpp
/// An elastic plate with a circular hole under uniaxial tension: the stress
/// concentration factor by adaptive remeshing, against Kirsch's 3.
///
/// The story. A plate 2L wide and 2L high (L = 20 hole radii, so the plate is 40
/// radii wide) with a hole of radius a = 1 at its centre is pulled by a traction S
/// along x on its left and right edges. Kirsch's solution for the infinite plate
/// gives σ_xx = 3S at the top of the hole, (0, a): a stress concentration factor
/// (SCF) of 3, reached over a boundary layer of a few radii. We model one quarter (the
/// two symmetry lines on rollers: x fixed on x = 0, y fixed on y = 0), in plane strain,
/// with 6-node triangles (FE_SimplexP(2) with MappingFE(FE_SimplexP(2))): the hole is
/// an exact arc in the geometry, its boundary faces carry a SphericalManifold, so the
/// midside nodes and the mapping follow the circle.
///
/// The program is the class PlateHole, whose run() goes through the steps as deal.II's
/// tutorial programs do:
///
/// 1. run_adaptive_cycles(): each cycle of afd::AdaptiveLoop meshes the quarter plate,
///    solves (elasticity.h), recovers the stresses by superconvergent patch recovery
///    with quadratic patch fits (state_transfer.h), and takes the energy norm of the
///    difference as the Zienkiewicz–Zhu error estimate
///    η² = Σ_K ∫_K (σ* − σ_h) : C⁻¹ (σ* − σ_h); the per-cell η_K become the element
///    sizes of the next mesh (size_from_error with order 2) and the domain is remeshed
///    from them. The SCF is the recovered σ_xx at (0, a) divided by S. The stresses of
///    each cycle are also carried to the next mesh (state transfer) to measure what
///    such a transfer costs: the difference to the new solution and the equilibrium
///    residual of the transferred stresses on the new mesh.
/// 2. output_adaptive_results(): the table of the cycles and the pictures of the last
///    mesh.
/// 3. run_uniform_meshes(): the same solve and estimate on uniform meshes, h / √2 each
///    time, for comparison.
/// 4. write_summary(): the degrees of freedom each needs for 1 %.
///
/// Output (in --out DIR): convergence.csv (`cycle,n_cells,n_dofs,scf,error_energy,seconds`,
/// the adaptive cycles), uniform.csv (the same columns on uniform meshes),
/// transfer.csv (`cycle,n_points,rel_stress_difference,rel_residual,reaction_balance`),
/// summary.txt (the degrees of freedom each needs for 1 %), mesh.svg and
/// mesh_zoom.svg (the last adaptive mesh coloured by σ_xx / S).
///
/// `--load kirsch` applies Kirsch's stresses on the outer edges instead of the
/// uniform traction: the exact solution is then Kirsch's on the finite quarter plate,
/// and summary.txt also gives the true energy error and the effectivity of the
/// estimate.
///
/// Exit status: 0 on success, 2 for bad arguments, 1 when the library reports an
/// error (afd::Error), 4 for any other exception.

#include <afd/core/errors.h>
#include <afd/core/timer.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/base/mpi.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>

#include "rules.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  // Geometry markers.
  constexpr int                        bottom = 1, right = 2, top = 3, left = 4, hole = 5;
  constexpr dealii::types::manifold_id circle_manifold = 1;

  /// The parameters of a run (the command line sets some of them).
  struct Settings
  {
    std::string out_dir = "plate_hole_out";
    double      a = 1.0, L = 20.0, S = 1.0;
    double      E = 1000.0, nu = 0.3;
    bool        kirsch_load = false;
    bool        uniform     = true; ///< also solve on uniform meshes
    std::size_t max_cells = 6000, uniform_max_cells = 30000;
    unsigned    max_cycles = 12;
    double      initial_h = 2.0, growth = 1.8;
  };

  /// One row of convergence.csv or uniform.csv.
  struct Row
  {
    unsigned    cycle   = 0;
    std::size_t n_cells = 0, n_dofs = 0;
    double      scf = 0, error_energy = 0, exact_error = 0, seconds = 0;
  };

  /// One solve on a mesh and everything measured on it.
  struct Solved
  {
    Row                 row;
    std::vector<double> cell_error, nodal_displacement;
    afd::CellPointField stress;   ///< at the quadrature points, 3 components
    std::vector<double> sigma_xx; ///< recovered σ_xx / S per vertex (pictures)
  };

  /// The mesh coloured by σ_xx / S (vertex average per cell) within the window
  /// [0, w]², with a colour bar from 0 to 3. (afd::write_svg colours by region or
  /// quality only and draws the whole mesh.)
  void write_mesh_svg(const afd::Mesh &mesh, const std::vector<double> &sxx, double w,
                      const std::string &path, const std::string &title)
  {
    const double  size = 700, margin = 20, scale = (size - 2 * margin) / w;
    std::ofstream out(path);
    out << std::fixed << std::setprecision(2);
    out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size + 90 << "\" height=\"" << size + 30
        << "\" font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" "
           "fill=\"white\"/>\n"
        << "<text x=\"" << margin << "\" y=\"20\">" << title << "</text>\n<g transform=\"translate(0,30)\">\n"
        << "<clipPath id=\"c\"><rect x=\"" << margin << "\" y=\"" << margin << "\" width=\""
        << size - 2 * margin << "\" height=\"" << size - 2 * margin
        << "\"/></clipPath>\n<g clip-path=\"url(#c)\" stroke=\"#222\" stroke-width=\"0.3\">\n";
    auto colour = [](double v) {
      // Blue (0) → white (1.5) → red (3).
      const double       t = std::clamp(v / 3.0, 0.0, 1.0);
      const int          r = int(255 * std::min(1.0, 2 * t)), b = int(255 * std::min(1.0, 2 * (1 - t)));
      const int          g = int(255 * (1 - std::abs(2 * t - 1)));
      std::ostringstream c;
      c << "rgb(" << r << ',' << g << ',' << b << ')';
      return c.str();
    };
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        const afd::Point p0 = mesh.vertex(afd::TriangleId(t), 0), p1 = mesh.vertex(afd::TriangleId(t), 1),
                         p2 = mesh.vertex(afd::TriangleId(t), 2);
        if (std::min({p0.x, p1.x, p2.x}) > w || std::min({p0.y, p1.y, p2.y}) > w)
          continue;
        const double v =
            (sxx[mesh.triangles[3 * t]] + sxx[mesh.triangles[3 * t + 1]] + sxx[mesh.triangles[3 * t + 2]]) /
            3;
        out << "<polygon fill=\"" << colour(v) << "\" points=\"";
        for (const afd::Point &p : {p0, p1, p2})
          out << margin + p.x * scale << ',' << size - margin - p.y * scale << ' ';
        out << "\"/>\n";
      }
    out << "</g>\n";
    for (int i = 0; i <= 30; ++i)
      out << "<rect x=\"" << size + 10 << "\" y=\"" << size - margin - (i + 1) * (size - 2 * margin) / 31
          << "\" width=\"20\" height=\"" << (size - 2 * margin) / 31 + 0.5 << "\" fill=\"" << colour(i / 10.0)
          << "\"/>\n";
    for (int i = 0; i <= 3; ++i)
      out << "<text x=\"" << size + 35 << "\" y=\"" << size - margin - i * (size - 2 * margin) / 3.1 << "\">"
          << i << "</text>\n";
    out << "<text x=\"" << size + 5 << "\" y=\"" << margin - 5 << "\">σxx/S</text>\n</g>\n</svg>\n";
  }

  void write_csv(const std::vector<Row> &rows, const std::string &path)
  {
    std::ofstream csv(path);
    csv << "cycle,n_cells,n_dofs,scf,error_energy,seconds\n" << std::setprecision(10);
    for (const Row &r : rows)
      csv << r.cycle << ',' << r.n_cells << ',' << r.n_dofs << ',' << r.scf << ',' << r.error_energy << ','
          << r.seconds << '\n';
  }

  /// The first row from which on every SCF is within `tol` of 3, and its dofs.
  long dofs_for(const std::vector<Row> &rows, double tol)
  {
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (std::all_of(rows.begin() + long(i), rows.end(),
                      [&](const Row &r) { return std::abs(r.scf / 3 - 1) <= tol; }))
        return long(rows[i].n_dofs);
    return -1;
  }

  /// The plate-with-a-hole program: adaptive cycles, uniform meshes, the summary.
  class PlateHole
  {
  public:
    explicit PlateHole(const Settings &settings);
    void run();

  private:
    /// The quarter plate [0, L]² minus the quarter disc of radius a.
    afd::Domain quarter_plate() const;
    /// Kirsch's stresses around a hole of radius a in an infinite plate under σ_xx = S.
    afd::Stress kirsch(afd::Point p) const;
    /// Material, the rollers on the symmetry lines and the load on the outer edges.
    afd::ElasticityProblem problem() const;
    /// The triangulation of a mesh, the hole's faces on the circle's manifold.
    void make_triangulation(const afd::Mesh &mesh, dealii::Triangulation<2> &tria) const;

    /// Solve on a mesh, recover the stresses and estimate the error.
    Solved solve_and_estimate(const afd::Mesh &mesh, const afd::ElasticitySolver &solver) const;
    /// Zienkiewicz–Zhu: η_K per cell (into cell_error) and the global η.
    double estimate_error(const afd::PatchRecovery &recovery, const afd::ElasticitySolver &solver,
                          const std::vector<std::vector<afd::Stress>> &stress,
                          std::vector<double>                         &cell_error) const;
    /// Carry the previous cycle's stresses to this mesh and append a row of transfer.csv.
    void measure_transfer(unsigned cycle, const afd::ElasticitySolver &solver, const Solved &solved);

    void run_adaptive_cycles();
    void output_adaptive_results() const;
    void run_uniform_meshes();
    void write_summary() const;

    const Settings    settings_;
    const afd::Domain domain_;
    std::vector<Row>  rows_, uniform_rows_;
    std::ofstream     transfer_csv_;
    // The state carried from one adaptive cycle to the next.
    afd::Mesh           previous_mesh_, last_mesh_;
    afd::CellPointField previous_stress_;
    std::vector<double> last_sxx_;
  };

  PlateHole::PlateHole(const Settings &settings)
      : settings_(settings)
      , domain_(quarter_plate())
  {
  }

  afd::Domain PlateHole::quarter_plate() const
  {
    const double                  a = settings_.a, L = settings_.L;
    afd::DomainBuilder            builder("plate with a hole");
    std::vector<afd::CurvedPiece> pieces = {{{a, 0}, {}, bottom},
                                            {{L, 0}, {}, right},
                                            {{L, L}, {}, top},
                                            {{0, L}, {}, left},
                                            {{0, a}, {afd::Curve::arc({0, a}, {a, 0}, {0, 0}, false)}, hole}};
    builder.add_curved_loop(pieces, afd::LoopKind::region, 1);
    return builder.build();
  }

  afd::Stress PlateHole::kirsch(afd::Point p) const
  {
    const double a = settings_.a, S = settings_.S;
    const double r = std::hypot(p.x, p.y), t = std::atan2(p.y, p.x);
    const double q = a * a / (r * r), c2 = std::cos(2 * t), s2 = std::sin(2 * t);
    const double srr = 0.5 * S * (1 - q) + 0.5 * S * (1 - 4 * q + 3 * q * q) * c2;
    const double stt = 0.5 * S * (1 + q) - 0.5 * S * (1 + 3 * q * q) * c2;
    const double srt = -0.5 * S * (1 + 2 * q - 3 * q * q) * s2;
    const double c = std::cos(t), sn = std::sin(t);
    return {{srr * c * c + stt * sn * sn - 2 * srt * sn * c, srr * sn * sn + stt * c * c + 2 * srt * sn * c,
             (srr - stt) * sn * c + srt * (c * c - sn * sn)}};
  }

  afd::ElasticityProblem PlateHole::problem() const
  {
    afd::ElasticityProblem p;
    p.materials[1] = {settings_.E, settings_.nu};
    p.boundary_fixities.push_back({left, afd::fix_x, {}});
    p.boundary_fixities.push_back({bottom, afd::fix_y, {}});
    if (settings_.kirsch_load)
      for (const int side : {right, top})
        p.tractions.push_back({dealii::types::boundary_id(side), [this](afd::Point x, afd::Point n) {
                                 const afd::Stress k = kirsch(x);
                                 return afd::Point{k[0] * n.x + k[2] * n.y, k[2] * n.x + k[1] * n.y};
                               }});
    else
      p.tractions.push_back({right, [S = settings_.S](afd::Point, afd::Point) { return afd::Point{S, 0}; }});
    return p;
  }

  void PlateHole::make_triangulation(const afd::Mesh &mesh, dealii::Triangulation<2> &tria) const
  {
    afd::DealiiMeshOptions options;
    options.marker_manifold[hole] = circle_manifold;
    afd::to_dealii(mesh, tria, options);
    tria.set_manifold(circle_manifold, dealii::SphericalManifold<2>(dealii::Point<2>(0, 0)));
  }

  Solved PlateHole::solve_and_estimate(const afd::Mesh &mesh, const afd::ElasticitySolver &solver) const
  {
    const afd::ElasticityProblem p   = problem();
    const afd::ElasticSolution   sol = solver.solve(p);

    Solved out;
    out.stress.n_components = 3;
    for (std::size_t c = 0; c < sol.stress.size(); ++c)
      {
        std::vector<double> v;
        for (const afd::Stress &q : sol.stress[c])
          v.insert(v.end(), q.begin(), q.end());
        out.stress.add_cell(solver.quadrature_points()[c], v);
      }
    // Quadratic patch fits of the stresses: their conjoint field σ* is the recovered
    // stress of the estimate and of the SCF.
    const afd::PatchRecovery recovery(afd::make_mixed_cell_mesh(mesh), out.stress, {2});
    out.row.error_energy = estimate_error(recovery, solver, sol.stress, out.cell_error);
    const auto nodal     = recovery.nodal();
    // The top of the hole is an input point, so a mesh vertex on every mesh.
    const afd::Point top_point{0, settings_.a};
    std::size_t      top_of_hole = 0;
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      if (afd::distance(mesh.points[v], top_point) < afd::distance(mesh.points[top_of_hole], top_point))
        top_of_hole = v;
    out.row.n_cells = mesh.n_triangles() + mesh.n_quads();
    out.row.n_dofs  = solver.n_dofs();
    out.row.scf     = nodal[3 * top_of_hole] / settings_.S;
    if (settings_.kirsch_load)
      out.row.exact_error = solver.energy_error(p, sol.stress, [this](afd::Point x) { return kirsch(x); });
    out.nodal_displacement = solver.vertex_displacements(sol.displacement);
    out.sigma_xx.resize(mesh.n_vertices());
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      out.sigma_xx[v] = nodal[3 * v] / settings_.S;
    return out;
  }

  double PlateHole::estimate_error(const afd::PatchRecovery &recovery, const afd::ElasticitySolver &solver,
                                   const std::vector<std::vector<afd::Stress>> &stress,
                                   std::vector<double>                         &cell_error) const
  {
    // η_K² = ∫_K (σ* − σ_h) : C⁻¹ (σ* − σ_h), σ* at the quadrature points.
    const afd::ElasticMaterial m{settings_.E, settings_.nu};
    cell_error.resize(stress.size());
    double total = 0;
    for (std::size_t c = 0; c < stress.size(); ++c)
      {
        double e2 = 0;
        for (std::size_t q = 0; q < stress[c].size(); ++q)
          {
            afd::Stress star;
            recovery.evaluate_in_cell(c, solver.quadrature_points()[c][q], star.data());
            const afd::Stress d{
                {star[0] - stress[c][q][0], star[1] - stress[c][q][1], star[2] - stress[c][q][2]}};
            e2 += m.energy_product(d) * solver.quadrature_weights()[c][q];
          }
        cell_error[c] = std::sqrt(e2);
        total += e2;
      }
    return std::sqrt(total);
  }

  void PlateHole::measure_transfer(unsigned cycle, const afd::ElasticitySolver &solver, const Solved &solved)
  {
    // The previous cycle's stresses at this mesh's quadrature points, against the
    // stresses solved here, and their equilibrium here.
    const auto moved = afd::transfer_point_field(previous_mesh_, previous_stress_, solved.stress.points, {2});
    std::vector<std::vector<afd::Stress>> stress(solver.quadrature_points().size());
    double                                diff2 = 0, norm2 = 0;
    const afd::ElasticMaterial            m{settings_.E, settings_.nu};
    const std::vector<double>            &now = solved.stress.values;
    for (std::size_t c = 0, i = 0; c < stress.size(); ++c)
      for (std::size_t q = 0; q < solver.quadrature_points()[c].size(); ++q, ++i)
        {
          const afd::Stress t{{moved[3 * i], moved[3 * i + 1], moved[3 * i + 2]}};
          const afd::Stress n{{now[3 * i], now[3 * i + 1], now[3 * i + 2]}};
          stress[c].push_back(t);
          const double w = solver.quadrature_weights()[c][q];
          diff2 += m.energy_product({{t[0] - n[0], t[1] - n[1], t[2] - n[2]}}) * w;
          norm2 += m.energy_product(n) * w;
        }
    const afd::EquilibriumReport eq = solver.equilibrium(problem(), stress);
    transfer_csv_ << cycle << ',' << solved.stress.n_points() << ',' << std::sqrt(diff2 / norm2) << ','
                  << eq.residual_norm / eq.load_norm << ','
                  << std::hypot(eq.reaction_total.x + eq.applied_total.x,
                                eq.reaction_total.y + eq.applied_total.y) /
                         std::hypot(eq.applied_total.x, eq.applied_total.y)
                  << '\n';
  }

  void PlateHole::run_adaptive_cycles()
  {
    afd::AdaptiveLoopOptions options;
    options.initial_h         = settings_.initial_h;
    options.max_cycles        = settings_.max_cycles;
    options.max_cells         = settings_.max_cells;
    options.growth            = settings_.growth;
    options.sizing.order      = 2;
    options.sizing.max_refine = 4.0;
    options.density.gradation = 0.4;
    afd::AdaptiveLoop loop(domain_, options);

    transfer_csv_.open(settings_.out_dir + "/transfer.csv");
    transfer_csv_ << "cycle,n_points,rel_stress_difference,rel_residual,reaction_balance\n"
                  << std::setprecision(6);
    loop.run(
        [&](const afd::CycleInput &in) {
          dealii::Triangulation<2> tria;
          make_triangulation(*in.mesh, tria);
          const afd::ElasticitySolver solver(tria, 2, in.mesh);
          Solved                      solved = solve_and_estimate(*in.mesh, solver);
          solved.row.cycle                   = in.cycle;
          if (in.cycle > 0)
            measure_transfer(in.cycle, solver, solved);
          previous_mesh_   = *in.mesh;
          previous_stress_ = solved.stress;
          last_sxx_        = solved.sigma_xx;
          rows_.push_back(solved.row);
          std::cout << "adaptive cycle " << in.cycle << ": " << solved.row.n_cells << " cells, "
                    << solved.row.n_dofs << " dofs, SCF " << solved.row.scf << ", estimate "
                    << solved.row.error_energy << std::endl;
          afd::CycleSolution out;
          out.nodal        = solved.nodal_displacement;
          out.n_components = 2;
          out.cell_error   = solved.cell_error;
          return out;
        },
        [&](const afd::CycleReport &report, const afd::Mesh &, const afd::CycleSolution &) {
          rows_.back().seconds =
              report.mesh_seconds + report.solve_seconds + report.estimate_seconds + report.transfer_seconds;
        });
    last_mesh_ = loop.mesh();
  }

  void PlateHole::output_adaptive_results() const
  {
    write_csv(rows_, settings_.out_dir + "/convergence.csv");
    write_mesh_svg(last_mesh_, last_sxx_, settings_.L, settings_.out_dir + "/mesh.svg",
                   "last adaptive mesh, " + std::to_string(rows_.back().n_cells) + " cells, σxx/S");
    write_mesh_svg(last_mesh_, last_sxx_, 4 * settings_.a, settings_.out_dir + "/mesh_zoom.svg",
                   "the same, around the hole");
  }

  void PlateHole::run_uniform_meshes()
  {
    const afd::Mesher mesher(domain_);
    double            h = settings_.initial_h;
    for (unsigned cycle = 0;; ++cycle, h /= std::sqrt(2.0))
      {
        const auto      t0   = afd::Clock::now();
        const afd::Mesh mesh = mesher.generate(afd::UniformSizeField(h)).mesh;
        if (mesh.n_triangles() > settings_.uniform_max_cells)
          break;
        dealii::Triangulation<2> tria;
        make_triangulation(mesh, tria);
        const afd::ElasticitySolver solver(tria, 2, &mesh);
        Solved                      solved = solve_and_estimate(mesh, solver);
        solved.row.cycle                   = cycle;
        solved.row.seconds                 = afd::seconds_since(t0);
        uniform_rows_.push_back(solved.row);
        std::cout << "uniform h = " << h << ": " << solved.row.n_cells << " cells, " << solved.row.n_dofs
                  << " dofs, SCF " << solved.row.scf << std::endl;
      }
    write_csv(uniform_rows_, settings_.out_dir + "/uniform.csv");
  }

  void PlateHole::write_summary() const
  {
    std::ostringstream summary;
    summary << std::setprecision(5) << "plate " << 2 * settings_.L << " x " << 2 * settings_.L
            << " hole radii, " << (settings_.kirsch_load ? "Kirsch tractions" : "uniform tension")
            << ", 6-node triangles\n";
    summary << "adaptive: last SCF " << rows_.back().scf << " with " << rows_.back().n_dofs
            << " dofs; within 1 % of 3 from " << dofs_for(rows_, 0.01) << " dofs on\n";
    if (settings_.uniform)
      summary << "uniform:  last SCF " << (uniform_rows_.empty() ? 0.0 : uniform_rows_.back().scf) << " with "
              << (uniform_rows_.empty() ? 0 : uniform_rows_.back().n_dofs) << " dofs; within 1 % of 3 from "
              << dofs_for(uniform_rows_, 0.01) << " dofs on (-1: not within the budget)\n";
    if (settings_.kirsch_load)
      {
        summary << "cycle, estimate, exact energy error, effectivity:\n";
        for (const Row &r : rows_)
          summary << "  " << r.cycle << "  " << r.error_energy << "  " << r.exact_error << "  "
                  << r.error_energy / r.exact_error << "\n";
      }
    std::ofstream(settings_.out_dir + "/summary.txt") << summary.str();
    std::cout << summary.str() << "wrote " << settings_.out_dir
              << "/convergence.csv, uniform.csv, transfer.csv, summary.txt, mesh.svg, mesh_zoom.svg\n";
  }

  void PlateHole::run()
  {
    std::filesystem::create_directories(settings_.out_dir);
    run_adaptive_cycles();
    output_adaptive_results();
    if (settings_.uniform)
      run_uniform_meshes();
    write_summary();
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  Settings                                 settings;
  double                                   width      = 2 * settings.L;
  bool                                     no_uniform = false;
  std::string                              load       = "uniform";
  CLI::App app{"plate_hole: the stress concentration at a hole in a plate under tension by adaptive "
               "remeshing, against Kirsch's 3"};
  app.add_option("--out", settings.out_dir, "Output directory (default plate_hole_out)");
  app.add_option("--max-cells", settings.max_cells, "Cell budget of the adaptive cycles (default 6000)");
  app.add_option("--uniform-max-cells", settings.uniform_max_cells,
                 "Cell budget of the uniform meshes (default 30000)");
  app.add_flag("--no-uniform", no_uniform, "No uniform meshes");
  app.add_option("--width", width, "Plate width in hole radii (default 40)")->check(afd::positive_number());
  app.add_option("--load", load, "Load on the outer edges: uniform (tension) or kirsch (Kirsch's stresses)")
      ->check(CLI::IsMember({"uniform", "kirsch"}));
  try
    {
      app.parse(argc, argv);
    }
  catch (const CLI::ParseError &e)
    {
      const int code = app.exit(e);
      return code == 0 ? 0 : 2;
    }
  if (app.count("--width") > 0)
    settings.L = 0.5 * width;
  settings.kirsch_load = load == "kirsch";
  settings.uniform     = !no_uniform;
  try
    {
      PlateHole(settings).run();
      return 0;
    }
  catch (const afd::Error &e)
    {
      std::cerr << "plate_hole: error: " << e.what() << '\n';
      return 1;
    }
  catch (const std::exception &e)
    {
      std::cerr << "plate_hole: internal error: " << e.what() << '\n';
      return 4;
    }
}
