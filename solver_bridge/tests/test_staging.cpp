// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file test_staging.cpp
/// Staged excavation and construction as examples/tunnel_excavation's `layered` and
/// `lined` scenarios do it: stage sets removed from (or added to) the mesh with the
/// stress carried cell by cell, one solve per stage, and a remesh between stages with
/// the stress transferred and re-equilibrated. Checks that each stage removes or adds
/// exactly the elements of its set, that added elements come in stress-free, that the
/// supports balance the applied loads (gravity included) after every stage, and that
/// a remesh leaves a state in equilibrium on which the next stage's set is exact; and
/// the two library pieces staging adds: in_model_after and the region-wise transfer.

#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

using namespace afd;

namespace
{
  double area(const Mesh &m, const std::vector<TriangleId> &triangles)
  {
    double a = 0;
    for (const TriangleId t : triangles)
      a += 0.5 * cross(m.vertex(t, 1) - m.vertex(t, 0), m.vertex(t, 2) - m.vertex(t, 0));
    return a;
  }

  double area(const Mesh &m)
  {
    std::vector<TriangleId> all(m.n_triangles());
    for (std::size_t t = 0; t < all.size(); ++t)
      all[t] = TriangleId(t);
    return area(m, all);
  }

  /// The block of the tests: 10 × 8, fixed base, rollers on the sides, 5 kN/m on the
  /// top over 4 ≤ x ≤ 6, two 2 × 1 stages one above the other (straight outlines:
  /// areas are exact); `extra` adds keys to the input.
  std::string block_input(const std::string &extra = "")
  {
    return R"({
    "format": "afdmesh", "version": 1,
    "loops": [ { "region": 1, "points": [[0, 0], [10, 0], [10, 8], [6, 8], [4, 8], [0, 8]],
                 "markers": [1, 2, 3, 5, 3, 2] } ],
    "materials": [ { "region": 1, "order": 2, "properties": { "E": 1000, "nu": 0.3 } } ],
    "boundary_conditions": [ { "marker": 1, "fix": "xy" }, { "marker": 2, "fix": "x" } ],
    "loads": [ { "marker": 5, "traction": [0, -5] } ],
    )" + extra +
           R"(
    "stages": [ { "name": "upper", "points": [[4, 4], [6, 4], [6, 5], [4, 5]] },
                { "name": "lower", "points": [[4, 3], [6, 3], [6, 4], [4, 4]] } ] })";
  }

  /// One mesh of the whole domain (void stage regions included) and its analysis model.
  struct Generation
  {
    Mesh              mesh;
    AnalysisModel     model;
    ElasticityProblem problem;
  };

  Generation make_generation(const Mesher &mesher, const InputModel &in, double h)
  {
    Generation g;
    g.mesh = mesher.generate(UniformSizeField(h)).mesh;
    make_higher_order(g.mesh, mesher.domain(), in.analysis);
    g.model   = interpolate_analysis(g.mesh, mesher.domain(), in.analysis);
    g.problem = problem_from_analysis(in.analysis, g.model);
    return g;
  }

  /// The elements in the model after n_done stages; `region_of_stage` gives the
  /// material of what a construct stage adds (by stage index).
  MeshSubset model_after(const Generation &g, std::size_t n_done,
                         const std::map<std::size_t, int> &region_of_stage = {})
  {
    const std::vector<bool> in = in_model_after(g.model.stages, g.mesh.n_triangles(), n_done);
    std::vector<bool>       drop(in.size());
    for (std::size_t t = 0; t < in.size(); ++t)
      drop[t] = !in[t];
    Mesh mesh = g.mesh;
    for (const auto &[k, region] : region_of_stage)
      if (k < n_done)
        for (const TriangleId t : g.model.stages[k].elements)
          mesh.triangle_region[t] = region;
    return remove_cells(mesh, drop);
  }

  /// Fixities and loads of the generation renumbered to a subset, gravity as body force.
  ElasticityProblem subset_problem(const Generation &g, const MeshSubset &sub,
                                   const std::map<int, double> &gamma)
  {
    ElasticityProblem p;
    p.materials = g.problem.materials;
    for (const NodalFixity &f : g.problem.nodal_fixities)
      if (sub.vertex_map[f.node] != invalid_index)
        p.nodal_fixities.push_back({sub.vertex_map[f.node], f.components, f.value});
    p.nodal_forces.assign(sub.mesh.n_vertices(), Point{0, 0});
    for (std::size_t v = 0; v < g.problem.nodal_forces.size(); ++v)
      if (sub.vertex_map[v] != invalid_index)
        p.nodal_forces[sub.vertex_map[v]] = g.problem.nodal_forces[v];
    for (const auto &[region, w] : gamma)
      p.body_forces[region] = Point{0, -w};
    return p;
  }

  /// The stress of the cells of `from` that `to` keeps (same generation, matched
  /// point by point), zero in the cells it adds; `added` flags those cells.
  std::vector<std::vector<Stress>> carry_stress(const MeshSubset                       &from,
                                                const std::vector<std::vector<Stress>> &stress,
                                                const std::vector<std::vector<Point>>  &points,
                                                const MeshSubset &to, const ElasticitySolver &solver,
                                                std::size_t n_full, std::vector<bool> &added)
  {
    std::vector<Index> old_cell(n_full, invalid_index);
    for (std::size_t c = 0; c < from.triangle_origin.size(); ++c)
      old_cell[from.triangle_origin[c]] = Index(c);
    std::vector<std::vector<Stress>> out(to.mesh.n_triangles());
    added.assign(out.size(), false);
    for (std::size_t c = 0; c < out.size(); ++c)
      {
        const Index o = old_cell[to.triangle_origin[c]];
        added[c]      = o == invalid_index;
        for (const Point &x : solver.quadrature_points()[c])
          {
            if (added[c])
              {
                out[c].push_back({{0, 0, 0}});
                continue;
              }
            std::size_t best = 0;
            for (std::size_t q = 1; q < points[o].size(); ++q)
              if (norm(points[o][q] - x) < norm(points[o][best] - x))
                best = q;
            EXPECT_LT(norm(points[o][best] - x), 1e-12); // the same cell, the same points
            out[c].push_back(stress[o][best]);
          }
      }
    return out;
  }

  /// A CellPointField of stresses at quadrature points.
  CellPointField stress_field(const std::vector<std::vector<Point>>  &points,
                              const std::vector<std::vector<Stress>> &stress)
  {
    CellPointField f;
    f.n_components = 3;
    for (std::size_t c = 0; c < points.size(); ++c)
      {
        std::vector<double> v;
        for (const Stress &s : stress[c])
          v.insert(v.end(), s.begin(), s.end());
        f.add_cell(points[c], v);
      }
    return f;
  }
} // namespace

