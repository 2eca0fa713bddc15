// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// DXF input (mesher/src/io/read_dxf.cpp): drawings written by a real DXF library
// (python3-ezdxf; the tests that need it skip without it), meshed and checked; each
// entity type; bulges; layers to materials, markers and stages; bad input.
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/io/read_dxf.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>

#include "support/test_util.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

namespace
{
  using namespace afd;
  namespace fs = std::filesystem;

  std::string temp_dir()
  {
    return test::temp_dir("afd_dxf_test_");
  }
  using test::read_file;
  using test::write_file;

  bool have_ezdxf()
  {
    static const bool ok = std::system("/usr/bin/python3 -c 'import ezdxf' > /dev/null 2>&1") == 0;
    return ok;
  }

#define AFD_REQUIRE_EZDXF()                                                                                  \
  if (!have_ezdxf())                                                                                         \
  GTEST_SKIP() << "python3-ezdxf not installed"

  /// Writes dir/name.dxf with ezdxf (`body` is Python with `msp` the model space and
  /// `out` a file for extra results) and the side file dir/name.dxf.json; returns the
  /// drawing's path.
  std::string drawing(const std::string &dir, const std::string &name, const std::string &body,
                      const std::string &side)
  {
    const std::string path = dir + "/" + name + ".dxf";
    const std::string script =
        write_file(dir + "/" + name + ".py", "import sys, ezdxf, math\ndoc = ezdxf.new('R2010')\nmsp = "
                                             "doc.modelspace()\nout = open(sys.argv[2], 'w')\n" +
                                                 body + "\ndoc.saveas(sys.argv[1])\n");
    const std::string cmd = "/usr/bin/python3 " + script + " " + path + " " + dir + "/" + name + ".out > " +
                            dir + "/" + name + ".log 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(dir + "/" + name + ".log");
    if (!side.empty())
      write_file(path + ".json", side);
    return path;
  }

  /// The mesh of the model at edge length h, through the invariant checker.
  Mesh mesh_of(const InputModel &model, double h)
  {
    const Mesher mesher(model.domain, model.mesh_options);
    MeshResult   r = mesher.generate(UniformSizeField(h));
    test::expect_valid(r.mesh, mesher.domain());
    return r.mesh;
  }

  double region_area(const Mesh &mesh, int region)
  {
    double a = 0.0;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      if (mesh.triangle_region[t] == region)
        a += mesh.triangle_area(t);
    return a;
  }

  /// Runs f and expects exception E whose what() contains every fragment, at `line`
  /// of its file (unless −1).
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
          }
        for (const std::string &frag : fragments)
          EXPECT_NE(what.find(frag), std::string::npos) << "message '" << what << "' lacks '" << frag << "'";
      }
    catch (const std::exception &e)
      {
        ADD_FAILURE() << "wrong exception type: " << e.what();
      }
  }

  /// The 1-based line of the first line equal to `text` after line `after`.
  int line_with(const std::string &file_text, const std::string &text, int after = 0)
  {
    std::istringstream in(file_text);
    std::string        l;
    for (int n = 1; std::getline(in, l); ++n)
      {
        if (!l.empty() && l.back() == '\r')
          l.pop_back();
        if (n > after && l == text)
          return n;
      }
    return -1;
  }

  /// `text` with its line `line` (1-based) replaced.
  std::string replace_line(const std::string &text, int line, const std::string &with)
  {
    std::istringstream in(text);
    std::ostringstream out;
    std::string        l;
    for (int n = 1; std::getline(in, l); ++n)
      out << (n == line ? with : l) << '\n';
    return out.str();
  }

  const char *two_squares_side = R"({
  "layers": { "SOFT": { "kind": "region", "region": 1 }, "STIFF": { "kind": "region", "region": 2 } },
  "materials": [ { "region": 1, "name": "soft" }, { "region": 2, "name": "stiff" } ]
})";
} // namespace

