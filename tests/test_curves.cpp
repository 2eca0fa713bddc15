// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Curved boundaries: arcs and Catmull–Rom splines in the domain, boundary nodes on the
// true curve by arc length (eqs. (3)–(4)), inside tests on the boundary nodes' chords,
// 6-node triangles with midside nodes on the curve.
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>

#include "support/test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include <unistd.h>

using namespace afd;

namespace
{
  MeshResult mesh_json(const std::string &text, double h, Domain *domain = nullptr)
  {
    InputModel       model = read_json_string(text);
    Mesher           mesher(model.domain);
    UniformSizeField size(h);
    if (domain)
      *domain = mesher.domain();
    return mesher.generate(size);
  }

  const std::string plate_with_hole = R"({
    "loops": [
      { "region": 1, "points": [[-2, -2], [2, -2], [2, 2], [-2, 2]], "markers": 1 },
      { "kind": "hole", "circle": { "centre": [0.25, 0.125], "radius": 0.75 }, "markers": 5 }
    ] })";

  std::string disk(double r)
  {
    return R"({ "loops": [ { "region": 3, "circle": { "centre": [0, 0], "radius": )" + std::to_string(r) +
           R"(, "arcs": 5 } } ] })";
  }
} // namespace

TEST(Curve, ArcByCentreAndThroughAgree)
{
  const Curve a = Curve::arc({1, 0}, {0, 1}, {0, 0}, true);
  const Curve b = Curve::arc_through({1, 0}, {std::sqrt(0.5), std::sqrt(0.5)}, {0, 1});
  EXPECT_NEAR(a.length(), M_PI / 2, 1e-15);
  EXPECT_NEAR(b.length(), M_PI / 2, 1e-12);
  for (double s : {0.1, 0.7, 1.5})
    EXPECT_LT(distance(a.point_at(s), b.point_at(s)), 1e-12);
  // The clockwise arc between the same points is the long way round.
  EXPECT_NEAR(Curve::arc({1, 0}, {0, 1}, {0, 0}, false).length(), 1.5 * M_PI, 1e-14);
  EXPECT_NEAR(a.bulge_area(), M_PI / 4 - 0.5, 1e-15);
  EXPECT_NEAR(a.project({2, 2}), M_PI / 4, 1e-15);
  EXPECT_THROW(Curve::arc({1, 0}, {0, 2}, {0, 0}, true), InputError);
}

TEST(Curve, SplineArcLengthIsInvertedAndPointsAreOnTheCurve)
{
  const Curve c = Curve::catmull_rom({0, 0}, {{1, 1}, {2, 0.5}, {3.5, 1.5}}, {5, 0});
  // Length against a fine polyline (converges from below).
  const std::vector<Point> fine = c.polyline(1e-9);
  double                   poly = 0;
  for (std::size_t i = 1; i < fine.size(); ++i)
    poly += distance(fine[i - 1], fine[i]);
  EXPECT_NEAR(poly, c.length(), 1e-6);
  EXPECT_LE(poly, c.length() + 1e-12);
  // Through the given points, and point_at ∘ project is the identity on the curve.
  for (Point p : {Point{1, 1}, Point{2, 0.5}, Point{3.5, 1.5}})
    EXPECT_LT(c.distance_to(p), 1e-12);
  for (double s = 0; s <= c.length(); s += c.length() / 37)
    {
      const Point p = c.point_at(s);
      EXPECT_NEAR(c.project(p), s, 1e-9);
    }
  // Reversal runs the same points backwards.
  const Curve r = c.reversed();
  EXPECT_NEAR(r.length(), c.length(), 1e-12);
  EXPECT_LT(distance(r.point_at(0.3), c.point_at(c.length() - 0.3)), 1e-9);
}

TEST(CurvedDomain, BoundaryNodesLieOnTheCircleAndCarryItsId)
{
  Domain     d;
  MeshResult r = mesh_json(plate_with_hole, 0.1, &d);
  ASSERT_EQ(d.curves.size(), 4u);
  ASSERT_EQ(r.mesh.vertex_curve.size(), r.mesh.n_vertices());
  std::size_t n_on = 0;
  for (VertexId v = 0; v < r.mesh.n_vertices(); ++v)
    if (r.mesh.vertex_curve[v] != invalid_index)
      {
        ++n_on;
        EXPECT_NEAR(distance(r.mesh.points[v], {0.25, 0.125}), 0.75, 1e-12);
      }
  test::expect_valid(r.mesh, d);
  // About 2π·0.75 / 0.1 ≈ 47 nodes on the circle.
  EXPECT_GT(n_on, 40u);
  EXPECT_LT(n_on, 56u);
  // No element crosses the curve: every triangle's centroid is outside the hole and
  // every mesh vertex is on or outside the circle.
  for (VertexId v = 0; v < r.mesh.n_vertices(); ++v)
    EXPECT_GE(distance(r.mesh.points[v], {0.25, 0.125}), 0.75 - 1e-12);
  for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
    {
      const Point c = (1.0 / 3) * (r.mesh.vertex(t, 0) + r.mesh.vertex(t, 1) + r.mesh.vertex(t, 2));
      EXPECT_GT(distance(c, {0.25, 0.125}), 0.75);
    }
  // Boundary pieces along the circle are close to h in arc length.
  EXPECT_NEAR(r.mesh.total_area(), 16 - M_PI * 0.75 * 0.75, 0.01);
}

