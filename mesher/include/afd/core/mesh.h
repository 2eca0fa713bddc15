// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file mesh.h
/// The output mesh: a struct of index arrays (no pointers), as every later stage
/// (smoothing, quality, quads, output, the deal.II bridge, field transfer) reads it.
#pragma once

#include <afd/core/types.h>

#include <vector>

namespace afd
{
  /// Bits of Mesh::vertex_flags.
  enum VertexFlag : std::uint8_t
  {
    vertex_input    = 1, ///< an input point of the domain (kept exactly)
    vertex_boundary = 2, ///< lies on an input segment (boundary, interface or constraint)
  };

  /// A mesh edge lying on an input segment, oriented as the input segment (a → b).
  struct BoundaryEdge
  {
    VertexId  a       = invalid_index;
    VertexId  b       = invalid_index;
    SegmentId segment = invalid_index; ///< the input segment (Domain::segments index)
    int       marker  = 0;
  };

  struct Mesh
  {
    std::vector<Point>        points;
    std::vector<std::uint8_t> vertex_flags;

    /// Triangle t has vertices triangles[3t+k], k = 0,1,2, counter-clockwise.
    std::vector<VertexId> triangles;
    /// neighbors[3t+k] is the triangle across edge (v_k, v_{k+1}); invalid_index on
    /// the boundary of the meshed domain.
    std::vector<TriangleId> neighbors;
    /// constrained_edge[3t+k] != 0 when edge (v_k, v_{k+1}) lies on an input segment.
    std::vector<std::uint8_t> constrained_edge;
    std::vector<int>          triangle_region;

    /// Quadrilaterals (the quad stage fills them; triangles and quads together cover the
    /// domain): quads[4q+k], k = 0..3, counter-clockwise, strictly convex.
    std::vector<VertexId> quads;
    std::vector<int>      quad_region;

    /// Higher-order nodes, empty for linear meshes. triangle_midside[3t+k] is the node on
    /// edge (v_k, v_{k+1}) of triangle t; quad_midside[4q+k] likewise for quads;
    /// quad_centre[q] the centre node of 9-node quads (invalid_index for 8-node ones).
    /// element_order[t] / quad_order[q]: 1 or 2 (empty = all linear).
    std::vector<VertexId>     triangle_midside;
    std::vector<VertexId>     quad_midside;
    std::vector<VertexId>     quad_centre;
    std::vector<std::uint8_t> element_order;
    std::vector<std::uint8_t> quad_order;

    /// For each vertex, the curve (Domain::curves index) it lies on, or invalid_index;
    /// empty when the domain has no curves.
    std::vector<Index> vertex_curve;

    /// Every mesh edge that lies on an input segment, once, with its marker.
    std::vector<BoundaryEdge> boundary_edges;
    /// input_vertex[i] is the mesh vertex of Domain::points[i].
    std::vector<VertexId> input_vertex;

    std::size_t n_vertices() const { return points.size(); }
    std::size_t n_triangles() const { return triangles.size() / 3; }
    std::size_t n_quads() const { return quads.size() / 4; }
    Point       vertex(TriangleId t, int k) const { return points[triangles[3 * t + k]]; }
    double      triangle_area(TriangleId t) const;
    double      total_area() const;
  };

  /// Fills `neighbors` from `triangles` (edges shared by two triangles). O(n).
  void compute_neighbors(Mesh &mesh);

  /// Removes the vertices no element uses (corner, midside or centre node) and numbers
  /// the rest in their order; everything numbered by vertex follows (elements,
  /// boundary edges, input vertices: invalid_index for a dropped one). O(n).
  /// @return the number of vertices removed.
  std::size_t drop_unused_vertices(Mesh &mesh);
} // namespace afd
