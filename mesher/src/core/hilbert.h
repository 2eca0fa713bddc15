// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file hilbert.h
/// Positions along a Hilbert curve: the spatially coherent orders of the triangulation's
/// insertion (BRIO) and of the frontal Delaunay nodes.
#pragma once

#include <cstdint>
#include <utility>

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
} // namespace afd::detail
