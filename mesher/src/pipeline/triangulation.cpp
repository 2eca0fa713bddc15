// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file triangulation.cpp
/// Stage 4 of the pipeline (§4): constrained Delaunay triangulation of the nodes.
///
/// The paper triangulates frontally (Lo's method, Appendix A.5–A.6); afdmesh builds
/// the same constrained Delaunay triangulation incrementally:
/// - points are inserted in BRIO order (Amenta, Choi, Rote 2003: random rounds of
///   doubling size, each sorted along a Hilbert curve), located by a remembering
///   stochastic walk from the previous triangle (Devillers, Pion, Teillaud 2002) and
///   made Delaunay by Lawson flips driven by an explicit stack;
/// - a constraint is recovered piece by piece between the vertices lying on it: the
///   edges it crosses are flipped away (Sloan 1993, "A fast algorithm for generating
///   constrained Delaunay triangulations"), then Lawson flips restore the constrained
///   Delaunay property around the new edges.
///
/// Specificities of this implementation:
/// - The three super-triangle vertices are real points far outside the box (exact
///   predicates make their size irrelevant to robustness). Triangles inside a closed
///   chain of constraints therefore form the exact CDT of what the chain encloses;
///   only the triangulation of the unconstrained convex hull may differ from the
///   hull's Delaunay triangulation near the hull, which the mesher never keeps.
/// - Internal vertex ids are public ids + 3 (the super vertices are 0, 1, 2), so a
///   vertex id is an index into flat arrays without a translation table.
/// - Flat arrays indexed 3t+k: vertices, neighbours, constraint tags and the direction
///   of the constraint along each half-edge; triangles are never deleted (every
///   operation is a 1→3 split, a 2→4 split or a flip), so every slot stays live.

#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/triangulation.h>

#include "core/hilbert.h"
#include "core/huge_pages.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <sstream>
#include <utility>

namespace afd
{
  namespace
  {
    constexpr Index n_super = 3;

    inline int next(int k)
    {
      return k == 2 ? 0 : k + 1;
    }
    inline int prev(int k)
    {
      return k == 0 ? 2 : k - 1;
    }
  } // namespace

  struct Triangulation::Impl
  {
    std::vector<Point>        pts;  // internal vertex id → point (super vertices first)
    std::vector<Index>        vtri; // internal vertex id → a triangle containing it
    std::vector<VertexId>     tv;   // 3t+k: internal vertex ids, counter-clockwise
    std::vector<Index>        tn;   // 3t+k: triangle across edge (v_k, v_{k+1})
    std::vector<Index>        ttag; // 3t+k: constraint tag of edge k or invalid_index
    std::vector<std::uint8_t> tdir; // 3t+k: 1 if edge k runs along its constraint's a→b
    std::vector<int>          tlabel;
    std::size_t               n_constrained = 0;

    mutable TriangleId    last = 0;           // walk start: previous insertion's triangle
    mutable std::uint32_t rng  = 2463534242u; // xorshift state for the stochastic walk

    // Scratch reused across calls (no allocation in the hot loop).
    std::vector<std::pair<TriangleId, int>>    flip_stack;
    std::vector<std::pair<VertexId, VertexId>> edge_queue, edge_stack;

    // ---- small helpers -------------------------------------------------------------

    Point P(VertexId v) const { return pts[v]; }

    std::uint32_t random() const
    {
      rng ^= rng << 13;
      rng ^= rng >> 17;
      rng ^= rng << 5;
      return rng;
    }

    int index_of_vertex(TriangleId t, VertexId v) const
    {
      return tv[3 * t] == v ? 0 : (tv[3 * t + 1] == v ? 1 : 2);
    }

    int index_of_neighbor(TriangleId t, TriangleId u) const
    {
      return tn[3 * t] == u ? 0 : (tn[3 * t + 1] == u ? 1 : 2);
    }

    void replace_neighbor(TriangleId t, TriangleId from, TriangleId to)
    {
      if (t == invalid_index)
        return;
      for (int k = 0; k < 3; ++k)
        if (tn[3 * t + k] == from)
          {
            tn[3 * t + k] = to;
            return;
          }
    }

    TriangleId new_triangle(int label)
    {
      const TriangleId t = static_cast<TriangleId>(tlabel.size());
      // push_back on reserved storage: inlined, unlike resize() (a call and a memset).
      for (int k = 0; k < 3; ++k)
        {
          tv.push_back(invalid_index);
          tn.push_back(invalid_index);
          ttag.push_back(invalid_index);
          tdir.push_back(0);
        }
      tlabel.push_back(label);
      return t;
    }

