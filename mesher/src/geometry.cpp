#include <afd/errors.h>
#include <afd/geometry.h>

#include <algorithm>
#include <cmath>

namespace afd
{
  BoundingBox Domain::bounding_box() const
  {
    BoundingBox box;
    for (const Point &p : points)
      box.add(p);
    return box;
  }

  double Domain::loop_signed_area(std::size_t l) const
  {
    const auto &v   = loops[l].vertices;
    double      sum = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i)
      {
        const Point a = points[v[i]], b = points[v[(i + 1) % v.size()]];
        sum += cross(a, b);
      }
    return 0.5 * sum;
  }

  namespace
  {
    // Crossing-number test (A.2) against one loop; only used for the area bookkeeping
    // below, on points strictly inside other loops' areas.
    bool point_in_loop(const Domain &d, const Loop &loop, Point p)
    {
      bool        inside = false;
      const auto &v      = loop.vertices;
      for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
        {
          const Point a = d.points[v[i]], b = d.points[v[j]];
          if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
            inside = !inside;
        }
      return inside;
    }
  } // namespace

  double Domain::area_from_loops() const
  {
    // Each loop's area counts with the sign its nesting gives: a loop's parent is the
    // smallest loop containing it; a region loop adds its area minus the areas of its
    // direct children (they re-add what they mesh), a hole loop adds nothing.
    const std::size_t   n = loops.size();
    std::vector<double> area(n);
    for (std::size_t l = 0; l < n; ++l)
      area[l] = std::abs(loop_signed_area(l));
    std::vector<int> parent(n, -1);
    for (std::size_t l = 0; l < n; ++l)
      {
        // A vertex of l that is not a vertex of the candidate parent decides containment.
        for (std::size_t m = 0; m < n; ++m)
          {
            if (m == l || area[m] <= area[l])
              continue;
            const auto &mv = loops[m].vertices;
            bool        decided = false, inside = false;
            for (VertexId v : loops[l].vertices)
              if (std::find(mv.begin(), mv.end(), v) == mv.end())
                {
                  inside  = point_in_loop(*this, loops[m], points[v]);
                  decided = true;
                  break;
                }
            if (!decided)
              {
                // Same vertex set: l is inside m if its centroid is.
                Point c{0, 0};
                for (VertexId v : loops[l].vertices)
                  c = c + points[v];
                c      = (1.0 / loops[l].vertices.size()) * c;
                inside = point_in_loop(*this, loops[m], c);
              }
            if (inside && (parent[l] < 0 || area[m] < area[parent[l]]))
              parent[l] = static_cast<int>(m);
          }
      }
    double total = 0.0;
    for (std::size_t l = 0; l < n; ++l)
      if (loops[l].kind == LoopKind::region)
        {
          total += area[l];
          for (std::size_t c = 0; c < n; ++c)
            if (parent[c] == static_cast<int>(l))
              total -= area[c];
        }
    return total;
  }

  DomainBuilder::DomainBuilder(std::string source)
  {
    domain_.source = std::move(source);
  }

  VertexId DomainBuilder::add_point(Point p, int line)
  {
    if (!is_finite(p))
      {
        Location where;
        where.file = domain_.source;
        where.line = line;
        where.vertex = static_cast<int>(domain_.points.size());
        throw NonFiniteError("coordinates are not finite numbers (NaN or infinity)", where);
      }
    // -0.0 and 0.0 are the same point.
    const auto key = std::make_pair(p.x == 0.0 ? 0.0 : p.x, p.y == 0.0 ? 0.0 : p.y);
    const auto it  = point_index_.find(key);
    if (it != point_index_.end())
      return it->second;
    const VertexId id = static_cast<VertexId>(domain_.points.size());
    domain_.points.push_back(p);
    domain_.point_line.push_back(line);
    point_index_.emplace(key, id);
    return id;
  }

  void DomainBuilder::add_segment(VertexId a, VertexId b, int marker, int index)
  {
    add_segment_from(a, b, marker, -1, index);
  }

  void DomainBuilder::add_segment_from(VertexId a, VertexId b, int marker, int loop, int index)
  {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    const auto it  = segment_index_.find(key);
    if (it != segment_index_.end())
      {
        // A boundary shared by two sub-domains: stored once (§3.2), so it is
        // discretised once and both sides conform. A non-zero marker wins.
        Segment &s = domain_.segments[it->second];
        if (s.marker == 0)
          s.marker = marker;
        return;
      }
    segment_index_.emplace(key, static_cast<Index>(domain_.segments.size()));
    domain_.segments.push_back({a, b, marker});
    domain_.segment_loop.push_back(loop);
    domain_.segment_index.push_back(index);
  }

  int DomainBuilder::add_loop(const std::vector<Point> &points,
                              LoopKind                  kind,
                              int                       region_id,
                              const std::vector<int>   &markers,
                              int                       line)
  {
    const int loop_index = static_cast<int>(domain_.loops.size());
    std::vector<Point> pts = points;
    if (pts.size() >= 2 && pts.front() == pts.back())
      pts.pop_back();
    std::vector<VertexId> ids;
    ids.reserve(pts.size());
    for (const Point &p : pts)
      ids.push_back(add_point(p, line));
    // Consecutive repeats collapse (zero-length segments); they are reported.
    std::vector<VertexId> unique_ids;
    std::vector<int>      unique_markers;
    for (std::size_t i = 0; i < ids.size(); ++i)
      {
        const int m = markers.empty() ? 0 : markers.size() == 1 ? markers[0] : markers[std::min(i, markers.size() - 1)];
        if (!unique_ids.empty() && unique_ids.back() == ids[i])
          {
            repairs_.push_back({"loop " + std::to_string(loop_index) + ": dropped a repeated point (zero-length segment " +
                                std::to_string(i - 1) + ")"});
            continue;
          }
        unique_ids.push_back(ids[i]);
        unique_markers.push_back(m);
      }
    while (unique_ids.size() > 1 && unique_ids.front() == unique_ids.back())
      {
        unique_ids.pop_back();
        unique_markers.pop_back();
      }
    if (unique_ids.size() < 3)
      {
        Location where;
        where.file = domain_.source;
        where.line = line;
        where.loop = loop_index;
        if (!pts.empty())
          where.where = pts.front();
        throw UnclosedLoopError("a loop needs at least 3 distinct points, this one has " +
                                  std::to_string(unique_ids.size()),
                                where);
      }
    Loop loop;
    loop.kind      = kind;
    loop.region_id = region_id;
    loop.vertices  = unique_ids;
    domain_.loops.push_back(loop);
    // §2: outer boundaries anticlockwise, internal ones clockwise. Normalise, and say so.
    const double area = domain_.loop_signed_area(domain_.loops.size() - 1);
    const bool   want_ccw = kind == LoopKind::region;
    if ((area > 0) != want_ccw && area != 0.0)
      {
        std::reverse(domain_.loops.back().vertices.begin(), domain_.loops.back().vertices.end());
        repairs_.push_back({"loop " + std::to_string(loop_index) + ": orientation reversed to " +
                            (want_ccw ? "counter-clockwise (region)" : "clockwise (hole)")});
      }
    // Segments follow the loop as given, so markers stay with the segment they were given for.
    for (std::size_t i = 0; i < unique_ids.size(); ++i)
      add_segment_from(unique_ids[i], unique_ids[(i + 1) % unique_ids.size()], unique_markers[i], loop_index,
                       static_cast<int>(i));
    return loop_index;
  }

  void DomainBuilder::add_polyline(const std::vector<Point> &points, int marker, int line)
  {
    const int index = n_constraints_++;
    VertexId  prev  = invalid_index;
    int       piece = 0;
    for (const Point &p : points)
      {
        const VertexId v = add_point(p, line);
        if (prev != invalid_index && v != prev)
          {
          add_segment_from(prev, v, marker, -1, n_constraint_segments_++);
          ++piece;
        }
        prev = v;
      }
    if (piece == 0)
      {
        Location where;
        where.file    = domain_.source;
        where.line    = line;
        where.segment = index;
        if (!points.empty())
          where.where = points.front();
        throw ParseError("constraint polyline " + std::to_string(index) + " has no segment of non-zero length", where);
      }
  }

  Domain DomainBuilder::build()
  {
    return domain_;
  }
} // namespace afd
