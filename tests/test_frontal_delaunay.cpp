// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Stage 3 by frontal Delaunay insertion (FrontMethod::frontal_delaunay,
// pipeline/frontal_delaunay.cpp): valid meshes on every kind of domain, the core
// examples at most as distorted as Gmsh's Frontal-Delaunay at its best, the same mesh
// on every thread count, and bad settings refused.
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace afd
{
  namespace
  {
    MeshOptions frontal()
    {
      MeshOptions o;
      o.front.method = FrontMethod::frontal_delaunay;
      return o;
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

    struct ExampleCase
    {
      const char *file;
      double      gmsh_best_mean_ft; // benchmarks/quality_vs_gmsh.py, README's table
    };
  } // namespace

  class FrontalDelaunayExamples : public ::testing::TestWithParam<ExampleCase>
  {
  };

  // Mean f_T at most Gmsh's Frontal-Delaunay's best (Smoothing 10, the same size field)
  // on every core example, uniform lattices included, with the targets of the default
  // method: no angle below 30°, 95 % of the edges within [0.7, 1.4] h.
  TEST_P(FrontalDelaunayExamples, AtMostGmshsBestMeanShape)
  {
    const ExampleCase          c = GetParam();
    std::unique_ptr<SizeField> size;
    const InputModel           model   = test::read_example(c.file, size);
    MeshOptions                options = model.mesh_options;
    options.front.method               = FrontMethod::frontal_delaunay;
    const Mesher     mesher(model.domain, options);
    const MeshResult r = mesher.generate(*size);
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_NEAR(r.mesh.total_area(), mesher.domain().area_from_loops(), 1e-9 * r.domain_area);
    EXPECT_GE(r.quality.min_angle_deg, 30.0) << c.file;
    EXPECT_LE(r.quality.triangles.mean, c.gmsh_best_mean_ft) << c.file;
    EXPECT_GE(r.conformity.share_in_range, 0.95) << c.file;
    std::printf("%s: %zu triangles, mean f_T %.4f (Gmsh's best %.3f), angles %.1f..%.1f, in-range %.3f\n",
                c.file, r.mesh.n_triangles(), r.quality.triangles.mean, c.gmsh_best_mean_ft,
                r.quality.min_angle_deg, r.quality.max_angle_deg, r.conformity.share_in_range);
  }

  INSTANTIATE_TEST_SUITE_P(Core, FrontalDelaunayExamples,
                           ::testing::Values(ExampleCase{"plate_two_holes.json", 0.027},
                                             ExampleCase{"unit_square.json", 0.027},
                                             ExampleCase{"fig18_curved.json", 0.073},
                                             ExampleCase{"fig8_part.json", 0.154},
                                             ExampleCase{"tunnel_layers.json", 0.191}),
                           [](const ::testing::TestParamInfo<ExampleCase> &example) {
                             std::string n = example.param.file;
                             return n.substr(0, n.find('.'));
                           });

  // On a uniform field the new nodes make a lattice: nearly every triangle is within
  // a few degrees of equilateral, far more than with the advancing front.
  TEST(FrontalDelaunay, UniformFieldGivesALattice)
  {
    DomainBuilder b("plate");
    b.add_loop({{0, 0}, {4, 0}, {4, 3}, {0, 3}}, LoopKind::region, 1);
    b.add_loop(circle({2.0, 1.5}, 0.6, 48), LoopKind::hole, 0);
    const Domain           d = b.build();
    const UniformSizeField h(0.05);
    const auto             share_near_equilateral = [](const MeshResult &r) {
      std::size_t good = 0;
      for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
        {
          const Point *p[3] = {&r.mesh.points[r.mesh.triangles[3 * t]],
                               &r.mesh.points[r.mesh.triangles[3 * t + 1]],
                               &r.mesh.points[r.mesh.triangles[3 * t + 2]]};
          double       lo = 1e300, hi = 0.0;
          for (int k = 0; k < 3; ++k)
            {
              const double l = distance(*p[k], *p[(k + 1) % 3]);
              lo             = std::min(lo, l);
              hi             = std::max(hi, l);
            }
          good += hi < 1.05 * lo;
        }
      return double(good) / double(r.mesh.n_triangles());
    };
    const Mesher     ours(d, frontal()), paper_front(d);
    const MeshResult r = ours.generate(h), a = paper_front.generate(h);
    test::expect_valid(r.mesh, ours.domain());
    test::expect_valid(a.mesh, paper_front.domain());
    const double s_r = share_near_equilateral(r), s_a = share_near_equilateral(a);
    std::printf("edges within 5 %%: frontal Delaunay %.3f, advancing front %.3f; mean f_T %.4f / %.4f\n", s_r,
                s_a, r.quality.triangles.mean, a.quality.triangles.mean);
    EXPECT_GT(s_r, 0.8);
    EXPECT_GT(s_r, s_a + 0.1);
    EXPECT_LT(r.quality.triangles.mean, 0.7 * a.quality.triangles.mean);
  }

  // A graded field (scattered sizes from 0.02 to 0.2): the nodes follow it.
  TEST(FrontalDelaunay, GradedFieldIsFollowed)
  {
    DomainBuilder b("graded");
    b.add_loop({{0, 0}, {3, 0}, {3, 2}, {0, 2}}, LoopKind::region, 1);
    const Domain        d = b.build();
    DensityFieldOptions fo;
    fo.bounds = d.bounding_box();
    const DensitySizeField size({{{0.2, 0.2}, 0.02}, {{3, 2}, 0.2}, {{0, 2}, 0.1}, {{3, 0}, 0.08}}, fo);
    const Mesher           mesher(d, frontal());
    const MeshResult       r = mesher.generate(size);
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_GE(r.conformity.share_in_range, 0.95);
    EXPECT_GE(r.quality.min_angle_deg, 30.0);
    EXPECT_NEAR(r.conformity.median, 1.0, 0.05);
  }

  // Regions side by side, a hole, an open interior constraint and a curved closed
  // constraint: nodes stay in their region, constraints are kept (the checker), the
  // region areas are the loops' areas.
  TEST(FrontalDelaunay, RegionsHolesAndConstraints)
  {
    DomainBuilder b("layers");
    b.add_loop({{0, 0}, {4, 0}, {4, 1}, {0, 1}}, LoopKind::region, 1);
    b.add_loop({{0, 1}, {4, 1}, {4, 2.5}, {0, 2.5}}, LoopKind::region, 2);
    b.add_loop(circle({1.0, 1.6}, 0.3, 24), LoopKind::hole, 0);
    b.add_polyline({{2.2, 0.3}, {3.1, 0.7}, {3.6, 0.2}});
    const Point              c{2.8, 1.8};
    const Point              quarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    std::vector<CurvedPiece> pieces(4);
    for (int k = 0; k < 4; ++k)
      pieces[k].start = c + 0.4 * quarter[k];
    for (int k = 0; k < 4; ++k)
      pieces[k].curve = {Curve::arc(pieces[k].start, pieces[(k + 1) % 4].start, c, true)};
    b.add_curved_polyline(pieces, true);
    const Domain     d = b.build();
    const Mesher     mesher(d, frontal());
    const MeshResult r = mesher.generate(UniformSizeField(0.08));
    test::expect_valid(r.mesh, mesher.domain());
    double area1 = 0.0, area2 = 0.0;
    for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
      (r.mesh.triangle_region[t] == 1 ? area1 : area2) += r.mesh.triangle_area(t);
    EXPECT_NEAR(area1, 4.0, 1e-9);
    EXPECT_GT(area2, 0.0);
    EXPECT_NEAR(area1 + area2, mesher.domain().area_from_loops(), 1e-9);
    EXPECT_GE(r.quality.min_angle_deg, 30.0);
  }

  // Parts meshed on threads: the same mesh whatever the thread count.
  TEST(FrontalDelaunay, SameMeshOnEveryThreadCount)
  {
    DomainBuilder b("square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    const Domain d   = b.build();
    MeshOptions  o   = frontal();
    o.part_triangles = 20000;
    o.threads        = 1;
    const Mesher     one(d, o);
    const MeshResult r1 = one.generate(UniformSizeField(0.004));
    o.threads           = 2;
    const Mesher     two(d, o);
    const MeshResult r2 = two.generate(UniformSizeField(0.004));
    test::expect_valid(r1.mesh, one.domain());
    EXPECT_GT(r1.partition.parts, 1u);
    ASSERT_EQ(r1.mesh.points.size(), r2.mesh.points.size());
    EXPECT_EQ(r1.mesh.triangles, r2.mesh.triangles);
    for (std::size_t i = 0; i < r1.mesh.points.size(); ++i)
      ASSERT_EQ(r1.mesh.points[i], r2.mesh.points[i]) << i;
  }

  // A circle of 2000 input vertices at h = its radius, the size field as given: the
  // first node goes near the centre and every input vertex is its neighbour (a star of
  // 2000 triangles), then the fan is filled. Any star size is walked.
  TEST(FrontalDelaunay, NodeWithAStarOfThousandsOfTriangles)
  {
    DomainBuilder b("disc");
    b.add_loop(circle({0, 0}, 1.0, 2000), LoopKind::region, 1);
    MeshOptions o            = frontal();
    o.front.boundary_grading = false;
    o.improvement_rounds     = 0;
    const Mesher     mesher(b.build(), o);
    const MeshResult r = mesher.generate(UniformSizeField(1.0));
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_GE(r.mesh.n_triangles(), 1998u);
  }

  // A factor of 1e300 is "no limit": no overflow in the budget's conversion.
  TEST(FrontalDelaunay, HugeBudgetFactorIsNoLimit)
  {
    DomainBuilder b("square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    for (const FrontMethod method : {FrontMethod::frontal_delaunay, FrontMethod::advancing_front})
      {
        MeshOptions o         = frontal();
        o.front.method        = method;
        o.front.budget_factor = 1e300;
        const Mesher     mesher(b.build(), o);
        const MeshResult r = mesher.generate(UniformSizeField(0.1));
        test::expect_valid(r.mesh, mesher.domain());
      }
  }

  TEST(FrontalDelaunay, AcceptRatioAtOrBelowOneIsRefused)
  {
    DomainBuilder b("square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    MeshOptions o        = frontal();
    o.front.accept_ratio = 1.0;
    const Mesher mesher(b.build(), o);
    try
      {
        mesher.generate(UniformSizeField(0.1));
        FAIL() << "expected OptionError";
      }
    catch (const OptionError &e)
      {
        EXPECT_NE(std::string(e.what()).find("accept_ratio"), std::string::npos) << e.what();
      }
  }

  TEST(FrontalDelaunay, BudgetErrorNamesTheMethod)
  {
    DomainBuilder b("square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
    MeshOptions o         = frontal();
    o.front.budget_factor = 1e-9; // 10 000 triangles, far below the 10^5 nodes asked for
    const Mesher mesher(b.build(), o);
    try
      {
        mesher.generate(UniformSizeField(0.003));
        FAIL() << "expected BudgetError";
      }
    catch (const BudgetError &e)
      {
        EXPECT_NE(std::string(e.what()).find("frontal Delaunay"), std::string::npos) << e.what();
      }
  }

  // The input file's "front_method": a wrong name is an OptionError naming the key.
  TEST(FrontalDelaunay, JsonFrontMethodIsCheckedByName)
  {
    const std::string good = R"({"format": "afdmesh", "version": 1, "h": 0.1,
      "loops": [{"kind": "region", "region": 1, "points": [[0, 0], [1, 0], [1, 1], [0, 1]]}],
      "options": {"front_method": "frontal-delaunay"}})";
    EXPECT_EQ(read_json_string(good).mesh_options.front.method, FrontMethod::frontal_delaunay);
    std::string bad = good;
    bad.replace(bad.find("frontal-delaunay"), 16, "frontal_delauny");
    try
      {
        read_json_string(bad);
        FAIL() << "expected OptionError";
      }
    catch (const OptionError &e)
      {
        const std::string m = e.what();
        EXPECT_NE(m.find("front_method"), std::string::npos) << m;
        EXPECT_NE(m.find("frontal_delauny"), std::string::npos) << m;
      }
  }
} // namespace afd
