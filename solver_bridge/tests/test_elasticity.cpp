// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Plane-strain elasticity: patch tests (uniform stress exact for degrees 1 and 2,
// displacement of the plane-strain law), two materials in series, pure bending exact
// with quadratic elements, the analysis model's nodal fixities and consistent forces on
// 6-node triangles, initial stress relaxed on free sides, reactions balancing the
// applied loads, and typed errors for bad input.
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace afd;

namespace
{
  /// [0, w] × [0, 1], markers bottom 1, right 2, top 3, left 4.
  Domain strip(double w = 2.0)
  {
    DomainBuilder builder("strip");
    builder.add_loop({{0, 0}, {w, 0}, {w, 1}, {0, 1}}, LoopKind::region, 1, {1, 2, 3, 4});
    return builder.build();
  }

  Mesh checked_mesh(const Domain &domain, double h)
  {
    Mesh mesh = Mesher(domain).generate(UniformSizeField(h)).mesh;
    for (const std::string &problem : check_mesh(mesh, domain))
      ADD_FAILURE() << problem;
    return mesh;
  }

  double max_stress_deviation(const ElasticSolution &s, const std::function<Stress(Point)> &exact,
                              const ElasticitySolver &solver)
  {
    double dev = 0;
    for (std::size_t c = 0; c < s.stress.size(); ++c)
      for (std::size_t q = 0; q < s.stress[c].size(); ++q)
        {
          const Stress e = exact(solver.quadrature_points()[c][q]);
          for (int k = 0; k < 3; ++k)
            dev = std::max(dev, std::abs(s.stress[c][q][k] - e[k]));
        }
    return dev;
  }

  /// Rollers on the left (x) and bottom (y), a uniform traction S on the right.
  ElasticityProblem uniaxial(double S, ElasticMaterial m)
  {
    ElasticityProblem p;
    p.materials[1] = m;
    p.boundary_fixities.push_back({4, fix_x, {}});
    p.boundary_fixities.push_back({1, fix_y, {}});
    p.tractions.push_back({2, [S](Point, Point) { return Point{S, 0}; }});
    return p;
  }
} // namespace

TEST(Elasticity, UniformTensionIsExactForBothDegrees)
{
  const Mesh               mesh = checked_mesh(strip(), 0.2);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  const ElasticMaterial m{200.0, 0.3};
  const double          S = 3.0;
  for (unsigned degree : {1u, 2u})
    {
      const ElasticitySolver solver(tria, degree, &mesh);
      const ElasticSolution  s = solver.solve(uniaxial(S, m));
      EXPECT_LT(max_stress_deviation(
                    s,
                    [&](Point) {
                      return Stress{{S, 0, 0}};
                    },
                    solver),
                1e-10 * S)
          << degree;
      // Plane strain: ε_xx = (1 − ν²) S / E.
      const auto   u     = solver.vertex_displacements(s.displacement);
      const double exx   = (1 - 0.09) * S / 200.0;
      double       worst = 0;
      for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
        worst = std::max(worst, std::abs(u[2 * v] - exx * mesh.points[v].x));
      EXPECT_LT(worst, 1e-12) << degree;
      // The right edge carries S · 1; the rollers on the left push back as much.
      EXPECT_NEAR(s.applied_total.x, S, 1e-12);
      EXPECT_NEAR(s.reaction_total.x, -S, 1e-10);
      EXPECT_NEAR(s.reaction_total.y + s.applied_total.y, 0.0, 1e-10);
      EXPECT_LT(s.relative_residual, 1e-10);
      // Strain energy ½ σ ε V.
      EXPECT_NEAR(s.strain_energy, 0.5 * S * exx * 2.0, 1e-12);
    }
}

TEST(Elasticity, TwoMaterialsInSeriesStretchByTheirOwnModuli)
{
  DomainBuilder builder("two materials");
  builder.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1, {1, 0, 3, 4});
  builder.add_loop({{1, 0}, {2, 0}, {2, 1}, {1, 1}}, LoopKind::region, 2, {1, 2, 3, 0});
  const Domain             domain = builder.build();
  const Mesh               mesh   = checked_mesh(domain, 0.15);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  // ν = 0, so the two materials need no lateral compatibility: u_x is piecewise linear.
  ElasticityProblem p = uniaxial(1.0, {10.0, 0.0});
  p.materials[2]      = {40.0, 0.0};
  const ElasticitySolver solver(tria, 1, &mesh);
  const ElasticSolution  s = solver.solve(p);
  const auto             u = solver.vertex_displacements(s.displacement);
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
    {
      const double x = mesh.points[v].x;
      EXPECT_NEAR(u[2 * v], x <= 1 ? x / 10.0 : 0.1 + (x - 1) / 40.0, 1e-12);
    }
  EXPECT_NEAR(s.reaction_total.x + s.applied_total.x, 0.0, 1e-12);
}

