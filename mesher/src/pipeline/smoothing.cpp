// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Stage 5 of the pipeline: smoothing (the paper's §5).
//
// Reference: El-Hamalawi §5, the centroid smoothing of Sezer and Zeid with slight
// modifications: every interior node moves to the area-weighted mean of the centroids
// of its elements, eq. (9), with the polygon area of eq. (10) and centroid of eq. (11);
// repeated until the nodes barely move (three to four passes sufficed in the paper).
//
// Specificities of this implementation:
// - Gauss–Seidel: a node sees its neighbours' new positions at once.
// - A move is accepted only if every element around the node stays positively
//   oriented (exact orient2d) and no element becomes a sliver that it was not already
//   (area ≥ min(old smallest area, 1 % of the squared mean edge length)); otherwise the
//   half move is tried, then the node is left where it is and counted as rejected.
//   The centroid of a non-convex star can lie outside its kernel, so this does happen.
// - By default (keep_worst_shape) a move must also not make the worst triangle of the
//   star worse, unless it stays good (mean ratio 4√3·A/Σl² ≥ 0.8; cheaper than f_T):
//   on graded meshes the plain area-weighted centroid drifts nodes towards the larger
//   elements, and after three or four passes the minimum angle drops again.
// - Vertices flagged vertex_boundary, and defensively any vertex on a constrained
//   edge or on the border of the mesh, never move.
// - After the passes of eq. (9), `equilateral_iterations` passes move each node to the
//   mean of the apexes of the equilateral triangles on the edges opposite it in its
//   star (the "ideal point" of each element): f_T measures exactly the departure from
//   equilateral, and these targets follow the local size without drifting.
// - Between passes, Lawson flips of the unconstrained interior edges restore the
//   (constrained) Delaunay property that moving the nodes may have broken; an explicit
//   stack replaces recursion.
// - After the passes, a topological clean-up (with `flips`): edge flips that bring the
//   number of triangles at each vertex towards six (Frey and Borouchaki 1999), then
//   equilateral passes over the nodes near the flips only. Smoothing alone cannot move
//   a five–seven defect pair out of a lattice; on the plate with two holes this takes
//   mean f_T from 0.075 to 0.070 (benchmarks/quality_vs_gmsh.py). The result is then no
//   longer Delaunay at those edges.
// - The vertex → triangle adjacency is held as CSR arrays (detail::VertexElements,
//   shared with the mixed smoothing), rebuilt after a pass whose flips changed it.
// - The smoothing of mixed meshes after the quad conversion (stage 7) is in
//   quads/mixed_smoothing.cpp; it shares the slide lines and the adjacency above.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/pipeline/smoothing.h>

#include "pipeline/smoothing_support.h"

