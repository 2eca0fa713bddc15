// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of check_mesh: a valid mesh passes, and each kind of defect, made on purpose
// in a small mesh, is reported.
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/domain/geometry.h>
#include <afd/io/io.h>
#include <afd/mesher.h>

#include "support/test_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

using namespace afd;

namespace
{
  /// True when some problem contains `needle`; prints all problems otherwise.
  ::testing::AssertionResult reports(const std::vector<std::string> &problems, const std::string &needle)
  {
    for (const std::string &p : problems)
      if (p.find(needle) != std::string::npos)
        return ::testing::AssertionSuccess();
    auto failure = ::testing::AssertionFailure() << "no problem mentions \"" << needle << "\"; got:";
    for (const std::string &p : problems)
      failure << "\n  " << p;
    return failure;
  }

  std::string joined(const std::vector<std::string> &problems)
  {
    std::string out;
    for (const std::string &p : problems)
      out += p + "\n";
    return out;
  }

  /// The 3 × 3 square with the middle cell [1, 2]² a hole.
  Domain square_with_hole()
  {
    DomainBuilder b;
    b.add_loop({{0, 0}, {3, 0}, {3, 3}, {0, 3}}, LoopKind::region, 0, {1});
    b.add_loop({{1, 1}, {2, 1}, {2, 2}, {1, 2}}, LoopKind::hole, 0, {2});
    return b.build();
  }

  /// Grid mesh of square_with_hole(), optionally keeping the hole's cell.
  Mesh grid_with_hole(bool keep_hole_cell)
  {
    Mesh full = test::make_grid_mesh(3, 3, {0, 0}, {3, 3});
    Mesh mesh;
    mesh.points       = full.points;
    mesh.vertex_flags = full.vertex_flags;
    for (TriangleId t = 0; t < full.n_triangles(); ++t)
      {
        if (!keep_hole_cell && t / 2 == 4) // cell (1, 1) is cells' number 4
          continue;
        for (int k = 0; k < 3; ++k)
          mesh.triangles.push_back(full.triangles[3 * t + k]);
        mesh.triangle_region.push_back(0);
      }
    test::attach_domain(mesh, square_with_hole());
    return mesh;
  }
} // namespace

TEST(MeshCheck, GridMeshesAreValid)
{
  for (int n : {1, 2, 5})
    {
      const Domain domain = test::rectangle_domain({-1, 2}, {3, 2.5}, 7);
      const Mesh   mesh   = test::make_grid_mesh(n, n + 1, {-1, 2}, {3, 2.5}, 7);
      EXPECT_EQ(check_mesh(mesh, domain), std::vector<std::string>{}) << joined(check_mesh(mesh, domain));
    }
}

TEST(MeshCheck, AttachDomainReproducesTheGridBookkeeping)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(3, 2);
  test::attach_domain(mesh, domain);
  EXPECT_EQ(check_mesh(mesh, domain), std::vector<std::string>{});
  EXPECT_EQ(mesh.boundary_edges.size(), 10u);
}

TEST(MeshCheck, MeshWithHoleIsValid)
{
  const Domain domain = square_with_hole();
  const Mesh   mesh   = grid_with_hole(false);
  EXPECT_EQ(check_mesh(mesh, domain), std::vector<std::string>{}) << joined(check_mesh(mesh, domain));
}

TEST(MeshCheck, TrianglesOverAHoleAreReported)
{
  const auto problems = check_mesh(grid_with_hole(true), square_with_hole());
  EXPECT_TRUE(reports(problems, "inside hole loop 1"));
  EXPECT_TRUE(reports(problems, "differs from the domain's area"));
}

TEST(MeshCheck, FlippedTriangleIsReported)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(2, 2);
  std::swap(mesh.triangles[3], mesh.triangles[4]); // triangle 1 now clockwise
  const auto problems = check_mesh(mesh, domain);
  EXPECT_TRUE(reports(problems, "triangle 1 (")) << joined(problems);
  EXPECT_TRUE(reports(problems, "clockwise"));
  EXPECT_TRUE(reports(problems, "in the same direction"));
}

