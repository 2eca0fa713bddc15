// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the constrained Delaunay triangulation (triangulation.cpp). Every
// triangulation a test builds goes through check_valid() and check_constrained_delaunay().
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/triangulation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

using namespace afd;

namespace
{
  /// Topology: neighbours are mutual and share the edge, constraint tags agree on both
  /// sides, real triangles are counter-clockwise, Euler count of the super-triangle.
  void check_valid(const Triangulation &tri)
  {
    const std::size_t nt = tri.n_triangles();
    ASSERT_EQ(nt, 2 * tri.n_vertices() + 1); // no slot is ever freed
    for (TriangleId t = 0; t < nt; ++t)
      {
        ASSERT_TRUE(tri.is_live(t));
        if (!tri.touches_super(t))
          {
            ASSERT_EQ(orient2d(tri.point(tri.vertex(t, 0)), tri.point(tri.vertex(t, 1)),
                               tri.point(tri.vertex(t, 2))),
                      1)
                << "triangle " << t;
          }
        for (int k = 0; k < 3; ++k)
          {
            const TriangleId u = tri.neighbor(t, k);
            if (u == invalid_index)
              {
                ASSERT_TRUE(tri.touches_super(t));
                continue;
              }
            int back = -1;
            for (int j = 0; j < 3; ++j)
              if (tri.neighbor(u, j) == t)
                back = j;
            ASSERT_GE(back, 0) << "neighbour not mutual " << t << ' ' << u;
            ASSERT_EQ(tri.vertex(t, k), tri.vertex(u, (back + 1) % 3));
            ASSERT_EQ(tri.vertex(t, (k + 1) % 3), tri.vertex(u, back));
            ASSERT_EQ(tri.constraint_tag(t, k), tri.constraint_tag(u, back));
          }
      }
  }

  /// The CDT characterisation: every unconstrained edge between two triangles of real
  /// points is locally Delaunay (the opposite vertex is not strictly inside).
  /// Returns the number of edges checked.
  std::size_t check_constrained_delaunay(const Triangulation &tri)
  {
    std::size_t checked = 0;
    for (TriangleId t = 0; t < tri.n_triangles(); ++t)
      {
        if (tri.touches_super(t))
          continue;
        for (int k = 0; k < 3; ++k)
          {
            const TriangleId u = tri.neighbor(t, k);
            if (u == invalid_index || tri.touches_super(u) || tri.constraint_tag(t, k) != invalid_index)
              continue;
            int back = 0;
            while (tri.neighbor(u, back) != t)
              ++back;
            const Point d = tri.point(tri.vertex(u, (back + 2) % 3));
            EXPECT_LE(incircle(tri.point(tri.vertex(t, 0)), tri.point(tri.vertex(t, 1)),
                               tri.point(tri.vertex(t, 2)), d),
                      0)
                << "edge " << k << " of triangle " << t << " is not locally Delaunay";
            ++checked;
          }
      }
    return checked;
  }

  /// True if vertices a and b are joined by an edge with tag `tag`.
  bool has_constrained_edge(const Triangulation &tri, VertexId a, VertexId b, Index tag)
  {
    for (TriangleId t = 0; t < tri.n_triangles(); ++t)
      for (int k = 0; k < 3; ++k)
        if (tri.vertex(t, k) == a && tri.vertex(t, (k + 1) % 3) == b)
          return tri.constraint_tag(t, k) == tag;
    return false;
  }

  BoundingBox box_of(const std::vector<Point> &points)
  {
    BoundingBox box;
    for (const Point &p : points)
      box.add(p);
    return box;
  }

  std::vector<Point> random_points(std::size_t n, unsigned seed, double lo = 0.0, double hi = 1.0)
  {
    std::mt19937_64                        rng(seed);
    std::uniform_real_distribution<double> u(lo, hi);
    std::vector<Point>                     points(n);
    for (Point &p : points)
      p = {u(rng), u(rng)};
    return points;
  }