// LINEs whose ends are off by 1e-9 (as CAD writes them) close one square, a closed
// LWPOLYLINE the other; the layers become the materials' regions.
TEST(ReadDxf, LinesAndPolylinesOnLayersBecomeMaterials)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir   = temp_dir();
  const std::string path  = drawing(dir, "squares", R"(
e = 1e-9
for a, b in [((0, 0), (1, e)), ((1, -e), (1, 1)), ((1 + e, 1), (0, 1)), ((0, 1 - e), (0, e))]:
    msp.add_line(a, b, dxfattribs={"layer": "SOFT"})
msp.add_lwpolyline([(1, 0), (2, 0), (2, 1), (1, 1)], close=True, dxfattribs={"layer": "STIFF"})
)",
                                    two_squares_side);
  const InputModel  model = read_input(path);
  ASSERT_EQ(model.domain.loops.size(), 2u);
  EXPECT_EQ(model.domain.points.size(), 6u); // the shared edge is one segment
  EXPECT_EQ(model.domain.segments.size(), 7u);
  ASSERT_EQ(model.analysis.materials.size(), 2u);
  EXPECT_EQ(model.analysis.materials[1].name, "stiff");
  EXPECT_EQ(model.domain.source, path);
  bool merged = false;
  for (const Repair &r : model.repairs)
    merged = merged || r.what.find("merged") != std::string::npos;
  EXPECT_TRUE(merged);
  const Mesh mesh = mesh_of(model, 0.1);
  EXPECT_NEAR(region_area(mesh, 1), 1.0, 1e-8);
  EXPECT_NEAR(region_area(mesh, 2), 1.0, 1e-8);
}

// Bulges are true arcs: a stadium as an LWPOLYLINE and as an old-style POLYLINE, each
// half circle a bulge of 1; every node on a curve is on its circle.
TEST(ReadDxf, BulgesBecomeArcs)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir   = temp_dir();
  const std::string path  = drawing(dir, "stadium", R"(
pts = [(0, 0, 0, 0, 0), (2, 0, 0, 0, 1), (2, 1, 0, 0, 0), (0, 1, 0, 0, 1)]
msp.add_lwpolyline(pts, format="xyseb", close=True, dxfattribs={"layer": "A"})
msp.add_polyline2d([(10 + p[0], p[1], p[4]) for p in pts], format="xyb", close=True, dxfattribs={"layer": "B"})
)",
                                    R"({ "layers": { "A": { "kind": "region", "region": 1 },
                                                     "B": { "kind": "region", "region": 2 } } })");
  const InputModel  model = read_input(path);
  ASSERT_EQ(model.domain.curves.size(), 8u); // each half circle in two arcs
  for (const Curve &c : model.domain.curves)
    {
      EXPECT_EQ(c.kind(), Curve::Kind::arc);
      EXPECT_NEAR(c.radius(), 0.5, 1e-12);
    }
  const double exact = 2.0 + M_PI * 0.25;
  EXPECT_NEAR(model.domain.curved_area_from_loops(), 2.0 * exact, 1e-9);
  const Mesh mesh = mesh_of(model, 0.05);
  for (int region : {1, 2})
    EXPECT_NEAR(region_area(mesh, region), exact, 2e-3);
  std::size_t n_on = 0;
  for (VertexId v = 0; v < mesh.n_vertices(); ++v)
    if (mesh.vertex_curve[v] != invalid_index)
      {
        const Curve &c = model.domain.curves[mesh.vertex_curve[v]];
        EXPECT_NEAR(distance(mesh.points[v], c.centre()), 0.5, 1e-9);
        ++n_on;
      }
  EXPECT_GT(n_on, 40u);
}

