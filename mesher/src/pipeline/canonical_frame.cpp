// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file canonical_frame.cpp
/// Stage 1 of the pipeline, after validation: the canonical copy of the domain
/// (CoordinateFrame, CanonicalDomain in canonical_frame.h) and the map of a mesh back.
///
/// Specificities of this implementation: the canonical domain is the input translated,
/// scaled by a power of two and turned by a quarter turn, all exactly, and renumbered
/// in an order that does not depend on the input's. The mesh is made there and mapped
/// back, input points restored bit for bit. Every stage may then prefer an axis or
/// depend on the order of its input (bucket grids, the Hilbert order of insertion, the
/// order fronts are processed, tie-breaks): the mesh of a translated, scaled,
/// quarter-turned or renumbered input is still the map of the mesh.

#include <afd/core/errors.h>
#include <afd/pipeline/canonical_frame.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <utility>

namespace afd
{
  namespace
  {
    /// p turned k quarter turns counter-clockwise.
    Point quarter_turn(Point p, int k)
    {
      for (int i = 0; i < (k & 3); ++i)
        p = {-p.y, p.x}; // exact
      return p;
    }

    // -0.0 and 0.0 compare equal but not in every function (atan2): one of them only.
    double without_negative_zero(double x)
    {
      return x == 0.0 ? 0.0 : x;
    }

    /// a − b is exact: the error term of Knuth's TwoSum of a and −b is zero.
    bool exact_difference(double a, double b)
    {
      const double c = -b, s = a + c, bb = s - a, err = (a - (s - bb)) + (c - bb);
      return std::isfinite(s) && err == 0.0;
    }

    /// Lexicographic order of points, x first.
    bool point_less(Point p, Point q)
    {
      return p.x != q.x ? p.x < q.x : p.y < q.y;
    }
  } // namespace

  Point CoordinateFrame::to_canonical(Point p) const
  {
    const Point q = quarter_turn(
        {std::ldexp(p.x - origin.x, -exponent), std::ldexp(p.y - origin.y, -exponent)}, quarter_turns);
    return {without_negative_zero(q.x), without_negative_zero(q.y)};
  }

  Point CoordinateFrame::to_input(Point q) const
  {
    const Point d = quarter_turn(q, 4 - quarter_turns);
    return {std::ldexp(d.x, exponent) + origin.x, std::ldexp(d.y, exponent) + origin.y};
  }

  CanonicalDomain::CanonicalDomain(Domain input)
      : input_(std::move(input))
  {
    choose_scale_and_origin();
    choose_quarter_turn();
    const std::vector<Point> image = map_points();
    map_segments(image);
    map_loops();
    map_seeds();
  }

  void CanonicalDomain::choose_scale_and_origin()
  {
    const Domain &d = input_;
    frame_          = CoordinateFrame{};

    // Scale: the exponent of the larger side, exact (a power of two).
    const BoundingBox box    = d.bounding_box();
    const double      extent = std::max(box.width(), box.height());
    if (extent > 0.0 && std::isfinite(extent))
      frame_.exponent = std::ilogb(extent);

    // Origin: the box centre on each axis where subtracting it is exact for every point
    // that defines the geometry, so the canonical domain is exactly the input moved.
    std::vector<Point> defining = d.points;
    for (const Curve &c : d.curves)
      {
        if (c.kind() == Curve::Kind::arc)
          defining.push_back(c.centre());
        else
          defining.insert(defining.end(), c.through().begin(), c.through().end());
      }
    const Point centre  = box.center();
    bool        exact_x = std::isfinite(centre.x), exact_y = std::isfinite(centre.y);
    for (const Point &p : defining)
      {
        exact_x = exact_x && exact_difference(p.x, centre.x);
        exact_y = exact_y && exact_difference(p.y, centre.y);
      }
    frame_.origin = {exact_x ? without_negative_zero(centre.x) : 0.0,
                     exact_y ? without_negative_zero(centre.y) : 0.0};
  }

  void CanonicalDomain::choose_quarter_turn()
  {
    const Domain &d = input_;
    // Quarter turn: the one whose image comes last in a fixed order (points sorted by
    // y, then x, compared lexicographically; then the segments), so every quarter turn
    // of the input picks the same image. Comparing the lowest points first keeps a
    // landscape input landscape, and most inputs drawn the usual way as they are.
    auto              yx_less       = [](Point p, Point q) { return p.y != q.y ? p.y < q.y : p.x < q.x; };
    const std::size_t n             = d.points.size();
    auto              sorted_points = [&](int k) {
      CoordinateFrame f = frame_;
      f.quarter_turns   = k;
      std::vector<Point> out(n);
      for (std::size_t i = 0; i < n; ++i)
        out[i] = f.to_canonical(d.points[i]);
      std::sort(out.begin(), out.end(), yx_less);
      return out;
    };
    using SegmentKey     = std::tuple<double, double, double, double, int>;
    auto sorted_segments = [&](int k) {
      CoordinateFrame f = frame_;
      f.quarter_turns   = k;
      std::vector<SegmentKey> out;
      for (const Segment &sg : d.segments)
        {
          Point a = f.to_canonical(d.points[sg.a]), b = f.to_canonical(d.points[sg.b]);
          if (yx_less(b, a))
            std::swap(a, b);
          out.emplace_back(a.y, a.x, b.y, b.x, sg.marker);
        }
      std::sort(out.begin(), out.end());
      return out;
    };
    std::vector<Point> best = sorted_points(0);
    for (int k = 1; k < 4; ++k)
      {
        const std::vector<Point> image = sorted_points(k);
        const bool               later =
            std::lexicographical_compare(best.begin(), best.end(), image.begin(), image.end(), yx_less);
        const bool tie = !later && !std::lexicographical_compare(image.begin(), image.end(), best.begin(),
                                                                 best.end(), yx_less);
        if (later || (tie && sorted_segments(frame_.quarter_turns) < sorted_segments(k)))
          {
            best                 = image;
            frame_.quarter_turns = k;
          }
      }
  }

