// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Part of stage 7 of the pipeline (quadrilaterals, the paper's §5): the smoothing of mixed
// meshes of triangles and quads after the conversion.
//
// Reference: El-Hamalawi §5 smooths hybrid meshes a second time after the conversion,
// with the same eq. (9) as the triangle smoothing (stage 5, smoothing.cpp): the polygon
// formulas (10)–(11) serve triangles and quads alike.
//
// Specificities of this implementation:
// - No flips (quads have no Delaunay criterion); a move is accepted only if every
//   triangle of the star stays positively oriented and every quad strictly convex
//   (exact orient2d), and, with keep_worst_shape, if the worst element of the star does
//   not get worse unless it stays good. The shape of a quad is its worst corner,
//   2·cross/(|u|²+|w|²) of the two edges at the corner (1 for a square's, → 0 as the
//   corner flattens or closes), of a triangle its mean ratio; the half move is tried
//   before giving up.
// - smooth_mixed_shapes then does for mixed meshes what the equilateral passes do for
//   triangles: eq. (9) alone leaves the corners of split triangles and graded zones far
//   from 90°, as the area-weighted centroid balances areas, not angles. Each element
//   asks for its ideal position of the node — a triangle the apex of the equilateral
//   triangle on its opposite edge, a quad the corner of the square whose diagonal joins
//   the node's two neighbours in it, blended with the corner that makes it a
//   parallelogram — and the node goes to their mean. The guard judges a quad by its
//   worst angle alone (min sin θ), the quantity the 90° ± 45° target bounds, so that
//   quads may change aspect on their way to right angles; nodes inside straight input
//   segments slide along them as in smooth().
// - Both visit only the vertices whose star changed since their last visit (see
//   mixed_passes), on one vertex → element adjacency.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/quads/mixed_smoothing.h>

#include "pipeline/smoothing_support.h"
#include "quads/conversion.h"

