/// @file validate.h
/// Input validation with typed errors (errors.h) naming what and where, and the
/// documented repairs, each off by default and reported when applied.
#pragma once

#include <afd/geometry.h>

#include <vector>

namespace afd
{
  struct ValidationOptions
  {
    /// Merge points closer than tolerance × bounding-box diagonal (and drop the
    /// zero-length segments this makes) instead of throwing DuplicatePointError.
    bool   merge_duplicates = false;
    double tolerance        = 1e-12;
  };

  /// Checks: finite coordinates, ≥ 3 points, segment indices in range, zero-length
  /// segments, duplicate points, loops with fewer than 3 distinct vertices, crossing
  /// or overlapping segments (exact), hole loops/seeds outside every region loop.
  /// Applies the requested repairs to `domain` and appends what it did to `repairs`.
  void validate_domain(Domain &domain, const ValidationOptions &options, std::vector<Repair> &repairs);
} // namespace afd
