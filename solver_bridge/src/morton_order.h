// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file morton_order.h
/// Points in Morton (Z-curve) order, for the bridge's point location (private, no
/// deal.II): walks through a mesh and queries of many points stay in cache when
/// neighbours in space are neighbours in memory.

#pragma once

#include <afd/core/types.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace afd
{
  /// The indices of `x` in Morton (Z-curve) order over their bounding box, 16 bits
  /// per axis: consecutive points are neighbours, so each point-location walk starts
  /// from the last point's cell and stays in cache (the new mesh's cell order jumps
  /// between the fronts it was made by).
  inline std::vector<std::size_t> morton_order(const std::vector<Point> &x)
  {
    BoundingBox box;
    for (const Point &p : x)
      box.add(p);
    const double sx = 65535.0 / std::max(box.width(), 1e-300), sy = 65535.0 / std::max(box.height(), 1e-300);
    auto         spread = [](std::uint64_t v) {
      v = (v | (v << 8)) & 0x00FF00FFu;
      v = (v | (v << 4)) & 0x0F0F0F0Fu;
      v = (v | (v << 2)) & 0x33333333u;
      return (v | (v << 1)) & 0x55555555u;
    };
    std::vector<std::uint32_t> key(x.size());
    for (std::size_t k = 0; k < x.size(); ++k)
      {
        const auto ix = std::uint64_t((x[k].x - box.lo.x) * sx), iy = std::uint64_t((x[k].y - box.lo.y) * sy);
        key[k] = std::uint32_t(spread(ix) | (spread(iy) << 1));
      }
    // Two stable counting-sort passes on 16-bit digits (low, then high): a tenth of
    // std::sort's time on a million keys; equal keys keep their index order.
    std::vector<std::size_t> order(x.size()), scratch(x.size());
    for (std::size_t k = 0; k < x.size(); ++k)
      scratch[k] = k;
    std::vector<std::size_t> count(65537);
    for (const int shift : {0, 16})
      {
        std::fill(count.begin(), count.end(), 0);
        for (const std::uint32_t k : key)
          ++count[((k >> shift) & 0xFFFFu) + 1];
        for (std::size_t d = 1; d < count.size(); ++d)
          count[d] += count[d - 1];
        for (const std::size_t i : scratch)
          order[count[(key[i] >> shift) & 0xFFFFu]++] = i;
        std::swap(order, scratch);
      }
    return scratch;
  }
} // namespace afd
