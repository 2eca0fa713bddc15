// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Robustness properties of the whole pipeline: the mesh of a mapped input is the map of
// the mesh (rotation by multiples of 90°, translation by 2^27, scaling by 2^±30,
// permutation of the input vertices), the same input gives the same mesh bit for bit,
// and hard but valid inputs (tiny angles, loops touching at a vertex, nested islands,
// collinear runs, large size ratios, far-off or tiny coordinates) are meshed validly.
//
// The maps are exact in floating point (dyadic coordinates, powers of two), so any
// difference between the two meshes comes from the mesher, not from the test.
#include <afd/core/errors.h>
#include <afd/domain/validate.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <typeindex>
#include <vector>

namespace afd
{
  namespace
  {
    using Map = std::function<Point(Point)>;

    /// Outline of a plate with a notch and a square hole, all coordinates dyadic.
    std::vector<Point> outer_points()
    {
      return {{0, 0}, {4, 0}, {4, 1.5}, {3, 1.5}, {3, 2.5}, {4, 2.5}, {4, 4}, {0, 4}, {0, 2.25}};
    }
    std::vector<Point> hole_points()
    {
      return {{1, 1}, {1, 2}, {2, 2}, {2, 1}};
    }

    Domain plate(const Map &f)
    {
      DomainBuilder      b("plate");
      std::vector<Point> outer = outer_points(), hole = hole_points();
      for (Point &p : outer)
        p = f(p);
      for (Point &p : hole)
        p = f(p);
      b.add_loop(outer, LoopKind::region, 0, {1});
      b.add_loop(hole, LoopKind::hole, 0, {2});
      return b.build();
    }

    /// The same plate as a PSLG whose points are listed in the order `order` (a
    /// permutation of outer then hole points) and whose segments are listed in the
    /// order `segment_order`, those with `flip` set running backwards.
    Domain plate_pslg(const std::vector<std::size_t> &order,
                      const std::vector<std::size_t> &segment_order = {}, const std::vector<bool> &flip = {})
    {
      std::vector<Point> all     = outer_points();
      const std::size_t  n_outer = all.size();
      for (Point p : hole_points())
        all.push_back(p);
      DomainBuilder         b("plate.poly");
      std::vector<VertexId> id(all.size());
      for (std::size_t i : order)
        id[i] = b.add_point(all[i]);
      struct Piece
      {
        VertexId a, b;
        int      marker;
      };
      std::vector<Piece> pieces;
      for (std::size_t i = 0; i < n_outer; ++i)
        pieces.push_back({id[i], id[(i + 1) % n_outer], 1});
      for (std::size_t i = 0; i < all.size() - n_outer; ++i)
        pieces.push_back({id[n_outer + i], id[n_outer + (i + 1) % (all.size() - n_outer)], 2});
      for (std::size_t k = 0; k < pieces.size(); ++k)
        {
          const std::size_t i = segment_order.empty() ? k : segment_order[k];
          const Piece       p = pieces[i];
          if (!flip.empty() && flip[i])
            b.add_segment(p.b, p.a, p.marker, static_cast<int>(k));
          else
            b.add_segment(p.a, p.b, p.marker, static_cast<int>(k));
        }
      b.add_hole_seed({1.5, 1.5});
      b.set_fill_rule(FillRule::exterior);
      return b.build();
    }

    /// The plate with its loops starting at vertex `shift` of their point lists.
    Domain plate_shifted(std::size_t shift)
    {
      std::vector<Point> outer = outer_points(), hole = hole_points();
      std::rotate(outer.begin(), outer.begin() + shift % outer.size(), outer.end());
      std::rotate(hole.begin(), hole.begin() + shift % hole.size(), hole.end());
      DomainBuilder b("plate");
      b.add_loop(outer, LoopKind::region, 0, {1});
      b.add_loop(hole, LoopKind::hole, 0, {2});
      return b.build();
    }

    MeshResult mesh_of(Domain d, double h)
    {
      const Mesher mesher(std::move(d));
      MeshResult   r = mesher.generate(UniformSizeField(h));
      test::expect_valid(r.mesh, mesher.domain());
      return r;
    }

