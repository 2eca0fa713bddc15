// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Stage 2 of the pipeline: nodes along the input segments (§3.2).
//
// Reference: El-Hamalawi §3.2 (after Cescotto and Wu): from the end of segment AB with
// the smaller h, the predictor–corrector of eq. (3) marches along the segment until
// the arc length exceeds L_AB; the discrepancy Δs is then spread over all steps in
// proportion to their lengths, eq. (4).
//
// Specificities of this implementation:
// - The march stops at the first s_n ≥ L. Two node counts are possible, n steps
//   (shrink them, Δs < 0) or n − 1 steps (stretch them, Δs > 0); the one whose scale
//   factor is closer to 1 is kept, so every piece stays close to h at its midpoint.
// - eq. (4) scales by 1 + Δs/L_AB; the scale used here is L_AB/s_n = 1 + Δs/s_n, which
//   agrees to first order in Δs and makes the last node land exactly on the far end
//   (the input vertex itself is used there, not a computed copy).
// - A curved segment (Domain::curves) is marched along its arc length s, the nodes
//   put on the curve at s (eq. (3) with the curve's length as L_AB); a straight
//   segment is marched by linear interpolation between its ends.
// - A segment shared by two sub-domains is stored once in the Domain, so it is
//   discretised once and both sides conform; nodes are reported from a to b whichever
//   end the march started from.
#include <afd/core/errors.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/narrow_gaps.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>

namespace afd
{
  namespace
  {
    Location segment_location(const Domain &domain, SegmentId s)
    {
      Location where;
      where.file = domain.source;
      if (s < domain.segment_loop.size())
        where.loop = domain.segment_loop[s];
      where.segment = s < domain.segment_index.size() ? domain.segment_index[s] : static_cast<int>(s);
      return where;
    }

    std::string segment_name(const Domain &domain, SegmentId s)
    {
      const std::string where = segment_location(domain, s).to_string();
      return "segment " + std::to_string(s) + (where.empty() ? "" : " (" + where + ")");
    }

    // h at a point, checked: a user-supplied SizeField may return anything.
    double checked_h(const SizeField &size, Point p, const Domain &domain, SegmentId s)
    {
      const double h = size.h(p);
      if (!(std::isfinite(h) && h > 0.0))
        {
          Location where = segment_location(domain, s);
          where.where    = p;
          std::ostringstream out;
          out.precision(17);
          out << "the size field returned h = " << h << " on an input segment; h must be positive and finite";
          throw SizeFieldError(out.str(), where);
        }
      return h;
    }
    /// The angle the curve's tangent sweeps from start to end, in degrees, summed
    /// over 64 chords (exact for arcs up to the chords' own turning).
    double turning_deg(const Curve &curve)
    {
      constexpr int n     = 64;
      const double  L     = curve.length();
      double        total = 0.0;
      Point         prev  = curve.point_at(L / n) - curve.point_at(0.0);
      for (int k = 1; k < n; ++k)
        {
          const Point next = curve.point_at(L * (k + 1) / n) - curve.point_at(L * k / n);
          total += std::abs(std::atan2(cross(prev, next), dot(prev, next)));
          prev = next;
        }
      // The chords' directions turn by all but half a chord's angle at each end.
      return total * double(n) / double(n - 1) * 180.0 / M_PI;
    }
  } // namespace