  /// Labels every triangle of each component with `label_of_depth[depth]`.
  void label_by_depth(Triangulation &tri, const std::vector<int> &label_of_depth)
  {
    std::vector<int>   depth;
    std::vector<Index> comp = tri.components(&depth);
    for (TriangleId t = 0; t < tri.n_triangles(); ++t)
      {
        const int d = depth[comp[t]];
        tri.set_label(t, d < int(label_of_depth.size()) ? label_of_depth[d] : Triangulation::no_label);
      }
  }
} // namespace

TEST(Triangulation, RandomPointsAreDelaunayAndIdsFollowInput)
{
  const auto    points = random_points(20000, 1);
  Triangulation tri(box_of(points), points.size());
  const auto    ids = tri.insert_points(points);
  ASSERT_EQ(tri.n_vertices(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    {
      ASSERT_EQ(ids[i], i);
      ASSERT_EQ(tri.point(ids[i]), points[i]);
    }
  check_valid(tri);
  EXPECT_GT(check_constrained_delaunay(tri), 50000u);
}

TEST(Triangulation, CocircularGridIsValidAndDeterministic)
{
  std::vector<Point> points;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      points.push_back({0.125 * i, 0.125 * j});
  Triangulation a(box_of(points)), b(box_of(points));
  a.insert_points(points);
  b.insert_points(points);
  check_valid(a);
  check_constrained_delaunay(a);
  ASSERT_EQ(a.n_triangles(), b.n_triangles());
  for (TriangleId t = 0; t < a.n_triangles(); ++t)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(a.vertex(t, k), b.vertex(t, k));
  // Every real triangle of a unit grid has area 1/2 cell: the grid is fully covered.
  double area = 0;
  for (TriangleId t = 0; t < a.n_triangles(); ++t)
    if (!a.touches_super(t))
      {
        const Point p = a.point(a.vertex(t, 0)), q = a.point(a.vertex(t, 1)), r = a.point(a.vertex(t, 2));
        area += 0.5 * cross(q - p, r - p);
      }
  EXPECT_NEAR(area, (39 * 0.125) * (39 * 0.125), 1e-12);
}

TEST(Triangulation, DuplicatesReturnTheExistingId)
{
  std::vector<Point> points = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {0.5, 0.5}, {0, 0}, {0.5, 0.5}};
  Triangulation      tri(box_of(points));
  const auto         ids = tri.insert_points(points);
  EXPECT_EQ(tri.n_vertices(), 4u);
  const std::vector<VertexId> expected = {0, 1, 2, 1, 3, 0, 3};
  EXPECT_EQ(ids, expected);
  EXPECT_EQ(tri.insert_point({1, 0}), 1u);
  EXPECT_EQ(tri.insert_points({{0.5, 0.5}, {0.25, 0.25}}), (std::vector<VertexId>{3, 4}));
  check_valid(tri);
}

TEST(Triangulation, CollinearPoints)
{
  std::vector<Point> points;
  for (int i = 0; i < 200; ++i)
    points.push_back({i * 0.01, i * 0.01});
  Triangulation tri(box_of(points));
  tri.insert_points(points);
  check_valid(tri);
  // Adding points off the line afterwards still gives a valid Delaunay triangulation.
  tri.insert_points(random_points(300, 3, 0.0, 2.0));
  check_valid(tri);
  check_constrained_delaunay(tri);
}

TEST(Triangulation, ConstraintThroughCollinearVerticesIsSplit)
{
  std::vector<Point> points = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {1.5, 1}, {1.5, -1}, {0.5, 0.1}, {2.5, -0.1}};
  Triangulation      tri(box_of(points));
  tri.insert_points(points);
  tri.insert_constraint(0, 3, 7);
  EXPECT_EQ(tri.n_constrained_edges(), 3u);
  EXPECT_TRUE(has_constrained_edge(tri, 0, 1, 7));
  EXPECT_TRUE(has_constrained_edge(tri, 1, 2, 7));
  EXPECT_TRUE(has_constrained_edge(tri, 2, 3, 7));
  EXPECT_TRUE(has_constrained_edge(tri, 1, 0, 7));
  check_valid(tri);
  check_constrained_delaunay(tri);
}