TEST(MeshCheck, DegenerateTriangleIsReported)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(1, 1);
  mesh.triangles[2]   = mesh.triangles[1]; // (a, b, b)
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "degenerate"));
}

TEST(MeshCheck, DroppedTriangleLeavesAGapAndLessArea)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(3, 3);
  // Drop triangle 8 (in the middle cell), keeping the arrays consistent otherwise.
  mesh.triangles.erase(mesh.triangles.begin() + 3 * 8, mesh.triangles.begin() + 3 * 9);
  mesh.triangle_region.pop_back();
  compute_neighbors(mesh);
  mesh.constrained_edge.erase(mesh.constrained_edge.begin() + 3 * 8, mesh.constrained_edge.begin() + 3 * 9);
  const auto problems = check_mesh(mesh, domain);
  EXPECT_TRUE(reports(problems, "differs from the domain's area"));
  EXPECT_TRUE(reports(problems, "a gap in the mesh"));
}

TEST(MeshCheck, DuplicateVertexIsReported)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(2, 2);
  // Triangle 0 uses a copy of vertex 4 (the centre) instead of vertex 4.
  mesh.points.push_back(mesh.points[4]);
  mesh.vertex_flags.push_back(0);
  for (int k = 0; k < 3; ++k)
    if (mesh.triangles[k] == 4)
      mesh.triangles[k] = static_cast<VertexId>(mesh.points.size() - 1);
  compute_neighbors(mesh);
  const auto problems = check_mesh(mesh, domain);
  EXPECT_TRUE(reports(problems, "vertices 4 and 9 are both at (0.5, 0.5)")) << joined(problems);
}

TEST(MeshCheck, HangingNodeIsReported)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(1, 1);
  // Split triangle (0, 1, 3) at the midpoint of the diagonal 0–3, but not its
  // neighbour (0, 3, 2): vertex 4 hangs on the neighbour's edge.
  mesh.points.push_back({0.5, 0.5});
  mesh.vertex_flags.push_back(0);
  mesh.triangles       = {0, 1, 4, 4, 1, 3, 0, 3, 2};
  mesh.triangle_region = {0, 0, 0};
  test::attach_domain(mesh, domain);
  const auto problems = check_mesh(mesh, domain);
  EXPECT_TRUE(reports(problems, "vertex 4 at (0.5, 0.5) lies inside edge (0, 3)")) << joined(problems);
  // The area is right and there are no gaps: only the hanging node betrays it (and
  // the mesh boundary along the split diagonal).
  EXPECT_FALSE(reports(problems, "differs from the domain's area"));
}

TEST(MeshCheck, MissingSegmentIsReported)
{
  const Domain              domain = test::rectangle_domain();
  Mesh                      mesh   = test::make_grid_mesh(2, 2);
  std::vector<BoundaryEdge> kept;
  for (const BoundaryEdge &e : mesh.boundary_edges)
    if (e.segment != 1)
      kept.push_back(e);
  mesh.boundary_edges = kept;
  const auto problems = check_mesh(mesh, domain);
  EXPECT_TRUE(reports(problems, "input segment 1 ")) << joined(problems);
  EXPECT_TRUE(reports(problems, "a gap in the mesh"));
}

TEST(MeshCheck, WrongMarkerAndMisorientedBoundaryEdgeAreReported)
{
  const Domain domain           = test::rectangle_domain();
  Mesh         mesh             = test::make_grid_mesh(2, 2);
  mesh.boundary_edges[0].marker = 9;
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "has marker 9, the segment has 1"));
  mesh = test::make_grid_mesh(2, 2);
  std::swap(mesh.boundary_edges[0].a, mesh.boundary_edges[0].b);
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "input segment 0 "));
}

