// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of validate_domain: each check raises its typed error naming what and where,
// the repairs do what they say, the crossing search scales, and the whole external
// corpus is classified without crashes.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/domain/geometry.h>
#include <afd/domain/validate.h>

#include "support/test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <typeindex>

using namespace afd;

namespace
{
  void validate(Domain &domain, bool merge = false, std::vector<Repair> *repairs_out = nullptr)
  {
    ValidationOptions options;
    options.merge_duplicates = merge;
    std::vector<Repair> repairs;
    validate_domain(domain, options, repairs);
    if (repairs_out)
      *repairs_out = repairs;
  }

  Domain square(double size = 1.0)
  {
    DomainBuilder b("square.json");
    b.add_loop({{0, 0}, {size, 0}, {size, size}, {0, size}}, LoopKind::region, 0);
    return b.build();
  }

  /// The message of the error `f` throws as E, or a failure if it throws nothing or
  /// something else.
  template <class E, class F> std::string message_of(F &&f)
  {
    try
      {
        f();
      }
    catch (const E &e)
      {
        return e.what();
      }
    catch (const std::exception &e)
      {
        ADD_FAILURE() << "unexpected exception: " << e.what();
        return {};
      }
    ADD_FAILURE() << "no exception";
    return {};
  }

  bool contains(const std::string &text, const std::string &part)
  {
    return text.find(part) != std::string::npos;
  }
} // namespace

TEST(Validate, AcceptsASquareUnchanged)
{
  Domain              d = square();
  std::vector<Repair> repairs;
  validate(d, false, &repairs);
  EXPECT_TRUE(repairs.empty());
  EXPECT_EQ(d.points.size(), 4u);
  EXPECT_EQ(d.segments.size(), 4u);
}

TEST(Validate, TooFewPointsAndNoSegments)
{
  Domain d;
  d.points   = {{0, 0}, {1, 0}};
  d.segments = {{0, 1, 0}};
  EXPECT_TRUE(contains(message_of<InputError>([&] { validate(d); }), "at least 3"));
  d.points.push_back({0, 1});
  d.segments.clear();
  EXPECT_TRUE(contains(message_of<InputError>([&] { validate(d); }), "no segments"));
}

TEST(Validate, ZeroLengthSegmentIsRejectedOrDropped)
{
  DomainBuilder b("pslg.poly");
  for (Point p : {Point{0, 0}, Point{1, 0}, Point{1, 1}, Point{0, 1}})
    b.add_point(p);
  for (VertexId i = 0; i < 4; ++i)
    b.add_segment(i, (i + 1) % 4, 0, static_cast<int>(i));
  b.add_segment(2, 2, 0, 4);
  b.set_fill_rule(FillRule::even_odd);
  Domain            d = b.build();
  const std::string m = message_of<InputError>([&] {
    Domain c = d;
    validate(c);
  });
  EXPECT_TRUE(contains(m, "constraint segment 4 has zero length")) << m;
  std::vector<Repair> repairs;
  validate(d, true, &repairs);
  EXPECT_EQ(d.segments.size(), 4u);
  ASSERT_EQ(repairs.size(), 1u);
  EXPECT_TRUE(contains(repairs[0].what, "zero-length constraint segment 4"));
}

TEST(Validate, RepeatedSegmentIsAnOverlap)
{
  Domain d = square();
  d.segments.push_back({1, 0, 0});
  d.segment_loop.push_back(-1);
  d.segment_index.push_back(0);
  EXPECT_TRUE(contains(message_of<IntersectionError>([&] {
                         Domain c = d;
                         validate(c);
                       }),
                       "repeats segment 0 of loop 0"));
  validate(d, true);
  EXPECT_EQ(d.segments.size(), 4u);
}

TEST(Validate, NearDuplicatePointsAreRejectedOrMerged)
{
  // A square whose corner 2 appears twice, 1e-14 apart, as a PSLG may give it.
  Domain d;
  d.source            = "near.poly";
  d.points            = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {1, 1 + 1e-14}};
  d.point_line        = {2, 3, 4, 5, 6};
  d.segments          = {{0, 1, 1}, {1, 2, 2}, {4, 3, 3}, {3, 0, 4}};
  d.fill_rule         = FillRule::exterior;
  const std::string m = message_of<DuplicatePointError>([&] {
    Domain c = d;
    validate(c);
  });
  EXPECT_TRUE(contains(m, "near.poly:6")) << m;
  EXPECT_TRUE(contains(m, "point 4")) << m;
  EXPECT_TRUE(contains(m, "point 2")) << m;

  std::vector<Repair> repairs;
  validate(d, true, &repairs);
  ASSERT_EQ(d.points.size(), 4u);
  EXPECT_EQ(d.segments[2].a, 2u); // remapped to the surviving point
  EXPECT_EQ(d.point_line, (std::vector<int>{2, 3, 4, 5}));
  ASSERT_EQ(repairs.size(), 1u);
  EXPECT_TRUE(contains(repairs[0].what, "merged point 4")) << repairs[0].what;

  // Far enough apart (1e-6 of the diagonal): two distinct points, no error.
  d.points.push_back({1, 1 + 1e-6});
  d.segments[2].a = 4;
  EXPECT_NO_THROW(validate(d));
}

TEST(Validate, MergingThatCollapsesASegmentDropsIt)
{
  Domain d;
  d.points    = {{0, 0}, {1, 0}, {1, 1e-15}, {1, 1}, {0, 1}};
  d.segments  = {{0, 1, 0}, {1, 2, 0}, {2, 3, 0}, {3, 4, 0}, {4, 0, 0}};
  d.fill_rule = FillRule::exterior;
  std::vector<Repair> repairs;
  validate(d, true, &repairs);
  EXPECT_EQ(d.points.size(), 4u);
  EXPECT_EQ(d.segments.size(), 4u);
  EXPECT_EQ(repairs.size(), 2u); // the merge and the dropped segment
}

