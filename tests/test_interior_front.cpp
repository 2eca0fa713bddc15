// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the advancing front of points (interior_front.cpp, §3.3, eq. (5)).
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/interior_front.h>
#include <afd/pipeline/triangulation.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <cmath>

namespace afd
{
  namespace
  {
    /// The boundary triangulation of a domain with every enclosed component labelled
    /// `region` (the pipeline does the same through its fill rule).
    Triangulation boundary_triangulation(const Domain &d, const SizeField &size, int region)
    {
      const BoundaryNodes bn = place_boundary_nodes(d, size);
      BoundingBox         box;
      for (const Point &p : bn.points)
        box.add(p);
      Triangulation cdt(box, bn.points.size());
      const auto    ids = cdt.insert_points(bn.points);
      for (const auto &piece : bn.pieces)
        cdt.insert_constraint(ids[piece.a], ids[piece.b], piece.segment);
      std::vector<int> depth;
      const auto       comp = cdt.components(&depth);
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t))
          cdt.set_label(t, depth[comp[t]] % 2 == 1 ? region : Triangulation::no_label);
      return cdt;
    }

    Domain square_with_hole(bool hole)
    {
      DomainBuilder b("test");
      b.add_loop({{0, 0}, {2, 0}, {2, 2}, {0, 2}}, LoopKind::region, 0);
      if (hole)
        b.add_loop({{0.6, 0.6}, {1.4, 0.6}, {1.4, 1.4}, {0.6, 1.4}}, LoopKind::hole, 0);
      return b.build();
    }
  } // namespace

  TEST(InteriorFront, UniformFieldGivesLatticeDensityAndSpacing)
  {
    const double           h = 0.1;
    const UniformSizeField size(h);
    const Domain           d   = square_with_hole(false);
    const Triangulation    cdt = boundary_triangulation(d, size, 0);
    FrontOptions           opt;
    const auto             nodes = generate_interior_nodes(cdt, size, opt);
    // A triangular lattice of edge h has one node per (√3/2) h² of area.
    const double expected = (2.0 - h) * (2.0 - h) / (0.8660254 * h * h);
    EXPECT_GT(nodes.size(), 0.85 * expected);
    EXPECT_LT(nodes.size(), 1.15 * expected);
    double min_d = 1e9;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      {
        EXPECT_GT(nodes[i].x, 0.0);
        EXPECT_LT(nodes[i].x, 2.0);
        EXPECT_GT(nodes[i].y, 0.0);
        EXPECT_LT(nodes[i].y, 2.0);
        for (std::size_t j = i + 1; j < nodes.size(); ++j)
          min_d = std::min(min_d, distance(nodes[i], nodes[j]));
      }
    // Merging moves nodes to averages, so the spacing rule holds up to a factor.
    EXPECT_GT(min_d, 0.4 * h);
  }

  TEST(InteriorFront, NoNodeInsideAHoleOrTooCloseToTheBoundary)
  {
    const double           h = 0.1;
    const UniformSizeField size(h);
    const Domain           d     = square_with_hole(true);
    const Triangulation    cdt   = boundary_triangulation(d, size, 3);
    const auto             nodes = generate_interior_nodes(cdt, size, FrontOptions{});
    ASSERT_FALSE(nodes.empty());
    for (const Point &p : nodes)
      {
        const bool in_hole = p.x > 0.6 && p.x < 1.4 && p.y > 0.6 && p.y < 1.4;
        EXPECT_FALSE(in_hole) << p.x << ' ' << p.y;
        // Distance to the hole's boundary and to the outer boundary.
        const double dx = std::max({0.6 - p.x, p.x - 1.4, 0.0}), dy = std::max({0.6 - p.y, p.y - 1.4, 0.0});
        EXPECT_GT(std::hypot(dx, dy), 0.3 * h);
        EXPECT_GT(std::min({p.x, p.y, 2 - p.x, 2 - p.y}), 0.3 * h);
      }
  }

  TEST(InteriorFront, GradedFieldFollowsTheSizes)
  {
    // h grows linearly from 0.05 at x = 0 to 0.25 at x = 2: more nodes on the left.
    class Linear : public SizeField
    {
    public:
      double h(Point p) const override { return 0.05 + 0.1 * p.x; }
      double h_min() const override { return 0.05; }
      double h_max() const override { return 0.25; }
    } size;
    const Domain        d     = square_with_hole(false);
    const Triangulation cdt   = boundary_triangulation(d, size, 0);
    const auto          nodes = generate_interior_nodes(cdt, size, FrontOptions{});
    std::size_t         left = 0, right = 0;
    for (const Point &p : nodes)
      (p.x < 1.0 ? left : right)++;
    EXPECT_GT(left, 3 * right);
  }
  // Regression: with the candidate of eq. (5) a zig-zag perturbation of a row grows by
  // about 1.75 per layer, so the lattice of a uniform field melted ~50 layers from the
  // boundary (unit square, 141k triangles: mean f_T 0.066, 577k: 0.113). The
  // equal-legs candidate (FrontOptions::equal_legs) keeps the rows to the centre.
  TEST(InteriorFront, RowsStayRegularFarFromTheBoundary)
  {
    const Domain           square = test::rectangle_domain();
    const UniformSizeField size(0.005); // 100 layers from each side to the centre
    MeshOptions            options;
    options.front.equal_legs = true;
    const MeshResult stable  = Mesher(square, options).generate(size);
    test::expect_valid(stable.mesh, square);
    options.front.equal_legs = false;
    const MeshResult paper   = Mesher(square, options).generate(size);
    test::expect_valid(paper.mesh, square);
    EXPECT_LT(stable.quality.triangles.mean, 0.02);
    EXPECT_GT(stable.quality.min_angle_deg, 35.0);
    EXPECT_LT(stable.quality.triangles.mean, 0.5 * paper.quality.triangles.mean);
  }

} // namespace afd
