// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of DomainBuilder and the Domain's loop bookkeeping (geometry.cpp).
#include <afd/core/errors.h>
#include <afd/domain/geometry.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace afd;

TEST(DomainBuilder, MergesEqualPointsAndStoresSharedSegmentsOnce)
{
  DomainBuilder b("two.json");
  b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1, {5});
  b.add_loop({{1, 0}, {2, 0}, {2, 1}, {1, 1}}, LoopKind::region, 2, {0, 0, 0, 7});
  const Domain d = b.build();
  EXPECT_EQ(d.points.size(), 6u);
  EXPECT_EQ(d.segments.size(), 7u); // the interface x = 1 once
  ASSERT_EQ(d.loops.size(), 2u);
  EXPECT_EQ(d.loops[1].region_id, 2);
  // The shared side keeps the first loop's provenance and its non-zero marker.
  int n_interface = 0;
  for (std::size_t s = 0; s < d.segments.size(); ++s)
    if (d.points[d.segments[s].a].x == 1 && d.points[d.segments[s].b].x == 1)
      {
        ++n_interface;
        EXPECT_EQ(d.segments[s].marker, 5);
        EXPECT_EQ(d.segment_loop[s], 0);
      }
  EXPECT_EQ(n_interface, 1);
  EXPECT_EQ(d.source, "two.json");
  EXPECT_EQ(d.segment_loop.size(), d.segments.size());
  EXPECT_EQ(d.segment_index.size(), d.segments.size());
  EXPECT_EQ(d.point_line.size(), d.points.size());
}

TEST(DomainBuilder, NormalisesOrientationAndSaysSo)
{
  DomainBuilder b;
  b.add_loop({{0, 0}, {0, 4}, {4, 4}, {4, 0}}, LoopKind::region, 0); // clockwise region
  b.add_loop({{1, 1}, {2, 1}, {2, 2}, {1, 2}}, LoopKind::hole, 0);   // counter-clockwise hole
  const Domain d = b.build();
  EXPECT_GT(d.loop_signed_area(0), 0.0);
  EXPECT_LT(d.loop_signed_area(1), 0.0);
  EXPECT_EQ(b.repairs().size(), 2u);
  EXPECT_DOUBLE_EQ(d.area_from_loops(), 15.0);
}

TEST(DomainBuilder, DropsRepeatedPointsAndTheClosingPoint)
{
  DomainBuilder b;
  b.add_loop({{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 0}}, LoopKind::region, 0);
  const Domain d = b.build();
  EXPECT_EQ(d.loops[0].vertices.size(), 3u);
  EXPECT_EQ(d.segments.size(), 3u);
  ASSERT_EQ(b.repairs().size(), 1u);
  EXPECT_NE(b.repairs()[0].what.find("repeated point"), std::string::npos);
}

TEST(DomainBuilder, RejectsDegenerateLoopsAndNonFinitePoints)
{
  DomainBuilder b("bad.json");
  EXPECT_THROW(b.add_loop({{0, 0}, {1, 0}, {0, 0}}, LoopKind::region, 0, {}, 4), UnclosedLoopError);
  try
    {
      b.add_point({std::nan(""), 0}, 7);
      FAIL();
    }
  catch (const NonFiniteError &e)
    {
      EXPECT_EQ(e.location().line, 7);
      EXPECT_NE(std::string(e.what()).find("bad.json:7"), std::string::npos);
    }
  EXPECT_THROW(b.add_polyline({{0, 0}, {0, 0}}), ParseError);
}

TEST(DomainBuilder, PolylinesAndPslgSegments)
{
  DomainBuilder b;
  b.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 0);
  b.add_polyline({{1, 1}, {2, 2}, {3, 1}}, 9);
  const VertexId p = b.add_point({0.5, 3}, 3);
  EXPECT_EQ(b.add_point({0.5, 3}), p);
  EXPECT_EQ(b.add_point({-0.0, 0.0}), 0u); // -0 is 0
  b.add_segment(p, 3, 2, 11);
  const Domain d = b.build();
  ASSERT_EQ(d.segments.size(), 7u);
  EXPECT_EQ(d.segments[4].marker, 9);
  EXPECT_EQ(d.segment_loop[4], -1);
  EXPECT_EQ(d.segment_index[5], 1);
  EXPECT_EQ(d.segment_index[6], 11);
  EXPECT_EQ(d.point_line[p], 3);
}

TEST(Domain, AreaFromNestedLoops)
{
  // Region 0: [0,10]² with a hole [1,9]²; inside the hole an island, region 1
  // [2,8]², with its own hole [3,7]².
  DomainBuilder b;
  b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
  b.add_loop({{1, 1}, {9, 1}, {9, 9}, {1, 9}}, LoopKind::hole, 0);
  b.add_loop({{2, 2}, {8, 2}, {8, 8}, {2, 8}}, LoopKind::region, 1);
  b.add_loop({{3, 3}, {7, 3}, {7, 7}, {3, 7}}, LoopKind::hole, 0);
  const Domain d = b.build();
  EXPECT_DOUBLE_EQ(d.area_from_loops(), (100.0 - 64.0) + (36.0 - 16.0));

  // A region loop inside a region loop (a sub-domain): the total stays the outer area.
  DomainBuilder c;
  c.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
  c.add_loop({{2, 2}, {8, 2}, {8, 8}, {2, 8}}, LoopKind::region, 1);
  EXPECT_DOUBLE_EQ(c.build().area_from_loops(), 100.0);
}
