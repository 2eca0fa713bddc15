// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the boundary node placement (§3.2, eqs. (3)–(4)).
#include <afd/core/errors.h>
#include <afd/pipeline/boundary_nodes.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

using namespace afd;

namespace
{
  /// h = c0 + c1·x, a smooth graded field.
  class LinearField : public SizeField
  {
  public:
    LinearField(double c0, double c1, double lo, double hi)
        : c0_(c0)
        , c1_(c1)
        , lo_(lo)
        , hi_(hi)
    {
    }
    double h(Point p) const override { return c0_ + c1_ * p.x; }
    double h_min() const override { return lo_; }
    double h_max() const override { return hi_; }

  private:
    double c0_, c1_, lo_, hi_;
  };

  class BrokenField : public SizeField
  {
  public:
    double h(Point p) const override { return p.x > 0.5 ? -1.0 : 0.1; }
    double h_min() const override { return 0.1; }
    double h_max() const override { return 0.1; }
  };

  Domain segment_domain(Point a, Point b)
  {
    Domain d;
    d.points   = {a, b};
    d.segments = {{0, 1, 7}};
    return d;
  }

  // The pieces of each segment chain from its a to its b through distinct nodes.
  void expect_chains(const Domain &d, const BoundaryNodes &nodes)
  {
    std::map<SegmentId, std::vector<BoundaryNodes::Piece>> by_segment;
    SegmentId                                              last = 0;
    for (const auto &p : nodes.pieces)
      {
        EXPECT_GE(p.segment, last) << "pieces not in segment order";
        last = p.segment;
        by_segment[p.segment].push_back(p);
      }
    ASSERT_EQ(by_segment.size(), d.segments.size());
    for (const auto &[s, pieces] : by_segment)
      {
        const Segment &sg = d.segments[s];
        EXPECT_EQ(pieces.front().a, sg.a);
        EXPECT_EQ(pieces.back().b, sg.b);
        const Point A = d.points[sg.a], B = d.points[sg.b];
        double      prev_t = 0.0;
        for (std::size_t k = 0; k < pieces.size(); ++k)
          {
            if (k > 0)
              {
                EXPECT_EQ(pieces[k].a, pieces[k - 1].b);
              }
            // Nodes run from a to b, strictly, and lie on the segment.
            const Point  q = nodes.points[pieces[k].b];
            const double t = dot(q - A, B - A) / squared_distance(A, B);
            EXPECT_GT(t, prev_t);
            EXPECT_NEAR(cross(B - A, q - A), 0.0, 1e-12 * squared_distance(A, B));
            prev_t = t;
            if (pieces[k].b != sg.b)
              {
                EXPECT_EQ(nodes.point_segment[pieces[k].b], s);
              }
          }
        EXPECT_NEAR(prev_t, 1.0, 0.0);
      }
  }
} // namespace

TEST(BoundaryNodes, UniformTenthGivesTenEqualPieces)
{
  const Domain        d     = segment_domain({0, 0}, {1, 0});
  const BoundaryNodes nodes = place_boundary_nodes(d, UniformSizeField(0.1));
  ASSERT_EQ(nodes.pieces.size(), 10u);
  ASSERT_EQ(nodes.points.size(), 11u);
  EXPECT_EQ(nodes.points[0], d.points[0]);
  EXPECT_EQ(nodes.points[1], d.points[1]);
  EXPECT_EQ(nodes.point_segment[0], invalid_index);
  EXPECT_EQ(nodes.point_segment[1], invalid_index);
  for (const auto &p : nodes.pieces)
    EXPECT_NEAR(distance(nodes.points[p.a], nodes.points[p.b]), 0.1, 1e-12);
  expect_chains(d, nodes);
}

TEST(BoundaryNodes, NonIntegerRatioRoundsToTheClosestCount)
{
  // L/h = 10.4 → 10 pieces of 0.104; 10.6 → 11 pieces.
  const Domain d = segment_domain({0, 0}, {1.04, 0});
  EXPECT_EQ(place_boundary_nodes(d, UniformSizeField(0.1)).pieces.size(), 10u);
  const Domain e = segment_domain({0, 0}, {1.06, 0});
  EXPECT_EQ(place_boundary_nodes(e, UniformSizeField(0.1)).pieces.size(), 11u);
}