TEST(CurvedDomain, MeshedAreaConvergesToTheCurvedAreaAtSecondOrder)
{
  // Chords of length h cut h³/(12 R) per chord: the deficit is O(h²).
  const double R = 1.0, exact = M_PI * R * R;
  Domain       d = read_json_string(disk(R)).domain;
  EXPECT_NEAR(d.curved_area_from_loops(), exact, 1e-12);
  // Least-squares slope of log(error) against log(h) over four sizes.
  std::vector<double> lx, ly;
  for (double h : {0.2, 0.1, 0.05, 0.025})
    {
      const double err = exact - mesh_json(disk(R), h).mesh.total_area();
      EXPECT_GT(err, 0.0); // inscribed chords
      EXPECT_LT(err, 2 * M_PI * R * h * h / (12 * R) * 1.5);
      lx.push_back(std::log(h));
      ly.push_back(std::log(err));
    }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < lx.size(); ++i)
    {
      mx += lx[i] / lx.size();
      my += ly[i] / ly.size();
    }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < lx.size(); ++i)
    {
      sxy += (lx[i] - mx) * (ly[i] - my);
      sxx += (lx[i] - mx) * (lx[i] - mx);
    }
  const double rate = sxy / sxx;
  EXPECT_GT(rate, 1.85);
  EXPECT_LT(rate, 2.15);
  std::cout << "area convergence rate on the unit disk: " << rate << "\n";
}

TEST(CurvedDomain, SplineBoundaryNodesAreOnTheSpline)
{
  const std::string text = R"({ "loops": [ { "region": 1, "points": [[0, 0], [4, 0], [4, 2], [0, 2]],
      "curves": [null, null, { "type": "spline", "through": [[3, 2.6], [2, 1.6], [1, 2.4]] }, null] } ] })";
  Domain            d;
  MeshResult        r = mesh_json(text, 0.15, &d);
  ASSERT_EQ(d.curves.size(), 1u);
  std::size_t n = 0;
  for (VertexId v = 0; v < r.mesh.n_vertices(); ++v)
    if (r.mesh.vertex_curve[v] == 0)
      {
        ++n;
        EXPECT_LT(d.curves[0].distance_to(r.mesh.points[v]), 1e-12);
      }
  EXPECT_GT(n, 20u);
  EXPECT_NEAR(r.mesh.total_area(), d.curved_area_from_loops(), 5e-3);
  test::expect_valid(r.mesh, d);
}

TEST(CurvedDomain, CurvedInterfaceConforms)
{
  // A disk of material 2 inside a square of material 1; the arcs are written once in
  // each loop (the disk as a region, the square around it with the disk as an inner
  // region loop).
  const std::string text = R"({ "loops": [
      { "region": 1, "points": [[-2, -2], [2, -2], [2, 2], [-2, 2]] },
      { "region": 2, "circle": { "centre": [0, 0], "radius": 1 }, "markers": 7 } ] })";
  Domain            d;
  MeshResult        r = mesh_json(text, 0.15, &d);
  test::expect_valid(r.mesh, d);
  EXPECT_NEAR(r.mesh.total_area(), 16.0, 1e-9);
  // Every mesh edge on the circle has a triangle of each material on its two sides.
  std::size_t n_edges = 0;
  for (const BoundaryEdge &e : r.mesh.boundary_edges)
    {
      if (d.segments[e.segment].curve == invalid_index)
        continue;
      ++n_edges;
      std::vector<int> sides;
      for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
        for (int k = 0; k < 3; ++k)
          {
            const VertexId a = r.mesh.triangles[3 * t + k], b = r.mesh.triangles[3 * t + (k + 1) % 3];
            if ((a == e.a && b == e.b) || (a == e.b && b == e.a))
              sides.push_back(r.mesh.triangle_region[t]);
          }
      ASSERT_EQ(sides.size(), 2u);
      EXPECT_EQ(sides[0] + sides[1], 3);
      EXPECT_NEAR(distance(r.mesh.points[e.a], {0, 0}), 1.0, 1e-12);
    }
  EXPECT_GT(n_edges, 35u);
  double area2 = 0;
  for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
    if (r.mesh.triangle_region[t] == 2)
      area2 += r.mesh.triangle_area(t);
  EXPECT_NEAR(area2, M_PI, 0.02);
  EXPECT_LT(area2, M_PI);
}

