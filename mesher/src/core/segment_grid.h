// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file segment_grid.h
/// A uniform grid of straight segments (cells of about the mean segment length): the
/// crossing tests of the validator and the gap search of narrow_gaps.cpp. Written here
/// rather than taken from a library: nanoflann indexes points, and a segment's cells
/// must be exactly those its line passes through (a long diagonal must not fill its
/// whole bounding box).
#pragma once

#include <afd/core/types.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace afd::detail
{
  struct SegmentGrid
  {
    Point  lo;
    double cell = 1.0;
    /// Margin covering the rounding of cell borders and of the x-range (a few ulps
    /// of the coordinates, and a sliver of a cell).
    double sliver = 0.0;
    long   nx = 1, ny = 1;
    // CSR: cell c holds items[start[c] .. start[c+1]).
    std::vector<Index> start, items;

    SegmentGrid() = default;

    /// The grid of segments 0 .. m − 1 inside `box`, `ends(i)` giving segment i's two
    /// ends as a pair of points.
    template <class Ends> SegmentGrid(const BoundingBox &box, std::size_t m, Ends &&ends)
    {
      double total = 0.0;
      for (Index s = 0; s < m; ++s)
        {
          const auto [p, q] = ends(s);
          total += distance(p, q);
        }
      lo   = box.lo;
      cell = std::max(total / static_cast<double>(std::max<std::size_t>(m, 1)), 1e-300);
      // At most about 8 cells per segment: a few very short segments must not make
      // the grid explode.
      const double max_cells = 8.0 * static_cast<double>(m) + 16.0;
      while ((box.width() / cell + 1.0) * (box.height() / cell + 1.0) > max_cells)
        cell *= 2.0;
      sliver = 1e-9 * cell + 1e-14 * (std::abs(box.lo.x) + std::abs(box.lo.y) + box.width() + box.height());
      nx     = static_cast<long>(box.width() / cell) + 1;
      ny     = static_cast<long>(box.height() / cell) + 1;
      const std::size_t n_cells = static_cast<std::size_t>(nx * ny);
      start.assign(n_cells + 1, 0);
      for (Index s = 0; s < m; ++s)
        {
          const auto [p, q] = ends(s);
          for_cells(p, q, [&](Index c) { ++start[c + 1]; });
        }
      for (std::size_t c = 0; c < n_cells; ++c)
        start[c + 1] += start[c];
      items.resize(start.back());
      std::vector<Index> fill(start.begin(), start.end() - 1);
      for (Index s = 0; s < m; ++s)
        {
          const auto [p, q] = ends(s);
          for_cells(p, q, [&](Index c) { items[fill[c]++] = s; });
        }
    }

    long cx(double x) const
    {
      return std::clamp(static_cast<long>(std::floor((x - lo.x) / cell)), 0L, nx - 1);
    }
    long cy(double y) const
    {
      return std::clamp(static_cast<long>(std::floor((y - lo.y) / cell)), 0L, ny - 1);
    }

    /// Calls f(cell) for every cell the segment pq may pass through: per row of
    /// cells, the x-range of the segment within that row, widened by a sliver so
    /// rounding cannot miss one.
    template <class F> void for_cells(Point p, Point q, F &&f) const
    {
      const long r0 = cy(std::min(p.y, q.y) - sliver), r1 = cy(std::max(p.y, q.y) + sliver);
      for (long r = r0; r <= r1; ++r)
        {
          double xa = std::min(p.x, q.x), xb = std::max(p.x, q.x);
          if (r0 != r1 && p.y != q.y) // a horizontal segment spans its x-range in every row
            {
              const double y0 = lo.y + r * cell - sliver, y1 = lo.y + (r + 1) * cell + sliver;
              const double ya = std::max(y0, std::min(p.y, q.y)), yb = std::min(y1, std::max(p.y, q.y));
              const double t0 = (ya - p.y) / (q.y - p.y), t1 = (yb - p.y) / (q.y - p.y);
              const double x0 = p.x + t0 * (q.x - p.x), x1 = p.x + t1 * (q.x - p.x);
              xa = std::max(xa, std::min(x0, x1));
              xb = std::min(xb, std::max(x0, x1));
            }
          const long c0 = cx(xa - sliver), c1 = cx(xb + sliver);
          for (long c = c0; c <= c1; ++c)
            f(static_cast<Index>(r * nx + c));
        }
    }

    /// Calls f(item) for every segment with a cell in the square of half-width r
    /// round p (an item may come more than once).
    template <class F> void for_near(Point p, double r, F &&f) const
    {
      const long x0 = cx(p.x - r), x1 = cx(p.x + r), y0 = cy(p.y - r), y1 = cy(p.y + r);
      for (long y = y0; y <= y1; ++y)
        for (long x = x0; x <= x1; ++x)
          {
            const std::size_t c = static_cast<std::size_t>(y * nx + x);
            for (Index i = start[c]; i < start[c + 1]; ++i)
              f(items[i]);
          }
    }
  };
} // namespace afd::detail
