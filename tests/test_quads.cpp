// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the conversion to quadrilaterals (quads.cpp), the mixed smoothing and the
// quad checks: every mesh made here passes the invariant checker, which cuts quads
// along a diagonal and so sees a hanging node or a non-convex quad.
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/quality.h>
#include <afd/pipeline/smoothing.h>
#include <afd/quads/mixed_smoothing.h>
#include <afd/quads/quads.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

namespace afd
{
  namespace
  {
    constexpr double pi = 3.14159265358979323846;

    /// Largest |θ − 90°| (degrees) over the corners of quad q.
    double max_deviation_deg(const Mesh &m, std::size_t q)
    {
      double worst = 0.0;
      for (int k = 0; k < 4; ++k)
        {
          const Point p = m.points[m.quads[4 * q + k]], a = m.points[m.quads[4 * q + (k + 1) % 4]],
                      b  = m.points[m.quads[4 * q + (k + 3) % 4]];
          const Point  u = a - p, w = b - p;
          const double theta = std::fmod(std::atan2(cross(u, w), dot(u, w)) + 2 * pi, 2 * pi);
          worst              = std::max(worst, std::abs(theta - pi / 2) * 180.0 / pi);
        }
      return worst;
    }

    bool strictly_convex(const Mesh &m, std::size_t q)
    {
      for (int k = 0; k < 4; ++k)
        if (orient2d(m.points[m.quads[4 * q + (k + 3) % 4]], m.points[m.quads[4 * q + k]],
                     m.points[m.quads[4 * q + (k + 1) % 4]]) <= 0)
          return false;
      return true;
    }

    double total_area(const Mesh &m)
    {
      double a = m.total_area();
      for (std::size_t q = 0; q < m.n_quads(); ++q)
        {
          Point p[4];
          for (int k = 0; k < 4; ++k)
            p[k] = m.points[m.quads[4 * q + k]];
          a += polygon_area_centroid(p, 4).area;
        }
      return a;
    }

    std::unique_ptr<SizeField> size_of(InputModel &model)
    {
      if (model.h)
        return std::make_unique<UniformSizeField>(*model.h);
      model.density_options.bounds = model.domain.bounding_box();
      return std::make_unique<DensitySizeField>(model.density, model.density_options);
    }

    /// A domain [0, 2] × [0, 1] cut by the interface x = 1: region 1 left, 2 right.
    Domain two_regions()
    {
      DomainBuilder            b("two regions");
      const std::vector<Point> left  = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      const std::vector<Point> right = {{1, 0}, {2, 0}, {2, 1}, {1, 1}};
      b.add_loop(left, LoopKind::region, 1, {1});
      b.add_loop(right, LoopKind::region, 2, {2});
      return b.build();
    }

    /// The grid mesh of [0, nx] × [0, ny] split into all quads, not smoothed: what the
    /// smoothing tests perturb.
    Mesh unsmoothed_quad_grid(int nx, int ny)
    {
      Mesh        m = test::make_grid_mesh(nx, ny, {0, 0}, {double(nx), double(ny)});
      QuadOptions o;
      o.kind                     = ElementKind::quads;
      o.smoothing.max_iterations = 0;
      o.shape_iterations         = 0;
      convert_to_quads(m, o);
      return m;
    }
  } // namespace

  TEST(AcceptableQuad, SquareRhombusAndNonConvex)
  {
    QuadOptions o;
    double      f = -1;
    EXPECT_TRUE(acceptable_quad({0, 0}, {1, 0}, {1, 1}, {0, 1}, o, f));
    EXPECT_NEAR(f, 0.0, 1e-12);
    EXPECT_NEAR(f, quad_quality({0, 0}, {1, 0}, {1, 1}, {0, 1}), 1e-12);
    // Rhombus with angles 60° and 120°: deviation 30°.
    const Point a{0, 0}, b{1, 0}, c{1.5, std::sqrt(3.0) / 2}, d{0.5, std::sqrt(3.0) / 2};
    EXPECT_TRUE(acceptable_quad(a, b, c, d, o, f));
    EXPECT_NEAR(f, std::sqrt(4 * std::pow(pi / 6, 2)), 1e-12); // eq. (7)
    o.max_angle_deviation_deg = 25;
    EXPECT_FALSE(acceptable_quad(a, b, c, d, o, f));
    o.max_angle_deviation_deg = 45;
    o.max_quality             = 0.5 * f;
    EXPECT_FALSE(acceptable_quad(a, b, c, d, o, f));
    o.max_quality = 0;
    // Non-convex (a dart), clockwise, and a degenerate (three collinear corners).
    EXPECT_FALSE(acceptable_quad({0, 0}, {2, 0}, {1, 0.2}, {1, 2}, o, f));
    EXPECT_FALSE(acceptable_quad({0, 0}, {0, 1}, {1, 1}, {1, 0}, o, f));
    EXPECT_FALSE(acceptable_quad({0, 0}, {1, 0}, {2, 0}, {1, 1}, o, f));
  }

  TEST(ElementKind, ParsesTheCommandLineNames)
  {
    ElementKind k = ElementKind::triangles;
    EXPECT_TRUE(parse_element_kind("quad", k));
    EXPECT_EQ(k, ElementKind::quads);
    EXPECT_TRUE(parse_element_kind("mixed", k));
    EXPECT_EQ(k, ElementKind::mixed);
    EXPECT_TRUE(parse_element_kind("tri", k));
    EXPECT_EQ(k, ElementKind::triangles);
    EXPECT_FALSE(parse_element_kind("hex", k));
    EXPECT_STREQ(element_kind_name(ElementKind::quads), "quad");
  }

  TEST(ConvertToQuads, GridPairsEveryTriangleIntoASquare)
  {
    const Domain d = test::rectangle_domain({0, 0}, {4, 3});
    Mesh         m = test::make_grid_mesh(4, 3, {0, 0}, {4, 3});
    QuadOptions  o;
    o.kind             = ElementKind::mixed;
    const QuadReport r = convert_to_quads(m, o);
    EXPECT_EQ(m.n_triangles(), 0u);
    EXPECT_EQ(m.n_quads(), 12u);
    EXPECT_EQ(r.n_merged, 12u);
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      EXPECT_LT(max_deviation_deg(m, q), 1e-9);
    test::expect_valid(m, d);
  }