    /// Expects `b` to be `a` mapped by f: same counts, every point of a mapped onto a
    /// point of b, and the same triangles as vertex sets. Points match within rel ×
    /// diagonal, or a few units in the last place of the largest coordinate when that
    /// is coarser: far from the origin (2^27) a coordinate of b cannot hold more, and
    /// the mesher maps its canonical mesh back with one rounded addition.
    void expect_same_up_to(const Mesh &a, const Mesh &b, const Map &f, double rel = 1e-9)
    {
      ASSERT_EQ(a.n_vertices(), b.n_vertices());
      ASSERT_EQ(a.n_triangles(), b.n_triangles());
      BoundingBox box;
      for (Point p : b.points)
        box.add(p);
      const double big =
          std::max({std::abs(box.lo.x), std::abs(box.lo.y), std::abs(box.hi.x), std::abs(box.hi.y)});
      const double tol = std::max(rel * box.diagonal(), 4.0 * big * std::numeric_limits<double>::epsilon());
      // Match by a grid of cells of size ≥ 2 tol: a point's match is in its cell or a
      // neighbour.
      const double cell = std::max(4.0 * tol, box.diagonal() / std::sqrt(double(b.n_vertices()) + 1.0));
      std::map<std::pair<long, long>, std::vector<VertexId>> grid;
      auto                                                   key = [&](Point p) {
        return std::pair<long, long>{long(std::floor((p.x - box.lo.x) / cell)),
                                     long(std::floor((p.y - box.lo.y) / cell))};
      };
      for (VertexId v = 0; v < b.n_vertices(); ++v)
        grid[key(b.points[v])].push_back(v);
      std::vector<VertexId> match(a.n_vertices(), invalid_index);
      std::size_t           n_unmatched = 0;
      for (VertexId v = 0; v < a.n_vertices(); ++v)
        {
          const Point p    = f(a.points[v]);
          const auto  k    = key(p);
          double      best = tol;
          for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy)
              if (auto it = grid.find({k.first + dx, k.second + dy}); it != grid.end())
                for (VertexId w : it->second)
                  if (const double dist = distance(p, b.points[w]); dist <= best)
                    best = dist, match[v] = w;
          n_unmatched += match[v] == invalid_index;
        }
      ASSERT_EQ(n_unmatched, 0u) << "points of the first mesh without a counterpart in the second";
      std::set<std::array<VertexId, 3>> tb;
      for (TriangleId t = 0; t < b.n_triangles(); ++t)
        {
          std::array<VertexId, 3> tri{b.triangles[3 * t], b.triangles[3 * t + 1], b.triangles[3 * t + 2]};
          std::sort(tri.begin(), tri.end());
          tb.insert(tri);
        }
      std::size_t n_missing = 0;
      for (TriangleId t = 0; t < a.n_triangles(); ++t)
        {
          std::array<VertexId, 3> tri{match[a.triangles[3 * t]], match[a.triangles[3 * t + 1]],
                                      match[a.triangles[3 * t + 2]]};
          std::sort(tri.begin(), tri.end());
          n_missing += tb.count(tri) == 0;
        }
      EXPECT_EQ(n_missing, 0u) << "triangles of the first mesh not in the second";
    }

    /// Expects the same figures: the mesher measures quality and size conformity in
    /// its canonical frame, so exact maps of the input give them bit for bit.
    void expect_same_figures(const MeshResult &a, const MeshResult &b)
    {
      EXPECT_EQ(a.n_boundary_nodes, b.n_boundary_nodes);
      EXPECT_EQ(a.n_interior_nodes, b.n_interior_nodes);
      EXPECT_EQ(a.quality.triangles.n, b.quality.triangles.n);
      EXPECT_EQ(a.quality.triangles.min, b.quality.triangles.min);
      EXPECT_EQ(a.quality.triangles.mean, b.quality.triangles.mean);
      EXPECT_EQ(a.quality.triangles.max, b.quality.triangles.max);
      EXPECT_EQ(a.quality.min_angle_deg, b.quality.min_angle_deg);
      EXPECT_EQ(a.quality.max_angle_deg, b.quality.max_angle_deg);
      EXPECT_EQ(a.quality.histogram, b.quality.histogram);
      EXPECT_EQ(a.conformity.median, b.conformity.median);
      EXPECT_EQ(a.conformity.share_in_range, b.conformity.share_in_range);
    }

