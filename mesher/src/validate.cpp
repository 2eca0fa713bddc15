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
#include <afd/errors.h>
#include <afd/predicates.h>
#include <afd/validate.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace afd
{
  namespace
  {
    std::string format_point(Point p)
    {
      std::ostringstream out;
      out.precision(17);
      out << '(' << p.x << ", " << p.y << ')';
      return out.str();
    }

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
          throw NonFiniteError("point " + std::to_string(v) + " has coordinates that are not finite numbers (NaN or infinity)",
                               point_location(d, v));
      for (std::size_t h = 0; h < d.hole_seeds.size(); ++h)
        if (!is_finite(d.hole_seeds[h]))
          {
            Location where;
            where.file = d.source;
            throw NonFiniteError("hole seed " + std::to_string(h) + " has coordinates that are not finite numbers", where);
          }
      for (std::size_t r = 0; r < d.region_seeds.size(); ++r)
        if (!is_finite(d.region_seeds[r].point))
          {
            Location where;
            where.file = d.source;
            throw NonFiniteError("region seed " + std::to_string(r) + " has coordinates that are not finite numbers", where);
          }
    }

    void check_indices(const Domain &d)
    {
      if (d.points.size() < 3)
        {
          Location where;
          where.file = d.source;
          throw InputError("the domain has " + std::to_string(d.points.size()) + " points; at least 3 are needed", where);
        }
      if (d.segments.empty())
        {
          Location where;
          where.file = d.source;
          throw InputError("the domain has no segments: give at least one closed loop of segments that bounds it", where);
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
          ++out;
        }
      d.segments.resize(out);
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
            if (!options.merge_duplicates)
              {
                Location where = segment_location(d, s);
                where.where    = d.points[d.segments[s].a];
                throw InputError(describe_segment(d, s) + " has zero length (both ends are point " +
                                   std::to_string(d.segments[s].a) + "); remove it or ask for duplicate merging",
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
          keys.push_back({{std::min(d.segments[s].a, d.segments[s].b), std::max(d.segments[s].a, d.segments[s].b)}, s});
      std::sort(keys.begin(), keys.end());
      for (std::size_t i = 1; i < keys.size(); ++i)
        if (keys[i].first == keys[i - 1].first)
          {
            const std::size_t first = keys[i - 1].second, s = keys[i].second;
            if (!options.merge_duplicates)
              {
                Location where = segment_location(d, s);
                where.where    = d.points[d.segments[s].a];
                throw IntersectionError(describe_segment(d, s) + " repeats " + describe_segment(d, first) +
                                          " (same two points); remove one or ask for duplicate merging",
                                        where, index_of(d, first), d.points[d.segments[s].a]);
              }
            repairs.push_back({"dropped " + describe_segment(d, s) + ", a repeat of " + describe_segment(d, first)});
            if (d.segments[first].marker == 0)
              d.segments[first].marker = d.segments[s].marker;
            drop[s] = any = true;
          }
      if (any)
        erase_segments(d, drop);
    }

    /// Points closer than tolerance × bounding-box diagonal: error or merge.
    void check_duplicates(Domain &d, const ValidationOptions &options, std::vector<Repair> &repairs)
    {
      const std::size_t n    = d.points.size();
      const BoundingBox box  = d.bounding_box();
      const double      eps  = std::max(0.0, options.tolerance) * box.diagonal();
      const double      eps2 = eps * eps;
      // Cells of size eps: near pairs are in the same or adjacent cells. With eps = 0
      // only exact repeats count and one cell per coordinate pair does.
      const double inv = eps > 0.0 ? 1.0 / eps : 0.0;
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
      bool any = false;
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
                    {
                      if (d.points[a] == d.points[b])
                        throw DuplicatePointError(describe_point(d, b) + " repeats " + describe_point(d, a) +
                                                    "; remove one or ask for duplicate merging",
                                                  point_location(d, b));
                      std::ostringstream tol;
                      tol.precision(3);
                      tol << eps;
                      throw DuplicatePointError(describe_point(d, b) + " is closer than the tolerance (" +
                                                  tol.str() + ") to " + describe_point(d, a) +
                                                  "; move or remove one, or ask for duplicate merging",
                                                point_location(d, b));
                    }
                  const VertexId ra = find_root(parent, a), rb = find_root(parent, b);
                  if (ra != rb)
                    parent[std::max(ra, rb)] = std::min(ra, rb); // the lowest id survives
                  any = true;
                }
            }
        }
      if (!any)
        return;

      // Merge: compact the points, remap segments and loops, then drop what collapsed.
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
              throw UnclosedLoopError("after merging near-duplicate points, loop " + std::to_string(l) + " has only " +
                                        std::to_string(kept.size()) + " distinct points",
                                      where);
            }
          d.loops[l].vertices = std::move(kept);
        }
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

    [[noreturn]] void throw_intersection(const Domain &d, std::size_t s, std::size_t t, SegmentIntersection kind)
    {
      const Segment &u = d.segments[s], &w = d.segments[t];
      const Point    a = d.points[u.a], b = d.points[u.b], c = d.points[w.a], e = d.points[w.b];
      Location       where = segment_location(d, s);
      if (kind == SegmentIntersection::proper)
        {
          const Point x = crossing_point(a, b, c, e);
          where.where   = x;
          throw IntersectionError(describe_segment(d, s) + " crosses " + describe_segment(d, t) + " at about " +
                                    format_point(x) + "; segments may only meet at shared end points",
                                  where, index_of(d, t), x);
        }
      if (kind == SegmentIntersection::overlap)
        {
          // A point of the common part: an end of one lying on the other.
          Point x = on_segment(a, b, c) ? c : on_segment(a, b, e) ? e : on_segment(c, e, a) ? a : b;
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

    /// Grid of cells covering the segments' bounding box.
    struct SegmentGrid
    {
      Point  lo;
      double cell = 1.0;
      /// Margin covering the rounding of cell borders and of the x-range (a few ulps
      /// of the coordinates, and a sliver of a cell).
      double sliver = 0.0;
      long   nx = 1, ny = 1;
      // CSR: cell c holds items[start[c] .. start[c+1]).
      std::vector<Index> start, items;

      long cx(double x) const { return std::clamp(static_cast<long>(std::floor((x - lo.x) / cell)), 0L, nx - 1); }
      long cy(double y) const { return std::clamp(static_cast<long>(std::floor((y - lo.y) / cell)), 0L, ny - 1); }

      /// Calls f(cell) for every cell the segment pq may pass through: per row of
      /// cells, the x-range of the segment within that row, widened by a sliver so
      /// rounding cannot miss one.
      template <class F>
      void for_cells(Point p, Point q, F &&f) const
      {
        const long r0 = cy(std::min(p.y, q.y) - sliver), r1 = cy(std::max(p.y, q.y) + sliver);
        for (long r = r0; r <= r1; ++r)
          {
            double xa = std::min(p.x, q.x), xb = std::max(p.x, q.x);
            if (r0 != r1 && p.y != q.y) // a horizontal segment spans its x-range in every row
              {
                const double y0 = lo.y + r * cell - sliver, y1 = lo.y + (r + 1) * cell + sliver;
                const double ya = std::max(y0, std::min(p.y, q.y)), yb = std::min(y1, std::max(p.y, q.y));
                const double t0 = (ya - p.y) / (q.y - p.y), t1 = (yb - p.y) / (q.y - p.y);
                const double x0 = p.x + t0 * (q.x - p.x), x1 = p.x + t1 * (q.x - p.x);
                xa = std::max(xa, std::min(x0, x1));
                xb = std::min(xb, std::max(x0, x1));
              }
            const long c0 = cx(xa - sliver), c1 = cx(xb + sliver);
            for (long c = c0; c <= c1; ++c)
              f(static_cast<Index>(r * nx + c));
          }
      }
    };

    SegmentGrid build_grid(const Domain &d)
    {
      SegmentGrid       grid;
      const BoundingBox box = d.bounding_box();
      const std::size_t m   = d.segments.size();
      double            total = 0.0;
      for (const Segment &s : d.segments)
        total += distance(d.points[s.a], d.points[s.b]);
      grid.lo   = box.lo;
      grid.cell = std::max(total / m, 1e-300);
      // At most about 8 cells per segment: a few very short segments must not make
      // the grid explode.
      const double max_cells = 8.0 * m + 16.0;
      while ((box.width() / grid.cell + 1.0) * (box.height() / grid.cell + 1.0) > max_cells)
        grid.cell *= 2.0;
      grid.sliver = 1e-9 * grid.cell + 1e-14 * (std::abs(box.lo.x) + std::abs(box.lo.y) + box.width() + box.height());
      grid.nx = static_cast<long>(box.width() / grid.cell) + 1;
      grid.ny = static_cast<long>(box.height() / grid.cell) + 1;
      const std::size_t n_cells = static_cast<std::size_t>(grid.nx * grid.ny);
      grid.start.assign(n_cells + 1, 0);
      for (const Segment &s : d.segments)
        grid.for_cells(d.points[s.a], d.points[s.b], [&](Index c) { ++grid.start[c + 1]; });
      for (std::size_t c = 0; c < n_cells; ++c)
        grid.start[c + 1] += grid.start[c];
      grid.items.resize(grid.start.back());
      std::vector<Index> fill(grid.start.begin(), grid.start.end() - 1);
      for (Index s = 0; s < m; ++s)
        grid.for_cells(d.points[d.segments[s].a], d.points[d.segments[s].b], [&](Index c) { grid.items[fill[c]++] = s; });
      return grid;
    }

    void check_crossings(const Domain &d)
    {
      const SegmentGrid  grid = build_grid(d);
      const std::size_t  m    = d.segments.size();
      // tested[t] == s once pair (s, t) was tested, so a pair sharing several cells is
      // tested once.
      std::vector<Index> tested(m, invalid_index);
      for (Index s = 0; s < m; ++s)
        {
          const Segment &u = d.segments[s];
          const Point    a = d.points[u.a], b = d.points[u.b];
          grid.for_cells(a, b, [&](Index c) {
            for (Index i = grid.start[c]; i < grid.start[c + 1]; ++i)
              {
                const Index t = grid.items[i];
                if (t <= s || tested[t] == s)
                  continue;
                tested[t]      = s;
                const Segment &w = d.segments[t];
                const SegmentIntersection kind =
                  intersect_segments(a, b, d.points[w.a], d.points[w.b]);
                if (kind == SegmentIntersection::none)
                  continue;
                const bool shared = u.a == w.a || u.a == w.b || u.b == w.a || u.b == w.b;
                if (kind == SegmentIntersection::touch && shared)
                  continue; // meeting at a common end point is how segments connect
                throw_intersection(d, s, t, kind);
              }
          });
        }

      // Isolated points (ends of no segment) on a segment: the same T-junction.
      std::vector<bool> is_end(d.points.size(), false);
      for (const Segment &s : d.segments)
        is_end[s.a] = is_end[s.b] = true;
      std::vector<Index> seen(m, invalid_index);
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
                  {
                    Location where = segment_location(d, t);
                    where.where    = p;
                    throw IntersectionError(describe_point(d, v) + " lies on the interior of " +
                                              describe_segment(d, t) + "; split the segment at that point",
                                            where, -1, p);
                  }
              }
          });
        }
    }

    // ----- holes ---------------------------------------------------------------------

    enum class Side
    {
      outside,
      inside,
      on
    };

    /// Crossing number (A.2) with the exact orient2d deciding on which side of each
    /// edge the point is, so points on the loop are reported as `on`.
    Side point_in_loop(const Domain &d, const Loop &loop, Point p)
    {
      bool        inside = false;
      const auto &v      = loop.vertices;
      for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
        {
          const Point a = d.points[v[j]], b = d.points[v[i]];
          if (on_segment(a, b, p))
            return Side::on;
          // Half-open rule on y: a vertex on the ray counts once.
          if ((a.y > p.y) != (b.y > p.y))
            {
              // The edge crosses the horizontal line through p right of p iff p is
              // left of the upward-oriented edge.
              const int o = a.y < b.y ? orient2d(a, b, p) : orient2d(b, a, p);
              if (o > 0)
                inside = !inside;
            }
        }
      return inside ? Side::inside : Side::outside;
    }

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
                  const Point a = d.points[hole.vertices[i]], b = d.points[hole.vertices[(i + 1) % hole.vertices.size()]];
                  side = point_in_loop(d, region, 0.5 * (a + b));
                }
              if (side == Side::inside)
                {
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
            throw InputError("hole loop " + std::to_string(h) + " runs along region loop " + std::to_string(region_of) +
                               " all the way round: the hole leaves nothing to mesh there",
                             where);
          throw HoleOutsideError("hole loop " + std::to_string(h) +
                                   " lies outside every region loop; a hole must be inside the domain",
                                 where);
        }
      // Free points (ends of no segment) outside every region loop would be mesh
      // vertices outside the domain.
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
            throw InputError(describe_point(d, v) + " is on no segment and outside every region loop; remove it",
                             point_location(d, v));
        }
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
  } // namespace

  void validate_domain(Domain &domain, const ValidationOptions &options, std::vector<Repair> &repairs)
  {
    check_finite(domain);
    check_indices(domain);
    check_segments(domain, options, repairs);
    check_duplicates(domain, options, repairs);
    if (domain.segments.empty())
      {
        Location where;
        where.file = domain.source;
        throw InputError("no segment of non-zero length is left after merging duplicate points", where);
      }
    check_loops(domain);
    check_crossings(domain);
    check_holes(domain);
  }
} // namespace afd
