// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file l_shape_domain.h
/// The L-shaped domain Ω = (−1,1)² \ [0,1)×(−1,0] of the adaptive benchmark, without
/// deal.II (l_shape_solution.h adds the singular solution on it). A test problem of the
/// bridge's tests and examples/lshape_adaptive, not part of the installed API.
#pragma once

#include <afd/domain/geometry.h>

namespace afd
{
  /// The L-shape as one region (id 0) with one boundary marker per side, 1..6 in the
  /// loop's order: 1 on x = 0, y < 0 (from the re-entrant corner), 2 on y = −1, 3 on
  /// x = −1, 4 on y = 1, 5 on x = 1, 6 on y = 0, x > 0.
  inline Domain l_shape_domain()
  {
    DomainBuilder builder("L-shape");
    builder.add_loop({{0, 0}, {0, -1}, {-1, -1}, {-1, 1}, {1, 1}, {1, 0}}, LoopKind::region, 0,
                     {1, 2, 3, 4, 5, 6});
    return builder.build();
  }
} // namespace afd
