// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file partition.cpp
/// The decomposition of a domain into parts (partition.h): cut lines at the quantiles
/// of the expected element count, their nodes, the parts' own boundary triangulations,
/// the join of the part meshes and the smoothing across the cuts.
///
/// Specificities of this implementation: the cuts are straight lines across the longer
/// axis only (strips), each cut piece from boundary node to boundary node, so a part
/// needs no new node on any input segment and its boundary is made of edges the whole
/// domain has anyway; a line that would cross the domain badly (a piece crossing a
/// constraint after its ends snap to nodes, or meeting a boundary at less than
/// min_cut_angle_deg) is moved by a fraction of h, and given up after a few tries.

#include "partition.h"

#include "../core/huge_pages.h"
#include "../core/parallel.h"

#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/quality.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace afd::detail
{
  namespace
  {
    constexpr double min_cut_angle_deg = 35.0;
    constexpr double min_cut_gap       = 8.0; ///< in h, between two cut lines (and the domain's end)
    constexpr double pi                = 3.14159265358979323846;
    /// Area of an equilateral triangle of edge 1 (expected counts, as in size_field.h).
    constexpr double equilateral_area = 0.4330127018922193;

    std::uint64_t edge_key(VertexId a, VertexId b)
    {
      if (a > b)
        std::swap(a, b);
      return (std::uint64_t(a) << 32) | std::uint64_t(b);
    }

    std::uint64_t directed_key(VertexId a, VertexId b)
    {
      return (std::uint64_t(a) << 32) | std::uint64_t(b);
    }

    /// Coordinates along the cut axis (u) and across it (w).
    struct Axis
    {
      bool   along_x = true;
      double u(Point p) const { return along_x ? p.x : p.y; }
      double w(Point p) const { return along_x ? p.y : p.x; }
      Point  at(double u, double w) const { return along_x ? Point{u, w} : Point{w, u}; }
    };

    /// Area of triangle abc between u = u0 and u = u1, and that piece's centroid
    /// (Sutherland–Hodgman clipping against the two lines).
    double clipped_area(const Axis &ax, Point a, Point b, Point c, double u0, double u1, Point &centroid)
    {
      // A triangle cut by two parallel lines has at most five corners.
      std::array<Point, 8> poly = {a, b, c}, next;
      std::size_t          n    = 3;
      for (int side = 0; side < 2; ++side)
        {
          std::size_t  m      = 0;
          const auto   inside = [&](Point p) { return side == 0 ? ax.u(p) >= u0 : ax.u(p) <= u1; };
          const double cut    = side == 0 ? u0 : u1;
          for (std::size_t i = 0; i < n; ++i)
            {
              const Point p = poly[i], q = poly[(i + 1) % n];
              const bool  ip = inside(p), iq = inside(q);
              if (ip)
                next[m++] = p;
              if (ip != iq)
                {
                  const double t = (cut - ax.u(p)) / (ax.u(q) - ax.u(p));
                  next[m++]      = p + t * (q - p);
                }
            }
          poly = next;
          n    = m;
          if (n < 3)
            return 0.0;
        }
      double area = 0;
      Point  s{0, 0};
      for (std::size_t i = 1; i + 1 < n; ++i)
        {
          const double t = 0.5 * std::abs(cross(poly[i] - poly[0], poly[i + 1] - poly[0]));
          area += t;
          s = s + (t / 3.0) * (poly[0] + poly[i] + poly[i + 1]);
        }
      centroid = area > 0 ? (1.0 / area) * s : poly[0];
      return area;
    }

    /// The expected triangles per bin of u over the labelled triangles.
    std::vector<double> expected_by_bin(const Triangulation &cdt, const Axis &ax, const SizeField &size,
                                        double u_lo, double bin, std::size_t n_bins)
    {
      std::vector<double> n(n_bins, 0.0);
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        {
          if (!cdt.is_live(t) || cdt.touches_super(t) || cdt.label(t) == Triangulation::no_label)
            continue;
          const Point a = cdt.point(cdt.vertex(t, 0)), b = cdt.point(cdt.vertex(t, 1)),
                      c   = cdt.point(cdt.vertex(t, 2));
          const double lo = std::min({ax.u(a), ax.u(b), ax.u(c)}), hi = std::max({ax.u(a), ax.u(b), ax.u(c)});
          const auto first = static_cast<std::size_t>(std::clamp((lo - u_lo) / bin, 0.0, double(n_bins - 1)));
          const auto last  = static_cast<std::size_t>(std::clamp((hi - u_lo) / bin, 0.0, double(n_bins - 1)));
          for (std::size_t k = first; k <= last; ++k)
            {
              Point        g;
              const double area = clipped_area(ax, a, b, c, u_lo + k * bin, u_lo + (k + 1) * bin, g);
              if (area > 0)
                {
                  const double h = size.h(g);
                  n[k] += area / (equilateral_area * h * h);
                }
            }
        }
      return n;
    }

    /// A constrained edge of the boundary triangulation.
    struct ConstrainedEdge
    {
      VertexId a, b;
    };

    std::vector<ConstrainedEdge> constrained_edges(const Triangulation &cdt)
    {
      std::vector<ConstrainedEdge> out;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t))
          for (int k = 0; k < 3; ++k)
            if (cdt.constraint_tag(t, k) != invalid_index)
              {
                const TriangleId u = cdt.neighbor(t, k);
                if (u == invalid_index || t < u)
                  out.push_back({cdt.vertex(t, k), cdt.vertex(t, (k + 1) % 3)});
              }
      return out;
    }

    /// Angle in degrees between directions d and e.
    double angle_deg(Point d, Point e)
    {
      return std::atan2(std::abs(cross(d, e)), dot(d, e)) * 180.0 / pi;
    }

    /// The nodes strictly inside piece a → b, spaced by the size field (§3.2: equal
    /// steps of ∫ ds / h, their number the nearest integer to it, at least one piece).
    std::vector<Point> place_cut_nodes(Point a, Point b, const SizeField &size)
    {
      const double        length = distance(a, b);
      std::vector<double> s = {0.0}, integral = {0.0};
      // Steps of at most h/8 (and at most length/16): a trapezoid rule fine enough
      // that the spacing follows the field as the boundary nodes do.
      double h_prev = size.h(a);
      while (s.back() < length)
        {
          const double step = std::min({h_prev / 8.0, length / 16.0, length - s.back()});
          const double next = s.back() + std::max(step, 1e-12 * length);
          const double h    = size.h(a + (std::min(next, length) / length) * (b - a));
          integral.push_back(integral.back() + 0.5 * (next - s.back()) * (1.0 / h_prev + 1.0 / h));
          s.push_back(std::min(next, length));
          h_prev = h;
        }
      const double       total = integral.back();
      const auto         n     = static_cast<std::size_t>(std::max(1.0, std::round(total)));
      std::vector<Point> nodes;
      std::size_t        j = 1;
      for (std::size_t k = 1; k < n; ++k)
        {
          const double target = total * double(k) / double(n);
          while (j + 1 < integral.size() && integral[j] < target)
            ++j;
          const double f  = (target - integral[j - 1]) / std::max(integral[j] - integral[j - 1], 1e-300);
          const double at = s[j - 1] + f * (s[j] - s[j - 1]);
          nodes.push_back(a + (at / length) * (b - a));
        }
      return nodes;
    }

    /// A cut piece: from boundary node a to boundary node b, and its inner nodes.
    struct CutPiece
    {
      VertexId           a, b;
      std::vector<Point> nodes;
      Index              line = 0; ///< the cut line it is a piece of
    };

    /// Whether piece p → q (vertices a, b of `cdt`) is a clean cut: it crosses or
    /// touches no constrained edge but at its ends, meets each constrained edge at its
    /// ends at min_cut_angle_deg or more, and its nodes keep half their h from every
    /// other constrained edge nearby.
    bool clean_piece(const Triangulation &cdt, const std::vector<ConstrainedEdge> &edges, VertexId a,
                     VertexId b, const std::vector<Point> &nodes, const SizeField &size)
    {
      const Point  p = cdt.point(a), q = cdt.point(b);
      const double length = distance(p, q);
      BoundingBox  box;
      box.add(p);
      box.add(q);
      double h_max = 0;
      for (const Point &n : nodes)
        h_max = std::max(h_max, size.h(n));
      h_max = std::max({h_max, size.h(p), size.h(q)});
      for (const ConstrainedEdge &e : edges)
        {
          const Point c = cdt.point(e.a), d = cdt.point(e.b);
          if (std::max(c.x, d.x) < box.lo.x - h_max || std::min(c.x, d.x) > box.hi.x + h_max ||
              std::max(c.y, d.y) < box.lo.y - h_max || std::min(c.y, d.y) > box.hi.y + h_max)
            continue;
          const bool at_a = e.a == a || e.b == a, at_b = e.a == b || e.b == b;
          if (at_a || at_b)
            {
              // The edge leaves the piece's end: the angle between them.
              const VertexId end   = at_a ? a : b;
              const Point    from  = cdt.point(end);
              const Point    other = cdt.point(e.a == end ? e.b : e.a);
              const Point    along = at_a ? q - p : p - q;
              if (at_a && at_b)
                return false; // the piece is that edge
              if (angle_deg(along, other - from) < min_cut_angle_deg)
                return false;
              continue;
            }
          if (intersect_segments(p, q, c, d) != SegmentIntersection::none)
            return false;
          for (const Point &n : nodes)
            {
              // Distance from n to segment cd.
              const Point  cd = d - c;
              const double t  = std::clamp(dot(n - c, cd) / std::max(dot(cd, cd), 1e-300), 0.0, 1.0);
              if (distance(n, c + t * cd) < 0.5 * size.h(n))
                return false;
            }
        }
      return length > 0;
    }

    /// The pieces of the cut line u = c across the labelled part of `cdt`, or nothing if
    /// one of them is not clean.
    bool cut_pieces(const Triangulation &cdt, const std::vector<ConstrainedEdge> &edges, const Axis &ax,
                    double c, const SizeField &size, std::vector<CutPiece> &out)
    {
      struct Crossing
      {
        double   w;
        VertexId node;
      };
      std::vector<Crossing> crossings;
      std::vector<VertexId> on_line;
      for (const ConstrainedEdge &e : edges)
        {
          const Point  p = cdt.point(e.a), q = cdt.point(e.b);
          const double du_p = ax.u(p) - c, du_q = ax.u(q) - c;
          if (du_p == 0.0)
            on_line.push_back(e.a);
          if (du_q == 0.0)
            on_line.push_back(e.b);
          if ((du_p < 0 && du_q > 0) || (du_p > 0 && du_q < 0))
            {
              const double t = du_p / (du_p - du_q);
              crossings.push_back({ax.w(p) + t * (ax.w(q) - ax.w(p)), t < 0.5 ? e.a : e.b});
            }
        }
      std::sort(on_line.begin(), on_line.end());
      on_line.erase(std::unique(on_line.begin(), on_line.end()), on_line.end());
      for (const VertexId v : on_line)
        crossings.push_back({ax.w(cdt.point(v)), v});
      std::sort(crossings.begin(), crossings.end(), [](const Crossing &x, const Crossing &y) {
        return x.w < y.w || (x.w == y.w && x.node < y.node);
      });
      std::vector<CutPiece> pieces;
      for (std::size_t i = 0; i + 1 < crossings.size(); ++i)
        {
          const Crossing &x = crossings[i], &y = crossings[i + 1];
          if (!(y.w > x.w) || x.node == y.node)
            continue;
          const TriangleId t = cdt.locate(ax.at(c, 0.5 * (x.w + y.w)));
          if (t == invalid_index || cdt.touches_super(t) || cdt.label(t) == Triangulation::no_label)
            continue;
          CutPiece piece{x.node, y.node, place_cut_nodes(cdt.point(x.node), cdt.point(y.node), size)};
          if (!clean_piece(cdt, edges, piece.a, piece.b, piece.nodes, size))
            return false;
          pieces.push_back(std::move(piece));
        }
      out.insert(out.end(), std::make_move_iterator(pieces.begin()), std::make_move_iterator(pieces.end()));
      return true;
    }
  } // namespace

  Decomposition decompose(Triangulation &cdt, const BoundaryNodes &bn, const std::vector<VertexId> &ids,
                          std::size_t n_input_points, std::size_t n_segments,
                          const std::vector<int> &tag_marker, const SizeField &size,
                          double expected_triangles, double part_triangles)
  {
    Decomposition d;
    if (!(part_triangles > 0) || !(expected_triangles >= 2 * part_triangles))
      return d;
    // Strips: the cut nodes grow as parts × √N, so the parts grow with √N beyond
    // 20 N / part_triangles² of them (cut nodes then about 1 % of all nodes).
    const double n_wanted =
        std::min(expected_triangles / part_triangles, std::sqrt(20.0 * expected_triangles / part_triangles));
    const auto n_parts = static_cast<std::size_t>(std::min(std::max(n_wanted, 1.0), 1e6));
    if (n_parts < 2)
      return d;

    // The labelled part's extent; the cuts go across its longer axis.
    BoundingBox box;
    for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
      if (cdt.is_live(t) && !cdt.touches_super(t) && cdt.label(t) != Triangulation::no_label)
        for (int k = 0; k < 3; ++k)
          box.add(cdt.point(cdt.vertex(t, k)));
    Axis ax;
    ax.along_x             = box.width() >= box.height();
    const double      u_lo = ax.u(box.lo), u_hi = ax.u(box.hi);
    const std::size_t n_bins = 8 * n_parts;
    const double      bin    = (u_hi - u_lo) / double(n_bins);
    if (!(bin > 0))
      return d;
    const std::vector<double> per_bin = expected_by_bin(cdt, ax, size, u_lo, bin, n_bins);
    std::vector<double>       cumulative(n_bins + 1, 0.0);
    for (std::size_t k = 0; k < n_bins; ++k)
      cumulative[k + 1] = cumulative[k] + per_bin[k];

    const std::vector<ConstrainedEdge> edges = constrained_edges(cdt);
    std::vector<CutPiece>              pieces;
    std::size_t                        k_bin    = 0;
    double                             last_cut = u_lo;
    for (std::size_t k = 1; k < n_parts; ++k)
      {
        // The quantile k / n_parts of the expected count, linear within its bin.
        const double target = cumulative.back() * double(k) / double(n_parts);
        while (k_bin + 1 < n_bins && cumulative[k_bin + 1] < target)
          ++k_bin;
        const double f = per_bin[k_bin] > 0 ? (target - cumulative[k_bin]) / per_bin[k_bin] : 0.5;
        const double c = u_lo + (double(k_bin) + std::clamp(f, 0.0, 1.0)) * bin;
        // Tries at c, then moved by ±0.37 h, ±0.74 h, ... (h at the line's middle).
        // Not closer than min_cut_gap h to the previous line: a part narrower than
        // that is mostly front collisions, and the bands of the two cuts would touch.
        const double h_here = size.h(ax.at(c, 0.5 * (ax.w(box.lo) + ax.w(box.hi))));
        if (c - last_cut < min_cut_gap * h_here)
          {
            ++d.n_dropped;
            continue;
          }
        bool placed = false;
        for (int attempt = 0; attempt < 9 && !placed; ++attempt)
          {
            const int    j  = (attempt + 1) / 2 * (attempt % 2 == 1 ? 1 : -1);
            const double cj = c + 0.37 * h_here * j;
            if (cj <= u_lo || cj >= u_hi)
              continue;
            std::vector<CutPiece> these;
            if (cut_pieces(cdt, edges, ax, cj, size, these) && !these.empty())
              {
                for (CutPiece &piece : these)
                  piece.line = static_cast<Index>(d.n_cuts);
                last_cut = cj;
                pieces.insert(pieces.end(), std::make_move_iterator(these.begin()),
                              std::make_move_iterator(these.end()));
                placed = true;
              }
          }
        if (placed)
          ++d.n_cuts;
        else
          ++d.n_dropped;
      }
    if (pieces.empty())
      return d;

    // The cut nodes and pieces into the boundary triangulation.
    d.tag_marker = tag_marker;
    d.tag_marker.resize(n_segments + pieces.size(), 0);
    // All nodes at once (in the triangulation's spatially coherent order: one by one
    // along a line, each would flip its way through the boundary triangulation's long
    // triangles), then the pieces.
    for (const CutPiece &piece : pieces)
      {
        d.cut_nodes.insert(d.cut_nodes.end(), piece.nodes.begin(), piece.nodes.end());
        d.cut_node_line.insert(d.cut_node_line.end(), piece.nodes.size(), piece.line);
      }
    const std::vector<VertexId> node_ids = cdt.insert_points(d.cut_nodes);
    std::size_t                 next_id  = 0;
    for (std::size_t i = 0; i < pieces.size(); ++i)
      {
        const CutPiece       &piece = pieces[i];
        std::vector<VertexId> chain = {piece.a};
        for (std::size_t k = 0; k < piece.nodes.size(); ++k)
          chain.push_back(node_ids[next_id++]);
        chain.push_back(piece.b);
        for (std::size_t k = 0; k + 1 < chain.size(); ++k)
          cdt.insert_constraint(chain[k], chain[k + 1], static_cast<Index>(n_segments + i));
      }
    d.n_pieces = pieces.size();

    // The parts: the labelled triangles connected across every edge but the cuts.
    const Mesh                                      whole = cdt.extract(d.tag_marker);
    const std::size_t                               nt    = whole.n_triangles();
    std::unordered_set<std::uint64_t>               cut_edges;
    std::unordered_map<std::uint64_t, BoundaryEdge> constrained;
    for (const BoundaryEdge &e : whole.boundary_edges)
      {
        if (e.segment >= n_segments)
          cut_edges.insert(edge_key(e.a, e.b));
        constrained.emplace(edge_key(e.a, e.b), e);
      }
    std::vector<Index>      part(nt, invalid_index);
    Index                   n_found = 0;
    std::vector<TriangleId> stack;
    for (TriangleId seed = 0; seed < nt; ++seed)
      {
        if (part[seed] != invalid_index)
          continue;
        part[seed] = n_found;
        stack.assign(1, seed);
        while (!stack.empty())
          {
            const TriangleId t = stack.back();
            stack.pop_back();
            for (int k = 0; k < 3; ++k)
              {
                const TriangleId u = whole.neighbors[3 * t + k];
                if (u == invalid_index || part[u] != invalid_index ||
                    cut_edges.count(
                        edge_key(whole.triangles[3 * t + k], whole.triangles[3 * t + (k + 1) % 3])))
                  continue;
                part[u] = n_found;
                stack.push_back(u);
              }
          }
        ++n_found;
      }
    if (n_found < 2)
      {
        // The cuts split nothing (each piece inside one part): mesh whole. The
        // triangulation keeps them; nothing else uses it.
        d.parts.clear();
        return d;
      }

    // Which boundary node each vertex is.
    std::vector<Index> node_of(whole.n_vertices(), invalid_index);
    for (std::size_t i = 0; i < ids.size(); ++i)
      node_of[ids[i]] = static_cast<Index>(i);
    d.parts.resize(n_found);
    std::vector<VertexId>                local(whole.n_vertices(), invalid_index);
    std::vector<std::vector<TriangleId>> members(n_found);
    for (TriangleId t = 0; t < nt; ++t)
      members[part[t]].push_back(t);
    for (Index k = 0; k < n_found; ++k)
      {
        Part                 &p = d.parts[k];
        std::vector<VertexId> verts;
        for (const TriangleId t : members[k])
          for (int c = 0; c < 3; ++c)
            verts.push_back(whole.triangles[3 * t + c]);
        std::sort(verts.begin(), verts.end());
        verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
        for (std::size_t i = 0; i < verts.size(); ++i)
          {
            const VertexId v = verts[i];
            local[v]         = static_cast<VertexId>(i);
            p.points.push_back(whole.points[v]);
            const Index n = node_of[v];
            if (n == invalid_index)
              {
                p.flags.push_back(vertex_boundary | vertex_input | vertex_cut);
                p.curve.push_back(invalid_index);
                p.input_point.push_back(invalid_index);
              }
            else
              {
                p.flags.push_back(
                    static_cast<std::uint8_t>(vertex_boundary | (n < n_input_points ? vertex_input : 0)));
                p.curve.push_back(bn.point_curve.empty() ? invalid_index : bn.point_curve[n]);
                p.input_point.push_back(n < n_input_points ? n : invalid_index);
              }
          }
        std::unordered_set<std::uint64_t> seen;
        for (const TriangleId t : members[k])
          {
            const VertexId *c = &whole.triangles[3 * t];
            for (int m = 0; m < 3; ++m)
              {
                if (!whole.constrained_edge[3 * t + m])
                  continue;
                const VertexId a = c[m], b = c[(m + 1) % 3];
                p.sides.push_back({local[a], local[b], whole.triangle_region[t]});
                if (!seen.insert(edge_key(a, b)).second)
                  continue;
                const auto it = constrained.find(edge_key(a, b));
                AFD_ASSERT(it != constrained.end());
                p.pieces.push_back({local[it->second.a], local[it->second.b], it->second.segment});
              }
            p.expected_triangles = add_expected_triangles(p.expected_triangles, whole.vertex(t, 0),
                                                          whole.vertex(t, 1), whole.vertex(t, 2), size);
          }
        for (const VertexId v : verts)
          local[v] = invalid_index;
      }
    return d;
  }

  Triangulation Part::triangulate(std::vector<VertexId> &ids) const
  {
    BoundingBox box;
    for (const Point &p : points)
      box.add(p);
    Triangulation cdt(box, points.size());
    ids = cdt.insert_points(points);
    for (const BoundaryNodes::Piece &piece : pieces)
      cdt.insert_constraint(ids[piece.a], ids[piece.b], piece.segment);
    // Each side's triangle labels its component.
    std::unordered_map<std::uint64_t, TriangleId> by_edge;
    by_edge.reserve(3 * cdt.n_triangles());
    for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
      if (cdt.is_live(t) && !cdt.touches_super(t))
        for (int k = 0; k < 3; ++k)
          by_edge.emplace(directed_key(cdt.vertex(t, k), cdt.vertex(t, (k + 1) % 3)), t);
    const std::vector<Index> component = cdt.components();
    Index                    n_comp    = 0;
    for (const Index c : component)
      if (c != invalid_index)
        n_comp = std::max(n_comp, c + 1);
    std::vector<int> label(n_comp, Triangulation::no_label);
    for (const Side &s : sides)
      {
        const auto it = by_edge.find(directed_key(ids[s.a], ids[s.b]));
        AFD_ASSERT(it != by_edge.end() && "a part's side is an edge of its triangulation");
        label[component[it->second]] = s.region;
      }
    for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
      if (cdt.is_live(t))
        cdt.set_label(t, component[t] == invalid_index || cdt.touches_super(t) ? Triangulation::no_label
                                                                               : label[component[t]]);
    return cdt;
  }

  Mesh Part::extract(const Triangulation &cdt, const std::vector<VertexId> &ids,
                     const std::vector<int> &tag_marker, std::size_t n_input_points) const
  {
    Mesh mesh = cdt.extract(tag_marker);
    mesh.vertex_flags.assign(mesh.points.size(), 0);
    mesh.input_vertex.assign(n_input_points, invalid_index);
    const bool curves = std::any_of(curve.begin(), curve.end(), [](Index c) { return c != invalid_index; });
    if (curves)
      mesh.vertex_curve.assign(mesh.points.size(), invalid_index);
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        mesh.vertex_flags[ids[i]] = flags[i];
        if (curves)
          mesh.vertex_curve[ids[i]] = curve[i];
        if (input_point[i] != invalid_index)
          mesh.input_vertex[input_point[i]] = ids[i];
      }
    // Every vertex of the part's triangulation is used (the part is the labelled
    // area and all its nodes are on its boundary).
    return mesh;
  }

  Mesh merge_parts(std::vector<Mesh> &parts, const Decomposition &d, std::size_t n_segments,
                   std::size_t n_input_points, std::vector<VertexId> &cut_vertices,
                   std::vector<Index> &cut_line, unsigned threads)
  {
    // The numbering: the parts in order, each part's vertices in its own order, a
    // shared node (boundary or cut node) where its first part has it.
    const std::size_t n_parts = parts.size();
    Mesh              merged;
    merged.input_vertex.assign(n_input_points, invalid_index);
    const bool curves =
        std::any_of(parts.begin(), parts.end(), [](const Mesh &m) { return !m.vertex_curve.empty(); });
    struct Owner
    {
      std::size_t part;
      VertexId    v;
    };
    // 1. The shared nodes met before in another part (few: the parts' borders).
    std::unordered_map<Point, Owner, PointHash>          first;
    std::vector<std::vector<std::pair<VertexId, Owner>>> seen_before(n_parts);
    std::vector<std::size_t> vertex_offset(n_parts + 1, 0), slot_offset(n_parts + 1, 0);
    for (std::size_t k = 0; k < n_parts; ++k)
      {
        const Mesh &m = parts[k];
        AFD_ASSERT(m.neighbors.size() == m.triangles.size() &&
                   m.constrained_edge.size() == m.triangles.size());
        for (VertexId v = 0; v < m.n_vertices(); ++v)
          if (m.vertex_flags[v] & vertex_boundary)
            if (const auto [it, fresh] = first.emplace(m.points[v], Owner{k, v}); !fresh)
              seen_before[k].emplace_back(v, it->second);
        vertex_offset[k + 1] = vertex_offset[k] + m.n_vertices() - seen_before[k].size();
        slot_offset[k + 1]   = slot_offset[k] + m.triangles.size();
      }
    // 2. Each part's vertex map: its own vertices numbered in its order.
    std::vector<std::vector<VertexId>> map(n_parts);
    parallel_for(n_parts, threads, [&](std::size_t k) {
      const std::size_t nv = parts[k].n_vertices();
      map[k].assign(nv, invalid_index);
      std::vector<char> before(nv, 0);
      for (const auto &[v, owner] : seen_before[k])
        before[v] = 1;
      auto next = static_cast<VertexId>(vertex_offset[k]);
      for (VertexId v = 0; v < nv; ++v)
        if (!before[v])
          map[k][v] = next++;
    });
    for (std::size_t k = 0; k < n_parts; ++k)
      for (const auto &[v, owner] : seen_before[k])
        map[k][v] = map[owner.part][owner.v];
    // 3. The parts copied into their ranges, concurrently (large arrays: huge pages).
    const std::size_t n_points = vertex_offset[n_parts], n_slots = slot_offset[n_parts];
    reserve_huge(merged.points, n_points);
    reserve_huge(merged.vertex_flags, n_points);
    reserve_huge(merged.triangles, n_slots);
    reserve_huge(merged.neighbors, n_slots);
    reserve_huge(merged.constrained_edge, n_slots);
    reserve_huge(merged.triangle_region, n_slots / 3);
    merged.points.resize(n_points);
    merged.vertex_flags.resize(n_points);
    if (curves)
      merged.vertex_curve.assign(n_points, invalid_index);
    merged.triangles.resize(n_slots);
    merged.neighbors.resize(n_slots);
    merged.constrained_edge.resize(n_slots);
    merged.triangle_region.resize(n_slots / 3);
    std::vector<std::vector<Index>>    open(n_parts);
    std::vector<std::vector<VertexId>> cuts(n_parts);
    parallel_for(n_parts, threads, [&](std::size_t k) {
      Mesh                        &m  = parts[k];
      const std::vector<VertexId> &mp = map[k];
      for (VertexId v = 0; v < m.n_vertices(); ++v)
        {
          const VertexId g = mp[v];
          if (g < vertex_offset[k] || g >= vertex_offset[k + 1])
            continue; // another part's
          const std::uint8_t f   = m.vertex_flags[v];
          merged.points[g]       = m.points[v];
          merged.vertex_flags[g] = (f & vertex_cut) ? std::uint8_t(0) : f;
          if (f & vertex_cut)
            cuts[k].push_back(g);
          if (curves && !m.vertex_curve.empty())
            merged.vertex_curve[g] = m.vertex_curve[v];
        }
      const std::size_t s0     = slot_offset[k];
      const auto        offset = static_cast<TriangleId>(s0 / 3);
      for (std::size_t i = 0; i < m.triangles.size(); ++i)
        {
          merged.triangles[s0 + i]        = mp[m.triangles[i]];
          const TriangleId u              = m.neighbors[i];
          merged.neighbors[s0 + i]        = u == invalid_index ? invalid_index : u + offset;
          merged.constrained_edge[s0 + i] = m.constrained_edge[i];
          if (u == invalid_index)
            open[k].push_back(static_cast<Index>(s0 + i));
        }
      std::copy(m.triangle_region.begin(), m.triangle_region.end(), merged.triangle_region.begin() + s0 / 3);
      // The part's large arrays back at once (what the rest needs stays).
      std::vector<Point>().swap(m.points);
      std::vector<VertexId>().swap(m.triangles);
      std::vector<TriangleId>().swap(m.neighbors);
      std::vector<std::uint8_t>().swap(m.constrained_edge);
      std::vector<int>().swap(m.triangle_region);
      std::vector<std::uint8_t>().swap(m.vertex_flags);
      std::vector<Index>().swap(m.vertex_curve);
    });
    // 4. An edge without a neighbour in two parts is a cut edge, now interior.
    std::unordered_map<std::uint64_t, Index> open_slot;
    for (std::size_t k = 0; k < n_parts; ++k)
      for (const Index slot : open[k])
        {
          const VertexId a       = merged.triangles[slot],
                         b       = merged.triangles[slot - slot % 3 + (slot % 3 + 1) % 3];
          const auto [it, fresh] = open_slot.emplace(edge_key(a, b), slot);
          if (fresh)
            continue;
          merged.neighbors[slot]              = it->second / 3;
          merged.neighbors[it->second]        = slot / 3;
          merged.constrained_edge[slot]       = 0;
          merged.constrained_edge[it->second] = 0;
          open_slot.erase(it);
        }
    cut_vertices.clear();
    for (std::size_t k = 0; k < n_parts; ++k)
      {
        const Mesh &m = parts[k];
        for (const BoundaryEdge &e : m.boundary_edges)
          if (e.segment < n_segments)
            merged.boundary_edges.push_back({map[k][e.a], map[k][e.b], e.segment, e.marker});
        for (std::size_t i = 0; i < n_input_points && i < m.input_vertex.size(); ++i)
          if (m.input_vertex[i] != invalid_index)
            merged.input_vertex[i] = map[k][m.input_vertex[i]];
        cut_vertices.insert(cut_vertices.end(), cuts[k].begin(), cuts[k].end());
        parts[k] = Mesh();
      }
    // Increasing already: each part's own ids form the next range, in its order.
    AFD_ASSERT(std::is_sorted(cut_vertices.begin(), cut_vertices.end()));
    std::unordered_map<Point, Index, PointHash> line_of;
    for (std::size_t i = 0; i < d.cut_nodes.size(); ++i)
      line_of.emplace(d.cut_nodes[i], d.cut_node_line[i]);
    cut_line.clear();
    for (const VertexId v : cut_vertices)
      {
        const auto it = line_of.find(merged.points[v]);
        AFD_ASSERT(it != line_of.end() && "a cut vertex is a cut node");
        cut_line.push_back(it->second);
      }
    return merged;
  }

  namespace
  {
    /// The triangles around vertex v, from triangle t (one of them), across the edges at v.
    template <class F> void for_each_in_star(const Mesh &mesh, VertexId v, TriangleId t, F &&f)
    {
      TriangleId  seen[64];
      std::size_t n_seen = 0;
      TriangleId  stack[64];
      std::size_t n_stack = 0;
      stack[n_stack++]    = t;
      seen[n_seen++]      = t;
      while (n_stack > 0)
        {
          const TriangleId u = stack[--n_stack];
          f(u);
          const VertexId *c = &mesh.triangles[3 * u];
          const int       k = c[0] == v ? 0 : (c[1] == v ? 1 : 2);
          for (const int e : {k, (k + 2) % 3}) // the two edges at v
            {
              const TriangleId w = mesh.neighbors[3 * u + e];
              if (w == invalid_index || std::find(seen, seen + n_seen, w) != seen + n_seen)
                continue;
              AFD_ASSERT(n_seen < 64 && "a vertex of more than 64 triangles");
              seen[n_seen++]   = w;
              stack[n_stack++] = w;
            }
        }
    }

  } // namespace

  void smooth_band(const Mesh &mesh, Band &band, const std::vector<char> &is_free,
                   const SmoothingOptions &options)
  {
    std::unordered_map<VertexId, VertexId> to_band;
    Mesh                                  &b = band.mesh;
    std::unordered_set<TriangleId>         members(band.triangles.begin(), band.triangles.end());
    for (const TriangleId t : band.triangles)
      {
        for (int k = 0; k < 3; ++k)
          {
            const VertexId v       = mesh.triangles[3 * t + k];
            const auto [it, fresh] = to_band.emplace(v, static_cast<VertexId>(band.from_band.size()));
            if (fresh)
              {
                band.from_band.push_back(v);
                b.points.push_back(mesh.points[v]);
                b.vertex_flags.push_back(is_free[v] ? mesh.vertex_flags[v] : std::uint8_t(vertex_boundary));
              }
            b.triangles.push_back(it->second);
            b.constrained_edge.push_back(mesh.constrained_edge.empty() ? 0
                                                                       : mesh.constrained_edge[3 * t + k]);
            const TriangleId u = mesh.neighbors[3 * t + k];
            if (u != invalid_index && !members.count(u))
              band.outside.emplace(edge_key(v, mesh.triangles[3 * t + (k + 1) % 3]), u);
          }
        b.triangle_region.push_back(mesh.triangle_region[t]);
      }
    compute_neighbors(b);
    band.report = smooth(b, options, false);
  }

  namespace
  {

    /// The smoothed band back into the mesh: positions, triangles, and neighbours
    /// (inside the band as the band's own; across its border, never flipped, the
    /// triangle outside, whose link then points to the edge's new owner).
    void write_back(Mesh &mesh, const Band &band)
    {
      const Mesh &b = band.mesh;
      for (std::size_t i = 0; i < band.from_band.size(); ++i)
        mesh.points[band.from_band[i]] = b.points[i];
      for (std::size_t i = 0; i < band.triangles.size(); ++i)
        {
          const TriangleId t = band.triangles[i];
          for (int k = 0; k < 3; ++k)
            {
              mesh.triangles[3 * t + k]        = band.from_band[b.triangles[3 * i + k]];
              mesh.constrained_edge[3 * t + k] = b.constrained_edge[3 * i + k];
            }
        }
      for (std::size_t i = 0; i < band.triangles.size(); ++i)
        {
          const TriangleId t = band.triangles[i];
          for (int k = 0; k < 3; ++k)
            {
              const TriangleId u = b.neighbors[3 * i + k];
              if (u != invalid_index)
                {
                  mesh.neighbors[3 * t + k] = band.triangles[u];
                  continue;
                }
              const VertexId a = mesh.triangles[3 * t + k], c = mesh.triangles[3 * t + (k + 1) % 3];
              const auto     it         = band.outside.find(edge_key(a, c));
              mesh.neighbors[3 * t + k] = it == band.outside.end() ? invalid_index : it->second;
              if (it == band.outside.end())
                continue;
              for (int m = 0; m < 3; ++m)
                if (mesh.triangles[3 * it->second + m] == c &&
                    mesh.triangles[3 * it->second + (m + 1) % 3] == a)
                  mesh.neighbors[3 * it->second + m] = t;
            }
        }
    }
  } // namespace

  CutBands cut_bands(const Mesh &mesh, const std::vector<VertexId> &cut_vertices,
                     const std::vector<Index> &cut_line, unsigned rings)
  {
    AFD_ASSERT(cut_line.size() == cut_vertices.size());
    const std::size_t nv = mesh.n_vertices(), nt = mesh.n_triangles();
    Index             n_lines = 0;
    for (const Index l : cut_line)
      n_lines = std::max(n_lines, l + 1);
    // Each line's band: its cut nodes, then `rings` rings of free nodes, and the
    // triangles around them.
    std::vector<Index> vertex_line(nv, invalid_index), triangle_line(nt, invalid_index);
    CutBands           out;
    auto              &bands = out.triangles;
    bands.resize(n_lines);
    bool      &apart = out.apart;
    const auto claim = [&](TriangleId t, Index l) {
      if (triangle_line[t] == invalid_index)
        {
          triangle_line[t] = l;
          bands[l].push_back(t);
        }
      else if (triangle_line[t] != l)
        apart = false;
    };
    for (std::size_t i = 0; i < cut_vertices.size(); ++i)
      vertex_line[cut_vertices[i]] = cut_line[i];
    for (TriangleId t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k)
        if (const Index l = vertex_line[mesh.triangles[3 * t + k]]; l != invalid_index)
          claim(t, l);
    for (Index l = 0; l < n_lines; ++l)
      {
        std::size_t ring_begin = 0;
        for (unsigned r = 0; r < rings; ++r)
          {
            const std::size_t ring_end = bands[l].size();
            for (std::size_t i = ring_begin; i < ring_end; ++i)
              {
                const TriangleId t = bands[l][i];
                for (int k = 0; k < 3; ++k)
                  {
                    const VertexId v = mesh.triangles[3 * t + k];
                    if (mesh.vertex_flags[v] & vertex_boundary)
                      continue;
                    if (vertex_line[v] == invalid_index)
                      {
                        vertex_line[v] = l;
                        for_each_in_star(mesh, v, t, [&](TriangleId u) { claim(u, l); });
                      }
                    else if (vertex_line[v] != l)
                      apart = false;
                  }
              }
            ring_begin = ring_end;
          }
      }
    // Touching bands: a triangle of one next to a triangle of another.
    for (Index l = 0; l < n_lines && apart; ++l)
      for (const TriangleId t : bands[l])
        for (int k = 0; k < 3; ++k)
          if (const TriangleId u = mesh.neighbors[3 * t + k];
              u != invalid_index && triangle_line[u] != invalid_index && triangle_line[u] != l)
            apart = false;
    out.is_free.assign(nv, 0);
    for (VertexId v = 0; v < nv; ++v)
      out.is_free[v] = vertex_line[v] != invalid_index && !(mesh.vertex_flags[v] & vertex_boundary);
    for (std::vector<TriangleId> &b : bands)
      {
        std::sort(b.begin(), b.end());
        b.erase(std::unique(b.begin(), b.end()), b.end());
      }
    return out;
  }

  SmoothingReport smooth_cuts(Mesh &mesh, const std::vector<VertexId> &cut_vertices,
                              const std::vector<Index> &cut_line, const SmoothingOptions &options,
                              unsigned rings, unsigned threads)
  {
    if (cut_vertices.empty())
      return {};
    CutBands          found = cut_bands(mesh, cut_vertices, cut_line, rings);
    std::vector<Band> bands(found.triangles.size());
    for (std::size_t l = 0; l < bands.size(); ++l)
      bands[l].triangles = std::move(found.triangles[l]);
    // Bands that share or touch a triangle are smoothed as one.
    if (!found.apart)
      {
        // One band of all of them.
        for (std::size_t l = 1; l < bands.size(); ++l)
          {
            bands[0].triangles.insert(bands[0].triangles.end(), bands[l].triangles.begin(),
                                      bands[l].triangles.end());
            std::vector<TriangleId>().swap(bands[l].triangles);
          }
        bands.resize(1);
        std::sort(bands[0].triangles.begin(), bands[0].triangles.end());
      }
    const std::vector<char> &is_free = found.is_free;
    // Apart, the bands read nothing another one writes: smoothed concurrently, written
    // back in line order.
    parallel_for(bands.size(), threads,
                 [&](std::size_t l) { smooth_band(mesh, bands[l], is_free, options); });
    SmoothingReport report;
    for (const Band &b : bands)
      {
        write_back(mesh, b);
        report.iterations = std::max(report.iterations, b.report.iterations);
        report.n_flips += b.report.n_flips;
        report.n_rejected += b.report.n_rejected;
      }
    return report;
  }

  CutQuality measure_cut_quality(const Mesh &mesh, const std::vector<VertexId> &cut_vertices, bool all)
  {
    CutQuality        q;
    std::vector<char> cut(mesh.n_vertices(), 0);
    for (const VertexId v : cut_vertices)
      cut[v] = 1;
    double sum_cut = 0, sum_rest = 0, min_cut = 180, min_rest = 180;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        const VertexId *c  = &mesh.triangles[3 * t];
        const bool      on = cut[c[0]] || cut[c[1]] || cut[c[2]];
        if (!on && !all)
          continue;
        const double f     = triangle_quality(mesh.points[c[0]], mesh.points[c[1]], mesh.points[c[2]]);
        int          k_min = 0;
        const double angle = smallest_angle(mesh, t, k_min) * 180.0 / pi;
        if (on)
          ++q.n_cut, sum_cut += f, min_cut = std::min(min_cut, angle);
        ++q.n_rest, sum_rest += f, min_rest = std::min(min_rest, angle);
      }
    q.cut_mean_quality   = q.n_cut ? sum_cut / double(q.n_cut) : 0;
    q.rest_mean_quality  = q.n_rest ? sum_rest / double(q.n_rest) : 0;
    q.cut_min_angle_deg  = q.n_cut ? min_cut : 0;
    q.rest_min_angle_deg = q.n_rest ? min_rest : 0;
    return q;
  }
} // namespace afd::detail