TEST(Staging, StageSetsRemovedAsDeclaredAndReactionsBalance)
{
  // A block under hydrostatic in-situ stress and a load on part of its top; two
  // rectangular stages one above the other (straight outlines: areas are exact).
  const InputModel in = read_json_string(block_input());
  const Mesher     mesher(in.domain);
  Mesh             mesh = mesher.generate(UniformSizeField(0.4)).mesh;
  make_higher_order(mesh, mesher.domain(), in.analysis);
  const AnalysisModel     model = interpolate_analysis(mesh, mesher.domain(), in.analysis);
  const ElasticityProblem full  = problem_from_analysis(in.analysis, model);
  ASSERT_EQ(model.stages.size(), 2u);

  // Current mesh, its triangles' and vertices' numbers in the first mesh, stresses.
  std::vector<TriangleId>          origin(mesh.n_triangles());
  std::vector<VertexId>            vertex_origin(mesh.n_vertices());
  std::vector<std::vector<Stress>> stress;
  std::vector<std::vector<Point>>  points;
  for (std::size_t t = 0; t < origin.size(); ++t)
    origin[t] = TriangleId(t);
  for (std::size_t v = 0; v < vertex_origin.size(); ++v)
    vertex_origin[v] = VertexId(v);
  const double full_area = area(mesh);
  EXPECT_NEAR(full_area, 80.0, 1e-9);

  for (unsigned stage = 0; stage <= 2; ++stage)
    {
      std::vector<std::vector<Stress>> carried;
      if (stage > 0)
        {
          const StageSet &set = model.stages[stage - 1];
          EXPECT_GT(set.elements.size(), 4u) << set.name;
          std::vector<bool> remove(mesh.n_triangles(), false);
          for (std::size_t t = 0; t < remove.size(); ++t)
            remove[t] = std::find(set.elements.begin(), set.elements.end(), origin[t]) != set.elements.end();
          const MeshSubset sub = remove_cells(mesh, remove);
          // Exactly the stage set went: no kept triangle is in it, and the count and the
          // area removed are the set's (2 × 1 rectangle).
          EXPECT_EQ(mesh.n_triangles() - sub.mesh.n_triangles(), set.elements.size()) << set.name;
          std::vector<TriangleId> next_origin;
          for (TriangleId t : sub.triangle_origin)
            {
              next_origin.push_back(origin[t]);
              EXPECT_EQ(std::find(set.elements.begin(), set.elements.end(), origin[t]), set.elements.end());
              carried.push_back(stress[t]);
            }
          EXPECT_NEAR(area(sub.mesh), full_area - 2.0 * stage, 1e-9) << set.name;
          std::vector<VertexId>           next_vertex(sub.mesh.n_vertices(), invalid_index);
          std::vector<std::vector<Point>> next_points;
          for (std::size_t v = 0; v < sub.vertex_map.size(); ++v)
            if (sub.vertex_map[v] != invalid_index)
              next_vertex[sub.vertex_map[v]] = vertex_origin[v];
          for (TriangleId t : sub.triangle_origin)
            next_points.push_back(points[t]);
          mesh          = sub.mesh;
          origin        = next_origin;
          vertex_origin = next_vertex;
          points        = next_points;
        }

      // Fixities and loads of the first mesh, renumbered.
      ElasticityProblem     p;
      std::vector<VertexId> local(full.nodal_forces.size(), invalid_index);
      for (std::size_t v = 0; v < vertex_origin.size(); ++v)
        local[vertex_origin[v]] = VertexId(v);
      p.materials = full.materials;
      for (const NodalFixity &f : full.nodal_fixities)
        if (local[f.node] != invalid_index)
          p.nodal_fixities.push_back({local[f.node], f.components, f.value});
      p.nodal_forces.assign(mesh.n_vertices(), Point{0, 0});
      for (std::size_t v = 0; v < local.size(); ++v)
        if (local[v] != invalid_index)
          p.nodal_forces[local[v]] = full.nodal_forces[v];

      dealii::Triangulation<2> tria;
      to_dealii(mesh, tria);
      const ElasticitySolver solver(tria, 2, &mesh);
      if (stage == 0)
        p.initial_stress = initial_stress_from(solver, [](Point) { return Stress{{-10, -10, 0}}; });
      else
        for (std::size_t c = 0; c < carried.size(); ++c)
          {
            p.initial_stress.emplace_back();
            for (const Point &x : solver.quadrature_points()[c])
              {
                std::size_t best = 0;
                for (std::size_t q = 1; q < points[c].size(); ++q)
                  if (norm(points[c][q] - x) < norm(points[c][best] - x))
                    best = q;
                EXPECT_LT(norm(points[c][best] - x), 1e-12); // the same cell, the same points
                p.initial_stress.back().push_back(carried[c][best]);
              }
          }
      if (stage > 0) // the new free boundary is loaded by the stress of the removed ground
        {
          EXPECT_GT(solver.equilibrium(p, p.initial_stress).relative_residual, 1e-3) << stage;
        }
      const ElasticSolution s = solver.solve(p);
      EXPECT_NEAR(s.applied_total.y, -10.0, 1e-12) << stage; // 5 kN/m over 2 m, on every stage
      EXPECT_LT(norm(s.reaction_total + s.applied_total), 1e-9 * norm(s.applied_total)) << stage;
      EXPECT_LT(s.relative_residual, 1e-9) << stage;
      stress = s.stress;
      points = solver.quadrature_points();
    }
}