TEST(Elasticity, PureBendingIsExactWithQuadraticElements)
{
  // σ_xx = k y on [0, 4] × [−½, ½]: a linear stress, a quadratic displacement.
  DomainBuilder builder("beam");
  builder.add_loop({{0, -0.5}, {4, -0.5}, {4, 0.5}, {0, 0.5}, {0, 0}}, LoopKind::region, 1, {1, 2, 3, 4, 4});
  const Domain             domain = builder.build();
  const Mesh               mesh   = checked_mesh(domain, 0.25);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  const double      k = 5.0;
  ElasticityProblem p;
  p.materials[1] = {1000.0, 0.25};
  p.boundary_fixities.push_back({4, fix_x, {}});
  p.nodal_fixities.push_back({mesh.input_vertex[4], fix_y, {}}); // (0, 0)
  p.tractions.push_back({2, [k](Point x, Point) { return Point{k * x.y, 0}; }});
  const ElasticitySolver solver(tria, 2, &mesh);
  const ElasticSolution  s = solver.solve(p);
  EXPECT_LT(max_stress_deviation(
                s,
                [k](Point x) {
                  return Stress{{k * x.y, 0, 0}};
                },
                solver),
            1e-9 * k);
  // A pure moment: no net force anywhere.
  EXPECT_NEAR(s.applied_total.x, 0.0, 1e-12);
  EXPECT_NEAR(s.reaction_total.x, 0.0, 1e-10);
  EXPECT_NEAR(s.reaction_total.y, 0.0, 1e-10);
  // Linear elements cannot represent it: their stress is visibly off.
  const ElasticitySolver linear(tria, 1, &mesh);
  const ElasticSolution  s1 = linear.solve(p);
  EXPECT_GT(max_stress_deviation(
                s1,
                [k](Point x) {
                  return Stress{{k * x.y, 0, 0}};
                },
                linear),
            1e-3 * k);
}

TEST(Elasticity, AnalysisModelOnSixNodeTriangles)
{
  // The analysis input of the JSON format: rollers by marker, a distributed load, the
  // material's E and nu; 6-node triangles around an exact circular hole.
  const InputModel in   = read_json_string(R"({
    "format": "afdmesh", "version": 1,
    "loops": [ { "region": 1, "points": [[0, 0], [4, 0], [4, 2], [0, 2]], "markers": [1, 2, 3, 4] },
               { "kind": "hole", "circle": { "centre": [2, 1], "radius": 0.4 }, "markers": 5 } ],
    "materials": [ { "region": 1, "name": "steel", "order": 2, "properties": { "E": 210, "nu": 0.3 } } ],
    "boundary_conditions": [ { "marker": 4, "fix": "x" }, { "point": [0, 0], "fix": "xy" } ],
    "loads": [ { "marker": 2, "traction": [2, 0], "traction_end": [4, 0] } ] })");
  Mesh             mesh = Mesher(in.domain).generate(UniformSizeField(0.25)).mesh;
  for (const std::string &problem : check_mesh(mesh, in.domain))
    ADD_FAILURE() << problem;
  make_higher_order(mesh, in.domain, in.analysis);
  const AnalysisModel      model = interpolate_analysis(mesh, in.domain, in.analysis);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  const ElasticitySolver  solver(tria, 2, &mesh);
  const ElasticityProblem p = problem_from_analysis(in.analysis, model);
  ASSERT_EQ(p.materials.count(1), 1u);
  EXPECT_DOUBLE_EQ(p.materials.at(1).youngs_modulus, 210.0);
  const ElasticSolution s = solver.solve(p);
  // ∫ traction = 2 · (2 + 4)/2 = 6, applied through corner and midside nodes.
  EXPECT_NEAR(s.applied_total.x, 6.0, 1e-12);
  EXPECT_NEAR(s.applied_total.x, model.nodal_total.x, 1e-12);
  EXPECT_NEAR(s.reaction_total.x, -6.0, 1e-9);
  EXPECT_NEAR(s.reaction_total.y, 0.0, 1e-9);
  EXPECT_LT(s.relative_residual, 1e-9);
  // The left edge is held in x at every node, corners and midside alike.
  std::size_t n_left = 0;
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
    if (mesh.points[v].x == 0.0)
      {
        EXPECT_EQ(solver.node_displacement(s.displacement, VertexId(v)).x, 0.0);
        ++n_left;
      }
  EXPECT_GT(n_left, 10u);
  // Midside nodes are not triangulation vertices: their displacement comes from the
  // line dofs, and the stretched plate moves them (here: one inside, off the hole).
  bool moved = false;
  for (std::size_t t = 0; t < mesh.n_triangles() && !moved; ++t)
    moved = solver.node_displacement(s.displacement, mesh.triangle_midside[3 * t]).x != 0.0;
  EXPECT_TRUE(moved);
  // The plate is stretched: the right edge moves right.
  double     right = 0;
  const auto u     = solver.vertex_displacements(s.displacement);
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
    if (mesh.points[v].x == 4.0)
      right = std::max(right, u[2 * v]);
  EXPECT_GT(right, 0.0);
}

