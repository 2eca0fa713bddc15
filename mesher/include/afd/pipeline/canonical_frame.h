// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file canonical_frame.h
/// Stage 1 of the pipeline, after validation: the canonical frame the other stages run
/// in, and the map of their mesh back to the input.
#pragma once

#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>

#include <cmath>
#include <vector>

namespace afd
{
  /// The similarity the pipeline runs in. Before meshing, the domain is translated,
  /// scaled by a power of two and turned by a multiple of 90°, all exact in floating
  /// point, into a canonical frame:
  /// \f$x_c = R^{k}\,2^{-e}(x - o)\f$ with \f$R\f$ the quarter turn
  /// \f$(x, y) \mapsto (-y, x)\f$; the mesh is made there and mapped back. So the mesh
  /// of a translated, scaled (by \f$2^{j}\f$) or quarter-turned input is the map of the
  /// mesh, and every tolerance of the pipeline is relative to a unit-sized domain.
  ///
  /// - \f$e\f$: the exponent of the bounding box's larger side (canonical
  ///   coordinates in \f$[-1, 1)\f$).
  /// - \f$o\f$: the bounding-box centre, per axis, when subtracting it is exact for
  ///   every input point and curve parameter (dyadic inputs, and any input far from
  ///   the origin compared with its size, by Sterbenz's lemma); 0 on an axis where it
  ///   is not, so the canonical domain is always the input up to rounding-free maps.
  /// - \f$k\f$: the quarter turn whose image of the domain comes last in a fixed
  ///   order (points sorted by y then x, then segments, compared lexicographically),
  ///   so any quarter turn of an input gives the same canonical domain. For inputs
  ///   symmetric under a quarter turn the choice is the smallest such k (the mesh is
  ///   then invariant only up to that symmetry).
  struct CoordinateFrame
  {
    Point origin{0.0, 0.0};
    int   exponent      = 0;
    int   quarter_turns = 0; ///< k in 0..3

    /// Input coordinates → canonical (exact when the frame's translation is).
    Point to_canonical(Point p) const;
    /// Canonical coordinates → input (rounded once, by the translation).
    Point to_input(Point q) const;
    /// Lengths scale by 2^-exponent.
    double length_to_canonical(double l) const { return std::ldexp(l, -exponent); }
    double length_to_input(double l) const { return std::ldexp(l, exponent); }
  };

  /// A validated input domain, its canonical copy (in the CoordinateFrame) and how the
  /// canonical items map to the input's.
  ///
  /// In the canonical copy the points are renumbered in lexicographic order, segments
  /// run from the lower to the higher id and are sorted, loops start at their lowest id
  /// and are sorted, and seeds are sorted: the pipeline never sees the input order, so
  /// permuting the input's points, segments or loops, or starting a loop at another
  /// vertex, gives the same mesh.
  class CanonicalDomain
  {
  public:
    CanonicalDomain() = default;
    /// @pre `input` is validated (validate_domain).
    explicit CanonicalDomain(Domain input);

    /// The domain as given (after validation's repairs).
    const Domain &input() const { return input_; }
    /// The canonical copy every stage runs on.
    const Domain          &canonical() const { return canonical_; }
    const CoordinateFrame &frame() const { return frame_; }
    /// Marker of each canonical segment, indexed by constraint tag (= canonical
    /// segment id).
    const std::vector<int> &tag_marker() const { return tag_marker_; }
    /// Canonical region seed → input region seed.
    const std::vector<Index> &input_region_seed() const { return input_region_seed_; }
    /// The input curve of canonical curve `curve` (an id past the canonical curves is
    /// returned as is).
    Index input_curve(Index curve) const { return curve < input_curve_.size() ? input_curve_[curve] : curve; }

    /// Maps a mesh of the canonical domain to the input: coordinates, input points
    /// restored bit for bit, input_vertex, boundary edges (segment ids and direction)
    /// and vertex curves in the input's numbering.
    void map_to_input(Mesh &mesh) const;
    /// map_to_input for one process's share of a mesh (mesh_share.h), which may hold
    /// one or none of the two edges along a segment at a node inside it:
    /// `snap_segment[v]` is the canonical segment node v lies inside (invalid_index if
    /// none), and the node is snapped onto it twice, as map_to_input snaps it once for
    /// each of its two edges in the whole mesh, so that the share's coordinates are
    /// the whole mesh's bit for bit.
    void map_share_to_input(Mesh &mesh, const std::vector<Index> &snap_segment) const;

  private:
    /// Point p onto input segment s (a straight one; p is left if s has no length).
    void snap_onto(Point &p, SegmentId s) const;
    /// The exponent of the larger side and the exact part of the box centre.
    void choose_scale_and_origin();
    /// The quarter turn whose image of the domain comes last in the fixed order.
    void choose_quarter_turn();
    /// Canonical points in lexicographic order; returns the image of each input point.
    std::vector<Point> map_points();
    /// Canonical segments (and their curves) from the lower to the higher id, sorted.
    void map_segments(const std::vector<Point> &image);
    /// Canonical loops, each from its lowest id, sorted.
    void map_loops();
    /// Canonical hole and region seeds, sorted by their canonical coordinates.
    void map_seeds();
    /// Moves the nodes inside straight segments back onto their input segment.
    void snap_to_input_segments(Mesh &mesh) const;

    Domain                 input_;
    Domain                 canonical_;
    CoordinateFrame        frame_;
    std::vector<int>       tag_marker_;
    std::vector<VertexId>  canonical_of_point_; ///< input point → canonical point
    std::vector<SegmentId> input_segment_;      ///< canonical segment → input segment
    std::vector<bool>      segment_reversed_;   ///< canonical segment runs b → a of its input
    std::vector<Index>     input_curve_;        ///< canonical curve → input curve
    std::vector<Index>     input_region_seed_;  ///< canonical region seed → input seed
  };
} // namespace afd
