// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file topology.h
/// Small mesh-topology helpers shared by the mesher, the checker, the analysis model and
/// the deal.II bridge: undirected edge keys and the corner slots of a cell.
#pragma once

#include <afd/core/types.h>

#include <cstdint>

namespace afd
{
  /// The key of the undirected edge {a, b}: the smaller vertex id in the upper 32 bits,
  /// the larger in the lower, so (a, b) and (b, a) give the same key and keys sort by
  /// their smaller end first.
  inline std::uint64_t edge_key(VertexId a, VertexId b)
  {
    return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
  }

  /// The smaller and the larger vertex of an edge key.
  inline VertexId edge_key_first(std::uint64_t key)
  {
    return static_cast<VertexId>(key >> 32);
  }
  inline VertexId edge_key_second(std::uint64_t key)
  {
    return static_cast<VertexId>(key & 0xffffffffu);
  }

  /// The slot after / before slot i = 3t + k of a triangle array, within triangle t:
  /// 3t + (k + 1) mod 3 and 3t + (k + 2) mod 3.
  inline Index next_triangle_slot(Index i)
  {
    return i % 3 == 2 ? i - 2 : i + 1;
  }
  inline Index previous_triangle_slot(Index i)
  {
    return i % 3 == 0 ? i + 2 : i - 1;
  }

  /// The slot after slot i = 4q + k of a quad array, within quad q.
  inline Index next_quad_slot(Index i)
  {
    return i % 4 == 3 ? i - 3 : i + 1;
  }
} // namespace afd