// CIRCLE as a hole, ARC + LINE as a half disk: true arcs; areas as the geometry says.
TEST(ReadDxf, ArcsAndCirclesWithAHole)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir   = temp_dir();
  const std::string path  = drawing(dir, "holes", R"(
msp.add_lwpolyline([(-2, -2), (2, -2), (2, 2), (-2, 2)], close=True, dxfattribs={"layer": "PLATE"})
msp.add_circle((0, 0), 1, dxfattribs={"layer": "HOLE"})
msp.add_arc((5, 0), 1, -90, 90, dxfattribs={"layer": "D"})
msp.add_line((5, 1), (5, -1), dxfattribs={"layer": "D"})
)",
                                    R"({ "layers": { "PLATE": { "kind": "region", "region": 1 },
                                                     "HOLE": { "kind": "hole" },
                                                     "D": { "kind": "region", "region": 2 } } })");
  const InputModel  model = read_input(path);
  EXPECT_EQ(model.domain.curves.size(), 6u); // 4 quarter circles, the half circle in two
  EXPECT_NEAR(model.domain.curved_area_from_loops(), 16.0 - M_PI + M_PI / 2, 1e-9);
  const Mesh mesh = mesh_of(model, 0.1);
  // Up to what the chords of the boundary edges cut off (h² / (8 r) per unit length).
  EXPECT_NEAR(region_area(mesh, 1), 16.0 - M_PI, 1e-2);
  EXPECT_NEAR(region_area(mesh, 2), M_PI / 2, 1e-2);
}

// SPLINEs with control points (a clamped cubic B-spline) and with fit points only: the
// area under the first agrees with ezdxf's own evaluation of the curve.
TEST(ReadDxf, SplinesFollowTheBSpline)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir        = temp_dir();
  const std::string path       = drawing(dir, "spline", R"(
from ezdxf.math import BSpline
ctrl = [(0, 0), (1, 1), (3, -0.5), (4, 0)]
msp.add_lwpolyline([(4, 0), (4, -1), (0, -1), (0, 0)], dxfattribs={"layer": "GROUND"})
msp.add_open_spline(ctrl, degree=3, dxfattribs={"layer": "GROUND"})
msp.add_lwpolyline([(10, 0), (10, -1), (14, -1), (14, 0)], dxfattribs={"layer": "FIT"})
msp.add_spline([(10, 0), (11, 0.5), (13, 0.3), (14, 0)], dxfattribs={"layer": "FIT"})
p = [(v.x, v.y) for v in BSpline(ctrl, order=4).approximate(20000)] + [(4, -1), (0, -1)]
area = 0.5 * sum(p[i][0] * p[(i + 1) % len(p)][1] - p[(i + 1) % len(p)][0] * p[i][1] for i in range(len(p)))
out.write(repr(abs(area)))
)",
                                         R"({ "layers": { "GROUND": { "kind": "region", "region": 1 },
                                                     "FIT": { "kind": "region", "region": 2 } } })");
  const double      ezdxf_area = std::stod(read_file(dir + "/spline.out"));
  const InputModel  model      = read_input(path);
  ASSERT_EQ(model.domain.curves.size(), 6u); // three pieces each
  for (const Curve &c : model.domain.curves)
    EXPECT_EQ(c.kind(), Curve::Kind::catmull_rom);
  const Mesh mesh = mesh_of(model, 0.05);
  EXPECT_NEAR(region_area(mesh, 1), ezdxf_area, 2e-3 * ezdxf_area);
  // The fit-point spline runs through its fit points.
  bool through = false;
  for (const Point &p : model.domain.points)
    through = through || distance(p, {11, 0.5}) < 1e-3;
  for (const Curve &c : model.domain.curves)
    through = through || c.distance_to({11, 0.5}) < 1e-9;
  EXPECT_TRUE(through);
  EXPECT_GT(region_area(mesh, 2), 4.0);
}