    /// Writes vertices, neighbours and constraint data of triangle t.
    void set(TriangleId t, VertexId a, VertexId b, VertexId c, TriangleId na, TriangleId nb, TriangleId nc,
             Index ga, Index gb, Index gc, std::uint8_t da, std::uint8_t db, std::uint8_t dc)
    {
      const std::size_t o = 3 * std::size_t(t);
      tv[o] = a, tv[o + 1] = b, tv[o + 2] = c;
      tn[o] = na, tn[o + 1] = nb, tn[o + 2] = nc;
      ttag[o] = ga, ttag[o + 1] = gb, ttag[o + 2] = gc;
      tdir[o] = da, tdir[o + 1] = db, tdir[o + 2] = dc;
    }

    // ---- construction --------------------------------------------------------------

    Impl(const BoundingBox &box, std::size_t expected)
    {
      Point  c{0.0, 0.0};
      double size = 1.0;
      if (!box.empty() && is_finite(box.lo) && is_finite(box.hi))
        {
          c = box.center();
          size =
              std::max({box.width(), box.height(), 1e-300 + std::fabs(c.x) * 1e-12, std::fabs(c.y) * 1e-12});
          if (!(size > 0.0))
            size = 1.0;
        }
      // Far enough that points moderately outside the box still fit; exact predicates
      // make the ratio harmless.
      const double m = 1e3 * size;
      reserve(expected);
      pts  = {{c.x - m, c.y - m}, {c.x + m, c.y - m}, {c.x, c.y + m}};
      vtri = {0, 0, 0};
      new_triangle(Triangulation::no_label);
      set(0, 0, 1, 2, invalid_index, invalid_index, invalid_index, invalid_index, invalid_index,
          invalid_index, 0, 0, 0);
    }

    void reserve(std::size_t n_more_points)
    {
      // Euler: a triangulation of n points inside the super-triangle has 2n + 1 triangles.
      const std::size_t nv = pts.size() + n_more_points + n_super;
      detail::reserve_huge(pts, nv);
      detail::reserve_huge(vtri, nv);
      const std::size_t nt = tlabel.size() + 2 * n_more_points + 1;
      detail::reserve_huge(tv, 3 * nt);
      detail::reserve_huge(tn, 3 * nt);
      detail::reserve_huge(ttag, 3 * nt);
      detail::reserve_huge(tdir, 3 * nt);
      detail::reserve_huge(tlabel, nt);
    }

    // ---- point location ------------------------------------------------------------

    /// Remembering stochastic walk: cross an edge that has p strictly on its outer
    /// side, testing the edges from a random start so the walk cannot cycle in a
    /// non-Delaunay (constrained) triangulation; never step back through the edge just
    /// crossed. Returns invalid_index if p is outside the super-triangle.
    TriangleId walk(Point p, TriangleId t) const
    {
      if (t == invalid_index || t >= tlabel.size())
        t = last < tlabel.size() ? last : 0;
      TriangleId        from  = invalid_index;
      const std::size_t limit = 8 * tlabel.size() + 64;
      for (std::size_t step = 0; step < limit; ++step)
        {
          const int r     = static_cast<int>(random() % 3);
          bool      moved = false;
          for (int i = 0; i < 3; ++i)
            {
              const int        k = (r + i) % 3;
              const TriangleId u = tn[3 * t + k];
              if (u == from && from != invalid_index)
                continue;
              if (orient2d(P(tv[3 * t + k]), P(tv[3 * t + next(k)]), p) < 0)
                {
                  if (u == invalid_index)
                    return invalid_index;
                  from  = t;
                  t     = u;
                  moved = true;
                  break;
                }
            }
          if (!moved)
            return t;
        }
      // Defensive: a walk this long means something is badly wrong; scan instead.
      for (TriangleId s = 0; s < tlabel.size(); ++s)
        if (orient2d(P(tv[3 * s]), P(tv[3 * s + 1]), p) >= 0 &&
            orient2d(P(tv[3 * s + 1]), P(tv[3 * s + 2]), p) >= 0 &&
            orient2d(P(tv[3 * s + 2]), P(tv[3 * s]), p) >= 0)
          return s;
      return invalid_index;
    }

    // ---- topological operations ----------------------------------------------------

