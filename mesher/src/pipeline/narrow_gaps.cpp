// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file narrow_gaps.cpp
/// The spacing bound of narrow gaps (narrow_gaps.h).
///
/// Reference: the local feature size of Ruppert's Delaunay refinement (J. Ruppert, "A
/// Delaunay refinement algorithm for quality 2-dimensional mesh generation", J.
/// Algorithms 18, 1995): the radius of the smallest disc round a point that touches two
/// non-incident input features. Ruppert's algorithm reaches it by splitting encroached
/// segments one at a time; here the bound is measured directly and handed to the
/// predictor–corrector march of §3.2, so the pieces in a gap grade smoothly into the
/// rest. Specificities:
/// - Only the meshed side counts: a point faces another segment across the domain
///   (the triangulation's labels tell which sides of each segment are meshed), so a
///   thin hole does not refine its own two sides.
/// - Segments that share an end count only as a wedge narrower than max_wedge_deg,
///   and not within h(v) of their common end v, where the one triangle at v has the
///   input's angle (Ruppert's concentric shells serve the same end: no endless
///   splitting towards a small input angle).
/// - The other segments are taken as their boundary pieces (the chords the
///   triangulation holds), in a grid of segments.

#include <afd/pipeline/narrow_gaps.h>

#include "core/segment_grid.h"

#include <algorithm>
#include <cmath>

namespace afd
{
  namespace
  {
    // The point of segment ab nearest to p.
    Point closest_on(Point a, Point b, Point p)
    {
      const Point  d  = b - a;
      const double l2 = dot(d, d);
      if (!(l2 > 0.0))
        return a;
      const double t = std::clamp(dot(p - a, d) / l2, 0.0, 1.0);
      return a + t * d;
    }
  } // namespace

  struct NarrowGaps::Grid : detail::SegmentGrid
  {
    using detail::SegmentGrid::SegmentGrid;
  };

  NarrowGaps::NarrowGaps(const Domain &domain, const BoundaryNodes &nodes, const Triangulation &cdt,
                         const SizeField &size, double factor, double max_wedge_deg)
      : domain_(domain)
      , factor_(factor)
      , sin_wedge_(std::sin(max_wedge_deg * M_PI / 180.0))
  {
    const std::size_t n_segments = domain.segments.size();
    side_.assign(n_segments, 0);
    affected_.assign(n_segments, 0);
    pieces_.reserve(nodes.pieces.size());
    for (const BoundaryNodes::Piece &p : nodes.pieces)
      pieces_.push_back({nodes.points[p.a], nodes.points[p.b], p.segment});

    // The meshed sides: a labelled triangle lies left of its constrained edge
    // (counter-clockwise), which runs along or against its segment.
    for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
      {
        if (!cdt.is_live(t) || cdt.label(t) == Triangulation::no_label || cdt.touches_super(t))
          continue;
        for (int k = 0; k < 3; ++k)
          {
            const Index s = cdt.constraint_tag(t, k);
            if (s == invalid_index || s >= n_segments)
              continue;
            const Point    p = cdt.point(cdt.vertex(t, k)), q = cdt.point(cdt.vertex(t, (k + 1) % 3));
            const Segment &sg      = domain.segments[s];
            Point          tangent = domain.points[sg.b] - domain.points[sg.a];
            if (sg.curve != invalid_index)
              {
                const Curve &c = domain.curves[sg.curve];
                tangent        = c.tangent_at(c.project(0.5 * (p + q)));
              }
            side_[s] |= dot(q - p, tangent) > 0.0 ? 1 : 2;
          }
      }

    apex_.resize(domain.points.size());
    for (std::size_t v = 0; v < domain.points.size(); ++v)
      apex_[v] = size.h(domain.points[v]);
    // The wedges: two segments from one point whose directions there are closer than
    // max_wedge_deg, each on a meshed side of the other.
    wedge_end_.assign(n_segments, 0);
    {
      std::vector<std::vector<std::pair<SegmentId, bool>>> at(domain.points.size());
      for (SegmentId s = 0; s < n_segments; ++s)
        {
          at[domain.segments[s].a].emplace_back(s, false);
          at[domain.segments[s].b].emplace_back(s, true);
        }
      // The direction of s away from its end, and its direction a → b there.
      const auto away = [&](SegmentId s, bool at_b, Point &along) {
        const Segment &sg = domain.segments[s];
        if (sg.curve != invalid_index)
          {
            const Curve &c = domain.curves[sg.curve];
            along          = c.tangent_at(at_b ? c.length() : 0.0);
          }
        else
          along = domain.points[sg.b] - domain.points[sg.a];
        return at_b ? -1.0 * along : along;
      };
      const double cos_wedge = std::cos(max_wedge_deg * M_PI / 180.0);
      for (std::size_t v = 0; v < at.size(); ++v)
        {
          double radius = apex_[v];
          bool   any    = false;
          for (std::size_t i = 0; i < at[v].size(); ++i)
            for (std::size_t j = i + 1; j < at[v].size(); ++j)
              {
                const auto [s, s_b] = at[v][i];
                const auto [t, t_b] = at[v][j];
                Point        s_along, t_along;
                const Point  u = away(s, s_b, s_along), w = away(t, t_b, t_along);
                const double lu = std::sqrt(dot(u, u)), lw = std::sqrt(dot(w, w));
                if (!(lu > 0.0 && lw > 0.0) || dot(u, w) < cos_wedge * lu * lw)
                  continue;
                if (!facing(s, cross(s_along, w), t, cross(t_along, u)))
                  continue;
                wedge_end_[s] |= s_b ? 2 : 1;
                wedge_end_[t] |= t_b ? 2 : 1;
                radius = std::min({radius, 0.5 * domain.segment_length(s), 0.5 * domain.segment_length(t)});
                any    = true;
              }
          if (any)
            apex_[v] = radius;
        }
    }

    BoundingBox box;
    for (const Point &p : nodes.points)
      box.add(p);
    grid_ = std::make_unique<Grid>(box, pieces_.size(),
                                   [&](Index i) { return std::make_pair(pieces_[i].a, pieces_[i].b); });

    // The segments with a piece longer than 1.2 times the bound at a quarter, the
    // middle or three quarters of it, the bound below h there.
    for (const Piece &piece : pieces_)
      {
        if (affected_[piece.segment])
          continue;
        const Point  d = piece.b - piece.a;
        const double l = std::sqrt(dot(d, d));
        for (const double t : {0.25, 0.5, 0.75})
          {
            // Only a gap narrower than l / 1.2 can make it too long: the search
            // stays that local (h may be far larger than the pieces).
            const Point  p     = piece.a + t * d;
            const double h_cap = std::min(size.h(p), l / 1.2);
            if (bound(piece.segment, p, d, h_cap) < h_cap)
              {
                affected_[piece.segment] = 1;
                ++n_affected_;
                break;
              }
          }
      }
  }