  TEST(ConvertToQuads, TrianglesOnlyLeavesTheMeshAlone)
  {
    Mesh             m      = test::make_grid_mesh(3, 3);
    const Mesh       before = m;
    const QuadReport r      = convert_to_quads(m, QuadOptions{});
    EXPECT_EQ(r.n_merged, 0u);
    EXPECT_EQ(m.triangles, before.triangles);
    EXPECT_TRUE(m.quads.empty());
  }

  TEST(ConvertToQuads, AllQuadSplitsBoundaryEdgesWithTheirMarkers)
  {
    const Domain      d          = test::rectangle_domain({0, 0}, {3, 2});
    Mesh              m          = test::make_grid_mesh(3, 2, {0, 0}, {3, 2});
    const std::size_t n_boundary = m.boundary_edges.size();
    QuadOptions       o;
    o.kind = ElementKind::quads;
    convert_to_quads(m, o);
    EXPECT_EQ(m.n_triangles(), 0u);
    EXPECT_EQ(m.n_quads(), 4u * 6u); // six squares, each into four
    EXPECT_EQ(m.boundary_edges.size(), 2 * n_boundary);
    std::set<int> markers;
    for (const BoundaryEdge &e : m.boundary_edges)
      {
        markers.insert(e.marker);
        EXPECT_TRUE(m.vertex_flags[e.a] & vertex_boundary);
        EXPECT_TRUE(m.vertex_flags[e.b] & vertex_boundary);
      }
    EXPECT_EQ(markers, (std::set<int>{1, 2, 3, 4}));
    test::expect_valid(m, d);
  }