    /// Boundary edges by input segment, marker and mapped end points (as a set).
    std::set<std::tuple<SegmentId, int, double, double, double, double>> boundary_of(const Mesh &m,
                                                                                     const Map  &f)
    {
      std::set<std::tuple<SegmentId, int, double, double, double, double>> out;
      for (const BoundaryEdge &e : m.boundary_edges)
        {
          const Point a = f(m.points[e.a]), b = f(m.points[e.b]);
          out.emplace(e.segment, e.marker, a.x, a.y, b.x, b.y);
        }
      return out;
    }

    const double h_plate = 0.2;
  } // namespace

  TEST(Robustness, SameInputSameMeshBitForBit)
  {
    const MeshResult a = mesh_of(plate([](Point p) { return p; }), h_plate);
    const MeshResult b = mesh_of(plate([](Point p) { return p; }), h_plate);
    ASSERT_EQ(a.mesh.points.size(), b.mesh.points.size());
    for (std::size_t i = 0; i < a.mesh.points.size(); ++i)
      {
        // Bitwise: == would also accept -0.0 for 0.0.
        EXPECT_EQ(std::memcmp(&a.mesh.points[i], &b.mesh.points[i], sizeof(Point)), 0) << "point " << i;
      }
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    EXPECT_EQ(a.mesh.triangle_region, b.mesh.triangle_region);
  }

  TEST(Robustness, CoCircularGridIsDeterministic)
  {
    // A square whose boundary nodes and interior grid are all co-circular in fours: the
    // Delaunay triangulation is not unique, the mesh must still be the same each time.
    auto make = [] {
      DomainBuilder b("grid");
      b.add_loop({{0, 0}, {8, 0}, {8, 8}, {0, 8}}, LoopKind::region, 0);
      for (int i = 1; i < 8; ++i)
        for (int j = 1; j < 8; ++j)
          b.add_point({double(i), double(j)});
      return b.build();
    };
    const MeshResult a = mesh_of(make(), 1.0), b = mesh_of(make(), 1.0);
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    ASSERT_EQ(a.mesh.points.size(), b.mesh.points.size());
    for (std::size_t i = 0; i < a.mesh.points.size(); ++i)
      EXPECT_TRUE(a.mesh.points[i] == b.mesh.points[i]) << "point " << i;
  }

  TEST(Robustness, RotationByQuarterTurns)
  {
    const MeshResult a = mesh_of(plate([](Point p) { return p; }), h_plate);
    for (int k = 1; k < 4; ++k)
      {
        const Map f = [k](Point p) {
          for (int i = 0; i < k; ++i)
            p = {-p.y, p.x}; // exact
          return p;
        };
        SCOPED_TRACE("rotation by " + std::to_string(90 * k) + " degrees");
        const MeshResult b = mesh_of(plate(f), h_plate);
        expect_same_up_to(a.mesh, b.mesh, f, 0.0); // a quarter turn is exact: the same points
        expect_same_figures(a, b);
        EXPECT_EQ(boundary_of(a.mesh, f), boundary_of(b.mesh, [](Point p) { return p; }));
      }
  }

  TEST(Robustness, TranslationBy2To27)
  {
    const double     t = std::ldexp(1.0, 27);
    const Map        f = [t](Point p) { return Point{p.x + t, p.y - t}; };
    const MeshResult a = mesh_of(plate([](Point p) { return p; }), h_plate);
    const MeshResult b = mesh_of(plate(f), h_plate);
    expect_same_up_to(a.mesh, b.mesh, f);
    expect_same_figures(a, b);
    EXPECT_EQ(b.domain_area, a.domain_area); // measured in the canonical frame
  }

  TEST(Robustness, ScalingBy2ToPlusMinus30)
  {
    const MeshResult a = mesh_of(plate([](Point p) { return p; }), h_plate);
    for (int e : {30, -30})
      {
        const double s = std::ldexp(1.0, e);
        const Map    f = [s](Point p) { return s * p; };
        SCOPED_TRACE("scaling by 2^" + std::to_string(e));
        const MeshResult b = mesh_of(plate(f), s * h_plate);
        expect_same_up_to(a.mesh, b.mesh, f, 0.0); // a power of two is exact: the same points
        expect_same_figures(a, b);
        EXPECT_EQ(b.domain_area, s * s * a.domain_area);
      }
  }

  TEST(Robustness, PermutationOfInputVertices)
  {
    std::vector<std::size_t> order(outer_points().size() + hole_points().size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    const MeshResult a = mesh_of(plate_pslg(order), h_plate);
    std::mt19937     rng(3);
    for (int trial = 0; trial < 3; ++trial)
      {
        std::shuffle(order.begin(), order.end(), rng);
        SCOPED_TRACE("permutation " + std::to_string(trial));
        const MeshResult b = mesh_of(plate_pslg(order), h_plate);
        expect_same_up_to(
            a.mesh, b.mesh, [](Point p) { return p; }, 0.0);
        expect_same_figures(a, b);
      }
  }

  TEST(Robustness, PermutationAndReversalOfInputSegments)
  {
    std::vector<std::size_t> order(outer_points().size() + hole_points().size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    const Domain             d0 = plate_pslg(order);
    const MeshResult         a  = mesh_of(d0, h_plate);
    std::vector<std::size_t> segments(d0.segments.size());
    std::iota(segments.begin(), segments.end(), std::size_t(0));
    std::mt19937 rng(11);
    for (int trial = 0; trial < 3; ++trial)
      {
        std::shuffle(order.begin(), order.end(), rng);
        std::shuffle(segments.begin(), segments.end(), rng);
        std::vector<bool> flip(segments.size());
        for (std::size_t i = 0; i < flip.size(); ++i)
          flip[i] = (rng() & 1) != 0;
        SCOPED_TRACE("permutation " + std::to_string(trial));
        const MeshResult b = mesh_of(plate_pslg(order, segments, flip), h_plate);
        expect_same_up_to(
            a.mesh, b.mesh, [](Point p) { return p; }, 0.0);
        expect_same_figures(a, b);
        // Boundary edges follow their own input segment's direction.
        const Domain d = plate_pslg(order, segments, flip);
        for (const BoundaryEdge &e : b.mesh.boundary_edges)
          {
            const Segment &s = d.segments[e.segment];
            const Point    p = d.points[s.a], q = d.points[s.b];
            EXPECT_GT(dot(b.mesh.points[e.b] - b.mesh.points[e.a], q - p), 0.0) << "segment " << e.segment;
          }
      }
  }

  TEST(Robustness, LoopStartingVertex)
  {
    const MeshResult a = mesh_of(plate_shifted(0), h_plate);
    for (std::size_t shift : {1u, 3u, 7u})
      {
        SCOPED_TRACE("loops start at vertex " + std::to_string(shift));
        const MeshResult b = mesh_of(plate_shifted(shift), h_plate);
        expect_same_up_to(
            a.mesh, b.mesh, [](Point p) { return p; }, 0.0);
        expect_same_figures(a, b);
      }
  }

  TEST(Robustness, FrameIsExactAndCanonical)
  {
    // Dyadic input: the frame translates to the box centre and scales by 2^-2 (the
    // box is 4 wide), every input point maps there and back bit for bit.
    const Mesher m(plate([](Point p) { return Point{p.x + 1024, p.y - 64}; }));
    EXPECT_EQ(m.frame().origin.x, 1026.0);
    EXPECT_EQ(m.frame().origin.y, -62.0);
    EXPECT_EQ(m.frame().exponent, 2);
    for (const Point &p : m.domain().points)
      {
        const Point q = m.frame().to_canonical(p);
        EXPECT_LE(std::max(std::abs(q.x), std::abs(q.y)), 1.0);
        EXPECT_TRUE(m.frame().to_input(q) == p);
      }
    // 0.1 - 2 is not exact: no translation on that axis, the domain stays as given.
    DomainBuilder b("decimal");
    b.add_loop({{0.1, 0}, {3.9, 0}, {3.9, 4}, {0.1, 4}}, LoopKind::region, 0);
    const Mesher decimal(b.build());
    EXPECT_EQ(decimal.frame().origin.x, 0.0);
    EXPECT_EQ(decimal.frame().origin.y, 2.0);
    // Every quarter turn of the input picks the same canonical image.
    for (int k = 1; k < 4; ++k)
      {
        const Mesher turned(plate([k](Point p) {
          for (int i = 0; i < k; ++i)
            p = {-p.y, p.x};
          return p;
        }));
        const Mesher plain(plate([](Point p) { return p; }));
        EXPECT_EQ((plain.frame().quarter_turns + 4 - turned.frame().quarter_turns) % 4, k) << k;
      }
  }

  // ----- hard but valid inputs ------------------------------------------------------------

  TEST(Robustness, TinyAngleBetweenInputSegments)
  {
    // A wedge of 0.5 degrees at the origin: the angle is kept, the mesh is valid.
    const double  a = 0.5 * M_PI / 180.0;
    DomainBuilder b("wedge");
    b.add_loop({{0, 0}, {10, 0}, {10 * std::cos(a), 10 * std::sin(a)}}, LoopKind::region, 0);
    const MeshResult r = mesh_of(b.build(), 0.5);
    EXPECT_GT(r.mesh.n_triangles(), 0u);
  }

  TEST(Robustness, LoopsTouchingAtAVertexAndNestedIslands)
  {
    DomainBuilder b("nested");
    b.add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, LoopKind::region, 0);
    b.add_loop({{2, 2}, {8, 2}, {8, 8}, {2, 8}}, LoopKind::hole, 0);
    b.add_loop({{3, 3}, {7, 3}, {7, 7}, {3, 7}}, LoopKind::region, 1); // island in the hole
    b.add_loop({{4, 4}, {5, 4}, {5, 5}, {4, 5}}, LoopKind::hole, 0);   // hole in the island
    b.add_loop({{5, 5}, {6, 5}, {6, 6}, {5, 6}}, LoopKind::hole, 0);   // touches it at (5, 5)
    const Domain     d = b.build();
    const MeshResult r = mesh_of(d, 0.4);
    EXPECT_NEAR(r.mesh.total_area(), 100 - 36 + 16 - 1 - 1, 1e-9);
  }

  TEST(Robustness, CollinearRunsAndLargeSizeRatio)
  {
    // A long strip whose bottom side is given as 200 collinear pieces of 1e-3, meshed
    // at h = 5: a size ratio of 5000 inside one domain.
    std::vector<Point> pts;
    for (int i = 0; i <= 200; ++i)
      pts.push_back({i * 1e-3, 0});
    pts.push_back({50, 0});
    pts.push_back({50, 20});
    pts.push_back({0, 20});
    DomainBuilder b("strip");
    b.add_loop(pts, LoopKind::region, 0);
    const Domain     d = b.build();
    const MeshResult r = mesh_of(d, 5.0);
    EXPECT_NEAR(r.mesh.total_area(), 1000.0, 1e-6);
  }

  TEST(Robustness, FarOffAndTinyCoordinates)
  {
    // Offsets of 10^8 (and of 10^-4 at scale 10^-12: the same relative offset) are
    // meshed in the canonical frame, near the origin and at unit size.
    const std::vector<std::pair<double, double>> cases{
        {0.0, 1e-12}, {0.0, 1e12}, {1e8, 1.0}, {1e8 * 1e-12, 1e-12}};
    for (auto [offset, scale] : cases)
      {
        SCOPED_TRACE("offset " + std::to_string(offset) + ", scale " + std::to_string(scale));
        const Map        f = [o = offset, s = scale](Point p) { return Point{o + s * p.x, o + s * p.y}; };
        const MeshResult r = mesh_of(plate(f), scale * h_plate);
        EXPECT_NEAR(r.mesh.total_area(), (16.0 - 1.0 - 1.0) * scale * scale, 1e-6 * 16.0 * scale * scale);
      }
  }
} // namespace afd

