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
/// Scenarios are functions `int run_<name>(const Options &)` registered in
/// `scenarios()`; the staged ones in layered ground (`layered`, `lined`) are in
/// layered.cpp.

#include <afd/mesher.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/base/mpi.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>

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

  /// The quadrant: ground (region 1) outside the wall arc, tunnel (region 2) inside.
  afd::Domain quadrant(const Ground &g)
  {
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

  /// Element size h_wall on the wall, growing by 0.3 per unit length away from it (up
  /// to 2): density points on rings about the tunnel, so that the four nearest ones of
  /// eq. (1) are always at about the same distance from the wall as the point.
  afd::Mesh graded_mesh(const afd::Mesher &mesher, const Ground &g, double h_wall)
  {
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
    options.bounds    = mesher.domain().bounding_box();
    return mesher.generate(afd::DensitySizeField(density, options)).mesh;
  }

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

  int run_closed_form(const Options &opt)
  {
    Ground g;
    g.L = opt.half_width * g.a;
    const afd::Mesher mesher(quadrant(g));
    const double      u_exact = g.p0 * g.a / (2 * g.shear_modulus());
    std::ofstream     csv(opt.out_dir + "/closed_form.csv");
    csv << "cycle,n_dofs,u_wall,u_exact,rel_error\n" << std::setprecision(10);
    std::ostringstream notes;
    notes << std::setprecision(6) << "tunnel radius " << g.a << ", quadrant " << g.L << " x " << g.L
          << ", p0 = " << g.p0 << ", E = " << g.E << ", nu = " << g.nu << ", degree " << opt.degree
          << "; closed form u = p0 a / (2G) = " << u_exact << "\n";
    double h_wall = 0.4;
    for (unsigned cycle = 0; cycle < opt.cycles; ++cycle, h_wall /= 2)
      {
        const afd::Mesh full = graded_mesh(mesher, g, h_wall);

        // In situ: σ0 on the full mesh is in equilibrium (no displacement to start from).
        afd::ElasticityProblem in_situ;
        in_situ.materials[1]            = {g.E, g.nu};
        in_situ.materials[2]            = {g.E, g.nu};
        in_situ.boundary_fixities       = {{bottom, afd::fix_y, {}},
                                           {left, afd::fix_x, {}},
                                           {far_right, afd::fix_x | afd::fix_y, {}},
                                           {far_top, afd::fix_x | afd::fix_y, {}}};
        const auto               sigma0 = [&](afd::Point) { return afd::Stress{{-g.p0, -g.p0, 0}}; };
        dealii::Triangulation<2> full_tria;
        make_triangulation(full, {{wall, {0, 0}}}, full_tria);
        const afd::ElasticitySolver  full_solver(full_tria, opt.degree, &full);
        const afd::EquilibriumReport before =
            full_solver.equilibrium(in_situ, afd::initial_stress_from(full_solver, sigma0));

        // Excavation: the tunnel's elements go, σ0 stays in the rest.
        const auto [tri, quad]       = cells_of_regions(full, {2});
        const afd::MeshSubset    sub = afd::remove_cells(full, tri, quad);
        dealii::Triangulation<2> tria;
        make_triangulation(sub.mesh, {{wall, {0, 0}}}, tria);
        const afd::ElasticitySolver solver(tria, opt.degree, &sub.mesh);
        afd::ElasticityProblem      p = in_situ;
        p.materials.erase(2);
        p.initial_stress                            = afd::initial_stress_from(solver, sigma0);
        const afd::EquilibriumReport out_of_balance = solver.equilibrium(p, p.initial_stress);
        const afd::ElasticSolution   sol            = solver.solve(p);

        // Mean inward radial displacement of the wall's nodes.
        const auto  u   = solver.vertex_displacements(sol.displacement);
        double      sum = 0, worst = 0;
        std::size_t n = 0;
        for (std::size_t v = 0; v < sub.mesh.n_vertices(); ++v)
          {
            const afd::Point x = sub.mesh.points[v];
            if (std::abs(afd::norm(x) - g.a) > 1e-9 * g.a)
              continue;
            const double ur = -(u[2 * v] * x.x + u[2 * v + 1] * x.y) / afd::norm(x);
            sum += ur;
            worst = std::max(worst, std::abs(ur / u_exact - 1));
            ++n;
          }
        const double u_wall = sum / double(n), rel = std::abs(u_wall / u_exact - 1);
        csv << cycle << ',' << solver.n_dofs() << ',' << u_wall << ',' << u_exact << ',' << rel << '\n';
        std::cout << "cycle " << cycle << ": h_wall " << h_wall << ", " << sub.mesh.n_triangles()
                  << " cells, " << solver.n_dofs() << " dofs, u_wall " << u_wall << " (exact " << u_exact
                  << ", error " << 100 * rel << " %)" << std::endl;
        notes << "cycle " << cycle << ": h_wall " << h_wall << ", " << sub.mesh.n_triangles() << " cells, "
              << solver.n_dofs() << " dofs; wall nodes " << n << ", u_wall " << u_wall << ", rel. error "
              << rel << " (worst node " << worst << ")\n"
              << "  in situ on the full mesh: relative residual " << before.relative_residual
              << "; after removing the tunnel: " << out_of_balance.relative_residual
              << " (the excavation forces); after the solve: " << sol.relative_residual << "\n"
              << "  reactions of the supports after the solve: (" << sol.reaction_total.x << ", "
              << sol.reaction_total.y << "), applied loads (" << sol.applied_total.x << ", "
              << sol.applied_total.y << ")\n";
        if (cycle == 1)
          write_mesh_svg(full, 6 * g.a, opt.out_dir + "/mesh.svg",
                         "cycle 1 near the tunnel (white: excavated), " + std::to_string(full.n_triangles()) +
                             " triangles");
      }
    std::ofstream(opt.out_dir + "/closed_form.txt") << notes.str();
    std::cout << notes.str();
    return 0;
  }

  /// The scenarios by name.
  const std::map<std::string, std::function<int(const Options &)>> &scenarios()
  {
    static const std::map<std::string, std::function<int(const Options &)>> all = {
        {"closed_form", run_closed_form},
        {"layered", [](const Options &o) { return run_layered(o.out_dir, o.degree, o.remesh); }},
        {"lined", [](const Options &o) { return run_lined(o.out_dir, o.degree, o.remesh); }}};
    return all;
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  Options                                  opt;
  std::string                              which = "closed_form";
  for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg == "--out" && i + 1 < argc)
        opt.out_dir = argv[++i];
      else if (arg == "--scenario" && i + 1 < argc)
        which = argv[++i];
      else if (arg == "--cycles" && i + 1 < argc)
        opt.cycles = unsigned(std::stoul(argv[++i]));
      else if (arg == "--half-width" && i + 1 < argc)
        opt.half_width = std::stod(argv[++i]);
      else if (arg == "--degree" && i + 1 < argc)
        opt.degree = unsigned(std::stoul(argv[++i]));
      else if (arg == "--remesh")
        opt.remesh = true;
      else
        {
          std::cerr
              << "usage: tunnel_excavation [--out DIR] [--scenario NAME] [--cycles N] [--degree 1|2]\n       "
                 "                  [--half-width L (quadrant size in tunnel radii, default 20)]\n"
                 "                         [--remesh (layered, lined: adaptive remeshing between stages)]\n"
                 "scenarios:";
          for (const auto &[name, run] : scenarios())
            std::cerr << ' ' << name;
          std::cerr << '\n';
          return 2;
        }
    }
  const auto it = scenarios().find(which);
  if (it == scenarios().end())
    {
      std::cerr << "tunnel_excavation: no scenario " << which << '\n';
      return 2;
    }
  std::filesystem::create_directories(opt.out_dir);
  return it->second(opt);
}