namespace
{
  /// A block with gravity and its geostatic stress, a load on part of its top, and an
  /// embankment (region 2) on another part that no stage but its own has: void until
  /// the construct stage "embankment" adds it. Stage "cavity" excavates a 2 × 1
  /// rectangle, "backfill" fills its lower half again with material 3 (its "material",
  /// which backfill_material repeats for model_after).
  const char *construct_input = R"({
    "format": "afdmesh", "version": 1,
    "loops": [ { "region": 1, "points": [[0, 0], [10, 0], [10, 8], [8, 8], [6, 8], [4, 8], [0, 8]],
                 "markers": [1, 2, 3, 5, 3, 3, 2] },
               { "region": 2, "points": [[4, 8], [6, 8], [6, 9], [4, 9]], "markers": [3, 4, 4, 4] } ],
    "materials": [ { "region": 1, "order": 2, "properties": { "E": 1000, "nu": 0.3 } },
                   { "region": 2, "order": 2, "properties": { "E": 500, "nu": 0.3 } },
                   { "region": 3, "order": 2, "properties": { "E": 200, "nu": 0.25 } } ],
    "boundary_conditions": [ { "marker": 1, "fix": "xy" }, { "marker": 2, "fix": "x" } ],
    "loads": [ { "marker": 5, "traction": [0, -5] } ],
    "initial_stress": { "geostatic": { "surface": 8, "layers": [ { "top": 8, "gamma": 20, "K0": 0.5 } ] } },
    "stages": [ { "name": "cavity", "points": [[4, 4], [6, 4], [6, 4.5], [6, 5], [4, 5], [4, 4.5]] },
                { "name": "backfill", "action": "construct", "material": 3, "points": [[4, 4], [6, 4], [6, 4.5], [4, 4.5]] },
                { "name": "embankment", "action": "construct", "points": [[4, 8], [6, 8], [6, 9], [4, 9]] } ] })";

  const std::map<int, double> block_gamma{{1, 20.0}, {2, 18.0}, {3, 16.0}};

  /// γ A summed over the cells: the weight the body forces must add up to.
  double weight(const Mesh &m, const std::map<int, double> &gamma)
  {
    double w = 0;
    for (std::size_t t = 0; t < m.n_triangles(); ++t)
      w += gamma.at(m.triangle_region[t]) * area(m, {TriangleId(t)});
    return w;
  }
} // namespace

