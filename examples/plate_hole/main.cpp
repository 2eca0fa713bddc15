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
/// Each cycle of afd::AdaptiveLoop solves (elasticity.h), recovers the stresses by
/// superconvergent patch recovery with quadratic patch fits (state_transfer.h), and
/// takes the energy norm of the difference as the Zienkiewicz–Zhu error estimate
/// η² = Σ_K ∫_K (σ* − σ_h) : C⁻¹ (σ* − σ_h); the per-cell η_K become the element sizes
/// of the next mesh (size_from_error with order 2) and the domain is remeshed from
/// them. The SCF is the recovered σ_xx at (0, a) divided by S. The stresses of each
/// cycle are also carried to the next mesh (state transfer) to measure what such a
/// transfer costs: the difference to the new solution and the equilibrium residual
/// of the transferred stresses on the new mesh.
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

#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/base/mpi.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>

#include <algorithm>
#include <chrono>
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
  using Clock = std::chrono::steady_clock;
  double seconds_since(Clock::time_point t0)
  {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // Geometry markers.
  constexpr int                        bottom = 1, right = 2, top = 3, left = 4, hole = 5;
  constexpr dealii::types::manifold_id circle_manifold = 1;

  struct Settings
  {
    double      a = 1.0, L = 20.0, S = 1.0;
    double      E = 1000.0, nu = 0.3;
    bool        kirsch_load = false;
    std::size_t max_cells = 6000, uniform_max_cells = 30000;
    unsigned    max_cycles = 12;
    double      initial_h = 2.0, growth = 1.8;
  };

  /// The quarter plate [0, L]² minus the quarter disc of radius a.
  afd::Domain quarter_plate(const Settings &s)
  {
    afd::DomainBuilder            builder("plate with a hole");
    std::vector<afd::CurvedPiece> pieces = {
        {{s.a, 0}, {}, bottom},
        {{s.L, 0}, {}, right},
        {{s.L, s.L}, {}, top},
        {{0, s.L}, {}, left},
        {{0, s.a}, {afd::Curve::arc({0, s.a}, {s.a, 0}, {0, 0}, false)}, hole}};
    builder.add_curved_loop(pieces, afd::LoopKind::region, 1);
    return builder.build();
  }

  /// Kirsch's stresses around a hole of radius a in an infinite plate under σ_xx = S.
  afd::Stress kirsch(const Settings &s, afd::Point p)
  {
    const double r = std::hypot(p.x, p.y), t = std::atan2(p.y, p.x);
    const double q = s.a * s.a / (r * r), c2 = std::cos(2 * t), s2 = std::sin(2 * t);
    const double srr = 0.5 * s.S * (1 - q) + 0.5 * s.S * (1 - 4 * q + 3 * q * q) * c2;
    const double stt = 0.5 * s.S * (1 + q) - 0.5 * s.S * (1 + 3 * q * q) * c2;
    const double srt = -0.5 * s.S * (1 + 2 * q - 3 * q * q) * s2;
    const double c = std::cos(t), sn = std::sin(t);
    return {{srr * c * c + stt * sn * sn - 2 * srt * sn * c, srr * sn * sn + stt * c * c + 2 * srt * sn * c,
             (srr - stt) * sn * c + srt * (c * c - sn * sn)}};
  }

  afd::ElasticityProblem problem(const Settings &s)
  {
    afd::ElasticityProblem p;
    p.materials[1] = {s.E, s.nu};
    p.boundary_fixities.push_back({left, afd::fix_x, {}});
    p.boundary_fixities.push_back({bottom, afd::fix_y, {}});
    if (s.kirsch_load)
      for (const int side : {right, top})
        p.tractions.push_back({dealii::types::boundary_id(side), [s](afd::Point x, afd::Point n) {
                                 const afd::Stress k = kirsch(s, x);
                                 return afd::Point{k[0] * n.x + k[2] * n.y, k[2] * n.x + k[1] * n.y};
                               }});
    else
      p.tractions.push_back({right, [s](afd::Point, afd::Point) { return afd::Point{s.S, 0}; }});
    return p;
  }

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

  Solved solve_on(const afd::Mesh &mesh, const Settings &s)
  {
    const auto               t0 = Clock::now();
    dealii::Triangulation<2> tria;
    afd::DealiiMeshOptions   options;
    options.marker_manifold[hole] = circle_manifold;
    afd::to_dealii(mesh, tria, options);
    tria.set_manifold(circle_manifold, dealii::SphericalManifold<2>(dealii::Point<2>(0, 0)));
    const afd::ElasticitySolver  solver(tria, 2, &mesh);
    const afd::ElasticityProblem p   = problem(s);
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
    // Zienkiewicz–Zhu: quadratic patch fits of the stresses, their conjoint field σ*
    // at the quadrature points against σ_h, in the energy norm.
    const afd::PatchRecovery    recovery(afd::make_mixed_cell_mesh(mesh), out.stress, {2});
    const afd::ElasticMaterial &m = p.materials.at(1);
    out.cell_error.resize(sol.stress.size());
    double total = 0;
    for (std::size_t c = 0; c < sol.stress.size(); ++c)
      {
        double e2 = 0;
        for (std::size_t q = 0; q < sol.stress[c].size(); ++q)
          {
            afd::Stress star;
            recovery.evaluate_in_cell(c, solver.quadrature_points()[c][q], star.data());
            const afd::Stress d{{star[0] - sol.stress[c][q][0], star[1] - sol.stress[c][q][1],
                                 star[2] - sol.stress[c][q][2]}};
            e2 += m.energy_product(d) * solver.quadrature_weights()[c][q];
          }
        out.cell_error[c] = std::sqrt(e2);
        total += e2;
      }
    const auto nodal = recovery.nodal();
    // The top of the hole is an input point, so a mesh vertex on every mesh.
    std::size_t top_of_hole = 0;
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      if (afd::distance(mesh.points[v], {0, s.a}) < afd::distance(mesh.points[top_of_hole], {0, s.a}))
        top_of_hole = v;
    out.row.n_cells      = mesh.n_triangles() + mesh.n_quads();
    out.row.n_dofs       = solver.n_dofs();
    out.row.scf          = nodal[3 * top_of_hole] / s.S;
    out.row.error_energy = std::sqrt(total);
    if (s.kirsch_load)
      out.row.exact_error = solver.energy_error(p, sol.stress, [&](afd::Point x) { return kirsch(s, x); });
    out.row.seconds        = seconds_since(t0);
    out.nodal_displacement = solver.vertex_displacements(sol.displacement);
    out.sigma_xx.resize(mesh.n_vertices());
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      out.sigma_xx[v] = nodal[3 * v] / s.S;
    return out;
  }

  /// The mesh coloured by σ_xx / S (vertex average per cell) within the window
  /// [0, w]², with a colour bar from 0 to 3.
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
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::string                              out_dir = "plate_hole_out";
  Settings                                 s;
  bool                                     uniform = true;
  for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg == "--out" && i + 1 < argc)
        out_dir = argv[++i];
      else if (arg == "--max-cells" && i + 1 < argc)
        s.max_cells = std::stoul(argv[++i]);
      else if (arg == "--uniform-max-cells" && i + 1 < argc)
        s.uniform_max_cells = std::stoul(argv[++i]);
      else if (arg == "--no-uniform")
        uniform = false;
      else if (arg == "--width" && i + 1 < argc)
        s.L = 0.5 * std::stod(argv[++i]);
      else if (arg == "--load" && i + 1 < argc)
        {
          const std::string load = argv[++i];
          if (load != "uniform" && load != "kirsch")
            {
              std::cerr << "plate_hole: --load is uniform or kirsch\n";
              return 2;
            }
          s.kirsch_load = load == "kirsch";
        }
      else
        {
          std::cerr
              << "usage: plate_hole [--out DIR] [--max-cells N] [--uniform-max-cells N] [--no-uniform]\n"
                 "                  [--width W (in hole radii, default 40)] [--load uniform|kirsch]\n";
          return 2;
        }
    }
  std::filesystem::create_directories(out_dir);
  const afd::Domain domain = quarter_plate(s);

  // --- adaptive remeshing ------------------------------------------------------------
  afd::AdaptiveLoopOptions options;
  options.initial_h         = s.initial_h;
  options.max_cycles        = s.max_cycles;
  options.max_cells         = s.max_cells;
  options.growth            = s.growth;
  options.sizing.order      = 2;
  options.sizing.max_refine = 4.0;
  options.density.gradation = 0.4;
  afd::AdaptiveLoop loop(domain, options);

  std::vector<Row> rows;
  std::ofstream    transfer_csv(out_dir + "/transfer.csv");
  transfer_csv << "cycle,n_points,rel_stress_difference,rel_residual,reaction_balance\n"
               << std::setprecision(6);
  afd::Mesh           previous_mesh;
  afd::CellPointField previous_stress;
  std::vector<double> last_sxx;
  loop.run(
      [&](const afd::CycleInput &in) {
        Solved solved    = solve_on(*in.mesh, s);
        solved.row.cycle = in.cycle;
        if (in.cycle > 0)
          {
            // Carry the previous cycle's stresses to this mesh's quadrature points and
            // compare with the stresses solved here; check their equilibrium here.
            dealii::Triangulation<2> tria;
            afd::DealiiMeshOptions   mo;
            mo.marker_manifold[hole] = circle_manifold;
            afd::to_dealii(*in.mesh, tria, mo);
            tria.set_manifold(circle_manifold, dealii::SphericalManifold<2>(dealii::Point<2>(0, 0)));
            const afd::ElasticitySolver solver(tria, 2, in.mesh);
            const auto                  moved =
                afd::transfer_point_field(previous_mesh, previous_stress, solved.stress.points, {2});
            std::vector<std::vector<afd::Stress>> stress(solver.quadrature_points().size());
            double                                diff2 = 0, norm2 = 0;
            const afd::ElasticMaterial            m{s.E, s.nu};
            for (std::size_t c = 0, i = 0; c < stress.size(); ++c)
              for (std::size_t q = 0; q < solver.quadrature_points()[c].size(); ++q, ++i)
                {
                  const afd::Stress t{{moved[3 * i], moved[3 * i + 1], moved[3 * i + 2]}};
                  const afd::Stress n{{solved.stress.values[3 * i], solved.stress.values[3 * i + 1],
                                       solved.stress.values[3 * i + 2]}};
                  stress[c].push_back(t);
                  const double w = solver.quadrature_weights()[c][q];
                  diff2 += m.energy_product({{t[0] - n[0], t[1] - n[1], t[2] - n[2]}}) * w;
                  norm2 += m.energy_product(n) * w;
                }
            const afd::EquilibriumReport eq = solver.equilibrium(problem(s), stress);
            transfer_csv << in.cycle << ',' << solved.stress.n_points() << ',' << std::sqrt(diff2 / norm2)
                         << ',' << eq.residual_norm / eq.load_norm << ','
                         << std::hypot(eq.reaction_total.x + eq.applied_total.x,
                                       eq.reaction_total.y + eq.applied_total.y) /
                                std::hypot(eq.applied_total.x, eq.applied_total.y)
                         << '\n';
          }
        previous_mesh   = *in.mesh;
        previous_stress = solved.stress;
        last_sxx        = solved.sigma_xx;
        rows.push_back(solved.row);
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
        rows.back().seconds =
            report.mesh_seconds + report.solve_seconds + report.estimate_seconds + report.transfer_seconds;
      });
  write_csv(rows, out_dir + "/convergence.csv");
  write_mesh_svg(loop.mesh(), last_sxx, s.L, out_dir + "/mesh.svg",
                 "last adaptive mesh, " + std::to_string(rows.back().n_cells) + " cells, σxx/S");
  write_mesh_svg(loop.mesh(), last_sxx, 4 * s.a, out_dir + "/mesh_zoom.svg", "the same, around the hole");

  // --- uniform meshes ----------------------------------------------------------------
  std::vector<Row> uniform_rows;
  if (uniform)
    {
      const afd::Mesher mesher(domain);
      double            h = s.initial_h;
      for (unsigned cycle = 0;; ++cycle, h /= std::sqrt(2.0))
        {
          const auto      t0   = Clock::now();
          const afd::Mesh mesh = mesher.generate(afd::UniformSizeField(h)).mesh;
          if (mesh.n_triangles() > s.uniform_max_cells)
            break;
          Solved solved      = solve_on(mesh, s);
          solved.row.cycle   = cycle;
          solved.row.seconds = seconds_since(t0);
          uniform_rows.push_back(solved.row);
          std::cout << "uniform h = " << h << ": " << solved.row.n_cells << " cells, " << solved.row.n_dofs
                    << " dofs, SCF " << solved.row.scf << std::endl;
        }
      write_csv(uniform_rows, out_dir + "/uniform.csv");
    }

  std::ostringstream summary;
  summary << std::setprecision(5) << "plate " << 2 * s.L << " x " << 2 * s.L << " hole radii, "
          << (s.kirsch_load ? "Kirsch tractions" : "uniform tension") << ", 6-node triangles\n";
  summary << "adaptive: last SCF " << rows.back().scf << " with " << rows.back().n_dofs
          << " dofs; within 1 % of 3 from " << dofs_for(rows, 0.01) << " dofs on\n";
  if (uniform)
    summary << "uniform:  last SCF " << (uniform_rows.empty() ? 0.0 : uniform_rows.back().scf) << " with "
            << (uniform_rows.empty() ? 0 : uniform_rows.back().n_dofs) << " dofs; within 1 % of 3 from "
            << dofs_for(uniform_rows, 0.01) << " dofs on (-1: not within the budget)\n";
  if (s.kirsch_load)
    {
      summary << "cycle, estimate, exact energy error, effectivity:\n";
      for (const Row &r : rows)
        summary << "  " << r.cycle << "  " << r.error_energy << "  " << r.exact_error << "  "
                << r.error_energy / r.exact_error << "\n";
    }
  std::ofstream(out_dir + "/summary.txt") << summary.str();
  std::cout << summary.str() << "wrote " << out_dir
            << "/convergence.csv, uniform.csv, transfer.csv, summary.txt, mesh.svg, mesh_zoom.svg\n";
  return 0;
}
