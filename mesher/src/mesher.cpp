/// @file mesher.cpp
/// The pipeline of the paper's Figure 1, stage by stage, with timing and progress.
///
/// Specificities of this implementation: the pipeline runs on a canonical copy of the
/// domain (CoordinateFrame in mesher.h): translated, scaled by a power of two and
/// turned by a quarter turn, all exactly, and renumbered in an order that does not
/// depend on the input's. The mesh is made there and mapped back, input points
/// restored bit for bit. Every stage may then prefer an axis or depend on the order of
/// its input (bucket grids, the Hilbert order of insertion, the order fronts are
/// processed, tie-breaks): the mesh of a translated, scaled, quarter-turned or
/// renumbered input is still the map of the mesh.

#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/timer.h>
#include <afd/domain/validate.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/interior_front.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/boundary_size.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <tuple>

namespace afd
{
  namespace
  {
    /// The region of a point strictly inside one part of the plane cut by the
    /// segments, by FillRule::loops: the innermost loop containing it decides.
    int region_by_loops(const Domain &d, const std::vector<double> &loop_area, Point p,
                        const std::vector<std::vector<Point>> &polygons)
    {
      int    best      = -1;
      double best_area = 0.0;
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        if ((best < 0 || loop_area[l] < best_area) &&
            (polygons.empty() ? locate_in_loop(d, d.loops[l], p) : locate_in_loop(polygons[l], p)) ==
                LoopSide::inside)
          {
            best      = static_cast<int>(l);
            best_area = loop_area[l];
          }
      if (best < 0 || d.loops[best].kind == LoopKind::hole)
        return Triangulation::no_label;
      return d.loops[best].region_id;
    }

    /// Labels every component of the boundary triangulation with its region id (or
    /// no_label outside the domain and in holes). `d` is the canonical domain; the
    /// seeds' errors name them as `input` numbers them (input_region_seed maps).
    /// @throws InputError for a region seed outside the domain, or in the same part as
    /// a hole seed or as a region seed with another id.
    void classify(const Domain &d, const BoundaryNodes &bn, Triangulation &cdt, const Domain &input,
                  const std::vector<Index> &input_region_seed)
    {
      std::vector<std::vector<Point>> polygons;
      if (!d.curves.empty())
        for (std::size_t l = 0; l < d.loops.size(); ++l)
          polygons.push_back(loop_node_polygon(d, bn, l));
      std::vector<int>        depth;
      std::vector<Index>      comp   = cdt.components(&depth);
      const std::size_t       n_comp = depth.size();
      std::vector<int>        region(n_comp, Triangulation::no_label);
      std::vector<TriangleId> sample(n_comp, invalid_index);
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && comp[t] != invalid_index && sample[comp[t]] == invalid_index)
          sample[comp[t]] = t;
      std::vector<double> loop_area(d.loops.size());
      for (std::size_t l = 0; l < d.loops.size(); ++l)
        loop_area[l] = std::abs(d.loop_signed_area(l));

