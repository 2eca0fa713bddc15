// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Input validation: the checks every domain passes before the pipeline of Figure 1
// starts, with typed errors (errors.h) that say what and where.
//
// Specificities of this implementation:
// - Crossing segments are found with a uniform grid of cells the size of the mean
//   segment length; each segment is entered in the cells its line passes through (not
//   its whole bounding box, so a long diagonal does not fill the grid), and pairs are
//   tested once each with the exact intersect_segments (A.3, Figure A.1).
// - Near-duplicate points are found with a grid of cells the size of the tolerance.
// - Point-in-loop tests are crossing-number tests (A.2) whose edge test is the exact
//   orient2d, so a point on the loop is recognised as such instead of being counted.
// - A segment end (or an isolated point) on the interior of another segment (a
//   T-junction) is rejected: the mesher would have to split the segment.
// - Repairs (ValidationOptions, all off by default) run before the final crossing
//   check, in rounds: a split at a rounded crossing point can make a new crossing, which
//   the next round splits or the final check reports. Every repair is reported.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/domain/validate.h>

#include "core/segment_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace afd
{
  namespace
  {
    using detail::SegmentGrid;

    int loop_of(const Domain &d, std::size_t s)
    {
      return s < d.segment_loop.size() ? d.segment_loop[s] : -1;
    }

    int index_of(const Domain &d, std::size_t s)
    {
      return s < d.segment_index.size() ? d.segment_index[s] : static_cast<int>(s);
    }

    /// "segment 3 of loop 1" or "constraint segment 7": the user's numbering.
    std::string describe_segment(const Domain &d, std::size_t s)
    {
      const int loop = loop_of(d, s);
      if (loop >= 0)
        return "segment " + std::to_string(index_of(d, s)) + " of loop " + std::to_string(loop);
      if (s < d.segment_loop.size())
        return "constraint segment " + std::to_string(index_of(d, s));
      return "segment " + std::to_string(s);
    }

    Location segment_location(const Domain &d, std::size_t s)
    {
      Location where;
      where.file    = d.source;
      where.loop    = loop_of(d, s);
      where.segment = index_of(d, s);
      return where;
    }

    Location point_location(const Domain &d, std::size_t v)
    {
      Location where;
      where.file   = d.source;
      where.line   = v < d.point_line.size() ? d.point_line[v] : -1;
      where.vertex = static_cast<int>(v);
      if (v < d.points.size())
        where.where = d.points[v];
      return where;
    }

    std::string describe_point(const Domain &d, std::size_t v)
    {
      std::string text = "point " + std::to_string(v);
      if (v < d.point_line.size() && d.point_line[v] >= 0)
        text += " (line " + std::to_string(d.point_line[v]) + ")";
      return text + " at " + format_point(d.points[v]);
    }

    // ----- union-find, for merging points -------------------------------------------
    VertexId find_root(std::vector<VertexId> &parent, VertexId v)
    {
      while (parent[v] != v)
        {
          parent[v] = parent[parent[v]]; // path halving keeps the trees flat
          v         = parent[v];
        }
      return v;
    }

    void check_finite(const Domain &d)
    {
      for (std::size_t v = 0; v < d.points.size(); ++v)
        if (!is_finite(d.points[v]))
          throw NonFiniteError("point " + std::to_string(v) +
                                   " has coordinates that are not finite numbers (NaN or infinity)",
                               point_location(d, v));
      for (std::size_t h = 0; h < d.hole_seeds.size(); ++h)
        if (!is_finite(d.hole_seeds[h]))
          {
            Location where;
            where.file = d.source;
            throw NonFiniteError(
                "hole seed " + std::to_string(h) + " has coordinates that are not finite numbers", where);
          }
      for (std::size_t r = 0; r < d.region_seeds.size(); ++r)
        if (!is_finite(d.region_seeds[r].point))
          {
            Location where;
            where.file = d.source;
            throw NonFiniteError(
                "region seed " + std::to_string(r) + " has coordinates that are not finite numbers", where);
          }
    }

    void check_indices(const Domain &d)
    {
      if (d.points.size() < 3)
        {
          Location where;
          where.file = d.source;
          throw InputError(
              "the domain has " + std::to_string(d.points.size()) + " points; at least 3 are needed", where);
        }
      if (d.segments.empty())
        {
          Location where;
          where.file = d.source;
          throw InputError(
              "the domain has no segments: give at least one closed loop of segments that bounds it", where);
        }
      const std::size_t n = d.points.size();
      for (std::size_t s = 0; s < d.segments.size(); ++s)
        {
          const Segment &seg = d.segments[s];
          if (seg.a >= n || seg.b >= n)
            throw InputError(describe_segment(d, s) + " refers to point " +
                                 std::to_string(seg.a >= n ? seg.a : seg.b) + ", but there are only " +
                                 std::to_string(n) + " points (0-based)",
                             segment_location(d, s));
        }
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        for (VertexId v : d.loops[l].vertices)
          if (v >= n)
            {
              Location where;
              where.file = d.source;
              where.loop = static_cast<int>(l);
              throw InputError("loop " + std::to_string(l) + " refers to point " + std::to_string(v) +
                                   ", but there are only " + std::to_string(n) + " points",
                               where);
            }
    }

    /// Removes segment s from the domain (and its provenance).
    void erase_segments(Domain &d, const std::vector<bool> &drop)
    {
      std::size_t out = 0;
      for (std::size_t s = 0; s < d.segments.size(); ++s)
        {
          if (drop[s])
            continue;
          d.segments[out] = d.segments[s];
          if (s < d.segment_loop.size())
            d.segment_loop[out] = d.segment_loop[s];
          if (s < d.segment_index.size())
            d.segment_index[out] = d.segment_index[s];
          if (s < d.segment_origins.size() && out != s) // not onto itself: a self-move empties it
            d.segment_origins[out] = std::move(d.segment_origins[s]);
          ++out;
        }
      d.segments.resize(out);
      if (d.segment_origins.size() > out)
        d.segment_origins.resize(out);
      if (d.segment_loop.size() > out)
        d.segment_loop.resize(out);
      if (d.segment_index.size() > out)
        d.segment_index.resize(out);
    }

    /// Zero-length and repeated segments: errors, or dropped when repairs are allowed.
    void check_segments(Domain &d, const ValidationOptions &options, std::vector<Repair> &repairs)
    {
      std::vector<bool> drop(d.segments.size(), false);
      bool              any = false;
      for (std::size_t s = 0; s < d.segments.size(); ++s)
        if (d.segments[s].a == d.segments[s].b)
          {
            if (!options.merge_duplicates && !options.drop_zero_length)
              {
                Location where = segment_location(d, s);
                where.where    = d.points[d.segments[s].a];
                throw InputError(describe_segment(d, s) + " has zero length (both ends are point " +
                                     std::to_string(d.segments[s].a) +
                                     "); remove it or ask for dropping zero-length segments",
                                 where);
              }
            repairs.push_back({"dropped zero-length " + describe_segment(d, s)});
            drop[s] = any = true;
          }
      // The same pair of points twice (a PSLG may list a segment twice).
      std::vector<std::pair<std::pair<VertexId, VertexId>, std::size_t>> keys;
      keys.reserve(d.segments.size());
      for (std::size_t s = 0; s < d.segments.size(); ++s)
        if (!drop[s])
          keys.push_back(
              {{std::min(d.segments[s].a, d.segments[s].b), std::max(d.segments[s].a, d.segments[s].b)}, s});
      std::sort(keys.begin(), keys.end());
      for (std::size_t i = 1; i < keys.size(); ++i)
        if (keys[i].first == keys[i - 1].first)
          {
            const std::size_t first = keys[i - 1].second, s = keys[i].second;
            if (!options.merge_duplicates && !options.merge_overlaps)
              {
                Location where = segment_location(d, s);
                where.where    = d.points[d.segments[s].a];
                throw IntersectionError(describe_segment(d, s) + " repeats " + describe_segment(d, first) +
                                            " (same two points); remove one or ask for duplicate merging",
                                        where, index_of(d, first), d.points[d.segments[s].a]);
              }
            repairs.push_back(
                {"dropped " + describe_segment(d, s) + ", a repeat of " + describe_segment(d, first)});
            if (d.segments[first].marker == 0)
              d.segments[first].marker = d.segments[s].marker;
            // The piece kept stands for both: a stage outline along an interface keeps it.
            if (s < d.segment_origins.size() && first < d.segment_origins.size())
              {
                std::vector<SegmentId> &o = d.segment_origins[first];
                o.insert(o.end(), d.segment_origins[s].begin(), d.segment_origins[s].end());
                std::sort(o.begin(), o.end());
                o.erase(std::unique(o.begin(), o.end()), o.end());
              }
            drop[s] = any = true;
          }
      if (any)
        erase_segments(d, drop);
    }

    /// Refuses the near-duplicate pair a < b (merging not requested).
    [[noreturn]] void throw_duplicate(const Domain &d, VertexId a, VertexId b, double eps)
    {
      if (d.points[a] == d.points[b])
        throw DuplicatePointError(describe_point(d, b) + " repeats " + describe_point(d, a) +
                                      "; remove one or ask for duplicate merging",
                                  point_location(d, b));
      std::ostringstream tol;
      tol.precision(3);
      tol << eps;
      throw DuplicatePointError(describe_point(d, b) + " is closer than the tolerance (" + tol.str() +
                                    ") to " + describe_point(d, a) +
                                    "; move or remove one, or ask for duplicate merging",
                                point_location(d, b));
    }

    /// Union-find forest of the points closer than `eps` (exact repeats when eps = 0),
    /// the lowest id of each group its root; throws on the first pair unless merging
    /// was asked for. Empty if no pair is near.
    std::vector<VertexId> near_duplicate_groups(const Domain &d, const ValidationOptions &options, double eps)
    {
      const std::size_t n    = d.points.size();
      const BoundingBox box  = d.bounding_box();
      const double      eps2 = eps * eps;
      // Cells of size eps: near pairs are in the same or adjacent cells. With eps = 0
      // only exact repeats count and one cell per coordinate pair does.
      const double inv     = eps > 0.0 ? 1.0 / eps : 0.0;
      auto         cell_of = [&](double x, double lo) -> std::int64_t {
        if (inv == 0.0)
          return 0;
        const double c = std::floor((x - lo) * inv);
        return static_cast<std::int64_t>(std::min(c, 4.0e18)); // clamped: collisions only cost time
      };
      struct Entry
      {
        std::int64_t cx, cy;
        VertexId     v;
      };
      std::vector<Entry> entries(n);
      for (VertexId v = 0; v < n; ++v)
        entries[v] = {cell_of(d.points[v].x, box.lo.x), cell_of(d.points[v].y, box.lo.y), v};
      auto less = [](const Entry &p, const Entry &q) {
        return p.cx != q.cx ? p.cx < q.cx : p.cy != q.cy ? p.cy < q.cy : p.v < q.v;
      };
      std::sort(entries.begin(), entries.end(), less);

      std::vector<VertexId> parent(n);
      std::iota(parent.begin(), parent.end(), VertexId(0));
      bool any  = false;
      auto near = [&](VertexId u, VertexId v) {
        return inv == 0.0 ? d.points[u] == d.points[v] : squared_distance(d.points[u], d.points[v]) <= eps2;
      };
      for (const Entry &e : entries)
        {
          // Visit the cell itself and the neighbours "after" it, so each pair once.
          const std::int64_t offsets[5][2] = {{0, 0}, {0, 1}, {1, -1}, {1, 0}, {1, 1}};
          const int          n_off         = inv == 0.0 ? 1 : 5;
          for (int o = 0; o < n_off; ++o)
            {
              const Entry key{e.cx + offsets[o][0], e.cy + offsets[o][1], o == 0 ? e.v + 1 : 0};
              for (auto it = std::lower_bound(entries.begin(), entries.end(), key, less);
                   it != entries.end() && it->cx == key.cx && it->cy == key.cy; ++it)
                {
                  if (!near(e.v, it->v))
                    continue;
                  const VertexId a = std::min(e.v, it->v), b = std::max(e.v, it->v);
                  if (!options.merge_duplicates)
                    throw_duplicate(d, a, b, eps);
                  const VertexId ra = find_root(parent, a), rb = find_root(parent, b);
                  if (ra != rb)
                    parent[std::max(ra, rb)] = std::min(ra, rb); // the lowest id survives
                  any = true;
                }
            }
        }
      if (!any)
        parent.clear();
      return parent;
    }

    /// Merges each group of `parent` into its root: compacts the points, remaps
    /// segments and loops (refusing a loop left with fewer than three points).
    void merge_groups(Domain &d, std::vector<VertexId> &parent, std::vector<Repair> &repairs)
    {
      const std::size_t     n = d.points.size();
      std::vector<VertexId> new_id(n, invalid_index);
      std::vector<Point>    points;
      std::vector<int>      lines;
      for (VertexId v = 0; v < n; ++v)
        {
          const VertexId r = find_root(parent, v);
          if (r == v)
            {
              new_id[v] = static_cast<VertexId>(points.size());
              points.push_back(d.points[v]);
              if (v < d.point_line.size())
                lines.push_back(d.point_line[v]);
            }
          else
            repairs.push_back({"merged " + describe_point(d, v) + " into " + describe_point(d, r)});
        }
      for (VertexId v = 0; v < n; ++v)
        new_id[v] = new_id[find_root(parent, v)];
      d.points = std::move(points);
      if (!d.point_line.empty())
        d.point_line = std::move(lines);
      for (Segment &s : d.segments)
        {
          s.a = new_id[s.a];
          s.b = new_id[s.b];
        }
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        {
          std::vector<VertexId> kept;
          for (VertexId v : d.loops[l].vertices)
            if (kept.empty() || kept.back() != new_id[v])
              kept.push_back(new_id[v]);
          while (kept.size() > 1 && kept.front() == kept.back())
            kept.pop_back();
          if (kept.size() < 3)
            {
              Location where;
              where.file = d.source;
              where.loop = static_cast<int>(l);
              throw UnclosedLoopError("after merging near-duplicate points, loop " + std::to_string(l) +
                                          " has only " + std::to_string(kept.size()) + " distinct points",
                                      where);
            }
          d.loops[l].vertices = std::move(kept);
        }
    }

    /// Points closer than tolerance × bounding-box diagonal: error or merge (then the
    /// segments that collapsed are dropped).
    void check_duplicates(Domain &d, const ValidationOptions &options, std::vector<Repair> &repairs)
    {
      const double          eps    = std::max(0.0, options.duplicate_tolerance) * d.bounding_box().diagonal();
      std::vector<VertexId> parent = near_duplicate_groups(d, options, eps);
      if (parent.empty())
        return;
      merge_groups(d, parent, repairs);
      check_segments(d, options, repairs);
    }

    void check_loops(const Domain &d)
    {
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        {
          std::vector<VertexId> v = d.loops[l].vertices;
          std::sort(v.begin(), v.end());
          const auto n_distinct = std::unique(v.begin(), v.end()) - v.begin();
          if (n_distinct < 3)
            {
              Location where;
              where.file = d.source;
              where.loop = static_cast<int>(l);
              if (!d.loops[l].vertices.empty())
                where.where = d.points[d.loops[l].vertices.front()];
              throw UnclosedLoopError("loop " + std::to_string(l) + " has " + std::to_string(n_distinct) +
                                          " distinct points; a loop needs at least 3",
                                      where);
            }
        }
    }

    // ----- crossing segments ---------------------------------------------------------

    /// Where the lines through ab and cd meet (only for messages; inexact is fine).
    Point crossing_point(Point a, Point b, Point c, Point d)
    {
      const Point  r = b - a, s = d - c;
      const double den = cross(r, s);
      if (!(std::abs(den) > 0.0))
        return a;
      return a + (cross(c - a, s) / den) * r;
    }

    [[noreturn]] void throw_intersection(const Domain &d, std::size_t s, std::size_t t,
                                         SegmentIntersection kind)
    {
      const Segment &u = d.segments[s], &w = d.segments[t];
      const Point    a = d.points[u.a], b = d.points[u.b], c = d.points[w.a], e = d.points[w.b];
      Location       where = segment_location(d, s);
      if (kind == SegmentIntersection::proper)
        {
          const Point x = crossing_point(a, b, c, e);
          where.where   = x;
          throw IntersectionError(describe_segment(d, s) + " crosses " + describe_segment(d, t) +
                                      " at about " + format_point(x) +
                                      "; segments may only meet at shared end points",
                                  where, index_of(d, t), x);
        }
      if (kind == SegmentIntersection::overlap)
        {
          // A point of the common part: an end of one lying on the other.
          Point x     = on_segment(a, b, c) ? c : on_segment(a, b, e) ? e : on_segment(c, e, a) ? a : b;
          where.where = x;
          throw IntersectionError(describe_segment(d, s) + " overlaps " + describe_segment(d, t) +
                                      " (collinear, sharing more than one point, e.g. " + format_point(x) +
                                      "); merge them into one segment",
                                  where, index_of(d, t), x);
        }
      // A T-junction: an end of one lies inside the other.
      VertexId    v;
      std::size_t on, other;
      if (on_segment(c, e, a) && u.a != w.a && u.a != w.b)
        v = u.a, on = t, other = s;
      else if (on_segment(c, e, b) && u.b != w.a && u.b != w.b)
        v = u.b, on = t, other = s;
      else if (on_segment(a, b, c))
        v = w.a, on = s, other = t;
      else
        v = w.b, on = s, other = t;
      where       = segment_location(d, on);
      where.where = d.points[v];
      throw IntersectionError(describe_point(d, v) + ", an end of " + describe_segment(d, other) +
                                  ", lies on the interior of " + describe_segment(d, on) + "; split " +
                                  describe_segment(d, on) + " at that point",
                              where, index_of(d, other), d.points[v]);
    }

    SegmentGrid build_grid(const Domain &d)
    {
      return SegmentGrid(d.bounding_box(), d.segments.size(), [&](Index s) {
        return std::make_pair(d.points[d.segments[s].a], d.points[d.segments[s].b]);
      });
    }

    /// Calls f(s, t) once for every pair s < t of segments that share a cell of `grid`.
    template <class F> void for_segment_pairs(const Domain &d, const SegmentGrid &grid, F &&f)
    {
      const std::size_t m = d.segments.size();
      // tested[t] == s once pair (s, t) was tested, so a pair sharing several cells is
      // tested once.
      std::vector<Index> tested(m, invalid_index);
      for (Index s = 0; s < m; ++s)
        {
          const Segment u = d.segments[s];
          grid.for_cells(d.points[u.a], d.points[u.b], [&](Index c) {
            for (Index i = grid.start[c]; i < grid.start[c + 1]; ++i)
              {
                const Index t = grid.items[i];
                if (t <= s || tested[t] == s)
                  continue;
                tested[t] = s;
                f(s, t);
              }
          });
        }
    }

    /// Calls f(v, t) for every free point v (an end of no segment) that lies on
    /// segment t.
    template <class F> void for_free_points_on_segments(const Domain &d, const SegmentGrid &grid, F &&f)
    {
      std::vector<bool> is_end(d.points.size(), false);
      for (const Segment &s : d.segments)
        is_end[s.a] = is_end[s.b] = true;
      std::vector<Index> seen(d.segments.size(), invalid_index);
      for (VertexId v = 0; v < d.points.size(); ++v)
        {
          if (is_end[v])
            continue;
          const Point p = d.points[v];
          grid.for_cells(p, p, [&](Index c) {
            for (Index i = grid.start[c]; i < grid.start[c + 1]; ++i)
              {
                const Index t = grid.items[i];
                if (seen[t] == v)
                  continue;
                seen[t] = v;
                if (on_segment(d.points[d.segments[t].a], d.points[d.segments[t].b], p))
                  f(v, t);
              }
          });
        }
    }

    void check_crossings(const Domain &d)
    {
      const SegmentGrid grid = build_grid(d);
      for_segment_pairs(d, grid, [&](Index s, Index t) {
        const Segment            &u = d.segments[s];
        const Segment            &w = d.segments[t];
        const SegmentIntersection kind =
            intersect_segments(d.points[u.a], d.points[u.b], d.points[w.a], d.points[w.b]);
        if (kind == SegmentIntersection::none)
          return;
        const bool shared = u.a == w.a || u.a == w.b || u.b == w.a || u.b == w.b;
        if (kind == SegmentIntersection::touch && shared)
          return; // meeting at a common end point is how segments connect
        throw_intersection(d, s, t, kind);
      });

      // Isolated points (ends of no segment) on a segment: the same T-junction.
      for_free_points_on_segments(d, grid, [&](VertexId v, Index t) {
        Location where = segment_location(d, t);
        where.where    = d.points[v];
        throw IntersectionError(describe_point(d, v) + " lies on the interior of " + describe_segment(d, t) +
                                    "; split the segment at that point",
                                where, -1, d.points[v]);
      });
    }

    using Side = LoopSide;
    Side point_in_loop(const Domain &d, const Loop &loop, Point p)
    {
      return locate_in_loop(d, loop, p);
    }

    // ----- splitting repairs ---------------------------------------------------------

    /// Orders points lying on segment ab from a to b. Exact for points on the segment:
    /// along its dominant axis the coordinates are monotone.
    struct AlongSegment
    {
      Point a, b;
      bool  operator()(Point p, Point q) const
      {
        const bool   by_x = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
        const bool   up   = by_x ? b.x > a.x : b.y > a.y;
        const double pk = by_x ? p.x : p.y, qk = by_x ? q.x : q.y;
        return up ? pk < qk : pk > qk;
      }
    };

    bool in_box_of(Point a, Point b, Point p)
    {
      return p.x >= std::min(a.x, b.x) && p.x <= std::max(a.x, b.x) && p.y >= std::min(a.y, b.y) &&
             p.y <= std::max(a.y, b.y);
    }

    /// True if the line through ab passes within about `tol` of p: the exact orient2d
    /// of the two points p ± tol·n (n the unit normal of ab) differ, or p is on it.
    bool near_line(Point a, Point b, Point p, double tol)
    {
      const Point  r   = b - a;
      const double len = norm(r);
      if (!std::isfinite(len) || !(len > 0.0))
        return false;
      const Point n{-r.y / len * tol, r.x / len * tol};
      const int   o = orient2d(a, b, p);
      return o == 0 || orient2d(a, b, p + n) != o || orient2d(a, b, p - n) != o;
    }

    /// The crossing of the properly crossing segments ab and ce, computed in floating
    /// point from the end nearer to it, then checked: inside both bounding boxes and
    /// within `tol` of both lines. Returns false if the check fails.
    bool checked_crossing(Point a, Point b, Point c, Point e, double tol, Point &x)
    {
      const Point  r = b - a, s = e - c;
      const double t = cross(c - a, s) / cross(r, s); // a non-finite t fails below
      x              = t <= 0.5 ? a + t * r : b + (t - 1.0) * r;
      return is_finite(x) && in_box_of(a, b, x) && in_box_of(c, e, x) && near_line(a, b, x, tol) &&
             near_line(c, e, x, tol);
    }

    /// Replaces each segment s with splits[s] non-empty by the chain from its a through
    /// the split points (ordered along it) to its b, with the same marker and
    /// provenance, and inserts the split points into every loop that has the segment
    /// as an edge.
    void apply_splits(Domain &d, std::vector<std::vector<VertexId>> &splits)
    {
      const std::size_t                   m = d.segments.size();
      std::vector<Segment>                segments;
      std::vector<int>                    seg_loop, seg_index;
      std::vector<std::vector<SegmentId>> seg_origins;
      // Chains keyed by the segment's (min, max) end points, stored from min to max.
      std::map<std::pair<VertexId, VertexId>, std::vector<VertexId>> chains;
      for (std::size_t s = 0; s < m; ++s)
        {
          const Segment          seg = d.segments[s];
          std::vector<VertexId> &on  = splits[s];
          std::vector<VertexId>  chain{seg.a};
          if (!on.empty())
            {
              const AlongSegment along{d.points[seg.a], d.points[seg.b]};
              std::sort(on.begin(), on.end(), [&](VertexId p, VertexId q) {
                return along(d.points[p], d.points[q]) || (!along(d.points[q], d.points[p]) && p < q);
              });
              on.erase(std::unique(on.begin(), on.end()), on.end());
              for (VertexId v : on)
                if (v != seg.a && v != seg.b)
                  chain.push_back(v);
              std::vector<VertexId> key_chain(chain.begin() + 1, chain.end());
              if (seg.a > seg.b)
                std::reverse(key_chain.begin(), key_chain.end());
              chains[{std::min(seg.a, seg.b), std::max(seg.a, seg.b)}] = key_chain;
            }
          chain.push_back(seg.b);
          for (std::size_t i = 0; i + 1 < chain.size(); ++i)
            {
              Segment piece = seg; // marker and any other per-segment data
              piece.a       = chain[i];
              piece.b       = chain[i + 1];
              segments.push_back(piece);
              if (s < d.segment_loop.size())
                seg_loop.push_back(d.segment_loop[s]);
              if (s < d.segment_index.size())
                seg_index.push_back(d.segment_index[s]);
              if (s < d.segment_origins.size())
                seg_origins.push_back(d.segment_origins[s]);
            }
        }
      d.segments = std::move(segments);
      if (!d.segment_loop.empty())
        d.segment_loop = std::move(seg_loop);
      if (!d.segment_index.empty())
        d.segment_index = std::move(seg_index);
      if (!d.segment_origins.empty())
        d.segment_origins = std::move(seg_origins);
      for (Loop &loop : d.loops)
        {
          std::vector<VertexId> out;
          const auto           &v = loop.vertices;
          for (std::size_t i = 0; i < v.size(); ++i)
            {
              const VertexId p = v[i], q = v[(i + 1) % v.size()];
              out.push_back(p);
              const auto it = chains.find({std::min(p, q), std::max(p, q)});
              if (it == chains.end())
                continue;
              if (p < q)
                out.insert(out.end(), it->second.begin(), it->second.end());
              else
                out.insert(out.end(), it->second.rbegin(), it->second.rend());
            }
          loop.vertices = std::move(out);
        }
    }

    /// After splitting, a piece of boundary may be an edge of a hole loop and of
    /// another loop (a hole running along the outer boundary or another hole for a
    /// while), or twice an edge of one loop (a loop doubling back on itself): there is
    /// no domain on one side, or on either, so the piece could not be in the mesh.
    /// Rejected rather than meshed without it.
    void check_shared_pieces(const Domain &d)
    {
      // The first loop with each piece, and whether it walked it from the lower id.
      std::map<std::pair<VertexId, VertexId>, std::pair<std::size_t, bool>> first_loop;
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        {
          const auto &v = d.loops[l].vertices;
          for (std::size_t i = 0; i < v.size(); ++i)
            {
              const VertexId p = v[i], q = v[(i + 1) % v.size()];
              const auto [it, fresh] =
                  first_loop.emplace(std::pair{std::min(p, q), std::max(p, q)}, std::pair{l, p < q});
              if (fresh)
                continue;
              const std::size_t k = it->second.first;
              if (k == l && it->second.second == (p < q))
                {
                  Location where;
                  where.file  = d.source;
                  where.loop  = static_cast<int>(l);
                  where.where = d.points[p];
                  throw IntersectionError(
                      "loop " + std::to_string(l) + " passes twice along the piece from " +
                          format_point(d.points[p]) + " to " + format_point(d.points[q]) +
                          " in the same direction (it winds round twice); a loop must be simple",
                      where, -1, d.points[p]);
                }
              if (k != l && d.loops[k].kind == LoopKind::region && d.loops[l].kind == LoopKind::region)
                continue; // an interface between two regions
              if (k == l)
                {
                  // A spike: its two edges cancel in the crossing number, so a point
                  // just beside it tells which side of the rest of the loop it is on.
                  // Into the domain it is a dangling boundary (fine); out of it, nothing.
                  const Point a = d.points[p], b = d.points[q], m = 0.5 * (a + b);
                  const Point n{-(b.y - a.y) * 1e-6, (b.x - a.x) * 1e-6};
                  const bool  inside = point_in_loop(d, d.loops[l], m + n) == Side::inside;
                  if (inside == (d.loops[l].kind == LoopKind::region))
                    continue;
                }
              Location where;
              where.file  = d.source;
              where.loop  = static_cast<int>(l);
              where.where = d.points[p];
              throw IntersectionError(
                  k == l ? "loop " + std::to_string(l) + " runs back along itself from " +
                               format_point(d.points[p]) + " to " + format_point(d.points[q]) +
                               " (a zero-width spike out of the domain); remove the spike"
                         : (d.loops[l].kind == LoopKind::hole ? "hole loop " : "loop ") + std::to_string(l) +
                               " runs along " + (d.loops[k].kind == LoopKind::hole ? "hole loop " : "loop ") +
                               std::to_string(k) + " from " + format_point(d.points[p]) + " to " +
                               format_point(d.points[q]) +
                               ": there is no domain on one side of that piece; join the two loops into one",
                  where, -1, d.points[p]);
            }
        }
    }

    /// One round of the splitting repairs: finds where segments must be split
    /// (splits[s]: the points to split segment s at), adding crossing points to the
    /// domain and each repair to `repairs`.
    class SplitRound
    {
    public:
      SplitRound(Domain &d, const ValidationOptions &options, std::vector<Repair> &repairs)
          : d_(d)
          , options_(options)
          , repairs_(repairs)
          , splits_(d.segments.size())
      {
        const BoundingBox box = d.bounding_box();
        double            big =
            std::max({std::abs(box.lo.x), std::abs(box.hi.x), std::abs(box.lo.y), std::abs(box.hi.y)});
        // The crossing is trusted within tolerance × diagonal of both lines, and never
        // asked to be closer than rounding allows (a few ulps of the coordinates).
        tol_ = std::max(options.duplicate_tolerance * box.diagonal(), 64.0 * detail::epsilon * big);
      }

      /// Finds every split of the round; false if there is none.
      bool find(const SegmentGrid &grid)
      {
        for_segment_pairs(d_, grid, [&](Index s, Index t) { pair(s, t); });
        if (options_.split_on_segment)
          for_free_points_on_segments(d_, grid, [&](VertexId v, Index t) {
            repairs_.push_back(
                {"split " + describe_segment(d_, t) + " at " + describe_point(d_, v) + ", which lay on it"});
            split(t, v);
          });
        return any_;
      }

      std::vector<std::vector<VertexId>> &splits() { return splits_; }

    private:
      void split(std::size_t s, VertexId v)
      {
        splits_[s].push_back(v);
        any_ = true;
      }

      /// The repair (if asked for) of segments s < t that meet.
      void pair(Index s, Index t)
      {
        const Segment u = d_.segments[s], w = d_.segments[t];
        const Point   a = d_.points[u.a], b = d_.points[u.b], c = d_.points[w.a], e = d_.points[w.b];
        const SegmentIntersection kind = intersect_segments(a, b, c, e);
        if (kind == SegmentIntersection::none)
          return;
        const bool shared = u.a == w.a || u.a == w.b || u.b == w.a || u.b == w.b;
        if (kind == SegmentIntersection::touch && !shared && options_.split_on_segment)
          split_touching(s, t, u, w);
        else if (kind == SegmentIntersection::overlap && options_.merge_overlaps)
          split_overlapping(s, t, u, w);
        else if (kind == SegmentIntersection::proper && options_.split_crossings &&
                 (loop_of(d_, s) < 0 || loop_of(d_, t) < 0))
          split_crossing(s, t, u, w);
      }

      /// One end lies on the other's interior (coincident ends were merged or
      /// rejected before): split there.
      void split_touching(Index s, Index t, const Segment &u, const Segment &w)
      {
        for (auto [v, on, other] : {std::tuple{u.a, t, s}, std::tuple{u.b, t, s},
                                    std::tuple{w.a, Index(s), t}, std::tuple{w.b, Index(s), t}})
          {
            const Segment &g = d_.segments[on];
            if (v != g.a && v != g.b && on_segment(d_.points[g.a], d_.points[g.b], d_.points[v]))
              {
                repairs_.push_back({"split " + describe_segment(d_, on) + " at " + describe_point(d_, v) +
                                    ", an end of " + describe_segment(d_, other)});
                split(on, v);
              }
          }
      }

      /// Collinear overlap: each split at the other's end points inside it.
      void split_overlapping(Index s, Index t, const Segment &u, const Segment &w)
      {
        bool split_any = false;
        for (auto [v, on] :
             {std::pair{u.a, t}, std::pair{u.b, t}, std::pair{w.a, Index(s)}, std::pair{w.b, Index(s)}})
          {
            const Segment &g = d_.segments[on];
            if (v != g.a && v != g.b && on_segment(d_.points[g.a], d_.points[g.b], d_.points[v]))
              {
                split(on, v);
                split_any = true;
              }
          }
        if (split_any)
          repairs_.push_back({"merged the overlapping " + describe_segment(d_, s) + " and " +
                              describe_segment(d_, t) + " (split at each other's end points)"});
      }

      /// A proper crossing (one of them an interior constraint): both split at the
      /// crossing point, new or reused.
      void split_crossing(Index s, Index t, const Segment &u, const Segment &w)
      {
        const Point a = d_.points[u.a], b = d_.points[u.b], c = d_.points[w.a], e = d_.points[w.b];
        Point       x;
        if (!checked_crossing(a, b, c, e, tol_, x))
          {
            Location where = segment_location(d_, s);
            where.where    = x;
            throw IntersectionError(describe_segment(d_, s) + " crosses " + describe_segment(d_, t) +
                                        " at about " + format_point(x) +
                                        ", but the crossing cannot be computed reliably (nearly "
                                        "parallel segments); split them by hand",
                                    where, index_of(d_, t), x);
          }
        // The rounded crossing may be an end point, or a crossing of a third segment
        // found before: reuse it rather than make a near-duplicate.
        VertexId v = invalid_index;
        for (VertexId end : {u.a, u.b, w.a, w.b})
          if (d_.points[end] == x)
            v = end;
        for (const auto *list : {&splits_[s], &splits_[t]})
          for (VertexId p : *list)
            if (v == invalid_index && distance(d_.points[p], x) <= tol_)
              v = p;
        if (v == invalid_index)
          {
            v = static_cast<VertexId>(d_.points.size());
            d_.points.push_back(x);
            if (!d_.point_line.empty())
              d_.point_line.push_back(-1);
          }
        repairs_.push_back({"split the crossing " + describe_segment(d_, s) + " and " +
                            describe_segment(d_, t) + " at their crossing, new point " + std::to_string(v) +
                            " at " + format_point(d_.points[v])});
        if (v != u.a && v != u.b)
          split(s, v);
        if (v != w.a && v != w.b)
          split(t, v);
      }

      Domain                            &d_;
      const ValidationOptions           &options_;
      std::vector<Repair>               &repairs_;
      std::vector<std::vector<VertexId>> splits_;
      double                             tol_ = 0.0;
      bool                               any_ = false;
    };

    /// The splitting repairs (split_on_segment, merge_overlaps, split_crossings), in
    /// rounds until nothing is left to split; what they cannot repair is left for
    /// check_crossings to report.
    void repair_intersections(Domain &d, const ValidationOptions &options, std::vector<Repair> &repairs)
    {
      if (!options.split_on_segment && !options.merge_overlaps && !options.split_crossings)
        return;
      for (unsigned round = 0; round < options.max_repair_rounds; ++round)
        {
          const SegmentGrid grid = build_grid(d);
          SplitRound        splits(d, options, repairs);
          if (!splits.find(grid))
            break;
          apply_splits(d, splits.splits());
          // Overlaps leave repeated pieces (dropped when merge_overlaps is on); new
          // crossing points may be near other points (merged only when asked).
          check_segments(d, options, repairs);
          check_duplicates(d, options, repairs);
        }
    }

    // ----- holes ---------------------------------------------------------------------

    BoundingBox loop_box(const Domain &d, const Loop &loop)
    {
      BoundingBox box;
      for (VertexId v : loop.vertices)
        box.add(d.points[v]);
      return box;
    }

    bool in_box(const BoundingBox &box, Point p)
    {
      return p.x >= box.lo.x && p.x <= box.hi.x && p.y >= box.lo.y && p.y <= box.hi.y;
    }

    /// Every hole loop inside a region loop (not merely along one).
    void check_hole_loops(const Domain &d, const std::vector<std::size_t> &regions)
    {
      for (std::size_t h = 0; h < d.loops.size(); ++h)
        {
          const Loop &hole = d.loops[h];
          if (hole.kind != LoopKind::hole)
            continue;
          bool inside = false, coincides = false;
          int  region_of = -1;
          for (std::size_t r : regions)
            {
              const Loop &region = d.loops[r];
              // Segments do not cross (checked before), so one hole point off the
              // region loop decides; vertices first, then edge midpoints.
              Side side = Side::on;
              for (VertexId v : hole.vertices)
                if ((side = point_in_loop(d, region, d.points[v])) != Side::on)
                  break;
              for (std::size_t i = 0; side == Side::on && i < hole.vertices.size(); ++i)
                {
                  const Point a = d.points[hole.vertices[i]],
                              b = d.points[hole.vertices[(i + 1) % hole.vertices.size()]];
                  side          = point_in_loop(d, region, 0.5 * (a + b));
                }
              if (side == Side::inside)
                {
                  // Found by fuzz_mesher: a degenerate hole through a vertex of the
                  // region loop can poke out of it without crossing it; every vertex
                  // must be inside or on the region loop.
                  for (VertexId v : hole.vertices)
                    if (point_in_loop(d, region, d.points[v]) == Side::outside)
                      {
                        Location where = point_location(d, v);
                        where.loop     = static_cast<int>(h);
                        throw HoleOutsideError("hole loop " + std::to_string(h) + " reaches " +
                                                   describe_point(d, v) + ", outside region loop " +
                                                   std::to_string(r) + "; a hole must lie inside the domain",
                                               where);
                      }
                  inside = true;
                  break;
                }
              if (side == Side::on)
                coincides = true, region_of = static_cast<int>(r);
            }
          if (inside)
            continue;
          Location where;
          where.file  = d.source;
          where.loop  = static_cast<int>(h);
          where.where = d.points[hole.vertices.front()];
          if (coincides)
            throw InputError("hole loop " + std::to_string(h) + " runs along region loop " +
                                 std::to_string(region_of) +
                                 " all the way round: the hole leaves nothing to mesh there",
                             where);
          throw HoleOutsideError("hole loop " + std::to_string(h) +
                                     " lies outside every region loop; a hole must be inside the domain",
                                 where);
        }
    }

    /// Free points (ends of no segment) outside every region loop would be mesh
    /// vertices outside the domain.
    void check_free_points_inside(const Domain &d, const std::vector<std::size_t> &regions,
                                  const std::vector<BoundingBox> &boxes)
    {
      std::vector<bool> is_end(d.points.size(), false);
      for (const Segment &s : d.segments)
        is_end[s.a] = is_end[s.b] = true;
      for (VertexId v = 0; v < d.points.size(); ++v)
        {
          if (is_end[v])
            continue;
          bool inside = false;
          for (std::size_t r : regions)
            if (in_box(boxes[r], d.points[v]) && point_in_loop(d, d.loops[r], d.points[v]) == Side::inside)
              {
                inside = true;
                break;
              }
          if (!inside)
            throw InputError(describe_point(d, v) +
                                 " is on no segment and outside every region loop; remove it",
                             point_location(d, v));
        }
    }

    /// Interior constraints must lie in the meshed part: one outside every region
    /// loop, or in a hole, would be left out of the mesh. Segments do not cross or
    /// overlap (checked before), so the midpoint decides for the whole segment.
    void check_constraints_inside(const Domain &d, const std::vector<BoundingBox> &boxes)
    {
      for (std::size_t s = 0; s < d.segments.size(); ++s)
        {
          if (s >= d.segment_loop.size() || d.segment_loop[s] >= 0)
            continue; // a loop edge (or no provenance: cannot tell)
          const Point a = d.points[d.segments[s].a], b = d.points[d.segments[s].b], m = 0.5 * (a + b);
          double      best_area = -1.0;
          LoopKind    kind      = LoopKind::hole;
          for (std::size_t l = 0; l < d.loops.size(); ++l)
            if (in_box(boxes[l], m) && point_in_loop(d, d.loops[l], m) == Side::inside)
              {
                const double area = std::abs(d.loop_signed_area(l));
                if (best_area < 0.0 || area < best_area)
                  best_area = area, kind = d.loops[l].kind;
              }
          if (best_area < 0.0 || kind == LoopKind::hole)
            {
              Location where = segment_location(d, s);
              where.where    = m;
              throw InputError(
                  describe_segment(d, s) + " from " + format_point(a) + " to " + format_point(b) +
                      (best_area < 0.0 ? " lies outside every region loop" : " lies inside a hole") +
                      "; a constraint must be inside the meshed domain",
                  where);
            }
        }
    }

    /// Every hole seed strictly inside a region loop.
    void check_hole_seeds(const Domain &d, const std::vector<std::size_t> &regions,
                          const std::vector<BoundingBox> &boxes)
    {
      for (std::size_t s = 0; s < d.hole_seeds.size(); ++s)
        {
          const Point p      = d.hole_seeds[s];
          bool        inside = false, on = false;
          for (std::size_t r : regions)
            {
              if (!in_box(boxes[r], p))
                continue;
              const Side side = point_in_loop(d, d.loops[r], p);
              inside          = inside || side == Side::inside;
              on              = on || side == Side::on;
            }
          Location where;
          where.file  = d.source;
          where.where = p;
          if (on)
            throw InputError("hole seed " + std::to_string(s) + " at " + format_point(p) +
                                 " lies on a segment; put it strictly inside the hole",
                             where);
          if (!inside)
            throw HoleOutsideError("hole seed " + std::to_string(s) + " at " + format_point(p) +
                                       " lies outside every region loop",
                                   where);
        }
    }

    /// Holes, free points, interior constraints and hole seeds inside the domain
    /// (FillRule::loops).
    void check_holes(const Domain &d)
    {
      if (d.fill_rule != FillRule::loops)
        return;
      std::vector<std::size_t> regions;
      std::vector<BoundingBox> boxes(d.loops.size());
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        {
          boxes[l] = loop_box(d, d.loops[l]);
          if (d.loops[l].kind == LoopKind::region)
            regions.push_back(l);
        }
      check_hole_loops(d, regions);
      check_free_points_inside(d, regions, boxes);
      check_constraints_inside(d, boxes);
      check_hole_seeds(d, regions, boxes);
    }

    /// A loop through one of its points twice (after splitting repairs, or as given)
    /// is made of pieces that meet there. The mesh covers what the crossing number
    /// (A.2) says is inside; the loop's area counts every piece with the sign of its
    /// orientation. The two agree only when every edge has the inside of the loop on
    /// the side its orientation says (left for a counter-clockwise loop). Segments do
    /// not cross, so that side is the same along each chain of edges between repeated
    /// points: the edges at repeated points are tested, with a point just beside their
    /// midpoint. A figure eight (a loop crossing itself at a vertex: one piece turns
    /// the other way) or a piece wound twice fails; a loop pinched at a vertex passes.
    void check_loop_lobes(const Domain &d)
    {
      std::vector<int> count(d.points.size(), 0);
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        {
          const auto &v = d.loops[l].vertices;
          for (VertexId p : v)
            ++count[p];
          bool repeated = false;
          for (VertexId p : v)
            repeated = repeated || count[p] > 1;
          if (repeated)
            {
              const double area = d.loop_signed_area(l);
              const bool   ccw  = area > 0.0;
              for (std::size_t i = 0; i < v.size(); ++i)
                {
                  const VertexId p = v[i], q = v[(i + 1) % v.size()];
                  if (count[p] < 2 && count[q] < 2)
                    continue;
                  const Point a = d.points[p], b = d.points[q], m = 0.5 * (a + b);
                  const Point left{-(b.y - a.y) * 1e-6, (b.x - a.x) * 1e-6};
                  const bool  in_left  = point_in_loop(d, d.loops[l], m + left) == Side::inside;
                  const bool  in_right = point_in_loop(d, d.loops[l], m - left) == Side::inside;
                  if (in_left == ccw && in_right == !ccw)
                    continue;
                  if (in_left == in_right)
                    continue; // a spike (out and back along the piece): check_shared_pieces
                  const VertexId at    = count[p] > 1 ? p : q;
                  Location       where = point_location(d, at);
                  where.loop           = static_cast<int>(l);
                  throw IntersectionError(
                      "loop " + std::to_string(l) + " passes twice through " + describe_point(d, at) +
                          " and its edge from " + format_point(a) + " to " + format_point(b) +
                          " has the loop's inside on the wrong side: the loop crosses itself there "
                          "(a figure eight) or is wound twice; a loop must be simple: give each part "
                          "as its own loop",
                      where, -1, d.points[at]);
                }
            }
          for (VertexId p : v)
            count[p] = 0;
        }
    }

    /// A seed on a segment marks the parts on both sides, or neither: rejected for
    /// every fill rule (check_holes also covers hole seeds of FillRule::loops). "On"
    /// is within the repairs' tolerance (duplicate_tolerance × bounding-box diagonal,
    /// at least a few ulps of the coordinates), not only exactly: a seed exactly on a
    /// segment the crossing repair has split lies a rounding error off the pieces, on
    /// a side decided by that rounding (and by the rounding of the boundary nodes along
    /// them), so the part it would remove is a coin toss (found by fuzz_mesher: a hole
    /// seed on a constraint split at a rounded crossing, the part on the other side
    /// removed and the seed left under a triangle).
    void check_seeds_on_segments(const Domain &d, const ValidationOptions &options)
    {
      const BoundingBox box = d.bounding_box();
      const double      big =
          std::max({std::abs(box.lo.x), std::abs(box.hi.x), std::abs(box.lo.y), std::abs(box.hi.y)});
      const double tol = std::max(options.duplicate_tolerance * box.diagonal(), 64.0 * detail::epsilon * big);
      auto         near = [&](const Segment &seg, Point p) {
        const Point a = d.points[seg.a], b = d.points[seg.b];
        if (on_segment(a, b, p))
          return true;
        if (seg.curve != invalid_index)
          return false; // the chord of a curve: only exactly on it (the curve is elsewhere)
        const Point  r   = b - a;
        const double len = norm(r);
        if (!(len > 0.0) || !near_line(a, b, p, tol))
          return false;
        const double along = dot(p - a, r) / len; // within the segment's extent, give or take tol
        return along >= -tol && along <= len + tol;
      };
      auto check = [&](Point p, const std::string &name) {
        for (std::size_t s = 0; s < d.segments.size(); ++s)
          if (near(d.segments[s], p))
            {
              Location where = segment_location(d, s);
              where.where    = p;
              std::ostringstream t;
              t << tol;
              throw InputError(name + " at " + format_point(p) + " lies on " + describe_segment(d, s) +
                                   " (within " + t.str() +
                                   ", the tolerance of the repairs), between two parts of the domain; move "
                                   "it into the part it is meant for",
                               where);
            }
      };
      for (std::size_t r = 0; r < d.region_seeds.size(); ++r)
        check(d.region_seeds[r].point, "region seed " + std::to_string(r));
      for (std::size_t h = 0; h < d.hole_seeds.size(); ++h)
        check(d.hole_seeds[h], "hole seed " + std::to_string(h));
    }
  } // namespace

  void check_density_points(const std::vector<DensityPoint> &points, const BoundingBox &domain_box,
                            const std::string &source)
  {
    auto fail = [&](std::size_t i, const std::string &what) {
      Location where;
      where.file  = source;
      where.where = points[i].point;
      throw SizeFieldError(
          "density point " + std::to_string(i) + " at " + format_point(points[i].point) + " " + what, where);
    };
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        if (!is_finite(points[i].point))
          fail(i, "has coordinates that are not finite numbers");
        if (!(std::isfinite(points[i].h) && points[i].h > 0.0))
          fail(i, "has h = " + std::to_string(points[i].h) + "; h must be positive and finite");
        if (!(std::isfinite(points[i].weight) && points[i].weight > -1.0))
          fail(i,
               "has weight " + std::to_string(points[i].weight) + "; eq. (2) needs a finite weight above -1");
      }
    if (points.empty() || domain_box.empty())
      return;
    const double reach   = std::max(domain_box.diagonal(), std::numeric_limits<double>::min());
    std::size_t  nearest = 0;
    double       best    = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        const Point  p  = points[i].point;
        const double dx = std::max({domain_box.lo.x - p.x, 0.0, p.x - domain_box.hi.x});
        const double dy = std::max({domain_box.lo.y - p.y, 0.0, p.y - domain_box.hi.y});
        const double d  = std::hypot(dx, dy);
        if (d < best)
          best = d, nearest = i;
      }
    if (best > reach)
      fail(nearest,
           "is the nearest density point to the domain, and it lies " + std::to_string(best / reach) +
               " bounding-box diagonals outside the domain's box " + format_point(domain_box.lo) + " - " +
               format_point(domain_box.hi) +
               ": every h would be extrapolated from far away (density points in other units or with "
               "another origin?)");
  }

  void validate_domain(Domain &domain, const ValidationOptions &options, std::vector<Repair> &repairs)
  {
    check_finite(domain);
    check_indices(domain);
    // Repairs renumber the segments: each remembers what it came from (a domain
    // validated before keeps its origins, which then name the first input's segments).
    if (options.any_repair() && domain.segment_origins.size() != domain.segments.size())
      {
        domain.segment_origins.resize(domain.segments.size());
        for (SegmentId s = 0; s < domain.segments.size(); ++s)
          domain.segment_origins[s] = {s};
      }
    check_segments(domain, options, repairs);
    check_duplicates(domain, options, repairs);
    if (domain.segments.empty())
      {
        Location where;
        where.file = domain.source;
        throw InputError("no segment of non-zero length is left after merging duplicate points", where);
      }
    check_loops(domain);
    repair_intersections(domain, options, repairs);
    check_crossings(domain);
    check_holes(domain);
    check_seeds_on_segments(domain, options);
    check_shared_pieces(domain);
    check_loop_lobes(domain);
  }
} // namespace afd