TEST(Validate, CrossingLoopNamesBothSegmentsAndThePoint)
{
  DomainBuilder b("bowtie.json");
  b.add_loop({{0, 0}, {2, 2}, {2, 0}, {0, 2}}, LoopKind::region, 0);
  Domain d = b.build();
  try
    {
      validate(d);
      FAIL() << "no exception";
    }
  catch (const IntersectionError &e)
    {
      const std::string m = e.what();
      EXPECT_TRUE(contains(m, "bowtie.json")) << m;
      EXPECT_TRUE(contains(m, "of loop 0 crosses segment")) << m;
      EXPECT_NEAR(e.crossing().x, 1.0, 1e-12);
      EXPECT_NEAR(e.crossing().y, 1.0, 1e-12);
      EXPECT_EQ(e.location().loop, 0);
      // Segments 0 (0,0)-(2,2) and 2 (2,0)-(0,2) cross.
      EXPECT_EQ(std::min(e.location().segment, e.other_segment()), 0);
      EXPECT_EQ(std::max(e.location().segment, e.other_segment()), 2);
    }
}

TEST(Validate, TouchingAtAVertexIsAccepted)
{
  DomainBuilder b;
  b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 0);
  b.add_loop({{1, 1}, {2, 1}, {2, 2}, {1, 2}}, LoopKind::region, 1);
  b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 2);
  Domain d = b.build();
  // The outer square overlaps the first square's sides: rejected. Without it, fine.
  EXPECT_THROW(
      {
        Domain c = d;
        validate(c);
      },
      IntersectionError);
  DomainBuilder b2;
  b2.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 0);
  b2.add_loop({{1, 1}, {2, 1}, {2, 2}, {1, 2}}, LoopKind::region, 1);
  b2.add_polyline({{0.5, 0.5}, {1, 1}, {1.5, 1.2}}); // constraint through the touching point
  Domain d2 = b2.build();
  EXPECT_NO_THROW(validate(d2));
}

TEST(Validate, HoleInsideIsAcceptedOutsideIsRejected)
{
  DomainBuilder b("holes.json");
  b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
  b.add_loop({{2, 2}, {4, 2}, {4, 4}, {2, 4}}, LoopKind::hole, 0);
  b.add_loop({{0, 0}, {1.5, 0.5}, {0.5, 1.5}}, LoopKind::hole, 0); // touches the outer loop at a corner
  Domain d = b.build();
  EXPECT_NO_THROW({
    Domain c = d;
    validate(c);
  });

  b.add_loop({{12, 2}, {14, 2}, {14, 4}}, LoopKind::hole, 0);
  d                   = b.build();
  const std::string m = message_of<HoleOutsideError>([&] { validate(d); });
  EXPECT_TRUE(contains(m, "holes.json, loop 3")) << m;
  EXPECT_TRUE(contains(m, "hole loop 3 lies outside every region loop")) << m;
}

TEST(Validate, HoleSeeds)
{
  Domain d = square(4);
  d.hole_seeds.push_back({1, 1});
  EXPECT_NO_THROW({
    Domain c = d;
    validate(c);
  });
  d.hole_seeds.push_back({5, 1});
  EXPECT_TRUE(contains(message_of<HoleOutsideError>([&] {
                         Domain c = d;
                         validate(c);
                       }),
                       "hole seed 1 at (5, 1)"));
  d.hole_seeds.back() = {4, 1};
  EXPECT_TRUE(contains(message_of<InputError>([&] { validate(d); }), "lies on a segment"));
}

namespace
{
  /// n_x × n_y disjoint small squares (4 segments each) inside one big square.
  Domain many_squares(int n_x, int n_y)
  {
    DomainBuilder b;
    b.add_loop({{-1, -1}, {2.0 * n_x + 1, -1}, {2.0 * n_x + 1, 2.0 * n_y + 1}, {-1, 2.0 * n_y + 1}},
               LoopKind::region, 0);
    for (int j = 0; j < n_y; ++j)
      for (int i = 0; i < n_x; ++i)
        b.add_loop(
            {{2.0 * i, 2.0 * j}, {2.0 * i + 1, 2.0 * j}, {2.0 * i + 1, 2.0 * j + 1}, {2.0 * i, 2.0 * j + 1}},
            LoopKind::hole, 0);
    return b.build();
  }

  double seconds_to_validate(Domain &d)
  {
    const auto start = std::chrono::steady_clock::now();
    validate(d);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
} // namespace

TEST(Validate, HundredThousandSegmentsQuickly)
{
  // A circle of 10^5 segments: one loop, many neighbours.
  std::vector<Point> circle;
  const int          n = 100000;
  for (int i = 0; i < n; ++i)
    circle.push_back({std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n)});
  DomainBuilder b;
  b.add_loop(circle, LoopKind::region, 0);
  Domain       d        = b.build();
  const double t_circle = seconds_to_validate(d);

  Domain       squares   = many_squares(158, 158); // 99 860 segments, 24 965 holes
  const double t_squares = seconds_to_validate(squares);
  std::cout << "validate_domain: circle of " << n << " segments " << t_circle << " s, "
            << squares.segments.size() << " segments in squares " << t_squares << " s\n";
#ifdef NDEBUG
  EXPECT_LT(t_circle, 1.0);
  EXPECT_LT(t_squares, 1.0);
#endif
}

TEST(Validate, OneCrossingAmongManyIsFound)
{
  Domain d = many_squares(60, 60);
  // A long constraint from one square's gap to another row: crosses square (10, 5)'s
  // left side only? No: a diagonal through many squares; it must be found.
  d.points.push_back({20.5, 10.5});
  d.points.push_back({23.5, 10.5});
  d.segments.push_back(
      {static_cast<VertexId>(d.points.size() - 2), static_cast<VertexId>(d.points.size() - 1), 0});
  d.segment_loop.push_back(-1);
  d.segment_index.push_back(0);
  const std::string m = message_of<IntersectionError>([&] { validate(d); });
  EXPECT_TRUE(contains(m, "constraint segment 0")) << m;
}

// ----- the external corpus ------------------------------------------------------------

namespace
{
  struct Verdict
  {
    std::string file;
    std::string outcome; ///< "accepted" or the error type
    std::string message;
  };