#include "core/huge_pages.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace afd
{
  namespace
  {
    // A star triangle (v, b, c): the two other vertices, counter-clockwise.
    struct StarTriangle
    {
      VertexId b, c;
    };

    // Vertices that must not move: input segments and the border of the mesh.
    std::vector<std::uint8_t> fixed_vertices(const Mesh &mesh)
    {
      const std::size_t         nv = mesh.n_vertices();
      std::vector<std::uint8_t> fixed(nv, 0);
      for (std::size_t v = 0; v < nv && v < mesh.vertex_flags.size(); ++v)
        fixed[v] = (mesh.vertex_flags[v] & vertex_boundary) ? 1 : 0;
      const bool has_constraints = mesh.constrained_edge.size() == mesh.triangles.size();
      for (Index i = 0; i < mesh.triangles.size(); ++i)
        if (mesh.neighbors[i] == invalid_index || (has_constraints && mesh.constrained_edge[i]))
          {
            fixed[mesh.triangles[i]]                     = 1;
            fixed[mesh.triangles[next_triangle_slot(i)]] = 1;
          }
      return fixed;
    }

  } // namespace

  namespace detail
  {
    void VertexElements::build(const Mesh &mesh, bool with_quads)
    {
      const std::size_t nv = mesh.n_vertices(), n_q = with_quads ? mesh.n_quads() : 0;
      n_t = mesh.n_triangles();
      detail::assign_huge(offset, nv + 1, Index(0));
      detail::assign_huge(list, mesh.triangles.size() + 4 * n_q, Index(0));
      for (const VertexId v : mesh.triangles)
        ++offset[v + 1];
      for (Index i = 0; i < 4 * n_q; ++i)
        ++offset[mesh.quads[i] + 1];
      for (std::size_t v = 0; v < nv; ++v)
        offset[v + 1] += offset[v];
      // Fill with a moving cursor per vertex (offset[v] is restored afterwards).
      for (Index e = 0; e < n_t + n_q; ++e)
        for (Index k = 0; k < n_corners(e); ++k)
          list[offset[corner(mesh, e, k)]++] = e;
      for (std::size_t v = nv; v > 0; --v)
        offset[v] = offset[v - 1];
      offset[0] = 0;
    }

    SlideLines slide_lines(const Mesh &mesh, const std::function<VertexId(VertexId)> &loc, std::size_t nv)
    {
      SlideLines slide;
      if (mesh.boundary_edges.empty() || mesh.vertex_flags.size() != mesh.n_vertices())
        return slide;
      detail::assign_huge(slide.index, nv, invalid_index);
      // The local vertices on boundary edges, numbered c = 0, 1, … (index[v] holds c
      // until the end): their per-vertex counts then take the size of the boundary,
      // not of the mesh.
      std::vector<VertexId> on_boundary;
      for (const BoundaryEdge &e : mesh.boundary_edges)
        for (const VertexId g : {e.a, e.b})
          if (const VertexId v = loc(g); v != invalid_index && slide.index[v] == invalid_index)
            {
              slide.index[v] = static_cast<Index>(on_boundary.size());
              on_boundary.push_back(v);
            }
      const std::size_t nb    = on_boundary.size();
      SegmentId         n_seg = 0;
      for (const BoundaryEdge &e : mesh.boundary_edges)
        n_seg = std::max(n_seg, e.segment + 1);
      // The two input end points of each segment's chain.
      std::vector<Point>        end(2 * static_cast<std::size_t>(n_seg));
      std::vector<std::uint8_t> n_end(n_seg, 0);
      std::vector<std::uint8_t> degree(nb, 0);
      std::vector<SegmentId>    seg(nb, invalid_index);
      std::vector<std::uint8_t> mixed(nb, 0);
      std::vector<Index>        line_of(nb, invalid_index);
      for (const BoundaryEdge &e : mesh.boundary_edges)
        for (VertexId g : {e.a, e.b})
          {
            if (mesh.vertex_flags[g] & vertex_input)
              {
                if (n_end[e.segment] < 2)
                  end[2 * e.segment + n_end[e.segment]] = mesh.points[g];
                ++n_end[e.segment];
              }
            const VertexId v = loc(g);
            if (v == invalid_index)
              continue;
            const Index c = slide.index[v];
            degree[c]     = static_cast<std::uint8_t>(std::min(degree[c] + 1, 3));
            if (seg[c] != invalid_index && seg[c] != e.segment)
              mixed[c] = 1;
            seg[c] = e.segment;
          }
      for (const BoundaryEdge &e : mesh.boundary_edges)
        for (int side = 0; side < 2; ++side)
          {
            const VertexId g = side == 0 ? e.a : e.b, v = loc(g), other = loc(side == 0 ? e.b : e.a);
            if (v == invalid_index)
              continue;
            const Index c = slide.index[v];
            if (degree[c] != 2 || mixed[c] || (mesh.vertex_flags[g] & vertex_input) ||
                n_end[e.segment] != 2 ||
                (!mesh.vertex_curve.empty() && mesh.vertex_curve[g] != invalid_index))
              continue;
            if (other == invalid_index)
              {
                degree[c] = 3; // its neighbour is not local: no slide
                if (line_of[c] != invalid_index)
                  slide.lines[line_of[c]].b = invalid_index;
                continue;
              }
            if (line_of[c] == invalid_index)
              {
                line_of[c] = static_cast<Index>(slide.lines.size());
                slide.lines.emplace_back();
              }
            Slide &sl                             = slide.lines[line_of[c]];
            sl.p0                                 = end[2 * e.segment];
            sl.d                                  = end[2 * e.segment + 1] - end[2 * e.segment];
            (sl.a == invalid_index ? sl.a : sl.b) = other;
          }
      for (Index c = 0; c < nb; ++c)
        slide.index[on_boundary[c]] =
            line_of[c] != invalid_index && slide.lines[line_of[c]].b != invalid_index ? line_of[c]
                                                                                      : invalid_index;
      return slide;
    }

    SlideLines slide_lines(const Mesh &mesh)
    {
      return slide_lines(
          mesh, [](VertexId v) { return v; }, mesh.n_vertices());
    }

    Point slide_target(const Slide &sl, const std::vector<Point> &pts, Point p, Point target)
    {
      const double dd = dot(sl.d, sl.d);
      const double ta = dot(pts[sl.a] - sl.p0, sl.d) / dd, tb = dot(pts[sl.b] - sl.p0, sl.d) / dd;
      const double lo = std::min(ta, tb), hi = std::max(ta, tb), margin = 0.25 * (hi - lo);
      const double t = std::clamp(dot(p + target - sl.p0, sl.d) / dd, lo + margin, hi - margin);
      return sl.p0 + t * sl.d - p;
    }
  } // namespace detail

  AreaCentroid polygon_area_centroid(const Point *vertices, std::size_t n)
  {
    // Relative to the first vertex: the sums then do not cancel digits far from the
    // origin.
    const Point o          = vertices[0];
    double      twice_area = 0.0, cx = 0.0, cy = 0.0;
    for (std::size_t k = 0; k < n; ++k)
      {
        const Point p = vertices[k] - o, q = vertices[k + 1 == n ? 0 : k + 1] - o;
        // eq. (10)
        twice_area += (p.x - q.x) * (p.y + q.y);
        // eq. (11), signs as for counter-clockwise vertices (Green's theorem on x dA and
        // y dA).
        cx += (q.y - p.y) * (p.x * (p.x + q.x) + q.x * q.x);
        cy -= (q.x - p.x) * (p.y * (p.y + q.y) + q.y * q.y);
      }
    AreaCentroid r;
    r.area     = 0.5 * twice_area;
    r.centroid = o + Point{cx / (3.0 * twice_area), cy / (3.0 * twice_area)};
    return r;
  }

  std::size_t flip_to_delaunay(Mesh &mesh)
  {
    const std::size_t n_half = mesh.triangles.size();
    AFD_ASSERT(mesh.neighbors.size() == n_half);
    if (mesh.constrained_edge.size() != n_half)
      mesh.constrained_edge.resize(n_half, 0);
    const bool  has_regions = mesh.triangle_region.size() == mesh.n_triangles();
    auto       &tri         = mesh.triangles;
    auto       &nb          = mesh.neighbors;
    auto       &con         = mesh.constrained_edge;
    const auto &pts         = mesh.points;

    // Every interior edge once (seen from its lower triangle); flips push the four
    // edges around the new diagonal. Slots are reused by flips, so a stale entry
    // just names some edge to check again: harmless.
    std::vector<Index> stack;
    stack.reserve(n_half / 2);
    for (Index i = 0; i < n_half; ++i)
      if (nb[i] != invalid_index && i / 3 < nb[i] && !con[i])
        stack.push_back(i);

    std::size_t n_flips = 0;
    while (!stack.empty())
      {
        const Index i = stack.back();
        stack.pop_back();
        const TriangleId t = i / 3, u = nb[i];
        if (u == invalid_index || con[i] ||
            (has_regions && mesh.triangle_region[t] != mesh.triangle_region[u]))
          continue;
        const VertexId a = tri[i], b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
        // u's slot j of the edge b → a.
        const Index j = detail::opposite_slot(mesh, u, a, b);
        AFD_ASSERT(j < 3 * u + 3);
        if (j == 3 * u + 3)
          continue;
        const VertexId d = tri[previous_triangle_slot(j)];
        // Lawson's criterion: d inside the circumcircle of abc (strictly, so
        // co-circular points never flip back and forth).
        if (incircle(pts[a], pts[b], pts[c], pts[d]) <= 0)
          continue;
        // The quad is convex whenever the criterion holds for two positive triangles;
        // checked anyway because the input may contain inverted triangles.
        if (orient2d(pts[c], pts[a], pts[d]) <= 0 || orient2d(pts[d], pts[b], pts[c]) <= 0)
          continue;

        // t = (c, a, d), u = (d, b, c): the new diagonal is edge 2 of both.
        detail::flip_edge(mesh, i, j);
        ++n_flips;
        stack.push_back(3 * t);
        stack.push_back(3 * t + 1);
        stack.push_back(3 * u);
        stack.push_back(3 * u + 1);
      }
    return n_flips;
  }

  namespace
  {
    // A moved node may not leave a triangle smaller than this fraction of the squared
    // mean edge length, unless the star already had one (equilateral: 0.433).
    constexpr double sliver_fraction = 0.01;
    // keep_worst_shape: a triangle may get worse while its mean ratio stays at least
    // this (0.866 is the right isosceles triangle, 0.8 a 40°–70°–70° one); below it, not
    // worse than the star's worst was. A strict guard (1.0) refuses many moves on a
    // perturbed grid and stalls the smoothing there.
    constexpr double good_shape = 0.8;
    constexpr double sqrt3      = 1.7320508075688772;

    // What a trial position does to a node's star.
    enum class Verdict
    {
      accept,
      inverts,
      worse
    };

    // The star of one node of smooth(), with the sums of eq. (9) in coordinates relative
    // to the node: Σ A_j P_cj / Σ A_j, with A_j from eq. (10) and P_cj from eq. (11),
    // which for a triangle is its vertex mean.
    struct TriangleStar
    {
      std::vector<StarTriangle> triangles; // scratch, reused for every vertex
      Point                     p;
      double                    sum_area = 0.0, sum_length2 = 0.0, min_area = 0.0;
      Point                     sum_moment{0.0, 0.0};
      double                    mean_length = 0.0, floor_area = 0.0, den_scale = 0.0;
      double                    worst_shape = -1.0; // < 0 until current_worst() computes it

      // The star of v and its sums; false if v has no triangle.
      bool gather(const Mesh &mesh, const detail::VertexElements &adjacency, VertexId v)
      {
        const auto &pts = mesh.points;
        p               = pts[v];
        triangles.clear();
        sum_area = 0.0, sum_length2 = 0.0, min_area = 0.0;
        sum_moment = Point{0.0, 0.0};
        for (Index s = adjacency.offset[v]; s < adjacency.offset[v + 1]; ++s)
          {
            const Index    i = detail::corner_slot(mesh, adjacency.list[s], v);
            const VertexId b = mesh.triangles[next_triangle_slot(i)],
                           c = mesh.triangles[previous_triangle_slot(i)];
            triangles.push_back({b, c});
            const Point  pb = pts[b] - p, pc = pts[c] - p;
            const double area = 0.5 * cross(pb, pc);
            sum_area += area;
            sum_moment = sum_moment + (area / 3.0) * (pb + pc);
            sum_length2 += dot(pb, pb) + dot(pc, pc);
            min_area = triangles.size() == 1 ? area : std::min(min_area, area);
          }
        if (triangles.empty())
          return false;
        // The root mean square of the star's edge lengths: one square root per node.
        mean_length = std::sqrt(sum_length2 / (2.0 * static_cast<double>(triangles.size())));
        floor_area  = std::min(min_area, sliver_fraction * mean_length * mean_length);
        den_scale   = mean_length * mean_length;
        worst_shape = -1.0;
        return true;
      }

      // eq. (9): the move to the area-weighted centroid.
      Point centroid_target() const { return Point{sum_moment.x / sum_area, sum_moment.y / sum_area}; }

      // Equilateral targets: each element (p, b, c) asks for the apex of the equilateral
      // triangle on its edge b → c; the move to their mean. Size-adaptive by
      // construction, so it does not drift on graded meshes.
      Point equilateral_target(const std::vector<Point> &pts) const
      {
        Point sum{0.0, 0.0};
        for (const StarTriangle &st : triangles)
          {
            const Point b = pts[st.b] - p, c = pts[st.c] - p, e = c - b;
            sum = sum + 0.5 * (b + c) + (0.5 * sqrt3) * Point{-e.y, e.x};
          }
        return (1.0 / static_cast<double>(triangles.size())) * sum;
      }

      // The worst shape (mean ratio) of the star now, computed only when a moved
      // triangle falls below good_shape: most moves never need it.
      double current_worst(const std::vector<Point> &pts)
      {
        if (worst_shape < 0.0)
          {
            worst_shape = 1.0;
            for (const StarTriangle &st : triangles)
              worst_shape = std::min(worst_shape, detail::mean_ratio(p, pts[st.b], pts[st.c]));
          }
        return worst_shape;
      }

      // The star with the node at q: a sliver or an inverted triangle, or (with
      // keep_worst_shape) a triangle worse than both good_shape and the worst now.
      Verdict judge(const std::vector<Point> &pts, Point q, bool keep_worst_shape)
      {
        bool worse = false;
        for (const StarTriangle &st : triangles)
          {
            const Point  u = pts[st.b] - q, w = pts[st.c] - q, e = pts[st.c] - pts[st.b];
            const double twice_area = cross(u, w);
            if (0.5 * twice_area < floor_area)
              return Verdict::inverts;
            // Far above round-off the floating sign is right; near it, ask exactly.
            if (twice_area < 1e-10 * den_scale && orient2d(q, pts[st.b], pts[st.c]) <= 0)
              return Verdict::inverts;
            if (keep_worst_shape && !worse)
              {
                // mean ratio < min(good_shape, worst now), without dividing
                const double num = 2 * sqrt3 * twice_area, den = dot(u, u) + dot(w, w) + dot(e, e);
                worse = num < good_shape * den && num < current_worst(pts) * den;
              }
          }
        return worse ? Verdict::worse : Verdict::accept;
      }
    };

    // One pass of smooth(), Gauss–Seidel over the free nodes: each moves to its target
    // (eq. (9), or the equilateral one), sliding along its segment if it has a slide
    // line, the whole move or half of it, or not at all if both are refused.
    // @return the largest move relative to the mean edge length of its star.
    double smoothing_pass(Mesh &mesh, const detail::VertexElements &adjacency,
                          const std::vector<std::uint8_t> &fixed, const detail::SlideLines &slide,
                          bool equilateral, const SmoothingOptions &options, TriangleStar &star,
                          SmoothingReport &report, const std::vector<VertexId> *only = nullptr,
                          ProgressTicker *tick = nullptr)
    {
      auto             &pts      = mesh.points;
      double            max_move = 0.0;
      const std::size_t n        = only ? only->size() : mesh.n_vertices();
      for (std::size_t k = 0; k < n; ++k)
        {
          if (tick)
            (*tick)(k);
          const VertexId v = only ? (*only)[k] : static_cast<VertexId>(k);
          if (fixed[v] || !star.gather(mesh, adjacency, v))
            continue;
          const Point p      = star.p;
          Point       target = equilateral ? star.equilateral_target(pts) : star.centroid_target();
          if (!is_finite(target))
            {
              ++report.n_rejected;
              continue;
            }
          // A node inside a straight input segment slides along it.
          if (const detail::Slide *sl = slide.of(v))
            target = detail::slide_target(*sl, pts, p, target);
          Point         moved = target;
          const Verdict full  = star.judge(pts, p + moved, options.keep_worst_shape);
          if (full != Verdict::accept)
            {
              moved = 0.5 * target;
              if (star.judge(pts, p + moved, options.keep_worst_shape) != Verdict::accept)
                {
                  ++(full == Verdict::inverts ? report.n_rejected : report.n_not_improving);
                  continue;
                }
            }
          pts[v]   = p + moved;
          max_move = std::max(max_move, std::sqrt(dot(moved, moved)) / star.mean_length);
        }
      return max_move;
    }

    // The topological clean-up after the smoothing passes (SmoothingOptions::flips):
    // rounds of valence flips, each followed by equilateral passes over the nodes within
    // two edges of a flip. More rounds, passes or a looser shape bound measured no
    // better on the examples (the flips die out in two rounds; 0.3 or 0.45 instead of
    // 0.6 lowers fig18_curved's minimum angle by 1.7°, 0.8 forbids most flips).
    constexpr unsigned valence_rounds    = 2;
    constexpr unsigned valence_passes    = 8;
    constexpr double   valence_min_shape = 0.6;

    // The topological clean-up: flips of unconstrained interior edges that bring the
    // numbers of triangles at their four vertices closer to the ideal ones, six inside
    // and the vertex's angle over 60° on the border of the mesh (Frey and Borouchaki,
    // "Surface mesh quality evaluation", 1999, §4: valence relaxation by edge swaps).
    // Smoothing cannot remove a node with five or seven neighbours from a lattice, and
    // the Delaunay flips keep such pairs wherever the front left them. Flipping a → b to
    // c → d changes the excess e = n − ideal by −1 at a and b and +1 at c and d, so
    // Σ e² falls exactly when e_a + e_b − e_c − e_d > 2. A flip must keep the quad's two
    // triangles positive (exact orient2d) and their worse mean ratio at least
    // min(min_shape, the worse of the two before). `touched` gets the four
    // vertices of every flip.
    std::size_t flip_towards_valence(Mesh &mesh, const std::vector<std::int8_t> &ideal,
                                     std::vector<int> &count, double min_shape,
                                     std::vector<VertexId> &touched)
    {
      const std::size_t n_half      = mesh.triangles.size();
      const bool        has_regions = mesh.triangle_region.size() == mesh.n_triangles();
      const auto       &tri         = mesh.triangles;
      const auto       &nb          = mesh.neighbors;
      const auto       &con         = mesh.constrained_edge;
      const auto       &pts         = mesh.points;
      std::size_t       n_flips     = 0;
      for (Index i = 0; i < n_half; ++i)
        {
          const TriangleId t = i / 3, u = nb[i];
          if (u == invalid_index || t > u || con[i] ||
              (has_regions && mesh.triangle_region[t] != mesh.triangle_region[u]))
            continue;
          const VertexId a = tri[i], b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
          // Integer test first: almost every edge of a lattice fails it.
          const int gain_ab = count[a] - ideal[a] + count[b] - ideal[b];
          if (gain_ab <= 1)
            continue;
          const Index j = detail::opposite_slot(mesh, u, a, b);
          if (j == 3 * u + 3)
            continue;
          const VertexId d = tri[previous_triangle_slot(j)];
          if (gain_ab - (count[c] - ideal[c]) - (count[d] - ideal[d]) <= 2)
            continue;
          if (orient2d(pts[c], pts[a], pts[d]) <= 0 || orient2d(pts[d], pts[b], pts[c]) <= 0)
            continue;
          const double before = std::min(detail::mean_ratio(pts[a], pts[b], pts[c]),
                                         detail::mean_ratio(pts[b], pts[a], pts[d]));
          const double after  = std::min(detail::mean_ratio(pts[c], pts[a], pts[d]),
                                         detail::mean_ratio(pts[d], pts[b], pts[c]));
          if (after < std::min(min_shape, before))
            continue;
          detail::flip_edge(mesh, i, j);
          --count[a], --count[b], ++count[c], ++count[d];
          touched.insert(touched.end(), {a, b, c, d});
          ++n_flips;
        }
      return n_flips;
    }

    // The ideal number of triangles at each vertex: six inside, round(angle / 60°) (at
    // least one) on the border of the mesh, where the angle is that of the domain.
    std::vector<std::int8_t> ideal_triangle_counts(const Mesh &mesh, const detail::VertexElements &adjacency)
    {
      const std::size_t        nv = mesh.n_vertices();
      std::vector<std::int8_t> ideal(nv, 6);
      for (Index i = 0; i < mesh.triangles.size(); ++i)
        if (mesh.neighbors[i] == invalid_index)
          for (const VertexId v : {mesh.triangles[i], mesh.triangles[next_triangle_slot(i)]})
            {
              if (ideal[v] != 6)
                continue;
              double angle = 0.0;
              for (Index s = adjacency.offset[v]; s < adjacency.offset[v + 1]; ++s)
                {
                  const Index k = detail::corner_slot(mesh, adjacency.list[s], v);
                  const Point p = mesh.points[v], q = mesh.points[mesh.triangles[next_triangle_slot(k)]] - p,
                              r = mesh.points[mesh.triangles[previous_triangle_slot(k)]] - p;
                  angle += std::atan2(std::abs(cross(q, r)), dot(q, r));
                }
              // (6 marks "not yet computed" only for interior vertices, whose angle is 2π.)
              ideal[v] = static_cast<std::int8_t>(
                  std::clamp(std::lround(angle / (3.14159265358979323846 / 3.0)), 1L, 5L));
            }
      return ideal;
    }
  } // namespace

  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options)
  {
    return smooth(mesh, options, true);
  }

  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options, bool clean_up_topology,
                         const StageProgress &progress)
  {
    SmoothingReport report;
    if (mesh.neighbors.size() != mesh.triangles.size())
      compute_neighbors(mesh);
    std::vector<std::uint8_t> fixed = fixed_vertices(mesh);
    const detail::SlideLines  slide =
        options.slide_boundary ? detail::slide_lines(mesh) : detail::SlideLines{};
    for (VertexId v = 0; v < slide.index.size(); ++v)
      if (slide.of(v))
        fixed[v] = 0;

    detail::VertexElements adjacency;
    TriangleStar           star;
    star.triangles.reserve(16);
    bool           topology_changed = true;
    const unsigned n_passes         = options.max_iterations + options.equilateral_iterations;
    // Once a flip pass changes almost nothing, the intermediate ones are skipped (the
    // last pass still flips): a flip pass tests every edge and costs about as much as a
    // smoothing pass, and after the first passes the moves rarely break the Delaunay
    // property ("almost nothing": fewer flips than 1/2000 of the triangles).
    bool few_flips = false;
    // Progress: each pass an equal share (its flips included), the clean-up one more.
    const double share = 1.0 / (n_passes + 1.0);
    for (unsigned pass = 0; pass < n_passes; ++pass)
      {
        if (topology_changed) // only flips change the adjacency
          adjacency.build(mesh, false);
        topology_changed = false;
        ProgressTicker tick(progress, static_cast<double>(mesh.n_vertices()), pass * share,
                            (pass + 1) * share);
        const double max_move = smoothing_pass(mesh, adjacency, fixed, slide, pass >= options.max_iterations,
                                               options, star, report, nullptr, &tick);
        ++report.iterations;
        report.last_max_move = max_move;
        // Flips after every other pass and after the last: moves are small after the
        // first passes, and a flip pass costs as much as a smoothing pass.
        const bool last_pass = pass + 1 == n_passes ||
                               (pass + 1 == options.max_iterations && options.equilateral_iterations == 0);
        if (options.flips && ((pass % 2 == 0 && !few_flips) || last_pass))
          {
            const std::size_t n_flips = flip_to_delaunay(mesh);
            report.n_flips += n_flips;
            topology_changed = n_flips > 0;
            few_flips        = pass > 0 && n_flips * 2000 < mesh.n_triangles();
          }
        if (max_move < options.tolerance)
          {
            if (pass >= options.max_iterations)
              break;
            pass = options.max_iterations - 1; // on to the equilateral passes, if any
          }
      }

    // The topological clean-up, then equilateral passes over the nodes within two
    // edges of a flip (the rest of the mesh is where it was). No Delaunay flips after
    // it: they would undo the valence flips.
    if (progress)
      progress(n_passes * share);
    if (options.flips && clean_up_topology && mesh.n_triangles() > 0)
      {
        if (topology_changed)
          adjacency.build(mesh, false);
        topology_changed                     = false;
        const std::vector<std::int8_t> ideal = ideal_triangle_counts(mesh, adjacency);
        std::vector<int>               count(mesh.n_vertices());
        for (VertexId v = 0; v < mesh.n_vertices(); ++v)
          count[v] = static_cast<int>(adjacency.offset[v + 1] - adjacency.offset[v]);
        std::vector<VertexId>     touched, active;
        std::vector<std::uint8_t> mark(mesh.n_vertices(), 0);
        for (unsigned round = 0; round < valence_rounds; ++round)
          {
            touched.clear();
            const std::size_t n_flips = flip_towards_valence(mesh, ideal, count, valence_min_shape, touched);
            report.n_valence_flips += n_flips;
            if (n_flips == 0)
              break;
            adjacency.build(mesh, false);
            // The flips' vertices and two rings around them.
            active.clear();
            for (const VertexId v : touched)
              if (!mark[v])
                mark[v] = 1, active.push_back(v);
            for (int ring = 0; ring < 2; ++ring)
              for (std::size_t k = 0, n = active.size(); k < n; ++k)
                for (Index s = adjacency.offset[active[k]]; s < adjacency.offset[active[k] + 1]; ++s)
                  for (int c = 0; c < 3; ++c)
                    if (const VertexId w = mesh.triangles[3 * adjacency.list[s] + c]; !mark[w])
                      mark[w] = 1, active.push_back(w);
            std::sort(active.begin(), active.end()); // memory order
            for (const VertexId v : active)
              mark[v] = 0;
            for (unsigned pass = 0; pass < valence_passes; ++pass)
              if (smoothing_pass(mesh, adjacency, fixed, slide, true, options, star, report, &active) <
                  options.tolerance)
                break;
          }
      }
    return report;
  }
} // namespace afd