TEST(Staging, ConstructStagesAddExactlyTheirSetsStressFree)
{
  const InputModel in = read_json_string(construct_input);
  const Mesher     mesher(in.domain);
  const Generation g = make_generation(mesher, in, 0.4);
  ASSERT_EQ(g.model.stages.size(), 3u);
  const std::map<std::size_t, int> backfill_material{{1, 3}};
  const std::size_t                n_full     = g.mesh.n_triangles();
  const double                     set_area[] = {2.0, 1.0, 2.0};
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(area(g.mesh, g.model.stages[k].elements), set_area[k], 1e-9) << g.model.stages[k].name;

  // The embankment's first stage adds it: void from the start; the backfill was
  // ground before the cavity took it.
  MeshSubset previous = model_after(g, 0, backfill_material);
  EXPECT_EQ(previous.mesh.n_triangles(), n_full - g.model.stages[2].elements.size());
  EXPECT_NEAR(area(previous.mesh), 80.0, 1e-9);

  std::vector<std::vector<Stress>> stress;
  std::vector<std::vector<Point>>  points;
  for (std::size_t stage = 0; stage <= 3; ++stage)
    {
      const MeshSubset         current = stage == 0 ? previous : model_after(g, stage, backfill_material);
      dealii::Triangulation<2> tria;
      to_dealii(current.mesh, tria);
      const ElasticitySolver solver(tria, 2, &current.mesh);
      ElasticityProblem      p = subset_problem(g, current, block_gamma);
      if (stage == 0)
        p.initial_stress =
            initial_stress_from(solver, [&](Point x) { return Stress(in.analysis.initial_stress.at(x)); });
      else
        {
          const StageSet   &set       = g.model.stages[stage - 1];
          const bool        construct = set.action == StageSpec::Action::construct;
          std::vector<bool> added;
          p.initial_stress          = carry_stress(previous, stress, points, current, solver, n_full, added);
          const std::size_t n_added = std::size_t(std::count(added.begin(), added.end(), true));
          // Exactly the set comes or goes: the count, and the area by the set's.
          EXPECT_EQ(n_added, construct ? set.elements.size() : 0u) << set.name;
          EXPECT_EQ(current.mesh.n_triangles() + (construct ? 0 : set.elements.size()),
                    previous.mesh.n_triangles() + (construct ? set.elements.size() : 0))
              << set.name;
          EXPECT_NEAR(area(current.mesh) - area(previous.mesh), (construct ? 1 : -1) * set_area[stage - 1],
                      1e-9)
              << set.name;
          if (construct)
            {
              // Every added cell is of the stage's material, and it comes in stress-free:
              // without its gravity, the carried stresses balance what is there to
              // round-off; with it they do not.
              const auto first = std::size_t(std::find(added.begin(), added.end(), true) - added.begin());
              ASSERT_LT(first, added.size()) << set.name;
              const int region = current.mesh.triangle_region[first];
              for (std::size_t c = 0; c < added.size(); ++c)
                EXPECT_TRUE(!added[c] || current.mesh.triangle_region[c] == region) << "cell " << c;
              EXPECT_EQ(region, stage == 2 ? 3 : 2);
              ElasticityProblem without   = p;
              without.body_forces[region] = Point{0, 0};
              EXPECT_LT(solver.equilibrium(without, p.initial_stress).relative_residual, 1e-12) << set.name;
              EXPECT_GT(solver.equilibrium(p, p.initial_stress).relative_residual, 1e-4) << set.name;
            }
          else // the new free boundary is loaded by the stress of the removed ground
            EXPECT_GT(solver.equilibrium(p, p.initial_stress).relative_residual, 1e-3) << set.name;
        }
      const ElasticSolution s = solver.solve(p);
      // Applied: the gravity of what is in the model (the added cells' included) and
      // 5 kN/m over 2 m; the supports balance it.
      EXPECT_NEAR(s.applied_total.y, -weight(current.mesh, block_gamma) - 10.0, 1e-9) << stage;
      EXPECT_NEAR(s.applied_total.x, 0.0, 1e-9) << stage;
      EXPECT_LT(norm(s.reaction_total + s.applied_total), 1e-9 * norm(s.applied_total)) << stage;
      EXPECT_LT(s.relative_residual, 1e-9) << stage;
      stress   = s.stress;
      points   = solver.quadrature_points();
      previous = current;
    }
}

