// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of stage 7 (io.h): the .poly, JSON and density readers (valid inputs, every
// malformed case with its exception type and line, random bytes) and the .msh, .vtu,
// .svg and report writers (read back and checked).

#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/pipeline/quality.h>

#include "support/test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <unistd.h>

namespace
{
  using namespace afd;
  namespace fs = std::filesystem;

  std::string temp_dir()
  {
    return test::temp_dir("afd_io_test_");
  }
  using test::read_file;
  using test::write_file;

  /// Runs f and expects exception E whose location is at `line` (unless −1), whose
  /// what() shows that line ("file:line") and contains every fragment.
  template <class E>
  void expect_error(const std::function<void()> &f, int line, std::initializer_list<std::string> fragments)
  {
    try
      {
        f();
        ADD_FAILURE() << "no exception; expected one containing '" << *fragments.begin() << "'";
      }
    catch (const E &e)
      {
        const std::string what = e.what();
        if (line >= 0)
          {
            EXPECT_EQ(e.location().line, line) << what;
            const std::string at = ":" + std::to_string(line);
            const std::size_t k  = what.find(at);
            EXPECT_TRUE(k != std::string::npos && k + at.size() < what.size() &&
                        (what[k + at.size()] == ':' || what[k + at.size()] == ','))
                << "message '" << what << "' does not show line " << line;
          }
        for (const std::string &frag : fragments)
          EXPECT_NE(what.find(frag), std::string::npos) << "message '" << what << "' lacks '" << frag << "'";
      }
    catch (const std::exception &e)
      {
        ADD_FAILURE() << "wrong exception type: " << e.what();
      }
  }

  // --- .poly ----------------------------------------------------------------------

  // A square with a square hole (0-based ids), markers on the outer segments, one
  // hole seed and two regional attributes.
  const char *poly_0_based = "# square with a hole\n"
                             "8 2 0 1\n"
                             "0 0 0 1\n"
                             "1 4 0 1\n"
                             "2 4 4 1\n"
                             "3 0 4 1\n"
                             "4 1 1 0\n"
                             "5 3 1 0\n"
                             "6 3 3 0\n"
                             "7 1 3 0\n"
                             "\n"
                             "8 1\n"
                             "0 0 1 5\n"
                             "1 1 2 6\n"
                             "2 2 3 7\n"
                             "3 3 0 8\n"
                             "4 4 5\n"
                             "5 5 6 0\n"
                             "6 6 7 0\n"
                             "7 7 4 0   # end of inner loop\n"
                             "1\n"
                             "0 2 2\n"
                             "1\n"
                             "0 0.5 0.5 3.4 0.1\n";

  TEST(ReadPoly, ZeroBasedWithHoleAndRegion)
  {
    const std::string dir = temp_dir();
    const InputModel  m   = read_poly(write_file(dir + "/a.poly", poly_0_based));
    const Domain     &d   = m.domain;
    ASSERT_EQ(d.points.size(), 8u);
    ASSERT_EQ(d.segments.size(), 8u);
    EXPECT_EQ(d.fill_rule, FillRule::exterior);
    EXPECT_EQ(d.points[2].x, 4.0);
    EXPECT_EQ(d.points[2].y, 4.0);
    EXPECT_EQ(d.segments[0].a, 0u);
    EXPECT_EQ(d.segments[0].b, 1u);
    EXPECT_EQ(d.segments[0].marker, 5);
    EXPECT_EQ(d.segments[3].marker, 8);
    EXPECT_EQ(d.segments[4].marker, 0); // marker column missing → 0, as Triangle reads it
    EXPECT_EQ(d.segment_index[6], 6);
    EXPECT_EQ(d.point_line[0], 3);
    ASSERT_EQ(d.hole_seeds.size(), 1u);
    EXPECT_EQ(d.hole_seeds[0].x, 2.0);
    ASSERT_EQ(d.region_seeds.size(), 1u);
    EXPECT_EQ(d.region_seeds[0].region_id, 3); // 3.4 rounds to 3
    EXPECT_EQ(d.source, dir + "/a.poly");
    EXPECT_FALSE(m.h.has_value());
  }

  TEST(ReadPoly, OneBasedIdsAndNoRegionSection)
  {
    const std::string dir = temp_dir();
    const InputModel  m   = read_poly(write_file(dir + "/b.poly", "3 2 1 0\n"
                                                                     "1 0 0 9.5\n"
                                                                     "2 1 0 9.5\n"
                                                                     "3 0 1 9.5\n"
                                                                     "3 0\n"
                                                                     "1 1 2\n"
                                                                     "2 2 3\n"
                                                                     "3 3 1\n"
                                                                     "0\n"));
    ASSERT_EQ(m.domain.points.size(), 3u);
    ASSERT_EQ(m.domain.segments.size(), 3u);
    // 1-based: segment "3 3 1" joins the third and the first vertex.
    EXPECT_EQ(m.domain.segments[2].a, 2u);
    EXPECT_EQ(m.domain.segments[2].b, 0u);
    EXPECT_EQ(m.domain.segment_index[2], 3);
    EXPECT_TRUE(m.domain.hole_seeds.empty());
    EXPECT_TRUE(m.domain.region_seeds.empty());
  }

  TEST(ReadPoly, VerticesFromNodeFile)
  {
    const std::string dir = temp_dir();
    write_file(dir + "/c.node", "# nodes\n4 2 0 0\n1 0 0\n2 2 0\n3 2 2\n4 0 2\n");
    const InputModel m =
        read_poly(write_file(dir + "/c.poly", "0 2 0 0\n4 1\n1 1 2 1\n2 2 3 1\n3 3 4 2\n4 4 1 2\n0\n"));
    ASSERT_EQ(m.domain.points.size(), 4u);
    EXPECT_EQ(m.domain.points[2].x, 2.0);
    EXPECT_EQ(m.domain.segments[3].marker, 2);
    EXPECT_EQ(m.domain.point_line[3], 6); // the line in the .node file
  }

  TEST(ReadPoly, MalformedInputsNameTheLine)
  {
    const std::string dir  = temp_dir();
    auto              poly = [&](const std::string &name, const std::string &text) {
      const std::string path = write_file(dir + "/" + name + ".poly", text);
      return [path]() { read_poly(path); };
    };
    const std::string square_segments = "4 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n0\n";
    const std::string square_vertices = "4 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n";

    // Truncated: the header promises 5 vertices, 4 follow and then the segment header.
    expect_error<ParseError>(poly("count", "5 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n"), 1,
                             {"count.poly", "5 vertices"});
    expect_error<ParseError>(poly("truncated", square_vertices + "4 0\n0 0 1\n1 1 2\n"), 6,
                             {"truncated.poly", "4 segments"});
    expect_error<ParseError>(poly("noholes", square_vertices + "4 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n"), 10,
                             {"noholes.poly", "hole header"});
    expect_error<ParseError>(poly("badcount", "four 2 0 0\n"), 1, {"badcount.poly", "'four'"});
    expect_error<ParseError>(poly("negcount", "-4 2 0 0\n"), 1, {"negcount.poly", "negative"});
    expect_error<ParseError>(poly("dim", "4 3 0 0\n"), 1, {"dim.poly", "dimension"});
    expect_error<ParseError>(poly("markers", "4 2 0 2\n"), 1, {"markers.poly", "0 or 1"});
    expect_error<ParseError>(poly("firstid", "4 2 0 0\n2 0 0\n3 1 0\n4 1 1\n5 0 1\n"), 2,
                             {"firstid.poly", "0 or 1"});
    expect_error<ParseError>(poly("gap", "4 2 0 0\n0 0 0\n1 1 0\n3 1 1\n4 0 1\n"), 4,
                             {"gap.poly", "consecutive"});
    expect_error<ParseError>(poly("notnum", "4 2 0 0\n0 0 0\n1 1 0\n2 1 y\n3 0 1\n"), 4,
                             {"notnum.poly", "'y'"});
    expect_error<ParseError>(poly("missing", "4 2 0 0\n0 0 0\n1 1\n2 1 1\n3 0 1\n"), 3,
                             {"missing.poly", "y coordinate"});
    expect_error<NonFiniteError>(poly("nan", "4 2 0 0\n0 0 0\n1 nan 0\n2 1 1\n3 0 1\n"), 3, {"nan.poly"});
    expect_error<NonFiniteError>(poly("inf", "4 2 0 0\n0 0 0\n1 1 -inf\n2 1 1\n3 0 1\n"), 3, {"inf.poly"});
    // Segment endpoint out of range: names the segment and its line.
    expect_error<ParseError>(poly("range", square_vertices + "4 0\n0 0 1\n1 1 2\n2 2 4\n3 3 0\n0\n"), 9,
                             {"range.poly", "segment 2", "vertex 4", "0 to 3"});
    expect_error<ParseError>(poly("selfseg", square_vertices + "2 0\n0 0 1\n1 2 2\n0\n"), 8,
                             {"selfseg.poly", "segment 1"});
    expect_error<ParseError>(poly("segmark", square_vertices + "4 3\n"), 6, {"segmark.poly", "0 or 1"});
    expect_error<ParseError>(
        poly("hole", square_vertices + square_segments.substr(0, square_segments.size() - 2) + "1\n0 0.5\n"),
        12, {"hole.poly", "y coordinate"});
    expect_error<ParseError>(poly("region", square_vertices + square_segments + "1\n0 0.5 0.5\n"), 13,
                             {"region.poly", "regional attribute"});
    expect_error<ParseError>(poly("zeroarea", square_vertices + square_segments + "1\n0 0.5 0.5 1 0\n"), 13,
                             {"zeroarea.poly", "maximum area is 0"});
    expect_error<ParseError>(poly("badarea", square_vertices + square_segments + "1\n0 0.5 0.5 1 tiny\n"), 13,
                             {"badarea.poly", "maximum area", "'tiny'"});
    expect_error<NonFiniteError>(poly("infarea", square_vertices + square_segments + "1\n0 0.5 0.5 1 inf\n"),
                                 13, {"infarea.poly", "maximum area"});
    expect_error<ParseError>(poly("trailing", square_vertices + square_segments + "0\nextra stuff\n"), 13,
                             {"trailing.poly", "unexpected"});
    expect_error<ParseError>(poly("empty", "# nothing\n"), -1, {"empty.poly"});
    expect_error<ParseError>(poly("nonode", "0 2 0 0\n"), -1, {"nonode.node", "cannot open"});
    expect_error<ParseError>([&] { read_poly(dir + "/does-not-exist.poly"); }, -1,
                             {"does-not-exist.poly", "cannot open"});
  }

