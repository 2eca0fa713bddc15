/// @file layered.cpp
/// Scenario `layered`: the three-layer ground of examples/analysis_tunnel/input.json
/// (40 m wide, 30 m deep; made ground over stiff clay over dense sand; a 20 kPa strip
/// load on the surface; fixed base, rollers on the sides), with a tunnel of radius
/// 3 m at depth 15 m excavated in two stages: the top heading (upper half), then the
/// bench (lower half). Both outlines are constraints of the mesh (§7 of the paper:
/// the stages are superimposed domains), so every stage is a set of whole elements
/// (compute_stage_sets).
///
/// Staging, as in part 1: a stage removes the elements of its set from the mesh
/// (afd::remove_cells), it neither switches them off with FE_Nothing nor remeshes.
/// Why: the stage outline already is a mesh edge, so after removal the remaining
/// elements keep their nodes, their quadrature points and so their stresses one to
/// one (found through MeshSubset's cell map), no stress has to be interpolated; and
/// the solver sees no degree of freedom in the void (FE_Nothing would need an
/// hp::FECollection with a void element on every cell of a later stage).
///
/// - Stage 0 (in situ). σ0 = geostatic stress of the input (σ_v = −Σ γ_i Δz_i,
///   σ_h = K0 σ_v) at the quadrature points; gravity γ of each material as
///   consistent nodal forces; the surface load. σ0 balances gravity, but not the
///   strip load, which the geostatic formula ignores (and a transferred or
///   user-given σ0 would not be exact either). So stage 0 solves once with σ0 as initial
///   stress, keeps the resulting stress as the in-situ state, and resets the
///   displacement to zero: settlements are measured from the ground as it stands
///   before the tunnel, as a site survey would.
/// - Stage k = 1, 2. The elements of stage set k−1 go; the others keep their stress.
///   The excavation forces need no extra code: the internal forces −∫ B^T σ of the
///   remaining elements no longer balance gravity and the loads on the new free
///   boundary, and that out-of-balance force (the traction −σ·n of the removed
///   ground, the wall unloaded) is what the solve applies. The displacement
///   increment is added to the total, the new total stress carried on.
///
/// Between the stages the mesh is NOT remeshed adaptively (see README: a remesh
/// would carry the stress by transfer_point_field and re-equilibrate it).
///
/// Output: DIR/stages.csv (`stage,x,u_x,u_y,settlement`: the ground-surface nodes
/// after each excavation stage, displacements accumulated since stage 0, settlement
/// = −u_y, metres), DIR/stages.txt (equilibrium and reaction figures per stage), and
/// DIR/layered_stage<k>_{mesh,displacement,stress}.svg.

#include <afd/analysis.h>
#include <afd/io.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#ifndef AFD_LAYERED_TUNNEL_INPUT
#  define AFD_LAYERED_TUNNEL_INPUT "examples/analysis_tunnel/input.json"
#endif

namespace
{
  /// Unit weight "gamma" of a material's properties (0 when absent). The properties
  /// object is passed on verbatim by the reader; one number is all we need from it.
  double unit_weight(const afd::MaterialSpec &m)
  {
    const std::string &s   = m.properties_json;
    const auto         key = s.find("\"gamma\"");
    if (key == std::string::npos)
      return 0.0;
    const auto colon = s.find(':', key);
    return colon == std::string::npos ? 0.0 : std::strtod(s.c_str() + colon + 1, nullptr);
  }

  /// The state of the ground after a stage, on the mesh of that stage.
  struct StageState
  {
    afd::Mesh mesh;
    /// Vertex of the stage-0 mesh of every vertex (the analysis model is numbered so).
    std::vector<afd::VertexId> full_vertex;
    /// Triangle of the stage-0 mesh of every triangle (the stage sets are numbered so).
    std::vector<afd::TriangleId> full_triangle;
    /// Total stress at the solver's quadrature points, and those points.
    std::vector<std::vector<afd::Stress>> stress;
    std::vector<std::vector<afd::Point>>  points;
    /// Total displacement of every node since the end of stage 0.
    std::vector<afd::Point> displacement;
  };

