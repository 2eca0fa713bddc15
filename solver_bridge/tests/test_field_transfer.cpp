// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Field transfer between unrelated meshes, and the all-quad split it is tested on.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/mesher.h>
#include <afd/problems/l_shape_domain.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/field_transfer.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace afd;

namespace
{
  Mesh mesh_of(const Domain &domain, double h)
  {
    return Mesher(domain).generate(UniformSizeField(h)).mesh;
  }

  template <typename F> std::vector<double> sample(const Mesh &mesh, F f)
  {
    std::vector<double> u(mesh.n_vertices());
    for (std::size_t v = 0; v < u.size(); ++v)
      u[v] = f(mesh.points[v]);
    return u;
  }

  double linear_field(Point p)
  {
    return 1.0 + 2.0 * p.x - 3.0 * p.y;
  }
  double smooth_field(Point p)
  {
    return std::sin(2.0 * p.x) * std::cos(3.0 * p.y);
  }

  /// Random points inside the L-shape.
  std::vector<Point> random_points(std::size_t n, unsigned seed)
  {
    std::mt19937                           rng(seed);
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    std::vector<Point>                     points;
    while (points.size() < n)
      {
        const Point p{d(rng), d(rng)};
        if (!(p.x > 0 && p.y < 0))
          points.push_back(p);
      }
    return points;
  }
} // namespace

TEST(FieldTransfer, ReproducesALinearFieldExactlyOnTriangles)
{
  const Domain domain   = l_shape_domain();
  const Mesh   old_mesh = mesh_of(domain, 0.1), new_mesh = mesh_of(domain, 0.067);
  const auto   moved = transfer_nodal_field(old_mesh, sample(old_mesh, linear_field), new_mesh);
  ASSERT_EQ(moved.size(), new_mesh.n_vertices());
  for (std::size_t v = 0; v < moved.size(); ++v)
    EXPECT_NEAR(moved[v], linear_field(new_mesh.points[v]), 1e-12) << "vertex " << v;
}

TEST(FieldTransfer, ReproducesALinearFieldAndItsGradientOnQuads)
{
  const Domain         domain = l_shape_domain();
  const Mesh           quads  = split_into_quads(mesh_of(domain, 0.15));
  const FieldEvaluator evaluator(quads);
  const auto           points = random_points(2000, 7);
  std::vector<double>  values, gradients;
  evaluator.values_and_gradients(sample(quads, linear_field), points, values, gradients);
  for (std::size_t i = 0; i < points.size(); ++i)
    {
      EXPECT_NEAR(values[i], linear_field(points[i]), 1e-11);
      EXPECT_NEAR(gradients[2 * i], 2.0, 1e-9);
      EXPECT_NEAR(gradients[2 * i + 1], -3.0, 1e-9);
    }
}

TEST(FieldTransfer, VectorFieldsKeepTheirComponentsApart)
{
  const Domain        domain   = l_shape_domain();
  const Mesh          old_mesh = mesh_of(domain, 0.2), new_mesh = mesh_of(domain, 0.13);
  std::vector<double> u(2 * old_mesh.n_vertices());
  for (std::size_t v = 0; v < old_mesh.n_vertices(); ++v)
    {
      u[2 * v]     = old_mesh.points[v].x;
      u[2 * v + 1] = 5.0 - old_mesh.points[v].y;
    }
  const auto moved = transfer_nodal_field(old_mesh, u, new_mesh, 2);
  for (std::size_t v = 0; v < new_mesh.n_vertices(); ++v)
    {
      EXPECT_NEAR(moved[2 * v], new_mesh.points[v].x, 1e-12);
      EXPECT_NEAR(moved[2 * v + 1], 5.0 - new_mesh.points[v].y, 1e-12);
    }
  EXPECT_THROW(transfer_nodal_field(old_mesh, u, new_mesh, 3), InputError);
}