  BoundaryNodes place_boundary_nodes(const Domain &domain, const SizeField &size,
                                     const BoundaryNodeOptions &options)
  {
    BoundaryNodes out;
    out.points = domain.points;
    out.point_segment.assign(domain.points.size(), invalid_index);
    out.pieces.reserve(domain.segments.size());
    if (!domain.curves.empty())
      {
        out.point_curve.assign(domain.points.size(), invalid_index);
        for (const Segment &sg : domain.segments)
          if (sg.curve != invalid_index)
            for (VertexId v : {sg.a, sg.b})
              if (out.point_curve[v] == invalid_index)
                out.point_curve[v] = sg.curve;
      }

    std::vector<double> s_steps; // arc lengths s_1, s_2, ... from the starting end (reused)
    for (SegmentId seg = 0; seg < domain.segments.size(); ++seg)
      {
        const Segment &sg = domain.segments[seg];
        const Point    A = domain.points[sg.a], B = domain.points[sg.b];
        const Curve   *curve = sg.curve == invalid_index ? nullptr : &domain.curves[sg.curve];
        const double   L     = curve ? curve->length() : distance(A, B);

        // A degenerate segment (the validator rejects them) is one piece.
        if (!(L > 0.0))
          {
            out.pieces.push_back({sg.a, sg.b, seg});
            continue;
          }
        // Fail fast when even the largest h needs too many nodes.
        if (L / size.h_max() > static_cast<double>(options.max_nodes_per_segment))
          throw BudgetError(
              segment_name(domain, seg) + " of length " + std::to_string(L) + " needs at least " +
              std::to_string(L / size.h_max()) + " nodes, more than the limit of " +
              std::to_string(options.max_nodes_per_segment) + "; use a larger h or raise the limit");

        // The point at arc length u from a.
        const auto on_segment = [&](double u) { return curve ? curve->point_at(u) : A + (u / L) * (B - A); };
        // Where the segment is one side of a narrow wedge, a node at the wedge's
        // radius from its apex (NarrowGaps::apex_radius): the march runs between them.
        const NarrowGaps *gaps = options.gaps && options.gaps->affects(seg) ? options.gaps : nullptr;
        const double      r_a  = gaps ? gaps->apex_radius(seg, false) : 0.0,
                     r_b       = gaps ? gaps->apex_radius(seg, true) : 0.0;
        const Point  A_m = r_a > 0.0 ? on_segment(r_a) : A, B_m = r_b > 0.0 ? on_segment(L - r_b) : B;
        const double L_m        = L - r_a - r_b;
        const auto   tangent_at = [&](double u) { return curve ? curve->tangent_at(u) : B - A; };
        if (r_a > 0.0)
          {
            out.points.push_back(A_m);
            out.point_segment.push_back(seg);
            if (!out.point_curve.empty())
              out.point_curve.push_back(sg.curve);
          }

        // §3.2: start from the end with the smaller element size.
        const auto end_h = [&](Point p, double u) {
          const double h = checked_h(size, p, domain, seg);
          return gaps ? gaps->bound(seg, p, tangent_at(u), h) : h;
        };
        const double hA = end_h(A_m, r_a), hB = end_h(B_m, L - r_b);
        const bool   from_a = hA <= hB;
        const Point  start = from_a ? A_m : B_m, dir = from_a ? B_m - A_m : A_m - B_m;
        // Arc length from a of the point at s from the start.
        const auto arc = [&](double s) { return r_a + (from_a ? std::min(s, L_m) : L_m - std::min(s, L_m)); };
        auto       at  = [&](double s) {
          if (curve)
            return curve->point_at(arc(s));
          return start + (std::min(s, L_m) / L_m) * dir;
        };
        // h at s from the start, bounded by the gaps the segment faces.
        const auto h_at = [&](double s) {
          const Point  p = at(s);
          const double h = checked_h(size, p, domain, seg);
          return gaps ? gaps->bound(seg, p, tangent_at(arc(s)), h) : h;
        };

        std::size_t n     = 0;
        double      scale = 1.0;
        s_steps.clear();
        if (L_m > 1e-9 * L)
          {
            // eq. (3): predictor s^p = s_i + h_i, corrector s_{i+1} = s_i + (h_i + h(s^p))/2.
            double s = 0.0, h_i = from_a ? hA : hB;
            while (s < L_m)
              {
                const double s_pred = s + h_i;
                const double h_pred = h_at(s_pred);
                s += 0.5 * (h_i + h_pred);
                s_steps.push_back(s);
                if (s_steps.size() > options.max_nodes_per_segment)
                  throw BudgetError(segment_name(domain, seg) + " needs more than " +
                                    std::to_string(options.max_nodes_per_segment) +
                                    " nodes; use a larger h or raise the limit");
                if (s < L_m)
                  h_i = h_at(s);
              }

            // eq. (4): choose n (shrink to L) or n − 1 steps (stretch to L), whichever
            // scale is closer to 1, then scale every step by L / s_last.
            n = s_steps.size();
            if (n >= 2 && s_steps[n - 1] / L_m > L_m / s_steps[n - 2])
              --n;
            scale = L_m / s_steps[n - 1];
            // Enough pieces for the turning limit: equal arc lengths where the sizes give fewer.
            if (curve && options.max_turn_deg > 0.0 && r_a == 0.0 && r_b == 0.0)
              {
                const auto n_turn =
                    static_cast<std::size_t>(std::ceil(turning_deg(*curve) / options.max_turn_deg - 1e-9));
                if (n_turn > n)
                  {
                    n = n_turn;
                    s_steps.resize(n);
                    for (std::size_t k = 0; k < n; ++k)
                      s_steps[k] = L * double(k + 1) / double(n);
                    scale = 1.0;
                  }
              }
          }

        // Interior nodes at scale·s_k, k < n, reported from a to b.
        const VertexId first_new = static_cast<VertexId>(out.points.size());
        for (std::size_t k = 0; k + 1 < n; ++k)
          {
            const double t = scale * s_steps[k] / L_m; // fraction from the starting end
            if (curve)
              out.points.push_back(curve->point_at(r_a + (from_a ? t * L_m : L_m - t * L_m)));
            else
              out.points.push_back(from_a ? A_m + t * (B_m - A_m) : B_m + t * (A_m - B_m));
            out.point_segment.push_back(seg);
            if (!out.point_curve.empty())
              out.point_curve.push_back(sg.curve);
          }
        if (!from_a) // the march ran from b: reverse so that the nodes run a → b
          std::reverse(out.points.begin() + first_new, out.points.end());
        if (r_b > 0.0 && L_m > 1e-9 * L)
          {
            out.points.push_back(B_m);
            out.point_segment.push_back(seg);
            if (!out.point_curve.empty())
              out.point_curve.push_back(sg.curve);
          }
        const VertexId first = r_a > 0.0 ? first_new - 1 : first_new;
        VertexId       prev  = sg.a;
        for (VertexId v = first; v < out.points.size(); ++v)
          {
            out.pieces.push_back({prev, v, seg});
            prev = v;
          }
        out.pieces.push_back({prev, sg.b, seg});
        if (options.max_nodes > 0 && out.points.size() > options.max_nodes)
          {
            out.over_budget = true;
            break;
          }
      }
    return out;
  }

