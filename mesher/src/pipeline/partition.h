// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file partition.h
/// Private to the mesher: the decomposition of a domain into parts that are meshed
/// independently (and concurrently) and joined conformingly, after the paper's own
/// structure — sub-domains meshed apart along shared boundaries whose nodes are fixed
/// first (§2–3.2). Not installed.
///
/// The cut lines are straight lines across the domain, at the quantiles of the expected
/// element count of the size field along the domain's longer axis (in the canonical
/// frame), so that the parts cost about the same. Each cut piece runs between two
/// boundary nodes (where the line crosses a boundary or interface edge, the nearer end
/// of that edge), and gets its nodes by the size field as a boundary segment does
/// (§3.2). The pieces become constrained edges of the boundary triangulation; the parts
/// are its connected components across every other edge. Everything is decided by the
/// problem alone (domain, sizes, MeshOptions::part_triangles), never by the thread
/// count, so the mesh is the same for any number of threads.
#pragma once

#include <afd/core/mesh.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/smoothing.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <unordered_map>
#include <vector>

namespace afd::detail
{
  /// The flag of a cut node in a part's mesh (with vertex_boundary and vertex_input);
  /// merge_parts clears it with the others.
  inline constexpr std::uint8_t vertex_cut = 0x80;

  /// One part: its boundary (the boundary nodes of its triangles, boundary, interface
  /// and cut pieces) in a form that triangulates on its own.
  /// A point's coordinates as one hashable key (exact: shared nodes are copies).
  struct PointHash
  {
    std::size_t operator()(const Point &p) const
    {
      std::uint64_t x = 0, y = 0;
      std::memcpy(&x, &p.x, 8);
      std::memcpy(&y, &p.y, 8);
      return std::hash<std::uint64_t>()(x * 0x9E3779B97F4A7C15ULL ^ y);
    }
  };

  struct Part
  {
    /// The part's nodes, by increasing vertex id of the cut boundary triangulation.
    std::vector<Point> points;
    /// Per node: vertex_boundary, and vertex_input for input points and cut nodes (the
    /// latter so that the part's smoothing never slides them along their cut).
    std::vector<std::uint8_t> flags;
    /// Per node: the curve it lies on (BoundaryNodes::point_curve), or invalid_index.
    std::vector<Index> curve;
    /// Per node: the input point it is (Domain::points index), or invalid_index.
    std::vector<Index> input_point;
    /// Constrained pieces between nodes (local numbers), tag = the canonical segment,
    /// or n_segments + k for cut piece k.
    std::vector<BoundaryNodes::Piece> pieces;
    /// Directed edges a → b (local numbers) with region `region` on their left: they
    /// label the part's own triangulation.
    struct Side
    {
      VertexId a, b;
      int      region;
    };
    std::vector<Side> sides;
    double            expected_triangles = 0;

    /// The constrained triangulation of the part's nodes and pieces, labelled by region
    /// (no_label outside the part). `ids` receives the vertex id of each node.
    Triangulation triangulate(std::vector<VertexId> &ids) const;
    /// The triangles of `cdt` (made by triangulate(), with more points inserted) as a
    /// mesh with the nodes' flags and curves, unused vertices dropped.
    /// `tag_marker` gives each tag's marker (cut tags included).
    Mesh extract(const Triangulation &cdt, const std::vector<VertexId> &ids,
                 const std::vector<int> &tag_marker, std::size_t n_input_points) const;
  };

  struct Decomposition
  {
    std::vector<Part>  parts;         ///< empty: the domain is meshed whole
    std::size_t        n_cuts    = 0; ///< cut lines placed (each one or more pieces)
    std::size_t        n_pieces  = 0;
    std::size_t        n_dropped = 0; ///< cut lines given up (PartitionReport::dropped)
    std::vector<Point> cut_nodes;     ///< their positions (canonical frame)
    std::vector<Index> cut_node_line; ///< the cut line of each
    /// tag → marker for every constraint tag, cut tags (marker 0) included.
    std::vector<int> tag_marker;
  };

