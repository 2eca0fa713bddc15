// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Initial stresses (initial_stress.cpp): geostatic stress from the materials under a
// sloping and a stepped ground, with and without a water table, against hand
// calculations; scattered stresses by eq. (1); and the bad input that is refused.
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>

#include "support/test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

using namespace afd;

namespace
{
  // Two inclined layers under a slope: ground z = 10 for x ≤ 5, down to z = 6 at
  // x = 15, then flat to x = 20; the interface falls from z = 5 at x = 0 to z = 3 at
  // x = 20 (z = 5 − 0.1 x). Layer 1 above it: γ = 18, γ_sat = 20, K0 = 0.5; layer 2
  // below: γ = 19, γ_sat = 21, K0 = 0.6.
  std::string slope(const std::string &stress, const std::string &material_1 = "")
  {
    return R"({
      "loops": [
        { "region": 2, "points": [[0, 0], [20, 0], [20, 3], [0, 5]] },
        { "region": 1, "points": [[0, 5], [20, 3], [20, 6], [15, 6], [5, 10], [0, 10]] } ],
      "materials": [
        { "region": 1, "name": "sand", )" +
           (material_1.empty() ? R"("unit_weight": 18, "unit_weight_saturated": 20, "K0": 0.5)"
                               : material_1) +
           R"( },
        { "region": 2, "name": "clay", "unit_weight": 19, "unit_weight_saturated": 21, "K0": 0.6 } ],
      "initial_stress": )" +
           stress + "}";
  }

  const std::string from_materials = R"({ "geostatic": { "from": "materials" } })";
  const std::string with_water =
      R"({ "geostatic": { "from": "materials", "water_table": { "level": 5, "unit_weight": 10 } } })";

  double slope_ground(double x)
  {
    return x <= 5 ? 10 : x <= 15 ? 10 - 0.4 * (x - 5) : 6;
  }
  double slope_interface(double x)
  {
    return 5 - 0.1 * x;
  }

  /// The hand calculation of the slope at (x, z): σ_xx, σ_yy, u.
  std::array<double, 3> slope_by_hand(double x, double z, bool water)
  {
    const double g = slope_ground(x), i = slope_interface(x), w = water ? 5.0 : -1e300;
    // ∫ of γ over [lo, hi] of one layer, γ_sat below the water.
    auto weigh = [&](double lo, double hi, double gamma, double gamma_sat) {
      lo = std::max(lo, z);
      if (!(hi > lo))
        return 0.0;
      const double wet = std::clamp(w, lo, hi) - lo;
      return gamma_sat * wet + gamma * (hi - lo - wet);
    };
    const double sv = -(weigh(i, g, 18, 20) + weigh(-1e300, i, 19, 21));
    const double u  = water ? 10 * std::max(0.0, w - z) : 0.0;
    const double k0 = z >= i ? 0.5 : 0.6;
    return {k0 * (sv + u) - u, sv, u};
  }

  struct Meshed
  {
    InputModel input;
    Domain     domain;
    MeshResult result;
  };

  Meshed mesh_json(const std::string &text, double h, ElementKind kind = ElementKind::triangles,
                   int order = 1)
  {
    Meshed m;
    m.input                        = read_json_string(text);
    m.input.analysis.default_order = order;
    for (MaterialSpec &mat : m.input.analysis.materials)
      mat.order = order;
    MeshOptions options;
    options.quads.kind = kind;
    const Mesher mesher(m.input.domain, options);
    m.domain = mesher.domain();
    m.result = mesher.generate(UniformSizeField(h));
    make_higher_order(m.result.mesh, m.domain, m.input.analysis);
    test::expect_valid(m.result.mesh, m.domain);
    return m;
  }

  void expect_stress(const InitialStressField &f, Point p, double sxx, double syy, double u)
  {
    const InitialStressField::State s = f.at(p);
    EXPECT_NEAR(s.stress[0], sxx, 1e-9) << "at " << p.x << ", " << p.y;
    EXPECT_NEAR(s.stress[1], syy, 1e-9) << "at " << p.x << ", " << p.y;
    EXPECT_EQ(s.stress[2], 0.0);
    EXPECT_NEAR(s.pore_pressure, u, 1e-9) << "at " << p.x << ", " << p.y;
  }
} // namespace

