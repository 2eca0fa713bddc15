// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Plain-array mixed meshes for the error estimators: conversion from the mesher's
// Mesh, validation and per-cell measures.
#include <afd/error_estimators/cell_mesh.h>

#include <afd/core/errors.h>
#include <afd/core/predicates.h>

#include <string>

namespace afd
{
  void CellMesh::add_cell(std::initializer_list<VertexId> vertices)
  {
    if (cell_offsets.empty())
      cell_offsets.push_back(0);
    cell_vertices.insert(cell_vertices.end(), vertices.begin(), vertices.end());
    cell_offsets.push_back(static_cast<Index>(cell_vertices.size()));
  }

  CellMesh make_cell_mesh(const Mesh &mesh)
  {
    CellMesh cells;
    cells.points        = mesh.points;
    cells.cell_vertices = mesh.triangles;
    cells.cell_offsets.resize(mesh.n_triangles() + 1);
    for (std::size_t t = 0; t <= mesh.n_triangles(); ++t)
      cells.cell_offsets[t] = static_cast<Index>(3 * t);
    return cells;
  }

  namespace
  {
    [[noreturn]] void fail_cell(const CellMesh &mesh, std::size_t c, const std::string &why)
    {
      Location where;
      if (c < mesh.n_cells() && mesh.cell_offsets[c] < mesh.cell_vertices.size())
        {
          const VertexId v = mesh.cell_vertices[mesh.cell_offsets[c]];
          where.vertex     = static_cast<int>(v);
          if (v < mesh.points.size())
            where.where = mesh.points[v];
        }
      throw InputError("cell " + std::to_string(c) + ": " + why, where);
    }
  } // namespace

  void validate_cell_mesh(const CellMesh &mesh)
  {
    if (mesh.cell_offsets.empty() || mesh.cell_offsets.front() != 0)
      throw InputError("cell mesh: cell_offsets must start with 0");
    if (mesh.cell_offsets.back() != mesh.cell_vertices.size())
      throw InputError("cell mesh: the last cell offset (" + std::to_string(mesh.cell_offsets.back()) +
                       ") must equal the number of cell vertices (" +
                       std::to_string(mesh.cell_vertices.size()) + ")");
    for (std::size_t i = 0; i < mesh.points.size(); ++i)
      if (!is_finite(mesh.points[i]))
        {
          Location where;
          where.vertex = static_cast<int>(i);
          throw NonFiniteError("cell mesh: point " + std::to_string(i) + " has a non-finite coordinate",
                               where);
        }
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      {
        if (mesh.cell_offsets[c + 1] < mesh.cell_offsets[c])
          throw InputError("cell mesh: cell_offsets decrease at cell " + std::to_string(c));
        const unsigned n = mesh.n_cell_vertices(c);
        if (n != 3 && n != 4)
          fail_cell(mesh, c,
                    "has " + std::to_string(n) +
                        " vertices; only triangles (3) and quadrilaterals (4) are supported");
        for (unsigned k = 0; k < n; ++k)
          if (mesh.cell_vertex(c, k) >= mesh.points.size())
            fail_cell(mesh, c,
                      "vertex id " + std::to_string(mesh.cell_vertex(c, k)) + " is out of range (" +
                          std::to_string(mesh.points.size()) + " points)");
        // Every corner turning left means counter-clockwise and, for four vertices,
        // strictly convex: the bilinear map is then invertible on the whole cell.
        for (unsigned k = 0; k < n; ++k)
          {
            const Point a = mesh.points[mesh.cell_vertex(c, k)];
            const Point b = mesh.points[mesh.cell_vertex(c, (k + 1) % n)];
            const Point d = mesh.points[mesh.cell_vertex(c, (k + 2) % n)];
            if (orient2d(a, b, d) <= 0)
              fail_cell(mesh, c,
                        n == 3 ? "is degenerate or clockwise; give the vertices counter-clockwise"
                               : "is not strictly convex and counter-clockwise");
          }
      }
  }

  namespace
  {
    /// The sum of f(p_k, p_{k+1}) over the edges of cell c, in vertex order.
    template <class F> double sum_over_edges(const CellMesh &mesh, std::size_t c, F &&f)
    {
      const unsigned n   = mesh.n_cell_vertices(c);
      double         sum = 0.0;
      for (unsigned k = 0; k < n; ++k)
        sum += f(mesh.points[mesh.cell_vertex(c, k)], mesh.points[mesh.cell_vertex(c, (k + 1) % n)]);
      return sum;
    }
  } // namespace

  std::vector<double> cell_areas(const CellMesh &mesh)
  {
    std::vector<double> areas(mesh.n_cells());
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      areas[c] = 0.5 * sum_over_edges(mesh, c, [](Point p, Point q) { return cross(p, q); });
    return areas;
  }

  std::vector<double> cell_sizes(const CellMesh &mesh)
  {
    std::vector<double> sizes(mesh.n_cells());
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      {
        const unsigned n   = mesh.n_cell_vertices(c);
        const double   sum = sum_over_edges(mesh, c, [](Point p, Point q) { return distance(p, q); });
        sizes[c]           = n > 0 ? sum / n : 0.0;
      }
    return sizes;
  }

  std::vector<Point> cell_centroids(const CellMesh &mesh)
  {
    std::vector<Point> centroids(mesh.n_cells());
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      {
        const unsigned n = mesh.n_cell_vertices(c);
        if (n == 0)
          continue;
        // Fan of triangles from vertex 0, relative to it for accuracy far from the
        // origin: centre of area = Σ A_i g_i / Σ A_i.
        const Point o    = mesh.points[mesh.cell_vertex(c, 0)];
        double      area = 0.0;
        Point       moment{0.0, 0.0};
        for (unsigned k = 1; k + 1 < n; ++k)
          {
            const Point  b = mesh.points[mesh.cell_vertex(c, k)] - o;
            const Point  d = mesh.points[mesh.cell_vertex(c, k + 1)] - o;
            const double a = 0.5 * cross(b, d);
            area += a;
            moment = moment + (a / 3.0) * (b + d);
          }
        centroids[c] = o + (1.0 / area) * moment;
      }
    return centroids;
  }
} // namespace afd