  template <class Load> Verdict classify(const std::string &path, Load &&load)
  {
    Verdict v{std::filesystem::path(path).filename().string(), "accepted", {}};
    try
      {
        Domain              d = load(path);
        std::vector<Repair> repairs;
        validate_domain(d, ValidationOptions{}, repairs);
        v.message = std::to_string(d.points.size()) + " points, " + std::to_string(d.segments.size()) +
                    " segments, " + std::to_string(d.loops.size()) + " loops";
      }
    catch (const InputError &e)
      {
        // The most derived of the typed errors a corpus file may raise.
        v.outcome = dynamic_cast<const IntersectionError *>(&e)     ? "IntersectionError"
                    : dynamic_cast<const HoleOutsideError *>(&e)    ? "HoleOutsideError"
                    : dynamic_cast<const DuplicatePointError *>(&e) ? "DuplicatePointError"
                    : dynamic_cast<const UnclosedLoopError *>(&e)   ? "UnclosedLoopError"
                    : dynamic_cast<const NonFiniteError *>(&e)      ? "NonFiniteError"
                    : dynamic_cast<const ParseError *>(&e)          ? "ParseError"
                                                                    : "InputError";
        v.message = e.reason();
      }
    // Anything else propagates and fails the test.
    return v;
  }
} // namespace

TEST(Validate, WholeCorpusIsClassified)
{
  if (!test::corpus_available())
    GTEST_SKIP() << "no corpus at " << test::corpus_dir();
  std::vector<Verdict> verdicts;
  for (const std::string &f : test::corpus_files("earcut", ".json"))
    verdicts.push_back(classify(f, [](const std::string &p) { return test::load_earcut(p); }));
  for (const std::string &f : test::corpus_files("cdt", ".txt"))
    verdicts.push_back(classify(f, test::load_cdt_txt));
  ASSERT_GT(verdicts.size(), 90u);

  std::ostringstream table;
  for (const Verdict &v : verdicts)
    table << std::left << std::setw(58) << v.file << std::setw(20) << v.outcome << v.message << '\n';
  std::cout << table.str();

  std::map<std::string, const Verdict *> by_name;
  for (const Verdict &v : verdicts)
    by_name[v.file] = &v;
  // Invalid ones (checked by hand: exact crossings, overlaps, a hole equal to the
  // outer ring): each must be rejected with a message that names a loop or a segment.
  for (const char *name :
       {"bad-hole.json", "degenerate.json", "empty-square.json", "water.json", "simplified-us-border.json",
        "crossing-edges.txt", "issue-148-crossing-edges.txt", "overlapping constraints.txt",
        "overlapping constraints2.txt", "HangingIntersection.txt", "issue-42-hole-overlaps-bondary.txt"})
    {
      ASSERT_TRUE(by_name.count(name)) << name;
      const Verdict &v = *by_name[name];
      EXPECT_NE(v.outcome, "accepted") << name;
      EXPECT_TRUE(contains(v.message, "loop") || contains(v.message, "segment")) << name << ": " << v.message;
    }
  for (const char *name : {"bad-hole.json", "water.json", "crossing-edges.txt",
                           "issue-148-crossing-edges.txt", "HangingIntersection.txt"})
    EXPECT_TRUE(contains(by_name[name]->message, " crosses ")) << name << ": " << by_name[name]->message;
  // Valid ones, whose rings touch only at shared vertices. "hourglass" is a loop
  // through one vertex twice whose two lobes are both counter-clockwise (two
  // triangles touching at (7, 15)), and both "holes" of "outside-ring" lie inside
  // the outer ring (touching it at vertices): both are valid despite their names.
  for (const char *name :
       {"water-huge3.json", "building.json", "hole-touching-outer.json", "touching-holes.json",
        "touching-holes6.json", "self-touching.json", "steiner.json", "hourglass.json", "outside-ring.json",
        "unit square.txt", "Constrained Sweden.txt", "square with crack.txt"})
    {
      ASSERT_TRUE(by_name.count(name)) << name;
      EXPECT_EQ(by_name[name]->outcome, "accepted") << name << ": " << by_name[name]->message;
    }
}

TEST(Validate, GridSearchAgreesWithAllPairs)
{
  // Random short segments on a small integer lattice, so crossings, T-junctions and
  // overlaps all occur; the grid search must find one exactly when testing all pairs
  // does.
  std::mt19937                       random(42);
  std::uniform_int_distribution<int> coordinate(0, 60), step(-6, 6);
  int                                n_rejected = 0, n_trials = 300;
  for (int trial = 0; trial < n_trials; ++trial)
    {
      Domain d;
      d.fill_rule = FillRule::exterior;
      std::map<std::pair<int, int>, VertexId> ids;
      auto                                    id = [&](int x, int y) {
        auto it = ids.find({x, y});
        if (it != ids.end())
          return it->second;
        d.points.push_back({static_cast<double>(x), static_cast<double>(y)});
        return ids[{x, y}] = static_cast<VertexId>(d.points.size() - 1);
      };
      const int n_segments = 3 + trial % 40;
      while (d.segments.size() < static_cast<std::size_t>(n_segments))
        {
          const int x = coordinate(random), y = coordinate(random), dx = step(random), dy = step(random);
          if (dx == 0 && dy == 0)
            continue;
          const VertexId a = id(x, y), b = id(x + dx, y + dy);
          bool           repeat = false;
          for (const Segment &s : d.segments)
            repeat = repeat || (std::min(s.a, s.b) == std::min(a, b) && std::max(s.a, s.b) == std::max(a, b));
          if (!repeat)
            d.segments.push_back({a, b, 0});
        }
      bool expected = false;
      for (std::size_t s = 0; s < d.segments.size() && !expected; ++s)
        for (std::size_t t = s + 1; t < d.segments.size() && !expected; ++t)
          {
            const Segment &u = d.segments[s], &w = d.segments[t];
            const auto kind = intersect_segments(d.points[u.a], d.points[u.b], d.points[w.a], d.points[w.b]);
            const bool shared = u.a == w.a || u.a == w.b || u.b == w.a || u.b == w.b;
            expected = kind != SegmentIntersection::none && !(kind == SegmentIntersection::touch && shared);
          }
      bool rejected = false;
      try
        {
          validate(d);
        }
      catch (const IntersectionError &)
        {
          rejected = true;
        }
      EXPECT_EQ(rejected, expected) << "trial " << trial;
      n_rejected += rejected;
    }
  // Both outcomes occur, so the comparison means something.
  EXPECT_GT(n_rejected, 10);
  EXPECT_LT(n_rejected, n_trials - 10);
}

