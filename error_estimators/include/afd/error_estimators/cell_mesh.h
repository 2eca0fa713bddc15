// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file cell_mesh.h
/// A mixed triangle/quadrilateral mesh on plain index arrays, the input of the error
/// estimators. It carries no deal.II type, so a solver of any kind can hand over its
/// mesh and a nodal solution; `make_cell_mesh` turns the mesher's afd::Mesh into one.
#pragma once

#include <afd/core/mesh.h>
#include <afd/core/types.h>

#include <vector>

namespace afd
{
  /// Cells stored in compressed-row form: cell @f$c@f$ has the vertices
  /// `cell_vertices[cell_offsets[c] .. cell_offsets[c+1])`, counter-clockwise.
  /// Three vertices make a linear (P1) triangle, four a bilinear (Q1) quadrilateral.
  struct CellMesh
  {
    std::vector<Point>    points;
    std::vector<Index>    cell_offsets{0}; ///< n_cells() + 1 entries, starting at 0
    std::vector<VertexId> cell_vertices;

    std::size_t n_points() const { return points.size(); }
    std::size_t n_cells() const { return cell_offsets.empty() ? 0 : cell_offsets.size() - 1; }
    unsigned    n_cell_vertices(std::size_t c) const { return cell_offsets[c + 1] - cell_offsets[c]; }
    VertexId    cell_vertex(std::size_t c, unsigned k) const { return cell_vertices[cell_offsets[c] + k]; }
    /// Appends a cell with the given vertices (3 or 4, counter-clockwise).
    void add_cell(std::initializer_list<VertexId> vertices);
  };

  /// The triangles of `mesh` as a CellMesh (points copied, one cell per triangle, in
  /// the same order, so per-cell results index like Mesh::triangles / 3).
  CellMesh make_cell_mesh(const Mesh &mesh);

  /// Checks what the estimators rely on: offsets start at 0 and grow, every cell has 3
  /// or 4 vertices with valid ids, coordinates are finite, triangles are
  /// counter-clockwise and quadrilaterals strictly convex and counter-clockwise (so
  /// the bilinear map has a positive Jacobian everywhere; tested with the exact
  /// orient2d).
  /// @throws InputError naming the cell and its first vertex.
  void validate_cell_mesh(const CellMesh &mesh);

  /// Area of every cell (shoelace formula; exact for straight-sided cells).
  std::vector<double> cell_areas(const CellMesh &mesh);

  /// Size @f$h_K@f$ of every cell: the mean length of its edges, the measure in which
  /// afdmesh's size fields are expressed (target edge length, see size_field.h).
  std::vector<double> cell_sizes(const CellMesh &mesh);

  /// Centroid (centre of area) of every cell.
  std::vector<Point> cell_centroids(const CellMesh &mesh);
} // namespace afd