    /// 1→3 split of t by the new vertex p (inside t).
    void split_triangle(TriangleId t, VertexId p)
    {
      const std::size_t  o = 3 * std::size_t(t);
      const VertexId     a = tv[o], b = tv[o + 1], c = tv[o + 2];
      const TriangleId   nab = tn[o], nbc = tn[o + 1], nca = tn[o + 2];
      const Index        gab = ttag[o], gbc = ttag[o + 1], gca = ttag[o + 2];
      const std::uint8_t dab = tdir[o], dbc = tdir[o + 1], dca = tdir[o + 2];
      const int          label = tlabel[t];
      const TriangleId   t1 = new_triangle(label), t2 = new_triangle(label);
      set(t, a, b, p, nab, t1, t2, gab, invalid_index, invalid_index, dab, 0, 0);
      set(t1, b, c, p, nbc, t2, t, gbc, invalid_index, invalid_index, dbc, 0, 0);
      set(t2, c, a, p, nca, t, t1, gca, invalid_index, invalid_index, dca, 0, 0);
      replace_neighbor(nbc, t, t1);
      replace_neighbor(nca, t, t2);
      vtri[c] = t1;
      vtri[p] = t;
      flip_stack.push_back({t, 0});
      flip_stack.push_back({t1, 0});
      flip_stack.push_back({t2, 0});
    }

    /// 2→4 split of edge k of t (shared with u) by the new vertex p on it. A
    /// constrained edge becomes two constrained edges with the same tag and direction.
    void split_edge(TriangleId t, int k, VertexId p)
    {
      const TriangleId   u  = tn[3 * t + k];
      const int          j  = index_of_neighbor(u, t);
      const std::size_t  ot = 3 * std::size_t(t), ou = 3 * std::size_t(u);
      const VertexId     a = tv[ot + k], b = tv[ot + next(k)], c = tv[ot + prev(k)];
      const VertexId     d   = tv[ou + prev(j)];
      const TriangleId   nbc = tn[ot + next(k)], nca = tn[ot + prev(k)];
      const TriangleId   nad = tn[ou + next(j)], ndb = tn[ou + prev(j)];
      const Index        gt = ttag[ot + k], gu = ttag[ou + j];
      const Index        gbc = ttag[ot + next(k)], gca = ttag[ot + prev(k)];
      const Index        gad = ttag[ou + next(j)], gdb = ttag[ou + prev(j)];
      const std::uint8_t dt = tdir[ot + k], du = tdir[ou + j];
      const std::uint8_t dbc = tdir[ot + next(k)], dca = tdir[ot + prev(k)];
      const std::uint8_t dad = tdir[ou + next(j)], ddb = tdir[ou + prev(j)];
      const TriangleId   B = new_triangle(tlabel[t]), D = new_triangle(tlabel[u]);
      const TriangleId   A = t, C = u;
      set(A, a, p, c, D, B, nca, gt, invalid_index, gca, dt, 0, dca);
      set(B, p, b, c, C, nbc, A, gt, gbc, invalid_index, dt, dbc, 0);
      set(C, b, p, d, B, D, ndb, gu, invalid_index, gdb, du, 0, ddb);
      set(D, p, a, d, A, nad, C, gu, gad, invalid_index, du, dad, 0);
      replace_neighbor(nbc, t, B);
      replace_neighbor(nad, u, D);
      if (gt != invalid_index)
        ++n_constrained;
      vtri[b] = C;
      vtri[p] = A;
      vtri[a] = A;
      vtri[c] = A;
      vtri[d] = C;
      flip_stack.push_back({A, 2});
      flip_stack.push_back({B, 1});
      flip_stack.push_back({C, 2});
      flip_stack.push_back({D, 1});
    }

    /// Flips edge k of t (a→b, shared with u = (b, a, d)): t becomes (a, d, c) and u
    /// becomes (b, c, d), so the new edge c–d is edge 1 of t and edge 1 of u.
    void flip(TriangleId t, int k, TriangleId u, int j)
    {
      const std::size_t  ot = 3 * std::size_t(t), ou = 3 * std::size_t(u);
      const VertexId     a = tv[ot + k], b = tv[ot + next(k)], c = tv[ot + prev(k)];
      const VertexId     d   = tv[ou + prev(j)];
      const TriangleId   nbc = tn[ot + next(k)], nca = tn[ot + prev(k)];
      const TriangleId   nad = tn[ou + next(j)], ndb = tn[ou + prev(j)];
      const Index        gbc = ttag[ot + next(k)], gca = ttag[ot + prev(k)];
      const Index        gad = ttag[ou + next(j)], gdb = ttag[ou + prev(j)];
      const std::uint8_t dbc = tdir[ot + next(k)], dca = tdir[ot + prev(k)];
      const std::uint8_t dad = tdir[ou + next(j)], ddb = tdir[ou + prev(j)];
      set(t, a, d, c, nad, u, nca, gad, invalid_index, gca, dad, 0, dca);
      set(u, b, c, d, nbc, t, ndb, gbc, invalid_index, gdb, dbc, 0, ddb);
      replace_neighbor(nad, u, t);
      replace_neighbor(nbc, t, u);
      vtri[a] = t;
      vtri[b] = u;
      vtri[c] = t;
      vtri[d] = t;
    }

