// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file layered.cpp
/// Staged excavation and construction in layered ground: scenarios `layered` and
/// `lined`, with or without adaptive remeshing between the stages (`--remesh`).
///
/// Scenario `layered`: the three-layer ground of examples/analysis_tunnel/input.json
/// (40 m wide, 30 m deep; made ground over stiff clay over dense sand; a 20 kPa strip
/// load on the surface; fixed base, rollers on the sides), with a tunnel of radius
/// 3 m at depth 15 m excavated in two stages: the top heading (upper half), then the
/// bench (lower half). Scenario `lined` (lined_tunnel.json): the same ground and
/// tunnel with a 0.3 m lining built in two construct stages, the crown lining after
/// the heading and the invert lining after the bench. Every stage outline is a
/// constraint of the mesh (§7 of the paper: the stages are superimposed domains), so
/// every stage is a set of whole elements (compute_stage_sets).
///
/// Staging: a stage removes the elements of its set from the mesh, or adds them
/// (afd::in_model_after, afd::remove_cells); it neither switches them off with
/// FE_Nothing nor remeshes. Why: the stage outline already is a mesh edge, so the
/// elements that stay keep their nodes, their quadrature points and so their
/// stresses one to one (found through MeshSubset's cell map), no stress has to be
/// interpolated; and the solver sees no degree of freedom in the void (FE_Nothing
/// would need an hp::FECollection with a void element on every cell of a later stage).
///
/// - Stage 0 (in situ). σ0 = geostatic stress of the input (σ_v = −Σ γ_i Δz_i,
///   σ_h = K0 σ_v) at the quadrature points; gravity γ of each material as a body
///   force; the surface load. σ0 balances gravity, but not the strip load, which the
///   geostatic formula ignores (and a transferred or user-given σ0 would not be
///   exact either). So stage 0 solves once with σ0 as initial stress, keeps the
///   resulting stress as the in-situ state, and resets the displacement to zero:
///   settlements are measured from the ground as it stands before the tunnel, as a
///   site survey would. Elements whose first stage is a construct stage are void
///   from the start.
/// - Stage k ≥ 1, excavation. The elements of stage set k−1 go; the others keep their
///   stress. The excavation forces need no extra code: the internal forces −∫ B^T σ
///   of the remaining elements no longer balance gravity and the loads on the new
///   free boundary, and that out-of-balance force (the traction −σ·n of the removed
///   ground, the wall unloaded) is what the solve applies.
/// - Stage k ≥ 1, construction. The elements of the set come in with their own
///   material (the stage's "material", the lining's region 4), stress-free at installation; their gravity is
///   the out-of-balance force of the stage. Their new nodes start from zero
///   displacement (the lining is built in the deformed opening).
///   The displacement increment of a stage is added to the total, the new total
///   stress carried on.
/// - With `--remesh`, after every stage but the in-situ one and the last: the energy
///   norm of σ* − σ_h of the total stress per element (σ* its patch recovery, region
///   by region; the geostatic part is linear in each layer and recovered exactly, so
///   what is measured is the error of the stage solves), the error → size rule of error_estimators with the
///   current element count as budget, a new mesh of the domain (the stage outlines
///   are constraints of every mesh, so the excavated parts are void by the same stage
///   sets and the next stage's set is exact) less the parts excavated for good (void
///   now and added by no later stage): one hole seed in each (afd::points_inside_parts),
///   so that nothing is meshed there; the parts a later construct stage fills stay
///   meshed and void until then. The total stress transferred
///   with afd::transfer_point_field_by_region, the displacement with the
///   FieldEvaluator (the quadratic interpolant of the old mesh), and then
///   re-equilibration: the transferred σ̃ is not in equilibrium on the new mesh, so
///   K Δu = f − ∫ B^T σ̃ is solved with the same fixities (ElasticitySolver::solve with
///   σ̃ as initial stress), σ = σ̃ + C ε(Δu), u += Δu. Stage 0 is not remeshed: its
///   solution (the strip load) says nothing about the tunnel, for which the input's
///   density points already grade the first mesh.
///
/// Output: DIR/stages.csv (`stage,x,u_x,u_y,settlement`: the ground-surface nodes
/// after each stage, displacements accumulated since stage 0, settlement = −u_y,
/// metres), DIR/stages.txt (equilibrium, reaction and stage-set figures per stage),
/// DIR/<scenario>_stage<k>_{mesh,displacement,stress,mesh_near,stress_near}.svg
/// (`_near`: the 12 m × 12 m about the tunnel), and with --remesh
/// DIR/remesh.csv (`after_stage,n_triangles,n_dofs,estimate,residual_transferred,
/// residual_after,du_max,du_surface_max,seconds,residual_recovered,void_parts`:
/// residual_recovered is σ* on the old mesh, the fit without the change of mesh;
/// void_parts the parts excavated for good that the new mesh leaves out) and
/// DIR/<scenario>_remesh<k>_{mesh,mesh_near,reequilibration,reequilibration_near}.svg.

