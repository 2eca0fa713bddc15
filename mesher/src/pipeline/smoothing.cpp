// Stage 6 of the paper's Figure 1: smoothing (§5).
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
//   on graded meshes the plain
//   area-weighted centroid drifts nodes towards the larger elements, and after three or
//   four passes the minimum angle drops again (measured on the tunnel example: 22.9° →
//   18.2° after 8 passes without the guard, 23.4° with it).
// - Vertices flagged vertex_boundary, and defensively any vertex on a constrained
//   edge or on the border of the mesh, never move.
// - After the passes of eq. (9), `equilateral_iterations` passes move each node to the
//   mean of the apexes of the equilateral triangles on the edges opposite it in its
//   star (the "ideal point" of each element): f_T measures exactly the departure from
//   equilateral, and these targets follow the local size without drifting.
// - Between passes, Lawson flips of the unconstrained interior edges restore the
//   (constrained) Delaunay property that moving the nodes may have broken; an explicit
//   stack replaces recursion.
// - The vertex → triangle adjacency is held as CSR arrays, rebuilt once per pass
//   because the flips change it.
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/smoothing.h>

#include "core/huge_pages.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace afd
{
  namespace
  {
    inline Index next3(Index k)
    {
      return k == 2 ? 0 : k + 1;
    }
    inline Index prev3(Index k)
    {
      return k == 0 ? 2 : k - 1;
    }

    // Mean ratio 4√3·A / Σ l² of triangle abc: 1 for the equilateral, → 0 for slivers.
    // A cheap stand-in for f_T (no trigonometry) to compare shapes.
    inline double mean_ratio(Point a, Point b, Point c)
    {
      const Point u = b - a, v = c - a, w = c - b;
      return 2 * 1.7320508075688772 * cross(u, v) / (dot(u, u) + dot(v, v) + dot(w, w));
    }

    // The corner of triangle t that is vertex v.
    inline Index tri_local_index(const Mesh &mesh, TriangleId t, VertexId v)
    {
      const VertexId *corner = &mesh.triangles[3 * t];
      return corner[0] == v ? 0 : (corner[1] == v ? 1 : 2);
    }

    // CSR vertex → triangles: the triangles of v are list[offset[v] .. offset[v+1]).
    struct VertexTriangles
    {
      std::vector<Index>      offset;
      std::vector<TriangleId> list;

      void build(const Mesh &mesh)
      {
        const std::size_t nv = mesh.n_vertices(), n_half = mesh.triangles.size();
        offset.assign(nv + 1, 0);
        for (const VertexId v : mesh.triangles)
          ++offset[v + 1];
        for (std::size_t v = 0; v < nv; ++v)
          offset[v + 1] += offset[v];
        list.resize(n_half);
        // Fill with a moving cursor per vertex (offset[v] is restored afterwards).
        for (Index i = 0; i < n_half; ++i)
          list[offset[mesh.triangles[i]]++] = i / 3;
        for (std::size_t v = nv; v > 0; --v)
          offset[v] = offset[v - 1];
        offset[0] = 0;
      }
    };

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
            fixed[mesh.triangles[i]]                        = 1;
            fixed[mesh.triangles[i - i % 3 + next3(i % 3)]] = 1;
          }
      return fixed;
    }

    /// A node that may slide along a straight input segment: the line p0 + t d through
    /// the segment's input end points, and the node's two neighbours on the segment.
    struct Slide
    {
      Point    p0, d;
      VertexId a = invalid_index, b = invalid_index;
    };

    /// The slide lines of a mesh: only boundary nodes have one, so they are kept apart
    /// from the per-vertex index (4 bytes a vertex instead of a Slide a vertex: the
    /// all-quad meshes of the benchmark have millions of interior nodes).
    struct SlideLines
    {
      std::vector<Index> index; ///< per vertex: into `lines`, or invalid_index
      std::vector<Slide> lines;

      const Slide *of(VertexId v) const
      {
        return index.empty() || index[v] == invalid_index ? nullptr : &lines[index[v]];
      }
    };

    /// Slide lines for the boundary nodes strictly inside straight input segments (not
    /// input points, not on curves, exactly two boundary edges, both of one segment).
    /// `loc` maps a vertex to its local index (invalid_index if not local; `nv` local
    /// vertices): the lines are indexed and linked by local index, and a node with a
    /// neighbour on the segment that is not local gets none.
    template <class Local> SlideLines slide_lines(const Mesh &mesh, Local loc, std::size_t nv)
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

    /// The move `target` (relative to the node's position p) of a node that slides along
    /// `sl`: projected on the line and kept between the node's two neighbours there (a
    /// quarter of the way from each), so the segment's nodes keep their order.
    Point slide_target(const Slide &sl, const std::vector<Point> &pts, Point p, Point target)
    {
      const double dd = dot(sl.d, sl.d);
      const double ta = dot(pts[sl.a] - sl.p0, sl.d) / dd, tb = dot(pts[sl.b] - sl.p0, sl.d) / dd;
      const double lo = std::min(ta, tb), hi = std::max(ta, tb), margin = 0.25 * (hi - lo);
      const double t = std::clamp(dot(p + target - sl.p0, sl.d) / dd, lo + margin, hi - margin);
      return sl.p0 + t * sl.d - p;
    }
  } // namespace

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

    // Replaces the neighbour `from` of triangle `t` across the edge starting at `first`
    // by `to`.
    auto relink = [&](TriangleId t, VertexId first, TriangleId from, TriangleId to) {
      if (t == invalid_index)
        return;
      for (Index m = 0; m < 3; ++m)
        if (nb[3 * t + m] == from && tri[3 * t + m] == first)
          {
            nb[3 * t + m] = to;
            return;
          }
      AFD_ASSERT(false && "neighbour links are inconsistent");
    };

    std::size_t n_flips = 0;
    while (!stack.empty())
      {
        const Index i = stack.back();
        stack.pop_back();
        const TriangleId t = i / 3, u = nb[i];
        if (u == invalid_index || con[i] ||
            (has_regions && mesh.triangle_region[t] != mesh.triangle_region[u]))
          continue;
        const Index    k = i % 3;
        const VertexId a = tri[3 * t + k], b = tri[3 * t + next3(k)], c = tri[3 * t + prev3(k)];
        Index          j = 0;
        while (j < 3 && !(tri[3 * u + j] == b && tri[3 * u + next3(j)] == a))
          ++j;
        AFD_ASSERT(j < 3);
        if (j == 3)
          continue;
        const VertexId d = tri[3 * u + prev3(j)];
        // Lawson's criterion: d inside the circumcircle of abc (strictly, so
        // co-circular points never flip back and forth).
        if (incircle(pts[a], pts[b], pts[c], pts[d]) <= 0)
          continue;
        // The quad is convex whenever the criterion holds for two positive triangles;
        // checked anyway because the input may contain inverted triangles.
        if (orient2d(pts[c], pts[a], pts[d]) <= 0 || orient2d(pts[d], pts[b], pts[c]) <= 0)
          continue;

        const TriangleId   n_bc = nb[3 * t + next3(k)], n_ca = nb[3 * t + prev3(k)];
        const TriangleId   n_ad = nb[3 * u + next3(j)], n_db = nb[3 * u + prev3(j)];
        const std::uint8_t c_bc = con[3 * t + next3(k)], c_ca = con[3 * t + prev3(k)];
        const std::uint8_t c_ad = con[3 * u + next3(j)], c_db = con[3 * u + prev3(j)];

        // t = (c, a, d), u = (d, b, c): the new diagonal is edge 2 of both.
        tri[3 * t] = c, tri[3 * t + 1] = a, tri[3 * t + 2] = d;
        nb[3 * t] = n_ca, nb[3 * t + 1] = n_ad, nb[3 * t + 2] = u;
        con[3 * t] = c_ca, con[3 * t + 1] = c_ad, con[3 * t + 2] = 0;
        tri[3 * u] = d, tri[3 * u + 1] = b, tri[3 * u + 2] = c;
        nb[3 * u] = n_db, nb[3 * u + 1] = n_bc, nb[3 * u + 2] = t;
        con[3 * u] = c_db, con[3 * u + 1] = c_bc, con[3 * u + 2] = 0;
        relink(n_ad, d, u, t); // edge d→a of n_ad now faces t
        relink(n_bc, c, t, u); // edge c→b of n_bc now faces u
        ++n_flips;
        stack.push_back(3 * t);
        stack.push_back(3 * t + 1);
        stack.push_back(3 * u);
        stack.push_back(3 * u + 1);
      }
    return n_flips;
  }

  SmoothingReport smooth(Mesh &mesh, const SmoothingOptions &options)
  {
    SmoothingReport report;
    if (mesh.neighbors.size() != mesh.triangles.size())
      compute_neighbors(mesh);
    std::vector<std::uint8_t> fixed = fixed_vertices(mesh);
    const std::size_t         nv    = mesh.n_vertices();
    auto                     &pts   = mesh.points;
    const SlideLines          slide = options.slide_boundary ? slide_lines(mesh) : SlideLines{};
    for (VertexId v = 0; v < slide.index.size(); ++v)
      if (slide.of(v))
        fixed[v] = 0;

    VertexTriangles           adjacency;
    std::vector<StarTriangle> star; // scratch, reused for every vertex
    star.reserve(16);
    // A moved node may not leave a triangle smaller than this fraction of the squared
    // mean edge length, unless the star already had one (equilateral: 0.433).
    constexpr double sliver_fraction = 0.01;
    // keep_worst_shape: a triangle may get worse while its mean ratio stays at least
    // this (0.866 is the right isosceles triangle, 0.8 a 40°–70°–70° one); below it, not
    // worse than the star's worst was. A strict guard (1.0) refuses ~40 % of the moves
    // on a perturbed grid and stalls the smoothing there.
    constexpr double good_shape = 0.8;
    constexpr double sqrt3      = 1.7320508075688772;

    bool           topology_changed = true;
    const unsigned n_passes         = options.max_iterations + options.equilateral_iterations;
    // Once a flip pass changes almost nothing, the intermediate ones are skipped (the
    // last pass still flips): a flip pass tests every edge and cost about as much as a
    // smoothing pass in the profile at 10^6 triangles, and after the first passes the moves rarely break the
    // Delaunay property ("almost nothing": fewer flips than 1/2000 of the triangles).
    bool few_flips = false;
    for (unsigned pass = 0; pass < n_passes; ++pass)
      {
        if (topology_changed) // only flips change the adjacency
          adjacency.build(mesh);
        topology_changed = false;
        double max_move  = 0.0;
        for (VertexId v = 0; v < nv; ++v)
          {
            if (fixed[v])
              continue;
            const Point p = pts[v];
            star.clear();
            // eq. (9) in coordinates relative to p: Σ A_j P_cj / Σ A_j, with A_j from
            // eq. (10) and P_cj from eq. (11), which for a triangle is its vertex mean.
            double sum_area = 0.0, sum_length2 = 0.0, min_area = 0.0;
            Point  sum_moment{0.0, 0.0};
            for (Index s = adjacency.offset[v]; s < adjacency.offset[v + 1]; ++s)
              {
                const TriangleId t = adjacency.list[s];
                const Index      k = tri_local_index(mesh, t, v);
                const VertexId   b = mesh.triangles[3 * t + next3(k)], c = mesh.triangles[3 * t + prev3(k)];
                star.push_back({b, c});
                const Point  pb = pts[b] - p, pc = pts[c] - p;
                const double area = 0.5 * cross(pb, pc);
                sum_area += area;
                sum_moment = sum_moment + (area / 3.0) * (pb + pc);
                sum_length2 += dot(pb, pb) + dot(pc, pc);
                min_area = star.size() == 1 ? area : std::min(min_area, area);
              }
            if (star.empty())
              continue;
            // The root mean square of the star's edge lengths: one square root per node.
            const double mean_length = std::sqrt(sum_length2 / (2.0 * static_cast<double>(star.size())));
            Point        target{sum_moment.x / sum_area, sum_moment.y / sum_area};
            if (pass >= options.max_iterations)
              {
                // Equilateral targets: each element (p, b, c) asks for the apex of the
                // equilateral triangle on its edge b → c; the node goes to their mean.
                // Size-adaptive by construction, so it does not drift on graded meshes.
                Point sum{0.0, 0.0};
                for (const StarTriangle &st : star)
                  {
                    const Point b = pts[st.b] - p, c = pts[st.c] - p, e = c - b;
                    sum = sum + 0.5 * (b + c) + (0.5 * sqrt3) * Point{-e.y, e.x};
                  }
                target = (1.0 / static_cast<double>(star.size())) * sum;
              }
            if (!is_finite(target))
              {
                ++report.n_rejected;
                continue;
              }
            const double floor_area = std::min(min_area, sliver_fraction * mean_length * mean_length);
            const double den_scale  = mean_length * mean_length;
            // The worst shape (mean ratio) of the star now, computed only when a moved
            // triangle falls below good_shape: most moves never need it.
            double worst_shape   = -1.0;
            auto   current_worst = [&]() {
              if (worst_shape < 0.0)
                {
                  worst_shape = 1.0;
                  for (const StarTriangle &st : star)
                    worst_shape = std::min(worst_shape, mean_ratio(p, pts[st.b], pts[st.c]));
                }
              return worst_shape;
            };
            enum class Verdict
            {
              accept,
              inverts,
              worse
            };
            auto judge = [&](Point q) {
              bool worse = false;
              for (const StarTriangle &st : star)
                {
                  const Point  u = pts[st.b] - q, w = pts[st.c] - q, e = pts[st.c] - pts[st.b];
                  const double twice_area = cross(u, w);
                  if (0.5 * twice_area < floor_area)
                    return Verdict::inverts;
                  // Far above round-off the floating sign is right; near it, ask exactly.
                  if (twice_area < 1e-10 * den_scale && orient2d(q, pts[st.b], pts[st.c]) <= 0)
                    return Verdict::inverts;
                  if (options.keep_worst_shape && !worse)
                    {
                      // mean ratio < min(good_shape, worst now), without dividing
                      const double num = 2 * sqrt3 * twice_area, den = dot(u, u) + dot(w, w) + dot(e, e);
                      worse = num < good_shape * den && num < current_worst() * den;
                    }
                }
              return worse ? Verdict::worse : Verdict::accept;
            };
            // A node inside a straight input segment slides along it.
            if (const Slide *sl = slide.of(v))
              target = slide_target(*sl, pts, p, target);
            Point         moved = target;
            const Verdict full  = judge(p + moved);
            if (full != Verdict::accept)
              {
                moved = 0.5 * target;
                if (judge(p + moved) != Verdict::accept)
                  {
                    ++(full == Verdict::inverts ? report.n_rejected : report.n_not_improving);
                    continue;
                  }
              }
            pts[v]   = p + moved;
            max_move = std::max(max_move, std::sqrt(dot(moved, moved)) / mean_length);
          }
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
    return report;
  }
} // namespace afd