  /// Cuts `cdt` (the labelled boundary triangulation of the boundary nodes `bn`, vertex
  /// ids `ids`) into about expected / part_triangles parts. Adds the cut nodes and
  /// pieces to `cdt`. No parts (and `cdt` unchanged) when fewer than two would result.
  Decomposition decompose(Triangulation &cdt, const BoundaryNodes &bn, const std::vector<VertexId> &ids,
                          std::size_t n_input_points, std::size_t n_segments,
                          const std::vector<int> &tag_marker, const SizeField &size,
                          double expected_triangles, double part_triangles);

  /// The part meshes joined into one: shared nodes (boundary and cut nodes, which no
  /// part moves) welded by their exact coordinates, the cut edges made interior and
  /// their nodes free. `n_segments` tells input segments from cuts.
  /// `cut_vertices` receives the merged ids of the cut nodes (increasing), `cut_line`
  /// the cut line of each (Decomposition::cut_node_line).
  /// The parts are copied concurrently on up to `threads` threads (the same mesh for
  /// every count) and emptied.
  Mesh merge_parts(std::vector<Mesh> &parts, const Decomposition &d, std::size_t n_segments,
                   std::size_t n_input_points, std::vector<VertexId> &cut_vertices,
                   std::vector<Index> &cut_line, unsigned threads);

  /// The bands along the cut lines of a merged mesh: for cut line l (`cut_line[i]` is
  /// the line of cut vertex i), the triangles around its cut nodes and `rings` rings of
  /// free nodes around those (increasing ids); the free vertices (is_free: cut nodes
  /// and ring nodes, never boundary nodes); `apart` false when two lines' bands share
  /// a triangle or a free vertex or touch across an edge.
  struct CutBands
  {
    std::vector<std::vector<TriangleId>> triangles;
    std::vector<char>                    is_free;
    bool                                 apart = true;
  };
  CutBands cut_bands(const Mesh &mesh, const std::vector<VertexId> &cut_vertices,
                     const std::vector<Index> &cut_line, unsigned rings);

  /// One band smoothed on its own: its triangles (increasing ids) in, its own mesh
  /// (vertices in the order the triangles first use them), the mesh vertex of each of
  /// its vertices, and the triangles across its border out.
  struct Band
  {
    std::vector<TriangleId>                       triangles;
    Mesh                                          mesh;
    std::vector<VertexId>                         from_band;
    std::unordered_map<std::uint64_t, TriangleId> outside;
    SmoothingReport                               report;
  };
  /// Builds band.mesh from the triangles band.triangles of `mesh` (its vertices with
  /// is_free move, the others are fixed) and smooths it by smooth() (flips between
  /// passes). Reads only those triangles, their vertices and their neighbours.
  void smooth_band(const Mesh &mesh, Band &band, const std::vector<char> &is_free,
                   const SmoothingOptions &options);

  /// Smooths the band along the cuts of a merged mesh: the cut nodes and `rings` rings
  /// of free nodes around them, by smooth() on the triangles that touch them (Delaunay
  /// flips between the passes; the nodes on the band's border stay), so that the cuts
  /// leave no trace. Each cut line's band (`cut_line[i]` is the line of cut vertex i)
  /// on its own, concurrently on up to `threads` threads; bands that touch are smoothed
  /// as one (the same result for every thread count either way). Keeps `neighbors` valid.
  SmoothingReport smooth_cuts(Mesh &mesh, const std::vector<VertexId> &cut_vertices,
                              const std::vector<Index> &cut_line, const SmoothingOptions &options,
                              unsigned rings, unsigned threads);

  /// Shape of the triangles that touch a cut node (cut_…) and, if `all`, of all the
  /// triangles (rest_… then counts all of them): mean f_T (eq. (8)) and smallest angle
  /// in degrees.
  struct CutQuality
  {
    std::size_t n_cut = 0, n_rest = 0;
    double      cut_mean_quality = 0, rest_mean_quality = 0;
    double      cut_min_angle_deg = 0, rest_min_angle_deg = 0;
  };
  CutQuality measure_cut_quality(const Mesh &mesh, const std::vector<VertexId> &cut_vertices, bool all);
} // namespace afd::detail
