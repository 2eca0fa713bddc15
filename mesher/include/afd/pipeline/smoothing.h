/// @file smoothing.h
/// Stage 5 of the pipeline (the paper's §5): area-weighted centroid smoothing of the
/// interior nodes, eqs. (9)–(11), with Delaunay edge flips between passes. The smoothing
/// of mixed meshes after the quad conversion is in <afd/quads/mixed_smoothing.h>.
#pragma once

#include <afd/core/mesh.h>

#include <functional>
#include <vector>

namespace afd
{
  struct SmoothingOptions
  {
    /// Passes of eq. (9) (the paper found three to four sufficient). Followed by the
    /// equilateral passes below, two are enough: more of eq. (9) only drifts nodes of
    /// graded meshes towards the larger elements.
    unsigned max_iterations = 2;
    /// Stop when the largest move is below this fraction of the local edge length.
    double tolerance = 1e-3;
    /// Restore the (constrained) Delaunay property by edge flips between passes.
    bool flips = true;
    /// Accept a move only if the worst triangle around the node does not get worse
    /// (mean ratio 4√3·A/Σl²), unless it stays above 0.8. Plain centroid smoothing
    /// (false: the paper's eq. (9) alone) drifts nodes towards the larger elements of
    /// graded meshes and can lower the minimum angle after a few passes.
    bool keep_worst_shape = true;
    /// Passes after those of eq. (9) that move each node to the mean of the apexes of
    /// the equilateral triangles on the opposite edges of its star (0 = the paper's
    /// smoothing alone).
    unsigned equilateral_iterations = 8;
    /// Boundary nodes strictly inside straight input segments slide along their
    /// segment (input points and nodes on curves never move).
    bool slide_boundary = true;
  };

  struct SmoothingReport
  {
    unsigned    iterations    = 0;
    double      last_max_move = 0.0; ///< relative to the local mean edge length
    std::size_t n_flips       = 0;
    std::size_t n_rejected    = 0; ///< moves refused because they would invert an element
    /// Moves refused because they would worsen the worst triangle (keep_worst_shape).
    std::size_t n_not_improving = 0;
  };

  /// Moves every vertex without vertex_boundary to the area-weighted centroid of its
  /// surrounding elements (eq. (9)), never inverting an element. Keeps topology except
  /// for flips of unconstrained edges; keeps `neighbors` valid.
  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options = {});

  /// Area and centroid of a simple polygon.
  struct AreaCentroid
  {
    double area = 0.0; ///< positive for counter-clockwise vertices
    Point  centroid;
  };

  /// eqs. (10)–(11): area and centroid of the polygon with `n` vertices, for any n ≥ 3
  /// (triangles and quads alike). @pre the vertices are counter-clockwise and the area
  /// is not zero (the centroid is not finite otherwise).
  AreaCentroid polygon_area_centroid(const Point *vertices, std::size_t n);

  /// Lawson flips until every unconstrained interior edge (constrained_edge == 0, a
  /// neighbour on both sides, both triangles in the same region) is locally Delaunay
  /// (exact incircle). Never flips into an inverted triangle. Keeps `triangles`
  /// counter-clockwise and `neighbors` and `constrained_edge` consistent.
  /// @pre `neighbors` is valid. @return the number of flips.
  std::size_t flip_to_delaunay(Mesh &mesh);

  /// Helpers shared by smooth() and the mixed smoothing of the quad conversion
  /// (<afd/quads/mixed_smoothing.h>); not meant for other callers.
  namespace detail
  {
    /// Mean ratio 4√3·A / Σ l² of triangle abc: 1 for the equilateral, → 0 for slivers.
    /// A cheap stand-in for f_T (no trigonometry) to compare shapes.
    inline double mean_ratio(Point a, Point b, Point c)
    {
      const Point u = b - a, v = c - a, w = c - b;
      return 2 * 1.7320508075688772 * cross(u, v) / (dot(u, u) + dot(v, v) + dot(w, w));
    }

    /// The slot 3t + k of triangle t whose corner is vertex v. @pre v is a corner of t.
    inline Index corner_slot(const Mesh &mesh, TriangleId t, VertexId v)
    {
      const VertexId *corner = &mesh.triangles[3 * t];
      return 3 * t + (corner[0] == v ? 0 : (corner[1] == v ? 1 : 2));
    }

    /// Vertex → element adjacency as CSR arrays: the elements of v are
    /// list[offset[v] .. offset[v + 1]), in increasing order. Elements e < n_t are the
    /// triangles, e ≥ n_t the quads e − n_t (when built with quads).
    struct VertexElements
    {
      std::size_t        n_t = 0;
      std::vector<Index> offset, list;

      unsigned n_corners(Index e) const { return e < n_t ? 3u : 4u; }
      VertexId corner(const Mesh &mesh, Index e, Index k) const
      {
        return e < n_t ? mesh.triangles[3 * e + k] : mesh.quads[4 * (e - n_t) + k];
      }
      /// The adjacency of the triangles of `mesh`, and of its quads too if `with_quads`.
      void build(const Mesh &mesh, bool with_quads);
    };

    /// A node that may slide along a straight input segment: the line p0 + t d through
    /// the segment's input end points, and the node's two neighbours on the segment.
    struct Slide
    {
      Point    p0, d;
      VertexId a = invalid_index, b = invalid_index;
    };

    /// The slide lines of a mesh: only boundary nodes have one, so they are kept apart
    /// from the per-vertex index (4 bytes a vertex instead of a Slide a vertex: all-quad
    /// meshes have many more interior nodes than boundary nodes).
    struct SlideLines
    {
      std::vector<Index> index; ///< per vertex: into `lines`, or invalid_index
      std::vector<Slide> lines;

      const Slide *of(VertexId v) const
      {
        return index.empty() || index[v] == invalid_index ? nullptr : &lines[index[v]];
      }
    };

    /// Slide lines for the boundary nodes strictly inside straight input segments (not
    /// input points, not on curves, exactly two boundary edges, both of one segment).
    /// `local` maps a vertex to its local index (invalid_index if not local; `n_local`
    /// local vertices): the lines are indexed and linked by local index, and a node with
    /// a neighbour on the segment that is not local gets none.
    SlideLines slide_lines(const Mesh &mesh, const std::function<VertexId(VertexId)> &local,
                           std::size_t n_local);
    /// The slide lines of the whole mesh (every vertex local, by its own index).
    SlideLines slide_lines(const Mesh &mesh);

    /// The move `target` (relative to the node's position p) of a node that slides along
    /// `sl`: projected on the line and kept between the node's two neighbours there (a
    /// quarter of the way from each), so the segment's nodes keep their order.
    Point slide_target(const Slide &sl, const std::vector<Point> &pts, Point p, Point target);
  } // namespace detail
} // namespace afd