#include "core/huge_pages.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace afd
{
  namespace
  {
    // Vertex → element adjacency of a mixed mesh as CSR arrays (elements e < n_t are
    // triangles, e ≥ n_t quads) and the vertices that never move: flagged boundary
    // nodes and the mesh border (edges of one element only).
    struct MixedAdjacency : detail::VertexElements
    {
      std::vector<std::uint8_t> fixed;

      // `boundary` (sorted edge keys), if given, are the edges of the mesh's true
      // boundary: a vertex on a border edge that is none of them is flagged in `cut`
      // (a sub-mesh's border inside the whole mesh).
      void build(const Mesh &mesh, const std::vector<std::uint64_t> *boundary = nullptr,
                 std::vector<std::uint8_t> *cut = nullptr)
      {
        VertexElements::build(mesh, true);
        const std::size_t nv = mesh.n_vertices();
        detail::assign_huge(fixed, nv, std::uint8_t(0));
        for (std::size_t v = 0; v < nv && v < mesh.vertex_flags.size(); ++v)
          fixed[v] = (mesh.vertex_flags[v] & vertex_boundary) ? 1 : 0;
        // A vertex is inside the mesh if its elements close a fan: each corner after
        // it in one element (edge v → b) is the corner before it in another (b → v).
        // An unmatched one is a border edge, and both its ends are fixed. Per vertex,
        // a comparison of its few neighbours: cheaper than looking each edge's twin up
        // among the elements of its first end, or sorting all edge keys. One that is
        // not on the true boundary is a cut.
        auto border_edge = [&](VertexId a, VertexId b) {
          fixed[a] = fixed[b] = 1;
          if (boundary && !std::binary_search(boundary->begin(), boundary->end(), edge_key(a, b)))
            (*cut)[a] = (*cut)[b] = 1;
        };
        VertexId next[32], prev[32];
        for (VertexId v = 0; v < nv; ++v)
          {
            const Index n = offset[v + 1] - offset[v];
            if (n == 0)
              continue;
            if (n > 32) // a star this large is left where it is
              {
                fixed[v] = 1;
                continue;
              }
            for (Index i = 0; i < n; ++i)
              {
                const Index e = list[offset[v] + i], m = n_corners(e);
                Index       k = 0;
                while (corner(mesh, e, k) != v)
                  ++k;
                next[i] = corner(mesh, e, (k + 1) % m);
                prev[i] = corner(mesh, e, (k + m - 1) % m);
              }
            // Match each next with an unused equal prev (swapped to the back).
            Index n_open = n;
            for (Index i = 0; i < n; ++i)
              {
                Index j = 0;
                while (j < n_open && prev[j] != next[i])
                  ++j;
                if (j < n_open)
                  {
                    std::swap(prev[j], prev[n_open - 1]);
                    --n_open;
                    continue;
                  }
                // v → next[i] has no twin: a border edge.
                border_edge(v, next[i]);
              }
            // The prevs left: border edges prev → v (seen from prev's side too).
            for (Index j = 0; j < n_open; ++j)
              border_edge(v, prev[j]);
          }
      }
    };

    // The star of one vertex, copied once: for each element the corners after the
    // vertex, counter-clockwise — b (next), o (opposite, quads only), c (previous) — so
    // that trying positions touches no other memory. A quad's corner at o does not
    // depend on the vertex: its shape is computed once, when a move is first judged.
    struct MixedStar
    {
      struct Element
      {
        Point  b, o, c;
        bool   quad;
        double o_shape;         ///< the shape of the corner at o (quads), −1 if not strictly convex
        bool   limited = false; ///< a quad the merge's limit holds for (SmoothingOptions)
      };
      std::vector<Element> elements;

      // The shape of a quad corner with edges u, x (counter-clockwise from u to x):
      // 2·cross/(|u|²+|w|²) (1 for a square's, → 0 as it flattens or closes) or with
      // angle_only sin θ·|sin θ|; −1 if not strictly convex (exact orient2d near
      // round-off: the corner at `at` between `to_u` and `to_x`).
      static double corner_shape(Point at, Point to_u, Point to_x, bool angle_only)
      {
        const Point  u = to_u - at, x = to_x - at;
        const double c = cross(u, x), uu = dot(u, u), xx = dot(x, x);
        if (!(c > 1e-10 * (uu + xx)) && orient2d(to_x, at, to_u) <= 0)
          return -1.0;
        return angle_only ? c * std::abs(c) / (uu * xx) : 2 * c / (uu + xx);
      }

      void gather(const Mesh &mesh, const MixedAdjacency &adj, VertexId v,
                  const std::vector<std::uint8_t> &limited_quads)
      {
        elements.clear();
        const auto &pts = mesh.points;
        for (Index i = adj.offset[v]; i < adj.offset[v + 1]; ++i)
          {
            const Index e = adj.list[i];
            Element     el;
            if (e < adj.n_t)
              {
                const Index s = detail::corner_slot(mesh, e, v);
                el.b          = pts[mesh.triangles[next_triangle_slot(s)]];
                el.c          = pts[mesh.triangles[previous_triangle_slot(s)]];
                el.o          = el.b;
                el.quad = false, el.o_shape = 1.0;
              }
            else
              {
                const VertexId *q = &mesh.quads[4 * (e - adj.n_t)];
                const Index     k = q[0] == v ? 0 : (q[1] == v ? 1 : (q[2] == v ? 2 : 3));
                el.b = pts[q[(k + 1) % 4]], el.o = pts[q[(k + 2) % 4]], el.c = pts[q[(k + 3) % 4]];
                el.quad    = true;
                el.o_shape = 2.0; // computed by worst() when first needed
                el.limited = !limited_quads.empty() && limited_quads[e - adj.n_t];
              }
            elements.push_back(el);
          }
      }

      // Worst shape of the star with the vertex at p, −1 if an element inverts or a quad
      // is not strictly convex. Triangles by mean ratio; quads by their worst corner
      // (corner_shape; with `angle_only` the smallest sin θ), as gathered.
      double worst(Point p, bool angle_only)
      {
        double w = 1.0, w_quads = 1.0; // w_quads: sin θ·|sin θ| with angle_only
        for (Element &el : elements)
          {
            if (!el.quad)
              {
                const Point  u = el.b - p, x = el.c - p;
                const double c = cross(u, x);
                // Far above round-off the floating sign is right; near it, ask exactly.
                if (!(c > 1e-10 * (dot(u, u) + dot(x, x))) && orient2d(p, el.b, el.c) <= 0)
                  return -1.0;
                w = std::min(w, detail::mean_ratio(p, el.b, el.c));
                continue;
              }
            if (el.o_shape > 1.5) // the corner at o does not depend on p: once a gather
              el.o_shape = corner_shape(el.o, el.c, el.b, angle_only);
            const double s0 = corner_shape(p, el.b, el.c, angle_only),
                         s1 = corner_shape(el.b, el.o, p, angle_only),
                         s3 = corner_shape(el.c, p, el.o, angle_only);
            if (s0 < 0.0 || s1 < 0.0 || s3 < 0.0 || el.o_shape < 0.0)
              return -1.0;
            w_quads = std::min(w_quads, std::min(std::min(s0, s1), std::min(s3, el.o_shape)));
          }
        return std::min(w, angle_only ? std::sqrt(w_quads) : w_quads);
      }

      // False if moving the vertex from p to q takes a limited quad of the star that is
      // within the limit out of it (detail::quad_within, the merge's own test).
      bool keeps_limit(Point p, Point q, const detail::AngleLimit &limit, double max_quality) const
      {
        for (const Element &el : elements)
          if (el.limited && !detail::quad_within(q, el.b, el.o, el.c, limit, max_quality, true, nullptr) &&
              detail::quad_within(p, el.b, el.o, el.c, limit, max_quality, true, nullptr))
            return false;
        return true;
      }
    };

    // What a node's smoothing asks for: its move (target − position) and the length the
    // tolerance and the moves are measured in; ok = false leaves the node where it is.
    struct Proposal
    {
      Point  move{0.0, 0.0};
      double length = 0.0;
      bool   ok     = false;
    };

    // The passes shared by smooth_mixed and smooth_mixed_shapes: Gauss–Seidel over the
    // free vertices; `propose(star, p)` gives a node's move, which slides along a
    // straight segment where the node has a slide line, and is accepted, halved or
    // refused by the star's worst shape (`angle_only` as in MixedStar::worst; a shape
    // may get worse while it stays ≥ good_shape, with keep_worst_shape).
    //
    // Active set: a vertex is visited only if its star changed since its last visit
    // (it or a vertex of one of its elements moved; at first every vertex). The move
    // a visit computes depends on the star's positions alone, so a skipped visit would
    // have computed the same refusal or sub-tolerance move as the last one: the result
    // is that of visiting every vertex, bit for bit, for a fraction of the cost (after
    // the first pass most of a good mesh is at rest; only the nodes near defects,
    // boundaries and grading keep moving).
    template <class Propose>
    SmoothingReport mixed_passes(Mesh &mesh, const MixedAdjacency &adj,
                                 const std::vector<std::uint8_t> &fixed, const detail::SlideLines &slide,
                                 unsigned n_passes, const SmoothingOptions &options, bool angle_only,
                                 double good_shape, Propose propose)
    {
      SmoothingReport           report;
      const std::size_t         nv = mesh.n_vertices();
      std::vector<std::uint8_t> dirty;
      detail::assign_huge(dirty, nv, std::uint8_t(1));
      MixedStar star;
      // The quads the merge's limit holds for (none without a limit).
      const bool                limit_on = options.quad_max_angle_deviation_deg > 0.0;
      const detail::AngleLimit  limit(options.quad_max_angle_deviation_deg * (detail::pi / 180.0));
      std::vector<std::uint8_t> limited_quads;
      if (limit_on)
        {
          const auto &regions = options.quad_limit_regions;
          limited_quads.assign(mesh.n_quads(), regions.empty() ? 1 : 0);
          if (!regions.empty())
            for (std::size_t q = 0; q < mesh.n_quads() && q < mesh.quad_region.size(); ++q)
              limited_quads[q] = std::binary_search(regions.begin(), regions.end(), mesh.quad_region[q]);
        }
      for (unsigned pass = 0; pass < n_passes; ++pass)
        {
          double max_move = 0.0;
          for (VertexId v = 0; v < nv; ++v)
            {
              // Eight clean vertices at a time: after the first pass most are, and the
              // flags are scanned in every pass.
              if (v % 8 == 0 && v + 8 <= nv)
                {
                  std::uint64_t eight;
                  std::memcpy(&eight, &dirty[v], sizeof eight);
                  if (eight == 0)
                    {
                      v += 7;
                      continue;
                    }
                }
              if (!dirty[v] || fixed[v] || adj.offset[v] == adj.offset[v + 1])
                continue;
              dirty[v] = 0;
              star.gather(mesh, adj, v, limited_quads);
              const Point    p  = mesh.points[v];
              const Proposal pr = propose(star, p);
              if (!pr.ok)
                continue;
              Point target = pr.move;
              // A node already within the tolerance of its target is not worth judging.
              if (dot(target, target) < options.tolerance * options.tolerance * pr.length * pr.length)
                continue;
              if (const detail::Slide *sl = slide.of(v))
                target = detail::slide_target(*sl, mesh.points, p, target);
              double before = 2.0; // the star's worst now, computed when needed
              bool   moved = false, inverted = false;
              for (double step : {1.0, 0.5})
                {
                  const Point  q     = p + step * target;
                  const double after = star.worst(q, angle_only);
                  if (after < 0.0)
                    {
                      inverted = inverted || step == 1.0;
                      continue;
                    }
                  if (options.keep_worst_shape && after < good_shape && before > 1.0)
                    before = star.worst(p, angle_only);
                  if (options.keep_worst_shape && after < before && after < good_shape)
                    {
                      ++report.n_not_improving;
                      continue;
                    }
                  if (limit_on && !star.keeps_limit(p, q, limit, options.quad_max_quality))
                    {
                      ++report.n_not_improving;
                      continue;
                    }
                  mesh.points[v] = q;
                  max_move       = std::max(max_move, step * std::sqrt(dot(target, target)) / pr.length);
                  moved          = true;
                  break;
                }
              if (moved)
                for (Index i = adj.offset[v]; i < adj.offset[v + 1]; ++i)
                  for (Index e = adj.list[i], k = 0, n = adj.n_corners(e); k < n; ++k)
                    dirty[adj.corner(mesh, e, k)] = 1;
              else if (inverted)
                ++report.n_rejected;
            }
          ++report.iterations;
          report.last_max_move = max_move;
          if (max_move < options.tolerance)
            break;
        }
      return report;
    }

    // eq. (9) on a mixed mesh: the area-weighted mean of the element centroids, eqs.
    // (10)–(11); lengths the root mean square of the stars' first edges.
    SmoothingReport centroid_passes(Mesh &mesh, const MixedAdjacency &adj, const SmoothingOptions &options)
    {
      auto propose = [](const MixedStar &star, Point p) {
        Proposal pr;
        double   sum_area = 0.0, sum_length2 = 0.0;
        Point    sum{0.0, 0.0};
        for (const MixedStar::Element &el : star.elements)
          {
            const Point        corners[4] = {p, el.b, el.quad ? el.o : el.c, el.c};
            const AreaCentroid ac         = polygon_area_centroid(corners, el.quad ? 4 : 3);
            sum_area += ac.area;
            sum = sum + ac.area * ac.centroid;
            sum_length2 += squared_distance(p, el.b);
          }
        if (!(sum_area > 0.0))
          return pr;
        pr.move   = (1.0 / sum_area) * sum - p;
        pr.length = std::sqrt(sum_length2 / static_cast<double>(star.elements.size()));
        pr.ok     = true;
        return pr;
      };
      return mixed_passes(mesh, adj, adj.fixed, detail::SlideLines{}, options.max_iterations, options, false,
                          0.8, propose);
    }

    // The shape passes (file comment): each element's ideal position of the node, their
    // mean; lengths the mean of the edges opposite the node.
    SmoothingReport shape_passes(Mesh &mesh, const MixedAdjacency &adj, unsigned n_passes,
                                 const SmoothingOptions &options, const detail::SlideLines &slide)
    {
      std::vector<std::uint8_t> fixed;
      detail::assign_huge(fixed, adj.fixed.size(), std::uint8_t(0));
      std::copy(adj.fixed.begin(), adj.fixed.end(), fixed.begin());
      for (VertexId v = 0; v < slide.index.size(); ++v)
        if (slide.of(v))
          fixed[v] = 0;
      constexpr double sqrt3 = 1.7320508075688772;
      // A quad's ideal node: this share of the parallelogram corner b + c − o (o the
      // opposite corner), the rest the square's. The square alone makes right angles but
      // ignores the quad's size and shrinks the edges around split triangles; the blend
      // keeps the edge lengths closer to h, and a larger share trades angles for
      // lengths.
      constexpr double parallelogram = 0.45;
      auto             propose       = [](const MixedStar &star, Point p) {
        Proposal pr;
        Point    sum{0.0, 0.0};
        double   sum_length = 0.0;
        for (const MixedStar::Element &el : star.elements)
          {
            const Point b = el.b - p, c = el.c - p, e = c - b;
            sum_length += std::sqrt(dot(e, e));
            if (!el.quad) // the apex of the equilateral triangle on b → c
              sum = sum + 0.5 * (b + c) + (0.5 * sqrt3) * Point{-e.y, e.x};
            else // the square's corner on the diagonal b → c, blended with the parallelogram's
              sum = sum + (1.0 - parallelogram) * (0.5 * (b + c) + 0.5 * Point{-e.y, e.x}) +
                    parallelogram * (b + c - (el.o - p));
          }
        const double count = static_cast<double>(star.elements.size());
        pr.length          = sum_length / count;
        pr.move            = (1.0 / count) * sum;
        pr.ok              = is_finite(pr.move) && pr.length > 0.0;
        return pr;
      };
      // A corner may get worse while it stays within 90° ± 37° (sin θ ≥ 0.8; for
      // triangles a mean ratio of 0.8, as in smooth()); below that, not worse than the
      // star's worst was.
      return mixed_passes(mesh, adj, fixed, slide, n_passes, options, true, 0.8, propose);
    }

    // Global → local vertex numbers of a sub-mesh, in order of first use, by open
    // addressing at most half full: a table the size of the sub-mesh, not of the mesh.
    class LocalNumbering
    {
    public:
      explicit LocalNumbering(std::size_t n_elements)
      {
        while (capacity_ < 2 * n_elements + 8)
          capacity_ *= 2, --shift_;
        key_.assign(capacity_, invalid_index);
        value_.resize(capacity_);
      }

      // The local number of v, numbered now if it has none.
      Index local(VertexId v)
      {
        std::size_t i = find(v);
        if (key_[i] == invalid_index)
          {
            if (2 * (global_.size() + 1) > capacity_) // grow: a star of many elements
              {
                std::vector<VertexId> old_key(2 * capacity_, invalid_index);
                old_key.swap(key_);
                value_.assign(2 * capacity_, 0);
                capacity_ *= 2, --shift_;
                for (Index l = 0; l < global_.size(); ++l)
                  {
                    const std::size_t j = find(global_[l]);
                    key_[j] = global_[l], value_[j] = l;
                  }
                i = find(v);
              }
            key_[i] = v, value_[i] = static_cast<Index>(global_.size());
            global_.push_back(v);
          }
        return value_[i];
      }
      // The local number of v, or invalid_index.
      Index local_of(VertexId v) const
      {
        const std::size_t i = find(v);
        return key_[i] == invalid_index ? invalid_index : value_[i];
      }
      // The global number of each local vertex.
      const std::vector<VertexId> &global() const { return global_; }

    private:
      std::size_t find(VertexId v) const
      {
        std::size_t i = static_cast<std::size_t>((v * std::uint64_t(0x9E3779B97F4A7C15)) >> shift_);
        while (key_[i] != invalid_index && key_[i] != v)
          i = (i + 1) & (capacity_ - 1);
        return i;
      }

      std::size_t           capacity_ = 64;
      unsigned              shift_    = 64 - 6; // 64 − log2(capacity): the hash's top bits index
      std::vector<VertexId> key_;
      std::vector<Index>    value_;
      std::vector<VertexId> global_;
    };

    // The listed triangles and quads of `mesh` as a mesh of their own (points and
    // flags), numbered by `numbering`.
    Mesh sub_mesh(const Mesh &mesh, const std::vector<Index> &quads, const std::vector<TriangleId> &triangles,
                  LocalNumbering &numbering)
    {
      Mesh sub;
      sub.triangles.reserve(3 * triangles.size());
      for (const TriangleId t : triangles)
        for (Index k = 0; k < 3; ++k)
          sub.triangles.push_back(numbering.local(mesh.triangles[3 * t + k]));
      sub.quads.reserve(4 * quads.size());
      for (const Index q : quads)
        for (Index k = 0; k < 4; ++k)
          sub.quads.push_back(numbering.local(mesh.quads[4 * q + k]));
      if (mesh.quad_region.size() == mesh.n_quads())
        for (const Index q : quads)
          sub.quad_region.push_back(mesh.quad_region[q]);
      const std::vector<VertexId> &global  = numbering.global();
      const std::size_t            n_local = global.size();
      sub.points.resize(n_local);
      sub.vertex_flags.assign(n_local, 0);
      for (std::size_t i = 0; i < n_local; ++i)
        {
          sub.points[i] = mesh.points[global[i]];
          if (global[i] < mesh.vertex_flags.size())
            sub.vertex_flags[i] = mesh.vertex_flags[global[i]];
        }
      return sub;
    }

    void add_report(SmoothingReport &into, const SmoothingReport &s)
    {
      into.iterations += s.iterations;
      into.last_max_move = s.last_max_move;
      into.n_rejected += s.n_rejected;
      into.n_not_improving += s.n_not_improving;
    }
  } // namespace

  SmoothingReport smooth_mixed(Mesh &mesh, const SmoothingOptions &options)
  {
    if (mesh.n_vertices() == 0 || mesh.n_triangles() + mesh.n_quads() == 0 || options.max_iterations == 0)
      return {};
    MixedAdjacency adj;
    adj.build(mesh);
    return centroid_passes(mesh, adj, options);
  }

  SmoothingReport smooth_mixed_shapes(Mesh &mesh, unsigned n_passes, const SmoothingOptions &options)
  {
    if (mesh.n_vertices() == 0 || n_passes == 0 || mesh.n_triangles() + mesh.n_quads() == 0)
      return {};
    MixedAdjacency adj;
    adj.build(mesh);
    return shape_passes(mesh, adj, n_passes, options,
                        options.slide_boundary ? detail::slide_lines(mesh) : detail::SlideLines{});
  }

  SmoothingReport smooth_mixed_all(Mesh &mesh, unsigned n_shape_passes, const SmoothingOptions &options)
  {
    SmoothingReport report;
    if (mesh.n_vertices() == 0 || mesh.n_triangles() + mesh.n_quads() == 0 ||
        (options.max_iterations == 0 && n_shape_passes == 0))
      return report;
    MixedAdjacency adj;
    adj.build(mesh);
    if (options.max_iterations > 0)
      report = centroid_passes(mesh, adj, options);
    if (n_shape_passes > 0)
      add_report(report,
                 shape_passes(mesh, adj, n_shape_passes, options,
                              options.slide_boundary ? detail::slide_lines(mesh) : detail::SlideLines{}));
    return report;
  }

  SmoothingReport smooth_mixed_region(Mesh &mesh, const std::vector<Index> &quads,
                                      const std::vector<TriangleId> &triangles, unsigned n_shape_passes,
                                      const SmoothingOptions &options)
  {
    SmoothingReport report;
    if (quads.size() + triangles.size() == 0 || (options.max_iterations == 0 && n_shape_passes == 0))
      return report;
    LocalNumbering    numbering(quads.size() + triangles.size());
    Mesh              sub      = sub_mesh(mesh, quads, triangles, numbering);
    const std::size_t n_local  = sub.points.size();
    auto              local_of = [&](VertexId v) { return numbering.local_of(v); };
    // The true boundary among the sub-mesh's edges: its border elsewhere is a cut,
    // whose vertices have elements outside and never move (nor slide).
    std::vector<std::uint64_t> boundary;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      if (const Index a = local_of(e.a), b = local_of(e.b); a != invalid_index && b != invalid_index)
        boundary.push_back(edge_key(a, b));
    std::sort(boundary.begin(), boundary.end());
    std::vector<std::uint8_t> cut(n_local, 0);
    MixedAdjacency            adj;
    adj.build(sub, &boundary, &cut);
    detail::SlideLines slide =
        options.slide_boundary ? detail::slide_lines(mesh, local_of, n_local) : detail::SlideLines{};
    for (std::size_t v = 0; v < slide.index.size(); ++v)
      if (cut[v])
        slide.index[v] = invalid_index;
    if (options.max_iterations > 0)
      report = centroid_passes(sub, adj, options);
    if (n_shape_passes > 0)
      add_report(report, shape_passes(sub, adj, n_shape_passes, options, slide));
    for (std::size_t i = 0; i < n_local; ++i)
      mesh.points[numbering.global()[i]] = sub.points[i];
    return report;
  }
} // namespace afd
