// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The analysis model: boundary conditions, loads and stresses interpolated onto the
// mesh, stage sets, and the analysis-model file.
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/io/io.h>
#include <afd/mesher.h>

#include "support/test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>

#include <unistd.h>

using namespace afd;

namespace
{
  struct Meshed
  {
    InputModel input;
    Domain     domain;
    MeshResult result;
  };

  Meshed mesh_json(const std::string &text, double h)
  {
    Meshed m;
    m.input = read_json_string(text);
    Mesher mesher(m.input.domain);
    m.domain = mesher.domain();
    m.result = mesher.generate(UniformSizeField(h));
    make_higher_order(m.result.mesh, m.domain, m.input.analysis);
    compute_neighbors(m.result.mesh);
    return m;
  }

  // A plate with a hole: linearly varying traction on the right edge (marker 2),
  // fixed left edge (marker 4), roller bottom (marker 1), a uniform pressure on the hole.
  std::string plate(int order)
  {
    return R"({
      "loops": [
        { "region": 1, "points": [[0, 0], [4, 0], [4, 2], [0, 2]], "markers": [1, 2, 3, 4] },
        { "kind": "hole", "circle": { "centre": [1.5, 1], "radius": 0.5 }, "markers": 5 } ],
      "materials": [ { "region": 1, "name": "steel", "order": )" +
           std::to_string(order) + R"(, "properties": { "E": 210e9, "nu": 0.3 } } ],
      "boundary_conditions": [ { "marker": 4, "fix": "xy" }, { "marker": 1, "fix": "y" } ],
      "loads": [ { "marker": 2, "traction": [10, 0], "traction_end": [30, -4] },
                 { "marker": 5, "traction": [0, -1] },
                 { "point": [2.7, 2], "force": [0, -5] } ] })";
  }
} // namespace

class LoadsArePreserved : public ::testing::TestWithParam<int>
{
};

TEST_P(LoadsArePreserved, SumOfNodalForcesEqualsTheIntegralOfTheLoad)
{
  for (double h : {0.3, 0.11})
    {
      Meshed              m     = mesh_json(plate(GetParam()), h);
      const AnalysisModel model = interpolate_analysis(m.result.mesh, m.domain, m.input.analysis);
      // Exact: right edge of length 2 from (10, 0) to (30, −4): 2·(20, −2) = (40, −4);
      // hole: −1 × 2π·0.5 = −π; the point load (0, −5).
      EXPECT_NEAR(model.distributed_total.x, 40.0, 1e-12);
      EXPECT_NEAR(model.distributed_total.y, -4.0 - M_PI, 1e-12);
      EXPECT_NEAR(model.nodal_total.x, 40.0, 1e-12);
      EXPECT_NEAR(model.nodal_total.y, -9.0 - M_PI, 1e-12);
      // First moment of the edge load about y = 0: ∫ (10 + 10 y) y dy over [0, 2] = 20 + 80/3
      // for the x-component; the consistent forces reproduce it exactly (the load is linear).
      double moment = 0;
      for (VertexId v = 0; v < m.result.mesh.n_vertices(); ++v)
        if (m.result.mesh.points[v].x == 4.0)
          moment += model.nodal_forces[v].x * m.result.mesh.points[v].y;
      EXPECT_NEAR(moment, 20.0 + 80.0 / 3.0, 1e-10);
    }
}
INSTANTIATE_TEST_SUITE_P(Orders, LoadsArePreserved, ::testing::Values(1, 2));

TEST(Fixities, EveryNodeOfTheMarkedSegmentsIsFixed)
{
  Meshed              m      = mesh_json(plate(2), 0.2);
  const AnalysisModel model  = interpolate_analysis(m.result.mesh, m.domain, m.input.analysis);
  std::size_t         n_left = 0, n_bottom = 0;
  for (const NodalFixity &f : model.fixities)
    {
      const Point p = m.result.mesh.points[f.node];
      if (p.x == 0.0)
        {
          ++n_left;
          EXPECT_EQ(f.components, fix_x | fix_y);
        }
      else
        {
          EXPECT_EQ(p.y, 0.0);
          ++n_bottom;
          EXPECT_EQ(f.components, fix_y);
        }
    }
  std::size_t n_left_nodes = 0;
  for (const Point &p : m.result.mesh.points)
    n_left_nodes += p.x == 0.0;
  EXPECT_EQ(n_left, n_left_nodes);
  EXPECT_GT(n_bottom, 30u); // corners, and midside nodes on a 4-long edge at h = 0.2
}

TEST(PointLoads, ALoadInsideAnEdgeIsSplitByTheShapeFunctions)
{
  Meshed        m = mesh_json(plate(1), 0.25);
  AnalysisInput in;
  in.loads.push_back({0, Point{2.7, 2.0}, {}, {}, {0, -5}});
  const AnalysisModel model    = interpolate_analysis(m.result.mesh, m.domain, in);
  int                 n_loaded = 0;
  double              moment   = 0;
  for (VertexId v = 0; v < model.nodal_forces.size(); ++v)
    if (model.nodal_forces[v].y != 0)
      {
        ++n_loaded;
        EXPECT_EQ(m.result.mesh.points[v].y, 2.0);
        moment += model.nodal_forces[v].y * m.result.mesh.points[v].x;
      }
  EXPECT_EQ(n_loaded, 2);
  EXPECT_NEAR(model.nodal_total.y, -5.0, 1e-14);
  EXPECT_NEAR(moment, -5.0 * 2.7, 1e-12); // the split keeps the point of application
}

TEST(Stages, AnOutlineOfTwoPointsIsRefused)
{
  const std::string text = R"({
    "loops": [ { "region": 1, "points": [[-5, -6], [5, -6], [5, 0], [-5, 0]], "markers": [1, 2, 3, 2] } ],
    "stages": [
      { "name": "top heading", "points": [[1, -3], [-1, -3]],
        "curves": [{ "type": "arc", "centre": [0, -3], "ccw": true }, null] },
      { "name": "bench", "points": [[-1, -3], [1, -3], [1, -4], [-1, -4]] },
      { "name": "embankment", "action": "construct", "points": [[2, -1], [4, -1], [4, 0], [2, 0]] } ] })";
  // The arc from (1, −3) to (−1, −3) about (0, −3) counter-clockwise: the upper half circle.
  EXPECT_THROW(read_json_string(text), InputError); // a loop of 2 points: a half circle needs 2 arcs
}

