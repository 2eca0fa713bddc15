// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the curve manifolds of dealii_mesh.h (DealiiMeshOptions::curve_manifolds,
// attach_curve_manifolds): faces on curves get the curve's manifold, and a
// second-order mapping then follows the curve, so the area of a disc converges
// like h^4 instead of the h^2 of straight faces.

#include <afd/core/errors.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/dealii_mesh.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace
{
  using namespace afd;

  /// A circle of radius r about the origin as four quarter arcs (a loop needs three
  /// distinct points).
  std::vector<CurvedPiece> circle(double r, int marker)
  {
    const Point              corner[4] = {{r, 0}, {0, r}, {-r, 0}, {0, -r}};
    std::vector<CurvedPiece> pieces(4);
    for (int k = 0; k < 4; ++k)
      {
        pieces[k].start  = corner[k];
        pieces[k].curve  = {Curve::arc(corner[k], corner[(k + 1) % 4], {0, 0}, true)};
        pieces[k].marker = marker;
      }
    return pieces;
  }

  /// The annulus 0.5 < r < 1.
  Domain annulus()
  {
    DomainBuilder builder("annulus");
    builder.add_curved_loop(circle(1.0, 1), LoopKind::region, 0);
    builder.add_curved_loop(circle(0.5, 2), LoopKind::hole, 0);
    return builder.build();
  }

  /// The unit disc: exact area π. (Not the annulus: at a uniform h the area missed
  /// by the outer polygon and the area gained inside the hole's polygon cancel to
  /// leading order, πh²/6 each.)
  Domain disc()
  {
    DomainBuilder builder("disc");
    builder.add_curved_loop(circle(1.0, 1), LoopKind::region, 0);
    return builder.build();
  }

  /// Area of a quad triangulation as MappingQ(2) sees it.
  double mapped_area(const dealii::Triangulation<2> &tria)
  {
    const dealii::MappingQ<2> mapping(2);
    const dealii::FE_Q<2>     fe(1);
    dealii::FEValues<2>       fv(mapping, fe, dealii::QGauss<2>(4), dealii::update_JxW_values);
    double                    area = 0.0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        fv.reinit(cell);
        for (const unsigned q : fv.quadrature_point_indices())
          area += fv.JxW(q);
      }
    return area;
  }

  struct AreaErrors
  {
    double straight = 0.0, curved = 0.0;
  };

  /// Area errors of the mesher's all-quad mesh of size h, without and with the curve
  /// manifolds.
  AreaErrors area_errors(const Domain &domain, double h)
  {
    MeshOptions mesh_options;
    mesh_options.quads.kind = ElementKind::quads;
    Mesh mesh               = Mesher(domain, mesh_options).generate(UniformSizeField(h)).mesh;
    // The all-quad split puts the midpoints of boundary edges on the chords (by
    // default): put every vertex of a curve back on it, so that both meshes have the
    // same boundary vertices on the circle and differ only in the faces between them.
    for (std::size_t v = 0; v < mesh.vertex_curve.size(); ++v)
      if (mesh.vertex_curve[v] != invalid_index)
        {
          const Curve &curve = domain.curves[mesh.vertex_curve[v]];
          mesh.points[v]     = curve.point_at(curve.project(mesh.points[v]));
        }
    const double             exact = M_PI;
    AreaErrors               e;
    dealii::Triangulation<2> straight;
    to_dealii(mesh, straight);
    e.straight = std::abs(mapped_area(straight) - exact);
    DealiiMeshOptions options;
    options.curve_manifolds = true;
    dealii::Triangulation<2> curved;
    to_dealii(mesh, curved, options);
    attach_curve_manifolds(domain, curved);
    e.curved = std::abs(mapped_area(curved) - exact);
    return e;
  }

  TEST(CurveManifolds, EveryFaceOnACircleGetsItsArc)
  {
    const Domain domain = annulus();
    ASSERT_EQ(domain.curves.size(), 8u);
    const Mesh        mesh = Mesher(domain).generate(UniformSizeField(0.1)).mesh;
    DealiiMeshOptions options;
    options.curve_manifolds      = true;
    options.first_curve_manifold = 7;
    dealii::Triangulation<2> tria;
    to_dealii(mesh, tria, options);
    unsigned n_boundary = 0;
    for (const auto &face : tria.active_face_iterators())
      {
        if (!face->at_boundary())
          {
            EXPECT_EQ(face->manifold_id(), dealii::numbers::flat_manifold_id);
            continue;
          }
        ++n_boundary;
        ASSERT_GE(face->manifold_id(), 7u);
        ASSERT_LT(face->manifold_id(), 15u);
        const Curve &curve = domain.curves[face->manifold_id() - 7];
        // Both ends and the chord's midpoint side: the face belongs to that arc.
        for (const unsigned v : {0u, 1u})
          EXPECT_LT(curve.distance_to({face->vertex(v)[0], face->vertex(v)[1]}), 1e-12);
        const double r_mid = face->center().norm();
        EXPECT_NEAR(r_mid, curve.radius(), 0.01 * curve.radius());
      }
    EXPECT_EQ(n_boundary, mesh.boundary_edges.size());
  }

  TEST(CurveManifolds, WithoutTheOptionFacesStayFlat)
  {
    const Mesh               mesh = Mesher(annulus()).generate(UniformSizeField(0.2)).mesh;
    dealii::Triangulation<2> tria;
    to_dealii(mesh, tria);
    for (const auto &face : tria.active_face_iterators())
      EXPECT_EQ(face->manifold_id(), dealii::numbers::flat_manifold_id);
  }

  TEST(CurveManifolds, SecondOrderAreaConvergesFasterOnQuads)
  {
    const Domain     domain = disc();
    const AreaErrors coarse = area_errors(domain, 0.2), fine = area_errors(domain, 0.1);
    std::cout << "  quads: area error straight " << coarse.straight << " -> " << fine.straight
              << ", on the arcs " << coarse.curved << " -> " << fine.curved << "\n";
    // Straight faces: the area error of the inscribed polygon, O(h^2).
    EXPECT_GT(coarse.straight / fine.straight, 2.5);
    EXPECT_LT(coarse.straight / fine.straight, 6.5);
    // On the arcs: O(h^4) (quadratic interpolation of the circle).
    EXPECT_GT(coarse.curved / fine.curved, 8.0);
    EXPECT_LT(fine.curved, 0.01 * fine.straight);
  }

  // No such test for triangles: deal.II 9.4's MappingFE(FE_SimplexP(2)) places its
  // support points on straight lines whatever manifold the faces carry (measured: the
  // same area with and without the manifolds), so only MappingQ follows the curves.

  TEST(CurveManifolds, SplineFacesFollowTheSpline)
  {
    // The unit square with its top side a spline through (0.5, 1.2).
    DomainBuilder            builder("spline-top");
    std::vector<CurvedPiece> pieces(4);
    pieces[0].start = {0, 0};
    pieces[1].start = {1, 0};
    pieces[2].start = {1, 1};
    pieces[2].curve = {Curve::catmull_rom({1, 1}, {{0.5, 1.2}}, {0, 1})};
    pieces[3].start = {0, 1};
    builder.add_curved_loop(pieces, LoopKind::region, 0);
    const Domain domain = builder.build();
    ASSERT_EQ(domain.curves.size(), 1u);
    MeshOptions mesh_options;
    mesh_options.quads.kind = ElementKind::quads;
    const Mesh        mesh  = Mesher(domain, mesh_options).generate(UniformSizeField(0.1)).mesh;
    DealiiMeshOptions options;
    options.curve_manifolds = true;
    dealii::Triangulation<2> tria;
    to_dealii(mesh, tria, options);
    attach_curve_manifolds(domain, tria);
    const dealii::MappingQ<2> mapping(2);
    unsigned                  n_on_curve = 0;
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned f : cell->face_indices())
        if (cell->face(f)->manifold_id() == 1)
          {
            ++n_on_curve;
            // The mapped midpoint of the face is on the spline, not on the chord.
            dealii::Point<2> unit;
            const unsigned   axis = f / 2; // faces 0,1: x = 0,1; faces 2,3: y = 0,1
            unit[axis]            = f % 2;
            unit[1 - axis]        = 0.5;
            const auto p          = mapping.transform_unit_to_real_cell(cell, unit);
            const auto chord      = cell->face(f)->center();
            EXPECT_LT(domain.curves[0].distance_to({p[0], p[1]}), 1e-9);
            EXPECT_GT(domain.curves[0].distance_to({chord[0], chord[1]}), 1e-6);
          }
    EXPECT_GT(n_on_curve, 5u);
  }
} // namespace