// Boundary layers mark the segments they run along; a marked stage outline keeps its
// marker (as a constraint); constraint layers make interior segments.
TEST(ReadDxf, MarkersConstraintsAndStages)
{
  AFD_REQUIRE_EZDXF();
  const std::string     dir   = temp_dir();
  const std::string     path  = drawing(dir, "staged", R"(
msp.add_lwpolyline([(-5, -6), (5, -6), (5, 0), (-5, 0)], close=True, dxfattribs={"layer": "GROUND"})
msp.add_line((-5, -6), (5, -6), dxfattribs={"layer": "BASE"})
msp.add_line((-5, 0), (-5, -6), dxfattribs={"layer": "SIDES"})
msp.add_line((5, -6), (5, 0), dxfattribs={"layer": "SIDES"})
msp.add_lwpolyline([(1, -3, 0, 0, 1), (-1, -3, 0, 0, 0)], format="xyseb", close=True, dxfattribs={"layer": "TOP"})
msp.add_lwpolyline([(-1, -3, 0, 0, 1), (1, -3, 0, 0, 0)], format="xyseb", close=True, dxfattribs={"layer": "BENCH"})
msp.add_circle((0, -3), 1, dxfattribs={"layer": "WALL"})
msp.add_line((2, -1), (4, -2), dxfattribs={"layer": "JOINT"})
)",
                                        R"({
  "layers": { "GROUND": { "kind": "region", "region": 1 }, "BASE": { "kind": "boundary", "marker": 1 },
              "SIDES": { "kind": "boundary", "marker": 2 }, "WALL": { "kind": "boundary", "marker": 4 },
              "TOP": { "kind": "stage" }, "BENCH": { "kind": "stage" },
              "JOINT": { "kind": "constraint", "marker": 7 } },
  "materials": [ { "region": 1, "name": "clay" } ],
  "boundary_conditions": [ { "marker": 1 }, { "marker": 2, "fix": "x" } ],
  "loads": [ { "marker": 4, "pressure": 50 } ],
  "stages": [ { "layer": "TOP", "name": "top heading" }, { "name": "bench", "layer": "bench", "action": "excavate" } ]
})");
  const InputModel      model = read_input(path);
  std::map<int, double> marked_length;
  for (SegmentId s = 0; s < model.domain.segments.size(); ++s)
    marked_length[model.domain.segments[s].marker] += model.domain.segment_length(s);
  EXPECT_NEAR(marked_length[1], 10.0, 1e-12);
  EXPECT_NEAR(marked_length[2], 12.0, 1e-12);
  EXPECT_NEAR(marked_length[4], 2.0 * M_PI, 1e-9);
  EXPECT_NEAR(marked_length[7], std::sqrt(5.0), 1e-12);
  ASSERT_EQ(model.analysis.stages.size(), 2u);
  EXPECT_EQ(model.analysis.stages[0].name, "top heading");
  EXPECT_EQ(model.analysis.stages[1].name, "bench");
  EXPECT_EQ(model.analysis.stages[0].segments.size(), 3u); // two quarter arcs and the spring line
  const Mesh mesh = mesh_of(model, 0.25);
  EXPECT_NEAR(mesh.total_area(), 60.0, 1e-9);
}

// The example: a tunnel in layered ground (examples/inputs/dxf), written by ezdxf.
TEST(ReadDxf, TunnelExample)
{
  const std::string path  = std::string(AFD_SOURCE_DIR) + "/examples/inputs/dxf/tunnel_layered.dxf";
  const InputModel  model = read_input(path);
  EXPECT_EQ(model.domain.loops.size(), 3u);
  EXPECT_EQ(model.analysis.materials.size(), 3u);
  ASSERT_EQ(model.analysis.stages.size(), 2u);
  std::set<int> markers;
  for (const Segment &s : model.domain.segments)
    markers.insert(s.marker);
  EXPECT_EQ(markers, (std::set<int>{0, 1, 2, 3, 4})); // 0: the interfaces, the spring line
  const Mesh mesh = mesh_of(model, 1.0);
  EXPECT_NEAR(mesh.total_area(), model.domain.curved_area_from_loops(), 1e-3 * mesh.total_area());
  EXPECT_NEAR(region_area(mesh, 3), 60.0 * 12.0, 1e-6);
}

// --- bad input ---------------------------------------------------------------------

// An open outline names the entity whose end dangles, its layer, its line and the point.
TEST(ReadDxf, OpenOutlineNamesTheEntity)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir  = temp_dir();
  const std::string path = drawing(dir, "open", R"(
for a, b in [((0, 0), (1, 0)), ((1, 0), (1, 1)), ((1, 1), (0, 1.01))]:
    msp.add_line(a, b, dxfattribs={"layer": "A"})
msp.add_line((0, 1), (0, 0), dxfattribs={"layer": "A"})
)",
                                   R"({ "layers": { "A": { "kind": "region", "region": 1 } } })");
  const std::string text = read_file(path);
  // The third LINE (its end (0, 1.01) dangles): the third "LINE" line of the file.
  int line = line_with(text, "ENTITIES");
  for (int k = 0; k < 3; ++k)
    line = line_with(text, "LINE", line);
  expect_error<UnclosedLoopError>([&] { read_input(path); }, line - 1,
                                  {"open.dxf", "LINE (handle", "layer 'A'", "outline is open", "(0, 1.01)"});
}

