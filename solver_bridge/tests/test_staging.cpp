/// @file test_staging.cpp
/// Staged excavation as examples/tunnel_excavation's `layered` scenario does it:
/// stage sets removed from the mesh with their stress carried cell by cell, one solve
/// per stage. Checks that each stage removes exactly the elements of its set and
/// that the supports balance the applied loads after every stage.

#include <afd/analysis.h>
#include <afd/io.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace afd;

namespace
{
  double area(const Mesh &m)
  {
    double a = 0;
    for (std::size_t t = 0; t < m.n_triangles(); ++t)
      a += 0.5 * cross(m.vertex(TriangleId(t), 1) - m.vertex(TriangleId(t), 0),
                       m.vertex(TriangleId(t), 2) - m.vertex(TriangleId(t), 0));
    return a;
  }
} // namespace

TEST(Staging, StageSetsRemovedAsDeclaredAndReactionsBalance)
{
  // A block under hydrostatic in-situ stress and a load on part of its top; two
  // rectangular stages one above the other (straight outlines: areas are exact).
  const InputModel in = read_json_string(R"({
    "format": "afdmesh", "version": 1,
    "loops": [ { "region": 1, "points": [[0, 0], [10, 0], [10, 8], [6, 8], [4, 8], [0, 8]],
                 "markers": [1, 2, 3, 5, 3, 2] } ],
    "materials": [ { "region": 1, "order": 2, "properties": { "E": 1000, "nu": 0.3 } } ],
    "boundary_conditions": [ { "marker": 1, "fix": "xy" }, { "marker": 2, "fix": "x" } ],
    "loads": [ { "marker": 5, "traction": [0, -5] } ],
    "stages": [ { "name": "upper", "points": [[4, 4], [6, 4], [6, 5], [4, 5]] },
                { "name": "lower", "points": [[4, 3], [6, 3], [6, 4], [4, 4]] } ] })");
  const Mesher mesher(in.domain);
  Mesh         mesh = mesher.generate(UniformSizeField(0.4)).mesh;
  make_higher_order(mesh, mesher.domain(), in.analysis);
  const AnalysisModel     model = interpolate_analysis(mesh, mesher.domain(), in.analysis);
  const ElasticityProblem full  = problem_from_analysis(in.analysis, model);
  ASSERT_EQ(model.stages.size(), 2u);

  // Current mesh, its triangles' and vertices' numbers in the first mesh, stresses.
  std::vector<TriangleId>               origin(mesh.n_triangles());
  std::vector<VertexId>                 vertex_origin(mesh.n_vertices());
  std::vector<std::vector<Stress>>      stress;
  std::vector<std::vector<Point>>       points;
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
          const StageSet   &set = model.stages[stage - 1];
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
        EXPECT_GT(solver.equilibrium(p, p.initial_stress).relative_residual, 1e-3) << stage;
      const ElasticSolution s = solver.solve(p);
      EXPECT_NEAR(s.applied_total.y, -10.0, 1e-12) << stage; // 5 kN/m over 2 m, on every stage
      EXPECT_LT(norm(s.reaction_total + s.applied_total), 1e-9 * norm(s.applied_total)) << stage;
      EXPECT_LT(s.relative_residual, 1e-9) << stage;
      stress = s.stress;
      points = solver.quadrature_points();
    }
}