TEST(Stages, StageSetsOfATunnel)
{
  const std::string   text  = R"({
    "loops": [ { "region": 1, "points": [[-5, -6], [5, -6], [5, 0], [4, 0], [2, 0], [-5, 0]],
                 "markers": [1, 2, 3, 3, 3, 2] } ],
    "stages": [
      { "name": "top heading", "points": [[1, -3], [0, -2], [-1, -3]],
        "curves": [{ "type": "arc", "centre": [0, -3] }, { "type": "arc", "centre": [0, -3] }, null] },
      { "name": "bench", "points": [[-1, -3], [1, -3], [1, -4], [-1, -4]] },
      { "name": "embankment", "action": "construct", "points": [[2, -1], [4, -1], [4, 0], [2, 0]] } ] })";
  Meshed              m     = mesh_json(text, 0.2);
  const AnalysisModel model = interpolate_analysis(m.result.mesh, m.domain, m.input.analysis);
  ASSERT_EQ(model.stages.size(), 3u);
  const Mesh &mesh   = m.result.mesh;
  const auto  inside = test::in_small_tunnel_stage;
  for (int s = 0; s < 3; ++s)
    {
      std::vector<std::uint8_t> in(mesh.n_triangles(), 0);
      double                    area = 0;
      for (TriangleId t : model.stages[s].elements)
        {
          in[t] = 1;
          area += mesh.triangle_area(t);
        }
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        {
          const Point c = (1.0 / 3) * (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2));
          EXPECT_EQ(in[t] != 0, inside(s, c)) << "stage " << s << " triangle " << t;
        }
      const double exact = s == 0 ? M_PI / 2 : 2.0;
      EXPECT_NEAR(area, exact, s == 0 ? 0.02 : 1e-12); // chords: π R h² / (12 R) short
    }
  // Removed by stage 0 or 1, added by stage 2, never both.
  for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
    EXPECT_FALSE(model.removed_by[t] >= 0 && model.added_by[t] >= 0);
  EXPECT_EQ(model.stages[2].action, StageSpec::Action::construct);
  // The outlines conform: the stage nodes include the nodes on the arc.
  EXPECT_GT(model.stages[0].nodes.size(), 10u);
}