  std::vector<Point> CanonicalDomain::map_points()
  {
    const Domain     &d = input_;
    const std::size_t n = d.points.size();
    // Points in lexicographic order of their canonical coordinates.
    Domain &c   = canonical_;
    c           = Domain{};
    c.source    = d.source;
    c.fill_rule = d.fill_rule;
    std::vector<Point> image(n);
    for (std::size_t i = 0; i < n; ++i)
      image[i] = frame_.to_canonical(d.points[i]);
    std::vector<VertexId> order(n);
    std::iota(order.begin(), order.end(), VertexId(0));
    std::sort(order.begin(), order.end(), [&](VertexId u, VertexId v) {
      return point_less(image[u], image[v]) || (!point_less(image[v], image[u]) && u < v);
    });
    canonical_of_point_.assign(n, invalid_index);
    for (std::size_t i = 0; i < n; ++i)
      {
        canonical_of_point_[order[i]] = static_cast<VertexId>(i);
        c.points.push_back(image[order[i]]);
        if (order[i] < d.point_line.size())
          c.point_line.push_back(d.point_line[order[i]]);
      }
    return image;
  }

  void CanonicalDomain::map_segments(const std::vector<Point> &image)
  {
    const Domain &d = input_;
    Domain       &c = canonical_;
    // Segments from the lower to the higher id, sorted; curves follow their segment.
    const std::size_t      m = d.segments.size();
    std::vector<SegmentId> seg_order(m);
    std::iota(seg_order.begin(), seg_order.end(), SegmentId(0));
    auto ends = [&](SegmentId s) {
      const VertexId a = canonical_of_point_[d.segments[s].a], b = canonical_of_point_[d.segments[s].b];
      return std::pair{std::min(a, b), std::max(a, b)};
    };
    std::sort(seg_order.begin(), seg_order.end(),
              [&](SegmentId s, SegmentId t) { return ends(s) < ends(t) || (ends(s) == ends(t) && s < t); });
    input_segment_ = seg_order;
    segment_reversed_.assign(m, false);
    input_curve_.clear();
    for (std::size_t i = 0; i < m; ++i)
      {
        const Segment &in    = d.segments[seg_order[i]];
        Segment        out   = in;
        out.a                = canonical_of_point_[in.a];
        out.b                = canonical_of_point_[in.b];
        segment_reversed_[i] = out.a > out.b;
        if (segment_reversed_[i])
          std::swap(out.a, out.b);
        if (in.curve != invalid_index)
          {
            // The curve from the input segment's a to its b, rebuilt from its mapped
            // parameters, then turned round with the segment if need be.
            const Curve &curve = d.curves[in.curve];
            const Point  a = image[in.a], b = image[in.b];
            Curve        mapped = curve;
            if (curve.kind() == Curve::Kind::arc)
              mapped = Curve::arc(a, b, frame_.to_canonical(curve.centre()), curve.sweep() > 0.0);
            else
              {
                std::vector<Point> inner;
                for (std::size_t k = 1; k + 1 < curve.through().size(); ++k)
                  inner.push_back(frame_.to_canonical(curve.through()[k]));
                mapped = Curve::catmull_rom(a, inner, b);
              }
            out.curve = static_cast<Index>(c.curves.size());
            c.curves.push_back(segment_reversed_[i] ? mapped.reversed() : mapped);
            input_curve_.push_back(in.curve);
          }
        c.segments.push_back(out);
        if (seg_order[i] < d.segment_loop.size())
          c.segment_loop.push_back(d.segment_loop[seg_order[i]]);
        if (seg_order[i] < d.segment_index.size())
          c.segment_index.push_back(d.segment_index[seg_order[i]]);
      }

    tag_marker_.resize(m);
    for (std::size_t i = 0; i < m; ++i)
      tag_marker_[i] = c.segments[i].marker;
  }