TEST(MeshCheck, WrongRegionIsReported)
{
  const Domain domain = test::rectangle_domain({0, 0}, {1, 1}, 3);
  Mesh         mesh   = test::make_grid_mesh(2, 2, {0, 0}, {1, 1}, 4);
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "but it lies in loop 0 of region 3"));
  MeshCheckOptions no_regions;
  no_regions.check_regions = false;
  EXPECT_EQ(check_mesh(mesh, domain, no_regions), std::vector<std::string>{});

  mesh                    = test::make_grid_mesh(2, 2, {0, 0}, {1, 1}, 3);
  mesh.triangle_region[5] = 2;
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "triangle 5 at"));
}

TEST(MeshCheck, RegionsOfTwoSubdomains)
{
  // [0,2]×[0,1] cut at x = 1 into regions 1 (left) and 2 (right).
  DomainBuilder b;
  b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
  b.add_loop({{1, 0}, {2, 0}, {2, 1}, {1, 1}}, LoopKind::region, 2);
  const Domain domain = b.build();
  Mesh         mesh   = test::make_grid_mesh(4, 2, {0, 0}, {2, 1});
  for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
    mesh.triangle_region[t] = mesh.vertex(t, 0).x < 1.0 ? 1 : 2;
  test::attach_domain(mesh, domain);
  EXPECT_EQ(check_mesh(mesh, domain), std::vector<std::string>{}) << joined(check_mesh(mesh, domain));
  mesh.triangle_region[0] = 2;
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "region"));
}

TEST(MeshCheck, SquaresTouchingAtAVertexAreValid)
{
  // Two unit squares meeting only at (1, 1): the Euler count must split that vertex.
  DomainBuilder b;
  b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 0);
  b.add_loop({{1, 1}, {2, 1}, {2, 2}, {1, 2}}, LoopKind::region, 0);
  const Domain domain = b.build();
  Mesh         mesh;
  mesh.points    = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {2, 1}, {2, 2}, {1, 2}};
  mesh.triangles = {0, 1, 2, 0, 2, 3, 2, 4, 5, 2, 5, 6};
  mesh.triangle_region.assign(4, 0);
  mesh.vertex_flags.assign(7, vertex_input | vertex_boundary);
  test::attach_domain(mesh, domain);
  EXPECT_EQ(check_mesh(mesh, domain), std::vector<std::string>{}) << joined(check_mesh(mesh, domain));
}

TEST(MeshCheck, BadArraysAndIndicesAreReported)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(2, 2);
  mesh.neighbors[0]   = 5;
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "neighbors[0]"));
  mesh.triangle_region.pop_back();
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "triangle_region has 7 entries, expected 8"));
  mesh              = test::make_grid_mesh(2, 2);
  mesh.triangles[0] = 99;
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "refers to vertex 99"));
  mesh             = test::make_grid_mesh(2, 2);
  mesh.points[0].x = 1e-3; // input point 0 moved
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "input point 0 at (0, 0)"));
}

TEST(MeshCheck, ManyProblemsAreCapped)
{
  const Domain domain = test::rectangle_domain();
  Mesh         mesh   = test::make_grid_mesh(10, 10);
  for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
    std::swap(mesh.triangles[3 * t], mesh.triangles[3 * t + 1]);
  const auto problems = check_mesh(mesh, domain);
  EXPECT_TRUE(reports(problems, "... and 190 more orientation problems"));
  EXPECT_LT(problems.size(), 150u);
}

TEST(MeshCheck, LargeMeshIsCheckedQuickly)
{
  const Domain domain   = test::rectangle_domain({0, 0}, {3, 1});
  const Mesh   mesh     = test::make_grid_mesh(387, 130, {0, 0}, {3, 1}); // 100 620 triangles
  const auto   start    = std::chrono::steady_clock::now();
  const auto   problems = check_mesh(mesh, domain);
  const double seconds  = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(problems, std::vector<std::string>{});
  std::cout << "check_mesh on " << mesh.n_triangles() << " triangles: " << seconds << " s\n";
#ifdef NDEBUG
  EXPECT_LT(seconds, 0.5);
#endif
}

