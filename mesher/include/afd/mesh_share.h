// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file mesh_share.h
/// One process's share of a mesh made in parts by several processes
/// (Mesher::generate_share): what a fully distributed triangulation needs on one rank,
/// its own triangles and the layer of other ranks' triangles around them, numbered as
/// the whole mesh is numbered, without any process ever holding the whole mesh. The
/// core library knows nothing of MPI: the processes talk through MeshComm, which the
/// deal.II bridge implements on an MPI communicator (mesh_distributed in
/// solver_bridge/distributed.h) and the tests on threads.
#pragma once

#include <afd/core/mesh.h>

#include <cstdint>
#include <map>
#include <vector>

namespace afd
{
  /// The collective operations a distributed run needs. Every process of the group
  /// calls the same operations in the same order (as with MPI collectives).
  class MeshComm
  {
  public:
    virtual ~MeshComm()           = default;
    virtual unsigned rank() const = 0;
    virtual unsigned size() const = 0;
    /// Every process's `local`, indexed by rank (all_gather with any sizes).
    virtual std::vector<std::vector<std::uint64_t>> all_gather(const std::vector<std::uint64_t> &local) = 0;
    /// Sends `out[r]` to process r (r ≠ rank()); returns, by sending rank, what the
    /// others sent to this one. A process that sends nothing to r is not in the result.
    virtual std::map<unsigned, std::vector<std::uint64_t>>
    exchange(const std::map<unsigned, std::vector<std::uint64_t>> &out) = 0;
  };

  /// One process's share: the triangles it owns (the parts it meshed) and the ghost
  /// triangles of other processes that share a vertex with them, as a mesh of their
  /// own (triangles by increasing global id, vertices by increasing global id, boundary
  /// edges, regions, curves and input vertices of those triangles). Global ids are
  /// those of the mesh Mesher::generate makes with the same options on one process:
  /// the same triangles, the same vertices, bit for bit.
  struct MeshShare
  {
    /// The domain was not cut into parts (it asks for fewer than twice
    /// MeshOptions::part_triangles triangles): `mesh` is the whole mesh on every
    /// process, global ids are the identity and `owner` is empty (to be partitioned by
    /// the caller, e.g. to_distributed of the bridge).
    bool whole = false;
    Mesh mesh;
    /// Per vertex of `mesh`, its index in the whole mesh.
    std::vector<std::uint64_t> global_vertex;
    /// Per triangle of `mesh`, its index in the whole mesh.
    std::vector<std::uint64_t> global_triangle;
    /// Per triangle of `mesh`, the process that owns it (this one or a ghost's owner).
    std::vector<unsigned> owner;
    std::uint64_t         n_global_vertices  = 0;
    std::uint64_t         n_global_triangles = 0;
    /// The parts [first_part, last_part) this process meshed, of n_parts.
    std::size_t first_part = 0, last_part = 0, n_parts = 0;
    std::size_t n_owned_triangles = 0;
    /// Expected triangles of the whole domain and of this process's parts.
    double expected_triangles = 0, expected_own_triangles = 0;
    /// Seconds: the stages before the parts (validation, boundary, cuts), the parts,
    /// and the join (numbering, the bands along the cuts, the ghost layer).
    double setup_seconds = 0, parts_seconds = 0, join_seconds = 0;
    /// Cut lines whose bands this process smoothed (with the processes on their other
    /// side), and the words it sent to other processes in the join.
    std::size_t n_bands = 0;
    /// Nodes of other processes' parts that this process's triangles have after the
    /// smoothing across the cuts (an edge flipped across a cut).
    std::size_t   n_taken_vertices = 0;
    std::uint64_t words_sent       = 0;
  };
} // namespace afd