TEST(BoundaryNodes, GradedFieldPiecesFollowH)
{
  // h grows from 0.01 to 1.01 along a segment of length 10, marched from either end.
  for (const bool reversed : {false, true})
    {
      const Domain        d = reversed ? segment_domain({10, 0}, {0, 0}) : segment_domain({0, 0}, {10, 0});
      const LinearField   field(0.01, 0.1, 0.01, 1.01);
      const BoundaryNodes nodes = place_boundary_nodes(d, field);
      expect_chains(d, nodes);
      EXPECT_GT(nodes.pieces.size(), 40u);
      for (const auto &p : nodes.pieces)
        {
          const Point  a = nodes.points[p.a], b = nodes.points[p.b];
          const double ratio = distance(a, b) / field.h(0.5 * (a + b));
          EXPECT_GE(ratio, 0.8);
          EXPECT_LE(ratio, 1.25);
        }
    }
}

TEST(BoundaryNodes, DensityFieldOnAnOblique)
{
  const DensitySizeField field({{{0, 0}, 0.02}, {{3, 4}, 0.3}, {{3, 0}, 0.1}, {{0, 4}, 0.2}});
  const Domain           d     = segment_domain({0, 0}, {3, 4});
  const BoundaryNodes    nodes = place_boundary_nodes(d, field);
  expect_chains(d, nodes);
  for (const auto &p : nodes.pieces)
    {
      const Point  a = nodes.points[p.a], b = nodes.points[p.b];
      const double ratio = distance(a, b) / field.h(0.5 * (a + b));
      EXPECT_GE(ratio, 0.8);
      EXPECT_LE(ratio, 1.25);
    }
}

TEST(BoundaryNodes, ShortSegmentGetsNoInteriorNode)
{
  const Domain        d     = segment_domain({0, 0}, {0.01, 0.01});
  const BoundaryNodes nodes = place_boundary_nodes(d, UniformSizeField(1.0));
  ASSERT_EQ(nodes.pieces.size(), 1u);
  EXPECT_EQ(nodes.points.size(), 2u);
  EXPECT_EQ(nodes.pieces[0].a, 0u);
  EXPECT_EQ(nodes.pieces[0].b, 1u);
}

TEST(BoundaryNodes, SharedSegmentIsDiscretisedOnce)
{
  // Two unit squares side by side: the edge x = 1 belongs to both loops.
  DomainBuilder builder;
  builder.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, LoopKind::region, 1);
  builder.add_loop({{1, 0}, {2, 0}, {2, 1}, {1, 1}}, LoopKind::region, 2);
  const Domain d = builder.build();
  ASSERT_EQ(d.points.size(), 6u);
  ASSERT_EQ(d.segments.size(), 7u);
  const BoundaryNodes nodes = place_boundary_nodes(d, UniformSizeField(0.25));
  expect_chains(d, nodes);
  EXPECT_EQ(nodes.pieces.size(), 7u * 4u);
  EXPECT_EQ(nodes.points.size(), 6u + 7u * 3u);
  std::set<std::pair<VertexId, VertexId>> edges;
  for (const auto &p : nodes.pieces)
    EXPECT_TRUE(edges.insert({std::min(p.a, p.b), std::max(p.a, p.b)}).second) << "piece listed twice";
  for (std::size_t i = 0; i < d.points.size(); ++i)
    EXPECT_EQ(nodes.points[i], d.points[i]);
}

TEST(BoundaryNodes, BudgetNamesTheSegment)
{
  Domain d = segment_domain({0, 0}, {1, 0});
  d.points.push_back({5, 0});
  d.segments.push_back({1, 2, 0});
  // Segment 0 needs 10 nodes, segment 1 needs 40.
  EXPECT_EQ(place_boundary_nodes(d, UniformSizeField(0.1), {40}).pieces.size(), 50u);
  // Caught before marching (h_max bounds the count) and while marching (loose h_max).
  for (const double h_max_bound : {0.1, 10.0})
    try
      {
        place_boundary_nodes(d, LinearField(0.1, 0.0, 0.01, h_max_bound), {20});
        FAIL() << "budget not enforced";
      }
    catch (const BudgetError &e)
      {
        EXPECT_NE(std::string(e.what()).find("segment 1"), std::string::npos) << e.what();
      }
}

TEST(BoundaryNodes, BadSizeFieldValueIsReported)
{
  const Domain d = segment_domain({0, 0}, {1, 0});
  EXPECT_THROW(place_boundary_nodes(d, BrokenField()), SizeFieldError);
}