  std::vector<Point> loop_node_polygon(const Domain &domain, const BoundaryNodes &nodes, std::size_t l)
  {
    // Pieces of one segment are consecutive and run a → b; index the first of each.
    std::vector<std::size_t> first(domain.segments.size() + 1, nodes.pieces.size());
    for (std::size_t i = nodes.pieces.size(); i-- > 0;)
      first[nodes.pieces[i].segment] = i;
    std::map<std::pair<VertexId, VertexId>, SegmentId> by_ends;
    for (SegmentId s = 0; s < domain.segments.size(); ++s)
      by_ends.emplace(std::make_pair(std::min(domain.segments[s].a, domain.segments[s].b),
                                     std::max(domain.segments[s].a, domain.segments[s].b)),
                      s);
    const auto        &v = domain.loops[l].vertices;
    std::vector<Point> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      {
        const VertexId a = v[i], b = v[(i + 1) % v.size()];
        out.push_back(nodes.points[a]);
        const auto it = by_ends.find({std::min(a, b), std::max(a, b)});
        if (it == by_ends.end())
          continue;
        const SegmentId       s = it->second;
        std::vector<VertexId> inner;
        for (std::size_t p = first[s]; p < nodes.pieces.size() && nodes.pieces[p].segment == s; ++p)
          if (nodes.pieces[p].b != domain.segments[s].b)
            inner.push_back(nodes.pieces[p].b);
        if (domain.segments[s].a != a)
          std::reverse(inner.begin(), inner.end());
        for (VertexId q : inner)
          out.push_back(nodes.points[q]);
      }
    return out;
  }
} // namespace afd