TEST(Triangulation, ConstraintRecoveryCrossesManyEdges)
{
  // A long thin constraint across a random cloud crosses many Delaunay edges.
  auto points = random_points(2000, 5);
  points.push_back({0.001, 0.5});
  points.push_back({0.999, 0.5013});
  Triangulation tri(box_of(points));
  const auto    ids = tri.insert_points(points);
  tri.insert_constraint(ids[2000], ids[2001], 3);
  check_valid(tri);
  check_constrained_delaunay(tri);
  EXPECT_TRUE(has_constrained_edge(tri, ids[2000], ids[2001], 3));
}

TEST(Triangulation, CrossingConstraintsThrowIntersectionError)
{
  std::vector<Point> points = {{0, 0}, {2, 2}, {0, 2}, {2, 0}, {1, 3}};
  Triangulation      tri(box_of(points));
  tri.insert_points(points);
  tri.insert_constraint(0, 1, 10);
  try
    {
      tri.insert_constraint(2, 3, 11);
      FAIL() << "crossing constraint accepted";
    }
  catch (const IntersectionError &e)
    {
      EXPECT_EQ(e.other_segment(), 10);
      EXPECT_EQ(e.location().segment, 11);
      EXPECT_NEAR(e.crossing().x, 1.0, 1e-12);
      EXPECT_NEAR(e.crossing().y, 1.0, 1e-12);
      const std::string what = e.what();
      EXPECT_NE(what.find("10"), std::string::npos);
      EXPECT_NE(what.find("11"), std::string::npos);
    }
  // The triangulation is still usable after the rejected constraint.
  check_valid(tri);
  tri.insert_constraint(2, 4, 12);
  check_valid(tri);
}

TEST(Triangulation, OverlappingConstraintThrows)
{
  std::vector<Point> points = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {1, 1}};
  Triangulation      tri(box_of(points));
  tri.insert_points(points);
  tri.insert_constraint(0, 2, 1);
  EXPECT_THROW(tri.insert_constraint(1, 3, 2), IntersectionError);
  tri.insert_constraint(2, 0, 1); // the same constraint again is harmless
  check_valid(tri);
}

TEST(Triangulation, SquareWithHoleComponentsAndDepths)
{
  // Outer square [0,4]^2 and a hole [1,3]^2, both with nodes on their sides.
  std::vector<Point> points;
  auto               ring = [&](double lo, double hi, int n) {
    std::vector<Point> r;
    const double       h = (hi - lo) / n;
    for (int i = 0; i < n; ++i)
      r.push_back({lo + i * h, lo});
    for (int i = 0; i < n; ++i)
      r.push_back({hi, lo + i * h});
    for (int i = 0; i < n; ++i)
      r.push_back({hi - i * h, hi});
    for (int i = 0; i < n; ++i)
      r.push_back({lo, hi - i * h});
    return r;
  };
  const auto o = ring(0, 4, 8), h = ring(1, 3, 4);
  points = o;
  points.insert(points.end(), h.begin(), h.end());
  Triangulation tri(box_of(points));
  const auto    ids = tri.insert_points(points);
  for (std::size_t i = 0; i < o.size(); ++i)
    tri.insert_constraint(ids[i], ids[(i + 1) % o.size()], 0);
  for (std::size_t i = 0; i < h.size(); ++i)
    tri.insert_constraint(ids[o.size() + i], ids[o.size() + (i + 1) % h.size()], 1);
  check_valid(tri);
  check_constrained_delaunay(tri);

  std::vector<int>   depth;
  std::vector<Index> comp = tri.components(&depth);
  ASSERT_EQ(depth.size(), 3u);
  std::map<int, double> area_by_depth;
  for (TriangleId t = 0; t < tri.n_triangles(); ++t)
    {
      if (tri.touches_super(t))
        {
          EXPECT_EQ(depth[comp[t]], 0);
          continue;
        }
      const Point p = tri.point(tri.vertex(t, 0)), q = tri.point(tri.vertex(t, 1)),
                  r = tri.point(tri.vertex(t, 2));
      area_by_depth[depth[comp[t]]] += 0.5 * cross(q - p, r - p);
    }
  EXPECT_NEAR(area_by_depth[1], 16.0 - 4.0, 1e-12);
  EXPECT_NEAR(area_by_depth[2], 4.0, 1e-12);
}

