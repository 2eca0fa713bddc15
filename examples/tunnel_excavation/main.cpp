// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file main.cpp
/// Tunnel excavation in an elastic medium under in-situ stress (the paper's §7:
/// excavation stages as superimposed domains whose elements are removed).
///
/// Scenario `closed_form` (the default). A circular tunnel of radius a = 1 in a
/// homogeneous, isotropic elastic ground (E, ν) under hydrostatic in-situ stress
/// σ0 = −p0 I, excavated in one stage. Kirsch's (Lamé's) solution for an infinite
/// medium: the wall moves radially inwards by u = p0 a / (2G), G = E / (2(1 + ν)),
/// independently of ν. We model one quadrant [0, L]² with L = 20 a (rollers on the
/// two symmetry lines, the far edges fixed) and mesh it with the tunnel as a second
/// region; its outline (the wall, marker 5) is an exact arc, a constraint of every
/// mesh, and carries a SphericalManifold so 6-node triangles follow it.
///
/// Excavation = the tunnel's elements are removed from the mesh (afd::remove_cells),
/// not switched off with FE_Nothing and not remeshed: the outline is already a mesh
/// edge, the remaining elements keep their nodes and their stresses (so a second stage
/// continues from the first one's state by the cell map), and the solver never sees
/// degrees of freedom in the void. The excavation forces come from the in-situ stress
/// itself: every remaining element carries σ0 at its quadrature points, whose internal
/// forces −∫ B^T σ0 are balanced everywhere but on the new free boundary, where they
/// are exactly the consistent nodal forces of the traction −σ0·n (the wall is
/// unloaded). Before the excavation the same σ0 is in equilibrium on the full mesh
/// (checked: residual at round-off), so there is no displacement to reset.
///
/// Each cycle halves the element size at the wall (graded meshes, h growing away from
/// it); the mean radial displacement of the wall nodes is compared with the closed
/// form. Output: DIR/closed_form.csv (`cycle,n_dofs,u_wall,u_exact,rel_error`),
/// DIR/closed_form.txt (equilibrium and reaction figures), DIR/mesh.svg.
///
/// The closed-form scenario is the class TunnelExcavation: its run() goes through the
/// cycles, each of which meshes (graded_mesh()), checks the in-situ state on the full
/// mesh, excavates and solves (solve_cycle()) and writes its figures
/// (output_cycle()). Scenarios are registered by name in `scenarios()`; the staged
/// ones in layered ground (`layered`, `lined`) are in layered.cpp.
///
/// Exit status: 0 on success, 1 when a staged scenario's checks fail or the library
/// reports an error (afd::Error), 2 for bad arguments, 4 for any other exception.

#include <afd/core/errors.h>
#include <afd/mesher.h>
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
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

/// Scenario `layered` (layered.cpp): the layered ground of examples/analysis_tunnel,
/// excavated in two stages; `remesh`: adaptive remeshing between the stages.
int run_layered(const std::string &out_dir, unsigned degree, bool remesh);
/// Scenario `lined` (layered.cpp): the same tunnel with a lining built in two
/// construct stages.
int run_lined(const std::string &out_dir, unsigned degree, bool remesh);

namespace
{
  /// Command-line settings shared by the scenarios.
  struct Options
  {
    std::string out_dir    = "tunnel_out";
    unsigned    cycles     = 5;
    unsigned    degree     = 2;
    double      half_width = 20.0;  ///< of the modelled quadrant, in tunnel radii
    bool        remesh     = false; ///< staged scenarios: adaptive remeshing between stages
  };

  // --- tools for any scenario ----------------------------------------------------------

  /// The triangulation of a mesh with a SphericalManifold about `centre` on the
  /// boundary faces of each marker in `arc_markers` (manifold id = 1 + its index).
  void make_triangulation(const afd::Mesh &mesh, const std::vector<std::pair<int, afd::Point>> &arc_markers,
                          dealii::Triangulation<2> &tria)
  {
    afd::DealiiMeshOptions options;
    for (std::size_t i = 0; i < arc_markers.size(); ++i)
      options.marker_manifold[arc_markers[i].first] = dealii::types::manifold_id(1 + i);
    afd::to_dealii(mesh, tria, options);
    for (std::size_t i = 0; i < arc_markers.size(); ++i)
      tria.set_manifold(
          dealii::types::manifold_id(1 + i),
          dealii::SphericalManifold<2>(dealii::Point<2>(arc_markers[i].second.x, arc_markers[i].second.y)));
  }