TEST(Stages, AConstructStageNamesTheMaterialOfWhatItAdds)
{
  const std::string   head    = R"({
    "loops": [ { "region": 1, "points": [[-5, -6], [5, -6], [5, 0], [-5, 0]], "markers": [1, 2, 3, 2] } ],
    "materials": [ { "region": 1, "properties": { "E": 1e4 } }, { "region": 7, "name": "lining", "properties": { "E": 1e7 } } ],
    "stages": [ { "name": "heading", "points": [[-1, -4], [1, -4], [1, -2], [-1, -2]] },
                { "name": "lining", )";
  const std::string   outline = R"("points": [[-1, -4], [1, -4], [1, -2], [-1, -2]] } ] })";
  Meshed              m       = mesh_json(head + R"("action": "construct", "material": 7, )" + outline, 0.5);
  const AnalysisModel model   = interpolate_analysis(m.result.mesh, m.domain, m.input.analysis);
  ASSERT_EQ(model.stages.size(), 2u);
  EXPECT_FALSE(model.stages[0].material);
  ASSERT_TRUE(model.stages[1].material);
  EXPECT_EQ(*model.stages[1].material, 7);
  EXPECT_EQ(model.stages[1].elements, model.stages[0].elements); // the same outline
  // Only for construct stages, and only a material the input defines; the message says
  // where and why.
  auto message = [&](const std::string &stage) {
    try
      {
        read_json_string(head + stage + outline);
      }
    catch (const InputError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  const std::string excavating = message(R"("material": 7, )");
  EXPECT_NE(excavating.find("stages[1].material"), std::string::npos) << excavating;
  EXPECT_NE(excavating.find("construct stages"), std::string::npos) << excavating;
  const std::string unknown = message(R"("action": "construct", "material": 3, )");
  EXPECT_NE(unknown.find("no material has region 3 (materials: 1, 7)"), std::string::npos) << unknown;
}

TEST(InitialStress, GeostaticThroughLayers)
{
  InitialStressSpec s;
  s.kind       = InitialStressSpec::Kind::geostatic;
  s.surface    = 20;
  s.layers     = {{20, 18, 0.5}, {12, 20, 0.6}, {5, 22, 0.8}};
  const auto a = s.at({0, 15});
  EXPECT_DOUBLE_EQ(a[1], -18 * 5.0);
  EXPECT_DOUBLE_EQ(a[0], 0.5 * a[1]);
  const auto b = s.at({3, 0});
  EXPECT_DOUBLE_EQ(b[1], -(18 * 8.0 + 20 * 7.0 + 22 * 5.0));
  EXPECT_DOUBLE_EQ(b[0], 0.8 * b[1]);
  EXPECT_EQ(b[2], 0.0);
}

// Quads get initial stresses too (once only triangles did): at the image of the
// reference centre and of the 2 × 2 (4-node) or 3 × 3 (8-node) Gauss points, inside
// the quad, where a straight-sided 8-node quad maps them as the bilinear map does; the
// model file numbers them after the triangles.
TEST(AnalysisOutput, QuadsGetInitialStressesAtTheirGaussPoints)
{
  for (const ElementKind kind : {ElementKind::mixed, ElementKind::quads})
    for (int order : {1, 2})
      {
        Meshed m;
        m.input = read_json_string(plate(order));
        MeshOptions options;
        options.quads.kind = kind;
        const Mesher mesher(m.input.domain, options);
        m.domain   = mesher.domain();
        m.result   = mesher.generate(UniformSizeField(0.2));
        Mesh &mesh = m.result.mesh;
        make_higher_order(mesh, m.domain, m.input.analysis);
        test::expect_valid(mesh, m.domain);
        InitialStressSpec &spec   = m.input.analysis.initial_stress;
        spec.kind                 = InitialStressSpec::Kind::points;
        spec.points               = {{0, 0, -1, -2, 0}, {4, 2, -3, -4, 0.5}, {1, 2, -2, -1, -0.5}};
        const AnalysisModel model = interpolate_analysis(mesh, m.domain, m.input.analysis);
        const std::size_t   n_t = mesh.n_triangles(), n_q = mesh.n_quads();
        ASSERT_GT(n_q, 50u);
        ASSERT_EQ(model.element_stress.size(), n_t + n_q);
        ASSERT_EQ(model.gauss_points.size(), n_t + n_q);
        std::size_t n_straight = 0;
        for (std::size_t q = 0; q < n_q; ++q)
          {
            const std::size_t e = n_t + q;
            Point             c[4];
            for (int k = 0; k < 4; ++k)
              c[k] = mesh.points[mesh.quads[4 * q + k]];
            const std::vector<Point> &g = model.gauss_points[e];
            ASSERT_EQ(g.size(), order == 2 ? 9u : 4u);
            ASSERT_EQ(model.gauss_stress[e].size(), g.size());
            for (std::size_t i = 0; i < g.size(); ++i)
              {
                for (int k = 0; k < 4; ++k)
                  EXPECT_GT(orient2d(c[k], c[(k + 1) % 4], g[i]), 0.0) << "quad " << q << " point " << i;
                EXPECT_EQ(model.gauss_stress[e][i], spec.at(g[i]));
              }
            bool straight = order == 2;
            for (int k = 0; k < 4 && straight; ++k)
              straight =
                  distance(mesh.points[mesh.quad_midside[4 * q + k]], 0.5 * (c[k] + c[(k + 1) % 4])) < 1e-14;
            auto bilinear = [&](double xi, double eta) {
              return 0.25 * ((1 - xi) * (1 - eta) * c[0] + (1 + xi) * (1 - eta) * c[1] +
                             (1 + xi) * (1 + eta) * c[2] + (1 - xi) * (1 + eta) * c[3]);
            };
            if (order == 1)
              {
                const double a = 1 / std::sqrt(3.0);
                EXPECT_LT(distance(g[1], bilinear(a, -a)), 1e-12);
                EXPECT_LT(distance(g[2], bilinear(-a, a)), 1e-12);
                EXPECT_EQ(model.element_stress[e], spec.at(bilinear(0, 0)));
              }
            else if (straight)
              {
                ++n_straight;
                const double a = std::sqrt(0.6);
                EXPECT_LT(distance(g[0], bilinear(-a, -a)), 1e-12);
                EXPECT_LT(distance(g[5], bilinear(a, 0)), 1e-12);
                EXPECT_LT(distance(g[4], bilinear(0, 0)), 1e-12);
              }
          }
        if (order == 2)
          {
            EXPECT_GT(n_straight, n_q / 2);
          }
        const std::string path = ::testing::TempDir() + "afd_analysis_quads.json";
        write_analysis(mesh, m.domain, m.input.analysis, model, path);
        std::ifstream        in(path);
        const nlohmann::json j = nlohmann::json::parse(in);
        std::remove(path.c_str());
        const auto &stress = j["initial_stress"]["elements"];
        ASSERT_EQ(stress.size(), n_t + n_q);
        EXPECT_EQ(stress[n_t + n_q - 1]["element"], n_t + n_q - 1);
        EXPECT_EQ(stress[n_t + n_q - 1]["gauss"].size(), order == 2 ? 9u : 4u);
        EXPECT_EQ(j["elements"][n_t + n_q - 1]["type"], order == 2 ? "quad8" : "quad4");
      }
}

TEST(AnalysisOutput, TheFileHoldsWhatASolverNeeds)
{
  Meshed m                               = mesh_json(plate(2), 0.3);
  m.input.analysis.initial_stress.kind   = InitialStressSpec::Kind::points;
  m.input.analysis.initial_stress.points = {{0, 0, -1, -2, 0}, {4, 2, -3, -4, 0.5}};
  const AnalysisModel model              = interpolate_analysis(m.result.mesh, m.domain, m.input.analysis);
  const std::string   path               = ::testing::TempDir() + "afd_analysis_test.json";
  write_analysis(m.result.mesh, m.domain, m.input.analysis, model, path);
  std::ifstream        in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::remove(path.c_str());
  EXPECT_EQ(j["format"], "afdmesh-analysis");
  EXPECT_EQ(j["nodes"].size(), m.result.mesh.n_vertices());
  ASSERT_EQ(j["elements"].size(), m.result.mesh.n_triangles());
  EXPECT_EQ(j["elements"][0]["type"], "tri6");
  EXPECT_EQ(j["elements"][0]["nodes"].size(), 6u);
  EXPECT_EQ(j["materials"][0]["properties"]["nu"], 0.3);
  EXPECT_EQ(j["fixities"].size(), model.fixities.size());
  EXPECT_EQ(j["initial_stress"]["elements"][0]["gauss"].size(), 3u);
  double fy = 0;
  for (const auto &f : j["nodal_forces"])
    fy += f[2].get<double>();
  EXPECT_NEAR(fy, -9.0 - M_PI, 1e-12);

  // The picture: one path per element, a support symbol per fixed component, an arrow
  // (line) per loaded node.
  const std::string svg = ::testing::TempDir() + "afd_analysis_test.svg";
  write_analysis_svg(m.result.mesh, m.input.analysis, model, svg);
  std::ifstream     pic(svg);
  const std::string text((std::istreambuf_iterator<char>(pic)), std::istreambuf_iterator<char>());
  std::remove(svg.c_str());
  std::size_t n_paths = 0, n_lines = 0;
  for (std::size_t at = 0; (at = text.find("<path", at)) != std::string::npos; ++at)
    ++n_paths;
  for (std::size_t at = 0; (at = text.find("<line", at)) != std::string::npos; ++at)
    ++n_lines;
  std::size_t n_fixed = 0, n_loaded = 0;
  for (const NodalFixity &f : model.fixities)
    n_fixed += ((f.components & fix_x) != 0) + ((f.components & fix_y) != 0);
  for (const Point &f : model.nodal_forces)
    n_loaded += f.x != 0 || f.y != 0;
  EXPECT_EQ(n_paths, m.result.mesh.n_triangles() + n_fixed + n_loaded); // arrow heads are paths too
  EXPECT_EQ(n_lines, n_loaded);
}

TEST(AnalysisInputErrors, UnknownMarkerIsReported)
{
  Meshed        m = mesh_json(plate(1), 0.5);
  AnalysisInput in;
  in.fixities.push_back({42, std::nullopt, fix_x, {}});
  EXPECT_THROW(interpolate_analysis(m.result.mesh, m.domain, in), InputError);
  EXPECT_THROW(read_json_string(R"({ "loops": [ { "points": [[0, 0], [1, 0], [0, 1]] } ],
                                     "loads": [ { "marker": 1 } ] })"),
               ParseError);
}

namespace
{
  /// The stage's outline as a polygon of the true curves (fine polylines), in order.
  Domain true_outline(const Domain &d, const StageSpec &stage)
  {
    const double       tol = 1e-7 * d.bounding_box().diagonal();
    std::vector<Point> pts;
    for (std::size_t i = 0; i < stage.segments.size(); ++i)
      {
        const Segment     &sg    = d.segments[stage.segments[i]];
        std::vector<Point> piece = sg.curve == invalid_index
                                       ? std::vector<Point>{d.points[sg.a], d.points[sg.b]}
                                       : d.curves[sg.curve].polyline(tol);
        if (i == 0)
          {
            const Segment &next = d.segments[stage.segments[1]];
            if (sg.b != next.a && sg.b != next.b)
              std::reverse(piece.begin(), piece.end());
          }
        else if (piece.front() != pts.back())
          std::reverse(piece.begin(), piece.end());
        pts.insert(pts.end(), piece.begin() + (i == 0 ? 0 : 1), piece.end());
      }
    pts.pop_back(); // back at the start
    Domain out;
    out.points = pts;
    out.loops.emplace_back();
    for (VertexId v = 0; v < pts.size(); ++v)
      out.loops[0].vertices.push_back(v);
    return out;
  }

  DensityFieldOptions bounded(const InputModel &model)
  {
    DensityFieldOptions o = model.density_options;
    o.bounds              = model.domain.bounding_box();
    return o;
  }

  /// examples/analysis_tunnel (three layers, a tunnel excavated in two stages), meshed
  /// with the size field its density points give.
  struct TunnelExample
  {
    InputModel       model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/analysis_tunnel/input.json");
    Mesher           mesher{model.domain, model.mesh_options};
    DensitySizeField size{model.density, bounded(model)};
    MeshResult       result = mesher.generate(size);
  };
} // namespace

// The tunnel example: each stage set holds every element inside its outline (the true
// arcs, not the mesh's chords) and only those; the stage interiors have interior
// nodes; the set's area is the half disk less exactly what its chords cut off.
TEST(Stages, TunnelExampleSetsAreExactlyTheElementsInsideEachOutline)
{
  const TunnelExample tunnel;
  const InputModel   &model = tunnel.model;
  ASSERT_EQ(model.analysis.stages.size(), 2u);
  MeshResult    r = tunnel.result;
  const Domain &d = tunnel.mesher.domain();
  test::expect_valid(r.mesh, d);
  const std::size_t n_linear = r.mesh.n_vertices();
  make_higher_order(r.mesh, d, model.analysis);
  const Mesh &mesh = r.mesh;
  test::expect_valid(mesh, d);
  const std::vector<StageSet> sets = compute_stage_sets(mesh, model.analysis.stages);
  ASSERT_EQ(sets.size(), 2u);
  std::vector<int> owner(mesh.n_triangles(), -1);
  for (int s = 0; s < 2; ++s)
    {
      const Domain              outline = true_outline(d, model.analysis.stages[s]);
      std::vector<std::uint8_t> in(mesh.n_triangles(), 0);
      double                    area = 0.0;
      for (TriangleId t : sets[s].elements)
        {
          in[t] = 1;
          area += mesh.triangle_area(t);
          EXPECT_EQ(owner[t], -1) << "triangle " << t << " in both stages";
          owner[t] = s;
        }
      std::size_t n_wrong = 0;
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        {
          const Point c      = (1.0 / 3) * (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2));
          const bool  inside = locate_in_loop(outline, outline.loops[0], c) == LoopSide::inside;
          n_wrong += inside != (in[t] != 0);
        }
      EXPECT_EQ(n_wrong, 0u) << "stage " << s;
      // Interior nodes: corners of the set's elements off every input segment.
      std::size_t n_interior = 0;
      for (VertexId v : sets[s].nodes)
        n_interior += v < n_linear && !(mesh.vertex_flags[v] & vertex_boundary);
      EXPECT_GT(n_interior, 20u) << "stage " << s;
      // Half of the disk of radius 3, less the segments between the arcs and their chords.
      double cut = 0.0;
      for (const BoundaryEdge &e : mesh.boundary_edges)
        {
          const Segment &sg = d.segments[e.segment];
          const auto    &os = model.analysis.stages[s].segments;
          if (sg.curve == invalid_index || std::find(os.begin(), os.end(), e.segment) == os.end())
            continue;
          cut += std::abs(curve_piece_bulge(d.curves[sg.curve],
                                            arc_length_on_segment(d, e.segment, mesh.points[e.a]),
                                            arc_length_on_segment(d, e.segment, mesh.points[e.b])));
        }
      EXPECT_NEAR(area + cut, 4.5 * M_PI, 1e-9) << "stage " << s;
      std::cout << "tunnel stage " << s << " \"" << sets[s].name << "\": " << sets[s].elements.size()
                << " elements, " << n_interior << " interior nodes, area " << area << " (half disk "
                << 4.5 * M_PI << ")\n";
    }
}

// Hole seeds for what is excavated for good: one point per part, inside the true
// outline of its stage and in no other; a remesh of the domain with them as hole
// seeds has no element in those parts and every other element it had.
TEST(Stages, PointsInsideStagePartsKeepARemeshOutOfThem)
{
  const TunnelExample     tunnel;
  const InputModel       &model = tunnel.model;
  const DensitySizeField &size  = tunnel.size;
  ASSERT_EQ(model.analysis.stages.size(), 2u);
  const Domain               &d          = tunnel.mesher.domain();
  const Mesh                 &mesh       = tunnel.result.mesh;
  const std::vector<StageSet> sets       = compute_stage_sets(mesh, model.analysis.stages);
  const Domain                outline[2] = {true_outline(d, model.analysis.stages[0]),
                                            true_outline(d, model.analysis.stages[1])};
  auto in_outline = [&](int s, Point p) { return locate_in_loop(outline[s], outline[s].loops[0], p); };
  auto total_area = [](const Mesh &m) {
    double a = 0.0;
    for (TriangleId t = 0; t < m.n_triangles(); ++t)
      a += m.triangle_area(t);
    return a;
  };

  // The top heading alone, then both stages (two parts: the springline between them
  // is a segment).
  for (const std::size_t n_stages : {std::size_t(1), std::size_t(2)})
    {
      std::vector<bool> selected(mesh.n_triangles(), false);
      double            removed_area = 0.0;
      std::size_t       n_removed    = 0;
      for (std::size_t s = 0; s < n_stages; ++s)
        for (const TriangleId t : sets[s].elements)
          {
            selected[t] = true;
            removed_area += mesh.triangle_area(t);
            ++n_removed;
          }
      const std::vector<Point> seeds = points_inside_parts(mesh, selected);
      ASSERT_EQ(seeds.size(), n_stages);
      for (std::size_t s = 0; s < n_stages; ++s)
        for (int o = 0; o < 2; ++o)
          EXPECT_EQ(in_outline(o, seeds[s]), std::size_t(o) == s ? LoopSide::inside : LoopSide::outside)
              << "seed " << s << " against outline " << o;

      Domain holed = model.domain;
      for (const Point &p : seeds)
        holed.hole_seeds.push_back(p);
      const Mesher     remesher(holed, model.mesh_options);
      const MeshResult again = remesher.generate(size);
      test::expect_valid(again.mesh, remesher.domain());
      const std::vector<StageSet> again_sets = compute_stage_sets(again.mesh, model.analysis.stages);
      std::size_t                 n_inside   = 0;
      for (TriangleId t = 0; t < again.mesh.n_triangles(); ++t)
        {
          const Point c =
              (1.0 / 3) * (again.mesh.vertex(t, 0) + again.mesh.vertex(t, 1) + again.mesh.vertex(t, 2));
          for (std::size_t s = 0; s < n_stages; ++s)
            n_inside += in_outline(int(s), c) == LoopSide::inside;
        }
      EXPECT_EQ(n_inside, 0u);
      for (std::size_t s = 0; s < n_stages; ++s)
        EXPECT_TRUE(again_sets[s].elements.empty()) << "stage " << s;
      if (n_stages == 1)
        {
          EXPECT_FALSE(again_sets[1].elements.empty());
        }
      // Everything else is still meshed: the same area up to the chords of the arcs
      // (each mesh cuts the arcs at its own nodes: less than 0.02 m² here).
      EXPECT_NEAR(total_area(again.mesh), total_area(mesh) - removed_area, 0.02);
      EXPECT_LT(again.mesh.n_triangles(), mesh.n_triangles() - n_removed / 2);
      std::cout << "hole seeds for " << n_stages << " stage(s): " << mesh.n_triangles() << " -> "
                << again.mesh.n_triangles() << " triangles (" << n_removed << " in the stages), area "
                << total_area(mesh) << " -> " << total_area(again.mesh) << "\n";
    }

  // Not whole parts, or not one flag per triangle: refused.
  std::vector<bool> one(mesh.n_triangles(), false);
  one[sets[0].elements.front()] = true;
  EXPECT_THROW(points_inside_parts(mesh, one), InputError);
  EXPECT_THROW(points_inside_parts(mesh, std::vector<bool>(3, true)), InputError);
  EXPECT_TRUE(points_inside_parts(mesh, std::vector<bool>(mesh.n_triangles(), false)).empty());
}

// The same on an all-quad mesh: the heading's quads give one seed, inside the true
// outline, and an all-quad remesh with it has no quad in the heading.
TEST(Stages, PointsInsideQuadPartsKeepAnAllQuadRemeshOutOfThem)
{
  InputModel model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/analysis_tunnel/input.json");
  model.mesh_options.quads.kind = ElementKind::quads;
  const Mesher           mesher(model.domain, model.mesh_options);
  const DensitySizeField size(model.density, bounded(model));
  const Mesh             mesh = mesher.generate(size).mesh;
  ASSERT_EQ(mesh.n_triangles(), 0u);
  const std::vector<StageSet> sets = compute_stage_sets(mesh, model.analysis.stages);
  ASSERT_GT(sets[0].quads.size(), 50u);
  std::vector<bool> heading(mesh.n_quads(), false);
  for (const Index q : sets[0].quads)
    heading[q] = true;
  const std::vector<Point> seeds = points_inside_parts(mesh, {}, heading);
  ASSERT_EQ(seeds.size(), 1u);
  const Domain outline = true_outline(mesher.domain(), model.analysis.stages[0]);
  EXPECT_EQ(locate_in_loop(outline, outline.loops[0], seeds[0]), LoopSide::inside);

  Domain holed     = model.domain;
  holed.hole_seeds = seeds;
  const Mesher remesher(holed, model.mesh_options);
  const Mesh   again = remesher.generate(size).mesh;
  test::expect_valid(again, remesher.domain());
  const std::vector<StageSet> again_sets = compute_stage_sets(again, model.analysis.stages);
  EXPECT_TRUE(again_sets[0].quads.empty());
  EXPECT_FALSE(again_sets[1].quads.empty());
  EXPECT_LT(again.n_quads(), mesh.n_quads() - sets[0].quads.size() / 2);
  // One quad of the heading alone is not a whole part.
  std::vector<bool> one(mesh.n_quads(), false);
  one[sets[0].quads.front()] = true;
  EXPECT_THROW(points_inside_parts(mesh, {}, one), InputError);
}

// A region's order (the material's "order", or --order for all) gives 6-node triangles
// in every output, not only in the analysis model.
TEST(ElementOrder, EveryOutputHasTheSixNodeTriangles)
{
  const std::string dir = ::testing::TempDir();
  struct Case
  {
    const char *input, *flags;
    bool        quadratic;
  };
  for (const Case &c : {Case{"examples/analysis_plate/input.json", "", true},           // material order 2
                        Case{"examples/analysis_tunnel/input.json", "--order 2", true}, // materials say 1
                        Case{"examples/analysis_plate/input.json", "--order 1", false}})
    {
      // The process id keeps concurrent runs of the suite apart.
      const std::string base = dir + "/afd_order_" + std::to_string(::getpid());
      const std::string cmd  = std::string(AFD_CLI_PATH) + " " + AFD_SOURCE_DIR + "/" + c.input + " " +
                              c.flags + " --quiet --check -o " + base + ".msh -o " + base +
                              ".vtu --analysis " + base + ".json";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
      const auto           types = test::msh_element_types(base + ".msh");
      std::ifstream        in(base + ".json");
      const nlohmann::json j      = nlohmann::json::parse(in);
      const std::size_t    n      = j["elements"].size();
      std::size_t          n_tri6 = 0;
      for (const auto &e : j["elements"])
        n_tri6 += e["type"] == "tri6";
      const std::string vtu = test::read_file(base + ".vtu");
      const auto        vtk = test::vtu_cell_types(base + ".vtu");
      const std::size_t n22 = vtk.count(22) ? vtk.at(22) : 0;
      if (c.quadratic)
        {
          EXPECT_EQ(n_tri6, n) << cmd;
          EXPECT_EQ(types.count(2), 0u) << cmd;
          EXPECT_EQ(types.at(9), n) << cmd;
          EXPECT_EQ(types.count(1), 0u) << cmd; // boundary lines are 3-node lines
          EXPECT_GT(types.at(8), 0u) << cmd;
          EXPECT_EQ(n22, n) << cmd;
          EXPECT_EQ(j["nodes"].size(),
                    static_cast<std::size_t>(std::stoul(vtu.substr(vtu.find("NumberOfPoints=\"") + 16))));
        }
      else
        {
          EXPECT_EQ(n_tri6, 0u) << cmd;
          EXPECT_EQ(types.count(9), 0u) << cmd;
          EXPECT_EQ(types.at(2), n) << cmd;
          EXPECT_EQ(n22, 0u) << cmd;
        }
      for (const char *ext : {".msh", ".vtu", ".json"})
        std::remove((base + ext).c_str());
    }
}

namespace
{
  /// Three layers 4 wide, 1 thick each (regions 1, 2, 3 from the bottom), a distributed
  /// load on the top (marker 3) varying from 10 at its start (4, 3) to 50 at (0, 3), and
  /// an excavation stage, the rectangle (1, 0.5)–(2, top).
  std::string layers_with_stage(double top)
  {
    std::ostringstream s;
    s << R"({ "loops": [
        { "region": 1, "points": [[0, 0], [4, 0], [4, 1], [0, 1]], "markers": [1, 2, 0, 2] },
        { "region": 2, "points": [[0, 1], [4, 1], [4, 2], [0, 2]], "markers": [0, 2, 0, 2] },
        { "region": 3, "points": [[0, 2], [4, 2], [4, 3], [0, 3]], "markers": [0, 2, 3, 2] } ],
      "materials": [ { "region": 1, "name": "sand" }, { "region": 2, "name": "clay" },
                     { "region": 3, "name": "fill" } ],
      "boundary_conditions": [ { "marker": 1, "fix": "xy" }, { "marker": 2, "fix": "x" } ],
      "loads": [ { "marker": 3, "traction": [0, -10], "traction_end": [0, -50] } ],
      "stages": [ { "name": "pit", "points": [[1, 0.5], [2, 0.5], [2, )"
      << top << "], [1, " << top << "]] } ] }";
    return s.str();
  }
} // namespace

// A stage crossing one soil-layer interface (y = 1) or two (y = 1 and 2): refused by
// default (it crosses the interfaces); with the crossing repair the interfaces and the
// outline are split at the crossings, and the stage held 0 elements: it kept the
// segment ids from before the repair. Now the outline is its pieces
// (Domain::segments_from): the set is the whole rectangle, split between the layers,
// and the fixities and the load stay on the pieces of their segments.
TEST(Stages, AStageCrossingInterfacesKeepsItsElementsThroughTheRepair)
{
  for (const double top : {1.5, 2.5, 3.0})
    {
      const InputModel model = read_json_string(layers_with_stage(top), "layers.json");
      try
        {
          Mesher refused(model.domain);
          FAIL() << "a stage crossing an interface was accepted without the repair";
        }
      catch (const IntersectionError &e)
        {
          EXPECT_NE(std::string(e.what()).find("cross"), std::string::npos) << e.what();
        }
      MeshOptions o;
      o.split_crossings = true;
      // Up to the surface: the outline's corners split the loaded top edge and its top
      // side overlaps it (one piece kept for both).
      o.split_on_segment = o.merge_overlaps = top == 3.0;
      const Mesher mesher(model.domain, o);
      MeshResult   r = mesher.generate(UniformSizeField(0.1));
      test::expect_valid(r.mesh, mesher.domain());
      if (top < 3)
        {
          EXPECT_EQ(mesher.repairs().size(), top > 2 ? 4u : 2u); // two crossings per interface
        }
      const AnalysisModel am = interpolate_analysis(r.mesh, mesher.domain(), model.analysis);
      ASSERT_EQ(am.stages.size(), 1u);
      std::map<int, double> area_in;
      for (TriangleId t : am.stages[0].elements)
        area_in[r.mesh.triangle_region[t]] += r.mesh.triangle_area(t);
      double total = 0;
      for (const auto &[region, a] : area_in)
        total += a;
      EXPECT_NEAR(total, top - 0.5, 1e-12) << "top " << top;
      EXPECT_NEAR(area_in[1], 0.5, 1e-12);
      EXPECT_NEAR(area_in[2], top > 2 ? 1.0 : 0.5, 1e-12);
      EXPECT_NEAR(area_in[3], top == 3 ? 1.0 : top > 2 ? 0.5 : 0.0, 1e-12);
      // Exactly the elements inside the rectangle.
      for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
        {
          const Point c  = (1.0 / 3) * (r.mesh.vertex(t, 0) + r.mesh.vertex(t, 1) + r.mesh.vertex(t, 2));
          const bool  in = c.x > 1 && c.x < 2 && c.y > 0.5 && c.y < top;
          EXPECT_EQ(in, std::count(am.stages[0].elements.begin(), am.stages[0].elements.end(), t) == 1);
        }
      // The load: ∫ over the top, 4 · (10 + 50) / 2 = 120 downwards, whatever the pieces.
      EXPECT_NEAR(am.distributed_total.y, -120.0, 1e-9);
      EXPECT_NEAR(am.nodal_total.y, -120.0, 1e-9);
      // Its moment about x = 0, ∫ t(x) x dx = −(50 · 8 − 10 · 64 / 3) (the top edge runs
      // from (4, 3) to (0, 3), the loop's way round), exact for linear edges: the traction
      // varies along the input's segment, not restarted on each piece.
      double moment = 0;
      for (VertexId v = 0; v < r.mesh.n_vertices(); ++v)
        moment += am.nodal_forces[v].y * r.mesh.points[v].x;
      EXPECT_NEAR(moment, -(400.0 - 640.0 / 3.0), 1e-9) << "top " << top;
      // Every node on the sides is fixed in x, on the base in both.
      for (const NodalFixity &f : am.fixities)
        {
          const Point p = r.mesh.points[f.node];
          EXPECT_TRUE(p.y == 0 ? f.components == (fix_x | fix_y) : (p.x == 0 || p.x == 4)) << format_point(p);
        }
    }
}

// A stage that selects nothing is an error naming it: an outline that is not closed
// (a library user's StageSpec over the segments of an open constraint) or none of the
// domain's segments; and a material for a region no element has and no construct stage
// makes.
TEST(Stages, AStageOrMaterialThatSelectsNothingIsAnError)
{
  const std::string text =
      R"({ "loops": [ { "region": 1, "points": [[0, 0], [4, 0], [4, 3], [0, 3]], "markers": 1 } ],
    "constraints": [ { "points": [[1, 1], [3, 1], [3, 2]] } ],
    "materials": [ { "region": 1, "name": "clay" } ] })";
  InputModel       model = read_json_string(text, "open.json");
  const Mesher     mesher(model.domain);
  const MeshResult r = mesher.generate(UniformSizeField(0.2));
  test::expect_valid(r.mesh, mesher.domain());
  for (const bool none : {false, true})
    {
      StageSpec st;
      st.name               = none ? "nowhere" : "open";
      st.segments           = none ? std::vector<SegmentId>{99} : std::vector<SegmentId>{4, 5};
      model.analysis.stages = {st};
      try
        {
          interpolate_analysis(r.mesh, mesher.domain(), model.analysis);
          FAIL() << "an empty stage was accepted";
        }
      catch (const InputError &e)
        {
          const std::string m = e.what();
          EXPECT_NE(m.find("stage 0 (\"" + st.name + "\") selects no element"), std::string::npos) << m;
          EXPECT_NE(m.find(none ? "none of the domain's segments" : "encloses no element"), std::string::npos)
              << m;
        }
    }
  model.analysis.stages.clear();
  model.analysis.materials.push_back({7, "rock", 1, "{}"});
  try
    {
      interpolate_analysis(r.mesh, mesher.domain(), model.analysis);
      FAIL() << "a material without elements was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("material 1 (\"rock\") is for region 7"), std::string::npos)
          << e.what();
    }
}