// ----- repairs --------------------------------------------------------------------------

namespace
{
  /// Validates with the given repairs on and returns what was reported.
  std::vector<Repair> repair(Domain &d, ValidationOptions options)
  {
    std::vector<Repair> repairs;
    validate_domain(d, options, repairs);
    return repairs;
  }

  bool has_segment(const Domain &d, Point p, Point q)
  {
    for (const Segment &s : d.segments)
      if ((d.points[s.a] == p && d.points[s.b] == q) || (d.points[s.a] == q && d.points[s.b] == p))
        return true;
    return false;
  }

  std::size_t count_containing(const std::vector<Repair> &repairs, const std::string &part)
  {
    return static_cast<std::size_t>(std::count_if(repairs.begin(), repairs.end(),
                                                  [&](const Repair &r) { return contains(r.what, part); }));
  }
} // namespace

TEST(ValidateRepair, ZeroLengthSegmentDroppedOnItsOwnOption)
{
  DomainBuilder b("pslg.poly");
  for (Point p : {Point{0, 0}, Point{1, 0}, Point{1, 1}, Point{0, 1}})
    b.add_point(p);
  for (VertexId i = 0; i < 4; ++i)
    b.add_segment(i, (i + 1) % 4, 0, static_cast<int>(i));
  b.add_segment(2, 2, 0, 4);
  b.set_fill_rule(FillRule::even_odd);
  Domain            d = b.build();
  ValidationOptions o;
  o.split_on_segment = o.merge_overlaps = o.split_crossings = true; // not these
  EXPECT_THROW(
      {
        Domain c = d;
        repair(c, o);
      },
      InputError);
  o.drop_zero_length                = true;
  const std::vector<Repair> repairs = repair(d, o);
  EXPECT_EQ(d.segments.size(), 4u);
  EXPECT_EQ(count_containing(repairs, "zero-length constraint segment 4"), 1u);
}

TEST(ValidateRepair, TJunctionSplitsTheLoopEdgeAndTheLoop)
{
  DomainBuilder b("t.json");
  b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0, {7});
  b.add_polyline({{2, 2}, {2, 0}});
  Domain            d = b.build();
  ValidationOptions o;
  o.merge_overlaps = o.split_crossings = true; // not the right repair: still rejected
  EXPECT_THROW(
      {
        Domain c = d;
        repair(c, o);
      },
      IntersectionError);
  o.split_on_segment                = true;
  const double              area0   = d.area_from_loops();
  const std::vector<Repair> repairs = repair(d, o);
  ASSERT_EQ(repairs.size(), 1u);
  EXPECT_TRUE(contains(repairs[0].what, "split segment 0 of loop 0 at point")) << repairs[0].what;
  EXPECT_TRUE(contains(repairs[0].what, "(2, 0)")) << repairs[0].what;
  EXPECT_EQ(d.segments.size(), 6u);
  EXPECT_TRUE(has_segment(d, {0, 0}, {2, 0}));
  EXPECT_TRUE(has_segment(d, {2, 0}, {4, 0}));
  EXPECT_FALSE(has_segment(d, {0, 0}, {4, 0}));
  for (std::size_t s = 0; s < d.segments.size(); ++s)
    if (d.segment_loop[s] == 0)
      {
        EXPECT_EQ(d.segments[s].marker, 7);
      }
  // The loop runs through the new vertex, in order, and keeps its shape.
  ASSERT_EQ(d.loops[0].vertices.size(), 5u);
  EXPECT_EQ(d.points[d.loops[0].vertices[1]], (Point{2, 0}));
  EXPECT_DOUBLE_EQ(d.area_from_loops(), area0);
}

TEST(ValidateRepair, FreePointOnASegmentSplitsIt)
{
  DomainBuilder b;
  b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
  b.add_point({4, 1}, 12);
  Domain            d = b.build();
  ValidationOptions o;
  o.split_on_segment                = true;
  const std::vector<Repair> repairs = repair(d, o);
  ASSERT_EQ(repairs.size(), 1u);
  EXPECT_TRUE(contains(repairs[0].what, "point 4 (line 12) at (4, 1), which lay on it")) << repairs[0].what;
  EXPECT_TRUE(has_segment(d, {4, 0}, {4, 1}));
  EXPECT_TRUE(has_segment(d, {4, 1}, {4, 4}));
}

TEST(ValidateRepair, OverlappingConstraintsAreMergedIntoPieces)
{
  // Two collinear constraints [1, 3] and [2, 5] on y = 2 inside a square, and one
  // lying along the bottom side.
  DomainBuilder b;
  b.add_loop({{0, 0}, {6, 0}, {6, 6}, {0, 6}}, LoopKind::region, 0);
  b.add_polyline({{1, 2}, {3, 2}}, 4);
  b.add_polyline({{2, 2}, {5, 2}}, 5);
  b.add_polyline({{1, 0}, {3, 0}}, 6);
  Domain            d = b.build();
  ValidationOptions o;
  o.split_on_segment = true; // a T-junction repair does not merge overlaps
  EXPECT_THROW(
      {
        Domain c = d;
        repair(c, o);
      },
      IntersectionError);
  o.merge_overlaps                  = true;
  const std::vector<Repair> repairs = repair(d, o);
  EXPECT_GE(count_containing(repairs, "merged the overlapping"), 2u);
  for (auto [p, q] : {std::pair{Point{1, 2}, Point{2, 2}},
                      {Point{2, 2}, Point{3, 2}},
                      {Point{3, 2}, Point{5, 2}},
                      {Point{0, 0}, Point{1, 0}},
                      {Point{1, 0}, Point{3, 0}},
                      {Point{3, 0}, Point{6, 0}}})
    EXPECT_TRUE(has_segment(d, p, q)) << p.x << "," << p.y << " - " << q.x << "," << q.y;
  EXPECT_EQ(d.segments.size(), 3u + 3u + 3u); // 3 pieces on y = 2, 3 on the bottom, 3 other sides
  EXPECT_FALSE(has_segment(d, {1, 2}, {3, 2}));
  EXPECT_FALSE(has_segment(d, {0, 0}, {6, 0}));
  EXPECT_EQ(d.loops[0].vertices.size(), 6u);
  EXPECT_DOUBLE_EQ(d.area_from_loops(), 36.0);
}

