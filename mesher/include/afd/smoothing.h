/// @file smoothing.h
/// Stage 6 of Figure 1 (§5): area-weighted centroid smoothing of the interior nodes,
/// eqs. (9)–(11), with Delaunay edge flips between passes.
#pragma once

#include <afd/mesh.h>

namespace afd
{
  struct SmoothingOptions
  {
    unsigned max_iterations = 8;
    /// Stop when the largest move is below this fraction of the local edge length.
    double tolerance = 1e-3;
    /// Restore the (constrained) Delaunay property by edge flips between passes.
    bool flips = true;
  };

  struct SmoothingReport
  {
    unsigned iterations = 0;
    double   last_max_move = 0.0; ///< relative to the local mean edge length
    std::size_t n_flips    = 0;
    std::size_t n_rejected = 0;   ///< moves refused because they would invert an element
  };

  /// Moves every vertex without vertex_boundary to the area-weighted centroid of its
  /// surrounding elements (eq. (9)), never inverting an element. Keeps topology except
  /// for flips of unconstrained edges; keeps `neighbors` valid.
  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options = {});
} // namespace afd