  /// The flags of the triangles (and quads) of the given regions.
  std::pair<std::vector<bool>, std::vector<bool>> cells_of_regions(const afd::Mesh        &mesh,
                                                                   const std::vector<int> &regions)
  {
    auto in = [&](int r) { return std::find(regions.begin(), regions.end(), r) != regions.end(); };
    std::vector<bool> tri(mesh.n_triangles()), quad(mesh.n_quads());
    for (std::size_t t = 0; t < tri.size(); ++t)
      tri[t] = in(mesh.triangle_region[t]);
    for (std::size_t q = 0; q < quad.size(); ++q)
      quad[q] = in(mesh.quad_region[q]);
    return {tri, quad};
  }

  // --- scenario closed_form --------------------------------------------------------------

  constexpr int bottom = 1, far_right = 2, far_top = 3, left = 4, wall = 5;

  struct Ground
  {
    double a = 1.0, L = 20.0, p0 = 1000.0, E = 1.0e5, nu = 0.25;
    double shear_modulus() const { return E / (2 * (1 + nu)); }
  };

  /// What one cycle of the closed-form scenario measured.
  struct CycleResult
  {
    std::size_t            n_triangles = 0, n_dofs = 0;
    afd::EquilibriumReport before;         ///< σ0 on the full mesh
    afd::EquilibriumReport out_of_balance; ///< σ0 once the tunnel is removed
    double                 residual_after = 0;
    afd::Point             reaction_total, applied_total;
    std::size_t            n_wall_nodes = 0;
    double                 u_wall = 0, worst = 0; ///< mean inward displacement, worst node's rel. error
  };