  /// Fixities and loads of the analysis model on the mesh of a stage, plus gravity of
  /// the elements that are there. Gravity is a consistent nodal load: the solver's
  /// 6-node triangles are straight-sided (MappingFE ignores manifolds), on which
  /// ∫ N_i dx is A/3 for each midside node and 0 for the corners (A/3 for the corners
  /// of 3-node triangles).
  afd::ElasticityProblem stage_problem(const afd::ElasticityProblem &full, const StageState &s,
                                       const std::map<int, double> &gamma, std::size_t n_full_vertices)
  {
    afd::ElasticityProblem p;
    p.materials = full.materials;
    std::vector<afd::VertexId> local(n_full_vertices, afd::invalid_index);
    for (std::size_t v = 0; v < s.full_vertex.size(); ++v)
      local[s.full_vertex[v]] = afd::VertexId(v);
    for (const afd::NodalFixity &f : full.nodal_fixities)
      if (local[f.node] != afd::invalid_index)
        p.nodal_fixities.push_back({local[f.node], f.components, f.value});
    p.nodal_forces.assign(s.mesh.n_vertices(), afd::Point{0, 0});
    for (std::size_t v = 0; v < full.nodal_forces.size(); ++v)
      if (local[v] != afd::invalid_index)
        p.nodal_forces[local[v]] = full.nodal_forces[v];
    const afd::Mesh &m = s.mesh;
    for (std::size_t t = 0; t < m.n_triangles(); ++t)
      {
        const afd::Point a = m.vertex(afd::TriangleId(t), 0), b = m.vertex(afd::TriangleId(t), 1),
                         c = m.vertex(afd::TriangleId(t), 2);
        const double w = gamma.at(m.triangle_region[t]) * afd::cross(b - a, c - a) / 6.0; // γ A / 3
        const bool quadratic = !m.element_order.empty() && m.element_order[t] == 2;
        for (int k = 0; k < 3; ++k)
          p.nodal_forces[quadratic ? m.triangle_midside[3 * t + k] : m.triangles[3 * t + k]].y -= w;
      }
    return p;
  }

  // --- pictures --------------------------------------------------------------------------

  /// A blue – white – red scale for t in [0, 1].
  std::string colour(double t)
  {
    t = std::clamp(t, 0.0, 1.0);
    const double r = t < 0.5 ? 2 * t : 1.0, g = t < 0.5 ? 2 * t : 2 * (1 - t), b = t < 0.5 ? 1.0 : 2 * (1 - t);
    auto to = [](double x) { return int(std::lround(40 + 215 * x)); };
    std::ostringstream s;
    s << "rgb(" << to(r) << ',' << to(g) << ',' << to(b) << ')';
    return s.str();
  }

