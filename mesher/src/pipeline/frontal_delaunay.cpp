// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file frontal_delaunay.cpp
/// Stage 3 by frontal Delaunay insertion (FrontPlacement::frontal_delaunay): interior
/// nodes placed one at a time on the Voronoi edges of the front and inserted into the
/// constrained Delaunay triangulation of the boundary nodes as they come, so each node
/// is placed against the triangles actually there (where two fronts meet too).
///
/// Reference: S. Rebay, "Efficient unstructured mesh generation by means of Delaunay
/// triangulation and Bowyer–Watson algorithm", J. Comput. Phys. 106 (1993) 125–138,
/// §3 (the point on the Voronoi segment); the method behind Gmsh's Frontal-Delaunay
/// (Mesh.Algorithm 6) for plane surfaces. Written on our own triangulation (insertion by
/// Lawson flips that keep the constraints and region labels), which no library offers.
///
/// - A triangle is accepted when its circumradius R is below accept_ratio · h/√3 (h at
///   its centroid; h/√3 is the circumradius of the equilateral triangle of edge h).
/// - It is active when not accepted and one of its edges is the front: a constrained
///   edge or an edge shared with an accepted triangle. The active triangle with the
///   largest R/(h/√3) goes first (Rebay's order); of its front edges, the shortest.
/// - The new point lies on the perpendicular bisector of that edge (its part of the
///   Voronoi diagram), where the two new edges have length h (at least a right angle at
///   the point: the default front's equal legs, FrontOptions::equal_legs), kept inside
///   the active triangle's circumcircle so that its insertion destroys that triangle.
///   Rebay's own height (the triangle on the edge of circumradius max(h/√3, |e|/2)) is
///   the same for |e| = h; on the core examples and the corpus's outlines these two
///   choices gave a mean f_T 4 % lower (geometric mean of the ratios to Gmsh's best,
///   0.768 against 0.799) than Rebay's height with the first front edge found.
/// - A point outside the triangle's region, closer than 0.5 h to a vertex of the
///   triangle it falls in or than 0.25 h to a constrained edge of it, is not inserted;
///   the next shortest front edge is tried, and when none gives a point the active
///   triangle is accepted as it is (left to smoothing and improvement; edges that stay
///   long show in the report's size conformity).
/// - From a front edge shorter than 0.7 h (input vertices closer than h, whose size
///   steps up next to them: FrontOptions::boundary_step) the point must be 0.7 h clear
///   of those vertices instead: the first layer over such a boundary then thins out to
///   the size asked for rather than keeping the boundary's node count (the layered
///   tunnel: 93.3 % → 95.3 % of the edges within [0.7, 1.4] of the user's h; 0.7 h
///   everywhere made the mean f_T of the 42 benchmark inputs 5 % worse, this 0.7 %).

#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/interior_front.h>

#include "core/hilbert.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <string>
#include <vector>

