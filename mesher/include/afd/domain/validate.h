// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file validate.h
/// Input validation with typed errors (errors.h) naming what and where, and the
/// documented repairs, each off by default and reported when applied.
#pragma once

#include <afd/domain/geometry.h>
#include <afd/sizing/size_field.h>

#include <vector>

namespace afd
{
  /// The repairs validation may make, each off by default and reported (as a Repair)
  /// when applied. MeshOptions derives from it, so a Mesher passes its options on to
  /// validate_domain as they are.
  struct RepairOptions
  {
    /// Merge points closer than duplicate_tolerance × bounding-box diagonal (and drop the
    /// zero-length segments this makes) instead of throwing DuplicatePointError.
    bool   merge_duplicates    = false;
    double duplicate_tolerance = 1e-12;
    /// Drop zero-length segments (both ends the same point) instead of rejecting them
    /// (merge_duplicates implies it: merging makes such segments).
    bool drop_zero_length = false;
    /// Split a segment at every input point lying on its interior (a T-junction, or
    /// a free point on a constraint) instead of rejecting it.
    bool split_on_segment = false;
    /// Collinear overlapping segments: split each at the other's end points inside it
    /// and keep every common piece once (with the first non-zero marker).
    bool merge_overlaps = false;
    /// Two segments crossing at a point interior to both, at least one of them an
    /// interior constraint (not a loop edge): insert the crossing as a new point and
    /// split both there. The point is computed in floating point and inserted only
    /// if it lies in both segments' bounding boxes and, by exact orient2d, within
    /// `duplicate_tolerance` × bounding-box diagonal (at least a few ulps) of both lines.
    /// Crossing loops are never repaired: which side is inside would be a guess.
    bool split_crossings = false;
    /// Rounds of the splitting repairs (a split can make a new crossing); when they
    /// run out the remaining intersection is reported as an IntersectionError.
    unsigned max_repair_rounds = 8;

    /// True when any repair is requested.
    bool any_repair() const
    {
      return merge_duplicates || drop_zero_length || split_on_segment || merge_overlaps || split_crossings;
    }
  };

  /// The options of validate_domain: the repairs.
  using ValidationOptions = RepairOptions;

  /// Checks: finite coordinates, ≥ 3 points, segment indices in range, zero-length
  /// segments, duplicate points, loops with fewer than 3 distinct vertices, crossing
  /// or overlapping segments (exact), hole loops/seeds outside every region loop.
  /// Applies the requested repairs to `domain` and appends what it did to `repairs`
  /// (one entry per repaired item, naming it in the input's numbering). Split segments
  /// keep their marker and provenance; split loop edges get the new points in the
  /// loop's vertex list too, so the loop's shape is unchanged.
  /// @throws InputError or a subclass (errors.h) naming the offending item.
  void validate_domain(Domain &domain, const ValidationOptions &options, std::vector<Repair> &repairs);

  /// Density points against the domain they size: each must be finite with a positive,
  /// finite h and a weight above −1 (eq. (2)), and at least one must lie within one
  /// bounding-box diagonal of the domain's box. Points far outside are allowed (eqs.
  /// (1)–(2) interpolate from the nearest), but when all are, h inside the domain is
  /// extrapolated from elsewhere: almost always coordinates in other units or another
  /// origin.
  /// @throws SizeFieldError naming the point (index, coordinates) and `source`.
  void check_density_points(const std::vector<DensityPoint> &points, const BoundingBox &domain_box,
                            const std::string &source);
} // namespace afd