#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/timer.h>
#include <afd/error_estimators/size_from_error.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/field_transfer.h>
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
#define AFD_LAYERED_TUNNEL_INPUT "examples/analysis_tunnel/input.json"
#endif
#ifndef AFD_LINED_TUNNEL_INPUT
#define AFD_LINED_TUNNEL_INPUT "examples/tunnel_excavation/lined_tunnel.json"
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

  /// What a staged run is made of.
  struct StagedRun
  {
    std::string input; ///< the JSON input
    std::string name;  ///< scenario, the prefix of the pictures
    unsigned    degree = 2;
    bool        remesh = false;
  };

  /// One mesh of the whole domain, the void stage regions included (stage 0's, or a
  /// remesh), with the analysis model interpolated on it.
  struct Generation
  {
    afd::Mesh              mesh;
    afd::AnalysisModel     model;
    afd::ElasticityProblem problem; ///< materials, fixities and loads by node of `mesh`
    /// One point in each part excavated for good that `mesh` leaves out (hole seeds
    /// of the domain it was meshed from; none for stage 0's mesh).
    std::vector<afd::Point> hole_seeds;
  };

  Generation make_generation(afd::Mesh mesh, const afd::Mesher &mesher, const afd::InputModel &in)
  {
    Generation g;
    afd::make_higher_order(mesh, mesher.domain(), in.analysis);
    g.model   = afd::interpolate_analysis(mesh, mesher.domain(), in.analysis);
    g.problem = afd::problem_from_analysis(in.analysis, g.model);
    g.mesh    = std::move(mesh);
    return g;
  }

  /// The ground in the model after a stage, on a generation's mesh.
  struct StageState
  {
    afd::Mesh mesh;
    /// Vertex and triangle of the generation's mesh of every vertex and triangle (the
    /// analysis model and the stage sets are numbered so).
    std::vector<afd::VertexId>   full_vertex;
    std::vector<afd::TriangleId> full_triangle;
    /// Total stress at the solver's quadrature points, those points and their weights.
    std::vector<std::vector<afd::Stress>> stress;
    std::vector<std::vector<afd::Point>>  points;
    std::vector<std::vector<double>>      weights;
    /// Total displacement of every node since the end of stage 0.
    std::vector<afd::Point> displacement;
  };

  /// The elements in the model after the first n_done stages of generation g; those a
  /// construct stage added take its material (the input's "material" of the stage).
  /// Stress and displacement left empty.
  StageState model_after(const Generation &g, std::size_t n_done)
  {
    const std::vector<afd::StageSet> &sets = g.model.stages;
    const std::vector<bool>           in   = afd::in_model_after(sets, g.mesh.n_triangles(), n_done);
    std::vector<bool>                 drop(in.size());
    for (std::size_t t = 0; t < in.size(); ++t)
      drop[t] = !in[t];
    afd::Mesh full = g.mesh;
    for (std::size_t k = 0; k < std::min(n_done, sets.size()); ++k)
      if (sets[k].action == afd::StageSpec::Action::construct && sets[k].material)
        for (const afd::TriangleId t : sets[k].elements)
          full.triangle_region[t] = *sets[k].material;
    const afd::MeshSubset sub = afd::remove_cells(full, drop);
    StageState            s;
    s.mesh = sub.mesh;
    s.full_vertex.assign(sub.mesh.n_vertices(), afd::invalid_index);
    for (std::size_t v = 0; v < sub.vertex_map.size(); ++v)
      if (sub.vertex_map[v] != afd::invalid_index)
        s.full_vertex[sub.vertex_map[v]] = afd::VertexId(v);
    s.full_triangle = sub.triangle_origin;
    s.displacement.assign(sub.mesh.n_vertices(), afd::Point{0, 0});
    return s;
  }

  /// Fixities and loads of the analysis model on the mesh of a stage, and gravity of
  /// every material as a body force.
  afd::ElasticityProblem stage_problem(const Generation &g, const StageState &s,
                                       const std::map<int, double> &gamma)
  {
    afd::ElasticityProblem        p;
    const afd::ElasticityProblem &full = g.problem;
    p.materials                        = full.materials;
    std::vector<afd::VertexId> local(g.mesh.n_vertices(), afd::invalid_index);
    for (std::size_t v = 0; v < s.full_vertex.size(); ++v)
      local[s.full_vertex[v]] = afd::VertexId(v);
    for (const afd::NodalFixity &f : full.nodal_fixities)
      if (local[f.node] != afd::invalid_index)
        p.nodal_fixities.push_back({local[f.node], f.components, f.value});
    p.nodal_forces.assign(s.mesh.n_vertices(), afd::Point{0, 0});
    for (std::size_t v = 0; v < full.nodal_forces.size(); ++v)
      if (local[v] != afd::invalid_index)
        p.nodal_forces[local[v]] = full.nodal_forces[v];
    for (const auto &[region, w] : gamma)
      p.body_forces[region] = afd::Point{0, -w};
    return p;
  }

  double area(const afd::Mesh &m, const std::vector<afd::TriangleId> &triangles)
  {
    double a = 0;
    for (const afd::TriangleId t : triangles)
      a += 0.5 * afd::cross(m.vertex(t, 1) - m.vertex(t, 0), m.vertex(t, 2) - m.vertex(t, 0));
    return a;
  }

  /// The ground's true area on state s of generation g: the area of its triangles plus,
  /// on every edge of its boundary that lies on a curved segment of `d`, the area
  /// between the chord and the curve (afd::curve_piece_bulge), with the sign of the
  /// side the ground is on. The triangles' own area depends on the chords, hence on the
  /// mesh: a mesh twice as fine along the heading's arc (radius 3 m) has 0.018 m² less
  /// ground (π h² / 12 for h = 0.3 against 0.15).
  double curved_area(const Generation &g, const StageState &s, const afd::Domain &d)
  {
    std::map<std::pair<afd::VertexId, afd::VertexId>, afd::SegmentId> on_segment;
    for (const afd::BoundaryEdge &e : g.mesh.boundary_edges)
      on_segment[std::minmax(e.a, e.b)] = e.segment;
    std::map<std::pair<afd::VertexId, afd::VertexId>, int> n_sides; // directed edge a→b: +1, b→a: −1
    std::map<std::pair<afd::VertexId, afd::VertexId>, int> n_uses;
    double                                                 a = area(g.mesh, s.full_triangle);
    for (const afd::TriangleId t : s.full_triangle)
      for (int k = 0; k < 3; ++k)
        {
          const afd::VertexId u = g.mesh.triangles[3 * t + k], v = g.mesh.triangles[3 * t + (k + 1) % 3];
          ++n_uses[std::minmax(u, v)];
          n_sides[std::minmax(u, v)] += u < v ? 1 : -1;
        }
    for (const auto &[edge, uses] : n_uses)
      {
        const auto seg = on_segment.find(edge);
        if (uses != 1 || seg == on_segment.end() || seg->second >= d.segments.size() ||
            d.segments[seg->second].curve >= d.curves.size())
          continue;
        // The edge as the ground's triangle runs it (the ground on its left).
        const bool          forward = n_sides[edge] > 0;
        const afd::VertexId u = forward ? edge.first : edge.second, v = forward ? edge.second : edge.first;
        const double        su = afd::arc_length_on_segment(d, seg->second, g.mesh.points[u]);
        const double        sv = afd::arc_length_on_segment(d, seg->second, g.mesh.points[v]);
        // A piece bulging to the right of u → v (positive) is ground the chord leaves out.
        a += afd::curve_piece_bulge(d.curves[d.segments[seg->second].curve], su, sv);
      }
    return a;
  }

  std::vector<afd::TriangleId> all_triangles(const afd::Mesh &m)
  {
    std::vector<afd::TriangleId> t(m.n_triangles());
    for (std::size_t i = 0; i < t.size(); ++i)
      t[i] = afd::TriangleId(i);
    return t;
  }

  /// Stresses at the quadrature points as a CellPointField (3 components).
  afd::CellPointField point_field(const std::vector<std::vector<afd::Point>>  &points,
                                  const std::vector<std::vector<afd::Stress>> &stress)
  {
    afd::CellPointField f;
    f.n_components = 3;
    for (std::size_t c = 0; c < points.size(); ++c)
      {
        std::vector<double> v;
        for (const afd::Stress &s : stress[c])
          v.insert(v.end(), s.begin(), s.end());
        f.add_cell(points[c], v);
      }
    return f;
  }

  /// The quadrature points of all cells in one list, with the region of their cell.
  std::pair<std::vector<afd::Point>, std::vector<int>>
  flat_points(const std::vector<std::vector<afd::Point>> &points, const afd::Mesh &mesh)
  {
    std::pair<std::vector<afd::Point>, std::vector<int>> out;
    for (std::size_t c = 0; c < points.size(); ++c)
      for (const afd::Point &x : points[c])
        {
          out.first.push_back(x);
          out.second.push_back(mesh.triangle_region[c]);
        }
    return out;
  }
  // --- pictures --------------------------------------------------------------------------

  /// A blue – white – red scale for t in [0, 1].
  std::string colour(double t)
  {
    t              = std::clamp(t, 0.0, 1.0);
    const double r = t < 0.5 ? 2 * t : 1.0, g = t < 0.5 ? 2 * t : 2 * (1 - t),
                 b        = t < 0.5 ? 1.0 : 2 * (1 - t);
    auto               to = [](double x) { return int(std::lround(40 + 215 * x)); };
    std::ostringstream s;
    s << "rgb(" << to(r) << ',' << to(g) << ',' << to(b) << ')';
    return s.str();
  }

  /// A part of the ground shown in a picture: [x0, x0 + width] × [y0, y0 + height].
  struct Window
  {
    double x0 = 0, y0 = 0, width = 40, height = 30;
  };
  /// The tunnel and its surroundings (zoomed pictures).
  constexpr Window near_tunnel{14, 9, 12, 12};

  /// The mesh of a stage with one value per triangle as colour (or the regions when
  /// `values` is empty), the excavated outline left white; the colour scale spans the
  /// triangles in the window.
  void write_stage_svg(const afd::Mesh &mesh, const std::vector<double> &values, const std::string &path,
                       const std::string &title, const std::string &unit, const Window &w = {})
  {
    const double scale = 880 / w.width, margin = 20, top = 40;
    auto         shown = [&](std::size_t t) {
      double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
      for (int k = 0; k < 3; ++k)
        {
          const afd::Point p = mesh.vertex(afd::TriangleId(t), k);
          x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x), y_lo = std::min(y_lo, p.y),
          y_hi = std::max(y_hi, p.y);
        }
      return x_hi >= w.x0 && x_lo <= w.x0 + w.width && y_hi >= w.y0 && y_lo <= w.y0 + w.height;
    };
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t t = 0; t < values.size(); ++t)
      if (shown(t))
        lo = std::min(lo, values[t]), hi = std::max(hi, values[t]);
    std::ofstream out(path);
    out << std::fixed << std::setprecision(2) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
        << w.width * scale + 2 * margin << "\" height=\""
        << w.height * scale + top + margin + (values.empty() ? 0 : 30)
        << "\" font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" "
           "fill=\"white\"/>\n"
        << "<clipPath id=\"window\"><rect x=\"" << margin << "\" y=\"" << top << "\" width=\""
        << w.width * scale << "\" height=\"" << w.height * scale << "\"/></clipPath>\n"
        << "<text x=\"" << margin << "\" y=\"24\">" << title
        << "</text>\n<g clip-path=\"url(#window)\" stroke=\"#1f3b5a\" stroke-width=\""
        << (values.empty() ? 0.4 : 0.15) << "\">\n";
    const char *region_fill[] = {"#ffffff", "#d9c27a", "#a9876b", "#c9b8a0", "#6e7f8f"}; // 4: lining
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        if (!shown(t))
          continue;
        const std::string fill = values.empty() ? region_fill[std::clamp(mesh.triangle_region[t], 0, 4)]
                                                : colour(hi > lo ? (values[t] - lo) / (hi - lo) : 0.5);
        out << "<polygon fill=\"" << fill << "\" points=\"";
        for (int k = 0; k < 3; ++k)
          {
            const afd::Point p = mesh.vertex(afd::TriangleId(t), k);
            out << margin + (p.x - w.x0) * scale << ',' << top + (w.y0 + w.height - p.y) * scale << ' ';
          }
        out << "\"/>\n";
      }
    out << "</g>\n";
    if (!values.empty())
      {
        const double y = top + w.height * scale + 8;
        for (int i = 0; i < 20; ++i)
          out << "<rect x=\"" << margin + 160 + 12 * i << "\" y=\"" << y
              << "\" width=\"12\" height=\"14\" fill=\"" << colour((i + 0.5) / 20) << "\"/>\n";
        out << std::setprecision(4) << std::defaultfloat << "<text x=\"" << margin << "\" y=\"" << y + 12
            << "\">" << lo << "</text><text x=\"" << margin + 410 << "\" y=\"" << y + 12 << "\">" << hi << ' '
            << unit << "</text>\n";
      }
    out << "</svg>\n";
  }

  /// Pictures of a stage: regions, |u| (mean of the corners) and σ_yy (mean over the
  /// quadrature points) per triangle.
  void write_stage_pictures(const StageState &s, const std::vector<afd::Point> &u, unsigned stage,
                            const std::string &label, const std::string &base_name)
  {
    const std::string base = base_name + "_stage" + std::to_string(stage) + "_";
    write_stage_svg(s.mesh, {}, base + "mesh.svg",
                    "stage " + std::to_string(stage) + " (" + label +
                        "): " + std::to_string(s.mesh.n_triangles()) + " triangles",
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
                    "stage " + std::to_string(stage) + ": total vertical stress sigma_yy (tension positive)",
                    "kPa");
    write_stage_svg(s.mesh, {}, base + "mesh_near.svg",
                    "stage " + std::to_string(stage) + " (" + label + ") near the tunnel", "", near_tunnel);
    write_stage_svg(s.mesh, syy, base + "stress_near.svg",
                    "stage " + std::to_string(stage) + ": sigma_yy near the tunnel", "kPa", near_tunnel);
  }

  /// Displacement of every mesh node (corners and midside nodes).
  std::vector<afd::Point> node_displacements(const afd::ElasticitySolver  &solver,
                                             const dealii::Vector<double> &u, const afd::Mesh &mesh)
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

  /// The displacement of the old state at the nodes of a new mesh: the quadratic (or
  /// linear) interpolant of the old element that holds each node, located with the
  /// FieldEvaluator (barycentric weights λ: corners λ(2λ − 1), midside nodes 4λ_kλ_{k+1}).
  std::vector<afd::Point> transfer_displacement(const StageState &from, const afd::Mesh &to)
  {
    const afd::FieldEvaluator evaluator(from.mesh);
    const afd::Mesh          &m = from.mesh;
    std::vector<afd::Point>   out(to.n_vertices(), afd::Point{0, 0});
    std::vector<bool>         used(to.n_vertices(), false);
    for (afd::VertexId v : to.triangles)
      used[v] = true;
    for (afd::VertexId v : to.triangle_midside)
      if (v != afd::invalid_index)
        used[v] = true;
    afd::TriangleId hint = afd::invalid_index;
    for (std::size_t v = 0; v < out.size(); ++v)
      {
        if (!used[v])
          continue;
        const afd::CellLocation loc = evaluator.locate(to.points[v], hint);
        hint                        = loc.hint;
        const std::size_t t         = loc.cell;
        const bool        quadratic =
            !m.element_order.empty() && m.element_order[t] == 2 && !m.triangle_midside.empty();
        for (int k = 0; k < 3; ++k)
          {
            const double l = loc.weights[k], l1 = loc.weights[(k + 1) % 3];
            out[v] = out[v] + (quadratic ? l * (2 * l - 1) : l) * from.displacement[m.triangles[3 * t + k]];
            if (quadratic)
              out[v] = out[v] + 4 * l * l1 * from.displacement[m.triangle_midside[3 * t + k]];
          }
      }
    return out;
  }

  /// What a remesh between stages did.
  struct RemeshReport
  {
    std::size_t            n_triangles = 0, n_dofs = 0;
    double                 estimate = 0, predicted_cells = 0;
    afd::EquilibriumReport transferred;        ///< of σ̃ on the new mesh
    afd::EquilibriumReport recovered;          ///< of σ* on the old mesh (the fit alone)
    double                 residual_after = 0; ///< after re-equilibration
    afd::Point             reaction_total, applied_total;
    double                 du_max = 0, du_surface_max = 0; ///< the re-equilibration displacement
    double                 area_old = 0, area_new = 0;     ///< of the triangles (chords)
    /// The same with the curved outlines' bulges (curved_area): the ground's true area
    /// on either mesh, equal to round-off when the remesh kept all the ground.
    double curved_area_old = 0, curved_area_new = 0;
    double seconds = 0;
    /// The parts excavated for good the new mesh leaves out, and the void triangles
    /// the old mesh had in them (none in the parts it left out already).
    std::size_t n_void_parts = 0, n_void_triangles_old = 0;
  };

  /// The triangles of g that are void after the first n_done stages and that no later
  /// stage adds back.
  std::vector<bool> void_for_good(const Generation &g, std::size_t n_done)
  {
    const std::vector<afd::StageSet> &sets = g.model.stages;
    std::vector<bool>                 out  = afd::in_model_after(sets, g.mesh.n_triangles(), n_done);
    out.flip();
    for (std::size_t k = n_done; k < sets.size(); ++k)
      if (sets[k].action == afd::StageSpec::Action::construct)
        for (const afd::TriangleId t : sets[k].elements)
          out[t] = false;
    return out;
  }

  /// Pictures of the mesh after a remesh, and of |du| (mean of the corners) of its
  /// re-equilibration.
  void write_remesh_pictures(const afd::Mesh &mesh, const std::vector<double> &du_cell, std::size_t done,
                             std::size_t n_old_triangles, const std::string &base_name)
  {
    const std::string base = base_name + "_remesh" + std::to_string(done) + "_";
    write_stage_svg(mesh, {}, base + "mesh.svg",
                    "remeshed after stage " + std::to_string(done) + ": " +
                        std::to_string(mesh.n_triangles()) + " triangles (was " +
                        std::to_string(n_old_triangles) + ")",
                    "");
    write_stage_svg(mesh, {}, base + "mesh_near.svg",
                    "remeshed after stage " + std::to_string(done) + ", near the tunnel", "", near_tunnel);
    write_stage_svg(mesh, du_cell, base + "reequilibration.svg",
                    "|du| of the re-equilibration after the remesh of stage " + std::to_string(done), "m");
    write_stage_svg(mesh, du_cell, base + "reequilibration_near.svg",
                    "|du| of the re-equilibration after the remesh of stage " + std::to_string(done) +
                        ", near the tunnel",
                    "m", near_tunnel);
  }

  /// The ground surface after a stage.
  struct Trough
  {
    std::size_t n_nodes        = 0;
    double      max_settlement = 0, x_max = 0; ///< the largest settlement and where
  };

  /// A staged run (see the file comment): the stages one after the other, each solved
  /// on the mesh of the elements in the model then, with a remesh between them when
  /// asked. run() goes through the stages; solve_stage() is one of them.
  class StagedExcavation
  {
  public:
    StagedExcavation(const std::string &out_dir, const StagedRun &run);
    /// 0 when every check passed, 1 otherwise.
    int run();

  private:
    /// The input, its element order following the solver's degree (as afdmesh
    /// --order does).
    static afd::InputModel read_input(const StagedRun &run);
    /// Unit weight of every material, by region.
    static std::map<int, double> unit_weights(const afd::InputModel &in);
    /// The first mesh, from the input's density points.
    static afd::Mesh first_mesh(const afd::Mesher &mesher, const afd::InputModel &in);

    /// stages.csv and remesh.csv with their headers, the head of stages.txt.
    void open_outputs();
    /// Stage k ≥ 1: its set goes (or comes); checks that exactly it does and carries
    /// the displacement of the nodes that stay. Returns the state before the stage.
    StageState advance_to(unsigned stage, std::ostringstream &set_note);
    /// The stress at the solver's quadrature points at the start of a stage: the
    /// input's σ0 in stage 0, the previous stage's stress in the cells that stay.
    std::vector<std::vector<afd::Stress>> start_stress(unsigned stage, const afd::ElasticitySolver &solver,
                                                       const StageState &previous) const;
    /// Stage 0: how well the geostatic σ0 balances gravity alone (no strip load).
    std::string gravity_note(const afd::ElasticitySolver &solver, const afd::ElasticityProblem &p) const;
    /// Solve a stage, add its displacement to the total, write its results.
    void solve_stage(unsigned stage);
    /// The surface nodes (x, total displacement) sorted by x, as stages.csv rows
    /// after stage 0.
    Trough write_trough(unsigned stage);
    /// Remesh after a stage and write what the remesh did.
    void remesh_after(unsigned stage, const afd::ElasticitySolver &solver, const afd::ElasticityProblem &p);

    // The steps of a remesh.
    /// η_K of every element of the state; the global η and the equilibrium of the
    /// recovered σ* on the old mesh go into r.
    std::vector<double> estimate_error(const afd::ElasticitySolver  &old_solver,
                                       const afd::ElasticityProblem &old_problem, RemeshReport &r) const;
    /// The new generation: sizes from η, the mesh of the domain less the parts
    /// excavated for good after stage `done`.
    Generation new_generation(const std::vector<double> &eta, std::size_t done, RemeshReport &r) const;
    /// After stage `done`: estimate, remesh, transfer, re-equilibrate (see the file
    /// comment); g_ and state_ are replaced by the new generation and the state on it.
    RemeshReport remesh(std::size_t done, const afd::ElasticitySolver &old_solver,
                        const afd::ElasticityProblem &old_problem);

    const StagedRun              run_;
    const std::string            out_dir_, base_; ///< base_: out_dir_/name, the prefix of the pictures
    const afd::Clock::time_point start_;
    const afd::InputModel        in_;
    const std::map<int, double>  gamma_;
    const afd::Mesher            mesher_;
    Generation                   g_;
    const std::size_t            n_stages_;
    StageState                   state_;
    double             surface_ = -std::numeric_limits<double>::infinity(); ///< y of the ground surface
    std::ofstream      csv_, remesh_csv_;
    std::ostringstream notes_;
    /// The checks that failed, each saying what and by how much (check()).
    std::vector<std::string> failures_;

    /// Records a failed check unless `ok`: `what` says what was measured, against
    /// what limit; it goes to stderr at once, to stages.txt, and into the summary the
    /// run ends with (the exit status is then 1).
    void check(bool ok, const std::string &what);
  };

  void StagedExcavation::check(bool ok, const std::string &what)
  {
    if (ok)
      return;
    failures_.push_back(what);
    notes_ << "  CHECK FAILED: " << what << "\n";
    std::cerr << "tunnel_excavation: check failed: " << what << std::endl;
  }

  StagedExcavation::StagedExcavation(const std::string &out_dir, const StagedRun &run)
      : run_(run)
      , out_dir_(out_dir)
      , base_(out_dir + "/" + run.name)
      , start_(afd::Clock::now())
      , in_(read_input(run))
      , gamma_(unit_weights(in_))
      , mesher_(in_.domain)
      , g_(make_generation(first_mesh(mesher_, in_), mesher_, in_))
      , n_stages_(g_.model.stages.size())
      , state_(model_after(g_, 0))
  {
    for (const afd::Point &p : g_.mesh.points)
      surface_ = std::max(surface_, p.y);
  }

  afd::InputModel StagedExcavation::read_input(const StagedRun &run)
  {
    afd::InputModel in        = afd::read_json(run.input);
    in.analysis.default_order = int(run.degree);
    for (afd::MaterialSpec &m : in.analysis.materials)
      m.order = int(run.degree);
    return in;
  }

  std::map<int, double> StagedExcavation::unit_weights(const afd::InputModel &in)
  {
    std::map<int, double> gamma;
    for (const afd::MaterialSpec &m : in.analysis.materials)
      gamma[m.region] = unit_weight(m);
    return gamma;
  }

  afd::Mesh StagedExcavation::first_mesh(const afd::Mesher &mesher, const afd::InputModel &in)
  {
    afd::DensityFieldOptions size_options = in.density_options;
    size_options.bounds                   = in.domain.bounding_box();
    return mesher.generate(afd::DensitySizeField(in.density, size_options)).mesh;
  }

  void StagedExcavation::open_outputs()
  {
    csv_.open(out_dir_ + "/stages.csv");
    csv_ << "stage,x,u_x,u_y,settlement\n" << std::setprecision(8);
    if (run_.remesh)
      {
        remesh_csv_.open(out_dir_ + "/remesh.csv");
        remesh_csv_
            << "after_stage,n_triangles,n_dofs,estimate,residual_transferred,residual_after,du_max,du_"
               "surface_max,"
               "seconds,residual_recovered,void_parts\n"
            << std::setprecision(6);
      }
    notes_ << std::setprecision(5) << run_.name << " ground, " << g_.mesh.n_triangles()
           << " triangles, degree " << run_.degree << (run_.remesh ? ", remeshed between stages" : "")
           << "; stages: 0 in situ";
    for (const afd::StageSet &set : g_.model.stages)
      notes_ << ", " << set.name << " ("
             << (set.action == afd::StageSpec::Action::construct ? "construct, " : "") << set.elements.size()
             << " elements)";
    notes_ << "\n";
  }

  StageState StagedExcavation::advance_to(unsigned stage, std::ostringstream &set_note)
  {
    const afd::StageSet &set  = g_.model.stages[stage - 1];
    StageState           next = model_after(g_, stage);
    std::vector<bool>    was(g_.mesh.n_triangles(), false), is(g_.mesh.n_triangles(), false);
    for (const afd::TriangleId t : state_.full_triangle)
      was[t] = true;
    for (const afd::TriangleId t : next.full_triangle)
      is[t] = true;
    std::size_t n_removed = 0, n_added = 0;
    for (std::size_t t = 0; t < was.size(); ++t)
      n_removed += was[t] && !is[t], n_added += is[t] && !was[t];
    const bool   construct = set.action == afd::StageSpec::Action::construct;
    const double d_area =
        area(next.mesh, all_triangles(next.mesh)) - area(state_.mesh, all_triangles(state_.mesh));
    set_note << std::setprecision(5) << "  " << (construct ? "adds " : "removes ")
             << (construct ? n_added : n_removed) << " elements of its set's " << set.elements.size()
             << " (and " << (construct ? "removes " : "adds ") << (construct ? n_removed : n_added)
             << "); area " << (d_area >= 0 ? "+" : "") << d_area << " m2, the set's "
             << area(g_.mesh, set.elements) << "\n";
    {
      std::ostringstream what;
      what << "stage " << stage << " (" << set.name << ") " << (construct ? "adds " : "removes ")
           << (construct ? n_added : n_removed) << " elements, its set has " << set.elements.size()
           << ", and it " << (construct ? "removes " : "adds ") << (construct ? n_removed : n_added)
           << " (a stage must change exactly its set)";
      check((construct ? n_added : n_removed) == set.elements.size() &&
                (construct ? n_removed : n_added) == 0,
            what.str());
    }
    std::vector<afd::VertexId> local(g_.mesh.n_vertices(), afd::invalid_index);
    for (std::size_t v = 0; v < state_.full_vertex.size(); ++v)
      local[state_.full_vertex[v]] = afd::VertexId(v);
    for (std::size_t v = 0; v < next.full_vertex.size(); ++v)
      if (local[next.full_vertex[v]] != afd::invalid_index)
        next.displacement[v] = state_.displacement[local[next.full_vertex[v]]];
    StageState previous = std::move(state_);
    state_              = std::move(next);
    return previous;
  }

  std::vector<std::vector<afd::Stress>> StagedExcavation::start_stress(unsigned                     stage,
                                                                       const afd::ElasticitySolver &solver,
                                                                       const StageState &previous) const
  {
    if (stage == 0)
      {
        // The input's initial stress on the whole ground (geostatic by layers or
        // through the materials above each point, or scattered values by eq. (1)).
        const afd::InitialStressField field(in_.analysis.initial_stress, g_.mesh, in_.analysis.materials);
        return afd::initial_stress_from(solver, [&](afd::Point x) { return afd::Stress(field.stress(x)); });
      }
    // Kept cells: the same quadrature, matched point by point within each cell (the
    // cell's vertex order, hence its point order, may differ on the new mesh). Added
    // cells: stress-free.
    std::vector<afd::Index> old_cell(g_.mesh.n_triangles(), afd::invalid_index);
    for (std::size_t c = 0; c < previous.full_triangle.size(); ++c)
      old_cell[previous.full_triangle[c]] = afd::Index(c);
    std::vector<std::vector<afd::Stress>> stress(state_.mesh.n_triangles());
    for (std::size_t c = 0; c < state_.mesh.n_triangles(); ++c)
      for (const afd::Point &x : solver.quadrature_points()[c])
        {
          const afd::Index o = old_cell[state_.full_triangle[c]];
          if (o == afd::invalid_index)
            {
              stress[c].push_back({{0, 0, 0}});
              continue;
            }
          std::size_t best = 0;
          for (std::size_t q = 1; q < previous.points[o].size(); ++q)
            if (afd::norm(previous.points[o][q] - x) < afd::norm(previous.points[o][best] - x))
              best = q;
          stress[c].push_back(previous.stress[o][best]);
        }
    return stress;
  }

  std::string StagedExcavation::gravity_note(const afd::ElasticitySolver  &solver,
                                             const afd::ElasticityProblem &p) const
  {
    afd::ElasticityProblem gravity_only = p;
    std::fill(gravity_only.nodal_forces.begin(), gravity_only.nodal_forces.end(), afd::Point{0, 0});
    const afd::EquilibriumReport gr = solver.equilibrium(gravity_only, p.initial_stress);
    std::ostringstream           note;
    note << std::setprecision(5) << "  geostatic stress against gravity alone: relative residual "
         << gr.relative_residual << "\n";
    return note.str();
  }

  Trough StagedExcavation::write_trough(unsigned stage)
  {
    std::vector<std::pair<double, afd::Point>> trough;
    for (std::size_t v = 0; v < state_.mesh.n_vertices(); ++v)
      if (std::abs(state_.mesh.points[v].y - surface_) < 1e-9 * surface_)
        trough.emplace_back(state_.mesh.points[v].x, state_.displacement[v]);
    std::sort(trough.begin(), trough.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
    double max_settlement = 0, x_max = 0;
    for (const auto &[x, u] : trough)
      {
        if (stage > 0)
          csv_ << stage << ',' << x << ',' << u.x << ',' << u.y << ',' << -u.y << '\n';
        if (-u.y > max_settlement)
          max_settlement = -u.y, x_max = x;
      }
    return {trough.size(), max_settlement, x_max};
  }

  void StagedExcavation::solve_stage(unsigned stage)
  {
    StageState         previous;
    std::ostringstream set_note;
    if (stage > 0)
      previous = advance_to(stage, set_note);

    dealii::Triangulation<2> tria;
    afd::to_dealii(state_.mesh, tria);
    const afd::ElasticitySolver solver(tria, run_.degree, &state_.mesh);
    afd::ElasticityProblem      p         = stage_problem(g_, state_, gamma_);
    p.initial_stress                      = start_stress(stage, solver, previous);
    const afd::EquilibriumReport  before  = solver.equilibrium(p, p.initial_stress);
    const std::string             gravity = stage == 0 ? gravity_note(solver, p) : std::string();
    const afd::ElasticSolution    sol     = solver.solve(p);
    const std::vector<afd::Point> du      = node_displacements(solver, sol.displacement, state_.mesh);
    state_.stress                         = sol.stress;
    state_.points                         = solver.quadrature_points();
    state_.weights                        = solver.quadrature_weights();
    double du_max                         = 0;
    for (const afd::Point &d : du)
      du_max = std::max(du_max, afd::norm(d));
    if (stage == 0)
      state_.displacement.assign(state_.mesh.n_vertices(), afd::Point{0, 0}); // reset: the survey's zero
    else
      for (std::size_t v = 0; v < du.size(); ++v)
        state_.displacement[v] = state_.displacement[v] + du[v];

    // The surface trough, and the balance of the supports against the loads.
    const Trough      trough    = write_trough(stage);
    const afd::Point  imbalance = sol.reaction_total + sol.applied_total;
    const double      balance   = afd::norm(imbalance) / afd::norm(sol.applied_total);
    const std::string label     = stage == 0 ? "in situ" : g_.model.stages[stage - 1].name;
    {
      std::ostringstream what;
      what << std::setprecision(3) << "stage " << stage << " (" << label
           << "): the reactions balance the applied loads to |R + F| / |F| = " << balance
           << ", not below 1e-8 (|R + F| = " << afd::norm(imbalance) << " kN/m)";
      check(balance < 1e-8, what.str());
    }
    notes_ << "stage " << stage << " (" << label << "): " << state_.mesh.n_triangles() << " triangles, "
           << solver.n_dofs() << " dofs\n"
           << set_note.str() << gravity << "  before the solve: relative residual "
           << before.relative_residual << " (|r| " << before.residual_norm << " kN/m against |f| "
           << before.load_norm << ")\n"
           << "  after: relative residual " << sol.relative_residual << "; applied (" << sol.applied_total.x
           << ", " << sol.applied_total.y << ") kN/m, reactions (" << sol.reaction_total.x << ", "
           << sol.reaction_total.y << "), |sum| / |applied| = " << balance << "\n"
           << "  largest displacement of the solve " << du_max << " m"
           << (stage == 0 ? " (reset to zero)" : "") << "; surface: " << trough.n_nodes
           << " nodes, max settlement " << trough.max_settlement << " m at x = " << trough.x_max << "\n";
    std::cout << "stage " << stage << " (" << label << "): " << state_.mesh.n_triangles()
              << " triangles, max settlement " << trough.max_settlement << " m at x = " << trough.x_max
              << ", reaction balance " << balance << std::endl;
    write_stage_pictures(state_, stage == 0 ? du : state_.displacement, stage, label, base_);

    if (run_.remesh && stage >= 1 && stage < n_stages_)
      remesh_after(stage, solver, p);
  }

  void StagedExcavation::remesh_after(unsigned stage, const afd::ElasticitySolver &solver,
                                      const afd::ElasticityProblem &p)
  {
    const RemeshReport r         = remesh(stage, solver, p);
    const double       balance_r = afd::norm(r.reaction_total + r.applied_total) / afd::norm(r.applied_total);
    // The ground keeps its true area (a hole seed in ground would lose a part of it):
    // the triangles' area alone moves with the chords of the arcs (0.016 m² here).
    {
      std::ostringstream what;
      what << std::setprecision(3) << "remesh after stage " << stage << ": ";
      const std::string head = what.str();
      what.str("");
      what << head << "relative residual after re-equilibration " << r.residual_after << ", not below 1e-9";
      check(r.residual_after < 1e-9, what.str());
      what.str("");
      what << head << "the reactions balance the applied loads to |R + F| / |F| = " << balance_r
           << ", not below 1e-8";
      check(balance_r < 1e-8, what.str());
      what.str("");
      what << std::setprecision(10) << head << "the true area of the ground (the curved outlines' bulges "
           << "included) changed from " << r.curved_area_old << " to " << r.curved_area_new << " m2, by "
           << std::setprecision(3) << r.curved_area_new - r.curved_area_old
           << " m2, not less than 1e-6 m2 (a part of the ground left unmeshed, or void meshed)";
      check(std::abs(r.curved_area_new - r.curved_area_old) < 1e-6, what.str());
    }
    double settlement = 0;
    for (std::size_t v = 0; v < state_.mesh.n_vertices(); ++v)
      if (std::abs(state_.mesh.points[v].y - surface_) < 1e-9 * surface_)
        settlement = std::max(settlement, -state_.displacement[v].y);
    remesh_csv_ << stage << ',' << r.n_triangles << ',' << r.n_dofs << ',' << r.estimate << ','
                << r.transferred.relative_residual << ',' << r.residual_after << ',' << r.du_max << ','
                << r.du_surface_max << ',' << r.seconds << ',' << r.recovered.relative_residual << ','
                << r.n_void_parts << '\n';
    notes_ << "remesh after stage " << stage << ": error estimate " << r.estimate << " (energy norm), "
           << r.n_triangles << " triangles (predicted " << r.predicted_cells << "), " << r.n_dofs
           << " dofs; area of the ground " << r.area_old << " -> " << r.area_new
           << " m2 (the triangles; with the "
           << "curved outlines' bulges " << std::setprecision(10) << r.curved_area_old << " -> "
           << r.curved_area_new << std::setprecision(5) << " m2); " << r.n_void_parts
           << " part(s) excavated for good left unmeshed (" << r.n_void_triangles_old
           << " void triangles of the old mesh there)\n"
           << "  recovered stress on the old mesh: relative residual " << r.recovered.relative_residual
           << " (|r| " << r.recovered.residual_norm << " kN/m)\n"
           << "  transferred stress: relative residual " << r.transferred.relative_residual << " (|r| "
           << r.transferred.residual_norm << " kN/m against |f| " << r.transferred.load_norm << ")\n"
           << "  re-equilibrated: relative residual " << r.residual_after
           << ", |sum of reactions + applied| / |applied| = " << balance_r << "; |du| up to " << r.du_max
           << " m, at the surface " << r.du_surface_max << " m; max settlement now " << settlement << " m; "
           << r.seconds << " s\n";
    std::cout << "remesh after stage " << stage << ": " << r.n_triangles
              << " triangles, transferred residual " << r.transferred.relative_residual << ", after "
              << r.residual_after << ", |du| max " << r.du_max << std::endl;
  }

  std::vector<double> StagedExcavation::estimate_error(const afd::ElasticitySolver  &old_solver,
                                                       const afd::ElasticityProblem &old_problem,
                                                       RemeshReport                 &r) const
  {
    // η_K² = ∫_K (σ* − σ_h) : C⁻¹ (σ* − σ_h), σ* the patch recovery of the total
    // stress fitted region by region (it jumps at the interfaces).
    const std::map<int, afd::ElasticMaterial> &materials = g_.problem.materials;
    const StageState                          &state     = state_;
    const auto [points, regions]                         = flat_points(state.points, state.mesh);
    const std::vector<double> star                       = afd::transfer_point_field_by_region(
                              state.mesh, point_field(state.points, state.stress), points, regions, {run_.degree});
    std::vector<double> eta(state.mesh.n_triangles(), 0.0);
    std::size_t         i = 0;
    for (std::size_t c = 0; c < eta.size(); ++c)
      {
        const afd::ElasticMaterial &mat = materials.at(state.mesh.triangle_region[c]);
        for (std::size_t q = 0; q < state.points[c].size(); ++q, ++i)
          {
            afd::Stress d;
            for (int k = 0; k < 3; ++k)
              d[k] = star[3 * i + k] - state.stress[c][q][k];
            eta[c] += mat.energy_product(d) * state.weights[c][q];
          }
        r.estimate += eta[c];
        eta[c] = std::sqrt(eta[c]);
      }
    r.estimate = std::sqrt(r.estimate);
    // σ* where σ_h is, on the old mesh: how far the fit alone is from equilibrium,
    // before any change of mesh.
    std::vector<std::vector<afd::Stress>> recovered(state.stress.size());
    i = 0;
    for (std::size_t c = 0; c < recovered.size(); ++c)
      for (std::size_t q = 0; q < state.points[c].size(); ++q, ++i)
        recovered[c].push_back({{star[3 * i], star[3 * i + 1], star[3 * i + 2]}});
    r.recovered = old_solver.equilibrium(old_problem, recovered);
    return eta;
  }

  Generation StagedExcavation::new_generation(const std::vector<double> &eta, std::size_t done,
                                              RemeshReport &r) const
  {
    // Sizes for as many elements as now (a like-for-like comparison with the run
    // without remeshing), the mesh of the whole domain.
    afd::SizeFromErrorOptions sizing;
    sizing.order          = run_.degree;
    sizing.target_n_cells = double(state_.mesh.n_triangles());
    sizing.h_min          = 0.1; // the springline corners are re-entrant: a stress singularity
    sizing.h_max          = 3.0;
    const afd::SizeFromErrorResult sizes =
        afd::size_from_error(afd::make_mixed_cell_mesh(state_.mesh), eta, sizing);
    r.predicted_cells = sizes.predicted_n_cells;
    afd::DensityFieldOptions density;
    density.gradation = in_.density_options.gradation;
    density.bounds    = in_.domain.bounding_box();
    // The parts excavated for good become holes of the new mesh: those the old mesh
    // left out already and those it still has.
    const std::vector<bool> gone  = void_for_good(g_, done);
    std::vector<afd::Point> seeds = g_.hole_seeds;
    for (const afd::Point &p : afd::points_inside_parts(g_.mesh, gone))
      seeds.push_back(p);
    r.n_void_triangles_old = std::size_t(std::count(gone.begin(), gone.end(), true));
    r.n_void_parts         = seeds.size();
    afd::Domain holed      = mesher_.domain();
    holed.hole_seeds.insert(holed.hole_seeds.end(), seeds.begin(), seeds.end());
    const afd::Mesher remesher(holed, mesher_.options());
    Generation        next_g = make_generation(
               remesher.generate(afd::DensitySizeField(sizes.density_points, density)).mesh, remesher, in_);
    next_g.hole_seeds = std::move(seeds);
    return next_g;
  }

  RemeshReport StagedExcavation::remesh(std::size_t done, const afd::ElasticitySolver &old_solver,
                                        const afd::ElasticityProblem &old_problem)
  {
    const auto                start = afd::Clock::now();
    RemeshReport              r;
    const std::vector<double> eta    = estimate_error(old_solver, old_problem, r);
    Generation                next_g = new_generation(eta, done, r);
    StageState                next   = model_after(next_g, done);
    r.area_old                       = area(state_.mesh, all_triangles(state_.mesh));
    r.area_new                       = area(next.mesh, all_triangles(next.mesh));
    r.curved_area_old                = curved_area(g_, state_, mesher_.domain());
    r.curved_area_new                = curved_area(next_g, next, mesher_.domain());

    dealii::Triangulation<2> tria;
    afd::to_dealii(next.mesh, tria);
    const afd::ElasticitySolver solver(tria, run_.degree, &next.mesh);
    r.n_triangles = next.mesh.n_triangles();
    r.n_dofs      = solver.n_dofs();

    // σ̃: the total stress at the new quadrature points, region by region.
    const auto [new_points, new_regions] = flat_points(solver.quadrature_points(), next.mesh);
    const std::vector<double> sigma      = afd::transfer_point_field_by_region(
             state_.mesh, point_field(state_.points, state_.stress), new_points, new_regions, {run_.degree});
    afd::ElasticityProblem p = stage_problem(next_g, next, gamma_);
    std::size_t            i = 0;
    for (const std::vector<afd::Point> &cell : solver.quadrature_points())
      {
        p.initial_stress.emplace_back();
        for (std::size_t q = 0; q < cell.size(); ++q, ++i)
          p.initial_stress.back().push_back({{sigma[3 * i], sigma[3 * i + 1], sigma[3 * i + 2]}});
      }
    next.displacement = transfer_displacement(state_, next.mesh);

    // Re-equilibration: K Δu = f − ∫ B^T σ̃ with the same fixities.
    r.transferred                    = solver.equilibrium(p, p.initial_stress);
    const afd::ElasticSolution sol   = solver.solve(p);
    r.residual_after                 = sol.relative_residual;
    r.reaction_total                 = sol.reaction_total;
    r.applied_total                  = sol.applied_total;
    const std::vector<afd::Point> du = node_displacements(solver, sol.displacement, next.mesh);
    std::vector<double>           du_cell(next.mesh.n_triangles(), 0.0);
    for (std::size_t v = 0; v < du.size(); ++v)
      {
        next.displacement[v] = next.displacement[v] + du[v];
        r.du_max             = std::max(r.du_max, afd::norm(du[v]));
        if (std::abs(next.mesh.points[v].y - surface_) < 1e-9 * surface_)
          r.du_surface_max = std::max(r.du_surface_max, afd::norm(du[v]));
      }
    for (std::size_t t = 0; t < du_cell.size(); ++t)
      for (int k = 0; k < 3; ++k)
        du_cell[t] += afd::norm(du[next.mesh.triangles[3 * t + k]]) / 3;
    next.stress  = sol.stress;
    next.points  = solver.quadrature_points();
    next.weights = solver.quadrature_weights();
    write_remesh_pictures(next.mesh, du_cell, done, state_.mesh.n_triangles(), base_);
    g_        = std::move(next_g);
    state_    = std::move(next);
    r.seconds = afd::seconds_since(start);
    return r;
  }

  int StagedExcavation::run()
  {
    open_outputs();
    for (unsigned stage = 0; stage <= n_stages_; ++stage)
      solve_stage(stage);
    notes_ << "total " << afd::seconds_since(start_) << " s\n";
    if (!failures_.empty())
      {
        notes_ << failures_.size() << " check(s) failed:\n";
        for (const std::string &f : failures_)
          notes_ << "  " << f << "\n";
      }
    std::ofstream(out_dir_ + "/stages.txt") << notes_.str();
    std::cout << notes_.str();
    if (failures_.empty())
      return 0;
    std::cerr << "tunnel_excavation: " << failures_.size() << " check(s) failed:\n";
    for (const std::string &f : failures_)
      std::cerr << "  " << f << '\n';
    return 1;
  }
} // namespace

int run_layered(const std::string &out_dir, unsigned degree, bool remesh)
{
  return StagedExcavation(out_dir, {AFD_LAYERED_TUNNEL_INPUT, "layered", degree, remesh}).run();
}

int run_lined(const std::string &out_dir, unsigned degree, bool remesh)
{
  // The crown lining and the invert lining are of the lining's material: their stages
  // say "material": 4 in lined_tunnel.json (a region no loop has: the elements they
  // add are where the heading and the bench removed the clay).
  return StagedExcavation(out_dir, {AFD_LINED_TUNNEL_INPUT, "lined", degree, remesh}).run();
}