// ---- mixed meshes: triangles and quads ---------------------------------------------
//
// The paper smooths hybrid meshes a second time after the conversion (§5), with the
// same eq. (9): the polygon formulas (10)–(11) serve triangles and quads alike.
// Specificities: no flips (quads have no Delaunay criterion); a move is accepted only
// if every triangle of the star stays positively oriented and every quad strictly
// convex (exact orient2d), and, with keep_worst_shape, if the worst element of the star
// does not get worse unless it stays good. The shape of a quad is its worst corner,
// 2·cross/(|u|²+|w|²) of the two edges at the corner (1 for a square's, → 0 as the
// corner flattens or closes), of a triangle its mean ratio; the half move is tried
// before giving up.
//
// smooth_mixed_shapes then does for mixed meshes what the equilateral passes do for
// triangles: eq. (9) alone leaves the corners of split triangles and graded zones far
// from 90°, as the area-weighted centroid balances areas, not angles. Each element asks
// for its ideal position of the node — a triangle the apex of the equilateral triangle
// on its opposite edge, a quad the corner of the square whose diagonal joins the node's
// two neighbours in it, blended with the corner that makes it a parallelogram — and
// the node goes to their mean. The guard judges a quad by
// its worst angle alone (min sin θ), the quantity the 90° ± 45° target bounds, so that
// quads may change aspect on their way to right angles; nodes inside straight input
// segments slide along them as in smooth().
namespace afd
{
  namespace
  {
    // Vertex → element adjacency of a mixed mesh as CSR arrays (elements e < n_t are
    // triangles, e ≥ n_t quads) and the vertices that never move: flagged boundary
    // nodes and the mesh border (edges of one element only).
    struct MixedAdjacency
    {
      std::size_t               n_t = 0;
      std::vector<Index>        offset, list;
      std::vector<std::uint8_t> fixed;