TEST(Elasticity, InitialStressRelaxesOnFreeSides)
{
  // σ0 = −p I with rollers on the left and bottom: the free right and top sides
  // unload, the total stress vanishes and the body expands by C⁻¹(p I).
  const Mesh               mesh = checked_mesh(strip(), 0.2);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  const double      pr = 2.0, E = 100.0, nu = 0.2;
  ElasticityProblem p;
  p.materials[1] = {E, nu};
  p.boundary_fixities.push_back({4, fix_x, {}});
  p.boundary_fixities.push_back({1, fix_y, {}});
  for (unsigned degree : {1u, 2u})
    {
      const ElasticitySolver solver(tria, degree, &mesh);
      p.initial_stress        = initial_stress_from(solver, [pr](Point) { return Stress{{-pr, -pr, 0}}; });
      const ElasticSolution s = solver.solve(p);
      EXPECT_LT(max_stress_deviation(
                    s,
                    [](Point) {
                      return Stress{{0, 0, 0}};
                    },
                    solver),
                1e-10 * pr);
      const auto   u   = solver.vertex_displacements(s.displacement);
      const double exx = (1 + nu) * (1 - 2 * nu) * pr / E;
      for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
        {
          EXPECT_NEAR(u[2 * v], exx * mesh.points[v].x, 1e-12);
          EXPECT_NEAR(u[2 * v + 1], exx * mesh.points[v].y, 1e-12);
        }
      // The initial stress alone, before the solve, is out of balance on the free sides.
      p.initial_stress = initial_stress_from(solver, [pr](Point) { return Stress{{-pr, -pr, 0}}; });
      const EquilibriumReport before = solver.equilibrium(p, p.initial_stress);
      EXPECT_GT(before.relative_residual, 0.01);
    }
}

TEST(Elasticity, BadInputIsATypedError)
{
  const Mesh               mesh = checked_mesh(strip(), 0.3);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  EXPECT_THROW(ElasticitySolver(tria, 3, &mesh), OptionError);
  const ElasticitySolver solver(tria, 1, &mesh);
  ElasticityProblem      p = uniaxial(1.0, {1.0, 0.3});
  p.materials.clear();
  p.materials[7] = {1.0, 0.3};
  EXPECT_THROW(solver.solve(p), InputError); // region 1 has no material
  p = uniaxial(1.0, {1.0, 0.5});
  EXPECT_THROW(solver.solve(p), InputError); // incompressible: not for this formulation
  p = uniaxial(1.0, {1.0, 0.3});
  p.nodal_forces.assign(3, Point{});
  EXPECT_THROW(solver.solve(p), InputError); // wrong size
  AnalysisInput input;
  input.materials.push_back({1, "clay", 1, R"({"E": 10})"});
  EXPECT_THROW(elastic_materials(input), InputError); // no nu
}