  /// The mesh of a stage with one value per triangle as colour (or the regions when
  /// `values` is empty), the excavated outline left white.
  void write_stage_svg(const afd::Mesh &mesh, const std::vector<double> &values, const std::string &path,
                       const std::string &title, const std::string &unit)
  {
    const double width = 40, height = 30, scale = 22, margin = 20, top = 40;
    double       lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : values)
      lo = std::min(lo, v), hi = std::max(hi, v);
    std::ofstream out(path);
    out << std::fixed << std::setprecision(2) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
        << width * scale + 2 * margin << "\" height=\"" << height * scale + top + margin + (values.empty() ? 0 : 30)
        << "\" font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        << "<text x=\"" << margin << "\" y=\"24\">" << title << "</text>\n<g stroke=\"#1f3b5a\" stroke-width=\""
        << (values.empty() ? 0.4 : 0.15) << "\">\n";
    const char *region_fill[] = {"#ffffff", "#d9c27a", "#a9876b", "#c9b8a0"};
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        const std::string fill =
          values.empty() ? region_fill[std::clamp(mesh.triangle_region[t], 0, 3)]
                         : colour(hi > lo ? (values[t] - lo) / (hi - lo) : 0.5);
        out << "<polygon fill=\"" << fill << "\" points=\"";
        for (int k = 0; k < 3; ++k)
          {
            const afd::Point p = mesh.vertex(afd::TriangleId(t), k);
            out << margin + p.x * scale << ',' << top + (height - p.y) * scale << ' ';
          }
        out << "\"/>\n";
      }
    out << "</g>\n";
    if (!values.empty())
      {
        const double y = top + height * scale + 8;
        for (int i = 0; i < 20; ++i)
          out << "<rect x=\"" << margin + 160 + 12 * i << "\" y=\"" << y << "\" width=\"12\" height=\"14\" fill=\""
              << colour((i + 0.5) / 20) << "\"/>\n";
        out << std::setprecision(4) << std::defaultfloat << "<text x=\"" << margin << "\" y=\"" << y + 12 << "\">"
            << lo << "</text><text x=\"" << margin + 410 << "\" y=\"" << y + 12 << "\">" << hi << ' ' << unit
            << "</text>\n";
      }
    out << "</svg>\n";
  }

  /// Pictures of a stage: regions, |u| (mean of the corners) and σ_yy (mean over the
  /// quadrature points) per triangle.
  void write_stage_pictures(const StageState &s, const std::vector<afd::Point> &u, unsigned stage,
                            const std::string &label, const std::string &dir)
  {
    const std::string base = dir + "/layered_stage" + std::to_string(stage) + "_";
    write_stage_svg(s.mesh, {}, base + "mesh.svg",
                    "stage " + std::to_string(stage) + " (" + label + "): " + std::to_string(s.mesh.n_triangles()) +
                      " triangles",
                    "");
    std::vector<double> magnitude(s.mesh.n_triangles()), syy(s.mesh.n_triangles());
    for (std::size_t t = 0; t < s.mesh.n_triangles(); ++t)
      {
        for (int k = 0; k < 3; ++k)
          magnitude[t] += afd::norm(u[s.mesh.triangles[3 * t + k]]) / 3;
        for (const afd::Stress &q : s.stress[t])
          syy[t] += q[1] / double(s.stress[t].size());
      }
    write_stage_svg(s.mesh, magnitude, base + "displacement.svg",
                    "stage " + std::to_string(stage) + ": |u| " +
                      (stage == 0 ? "of the in-situ solve (reset to zero afterwards)" : "since stage 0"),
                    "m");
    write_stage_svg(s.mesh, syy, base + "stress.svg",
                    "stage " + std::to_string(stage) + ": total vertical stress sigma_yy (tension positive)", "kPa");
  }

  /// Displacement of every mesh node (corners and midside nodes).
  std::vector<afd::Point> node_displacements(const afd::ElasticitySolver &solver, const dealii::Vector<double> &u,
                                             const afd::Mesh &mesh)
  {
    std::vector<afd::Point> out(mesh.n_vertices(), afd::Point{0, 0});
    std::vector<bool>       used(mesh.n_vertices(), false);
    for (afd::VertexId v : mesh.triangles)
      used[v] = true;
    for (afd::VertexId v : mesh.triangle_midside)
      used[v] = true;
    for (std::size_t v = 0; v < out.size(); ++v)
      if (used[v])
        out[v] = solver.node_displacement(u, afd::VertexId(v));
    return out;
  }
} // namespace