namespace afd
{
  namespace detail
  {
    std::vector<Point> frontal_delaunay_nodes(const Triangulation &boundary_cdt, const SizeField &size,
                                              const FrontOptions &options, const StageProgress &progress)
    {
      constexpr double sqrt3        = 1.7320508075688772;
      const double     accept_ratio = options.accept_ratio;
      // At or below 1 even the equilateral triangle of edge h is never done.
      if (!(accept_ratio > 1.0 && accept_ratio < 1e3))
        throw OptionError("FrontOptions::accept_ratio must lie in (1, 1000), got " +
                          std::to_string(accept_ratio));
      Triangulation  cdt        = boundary_cdt.clone();
      const VertexId n_boundary = static_cast<VertexId>(cdt.n_vertices());

      enum : std::uint8_t
      {
        outside,
        waiting,
        accepted
      };
      std::vector<std::uint8_t>  state;
      std::vector<double>        ratio; // R / (h/√3)
      std::vector<std::uint32_t> stamp;
      struct Entry
      {
        double        ratio;
        TriangleId    t;
        std::uint32_t stamp;
        // Ties by triangle id: the same order with every standard library.
        bool operator<(const Entry &o) const { return ratio < o.ratio || (ratio == o.ratio && t < o.t); }
      };
      std::priority_queue<Entry> heap;

      const auto grow = [&] {
        const std::size_t n = cdt.n_triangles();
        if (state.size() < n)
          {
            state.resize(n, outside);
            ratio.resize(n, 0.0);
            stamp.resize(n, 0);
          }
      };
      const auto corner = [&](TriangleId t, int k) { return cdt.point(cdt.vertex(t, k)); };
      const auto h_at   = [&](Point p) {
        const double h = size.h(p);
        if (!(h > 0.0) || !std::isfinite(h))
          throw SizeFieldError("the size field gives h = " + std::to_string(h) + " at (" +
                                 std::to_string(p.x) + ", " + std::to_string(p.y) +
                                 "); it must be positive and finite");
        return h;
      };
      const auto classify = [&](TriangleId t) {
        ++stamp[t];
        if (cdt.label(t) == Triangulation::no_label || cdt.touches_super(t))
          {
            state[t] = outside;
            return;
          }
        const Point  a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
        const double twice_area = cross(b - a, c - a);
        if (orient2d(a, b, c) <= 0 || !(twice_area > 0.0))
          {
            state[t] = accepted; // degenerate: nothing to place against
            ratio[t] = 0.0;
            return;
          }
        const double r  = distance(a, b) * distance(b, c) * distance(c, a) / (2.0 * twice_area);
        const double hc = h_at((1.0 / 3.0) * (a + b + c));
        ratio[t]        = r * sqrt3 / hc;
        state[t]        = ratio[t] < accept_ratio ? accepted : waiting;
      };
      // The edges of t on the front (a constraint, or shared with an accepted
      // triangle), shortest first; returns how many (0 to 3) are in `edges`.
      const auto front_edges = [&](TriangleId t, int edges[3]) {
        int    n = 0;
        double len[3];
        for (int k = 0; k < 3; ++k)
          {
            const TriangleId nb = cdt.neighbor(t, k);
            if (cdt.constraint_tag(t, k) == invalid_index && (nb == invalid_index || state[nb] != accepted))
              continue;
            const double l = squared_distance(corner(t, k), corner(t, (k + 1) % 3));
            int          i = n++;
            for (; i > 0 && len[i - 1] > l; --i)
              {
                len[i]   = len[i - 1];
                edges[i] = edges[i - 1];
              }
            len[i]   = l;
            edges[i] = k;
          }
        return n;
      };
      const auto on_front = [&](TriangleId t) {
        int edges[3];
        return front_edges(t, edges) > 0;
      };
      const auto push_waiting_neighbours = [&](TriangleId t) {
        for (int k = 0; k < 3; ++k)
          {
            const TriangleId n = cdt.neighbor(t, k);
            if (n != invalid_index && state[n] == waiting)
              heap.push({ratio[n], n, stamp[n]});
          }
      };

      grow();
      double area = 0.0, est_nodes = 0.0;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        {
          classify(t);
          if (state[t] == outside)
            continue;
          const Point  a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
          const double at = 0.5 * std::abs(cross(b - a, c - a));
          const double hc = h_at((1.0 / 3.0) * (a + b + c));
          area += at;
          est_nodes += at / (equilateral_area_per_edge2 * hc * hc) * 0.5;
        }
      if (area == 0.0)
        return {};
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (state[t] == waiting && on_front(t))
          heap.push({ratio[t], t, stamp[t]});

      const std::size_t budget = static_cast<std::size_t>(
          std::min(options.budget_factor * (est_nodes + static_cast<double>(n_boundary)), 1e18) + 10000);
      std::size_t             processed = 0;
      ProgressTicker          tick(progress, est_nodes);
      std::vector<TriangleId> star;
      const auto              accept = [&](TriangleId t) {
        state[t] = accepted;
        ++stamp[t];
        push_waiting_neighbours(t);
      };
      while (!heap.empty())
        {
          const Entry e = heap.top();
          heap.pop();
          const TriangleId t = e.t;
          if (e.stamp != stamp[t] || state[t] != waiting)
            continue;
          int       edges[3];
          const int n_front = front_edges(t, edges);
          if (n_front == 0)
            continue; // comes back when a neighbour is accepted
          if (++processed > budget)
            throw BudgetError("frontal Delaunay node generation exceeded its budget of " +
                              std::to_string(budget) + " triangles (" +
                              std::to_string(cdt.n_vertices() - n_boundary) +
                              " nodes made); the size field may be too fine or inconsistent for this domain");

          // The point on the Voronoi segment of a front edge: the shortest edge whose
          // point passes the checks.
          Point      np;
          TriangleId loc   = invalid_index;
          bool       found = false;
          for (int f = 0; f < n_front && !found; ++f)
            {
              const int k = edges[f];
              // Edge k runs a → b with t on its left.
              const Point  pa = corner(t, k), pb = corner(t, (k + 1) % 3), pc = corner(t, (k + 2) % 3);
              const Point  m = 0.5 * (pa + pb);
              const double p = 0.5 * distance(pa, pb);
              const Point  left{-(pb.y - pa.y) / (2.0 * p), (pb.x - pa.x) / (2.0 * p)};
              // Circumcentre of t relative to a; the far point of its circumcircle on the
              // bisector is at height `top` over the edge.
              const Point  ab = pb - pa, ac = pc - pa;
              const double d2 = 2.0 * cross(ab, ac);
              const Point  cc{(ac.y * dot(ab, ab) - ab.y * dot(ac, ac)) / d2,
                             (ab.x * dot(ac, ac) - ac.x * dot(ab, ab)) / d2};
              const double top = dot(pa + cc - m, left) + norm(cc);
              if (!std::isfinite(top) || !(top > 0.0))
                continue;
              const auto apex = [&](double h_local) {
                const double height =
                    std::min(std::max(std::sqrt(std::max(h_local * h_local - p * p, 0.0)), p), 0.999 * top);
                return m + height * left;
              };
              const double hm = h_at(m);
              np              = apex(hm);
              if (!is_finite(np))
                continue;
              const double hp = 0.5 * (hm + h_at(np));
              np              = apex(hp);
              // Inside t's region, clear of the vertices and constraints where it falls.
              const double clear2 = 2.0 * p < 0.7 * hp ? 0.49 : 0.25;
              loc                 = cdt.locate(np, t);
              bool ok             = loc != invalid_index && cdt.label(loc) == cdt.label(t);
              for (int j = 0; ok && j < 3; ++j)
                {
                  const Point v = corner(loc, j), w = corner(loc, (j + 1) % 3);
                  if (squared_distance(np, v) < clear2 * hp * hp)
                    ok = false;
                  else if (cdt.constraint_tag(loc, j) != invalid_index)
                    {
                      const Point  vw = w - v;
                      const double l2 = dot(vw, vw);
                      const double u  = l2 > 0.0 ? std::clamp(dot(np - v, vw) / l2, 0.0, 1.0) : 0.0;
                      ok              = squared_distance(np, v + u * vw) >= 0.0625 * hp * hp;
                    }
                }
              found = ok;
            }
          if (!found)
            {
              accept(t); // left as it is, to the smoothing and the improvement rounds
              continue;
            }
          const std::size_t n_before = cdt.n_vertices();
          const VertexId    nv       = cdt.insert_point(np, loc);
          if (nv < n_before)
            {
              accept(t); // an existing vertex: nothing changed
              continue;
            }
          grow();
          // The new vertex's star: every triangle the insertion made or changed.
          star.clear();
          const TriangleId first = cdt.locate(np, loc);
          TriangleId       u     = first;
          bool             t_in  = false;
          do
            {
              star.push_back(u);
              t_in  = t_in || u == t;
              int i = 0;
              while (i < 3 && cdt.vertex(u, i) != nv)
                ++i;
              if (i == 3)
                throw Error("frontal Delaunay: the star of a new node is broken");
              u = cdt.neighbor(u, (i + 2) % 3);
            }
          while (u != invalid_index && u != first && star.size() <= cdt.n_triangles());
          if (u != first)
            throw Error("frontal Delaunay: the star of a new node does not close");
          for (TriangleId w : star)
            classify(w);
          // Waiting triangles of the star on the front go in; the neighbours of accepted
          // ones are on the front now.
          for (TriangleId w : star)
            if (state[w] == waiting)
              {
                if (on_front(w))
                  heap.push({ratio[w], w, stamp[w]});
              }
            else if (state[w] == accepted)
              push_waiting_neighbours(w);
          if (!t_in)
            accept(t); // not destroyed (a constraint between it and the point)
          tick(cdt.n_vertices() - n_boundary);
        }

      // Along a Hilbert curve: the triangulation numbers the nodes in this order, and
      // the heap's order would scatter neighbours in memory (the smoothing took 2.3
      // times as long on 10^6 triangles).
      const std::size_t  n = cdt.n_vertices() - n_boundary;
      std::vector<Point> nodes(n);
      for (std::size_t i = 0; i < n; ++i)
        nodes[i] = cdt.point(static_cast<VertexId>(n_boundary + i));
      const std::vector<std::uint32_t> curve = hilbert_positions(nodes);
      std::vector<std::uint64_t>       keys(n);
      for (std::size_t i = 0; i < n; ++i)
        keys[i] = (std::uint64_t(curve[i]) << 32) | i;
      std::sort(keys.begin(), keys.end());
      std::vector<Point> sorted(n);
      for (std::size_t i = 0; i < n; ++i)
        sorted[i] = nodes[keys[i] & 0xffffffffu];
      return sorted;
    }
  } // namespace detail
} // namespace afd