// ----- bad input the mesher finds (seeds, sizes, budgets): the exact type, the item ----

namespace afd
{
  namespace
  {
    struct MesherBadCase
    {
      const char              *name;
      std::function<void()>    run;
      std::type_index          type;
      std::vector<std::string> parts;
    };

    Domain square_with_seeds(const std::vector<RegionSeed> &seeds, const std::vector<Point> &holes = {})
    {
      DomainBuilder b("seeds.poly");
      for (Point p : {Point{0, 0}, Point{4, 0}, Point{4, 4}, Point{0, 4}, Point{2, 0}, Point{2, 4}})
        b.add_point(p);
      // Two squares side by side (ids 0 1 4 ... ): the outline and the middle line.
      const std::vector<std::pair<VertexId, VertexId>> sides{{0, 4}, {4, 1}, {1, 2}, {2, 5},
                                                             {5, 3}, {3, 0}, {4, 5}};
      int                                              k = 0;
      for (auto [a, c] : sides)
        b.add_segment(a, c, 1, k++);
      for (const RegionSeed &s : seeds)
        b.add_region_seed(s.point, s.region_id);
      for (Point h : holes)
        b.add_hole_seed(h);
      b.set_fill_rule(FillRule::exterior);
      return b.build();
    }

    void mesh_square_with_seeds(const std::vector<RegionSeed> &seeds, const std::vector<Point> &holes = {})
    {
      const Mesher m(square_with_seeds(seeds, holes));
      m.generate(UniformSizeField(1.0));
    }