TEST(MeshCheck, InterpolatedPointsOnASlantedSegmentAreAccepted)
{
  // A triangle with a slanted side split at interpolated points (not exactly on the
  // side in floating point); a point clearly off the side is still reported.
  DomainBuilder b;
  b.add_loop({{0, 0}, {1.5, 0}, {0.5, 0.7}}, LoopKind::region, 0);
  const Domain domain = b.build();
  Mesh         mesh;
  const Point  a{1.5, 0}, c{0.5, 0.7};
  mesh.points = {{0, 0}, a, c};
  for (int i = 1; i < 12; ++i)
    mesh.points.push_back(a + (i / 12.0) * (c - a));
  // A fan from vertex 0: (0, 1, 3), (0, 3, 4), ..., (0, 13, 2).
  std::vector<VertexId> chain = {1};
  for (VertexId v = 3; v < mesh.points.size(); ++v)
    chain.push_back(v);
  chain.push_back(2);
  for (std::size_t i = 0; i + 1 < chain.size(); ++i)
    mesh.triangles.insert(mesh.triangles.end(), {0, chain[i], chain[i + 1]});
  mesh.triangle_region.assign(mesh.n_triangles(), 0);
  mesh.vertex_flags.assign(mesh.points.size(), vertex_boundary);
  compute_neighbors(mesh);
  mesh.constrained_edge.assign(mesh.triangles.size(), 0);
  for (std::size_t s = 0; s < mesh.triangles.size(); ++s)
    mesh.constrained_edge[s] = mesh.neighbors[s] == invalid_index;
  mesh.boundary_edges = {{0, 1, 0, 0}, {2, 0, 2, 0}};
  for (std::size_t i = 0; i + 1 < chain.size(); ++i)
    mesh.boundary_edges.push_back({chain[i], chain[i + 1], 1, 0});
  mesh.input_vertex = {0, 1, 2};
  EXPECT_EQ(check_mesh(mesh, domain), std::vector<std::string>{}) << joined(check_mesh(mesh, domain));
  mesh.points[8] = mesh.points[8] + Point{1e-6, 1e-6};
  EXPECT_TRUE(reports(check_mesh(mesh, domain), "is not on segment 1"));
}

// ----- curved segments and higher-order elements ---------------------------------------

namespace
{
  struct CurvedMesh
  {
    Domain domain;
    Mesh   mesh;
  };

  /// A square plate with a circular hole (four arcs) and a disk of material 2 inside a
  /// second hole-free square: curved hole boundary and curved interface.
  CurvedMesh curved_mesh(double h, int order = 1)
  {
    const std::string text = R"({ "loops": [
        { "region": 1, "points": [[-2, -2], [2, -2], [2, 2], [-2, 2]], "markers": 1 },
        { "kind": "hole", "circle": { "centre": [0.25, 0.125], "radius": 0.75 }, "markers": 5 },
        { "region": 1, "points": [[3, -2], [7, -2], [7, 2], [3, 2]], "markers": 2 },
        { "region": 2, "circle": { "centre": [5, 0], "radius": 1.2, "arcs": 5 }, "markers": 7 } ] })";
    InputModel        in   = read_json_string(text);
    Mesher            mesher(in.domain);
    CurvedMesh        out{mesher.domain(), mesher.generate(UniformSizeField(h)).mesh};
    AnalysisInput     a;
    a.default_order = order;
    make_higher_order(out.mesh, out.domain, a);
    return out;
  }

  /// A vertex inside a curved boundary edge chain (not an input point).
  VertexId curved_boundary_vertex(const CurvedMesh &m, SegmentId *segment = nullptr)
  {
    for (const BoundaryEdge &e : m.mesh.boundary_edges)
      if (m.domain.segments[e.segment].curve != invalid_index && !(m.mesh.vertex_flags[e.a] & vertex_input))
        {
          if (segment)
            *segment = e.segment;
          return e.a;
        }
    return invalid_index;
  }
} // namespace

