// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the whole pipeline (mesher.cpp): every mesh made here passes the invariant
// checker, and the quality and size figures the core issue asks for are met.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/improvement.h>
#include <afd/pipeline/quality.h>
#include <afd/sizing/boundary_size.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace afd
{
  namespace
  {
    std::vector<Point> rectangle(double x0, double y0, double x1, double y1)
    {
      return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    }

    std::vector<Point> circle(Point c, double r, int n)
    {
      std::vector<Point> pts;
      for (int i = 0; i < n; ++i)
        {
          const double t = 2.0 * M_PI * i / n;
          pts.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
        }
      return pts;
    }

    MeshResult mesh_and_check(const Domain &domain, const SizeField &size, MeshOptions options = {})
    {
      const Mesher mesher(domain, options);
      MeshResult   result = mesher.generate(size);
      test::expect_valid(result.mesh, mesher.domain());
      EXPECT_NEAR(result.mesh.total_area(), result.domain_area, 1e-9 * result.domain_area);
      return result;
    }
  } // namespace

  TEST(Mesher, UnitSquareUniformIsNearEquilateral)
  {
    DomainBuilder b("unit square");
    b.add_loop(rectangle(0, 0, 1, 1), LoopKind::region, 1, {1, 2, 3, 4});
    const MeshResult r = mesh_and_check(b.build(), UniformSizeField(0.05));
    // About area / (√3/4 h²) triangles.
    const double expected = 1.0 / (0.4330127 * 0.05 * 0.05);
    EXPECT_GT(r.mesh.n_triangles(), 0.8 * expected);
    EXPECT_LT(r.mesh.n_triangles(), 1.25 * expected);
    EXPECT_GE(r.quality.min_angle_deg, 30.0);
    EXPECT_LE(r.quality.triangles.mean, 0.10);
    EXPECT_GE(r.conformity.share_in_range, 0.95);
    for (const Point &p : r.mesh.points)
      {
        EXPECT_GE(p.x, 0.0);
        EXPECT_LE(p.x, 1.0);
        EXPECT_GE(p.y, 0.0);
        EXPECT_LE(p.y, 1.0);
      }
  }

  TEST(Mesher, HoleIsNotMeshedAndOrientationIsNormalised)
  {
    DomainBuilder b("square with hole");
    // Given clockwise on purpose: the builder reverses it and says so.
    std::vector<Point> outer = rectangle(0, 0, 4, 4);
    std::reverse(outer.begin(), outer.end());
    b.add_loop(outer, LoopKind::region, 7, {1});
    b.add_loop(rectangle(1, 1, 2, 3), LoopKind::hole, 0, {2});
    EXPECT_FALSE(b.repairs().empty());
    const MeshResult r = mesh_and_check(b.build(), UniformSizeField(0.2));
    EXPECT_NEAR(r.mesh.total_area(), 16.0 - 2.0, 1e-9);
    for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
      {
        EXPECT_EQ(r.mesh.triangle_region[t], 7);
        const Point c = (1.0 / 3.0) * (r.mesh.vertex(t, 0) + r.mesh.vertex(t, 1) + r.mesh.vertex(t, 2));
        EXPECT_FALSE(c.x > 1 && c.x < 2 && c.y > 1 && c.y < 3) << "triangle " << t << " inside the hole";
      }
  }

  TEST(Mesher, SubDomainsShareOneDiscretisedInterface)
  {
    DomainBuilder b("two layers");
    b.add_loop(rectangle(0, 0, 3, 1), LoopKind::region, 1, {1});
    b.add_loop(rectangle(0, 1, 3, 2), LoopKind::region, 2, {2});
    const Domain d = b.build();
    // The shared edge (0,1)-(3,1) is stored once.
    EXPECT_EQ(d.segments.size(), 7u);
    const MeshResult r     = mesh_and_check(d, UniformSizeField(0.1));
    double           area1 = 0, area2 = 0;
    for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
      (r.mesh.triangle_region[t] == 1 ? area1 : area2) += r.mesh.triangle_area(t);
    EXPECT_NEAR(area1, 3.0, 1e-9);
    EXPECT_NEAR(area2, 3.0, 1e-9);
  }

  TEST(Mesher, InteriorConstraintIsKept)
  {
    DomainBuilder b("square with crack");
    b.add_loop(rectangle(0, 0, 2, 2), LoopKind::region, 0, {1});
    b.add_polyline({{0.5, 0.7}, {1.5, 1.3}}, 9);
    const MeshResult r     = mesh_and_check(b.build(), UniformSizeField(0.1));
    double           crack = 0;
    for (const BoundaryEdge &e : r.mesh.boundary_edges)
      if (e.marker == 9)
        crack += distance(r.mesh.points[e.a], r.mesh.points[e.b]);
    EXPECT_NEAR(crack, std::hypot(1.0, 0.6), 1e-12);
  }

  TEST(Mesher, RemeshingTheSameDomainWithNewSizes)
  {
    DomainBuilder b("L");
    b.add_loop({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, LoopKind::region, 1, {1});
    const Mesher     mesher(b.build());
    const MeshResult coarse = mesher.generate(UniformSizeField(0.2));
    test::expect_valid(coarse.mesh, mesher.domain());
    std::vector<DensityPoint> pts = {{{1, 1}, 0.02}, {{0, 0}, 0.2}, {{2, 0}, 0.2},
                                     {{0, 2}, 0.2},  {{2, 1}, 0.2}, {{1, 2}, 0.2}};
    DensityFieldOptions       opt;
    opt.gradation         = 0.3;
    opt.bounds            = mesher.domain().bounding_box();
    const MeshResult fine = mesher.generate(DensitySizeField(pts, opt));
    test::expect_valid(fine.mesh, mesher.domain());
    EXPECT_GT(fine.mesh.n_triangles(), coarse.mesh.n_triangles());
    // Graded towards the re-entrant corner: the smallest triangle is there.
    double     best = 1e9;
    TriangleId tmin = 0;
    for (TriangleId t = 0; t < fine.mesh.n_triangles(); ++t)
      if (fine.mesh.triangle_area(t) < best)
        best = fine.mesh.triangle_area(t), tmin = t;
    EXPECT_LT(distance(fine.mesh.vertex(tmin, 0), {1, 1}), 0.1);
    EXPECT_GE(fine.conformity.share_in_range, 0.9);
  }

  TEST(Mesher, ElementBudgetRefusesTooFineFields)
  {
    DomainBuilder b("square");
    b.add_loop(rectangle(0, 0, 1, 1), LoopKind::region, 0);
    MeshOptions o;
    o.max_elements = 1000;
    const Mesher mesher(b.build(), o);
    try
      {
        mesher.generate(UniformSizeField(0.001));
        FAIL() << "expected BudgetError";
      }
    catch (const BudgetError &e)
      {
        EXPECT_NE(std::string(e.what()).find("1000"), std::string::npos) << e.what();
      }
  }

  TEST(Mesher, DeterministicOutput)
  {
    DomainBuilder b("plate");
    b.add_loop(rectangle(0, 0, 3, 2), LoopKind::region, 1);
    b.add_loop(circle({1.5, 1}, 0.5, 40), LoopKind::hole, 0);
    const Mesher     mesher(b.build());
    const MeshResult r1 = mesher.generate(UniformSizeField(0.1));
    const MeshResult r2 = mesher.generate(UniformSizeField(0.1));
    ASSERT_EQ(r1.mesh.points.size(), r2.mesh.points.size());
    EXPECT_EQ(r1.mesh.triangles, r2.mesh.triangles);
    for (std::size_t i = 0; i < r1.mesh.points.size(); ++i)
      EXPECT_EQ(r1.mesh.points[i], r2.mesh.points[i]);
  }

  // The examples of examples/inputs/: the figures the core issue asks for.
  struct ExampleCase
  {
    const char *file;
    double      max_mean_ft;
  };

  class Examples : public ::testing::TestWithParam<ExampleCase>
  {
  };

  TEST_P(Examples, MeetQualityAndSizeTargets)
  {
    const ExampleCase          c = GetParam();
    std::unique_ptr<SizeField> size;
    const InputModel           model = test::read_example(c.file, size);
    const Mesher               mesher(model.domain, model.mesh_options);
    const MeshResult           r = mesher.generate(*size);
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_NEAR(r.mesh.total_area(), mesher.domain().area_from_loops(), 1e-9 * r.domain_area);
    EXPECT_GE(r.quality.min_angle_deg, 30.0) << c.file;
    EXPECT_LE(r.quality.triangles.mean, c.max_mean_ft) << c.file;
    EXPECT_GE(r.conformity.share_in_range, 0.95) << c.file;
    std::printf("%s: %zu triangles, f_T min/mean/max %.3f/%.3f/%.3f, angles %.1f..%.1f, in-range %.3f\n",
                c.file, r.mesh.n_triangles(), r.quality.triangles.min, r.quality.triangles.mean,
                r.quality.triangles.max, r.quality.min_angle_deg, r.quality.max_angle_deg,
                r.conformity.share_in_range);
  }

  INSTANTIATE_TEST_SUITE_P(Core, Examples,
                           ::testing::Values(ExampleCase{"plate_two_holes.json", 0.072},
                                             ExampleCase{"fig8_part.json", 0.12},
                                             ExampleCase{"tunnel_layers.json", 0.16},
                                             ExampleCase{"fig18_curved.json", 0.17}),
                           [](const ::testing::TestParamInfo<ExampleCase> &example) {
                             std::string n = example.param.file;
                             return n.substr(0, n.find('.'));
                           });

  // Found by fuzz_mesher once it made hole seeds and circles (every repair on): a square
  // (0, 0)–(250, 250) with a constraint circle and the open constraint (35, 0) → (189, 50)
  // → (0, 10) on two of its sides; the hole seed (96.25, 0.25) lies in the largest part,
  // so the corners (250, 0), (250, 250) and (0, 250) are in no element. The mesh was right
  // and the checker wrong: it wanted a vertex for every input point under the loops rule.
  // Now a point (and a segment's midpoint) may be left out when hole seeds exist, if no
  // element holds it.
  TEST(MesherFuzz, HoleSeedRemovesThePartWithTheCorners)
  {
    DomainBuilder b("fuzz");
    b.add_loop({{0, 0}, {250, 0}, {250, 250}, {0, 250}}, LoopKind::region, 0);
    b.add_polyline({{35, 0}, {189, 50}, {0, 10}});
    const Point              c{128, 128};
    std::vector<CurvedPiece> circle(4);
    const Point              quarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    for (int k = 0; k < 4; ++k)
      circle[k].start = c + 61.0 * quarter[k];
    for (int k = 0; k < 4; ++k)
      circle[k].curve = {Curve::arc(circle[k].start, circle[(k + 1) % 4].start, c, true)};
    b.add_curved_polyline(circle, true);
    b.add_hole_seed({96.25, 0.25});
    MeshOptions o;
    o.merge_duplicates = o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings =
        true;
    const Mesher     mesher(b.build(), o);
    const MeshResult r = mesher.generate(UniformSizeField(256.0 / 12));
    test::expect_valid(r.mesh, mesher.domain());
    // What is left: the disk (less what its chords cut off: at h = 21 on a radius of 61,
    // about 2 %) and the part (0, 0), (35, 0), (189, 50), (0, 10) below the constraint.
    const double corner = 0.5 * (cross(Point{35, 0}, Point{189, 50}) + cross(Point{189, 50}, Point{0, 10}));
    const double disk   = M_PI * 61.0 * 61.0;
    EXPECT_GT(r.mesh.total_area(), corner + 0.95 * disk);
    EXPECT_LT(r.mesh.total_area(), corner + disk);
    std::size_t n_left_out = 0;
    for (std::size_t i = 0; i < mesher.domain().points.size(); ++i)
      n_left_out += r.mesh.input_vertex[i] == invalid_index;
    EXPECT_EQ(n_left_out, 3u);
    // A point left out that an element still holds is refused.
    Mesh           holed = r.mesh;
    const VertexId v     = holed.input_vertex[0];
    ASSERT_NE(v, invalid_index);
    holed.input_vertex[0] = invalid_index;
    EXPECT_FALSE(check_mesh(holed, mesher.domain()).empty());
  }

  // The fuzz_mesher finding of test_validate.cpp's
  // FuzzMesherHoleSeedOnAConstraintSplitAtARoundedCrossing (a hole seed on a constraint
  // that the crossing repair splits: now rejected), with the seed a quarter unit off the
  // constraint, above it: its part goes, the one below the constraint stays, and no
  // triangle covers the seed (the checker).
  TEST(MesherFuzz, HoleSeedOffAConstraintSplitAtARoundedCrossing)
  {
    DomainBuilder b("fuzz");
    b.add_loop({{0, 0}, {250, 0}, {250, 250}, {0, 250}}, LoopKind::region, 0);
    b.add_polyline(
        {{242, 0}, {189, 50}, {250, 14}, {250, 63}, {32, 0}, {41, 0}, {10, 96}, {49, 0}, {0, 0}, {35, 35}});
    b.add_hole_seed({0.25, 0.5});
    MeshOptions o;
    o.merge_duplicates = o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings =
        true;
    const Mesher     mesher(b.build(), o);
    const MeshResult r = mesher.generate(UniformSizeField(256.0 / 28));
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_NEAR(r.mesh.total_area(), r.domain_area, 1e-9 * r.domain_area);
    EXPECT_LT(r.domain_area, 250.0 * 250.0 - 1000.0); // the part above (0, 0) → (35, 35) is gone
    bool below = false; // a triangle just below the constraint, next to the seed
    for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
      {
        const Point a = r.mesh.vertex(t, 0), bb = r.mesh.vertex(t, 1), c = r.mesh.vertex(t, 2);
        const Point p{1.0, 0.5};
        below = below || (orient2d(a, bb, p) > 0 && orient2d(bb, c, p) > 0 && orient2d(c, a, p) > 0);
      }
    EXPECT_TRUE(below);
  }
} // namespace afd

namespace afd
{
  TEST(Mesher, EstimateGivesTheTrianglesAndElementsOfTheRun)
  {
    DomainBuilder b("unit square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    const Domain           domain = b.build();
    const UniformSizeField size(0.01);
    for (const ElementKind kind : {ElementKind::triangles, ElementKind::mixed, ElementKind::quads})
      {
        MeshOptions               options;
        std::vector<MeshEstimate> told;
        options.quads.kind  = kind;
        options.on_estimate = [&told](const MeshEstimate &x) { told.push_back(x); };
        const Mesher       mesher(domain, options);
        const MeshEstimate e = mesher.estimate(size);
        EXPECT_TRUE(told.empty()); // estimate() reports through its result only
        const MeshResult r = mesher.generate(size);
        test::expect_valid(r.mesh, mesher.domain());
        // The same estimate before and within the run, and given once to on_estimate.
        EXPECT_EQ(e.triangles, r.estimate.triangles);
        EXPECT_EQ(e.peak_bytes, r.estimate.peak_bytes);
        ASSERT_EQ(told.size(), 1u);
        EXPECT_EQ(told[0].triangles, r.estimate.triangles);
        EXPECT_EQ(told[0].elements, r.estimate.elements);
        const double elements = static_cast<double>(r.mesh.n_triangles() + r.mesh.n_quads());
        EXPECT_NEAR(e.elements / elements, 1.0, 0.1) << static_cast<int>(kind);
        if (kind == ElementKind::triangles)
          {
            EXPECT_NEAR(e.triangles / elements, 1.0, 0.05);
          }
        EXPECT_EQ(e.peak_bytes, estimate_peak_bytes(e.triangles, options));
      }
  }

  TEST(Mesher, PeakMemoryEstimateGrowsWithTheTrianglesAndTheOrder)
  {
    MeshOptions tri, order2, quads;
    order2.estimate_order = 2;
    quads.quads.kind      = ElementKind::quads;
    // Whole runs measured by benchmarks/memory_peaks.py (README, "Memory"): at 4·10^6
    // triangles 435 MB (order 1) and 818 MB (order 2), at 10^6 coarse triangles of an
    // all-quad mesh 234 MB; the estimate is above each, by at most 1.5 times.
    EXPECT_GT(estimate_peak_bytes(4e6, tri), 435e6);
    EXPECT_LT(estimate_peak_bytes(4e6, tri), 1.5 * 435e6);
    EXPECT_GT(estimate_peak_bytes(4e6, order2), 818e6);
    EXPECT_LT(estimate_peak_bytes(4e6, order2), 1.5 * 818e6);
    EXPECT_GT(estimate_peak_bytes(1e6, quads), 234e6);
    EXPECT_LT(estimate_peak_bytes(1e6, quads), 1.5 * 234e6);
    EXPECT_GT(estimate_peak_bytes(2e6, tri), estimate_peak_bytes(1e6, tri));
    // With the analysis model file: 3.60 GB at 4·10^6 triangles, 515 MB at 2.5·10^5
    // coarse triangles of an all-quad mesh.
    MeshOptions analysis = tri, quad_analysis = quads;
    analysis.estimate_analysis = quad_analysis.estimate_analysis = true;
    EXPECT_GT(estimate_peak_bytes(4e6, analysis), 3.60e9);
    EXPECT_LT(estimate_peak_bytes(4e6, analysis), 1.5 * 3.60e9);
    EXPECT_GT(estimate_peak_bytes(2.5e5, quad_analysis), 515e6);
    EXPECT_LT(estimate_peak_bytes(2.5e5, quad_analysis), 1.5 * 515e6);
    // 180 x 180 at h = 0.011 asks for about 6·10^8 triangles: tens of gigabytes.
    EXPECT_GT(estimate_peak_bytes(6e8, tri), 5e10);
  }

  TEST(Mesher, MemoryBudgetRefusesBeforeTheInteriorNodes)
  {
    DomainBuilder b("unit square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    MeshOptions              options;
    std::vector<std::string> stages;
    options.progress = [&](const std::string &stage, double) { stages.push_back(stage); };
    // h = 0.0005 asks for about 9.2 million triangles, more than 10^8 bytes.
    options.max_memory_bytes = 100'000'000;
    const Mesher mesher(b.build(), options);
    try
      {
        mesher.generate(UniformSizeField(0.0005));
        ADD_FAILURE() << "no BudgetError";
      }
    catch (const BudgetError &e)
      {
        const std::string what = e.what();
        EXPECT_NE(what.find("about 92"), std::string::npos) << what;                  // 9.2 million triangles
        EXPECT_NE(what.find("memory budget of 95.4 MiB"), std::string::npos) << what; // 10^8 bytes
        EXPECT_NE(what.find("--max-memory"), std::string::npos) << what;
        EXPECT_NE(what.find("larger h"), std::string::npos) << what;
      }
    EXPECT_EQ(std::count(stages.begin(), stages.end(), "interior nodes"), 0);
    // Within the budget the same domain is meshed.
    const MeshResult r = mesh_and_check(mesher.domain(), UniformSizeField(0.02), options);
    EXPECT_GT(r.mesh.n_triangles(), 0u);
  }

  TEST(Mesher, AvailableMemoryIsKnownOnLinux)
  {
#ifdef __linux__
    const std::size_t available = available_memory_bytes();
    EXPECT_GT(available, std::size_t(1) << 26); // 64 MB at least on any machine running the tests
    EXPECT_LT(available, std::size_t(1) << 50);
#else
    GTEST_SKIP() << "available_memory_bytes reads /proc/meminfo (Linux)";
#endif
  }

  TEST(Mesher, ProgressReportsIncreasingFractionsWithinEachStage)
  {
    // About 10^5 triangles; mixed, so that the quads report too.
    DomainBuilder b("unit square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    for (const ElementKind kind : {ElementKind::triangles, ElementKind::mixed})
      {
        MeshOptions                                 options;
        std::vector<std::pair<std::string, double>> calls;
        options.quads.kind = kind;
        options.progress   = [&](const std::string &stage, double f) { calls.emplace_back(stage, f); };
        const Mesher     mesher(b.build(), options);
        const MeshResult r = mesher.generate(UniformSizeField(0.0048));
        test::expect_valid(r.mesh, mesher.domain());
        ASSERT_GT(r.mesh.n_triangles() + r.mesh.n_quads(), 45'000u);
        ASSERT_FALSE(calls.empty());
        EXPECT_EQ(calls.back(), std::make_pair(std::string("done"), 1.0));
        // Each run of calls of one stage starts at 0 and increases within [0, 1).
        std::map<std::string, int> intermediate;
        for (std::size_t i = 0; i + 1 < calls.size(); ++i)
          {
            const auto &[stage, f] = calls[i];
            EXPECT_GE(f, 0.0) << stage;
            EXPECT_LT(f, 1.0) << stage;
            if (i == 0 || calls[i - 1].first != stage)
              EXPECT_EQ(f, 0.0) << stage;
            else
              {
                EXPECT_GE(f, calls[i - 1].second) << stage;
                intermediate[stage] += f > 0.0;
              }
          }
        // The long stages report on the way (about every 1 % of their items).
        std::vector<std::string> long_stages = {"interior nodes", "triangulation", "smoothing", "quality"};
        if (kind == ElementKind::mixed)
          long_stages.push_back("quads");
        for (const std::string &stage : long_stages)
          EXPECT_GE(intermediate[stage], kind == ElementKind::mixed && stage == "quads" ? 2 : 20) << stage;
      }
  }

  namespace
  {
    // A 40 × 20 rectangle whose top side steps up by `step` at x = 20: the step is an
    // input edge much shorter than h, between a 270° and a 90° corner.
    Domain stepped_rectangle(double step)
    {
      DomainBuilder b("stepped rectangle");
      b.add_loop({{0, 0}, {40, 0}, {40, 20}, {20, 20}, {20, 20 + step}, {0, 20 + step}}, LoopKind::region, 1);
      return b.build();
    }
  } // namespace

  // Regression: a short input edge (a third of h) between two right-angled corners got a
  // triangle of 26–29° whose apex the improvement rounds could only remove (the earcut
  // corpus's "building"). No input angle is below 90°, so nothing may be below 30°.
  // A step of 0.8 at h = 2.83 kept 21.3° after the repair until the boundary nodes were
  // graded towards the short edge (the top side's boundary edge next to the step was
  // 3.1 long, and no free node could serve both).
  TEST(Mesher, ShortInputEdgeBetweenRightAnglesGetsNoAngleBelowThirty)
  {
    for (const auto &[step, h] : {std::pair{1.0, 2.83}, std::pair{1.0, 3.0}, std::pair{0.8, 2.83}})
      {
        const MeshResult r = mesh_and_check(stepped_rectangle(step), UniformSizeField(h));
        EXPECT_GE(r.quality.min_angle_deg, 30.0) << "step " << step << ", h " << h;
        EXPECT_LE(r.quality.triangles.mean, 0.2) << "step " << step << ", h " << h;
      }
  }

  // The repair on its own: after a run without improvement rounds (which also skips the
  // repair) and without the grading towards short input edges, it leaves a valid mesh
  // with fewer triangles below the target, the same boundary, and two triangles more
  // per Steiner point.
  TEST(Mesher, AngleRepairLeavesAValidMeshWithFewerBadTriangles)
  {
    MeshOptions options;
    options.improvement_rounds     = 0;
    options.front.boundary_grading = false;
    const Mesher      mesher(stepped_rectangle(1.0), options);
    MeshResult        r      = mesher.generate(UniformSizeField(2.83));
    const std::size_t before = count_bad_triangles(r.mesh, 30.0), n_t = r.mesh.n_triangles();
    ASSERT_GT(before, 0u);
    const std::size_t       n_boundary = r.mesh.boundary_edges.size();
    const AngleRepairReport rep        = repair_small_angles(r.mesh, 30.0);
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_LT(count_bad_triangles(r.mesh, 30.0), before);
    EXPECT_GT(rep.n_repairs, 0u);
    EXPECT_EQ(rep.n_input_angles, 0u);
    EXPECT_EQ(r.mesh.n_triangles(), n_t + 2 * rep.n_steiner_points);
    EXPECT_EQ(r.mesh.boundary_edges.size(), n_boundary);
    EXPECT_NEAR(r.mesh.total_area(), r.domain_area, 1e-9 * r.domain_area);
  }

  namespace
  {
    // The triangle A = (0, 0), B = (0, 8), T as one domain, meshed by hand as two
    // triangles A B C and A C T with a boundary node C on B–T at fraction `u` from B:
    // the shape of a spike the boundary stage gave a node near its base.
    struct SpikeMesh
    {
      Domain domain;
      Mesh   mesh;
    };
    SpikeMesh spike_with_a_node(Point t, double u)
    {
      SpikeMesh     s;
      DomainBuilder b("spike");
      b.add_loop({{0, 0}, {0, 8}, t}, LoopKind::region, 1);
      s.domain = b.build();
      const Point a{0, 0}, bb{0, 8}, c = bb + u * (t - bb);
      Mesh       &m      = s.mesh;
      m.points           = {a, bb, t, c};
      m.vertex_flags     = {vertex_input | vertex_boundary, vertex_input | vertex_boundary,
                            vertex_input | vertex_boundary, vertex_boundary};
      m.triangles        = {0, 1, 3, 0, 3, 2};
      m.constrained_edge = {1, 1, 0, 0, 1, 1};
      m.triangle_region  = {1, 1};
      m.input_vertex     = {0, 1, 2};
      // The segment of each pair of input points, as the builder numbered them.
      const auto segment = [&](VertexId p, VertexId q) {
        for (SegmentId k = 0; k < s.domain.segments.size(); ++k)
          {
            const Segment &g = s.domain.segments[k];
            if ((g.a == p && g.b == q) || (g.a == q && g.b == p))
              return k;
          }
        return SegmentId(invalid_index);
      };
      m.boundary_edges = {{0, 1, segment(0, 1), 0},
                          {1, 3, segment(1, 2), 0},
                          {3, 2, segment(1, 2), 0},
                          {2, 0, segment(2, 0), 0}};
      for (BoundaryEdge &e : m.boundary_edges)
        e.marker = s.domain.segments[e.segment].marker;
      compute_neighbors(m);
      return s;
    }
  } // namespace

  // A boundary node the repair may move (split_boundary, the whole domain's mesh):
  // with C at a tenth of B–T, A's corner of A B C is 9°, and no free vertex can open
  // it; C slid along B–T gives both triangles 30°, and C stays on the segment. Without
  // split_boundary, nothing moves.
  TEST(Mesher, AngleRepairSlidesABoundaryNodeAlongItsSegment)
  {
    SpikeMesh s = spike_with_a_node({-12, 4}, 0.1);
    test::expect_valid(s.mesh, s.domain);
    ASSERT_EQ(count_bad_triangles(s.mesh, 30.0), 1u);
    Mesh kept = s.mesh;
    EXPECT_EQ(repair_small_angles(kept, 30.0, false).n_boundary_slides, 0u);
    EXPECT_EQ(kept.points[3], s.mesh.points[3]);
    const AngleRepairReport rep = repair_small_angles(s.mesh, 30.0, true);
    test::expect_valid(s.mesh, s.domain);
    EXPECT_GE(rep.n_boundary_slides, 1u);
    EXPECT_EQ(rep.n_boundary_removals, 0u);
    EXPECT_EQ(count_bad_triangles(s.mesh, 30.0), 0u);
    ASSERT_EQ(s.mesh.n_vertices(), 4u);
    const Point b{0, 8}, t{-12, 4}, c = s.mesh.points[3];
    EXPECT_NEAR(cross(t - b, c - b), 0.0, 1e-9 * dot(t - b, t - b)); // still on B–T
    EXPECT_GT(dot(c - b, t - b), 0.2 * dot(t - b, t - b));           // away from B
  }

  // A boundary node the repair removes: the spike's base angle at A is 59°, so an edge
  // from A to a node C on B–T leaves one of A's two corners below 30° wherever C is;
  // the edge C–B (or C–T) collapses, the spike becomes the single triangle A B T
  // (42.3°), the boundary edges B–C and C–T one, and the mesh is numbered anew.
  TEST(Mesher, AngleRepairRemovesABoundaryNodeNoPlaceOnItsSegmentSuits)
  {
    SpikeMesh s = spike_with_a_node({-10, 6}, 0.385);
    test::expect_valid(s.mesh, s.domain);
    ASSERT_EQ(count_bad_triangles(s.mesh, 30.0), 1u);
    const AngleRepairReport rep = repair_small_angles(s.mesh, 30.0, true);
    test::expect_valid(s.mesh, s.domain);
    EXPECT_EQ(rep.n_boundary_removals, 1u);
    EXPECT_EQ(count_bad_triangles(s.mesh, 30.0), 0u);
    EXPECT_EQ(s.mesh.n_triangles(), 1u);
    EXPECT_EQ(s.mesh.n_vertices(), 3u);
    EXPECT_EQ(s.mesh.boundary_edges.size(), 3u);
    EXPECT_EQ(s.mesh.input_vertex, (std::vector<VertexId>{0, 1, 2}));
    EXPECT_NEAR(s.mesh.total_area(), 0.5 * 8 * 10, 1e-12);
  }

  // An input angle below the target is the domain's: the repair leaves the triangle in
  // that corner alone and says so, and the corner keeps its angle.
  TEST(Mesher, InputAngleBelowThirtyIsLeftToTheInput)
  {
    // A triangle with a 20° corner at the origin.
    const double  a = 20.0 * M_PI / 180.0;
    DomainBuilder b("narrow corner");
    b.add_loop({{0, 0}, {10, 0}, {10 * std::cos(a), 10 * std::sin(a)}}, LoopKind::region, 1);
    const Mesher mesher(b.build());
    MeshResult   r = mesher.generate(UniformSizeField(0.5));
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_NEAR(r.quality.min_angle_deg, 20.0, 1e-6); // the corner's one triangle
    const std::size_t       n_bad = count_bad_triangles(r.mesh, 30.0);
    const AngleRepairReport rep   = repair_small_angles(r.mesh, 30.0);
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_EQ(rep.n_input_angles, n_bad);
    EXPECT_EQ(rep.n_attempts, 0u);
  }
} // namespace afd

namespace afd
{
  namespace
  {
    /// The unit square with its bottom side in `n` input pieces.
    Domain square_with_fine_side(int n)
    {
      std::vector<Point> pts;
      for (int i = 0; i <= n; ++i)
        pts.push_back({static_cast<double>(i) / n, 0.0});
      pts.push_back({1.0, 1.0});
      pts.push_back({0.0, 1.0});
      DomainBuilder b("fine side");
      b.add_loop(pts, LoopKind::region, 1);
      return b.build();
    }
  } // namespace

  // The graded field next to input pieces shorter than h: a piece that one step of at
  // most boundary_step times its length brings to 0.85 h holds the size at 0.85 h; a
  // finer one grades from its own length at boundary_growth; step 1 always grades.
  TEST(BoundaryGrading, StepsToTheUsersSizeOnlyWithinTheStep)
  {
    const UniformSizeField h(0.1);
    for (const int n : {20, 50}) // pieces of 0.5 h and 0.2 h
      {
        const Domain                  d  = square_with_fine_side(n);
        const BoundaryNodes           bn = place_boundary_nodes(d, h);
        const double                  l  = 1.0 / n;
        const BoundaryGradedSizeField stepped(h, bn, 0.3, 2.0), graded(h, bn, 0.3, 1.0);
        ASSERT_EQ(stepped.n_sources(), static_cast<std::size_t>(n));
        const Point near{0.5 + 0.5 * l, 0.01}, far{0.5, 0.9};
        EXPECT_NEAR(graded.h(near), l + 0.3 * 0.01, 1e-12) << n;
        EXPECT_NEAR(stepped.h(near), n == 20 ? 0.085 : l + 0.3 * 0.01, 1e-12) << n;
        EXPECT_DOUBLE_EQ(stepped.h(far), 0.1);
        EXPECT_DOUBLE_EQ(graded.h(far), 0.1);
        EXPECT_LE(stepped.h_min(), l);
      }
    const Domain        d  = square_with_fine_side(20);
    const BoundaryNodes bn = place_boundary_nodes(d, h);
    for (const double step : {0.5, 10.5, std::nan("")})
      test::expect_rejected([&] { BoundaryGradedSizeField(h, bn, 0.3, step); }, typeid(OptionError),
                            {"boundary_step"});
    test::expect_rejected([&] { BoundaryGradedSizeField(h, bn, -0.1, 2.0); }, typeid(OptionError),
                          {"boundary_growth"});
  }

  // The options are checked whatever the input (the graded field exists only where
  // input vertices are closer than h): a bad value is refused up front, by name.
  TEST(BoundaryGrading, BadStepOrGrowthIsRefusedByName)
  {
    for (const double step : {0.99, 11.0, std::nan("")})
      {
        MeshOptions o;
        o.front.boundary_step = step;
        test::expect_rejected([&] { Mesher(square_with_fine_side(1), o); }, typeid(OptionError),
                              {"front.boundary_step", "[1, 10]"});
      }
    for (const double growth : {-1.0, std::numeric_limits<double>::infinity()})
      {
        MeshOptions o;
        o.front.boundary_growth = growth;
        test::expect_rejected([&] { Mesher(square_with_fine_side(1), o); }, typeid(OptionError),
                              {"front.boundary_growth"});
      }
  }

  // The layered tunnel (input wall vertices 0.29 apart where the user's field asks for
  // 0.52–0.64): with the step, at least 95 % of the edges are within [0.7, 1.4] of the
  // user's h (issue: size conformity) for both front methods, without it well below,
  // all at ≥ 30°; the all-quad mesh does not step (its triangles are split afterwards)
  // and is unchanged.
  TEST(BoundaryGrading, TunnelKeepsTheUsersSizeWithTheStep)
  {
    std::unique_ptr<SizeField> size;
    const InputModel           model = test::read_example("tunnel_layers.json", size);
    for (const FrontMethod method : {FrontMethod::advancing_front, FrontMethod::frontal_delaunay})
      {
        double share[2];
        for (const double step : {2.0, 1.0})
          {
            MeshOptions o         = model.mesh_options;
            o.front.boundary_step = step;
            o.front.method        = method;
            const Mesher     mesher(model.domain, o);
            const MeshResult r = mesher.generate(*size);
            test::expect_valid(r.mesh, mesher.domain());
            EXPECT_GE(r.quality.min_angle_deg, 30.0) << front_method_name(method) << ", step " << step;
            share[step == 1.0] = measure_size_conformity(r.mesh, *size).share_in_range;
          }
        EXPECT_GE(share[0], 0.95) << front_method_name(method);
        EXPECT_LT(share[1], 0.92) << front_method_name(method);
      }
    Mesh quads[2];
    for (const double step : {2.0, 1.0})
      {
        MeshOptions o         = model.mesh_options;
        o.front.boundary_step = step;
        o.quads.kind          = ElementKind::quads;
        o.quads.region_kind.clear();
        const Mesher mesher(model.domain, o);
        quads[step == 1.0] = mesher.generate(*size).mesh;
        test::expect_valid(quads[step == 1.0], mesher.domain());
      }
    EXPECT_EQ(quads[0].points, quads[1].points);
    EXPECT_EQ(quads[0].n_quads(), quads[1].n_quads());
  }

  namespace
  {
    // A 40 × 10 plate with a hole whose top edge climbs at 4.8° towards the plate's
    // top: the gap between them narrows from 3 to 0.5, at h = 2.
    Domain hole_under_the_top()
    {
      DomainBuilder b("hole under the top");
      b.add_loop({{0, 0}, {40, 0}, {40, 10}, {0, 10}}, LoopKind::region, 1);
      b.add_loop({{5, 4}, {35, 4}, {35, 9.5}, {5, 7}}, LoopKind::hole, 0);
      return b.build();
    }

    // Six thin triangular holes that all touch at (2, 12), fanning out to y = 23: the
    // wedges between them are 3° to 5° at that point.
    Domain touching_fan()
    {
      DomainBuilder b("touching fan");
      b.add_loop({{0, 0}, {20, 0}, {20, 25}, {0, 25}}, LoopKind::region, 1);
      for (int i = 0; i < 6; ++i)
        b.add_loop({{2, 12}, {4.0 + 2 * i, 23}, {5.0 + 2 * i, 23}}, LoopKind::hole, 0);
      return b.build();
    }

    MeshResult mesh_with_gap_factor(const Domain &d, double h, double factor)
    {
      MeshOptions o;
      o.front.gap_factor = factor;
      const Mesher     mesher(d, o);
      const MeshResult r = mesher.generate(UniformSizeField(h));
      test::expect_valid(r.mesh, mesher.domain());
      return r;
    }
  } // namespace

  // A gap narrower than h between a hole and the outer boundary: the boundary nodes
  // there are placed as close as the gap is wide, and every triangle keeps 30°
  // (without the bound the triangles across the gap fall well below).
  TEST(NarrowGaps, TrianglesAcrossAGapKeepThirtyDegrees)
  {
    const Domain     d    = hole_under_the_top();
    const MeshResult with = mesh_with_gap_factor(d, 2.0, 1.0), without = mesh_with_gap_factor(d, 2.0, 0.0);
    EXPECT_GE(with.quality.min_angle_deg, 30.0);
    EXPECT_LT(without.quality.min_angle_deg, 29.0);
    // The plate's top, the hole's top edge and its right side (0.5 under the top).
    EXPECT_EQ(with.n_gap_segments, 3u);
    EXPECT_GT(with.n_gap_nodes, 10u);
    EXPECT_EQ(with.n_gap_nodes_refused, 0u);
    EXPECT_EQ(without.n_gap_segments, 0u);
    EXPECT_EQ(without.n_gap_nodes, 0u);
    EXPECT_GT(with.n_boundary_nodes, without.n_boundary_nodes);
  }

  // Holes that touch at one point: below 30° only the one triangle in each wedge at
  // that point, which has the input's angle; the wedges' sides have nodes at the
  // same distance from it, then as close as the wedge is wide.
  TEST(NarrowGaps, TouchingHolesKeepOnlyTheirOwnAngles)
  {
    const Domain d = touching_fan();
    for (const double factor : {1.0, 0.0})
      {
        MeshResult        r     = mesh_with_gap_factor(d, 0.8, factor);
        const std::size_t n_bad = count_bad_triangles(r.mesh, 30.0);
        std::size_t       n_at  = 0; // bad triangles with a corner at the touching point
        for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
          {
            int k = 0;
            if (smallest_angle(r.mesh, t, k) < 30.0 * M_PI / 180.0 &&
                r.mesh.points[r.mesh.triangles[3 * t + k]] == Point{2, 12})
              ++n_at;
          }
        const AngleRepairReport rep = repair_small_angles(r.mesh, 30.0);
        if (factor > 0.0)
          {
            EXPECT_EQ(n_bad, 5u); // the five wedges between the six holes
            EXPECT_EQ(n_at, n_bad);
            EXPECT_EQ(rep.n_input_angles, n_bad);
            EXPECT_EQ(rep.n_attempts, 0u);
          }
        else
          EXPECT_GT(n_bad, n_at + 20) << "the bound made no difference";
      }
  }

  // A thin hole's two long sides face each other across the hole, not the domain:
  // they are not refined, and the mesh is the one without the bound.
  TEST(NarrowGaps, AThinHoleDoesNotRefineItsOwnSides)
  {
    DomainBuilder b("thin hole");
    b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 1);
    b.add_loop({{2, 5}, {8, 5}, {8, 5.02}, {2, 5.03}}, LoopKind::hole, 0);
    const Domain     d    = b.build();
    const MeshResult with = mesh_with_gap_factor(d, 1.0, 1.0), without = mesh_with_gap_factor(d, 1.0, 0.0);
    EXPECT_EQ(with.n_gap_segments, 0u);
    EXPECT_EQ(with.mesh.points, without.mesh.points);
    EXPECT_EQ(with.mesh.triangles, without.mesh.triangles);
  }

  // Two constraints 10^-3 h apart along 8 h: the bound would add about 10^4 nodes to
  // the 50 placed without it, more than the budget allows: not applied, and said.
  TEST(NarrowGaps, TooManyNodesAreRefusedAndReported)
  {
    DomainBuilder b("close constraints");
    b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 1);
    b.add_polyline({{1, 5}, {9, 5}}, 0);
    b.add_polyline({{1, 5.001}, {9, 5.001}}, 0);
    const Domain     d    = b.build();
    const MeshResult with = mesh_with_gap_factor(d, 1.0, 1.0), without = mesh_with_gap_factor(d, 1.0, 0.0);
    EXPECT_EQ(with.n_gap_segments, 2u);
    EXPECT_EQ(with.n_gap_nodes, 0u);
    EXPECT_GT(with.n_gap_nodes_refused, 4u * without.n_boundary_nodes);
    EXPECT_EQ(with.mesh.points, without.mesh.points);
    // With no budget (FrontOptions::gap_budget = 0) the bound is applied: the nodes
    // come as close as the constraints, and the triangles between them keep 30°.
    MeshOptions o;
    o.front.gap_budget = 0.0;
    const Mesher     unbounded(d, o);
    const MeshResult all = unbounded.generate(UniformSizeField(1.0));
    test::expect_valid(all.mesh, unbounded.domain());
    EXPECT_EQ(all.n_gap_nodes_refused, 0u);
    EXPECT_GT(all.n_gap_nodes, 4u * without.n_boundary_nodes);
    EXPECT_GE(all.quality.min_angle_deg, 30.0);
    EXPECT_LT(without.quality.min_angle_deg, 30.0);
  }

  TEST(NarrowGaps, BadBudgetIsRefusedByName)
  {
    for (const double budget : {-1.0, std::nan(""), HUGE_VAL})
      {
        MeshOptions o;
        o.front.gap_budget = budget;
        test::expect_rejected([&] { Mesher(hole_under_the_top(), o); }, typeid(OptionError),
                              {"front.gap_budget", ">= 0"});
      }
  }

  TEST(NarrowGaps, BadFactorIsRefusedByName)
  {
    for (const double factor : {0.1, -1.0, 4.5, std::nan("")})
      {
        MeshOptions o;
        o.front.gap_factor = factor;
        test::expect_rejected([&] { Mesher(hole_under_the_top(), o); }, typeid(OptionError),
                              {"front.gap_factor", "[0.25, 4]"});
      }
  }
} // namespace afd