    /// A size field that is fine except in one corner, where it returns `value`.
    class BadCornerField : public SizeField
    {
    public:
      explicit BadCornerField(double value)
          : value_(value)
      {
      }
      double h(Point p) const override { return p.x > 3.5 && p.y > 3.5 ? value_ : 0.5; }
      double h_min() const override { return 0.5; }
      double h_max() const override { return 0.5; }

    private:
      double value_;
    };

    std::vector<MesherBadCase> mesher_bad_cases()
    {
      using V          = std::vector<std::string>;
      const double nan = std::nan("");
      return {
          {"RegionSeedOutsideTheDomain",
           [] {
             mesh_square_with_seeds({{{1, 1}, 1}, {{5, 1}, 2}});
           },
           typeid(InputError), V{"seeds.poly", "region seed 1 at (5, 1)", "region 2", "outside the domain"}},
          {"ConflictingRegionSeeds",
           [] {
             mesh_square_with_seeds({{{1, 1}, 1}, {{3, 1}, 2}, {{1, 3}, 3}});
           },
           typeid(InputError), V{"seeds.poly", "region 3", "region 1", "different region ids"}},
          {"RegionSeedInAHole",
           [] {
             mesh_square_with_seeds({{{3, 3}, 2}}, {{3, 1}});
           },
           typeid(InputError), V{"region seed 0 at (3, 3)", "same part of the domain as a hole seed"}},
          {"ZeroH", [] { UniformSizeField f(0.0); }, typeid(SizeFieldError), V{"h"}},
          {"NegativeH", [] { UniformSizeField f(-1.0); }, typeid(SizeFieldError), V{"h"}},
          {"NaNH", [nan] { UniformSizeField f(nan); }, typeid(SizeFieldError), V{"h"}},
          {"SizeFieldNaNSomewhere",
           [nan] {
             const Mesher m(test::rectangle_domain({0, 0}, {4, 4}));
             m.generate(BadCornerField(nan));
           },
           typeid(SizeFieldError), V{"the size field returned h = nan at ("}},
          {"SizeFieldNegativeSomewhere",
           [] {
             const Mesher m(test::rectangle_domain({0, 0}, {4, 4}));
             m.generate(BadCornerField(-0.25));
           },
           typeid(SizeFieldError), V{"the size field returned h = -0.25 at ("}},
          {"DensityPointNegativeH",
           [] {
             DensitySizeField f({{{0, 0}, 0.1}, {{1, 1}, -0.2}});
           },
           typeid(SizeFieldError), V{"h must be positive"}},
          {"DensityPointNaNCoordinates",
           [nan] {
             DensitySizeField f({{{0, 0}, 0.1}, {{nan, 1}, 0.2}});
           },
           typeid(SizeFieldError), V{"non-finite"}},
          {"DensityPointsAllFarOutsideTheBox",
           [] {
             check_density_points({{{1000, 1000}, 0.1}, {{-900, 2000}, 0.1}},
                                  test::rectangle_domain().bounding_box(), "d.txt");
           },
           typeid(SizeFieldError), V{"d.txt", "density point 0 at (1000, 1000)", "outside the domain's box"}},
          {"DensityPointZeroHAgainstTheDomain",
           [] {
             check_density_points({{{0.5, 0.5}, 0.0}}, test::rectangle_domain().bounding_box(), "d.txt");
           },
           typeid(SizeFieldError), V{"density point 0 at (0.5, 0.5) has h = 0"}},
          {"JsonDensityPointsFarAway",
           [] {
             read_json_string(
                 R"({"loops": [{"points": [[0,0],[1,0],[1,1],[0,1]]}], "density": [[500, 500, 0.1]]})",
                 "far.json");
           },
           typeid(SizeFieldError), V{"far.json", "density point 0 at (500, 500)"}},
          {"JsonNegativeH",
           [] {
             read_json_string(R"({"loops": [{"points": [[0,0],[1,0],[1,1],[0,1]]}], "h": -2})", "h.json");
           },
           typeid(SizeFieldError), V{"h.json", "must be positive"}},
          {"JsonUnknownRepair",
           [] {
             read_json_string(
                 R"({"loops": [{"points": [[0,0],[1,0],[1,1],[0,1]]}], "options": {"repair": ["glue"]}})",
                 "r.json");
           },
           typeid(OptionError), V{"r.json", "unknown repair 'glue'", "duplicates"}},
          {"FrontIterationBudget",
           [] {
             MeshOptions o;
             o.front.budget_factor = 0.0; // the fixed allowance only
             const Mesher m(test::rectangle_domain(), o);
             m.generate(UniformSizeField(0.004));
           },
           typeid(BudgetError), V{"interior node generation exceeded its budget"}},
          {"BoundaryNodeBudget",
           [] {
             BoundaryNodeOptions o;
             o.max_nodes_per_segment = 10;
             place_boundary_nodes(test::rectangle_domain(), UniformSizeField(0.01), o);
           },
           typeid(BudgetError), V{"segment 0"}},
          {"ElementBudget",
           [] {
             MeshOptions o;
             o.max_elements = 1000;
             const Mesher m(test::rectangle_domain(), o);
             m.generate(UniformSizeField(0.01));
           },
           typeid(BudgetError), V{"asks for about 2", "more than the element budget of 1000"}},
      };
    }
  } // namespace