    /// Lawson's flips after an insertion: every stacked edge has the new point as the
    /// opposite vertex in its triangle; flip while the point across is in the circle.
    void restore_delaunay()
    {
      while (!flip_stack.empty())
        {
          const auto [t, k] = flip_stack.back();
          flip_stack.pop_back();
          const std::size_t o = 3 * std::size_t(t);
          const TriangleId  u = tn[o + k];
          if (u == invalid_index || ttag[o + k] != invalid_index)
            continue; // hull of the super-triangle, or a constraint: never flipped
          const int      j = index_of_neighbor(u, t);
          const VertexId d = tv[3 * std::size_t(u) + prev(j)];
          // A.6 / eq. (A3): d inside the circumcircle of the CCW triangle (a, b, p).
          if (incircle(P(tv[o + k]), P(tv[o + next(k)]), P(tv[o + prev(k)]), P(d)) > 0)
            {
              flip(t, k, u, j);
              // t = (a, d, p), u = (b, p, d): the edges opposite p are a–d and d–b.
              flip_stack.push_back({t, 0});
              flip_stack.push_back({u, 2});
            }
        }
    }

    /// Inserts p and returns its internal id (the existing one for a duplicate).
    VertexId insert(Point p, TriangleId hint)
    {
      if (!is_finite(p))
        throw NonFiniteError("point with non-finite coordinates given to the triangulation");
      const TriangleId t = walk(p, hint);
      if (t == invalid_index)
        {
          Location where;
          where.where = p;
          throw InputError("point lies outside the triangulation's bounding box", where);
        }
      const std::size_t o = 3 * std::size_t(t);
      for (int k = 0; k < 3; ++k)
        if (pts[tv[o + k]] == p)
          {
            last = t;
            return tv[o + k];
          }
      int on_edge = -1;
      for (int k = 0; k < 3; ++k)
        if (orient2d(P(tv[o + k]), P(tv[o + next(k)]), p) == 0)
          on_edge = k; // at most one: two zeros would mean p is a vertex
      if (on_edge >= 0 && tn[o + on_edge] == invalid_index)
        {
          Location where;
          where.where = p;
          throw InputError("point lies outside the triangulation's bounding box", where);
        }
      const VertexId v = static_cast<VertexId>(pts.size());
      pts.push_back(p);
      vtri.push_back(t);
      if (on_edge < 0)
        split_triangle(t, v);
      else
        split_edge(t, on_edge, v);
      restore_delaunay();
      last = vtri[v];
      return v;
    }

    // ---- insertion orders ----------------------------------------------------------

    /// BRIO: rounds of doubling size after a random shuffle (the last round holds half
    /// of the points), each round sorted along a Hilbert curve over the points' box.
    std::vector<Index> brio_order(const std::vector<Point> &points) const
    {
      const std::size_t  n = points.size();
      std::vector<Index> order(n);
      std::iota(order.begin(), order.end(), Index(0));
      if (n < 2)
        return order;
      std::mt19937 shuffle_rng(12345u); // fixed seed: reproducible meshes
      std::shuffle(order.begin(), order.end(), shuffle_rng);

      // Sort (key, index) pairs packed in 64 bits: one cheap integer sort per round.
      const std::vector<std::uint32_t> curve = detail::hilbert_positions(points);
      std::vector<std::uint64_t>       keys(n);
      for (std::size_t i = 0; i < n; ++i)
        keys[i] = (std::uint64_t(curve[order[i]]) << 32) | order[i];
      std::size_t end = n;
      while (end > 0)
        {
          // Round [begin, end): the second half of what remains; small first rounds merge.
          const std::size_t begin = end > 64 ? end / 2 : 0;
          std::sort(keys.begin() + begin, keys.begin() + end);
          end = begin;
        }
      for (std::size_t i = 0; i < n; ++i)
        order[i] = static_cast<Index>(keys[i] & 0xffffffffu);
      return order;
    }

    /// Renumbers the vertices created by the last batch (internal ids ≥ base) so that
    /// ids follow first appearance in the input; `ids` holds internal ids per input.
    void renumber_batch(VertexId base, std::vector<VertexId> &ids)
    {
      const std::size_t n_new = pts.size() - base;
      if (n_new == 0)
        return;
      std::vector<VertexId> perm(n_new, invalid_index);
      VertexId              next_id  = base;
      bool                  identity = true;
      for (VertexId &v : ids)
        if (v >= base)
          {
            VertexId &to = perm[v - base];
            if (to == invalid_index)
              {
                to       = next_id++;
                identity = identity && to == v;
              }
            v = to;
          }
      if (identity)
        return;
      std::vector<Point> new_pts(n_new);
      std::vector<Index> new_vtri(n_new);
      for (std::size_t i = 0; i < n_new; ++i)
        {
          new_pts[perm[i] - base]  = pts[base + i];
          new_vtri[perm[i] - base] = vtri[base + i];
        }
      std::copy(new_pts.begin(), new_pts.end(), pts.begin() + base);
      std::copy(new_vtri.begin(), new_vtri.end(), vtri.begin() + base);
      for (VertexId &v : tv)
        if (v >= base)
          v = perm[v - base];
    }

