// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file field_transfer.cpp
/// Nodal field transfer between unrelated meshes (see field_transfer.h).

#include <afd/core/errors.h>
#include <afd/solver_bridge/field_transfer.h>

#include <cmath>
#include <string>

namespace afd
{
  struct FieldEvaluator::Impl
  {
    // The old mesh's cells plus a triangles-only copy for the locator: triangle t of
    // `aux` is triangle t of the mesh for t < n_tri, then quad halves 2q, 2q+1.
    std::vector<Point>            points;
    std::vector<VertexId>         triangles;
    std::vector<VertexId>         quads;
    std::size_t                   n_tri = 0;
    Mesh                          aux;
    std::unique_ptr<PointLocator> locator;
    double                        near2 = 0.0; ///< (2 typical cell sizes)²: "close" for hints

    explicit Impl(const Mesh &mesh)
        : points(mesh.points)
        , triangles(mesh.triangles)
        , quads(mesh.quads)
        , n_tri(mesh.n_triangles())
    {
      if (mesh.n_triangles() + mesh.n_quads() == 0)
        throw InputError("field transfer: the old mesh has no cell");
      aux.points    = mesh.points;
      aux.triangles = mesh.triangles;
      aux.triangles.reserve(mesh.triangles.size() + 6 * mesh.n_quads());
      for (std::size_t q = 0; q < mesh.n_quads(); ++q)
        {
          const VertexId *v = &mesh.quads[4 * q];
          aux.triangles.insert(aux.triangles.end(), {v[0], v[1], v[2], v[0], v[2], v[3]});
        }
      compute_neighbors(aux);
      locator = std::make_unique<PointLocator>(aux);
      BoundingBox box;
      for (const Point &p : points)
        box.add(p);
      near2 = 4.0 * box.width() * box.height() / double(aux.n_triangles());
    }

    CellLocation locate(Point p, TriangleId hint) const
    {
      const Location2D loc = locator->locate(p, hint);
      CellLocation     out;
      out.inside         = loc.inside;
      out.hint           = loc.triangle;
      const TriangleId t = loc.triangle;
      const auto      &b = loc.barycentric;
      if (t < n_tri)
        {
          out.cell       = t;
          out.n_vertices = 3;
          const Point a = points[triangles[3 * t]], c1 = points[triangles[3 * t + 1]],
                      c2 = points[triangles[3 * t + 2]];
          // P1 gradients: ∇λ_k = rot90(opposite edge) / (2 area).
          const double two_area = cross(c1 - a, c2 - a);
          const Point  e0 = c2 - c1, e1 = a - c2, e2 = c1 - a;
          out.weights         = {b[0], b[1], b[2], 0.0};
          out.shape_gradients = {Point{-e0.y / two_area, e0.x / two_area},
                                 Point{-e1.y / two_area, e1.x / two_area},
                                 Point{-e2.y / two_area, e2.x / two_area}, Point{}};
          return out;
        }
      const std::size_t half = t - n_tri, q = half / 2;
      out.cell           = Index(n_tri + q);
      out.n_vertices     = 4;
      const VertexId *v  = &quads[4 * q];
      const Point     x0 = points[v[0]], x1 = points[v[1]], x2 = points[v[2]], x3 = points[v[3]];
      // Reference square (0,0),(1,0),(1,1),(0,1) for v0..v3. Start from the
      // barycentric coordinates in half (v0 v1 v2) → (b1+b2, b2) or (v0 v2 v3) →
      // (b1, b1+b2): exact when the quad is a parallelogram.
      double xi  = half % 2 == 0 ? b[1] + b[2] : b[1];
      double eta = half % 2 == 0 ? b[2] : b[1] + b[2];
      // The target: the point itself, or its clamped projection when outside.
      const Point target = b[0] * points[aux.triangles[3 * t]] + b[1] * points[aux.triangles[3 * t + 1]] +
                           b[2] * points[aux.triangles[3 * t + 2]];
      Point dxi, deta;
      for (int it = 0; it < 8; ++it)
        {
          const Point x =
              (1 - xi) * (1 - eta) * x0 + xi * (1 - eta) * x1 + xi * eta * x2 + (1 - xi) * eta * x3;
          dxi              = (1 - eta) * (x1 - x0) + eta * (x2 - x3);
          deta             = (1 - xi) * (x3 - x0) + xi * (x2 - x1);
          const Point  r   = target - x;
          const double det = cross(dxi, deta);
          const double dx  = (r.x * deta.y - r.y * deta.x) / det;
          const double de  = (dxi.x * r.y - dxi.y * r.x) / det;
          xi += dx;
          eta += de;
          // Converged to round-off relative to the reference square.
          if (std::abs(dx) + std::abs(de) < 1e-14)
            break;
        }
      xi          = std::clamp(xi, 0.0, 1.0);
      eta         = std::clamp(eta, 0.0, 1.0);
      dxi         = (1 - eta) * (x1 - x0) + eta * (x2 - x3);
      deta        = (1 - xi) * (x3 - x0) + xi * (x2 - x1);
      out.weights = {(1 - xi) * (1 - eta), xi * (1 - eta), xi * eta, (1 - xi) * eta};
      // ∇N = J^{-T} ∇_ref N with J = [dxi deta] (columns).
      const double det       = cross(dxi, deta);
      const double ref[4][2] = {{-(1 - eta), -(1 - xi)}, {1 - eta, -xi}, {eta, xi}, {-eta, 1 - xi}};
      for (int k = 0; k < 4; ++k)
        {
          const double gx        = (deta.y * ref[k][0] - dxi.y * ref[k][1]) / det;
          const double gy        = (-deta.x * ref[k][0] + dxi.x * ref[k][1]) / det;
          out.shape_gradients[k] = {gx, gy};
        }
      return out;
    }