  NarrowGaps::~NarrowGaps() = default;

  bool NarrowGaps::facing(SegmentId s, double across_s, SegmentId t, double across_t) const
  {
    return across_s != 0.0 && across_t != 0.0 && (side_[s] & (across_s > 0.0 ? 1 : 2)) &&
           (side_[t] & (across_t > 0.0 ? 1 : 2));
  }

  double NarrowGaps::apex_radius(SegmentId s, bool at_b) const
  {
    if (s >= wedge_end_.size() || !(wedge_end_[s] & (at_b ? 2 : 1)))
      return 0.0;
    return apex_[at_b ? domain_.segments[s].b : domain_.segments[s].a];
  }

  double NarrowGaps::bound(SegmentId s, Point p, Point tangent, double h) const
  {
    if (!(h > 0.0) || s >= side_.size())
      return h;
    // Gaps wider than 64 cells of the grid (of about the mean piece length) are not
    // looked for: a segment placed with a far larger h than its surroundings would
    // otherwise search the whole domain at each step.
    const double   reach = std::min(h / factor_, 64.0 * grid_->cell);
    double         best  = h;
    const Segment &S     = domain_.segments[s];
    grid_->for_near(p, reach, [&](Index i) {
      const Piece &piece = pieces_[i];
      const Index  t     = piece.segment;
      if (t == s)
        return;
      const Point  q     = closest_on(piece.a, piece.b, p);
      const Point  delta = q - p;
      const double d     = std::sqrt(dot(delta, delta));
      if (!(factor_ * d < best))
        return;
      // q on a meshed side of s, p on a meshed side of t.
      if (!facing(s, cross(tangent, delta), t, cross(piece.b - piece.a, p - q)))
        return;
      // A common end v: a wedge narrower than max_wedge_deg, away from v.
      const Segment &T = domain_.segments[t];
      for (const VertexId v : {S.a, S.b})
        for (const VertexId w : {T.a, T.b})
          if (v == w || domain_.points[v] == domain_.points[w])
            {
              const double r = distance(p, domain_.points[v]);
              if (r < apex_[v] || d >= r * sin_wedge_)
                return;
            }
      best = factor_ * d;
    });
    return std::max(best, 1e-3 * h);
  }
} // namespace afd