  TEST(ConvertToQuads, UnmatchedTrianglesSplitIntoThree)
  {
    // A strip of six equilateral triangles: every pair is a 60°/120° rhombus, outside
    // ± 20° (the limit of all-quad regions, split_max_angle_deviation_deg), so every
    // triangle becomes three quads.
    const double  h = std::sqrt(3.0) / 2;
    DomainBuilder b("strip");
    b.add_loop({{0, 0}, {3, 0}, {3.5, h}, {0.5, h}}, LoopKind::region, 0, {1, 2, 3, 4});
    const Domain d = b.build();
    Mesh         m;
    m.points = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {0.5, h}, {1.5, h}, {2.5, h}, {3.5, h}};
    for (VertexId i = 0; i < 3; ++i)
      {
        const VertexId up[3] = {i, i + 1, i + 4}, down[3] = {i + 1, i + 5, i + 4};
        m.triangles.insert(m.triangles.end(), up, up + 3);
        m.triangles.insert(m.triangles.end(), down, down + 3);
      }
    m.triangle_region.assign(6, 0);
    m.vertex_flags.assign(8, vertex_boundary);
    test::attach_domain(m, d);
    QuadOptions o;
    o.kind                          = ElementKind::quads;
    o.split_max_angle_deviation_deg = 20.0;
    o.patches                       = false;
    const QuadReport r              = convert_to_quads(m, o);
    EXPECT_EQ(r.n_candidates, 0u);
    EXPECT_EQ(r.n_merged, 0u);
    EXPECT_EQ(r.n_split_triangles, 6u);
    EXPECT_EQ(m.n_quads(), 18u);
    EXPECT_EQ(m.n_triangles(), 0u);
    // 8 corners + 13 edge midpoints + 6 centroids.
    EXPECT_EQ(m.n_vertices(), 27u);
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      EXPECT_TRUE(strictly_convex(m, q));
    test::expect_valid(m, d);
  }

  TEST(ConvertToQuads, PatchOfFourTrianglesMakesThreeQuads)
  {
    // An equilateral triangle with its three reflected neighbours (a hexagram-free
    // "big triangle" of four): no pair is within ± 20° (the rhombi have 60°/120°), but
    // the patch of Figure 7(b) gives three kites with 60°, 90°, 120°, 90°... also
    // outside; at ± 31° both work, and with pairs forbidden only the patch is left.
    const double s = std::sqrt(3.0) / 2;
    Mesh         m;
    m.points = {{0, 0}, {2, 0}, {1, 2 * s}, {1, 0}, {1.5, s}, {0.5, s}};
    // Central triangle (3, 4, 5), corners (0, 3, 5), (3, 1, 4), (5, 4, 2).
    m.triangles = {3, 4, 5, 0, 3, 5, 3, 1, 4, 5, 4, 2};
    m.triangle_region.assign(4, 0);
    m.vertex_flags.assign(6, 0);
    compute_neighbors(m);
    QuadOptions o;
    o.kind                     = ElementKind::mixed;
    o.max_angle_deviation_deg  = 31;
    o.augment                  = false;
    o.smoothing.max_iterations = 0;
    // First: pairs win (each rhombus is acceptable) → one pair, two triangles left.
    Mesh             pairs = m;
    const QuadReport r1    = convert_to_quads(pairs, o);
    EXPECT_EQ(r1.n_merged, 1u);
    EXPECT_EQ(pairs.n_triangles(), 2u);
    // Pairs forbidden by a tighter per-angle limit than the kites need is impossible
    // here (both are 30° off), so forbid them by f_Q: rhombus f_Q = 2·π/6 = 1.047,
    // kite f_Q = √2·π/6 = 0.740.
    o.max_quality          = 0.9;
    Mesh             patch = m;
    const QuadReport r2    = convert_to_quads(patch, o);
    EXPECT_EQ(r2.n_merged, 0u);
    EXPECT_EQ(r2.n_patches, 1u);
    EXPECT_EQ(patch.n_triangles(), 0u);
    EXPECT_EQ(patch.n_quads(), 3u);
    EXPECT_EQ(patch.n_vertices(), 7u);
    EXPECT_NEAR(total_area(patch), m.total_area(), 1e-12);
    for (std::size_t q = 0; q < patch.n_quads(); ++q)
      EXPECT_TRUE(strictly_convex(patch, q));
  }

  TEST(ConvertToQuads, AugmentingPathsMatchAtLeastAsManyAsGreedy)
  {
    InputModel       model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/inputs/fig8_part.json");
    auto             size  = size_of(model);
    const Mesher     mesher(model.domain, model.mesh_options);
    const MeshResult tri = mesher.generate(*size);
    QuadOptions      o;
    o.kind                     = ElementKind::mixed;
    o.smoothing.max_iterations = 0;
    o.patches                  = false;
    o.augment                  = false;
    Mesh             greedy    = tri.mesh;
    const QuadReport rg        = convert_to_quads(greedy, o);
    o.augment                  = true;
    Mesh             matched   = tri.mesh;
    const QuadReport rm        = convert_to_quads(matched, o);
    EXPECT_EQ(rg.n_merged, rg.n_greedy);
    EXPECT_EQ(rm.n_merged, rm.n_greedy + rm.n_augmentations);
    EXPECT_GT(rm.n_augmentations, 0u);
    EXPECT_GT(rm.n_merged, rg.n_merged);
    // Each merge takes two triangles: counts add up.
    EXPECT_EQ(matched.n_triangles() + 2 * matched.n_quads(), tri.mesh.n_triangles());
    test::expect_valid(matched, mesher.domain());
    std::printf(
        "fig8 at +-45: %zu triangles, %zu candidates, greedy %zu pairs, matched %zu (+%zu), %zu left\n",
        tri.mesh.n_triangles(), rm.n_candidates, rg.n_merged, rm.n_merged, rm.n_augmentations,
        matched.n_triangles());
  }

  TEST(ConvertToQuads, MixedPerRegionIsConformingAcrossTheInterface)
  {
    // Region 1 all quads, region 2 triangles only: the interface edges are split on
    // both sides, so region 2's triangles there are split too.
    const Domain d = two_regions();
    MeshOptions  mo;
    mo.quads.kind           = ElementKind::triangles;
    mo.quads.region_kind[1] = ElementKind::quads;
    const Mesher     mesher(d, mo);
    const MeshResult r = mesher.generate(UniformSizeField(0.1));
    const Mesh      &m = r.mesh;
    ASSERT_GT(m.n_quads(), 0u);
    ASSERT_GT(m.n_triangles(), 0u);
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      {
        EXPECT_EQ(m.quad_region[q], 1);
        EXPECT_TRUE(strictly_convex(m, q));
      }
    for (std::size_t t = 0; t < m.n_triangles(); ++t)
      EXPECT_EQ(m.triangle_region[t], 2);
    EXPECT_GT(r.quads.n_bisected, 0u);
    test::expect_valid(m, mesher.domain());
    EXPECT_NEAR(total_area(m), 2.0, 1e-9);
  }

  TEST(ConvertToQuads, MixedNextToAllQuadRegion)
  {
    const Domain d = two_regions();
    MeshOptions  mo;
    mo.quads.kind           = ElementKind::mixed;
    mo.quads.region_kind[2] = ElementKind::quads;
    const Mesher     mesher(d, mo);
    const MeshResult r = mesher.generate(UniformSizeField(0.08));
    for (std::size_t t = 0; t < r.mesh.n_triangles(); ++t)
      EXPECT_EQ(r.mesh.triangle_region[t], 1);
    std::size_t in_1 = 0;
    for (std::size_t q = 0; q < r.mesh.n_quads(); ++q)
      in_1 += r.mesh.quad_region[q] == 1;
    EXPECT_GT(in_1, r.mesh.n_triangles()); // most of region 1 merged
    test::expect_valid(r.mesh, mesher.domain());
  }

  TEST(MeshCheck, SeesNonConvexQuadsAndHangingNodes)
  {
    const Domain d = test::rectangle_domain({0, 0}, {2, 1});
    // Two unit squares (0, 1, 4, 5) and (1, 2, 3, 4).
    Mesh m;
    m.points         = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}};
    m.vertex_flags   = {3, 2, 3, 3, 2, 3};
    m.quads          = {0, 1, 4, 5, 1, 2, 3, 4};
    m.quad_region    = {0, 0};
    m.input_vertex   = {0, 2, 3, 5};
    m.boundary_edges = {{0, 1, 0, 1}, {1, 2, 0, 1}, {2, 3, 1, 2}, {3, 4, 2, 3}, {4, 5, 2, 3}, {5, 0, 3, 4}};
    for (const std::string &p : check_mesh(m, d))
      ADD_FAILURE() << p;

    // The right square cut in two through (1, 0.5) and (2, 0.5): (1, 0.5) hangs on
    // the left square's edge.
    Mesh hanging = m;
    hanging.points.push_back({1, 0.5});
    hanging.points.push_back({2, 0.5});
    hanging.vertex_flags.push_back(0);
    hanging.vertex_flags.push_back(2);
    hanging.quads          = {0, 1, 4, 5, 1, 2, 7, 6, 6, 7, 3, 4};
    hanging.quad_region    = {0, 0, 0};
    hanging.boundary_edges = {{0, 1, 0, 1}, {1, 2, 0, 1}, {2, 7, 1, 2}, {7, 3, 1, 2},
                              {3, 4, 2, 3}, {4, 5, 2, 3}, {5, 0, 3, 4}};
    EXPECT_FALSE(check_mesh(hanging, d).empty());

    // Vertex 4 of the left quad replaced by (0.3, 0.3): (0, 1, 6, 5) has a reflex corner.
    Mesh dart = m;
    dart.points.push_back({0.3, 0.3});
    dart.vertex_flags.push_back(0);
    dart.quads[2]                           = 6; // (0, 1, 6, 5)
    const std::vector<std::string> problems = check_mesh(dart, d);
    bool                           named    = false;
    for (const std::string &p : problems)
      named = named || p.find("not strictly convex") != std::string::npos;
    EXPECT_TRUE(named);
  }

  TEST(SmoothMixed, NeverInvertsAndKeepsQuadsConvex)
  {
    const Domain d = test::rectangle_domain({0, 0}, {3, 3});
    Mesh         m = unsmoothed_quad_grid(3, 3);
    // Perturb the free nodes, then smooth: the squares come back.
    std::vector<Point> start = m.points;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      if (!(m.vertex_flags[v] & vertex_boundary))
        m.points[v] = m.points[v] + Point{0.12 * std::sin(7.0 * v), 0.12 * std::cos(5.0 * v)};
    const QualityReport   before = measure_quality(m);
    const SmoothingReport s      = smooth_mixed(m, SmoothingOptions{});
    const QualityReport   after  = measure_quality(m);
    EXPECT_GT(s.iterations, 0u);
    EXPECT_LT(after.quads.mean, before.quads.mean);
    EXPECT_LT(after.quads.max, before.quads.max);
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      EXPECT_TRUE(strictly_convex(m, q));
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      if (m.vertex_flags[v] & vertex_boundary)
        {
          EXPECT_EQ(m.points[v], start[v]);
        }
    test::expect_valid(m, d);
  }

  // The shape passes straighten the corners that eq. (9) leaves alone: on a perturbed
  // all-quad grid the worst angle ends closer to 90° than after eq. (9) alone, no quad
  // is ever non-convex, and nodes inside the straight sides slide along them (they stay
  // on their side, between its ends), while the corners stay put.
  TEST(SmoothMixed, ShapePassesStraightenCornersAndSlideAlongSides)
  {
    const Domain d = test::rectangle_domain({0, 0}, {4, 3});
    Mesh         m = unsmoothed_quad_grid(4, 3);
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      {
        const Point p      = m.points[v];
        const bool  side_x = p.y > 0 && p.y < 3 && (p.x == 0 || p.x == 4),
                   side_y  = p.x > 0 && p.x < 4 && (p.y == 0 || p.y == 3);
        const double dx = 0.15 * std::sin(7.0 * v), dy = 0.15 * std::cos(5.0 * v);
        if (!(m.vertex_flags[v] & vertex_boundary))
          m.points[v] = p + Point{dx, dy};
        else if (side_y && !(m.vertex_flags[v] & vertex_input))
          m.points[v] = p + Point{dx, 0.0}; // along the side
        else if (side_x && !(m.vertex_flags[v] & vertex_input))
          m.points[v] = p + Point{0.0, dy};
      }
    test::expect_valid(m, d);
    auto worst_deviation = [](const Mesh &mesh) {
      double w = 0;
      for (std::size_t q = 0; q < mesh.n_quads(); ++q)
        w = std::max(w, max_deviation_deg(mesh, q));
      return w;
    };
    const double start    = worst_deviation(m);
    Mesh         centroid = m;
    smooth_mixed(centroid, SmoothingOptions{10});
    const double after_centroid = worst_deviation(centroid);
    Mesh         shaped         = m;
    smooth_mixed(shaped, SmoothingOptions{2});
    const SmoothingReport s            = smooth_mixed_shapes(shaped, 8, SmoothingOptions{});
    const double          after_shapes = worst_deviation(shaped);
    EXPECT_GT(s.iterations, 0u);
    EXPECT_LT(after_shapes, after_centroid);
    EXPECT_LT(after_shapes, 0.5 * start);
    for (std::size_t q = 0; q < shaped.n_quads(); ++q)
      EXPECT_TRUE(strictly_convex(shaped, q));
    std::size_t n_slid = 0;
    for (std::size_t v = 0; v < shaped.n_vertices(); ++v)
      {
        const Point p = shaped.points[v], before = m.points[v];
        if (shaped.vertex_flags[v] & vertex_input)
          EXPECT_EQ(p, before);
        else if (shaped.vertex_flags[v] & vertex_boundary)
          {
            // On the same side as before (exactly: the slide line is the side itself),
            // strictly between its ends.
            if (before.y == 0 || before.y == 3)
              {
                EXPECT_EQ(p.y, before.y);
                EXPECT_TRUE(p.x > 0 && p.x < 4) << p.x;
              }
            else
              {
                EXPECT_EQ(p.x, before.x);
                EXPECT_TRUE(p.y > 0 && p.y < 3) << p.y;
              }
            n_slid += !(p == before);
          }
      }
    EXPECT_GT(n_slid, 0u);
    test::expect_valid(shaped, d);
    std::printf("perturbed grid: worst |angle - 90| %.1f -> %.1f (eq. (9) alone) / %.1f (shape passes)\n",
                start, after_centroid, after_shapes);

    // What convert_to_quads runs: both smoothings on one adjacency, the same nodes as
    // the two calls one after the other (the shared adjacency is topology only).
    Mesh                  together = m;
    const SmoothingReport t        = smooth_mixed_all(together, 8, SmoothingOptions{2});
    EXPECT_EQ(together.points, shaped.points);
    Mesh           again          = m;
    const unsigned centroid_count = smooth_mixed(again, SmoothingOptions{2}).iterations;
    EXPECT_EQ(t.iterations, s.iterations + centroid_count);
  }

  // smooth_mixed_region smooths the sub-mesh of the listed quads: on an unsmoothed
  // all-quad unit square (irregular: triangles split into three), the right half and
  // the quads with an edge on the bottom side. Nodes whose elements are all listed move and
  // the listed quads improve; every node with an element outside the list stays exactly
  // where it was — among them bottom-side nodes whose two boundary edges are listed but
  // not all of their quads (their slide line would be complete, their star is not).
  // Boundary nodes inside the listed part slide along their side only.
  TEST(SmoothMixed, RegionMovesOnlyTheNodesItHoldsWhole)
  {
    DomainBuilder b("unit square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    const Mesher     mesher(b.build());
    const MeshResult tri = mesher.generate(UniformSizeField(0.08));
    Mesh             m   = tri.mesh;
    QuadOptions      o;
    o.kind                      = ElementKind::quads;
    o.smoothing.max_iterations  = 0;
    o.shape_iterations          = 0;
    const QuadReport conversion = convert_to_quads(m, o);
    ASSERT_GT(conversion.n_split_triangles, 0u);
    test::expect_valid(m, mesher.domain());
    std::vector<Index>        listed_quads;
    std::vector<std::uint8_t> listed(m.n_quads(), 0);
    for (Index q = 0; q < m.n_quads(); ++q)
      {
        Point centre{0, 0};
        int   on_bottom = 0;
        for (int k = 0; k < 4; ++k)
          {
            centre = centre + 0.25 * m.points[m.quads[4 * q + k]];
            on_bottom += m.points[m.quads[4 * q + k]].y == 0.0;
          }
        if (centre.x > 0.5 || on_bottom == 2)
          {
            listed_quads.push_back(q);
            listed[q] = 1;
          }
      }
    ASSERT_GT(listed_quads.size(), 10u);
    ASSERT_LT(listed_quads.size(), m.n_quads());
    std::vector<std::uint8_t> outside(m.n_vertices(), 0);
    for (Index q = 0; q < m.n_quads(); ++q)
      if (!listed[q])
        for (int k = 0; k < 4; ++k)
          outside[m.quads[4 * q + k]] = 1;
    std::size_t n_held_back = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      n_held_back += outside[v] && m.points[v].y == 0.0 && !(m.vertex_flags[v] & vertex_input);
    ASSERT_GT(n_held_back, 0u) << "the mesh needs a bottom node with a quad that has no bottom edge";
    auto worst_of = [&](const Mesh &mesh) {
      double w = 0;
      for (const Index q : listed_quads)
        w = std::max(w, max_deviation_deg(mesh, q));
      return w;
    };
    const Mesh            before = m;
    const SmoothingReport s      = smooth_mixed_region(m, listed_quads, {}, 8, SmoothingOptions{2});
    EXPECT_GT(s.iterations, 0u);
    EXPECT_LT(worst_of(m), worst_of(before));
    std::size_t n_moved = 0, n_slid = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      {
        const Point p = before.points[v];
        if (outside[v] || (m.vertex_flags[v] & vertex_input))
          {
            EXPECT_EQ(m.points[v], p) << "node " << v << " at (" << p.x << ", " << p.y << ")";
            continue;
          }
        n_moved += !(m.points[v] == p);
        if (m.vertex_flags[v] & vertex_boundary)
          {
            // On its side.
            if (p.y == 0.0 || p.y == 1.0)
              EXPECT_EQ(m.points[v].y, p.y);
            else
              EXPECT_EQ(m.points[v].x, p.x);
            n_slid += !(m.points[v] == p);
          }
      }
    EXPECT_GT(n_moved, 10u);
    EXPECT_GT(n_slid, 0u);
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      EXPECT_TRUE(strictly_convex(m, q)) << "quad " << q;
    test::expect_valid(m, mesher.domain());
  }

  // All-quad both ways: smoothing the merged mesh before the split (the default) and
  // smoothing the whole split mesh give valid all-quad meshes of the same elements,
  // the default at least as good in its worst angle on the tunnel example.
  TEST(ConvertToQuads, SmoothingBeforeTheSplitMatchesSmoothingTheSplitMesh)
  {
    InputModel model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/inputs/tunnel_layers.json");
    auto       size  = size_of(model);
    model.mesh_options.quads.kind = ElementKind::quads;
    model.mesh_options.quads.region_kind.clear();
    const Mesher     mesher(model.domain, model.mesh_options);
    const MeshResult tri = mesher.generate(*size);
    ASSERT_GT(tri.mesh.n_quads(), 0u);
    // The same triangles converted both ways (the mesher's own conversion is the first):
    // triangles made to be split do not step next to fine input (FrontOptions::boundary_step).
    model.mesh_options.quads.kind          = ElementKind::triangles;
    model.mesh_options.front.boundary_step = 1.0;
    const Mesher     tri_only(model.domain, model.mesh_options);
    const MeshResult base     = tri_only.generate(ScaledSizeField(*size, 2.0));
    double           worst[2] = {0, 0};
    for (int way = 0; way < 2; ++way)
      {
        Mesh        m = base.mesh;
        QuadOptions o;
        o.kind                = ElementKind::quads;
        o.smooth_before_split = way == 0;
        o.curve_midpoint      = curve_midpoints(tri_only.domain());
        const QuadReport r    = convert_to_quads(m, o);
        EXPECT_EQ(m.n_triangles(), 0u);
        EXPECT_EQ(m.n_quads(), 4 * r.n_split_quads + 3 * r.n_split_triangles);
        for (std::size_t q = 0; q < m.n_quads(); ++q)
          {
            EXPECT_TRUE(strictly_convex(m, q)) << "quad " << q;
            worst[way] = std::max(worst[way], max_deviation_deg(m, q));
          }
        EXPECT_NEAR(total_area(m), tri_only.domain().area_from_loops(), 1e-9 * base.domain_area);
        test::expect_valid(m, tri_only.domain());
      }
    EXPECT_LE(worst[0], worst[1] + 1.0);
    EXPECT_LE(worst[0], 60.0);
    std::printf("tunnel all-quad worst |angle - 90|: %.1f smoothed before the split, %.1f the split mesh\n",
                worst[0], worst[1]);
  }

  // --quad-angle bounded the merge only: the re-smoothing moved quads past it (tunnel,
  // 90° ± 20°: a quad of 124.4°; with a quality bound of 0.5, f_Q up to 0.78). The
  // smoothing now refuses a move that takes a quad out of the merge's limits, so every
  // quad of the final mesh is within them; a mixed region next to an all-quad one keeps
  // them too (the all-quad region has its own).
  TEST(ConvertToQuads, TheQuadAngleLimitHoldsAfterTheSmoothing)
  {
    struct Case
    {
      const char *file;
      double      angle, quality;
      ElementKind other;      // the kind of every region but 2 (mixed)
      std::size_t n_at_least; // quads within the limit it holds for
    };
    // At ± 20° few pairs qualify (4 on the tunnel when this was written, the case of
    // the report); the ± 30° cases hold hundreds of quads near the limit.
    for (const Case c : {Case{"tunnel_layers.json", 20, 0, ElementKind::mixed, 0},
                         Case{"tunnel_layers.json", 45, 0.5, ElementKind::mixed, 0},
                         Case{"tunnel_layers.json", 30, 0, ElementKind::quads, 20},
                         Case{"fig8_part.json", 30, 0, ElementKind::mixed, 300}})
      {
        InputModel model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/inputs/" + c.file);
        auto       size  = size_of(model);
        model.mesh_options.quads.kind = c.other;
        model.mesh_options.quads.region_kind.clear();
        model.mesh_options.quads.region_kind[2]          = ElementKind::mixed;
        model.mesh_options.quads.max_angle_deviation_deg = c.angle;
        model.mesh_options.quads.max_quality             = c.quality;
        const Mesher     mesher(model.domain, model.mesh_options);
        const MeshResult r = mesher.generate(*size);
        test::expect_valid(r.mesh, mesher.domain());
        std::size_t n_checked = 0;
        double      worst = 0, worst_f = 0;
        for (std::size_t q = 0; q < r.mesh.n_quads(); ++q)
          {
            if (c.other == ElementKind::quads && r.mesh.quad_region[q] != 2)
              continue;
            ++n_checked;
            const VertexId *v = &r.mesh.quads[4 * q];
            double          f = 0;
            QuadOptions     limit;
            limit.max_angle_deviation_deg = c.angle + 1e-9;
            limit.max_quality             = c.quality > 0 ? c.quality + 1e-9 : 0.0;
            EXPECT_TRUE(acceptable_quad(r.mesh.points[v[0]], r.mesh.points[v[1]], r.mesh.points[v[2]],
                                        r.mesh.points[v[3]], limit, f))
                << "quad " << q << " of region " << r.mesh.quad_region[q] << ": worst |angle - 90| "
                << max_deviation_deg(r.mesh, q) << ", f_Q " << f;
            worst   = std::max(worst, max_deviation_deg(r.mesh, q));
            worst_f = std::max(worst_f, f);
          }
        EXPECT_GE(n_checked, c.n_at_least) << c.file;
        std::printf(
            "%s, limit 90 +- %.0f, f_Q <= %.2f: %zu quads checked, worst |angle - 90| %.2f, f_Q max %.3f\n",
            c.file, c.angle, c.quality, n_checked, worst, worst_f);
      }
  }

  // All-quad on curved boundaries: with curve_midpoints the split puts the new boundary
  // nodes on the true curve (the checker measures their distance to it), the quads stay
  // strictly convex, and 8-node quads made from them (make_higher_order, order 2) have
  // their midside nodes on the curve too.
  TEST(ConvertToQuads, AllQuadMidpointsOnCurvesAndQuadraticQuads)
  {
    InputModel model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/analysis_plate/input.json");
    ASSERT_FALSE(model.domain.curves.empty());
    auto              size = size_of(model);
    const Mesher      mesher(model.domain, model.mesh_options);
    const MeshResult  tri      = mesher.generate(*size);
    Mesh              m        = tri.mesh;
    const std::size_t n_linear = m.n_vertices();
    QuadOptions       o;
    o.kind           = ElementKind::quads;
    o.curve_midpoint = curve_midpoints(mesher.domain());
    convert_to_quads(m, o);
    EXPECT_EQ(m.n_triangles(), 0u);
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      EXPECT_TRUE(strictly_convex(m, q)) << "quad " << q;
    std::size_t n_on_curve = 0;
    for (VertexId v = n_linear; v < m.n_vertices(); ++v)
      if (m.vertex_curve[v] != invalid_index)
        {
          ++n_on_curve;
          EXPECT_LT(mesher.domain().curves[m.vertex_curve[v]].distance_to(m.points[v]), 1e-9);
        }
    EXPECT_GT(n_on_curve, 10u);
    test::expect_valid(m, mesher.domain());
    // Without the hook the midpoints stay on the chords, and the checker sees it.
    Mesh straight    = tri.mesh;
    o.curve_midpoint = nullptr;
    convert_to_quads(straight, o);
    EXPECT_FALSE(check_mesh(straight, mesher.domain()).empty());

    AnalysisInput in;
    in.materials.push_back({1, "steel", 2, "{}"});
    const std::size_t n_before = m.n_vertices();
    make_higher_order(m, mesher.domain(), in);
    ASSERT_EQ(m.quad_midside.size(), 4 * m.n_quads());
    std::size_t n_curved_midside = 0;
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      {
        EXPECT_EQ(m.quad_order[q], 2);
        for (int k = 0; k < 4; ++k)
          {
            const VertexId s = m.quad_midside[4 * q + k];
            ASSERT_GE(s, n_before);
            if (m.vertex_curve[s] != invalid_index)
              {
                ++n_curved_midside;
                EXPECT_LT(mesher.domain().curves[m.vertex_curve[s]].distance_to(m.points[s]), 1e-9);
              }
          }
      }
    EXPECT_GT(n_curved_midside, 10u);
    test::expect_valid(m, mesher.domain());
  }

  // Small circular holes, all-quad (found by random runs of the command line). The
  // first: radius about h, so with the triangles at 2 h each of its four arcs is one
  // edge between two input points. Those ends cannot name the arc (an input point names
  // at most one of its curves), so the split's midpoints stayed on the chords, 0.29 r
  // off the circle and without a curve; with the domain the split takes the curve from
  // the edge's segment. The second (four arcs through points, radius 1.4 h): a
  // triangle's angle at an arc's end smaller than the turn to the arc's halfway point,
  // whose quad was non-convex there, so the midpoint went back on its chord; it now
  // slides along the arc to where the quads are convex.
  TEST(ConvertToQuads, SmallHolesGetTheSplitsMidpointsOnTheirArcs)
  {
    const char *inputs[] = {
        R"({ "loops": [
          { "region": 1, "points": [[0, 0], [8, 0], [8, 2], [0, 2]], "markers": [1, 2, 0, 2] },
          { "region": 2, "points": [[0, 2], [8, 2], [8, 4], [0, 4]], "markers": [0, 2, 3, 2] },
          { "kind": "hole", "circle": { "centre": [4.1, 1.0], "radius": 0.344 }, "markers": 4 } ],
          "h": 0.343 })",
        R"({ "loops": [
          { "region": 1, "points": [[0, 0], [12.56396415787414, 0], [12.56396415787414, 2.7077838009248034],
                                    [0, 2.7077838009248034]], "markers": [1, 2, 3, 2] },
          { "kind": "hole", "points": [[7.996576197390923, 1.5959725255528459], [8.16029281589815, 1.0533796459774134],
                                       [8.702885695473583, 1.21709626448464], [8.539169076966356, 1.7596891440600726]],
            "curves": [{ "type": "arc", "through": [7.966059841860929, 1.290769263879352] },
                       { "type": "arc", "through": [8.465496077571643, 1.022863290447419] },
                       { "type": "arc", "through": [8.733402051003576, 1.5222995261581342] },
                       { "type": "arc", "through": [8.233965815292862, 1.790205499590067] }], "markers": 4 } ],
          "density": [[8.349730946432253, 1.406534395018743, 0.2856903158426959], [0, 0, 0.47141100101637884],
                      [12.56396415787414, 0, 1.058767723875751], [0, 2.7077838009248034, 0.6062175230072702],
                      [12.56396415787414, 2.7077838009248034, 0.618329707792542]],
          "size": { "gradation": 0.5, "h_min": 0.2856903158426959 } })"};
    for (const char *json : inputs)
      {
        InputModel model = read_json_string(json);
        ASSERT_EQ(model.domain.curves.size(), 4u);
        auto             size = size_of(model);
        const Mesher     mesher(model.domain, model.mesh_options);
        const MeshResult tri    = mesher.generate(ScaledSizeField(*size, 2.0)); // as all-quad meshes do
        const Domain    &domain = mesher.domain();
        QuadOptions      o;
        o.kind           = ElementKind::quads;
        o.curve_midpoint = curve_midpoints(domain);
        Mesh m           = tri.mesh;
        convert_to_quads(m, o, domain);
        EXPECT_EQ(m.n_triangles(), 0u);
        for (std::size_t q = 0; q < m.n_quads(); ++q)
          EXPECT_TRUE(strictly_convex(m, q)) << "quad " << q;
        // Every node of the holes' boundary edges on the arc of the edge's segment.
        std::size_t n_on_circle = 0;
        for (const BoundaryEdge &e : m.boundary_edges)
          if (const Index c = domain.segments[e.segment].curve; c != invalid_index)
            for (VertexId v : {e.a, e.b})
              {
                EXPECT_LT(domain.curves[c].distance_to(m.points[v]), 1e-9) << "vertex " << v;
                if (!(m.vertex_flags[v] & vertex_input))
                  {
                    EXPECT_EQ(m.vertex_curve[v], c) << "vertex " << v;
                  }
                ++n_on_circle;
              }
        EXPECT_GE(n_on_circle, 16u);
        test::expect_valid(m, domain);
        if (json != inputs[0])
          continue;
        // The premise of the first: some arc is a single boundary edge, and without the
        // domain its midpoint is on its chord.
        std::vector<int> n_edges(domain.segments.size(), 0);
        for (const BoundaryEdge &e : tri.mesh.boundary_edges)
          ++n_edges[e.segment];
        std::size_t n_single_arcs = 0;
        for (SegmentId s = 0; s < domain.segments.size(); ++s)
          n_single_arcs += domain.segments[s].curve != invalid_index && n_edges[s] == 1;
        EXPECT_GT(n_single_arcs, 0u);
        Mesh chords = tri.mesh;
        convert_to_quads(chords, o);
        EXPECT_FALSE(check_mesh(chords, domain).empty());
      }
  }

  TEST(ConvertToQuads, SmallHolesThroughTheMesherKeepTheirArcs)
  {
    // The same kind of input through Mesher::generate, as afdmesh --elements quad runs
    // it: the mesher hands the split its canonical domain, so an arc meshed as one edge
    // gets its midpoint on the arc (before, 469 of 800 random inputs of this kind
    // failed the check).
    const char *json              = R"({ "loops": [
          { "region": 1, "points": [[0, 0], [8, 0], [8, 2], [0, 2]], "markers": [1, 2, 0, 2] },
          { "region": 2, "points": [[0, 2], [8, 2], [8, 4], [0, 4]], "markers": [0, 2, 3, 2] },
          { "kind": "hole", "circle": { "centre": [4.1, 1.0], "radius": 0.344 }, "markers": 4 } ],
          "h": 0.343 })";
    InputModel  model             = read_json_string(json);
    model.mesh_options.quads.kind = ElementKind::quads;
    auto             size         = size_of(model);
    const Mesher     mesher(model.domain, model.mesh_options);
    const MeshResult r = mesher.generate(*size);
    EXPECT_EQ(r.mesh.n_triangles(), 0u);
    EXPECT_GT(r.mesh.n_quads(), 0u);
    test::expect_valid(r.mesh, mesher.domain());
  }

  // A circle of three arcs, radius 1.35 h: at the all-quad mode's coarse size (2 h)
  // each 120° arc was one chord, and no point on the arc gave the split convex quads,
  // so the midpoint stayed on the chord, 0.23 off the circle (2 of 400 random inputs
  // of this kind failed the check). The coarse boundary nodes now cut curves into
  // pieces of at most 90° (BoundaryNodeOptions::max_turn_deg).
  TEST(ConvertToQuads, ThreeArcCirclesGetPiecesOfAtMostNinetyDegrees)
  {
    InputModel model              = read_json_string(R"({ "loops": [
        { "region": 1, "points": [[0, 0], [8, 0], [8, 2.5], [0, 2.5]], "markers": 1 },
        { "kind": "hole", "points": [[5.196563082188984, 0.7192218044041508], [5.830298049071835, 1.2108201438400858],
                                     [5.087693915220644, 1.513851554709157]],
          "curves": [{ "type": "arc", "through": [5.655342782433664, 0.7820774472597722] },
                     { "type": "arc", "through": [5.546473615465324, 1.5767071975647782] },
                     { "type": "arc", "through": [4.912738648582474, 1.0851088581288426] }], "markers": 4 } ],
        "h": 0.343 })");
    model.mesh_options.quads.kind = ElementKind::quads;
    auto             size         = size_of(model);
    const Mesher     mesher(model.domain, model.mesh_options);
    const MeshResult r = mesher.generate(*size);
    EXPECT_EQ(r.mesh.n_triangles(), 0u);
    test::expect_valid(r.mesh, mesher.domain());
    // Each arc in pieces of at most 90° at the coarse size, so at least 4 fine edges.
    std::vector<int> n_edges(mesher.domain().segments.size(), 0);
    for (const BoundaryEdge &e : r.mesh.boundary_edges)
      ++n_edges[e.segment];
    for (SegmentId s = 0; s < mesher.domain().segments.size(); ++s)
      if (mesher.domain().segments[s].curve != invalid_index)
        {
          EXPECT_GE(n_edges[s], 4) << "segment " << s;
        }
    // No midpoint left on its chord (the report's count; afdmesh warns when it is not 0).
    EXPECT_EQ(r.quads.n_midpoints_on_chord, 0u);
    // The option on its own: the 120° arcs of a circle at a size that asks for one
    // piece each get two.
    const InputModel circle =
        read_json_string(R"({ "loops": [ { "points": [[1, 0], [-0.5, 0.8660254037844386],
        [-0.5, -0.8660254037844386]], "curves": [{ "type": "arc", "centre": [0, 0] }, { "type": "arc", "centre": [0, 0] },
        { "type": "arc", "centre": [0, 0] }] } ] })");
    for (const double limit : {0.0, 90.0})
      {
        BoundaryNodeOptions o;
        o.max_turn_deg = limit;
        std::vector<int> pieces(circle.domain.segments.size(), 0);
        for (const auto &piece : place_boundary_nodes(circle.domain, UniformSizeField(10.0), o).pieces)
          ++pieces[piece.segment];
        for (const int n : pieces)
          EXPECT_EQ(n, limit > 0 ? 2 : 1) << "limit " << limit;
      }
  }

  TEST(Quality, QuadStatisticsAndSizeConformityCountQuads)
  {
    Mesh        m = test::make_grid_mesh(2, 1, {0, 0}, {2, 1});
    QuadOptions o;
    o.kind = ElementKind::mixed;
    convert_to_quads(m, o);
    const QualityReport q = measure_quality(m);
    EXPECT_EQ(q.quads.n, 2u);
    EXPECT_NEAR(q.quads.max, 0.0, 1e-12);
    EXPECT_NEAR(q.quad_min_angle_deg, 90.0, 1e-9);
    EXPECT_EQ(q.quad_deviation_histogram[0], 2u);
    const SizeConformity c = measure_size_conformity(m, UniformSizeField(1.0));
    EXPECT_EQ(c.n_edges, 7u);
    EXPECT_NEAR(c.share_in_range, 1.0, 1e-12);
  }

  // All-quad on every core example: no triangle left, every quad strictly convex,
  // angles within 90° ± 60° for all and within ± 45° for ≥ 99 % of the quads, ≥ 90 % of
  // the edges in [0.7, 1.4] h (the graded, layered tunnel is the closest: 99.4 %, 91 %).
  struct AllQuadCase
  {
    const char *file;
    double      min_share_45;
    double      min_edges_in_range;
  };

  class AllQuadExamples : public ::testing::TestWithParam<AllQuadCase>
  {
  };

  TEST_P(AllQuadExamples, NoTriangleConvexAndWithinAngles)
  {
    const AllQuadCase c           = GetParam();
    InputModel        model       = read_input(std::string(AFD_SOURCE_DIR) + "/examples/inputs/" + c.file);
    auto              size        = size_of(model);
    model.mesh_options.quads.kind = ElementKind::quads;
    model.mesh_options.quads.region_kind.clear();
    const Mesher     mesher(model.domain, model.mesh_options);
    const MeshResult r = mesher.generate(*size);
    const Mesh      &m = r.mesh;
    EXPECT_EQ(m.n_triangles(), 0u);
    ASSERT_GT(m.n_quads(), 0u);
    std::size_t within_45 = 0;
    double      worst     = 0;
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      {
        EXPECT_TRUE(strictly_convex(m, q)) << "quad " << q;
        const double dev = max_deviation_deg(m, q);
        within_45 += dev <= 45.0;
        worst = std::max(worst, dev);
      }
    const double share = static_cast<double>(within_45) / static_cast<double>(m.n_quads());
    EXPECT_GE(share, c.min_share_45) << c.file;
    EXPECT_LE(worst, 60.0) << c.file;
    EXPECT_GE(r.conformity.share_in_range, c.min_edges_in_range) << c.file;
    EXPECT_NEAR(total_area(m), mesher.domain().area_from_loops(), 1e-9 * r.domain_area);
    test::expect_valid(m, mesher.domain());
    std::printf(
        "%s all-quad: %zu quads, f_Q min/mean/max %.3f/%.3f/%.3f, worst deviation %.1f, within 45: %.4f, "
        "edges in [0.7,1.4]h: %.3f, conversion %.3f s of %.3f s\n",
        c.file, m.n_quads(), r.quality.quads.min, r.quality.quads.mean, r.quality.quads.max, worst, share,
        r.conformity.share_in_range, r.times.quads, r.times.total);
  }

  INSTANTIATE_TEST_SUITE_P(Core, AllQuadExamples,
                           ::testing::Values(AllQuadCase{"plate_two_holes.json", 0.99, 0.90},
                                             AllQuadCase{"fig8_part.json", 0.99, 0.90},
                                             AllQuadCase{"tunnel_layers.json", 0.99, 0.90},
                                             AllQuadCase{"fig18_curved.json", 0.99, 0.90},
                                             AllQuadCase{"unit_square.json", 0.99, 0.90}),
                           [](const ::testing::TestParamInfo<AllQuadCase> &param_info) {
                             std::string n = param_info.param.file;
                             return n.substr(0, n.find('.'));
                           });

  // The all-quad guarantee over the external corpus: every input that meshes as
  // triangles (with a mesh passing the checker) also meshes as all-quad: no triangle,
  // every quad strictly convex, the checker passing.
  TEST(AllQuadCorpus, EveryMeshableInputGivesOnlyConvexQuads)
  {
    if (!test::corpus_available())
      GTEST_SKIP() << "corpus not available";
    std::vector<std::pair<std::string, bool>> files;
    for (const std::string &f : test::corpus_files("earcut", ".json"))
      files.emplace_back(f, true);
    for (const std::string &f : test::corpus_files("cdt", ".txt"))
      files.emplace_back(f, false);
    std::size_t n_converted = 0;
    for (const auto &[file, earcut] : files)
      {
        Domain domain;
        try
          {
            domain = earcut ? test::load_earcut(file) : test::load_cdt_txt(file);
          }
        catch (const InputError &)
          {
            continue; // rejected inputs are the corpus test's business
          }
        try
          {
            const Mesher     mesher(domain);
            const double     h = mesher.domain().bounding_box().diagonal() / 40.0;
            const MeshResult r = mesher.generate(UniformSizeField(h));
            // Triangle meshes that fail their own check are the corpus test's failures.
            if (!check_mesh(r.mesh, mesher.domain()).empty())
              continue;
            // Both ways: the triangle mesh converted, and the all-quad pipeline
            // (triangles at 2h, then the split), as `afdmesh --elements quad` runs it.
            Mesh        converted = r.mesh;
            QuadOptions o;
            o.kind = ElementKind::quads;
            convert_to_quads(converted, o);
            MeshOptions mo;
            mo.quads.kind = ElementKind::quads;
            const Mesher quad_mesher(domain, mo);
            MeshResult   rq;
            try
              {
                rq = quad_mesher.generate(UniformSizeField(h));
              }
            catch (const std::exception &e)
              {
                ADD_FAILURE() << file
                              << ": meshes as triangles but the all-quad pipeline throws: " << e.what();
                continue;
              }
            ++n_converted;
            for (const Mesh *m : {&converted, &rq.mesh})
              {
                const char *how = m == &converted ? " (converted)" : " (all-quad pipeline)";
                EXPECT_EQ(m->n_triangles(), 0u) << file << how;
                EXPECT_GT(m->n_quads(), 0u) << file << how;
                for (std::size_t q = 0; q < m->n_quads(); ++q)
                  if (!strictly_convex(*m, q))
                    {
                      ADD_FAILURE() << file << how << ": quad " << q << " is not strictly convex";
                      break;
                    }
                const std::vector<std::string> problems =
                    check_mesh(*m, m == &converted ? mesher.domain() : quad_mesher.domain());
                for (std::size_t i = 0; i < problems.size() && i < 5; ++i)
                  ADD_FAILURE() << file << how << ": " << problems[i];
              }
          }
        catch (const InputError &)
          {
          }
      }
    std::printf("[all-quad corpus] %zu inputs converted\n", n_converted);
    EXPECT_GT(n_converted, 0u);
  }
} // namespace afd
