// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file narrow_gaps.h
/// Boundary node spacing bounded by the width of the domain: where two input segments
/// face each other across a gap narrower than h (a hole close to the outer boundary,
/// holes that touch, the wedge between two segments that meet at a small angle), the
/// triangles that span the gap can only have angles of 30° if the boundary pieces on
/// both sides are about as short as the gap is wide. FrontOptions::gap_factor.
#pragma once

#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace afd
{
  class NarrowGaps
  {
  public:
    /// The gaps of `domain` as its boundary nodes `nodes` and their triangulation
    /// `cdt` show them (the sides of each segment that are meshed are read off the
    /// labels of `cdt`), the spacing `size` asks for there. A point p of segment S faces
    /// segment T across the domain at distance d when the closest point q of T's
    /// pieces lies on a meshed side of S and p on a meshed side of T. Where S and T
    /// share an end v, T counts only if d < |p − v| sin(`max_wedge_deg`) (a wedge
    /// narrower than that angle; wider corners are meshed well as they are) and
    /// |p − v| ≥ h(v) (the one triangle at v has the input's angle). `factor` (> 0):
    /// the spacing bound is factor · d.
    NarrowGaps(const Domain &domain, const BoundaryNodes &nodes, const Triangulation &cdt,
               const SizeField &size, double factor, double max_wedge_deg = 35.0);
    ~NarrowGaps();
    NarrowGaps(const NarrowGaps &)            = delete;
    NarrowGaps &operator=(const NarrowGaps &) = delete;

    /// True if a piece of segment s is longer than 1.2 times the bound at it, and the
    /// bound is below h there (a gap, not a piece longer than h): only
    /// those segments are placed again (place_boundary_nodes), the others keep their
    /// nodes exactly.
    bool affects(SegmentId s) const { return s < affected_.size() && affected_[s]; }
    /// Number of segments affects() is true for.
    std::size_t n_affected() const { return n_affected_; }

    /// The radius of the wedge at segment s's a (`at_b` false) or b: if that end is
    /// the apex of a meshed wedge narrower than max_wedge_deg with another segment,
    /// min(h there, half the length of every segment of such wedges there), else 0.
    /// The segment's first node from that end goes there: every side of the wedges at
    /// a point gets it at the same distance, so the one triangle at the apex is
    /// isosceles.
    double apex_radius(SegmentId s, bool at_b) const;

    /// min(h, factor · d) for the point p of segment s (`tangent`: the direction of s
    /// at p, from its a to its b), d the distance to the nearest segment p faces
    /// within h / factor (and within 64 mean piece lengths); never below 10^-3 h.
    double bound(SegmentId s, Point p, Point tangent, double h) const;

  private:
    // True if the other segment lies on a meshed side of each: `across_s` is the cross
    // product of s's direction (a → b) with the way to t, `across_t` likewise from t.
    bool facing(SegmentId s, double across_s, SegmentId t, double across_t) const;

    struct Piece
    {
      Point     a, b;
      SegmentId segment;
    };
    const Domain             &domain_;
    double                    factor_, sin_wedge_;
    std::vector<Piece>        pieces_;
    std::vector<std::uint8_t> side_;      // per segment: 1 = left meshed, 2 = right meshed
    std::vector<double>       apex_;      // per domain point: the exempt radius round it
    std::vector<std::uint8_t> wedge_end_; // per segment: 1 = a, 2 = b is a wedge's apex
    std::vector<std::uint8_t> affected_;  // per segment
    std::size_t               n_affected_ = 0;
    struct Grid; // the pieces in a uniform grid (core/segment_grid.h)
    std::unique_ptr<Grid> grid_;
  };
} // namespace afd