      for (std::size_t c = 0; c < n_comp; ++c)
        {
          if (depth[c] == 0 || sample[c] == invalid_index)
            continue; // connected to the exterior without crossing a segment
          switch (d.fill_rule)
            {
            case FillRule::loops:
              {
                const TriangleId t = sample[c];
                const Point p = (1.0 / 3.0) * (cdt.point(cdt.vertex(t, 0)) + cdt.point(cdt.vertex(t, 1)) +
                                               cdt.point(cdt.vertex(t, 2)));
                region[c]     = region_by_loops(d, loop_area, p, polygons);
                break;
              }
            case FillRule::even_odd:
              region[c] = depth[c] % 2 == 1 ? 0 : Triangulation::no_label;
              break;
            case FillRule::exterior:
              region[c] = 0;
              break;
            }
        }
      // Seeds override (Triangle's semantics): holes first remove, region seeds label.
      auto seed_component = [&](Point p) -> Index {
        const TriangleId t = cdt.locate(p);
        if (t == invalid_index || !cdt.is_live(t) || cdt.touches_super(t))
          return invalid_index;
        return comp[t];
      };
      // Which seed set each component: -1 none, -2 a hole seed, i ≥ 0 region seed i.
      std::vector<long> seeded(n_comp, -1);
      for (const Point &p : d.hole_seeds)
        if (const Index c = seed_component(p); c != invalid_index && depth[c] > 0)
          {
            region[c] = Triangulation::no_label;
            seeded[c] = -2;
          }
      for (std::size_t i = 0; i < d.region_seeds.size(); ++i)
        {
          const RegionSeed &s  = d.region_seeds[i];
          const Index       in = input_region_seed.empty() ? Index(i) : input_region_seed[i];
          const Point       at = in < input.region_seeds.size() ? input.region_seeds[in].point : s.point;
          const Index       c  = seed_component(s.point);
          Location          where;
          where.file             = input.source;
          where.where            = at;
          const std::string name = "region seed " + std::to_string(in) + " at " + format_point(at);
          if (c == invalid_index || depth[c] == 0)
            throw InputError(
                name + " (region " + std::to_string(s.region_id) +
                    ") lies outside the domain, so that region would be missing; put the seed inside "
                    "the part of the domain it names",
                where);
          if (seeded[c] == -2)
            throw InputError(name + " (region " + std::to_string(s.region_id) +
                                 ") lies in the same part of the domain as a hole seed; remove one of them",
                             where);
          if (seeded[c] >= 0 && d.region_seeds[seeded[c]].region_id != s.region_id)
            {
              const Index other = input_region_seed.empty() ? Index(seeded[c]) : input_region_seed[seeded[c]];
              throw InputError(name + " (region " + std::to_string(s.region_id) + ") and region seed " +
                                   std::to_string(other) + " (region " +
                                   std::to_string(d.region_seeds[seeded[c]].region_id) +
                                   ") mark the same part of the domain with different region ids; keep one",
                               where);
            }
          region[c] = s.region_id;
          seeded[c] = static_cast<long>(i);
        }

      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && comp[t] != invalid_index)
          cdt.set_label(t, region[comp[t]]);
    }

    double labelled_area(const Triangulation &cdt)
    {
      double area = 0.0;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && cdt.label(t) != Triangulation::no_label)
          {
            const Point a = cdt.point(cdt.vertex(t, 0)), b = cdt.point(cdt.vertex(t, 1)),
                        c = cdt.point(cdt.vertex(t, 2));
            area += 0.5 * cross(b - a, c - a);
          }
      return area;
    }

    /// Expected number of triangles for the size field: ∫ dA / (√3/4 h²), sampled at
    /// the centroids of the boundary triangulation's triangles refined 4 times each.
    double estimate_triangles(const Triangulation &cdt, const SizeField &size)
    {
      double n = 0.0;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        {
          if (!cdt.is_live(t) || cdt.label(t) == Triangulation::no_label)
            continue;
          const Point a = cdt.point(cdt.vertex(t, 0)), b = cdt.point(cdt.vertex(t, 1)),
                      c     = cdt.point(cdt.vertex(t, 2));
          const double area = 0.5 * std::abs(cross(b - a, c - a));
          const Point  ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
          const Point  sub[4] = {(1.0 / 3.0) * (a + ab + ca), (1.0 / 3.0) * (ab + b + bc),
                                 (1.0 / 3.0) * (ca + bc + c), (1.0 / 3.0) * (ab + bc + ca)};
          for (const Point &p : sub)
            {
              const double h = size.h(p);
              n += 0.25 * area / (0.4330127018922193 * h * h);
            }
        }
      return n;
    }

    /// Smallest angle (radians) of triangle t and the vertex slot k where it is.
    double smallest_angle(const Mesh &m, TriangleId t, int &k_min)
    {
      double best = 10.0;
      for (int k = 0; k < 3; ++k)
        {
          const Point  a = m.vertex(t, k), b = m.vertex(t, (k + 1) % 3), c = m.vertex(t, (k + 2) % 3);
          const Point  u = b - a, v = c - a;
          const double angle = std::atan2(std::abs(cross(u, v)), dot(u, v));
          if (angle < best)
            {
              best  = angle;
              k_min = k;
            }
        }
      return best;
    }

    /// Removes vertices that no element uses (input points of a bare PSLG outside the
    /// meshed part, the nodes of segments inside holes) and renumbers the rest in
    /// order, with everything numbered by vertex.
    void drop_unused_vertices(Mesh &mesh)
    {
      std::vector<VertexId> map(mesh.n_vertices(), invalid_index);
      for (VertexId v : mesh.triangles)
        map[v] = 0;
      VertexId next = 0;
      for (VertexId &m : map)
        if (m == 0)
          m = next++;
      if (next == mesh.n_vertices())
        return;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        if (map[v] != invalid_index)
          {
            mesh.points[map[v]]       = mesh.points[v];
            mesh.vertex_flags[map[v]] = mesh.vertex_flags[v];
            if (!mesh.vertex_curve.empty())
              mesh.vertex_curve[map[v]] = mesh.vertex_curve[v];
          }
      mesh.points.resize(next);
      mesh.vertex_flags.resize(next);
      if (!mesh.vertex_curve.empty())
        mesh.vertex_curve.resize(next);
      for (VertexId &v : mesh.triangles)
        v = map[v];
      for (BoundaryEdge &e : mesh.boundary_edges)
        e.a = map[e.a], e.b = map[e.b];
      for (VertexId &v : mesh.input_vertex)
        if (v != invalid_index)
          v = map[v];
    }

    std::size_t count_bad_triangles(const Mesh &m, double min_angle_deg)
    {
      const double limit = min_angle_deg * M_PI / 180.0;
      std::size_t  n     = 0;
      for (TriangleId t = 0; t < m.n_triangles(); ++t)
        {
          int k = 0;
          if (smallest_angle(m, t, k) < limit)
            ++n;
        }
      return n;
    }
    // ----- the canonical frame ------------------------------------------------------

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

    bool point_less(Point p, Point q)
    {
      return p.x != q.x ? p.x < q.x : p.y < q.y;
    }

    /// The input's size field seen from the canonical frame; checks every value, so a
    /// bad one is reported where the user's field gave it.
    class CanonicalSizeField : public SizeField
    {
    public:
      CanonicalSizeField(const SizeField &input, const CoordinateFrame &frame, const std::string &source)
          : input_(input)
          , frame_(frame)
          , source_(source)
      {
      }
      double h(Point q) const override
      {
        const Point  p = frame_.to_input(q);
        const double h = input_.h(p);
        if (!(std::isfinite(h) && h > 0.0))
          {
            Location where;
            where.file  = source_;
            where.where = p;
            std::ostringstream out;
            out.precision(17);
            out << "the size field returned h = " << h << " at " << format_point(p)
                << "; h must be positive and finite";
            throw SizeFieldError(out.str(), where);
          }
        return frame_.length_to_canonical(h);
      }
      double h_min() const override { return frame_.length_to_canonical(input_.h_min()); }
      double h_max() const override { return frame_.length_to_canonical(input_.h_max()); }

    private:
      const SizeField       &input_;
      const CoordinateFrame &frame_;
      const std::string     &source_;
    };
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

  void Mesher::make_canonical()
  {
    const Domain &d = domain_;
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

    tag_marker_.resize(m);
    for (std::size_t i = 0; i < m; ++i)
      tag_marker_[i] = c.segments[i].marker;
  }

  void Mesher::map_to_input(Mesh &mesh) const
  {
    for (Point &p : mesh.points)
      p = frame_.to_input(p);
    // Input points exactly as given (the translation back may round).
    std::vector<VertexId> input_vertex(domain_.points.size(), invalid_index);
    for (std::size_t i = 0; i < domain_.points.size(); ++i)
      {
        const VertexId c = canonical_of_point_[i];
        if (c < mesh.input_vertex.size() && mesh.input_vertex[c] != invalid_index)
          {
            input_vertex[i]                   = mesh.input_vertex[c];
            mesh.points[mesh.input_vertex[c]] = domain_.points[i];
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
    // Nodes inside straight segments back onto their segment in the input frame. They
    // were on it in the canonical one, to the rounding of canonical coordinates; where
    // the canonical origin (the box centre) is far from a segment, that rounding
    // (about eps times the distance) can exceed what the segment's own coordinates
    // resolve, and a node on a short segment near the input origin would sit off it by
    // more than round-off of its coordinates (seen after boundary nodes slid along a
    // segment while the mesh was smoothed).
    for (const BoundaryEdge &e : mesh.boundary_edges)
      {
        if (e.segment >= domain_.segments.size() || domain_.segments[e.segment].curve != invalid_index)
          continue;
        const Point a   = domain_.points[domain_.segments[e.segment].a],
                    b   = domain_.points[domain_.segments[e.segment].b];
        const Point  d  = b - a;
        const double dd = dot(d, d);
        if (!(dd > 0.0))
          continue;
        for (const VertexId v : {e.a, e.b})
          {
            if (v < mesh.vertex_flags.size() && (mesh.vertex_flags[v] & vertex_input))
              continue;
            Point       &p = mesh.points[v];
            const double t = std::clamp(dot(p - a, d) / dd, 0.0, 1.0);
            p              = a + t * d;
          }
      }
  }

  std::size_t Mesher::remove_bad_nodes(const Mesh &mesh, double min_angle_deg,
                                       std::vector<Point> &interior) const
  {
    // A triangle whose smallest angle is below the target has a short edge opposite
    // that angle. If both ends of the edge are free nodes, they merge at its midpoint;
    // if one is, that node goes (it sits too close to the boundary). A triangle of
    // boundary nodes only is left alone: its angle comes from the input (a small
    // input angle or a narrow passage).
    const double              limit = min_angle_deg * M_PI / 180.0;
    const std::size_t         n     = mesh.n_vertices();
    std::vector<std::uint8_t> state(n, 0); // 1 = removed, 2 = moved (fixed this round)
    std::vector<Point>        pos       = mesh.points;
    std::size_t               n_changed = 0;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        int          k     = 0;
        const double angle = smallest_angle(mesh, t, k);
        if (angle >= limit)
          continue;
        // The short edge is opposite vertex k: (k+1, k+2).
        const VertexId p = mesh.triangles[3 * t + (k + 1) % 3], q = mesh.triangles[3 * t + (k + 2) % 3];
        const bool     p_free = !(mesh.vertex_flags[p] & vertex_boundary),
                   q_free     = !(mesh.vertex_flags[q] & vertex_boundary);
        if (state[p] || state[q])
          continue;
        if (p_free && q_free)
          {
            pos[p]   = 0.5 * (mesh.points[p] + mesh.points[q]);
            state[p] = 2;
            state[q] = 1;
            ++n_changed;
          }
        else if (p_free || q_free)
          {
            state[p_free ? p : q] = 1;
            ++n_changed;
          }
        else
          {
            // Both ends on the boundary: the apex is the free node that is too close
            // to the boundary edge, if it is free.
            const VertexId apex = mesh.triangles[3 * t + k];
            if (!(mesh.vertex_flags[apex] & vertex_boundary) && !state[apex])
              {
                state[apex] = 1;
                ++n_changed;
              }
          }
      }
    interior.clear();
    for (VertexId v = 0; v < n; ++v)
      if (!(mesh.vertex_flags[v] & vertex_boundary) && state[v] != 1)
        interior.push_back(pos[v]);
    return n_changed;
  }

  Mesher::Mesher(Domain domain, MeshOptions options)
      : domain_(std::move(domain))
      , options_(std::move(options))
  {
    ValidationOptions v;
    v.merge_duplicates = options_.merge_duplicates;
    v.tolerance        = options_.duplicate_tolerance;
    v.drop_zero_length = options_.drop_zero_length;
    v.split_on_segment = options_.split_on_segment;
    v.merge_overlaps   = options_.merge_overlaps;
    v.split_crossings  = options_.split_crossings;
    const auto t0      = Clock::now();
    validate_domain(domain_, v, repairs_);
    make_canonical();
    validation_seconds_ = seconds_since(t0);
  }

  Triangulation Mesher::boundary_triangulation(const BoundaryNodes &bn, std::vector<VertexId> &ids) const
  {
    BoundingBox box;
    for (const Point &p : bn.points)
      box.add(p);
    Triangulation cdt(box, bn.points.size());
    ids = cdt.insert_points(bn.points);
    for (const BoundaryNodes::Piece &piece : bn.pieces)
      cdt.insert_constraint(ids[piece.a], ids[piece.b], piece.segment);
    classify(canonical_, bn, cdt, domain_, input_region_seed_);
    return cdt;
  }

  MeshResult Mesher::generate(const SizeField &requested) const
  {
    // All-quad meshes: splitting halves every edge, so the triangles are made coarser.
    const ScaledSizeField coarser(requested, options_.quads.triangle_size_factor());
    const SizeField      &size_input =
        coarser.factor() != 1.0 ? static_cast<const SizeField &>(coarser) : requested;
    // Every stage runs in the canonical frame (CoordinateFrame).
    const CanonicalSizeField size(size_input, frame_, domain_.source);
    const Domain            &domain = canonical_;
    MeshResult               result;
    result.repairs          = repairs_;
    result.times.validation = validation_seconds_;
    const auto t0           = Clock::now();
    auto       tick         = Clock::now();
    auto       lap          = [&]() {
      const double s = seconds_since(tick);
      tick           = Clock::now();
      return s;
    };
    auto progress = [&](const char *stage, double f) {
      if (options_.progress)
        options_.progress(stage, f);
    };

    // Stage 2 (§3.2): boundary nodes, eqs. (3)–(4).
    progress("boundary nodes", 0.0);
    BoundaryNodes bn = place_boundary_nodes(domain, size);
    // Where the input's own vertices are closer than h, the size follows them.
    const BoundaryGradedSizeField graded(size, bn, options_.front.boundary_growth);
    const SizeField &h_eff      = graded.n_sources() > 0 ? static_cast<const SizeField &>(graded) : size;
    result.times.boundary_nodes = lap();
    result.n_boundary_nodes     = bn.points.size();

    // The constrained triangulation of the boundary nodes gives the regions, the
    // inside test and the initial front.
    progress("boundary triangulation", 0.0);
    std::vector<VertexId> ids;
    Triangulation         cdt = boundary_triangulation(bn, ids);
    result.domain_area        = labelled_area(cdt);
    if (!(result.domain_area > 0.0))
      {
        Location where;
        where.file = domain_.source;
        throw InputError(
            "the input encloses no area to mesh: no closed loop of segments (or every enclosed part "
            "is a hole); close the outer boundary or give region loops",
            where);
      }
    result.times.boundary_triangulation = lap();

    if (options_.max_elements > 0)
      {
        const double estimate = estimate_triangles(cdt, h_eff);
        if (estimate > static_cast<double>(options_.max_elements))
          throw BudgetError(
              "the size field asks for about " + std::to_string(static_cast<long long>(estimate)) +
              " triangles, more than the element budget of " + std::to_string(options_.max_elements) +
              " (--max-elements); use a larger h or raise the budget");
      }

    // Stage 3 (§3.3): interior nodes by the advancing front, eq. (5).
    progress("interior nodes", 0.0);
    std::vector<Point> interior = generate_interior_nodes(cdt, h_eff, options_.front);
    result.times.interior_nodes = lap();

    // Stages 4 and 6, repeated while elements worse than the angle target remain: the
    // constrained Delaunay triangulation of all nodes (§4), smoothing (§5, eqs.
    // (9)–(11)), then the nodes that make bad elements are merged or removed and the
    // nodes triangulated again. Rebuilding is simpler and as fast as local surgery.
    Mesh        best;
    std::size_t best_bad = std::numeric_limits<std::size_t>::max();
    for (unsigned round = 0;; ++round)
      {
        progress("triangulation", 0.0);
        if (round > 0)
          cdt = boundary_triangulation(bn, ids);
        cdt.insert_points(interior);
        Mesh mesh = cdt.extract(tag_marker_);
        mesh.vertex_flags.assign(mesh.points.size(), 0);
        mesh.input_vertex.resize(domain.points.size());
        if (!bn.point_curve.empty())
          mesh.vertex_curve.assign(mesh.points.size(), invalid_index);
        for (std::size_t i = 0; i < bn.points.size(); ++i)
          {
            mesh.vertex_flags[ids[i]] |= vertex_boundary;
            if (!bn.point_curve.empty())
              mesh.vertex_curve[ids[i]] = bn.point_curve[i];
            if (i < domain.points.size())
              {
                mesh.vertex_flags[ids[i]] |= vertex_input;
                mesh.input_vertex[i] = ids[i];
              }
          }
        drop_unused_vertices(mesh);
        result.times.triangulation += lap();

        progress("smoothing", 0.0);
        const SmoothingReport s = smooth(mesh, options_.smoothing);
        result.smoothing.iterations += s.iterations;
        result.smoothing.last_max_move = s.last_max_move;
        result.smoothing.n_flips += s.n_flips;
        result.smoothing.n_rejected += s.n_rejected;
        result.times.smoothing += lap();

        // A round is kept only if it leaves fewer bad elements than the best so far.
        const std::size_t n_bad = count_bad_triangles(mesh, options_.min_angle_deg);
        if (n_bad >= best_bad)
          break;
        best     = std::move(mesh);
        best_bad = n_bad;
        if (n_bad == 0 || round >= options_.improvement_rounds)
          break;
        std::vector<Point> improved;
        const std::size_t  n_changed = remove_bad_nodes(best, options_.min_angle_deg, improved);
        result.times.improvement += lap();
        if (n_changed == 0)
          break;
        result.n_improved_nodes += n_changed;
        interior = std::move(improved);
      }
    result.mesh             = std::move(best);
    result.n_interior_nodes = static_cast<std::size_t>(
        std::count_if(result.mesh.vertex_flags.begin(), result.mesh.vertex_flags.end(),
                      [](std::uint8_t f) { return !(f & vertex_boundary); }));

    // Stage 7 (§5, Figure 7): quadrilaterals where the regions ask for them.
    if (options_.quads.any_quads())
      {
        progress("quads", 0.0);
        // The curve midpoints know the input's curves and coordinates: the caller's, or
        // else those of the domain's own curves, so that split points on a curved
        // boundary are on the curve.
        QuadOptions quads = options_.quads;
        auto        input = quads.curve_midpoint;
        if (!input && !domain_.curves.empty())
          input = curve_midpoints(domain_);
        if (input)
          quads.curve_midpoint = [this, input](Index curve, Point a, Point b) {
            return frame_.to_canonical(input(curve < input_curve_.size() ? input_curve_[curve] : curve,
                                             frame_.to_input(a), frame_.to_input(b)));
          };
        result.quads       = convert_to_quads(result.mesh, quads);
        result.times.quads = lap();
      }

    // Stage 5 (§5): quality, eqs. (6)–(8), and size conformity.
    progress("quality", 0.0);
    result.quality    = measure_quality(result.mesh);
    result.conformity = measure_size_conformity(result.mesh, ScaledSizeField(h_eff, 1.0 / coarser.factor()));
    result.times.quality = lap();
    // Back to the input's coordinates (measured in the canonical frame, the quality
    // and size figures are the same for every translation, scaling and quarter turn).
    map_to_input(result.mesh);
    result.domain_area = frame_.length_to_input(frame_.length_to_input(result.domain_area));
    result.times.total = seconds_since(t0);
    progress("done", 1.0);
    return result;
  }
} // namespace afd
