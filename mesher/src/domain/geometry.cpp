// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The domain of §2: points, segments (straight or curved), loops and seeds.
//
// Specificities of this implementation:
// - Curved segments (circular arcs, centripetal Catmull–Rom splines) are
//   parametrised by arc length, so the boundary-node march of eqs. (3)–(4) runs along
//   the true curve; arcs in closed form, splines by Gauss–Legendre quadrature of |C'|
//   on a table of sub-intervals with Newton inversion.
// - The centripetal parametrisation (knot spacing |P_{i+1} − P_i|^{1/2}) is used
//   because it has no cusps or self-intersections within a span (Yuksel, Schaefer
//   and Keyser, "Parameterization and applications of Catmull–Rom curves", 2011);
//   each span is written in cubic Hermite form with the non-uniform tangents.
// - Inside and crossing tests of curved domains run on a polyline refinement whose
//   chords are within a tolerance of the curve (Domain::loop_polygon, refined).
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/domain/geometry.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

namespace afd
{
  BoundingBox Domain::bounding_box() const
  {
    BoundingBox box;
    for (const Point &p : points)
      box.add(p);
    return box;
  }

  namespace
  {
    // Crossing number (A.2) over the loop's corners point(0) .. point(n-1); one
    // implementation for domain loops and for point sequences.
    template <class PointOf> LoopSide crossing_number(std::size_t n, PointOf &&point, Point p)
    {
      bool inside = false;
      for (std::size_t i = 0, j = n - 1; i < n; j = i++)
        {
          const Point a = point(j), b = point(i);
          if (on_segment(a, b, p))
            return LoopSide::on;
          // The edge crosses the horizontal ray to the right of p iff p is left of the
          // upward-oriented edge.
          if ((a.y > p.y) != (b.y > p.y) && (a.y < b.y ? orient2d(a, b, p) : orient2d(b, a, p)) > 0)
            inside = !inside;
        }
      return inside ? LoopSide::inside : LoopSide::outside;
    }
  } // namespace

  LoopSide locate_in_loop(const Domain &d, const Loop &loop, Point p)
  {
    if (loop.vertices.empty())
      return LoopSide::outside;
    return crossing_number(
        loop.vertices.size(), [&](std::size_t i) { return d.points[loop.vertices[i]]; }, p);
  }

  LoopSide locate_in_loop(const std::vector<Point> &polygon, Point p)
  {
    if (polygon.empty())
      return LoopSide::outside;
    return crossing_number(
        polygon.size(), [&](std::size_t i) { return polygon[i]; }, p);
  }

  double Domain::loop_signed_area(std::size_t l) const
  {
    const auto &v   = loops[l].vertices;
    double      sum = 0.0;
    if (v.empty())
      return 0.0;
    // Relative to the first vertex: far from the origin (offsets of 1e8) the products
    // of absolute coordinates would cancel every digit of the area.
    const Point o = points[v[0]];
    for (std::size_t i = 1; i + 1 < v.size(); ++i)
      sum += cross(points[v[i]] - o, points[v[i + 1]] - o);
    return 0.5 * sum;
  }

  namespace
  {
    double nested_area(const Domain &d, const std::vector<double> &area);
  }

  double Domain::area_from_loops() const
  {
    std::vector<double> area(loops.size());
    for (std::size_t l = 0; l < loops.size(); ++l)
      area[l] = std::abs(loop_signed_area(l));
    return nested_area(*this, area);
  }