  void write_mesh_svg(const afd::Mesh &mesh, double w, const std::string &path, const std::string &title)
  {
    const double  size = 600, margin = 20, scale = (size - 2 * margin) / w;
    std::ofstream out(path);
    out << std::fixed << std::setprecision(2) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size
        << "\" height=\"" << size + 30 << "\" font-family=\"sans-serif\" font-size=\"14\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"" << margin << "\" y=\"20\">"
        << title << "</text>\n<g transform=\"translate(0,30)\" stroke=\"#1f3b5a\" stroke-width=\"0.4\">\n";
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        out << "<polygon fill=\"" << (mesh.triangle_region[t] == 1 ? "#e8dcc4" : "#ffffff") << "\" points=\"";
        for (int k = 0; k < 3; ++k)
          {
            const afd::Point p = mesh.vertex(afd::TriangleId(t), k);
            out << margin + p.x * scale << ',' << size - margin - p.y * scale << ' ';
          }
        out << "\"/>\n";
      }
    out << "</g>\n</svg>\n";
  }

  /// The closed-form scenario: one stage excavated in a homogeneous ground, against
  /// u = p0 a / (2G).
  class TunnelExcavation
  {
  public:
    explicit TunnelExcavation(const Options &options);
    void run();

  private:
    /// The quadrant: ground (region 1) outside the wall arc, tunnel (region 2) inside.
    afd::Domain quadrant() const;
    /// Element size h_wall on the wall, growing by 0.3 per unit length away from it (up
    /// to 2): density points on rings about the tunnel, so that the four nearest ones of
    /// eq. (1) are always at about the same distance from the wall as the point.
    afd::Mesh graded_mesh(double h_wall) const;
    /// Both regions, rollers on the symmetry lines, the far edges fixed.
    afd::ElasticityProblem in_situ_problem() const;
    /// In situ on the full mesh, excavation, the solve and the wall's displacement.
    CycleResult solve_cycle(const afd::Mesh &full) const;
    /// The cycle's row of closed_form.csv, its lines of closed_form.txt.
    void output_cycle(unsigned cycle, double h_wall, const CycleResult &c);

    const Options      options_;
    Ground             ground_;
    const afd::Mesher  mesher_;
    const double       u_exact_;
    std::ofstream      csv_;
    std::ostringstream notes_;
  };

  /// The ground of a quadrant of the given half width (in tunnel radii).
  Ground ground_of(double half_width)
  {
    Ground g;
    g.L = half_width * g.a;
    return g;
  }

  TunnelExcavation::TunnelExcavation(const Options &options)
      : options_(options)
      , ground_(ground_of(options.half_width))
      , mesher_(quadrant())
      , u_exact_(ground_.p0 * ground_.a / (2 * ground_.shear_modulus()))
  {
  }

  afd::Domain TunnelExcavation::quadrant() const
  {
    const Ground      &g = ground_;
    afd::DomainBuilder builder("tunnel quadrant");
    builder.add_curved_loop({{{g.a, 0}, {}, bottom},
                             {{g.L, 0}, {}, far_right},
                             {{g.L, g.L}, {}, far_top},
                             {{0, g.L}, {}, left},
                             {{0, g.a}, {afd::Curve::arc({0, g.a}, {g.a, 0}, {0, 0}, false)}, wall}},
                            afd::LoopKind::region, 1);
    builder.add_curved_loop({{{0, 0}, {}, bottom},
                             {{g.a, 0}, {afd::Curve::arc({g.a, 0}, {0, g.a}, {0, 0}, true)}, wall},
                             {{0, g.a}, {}, left}},
                            afd::LoopKind::region, 2);
    return builder.build();
  }

  afd::Mesh TunnelExcavation::graded_mesh(double h_wall) const
  {
    const Ground                  &g = ground_;
    std::vector<afd::DensityPoint> density;
    density.push_back({{0, 0}, h_wall, 0});
    for (double r = g.a;; r = std::max(1.3 * r, r + h_wall))
      {
        const double h = std::min(2.0, h_wall + 0.3 * (r - g.a));
        for (int i = 0; i <= 6; ++i)
          {
            const double     t = 0.5 * M_PI * i / 6;
            const afd::Point p{r * std::cos(t), r * std::sin(t)};
            if (p.x <= g.L && p.y <= g.L)
              density.push_back({p, h, 0});
          }
        if (r > std::sqrt(2.0) * g.L)
          break;
      }
    afd::DensityFieldOptions options;
    options.gradation = 0.3;
    options.bounds    = mesher_.domain().bounding_box();
    return mesher_.generate(afd::DensitySizeField(density, options)).mesh;
  }

  afd::ElasticityProblem TunnelExcavation::in_situ_problem() const
  {
    afd::ElasticityProblem in_situ;
    in_situ.materials[1]      = {ground_.E, ground_.nu};
    in_situ.materials[2]      = {ground_.E, ground_.nu};
    in_situ.boundary_fixities = {{bottom, afd::fix_y, {}},
                                 {left, afd::fix_x, {}},
                                 {far_right, afd::fix_x | afd::fix_y, {}},
                                 {far_top, afd::fix_x | afd::fix_y, {}}};
    return in_situ;
  }

  CycleResult TunnelExcavation::solve_cycle(const afd::Mesh &full) const
  {
    CycleResult   c;
    const Ground &g = ground_;
    // In situ: σ0 on the full mesh is in equilibrium (no displacement to start from).
    const afd::ElasticityProblem in_situ = in_situ_problem();
    const auto                   sigma0  = [&](afd::Point) { return afd::Stress{{-g.p0, -g.p0, 0}}; };
    dealii::Triangulation<2>     full_tria;
    make_triangulation(full, {{wall, {0, 0}}}, full_tria);
    const afd::ElasticitySolver full_solver(full_tria, options_.degree, &full);
    c.before = full_solver.equilibrium(in_situ, afd::initial_stress_from(full_solver, sigma0));

    // Excavation: the tunnel's elements go, σ0 stays in the rest.
    const auto [tri, quad]       = cells_of_regions(full, {2});
    const afd::MeshSubset    sub = afd::remove_cells(full, tri, quad);
    dealii::Triangulation<2> tria;
    make_triangulation(sub.mesh, {{wall, {0, 0}}}, tria);
    const afd::ElasticitySolver solver(tria, options_.degree, &sub.mesh);
    afd::ElasticityProblem      p = in_situ;
    p.materials.erase(2);
    p.initial_stress               = afd::initial_stress_from(solver, sigma0);
    c.out_of_balance               = solver.equilibrium(p, p.initial_stress);
    const afd::ElasticSolution sol = solver.solve(p);
    c.n_triangles                  = sub.mesh.n_triangles();
    c.n_dofs                       = solver.n_dofs();
    c.residual_after               = sol.relative_residual;
    c.reaction_total               = sol.reaction_total;
    c.applied_total                = sol.applied_total;

    // Mean inward radial displacement of the wall's nodes.
    const auto u   = solver.vertex_displacements(sol.displacement);
    double     sum = 0;
    for (std::size_t v = 0; v < sub.mesh.n_vertices(); ++v)
      {
        const afd::Point x = sub.mesh.points[v];
        if (std::abs(afd::norm(x) - g.a) > 1e-9 * g.a)
          continue;
        const double ur = -(u[2 * v] * x.x + u[2 * v + 1] * x.y) / afd::norm(x);
        sum += ur;
        c.worst = std::max(c.worst, std::abs(ur / u_exact_ - 1));
        ++c.n_wall_nodes;
      }
    c.u_wall = sum / double(c.n_wall_nodes);
    return c;
  }

  void TunnelExcavation::output_cycle(unsigned cycle, double h_wall, const CycleResult &c)
  {
    const double rel = std::abs(c.u_wall / u_exact_ - 1);
    csv_ << cycle << ',' << c.n_dofs << ',' << c.u_wall << ',' << u_exact_ << ',' << rel << '\n';
    std::cout << "cycle " << cycle << ": h_wall " << h_wall << ", " << c.n_triangles << " cells, " << c.n_dofs
              << " dofs, u_wall " << c.u_wall << " (exact " << u_exact_ << ", error " << 100 * rel << " %)"
              << std::endl;
    notes_ << "cycle " << cycle << ": h_wall " << h_wall << ", " << c.n_triangles << " cells, " << c.n_dofs
           << " dofs; wall nodes " << c.n_wall_nodes << ", u_wall " << c.u_wall << ", rel. error " << rel
           << " (worst node " << c.worst << ")\n"
           << "  in situ on the full mesh: relative residual " << c.before.relative_residual
           << "; after removing the tunnel: " << c.out_of_balance.relative_residual
           << " (the excavation forces); after the solve: " << c.residual_after << "\n"
           << "  reactions of the supports after the solve: (" << c.reaction_total.x << ", "
           << c.reaction_total.y << "), applied loads (" << c.applied_total.x << ", " << c.applied_total.y
           << ")\n";
  }

  void TunnelExcavation::run()
  {
    const Ground &g = ground_;
    csv_.open(options_.out_dir + "/closed_form.csv");
    csv_ << "cycle,n_dofs,u_wall,u_exact,rel_error\n" << std::setprecision(10);
    notes_ << std::setprecision(6) << "tunnel radius " << g.a << ", quadrant " << g.L << " x " << g.L
           << ", p0 = " << g.p0 << ", E = " << g.E << ", nu = " << g.nu << ", degree " << options_.degree
           << "; closed form u = p0 a / (2G) = " << u_exact_ << "\n";
    double h_wall = 0.4;
    for (unsigned cycle = 0; cycle < options_.cycles; ++cycle, h_wall /= 2)
      {
        const afd::Mesh full = graded_mesh(h_wall);
        output_cycle(cycle, h_wall, solve_cycle(full));
        if (cycle == 1)
          write_mesh_svg(full, 6 * g.a, options_.out_dir + "/mesh.svg",
                         "cycle 1 near the tunnel (white: excavated), " + std::to_string(full.n_triangles()) +
                             " triangles");
      }
    std::ofstream(options_.out_dir + "/closed_form.txt") << notes_.str();
    std::cout << notes_.str();
  }

  /// The scenarios by name.
  const std::map<std::string, std::function<int(const Options &)>> &scenarios()
  {
    static const std::map<std::string, std::function<int(const Options &)>> all = {
        {"closed_form",
         [](const Options &o) {
           TunnelExcavation(o).run();
           return 0;
         }},
        {"layered", [](const Options &o) { return run_layered(o.out_dir, o.degree, o.remesh); }},
        {"lined", [](const Options &o) { return run_lined(o.out_dir, o.degree, o.remesh); }}};
    return all;
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  Options                                  options;
  std::string                              scenario = "closed_form";
  std::vector<std::string>                 names;
  for (const auto &[name, run] : scenarios())
    names.push_back(name);
  CLI::App app{"tunnel_excavation: a tunnel excavated in an elastic ground under in-situ stress"};
  app.add_option("--out", options.out_dir, "Output directory (default tunnel_out)");
  app.add_option("--scenario", scenario, "closed_form (default), layered or lined")
      ->check(CLI::IsMember(names));
  app.add_option("--cycles", options.cycles,
                 "closed_form: mesh cycles, h halved on the wall each (default 5)");
  app.add_option("--degree", options.degree, "Element degree (default 2)")->check(CLI::IsMember({1u, 2u}));
  app.add_option("--half-width", options.half_width,
                 "closed_form: quadrant size in tunnel radii (default 20)")
      ->check(afd::positive_number());
  app.add_flag("--remesh", options.remesh, "layered, lined: adaptive remeshing between stages");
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
      std::filesystem::create_directories(options.out_dir);
      return scenarios().at(scenario)(options);
    }
  catch (const afd::Error &e)
    {
      std::cerr << "tunnel_excavation: error: " << e.what() << '\n';
      return 1;
    }
  catch (const std::exception &e)
    {
      std::cerr << "tunnel_excavation: internal error: " << e.what() << '\n';
      return 4;
    }
}
