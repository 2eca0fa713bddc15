// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file point_locator.cpp
/// Point location in a finished mesh, for transferring fields between meshes.
///
/// Specificities of this implementation:
/// - A uniform bucket grid with about one cell per triangle stores, per cell, the
///   triangle whose centroid is nearest the cell centre (empty cells inherit one from
///   a neighbouring cell), so a query starts its walk O(1) triangles from the answer.
/// - The walk is a visibility walk with exact orient2d (predicates.h) and a random
///   first edge, so it terminates on any triangulation, Delaunay or not.
/// - A walk blocked by the mesh boundary (a hole or a concave part lies between the
///   start and p) falls back to the triangles whose bounding boxes overlap p's cell
///   (the grid also keeps those lists); a point that no triangle contains gets the
///   nearest triangle by a ring search over the same lists, with the barycentric
///   coordinates of the nearest point of that triangle (clamped coordinates).

#include <afd/core/point_locator.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace afd
{
  namespace
  {
    /// A uniform grid of cells over a box, in row-major order.
    struct BucketGrid
    {
      Point  lo{0, 0};
      double cell_w = 1, cell_h = 1;
      int    nx = 1, ny = 1;

      /// About one square-ish cell per item over the w × h box at `origin`, at most
      /// `max_cells` per direction.
      void fit(Point origin, double w, double h, std::size_t n_items, int max_cells)
      {
        const double cell = std::sqrt(w * h / double(n_items));
        nx                = std::clamp(int(std::ceil(w / cell)), 1, max_cells);
        ny                = std::clamp(int(std::ceil(h / cell)), 1, max_cells);
        lo                = origin;
        cell_w            = w / nx;
        cell_h            = h / ny;
      }

      std::size_t n_cells() const { return std::size_t(nx) * ny; }
      int cell_x(double x) const { return std::clamp(int(std::floor((x - lo.x) / cell_w)), 0, nx - 1); }
      int cell_y(double y) const { return std::clamp(int(std::floor((y - lo.y) / cell_h)), 0, ny - 1); }
      std::size_t cell(int i, int j) const { return std::size_t(j) * nx + i; }

      /// Calls f(cell) for every cell overlapping the box [x0, x1] × [y0, y1].
      template <class F> void for_box(double x0, double x1, double y0, double y1, F &&f) const
      {
        const int i0 = cell_x(x0), i1 = cell_x(x1);
        const int j0 = cell_y(y0), j1 = cell_y(y1);
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i)
            f(cell(i, j));
      }
    };

    /// CSR lists of items per cell (two passes: count, then fill): cell k holds
    /// list[begin[k] .. begin[k+1]); for_cells(item, f) calls f for the item's cells.
    template <class Items, class ForCells>
    void fill_cell_lists(std::size_t n_cells, const Items &items, ForCells &&for_cells,
                         std::vector<Index> &begin, std::vector<Index> &list)
    {
      begin.assign(n_cells + 1, 0);
      for (const Index item : items)
        for_cells(item, [&](std::size_t k) { ++begin[k + 1]; });
      for (std::size_t k = 0; k < n_cells; ++k)
        begin[k + 1] += begin[k];
      list.resize(begin[n_cells]);
      std::vector<Index> fill(begin.begin(), begin.end() - 1);
      for (const Index item : items)
        for_cells(item, [&](std::size_t k) { list[fill[k]++] = item; });
    }
  } // namespace

  struct PointLocator::Impl
  {
    const Mesh             &mesh;
    BucketGrid              grid;
    std::vector<TriangleId> start;      // per cell: a triangle near the cell centre
    std::vector<Index>      list_begin; // CSR: triangles whose bbox overlaps the cell
    std::vector<TriangleId> list;
    // A coarser grid over the boundary edges alone (about one cell per edge): the
    // nearest triangle to an outside point has its nearest point on a boundary edge.
    BucketGrid         bgrid;
    std::vector<Index> bedge_begin;
    std::vector<Index> bedge; // half-edge slots 3t+k with no neighbour

    explicit Impl(const Mesh &m)
        : mesh(m)
    {
      const std::size_t nt = mesh.n_triangles();
      BoundingBox       box;
      for (const VertexId v : mesh.triangles)
        box.add(mesh.points[v]);
      if (nt == 0)
        return;
      const double w = std::max(box.width(), 1e-300), h = std::max(box.height(), 1e-300);
      grid.fit(box.lo, w, h, nt, 1 << 14);
      pick_representatives();
      fill_empty_cells();
      std::vector<Index> triangles(nt);
      for (TriangleId t = 0; t < nt; ++t)
        triangles[t] = t;
      fill_cell_lists(
          grid.n_cells(), triangles,
          [&](TriangleId t, auto &&f) {
            Point a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
            grid.for_box(std::min({a.x, b.x, c.x}), std::max({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}),
                         std::max({a.y, b.y, c.y}), f);
          },
          list_begin, list);

      std::vector<Index> boundary;
      for (Index e = 0; e < mesh.neighbors.size(); ++e)
        if (mesh.neighbors[e] == invalid_index)
          boundary.push_back(e);
      bgrid.fit(box.lo, w, h, std::max<std::size_t>(boundary.size(), 1), 1 << 12);
      fill_cell_lists(
          bgrid.n_cells(), boundary,
          [&](Index e, auto &&f) {
            const Point a = mesh.points[mesh.triangles[e]];
            const Point b = mesh.points[mesh.triangles[next_triangle_slot(e)]];
            bgrid.for_box(std::min(a.x, b.x), std::max(a.x, b.x), std::min(a.y, b.y), std::max(a.y, b.y), f);
          },
          bedge_begin, bedge);
    }

    /// Representative per cell: the triangle whose centroid is nearest the centre.
    void pick_representatives()
    {
      start.assign(grid.n_cells(), invalid_index);
      std::vector<double> best(grid.n_cells(), std::numeric_limits<double>::infinity());
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        {
          const Point       c = (1.0 / 3.0) * (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2));
          const int         i = grid.cell_x(c.x), j = grid.cell_y(c.y);
          const Point       centre{grid.lo.x + (i + 0.5) * grid.cell_w, grid.lo.y + (j + 0.5) * grid.cell_h};
          const double      d = squared_distance(c, centre);
          const std::size_t k = grid.cell(i, j);
          if (d < best[k])
            best[k] = d, start[k] = t;
        }
    }

    /// Empty cells (holes, coarse regions) take a neighbour's representative:
    /// breadth-first from the filled cells.
    void fill_empty_cells()
    {
      std::vector<std::size_t> queue;
      queue.reserve(grid.n_cells());
      for (std::size_t k = 0; k < grid.n_cells(); ++k)
        if (start[k] != invalid_index)
          queue.push_back(k);
      for (std::size_t q = 0; q < queue.size(); ++q)
        {
          const std::size_t k = queue[q];
          const int         i = int(k % grid.nx), j = int(k / grid.nx);
          const int         di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
          for (int dir = 0; dir < 4; ++dir)
            {
              const int a = i + di[dir], b = j + dj[dir];
              if (a < 0 || b < 0 || a >= grid.nx || b >= grid.ny)
                continue;
              const std::size_t kk = grid.cell(a, b);
              if (start[kk] == invalid_index)
                {
                  start[kk] = start[k];
                  queue.push_back(kk);
                }
            }
        }
    }

    bool contains(TriangleId t, Point p) const
    {
      const Point a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
      return orient2d(a, b, p) >= 0 && orient2d(b, c, p) >= 0 && orient2d(c, a, p) >= 0;
    }

    /// Visibility walk; invalid_index when blocked by the boundary or too long.
    TriangleId walk(Point p, TriangleId t) const
    {
      // Cheap deterministic "random" first edge (the walk cannot cycle with it).
      std::uint32_t     state = 0x9e3779b9u ^ t;
      const std::size_t limit = 64 + 4 * std::size_t(std::sqrt(double(mesh.n_triangles())));
      TriangleId        from  = invalid_index;
      for (std::size_t step = 0; step < limit; ++step)
        {
          state ^= state << 13, state ^= state >> 17, state ^= state << 5;
          const int r       = int(state % 3);
          bool      blocked = false, moved = false;
          for (int i = 0; i < 3 && !moved; ++i)
            {
              const int        k = (r + i) % 3;
              const TriangleId u = mesh.neighbors[3 * t + k];
              if (u == from && u != invalid_index)
                continue;
              if (orient2d(mesh.vertex(t, k), mesh.vertex(t, (k + 1) % 3), p) < 0)
                {
                  if (u == invalid_index)
                    blocked = true; // try another exit first
                  else
                    {
                      from  = t;
                      t     = u;
                      moved = true;
                    }
                }
            }
          if (!moved)
            return blocked ? invalid_index : t;
        }
      return invalid_index;
    }

    Location2D inside(TriangleId t, Point p) const
    {
      const Point  a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
      const Point  d = p - a, e1 = b - a, e2 = c - a;
      const double area = cross(e1, e2);
      const double l1 = cross(d, e2) / area, l2 = cross(e1, d) / area;
      Location2D   loc;
      loc.triangle    = t;
      loc.barycentric = {1.0 - l1 - l2, l1, l2};
      loc.inside      = true;
      return loc;
    }

    Location2D locate(Point p, TriangleId hint) const
    {
      Location2D loc;
      if (mesh.n_triangles() == 0)
        return loc;
      const int        ci = grid.cell_x(p.x), cj = grid.cell_y(p.y);
      const TriangleId s = hint < mesh.n_triangles() ? hint : start[grid.cell(ci, cj)];
      const TriangleId t = walk(p, s);
      if (t != invalid_index)
        return inside(t, p);
      // Blocked: the triangles overlapping p's cell contain p if anything does.
      const std::size_t k = grid.cell(ci, cj);
      for (Index i = list_begin[k]; i < list_begin[k + 1]; ++i)
        if (contains(list[i], p))
          return inside(list[i], p);
      // Outside the mesh: the nearest boundary edge, by a ring search over the
      // boundary grid. Cells at ring r + 1 are at least r cells away from p.
      const int    bi = bgrid.cell_x(p.x), bj = bgrid.cell_y(p.y);
      const double step      = std::min(bgrid.cell_w, bgrid.cell_h);
      const int    r_max     = std::max(bgrid.nx, bgrid.ny);
      double       best      = std::numeric_limits<double>::infinity();
      Index        best_edge = invalid_index;
      double       best_s    = 0.0;
      for (int r = 0; r <= r_max; ++r)
        {
          for (int j = std::max(bj - r, 0); j <= std::min(bj + r, bgrid.ny - 1); ++j)
            {
              // Only the ring's cells: all of its top and bottom rows, two cells of the others.
              const bool full = r == 0 || j == bj - r || j == bj + r;
              for (int i = std::max(bi - r, 0); i <= std::min(bi + r, bgrid.nx - 1); ++i)
                {
                  if (!full && i != bi - r && i != bi + r)
                    {
                      i = bi + r - 1; // jump to the right column (loop increments)
                      continue;
                    }
                  const std::size_t kk = bgrid.cell(i, j);
                  for (Index m = bedge_begin[kk]; m < bedge_begin[kk + 1]; ++m)
                    {
                      const Index  e     = bedge[m];
                      const Point  a     = mesh.points[mesh.triangles[e]];
                      const Point  b     = mesh.points[mesh.triangles[next_triangle_slot(e)]];
                      const Point  ab    = b - a;
                      const double len2  = dot(ab, ab);
                      const double along = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
                      const double d     = squared_distance(p, a + along * ab);
                      if (d < best)
                        best = d, best_edge = e, best_s = along;
                    }
                }
            }
          if (best <= (r * step) * (r * step))
            break;
        }
      if (best_edge == invalid_index)
        return loc; // a mesh without boundary edges cannot have outside points
      const int edge_k                  = int(best_edge % 3);
      loc.triangle                      = best_edge / 3;
      loc.barycentric                   = {0.0, 0.0, 0.0};
      loc.barycentric[edge_k]           = 1.0 - best_s;
      loc.barycentric[(edge_k + 1) % 3] = best_s;
      loc.inside                        = false;
      return loc;
    }
  };

  PointLocator::PointLocator(const Mesh &mesh)
      : impl_(std::make_unique<Impl>(mesh))
  {
  }

  PointLocator::~PointLocator() = default;

  Location2D PointLocator::locate(Point p, TriangleId hint) const
  {
    return impl_->locate(p, hint);
  }
} // namespace afd