      unsigned n_corners(Index e) const { return e < n_t ? 3u : 4u; }
      VertexId corner(const Mesh &mesh, Index e, Index k) const
      {
        return e < n_t ? mesh.triangles[3 * e + k] : mesh.quads[4 * (e - n_t) + k];
      }

      // `boundary` (sorted edge keys), if given, are the edges of the mesh's true
      // boundary: a vertex on a border edge that is none of them is flagged in `cut`
      // (a sub-mesh's border inside the whole mesh).
      void build(const Mesh &mesh, const std::vector<std::uint64_t> *boundary = nullptr,
                 std::vector<std::uint8_t> *cut = nullptr)
      {
        const std::size_t nv = mesh.n_vertices(), n_q = mesh.n_quads();
        n_t = mesh.n_triangles();
        detail::assign_huge(offset, nv + 1, Index(0));
        detail::assign_huge(list, mesh.triangles.size() + mesh.quads.size(), Index(0));
        for (const VertexId v : mesh.triangles)
          ++offset[v + 1];
        for (const VertexId v : mesh.quads)
          ++offset[v + 1];
        for (std::size_t v = 0; v < nv; ++v)
          offset[v + 1] += offset[v];
        // Fill with a moving cursor per vertex (offset[v] is restored afterwards).
        for (Index e = 0; e < n_t + n_q; ++e)
          for (Index k = 0; k < n_corners(e); ++k)
            list[offset[corner(mesh, e, k)]++] = e;
        for (std::size_t v = nv; v > 0; --v)
          offset[v] = offset[v - 1];
        offset[0] = 0;
        detail::assign_huge(fixed, nv, std::uint8_t(0));
        for (std::size_t v = 0; v < nv && v < mesh.vertex_flags.size(); ++v)
          fixed[v] = (mesh.vertex_flags[v] & vertex_boundary) ? 1 : 0;
        // A vertex is inside the mesh if its elements close a fan: each corner after
        // it in one element (edge v → b) is the corner before it in another (b → v).
        // An unmatched one is a border edge, and both its ends are fixed. Per vertex,
        // a comparison of its few neighbours, where looking each edge's twin up among
        // the elements of its first end cost five times as much, and sorting all edge
        // keys as much as two smoothing passes.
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
                fixed[v] = fixed[next[i]] = 1;
                if (boundary &&
                    !std::binary_search(boundary->begin(), boundary->end(),
                                        std::uint64_t(std::min(v, next[i])) * (std::uint64_t(1) << 32) +
                                            std::max(v, next[i])))
                  (*cut)[v] = (*cut)[next[i]] = 1;
              }
            // The prevs left: border edges prev → v (seen from prev's side too).
            for (Index j = 0; j < n_open; ++j)
              {
                fixed[v] = fixed[prev[j]] = 1;
                if (boundary &&
                    !std::binary_search(boundary->begin(), boundary->end(),
                                        std::uint64_t(std::min(v, prev[j])) * (std::uint64_t(1) << 32) +
                                            std::max(v, prev[j])))
                  (*cut)[v] = (*cut)[prev[j]] = 1;
              }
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
        double o_shape; ///< the shape of the corner at o (quads), −1 if not strictly convex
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