TEST(Triangulation, ConstraintHeavyRandomPolygon)
{
  // A star-shaped polygon with 600 vertices at random radii, random interior points.
  std::mt19937_64                        rng(11);
  std::uniform_real_distribution<double> rad(0.3, 1.0);
  const int                              n = 600;
  std::vector<Point>                     points;
  for (int i = 0; i < n; ++i)
    {
      const double a = 2 * M_PI * i / n, r = rad(rng);
      points.push_back({r * std::cos(a), r * std::sin(a)});
    }
  const auto inside = random_points(3000, 12, -0.2, 0.2);
  points.insert(points.end(), inside.begin(), inside.end());
  Triangulation tri(box_of(points));
  const auto    ids = tri.insert_points_in_order(std::vector<Point>(points.begin(), points.begin() + n));
  for (int i = 0; i < n; ++i)
    tri.insert_constraint(ids[i], ids[(i + 1) % n], Index(i));
  label_by_depth(tri, {Triangulation::no_label, 4});
  tri.insert_points(inside);
  check_valid(tri);
  check_constrained_delaunay(tri);
  for (int i = 0; i < n; ++i)
    ASSERT_TRUE(has_constrained_edge(tri, ids[i], ids[(i + 1) % n], Index(i))) << i;
  EXPECT_EQ(tri.n_constrained_edges(), std::size_t(n));

  // The polygon's area (shoelace) equals the labelled area.
  double polygon = 0, labelled = 0;
  for (int i = 0; i < n; ++i)
    polygon += 0.5 * cross(points[i], points[(i + 1) % n]);
  const Mesh mesh = tri.extract({});
  labelled        = mesh.total_area();
  EXPECT_NEAR(labelled, polygon, 1e-12);
  EXPECT_EQ(mesh.boundary_edges.size(), std::size_t(n));
}

TEST(Triangulation, LabelsInheritedAfterSecondBatch)
{
  // Unit square with 40 nodes per side as constraints, then interior points, some of
  // them exactly on the constrained sides (which must split, keeping the tag).
  std::vector<Point> boundary;
  const int          m = 40;
  for (int i = 0; i < m; ++i)
    boundary.push_back({double(i) / m, 0});
  for (int i = 0; i < m; ++i)
    boundary.push_back({1, double(i) / m});
  for (int i = 0; i < m; ++i)
    boundary.push_back({1 - double(i) / m, 1});
  for (int i = 0; i < m; ++i)
    boundary.push_back({0, 1 - double(i) / m});
  BoundingBox box;
  box.add({-1, -1});
  box.add({2, 2});
  Triangulation tri(box, 10000);
  const auto    ids = tri.insert_points(boundary);
  for (int i = 0; i < 4 * m; ++i)
    tri.insert_constraint(ids[i], ids[(i + 1) % (4 * m)], Index(i / m));
  label_by_depth(tri, {Triangulation::no_label, 9});

  auto interior = random_points(5000, 21, 0.001, 0.999);
  // Midpoints of a few boundary edges (exactly on the constraint) and exterior points.
  for (int i = 0; i < m; i += 4)
    interior.push_back({(i + 0.5) / m, 0});
  const std::size_t n_on_edge = m / 4;
  const auto        outside   = random_points(200, 22, 1.01, 1.9);
  interior.insert(interior.end(), outside.begin(), outside.end());
  const std::size_t n_before = tri.n_constrained_edges();
  const auto        new_ids  = tri.insert_points(interior);
  EXPECT_EQ(new_ids.front(), VertexId(4 * m));
  EXPECT_EQ(tri.n_constrained_edges(), n_before + n_on_edge);
  check_valid(tri);
  check_constrained_delaunay(tri);

  double area = 0;
  for (TriangleId t = 0; t < tri.n_triangles(); ++t)
    {
      if (tri.touches_super(t))
        {
          EXPECT_EQ(tri.label(t), Triangulation::no_label);
          continue;
        }
      const Point p = tri.point(tri.vertex(t, 0)), q = tri.point(tri.vertex(t, 1)),
                  r         = tri.point(tri.vertex(t, 2));
      const Point c         = (1.0 / 3.0) * (p + q + r);
      const bool  in_square = c.x > 0 && c.x < 1 && c.y > 0 && c.y < 1;
      EXPECT_EQ(tri.label(t), in_square ? 9 : Triangulation::no_label);
      if (tri.label(t) == 9)
        area += 0.5 * cross(q - p, r - p);
    }
  EXPECT_NEAR(area, 1.0, 1e-12);
}