TEST(Elasticity, ExcavationUnderHydrostaticStressMatchesTheClosedForm)
{
  // A quadrant of ground with a tunnel of radius 1 (region 2, wall marker 5, an exact
  // arc) under σ0 = −p0 I: removing the tunnel's cells leaves σ0 unbalanced on the
  // wall only, and the wall moves in by about p0 a / (2G) (the far edges at 12 radii
  // stiffen it by ~(a/L)²).
  DomainBuilder builder("tunnel");
  const double  a = 1, L = 12;
  builder.add_curved_loop({{{a, 0}, {}, 1},
                           {{L, 0}, {}, 2},
                           {{L, L}, {}, 3},
                           {{0, L}, {}, 4},
                           {{0, a}, {Curve::arc({0, a}, {a, 0}, {0, 0}, false)}, 5}},
                          LoopKind::region, 1);
  builder.add_curved_loop(
      {{{0, 0}, {}, 1}, {{a, 0}, {Curve::arc({a, 0}, {0, a}, {0, 0}, true)}, 5}, {{0, a}, {}, 4}},
      LoopKind::region, 2);
  const Domain              domain  = builder.build();
  std::vector<DensityPoint> density = {{{0, 0}, 0.1, 0},     {{a, 0}, 0.1, 0}, {{0, a}, 0.1, 0},
                                       {{0.7, 0.7}, 0.1, 0}, {{L, 0}, 2, 0},   {{0, L}, 2, 0},
                                       {{L, L}, 2, 0},       {{4, 4}, 1.2, 0}};
  DensityFieldOptions       options;
  options.gradation = 0.3;
  options.bounds    = domain.bounding_box();
  const Mesh full   = Mesher(domain).generate(DensitySizeField(density, options)).mesh;
  for (const std::string &problem : check_mesh(full, domain))
    ADD_FAILURE() << problem;
  std::vector<bool> tunnel(full.n_triangles());
  for (std::size_t t = 0; t < tunnel.size(); ++t)
    tunnel[t] = full.triangle_region[t] == 2;
  const MeshSubset         sub = remove_cells(full, tunnel);
  dealii::Triangulation<2> tria;
  DealiiMeshOptions        mo;
  mo.marker_manifold[5] = 1;
  to_dealii(sub.mesh, tria, mo);
  tria.set_manifold(1, dealii::SphericalManifold<2>(dealii::Point<2>(0, 0)));
  const double      p0 = 100, E = 1000, nu = 0.25, G = E / (2 * (1 + nu));
  ElasticityProblem p;
  p.materials[1]      = {E, nu};
  p.boundary_fixities = {{1, fix_y, {}}, {4, fix_x, {}}, {2, fix_x | fix_y, {}}, {3, fix_x | fix_y, {}}};
  const ElasticitySolver solver(tria, 2, &sub.mesh);
  p.initial_stress = initial_stress_from(solver, [p0](Point) { return Stress{{-p0, -p0, 0}}; });
  EXPECT_GT(solver.equilibrium(p, p.initial_stress).relative_residual, 1e-3); // the wall is unloaded
  const ElasticSolution s = solver.solve(p);
  EXPECT_LT(s.relative_residual, 1e-10);
  double sum = 0;
  int    n   = 0;
  for (std::size_t v = 0; v < sub.mesh.n_vertices(); ++v)
    if (std::abs(norm(sub.mesh.points[v]) - a) < 1e-9)
      {
        const Point u = solver.node_displacement(s.displacement, VertexId(v));
        sum -= (u.x * sub.mesh.points[v].x + u.y * sub.mesh.points[v].y) / a;
        ++n;
      }
  ASSERT_GT(n, 10);
  const double exact = p0 * a / (2 * G), u_wall = sum / n;
  EXPECT_LT(u_wall, exact);        // the fixed far edges make it stiffer...
  EXPECT_GT(u_wall, 0.97 * exact); // ...by little
  EXPECT_NEAR(s.reaction_total.x, 0.0, 1e-9 * p0 * L);
}