  class MesherBadInput : public ::testing::TestWithParam<MesherBadCase>
  {
  };

  TEST_P(MesherBadInput, RejectedWithItsTypeNamingTheItem)
  {
    const MesherBadCase &c = GetParam();
    test::expect_rejected(c.run, c.type, c.parts);
  }

  INSTANTIATE_TEST_SUITE_P(Robustness, MesherBadInput, ::testing::ValuesIn(mesher_bad_cases()),
                           [](const ::testing::TestParamInfo<MesherBadCase> &param_info) {
                             return std::string(param_info.param.name);
                           });

  TEST(Robustness, SeedsThatAgreeAreAccepted)
  {
    // Both halves seeded, one twice with the same id: fine, and each half has its id.
    const Mesher     m(square_with_seeds({{{1, 1}, 1}, {{3, 1}, 2}, {{1, 3}, 1}}));
    const MeshResult r = m.generate(UniformSizeField(0.5));
    test::expect_valid(r.mesh, m.domain());
    for (TriangleId t = 0; t < r.mesh.n_triangles(); ++t)
      {
        const Point c = (1.0 / 3.0) * (r.mesh.vertex(t, 0) + r.mesh.vertex(t, 1) + r.mesh.vertex(t, 2));
        EXPECT_EQ(r.mesh.triangle_region[t], c.x < 2 ? 1 : 2);
      }
  }