TEST(Triangulation, ExtractGivesCcwTrianglesNeighboursAndBoundaryEdges)
{
  // Square [0,2]^2 split by an interface x = 1 into regions 1 (left) and 2 (right).
  std::vector<Point> points = {{0, 0}, {1, 0}, {2, 0}, {2, 2}, {1, 2}, {0, 2}};
  const auto         inner  = random_points(400, 31, 0.05, 1.95);
  Triangulation      tri(box_of(points));
  tri.insert_points(points);
  // Tags: 0..5 outer sides (counter-clockwise), 6 the interface from (1,0) to (1,2).
  for (Index s = 0; s < 6; ++s)
    tri.insert_constraint(s, (s + 1) % 6, s);
  tri.insert_constraint(1, 4, 6);
  std::vector<int>   depth;
  std::vector<Index> comp = tri.components(&depth);
  for (TriangleId t = 0; t < tri.n_triangles(); ++t)
    if (depth[comp[t]] == 1)
      {
        const Point c = (1.0 / 3.0) * (tri.point(tri.vertex(t, 0)) + tri.point(tri.vertex(t, 1)) +
                                       tri.point(tri.vertex(t, 2)));
        tri.set_label(t, c.x < 1 ? 1 : 2);
      }
  tri.insert_points(inner);
  check_valid(tri);

  const std::vector<int> tag_marker = {10, 11, 12, 13, 14, 15, 16};
  const Mesh             mesh       = tri.extract(tag_marker);
  ASSERT_EQ(mesh.points.size(), tri.n_vertices());
  ASSERT_EQ(mesh.neighbors.size(), mesh.triangles.size());
  EXPECT_NEAR(mesh.total_area(), 4.0, 1e-12);
  double area_left = 0;
  for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
    {
      EXPECT_GT(mesh.triangle_area(t), 0.0);
      if (mesh.triangle_region[t] == 1)
        area_left += mesh.triangle_area(t);
      for (int k = 0; k < 3; ++k)
        {
          const TriangleId u = mesh.neighbors[3 * t + k];
          const VertexId   a = mesh.triangles[3 * t + k], b = mesh.triangles[3 * t + (k + 1) % 3];
          if (u == invalid_index)
            {
              EXPECT_TRUE(mesh.constrained_edge[3 * t + k]) << "open edge not on a constraint";
              continue;
            }
          bool found = false;
          for (int j = 0; j < 3; ++j)
            found = found || (mesh.triangles[3 * u + j] == b && mesh.triangles[3 * u + (j + 1) % 3] == a &&
                              mesh.neighbors[3 * u + j] == t);
          EXPECT_TRUE(found);
          EXPECT_EQ(mesh.triangle_region[u] != mesh.triangle_region[t],
                    bool(mesh.constrained_edge[3 * t + k]));
        }
    }
  EXPECT_NEAR(area_left, 2.0, 1e-12);

  // Six unit outer sides + the interface of length 2, each edge once, oriented along
  // its constraint (outer sides counter-clockwise, interface upwards).
  std::map<SegmentId, double>             length;
  std::set<std::pair<VertexId, VertexId>> seen;
  for (const BoundaryEdge &e : mesh.boundary_edges)
    {
      EXPECT_EQ(e.marker, tag_marker[e.segment]);
      EXPECT_TRUE(seen.insert({std::min(e.a, e.b), std::max(e.a, e.b)}).second) << "edge listed twice";
      const Point d = mesh.points[e.b] - mesh.points[e.a];
      length[e.segment] += norm(d);
      if (e.segment == 6)
        {
          EXPECT_GT(d.y, 0.0);
        }
      if (e.segment == 0 || e.segment == 1)
        {
          EXPECT_GT(d.x, 0.0);
        }
      if (e.segment == 3 || e.segment == 4)
        {
          EXPECT_LT(d.x, 0.0);
        }
      EXPECT_TRUE(mesh.vertex_flags[e.a] & vertex_boundary);
    }
  ASSERT_EQ(length.size(), 7u);
  EXPECT_NEAR(length[2], 2.0, 1e-12);
  EXPECT_NEAR(length[6], 2.0, 1e-12);
  EXPECT_NEAR(length[0], 1.0, 1e-12);
}