  namespace
  {
    double nested_area(const Domain &d, const std::vector<double> &area)
    {
      // Each loop's area counts with the sign its nesting gives: a loop's parent is the
      // smallest loop containing it; a region loop adds its area minus the areas of its
      // direct children (they re-add what they mesh), a hole loop adds nothing.
      const auto       &loops  = d.loops;
      const auto       &points = d.points;
      const std::size_t n      = loops.size();
      std::vector<int>  parent(n, -1);
      for (std::size_t l = 0; l < n; ++l)
        {
          // A vertex of l that is not a vertex of the candidate parent decides containment.
          for (std::size_t m = 0; m < n; ++m)
            {
              if (m == l || area[m] <= area[l])
                continue;
              const auto &mv      = loops[m].vertices;
              bool        decided = false, inside = false;
              for (VertexId v : loops[l].vertices)
                if (std::find(mv.begin(), mv.end(), v) == mv.end())
                  {
                    inside  = locate_in_loop(d, loops[m], points[v]) == LoopSide::inside;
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
                  inside = locate_in_loop(d, loops[m], c) == LoopSide::inside;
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

    /// Where a loop or polyline of the input is: its file, line and first point.
    Location first_point_location(const std::string &file, int line, const std::vector<Point> &points)
    {
      Location where;
      where.file = file;
      where.line = line;
      if (!points.empty())
        where.where = points.front();
      return where;
    }
  } // namespace

  DomainBuilder::DomainBuilder(std::string source)
  {
    domain_.source = std::move(source);
  }

  VertexId DomainBuilder::add_point(Point p, int line)
  {
    if (!is_finite(p))
      {
        Location where;
        where.file   = domain_.source;
        where.line   = line;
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

  SegmentId DomainBuilder::add_segment_from(VertexId a, VertexId b, int marker, int loop, int index,
                                            const Curve *curve, int line)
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
        // Both sides must describe the same geometry: compare the curves' midpoints.
        const bool was_curved = s.curve != invalid_index;
        if (was_curved || curve != nullptr)
          {
            bool same = was_curved && curve != nullptr;
            if (same)
              {
                const Curve &c0  = domain_.curves[s.curve];
                const double tol = 1e-9 * std::max(1.0, c0.length());
                same =
                    std::abs(c0.length() - curve->length()) <= tol &&
                    distance(c0.point_at(0.5 * c0.length()), curve->point_at(0.5 * curve->length())) <= tol;
              }
            if (!same)
              {
                Location where;
                where.file    = domain_.source;
                where.line    = line;
                where.loop    = loop;
                where.segment = index;
                where.where   = domain_.points[a];
                throw ParseError("this segment joins the same two points as an earlier one but follows a "
                                 "different path (straight or another curve); give a shared boundary the "
                                 "same curve in both loops, or split it with an extra point",
                                 where);
              }
          }
        return it->second;
      }
    const SegmentId id = static_cast<SegmentId>(domain_.segments.size());
    segment_index_.emplace(key, id);
    Segment seg{a, b, marker};
    if (curve != nullptr)
      {
        seg.curve = static_cast<Index>(domain_.curves.size());
        domain_.curves.push_back(*curve);
      }
    domain_.segments.push_back(seg);
    domain_.segment_loop.push_back(loop);
    domain_.segment_index.push_back(index);
    return id;
  }

  int DomainBuilder::add_loop(const std::vector<Point> &points, LoopKind kind, int region_id,
                              const std::vector<int> &markers, int line)
  {
    const int          loop_index = static_cast<int>(domain_.loops.size());
    std::vector<Point> pts        = points;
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
        const int m = markers.empty()       ? 0
                      : markers.size() == 1 ? markers[0]
                                            : markers[std::min(i, markers.size() - 1)];
        if (!unique_ids.empty() && unique_ids.back() == ids[i])
          {
            repairs_.push_back({"loop " + std::to_string(loop_index) +
                                ": dropped a repeated point (zero-length segment " + std::to_string(i - 1) +
                                ")"});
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
        Location where = first_point_location(domain_.source, line, pts);
        where.loop     = loop_index;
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
    const double area     = domain_.loop_signed_area(domain_.loops.size() - 1);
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
        Location where = first_point_location(domain_.source, line, points);
        where.segment  = index;
        throw ParseError(
            "constraint polyline " + std::to_string(index) + " has no segment of non-zero length", where);
      }
  }

  // ---------------------------------------------------------------------------------
  // Curves

  namespace
  {
    constexpr double two_pi = 6.283185307179586476925286766559;

    // Five-point Gauss–Legendre nodes and weights on [-1, 1].
    constexpr std::array<double, 5> gl_x = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                            0.9061798459386640};
    constexpr std::array<double, 5> gl_w = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                            0.4786286704993665, 0.2369268850561891};

    Location curve_location(Point p)
    {
      Location where;
      where.where = p;
      return where;
    }
  } // namespace

  Curve Curve::arc(Point a, Point b, Point centre, bool ccw)
  {
    Curve c;
    c.kind_         = Kind::arc;
    c.centre_       = centre;
    c.radius_       = distance(a, centre);
    const double rb = distance(b, centre);
    if (!(c.radius_ > 0.0) || !(std::abs(rb - c.radius_) <= 1e-9 * c.radius_))
      throw ParseError("an arc's end points must be at the same distance from its centre (here " +
                           std::to_string(c.radius_) + " and " + std::to_string(rb) + ")",
                       curve_location(b));
    if (a == b)
      throw ParseError("an arc needs two different end points (a full circle is made of several arcs)",
                       curve_location(a));
    c.angle0_        = std::atan2(a.y - centre.y, a.x - centre.x);
    const double th1 = std::atan2(b.y - centre.y, b.x - centre.x);
    double       d   = th1 - c.angle0_;
    if (ccw)
      {
        while (d <= 0.0)
          d += two_pi;
        while (d > two_pi)
          d -= two_pi;
      }
    else
      {
        while (d >= 0.0)
          d -= two_pi;
        while (d < -two_pi)
          d += two_pi;
      }
    c.sweep_  = d;
    c.length_ = c.radius_ * std::abs(d);
    return c;
  }

  Curve Curve::arc_through(Point a, Point via, Point b)
  {
    // Circumcentre of (a, via, b); the arc runs a → b on the side of via.
    const Point  ab = b - a, av = via - a;
    const double d     = 2.0 * cross(av, ab);
    const double scale = std::max({norm(ab), norm(av), 1e-300});
    if (!(std::abs(d) > 1e-14 * scale * scale))
      throw ParseError("an arc through three collinear points is a straight line; write a straight segment",
                       curve_location(via));
    const double av2 = dot(av, av), ab2 = dot(ab, ab);
    const Point  centre = a + Point{(ab.y * av2 - av.y * ab2) / d, (av.x * ab2 - ab.x * av2) / d};
    // via is left of a → b: the arc a → via → b turns clockwise around the centre.
    return arc(a, b, centre, cross(ab, av) < 0.0);
  }

  Curve Curve::catmull_rom(Point a, const std::vector<Point> &inner, Point b)
  {
    Curve c;
    c.kind_ = Kind::catmull_rom;
    c.through_.push_back(a);
    for (const Point &p : inner)
      if (p != c.through_.back())
        c.through_.push_back(p);
    if (b != c.through_.back())
      c.through_.push_back(b);
    if (c.through_.size() < 2 || a == b)
      throw ParseError("a spline needs two different end points", curve_location(a));
    c.build_spline_tables();
    return c;
  }

  void Curve::build_spline_tables()
  {
    const std::size_t  n = through_.size() - 1; // spans
    std::vector<Point> P(n + 3);                // with phantom ends
    for (std::size_t i = 0; i <= n; ++i)
      P[i + 1] = through_[i];
    P[0]     = 2.0 * through_[0] - through_[1];
    P[n + 2] = 2.0 * through_[n] - through_[n - 1];
    // Centripetal knots: Δt = |ΔP|^{1/2}.
    std::vector<double> t(n + 3, 0.0);
    for (std::size_t i = 1; i < n + 3; ++i)
      t[i] = t[i - 1] + std::sqrt(distance(P[i - 1], P[i]));
    tangent_a_.assign(n, Point{});
    tangent_b_.assign(n, Point{});
    for (std::size_t i = 0; i < n; ++i)
      {
        const Point  p0 = P[i], p1 = P[i + 1], p2 = P[i + 2], p3 = P[i + 3];
        const double t0 = t[i], t1 = t[i + 1], t2 = t[i + 2], t3 = t[i + 3];
        // Hermite tangents of the non-uniform Catmull–Rom span, scaled to u ∈ [0, 1].
        const double dt = t2 - t1;
        tangent_a_[i]   = dt * ((1.0 / (t1 - t0)) * (p1 - p0) - (1.0 / (t2 - t0)) * (p2 - p0) +
                              (1.0 / (t2 - t1)) * (p2 - p1));
        tangent_b_[i]   = dt * ((1.0 / (t2 - t1)) * (p2 - p1) - (1.0 / (t3 - t1)) * (p3 - p1) +
                              (1.0 / (t3 - t2)) * (p3 - p2));
      }
    table_s_.assign(n * table_per_span_ + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < table_per_span_; ++k)
        {
          const double u0     = static_cast<double>(k) / table_per_span_,
                       u1     = static_cast<double>(k + 1) / table_per_span_;
          const std::size_t j = i * table_per_span_ + k;
          table_s_[j + 1]     = table_s_[j] + span_length(i, u0, u1);
        }
    length_ = table_s_.back();
  }

  Point Curve::span_point(std::size_t i, double u) const
  {
    const double u2 = u * u, u3 = u2 * u;
    const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
    return h00 * through_[i] + h10 * tangent_a_[i] + h01 * through_[i + 1] + h11 * tangent_b_[i];
  }

  Point Curve::span_derivative(std::size_t i, double u) const
  {
    const double u2  = u * u;
    const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
    return d00 * through_[i] + d10 * tangent_a_[i] + d01 * through_[i + 1] + d11 * tangent_b_[i];
  }

  double Curve::span_length(std::size_t i, double u0, double u1) const
  {
    // Two five-point Gauss–Legendre panels: |C'| of a cubic is smooth, not polynomial.
    double       sum  = 0.0;
    const double half = 0.5 * (u1 - u0);
    for (int panel = 0; panel < 2; ++panel)
      {
        const double a = u0 + panel * half, r = 0.5 * half, m = a + r;
        for (std::size_t q = 0; q < 5; ++q)
          sum += gl_w[q] * r * norm(span_derivative(i, m + r * gl_x[q]));
      }
    return sum;
  }

  void Curve::locate(double s, std::size_t &span, double &u) const
  {
    s                 = std::clamp(s, 0.0, length_);
    const auto  it    = std::upper_bound(table_s_.begin(), table_s_.end(), s);
    std::size_t j     = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - table_s_.begin()) - 1));
    j                 = std::min(j, table_s_.size() - 2);
    span              = j / table_per_span_;
    const double u_lo = static_cast<double>(j % table_per_span_) / table_per_span_;
    const double u_hi = u_lo + 1.0 / table_per_span_;
    const double r    = s - table_s_[j];
    const double ds   = table_s_[j + 1] - table_s_[j];
    u                 = ds > 0.0 ? u_lo + (u_hi - u_lo) * r / ds : u_lo;
    // Newton on S(u) − s = 0, S' = |C'(u)|; the sub-interval brackets the root.
    for (int it_n = 0; it_n < 20; ++it_n)
      {
        const double f  = span_length(span, u_lo, u) - r;
        const double fp = norm(span_derivative(span, u));
        if (!(fp > 0.0))
          break;
        const double step = f / fp;
        u                 = std::clamp(u - step, u_lo, u_hi);
        if (std::abs(step) < 1e-15)
          break;
      }
  }

  Point Curve::point_at(double s) const
  {
    s = std::clamp(s, 0.0, length_);
    if (kind_ == Kind::arc)
      {
        const double th = angle0_ + (sweep_ >= 0 ? 1.0 : -1.0) * s / radius_;
        return centre_ + Point{radius_ * std::cos(th), radius_ * std::sin(th)};
      }
    std::size_t span = 0;
    double      u    = 0.0;
    locate(s, span, u);
    return span_point(span, u);
  }

  Point Curve::tangent_at(double s) const
  {
    s = std::clamp(s, 0.0, length_);
    Point d;
    if (kind_ == Kind::arc)
      {
        const double sg = sweep_ >= 0 ? 1.0 : -1.0, th = angle0_ + sg * s / radius_;
        d = Point{-sg * std::sin(th), sg * std::cos(th)};
      }
    else
      {
        std::size_t span = 0;
        double      u    = 0.0;
        locate(s, span, u);
        d = span_derivative(span, u);
      }
    return (1.0 / norm(d)) * d;
  }

  double Curve::project(Point p) const
  {
    if (kind_ == Kind::arc)
      {
        const double sg  = sweep_ >= 0 ? 1.0 : -1.0;
        double       off = sg * (std::atan2(p.y - centre_.y, p.x - centre_.x) - angle0_);
        while (off < 0.0)
          off += two_pi;
        while (off >= two_pi)
          off -= two_pi;
        if (off <= std::abs(sweep_))
          return std::min(length_, radius_ * off);
        return distance(p, point_at(0.0)) <= distance(p, point_at(length_)) ? 0.0 : length_;
      }
    // Nearest table point, then Newton on g(u) = C'(u)·(C(u) − p) within its span.
    std::size_t       best_j  = 0;
    double            best_d  = std::numeric_limits<double>::infinity();
    const std::size_t n_spans = through_.size() - 1, per = 4 * table_per_span_;
    for (std::size_t i = 0; i < n_spans; ++i)
      for (std::size_t k = 0; k <= per; ++k)
        {
          const double d = squared_distance(p, span_point(i, static_cast<double>(k) / per));
          if (d < best_d)
            {
              best_d = d;
              best_j = i * (per + 1) + k;
            }
        }
    auto newton = [&](std::size_t sp, double u) {
      for (int it = 0; it < 30; ++it)
        {
          const Point c = span_point(sp, u), d1 = span_derivative(sp, u);
          const Point d2 = (12 * u - 6) * through_[sp] + (6 * u - 4) * tangent_a_[sp] +
                           (-12 * u + 6) * through_[sp + 1] + (6 * u - 2) * tangent_b_[sp];
          const double g = dot(d1, c - p), gp = dot(d1, d1) + dot(d2, c - p);
          if (!(gp > 0.0))
            break;
          const double step = g / gp;
          u                 = std::clamp(u - step, 0.0, 1.0);
          if (std::abs(step) < 1e-15)
            break;
        }
      return u;
    };
    std::size_t span = best_j / (per + 1);
    double      u    = newton(span, static_cast<double>(best_j % (per + 1)) / per);
    // Newton stops at its span's end: the nearest point may be just past a joint, in
    // the neighbouring span (the table point at a joint belongs to both).
    const std::size_t other = u <= 0.0 && span > 0             ? span - 1
                              : u >= 1.0 && span + 1 < n_spans ? span + 1
                                                               : span;
    if (other != span)
      {
        const double u2 = newton(other, other < span ? 1.0 : 0.0);
        if (squared_distance(p, span_point(other, u2)) < squared_distance(p, span_point(span, u)))
          {
            span = other;
            u    = u2;
          }
      }
    // Arc length of (span, u): the table up to the sub-interval, then quadrature.
    const std::size_t k = std::min(static_cast<std::size_t>(u * table_per_span_), table_per_span_ - 1);
    const std::size_t j = span * table_per_span_ + k;
    return std::clamp(table_s_[j] + span_length(span, static_cast<double>(k) / table_per_span_, u), 0.0,
                      length_);
  }

  std::vector<Point> Curve::polyline(double tolerance, std::size_t min_pieces) const
  {
    std::size_t n = std::max<std::size_t>(1, min_pieces);
    if (kind_ == Kind::arc)
      {
        // Sagitta r (1 − cos(Δθ/2)) ≤ tolerance.
        const double x   = std::clamp(1.0 - tolerance / radius_, -1.0, 1.0);
        const double dth = 2.0 * std::acos(x);
        if (dth > 0.0)
          n = std::max(n, static_cast<std::size_t>(std::ceil(std::abs(sweep_) / dth)));
        n = std::min<std::size_t>(n, 1u << 20);
      }
    std::vector<Point> pts;
    for (;;)
      {
        pts.clear();
        for (std::size_t k = 0; k <= n; ++k)
          pts.push_back(point_at(length_ * static_cast<double>(k) / n));
        if (kind_ == Kind::arc || n >= (1u << 16))
          break;
        // Spline: the chord's deviation, sampled at its arc-length quarter points.
        double worst = 0.0;
        for (std::size_t k = 0; k < n && worst <= tolerance; ++k)
          for (int q = 1; q <= 3; ++q)
            {
              const Point  m = point_at(length_ * (k + 0.25 * q) / n);
              const Point  a = pts[k], b = pts[k + 1], ab = b - a;
              const double l = norm(ab);
              worst          = std::max(worst, l > 0 ? std::abs(cross(ab, m - a)) / l : distance(m, a));
            }
        if (worst <= tolerance)
          break;
        n *= 2;
      }
    return pts;
  }

  Curve Curve::reversed() const
  {
    if (kind_ == Kind::arc)
      {
        Curve c   = *this;
        c.angle0_ = angle0_ + sweep_;
        c.sweep_  = -sweep_;
        return c;
      }
    std::vector<Point> inner(through_.rbegin() + 1, through_.rend() - 1);
    return catmull_rom(through_.back(), inner, through_.front());
  }

  double Curve::bulge_area() const
  {
    // ½∮(x dy − y dx) along the curve minus the same along the chord.
    double path = 0.0;
    if (kind_ == Kind::arc)
      {
        const double th0 = angle0_, th1 = angle0_ + sweep_, r = radius_;
        path = 0.5 * (r * r * sweep_ + r * (centre_.x * (std::sin(th1) - std::sin(th0)) -
                                            centre_.y * (std::cos(th1) - std::cos(th0))));
      }
    else
      {
        // Degree-5 polynomial integrand per span: five-point Gauss–Legendre is exact.
        for (std::size_t i = 0; i + 1 < through_.size(); ++i)
          for (std::size_t q = 0; q < 5; ++q)
            {
              const double u = 0.5 + 0.5 * gl_x[q];
              const Point  c = span_point(i, u), d = span_derivative(i, u);
              path += 0.5 * 0.5 * gl_w[q] * cross(c, d);
            }
      }
    return path - 0.5 * cross(point_at(0.0), point_at(length_));
  }

  // ---------------------------------------------------------------------------------
  // Curved domains

  std::vector<SegmentId> Domain::segments_from(const std::vector<SegmentId> &given) const
  {
    if (segment_origins.empty())
      {
        std::vector<SegmentId> out;
        for (SegmentId s : given)
          if (s < segments.size())
            out.push_back(s);
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
        return out;
      }
    std::vector<SegmentId> wanted(given);
    std::sort(wanted.begin(), wanted.end());
    std::vector<SegmentId> out;
    for (SegmentId s = 0; s < segment_origins.size(); ++s)
      for (SegmentId o : segment_origins[s])
        if (std::binary_search(wanted.begin(), wanted.end(), o))
          {
            out.push_back(s);
            break;
          }
    return out;
  }

  double Domain::segment_length(SegmentId s) const
  {
    const Segment &sg = segments[s];
    return sg.curve == invalid_index ? distance(points[sg.a], points[sg.b]) : curves[sg.curve].length();
  }

  Point Domain::segment_point(SegmentId s, double s_along) const
  {
    const Segment &sg = segments[s];
    if (sg.curve != invalid_index)
      return curves[sg.curve].point_at(s_along);
    const double L = distance(points[sg.a], points[sg.b]);
    const double t = L > 0 ? std::clamp(s_along / L, 0.0, 1.0) : 0.0;
    return points[sg.a] + t * (points[sg.b] - points[sg.a]);
  }

  namespace
  {
    /// Segment ids by their (sorted) end points.
    std::map<std::pair<VertexId, VertexId>, SegmentId> segment_map(const Domain &d)
    {
      std::map<std::pair<VertexId, VertexId>, SegmentId> m;
      for (SegmentId s = 0; s < d.segments.size(); ++s)
        m.emplace(std::make_pair(std::min(d.segments[s].a, d.segments[s].b),
                                 std::max(d.segments[s].a, d.segments[s].b)),
                  s);
      return m;
    }

    /// The refinement of segment s from point u to point v (inner points only).
    std::vector<Point> inner_refinement(const Domain &d, SegmentId s, VertexId u, double tol)
    {
      const Segment &sg = d.segments[s];
      if (sg.curve == invalid_index)
        return {};
      std::vector<Point> pts = d.curves[sg.curve].polyline(tol);
      pts.erase(pts.begin());
      pts.pop_back();
      if (u != sg.a)
        std::reverse(pts.begin(), pts.end());
      return pts;
    }
  } // namespace

  std::vector<Point> Domain::loop_polygon(std::size_t l, double tolerance) const
  {
    const double       tol = tolerance * std::max(bounding_box().diagonal(), 1e-300);
    const auto         map = segment_map(*this);
    const auto        &v   = loops[l].vertices;
    std::vector<Point> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      {
        const VertexId a = v[i], b = v[(i + 1) % v.size()];
        out.push_back(points[a]);
        const auto it = map.find({std::min(a, b), std::max(a, b)});
        if (it != map.end())
          for (const Point &p : inner_refinement(*this, it->second, a, tol))
            out.push_back(p);
      }
    return out;
  }

  double Domain::curved_area_from_loops() const
  {
    const auto          map = segment_map(*this);
    std::vector<double> area(loops.size());
    for (std::size_t l = 0; l < loops.size(); ++l)
      {
        double      a = loop_signed_area(l);
        const auto &v = loops[l].vertices;
        for (std::size_t i = 0; i < v.size(); ++i)
          {
            const VertexId p = v[i], q = v[(i + 1) % v.size()];
            const auto     it = map.find({std::min(p, q), std::max(p, q)});
            if (it == map.end() || segments[it->second].curve == invalid_index)
              continue;
            const double bulge = curves[segments[it->second].curve].bulge_area();
            a += segments[it->second].a == p ? bulge : -bulge;
          }
        area[l] = std::abs(a);
      }
    return nested_area(*this, area);
  }

  Domain Domain::refined(double tolerance) const
  {
    const double tol = tolerance * std::max(bounding_box().diagonal(), 1e-300);
    Domain       out = *this;
    out.curves.clear();
    out.segments.clear();
    out.segment_loop.clear();
    out.segment_index.clear();
    // Per curved segment, the ids of its refinement points (a → b).
    std::vector<std::vector<VertexId>> inner(segments.size());
    for (SegmentId s = 0; s < segments.size(); ++s)
      {
        const Segment &sg    = segments[s];
        VertexId       prev  = sg.a;
        const int      loop  = s < segment_loop.size() ? segment_loop[s] : -1;
        const int      index = s < segment_index.size() ? segment_index[s] : static_cast<int>(s);
        for (const Point &p : inner_refinement(*this, s, sg.a, tol))
          {
            const VertexId id = static_cast<VertexId>(out.points.size());
            out.points.push_back(p);
            out.point_line.push_back(-1);
            inner[s].push_back(id);
            out.segments.push_back({prev, id, sg.marker});
            out.segment_loop.push_back(loop);
            out.segment_index.push_back(index);
            prev = id;
          }
        out.segments.push_back({prev, sg.b, sg.marker});
        out.segment_loop.push_back(loop);
        out.segment_index.push_back(index);
      }
    const auto map = segment_map(*this);
    for (Loop &loop : out.loops)
      {
        std::vector<VertexId> v;
        for (std::size_t i = 0; i < loop.vertices.size(); ++i)
          {
            const VertexId a = loop.vertices[i], b = loop.vertices[(i + 1) % loop.vertices.size()];
            v.push_back(a);
            const auto it = map.find({std::min(a, b), std::max(a, b)});
            if (it == map.end())
              continue;
            const auto &in = inner[it->second];
            if (segments[it->second].a == a)
              v.insert(v.end(), in.begin(), in.end());
            else
              v.insert(v.end(), in.rbegin(), in.rend());
          }
        loop.vertices = std::move(v);
      }
    return out;
  }

  int DomainBuilder::add_curved_loop(const std::vector<CurvedPiece> &pieces, LoopKind kind, int region_id,
                                     int line)
  {
    const int             loop_index = static_cast<int>(domain_.loops.size());
    std::vector<VertexId> ids;
    for (const CurvedPiece &p : pieces)
      ids.push_back(add_point(p.start, line));
    const std::size_t n = ids.size();
    Location          where;
    where.file = domain_.source;
    where.line = line;
    where.loop = loop_index;
    for (std::size_t i = 0; i < n; ++i)
      if (ids[i] == ids[(i + 1) % n])
        {
          where.segment = static_cast<int>(i);
          where.where   = pieces[i].start;
          throw UnclosedLoopError(
              "a curved loop may not repeat a point (zero-length segment " + std::to_string(i) + ")", where);
        }
    std::vector<VertexId> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (n < 3 || std::unique(sorted.begin(), sorted.end()) - sorted.begin() < 3)
      throw UnclosedLoopError("a loop needs at least 3 distinct points (a circle: at least 3 arcs)", where);
    // Signed area with the curves' bulges decides the orientation (§2).
    double area = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      {
        area += 0.5 * cross(domain_.points[ids[i]], domain_.points[ids[(i + 1) % n]]);
        if (!pieces[i].curve.empty())
          area += pieces[i].curve.front().bulge_area();
      }
    Loop loop;
    loop.kind           = kind;
    loop.region_id      = region_id;
    loop.vertices       = ids;
    const bool want_ccw = kind == LoopKind::region;
    if ((area > 0) != want_ccw && area != 0.0)
      {
        std::reverse(loop.vertices.begin(), loop.vertices.end());
        repairs_.push_back({"loop " + std::to_string(loop_index) + ": orientation reversed to " +
                            (want_ccw ? "counter-clockwise (region)" : "clockwise (hole)")});
      }
    domain_.loops.push_back(loop);
    for (std::size_t i = 0; i < n; ++i)
      add_segment_from(ids[i], ids[(i + 1) % n], pieces[i].marker, loop_index, static_cast<int>(i),
                       pieces[i].curve.empty() ? nullptr : &pieces[i].curve.front(), line);
    return loop_index;
  }

  std::vector<SegmentId> DomainBuilder::add_curved_polyline(const std::vector<CurvedPiece> &pieces,
                                                            bool closed, int line)
  {
    std::vector<SegmentId> out;
    const std::size_t      n = pieces.size();
    for (std::size_t i = 0; i + (closed ? 0 : 1) < n; ++i)
      {
        const VertexId a = add_point(pieces[i].start, line), b = add_point(pieces[(i + 1) % n].start, line);
        if (a == b)
          continue;
        out.push_back(add_segment_from(a, b, pieces[i].marker, -1, n_constraint_segments_++,
                                       pieces[i].curve.empty() ? nullptr : &pieces[i].curve.front(), line));
      }
    ++n_constraints_;
    return out;
  }

  Domain DomainBuilder::build()
  {
    return domain_;
  }
} // namespace afd