    std::vector<VertexId> insert_batch(const std::vector<Point> &points, bool reorder,
                                       const StageProgress &progress = {})
    {
      for (std::size_t i = 0; i < points.size(); ++i)
        if (!is_finite(points[i]))
          {
            Location where;
            where.vertex = static_cast<int>(i);
            throw NonFiniteError("point with non-finite coordinates given to the triangulation", where);
          }
      reserve(points.size());
      const VertexId        base = static_cast<VertexId>(pts.size());
      std::vector<VertexId> ids(points.size());
      if (reorder)
        {
          // Gather the points in insertion order first: independent loads overlap their
          // cache misses, which the dependent chain of walks and flips cannot.
          const std::vector<Index> order = brio_order(points);
          std::vector<Point>       ordered(order.size());
          for (std::size_t i = 0; i < order.size(); ++i)
            ordered[i] = points[order[i]];
          ProgressTicker tick(progress, static_cast<double>(order.size()));
          for (std::size_t i = 0; i < order.size(); ++i)
            {
              ids[order[i]] = insert(ordered[i], invalid_index);
              tick(i);
            }
        }
      else
        for (std::size_t i = 0; i < points.size(); ++i)
          ids[i] = insert(points[i], invalid_index);
      renumber_batch(base, ids);
      for (VertexId &v : ids)
        v -= n_super;
      return ids;
    }

    // ---- constraints ---------------------------------------------------------------

    /// The half-edge x→y as (triangle, edge index); x or y must be a real vertex.
    std::pair<TriangleId, int> find_halfedge(VertexId x, VertexId y) const
    {
      const bool       around_x = x >= n_super;
      const VertexId   pivot = around_x ? x : y, other = around_x ? y : x;
      const TriangleId start = vtri[pivot];
      TriangleId       t     = start;
      do
        {
          const int i = index_of_vertex(t, pivot);
          if (tv[3 * t + next(i)] == other)
            {
              if (around_x)
                return {t, i};
              const TriangleId u = tn[3 * t + i];
              return {u, index_of_neighbor(u, t)};
            }
          t = tn[3 * t + prev(i)]; // next triangle counter-clockwise around the pivot
        }
      while (t != start && t != invalid_index);
      return {invalid_index, -1};
    }

    [[noreturn]] void throw_crossing(Index tag, Index other, Point crossing) const
    {
      std::ostringstream msg;
      msg.precision(17);
      msg << "constraint " << tag << " crosses constraint " << other << " at (" << crossing.x << ", "
          << crossing.y << ")";
      Location where;
      where.segment = static_cast<int>(tag);
      where.where   = crossing;
      throw IntersectionError(msg.str(), where, static_cast<int>(other), crossing);
    }

    /// Marks edge k of t (running v→w along the constraint) with `tag`.
    void mark(TriangleId t, int k, Index tag)
    {
      const std::size_t o   = 3 * std::size_t(t);
      const Index       old = ttag[o + k];
      if (old != invalid_index && old != tag)
        throw_crossing(tag, old, P(tv[o + k])); // collinear overlap with another constraint
      const TriangleId u = tn[o + k];
      const int        j = index_of_neighbor(u, t);
      if (old == invalid_index)
        ++n_constrained;
      ttag[o + k]                  = tag;
      tdir[o + k]                  = 1;
      ttag[3 * std::size_t(u) + j] = tag;
      tdir[3 * std::size_t(u) + j] = 0;
    }

    static bool same_direction(Point v, Point q, Point b)
    {
      // For collinear v, q, b: q lies on the ray v→b iff the coordinate differences
      // have the same signs (exact: sign of a difference of doubles is exact).
      auto sgn = [](double x) { return (x > 0) - (x < 0); };
      return sgn(q.x - v.x) == sgn(b.x - v.x) && sgn(q.y - v.y) == sgn(b.y - v.y);
    }

    /// Recovers the constraint from v towards b up to the first vertex on it (b, or a
    /// vertex exactly on the segment) and returns that vertex.
    VertexId recover_piece(VertexId v, VertexId b, Index tag)
    {
      TriangleId t = invalid_index;
      int        i = 0;
      if (const VertexId reached = leave_vertex(v, b, tag, t, i); reached != invalid_index)
        return reached;
      const VertexId end = collect_crossed_edges(v, b, tag, t, i);
      flip_crossed_edges(v, end);
      const auto [tc, kc] = find_halfedge(v, end);
      mark(tc, kc, tag);
      restore_delaunay_around_constraint();
      return end;
    }