TEST(Triangulation, LocateFindsContainingTriangle)
{
  const auto    points = random_points(3000, 41);
  Triangulation tri(box_of(points));
  tri.insert_points(points);
  for (const Point &p : random_points(500, 42, 0.01, 0.99))
    {
      const TriangleId t = tri.locate(p);
      ASSERT_NE(t, invalid_index);
      for (int k = 0; k < 3; ++k)
        {
          // Super vertices are hidden; only check edges between real vertices.
          const VertexId a = tri.vertex(t, k), b = tri.vertex(t, (k + 1) % 3);
          if (a != invalid_index && b != invalid_index)
            {
              EXPECT_GE(orient2d(tri.point(a), tri.point(b), p), 0);
            }
        }
    }
}

TEST(Triangulation, RejectsBadInput)
{
  Triangulation tri(box_of({{0, 0}, {1, 1}}));
  EXPECT_THROW(tri.insert_point({NAN, 0}), NonFiniteError);
  EXPECT_THROW(tri.insert_point({1e9, 0}), InputError);
  tri.insert_points({{0, 0}, {1, 1}});
  EXPECT_THROW(tri.insert_constraint(0, 5, 0), InputError);
  EXPECT_THROW(tri.insert_constraint(1, 1, 0), InputError);
}

TEST(Triangulation, RandomConstraintsOnCocircularGrid)
{
  // The hardest degenerate input: a grid (every cell co-circular) with constraints
  // between random grid points, passing through collinear vertices, crossing or
  // overlapping earlier ones (those must be rejected and leave a valid CDT).
  std::vector<Point> points;
  const int          n = 24;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      points.push_back({double(i), double(j)});
  Triangulation                      tri(box_of(points));
  const auto                         ids = tri.insert_points(points);
  std::mt19937_64                    rng(77);
  std::uniform_int_distribution<int> pick(0, n * n - 1);
  int                                accepted = 0, rejected = 0;
  for (Index tag = 0; tag < 150; ++tag)
    {
      const int a = pick(rng), b = pick(rng);
      if (a == b)
        continue;
      try
        {
          tri.insert_constraint(ids[a], ids[b], tag);
          ++accepted;
        }
      catch (const IntersectionError &e)
        {
          EXPECT_EQ(e.location().segment, int(tag));
          EXPECT_LT(e.other_segment(), int(tag));
          ++rejected;
        }
      if (tag % 10 == 0)
        {
          check_valid(tri);
          check_constrained_delaunay(tri);
        }
    }
  check_valid(tri);
  check_constrained_delaunay(tri);
  EXPECT_GT(accepted, 5);
  EXPECT_GT(rejected, 5);
  // Later points, some on the constrained edges, keep everything valid.
  tri.insert_points(random_points(500, 78, 0.0, n - 1.0));
  std::vector<Point> halves;
  for (int i = 0; i + 1 < n; ++i)
    halves.push_back({i + 0.5, 3.0});
  tri.insert_points(halves);
  check_valid(tri);
  check_constrained_delaunay(tri);
}
