// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of parallel meshing by domain decomposition (MeshOptions::part_triangles and
// threads, pipeline/partition.cpp): the parts join into one valid mesh (the invariant
// checker on every mesh), the mesh is the same for every thread count, regions, holes,
// curves and quads come through, and the elements along the cuts are as good as the rest.
#include <afd/core/errors.h>
#include <afd/mesher.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <cmath>
#include <limits>
#include <map>
#include <vector>

namespace afd
{
  namespace
  {
    std::vector<Point> rectangle(double x0, double y0, double x1, double y1)
    {
      return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    }

    Domain unit_square()
    {
      DomainBuilder b("square");
      b.add_loop(rectangle(0, 0, 1, 1), LoopKind::region, 1);
      return b.build();
    }

    /// A plate of two layers (regions 1 and 2, an interface at y = 0.4 that is not
    /// straight), a circular hole of curved segments in the lower layer, a square hole in
    /// the upper one, and an open constraint line.
    Domain layered_plate()
    {
      DomainBuilder b("layered plate");
      b.add_loop({{0, 0}, {3, 0}, {3, 0.4}, {1.5, 0.45}, {0, 0.4}}, LoopKind::region, 1);
      b.add_loop({{0, 0.4}, {1.5, 0.45}, {3, 0.4}, {3, 1}, {0, 1}}, LoopKind::region, 2);
      const Point              c{0.7, 0.2};
      const Point              quarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
      std::vector<CurvedPiece> pieces(4);
      const double             r = 0.1;
      for (int k = 0; k < 4; ++k)
        pieces[k].start = c + r * quarter[k];
      for (int k = 0; k < 4; ++k)
        pieces[k].curve = {Curve::arc(pieces[k].start, pieces[(k + 1) % 4].start, c, true)};
      b.add_curved_loop(pieces, LoopKind::hole, 0);
      b.add_loop(rectangle(2.0, 0.5, 2.2, 0.7), LoopKind::hole, 0);
      b.add_polyline({{1.1, 0.7}, {2.6, 0.85}});
      return b.build();
    }

    MeshResult mesh_checked(const Domain &domain, double h, MeshOptions options)
    {
      const Mesher mesher(domain, options);
      MeshResult   r = mesher.generate(UniformSizeField(h));
      test::expect_valid(r.mesh, mesher.domain());
      return r;
    }

    std::map<int, double> region_areas(const Mesh &mesh)
    {
      std::map<int, double> area;
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        area[mesh.triangle_region[t]] += mesh.triangle_area(t);
      for (std::size_t q = 0; q < mesh.n_quads(); ++q)
        {
          const VertexId *v = &mesh.quads[4 * q];
          const Point     a = mesh.points[v[0]], b = mesh.points[v[1]], c = mesh.points[v[2]],
                      d = mesh.points[v[3]];
          area[mesh.quad_region[q]] += 0.5 * (cross(b - a, c - a) + cross(c - a, d - a));
        }
      return area;
    }

    void expect_same_mesh(const Mesh &a, const Mesh &b)
    {
      ASSERT_EQ(a.n_vertices(), b.n_vertices());
      ASSERT_EQ(a.triangles, b.triangles);
      EXPECT_EQ(a.quads, b.quads);
      EXPECT_EQ(a.triangle_region, b.triangle_region);
      for (std::size_t v = 0; v < a.n_vertices(); ++v)
        {
          ASSERT_EQ(a.points[v].x, b.points[v].x) << "vertex " << v;
          ASSERT_EQ(a.points[v].y, b.points[v].y) << "vertex " << v;
        }
    }

    /// A size field that does not say it is thread-safe: the parts run one by one.
    class OwnField : public SizeField
    {
    public:
      explicit OwnField(double h)
          : h_(h)
      {
      }
      double h(Point p) const override { return h_ * (1.0 + 0.3 * p.x); }
      double h_min() const override { return h_; }
      double h_max() const override { return 2 * h_; }

    private:
      double h_;
    };
  } // namespace