// The same block meshed with quads only: the stage sets hold quads, the model after
// each stage is the block less exactly the excavated rectangles, and a gravity solve
// on it balances.
TEST(Staging, AllQuadStagesRemoveTheirQuads)
{
  const InputModel in = read_json_string(block_input());
  MeshOptions      options;
  options.quads.kind = ElementKind::quads;
  const Mesher mesher(in.domain, options);
  Mesh         mesh = mesher.generate(UniformSizeField(0.4)).mesh;
  ASSERT_EQ(mesh.n_triangles(), 0u);
  make_higher_order(mesh, mesher.domain(), in.analysis);
  const AnalysisModel model = interpolate_analysis(mesh, mesher.domain(), in.analysis);
  ASSERT_EQ(model.stages.size(), 2u);
  auto quad_area = [](const Mesh &m) {
    double a = 0;
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      {
        const VertexId *v = &m.quads[4 * q];
        a += 0.5 * (cross(m.points[v[1]] - m.points[v[0]], m.points[v[2]] - m.points[v[0]]) +
                    cross(m.points[v[2]] - m.points[v[0]], m.points[v[3]] - m.points[v[0]]));
      }
    return a;
  };
  for (std::size_t n_done = 0; n_done <= 2; ++n_done)
    {
      const std::vector<bool> in_q = quads_in_model_after(model.stages, mesh.n_quads(), n_done);
      std::vector<bool>       drop(in_q.size());
      for (std::size_t q = 0; q < drop.size(); ++q)
        drop[q] = !in_q[q];
      EXPECT_EQ(
          std::size_t(std::count(drop.begin(), drop.end(), true)),
          n_done == 0 ? 0 : model.stages[0].quads.size() + (n_done == 2 ? model.stages[1].quads.size() : 0));
      const MeshSubset sub = remove_cells(mesh, std::vector<bool>(mesh.n_triangles(), false), drop);
      EXPECT_NEAR(quad_area(sub.mesh), 80.0 - 2.0 * double(n_done), 1e-9) << "after " << n_done << " stages";
      if (n_done < 2)
        continue;
      Generation g;
      g.mesh    = mesh;
      g.model   = model;
      g.problem = problem_from_analysis(in.analysis, model);
      dealii::Triangulation<2> tria;
      to_dealii(sub.mesh, tria);
      const ElasticitySolver solver(tria, 2, &sub.mesh);
      const ElasticSolution  s = solver.solve(subset_problem(g, sub, {{1, 20.0}}));
      EXPECT_LT(s.relative_residual, 1e-9);
      EXPECT_NEAR(s.applied_total.y, -20.0 * 76.0 - 10.0, 1e-9);
      EXPECT_LT(norm(s.reaction_total + s.applied_total), 1e-9 * norm(s.applied_total));
    }
  EXPECT_GT(model.stages[0].quads.size(), 8u);
}