// Two hole seeds on either side of a diameter of a disk: the diameter is in no meshed
// part, so its nodes are used by no element and are dropped; the nodes on the circle
// keep their curve (vertex_curve was once left in the old numbering), and the checker
// accepts a segment with no edge only because no element holds it.
TEST(CurvedDomain, NodesOfASegmentBetweenTwoHolesAreDroppedAndTheCurvesKept)
{
  const std::string text = R"({ "loops": [ { "region": 1, "points": [[-2, -2], [2, -2], [2, 2], [-2, 2]] } ],
      "constraints": [ { "points": [[1, 0], [0, 1], [-1, 0], [0, -1], [1, 0]],
                         "curves": [{ "type": "arc", "centre": [0, 0] }, { "type": "arc", "centre": [0, 0] },
                                    { "type": "arc", "centre": [0, 0] }, { "type": "arc", "centre": [0, 0] }] },
                       { "points": [[-1, 0], [1, 0]] } ],
      "seeds": { "holes": [[0, 0.5], [0, -0.5]] } })";
  Domain            d;
  MeshResult        r = mesh_json(text, 0.1, &d);
  test::expect_valid(r.mesh, d);
  ASSERT_EQ(r.mesh.vertex_curve.size(), r.mesh.n_vertices());
  std::size_t n_on_circle = 0;
  for (VertexId v = 0; v < r.mesh.n_vertices(); ++v)
    {
      const Point p = r.mesh.points[v];
      EXPECT_FALSE(std::abs(p.y) < 1e-12 && std::abs(p.x) < 1 - 1e-12) << "node " << v << " on the diameter";
      if (r.mesh.vertex_curve[v] != invalid_index)
        {
          ++n_on_circle;
          EXPECT_NEAR(norm(p), 1.0, 1e-12) << "node " << v;
        }
    }
  EXPECT_GT(n_on_circle, 50u);
  EXPECT_NEAR(r.mesh.total_area(), 16.0 - M_PI, 0.01);
  // With one of the seeds only, the diameter is meshed on one side and a mesh that
  // held it with no edge on it would be refused.
  Domain     one;
  MeshResult half = mesh_json(std::string(text).replace(text.find("[0, -0.5]"), 9, "[0, 0.75]"), 0.1, &one);
  test::expect_valid(half.mesh, one);
  EXPECT_NEAR(half.mesh.total_area(), 16.0 - M_PI / 2, 0.01);
  Mesh       lost        = half.mesh;
  const auto on_diameter = [&](const BoundaryEdge &e) {
    return std::abs(lost.points[e.a].y) < 1e-12 && std::abs(lost.points[e.b].y) < 1e-12;
  };
  lost.boundary_edges.erase(
      std::remove_if(lost.boundary_edges.begin(), lost.boundary_edges.end(), on_diameter),
      lost.boundary_edges.end());
  EXPECT_FALSE(check_mesh(lost, one).empty());
}

TEST(CurvedDomain, QuadraticTrianglesHaveTheirMidsideNodesOnTheCurve)
{
  Domain        d;
  MeshResult    r = mesh_json(plate_with_hole, 0.2, &d);
  AnalysisInput in;
  in.materials.push_back({1, "steel", 2, "{}"});
  const std::size_t n_linear = r.mesh.n_vertices();
  make_higher_order(r.mesh, d, in);
  test::expect_valid(r.mesh, d);
  ASSERT_EQ(r.mesh.triangle_midside.size(), 3 * r.mesh.n_triangles());
  std::size_t n_curved = 0;
  for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
    {
      EXPECT_EQ(r.mesh.element_order[t], 2);
      for (int k = 0; k < 3; ++k)
        {
          const VertexId m = r.mesh.triangle_midside[3 * t + k];
          ASSERT_GE(m, n_linear);
          if (r.mesh.vertex_curve[m] != invalid_index)
            {
              ++n_curved;
              EXPECT_NEAR(distance(r.mesh.points[m], {0.25, 0.125}), 0.75, 1e-12);
              // Halfway along the arc between the edge's ends.
              const Point a = r.mesh.vertex(t, k), b = r.mesh.vertex(t, (k + 1) % 3);
              EXPECT_NEAR(distance(a, r.mesh.points[m]), distance(b, r.mesh.points[m]), 1e-12);
            }
        }
    }
  EXPECT_GT(n_curved, 15u);
  // Euler: one midside node per edge, shared (E = V + T − 1 for a domain with 1 hole: V − E + T = 0).
  const std::size_t n_mid = r.mesh.n_vertices() - n_linear;
  EXPECT_EQ(static_cast<long>(n_linear) - static_cast<long>(n_mid) + static_cast<long>(r.mesh.n_triangles()),
            0);
}