    /// Turns around v for the direction of b. If an edge of the star already runs
    /// along v→b (to b or to a vertex on the segment), marks it and returns its other
    /// end; else sets t (corner i at v) to the triangle whose opposite edge the segment
    /// crosses and returns invalid_index.
    VertexId leave_vertex(VertexId v, VertexId b, Index tag, TriangleId &t, int &i)
    {
      const Point      pv = P(v), pb = P(b);
      const TriangleId start = vtri[v];
      t                      = start;
      for (;;)
        {
          i                = index_of_vertex(t, v);
          const VertexId q = tv[3 * t + next(i)], r = tv[3 * t + prev(i)];
          if (q == b)
            {
              mark(t, i, tag);
              return b;
            }
          const int oq = orient2d(pv, pb, P(q));
          if (oq == 0 && same_direction(pv, P(q), pb))
            {
              mark(t, i, tag);
              return q;
            }
          if (oq < 0 && r != b && orient2d(pv, pb, P(r)) > 0)
            return invalid_index; // the segment leaves v through edge q–r of t
          t = tn[3 * t + prev(i)];
          if (t == start || t == invalid_index)
            throw Error("triangulation: constraint direction not found around a vertex");
        }
    }

    /// Walks from triangle t (corner i at v) across the triangles the segment v→b
    /// crosses, collecting the crossed edges in edge_queue as (right, left) pairs seen
    /// from v→b, up to the first vertex on the segment, which it returns.
    /// @throws IntersectionError when a crossed edge is constrained.
    VertexId collect_crossed_edges(VertexId v, VertexId b, Index tag, TriangleId t, int i)
    {
      const Point pv = P(v), pb = P(b);
      edge_queue.clear();
      VertexId   R = tv[3 * t + next(i)], L = tv[3 * t + prev(i)];
      TriangleId cur = t;
      int        e   = next(i);
      VertexId   end;
      for (;;)
        {
          const Index other = ttag[3 * cur + e];
          if (other != invalid_index)
            {
              // Crossing point of v→b with R–L (only reported, never compared).
              const Point  d1 = pb - pv, d2 = P(L) - P(R);
              const double s = cross(P(R) - pv, d2) / cross(d1, d2);
              throw_crossing(tag, other, pv + s * d1);
            }
          edge_queue.push_back({R, L});
          const TriangleId u = tn[3 * cur + e];
          const int        j = index_of_neighbor(u, cur);
          const VertexId   s = tv[3 * u + prev(j)];
          if (s == b)
            {
              end = b;
              break;
            }
          const int os = orient2d(pv, pb, P(s));
          if (os == 0)
            {
              end = s;
              break;
            }
          if (os < 0)
            {
              R = s;
              e = prev(j); // edge s→L of u
            }
          else
            {
              L = s;
              e = next(j); // edge R→s of u
            }
          cur = u;
        }
      return end;
    }

    /// Sloan's recovery: flips the crossed edges of edge_queue whose quadrilateral is
    /// strictly convex; a new edge that still crosses v→end goes back into the queue,
    /// the others onto edge_stack for the Delaunay restoration.
    void flip_crossed_edges(VertexId v, VertexId end)
    {
      const Point pv = P(v), pe = P(end);
      edge_stack.clear();
      std::size_t head = 0;
      while (head < edge_queue.size())
        {
          const auto [x, y]  = edge_queue[head++];
          const auto [tt, k] = find_halfedge(x, y);
          const TriangleId u = tn[3 * tt + k];
          const int        j = index_of_neighbor(u, tt);
          const VertexId   c = tv[3 * tt + prev(k)], d = tv[3 * u + prev(j)];
          if (orient2d(P(c), P(d), P(x)) * orient2d(P(c), P(d), P(y)) < 0)
            {
              flip(tt, k, u, j);
              if (orient2d(pv, pe, P(c)) * orient2d(pv, pe, P(d)) < 0)
                edge_queue.push_back({c, d});
              else
                edge_stack.push_back({c, d});
            }
          else
            edge_queue.push_back({x, y});
          // Keep the queue from growing without bound: drop the consumed prefix.
          if (head > 1024 && head * 2 > edge_queue.size())
            {
              edge_queue.erase(edge_queue.begin(), edge_queue.begin() + head);
              head = 0;
            }
        }
    }