  TEST(Robustness, JsonRepairKeysTurnOnTheRepairs)
  {
    const std::string square = R"("loops": [{"points": [[0,0],[4,0],[4,4],[0,4]]}])";
    InputModel        all = read_json_string("{" + square + R"(, "options": {"repair": ["all"]}})", "a.json");
    EXPECT_TRUE(all.mesh_options.merge_duplicates && all.mesh_options.drop_zero_length &&
                all.mesh_options.split_on_segment && all.mesh_options.merge_overlaps &&
                all.mesh_options.split_crossings);
    // One repair by name: a T-junction is split and reported, the mesh is valid.
    InputModel one = read_json_string("{" + square + R"(, "constraints": [{"points": [[2,2],[2,0]]}],
                                      "options": {"repair": ["on-segment"]}})",
                                      "t.json");
    EXPECT_TRUE(one.mesh_options.split_on_segment);
    EXPECT_FALSE(one.mesh_options.merge_duplicates || one.mesh_options.drop_zero_length ||
                 one.mesh_options.merge_overlaps || one.mesh_options.split_crossings);
    const Mesher m(one.domain, one.mesh_options);
    ASSERT_EQ(m.repairs().size(), 1u);
    EXPECT_NE(m.repairs()[0].what.find("split segment 0 of loop 0"), std::string::npos)
        << m.repairs()[0].what;
    const MeshResult r = m.generate(UniformSizeField(0.5));
    test::expect_valid(r.mesh, m.domain());
    // Without it the same input is rejected.
    InputModel none =
        read_json_string("{" + square + R"(, "constraints": [{"points": [[2,2],[2,0]]}]})", "t.json");
    EXPECT_THROW(Mesher(none.domain, none.mesh_options), IntersectionError);
  }
} // namespace afd
