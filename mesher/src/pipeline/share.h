// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file share.h
/// Private to the mesher: the join of a mesh made in parts by several processes
/// (Mesher::generate_share, mesh_share.h), so that each process ends with its share of
/// the mesh merge_parts and smooth_cuts would make on one process, numbered the same,
/// without any process holding the whole mesh. Not installed.
///
/// What crosses between processes (MeshComm): the vertex and triangle counts of every
/// part (all_gather, two words a part), the global ids of the nodes that parts share
/// (all_gather, one word each: the cut nodes and where cuts meet the boundary), the
/// halves of each cut line's band between the processes on its two sides (exchange),
/// and the ghost layer (two exchanges through each shared vertex's home process).
#pragma once

#include <afd/mesh_share.h>
#include <afd/pipeline/smoothing.h>

#include "pipeline/partition.h"

#include <cstddef>
#include <vector>

namespace afd::detail
{
  /// Which process meshes which parts: process r meshes [blocks[r], blocks[r+1]),
  /// contiguous blocks of about equal expected triangles, at least one part each when
  /// there are as many parts as processes (empty blocks at the end otherwise).
  std::vector<std::size_t> part_blocks(const Decomposition &d, unsigned n_processes);

  /// Joins this process's part meshes `own` (parts [blocks[rank], blocks[rank+1]) of
  /// `d`, meshed by stages 3 to 6) with the other processes' through `comm`: the global
  /// numbering of merge_parts, the smoothing of smooth_cuts (two rings) on each cut
  /// line's band, assembled from the halves on both sides, then the ghost layer. The
  /// share comes out in the canonical frame; `snap_segment` receives, per vertex of the
  /// share's mesh, the canonical segment it lies inside (invalid_index if none), which
  /// the mapping back to the input needs (see Mesher::generate_share). `own` is emptied.
  /// @throws Error on every process alike if two cut lines' bands touch (smooth_cuts
  ///         would smooth them as one band; only a single process can).
  MeshShare join_share(std::vector<Mesh> &own, const Decomposition &d, const std::vector<std::size_t> &blocks,
                       std::size_t n_segments, std::size_t n_input_points, const SmoothingOptions &smoothing,
                       unsigned threads, MeshComm &comm, std::vector<Index> &snap_segment);
} // namespace afd::detail