TEST(ValidateRepair, CrossingConstraintsAreSplitAtTheirCrossing)
{
  DomainBuilder b("x.json");
  b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
  b.add_polyline({{1, 1}, {9, 8}}, 3);
  b.add_polyline({{1, 7}, {8, 2}}, 4);
  Domain d = b.build();
  EXPECT_THROW(
      {
        Domain c = d;
        repair(c, {});
      },
      IntersectionError);
  ValidationOptions o;
  o.split_crossings                 = true;
  const std::vector<Repair> repairs = repair(d, o);
  ASSERT_EQ(repairs.size(), 1u);
  EXPECT_TRUE(contains(repairs[0].what, "constraint segment 0 and constraint segment 1")) << repairs[0].what;
  ASSERT_EQ(d.points.size(), 9u);
  const Point x = d.points.back();
  // Lines y = 1 + 7/8 (x - 1) and y = 7 - 5/7 (x - 1) meet at x = 1 + 6 / (7/8 + 5/7).
  const double xx = 1.0 + 6.0 / (7.0 / 8.0 + 5.0 / 7.0);
  EXPECT_NEAR(x.x, xx, 1e-13);
  EXPECT_NEAR(x.y, 1.0 + 7.0 / 8.0 * (xx - 1.0), 1e-13);
  EXPECT_EQ(d.segments.size(), 8u);
  EXPECT_TRUE(has_segment(d, {1, 1}, x));
  EXPECT_TRUE(has_segment(d, x, {9, 8}));
  EXPECT_TRUE(has_segment(d, {1, 7}, x));
  EXPECT_TRUE(has_segment(d, x, {8, 2}));
  for (const Segment &s : d.segments)
    if (d.points[s.a] == x || d.points[s.b] == x)
      {
        EXPECT_TRUE(s.marker == 3 || s.marker == 4);
      }
}

TEST(ValidateRepair, ThreeConstraintsThroughOnePointMakeOneNewPoint)
{
  DomainBuilder b;
  b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
  b.add_polyline({{1, 1}, {3, 3}});
  b.add_polyline({{1, 3}, {3, 1}});
  b.add_polyline({{2, 0.5}, {2, 3.5}});
  Domain            d = b.build();
  ValidationOptions o;
  o.split_crossings = true;
  repair(d, o);
  EXPECT_EQ(d.points.size(), 4u + 6u + 1u);
  EXPECT_EQ(d.points.back(), (Point{2, 2}));
  EXPECT_EQ(d.segments.size(), 4u + 6u);
}

TEST(ValidateRepair, CrossingLoopsAreNeverRepaired)
{
  DomainBuilder b("bowtie.json");
  b.add_loop({{0, 0}, {2, 2}, {2, 0}, {0, 2}}, LoopKind::region, 0);
  Domain            d = b.build();
  ValidationOptions o;
  o.split_crossings = o.split_on_segment = o.merge_overlaps = o.merge_duplicates = o.drop_zero_length = true;
  const std::string m = message_of<IntersectionError>([&] { repair(d, o); });
  EXPECT_TRUE(contains(m, "of loop 0 crosses segment")) << m;
}

TEST(ValidateRepair, RandomCrossingConstraintsEndCrossingFree)
{
  // 30 random chords of a square: every crossing split, then the exact check passes
  // and every new point lies on its two chords up to the tolerance.
  std::mt19937                           rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  DomainBuilder                          b;
  b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 0);
  std::vector<std::pair<Point, Point>> chords;
  for (int i = 0; i < 30; ++i)
    {
      const Point p{u(rng), u(rng)}, q{u(rng), u(rng)};
      chords.push_back({p, q});
      b.add_polyline({p, q});
    }
  Domain            d = b.build();
  ValidationOptions o;
  o.split_crossings = true;
  std::vector<Repair> repairs;
  ASSERT_NO_THROW(repairs = repair(d, o));
  EXPECT_GT(repairs.size(), 30u);
  Domain again = d;
  EXPECT_NO_THROW(validate(again)); // nothing left to repair
  for (VertexId v = 4 + 60; v < d.points.size(); ++v)
    {
      int n_on = 0;
      for (auto [p, q] : chords)
        {
          const Point  r    = q - p;
          const double dist = std::abs(cross(r, d.points[v] - p)) / norm(r);
          n_on += dist < 1e-12;
        }
      EXPECT_GE(n_on, 2) << "new point " << v << " is not on two chords";
    }
}

// Found by fuzz_mesher: a constraint overlapping an edge of the outer triangle and
// running on beyond its corner; merging the overlap left a piece outside the domain
// that the mesh silently lacked. Now rejected, naming the piece.
TEST(ValidateRepair, FuzzMesherConstraintBeyondTheCornerAfterMergingOverlap)
{
  DomainBuilder b("fuzz");
  b.add_loop({{0, 0}, {22, 185}, {128, 128}}, LoopKind::region, 0);
  b.add_polyline({{16, 16}, {240, 240}});
  Domain            d = b.build();
  ValidationOptions o;
  o.merge_duplicates = o.drop_zero_length = o.merge_overlaps = o.split_crossings = true;
  const std::string m = message_of<InputError>([&] { repair(d, o); });
  EXPECT_TRUE(contains(m, "from (128, 128) to (240, 240) lies outside every region loop")) << m;
}

// Found by fuzz_mesher: a loop (249, 255) → (0, 0) → (22, 16) → (63, 0) → (0, 0) whose
// first edge is walked out and back, a spike out of the domain; the mesh silently
// lacked it. Rejected by default, naming the loop and the piece.
TEST(Validate, FuzzMesherSpikeOutOfTheDomain)
{
  DomainBuilder b("fuzz");
  b.add_loop({{249, 255}, {0, 0}, {22, 16}, {63, 0}, {0, 0}}, LoopKind::region, 0);
  Domain            d = b.build();
  const std::string m = message_of<IntersectionError>([&] { validate(d); });
  EXPECT_TRUE(contains(m, "runs back along itself")) << m;
  EXPECT_TRUE(contains(m, "(249, 255)")) << m;
}

