// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file hilbert.h
/// Positions along a Hilbert curve: the spatially coherent orders of the triangulation's
/// insertion (BRIO) and of the frontal Delaunay nodes.
#pragma once

#include <afd/core/types.h>

#include <cstdint>
#include <utility>
#include <vector>

namespace afd::detail
{
  /// Position of (x, y) in [0, 2^16)^2 along a Hilbert curve (the classic
  /// rotate-and-reflect quadrant recursion, iterative).
  inline std::uint32_t hilbert_index(std::uint32_t x, std::uint32_t y)
  {
    std::uint32_t d = 0;
    for (std::uint32_t s = 1u << 15; s > 0; s >>= 1)
      {
        const std::uint32_t rx = (x & s) ? 1 : 0;
        const std::uint32_t ry = (y & s) ? 1 : 0;
        d += s * s * ((3 * rx) ^ ry);
        if (ry == 0)
          {
            if (rx == 1)
              {
                x = (s - 1) - (x & (s - 1));
                y = (s - 1) - (y & (s - 1));
              }
            std::swap(x, y);
          }
      }
    return d;
  }

  /// hilbert_index of every point on a 2^16 × 2^16 grid over the points' bounding box.
  inline std::vector<std::uint32_t> hilbert_positions(const std::vector<Point> &points)
  {
    BoundingBox box;
    for (const Point &p : points)
      box.add(p);
    const double               sx = box.width() > 0 ? 65535.0 / box.width() : 0.0;
    const double               sy = box.height() > 0 ? 65535.0 / box.height() : 0.0;
    std::vector<std::uint32_t> curve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) // sequential pass: cache-friendly
      curve[i] = hilbert_index(static_cast<std::uint32_t>((points[i].x - box.lo.x) * sx),
                               static_cast<std::uint32_t>((points[i].y - box.lo.y) * sy));
    return curve;
  }
} // namespace afd::detail
