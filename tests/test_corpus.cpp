// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The external corpus (shared/corpus, inputs nobody on this project wrote): every valid
// input is meshed and passes the invariant checker; every invalid one is rejected with
// an InputError whose message names the offending item. Nothing may crash or hang.
#include <afd/core/errors.h>
#include <afd/domain/validate.h>
#include <afd/mesher.h>
#include <afd/pipeline/improvement.h>
#include <afd/pipeline/quality.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace afd
{
  namespace
  {
    struct CorpusCase
    {
      std::string folder, file;
    };

    std::vector<CorpusCase> all_cases()
    {
      std::vector<CorpusCase> cases;
      if (!test::corpus_available())
        return cases;
      for (const std::string &f : test::corpus_files("earcut", ".json"))
        cases.push_back({"earcut", f});
      for (const std::string &f : test::corpus_files("cdt", ".txt"))
        cases.push_back({"cdt", f});
      return cases;
    }

    std::string base_name(const std::string &path)
    {
      const auto slash = path.find_last_of('/');
      return slash == std::string::npos ? path : path.substr(slash + 1);
    }

    /// Inputs that are invalid by construction (self-intersecting boundaries, crossing
    /// constraints): they must be rejected, not meshed.
    const std::set<std::string> must_reject = {"crossing-edges.txt", "issue-148-crossing-edges.txt",
                                               "bad-hole.json"};
  } // namespace

  class Corpus : public ::testing::TestWithParam<CorpusCase>
  {
  };

  TEST_P(Corpus, MeshedAndValidOrRejectedWithAClearMessage)
  {
    const CorpusCase  c    = GetParam();
    const std::string name = base_name(c.file);
    const auto        t0   = std::chrono::steady_clock::now();
    Domain            domain;
    std::string       outcome;
    try
      {
        domain = c.folder == "earcut" ? test::load_earcut(c.file) : test::load_cdt_txt(c.file);
        const Mesher mesher(domain);
        // A size that resolves the domain: a fraction of its extent, but not much
        // finer than its input segments need.
        const double     h = mesher.domain().bounding_box().diagonal() / 40.0;
        const MeshResult r = mesher.generate(UniformSizeField(h));
        test::expect_valid(r.mesh, mesher.domain());
        EXPECT_GT(r.mesh.n_triangles(), 0u);
        EXPECT_FALSE(must_reject.count(name)) << name << " is invalid but was meshed";
        char buf[160];
        std::snprintf(buf, sizeof buf, "meshed: %zu triangles, min angle %.1f, mean f_T %.3f",
                      r.mesh.n_triangles(), r.quality.min_angle_deg, r.quality.triangles.mean);
        outcome = buf;
      }
    catch (const InputError &e)
      {
        outcome = std::string("rejected: ") + e.what();
        // The message must say where: a loop, segment, vertex, line or coordinates (or,
        // for faults of the whole input such as "no segments", at least the file).
        const Location &l = e.location();
        EXPECT_TRUE(l.loop >= 0 || l.segment >= 0 || l.vertex >= 0 || l.line >= 0 || l.where.has_value() ||
                    !l.file.empty())
            << name << ": the error does not say where: " << e.what();
      }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[corpus] %-8s %-55s %6.3fs %s\n", c.folder.c_str(), name.c_str(), seconds, outcome.c_str());
    EXPECT_LT(seconds, 30.0) << name << " took too long";
  }

  // Every input the default validation rejects is tried again with every repair on
  // (duplicates merged, zero-length segments dropped, segments split at points on them,
  // overlaps merged, crossing constraints split): then it is either meshed, with each
  // repair reported and a mesh that passes the invariant checker, or still rejected with
  // a located message (self-intersecting loops are never repaired).
  TEST_P(Corpus, RejectedInputsRetriedWithAllRepairs)
  {
    const CorpusCase  c    = GetParam();
    const std::string name = base_name(c.file);
    Domain            domain;
    try
      {
        domain = c.folder == "earcut" ? test::load_earcut(c.file) : test::load_cdt_txt(c.file);
        Domain              copy = domain;
        std::vector<Repair> none;
        validate_domain(copy, {}, none);
        return; // valid as given: the test above meshes it
      }
    catch (const InputError &)
      {
        if (domain.points.empty())
          return; // the loader rejected it: nothing to repair
      }
    MeshOptions options;
    options.merge_duplicates = options.drop_zero_length = options.split_on_segment = options.merge_overlaps =
        options.split_crossings                                                    = true;
    const auto  t0 = std::chrono::steady_clock::now();
    std::string outcome;
    try
      {
        const Mesher mesher(domain, options);
        EXPECT_FALSE(mesher.repairs().empty()) << name << ": rejected by default, accepted without a repair";
        const double     h = mesher.domain().bounding_box().diagonal() / 40.0;
        const MeshResult r = mesher.generate(UniformSizeField(h));
        test::expect_valid(r.mesh, mesher.domain());
        EXPECT_GT(r.mesh.n_triangles(), 0u);
        char buf[160];
        std::snprintf(buf, sizeof buf, "meshed after %zu repairs (first: %s): %zu triangles, min angle %.1f",
                      mesher.repairs().size(),
                      mesher.repairs().empty() ? "-" : mesher.repairs()[0].what.c_str(), r.mesh.n_triangles(),
                      r.quality.min_angle_deg);
        outcome = buf;
      }
    catch (const InputError &e)
      {
        outcome           = std::string("still rejected: ") + e.what();
        const Location &l = e.location();
        EXPECT_TRUE(l.loop >= 0 || l.segment >= 0 || l.vertex >= 0 || l.line >= 0 || l.where.has_value() ||
                    !l.file.empty())
            << name << ": the error does not say where: " << e.what();
      }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[corpus-repair] %-8s %-48s %6.3fs %s\n", c.folder.c_str(), name.c_str(), seconds,
                outcome.c_str());
    EXPECT_LT(seconds, 30.0) << name << " took too long";
  }

  // The frontal Delaunay placement (FrontMethod::frontal_delaunay) on every input the
  // default validation or the repairs accept: a valid mesh, in the same time bound.
  TEST_P(Corpus, FrontalDelaunayMeshesEveryAcceptedInput)
  {
    const CorpusCase  c    = GetParam();
    const std::string name = base_name(c.file);
    if (must_reject.count(name))
      return;
    Domain domain;
    try
      {
        domain = c.folder == "earcut" ? test::load_earcut(c.file) : test::load_cdt_txt(c.file);
      }
    catch (const InputError &)
      {
        return; // the loader rejected it (the tests above check how)
      }
    MeshOptions options;
    options.front.method = FrontMethod::frontal_delaunay;
    {
      Domain              copy = domain;
      std::vector<Repair> none;
      try
        {
          validate_domain(copy, {}, none);
        }
      catch (const InputError &)
        {
          options.merge_duplicates = options.drop_zero_length = options.split_on_segment =
              options.merge_overlaps = options.split_crossings = true;
        }
    }
    const auto  t0 = std::chrono::steady_clock::now();
    std::string outcome;
    try
      {
        const Mesher     mesher(domain, options);
        const double     h = mesher.domain().bounding_box().diagonal() / 40.0;
        const MeshResult r = mesher.generate(UniformSizeField(h));
        test::expect_valid(r.mesh, mesher.domain());
        EXPECT_GT(r.mesh.n_triangles(), 0u);
        char buf[160];
        std::snprintf(buf, sizeof buf, "meshed: %zu triangles, min angle %.1f, mean f_T %.3f",
                      r.mesh.n_triangles(), r.quality.min_angle_deg, r.quality.triangles.mean);
        outcome = buf;
      }
    catch (const InputError &e)
      {
        outcome = std::string("rejected: ") + e.what(); // as by the default method (above)
      }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[corpus-frontal] %-8s %-47s %6.3fs %s\n", c.folder.c_str(), name.c_str(), seconds,
                outcome.c_str());
    EXPECT_LT(seconds, 30.0) << name << " took too long";
  }

  INSTANTIATE_TEST_SUITE_P(External, Corpus, ::testing::ValuesIn(all_cases()),
                           [](const ::testing::TestParamInfo<CorpusCase> &param_info) {
                             std::string n = param_info.param.folder + "_" + base_name(param_info.param.file);
                             for (char &ch : n)
                               if (!std::isalnum(static_cast<unsigned char>(ch)))
                                 ch = '_';
                             return n;
                           });
  GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Corpus);

  // Minimum angle 30° wherever the input allows it (issue 18), on the corpus inputs that
  // fell below it: "building" (26.6°: a triangle on an input edge a third of h long)
  // and "eberly-3" (29.1°: a 121° input corner between two edges of 0.6 h filled by
  // one triangle); "issue45" (26.6°) and "touching-holes2" (28.9°) keep their small
  // angles, which are the input's (a hole's edge meets the outer corner at 26.6°; two
  // holes touch at 28.9°): every triangle left below 30° there lies in such a corner.
  TEST(CorpusAngles, BelowThirtyOnlyInTheInputsOwnCorners)
  {
    if (!test::corpus_available())
      GTEST_SKIP() << "no corpus";
    std::map<std::string, std::string> paths;
    for (const std::string &f : test::corpus_files("earcut", ".json"))
      paths[base_name(f)] = f;
    // Below 30° before the spacing bound of narrow gaps (FrontOptions::gap_factor): a
    // hole's edge 1 to 5 units under the outer boundary at 7° ("issue52", 3.0°), holes
    // and loops that touch ("touching-holes3": 271 triangles below 30°, 25 of them the
    // input's), a loop that touches itself ("self-touching", "self-tangent-*").
    const std::vector<std::string> at_least_30 = {"building.json", "eberly-3.json", "issue52.json",
                                                  "self-touching.json"};
    for (const std::string name :
         {"building.json", "eberly-3.json", "issue45.json", "touching-holes2.json", "issue52.json",
          "self-touching.json", "touching-holes.json", "touching-holes3.json", "touching-holes5.json",
          "hole-touching-outer.json", "issue34.json", "self-tangent-1.json", "self-tangent-4.json",
          "bad-diagonals.json", "eberly-6.json", "outside-ring.json"})
      {
        ASSERT_TRUE(paths.count(name)) << name;
        const Mesher mesher(test::load_earcut(paths[name]));
        const double h = mesher.domain().bounding_box().diagonal() / 40.0;
        MeshResult   r = mesher.generate(UniformSizeField(h));
        test::expect_valid(r.mesh, mesher.domain());
        const std::size_t n_bad = count_bad_triangles(r.mesh, 30.0);
        if (std::find(at_least_30.begin(), at_least_30.end(), name) != at_least_30.end())
          EXPECT_GE(r.quality.min_angle_deg, 30.0) << name;
        else
          {
            EXPECT_GT(n_bad, 0u) << name;
          }
        if (name == "issue45.json" || name == "touching-holes2.json")
          {
            EXPECT_GT(r.quality.min_angle_deg, 26.5) << name;
          }
        // What is left below 30° is in the input's corners: the repair finds nothing to try.
        const AngleRepairReport rep = repair_small_angles(r.mesh, 30.0);
        EXPECT_EQ(rep.n_input_angles, n_bad) << name;
        EXPECT_EQ(rep.n_attempts, 0u) << name;
      }
  }

  // The angle in degrees of the sector of the domain at input point q that contains
  // direction `dir`: between the two input segments at q (by their coordinates: touching
  // loops repeat a point) nearest to `dir` on either side; 360 if none meets q.
  double input_sector_deg(const Domain &d, Point q, Point dir)
  {
    std::vector<double> angles;
    for (const Segment &s : d.segments)
      for (const auto &[end, other] : {std::pair{s.a, s.b}, std::pair{s.b, s.a}})
        if (d.points[end] == q)
          {
            const Point e = d.points[other] - q;
            angles.push_back(std::atan2(e.y, e.x));
          }
    if (angles.empty())
      return 360.0;
    const double theta = std::atan2(dir.y, dir.x);
    double       ccw = 2 * M_PI, cw = 2 * M_PI; // from theta to the nearest segment each way
    for (const double a : angles)
      {
        const double up = std::fmod(a - theta + 4 * M_PI, 2 * M_PI);
        ccw             = std::min(ccw, up);
        cw              = std::min(cw, std::fmod(2 * M_PI - up, 2 * M_PI));
      }
    return (ccw + cw) * 180.0 / M_PI;
  }

  // Minimum angle 30° wherever the input allows it (issue 18), measured apart from the
  // repair's own classification: on every corpus input the mesher accepts, at
  // h = diagonal / 40, each triangle below 30° has its smallest angle at an input point,
  // in a sector between that point's input segments narrower than 30° (with 0.01° of
  // slack for round-off). Before the boundary nodes' slides and removals and the
  // repair's multi-point step, 8 triangles of "issue35", "touching-holes6" and
  // "water-huge3" were not (28.0°-29.4°, and one at 25.6°: corners of boundary nodes
  // only).
  TEST(CorpusAngles, EveryTriangleBelowThirtyIsInAnInputCornerBelowThirty)
  {
    if (!test::corpus_available())
      GTEST_SKIP() << "no corpus";
    std::size_t n_meshed = 0, n_bad_total = 0;
    for (const CorpusCase &c : all_cases())
      {
        const std::string name = base_name(c.file);
        if (must_reject.count(name))
          continue;
        std::unique_ptr<Mesher> made;
        MeshResult              r;
        try
          {
            made = std::make_unique<Mesher>(c.folder == "earcut" ? test::load_earcut(c.file)
                                                                 : test::load_cdt_txt(c.file));
            r    = made->generate(UniformSizeField(made->domain().bounding_box().diagonal() / 40.0));
          }
        catch (const InputError &)
          {
            continue; // rejected with a message: the parametrised test above checks that
          }
        const Mesher &mesher = *made;
        test::expect_valid(r.mesh, mesher.domain());
        ++n_meshed;
        // The random PSLG of 10^4 near-touching constraints: the narrow gaps' nodes
        // would be 16 times the others, over the budget (FrontOptions::gap_budget, 4),
        // refused and reported; with no budget it passes too (46 s, README).
        if (r.n_gap_nodes_refused > 0)
          {
            EXPECT_EQ(name, "debug2.txt") << "the narrow gaps' nodes refused";
            continue;
          }
        const Mesh &m = r.mesh;
        for (TriangleId t = 0; t < m.n_triangles(); ++t)
          {
            int          k = 0;
            const double a = smallest_angle(m, t, k) * 180.0 / M_PI;
            if (a >= 30.0)
              continue;
            ++n_bad_total;
            const Point p = m.vertex(t, k), q = m.vertex(t, (k + 1) % 3), o = m.vertex(t, (k + 2) % 3);
            const Point u = q - p, v = o - p;
            const Point bisector =
                (1.0 / std::sqrt(dot(u, u))) * u + (1.0 / std::sqrt(dot(v, v))) * v; // inside the corner
            const double sector = input_sector_deg(mesher.domain(), p, bisector);
            EXPECT_LT(sector, 30.01) << name << ": triangle " << t << " (" << a << "°) at (" << p.x << ", "
                                     << p.y << "), a sector of " << sector << "°";
          }
      }
    EXPECT_GE(n_meshed, 50u);
    EXPECT_GT(n_bad_total, 0u); // the corpus has input corners below 30°: the check ran
  }

  // A boundary node splitting a border edge (repair_small_angles with split_boundary,
  // which the mesher asks for on whole domains): on "eberly-6", where a corner of input
  // edges of unequal length is filled by one triangle, it leaves fewer triangles below
  // 30° than the repair without it, and the mesh (its boundary edges split too) passes
  // the invariant checker.
  TEST(CorpusAngles, ABoundaryNodeOpensACornerNoFreeVertexCan)
  {
    if (!test::corpus_available())
      GTEST_SKIP() << "no corpus";
    std::string path;
    for (const std::string &f : test::corpus_files("earcut", ".json"))
      if (base_name(f) == "eberly-6.json")
        path = f;
    ASSERT_FALSE(path.empty());
    MeshOptions o;
    o.improvement_rounds = 0; // no repair inside: the two repairs below start alike
    const Mesher     mesher(test::load_earcut(path), o);
    const MeshResult r = mesher.generate(UniformSizeField(mesher.domain().bounding_box().diagonal() / 40.0));
    Mesh             plain = r.mesh, split = r.mesh;
    const AngleRepairReport without = repair_small_angles(plain, 30.0, false),
                            with    = repair_small_angles(split, 30.0, true);
    EXPECT_EQ(without.n_boundary_splits, 0u);
    EXPECT_GE(with.n_boundary_splits, 1u);
    EXPECT_LT(count_bad_triangles(split, 30.0), count_bad_triangles(plain, 30.0));
    EXPECT_GT(split.n_vertices(), plain.n_vertices());
    EXPECT_GT(split.boundary_edges.size(), plain.boundary_edges.size());
    test::expect_valid(plain, mesher.domain());
    test::expect_valid(split, mesher.domain());
  }
} // namespace afd