// Interpolation error of P1 is O(h²) in values and O(h) in gradients: halving h must
// divide the largest value error by about 4 and the gradient error by about 2.
TEST(FieldTransfer, SmoothFieldsConvergeAtTheExpectedOrder)
{
  const Domain domain         = l_shape_domain();
  const auto   points         = random_points(4000, 11);
  double       value_error[2] = {0, 0}, gradient_error[2] = {0, 0};
  const double h[2] = {0.1, 0.05};
  for (int level = 0; level < 2; ++level)
    {
      for (const bool quads : {false, true})
        {
          Mesh mesh = mesh_of(domain, h[level]);
          if (quads)
            mesh = split_into_quads(mesh);
          const FieldEvaluator evaluator(mesh);
          std::vector<double>  values, gradients;
          evaluator.values_and_gradients(sample(mesh, smooth_field), points, values, gradients);
          double ve = 0, ge = 0;
          for (std::size_t i = 0; i < points.size(); ++i)
            {
              const Point p   = points[i];
              ve              = std::max(ve, std::abs(values[i] - smooth_field(p)));
              const double gx = 2.0 * std::cos(2.0 * p.x) * std::cos(3.0 * p.y);
              const double gy = -3.0 * std::sin(2.0 * p.x) * std::sin(3.0 * p.y);
              ge              = std::max(ge, std::hypot(gradients[2 * i] - gx, gradients[2 * i + 1] - gy));
            }
          if (!quads)
            {
              value_error[level]    = ve;
              gradient_error[level] = ge;
            }
          else
            {
              // The split halves the edges: the quad mesh is more accurate still.
              EXPECT_LT(ve, value_error[level]);
            }
        }
    }
  EXPECT_GT(value_error[0] / value_error[1], 3.0);
  EXPECT_LT(value_error[0] / value_error[1], 5.5);
  EXPECT_GT(gradient_error[0] / gradient_error[1], 1.5);
}

TEST(FieldTransfer, PointsJustOutsideGetTheNearestBoundaryValue)
{
  const Domain         domain = l_shape_domain();
  const Mesh           mesh   = mesh_of(domain, 0.1);
  const FieldEvaluator evaluator(mesh);
  const auto           u = sample(mesh, linear_field);
  // 1e-9 beyond the top side y = 1 and the re-entrant side x = 0, y < 0.
  const std::vector<Point> outside = {{0.3, 1.0 + 1e-9}, {1e-9, -0.4}};
  const auto               values  = evaluator.values(u, outside);
  EXPECT_FALSE(evaluator.locate(outside[0]).inside);
  EXPECT_NEAR(values[0], linear_field({0.3, 1.0}), 1e-8);
  EXPECT_NEAR(values[1], linear_field({0.0, -0.4}), 1e-8);
}

TEST(SplitIntoQuads, KeepsAreaRegionsAndBoundaryWithConvexCounterClockwiseQuads)
{
  const Domain domain = l_shape_domain();
  const Mesh   tri    = mesh_of(domain, 0.2);
  const Mesh   quad   = split_into_quads(tri);
  EXPECT_EQ(quad.n_triangles(), 0u);
  EXPECT_EQ(quad.n_quads(), 3 * tri.n_triangles());
  EXPECT_EQ(quad.boundary_edges.size(), 2 * tri.boundary_edges.size());
  EXPECT_EQ(quad.quad_region.size(), quad.n_quads());
  // Euler: V = V_tri + E_tri + T_tri.
  const std::size_t n_edges = (3 * tri.n_triangles() + tri.boundary_edges.size()) / 2;
  EXPECT_EQ(quad.n_vertices(), tri.n_vertices() + n_edges + tri.n_triangles());
  double area = 0.0;
  for (std::size_t q = 0; q < quad.n_quads(); ++q)
    {
      Point p[4];
      for (int k = 0; k < 4; ++k)
        p[k] = quad.points[quad.quads[4 * q + k]];
      for (int k = 0; k < 4; ++k)
        EXPECT_GT(orient2d(p[(k + 3) % 4], p[k], p[(k + 1) % 4]), 0) << "quad " << q;
      area += 0.5 * (cross(p[0], p[1]) + cross(p[1], p[2]) + cross(p[2], p[3]) + cross(p[3], p[0]));
    }
  EXPECT_NEAR(area, 3.0, 1e-12);
  for (const BoundaryEdge &e : quad.boundary_edges)
    EXPECT_NE(quad.vertex_flags[e.a] & vertex_boundary, 0);
}

TEST(MixedCellMesh, NumbersTrianglesThenQuads)
{
  Mesh mesh;
  mesh.points       = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {2, 0}};
  mesh.triangles    = {1, 4, 2};
  mesh.quads        = {0, 1, 2, 3};
  const CellMesh cm = make_mixed_cell_mesh(mesh);
  ASSERT_EQ(cm.n_cells(), 2u);
  EXPECT_EQ(cm.n_cell_vertices(0), 3u);
  EXPECT_EQ(cm.n_cell_vertices(1), 4u);
  EXPECT_EQ(cm.cell_vertex(1, 3), 3u);
  EXPECT_NO_THROW(validate_cell_mesh(cm));
  const FieldEvaluator evaluator(mesh);
  EXPECT_EQ(evaluator.locate({0.5, 0.5}).cell, 1u);
  EXPECT_EQ(evaluator.locate({1.2, 0.1}).cell, 0u);
}