TEST(ReadDxf, UnmappedLayersAndEntitiesAreErrors)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir  = temp_dir();
  const std::string body = R"(
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True, dxfattribs={"layer": "A"})
msp.add_line((0.2, 0.2), (0.8, 0.8), dxfattribs={"layer": "MYSTERY"})
)";
  const std::string path =
      drawing(dir, "unknown", body, R"({ "layers": { "A": { "kind": "region", "region": 1 } } })");
  expect_error<ParseError>([&] { read_input(path); }, -1,
                           {"unknown.dxf", "layer 'MYSTERY'", "LINE (handle", "\"ignore\""});
  // Ignored, it is fine.
  write_file(path + ".json",
             R"({ "layers": { "A": { "kind": "region", "region": 1 }, "mystery": { "kind": "ignore" } } })");
  EXPECT_EQ(read_input(path).domain.loops.size(), 1u);
  // A layer of the side file the drawing does not have (a typo) is an error too.
  write_file(path + ".json",
             R"({ "layers": { "A": { "kind": "region", "region": 1 }, "MYSTERY": { "kind": "ignore" },
  "B": { "kind": "hole" } } })");
  expect_error<ParseError>([&] { read_input(path); }, 2, {"unknown.dxf.json", "layers.B", "no entity"});
  // A block reference is refused.
  const std::string blocks = drawing(dir, "blocks", R"(
blk = doc.blocks.new(name="B1")
blk.add_line((0, 0), (1, 0))
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True, dxfattribs={"layer": "A"})
msp.add_blockref("B1", (0, 0), dxfattribs={"layer": "A"})
)",
                                     R"({ "layers": { "A": { "kind": "region", "region": 1 } } })");
  expect_error<ParseError>([&] { read_input(blocks); }, -1, {"INSERT", "explode"});
}

// The side file's errors keep their own file and line (its text is spliced, not rewritten).
TEST(ReadDxf, SideFileErrorsKeepTheirLines)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir  = temp_dir();
  const std::string path = drawing(dir, "side", R"(
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True, dxfattribs={"layer": "A"})
msp.add_lwpolyline([(0.2, 0.2), (0.4, 0.2), (0.4, 0.4)], close=True, dxfattribs={"layer": "S"})
)",
                                   "");
  const auto        side = [&](const std::string &text) {
    write_file(path + ".json", text);
    return [path] { read_input(path); };
  };
  expect_error<ParseError>(side("{\n \"layers\": { \"A\": { \"kind\": \"region\", \"region\": 1 },\n"
                                "  \"S\": { \"kind\": \"stage\" } },\n"
                                " \"stages\": [ { \"layer\": \"S\" } ],\n"
                                " \"materials\": [ { \"region\": 1,\n  \"nmae\": \"x\" } ]\n}"),
                           6, {"side.dxf.json:6", "materials[0].nmae", "did you mean 'name'"});
  expect_error<ParseError>(side("{\n \"layers\": { \"A\": { \"kind\": \"region\", \"region\": 1 },\n"
                                "  \"S\": { \"kind\": \"stage\" } }\n}"),
                           3, {"layers.S", "no stage"});
  expect_error<ParseError>(side("{\n \"layers\": { \"A\": { \"kind\": \"material\" } } }"), 2,
                           {"layers.A.kind", "\"region\", \"hole\""});
  expect_error<ParseError>(side("{ \"layers\": { \"A\": { \"kind\": \"region\", \"region\": 1 }, \"S\": { "
                                "\"kind\": \"stage\" } },\n \"stages\": [ { \"layer\": \"A\" } ] }"),
                           2, {"stages[0].layer", "not a layer of kind \"stage\""});
  expect_error<ParseError>(
      side("{ \"layers\": { \"A\": { \"kind\": \"region\", \"region\": 1 } },\n \"loops\": [] }"), 2,
      {"\"loops\" is not allowed"});
  expect_error<ParseError>(side("{ \"layers\": { \"A\": { \"kind\": \"region\", \"region\": 1 } }"), 1,
                           {"side.dxf.json", "JSON syntax error"});
  std::filesystem::remove(path + ".json");
  expect_error<ParseError>([&] { read_input(path); }, -1, {"no side file", "side.dxf.json"});
}