TEST(CurvedDomain, SharedSegmentWithADifferentCurveIsRefused)
{
  const std::string text = R"({ "loops": [
      { "region": 1, "points": [[0, 0], [1, 0], [1, 1], [0, 1]] },
      { "region": 2, "points": [[1, 0], [2, 0], [2, 1], [1, 1]],
        "curves": [null, null, null, { "type": "arc", "through": [1.2, 0.5] }] } ] })";
  EXPECT_THROW(read_json_string(text), ParseError);
}

TEST(CurvedDomain, SegmentCrossingABulgeIsRefused)
{
  // The chord of the arc does not cross the constraint, the arc does.
  const std::string text = R"({ "loops": [
      { "region": 1, "points": [[0, 0], [2, 0], [2, 2], [0, 2]],
        "curves": [{ "type": "arc", "through": [1, 0.5] }, null, null, null] } ],
      "constraints": [ { "points": [[1, 0.1], [1, 1]] } ] })";
  EXPECT_THROW(read_json_string(text), InputError);
}

namespace
{
  /// The size field afdmesh builds from an input file (density points, else "h").
  std::unique_ptr<SizeField> input_size(const InputModel &model)
  {
    if (!model.density.empty())
      {
        DensityFieldOptions options = model.density_options;
        options.bounds              = model.domain.bounding_box();
        return std::make_unique<DensitySizeField>(model.density, options);
      }
    return std::make_unique<UniformSizeField>(*model.h);
  }
} // namespace

class CurvedExamples : public ::testing::TestWithParam<const char *>
{
};

// The curved example inputs pass the checker in their own element order and in the
// other: nodes on the true curves, chains along them, area up to what the chords cut
// off, midside nodes on the curves.
TEST_P(CurvedExamples, PassTheCheckerAtBothOrders)
{
  InputModel model = read_input(std::string(AFD_SOURCE_DIR) + "/" + GetParam());
  ASSERT_FALSE(model.domain.curves.empty());
  const Mesher mesher(model.domain, model.mesh_options);
  MeshResult   r      = mesher.generate(*input_size(model));
  const Mesh   linear = r.mesh;
  test::expect_valid(linear, mesher.domain());
  for (int order : {1, 2})
    {
      Mesh          mesh = linear;
      AnalysisInput in   = model.analysis;
      in.default_order   = order;
      for (MaterialSpec &m : in.materials)
        m.order = order;
      make_higher_order(mesh, mesher.domain(), in);
      test::expect_valid(mesh, mesher.domain());
      // Quadratic: some midside nodes are on the curves (the checker saw them there).
      if (order == 2)
        {
          std::size_t n_curved = 0;
          for (VertexId v = linear.n_vertices(); v < mesh.n_vertices(); ++v)
            n_curved += mesh.vertex_curve[v] != invalid_index;
          EXPECT_GT(n_curved, 10u);
        }
    }
}
INSTANTIATE_TEST_SUITE_P(Inputs, CurvedExamples,
                         ::testing::Values("examples/analysis_tunnel/input.json",
                                           "examples/analysis_plate/input.json",
                                           "examples/analysis_fig18/input.json"));

// `afdmesh --check` on curved inputs: it failed before the checker knew curves, and
// with all-quad splits until their new boundary nodes went onto the curves.
TEST(CurvedDomain, CliCheckPassesOnCurvedInputs)
{
  const std::string out = ::testing::TempDir() + "/afd_curved_check_" + std::to_string(::getpid()) + ".msh";
  for (const char *input : {"analysis_plate", "analysis_fig18"})
    for (const char *flags : {"--order 2", "--elements quad", "--elements mixed --order 2"})
      {
        const std::string cmd = std::string(AFD_CLI_PATH) + " " + AFD_SOURCE_DIR + "/examples/" + input +
                                "/input.json --check --quiet " + flags + " -o " + out;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
      }
  std::remove(out.c_str());
}