TEST(Staging, RemeshBetweenStagesReequilibratesAndKeepsTheNextStageExact)
{
  // The block of the first test with gravity and its geostatic stress: stage 0, the
  // upper stage on the first mesh, then a new mesh before the lower stage.
  const InputModel            in = read_json_string(block_input(
                 R"("initial_stress": { "geostatic": { "surface": 8, "layers": [ { "top": 8, "gamma": 20, "K0": 0.5 } ] } },)"));
  const std::map<int, double> gamma{{1, 20.0}};
  const Mesher                mesher(in.domain);
  const Generation            g0 = make_generation(mesher, in, 0.4);

  // Stages 0 and 1 on the first mesh.
  std::vector<std::vector<Stress>> stress;
  std::vector<std::vector<Point>>  points;
  MeshSubset                       previous = model_after(g0, 0);
  double                           u_stage  = 0;
  for (std::size_t stage = 0; stage <= 1; ++stage)
    {
      const MeshSubset         current = model_after(g0, stage);
      dealii::Triangulation<2> tria;
      to_dealii(current.mesh, tria);
      const ElasticitySolver solver(tria, 2, &current.mesh);
      ElasticityProblem      p = subset_problem(g0, current, gamma);
      std::vector<bool>      added;
      p.initial_stress =
          stage == 0
              ? initial_stress_from(solver, [&](Point x) { return Stress(in.analysis.initial_stress.at(x)); })
              : carry_stress(previous, stress, points, current, solver, g0.mesh.n_triangles(), added);
      const ElasticSolution s = solver.solve(p);
      ASSERT_LT(s.relative_residual, 1e-9);
      for (std::size_t v = 0; v < current.mesh.n_vertices() && stage == 1; ++v)
        u_stage = std::max(u_stage, norm(solver.node_displacement(s.displacement, VertexId(v))));
      stress   = s.stress;
      points   = solver.quadrature_points();
      previous = current;
    }

  // The new mesh of the whole domain; the upper stage's region is void by the stage
  // sets of the new mesh, exactly.
  const Generation g1      = make_generation(mesher, in, 0.3);
  const MeshSubset current = model_after(g1, 1);
  EXPECT_NE(g1.mesh.n_triangles(), g0.mesh.n_triangles());
  EXPECT_EQ(current.mesh.n_triangles(), g1.mesh.n_triangles() - g1.model.stages[0].elements.size());
  EXPECT_NEAR(area(current.mesh), 78.0, 1e-9);
  // The same remesh with the part excavated for good as a hole (one seed from the old
  // mesh, afd::points_inside_parts): nothing meshed there, the same ground, which the
  // stage sets leave as it is.
  {
    std::vector<bool> gone(g0.mesh.n_triangles(), false);
    for (const TriangleId t : g0.model.stages[0].elements)
      gone[t] = true;
    Domain holed     = mesher.domain();
    holed.hole_seeds = points_inside_parts(g0.mesh, gone);
    ASSERT_EQ(holed.hole_seeds.size(), 1u);
    const Mesher     holed_mesher(holed);
    const Generation gh = make_generation(holed_mesher, in, 0.3);
    EXPECT_TRUE(gh.model.stages[0].elements.empty());
    EXPECT_NEAR(area(gh.mesh, gh.model.stages[1].elements), 2.0, 1e-9);
    EXPECT_NEAR(area(gh.mesh), 78.0, 1e-9);
    EXPECT_EQ(model_after(gh, 1).mesh.n_triangles(), gh.mesh.n_triangles());
    EXPECT_LT(gh.mesh.n_triangles(), g1.mesh.n_triangles());
  }
  dealii::Triangulation<2> tria;
  to_dealii(current.mesh, tria);
  const ElasticitySolver solver(tria, 2, &current.mesh);
  std::vector<Point>     new_points;
  std::vector<int>       new_regions;
  for (std::size_t c = 0; c < solver.quadrature_points().size(); ++c)
    for (const Point &x : solver.quadrature_points()[c])
      new_points.push_back(x), new_regions.push_back(current.mesh.triangle_region[c]);

  // A constant stress survives the remesh exactly.
  const Stress                     constant{{-3.0, -7.0, 2.0}};
  std::vector<std::vector<Stress>> uniform(points.size());
  for (std::size_t c = 0; c < points.size(); ++c)
    uniform[c].assign(points[c].size(), constant);
  const std::vector<double> moved = transfer_point_field_by_region(
      previous.mesh, stress_field(points, uniform), new_points, new_regions, {2});
  for (std::size_t i = 0; i < new_points.size(); ++i)
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(moved[3 * i + k], constant[k], 1e-12) << "point " << i;

  // The state: transferred, out of balance by the transfer error, re-equilibrated
  // with the same fixities to round-off, at a displacement much smaller than the
  // stage's own.
  const std::vector<double> sigma = transfer_point_field_by_region(
      previous.mesh, stress_field(points, stress), new_points, new_regions, {2});
  ElasticityProblem p = subset_problem(g1, current, gamma);
  std::size_t       i = 0;
  for (const std::vector<Point> &cell : solver.quadrature_points())
    {
      p.initial_stress.emplace_back();
      for (std::size_t q = 0; q < cell.size(); ++q, ++i)
        p.initial_stress.back().push_back({{sigma[3 * i], sigma[3 * i + 1], sigma[3 * i + 2]}});
    }
  const EquilibriumReport transferred = solver.equilibrium(p, p.initial_stress);
  EXPECT_GT(transferred.relative_residual, 1e-8);
  const ElasticSolution re = solver.solve(p);
  EXPECT_LT(re.relative_residual, 1e-12);
  EXPECT_LT(norm(re.reaction_total + re.applied_total), 1e-9 * norm(re.applied_total));
  EXPECT_NEAR(re.applied_total.y, -20.0 * 78.0 - 10.0, 1e-9);
  double du = 0;
  for (std::size_t v = 0; v < current.mesh.n_vertices(); ++v)
    du = std::max(du, norm(solver.node_displacement(re.displacement, VertexId(v))));
  EXPECT_LT(du, 0.1 * u_stage);

  // The next stage on the new mesh: its set is exact (2 m², all of it in the model),
  // it removes exactly that, and the solve balances.
  const StageSet &lower = g1.model.stages[1];
  EXPECT_NEAR(area(g1.mesh, lower.elements), 2.0, 1e-9);
  const MeshSubset next = model_after(g1, 2);
  EXPECT_EQ(current.mesh.n_triangles() - next.mesh.n_triangles(), lower.elements.size());
  EXPECT_NEAR(area(next.mesh), 76.0, 1e-9);
  dealii::Triangulation<2> next_tria;
  to_dealii(next.mesh, next_tria);
  const ElasticitySolver next_solver(next_tria, 2, &next.mesh);
  ElasticityProblem      q = subset_problem(g1, next, gamma);
  std::vector<bool>      added;
  q.initial_stress = carry_stress(current, re.stress, solver.quadrature_points(), next, next_solver,
                                  g1.mesh.n_triangles(), added);
  EXPECT_EQ(std::count(added.begin(), added.end(), true), 0);
  EXPECT_GT(next_solver.equilibrium(q, q.initial_stress).relative_residual, 1e-3);
  const ElasticSolution s = next_solver.solve(q);
  EXPECT_LT(s.relative_residual, 1e-9);
  EXPECT_LT(norm(s.reaction_total + s.applied_total), 1e-9 * norm(s.applied_total));
}