// Hand calculations (dry): at (2, 7) 3 m of layer 1, σ_v = −54, σ_h = 0.5 σ_v; at
// (10, 2) ground 8 and interface 4: σ_v = −(18·4 + 19·2) = −110, σ_h = 0.6 σ_v; at
// (17, 4) ground 6: σ_v = −36, σ_h = −18; at (5, 3), on the line through the slope's
// crest vertex, ground 10 and interface 4.5: σ_v = −(18·5.5 + 19·1.5) = −127.5.
TEST(InitialStress, TwoInclinedLayersUnderASlope)
{
  const Meshed             m = mesh_json(slope(from_materials), 0.8);
  const InitialStressField f(m.input.analysis.initial_stress, m.result.mesh, m.input.analysis.materials);
  EXPECT_FALSE(f.has_water());
  expect_stress(f, {2, 7}, -27, -54, 0);
  expect_stress(f, {10, 2}, -66, -110, 0);
  expect_stress(f, {17, 4}, -18, -36, 0);
  expect_stress(f, {5, 3}, -76.5, -127.5, 0);
  // At the ground: no stress.
  expect_stress(f, {2, 10}, 0, 0, 0);
}

// With the water table at z = 5 (γ_w = 10): (2, 7) is above it, unchanged; at (10, 2)
// σ_v = −(18·3 + 20·1 + 21·2) = −116, u = 30, σ'_v = −86, σ_h = 0.6·(−86) − 30 =
// −81.6; at (17, 4) σ_v = −(18 + 20) = −38, u = 10, σ_h = 0.5·(−28) − 10 = −24.
TEST(InitialStress, TwoInclinedLayersUnderASlopeWithWater)
{
  const Meshed             m = mesh_json(slope(with_water), 0.8);
  const InitialStressField f(m.input.analysis.initial_stress, m.result.mesh, m.input.analysis.materials);
  EXPECT_TRUE(f.has_water());
  expect_stress(f, {2, 7}, -27, -54, 0);
  expect_stress(f, {10, 2}, -81.6, -116, 30);
  expect_stress(f, {17, 4}, -24, -38, 10);
}

// Every integration point of the analysis model (triangles and quads, linear and
// quadratic) against the hand calculation at that point; the model file carries the
// pore pressure beside each stress.
TEST(InitialStress, EveryGaussPointMatchesTheHandCalculation)
{
  for (const bool water : {false, true})
    for (const ElementKind kind : {ElementKind::triangles, ElementKind::mixed})
      for (const int order : {1, 2})
        {
          const Meshed        m     = mesh_json(slope(water ? with_water : from_materials), 1.0, kind, order);
          const Mesh         &mesh  = m.result.mesh;
          const AnalysisModel model = interpolate_analysis(mesh, m.domain, m.input.analysis);
          ASSERT_EQ(model.gauss_points.size(), mesh.n_triangles() + mesh.n_quads());
          ASSERT_EQ(model.gauss_pore_pressure.size(), water ? model.gauss_points.size() : 0u);
          std::size_t n = 0;
          for (std::size_t e = 0; e < model.gauss_points.size(); ++e)
            for (std::size_t k = 0; k < model.gauss_points[e].size(); ++k, ++n)
              {
                const Point p    = model.gauss_points[e][k];
                const auto  hand = slope_by_hand(p.x, p.y, water);
                ASSERT_NEAR(model.gauss_stress[e][k][0], hand[0], 1e-9) << p.x << ", " << p.y;
                ASSERT_NEAR(model.gauss_stress[e][k][1], hand[1], 1e-9) << p.x << ", " << p.y;
                if (water)
                  {
                    ASSERT_NEAR(model.gauss_pore_pressure[e][k], hand[2], 1e-9);
                  }
              }
          EXPECT_GT(n, 100u);
          if (water && kind == ElementKind::mixed && order == 2)
            {
              const std::string path = ::testing::TempDir() + "afd_initial_stress.json";
              write_analysis(mesh, m.domain, m.input.analysis, model, path);
              std::ifstream        in(path);
              const nlohmann::json j = nlohmann::json::parse(in);
              std::remove(path.c_str());
              const auto &last = j["initial_stress"]["elements"].back();
              EXPECT_EQ(last["gauss"].size(), 9u);
              EXPECT_EQ(last["gauss"][0]["pore_pressure"].get<double>(), model.gauss_pore_pressure.back()[0]);
              EXPECT_EQ(last["centroid_pore_pressure"].get<double>(), model.element_pore_pressure.back());
            }
        }
}