    /// Lawson flips from the new edges on edge_stack until the constrained Delaunay
    /// property holds.
    void restore_delaunay_around_constraint()
    {
      while (!edge_stack.empty())
        {
          const auto [x, y] = edge_stack.back();
          edge_stack.pop_back();
          const auto [tt, k] = find_halfedge(x, y);
          if (tt == invalid_index || ttag[3 * tt + k] != invalid_index)
            continue;
          const TriangleId u = tn[3 * tt + k];
          if (u == invalid_index)
            continue;
          const int      j = index_of_neighbor(u, tt);
          const VertexId c = tv[3 * tt + prev(k)], d = tv[3 * u + prev(j)];
          if (incircle(P(x), P(y), P(c), P(d)) > 0)
            {
              flip(tt, k, u, j);
              edge_stack.push_back({x, d});
              edge_stack.push_back({d, y});
              edge_stack.push_back({y, c});
              edge_stack.push_back({c, x});
            }
        }
    }
  };

  // ---- public interface ----------------------------------------------------------------

  Triangulation::Triangulation(const BoundingBox &box, std::size_t expected)
      : impl_(std::make_unique<Impl>(box, expected))
  {
  }

  Triangulation Triangulation::clone() const
  {
    Triangulation copy(BoundingBox{}, 0);
    *copy.impl_ = *impl_;
    return copy;
  }

  Triangulation::~Triangulation()                                    = default;
  Triangulation::Triangulation(Triangulation &&) noexcept            = default;
  Triangulation &Triangulation::operator=(Triangulation &&) noexcept = default;

  std::vector<VertexId> Triangulation::insert_points(const std::vector<Point> &points,
                                                     const StageProgress      &progress)
  {
    return impl_->insert_batch(points, true, progress);
  }

  std::vector<VertexId> Triangulation::insert_points_in_order(const std::vector<Point> &points)
  {
    return impl_->insert_batch(points, false);
  }

  VertexId Triangulation::insert_point(Point p, TriangleId hint)
  {
    return impl_->insert(p, hint) - n_super;
  }

  void Triangulation::insert_constraint(VertexId a, VertexId b, Index tag)
  {
    const std::size_t n = n_vertices();
    if (a >= n || b >= n)
      {
        Location where;
        where.segment = static_cast<int>(tag);
        throw InputError("constraint refers to a vertex that does not exist", where);
      }
    if (a == b)
      {
        Location where;
        where.segment = static_cast<int>(tag);
        where.where   = point(a);
        throw InputError("constraint of zero length", where);
      }
    VertexId       v = a + n_super;
    const VertexId w = b + n_super;
    while (v != w)
      v = impl_->recover_piece(v, w, tag);
  }

  TriangleId Triangulation::locate(Point p, TriangleId hint) const
  {
    return impl_->walk(p, hint);
  }

  std::size_t Triangulation::n_vertices() const
  {
    return impl_->pts.size() - n_super;
  }
  std::size_t Triangulation::n_triangles() const
  {
    return impl_->tlabel.size();
  }
  bool Triangulation::is_live(TriangleId t) const
  {
    return t < impl_->tlabel.size();
  }
  Point Triangulation::point(VertexId v) const
  {
    return impl_->pts[v + n_super];
  }

  VertexId Triangulation::vertex(TriangleId t, int k) const
  {
    const VertexId v = impl_->tv[3 * std::size_t(t) + k];
    return v < n_super ? invalid_index : v - n_super;
  }

  TriangleId Triangulation::neighbor(TriangleId t, int k) const
  {
    return impl_->tn[3 * std::size_t(t) + k];
  }

  bool Triangulation::touches_super(TriangleId t) const
  {
    const std::size_t o = 3 * std::size_t(t);
    return impl_->tv[o] < n_super || impl_->tv[o + 1] < n_super || impl_->tv[o + 2] < n_super;
  }

  Index Triangulation::constraint_tag(TriangleId t, int k) const
  {
    return impl_->ttag[3 * std::size_t(t) + k];
  }

  std::size_t Triangulation::n_constrained_edges() const
  {
    return impl_->n_constrained;
  }

  int Triangulation::label(TriangleId t) const
  {
    return impl_->tlabel[t];
  }
  void Triangulation::set_label(TriangleId t, int label)
  {
    impl_->tlabel[t] = label;
  }