TEST(MeshCheck, CurvedMeshesAreValidAtEveryOrderAndSize)
{
  // The straight-domain checker refused these: boundary nodes off the chords of the
  // arcs, area short of the chord polygon's, centroids outside the loops' chords.
  for (double h : {0.9, 0.3, 0.08})
    for (int order : {1, 2})
      {
        const CurvedMesh m = curved_mesh(h, order);
        test::expect_valid(m.mesh, m.domain);
        if (order == 2)
          {
            EXPECT_EQ(m.mesh.triangle_midside.size(), 3 * m.mesh.n_triangles());
          }
      }
}

TEST(MeshCheck, CurvePieceBulgeIsExactForArcsAndAddsUpForSplines)
{
  // Arc of radius R over angle θ: the circular segment R²/2 (θ − sin θ).
  const double R   = 1.7;
  const Curve  arc = Curve::arc({R, 0}, {0, R}, {0, 0}, true);
  for (double th : {0.1, 0.8, 1.5})
    EXPECT_NEAR(curve_piece_bulge(arc, 0.05 * R, 0.05 * R + th * R), 0.5 * R * R * (th - std::sin(th)),
                1e-13);
  // Pieces of a spline: their bulges plus the polygon through their ends make the
  // whole curve's bulge.
  const Curve spline = Curve::catmull_rom({0, 0}, {{1, 1}, {2, 0.5}, {3.5, 1.5}}, {5, 0});
  const int   n      = 9;
  double      sum = 0.0, polygon = 0.0;
  for (int i = 0; i < n; ++i)
    {
      const double s0 = spline.length() * i / n, s1 = spline.length() * (i + 1) / n;
      sum += curve_piece_bulge(spline, s0, s1);
      polygon +=
          0.5 * cross(spline.point_at(s0) - spline.point_at(0), spline.point_at(s1) - spline.point_at(0));
    }
  EXPECT_NEAR(sum + polygon, spline.bulge_area(), 1e-9);
}

TEST(MeshCheck, BoundaryNodeOffTheCurveIsReported)
{
  CurvedMesh     m = curved_mesh(0.3);
  SegmentId      s = invalid_index;
  const VertexId v = curved_boundary_vertex(m, &s);
  ASSERT_NE(v, invalid_index);
  // Moved 1e-4 towards the centre of the hole: still a valid triangulation, but no
  // longer on the curve.
  const Point c    = m.domain.curves[m.domain.segments[s].curve].centre();
  m.mesh.points[v] = m.mesh.points[v] + 1e-4 * (c - m.mesh.points[v]);
  EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "vertex " + std::to_string(v) + " at"))
      << joined(check_mesh(m.mesh, m.domain));
  EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "away from the curve of segment " + std::to_string(s)));
}

TEST(MeshCheck, CurvedChainWithAWrongCurveIdIsReported)
{
  CurvedMesh     m = curved_mesh(0.3);
  const VertexId v = curved_boundary_vertex(m);
  ASSERT_NE(v, invalid_index);
  m.mesh.vertex_curve[v] = invalid_index;
  EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "has vertex_curve none"));
}

TEST(MeshCheck, MissingTriangleOnACurvedBoundaryIsReportedAsArea)
{
  CurvedMesh m = curved_mesh(0.3);
  ASSERT_EQ(check_mesh(m.mesh, m.domain), std::vector<std::string>{});
  // Drop one triangle with an edge on the hole: the area check must see it although
  // the curved area is matched only up to what the chords cut off.
  TriangleId drop = invalid_index;
  for (TriangleId t = 0; t < m.mesh.n_triangles() && drop == invalid_index; ++t)
    for (int k = 0; k < 3; ++k)
      if (m.mesh.constrained_edge[3 * t + k] &&
          m.mesh.vertex_curve[m.mesh.triangles[3 * t + k]] != invalid_index && m.mesh.triangle_region[t] == 1)
        drop = t;
  ASSERT_NE(drop, invalid_index);
  Mesh cut = m.mesh;
  cut.triangles.erase(cut.triangles.begin() + 3 * drop, cut.triangles.begin() + 3 * drop + 3);
  cut.triangle_region.erase(cut.triangle_region.begin() + drop);
  compute_neighbors(cut);
  cut.constrained_edge.clear();
  for (TriangleId t = 0; t < m.mesh.n_triangles(); ++t)
    if (t != drop)
      for (int k = 0; k < 3; ++k)
        cut.constrained_edge.push_back(m.mesh.constrained_edge[3 * t + k]);
  const auto problems = check_mesh(cut, m.domain);
  EXPECT_TRUE(reports(problems, "differs from the domain's area")) << joined(problems);
  EXPECT_TRUE(reports(problems, "for the boundary chords"));
}