    /// The previous answer is a good start only if the previous point was close (the
    /// vertices of a new mesh mostly are); otherwise the locator's grid is better than
    /// a walk across the mesh.
    TriangleId hint_for(const std::vector<Point> &p, std::size_t i, TriangleId previous) const
    {
      return i > 0 && squared_distance(p[i], p[i - 1]) < near2 ? previous : invalid_index;
    }

    const VertexId *cell_vertices(Index c) const
    {
      return c < n_tri ? &triangles[3 * c] : &quads[4 * (c - n_tri)];
    }

    /// Locates every point in turn (each search started from the previous answer when
    /// that is near) and calls f(i, location, vertices of its cell).
    template <class F> void for_each_location(const std::vector<Point> &points, F &&f) const
    {
      TriangleId hint = invalid_index;
      for (std::size_t i = 0; i < points.size(); ++i)
        {
          const CellLocation loc = locate(points[i], hint_for(points, i, hint));
          hint                   = loc.hint;
          f(i, loc, cell_vertices(loc.cell));
        }
    }
  };

  FieldEvaluator::FieldEvaluator(const Mesh &mesh)
      : impl_(std::make_unique<Impl>(mesh))
  {
  }
  FieldEvaluator::~FieldEvaluator()                                     = default;
  FieldEvaluator::FieldEvaluator(FieldEvaluator &&) noexcept            = default;
  FieldEvaluator &FieldEvaluator::operator=(FieldEvaluator &&) noexcept = default;

  std::size_t FieldEvaluator::n_vertices() const
  {
    return impl_->points.size();
  }
  std::size_t FieldEvaluator::n_cells() const
  {
    return impl_->n_tri + impl_->quads.size() / 4;
  }

  CellLocation FieldEvaluator::locate(Point p, TriangleId hint) const
  {
    return impl_->locate(p, hint);
  }

  namespace
  {
    void check_size(const std::vector<double> &nodal, std::size_t n_vertices, unsigned n_components)
    {
      if (n_components == 0 || nodal.size() != std::size_t(n_components) * n_vertices)
        throw InputError("field transfer: " + std::to_string(nodal.size()) + " nodal values for " +
                         std::to_string(n_vertices) + " vertices and " + std::to_string(n_components) +
                         " components");
    }
  } // namespace

  std::vector<double> FieldEvaluator::values(const std::vector<double> &nodal,
                                             const std::vector<Point> &points, unsigned n_components) const
  {
    check_size(nodal, n_vertices(), n_components);
    std::vector<double> out(points.size() * n_components, 0.0);
    impl_->for_each_location(points, [&](std::size_t i, const CellLocation &loc, const VertexId *v) {
      for (unsigned j = 0; j < n_components; ++j)
        {
          double s = 0.0;
          for (unsigned k = 0; k < loc.n_vertices; ++k)
            s += loc.weights[k] * nodal[std::size_t(n_components) * v[k] + j];
          out[std::size_t(n_components) * i + j] = s;
        }
    });
    return out;
  }

  void FieldEvaluator::values_and_gradients(const std::vector<double> &nodal,
                                            const std::vector<Point> &points, std::vector<double> &values,
                                            std::vector<double> &gradients, unsigned n_components) const
  {
    check_size(nodal, n_vertices(), n_components);
    values.assign(points.size() * n_components, 0.0);
    gradients.assign(2 * points.size() * n_components, 0.0);
    impl_->for_each_location(points, [&](std::size_t i, const CellLocation &loc, const VertexId *v) {
      for (unsigned j = 0; j < n_components; ++j)
        {
          double s = 0.0, gx = 0.0, gy = 0.0;
          for (unsigned k = 0; k < loc.n_vertices; ++k)
            {
              const double u = nodal[std::size_t(n_components) * v[k] + j];
              s += loc.weights[k] * u;
              gx += loc.shape_gradients[k].x * u;
              gy += loc.shape_gradients[k].y * u;
            }
          const std::size_t o  = std::size_t(n_components) * i + j;
          values[o]            = s;
          gradients[2 * o]     = gx;
          gradients[2 * o + 1] = gy;
        }
    });
  }

  std::vector<double> transfer_nodal_field(const Mesh &old_mesh, const std::vector<double> &old_nodal,
                                           const Mesh &new_mesh, unsigned n_components)
  {
    const FieldEvaluator evaluator(old_mesh);
    return evaluator.values(old_nodal, new_mesh.points, n_components);
  }
} // namespace afd