// Loads normal to a segment: a pressure (uniform or linear along the segment) and a
// hydrostatic pressure below a water level. Their consistent nodal forces have the exact
// resultant and moment on straight segments, for 3- and 6-node triangles; on a closed
// circle a uniform pressure has a zero resultant and pushes outwards from a hole; on an
// open arc resultant and moments are exact too.
TEST(Loads, PressureAndHydrostaticLoadsHaveExactResultantsAndMoments)
{
  for (const int order : {1, 2})
    {
      // The top (2, 1) → (0, 1) under 5 − 2x (1 at its start, 5 at its end), the left
      // side (0, 1) → (0, 0.75) → (0, 0) under water up to y = 0.75 (unit weight 10),
      // and a uniform pressure of 2 in the hole of radius 0.2 about (1, 0.5).
      const std::string text = R"({ "loops": [
          { "region": 1, "points": [[0, 0], [2, 0], [2, 1], [0, 1], [0, 0.75]], "markers": [1, 2, 3, 4, 4] },
          { "kind": "hole", "circle": { "centre": [1, 0.5], "radius": 0.2 }, "markers": 5 } ],
        "materials": [ { "region": 1, "order": )" +
                               std::to_string(order) + R"( } ],
        "loads": [ { "marker": 3, "pressure": 1, "pressure_end": 5 },
                   { "marker": 4, "hydrostatic": { "unit_weight": 10, "level": 0.75 } },
                   { "marker": 5, "pressure": 2 } ] })";
      Meshed m = mesh_json(text, 0.05);
      test::expect_valid(m.result.mesh, m.domain);
      const Mesh   &mesh = m.result.mesh;
      AnalysisInput one  = m.input.analysis;
      const auto    part = [&](std::size_t k) {
        one.loads = {m.input.analysis.loads[k]};
        return interpolate_analysis(mesh, m.domain, one);
      };
      // The top: resultant −6 in y, moment about x = 0 of −∫ (5 − 2x) x dx = −(10 − 16/3).
      const AnalysisModel top = part(0);
      EXPECT_NEAR(top.distributed_total.x, 0.0, 1e-12);
      EXPECT_NEAR(top.distributed_total.y, -6.0, 1e-12);
      EXPECT_NEAR(top.nodal_total.y, -6.0, 1e-12);
      EXPECT_NEAR(top.nodal_total.x, 0.0, 1e-12);
      double moment = 0;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        moment += top.nodal_forces[v].y * mesh.points[v].x;
      EXPECT_NEAR(moment, -(10.0 - 16.0 / 3.0), 1e-12) << "order " << order;
      // The wall: 10 · 0.75² / 2 = 2.8125 towards +x (into the ground), its moment about
      // y = 0 ∫ 10 (0.75 − y) y dy = 10 · 0.75³ / 6.
      const AnalysisModel wall = part(1);
      EXPECT_NEAR(wall.distributed_total.x, 2.8125, 1e-12);
      EXPECT_NEAR(wall.nodal_total.x, 2.8125, 1e-12);
      EXPECT_NEAR(wall.nodal_total.y, 0.0, 1e-12);
      double wall_moment = 0;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        wall_moment += wall.nodal_forces[v].x * mesh.points[v].y;
      EXPECT_NEAR(wall_moment, 10.0 * 0.421875 / 6.0, 1e-12) << "order " << order;
      // The hole: no resultant, every force outwards from the centre, their radial sum
      // the pressure times the perimeter of the chords.
      const AnalysisModel hole = part(2);
      EXPECT_NEAR(norm(hole.nodal_total), 0.0, 1e-12);
      EXPECT_NEAR(norm(hole.distributed_total), 0.0, 1e-9);
      double radial = 0;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        if (norm(hole.nodal_forces[v]) > 0)
          {
            const Point r = mesh.points[v] - Point{1, 0.5};
            EXPECT_GT(dot(hole.nodal_forces[v], r), 0.0) << format_point(mesh.points[v]);
            radial += dot(hole.nodal_forces[v], (1.0 / norm(r)) * r);
          }
      EXPECT_NEAR(radial, 2.0 * 2.0 * M_PI * 0.2, 2.0 * 2.0 * M_PI * 0.2 * 0.03); // chords, nodal lumping
    }
  // An open curved segment: the right side (2, 0) → (2, 1) an arc bulging to x = 2.3,
  // under a uniform pressure 3. Its consistent nodal forces have the exact resultant
  // and moments of the pressure on the element edges, whatever their shape: with the
  // inward normal n ds = rot90(dx), ∫ p n ds = p rot90(b − a) = (−3, 0) and the moment
  // about any point c, ∫ (x − c) × p n ds = p ∫ (x − c) · dx = p (|b − c|² − |a − c|²) / 2
  // (the edges are chords for 3-node and parabolas through the arc's points for 6-node
  // triangles; both run from a to b).
  for (const int order : {1, 2})
    {
      const std::string text = R"({ "loops": [
          { "region": 1, "points": [[0, 0], [2, 0], [2, 1], [0, 1]], "markers": [1, 6, 3, 4],
            "curves": [null, { "type": "arc", "through": [2.3, 0.5] }, null, null] } ],
        "materials": [ { "region": 1, "order": )" +
                               std::to_string(order) + R"( } ],
        "loads": [ { "marker": 6, "pressure": 3 } ] })";
      Meshed m = mesh_json(text, 0.1);
      test::expect_valid(m.result.mesh, m.domain);
      const Mesh         &mesh  = m.result.mesh;
      const AnalysisModel model = interpolate_analysis(mesh, m.domain, m.input.analysis);
      EXPECT_NEAR(model.nodal_total.x, -3.0, 1e-12) << "order " << order;
      EXPECT_NEAR(model.nodal_total.y, 0.0, 1e-12) << "order " << order;
      for (const Point c : {Point{0, 0}, Point{1, 3}, Point{2.2, 0.5}})
        {
          double moment = 0;
          for (VertexId v = 0; v < mesh.n_vertices(); ++v)
            moment += cross(mesh.points[v] - c, model.nodal_forces[v]);
          const Point a{2, 0}, b{2, 1};
          EXPECT_NEAR(moment, 1.5 * (dot(b - c, b - c) - dot(a - c, a - c)), 1e-12)
              << "order " << order << ", about " << format_point(c);
        }
    }
  // Bad input names the key.
  const std::string square =
      R"({ "loops": [ { "points": [[0, 0], [1, 0], [1, 1], [0, 1]], "markers": 1 } ], "loads": )";
  for (const auto &[loads, what] : std::vector<std::pair<std::string, std::string>>{
           {R"([ { "marker": 1, "hydrostatic": { "unit_weight": -10, "level": 1 } } ])", "unit_weight"},
           {R"([ { "marker": 1, "hydrostatic": { "unit_weight": 10 } } ])", "level"},
           {R"([ { "marker": 1, "pressure_end": 3 } ])", "pressure_end"},
           {R"([ { "point": [0.5, 0.5], "force": [0, 1], "pressure": 2 } ])", "point load"}})
    try
      {
        read_json_string(square + loads + "}", "bad.json");
        FAIL() << loads;
      }
    catch (const ParseError &e)
      {
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      }
}