  // Random bytes and mutations of a valid file: an afd::Error or a model, never a crash
  // or another exception type.
  template <class Read> void fuzz(const std::string &valid, const std::string &ext, Read read)
  {
    const std::string dir = temp_dir();
    std::mt19937      rng(12345);
    const std::string alphabet = "0123456789 .-+eE#\n\t,[]{}\":naifxyz\r\x01\xff";
    for (int round = 0; round < 300; ++round)
      {
        std::string text = valid;
        const int   n    = 1 + static_cast<int>(rng() % 6);
        for (int k = 0; k < n && !text.empty(); ++k)
          {
            const std::size_t at = rng() % text.size();
            switch (rng() % 3)
              {
              case 0:
                text[at] = alphabet[rng() % alphabet.size()];
                break;
              case 1:
                text.erase(at, 1 + rng() % 8);
                break;
              default:
                text.insert(at, 1, alphabet[rng() % alphabet.size()]);
              }
          }
        if (round % 10 == 0)
          {
            text.clear();
            for (int k = 0; k < 200; ++k)
              text += static_cast<char>(rng() % 256);
          }
        const std::string path = write_file(dir + "/f" + std::to_string(round) + ext, text);
        try
          {
            read(path);
          }
        catch (const afd::Error &)
          {
          }
        catch (const std::exception &e)
          {
            ADD_FAILURE() << "round " << round << ": not an afd::Error: " << e.what();
          }
      }
  }

  // Triangle's regional maximum areas were read and dropped without a word. Now each
  // bounds the edge length of its region (the equilateral triangle of that area), and
  // the region's triangles come out about that large: a unit square at h = 0.1 whose
  // inner square (0.25, 0.75)² has a maximum area of 1e-4 (h ≤ 0.0152), and a second
  // seed of the outer region with a negative area (no constraint).
  TEST(ReadPoly, RegionalMaximumAreasBoundTheTriangles)
  {
    const std::string dir  = temp_dir();
    const std::string text = "8 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n"
                             "4 0.25 0.25\n5 0.75 0.25\n6 0.75 0.75\n7 0.25 0.75\n"
                             "8 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n4 4 5\n5 5 6\n6 6 7\n7 7 4\n"
                             "0\n2\n0 0.5 0.5 2 1e-4\n1 0.1 0.1 1 -1\n";
    const InputModel  m    = read_poly(write_file(dir + "/area.poly", text));
    ASSERT_EQ(m.mesh_options.region_h_max.size(), 1u);
    EXPECT_NEAR(m.mesh_options.region_h_max.at(2), std::sqrt(1e-4 / equilateral_area_per_edge2), 1e-15);
    const Mesher     mesher(m.domain, m.mesh_options);
    const MeshResult r = mesher.generate(UniformSizeField(0.1));
    test::expect_valid(r.mesh, mesher.domain());
    double      inner_max = 0, inner_sum = 0, outer_far_min = 1;
    std::size_t n_inner = 0;
    for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
      {
        const double a = r.mesh.triangle_area(t);
        const Point  c = (1.0 / 3) * (r.mesh.vertex(t, 0) + r.mesh.vertex(t, 1) + r.mesh.vertex(t, 2));
        if (r.mesh.triangle_region[t] == 2)
          inner_max = std::max(inner_max, a), inner_sum += a, ++n_inner;
        else if (std::min({c.x, c.y, 1 - c.x, 1 - c.y}) < 0.05) // graded back to h = 0.1 there
          outer_far_min = std::min(outer_far_min, a);
      }
    const double inner_mean = inner_sum / double(n_inner);
    std::printf("region 2: %zu triangles, area mean %.3g, max %.3g (bound 1e-4); outer edge min %.3g\n",
                n_inner, inner_mean, inner_max, outer_far_min);
    EXPECT_NEAR(inner_sum, 0.25, 1e-12);
    EXPECT_GT(inner_mean, 0.8e-4);
    EXPECT_LT(inner_mean, 1.05e-4);
    EXPECT_LT(inner_max, 1.6e-4);
    EXPECT_GT(outer_far_min, 10e-4); // far from region 2, the triangles keep h ≈ 0.1 (4.3e-3)
    // A bound for a region that no part of the domain is: an error naming it.
    MeshOptions o     = m.mesh_options;
    o.region_h_max[7] = 0.01;
    try
      {
        Mesher(m.domain, o).generate(UniformSizeField(0.1));
        FAIL() << "a bound for a missing region was accepted";
      }
    catch (const InputError &e)
      {
        EXPECT_NE(std::string(e.what()).find("region 7 has a size bound"), std::string::npos) << e.what();
      }
    o.region_h_max.erase(7);
    o.region_h_max[2] = -1;
    EXPECT_THROW(Mesher(m.domain, o).generate(UniformSizeField(0.1)), OptionError);
  }

  TEST(ReadPoly, RandomBytesNeverCrash)
  {
    fuzz(poly_0_based, ".poly", [](const std::string &p) { read_poly(p); });
  }

  // --- JSON -----------------------------------------------------------------------

