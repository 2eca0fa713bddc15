// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file field_transfer.h
/// Transfer of nodal finite element fields (P1 triangles, Q1 quadrilaterals) from an
/// old mesh to a new, unrelated one: values and gradients at arbitrary points, with
/// afdmesh's own PointLocator on the old mesh. No deal.II type here, so the transfer
/// works for any solver that stores one value per vertex (the vertex order of an
/// afd::Mesh is the vertex order of the deal.II triangulation made from it, see
/// dealii_mesh.h).
///
/// Specificities of this implementation: quadrilaterals are located through their two
/// triangles (v0 v1 v2) and (v0 v2 v3) — a strictly convex quad is their union — and
/// the reference coordinates of the bilinear map are then found by Newton's method
/// started from the triangle's barycentric coordinates (exact for parallelograms, so
/// one or two steps suffice on the mesher's quads).
#pragma once

#include <afd/core/mesh.h>
#include <afd/core/point_locator.h>

#include <array>
#include <memory>
#include <vector>

namespace afd
{
  /// Cells of a mixed mesh are numbered triangles first, then quads:
  /// cell c < n_triangles() is triangle c, otherwise quad c − n_triangles().
  struct CellLocation
  {
    Index cell = invalid_index;
    /// Shape function weights of the cell's vertices (3 for a triangle, 4 for a quad,
    /// in the order of Mesh::triangles / Mesh::quads); they sum to 1.
    std::array<double, 4> weights{};
    /// Gradients of those shape functions at the point: (d/dx, d/dy) per vertex.
    std::array<Point, 4> shape_gradients{};
    unsigned             n_vertices = 0;
    bool                 inside     = false; ///< false: outside the old mesh, nearest cell used
    /// Aux triangle hit (pass it back as a hint for the next, nearby point).
    TriangleId hint = invalid_index;
  };

  /// Evaluates nodal fields of one (old) mesh anywhere.
  class FieldEvaluator
  {
  public:
    /// @param mesh triangles and/or quads (CCW; quads strictly convex). Copied: the
    ///        evaluator does not keep a reference to it.
    /// @throws InputError if the mesh has no cell.
    explicit FieldEvaluator(const Mesh &mesh);
    ~FieldEvaluator();
    FieldEvaluator(FieldEvaluator &&) noexcept;
    FieldEvaluator &operator=(FieldEvaluator &&) noexcept;

    /// The cell containing p and its shape functions there. Points outside the mesh get
    /// the nearest triangle (or quad half) with clamped coordinates: the value of the
    /// nearest point of the mesh, so a new boundary node that lies a rounding error
    /// outside the old polygon still gets a sensible value.
    CellLocation locate(Point p, TriangleId hint = invalid_index) const;

    /// Values of a field at `points`. `nodal[n_components*v + j]` is component j at
    /// vertex v of the old mesh; the result is laid out the same way per point.
    /// @throws InputError if `nodal` has the wrong size.
    std::vector<double> values(const std::vector<double> &nodal, const std::vector<Point> &points,
                               unsigned n_components = 1) const;

    /// Values and gradients: `gradients[2*(n_components*i + j) + d]` is
    /// ∂u_j/∂x_d at point i.
    void values_and_gradients(const std::vector<double> &nodal, const std::vector<Point> &points,
                              std::vector<double> &values, std::vector<double> &gradients,
                              unsigned n_components = 1) const;

    std::size_t n_vertices() const;
    std::size_t n_cells() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };

  /// The nodal field of `old_mesh` interpolated at the vertices of `new_mesh`
  /// (layout as in FieldEvaluator::values).
  std::vector<double> transfer_nodal_field(const Mesh &old_mesh, const std::vector<double> &old_nodal,
                                           const Mesh &new_mesh, unsigned n_components = 1);
} // namespace afd