// Truncated files, garbage group codes and NaN coordinates: typed errors with their
// line, never a crash.
TEST(ReadDxf, MalformedFilesGiveLocatedErrors)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir  = temp_dir();
  const std::string path = drawing(dir, "good", R"(
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True, dxfattribs={"layer": "A"})
msp.add_line((0.25, 0.5), (0.75, 0.5), dxfattribs={"layer": "A2"})
)",
                                   "");
  const std::string side =
      R"({ "layers": { "A": { "kind": "region", "region": 1 }, "A2": { "kind": "constraint" } } })";
  const std::string text = read_file(path);
  EXPECT_NO_THROW(read_dxf_string(text, side, "good.dxf", "good.dxf.json"));
  const int lw = line_with(text, "LWPOLYLINE");
  ASSERT_GT(lw, 0);
  // Truncated anywhere in the ENTITIES section (on a group code or between a code and
  // its value): a ParseError, never a crash.
  std::istringstream       in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);)
    lines.push_back(l);
  const int ends = line_with(text, "ENDSEC", lw);
  for (int cut = lw; cut < ends; cut += 3)
    {
      std::string head;
      for (int k = 0; k < cut; ++k)
        head += lines[static_cast<std::size_t>(k)] + "\n";
      try
        {
          read_dxf_string(head, side, "cut.dxf", "cut.dxf.json");
          ADD_FAILURE() << "cut at line " << cut << " accepted";
        }
      catch (const InputError &e)
        {
          EXPECT_GT(e.location().line, 0) << e.what();
        }
    }
  expect_error<ParseError>([&] { read_dxf_string(text.substr(0, text.size() / 2), side, "half.dxf"); }, -1,
                           {"half.dxf:"});
  // A group code that is not a number, at its line.
  const int code_line = lw + 1;
  expect_error<ParseError>([&] { read_dxf_string(replace_line(text, code_line, "xyz"), side, "g.dxf"); },
                           code_line, {"g.dxf", "'xyz'", "group code"});
  // NaN and infinite coordinates.
  const int x0 = line_with(text, " 10", lw) + 1;
  for (const char *bad : {"nan", "-inf", "1e999"})
    expect_error<NonFiniteError>([&] { read_dxf_string(replace_line(text, x0, bad), side, "n.dxf"); }, x0,
                                 {"n.dxf", "LWPOLYLINE", "not a finite number"});
  // A word for a number.
  expect_error<ParseError>([&] { read_dxf_string(replace_line(text, x0, "one"), side, "w.dxf"); }, x0,
                           {"expected a number", "'one'"});
  // Hand-written: no ENTITIES, binary, an unknown layer on an unsupported type.
  expect_error<ParseError>(
      [&] { read_dxf_string("0\nSECTION\n2\nHEADER\n0\nENDSEC\n0\nEOF\n", side, "e.dxf"); }, -1,
      {"no ENTITIES section"});
  expect_error<ParseError>(
      [&] { read_dxf_string(std::string("AutoCAD Binary DXF\r\n\x1a", 22), side, "b.dxf"); }, 1,
      {"binary DXF"});
  expect_error<ParseError>(
      [&] {
        read_dxf_string("0\nSECTION\n2\nENTITIES\n0\nELLIPSE\n8\nA\n0\nENDSEC\n0\nEOF\n", side, "x.dxf");
      },
      5, {"ELLIPSE", "is not read"});
  expect_error<ParseError>(
      [&] { read_dxf_string("0\nSECTION\n2\nENTITIES\n0\nLINE\n8\nA\n10\n0\n", side, "t.dxf"); }, -1,
      {"ends inside the ENTITIES section"});
}