// Found by fuzz_mesher: the loop (196, 196) → (196, 36) → (0, 196) → (196, 196) →
// (196, 36) → (0, 95) → (240, 8) walks its first edge twice in the same direction;
// the mesh covered the doubly wound part once and its area disagreed with the loops'.
TEST(Validate, FuzzMesherLoopWindingTwiceAlongAPiece)
{
  DomainBuilder b("fuzz");
  b.add_loop({{196, 196}, {196, 36}, {0, 196}, {196, 196}, {196, 36}, {0, 95}, {240, 8}}, LoopKind::region,
             0);
  Domain            d = b.build();
  const std::string m = message_of<InputError>([&] {
    ValidationOptions o;
    o.split_on_segment = true;
    std::vector<Repair> r;
    validate_domain(d, o, r);
  });
  EXPECT_TRUE(contains(m, "passes twice along the piece")) << m;
}

// Found by fuzz_mesher (with every repair on): the loop (0, 159) → (115, 115) →
// (115, 63) → (0, 0) → (159, 8) → (63, 128) → (0, 12) has its vertex (115, 63) on
// the edge (159, 8) → (63, 128); splitting that edge there made the loop pass twice
// through (115, 63), its two lobes turning opposite ways (a figure eight). The mesh
// covered both lobes, the loop's area subtracted one (10927.5 against 1830.5). Now
// rejected, naming the loop and the point.
TEST(ValidateRepair, FuzzMesherFigureEightAfterSplittingAtAVertex)
{
  DomainBuilder b("fuzz");
  b.add_loop({{0, 159}, {115, 115}, {115, 63}, {0, 0}, {0, 0}, {159, 8}, {63, 128}, {0, 12}},
             LoopKind::region, 0);
  Domain            d = b.build();
  ValidationOptions o;
  o.merge_duplicates = o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings = true;
  const std::string m = message_of<IntersectionError>([&] { repair(d, o); });
  EXPECT_TRUE(contains(m, "loop 0 passes twice through point")) << m;
  EXPECT_TRUE(contains(m, "(115, 63)")) << m;
  EXPECT_TRUE(contains(m, "figure eight")) << m;
}