// A stepped ground (z = 10 left of x = 10, z = 6 right of it), one material γ = 20,
// K0 = 0.5, and a round tunnel under the high part, which counts as ground: below its
// invert σ_v is the weight of the whole column up to the ground (greenfield).
TEST(InitialStress, SteppedGroundAndATunnel)
{
  const Meshed             m = mesh_json(R"({
      "loops": [
        { "region": 1, "points": [[0, 0], [20, 0], [20, 6], [10, 6], [10, 10], [0, 10]] },
        { "kind": "hole", "circle": { "centre": [4, 5], "radius": 1.5 } } ],
      "materials": [ { "region": 1, "unit_weight": 20, "K0": 0.5 } ],
      "initial_stress": { "geostatic": { "from": "materials" } } })",
                                         0.7);
  const InitialStressField f(m.input.analysis.initial_stress, m.result.mesh, m.input.analysis.materials);
  expect_stress(f, {8, 4}, -60, -120, 0);
  expect_stress(f, {15, 4}, -20, -40, 0);
  // On the step's line the column just right of it: ground 6.
  expect_stress(f, {10, 3}, -30, -60, 0);
  // Under and above the tunnel.
  expect_stress(f, {4, 2}, -80, -160, 0);
  expect_stress(f, {4, 8}, -20, -40, 0);
  // An explicit ground above the top of the mesh: the top material continues to it.
  InitialStressSpec spec = m.input.analysis.initial_stress;
  spec.ground            = Profile{{{0, 12}, {20, 12}}};
  const InitialStressField g(spec, m.result.mesh, m.input.analysis.materials);
  expect_stress(g, {15, 4}, -80, -160, 0);
  // And one below it: what is above the ground weighs nothing and has no stress.
  spec.ground = Profile{{{0, 8}}};
  const InitialStressField b(spec, m.result.mesh, m.input.analysis.materials);
  expect_stress(b, {8, 4}, -40, -80, 0);
  expect_stress(b, {8, 9}, 0, 0, 0);
}

// Quadratic elements round a tunnel: their integration points can lie between the
// chords of the mesh and the true circle, in no element; the gap still counts as
// ground, so every point of the one material has σ_v = −γ (10 − z) exactly.
TEST(InitialStress, CurvedElementsRoundATunnelSeeGroundAboveThem)
{
  for (const ElementKind kind : {ElementKind::triangles, ElementKind::quads})
    {
      const Meshed        m     = mesh_json(R"({
      "loops": [
        { "region": 1, "points": [[0, 0], [12, 0], [12, 10], [0, 10]] },
        { "kind": "hole", "circle": { "centre": [6, 5], "radius": 2 } } ],
      "materials": [ { "region": 1, "unit_weight": 20, "unit_weight_saturated": 22, "K0": 0.5 } ],
      "initial_stress": { "geostatic": { "from": "materials",
        "water_table": { "level": 8, "unit_weight": 10 } } } })",
                                            1.0, kind, 2);
      const AnalysisModel model = interpolate_analysis(m.result.mesh, m.domain, m.input.analysis);
      for (std::size_t e = 0; e < model.gauss_points.size(); ++e)
        for (std::size_t k = 0; k < model.gauss_points[e].size(); ++k)
          {
            const Point  p   = model.gauss_points[e][k];
            const double wet = std::max(0.0, 8 - p.y), u = 10 * wet;
            const double sv = -(20 * (10 - std::max(p.y, 8.0)) + 22 * wet);
            ASSERT_NEAR(model.gauss_stress[e][k][1], sv, 1e-9) << p.x << ", " << p.y;
            ASSERT_NEAR(model.gauss_stress[e][k][0], 0.5 * (sv + u) - u, 1e-9);
            ASSERT_NEAR(model.gauss_pore_pressure[e][k], u, 1e-9);
          }
      EXPECT_GT(model.gauss_points.size(), 50u);
    }
}