  TEST(Partition, UnitSquareInPartsIsValidAndTheSameForEveryThreadCount)
  {
    const Domain d = unit_square();
    MeshOptions  o;
    o.part_triangles     = 2000;
    o.threads            = 1;
    const MeshResult one = mesh_checked(d, 0.01, o);
    // About 23 000 triangles: 11 parts.
    EXPECT_GE(one.partition.parts, 8u);
    EXPECT_EQ(one.partition.cuts + 1, one.partition.parts);
    EXPECT_EQ(one.partition.dropped, 0u);
    EXPECT_EQ(one.partition.threads, 1u);
    EXPECT_GT(one.partition.cut_nodes, 0u);
    for (const unsigned threads : {2u, 4u, 0u})
      {
        o.threads             = threads;
        const MeshResult many = mesh_checked(d, 0.01, o);
        EXPECT_GE(many.partition.threads, threads == 0 ? 1u : std::min(threads, 4u));
        expect_same_mesh(one.mesh, many.mesh);
      }
    // Nothing of the cuts is left: every boundary edge is on the square, and the cut
    // nodes are free (flags 0).
    for (const BoundaryEdge &e : one.mesh.boundary_edges)
      EXPECT_LT(e.segment, 4u);
    EXPECT_NEAR(one.mesh.total_area(), 1.0, 1e-12);
  }

  TEST(Partition, ElementsAlongTheCutsAreAsGoodAsTheRest)
  {
    DomainBuilder b("square");
    b.add_loop(rectangle(0, 0, 2, 1), LoopKind::region, 1);
    MeshOptions o;
    o.part_triangles             = 5000;
    const MeshResult       whole = mesh_checked(b.build(), 0.01, MeshOptions{});
    const MeshResult       parts = mesh_checked(b.build(), 0.01, o);
    const PartitionReport &p     = parts.partition;
    ASSERT_GT(p.n_cut_triangles, 0u);
    EXPECT_EQ(p.n_all_triangles, parts.mesh.n_triangles());
    // The cut triangles are no worse than the average triangle, and keep the angle target.
    EXPECT_LE(p.cut_mean_quality, p.all_mean_quality);
    EXPECT_GE(p.cut_min_angle_deg, 30.0);
    // Against the mesh made whole: the same size conformity, within a point.
    EXPECT_EQ(whole.partition.parts, 1u);
    EXPECT_GE(parts.conformity.share_in_range, whole.conformity.share_in_range - 0.01);
    EXPECT_GE(parts.quality.min_angle_deg, 30.0);
  }

  TEST(Partition, RegionsHolesCurvesAndConstraintsComeThrough)
  {
    const Domain d = layered_plate();
    MeshOptions  o;
    o.part_triangles       = 3000;
    const MeshResult whole = mesh_checked(d, 0.02, MeshOptions{});
    const MeshResult parts = mesh_checked(d, 0.02, o);
    EXPECT_GE(parts.partition.parts, 3u);
    // Each region has the area it has when meshed whole (the same boundary nodes).
    const std::map<int, double> a = region_areas(whole.mesh), b = region_areas(parts.mesh);
    ASSERT_EQ(a.size(), 2u);
    ASSERT_EQ(b.size(), 2u);
    for (const auto &[region, area] : a)
      EXPECT_NEAR(b.at(region), area, 1e-9 * area) << "region " << region;
    EXPECT_EQ(parts.mesh.boundary_edges.size(), whole.mesh.boundary_edges.size());
    EXPECT_EQ(parts.n_boundary_nodes, whole.n_boundary_nodes);
    // The same for 1 and 2 threads.
    o.threads            = 1;
    const MeshResult one = mesh_checked(d, 0.02, o);
    o.threads            = 2;
    expect_same_mesh(one.mesh, mesh_checked(d, 0.02, o).mesh);
  }

  TEST(Partition, QuadsOnAPartitionedMesh)
  {
    const Domain d = layered_plate();
    for (const ElementKind kind : {ElementKind::mixed, ElementKind::quads})
      {
        MeshOptions o;
        o.part_triangles   = 2000;
        o.quads.kind       = kind;
        const MeshResult r = mesh_checked(d, 0.02, o);
        EXPECT_GE(r.partition.parts, 2u);
        EXPECT_GT(r.mesh.n_quads(), 0u);
        EXPECT_GT(r.partition.n_all_triangles, 0u); // measured before the quads
      }
  }

  TEST(Partition, AFieldThatIsNotThreadSafeMeshesThePartsOneByOne)
  {
    const Domain d = unit_square();
    MeshOptions  o;
    o.part_triangles = 2000;
    o.threads        = 2;
    const Mesher     mesher(d, o);
    const MeshResult r = mesher.generate(OwnField(0.01));
    test::expect_valid(r.mesh, mesher.domain());
    EXPECT_GE(r.partition.parts, 3u);
    EXPECT_EQ(r.partition.threads, 1u);
  }

  TEST(Partition, BadPartTrianglesIsAnOptionError)
  {
    const Domain d = unit_square();
    for (const double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
      {
        MeshOptions o;
        o.part_triangles = bad;
        EXPECT_THROW(Mesher(d, o), OptionError) << bad;
      }
  }
} // namespace afd