  void CanonicalDomain::map_loops()
  {
    const Domain &d = input_;
    Domain       &c = canonical_;
    // Loops start at their lowest id (direction kept) and are sorted.
    for (const Loop &loop : d.loops)
      {
        Loop out = loop;
        for (VertexId &v : out.vertices)
          v = canonical_of_point_[v];
        if (!out.vertices.empty())
          std::rotate(out.vertices.begin(), std::min_element(out.vertices.begin(), out.vertices.end()),
                      out.vertices.end());
        c.loops.push_back(std::move(out));
      }
    std::sort(c.loops.begin(), c.loops.end(), [](const Loop &p, const Loop &q) {
      return std::tie(p.vertices, p.kind, p.region_id) < std::tie(q.vertices, q.kind, q.region_id);
    });
  }

  void CanonicalDomain::map_seeds()
  {
    const Domain &d = input_;
    Domain       &c = canonical_;
    // Seeds by their canonical coordinates.
    for (const Point &p : d.hole_seeds)
      c.hole_seeds.push_back(frame_.to_canonical(p));
    std::sort(c.hole_seeds.begin(), c.hole_seeds.end(), point_less);
    input_region_seed_.resize(d.region_seeds.size());
    std::iota(input_region_seed_.begin(), input_region_seed_.end(), Index(0));
    std::vector<RegionSeed> seeds;
    for (const RegionSeed &r : d.region_seeds)
      seeds.push_back({frame_.to_canonical(r.point), r.region_id});
    std::sort(input_region_seed_.begin(), input_region_seed_.end(), [&](Index i, Index j) {
      const RegionSeed &p = seeds[i], &q = seeds[j];
      if (point_less(p.point, q.point) || point_less(q.point, p.point))
        return point_less(p.point, q.point);
      return std::tie(p.region_id, i) < std::tie(q.region_id, j);
    });
    for (Index i : input_region_seed_)
      c.region_seeds.push_back(seeds[i]);
  }

  void CanonicalDomain::map_to_input(Mesh &mesh) const
  {
    for (Point &p : mesh.points)
      p = frame_.to_input(p);
    // Input points exactly as given (the translation back may round).
    std::vector<VertexId> input_vertex(input_.points.size(), invalid_index);
    for (std::size_t i = 0; i < input_.points.size(); ++i)
      {
        const VertexId c = canonical_of_point_[i];
        if (c < mesh.input_vertex.size() && mesh.input_vertex[c] != invalid_index)
          {
            input_vertex[i]                   = mesh.input_vertex[c];
            mesh.points[mesh.input_vertex[c]] = input_.points[i];
          }
      }
    mesh.input_vertex = std::move(input_vertex);
    for (BoundaryEdge &e : mesh.boundary_edges)
      if (e.segment < input_segment_.size())
        {
          if (segment_reversed_[e.segment])
            std::swap(e.a, e.b);
          e.segment = input_segment_[e.segment];
        }
    for (Index &curve : mesh.vertex_curve)
      if (curve < input_curve_.size())
        curve = input_curve_[curve];
    snap_to_input_segments(mesh);
  }

  void CanonicalDomain::snap_to_input_segments(Mesh &mesh) const
  {
    // Nodes inside straight segments back onto their segment in the input frame. They
    // were on it in the canonical one, to the rounding of canonical coordinates; where
    // the canonical origin (the box centre) is far from a segment, that rounding
    // (about eps times the distance) can exceed what the segment's own coordinates
    // resolve, and a node on a short segment near the input origin would sit off it by
    // more than round-off of its coordinates (seen after boundary nodes slid along a
    // segment while the mesh was smoothed).
    for (const BoundaryEdge &e : mesh.boundary_edges)
      {
        if (e.segment >= input_.segments.size() || input_.segments[e.segment].curve != invalid_index)
          continue;
        for (const VertexId v : {e.a, e.b})
          if (!(v < mesh.vertex_flags.size() && (mesh.vertex_flags[v] & vertex_input)))
            snap_onto(mesh.points[v], e.segment);
      }
  }

  void CanonicalDomain::snap_onto(Point &p, SegmentId s) const
  {
    const Point  a = input_.points[input_.segments[s].a], b = input_.points[input_.segments[s].b];
    const Point  d  = b - a;
    const double dd = dot(d, d);
    if (!(dd > 0.0))
      return;
    const double t = std::clamp(dot(p - a, d) / dd, 0.0, 1.0);
    p              = a + t * d;
  }

  void CanonicalDomain::map_share_to_input(Mesh &mesh, const std::vector<Index> &snap_segment) const
  {
    AFD_ASSERT(snap_segment.size() == mesh.n_vertices());
    // How often map_to_input snaps each node here: once per edge of its segment present.
    std::vector<unsigned char> snapped(mesh.n_vertices(), 0);
    for (const BoundaryEdge &e : mesh.boundary_edges)
      for (const VertexId v : {e.a, e.b})
        if (e.segment == snap_segment[v])
          ++snapped[v];
    map_to_input(mesh);
    for (VertexId v = 0; v < mesh.n_vertices(); ++v)
      {
        const Index c = snap_segment[v];
        if (c == invalid_index || c >= input_segment_.size() || (mesh.vertex_flags[v] & vertex_input))
          continue;
        const SegmentId s = input_segment_[c];
        if (input_.segments[s].curve != invalid_index)
          continue;
        for (unsigned i = snapped[v]; i < 2; ++i)
          snap_onto(mesh.points[v], s);
      }
  }
} // namespace afd