// A sloping water table (a polyline) and a vertical step in it.
TEST(InitialStress, WaterTablePolylineWithAStep)
{
  const Meshed             m = mesh_json(slope(R"({ "geostatic": { "from": "materials",
        "water_table": { "points": [[0, 8], [12, 5], [12, 4], [20, 4]], "unit_weight": 10 } } })"),
                                         1.0);
  const InitialStressField f(m.input.analysis.initial_stress, m.result.mesh, m.input.analysis.materials);
  // At x = 4: water 7, ground 10, interface 4.6; at (4, 6): σ_v = −(18·3 + 20·1) = −74,
  // u = 10, σ_h = 0.5·(−64) − 10 = −42.
  expect_stress(f, {4, 6}, -42, -74, 10);
  // At x = 16, right of the step: water 4, ground 6, interface 3.4; at (16, 2):
  // σ_v = −(18·2 + 20·0.6 + 21·1.4) = −77.4, u = 20, σ_h = 0.6·(−57.4) − 20 = −54.44.
  expect_stress(f, {16, 2}, -54.44, -77.4, 20);
}

// Scattered stresses: eq. (1) over the 4 nearest points, as the density field
// interpolates h. At (0.25, 0.5) the four unit-square corners weigh 16/5, 16/13, 16/5,
// 16/13 (1/r²) and the far point none: σ_xx = (16/5 · (1 + 3) + 16/13 · (2 + 4)) /
// (64/5 + 64/13)... = 41/18, where inverse distance over all points would give more.
TEST(InitialStress, ScatteredPointsByEquationOneOverTheFourNearest)
{
  InitialStressSpec s;
  s.kind   = InitialStressSpec::Kind::points;
  s.points = {{0, 0, 1, -1, 0}, {1, 0, 2, -2, 0}, {0, 1, 3, -3, 0}, {1, 1, 4, -4, 0}, {10, 10, 1000, 0, 9}};
  const InitialStressField f(s, Mesh{}, {});
  for (const auto &q : s.points)
    {
      const auto at = f.stress({q[0], q[1]});
      EXPECT_EQ(at[0], q[2]);
      EXPECT_EQ(at[1], q[3]);
      EXPECT_EQ(at[2], q[4]);
    }
  const auto v = f.stress({0.25, 0.5});
  EXPECT_NEAR(v[0], 41.0 / 18.0, 1e-13);
  EXPECT_NEAR(v[1], -41.0 / 18.0, 1e-13);
  EXPECT_EQ(v[2], 0.0);
  EXPECT_EQ(s.at({0.25, 0.5}), v);
  // The same weights as the size field's: h given as σ_xx at the same points.
  std::vector<DensityPoint> density;
  for (const auto &q : s.points)
    density.push_back({{q[0], q[1]}, q[2]});
  const DensitySizeField h(density);
  for (const Point p : {Point{0.25, 0.5}, Point{3, 2}, Point{0.9, 0.1}, Point{7, 9}})
    EXPECT_EQ(h.h(p), f.stress(p)[0]);
  // n_nearest = 5 reaches the far point.
  s.n_nearest = 5;
  EXPECT_GT(InitialStressField(s, Mesh{}, {}).stress({0.25, 0.5})[0], 2.5);
}