// A marker line must lie along whole segments of the outlines.
TEST(ReadDxf, MarkerLinesMustLieAlongSegments)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir  = temp_dir();
  const std::string path = drawing(dir, "marker", R"(
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True, dxfattribs={"layer": "A"})
msp.add_line((0, 0), (0.5, 0), dxfattribs={"layer": "M"})
)",
                                   R"({ "layers": { "A": { "kind": "region", "region": 1 },
                                                     "M": { "kind": "boundary", "marker": 3 } } })");
  expect_error<ParseError>([&] { read_input(path); }, -1, {"layer 'M'", "no segment"});
}

// afdmesh on a bad drawing: a non-zero exit, the message on stderr, no output file.
TEST(ReadDxf, CliWritesNothingOnBadInput)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir  = temp_dir();
  const std::string path = drawing(dir, "bad", R"(
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], dxfattribs={"layer": "A"})
)",
                                   R"({ "layers": { "A": { "kind": "region", "region": 1 } } })");
  const std::string out = dir + "/bad.svg", log = dir + "/bad.log";
  const std::string cmd = std::string(AFD_CLI_PATH) + " " + path + " --h 0.1 -o " + out + " 2> " + log;
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(read_file(log).find("outline is open"), std::string::npos) << read_file(log);
}

// Regression: Curve::project stopped at the end of the span of the nearest table
// point, so a point just past a joint of a spline with many short spans (a sampled
// SPLINE) was "off the curve" by its distance to the joint (check_mesh failed on
// meshes of DXF splines).
TEST(ReadDxf, SplineProjectionCrossesSpanJoints)
{
  std::vector<Point> inner;
  for (int k = 1; k < 40; ++k)
    inner.push_back({0.1 * k, 0.3 * std::sin(0.4 * k)});
  const Curve c = Curve::catmull_rom({0, 0}, inner, {4, 0.3 * std::sin(16.0)});
  for (const Point &q : inner)
    {
      const double s = c.project(q);
      EXPECT_LT(distance(c.point_at(s), q), 1e-12);
      for (double ds : {-2e-3, -1e-4, 1e-4, 2e-3})
        EXPECT_LT(c.distance_to(c.point_at(s + ds)), 1e-10) << "near " << format_point(q) << ", ds " << ds;
    }
}

// The side file of docs/input-format.md ("The side file") reads with a drawing that has
// its layers.
TEST(ReadDxf, DocumentationSideFileReads)
{
  AFD_REQUIRE_EZDXF();
  const std::string doc = read_file(std::string(AFD_SOURCE_DIR) + "/docs/input-format.md");
  const auto        at  = doc.find("```jsonc\n", doc.find("### The side file"));
  ASSERT_NE(at, std::string::npos);
  const std::string side  = doc.substr(at + 9, doc.find("```", at + 9) - at - 9);
  const std::string dir   = temp_dir();
  const std::string path  = drawing(dir, "doc", R"(
msp.add_lwpolyline([(-10, -10), (10, -10), (10, 0), (-10, 0)], close=True, dxfattribs={"layer": "CLAY"})
msp.add_line((-10, -10), (10, -10), dxfattribs={"layer": "BC_BASE"})
msp.add_circle((5, -5), 1, dxfattribs={"layer": "TUNNEL"})
msp.add_lwpolyline([(-2.5, -5, 0, 0, 1), (-5.5, -5, 0, 0, 0)], format="xyseb", close=True, dxfattribs={"layer": "EXC_TOP"})
msp.add_line((0, -2), (2, -3), dxfattribs={"layer": "JOINT"})
msp.add_text("section A-A", dxfattribs={"layer": "NOTES"})
)",
                                    side);
  const InputModel  model = read_input(path);
  ASSERT_EQ(model.analysis.stages.size(), 1u);
  EXPECT_EQ(model.analysis.stages[0].name, "top heading");
  ASSERT_TRUE(model.h.has_value());
  const Mesh mesh = mesh_of(model, *model.h);
  EXPECT_NEAR(mesh.total_area(), 200.0 - M_PI, 0.2); // the hole is a polygon of chords about h long
}