TEST(Staging, InModelAfterFollowsTheStagesInOrder)
{
  // Triangle 0: ground; 1: excavated by stage 0; 2: excavated by 0, lined by 2
  // (a lining where ground was); 3: a fill, void until stage 1 builds it.
  using Action                                  = StageSpec::Action;
  const std::vector<StageSet>          stages   = {{"dig", Action::excavate, {1, 2}, {}, {}, {}},
                                                   {"fill", Action::construct, {3}, {}, {}, {}},
                                                   {"line", Action::construct, {2}, {}, {}, {}}};
  const std::vector<std::vector<bool>> expected = {{true, true, true, false},
                                                   {true, false, false, false},
                                                   {true, false, false, true},
                                                   {true, false, true, true}};
  for (std::size_t n = 0; n < expected.size(); ++n)
    EXPECT_EQ(in_model_after(stages, 4, n), expected[n]) << "after " << n << " stages";
  EXPECT_EQ(in_model_after(stages, 4, 7), expected.back()); // more stages than there are
}

TEST(Staging, RegionWiseTransferKeepsAJumpAtAnInterface)
{
  // Two layers meeting at y = 4, a field linear in each with a jump at the interface
  // (as K0 makes σ_xx jump): region by region the transfer is exact, across the
  // interface the patches smear the jump.
  const InputModel in = read_json_string(R"({
    "format": "afdmesh", "version": 1,
    "loops": [ { "region": 1, "points": [[0, 0], [10, 0], [10, 4], [0, 4]] },
               { "region": 2, "points": [[0, 4], [10, 4], [10, 8], [0, 8]] } ] })");
  const Mesher     mesher(in.domain);
  const Mesh       from  = mesher.generate(UniformSizeField(0.5)).mesh;
  const Mesh       to    = mesher.generate(UniformSizeField(0.35)).mesh;
  auto             field = [](Point x, int region) {
    return region == 1 ? 2.0 + 0.5 * x.x - 1.5 * x.y : -7.0 + 0.25 * x.x + 3.0 * x.y;
  };
  auto inner_points = [](const Mesh &m, std::size_t t) {
    std::vector<Point> p;
    for (int k = 0; k < 3; ++k) // the 3-point rule's points: 2/3 towards each corner
      p.push_back((2.0 / 3.0) * m.vertex(TriangleId(t), k) +
                  (1.0 / 6.0) *
                      (m.vertex(TriangleId(t), (k + 1) % 3) + m.vertex(TriangleId(t), (k + 2) % 3)));
    return p;
  };
  CellPointField old;
  for (std::size_t t = 0; t < from.n_triangles(); ++t)
    {
      const std::vector<Point> p = inner_points(from, t);
      std::vector<double>      v;
      for (const Point &x : p)
        v.push_back(field(x, from.triangle_region[t]));
      old.add_cell(p, v);
    }
  std::vector<Point> points;
  std::vector<int>   regions;
  for (std::size_t t = 0; t < to.n_triangles(); ++t)
    for (const Point &x : inner_points(to, t))
      points.push_back(x), regions.push_back(to.triangle_region[t]);
  const std::vector<double> by_region       = transfer_point_field_by_region(from, old, points, regions, {1});
  const std::vector<double> across          = transfer_point_field(from, old, points, {1});
  double                    worst_by_region = 0, worst_across = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    {
      worst_by_region = std::max(worst_by_region, std::abs(by_region[i] - field(points[i], regions[i])));
      worst_across    = std::max(worst_across, std::abs(across[i] - field(points[i], regions[i])));
    }
  EXPECT_LT(worst_by_region, 1e-10);
  EXPECT_GT(worst_across, 0.1); // the jump is 9 − 0.25 x + 4.5 ≥ 11 at y = 4
  EXPECT_THROW(transfer_point_field_by_region(from, old, points, std::vector<int>(points.size(), 3), {1}),
               InputError);
}