TEST(InitialStress, LayersStillWork)
{
  const InputModel in = read_json_string(R"({
      "loops": [ { "region": 1, "points": [[0, 0], [4, 0], [4, 8], [0, 8]] } ],
      "initial_stress": { "geostatic": { "surface": 8, "layers": [ { "top": 8, "gamma": 20, "K0": 0.5 } ] } } })");
  const auto       s  = in.analysis.initial_stress.at({1, 3});
  EXPECT_DOUBLE_EQ(s[1], -100);
  EXPECT_DOUBLE_EQ(s[0], -50);
}

// Bad input: a typed error naming what and where, found when the file is read.
TEST(InitialStress, BadInputIsRefusedWithItsLocation)
{
  // Found by the check against the domain (InputError) or while parsing (ParseError).
  auto rejected = [](const std::string &text, const std::vector<std::string> &parts,
                     const std::type_info &type = typeid(InputError)) {
    test::expect_rejected([&] { read_json_string(text, "slope.json"); }, type, parts);
  };
  const std::type_info &parse = typeid(ParseError);
  // The water table above the ground where it crosses the slope: named at the first
  // vertex where it is above (x = 15: water 7.5, ground 6).
  rejected(slope(R"({ "geostatic": { "from": "materials",
                    "water_table": { "points": [[0, 9], [20, 7]], "unit_weight": 10 } } })"),
           {"slope.json:", "initial_stress.geostatic.water_table", "x = 15", "z = 7.5", "ground at z = 6"});
  rejected(
      slope(R"({ "geostatic": { "from": "materials", "water_table": { "level": 7, "unit_weight": 10 } } })"),
      {"initial_stress.geostatic.water_table", "above the ground at z = 6"});
  rejected(slope(from_materials, R"("unit_weight": -18, "K0": 0.5)"),
           {"slope.json:", "materials[0].unit_weight", "\"sand\"", "-18", "zero or positive"});
  rejected(slope(from_materials, R"("unit_weight": 18, "K0": 0)"),
           {"materials[0].K0", "K0 must be positive"});
  rejected(slope(from_materials, R"("unit_weight": 18, "K0": -0.5)"), {"materials[0].K0"});
  rejected(slope(from_materials, R"("K0": 0.5)"), {"materials[0]", "no \"unit_weight\""});
  rejected(slope(from_materials, R"("unit_weight": 18)"), {"materials[0]", "no \"K0\""});
  rejected(slope(from_materials, R"("unit_weight": 18, "unit_weight_saturated": 17, "K0": 0.5)"),
           {"materials[0].unit_weight_saturated", "below its unit weight"});
  rejected(slope(from_materials, R"("unit_weight_saturated": 20, "K0": 0.5)"),
           {"materials[0].unit_weight_saturated", "needs \"unit_weight\""}, parse);
  // A region with no material.
  rejected(R"({ "loops": [ { "region": 3, "points": [[0, 0], [1, 0], [1, 1]] } ],
                "initial_stress": { "geostatic": { "from": "materials" } } })",
           {"initial_stress.geostatic", "loop 0 is of region 3", "which no material names"});
  rejected(slope(R"({ "geostatic": { "from": "materials", "water_table": { "level": 2 } } })"),
           {"water_table", "needs \"unit_weight\""}, parse);
  rejected(
      slope(R"({ "geostatic": { "from": "materials", "water_table": { "level": 2, "unit_weight": 0 } } })"),
      {"water_table.unit_weight", "must be positive"}, parse);
  rejected(slope(R"({ "geostatic": { "from": "materials", "ground": { "points": [[0, 11], [12, 11]] } } })"),
           {"initial_stress.geostatic.ground", "extend it over the whole domain", "(12, 11"});
  rejected(
      slope(
          R"({ "geostatic": { "from": "materials", "ground": { "points": [[0, 11], [22, 11], [21, 11]] } } })"),
      {"initial_stress.geostatic.ground.points[2]", "left to right"}, parse);
  rejected(slope(R"({ "geostatic": { "from": "layers" } })"),
           {"initial_stress.geostatic.from", "\"materials\""}, parse);
  rejected(slope(R"({ "geostatic": { "from": "materials", "surface": 3 } })"),
           {"initial_stress.geostatic.surface", "no \"surface\" or \"layers\""}, parse);
  rejected(slope(R"({ "geostatic": { "surface": 10, "layers": [ { "top": 10, "gamma": 18 } ],
                   "water_table": { "level": 2, "unit_weight": 10 } } })"),
           {"initial_stress.geostatic.water_table", "\"from\": \"materials\""}, parse);
  rejected(slope(R"({ "geostatic": { "surface": 10, "layers": [ { "top": 10, "gamma": -18 } ] } })"),
           {"initial_stress.geostatic.layers[0].gamma", "zero or positive"}, parse);
  rejected(slope(R"({ "points": [[0, 0, 1, 1, 0]], "n_nearest": 0 })"),
           {"initial_stress.n_nearest", "out of range"}, parse);
  // The line of the offending value is in the location.
  try
    {
      read_json_string("{\n \"loops\": [ { \"region\": 1, \"points\": [[0, 0], [4, 0], [4, 4], [0, 4]] } ],\n"
                       " \"materials\": [\n  { \"region\": 1,\n   \"unit_weight\": -1, \"K0\": 1 } ],\n"
                       " \"initial_stress\": { \"geostatic\": { \"from\": \"materials\" } } }",
                       "f.json");
      ADD_FAILURE() << "accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_EQ(e.location().line, 5) << e.what();
    }
}