// Without a side file the layer names say what the layers are; stages go in the order
// of their numbers.
TEST(ReadDxf, NamingRuleWithoutASideFile)
{
  AFD_REQUIRE_EZDXF();
  const std::string dir   = temp_dir();
  const std::string path  = drawing(dir, "named", R"(
msp.add_lwpolyline([(-5, -6), (5, -6), (5, -3), (-5, -3)], close=True, dxfattribs={"layer": "REGION_2_sand"})
msp.add_lwpolyline([(-5, -3), (5, -3), (5, 0), (-5, 0)], close=True, dxfattribs={"layer": "Region_1"})
msp.add_line((-5, -6), (5, -6), dxfattribs={"layer": "BOUNDARY_3_base"})
msp.add_circle((3, -4.5), 0.5, dxfattribs={"layer": "HOLE_pipe"})
msp.add_lwpolyline([(1, -1.5, 0, 0, 1), (-1, -1.5, 0, 0, 0)], format="xyseb", close=True, dxfattribs={"layer": "STAGE_2_bench"})
msp.add_lwpolyline([(-1, -1.5, 0, 0, 1), (1, -1.5, 0, 0, 0)], format="xyseb", close=True, dxfattribs={"layer": "STAGE_1_top heading"})
msp.add_line((0, 0), (9, 9), dxfattribs={"layer": "IGNORE_notes"})
msp.add_line((0, 0), (9, 9), dxfattribs={"layer": "Defpoints"})
)",
                                    "");
  const InputModel  model = read_input(path);
  ASSERT_EQ(model.analysis.stages.size(), 2u);
  EXPECT_EQ(model.analysis.stages[0].name, "top heading");
  EXPECT_EQ(model.analysis.stages[1].name, "bench");
  double base = 0.0;
  for (SegmentId s = 0; s < model.domain.segments.size(); ++s)
    if (model.domain.segments[s].marker == 3)
      base += model.domain.segment_length(s);
  EXPECT_NEAR(base, 10.0, 1e-12);
  const Mesh mesh = mesh_of(model, 0.25);
  EXPECT_NEAR(region_area(mesh, 1), 30.0, 1e-9);
  EXPECT_NEAR(region_area(mesh, 2), 30.0 - M_PI * 0.25, 0.05); // the hole: chords about h long
  // A name the rule does not know: the error says both ways out.
  const std::string bad = drawing(dir, "badname", R"(
msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True, dxfattribs={"layer": "CLAY"})
)",
                                  "");
  expect_error<ParseError>([&] { read_input(bad); }, -1,
                           {"layer 'CLAY'", "no side file", "badname.dxf.json", "REGION_<id>"});
}

// Regression (fuzz_dxf): a layer name that is not UTF-8 went into the JSON of the naming
// rule and nlohmann refused to write it (an exception that was no afd::Error). Older
// drawings write names in their code page: Windows-1252 is read as such.
TEST(ReadDxf, LayerNamesInTheDrawingsCodePage)
{
  const std::string dxf   = "0\nSECTION\n2\nENTITIES\n0\nLWPOLYLINE\n8\nREGION_1_B\xf6"
                            "den\n90\n3\n70\n1\n"
                            "10\n0\n20\n0\n10\n1\n20\n0\n10\n0\n20\n1\n0\nENDSEC\n0\nEOF\n";
  const InputModel  model = read_dxf_string(dxf, "");
  EXPECT_EQ(model.domain.loops.size(), 1u);
  const InputModel mapped = read_dxf_string(dxf, "{\"layers\": {\"REGION_1_B\xc3\xb6"
                                                 "den\": {\"kind\": \"region\", \"region\": 4}}}");
  ASSERT_EQ(mapped.domain.loops.size(), 1u);
  EXPECT_EQ(mapped.domain.loops[0].region_id, 4);
  // A stray byte in a layer the rule does not know: a ParseError, in UTF-8.
  expect_error<ParseError>(
      [&] {
        read_dxf_string("0\nSECTION\n2\nENTITIES\n0\nLINE\n8\nX\xff\n10\n0\n20\n0\n11\n1\n"
                        "21\n0\n0\nENDSEC\n0\nEOF\n",
                        "");
      },
      -1, {"layer 'X\xc3\xbf'"});
}