  std::vector<Index> Triangulation::components(std::vector<int> *depth) const
  {
    const Impl        &m  = *impl_;
    const std::size_t  nt = m.tlabel.size();
    std::vector<Index> comp(nt, invalid_index);
    std::vector<int>   dist(nt, -1);
    // Layered flood: depth d floods through unconstrained edges; the constrained edges
    // met on the way seed depth d + 1 (a 0–1 breadth-first search).
    std::vector<TriangleId> layer, next_layer, stack;
    for (TriangleId t = 0; t < nt; ++t)
      if (touches_super(t))
        layer.push_back(t);
    Index n_comp = 0;
    for (int d = 0; !layer.empty(); ++d)
      {
        next_layer.clear();
        for (TriangleId seed : layer)
          {
            if (comp[seed] != invalid_index)
              continue;
            const Index c = n_comp++;
            comp[seed]    = c;
            dist[seed]    = d;
            stack.assign(1, seed);
            while (!stack.empty())
              {
                const TriangleId t = stack.back();
                stack.pop_back();
                for (int k = 0; k < 3; ++k)
                  {
                    const TriangleId u = m.tn[3 * t + k];
                    if (u == invalid_index || comp[u] != invalid_index)
                      continue;
                    if (m.ttag[3 * t + k] == invalid_index)
                      {
                        comp[u] = c;
                        dist[u] = d;
                        stack.push_back(u);
                      }
                    else
                      next_layer.push_back(u);
                  }
              }
          }
        std::swap(layer, next_layer);
      }
    if (depth)
      {
        depth->assign(n_comp, -1);
        for (TriangleId t = 0; t < nt; ++t)
          if (comp[t] != invalid_index)
            (*depth)[comp[t]] = dist[t];
      }
    return comp;
  }

  Mesh Triangulation::extract(const std::vector<int> &tag_marker) const
  {
    const Impl       &m  = *impl_;
    const std::size_t nt = m.tlabel.size();
    Mesh              mesh;
    detail::reserve_huge(mesh.points, m.pts.size() - n_super);
    mesh.points.assign(m.pts.begin() + n_super, m.pts.end());
    detail::assign_huge(mesh.vertex_flags, mesh.points.size(), std::uint8_t(0));

    // Output triangles are numbered by their smallest vertex (a counting sort): the
    // vertices come in front order, so a vertex's star then sits in a few nearby cache
    // lines for the stages that walk the mesh (smoothing, quality).
    std::vector<TriangleId> compact;
    detail::assign_huge(compact, nt, invalid_index);
    const std::size_t  nv = mesh.points.size();
    std::vector<Index> first(nv + 1, 0);
    auto               key = [&](TriangleId t) {
      return std::min(
                               {m.tv[3 * std::size_t(t)], m.tv[3 * std::size_t(t) + 1], m.tv[3 * std::size_t(t) + 2]}) -
             n_super;
    };
    TriangleId n_out = 0;
    for (TriangleId t = 0; t < nt; ++t)
      if (m.tlabel[t] != no_label && !touches_super(t))
        {
          ++first[key(t) + 1];
          ++n_out;
        }
    for (std::size_t v = 0; v < nv; ++v)
      first[v + 1] += first[v];
    for (TriangleId t = 0; t < nt; ++t)
      if (m.tlabel[t] != no_label && !touches_super(t))
        compact[t] = first[key(t)]++;

    detail::assign_huge(mesh.triangles, 3 * std::size_t(n_out), VertexId(0));
    detail::assign_huge(mesh.neighbors, 3 * std::size_t(n_out), TriangleId(0));
    detail::assign_huge(mesh.constrained_edge, 3 * std::size_t(n_out), std::uint8_t(0));
    detail::assign_huge(mesh.triangle_region, std::size_t(n_out), 0);
    for (TriangleId t = 0; t < nt; ++t)
      {
        const TriangleId c = compact[t];
        if (c == invalid_index)
          continue;
        mesh.triangle_region[c] = m.tlabel[t];
        for (int k = 0; k < 3; ++k)
          {
            const std::size_t o = 3 * std::size_t(t) + k, oc = 3 * std::size_t(c) + k;
            mesh.triangles[oc]        = m.tv[o] - n_super;
            const TriangleId u        = m.tn[o];
            mesh.neighbors[oc]        = u == invalid_index ? invalid_index : compact[u];
            const Index tag           = m.ttag[o];
            mesh.constrained_edge[oc] = tag != invalid_index;
            if (tag == invalid_index)
              continue;
            const VertexId a = m.tv[o] - n_super, b = m.tv[3 * std::size_t(t) + next(k)] - n_super;
            mesh.vertex_flags[a] |= vertex_boundary;
            mesh.vertex_flags[b] |= vertex_boundary;
            // List each constrained edge once: from this side if the other side is not
            // output, else from the lower triangle id.
            if (mesh.neighbors[oc] != invalid_index && u < t)
              continue;
            BoundaryEdge edge;
            edge.a       = m.tdir[o] ? a : b;
            edge.b       = m.tdir[o] ? b : a;
            edge.segment = tag;
            edge.marker  = tag < tag_marker.size() ? tag_marker[tag] : 0;
            mesh.boundary_edges.push_back(edge);
          }
      }
    return mesh;
  }
} // namespace afd