int run_layered(const std::string &out_dir, unsigned degree)
{
  afd::InputModel in = afd::read_json(AFD_LAYERED_TUNNEL_INPUT);
  // The element order follows the solver's degree (as afdmesh --order does).
  in.analysis.default_order = int(degree);
  for (afd::MaterialSpec &m : in.analysis.materials)
    m.order = int(degree);
  std::map<int, double> gamma;
  for (const afd::MaterialSpec &m : in.analysis.materials)
    gamma[m.region] = unit_weight(m);

  afd::DensityFieldOptions size_options = in.density_options;
  size_options.bounds                   = in.domain.bounding_box();
  const afd::Mesher mesher(in.domain);
  StageState        state;
  state.mesh = mesher.generate(afd::DensitySizeField(in.density, size_options)).mesh;
  afd::make_higher_order(state.mesh, mesher.domain(), in.analysis);
  const afd::AnalysisModel     model = afd::interpolate_analysis(state.mesh, mesher.domain(), in.analysis);
  const afd::ElasticityProblem full  = afd::problem_from_analysis(in.analysis, model);
  const afd::Mesh              full_mesh = state.mesh;
  for (std::size_t v = 0; v < state.mesh.n_vertices(); ++v)
    state.full_vertex.push_back(afd::VertexId(v));
  for (std::size_t t = 0; t < state.mesh.n_triangles(); ++t)
    state.full_triangle.push_back(afd::TriangleId(t));

  double surface = -std::numeric_limits<double>::infinity();
  for (const afd::Point &p : state.mesh.points)
    surface = std::max(surface, p.y);

  std::ofstream csv(out_dir + "/stages.csv");
  csv << "stage,x,u_x,u_y,settlement\n" << std::setprecision(8);
  std::ostringstream notes;
  notes << std::setprecision(5) << "layered ground, " << state.mesh.n_triangles() << " triangles, degree " << degree
        << "; stages: 0 in situ";
  for (const afd::StageSet &set : model.stages)
    notes << ", " << set.name << " (" << set.elements.size() << " elements)";
  notes << "\n";
  int failures = 0;

  for (unsigned stage = 0; stage <= model.stages.size(); ++stage)
    {
      std::vector<std::vector<afd::Stress>> carried;
      if (stage > 0)
        {
          // Remove the stage set's elements; the others keep their stress point by point.
          const afd::StageSet &set = model.stages[stage - 1];
          std::vector<bool>    in_set(full_mesh.n_triangles(), false), remove(state.mesh.n_triangles(), false);
          for (afd::TriangleId t : set.elements)
            in_set[t] = true;
          std::size_t n_removed = 0;
          for (std::size_t t = 0; t < remove.size(); ++t)
            if (in_set[state.full_triangle[t]])
              remove[t] = true, ++n_removed;
          if (n_removed != set.elements.size())
            {
              notes << "  stage " << stage << ": only " << n_removed << " of the stage set's " << set.elements.size()
                    << " elements are still there\n";
              ++failures;
            }
          const afd::MeshSubset sub = afd::remove_cells(state.mesh, remove);
          StageState            next;
          next.mesh = sub.mesh;
          next.full_vertex.assign(sub.mesh.n_vertices(), afd::invalid_index);
          next.displacement.assign(sub.mesh.n_vertices(), afd::Point{0, 0});
          for (std::size_t v = 0; v < sub.vertex_map.size(); ++v)
            if (sub.vertex_map[v] != afd::invalid_index)
              {
                next.full_vertex[sub.vertex_map[v]]  = state.full_vertex[v];
                next.displacement[sub.vertex_map[v]] = state.displacement[v];
              }
          for (afd::TriangleId t : sub.triangle_origin)
            {
              next.full_triangle.push_back(state.full_triangle[t]);
              carried.push_back(state.stress[t]);
              next.points.push_back(state.points[t]);
            }
          state = std::move(next);
        }

      dealii::Triangulation<2> tria;
      afd::to_dealii(state.mesh, tria);
      const afd::ElasticitySolver solver(tria, degree, &state.mesh);
      afd::ElasticityProblem      p = stage_problem(full, state, gamma, full_mesh.n_vertices());
      if (stage == 0)
        p.initial_stress = afd::initial_stress_from(
          solver, [&](afd::Point x) { return afd::Stress(in.analysis.initial_stress.at(x)); });
      else
        {
          // Same cells, same quadrature: match the points within each cell (the cell's
          // vertex order, hence its point order, may differ on the new mesh).
          p.initial_stress.resize(carried.size());
          for (std::size_t c = 0; c < carried.size(); ++c)
            for (const afd::Point &x : solver.quadrature_points()[c])
              {
                std::size_t best = 0;
                for (std::size_t q = 1; q < state.points[c].size(); ++q)
                  if (afd::norm(state.points[c][q] - x) < afd::norm(state.points[c][best] - x))
                    best = q;
                p.initial_stress[c].push_back(carried[c][best]);
              }
        }
      const afd::EquilibriumReport before = solver.equilibrium(p, p.initial_stress);
      std::ostringstream           gravity_note;
      if (stage == 0)
        {
          // How well the geostatic σ0 balances gravity alone (no strip load).
          afd::ElasticityProblem gravity_only = p;
          afd::ElasticityProblem no_loads     = full;
          std::fill(no_loads.nodal_forces.begin(), no_loads.nodal_forces.end(), afd::Point{0, 0});
          gravity_only.nodal_forces = stage_problem(no_loads, state, gamma, full_mesh.n_vertices()).nodal_forces;
          const afd::EquilibriumReport g = solver.equilibrium(gravity_only, p.initial_stress);
          gravity_note << std::setprecision(5) << "  geostatic stress against gravity alone: relative residual "
                       << g.relative_residual << "\n";
        }
      const afd::ElasticSolution   sol    = solver.solve(p);
      const std::vector<afd::Point> du    = node_displacements(solver, sol.displacement, state.mesh);
      state.stress = sol.stress;
      state.points = solver.quadrature_points();
      double du_max = 0;
      for (const afd::Point &d : du)
        du_max = std::max(du_max, afd::norm(d));
      if (stage == 0)
        state.displacement.assign(state.mesh.n_vertices(), afd::Point{0, 0}); // reset: the survey's zero
      else
        for (std::size_t v = 0; v < du.size(); ++v)
          state.displacement[v] = state.displacement[v] + du[v];

      // The surface trough, and the balance of the supports against the loads.
      std::vector<std::pair<double, afd::Point>> trough;
      for (std::size_t v = 0; v < state.mesh.n_vertices(); ++v)
        if (std::abs(state.mesh.points[v].y - surface) < 1e-9 * surface)
          trough.emplace_back(state.mesh.points[v].x, state.displacement[v]);
      std::sort(trough.begin(), trough.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
      double max_settlement = 0, x_max = 0;
      for (const auto &[x, u] : trough)
        {
          if (stage > 0)
            csv << stage << ',' << x << ',' << u.x << ',' << u.y << ',' << -u.y << '\n';
          if (-u.y > max_settlement)
            max_settlement = -u.y, x_max = x;
        }
      const afd::Point imbalance = sol.reaction_total + sol.applied_total;
      const double     balance   = afd::norm(imbalance) / afd::norm(sol.applied_total);
      if (!(balance < 1e-8))
        ++failures;
      const std::string label = stage == 0 ? "in situ" : model.stages[stage - 1].name;
      notes << "stage " << stage << " (" << label << "): " << state.mesh.n_triangles() << " triangles, "
            << solver.n_dofs() << " dofs\n"
            << gravity_note.str() << "  before the solve: relative residual " << before.relative_residual << " (|r| " << before.residual_norm
            << " kN/m against |f| " << before.load_norm << ")\n"
            << "  after: relative residual " << sol.relative_residual << "; applied (" << sol.applied_total.x << ", "
            << sol.applied_total.y << ") kN/m, reactions (" << sol.reaction_total.x << ", " << sol.reaction_total.y
            << "), |sum| / |applied| = " << balance << "\n"
            << "  largest displacement of the solve " << du_max << " m"
            << (stage == 0 ? " (reset to zero)" : "") << "; surface: " << trough.size() << " nodes, max settlement "
            << max_settlement << " m at x = " << x_max << "\n";
      std::cout << "stage " << stage << " (" << label << "): " << state.mesh.n_triangles() << " triangles, max settlement "
                << max_settlement << " m at x = " << x_max << ", reaction balance " << balance << std::endl;
      write_stage_pictures(state, stage == 0 ? du : state.displacement, stage, label, out_dir);
    }
  std::ofstream(out_dir + "/stages.txt") << notes.str();
  std::cout << notes.str();
  return failures == 0 ? 0 : 1;
}
