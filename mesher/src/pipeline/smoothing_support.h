// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file smoothing_support.h
/// Private to the mesher: the pieces the triangle smoothing (stage 5, smoothing.cpp)
/// and the mixed-mesh smoothing of the quad conversion (stage 7,
/// quads/mixed_smoothing.cpp) share. Not installed.
#pragma once

#include <afd/core/errors.h>
#include <afd/core/mesh.h>
#include <afd/core/topology.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace afd
{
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

    /// Replaces the neighbour `from` of triangle `t` (if valid) across the edge that
    /// starts at vertex `first` by `to`. @pre that link exists.
    inline void relink(Mesh &mesh, TriangleId t, VertexId first, TriangleId from, TriangleId to)
    {
      if (t == invalid_index)
        return;
      for (Index m = 0; m < 3; ++m)
        if (mesh.neighbors[3 * t + m] == from && mesh.triangles[3 * t + m] == first)
          {
            mesh.neighbors[3 * t + m] = to;
            return;
          }
      AFD_ASSERT(false && "neighbour links are inconsistent");
    }

    /// Flips the edge a → b of slot i (triangle t = (a, b, c)) shared with slot j of
    /// triangle u = (b, a, d): afterwards t = (c, a, d), u = (d, b, c), the new diagonal
    /// c–d being edge 2 of both; neighbours and constraint flags follow. Inline: the
    /// Delaunay and valence flips of the smoothing call it in their loops.
    /// @pre the quad a, d, b, c is strictly convex and edge a–b is not constrained.
    inline void flip_edge(Mesh &mesh, Index i, Index j)
    {
      auto              &tri = mesh.triangles;
      auto              &nb  = mesh.neighbors;
      auto              &con = mesh.constrained_edge;
      const TriangleId   t = i / 3, u = j / 3;
      const VertexId     a = tri[i], b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
      const VertexId     d    = tri[previous_triangle_slot(j)];
      const Index        i_bc = next_triangle_slot(i), i_ca = previous_triangle_slot(i);
      const Index        j_ad = next_triangle_slot(j), j_db = previous_triangle_slot(j);
      const TriangleId   n_bc = nb[i_bc], n_ca = nb[i_ca], n_ad = nb[j_ad], n_db = nb[j_db];
      const std::uint8_t c_bc = con[i_bc], c_ca = con[i_ca], c_ad = con[j_ad], c_db = con[j_db];
      tri[3 * t] = c, tri[3 * t + 1] = a, tri[3 * t + 2] = d;
      nb[3 * t] = n_ca, nb[3 * t + 1] = n_ad, nb[3 * t + 2] = u;
      con[3 * t] = c_ca, con[3 * t + 1] = c_ad, con[3 * t + 2] = 0;
      tri[3 * u] = d, tri[3 * u + 1] = b, tri[3 * u + 2] = c;
      nb[3 * u] = n_db, nb[3 * u + 1] = n_bc, nb[3 * u + 2] = t;
      con[3 * u] = c_db, con[3 * u + 1] = c_bc, con[3 * u + 2] = 0;
      relink(mesh, n_ad, d, u, t); // edge d→a of n_ad now faces t
      relink(mesh, n_bc, c, t, u); // edge c→b of n_bc now faces u
    }

    /// u's slot of the edge b → a, or 3u + 3 if u has no such edge.
    inline Index opposite_slot(const Mesh &mesh, TriangleId u, VertexId a, VertexId b)
    {
      Index j = 3 * u;
      while (j < 3 * u + 3 && !(mesh.triangles[j] == b && mesh.triangles[next_triangle_slot(j)] == a))
        ++j;
      return j;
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