  // Two sub-domains sharing the edge x = 1, a hole, a crack, seeds, sizes and options.
  const char *json_full = R"({
  "format": "afdmesh", "version": 1,
  "loops": [
    { "kind": "region", "region": 1, "points": [[0,0],[1,0],[1,1],[0,1]], "markers": [1, 0, 3, 4] },
    { "region": 2, "points": [[1,0],[2,0],[2,1],[1,1],[1,0]], "markers": 2 },
    { "kind": "hole", "points": [[0.2,0.2],[0.4,0.2],[0.4,0.4],[0.2,0.4]] }
  ],
  "constraints": [ { "points": [[1.2,0.5],[1.5,0.5],[1.8,0.6]], "marker": 7 } ],
  "seeds": { "holes": [[0.3, 0.3]], "regions": [ { "point": [1.5, 0.2], "region": 2 } ] },
  "fill_rule": "loops",
  "h": 0.05,
  "density": [[0, 0, 0.01], [2, 1, 0.2, 0.5]],
  "size": { "n_nearest": 3, "weighted": true, "h_min": 0.005, "h_max": 0.5, "gradation": 0.3 },
  "options": { "smoothing_iterations": 4, "flips": false, "spacing": 0.6, "max_elements": 100000,
               "merge_duplicates": true }
})";

  TEST(ReadJson, EveryFeature)
  {
    const InputModel m = read_json_string(json_full, "full.json");
    const Domain    &d = m.domain;
    // The shared edge (1,0)-(1,1) and its points are stored once.
    EXPECT_EQ(d.points.size(), 4u + 2u + 4u + 3u);
    EXPECT_EQ(d.segments.size(), 4u + 3u + 4u + 2u);
    ASSERT_EQ(d.loops.size(), 3u);
    EXPECT_EQ(d.loops[0].region_id, 1);
    EXPECT_EQ(d.loops[1].region_id, 2);
    EXPECT_EQ(d.loops[1].vertices.size(), 4u); // the repeated closing point is dropped
    EXPECT_EQ(d.loops[2].kind, LoopKind::hole);
    EXPECT_EQ(d.segments[0].marker, 1);
    EXPECT_EQ(d.segments[2].marker, 3);
    // The shared segment: marker 0 from loop 0, then 2 from loop 1 (a non-zero marker wins).
    EXPECT_EQ(d.segments[1].marker, 2);
    int n_seven = 0;
    for (std::size_t s = 0; s < d.segments.size(); ++s)
      if (d.segments[s].marker == 7)
        {
          ++n_seven;
          EXPECT_EQ(d.segment_loop[s], -1);
        }
    EXPECT_EQ(n_seven, 2);
    ASSERT_EQ(d.hole_seeds.size(), 1u);
    ASSERT_EQ(d.region_seeds.size(), 1u);
    EXPECT_EQ(d.region_seeds[0].region_id, 2);
    EXPECT_EQ(d.fill_rule, FillRule::loops);
    EXPECT_EQ(d.source, "full.json");
    EXPECT_EQ(d.point_line[0], 4); // the line of loops[0]
    ASSERT_TRUE(m.h.has_value());
    EXPECT_EQ(*m.h, 0.05);
    ASSERT_EQ(m.density.size(), 2u);
    EXPECT_EQ(m.density[1].h, 0.2);
    EXPECT_EQ(m.density[1].weight, 0.5);
    EXPECT_EQ(m.density[0].weight, 0.0);
    EXPECT_EQ(m.density_options.n_nearest, 3u);
    EXPECT_TRUE(m.density_options.weighted);
    EXPECT_EQ(m.density_options.h_min, 0.005);
    EXPECT_EQ(m.density_options.h_max, 0.5);
    EXPECT_EQ(m.density_options.gradation, 0.3);
    EXPECT_EQ(m.density_options.bounds.hi.x, 2.0);
    EXPECT_EQ(m.mesh_options.smoothing.max_iterations, 4u);
    EXPECT_FALSE(m.mesh_options.smoothing.flips);
    EXPECT_EQ(m.mesh_options.front.spacing, 0.6);
    EXPECT_EQ(m.mesh_options.max_elements, 100000u);
    EXPECT_TRUE(m.mesh_options.merge_duplicates);
  }

  TEST(ReadJson, DefaultsAndFillRules)
  {
    const InputModel m = read_json_string(R"({"loops": [{"points": [[0,0],[1,0],[0,1]]}]})");
    EXPECT_EQ(m.domain.loops[0].kind, LoopKind::region);
    EXPECT_EQ(m.domain.loops[0].region_id, 0);
    EXPECT_EQ(m.domain.segments[0].marker, 0);
    EXPECT_EQ(m.domain.fill_rule, FillRule::loops);
    EXPECT_FALSE(m.h.has_value());
    EXPECT_TRUE(m.density.empty());
    EXPECT_EQ(m.mesh_options.front.spacing, MeshOptions{}.front.spacing);
    for (const auto &[name, rule] : std::map<std::string, FillRule>{
             {"loops", FillRule::loops}, {"even_odd", FillRule::even_odd}, {"exterior", FillRule::exterior}})
      EXPECT_EQ(
          read_json_string(R"({"constraints": [{"points": [[0,0],[1,0]]}], "fill_rule": ")" + name + "\"}")
              .domain.fill_rule,
          rule);
    // Clockwise region loops are normalised and the repair is reported.
    const InputModel cw = read_json_string(R"({"loops": [{"points": [[0,0],[0,1],[1,0]]}]})");
    ASSERT_EQ(cw.repairs.size(), 1u);
    EXPECT_NE(cw.repairs[0].what.find("orientation"), std::string::npos);
  }

  TEST(ReadJson, MalformedInputsNameThePathAndLine)
  {
    auto read = [](const std::string &text) { return [text]() { read_json_string(text, "in.json"); }; };
    const std::string tri = R"("points": [[0,0],[1,0],[0,1]])";

    expect_error<ParseError>(read("{\n  \"loop\": []\n}"), 2,
                             {"in.json", "unknown key 'loop'", "did you mean 'loops'"});
    expect_error<ParseError>(read("{\"loops\": [\n {" + tri + ",\n  \"marker\": 3}]}"), 3,
                             {"in.json", "loops[0].marker", "did you mean 'markers'"});
    expect_error<ParseError>(read("{\"loops\": [{\"points\": \"square\"}]}"), -1,
                             {"loops[0].points", "expected an array"});
    expect_error<ParseError>(read("{\"loops\": [{\"points\": [\n[0,0],\n[1,0],\n[0,\"one\"]]}]}"), 4,
                             {"in.json", "loops[0].points[2][1]", "expected a number, got a string"});
    expect_error<ParseError>(read("{\"loops\": [{\"points\": [[0,0],[1,0],[0,1,2]]}]}"), -1,
                             {"loops[0].points[2]", "[x, y]"});
    expect_error<ParseError>(read("{\"loops\": {}}"), -1, {"loops", "expected an array"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + ", \"kind\": \"island\"}]}"), -1,
                             {"loops[0].kind", "hole"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + ", \"kind\": \"hole\", \"region\": 3}]}"), -1,
                             {"loops[0].region"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + ", \"region\": 1.5}]}"), -1,
                             {"loops[0].region", "integer"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + ", \"markers\": [1, 2]}]}"), -1,
                             {"loops[0].markers", "3", "got 2"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + ", \"markers\": \"x\"}]}"), -1,
                             {"loops[0].markers"});
    expect_error<ParseError>(read("{\"loops\": [{\"kind\": \"hole\"}]}"), -1, {"loops[0]", "\"points\""});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + "}], \"fill_rule\": \"nonzero\"}"), -1,
                             {"fill_rule", "even_odd"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + "}], \"version\": 2}"), -1, {"version 2"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + "}], \"format\": \"gmsh\"}"), -1, {"format"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + "}], \"size\": {\"n_nearest\": 0}}"), -1,
                             {"size.n_nearest"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + "}], \"options\": {\"flips\": 1}}"), -1,
                             {"options.flips", "true or false"});
    expect_error<ParseError>(
        read("{\"loops\": [{" + tri + "}], \"seeds\": {\"regions\": [{\"point\": [0,0]}]}}"), -1,
        {"seeds.regions[0]", "\"region\""});
    expect_error<ParseError>(read("{\"loops\": [], \"h\": 1}"), -1, {"no geometry"});
    expect_error<ParseError>(read("[1, 2]"), -1, {"top level", "object"});
    expect_error<ParseError>(read("{\"h\": 1,\n\"h\": 2, \"loops\": [{" + tri + "}]}"), 2,
                             {"in.json", "h", "twice"});
    expect_error<ParseError>(read("{\"constraints\": [{\"points\": [[0,0]]}]}"), -1,
                             {"constraints[0].points", "2 points"});
    // Syntax errors: the line and column of nlohmann's report.
    expect_error<ParseError>(read("{\n\"loops\": [\n  {\"points\": [[0,0] [1,0]]}\n]}"), 3,
                             {"in.json", "column"});
    expect_error<ParseError>(read("{\"loops\": ["), 1, {"in.json"});
    expect_error<ParseError>(read(""), -1, {"in.json"});

    // Fewer than 3 distinct points: the builder's UnclosedLoopError, with the loop and line.
    expect_error<UnclosedLoopError>(read("{\"loops\": [{" + tri + "},\n {\"points\": [[0,0],[1,0],[0,0]]}]}"),
                                    2, {"in.json", "loop 1", "3 distinct"});
    // NaN and infinity.
    expect_error<NonFiniteError>(read("{\"loops\": [{\"points\": [[0,0],\n[NaN,0],[0,1]]}]}"), 2,
                                 {"in.json", "NaN"});
    expect_error<NonFiniteError>(read("{\"loops\": [{" + tri + "}],\n\"h\": Infinity}"), 2, {"in.json"});
    expect_error<NonFiniteError>(read("{\"loops\": [{\"points\": [[0,0],[1,0],\n[0,1e400]]}]}"), 2,
                                 {"in.json", "1e400"});
    // Sizes.
    expect_error<SizeFieldError>(read("{\"loops\": [{" + tri + "}], \"h\": 0}"), -1, {"h", "positive"});
    expect_error<SizeFieldError>(read("{\"loops\": [{" + tri + "}], \"h\": -0.1}"), -1, {"h"});
    expect_error<SizeFieldError>(read("{\"loops\": [{" + tri + "}],\n \"density\": [[0,0,0.1],\n[1,1,-1]]}"),
                                 3, {"in.json", "density[1][2]"});
    expect_error<SizeFieldError>(read("{\"loops\": [{" + tri + "}], \"density\": [[0,0,0.1,-1]]}"), -1,
                                 {"density[0][3]"});
    expect_error<ParseError>(read("{\"loops\": [{" + tri + "}], \"density\": [[0,0]]}"), -1, {"density[0]"});
    expect_error<SizeFieldError>(read("{\"loops\": [{" + tri + "}], \"size\": {\"h_min\": 2, \"h_max\": 1}}"),
                                 -1, {"size.h_min"});
    expect_error<OptionError>(read("{\"loops\": [{" + tri + "}], \"options\": {\"spacing\": 0}}"), -1,
                              {"options.spacing"});
    // A UTF-8 byte order mark does not shift the lines.
    expect_error<ParseError>(read("\xEF\xBB\xBF{\"loops\": [{" + tri + "}],\n\"hh\": 1}"), 2,
                             {"unknown key 'hh'"});
    expect_error<ParseError>([] { read_json("/nonexistent/x.json"); }, -1,
                             {"/nonexistent/x.json", "cannot open"});
  }

  TEST(ReadJson, RandomBytesNeverCrash)
  {
    fuzz(json_full, ".json", [](const std::string &p) { read_json(p); });
    // Deep nesting is handled without recursion.
    EXPECT_THROW(read_json_string(std::string(100000, '[') + std::string(100000, ']')), ParseError);
  }

  // Every example in docs/input-format.md parses, and every key of the schema is known.
  TEST(ReadJson, DocumentationExamplesParse)
  {
    const std::string doc = read_file(std::string(AFD_SOURCE_DIR) + "/docs/input-format.md");
    ASSERT_FALSE(doc.empty());
    int         n_examples = 0;
    std::size_t at         = 0;
    while ((at = doc.find("```json\n", at)) != std::string::npos)
      {
        const std::size_t end  = doc.find("```", at + 8);
        const std::string text = doc.substr(at + 8, end - at - 8);
        at                     = end;
        ++n_examples;
        try
          {
            read_json_string(text, "example");
          }
        catch (const std::exception &e)
          {
            ADD_FAILURE() << "example " << n_examples << ": " << e.what() << "\n" << text;
          }
      }
    EXPECT_GE(n_examples, 6);

    const auto schema =
        nlohmann::json::parse(read_file(std::string(AFD_SOURCE_DIR) + "/docs/afdmesh-input.schema.json"));
    ASSERT_TRUE(schema.contains("properties"));
    for (const auto &item : schema["properties"].items())
      try
        {
          read_json_string("{\"" + item.key() + "\": null}");
        }
      catch (const ParseError &e)
        {
          EXPECT_EQ(std::string(e.what()).find("unknown key"), std::string::npos)
              << item.key() << ": " << e.what();
        }
  }

  // The documentation examples and the shipped inputs satisfy the JSON Schema, and
  // typical mistakes do not (skipped where python3-jsonschema is missing).
  TEST(ReadJson, SchemaAgreesWithTheExamples)
  {
    if (std::system("/usr/bin/python3 -c 'import jsonschema' > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "python3-jsonschema not installed";
    const std::string dir    = temp_dir();
    const std::string script = write_file(dir + "/check.py", R"(import glob, json, re, sys, jsonschema
src = sys.argv[1]
schema = json.load(open(src + "/docs/afdmesh-input.schema.json"))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
docs = re.findall(r"```json\n(.*?)```", open(src + "/docs/input-format.md").read(), re.S)
good = [json.loads(d) for d in docs] + [json.load(open(f)) for f in glob.glob(src + "/examples/inputs/*.json")]
bad = [{"loop": []}, {"loops": []}, {"loops": [{"points": [[0, 0], [1, 0]]}]},
       {"loops": [{"kind": "hole", "region": 1, "points": [[0, 0], [1, 0], [0, 1]]}]},
       {"loops": [{"points": [[0, 0], [1, 0], [0, 1]]}], "h": 0},
       {"loops": [{"points": [[0, 0], [1, 0], [0, 1]]}], "options": {"flip": True}}]
print(sum(v.is_valid(g) for g in good), len(good), sum(not v.is_valid(b) for b in bad), len(bad))
)");
    const std::string log    = dir + "/out.txt";
    ASSERT_EQ(
        std::system(("/usr/bin/python3 " + script + " " + AFD_SOURCE_DIR + " > " + log + " 2>&1").c_str()), 0)
        << read_file(log);
    std::istringstream in(read_file(log));
    int                n_good_valid = -1, n_good = -1, n_bad_invalid = -1, n_bad = -1;
    in >> n_good_valid >> n_good >> n_bad_invalid >> n_bad;
    EXPECT_GE(n_good, 6);
    EXPECT_EQ(n_good_valid, n_good) << read_file(log);
    EXPECT_EQ(n_bad_invalid, n_bad) << read_file(log);
  }

  // The example inputs shipped with the project are valid input files.
  TEST(ReadJson, ExampleInputsParse)
  {
    const fs::path dir = fs::path(AFD_SOURCE_DIR) / "examples" / "inputs";
    if (!fs::exists(dir))
      GTEST_SKIP() << "no examples/inputs";
    int n = 0;
    for (const auto &entry : fs::directory_iterator(dir))
      if (entry.path().extension() == ".json")
        {
          ++n;
          try
            {
              const InputModel m = read_json(entry.path().string());
              EXPECT_FALSE(m.domain.segments.empty()) << entry.path();
            }
          catch (const std::exception &e)
            {
              ADD_FAILURE() << e.what();
            }
        }
    EXPECT_GT(n, 0);
  }

  TEST(ReadInput, ByExtension)
  {
    const std::string dir = temp_dir();
    EXPECT_EQ(read_input(write_file(dir + "/a.poly", poly_0_based)).domain.points.size(), 8u);
    EXPECT_EQ(read_input(write_file(dir + "/a.JSON", json_full)).domain.loops.size(), 3u);
    expect_error<ParseError>([&] { read_input(write_file(dir + "/a.txt", "")); }, -1,
                             {"a.txt", ".poly", ".json"});
  }

  // --- density files ---------------------------------------------------------------

  TEST(ReadDensity, ValidAndMalformed)
  {
    const std::string dir = temp_dir();
    const auto        pts =
        read_density(write_file(dir + "/d.txt", "# x y h [w]\n\n0 0 0.1\n1.5, 2, 0.25, 3 # csv\n"));
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_EQ(pts[1].point.x, 1.5);
    EXPECT_EQ(pts[1].h, 0.25);
    EXPECT_EQ(pts[1].weight, 3.0);
    EXPECT_EQ(pts[0].weight, 0.0);

    auto file = [&](const std::string &name, const std::string &text) {
      const std::string path = write_file(dir + "/" + name, text);
      return [path]() { read_density(path); };
    };
    expect_error<ParseError>(file("cols.txt", "0 0 1\n# c\n1 1\n"), 3, {"cols.txt", "2 values"});
    expect_error<ParseError>(file("many.txt", "0 0 1 1 1\n"), 1, {"many.txt", "5 values"});
    expect_error<ParseError>(file("word.txt", "0 0 1\n1 zero 0.2\n"), 2, {"word.txt", "'zero'"});
    expect_error<NonFiniteError>(file("nan.txt", "0 0 1\n\n1 1 nan\n"), 3, {"nan.txt"});
    expect_error<SizeFieldError>(file("zero.txt", "0 0 0\n"), 1, {"zero.txt", "positive"});
    expect_error<SizeFieldError>(file("neg.txt", "0 0 1\n0 1 -2\n"), 2, {"neg.txt"});
    expect_error<SizeFieldError>(file("w.txt", "0 0 1 -1\n"), 1, {"w.txt", "weight"});
    expect_error<ParseError>(file("none.txt", "# only a comment\n"), -1, {"none.txt", "no point"});
    expect_error<ParseError>([&] { read_density(dir + "/missing.txt"); }, -1, {"missing.txt", "cannot open"});
    fuzz("0 0 0.1\n1 1 0.2 0.5\n", ".txt", [](const std::string &p) { read_density(p); });
  }

  // --- writers ----------------------------------------------------------------------

  // Two unit squares side by side (x in [0,1]: region 1, [1,2]: region 2), two
  // triangles each, markers 1 (bottom), 2 (right), 3 (top), 4 (left), and the
  // interface x = 1 with marker 0 (an interior edge).
  Mesh two_region_mesh(int left_region = 1, int right_region = 2)
  {
    Mesh m;
    m.points          = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}};
    m.triangles       = {0, 1, 4, 0, 4, 5, 1, 2, 3, 1, 3, 4};
    m.triangle_region = {left_region, left_region, right_region, right_region};
    m.vertex_flags.assign(6, vertex_boundary);
    m.boundary_edges = {{0, 1, 0, 1}, {1, 2, 0, 1}, {2, 3, 1, 2}, {3, 4, 2, 3},
                        {4, 5, 2, 3}, {5, 0, 3, 4}, {1, 4, 4, 0}};
    compute_neighbors(m);
    return m;
  }

  /// A small MSH 4.1 reader: physical names, entity → physical tag, nodes, and
  /// elements per (dimension, physical tag).
  struct Msh
  {
    std::map<std::pair<int, int>, std::string> names;    // (dim, tag) → name
    std::map<std::pair<int, int>, int>         physical; // (dim, entity) → physical tag
    std::map<std::size_t, Point>               nodes;
    std::map<std::pair<int, int>, std::vector<std::vector<std::size_t>>> elements; // (dim, physical)
    std::size_t                                                          n_elements_header = 0;
  };

  /// The body of a $PhysicalNames section: (dim, tag) → name without its quotes.
  void read_physical_names(std::istream &in, std::map<std::pair<int, int>, std::string> &names)
  {
    int n;
    in >> n;
    for (int i = 0; i < n; ++i)
      {
        int         dim, tag;
        std::string name;
        in >> dim >> tag >> name;
        names[{dim, tag}] = name.substr(1, name.size() - 2);
      }
  }

  Msh read_msh_for_test(const std::string &path)
  {
    std::ifstream in(path);
    Msh           msh;
    std::string   section;
    while (in >> section)
      {
        if (section == "$MeshFormat")
          {
            std::string version;
            int         type, size;
            in >> version >> type >> size;
            EXPECT_EQ(version, "4.1");
            EXPECT_EQ(type, 0);
          }
        else if (section == "$PhysicalNames")
          read_physical_names(in, msh.names);
        else if (section == "$Entities")
          {
            std::size_t n[4];
            in >> n[0] >> n[1] >> n[2] >> n[3];
            EXPECT_EQ(n[0], 0u);
            for (int dim = 1; dim <= 2; ++dim)
              for (std::size_t e = 0; e < n[dim]; ++e)
                {
                  int    tag, n_phys, phys, n_bound;
                  double box[6];
                  in >> tag;
                  for (double &b : box)
                    in >> b;
                  EXPECT_LE(box[0], box[3]);
                  in >> n_phys;
                  EXPECT_EQ(n_phys, 1);
                  in >> phys >> n_bound;
                  EXPECT_EQ(n_bound, 0);
                  msh.physical[{dim, tag}] = phys;
                }
          }
        else if (section == "$Nodes")
          {
            std::size_t blocks, n, lo, hi;
            in >> blocks >> n >> lo >> hi;
            for (std::size_t b = 0; b < blocks; ++b)
              {
                int         dim, tag, parametric;
                std::size_t count;
                in >> dim >> tag >> parametric >> count;
                std::vector<std::size_t> tags(count);
                for (auto &t : tags)
                  in >> t;
                for (auto t : tags)
                  {
                    double x, y, z;
                    in >> x >> y >> z;
                    msh.nodes[t] = {x, y};
                  }
              }
            EXPECT_EQ(msh.nodes.size(), n);
          }
        else if (section == "$Elements")
          {
            std::size_t blocks, n, lo, hi;
            in >> blocks >> n >> lo >> hi;
            msh.n_elements_header = n;
            for (std::size_t b = 0; b < blocks; ++b)
              {
                int         dim, tag, type;
                std::size_t count;
                in >> dim >> tag >> type >> count;
                EXPECT_EQ(type, dim == 2 ? 2 : 1);
                const int phys = msh.physical.at({dim, tag});
                for (std::size_t e = 0; e < count; ++e)
                  {
                    std::size_t              id;
                    std::vector<std::size_t> v(dim == 2 ? 3 : 2);
                    in >> id;
                    for (auto &x : v)
                      in >> x;
                    msh.elements[{dim, phys}].push_back(v);
                  }
              }
          }
      }
    return msh;
  }

  TEST(WriteMsh, RoundTripOfTwoRegionsWithMarkers)
  {
    const std::string dir  = temp_dir();
    const Mesh        mesh = two_region_mesh();
    write_msh(mesh, dir + "/m.msh");
    const Msh msh = read_msh_for_test(dir + "/m.msh");

    ASSERT_EQ(msh.nodes.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i)
      {
        EXPECT_EQ(msh.nodes.at(i + 1).x, mesh.points[i].x);
        EXPECT_EQ(msh.nodes.at(i + 1).y, mesh.points[i].y);
      }
    // Regions → physical tag = region id; markers → tag = marker.
    EXPECT_EQ(msh.names.at({2, 1}), "region_1");
    EXPECT_EQ(msh.names.at({2, 2}), "region_2");
    for (int marker = 1; marker <= 4; ++marker)
      EXPECT_EQ(msh.names.at({1, marker}), "boundary_" + std::to_string(marker));
    EXPECT_EQ(msh.names.size(), 6u); // the interior interface (marker 0) is not written
    ASSERT_EQ(msh.elements.at({2, 1}).size(), 2u);
    ASSERT_EQ(msh.elements.at({2, 2}).size(), 2u);
    EXPECT_EQ(msh.elements.at({1, 1}).size(), 2u);
    EXPECT_EQ(msh.elements.at({1, 2}).size(), 1u);
    EXPECT_EQ(msh.elements.at({1, 3}).size(), 2u);
    EXPECT_EQ(msh.elements.at({1, 4}).size(), 1u);
    EXPECT_EQ(msh.n_elements_header, 4u + 6u);
    // Connectivity (1-based, counter-clockwise as given).
    EXPECT_EQ(msh.elements.at({2, 2})[0], (std::vector<std::size_t>{2, 3, 4}));
    EXPECT_EQ(msh.elements.at({1, 2})[0], (std::vector<std::size_t>{3, 4}));

    // With interior edges, the interface appears as boundary_0 with an unused tag.
    write_msh(mesh, dir + "/i.msh", MshOptions{true});
    const Msh with_interior = read_msh_for_test(dir + "/i.msh");
    EXPECT_EQ(with_interior.names.at({1, 5}), "boundary_0");
    EXPECT_EQ(with_interior.elements.at({1, 5}).size(), 1u);
  }

  TEST(WriteMsh, RegionZeroGetsAnUnusedTag)
  {
    const std::string dir = temp_dir();
    write_msh(two_region_mesh(0, 1), dir + "/z.msh");
    const Msh msh = read_msh_for_test(dir + "/z.msh");
    EXPECT_EQ(msh.names.at({2, 1}), "region_1");
    EXPECT_EQ(msh.names.at({2, 2}), "region_0");
    EXPECT_EQ(msh.elements.at({2, 2}).size(), 2u);
  }

  // Gmsh itself loads the file (skipped where gmsh is not installed).
  TEST(WriteMsh, GmshLoadsIt)
  {
    if (std::system("command -v gmsh > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "gmsh not installed";
    const std::string dir = temp_dir();
    write_msh(two_region_mesh(), dir + "/g.msh");
    const std::string log  = dir + "/gmsh.log";
    const int         code = std::system(("gmsh -check " + dir + "/g.msh > " + log + " 2>&1").c_str());
    EXPECT_EQ(code, 0);
    const std::string out = read_file(log);
    EXPECT_EQ(out.find("Error"), std::string::npos) << out;
    EXPECT_NE(out.find("6 nodes"), std::string::npos) << out;
    EXPECT_NE(out.find("10 elements"), std::string::npos) << out;
  }

  // meshio (Python) reads the .msh and the .vtu with their tags and cell data
  // (skipped where it is not installed).
  TEST(WriteMsh, MeshioReadsMshAndVtu)
  {
    if (std::system("/usr/bin/python3 -c 'import meshio' > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "python3-meshio not installed";
    const std::string dir = temp_dir();
    write_msh(two_region_mesh(), dir + "/m.msh");
    write_vtu(two_region_mesh(), dir + "/m.vtu");
    const std::string script = write_file(dir + "/check.py", R"(import sys, meshio
m = meshio.read(sys.argv[1] + "/m.msh")
tri = sum(len(c.data) for c in m.cells if c.type == "triangle")
lines = sum(len(c.data) for c in m.cells if c.type == "line")
phys = sorted(int(t) for c, d in zip(m.cells, m.cell_data["gmsh:physical"]) if c.type == "triangle" for t in d)
v = meshio.read(sys.argv[1] + "/m.vtu")
print(len(m.points), tri, lines, phys, sorted(m.field_data), list(v.cell_data["region"][0]), len(v.cell_data["quality"][0]))
)");
    const std::string log    = dir + "/out.txt";
    ASSERT_EQ(std::system(("/usr/bin/python3 " + script + " " + dir + " > " + log + " 2>&1").c_str()), 0)
        << read_file(log);
    EXPECT_NE(read_file(log).find(
                  "6 4 6 [1, 1, 2, 2] ['boundary_1', 'boundary_2', 'boundary_3', 'boundary_4', 'region_1', "
                  "'region_2'] [1, 1, 2, 2] 4\n"),
              std::string::npos)
        << read_file(log);
  }

  TEST(WriteMsh, TheSameFilesOnEveryThreadCount)
  {
    // More nodes and cells than one chunk of the formatting (2^14), triangles and quads,
    // stage data: the .msh and .vtu files are the same bytes on 1, 2, 3 and all threads.
    DomainBuilder b("square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1, {1, 2, 3, 4});
    MeshOptions o;
    o.quads.kind = ElementKind::mixed;
    const Mesher mesher(b.build(), o);
    const Mesh   mesh = mesher.generate(UniformSizeField(0.006)).mesh;
    test::expect_valid(mesh, mesher.domain());
    ASSERT_GT(mesh.n_vertices(), 20000u);
    ASSERT_GT(mesh.n_quads(), 10000u);
    StageSet stage;
    stage.name = "left";
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      if (mesh.vertex(t, 0).x < 0.5)
        stage.elements.push_back(t);
    for (Index q = 0; q < mesh.n_quads(); ++q)
      if (mesh.points[mesh.quads[4 * q]].x < 0.5)
        stage.quads.push_back(q);
    const std::vector<StageSet>                             stages = {stage};
    const std::string                                       dir    = temp_dir();
    std::map<unsigned, std::pair<std::string, std::string>> files;
    for (const unsigned threads : {1u, 2u, 3u, 0u})
      {
        const std::string stem = dir + "/threads_" + std::to_string(threads);
        MshOptions        msh;
        msh.threads = threads;
        write_msh(mesh, AnalysisInput{}, stages, stem + ".msh", msh);
        VtuOptions vtu;
        vtu.threads = threads;
        write_vtu(mesh, stages, stem + ".vtu", vtu);
        files[threads] = {read_file(stem + ".msh"), read_file(stem + ".vtu")};
        std::remove((stem + ".msh").c_str());
        std::remove((stem + ".vtu").c_str());
      }
    ASSERT_GT(files[1].first.size(), 1000000u);
    for (const unsigned threads : {2u, 3u, 0u})
      {
        EXPECT_TRUE(files[threads].first == files[1].first) << threads << " threads: another .msh";
        EXPECT_TRUE(files[threads].second == files[1].second) << threads << " threads: another .vtu";
      }
    // And the same as the writers without options.
    const std::string stem = dir + "/threads_default";
    write_vtu(mesh, stages, stem + ".vtu");
    EXPECT_TRUE(read_file(stem + ".vtu") == files[1].second);
    std::remove((stem + ".vtu").c_str());
  }

  TEST(WriteVtu, CellsAndData)
  {
    const std::string dir  = temp_dir();
    const Mesh        mesh = two_region_mesh();
    write_vtu(mesh, dir + "/m.vtu");
    const std::string s = read_file(dir + "/m.vtu");
    EXPECT_EQ(s.rfind("<?xml", 0), 0u);
    EXPECT_NE(s.find("NumberOfPoints=\"6\" NumberOfCells=\"4\""), std::string::npos);
    EXPECT_NE(s.find("Name=\"connectivity\" format=\"ascii\">\n0 1 4\n0 4 5\n1 2 3\n1 3 4\n"),
              std::string::npos);
    EXPECT_NE(s.find("Name=\"region\" format=\"ascii\">\n1\n1\n2\n2\n"), std::string::npos);
    // f_T of the right isosceles triangle (90°, 45°, 45°): sqrt(30² + 15² + 15²) degrees.
    const double f = triangle_quality(mesh.points[0], mesh.points[1], mesh.points[4]);
    EXPECT_NEAR(f, std::sqrt(900.0 + 225.0 + 225.0) * std::acos(-1.0) / 180.0, 1e-12);
    EXPECT_NE(s.find("Name=\"quality\""), std::string::npos);
    EXPECT_NE(s.find("</VTKFile>"), std::string::npos);
  }

  /// Every element opened is closed: <a ...> ... </a> or <a .../>.
  bool balanced_xml(const std::string &s)
  {
    std::vector<std::string> stack;
    for (std::size_t i = s.find('<'); i != std::string::npos; i = s.find('<', i + 1))
      {
        const std::size_t end = s.find('>', i);
        if (end == std::string::npos)
          return false;
        const std::string tag = s.substr(i + 1, end - i - 1);
        if (tag.empty() || tag[0] == '?' || tag[0] == '!')
          continue;
        if (tag[0] == '/')
          {
            if (stack.empty() || stack.back() != tag.substr(1))
              return false;
            stack.pop_back();
          }
        else if (tag.back() != '/')
          stack.push_back(tag.substr(0, tag.find_first_of(" \n\t")));
      }
    return stack.empty();
  }

  // Regression: one <path> per colour held the whole mesh, and librsvg refuses
  // attribute values over 10 MB (a uniform mesh of ~150k triangles): the paths are cut.
  TEST(WriteSvg, LargeMeshPathsAreCutBelowTheParserLimit)
  {
    const std::string dir  = temp_dir();
    const Mesh        mesh = test::make_grid_mesh(300, 300);
    write_svg(mesh, dir + "/big.svg");
    const std::string s = read_file(dir + "/big.svg");
    EXPECT_TRUE(balanced_xml(s));
    std::size_t n_paths = 0, longest = 0, n_moves = 0;
    for (std::size_t at = s.find(" d=\""); at != std::string::npos; at = s.find(" d=\"", at + 1))
      {
        const std::size_t end = s.find('"', at + 4);
        ASSERT_NE(end, std::string::npos);
        longest = std::max(longest, end - at - 4);
        n_moves += static_cast<std::size_t>(std::count(s.begin() + static_cast<std::ptrdiff_t>(at),
                                                       s.begin() + static_cast<std::ptrdiff_t>(end), 'M'));
        ++n_paths;
      }
    EXPECT_GT(n_paths, 3u); // the fill and the edges did not fit one piece each
    EXPECT_LT(longest, std::size_t(1) << 21);
    EXPECT_GE(n_moves, mesh.n_triangles()); // every triangle's sub-path is still there
  }

  TEST(WriteSvg, WellFormedAndRenders)
  {
    const std::string dir  = temp_dir();
    const Mesh        mesh = two_region_mesh();
    SvgOptions        by_region;
    write_svg(mesh, dir + "/r.svg", by_region);
    SvgOptions by_quality;
    by_quality.colour   = SvgOptions::Colour::quality;
    by_quality.width_px = 600;
    write_svg(mesh, dir + "/q.svg", by_quality);
    for (const char *name : {"/r.svg", "/q.svg"})
      {
        const std::string s = read_file(dir + name);
        EXPECT_EQ(s.rfind("<svg", 0), 0u) << name;
        EXPECT_TRUE(balanced_xml(s)) << name;
        EXPECT_NE(s.find("marker 4"), std::string::npos) << name;
      }
    const std::string r = read_file(dir + "/r.svg");
    EXPECT_NE(r.find("width=\"1200\""), std::string::npos);
    EXPECT_NE(r.find("region 2: 2"), std::string::npos);
    // y points up: the top edge (y = 1) is drawn above the bottom edge (y = 0).
    EXPECT_NE(r.find("M20.00 20.00"), std::string::npos);  // (0, 1) → top-left corner
    EXPECT_NE(r.find("M20.00 505.00"), std::string::npos); // (0, 0) → 485 px below
    EXPECT_NE(read_file(dir + "/q.svg").find("width=\"600\""), std::string::npos);

    if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "rsvg-convert not installed";
    for (const char *name : {"r", "q"})
      {
        const std::string png = dir + "/" + name + ".png";
        EXPECT_EQ(std::system(("rsvg-convert -o " + png + " " + dir + "/" + name + ".svg").c_str()), 0);
        const std::string bytes = read_file(png);
        ASSERT_GT(bytes.size(), 100u);
        EXPECT_EQ(bytes.substr(1, 3), "PNG");
      }
  }

  TEST(WriteReport, CountsQualityTimes)
  {
    const std::string dir = temp_dir();
    MeshResult        r;
    r.mesh                      = two_region_mesh();
    r.n_boundary_nodes          = 6;
    r.n_interior_nodes          = 0;
    r.quality                   = measure_quality(r.mesh);
    r.times.total               = 0.5;
    r.times.triangulation       = 0.25;
    r.smoothing.iterations      = 3;
    r.smoothing.n_flips         = 2;
    r.conformity.share_in_range = 0.75;
    r.repairs                   = {{"loop 0: orientation reversed"}};
    write_report(r, dir + "/r.json");
    const auto j = nlohmann::json::parse(read_file(dir + "/r.json"));
    EXPECT_EQ(j["counts"]["vertices"], 6);
    EXPECT_EQ(j["counts"]["triangles"], 4);
    EXPECT_EQ(j["counts"]["boundary_edges"], 7);
    EXPECT_EQ(j["counts"]["regions"], 2);
    EXPECT_EQ(j["counts"]["triangles_per_region"]["2"], 2);
    EXPECT_EQ(j["counts"]["boundary_nodes"], 6);
    EXPECT_DOUBLE_EQ(j["triangles_per_second"].get<double>(), 8.0);
    EXPECT_DOUBLE_EQ(j["times_s"]["triangulation"].get<double>(), 0.25);
    EXPECT_EQ(j["smoothing"]["flips"], 2);
    EXPECT_EQ(j["repairs"][0], "loop 0: orientation reversed");
    EXPECT_DOUBLE_EQ(j["size_conformity"]["share_in_range"].get<double>(), 0.75);
    const auto  &mean  = j["quality"]["f_T"]["mean"];
    const double f     = mean["value"].get<double>();
    const double delta = equivalent_angle_deviation_deg(f, 3);
    char         range[64];
    std::snprintf(range, sizeof range, "60\xC2\xB0 \xC2\xB1 %.1f\xC2\xB0", delta);
    EXPECT_EQ(mean["angle_range"], range);
    EXPECT_EQ(j["quality"]["f_T_histogram"].size(), 11u);
    std::size_t total = 0;
    for (const auto &bin : j["quality"]["f_T_histogram"])
      total += bin["count"].get<std::size_t>();
    EXPECT_EQ(total, 4u);
  }

  TEST(WriteMesh, ByExtension)
  {
    const std::string dir  = temp_dir();
    const Mesh        mesh = two_region_mesh();
    write_mesh(mesh, dir + "/a.msh");
    write_mesh(mesh, dir + "/a.vtu");
    write_mesh(mesh, dir + "/a.SVG");
    EXPECT_EQ(read_file(dir + "/a.msh").rfind("$MeshFormat", 0), 0u);
    EXPECT_NE(read_file(dir + "/a.vtu").find("VTKFile"), std::string::npos);
    EXPECT_EQ(read_file(dir + "/a.SVG").rfind("<svg", 0), 0u);
    expect_error<OptionError>([&] { write_mesh(mesh, dir + "/a.obj"); }, -1,
                              {"a.obj", ".msh", ".vtu", ".svg"});
    expect_error<OptionError>([&] { write_mesh(mesh, dir + "/no/such/dir/a.msh"); }, -1, {"cannot open"});
  }

  // ----- the analysis model in .msh and .vtu (§7) ---------------------------------------

  /// A tunnel section: three materials, fixities and a strip load by marker, a point
  /// load and a point fixity, two excavation stages and a construction stage.
  struct AnalysisMesh
  {
    InputModel            input;
    Domain                domain;
    Mesh                  mesh;
    std::vector<StageSet> stages;
  };

  AnalysisMesh analysis_mesh(int order, ElementKind kind = ElementKind::triangles)
  {
    AnalysisMesh m;
    m.input = read_json_string(R"({
      "loops": [ { "region": 1, "points": [[-5, -6], [5, -6], [5, -4.5], [-5, -4.5]], "markers": [1, 2, 0, 2] },
                 { "region": 2, "points": [[-5, -4.5], [5, -4.5], [5, 0], [4, 0], [2, 0], [-5, 0]],
                   "markers": [0, 2, 3, 5, 3, 2] } ],
      "materials": [ { "region": 1, "name": "dense sand", "order": )" +
                               std::to_string(order) + R"( },
                     { "region": 2, "name": "clay", "order": )" +
                               std::to_string(order) + R"( } ],
      "boundary_conditions": [ { "marker": 1, "fix": "xy" }, { "marker": 2, "fix": "x" },
                               { "point": [0.1, -5.9], "fix": "y" } ],
      "loads": [ { "marker": 5, "traction": [0, -20] }, { "point": [-3, 0], "force": [0, -7] } ],
      "stages": [
        { "name": "top heading", "points": [[1, -3], [0, -2], [-1, -3]],
          "curves": [{ "type": "arc", "centre": [0, -3] }, { "type": "arc", "centre": [0, -3] }, null] },
        { "name": "bench", "points": [[-1, -3], [1, -3], [1, -4], [-1, -4]] },
        { "name": "embankment", "action": "construct", "points": [[2, -1], [4, -1], [4, 0], [2, 0]] } ] })");
    MeshOptions options;
    options.quads.kind = kind;
    Mesher mesher(m.input.domain, options);
    m.domain = mesher.domain();
    m.mesh   = mesher.generate(UniformSizeField(0.35)).mesh;
    make_higher_order(m.mesh, m.domain, m.input.analysis);
    m.stages = compute_stage_sets(m.mesh, m.input.analysis.stages);
    return m;
  }

  /// A .msh as elements with their type, nodes (0-based) and the physical tags of
  /// their entity; names by (dim, tag). Reads several physical tags per entity.
  struct MshGroups
  {
    struct Element
    {
      int                   dim = 0, type = 0;
      std::vector<VertexId> nodes;
      std::vector<int>      tags;
    };
    std::map<std::pair<int, int>, std::string> names;
    std::vector<Element>                       elements;
    std::size_t                                n_nodes = 0;

    /// The tag of a named group of dimension dim (-1 if absent).
    int tag(int dim, const std::string &name) const
    {
      for (const auto &[key, n] : names)
        if (key.first == dim && n == name)
          return key.second;
      return -1;
    }
  };

  MshGroups read_msh_groups(const std::string &path)
  {
    std::ifstream                                   in(path);
    MshGroups                                       msh;
    std::map<std::pair<int, int>, std::vector<int>> entity_tags;
    std::string                                     section;
    auto                                            node_count = [](int type) {
      switch (type)
        {
        case 15:
          return 1;
        case 1:
          return 2;
        case 8:
        case 2:
          return 3;
        case 3:
          return 4;
        case 9:
          return 6;
        case 16:
          return 8;
        default:
          ADD_FAILURE() << "element type " << type;
          return 0;
        }
    };
    while (in >> section)
      if (section == "$PhysicalNames")
        read_physical_names(in, msh.names);
      else if (section == "$Entities")
        {
          std::size_t n[4];
          in >> n[0] >> n[1] >> n[2] >> n[3];
          for (int dim = 0; dim <= 2; ++dim)
            for (std::size_t e = 0; e < n[dim]; ++e)
              {
                int    tag, n_phys, n_bound = 0;
                double box[6];
                in >> tag;
                for (int k = 0; k < (dim == 0 ? 3 : 6); ++k)
                  in >> box[k];
                in >> n_phys;
                std::vector<int> tags(n_phys);
                for (int &t : tags)
                  in >> t;
                if (dim > 0)
                  in >> n_bound;
                EXPECT_EQ(n_bound, 0);
                entity_tags[{dim, tag}] = tags;
              }
        }
      else if (section == "$Nodes")
        {
          std::size_t blocks, n, lo, hi;
          in >> blocks >> n >> lo >> hi;
          msh.n_nodes = n;
          for (std::size_t b = 0; b < blocks; ++b)
            {
              int         dim, tag, parametric;
              std::size_t count;
              in >> dim >> tag >> parametric >> count;
              std::string skip;
              for (std::size_t i = 0; i < 4 * count; ++i)
                in >> skip;
            }
        }
      else if (section == "$Elements")
        {
          std::size_t blocks, n, lo, hi;
          in >> blocks >> n >> lo >> hi;
          for (std::size_t b = 0; b < blocks; ++b)
            {
              int         dim, tag, type;
              std::size_t count;
              in >> dim >> tag >> type >> count;
              for (std::size_t e = 0; e < count; ++e)
                {
                  MshGroups::Element el;
                  el.dim  = dim;
                  el.type = type;
                  el.tags = entity_tags.at({dim, tag});
                  std::size_t id;
                  in >> id;
                  for (int k = 0; k < node_count(type); ++k)
                    {
                      std::size_t v;
                      in >> v;
                      el.nodes.push_back(static_cast<VertexId>(v - 1));
                    }
                  msh.elements.push_back(el);
                }
            }
          EXPECT_EQ(msh.elements.size(), n);
        }
    return msh;
  }

  /// The values of the .vtu DataArray `name` (in the file's text `vtu`).
  std::vector<long long> vtu_array(const std::string &vtu, const std::string &name)
  {
    const std::size_t at = vtu.find("Name=\"" + name + "\"");
    EXPECT_NE(at, std::string::npos) << name;
    if (at == std::string::npos)
      return {};
    std::istringstream in(
        vtu.substr(vtu.find('>', at) + 1, vtu.find("</DataArray>", at) - vtu.find('>', at) - 1));
    std::vector<long long> v;
    for (long long x; in >> x;)
      v.push_back(x);
    return v;
  }

  bool has_tag(const MshGroups::Element &e, int tag)
  {
    return std::find(e.tags.begin(), e.tags.end(), tag) != e.tags.end();
  }

  std::array<VertexId, 3> sorted_corners(const VertexId *v)
  {
    std::array<VertexId, 3> c{v[0], v[1], v[2]};
    std::sort(c.begin(), c.end());
    return c;
  }

  TEST(WriteMsh, MaterialsConditionsAndStagesAreNamedPhysicalGroups)
  {
    for (int order : {1, 2})
      {
        const AnalysisMesh m = analysis_mesh(order);
        test::expect_valid(m.mesh, m.domain);
        ASSERT_EQ(m.stages.size(), 3u);
        const std::string dir = temp_dir();
        write_msh(m.mesh, m.input.analysis, m.stages, dir + "/a.msh");
        const MshGroups msh = read_msh_groups(dir + "/a.msh");
        EXPECT_EQ(msh.n_nodes, m.mesh.n_vertices());

        // Materials: the region's tag first, named after the material.
        EXPECT_EQ(msh.names.at({2, 1}), "dense_sand");
        EXPECT_EQ(msh.names.at({2, 2}), "clay");
        // Stage sets: exactly the elements compute_stage_sets found.
        const char *stage_names[] = {"stage_0_top_heading", "stage_1_bench", "stage_2_embankment"};
        std::map<std::array<VertexId, 3>, TriangleId> triangle_of;
        for (TriangleId t = 0; t < m.mesh.n_triangles(); ++t)
          triangle_of[sorted_corners(&m.mesh.triangles[3 * t])] = t;
        std::vector<std::set<TriangleId>> in_stage(3);
        std::size_t                       n_tri = 0;
        for (const auto &e : msh.elements)
          {
            if (e.dim != 2)
              continue;
            ++n_tri;
            ASSERT_EQ(e.type, order == 2 ? 9 : 2);
            const TriangleId t = triangle_of.at(sorted_corners(e.nodes.data()));
            EXPECT_EQ(e.tags.front(), m.mesh.triangle_region[t]);
            for (int s = 0; s < 3; ++s)
              if (has_tag(e, msh.tag(2, stage_names[s])))
                in_stage[s].insert(t);
            for (int k = 0; k < 3 && order == 2; ++k)
              EXPECT_EQ(e.nodes[3 + k], m.mesh.triangle_midside[3 * t + k]);
          }
        EXPECT_EQ(n_tri, m.mesh.n_triangles());
        for (int s = 0; s < 3; ++s)
          {
            ASSERT_GE(msh.tag(2, stage_names[s]), 3) << stage_names[s]; // above the region tags
            EXPECT_EQ(in_stage[s],
                      std::set<TriangleId>(m.stages[s].elements.begin(), m.stages[s].elements.end()));
            EXPECT_GT(in_stage[s].size(), 5u);
          }

        // Boundary-condition groups on lines: the mesh-boundary edges of their marker.
        const std::map<std::string, int> line_marker = {{"fixity_0", 1}, {"fixity_1", 2}, {"load_0", 5}};
        for (const auto &[name, marker] : line_marker)
          {
            const int tag = msh.tag(1, name);
            ASSERT_GT(tag, 5) << name; // above the marker tags
            std::set<std::pair<VertexId, VertexId>> want, have;
            for (const BoundaryEdge &be : m.mesh.boundary_edges)
              if (be.marker == marker)
                want.insert({std::min(be.a, be.b), std::max(be.a, be.b)});
            for (const auto &e : msh.elements)
              if (e.dim == 1 && has_tag(e, tag))
                {
                  EXPECT_EQ(e.tags.front(), marker); // boundary id stays the marker
                  EXPECT_EQ(e.type, order == 2 ? 8 : 1);
                  have.insert({std::min(e.nodes[0], e.nodes[1]), std::max(e.nodes[0], e.nodes[1])});
                  if (order == 2)
                    {
                      const Point mid = 0.5 * (m.mesh.points[e.nodes[0]] + m.mesh.points[e.nodes[1]]);
                      EXPECT_EQ(distance(m.mesh.points[e.nodes[2]], mid), 0.0);
                    }
                }
            EXPECT_EQ(have, want) << name;
          }
        // Point groups: one point element on the node nearest the given point.
        for (const auto &[name, where] :
             {std::make_pair("fixity_2", Point{0.1, -5.9}), std::make_pair("load_1", Point{-3, 0})})
          {
            const int tag = msh.tag(0, name);
            ASSERT_GT(tag, 0) << name;
            std::size_t n = 0;
            for (const auto &e : msh.elements)
              if (e.dim == 0 && has_tag(e, tag))
                {
                  ++n;
                  const double d = distance(m.mesh.points[e.nodes[0]], where);
                  for (VertexId v : m.mesh.triangles)
                    EXPECT_LE(d, distance(m.mesh.points[v], where));
                }
            EXPECT_EQ(n, 1u) << name;
          }
      }
  }

  TEST(WriteVtu, StagesAndQuadraticCells)
  {
    const AnalysisMesh m   = analysis_mesh(2);
    const std::string  dir = temp_dir();
    write_vtu(m.mesh, m.stages, dir + "/a.vtu");
    const std::string s     = read_file(dir + "/a.vtu");
    auto              array = [&](const std::string &name) { return vtu_array(s, name); };
    const std::size_t n_t   = m.mesh.n_triangles();
    EXPECT_EQ(array("types"), std::vector<long long>(n_t, 22)); // VTK_QUADRATIC_TRIANGLE
    const auto conn = array("connectivity");
    ASSERT_EQ(conn.size(), 6 * n_t);
    for (std::size_t t = 0; t < n_t; ++t)
      for (int k = 0; k < 3; ++k)
        {
          EXPECT_EQ(conn[6 * t + k], m.mesh.triangles[3 * t + k]);
          EXPECT_EQ(conn[6 * t + 3 + k], m.mesh.triangle_midside[3 * t + k]);
        }
    EXPECT_EQ(array("offsets").back(), static_cast<long long>(6 * n_t));
    const auto removed = array("removed_by_stage"), added = array("added_by_stage");
    ASSERT_EQ(removed.size(), n_t);
    ASSERT_EQ(added.size(), n_t);
    std::vector<long long> want_removed(n_t, -1), want_added(n_t, -1);
    for (int st = 0; st < 2; ++st)
      for (TriangleId t : m.stages[st].elements)
        want_removed[t] = st;
    for (TriangleId t : m.stages[2].elements)
      want_added[t] = 2;
    EXPECT_EQ(removed, want_removed);
    EXPECT_EQ(added, want_added);
    EXPECT_EQ(array("region").size(), n_t);
  }

  // Mixed and all-quad meshes: the stage sets hold the quads inside each outline
  // (once only the triangles were there, so an all-quad model had empty stages), and
  // the .msh groups, the .vtu stage data and the analysis model carry them.
  TEST(WriteMsh, StageSetsGroupsAndStageDataCoverQuads)
  {
    const auto inside = test::in_small_tunnel_stage;
    for (const ElementKind kind : {ElementKind::mixed, ElementKind::quads})
      for (int order : {1, 2})
        {
          const AnalysisMesh m    = analysis_mesh(order, kind);
          const Mesh        &mesh = m.mesh;
          test::expect_valid(mesh, m.domain);
          const std::size_t n_t = mesh.n_triangles(), n_q = mesh.n_quads();
          ASSERT_GT(n_q, 100u);
          if (kind == ElementKind::quads)
            {
              ASSERT_EQ(n_t, 0u);
            }
          auto quad_area = [&](Index q) {
            const VertexId *v = &mesh.quads[4 * q];
            return 0.5 *
                   (cross(mesh.points[v[1]] - mesh.points[v[0]], mesh.points[v[2]] - mesh.points[v[0]]) +
                    cross(mesh.points[v[2]] - mesh.points[v[0]], mesh.points[v[3]] - mesh.points[v[0]]));
          };
          // Sets: every cell inside its outline and no other; the rectangles' areas exact.
          ASSERT_EQ(m.stages.size(), 3u);
          for (int s = 0; s < 3; ++s)
            {
              std::vector<std::uint8_t> in_t(n_t, 0), in_q(n_q, 0);
              double                    area = 0;
              for (TriangleId t : m.stages[s].elements)
                in_t[t] = 1, area += mesh.triangle_area(t);
              for (Index q : m.stages[s].quads)
                in_q[q] = 1, area += quad_area(q);
              EXPECT_GT(m.stages[s].quads.size(), 5u) << "stage " << s;
              for (TriangleId t = 0; t < n_t; ++t)
                EXPECT_EQ(in_t[t] != 0,
                          inside(s, (1.0 / 3) * (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2))));
              for (Index q = 0; q < n_q; ++q)
                {
                  Point c{0, 0};
                  for (int k = 0; k < 4; ++k)
                    c = c + 0.25 * mesh.points[mesh.quads[4 * q + k]];
                  EXPECT_EQ(in_q[q] != 0, inside(s, c)) << "stage " << s << " quad " << q;
                  for (int k = 0; k < 4 && in_q[q]; ++k)
                    EXPECT_TRUE(std::binary_search(m.stages[s].nodes.begin(), m.stages[s].nodes.end(),
                                                   order == 2 ? mesh.quad_midside[4 * q + k]
                                                              : mesh.quads[4 * q + k]));
                }
              // The half disk less what its chords cut off, exactly; the rectangles exact.
              double cut = 0.0;
              for (const BoundaryEdge &e : mesh.boundary_edges)
                {
                  const Segment &sg = m.domain.segments[e.segment];
                  const auto    &os = m.input.analysis.stages[s].segments;
                  if (sg.curve != invalid_index && std::find(os.begin(), os.end(), e.segment) != os.end())
                    cut += std::abs(
                        curve_piece_bulge(m.domain.curves[sg.curve],
                                          arc_length_on_segment(m.domain, e.segment, mesh.points[e.a]),
                                          arc_length_on_segment(m.domain, e.segment, mesh.points[e.b])));
                }
              EXPECT_NEAR(area + cut, s == 0 ? M_PI / 2 : 2.0, 1e-9) << "stage " << s;
            }

          // .msh: the quads of each set carry its stage group.
          const std::string dir = temp_dir();
          write_msh(mesh, m.input.analysis, m.stages, dir + "/a.msh");
          const MshGroups msh           = read_msh_groups(dir + "/a.msh");
          const char     *stage_names[] = {"stage_0_top_heading", "stage_1_bench", "stage_2_embankment"};
          std::map<std::array<VertexId, 4>, Index> quad_of;
          for (Index q = 0; q < n_q; ++q)
            {
              std::array<VertexId, 4> c;
              std::copy(&mesh.quads[4 * q], &mesh.quads[4 * q] + 4, c.begin());
              std::sort(c.begin(), c.end());
              quad_of[c] = q;
            }
          std::vector<std::set<Index>> in_stage(3);
          for (const auto &e : msh.elements)
            if (e.dim == 2 && (e.type == 3 || e.type == 16))
              {
                std::array<VertexId, 4> c;
                std::copy(e.nodes.begin(), e.nodes.begin() + 4, c.begin());
                std::sort(c.begin(), c.end());
                for (int s = 0; s < 3; ++s)
                  if (has_tag(e, msh.tag(2, stage_names[s])))
                    in_stage[s].insert(quad_of.at(c));
              }
          for (int s = 0; s < 3; ++s)
            EXPECT_EQ(in_stage[s], std::set<Index>(m.stages[s].quads.begin(), m.stages[s].quads.end()))
                << stage_names[s];

          // .vtu: removed_by_stage / added_by_stage over triangles, then quads.
          write_vtu(mesh, m.stages, dir + "/a.vtu");
          const std::string      vtu   = read_file(dir + "/a.vtu");
          auto                   array = [&](const std::string &name) { return vtu_array(vtu, name); };
          std::vector<long long> want_removed(n_t + n_q, -1), want_added(n_t + n_q, -1);
          for (int st = 0; st < 3; ++st)
            {
              std::vector<long long> &want = st < 2 ? want_removed : want_added;
              for (TriangleId t : m.stages[st].elements)
                want[t] = st;
              for (Index q : m.stages[st].quads)
                want[n_t + q] = st;
            }
          EXPECT_EQ(array("removed_by_stage"), want_removed);
          EXPECT_EQ(array("added_by_stage"), want_added);

          // The analysis model: elements numbered triangles then quads, in the sets too.
          const AnalysisModel model = interpolate_analysis(mesh, m.domain, m.input.analysis);
          write_analysis(mesh, m.domain, m.input.analysis, model, dir + "/a.json");
          const nlohmann::json doc = nlohmann::json::parse(read_file(dir + "/a.json"));
          ASSERT_EQ(doc["elements"].size(), n_t + n_q);
          for (int st = 0; st < 3; ++st)
            {
              const auto &cells = doc["stages"][st]["elements"];
              EXPECT_EQ(cells.size(), m.stages[st].elements.size() + m.stages[st].quads.size());
              for (const auto &c : cells)
                {
                  const std::size_t i = c.get<std::size_t>();
                  ASSERT_LT(i, n_t + n_q);
                  EXPECT_EQ(doc["elements"][i].value(st < 2 ? "removed_by_stage" : "added_by_stage", -1), st);
                }
            }
          std::cout << element_kind_name(kind) << " order " << order << ": " << n_t << " triangles, " << n_q
                    << " quads; stage quads " << m.stages[0].quads.size() << ", " << m.stages[1].quads.size()
                    << ", " << m.stages[2].quads.size() << "\n";
        }
  }

  // meshio reads the groups (cell sets by name) and the quadratic cells.
  TEST(WriteMsh, MeshioReadsTheAnalysisGroups)
  {
    if (std::system("/usr/bin/python3 -c 'import meshio' > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "python3-meshio not installed";
    const AnalysisMesh m   = analysis_mesh(2);
    const std::string  dir = temp_dir();
    write_msh(m.mesh, m.input.analysis, m.stages, dir + "/a.msh");
    write_vtu(m.mesh, m.stages, dir + "/a.vtu");
    const std::string script = write_file(dir + "/check.py", R"(import sys, meshio
m = meshio.read(sys.argv[1] + "/a.msh")
size = lambda name: sum(len(b) for b in m.cell_sets[name])
print("triangle6", sum(len(c.data) for c in m.cells if c.type == "triangle6"))
for name in ["stage_0_top_heading", "stage_1_bench", "stage_2_embankment", "fixity_0", "load_0", "load_1", "clay"]:
    print(name, size(name))
v = meshio.read(sys.argv[1] + "/a.vtu")
print("vtu", v.cells[0].type, sum(1 for x in v.cell_data["removed_by_stage"][0] if x >= 0))
)");
    const std::string log    = dir + "/out.txt";
    ASSERT_EQ(std::system(("/usr/bin/python3 " + script + " " + dir + " > " + log + " 2>&1").c_str()), 0)
        << read_file(log);
    const std::string out    = read_file(log);
    std::size_t       n_clay = 0, n_fix0 = 0, n_load0 = 0;
    for (TriangleId t = 0; t < m.mesh.n_triangles(); ++t)
      n_clay += m.mesh.triangle_region[t] == 2;
    for (const BoundaryEdge &e : m.mesh.boundary_edges)
      {
        n_fix0 += e.marker == 1;
        n_load0 += e.marker == 5;
      }
    auto line = [](const std::string &name, std::size_t n) { return name + " " + std::to_string(n) + "\n"; };
    EXPECT_NE(out.find(line("triangle6", m.mesh.n_triangles())), std::string::npos) << out;
    EXPECT_NE(out.find(line("stage_0_top_heading", m.stages[0].elements.size())), std::string::npos) << out;
    EXPECT_NE(out.find(line("stage_1_bench", m.stages[1].elements.size())), std::string::npos) << out;
    EXPECT_NE(out.find(line("stage_2_embankment", m.stages[2].elements.size())), std::string::npos) << out;
    EXPECT_NE(out.find(line("fixity_0", n_fix0)), std::string::npos) << out;
    EXPECT_NE(out.find(line("load_0", n_load0)), std::string::npos) << out;
    EXPECT_NE(out.find(line("load_1", 1)), std::string::npos) << out;
    EXPECT_NE(out.find(line("clay", n_clay)), std::string::npos) << out;
    EXPECT_NE(out.find("vtu triangle6 " +
                       std::to_string(m.stages[0].elements.size() + m.stages[1].elements.size())),
              std::string::npos)
        << out;
  }

  // deal.II 9.4 refuses entities with several physical tags: one_tag_per_entity keeps
  // one per entity (and the point groups, on entities of their own).
  TEST(WriteMsh, OneTagPerEntityForDealII)
  {
    const AnalysisMesh m   = analysis_mesh(1);
    const std::string  dir = temp_dir();
    MshOptions         o;
    o.one_tag_per_entity = true;
    write_msh(m.mesh, m.input.analysis, m.stages, dir + "/one.msh", o);
    const MshGroups msh = read_msh_groups(dir + "/one.msh");
    for (const auto &e : msh.elements)
      ASSERT_EQ(e.tags.size(), 1u);
    EXPECT_EQ(msh.tag(2, "stage_0_top_heading"), -1);
    EXPECT_EQ(msh.tag(1, "fixity_0"), -1);
    EXPECT_EQ(msh.names.at({2, 2}), "clay");
    EXPECT_GT(msh.tag(0, "fixity_2"), 0);
    EXPECT_GT(msh.tag(0, "load_1"), 0);
    std::size_t n_tri = 0;
    for (const auto &e : msh.elements)
      n_tri += e.dim == 2;
    EXPECT_EQ(n_tri, m.mesh.n_triangles());
  }
} // namespace
