// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file triangulation.h
/// Stage 4 of the pipeline (§4): the constrained Delaunay triangulation of all nodes.
/// The boundary triangulation of stage 2 (regions.h) is one too.
///
/// The paper builds it frontally (Lo's method with fronts Γ_d and Γ_nd); afdmesh
/// computes the same constrained Delaunay triangulation incrementally: points are
/// inserted in a spatially coherent order (biased randomised insertion along a Hilbert
/// curve), located by walking from the last triangle, and the Delaunay property is
/// restored by Lawson flips that never flip a constrained edge; a constraint is
/// recovered by flipping away the edges it crosses (Sloan 1993), then Lawson flips
/// restore the constrained Delaunay property around it. Topology is apart from
/// geometry: points are only compared through orient2d and incircle (predicates.h).
#pragma once

#include <afd/core/mesh.h>
#include <afd/core/progress.h>
#include <afd/core/types.h>

#include <memory>
#include <vector>

namespace afd
{
  class Triangulation
  {
  public:
    /// Label of triangles outside the meshed domain (and of new triangles until
    /// labelled).
    static constexpr int no_label = -1;

    /// Prepares a triangulation for points inside `box` (enclosed by a super-triangle
    /// whose three vertices are not counted as vertices). Reserves for `expected` points.
    explicit Triangulation(const BoundingBox &box, std::size_t expected = 0);

    /// Inserts all points in a spatially coherent order (BRIO along a Hilbert curve) and
    /// returns the vertex id of each input point, in input order. A point equal to an
    /// existing vertex gets that vertex's id. Vertex ids are 0, 1, 2, ... in order of
    /// first appearance; they do not count the super-triangle. `progress` gets the
    /// fraction of the points inserted, about every 1 %.
    std::vector<VertexId> insert_points(const std::vector<Point> &points, const StageProgress &progress = {});

    /// Inserts one point, starting the walk at `hint` if given. A point exactly on a
    /// constrained edge splits it; both halves keep the tag and the direction.
    /// Throws NonFiniteError for NaN/inf and InputError (with the coordinates) for a
    /// point outside the super-triangle.
    VertexId insert_point(Point p, TriangleId hint = invalid_index);

    /// Makes a–b an edge (a chain of edges if vertices lie on it) and marks it
    /// constrained with `tag` (e.g. the input segment id). Throws IntersectionError if
    /// it crosses a constrained edge (naming both tags).
    void insert_constraint(VertexId a, VertexId b, Index tag);

    /// A triangle containing p (on its boundary counts), by walking from `hint`
    /// (default: the triangle of the last insertion); invalid_index if p lies outside
    /// the super-triangle. Not thread-safe: the walk remembers its last position.
    TriangleId locate(Point p, TriangleId hint = invalid_index) const;

    std::size_t n_vertices() const;
    /// Number of triangles, super-triangle ones included. Triangles are never deleted
    /// (every operation is a split or a flip), so ids 0 .. n_triangles() − 1 are all
    /// in use.
    std::size_t n_triangles() const;
    /// True for every id below n_triangles() (no triangle is ever deleted).
    bool  is_live(TriangleId t) const;
    Point point(VertexId v) const;
    /// Vertex k of t; super-triangle vertices are reported as invalid_index.
    VertexId vertex(TriangleId t, int k) const;
    /// The triangle across edge (v_k, v_{k+1}) of t, or invalid_index.
    TriangleId neighbor(TriangleId t, int k) const;
    /// True if t touches a super-triangle vertex.
    bool touches_super(TriangleId t) const;
    /// Tag of the constraint on edge k of t, or invalid_index if not constrained.
    Index constraint_tag(TriangleId t, int k) const;

    /// Connected components of the triangles, two triangles being connected when they
    /// share an unconstrained edge: component[t] for every triangle t.
    /// `depth[c]` (optional) is the least number of constrained edges crossed from the
    /// component touching the super-triangle (depth 0) to component c.
    std::vector<Index> components(std::vector<int> *depth = nullptr) const;

    /// The label of t (its region id, or no_label). Triangles made by inserting a point
    /// take the label of the triangle they split, and a flip keeps the labels of its
    /// two triangles (which never differ: constrained edges are never flipped and points
    /// are inserted inside one labelled area).
    int  label(TriangleId t) const;
    void set_label(TriangleId t, int label);

    /// The triangles with label != no_label as a Mesh: points in vertex-id order,
    /// triangles counter-clockwise, region = label, neighbours (invalid_index across the
    /// boundary of the labelled area), constrained_edge, and boundary_edges from the
    /// constraint tags (`tag_marker[tag]` gives the marker, `tag` becomes
    /// BoundaryEdge::segment): each constrained edge is listed once, oriented in the
    /// direction of its constraint as inserted (insert_constraint's a → b).
    Mesh extract(const std::vector<int> &tag_marker) const;

    /// Inserts the points in the order given (no reordering): for small batches
    /// whose order is already coherent, e.g. boundary nodes along their segments.
    /// Same ids and duplicate rule as insert_points().
    std::vector<VertexId> insert_points_in_order(const std::vector<Point> &points);

    /// Number of constrained edges (each counted once).
    std::size_t n_constrained_edges() const;

    /// A deep copy (an explicit call: the arrays are large).
    Triangulation clone() const;

    ~Triangulation();
    Triangulation(const Triangulation &)            = delete;
    Triangulation &operator=(const Triangulation &) = delete;
    Triangulation(Triangulation &&) noexcept;
    Triangulation &operator=(Triangulation &&) noexcept;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_; // pimpl keeps the hot data layout private
  };
} // namespace afd