      void gather(const Mesh &mesh, const MixedAdjacency &adj, VertexId v)
      {
        elements.clear();
        const auto &pts = mesh.points;
        for (Index i = adj.offset[v]; i < adj.offset[v + 1]; ++i)
          {
            const Index e = adj.list[i];
            Element     el;
            if (e < adj.n_t)
              {
                const VertexId *t = &mesh.triangles[3 * e];
                const Index     k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
                el.b = pts[t[next3(k)]], el.c = pts[t[prev3(k)]], el.o = el.b;
                el.quad = false, el.o_shape = 1.0;
              }
            else
              {
                const VertexId *q = &mesh.quads[4 * (e - adj.n_t)];
                const Index     k = q[0] == v ? 0 : (q[1] == v ? 1 : (q[2] == v ? 2 : 3));
                el.b = pts[q[(k + 1) % 4]], el.o = pts[q[(k + 2) % 4]], el.c = pts[q[(k + 3) % 4]];
                el.quad    = true;
                el.o_shape = 2.0; // computed by worst() when first needed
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
                w = std::min(w, mean_ratio(p, el.b, el.c));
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
                                 const std::vector<std::uint8_t> &fixed, const SlideLines &slide,
                                 unsigned n_passes, const SmoothingOptions &options, bool angle_only,
                                 double good_shape, Propose propose)
    {
      SmoothingReport           report;
      const std::size_t         nv = mesh.n_vertices();
      std::vector<std::uint8_t> dirty;
      detail::assign_huge(dirty, nv, std::uint8_t(1));
      MixedStar star;
      for (unsigned pass = 0; pass < n_passes; ++pass)
        {
          double max_move = 0.0;
          for (VertexId v = 0; v < nv; ++v)
            {
              // Eight clean vertices at a time: after the first pass most are (the scan
              // of every flag was a sixth of a shape pass).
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
              star.gather(mesh, adj, v);
              const Point    p  = mesh.points[v];
              const Proposal pr = propose(star, p);
              if (!pr.ok)
                continue;
              Point target = pr.move;
              // A node already within the tolerance of its target is not worth judging.
              if (dot(target, target) < options.tolerance * options.tolerance * pr.length * pr.length)
                continue;
              if (const Slide *sl = slide.of(v))
                target = slide_target(*sl, mesh.points, p, target);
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
      return mixed_passes(mesh, adj, adj.fixed, SlideLines{}, options.max_iterations, options, false, 0.8,
                          propose);
    }

    // The shape passes (file comment): each element's ideal position of the node, their
    // mean; lengths the mean of the edges opposite the node.
    SmoothingReport shape_passes(Mesh &mesh, const MixedAdjacency &adj, unsigned n_passes,
                                 const SmoothingOptions &options, const SlideLines &slide)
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
      // ignores the quad's size and shrinks the edges around split triangles (all-quad
      // tunnel example: edges in [0.7, 1.4] h 82 % with it alone, 90 % blended, quads
      // within 90° ± 45° 99.2 % and 99.4 %; a larger share trades angles for lengths).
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
                        options.slide_boundary ? slide_lines(mesh) : SlideLines{});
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
      add_report(report, shape_passes(mesh, adj, n_shape_passes, options,
                                      options.slide_boundary ? slide_lines(mesh) : SlideLines{}));
    return report;
  }

  SmoothingReport smooth_mixed_region(Mesh &mesh, const std::vector<Index> &quads,
                                      const std::vector<TriangleId> &triangles, unsigned n_shape_passes,
                                      const SmoothingOptions &options)
  {
    SmoothingReport report;
    if (quads.size() + triangles.size() == 0 || (options.max_iterations == 0 && n_shape_passes == 0))
      return report;
    // The sub-mesh of the listed elements, its vertices numbered in order of first use
    // (global → local by open addressing, at most half full: a table the size of the
    // sub-mesh, not of the mesh).
    std::size_t capacity = 64;
    unsigned    shift    = 64 - 6; // 64 − log2(capacity): the hash's top bits index
    while (capacity < 2 * (quads.size() + triangles.size()) + 8)
      capacity *= 2, --shift;
    std::vector<VertexId> key(capacity, invalid_index);
    std::vector<Index>    value(capacity);
    auto                  find = [&](VertexId v) {
      std::size_t i = static_cast<std::size_t>((v * std::uint64_t(0x9E3779B97F4A7C15)) >> shift);
      while (key[i] != invalid_index && key[i] != v)
        i = (i + 1) & (capacity - 1);
      return i;
    };
    std::vector<VertexId> global;
    Mesh                  sub;
    auto                  local = [&](VertexId v) {
      std::size_t i = find(v);
      if (key[i] == invalid_index)
        {
          if (2 * (global.size() + 1) > capacity) // grow: a star of many elements
            {
              std::vector<VertexId> old_key(2 * capacity, invalid_index);
              old_key.swap(key);
              value.assign(2 * capacity, 0);
              capacity *= 2, --shift;
              for (Index l = 0; l < global.size(); ++l)
                {
                  const std::size_t j = find(global[l]);
                  key[j] = global[l], value[j] = l;
                }
              i = find(v);
            }
          key[i] = v, value[i] = static_cast<Index>(global.size());
          global.push_back(v);
        }
      return value[i];
    };
    auto local_of = [&](VertexId v) {
      const std::size_t i = find(v);
      return key[i] == invalid_index ? invalid_index : value[i];
    };
    sub.triangles.reserve(3 * triangles.size());
    for (const TriangleId t : triangles)
      for (Index k = 0; k < 3; ++k)
        sub.triangles.push_back(local(mesh.triangles[3 * t + k]));
    sub.quads.reserve(4 * quads.size());
    for (const Index q : quads)
      for (Index k = 0; k < 4; ++k)
        sub.quads.push_back(local(mesh.quads[4 * q + k]));
    const std::size_t n_local = global.size();
    sub.points.resize(n_local);
    sub.vertex_flags.assign(n_local, 0);
    for (std::size_t i = 0; i < n_local; ++i)
      {
        sub.points[i] = mesh.points[global[i]];
        if (global[i] < mesh.vertex_flags.size())
          sub.vertex_flags[i] = mesh.vertex_flags[global[i]];
      }
    // The true boundary among the sub-mesh's edges: its border elsewhere is a cut,
    // whose vertices have elements outside and never move (nor slide).
    std::vector<std::uint64_t> boundary;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      if (const Index a = local_of(e.a), b = local_of(e.b); a != invalid_index && b != invalid_index)
        boundary.push_back(std::uint64_t(std::min(a, b)) * (std::uint64_t(1) << 32) + std::max(a, b));
    std::sort(boundary.begin(), boundary.end());
    std::vector<std::uint8_t> cut(n_local, 0);
    MixedAdjacency            adj;
    adj.build(sub, &boundary, &cut);
    SlideLines slide = options.slide_boundary ? slide_lines(mesh, local_of, n_local) : SlideLines{};
    for (std::size_t v = 0; v < slide.index.size(); ++v)
      if (cut[v])
        slide.index[v] = invalid_index;
    if (options.max_iterations > 0)
      report = centroid_passes(sub, adj, options);
    if (n_shape_passes > 0)
      add_report(report, shape_passes(sub, adj, n_shape_passes, options, slide));
    for (std::size_t i = 0; i < n_local; ++i)
      mesh.points[global[i]] = sub.points[i];
    return report;
  }
} // namespace afd