TEST(MeshCheck, MidsideNodeDefectsAreReported)
{
  const CurvedMesh good = curved_mesh(0.3, 2);
  ASSERT_EQ(check_mesh(good.mesh, good.domain), std::vector<std::string>{});
  const std::size_t n_t = good.mesh.n_triangles();

  // A midside node on the hole moved off the circle (along the chord's normal).
  {
    CurvedMesh m = good;
    VertexId   v = invalid_index;
    for (std::size_t i = 0; i < 3 * n_t && v == invalid_index; ++i)
      {
        const VertexId c = m.mesh.triangle_midside[i];
        if (m.mesh.vertex_curve[c] != invalid_index)
          v = c;
      }
    ASSERT_NE(v, invalid_index);
    m.mesh.points[v] = m.mesh.points[v] + Point{1e-3, 0};
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "midside node " + std::to_string(v)));
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "from the curve at arc length"));
  }
  // An interior midside node off its edge's midpoint.
  {
    CurvedMesh m = good;
    VertexId   v = invalid_index;
    for (std::size_t i = 0; i < 3 * n_t && v == invalid_index; ++i)
      if (!(m.mesh.vertex_flags[m.mesh.triangle_midside[i]] & vertex_boundary))
        v = m.mesh.triangle_midside[i];
    m.mesh.points[v] = m.mesh.points[v] + Point{0, 1e-6};
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "is not at the edge's midpoint"));
  }
  // Two triangles of one edge with different midside nodes (a new node at the same
  // place would also be a duplicate vertex).
  {
    CurvedMesh  m    = good;
    std::size_t slot = 0;
    while (m.mesh.neighbors[slot] == invalid_index)
      ++slot;
    m.mesh.points.push_back(m.mesh.points[m.mesh.triangle_midside[slot]]);
    m.mesh.vertex_flags.push_back(0);
    m.mesh.vertex_curve.push_back(invalid_index);
    m.mesh.triangle_midside[slot] = static_cast<VertexId>(m.mesh.points.size() - 1);
    const auto problems           = check_mesh(m.mesh, m.domain);
    EXPECT_TRUE(reports(problems, "(not shared)")) << joined(problems);
    EXPECT_TRUE(reports(problems, "are both at"));
  }
  // A linear element without the midside node its neighbour has on their edge (a
  // crack; with the node on every edge it is a valid transition element), a missing
  // one, a corner used as one.
  {
    CurvedMesh m            = good;
    m.mesh.element_order[0] = 1;
    EXPECT_TRUE(check_mesh(m.mesh, m.domain).empty()) << joined(check_mesh(m.mesh, m.domain));
    int interior = 0;
    while (m.mesh.neighbors[interior] == invalid_index)
      ++interior;
    ASSERT_LT(interior, 3);
    m.mesh.triangle_midside[interior] = invalid_index;
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "but none in triangle 0 (not conforming)"));
    m                          = good;
    m.mesh.triangle_midside[4] = invalid_index;
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "is missing"));
    m                          = good;
    m.mesh.triangle_midside[4] = m.mesh.triangles[0];
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "is also an element corner"));
    m = good;
    m.mesh.triangle_midside.pop_back();
    EXPECT_TRUE(reports(check_mesh(m.mesh, m.domain), "triangle_midside has"));
  }
}