// Element order per region, in deal.II: a linear region around a quadratic inclusion
// (with a straight and a curved interface). The mesh's transition elements carry
// the inclusion's midside nodes on the interface; deal.II's hp constraints tie those
// dofs to the linear trace, so the space is conforming and the patch test passes: a
// linear displacement prescribed on the outer boundary is reproduced at every node,
// corner and midside, with uniform stress everywhere; the constrained dofs are exactly
// the interface midside nodes'.
TEST(Elasticity, PerRegionOrdersPassThePatchTestAcrossTheInterface)
{
  for (const bool curved : {false, true})
    {
      SCOPED_TRACE(curved ? "curved interface" : "straight interface");
      const std::string inner = curved ? R"("circle": { "centre": [1, 1], "radius": 0.55 })"
                                       : R"("points": [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]])";
      const InputModel  input = read_json_string(R"({ "loops": [
          { "region": 1, "points": [[0, 0], [2, 0], [2, 2], [0, 2]], "markers": 1 },
          { "region": 2, )" + inner + R"( } ],
        "materials": [ { "region": 1, "order": 1, "properties": { "E": 100, "nu": 0.3 } },
                       { "region": 2, "order": 2, "properties": { "E": 100, "nu": 0.3 } } ] })");
      const Mesher      mesher(input.domain);
      Mesh              mesh = mesher.generate(UniformSizeField(0.2)).mesh;
      make_higher_order(mesh, mesher.domain(), input.analysis);
      for (const std::string &problem : check_mesh(mesh, mesher.domain()))
        ADD_FAILURE() << problem;
      dealii::Triangulation<2> tria;
      to_dealii(mesh, tria);
      const ElasticitySolver solver(tria, input.analysis, &mesh);
      EXPECT_EQ(solver.degree(), 2u);

      // u = (0.01 + 0.02 x − 0.01 y, −0.02 + 0.005 x + 0.03 y) on the outer boundary.
      auto exact = [](Point p) {
        return Point{0.01 + 0.02 * p.x - 0.01 * p.y, -0.02 + 0.005 * p.x + 0.03 * p.y};
      };
      ElasticityProblem problem =
          problem_from_analysis(input.analysis, interpolate_analysis(mesh, mesher.domain(), input.analysis));
      problem.nodal_fixities.clear();
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        {
          const Point p = mesh.points[v];
          if (p.x < 1e-12 || p.y < 1e-12 || p.x > 2 - 1e-12 || p.y > 2 - 1e-12)
            problem.nodal_fixities.push_back({v, fix_x | fix_y, exact(p)});
        }
      const ElasticSolution s                  = solver.solve(problem);
      double                worst              = 0.0;
      std::size_t           n_transition_nodes = 0;
      for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
        for (int k = 0; k < 3; ++k)
          {
            const VertexId m = mesh.triangle_midside[3 * t + k];
            if (m == invalid_index)
              continue;
            n_transition_nodes += is_transition_triangle(mesh, t);
            // deal.II 9.4 maps triangles straight (MappingFE ignores manifolds): a
            // midside dof sits at its chord's midpoint, where the linear field is.
            const Point chord = 0.5 * (mesh.vertex(t, k) + mesh.vertex(t, (k + 1) % 3));
            worst = std::max(worst, distance(solver.node_displacement(s.displacement, m), exact(chord)));
          }
      for (VertexId v : mesh.triangles)
        worst = std::max(worst, distance(solver.node_displacement(s.displacement, v), exact(mesh.points[v])));
      EXPECT_GT(n_transition_nodes, 8u);
      EXPECT_LT(worst, 1e-12);
      // deal.II constrains the two components of each interface midside node, and
      // nothing else.
      std::set<VertexId> interface_nodes;
      for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
        if (is_transition_triangle(mesh, t))
          for (int k = 0; k < 3; ++k)
            if (mesh.triangle_midside[3 * t + k] != invalid_index)
              interface_nodes.insert(mesh.triangle_midside[3 * t + k]);
      dealii::AffineConstraints<double> hanging;
      dealii::DoFTools::make_hanging_node_constraints(solver.dof_handler(), hanging);
      EXPECT_EQ(hanging.n_constraints(), 2 * interface_nodes.size());
      const ElasticMaterial material{100, 0.3};
      const Stress          strain{0.02, 0.03, 0.5 * (-0.01 + 0.005)};
      EXPECT_LT(max_stress_deviation(
                    s, [&](Point) { return material.stress(strain); }, solver),
                1e-9);
    }
}

TEST(Elasticity, PerRegionOrderOutOfRangeIsATypedError)
{
  const Mesh               mesh = checked_mesh(strip(), 0.3);
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria);
  AnalysisInput orders;
  orders.default_order = 3;
  EXPECT_THROW(ElasticitySolver(tria, orders, &mesh), InputError);
}