TEST(Validate, PinchedLoopsAreAcceptedWhenTheirLobesAgree)
{
  // Two squares side by side, one loop through their common corner (2, 2), both
  // lobes counter-clockwise: a valid domain of area 8.
  {
    DomainBuilder b("pinched");
    b.add_loop({{0, 0}, {2, 0}, {2, 2}, {4, 2}, {4, 4}, {2, 4}, {2, 2}, {0, 2}}, LoopKind::region, 0);
    Domain d = b.build();
    EXPECT_NO_THROW(validate(d));
    EXPECT_DOUBLE_EQ(d.area_from_loops(), 8.0);
  }
  // A notch pinched off at (2, 0): the inner lobe turns the other way (a hole
  // touching the boundary at a vertex), area 16 − 1.
  {
    DomainBuilder b("notch");
    b.add_loop({{0, 0}, {2, 0}, {1.5, 1}, {2.5, 1}, {2, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
    Domain d = b.build();
    EXPECT_NO_THROW(validate(d));
    EXPECT_DOUBLE_EQ(d.area_from_loops(), 15.5);
  }
  // The same inner lobe turning the loop's way: wound twice, rejected.
  {
    DomainBuilder b("twice");
    b.add_loop({{0, 0}, {2, 0}, {2.5, 1}, {1.5, 1}, {2, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
    Domain            d = b.build();
    const std::string m = message_of<IntersectionError>([&] { validate(d); });
    EXPECT_TRUE(contains(m, "wound twice")) << m;
  }
}

// ----- bad input: one case each, the exact error type, the message naming the item ----

namespace
{
  struct BadInputCase
  {
    const char *name;
    /// Builds the domain (the builder may throw already) and validates it.
    std::function<void()>    run;
    std::type_index          type;
    std::vector<std::string> parts; ///< the message must contain each
  };

  void validate_built(DomainBuilder &b, bool repairs = false)
  {
    Domain            d = b.build();
    ValidationOptions o;
    o.merge_duplicates = o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings =
        repairs;
    std::vector<Repair> r;
    validate_domain(d, o, r);
  }

  std::vector<BadInputCase> bad_input_cases()
  {
    using V = std::vector<std::string>;
    const std::vector<Point> sq4{{0, 0}, {4, 0}, {4, 4}, {0, 4}};
    return {
        {"NonFinitePoint",
         [] {
           Domain d      = square();
           d.points[2].y = std::nan("");
           d.point_line  = {3, 4, 5, 6};
           validate(d);
         },
         typeid(NonFiniteError), V{"square.json:5", "point 2"}},
        {"NonFiniteCoordinateGivenToTheBuilder",
         [] {
           DomainBuilder b("inf.json");
           b.add_loop({{0, 0}, {1, 0}, {std::numeric_limits<double>::infinity(), 1}}, LoopKind::region, 0, {},
                      7);
         },
         typeid(NonFiniteError), V{"inf.json:7", "not finite"}},
        {"NonFiniteRegionSeed",
         [] {
           Domain d = square();
           d.region_seeds.push_back({{std::nan(""), 0.5}, 3});
           validate(d);
         },
         typeid(NonFiniteError), V{"region seed 0"}},
        {"FewerThanThreePoints",
         [] {
           Domain d;
           d.points   = {{0, 0}, {1, 0}};
           d.segments = {{0, 1, 0}};
           validate(d);
         },
         typeid(InputError), V{"2 points", "at least 3"}},
        {"NoSegments",
         [] {
           Domain d;
           d.points = {{0, 0}, {1, 0}, {0, 1}};
           validate(d);
         },
         typeid(InputError), V{"no segments"}},
        {"UnclosedLoopOfTwoPoints",
         [] {
           DomainBuilder b("two.json");
           b.add_loop({{0, 0}, {1, 0}, {0, 0}}, LoopKind::region, 0, {}, 4);
         },
         typeid(UnclosedLoopError), V{"two.json:4", "loop 0", "at least 3 distinct points"}},
        {"SegmentIndexOutOfRange",
         [] {
           Domain d        = square();
           d.segments[1].b = 17;
           validate(d);
         },
         typeid(InputError), V{"segment 1 of loop 0 refers to point 17"}},
        {"LoopIndexOutOfRange",
         [] {
           Domain d               = square();
           d.loops[0].vertices[2] = 9;
           validate(d);
         },
         typeid(InputError), V{"loop 0 refers to point 9"}},
        {"ZeroLengthSegment",
         [] {
           Domain d = square();
           d.segments.push_back({2, 2, 0});
           d.segment_loop.push_back(-1);
           d.segment_index.push_back(0);
           validate(d);
         },
         typeid(InputError), V{"constraint segment 0 has zero length"}},
        {"DuplicatePoint",
         [] {
           Domain d = square();
           d.points.push_back({1, 1});
           validate(d);
         },
         typeid(DuplicatePointError), V{"point 4", "repeats point 2"}},
        {"SelfIntersectingLoop",
         [] {
           DomainBuilder b("bowtie.json");
           b.add_loop({{0, 0}, {2, 2}, {2, 0}, {0, 2}}, LoopKind::region, 0);
           validate_built(b, true); // never repaired
         },
         typeid(IntersectionError),
         V{"bowtie.json", "segment 0 of loop 0 crosses segment 2 of loop 0", "(1, 1)"}},
        {"CrossingLoops",
         [sq4] {
           DomainBuilder b("two.json");
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_loop({{2, 2}, {6, 2}, {6, 6}, {2, 6}}, LoopKind::region, 1);
           validate_built(b);
         },
         typeid(IntersectionError), V{"of loop 0 crosses", "of loop 1"}},
        {"OverlappingSegments",
         [sq4] {
           DomainBuilder b;
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_polyline({{1, 0}, {3, 0}});
           validate_built(b);
         },
         typeid(IntersectionError), V{"overlaps", "constraint segment 0"}},
        {"TJunction",
         [sq4] {
           DomainBuilder b;
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_polyline({{2, 2}, {2, 0}});
           validate_built(b);
         },
         typeid(IntersectionError), V{"at (2, 0)", "lies on the interior of segment 0 of loop 0"}},
        {"IsolatedPointOnASegment",
         [sq4] {
           DomainBuilder b;
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_point({4, 1}, 12);
           validate_built(b);
         },
         typeid(IntersectionError),
         V{"point 4 (line 12) at (4, 1) lies on the interior of segment 1 of loop 0"}},
        {"FreePointOutsideTheDomain",
         [] {
           Domain d = square(2);
           d.points.push_back({3, 1});
           d.point_line.push_back(10);
           validate(d);
         },
         typeid(InputError), V{"point 4 (line 10) at (3, 1) is on no segment and outside every region loop"}},
        {"HoleCrossingTheOuterLoop",
         [] {
           DomainBuilder b;
           b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
           b.add_loop({{8, 2}, {12, 2}, {12, 4}, {8, 4}}, LoopKind::hole, 0);
           validate_built(b);
         },
         typeid(IntersectionError), V{"of loop 0", "of loop 1"}},
        {"HoleOutsideTheOuterLoop",
         [] {
           DomainBuilder b("holes.json");
           b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
           b.add_loop({{12, 2}, {14, 2}, {14, 4}}, LoopKind::hole, 0);
           validate_built(b);
         },
         typeid(HoleOutsideError), V{"holes.json, loop 1", "hole loop 1 lies outside every region loop"}},
        {"HoleEqualToTheOuterLoop",
         [] {
           DomainBuilder b;
           b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 0);
           b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::hole, 0);
           validate_built(b);
         },
         typeid(InputError), V{"hole loop 1 runs along region loop 0"}},
        {"HoleSeedOutside",
         [] {
           Domain d = square(4);
           d.hole_seeds.push_back({5, 1});
           validate(d);
         },
         typeid(HoleOutsideError), V{"hole seed 0 at (5, 1)", "outside every region loop"}},
        {"HoleSeedOnTheBoundary",
         [] {
           Domain d = square(4);
           d.hole_seeds.push_back({4, 1});
           validate(d);
         },
         typeid(InputError), V{"hole seed 0 at (4, 1)", "lies on a segment"}},
        {"RegionSeedOnASegment",
         [sq4] {
           DomainBuilder b("seeds.json");
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_polyline({{1, 1}, {3, 3}});
           b.add_region_seed({2, 2}, 5);
           validate_built(b);
         },
         typeid(InputError), V{"seeds.json", "region seed 0 at (2, 2) lies on constraint segment 0"}},
        {"HoleSeedOnAConstraintOfAPslg",
         [] {
           DomainBuilder b("c.poly");
           for (Point p : {Point{0, 0}, Point{4, 0}, Point{4, 4}, Point{0, 4}, Point{1, 1}, Point{3, 1}})
             b.add_point(p);
           for (VertexId i = 0; i < 4; ++i)
             b.add_segment(i, (i + 1) % 4, 0, static_cast<int>(i));
           b.add_segment(4, 5, 0, 4);
           b.add_hole_seed({2, 1});
           b.set_fill_rule(FillRule::exterior);
           validate_built(b);
         },
         typeid(InputError), V{"hole seed 0 at (2, 1) lies on constraint segment 4"}},
        {"ConstraintOutsideTheDomain",
         [sq4] {
           DomainBuilder b("c.json");
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_polyline({{5, 1}, {6, 2}});
           validate_built(b);
         },
         typeid(InputError), V{"constraint segment 0 from (5, 1) to (6, 2) lies outside every region loop"}},
        {"ConstraintInsideAHole",
         [sq4] {
           DomainBuilder b("c.json");
           b.add_loop(sq4, LoopKind::region, 0);
           b.add_loop({{1, 1}, {2, 1}, {2, 2}, {1, 2}}, LoopKind::hole, 0);
           b.add_polyline({{1.2, 1.2}, {1.8, 1.5}});
           validate_built(b);
         },
         typeid(InputError), V{"constraint segment 0", "lies inside a hole"}},
        {"FigureEightThroughAVertex",
         [] {
           DomainBuilder b("eight.json");
           b.add_loop({{0, 0}, {2, 1}, {4, 2}, {4, 0}, {2, 1}, {0, 2}}, LoopKind::region,
                      0); // a bowtie through its crossing
           validate_built(b);
         },
         typeid(IntersectionError), V{"eight.json, loop 0", "passes twice through point 1", "figure eight"}},
        {"LoopWindingTwiceAlongAPiece",
         [] {
           DomainBuilder b("fuzz");
           b.add_loop({{196, 196}, {196, 36}, {0, 196}, {196, 196}, {196, 36}, {0, 95}, {240, 8}},
                      LoopKind::region, 0);
           validate_built(b, true);
         },
         typeid(IntersectionError), V{"passes twice along the piece"}},
    };
  }
} // namespace

class BadInput : public ::testing::TestWithParam<BadInputCase>
{
};

TEST_P(BadInput, RejectedWithItsTypeNamingTheItem)
{
  const BadInputCase &c = GetParam();
  test::expect_rejected(c.run, c.type, c.parts);
}

INSTANTIATE_TEST_SUITE_P(Validate, BadInput, ::testing::ValuesIn(bad_input_cases()),
                         [](const ::testing::TestParamInfo<BadInputCase> &param_info) {
                           return std::string(param_info.param.name);
                         });

// Found by fuzz_mesher (every repair on): the loop (28, 1) → (22, 0) → (0, 0) →
// (28, 28) → (28, 5) → (0, 0) → (0, 28) → (227, 28) passes twice through (0, 0), and
// splitting its top edge at (28, 28) makes it pass twice through that point too; the
// two pieces then share two points and overlap in the triangle (0, 0), (28, 28),
// (28, 5), which the mesh covered once and the loop's area twice (3145.5 against
// 3789.5). The first lobe test missed it (it looked for nesting, not overlap); every
// edge at a repeated point is now tested for the inside being on its own side.
TEST(ValidateRepair, FuzzMesherOverlappingPiecesSharingTwoPoints)
{
  DomainBuilder b("fuzz");
  b.add_loop({{28, 1}, {22, 0}, {0, 0}, {0, 0}, {0, 0}, {28, 28}, {28, 5}, {0, 0}, {0, 28}, {227, 28}},
             LoopKind::region, 0);
  Domain            d = b.build();
  ValidationOptions o;
  o.merge_duplicates = o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings = true;
  const std::string m = message_of<IntersectionError>([&] { repair(d, o); });
  EXPECT_TRUE(contains(m, "loop 0 passes twice through point")) << m;
  EXPECT_TRUE(contains(m, "wound twice")) << m;
}

// Found by fuzz_mesher (every repair but merging): the hole (7, 8) → (31, 8) → (8, 8)
// is flat, runs through the outer loop's vertex (8, 8) and on to (31, 8), outside the
// outer triangle (9, 31), (8, 8), (0, 0); its first vertex was inside, so the hole
// passed as inside and the mesh lacked the input point (31, 8). Every hole vertex is
// now located.
TEST(ValidateRepair, FuzzMesherFlatHolePokingOutThroughAVertex)
{
  DomainBuilder b("fuzz");
  b.add_loop({{9, 31}, {8, 8}, {0, 0}}, LoopKind::region, 0);
  b.add_loop({{7, 8}, {31, 8}, {8, 8}}, LoopKind::hole, 0);
  Domain            d = b.build();
  ValidationOptions o;
  o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings = true;
  try
    {
      repair(d, o);
      FAIL() << "accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_TRUE(dynamic_cast<const HoleOutsideError *>(&e) || dynamic_cast<const IntersectionError *>(&e))
          << e.what();
      EXPECT_TRUE(contains(e.what(), "hole loop 1") || contains(e.what(), "loop 1")) << e.what();
    }
}

// Found by fuzz_mesher with a random seed (every repair on; the input is
// tests/fuzz/regressions/mesher-hole-seed-on-a-constraint-split-at-a-rounded-crossing):
// the hole seed (0.25, 0.25) lies exactly on the constraint (0, 0) → (35, 35), which
// the crossing repair splits where (10, 96) → (49, 0) crosses it, at the rounded point
// (30.99212598425197, 30.992125984251967). The piece (0, 0) → that point passes 2e-17
// beside the seed, the seed passed as off every segment, and rounding decided which
// side was removed: the mesh kept a triangle over the seed. A seed within the repairs'
// tolerance of a segment is now on it, and rejected naming the input's segment.
TEST(ValidateRepair, FuzzMesherHoleSeedOnAConstraintSplitAtARoundedCrossing)
{
  DomainBuilder b("fuzz");
  b.add_loop({{0, 0}, {250, 0}, {250, 250}, {0, 250}}, LoopKind::region, 0);
  b.add_polyline(
      {{242, 0}, {189, 50}, {250, 14}, {250, 63}, {32, 0}, {41, 0}, {10, 96}, {49, 0}, {0, 0}, {35, 35}});
  b.add_hole_seed({0.25, 0.25});
  Domain            d = b.build();
  ValidationOptions o;
  o.merge_duplicates = o.drop_zero_length = o.split_on_segment = o.merge_overlaps = o.split_crossings = true;
  const std::string m = message_of<InputError>([&] { repair(d, o); });
  EXPECT_TRUE(contains(m, "hole seed 0 at (0.25, 0.25) lies on constraint segment 8")) << m;
}

// A seed a rounding error off a segment is on it; one clearly off is kept, on its side.
TEST(Validate, SeedsWithinTheToleranceOfASegmentAreOnIt)
{
  for (const double offset : {1e-15, 1e-13})
    {
      DomainBuilder b("near");
      b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
      b.add_polyline({{1, 1}, {3, 3}});
      b.add_hole_seed({2, 2 + offset});
      Domain d = b.build();
      EXPECT_TRUE(contains(message_of<InputError>([&] { validate(d); }), "lies on constraint segment 0"))
          << offset;
    }
  // 1e-6 off: the side is clear, the seed kept (and the mesh honours it, tested in
  // test_mesher.cpp).
  DomainBuilder b("off");
  b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
  b.add_polyline({{1, 1}, {3, 3}});
  b.add_hole_seed({2, 2 + 1e-6});
  Domain d = b.build();
  validate(d);
  EXPECT_EQ(d.hole_seeds.size(), 1u);
}