// A region that the mesh has but no material (from a region seed the reader cannot
// see in the loops) is refused when the field is built, naming the region.
TEST(InitialStress, AMeshRegionWithoutMaterialIsNamed)
{
  Meshed m = mesh_json(slope(from_materials), 2.0);
  m.input.analysis.materials.pop_back();
  test::expect_rejected(
      [&] { InitialStressField(m.input.analysis.initial_stress, m.result.mesh, m.input.analysis.materials); },
      typeid(InputError), {"region 2 has no material"});
  EXPECT_THROW(m.input.analysis.initial_stress.at({1, 1}), ContractError);
  // The materials' values are checked by the field too.
  m.input.analysis.materials[0].k0 = -1;
  test::expect_rejected(
      [&] { InitialStressField(m.input.analysis.initial_stress, m.result.mesh, m.input.analysis.materials); },
      typeid(InputError), {"materials[0].K0", "K0 must be positive"});
}

// afdmesh refuses the water table above the ground before it writes anything.
TEST(InitialStress, TheCommandLineWritesNoOutputForBadInput)
{
  const std::string dir = ::testing::TempDir() + "afd_initial_stress_cli";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  {
    std::ofstream out(dir + "/in.json");
    out << slope(
        R"({ "geostatic": { "from": "materials", "water_table": { "level": 7, "unit_weight": 10 } } })");
  }
  const std::string cmd = std::string(AFD_CLI_PATH) + " " + dir + "/in.json --h 1 -o " + dir +
                          "/out.msh -o " + dir + "/out.vtu --analysis " + dir + "/model.json --quiet 2> " +
                          dir + "/err.txt";
  const int status = std::system(cmd.c_str());
  EXPECT_NE(status, 0);
  for (const char *name : {"/out.msh", "/out.vtu", "/model.json"})
    EXPECT_FALSE(std::ifstream(dir + name).good()) << name;
  std::ifstream     err(dir + "/err.txt");
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("water_table"), std::string::npos) << text;
  std::system(("rm -rf " + dir).c_str());
}
