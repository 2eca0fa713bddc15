// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file improvement.cpp
/// Stage 6 of the pipeline: the quality-improvement rounds (improvement.h).
///
/// Specificities of this implementation: a round does no local surgery on the mesh;
/// it only chooses the free nodes of the next round, and the pipeline triangulates and
/// smooths them again from the boundary triangulation. A round is kept only if it
/// leaves fewer bad triangles than the best so far (mesher.cpp). The smallest angle is
/// smallest_angle() of quality.h, the same atan2 of every corner as the quality
/// measures.
///
/// After the rounds, repair_small_angles() does local surgery on what is left: for
/// each triangle below the target whose small angle is not the input's (its corner
/// lies in a sector between input segments narrower than the target), it tries in
/// turn (1) moving its free vertices (a compass search for the least total shortfall
/// of the star's smallest angles below the target, then the best shapes: maximising
/// the smallest angle alone distorted the rest of the star and raised mean f_T), (2)
/// an edge flip by the same measure (Lawson's flip with the smallest angles instead of
/// the circumcircle), then (1) round it, (3) splitting its longest edge, if that is
/// not constrained, at a point then placed by (1), with flips and (1) round it: the
/// Steiner point of an obtuse triangle of boundary nodes, such as a wide input
/// corner filled by one triangle; while a triangle it touched stays below the target,
/// a second and a third on that one's longest edge (a corner between input vertices
/// that needs two free vertices). On a whole domain also (1b) sliding its boundary
/// nodes along their straight segments, (1c) removing one (a node too near an input
/// vertex, across a sector under twice the target that an edge to it splits: an edge
/// collapse, with the link condition), and (4) a boundary node at the midpoint of a
/// border edge. Moves aim 0.1° above the target, so that a search stopping a hair
/// below it still counts. Each attempt is a transaction over the triangles
/// it touches, kept only if it leaves fewer of them below the target, with less
/// total shortfall and a worst angle not lower (unless at the target): a mere
/// improvement of a triangle that stays bad (next to input vertices much closer than
/// h) cost mean f_T on the corpus for no triangle gained. The attempts are local, so
/// a mesh with no bad triangle costs nothing (the caller has counted them).

#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/pipeline/improvement.h>
#include <afd/pipeline/quality.h>

#include "pipeline/smoothing_support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace afd
{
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

  std::size_t remove_bad_nodes(const Mesh &mesh, double min_angle_deg, std::vector<Point> &interior)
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

  namespace
  {
    // Sweeps of repair_small_angles(): the first over every bad triangle, the next
    // over those the kept repairs touched; a bound on the work.
    constexpr int repair_sweeps = 3;

    // The margin above the target the moves aim at (radians: 0.1°).
    constexpr double aim_margin = 0.1 * M_PI / 180.0;

    // Steiner points one attempt of step (3) may add.
    constexpr std::size_t steiner_per_repair = 3;

    // The angle at p between the edges to q and r, in [0, π] (as quality.cpp).
    double corner_angle(Point p, Point q, Point r)
    {
      const Point u = q - p, v = r - p;
      return std::atan2(std::abs(cross(u, v)), dot(u, v));
    }

    // The smallest angle of triangle abc, or −1 if it is not positively oriented
    // (exact orient2d), so that an inverted triangle loses every comparison.
    double min_angle(Point a, Point b, Point c)
    {
      if (orient2d(a, b, c) <= 0)
        return -1.0;
      return std::min({corner_angle(a, b, c), corner_angle(b, c, a), corner_angle(c, a, b)});
    }

    // The local surgery of repair_small_angles() on a mesh with neighbours, as
    // transactions: every triangle an operation changes, and every triangle around a
    // vertex it moves, is saved first with its smallest angle; commit() keeps the
    // changes if fewer of the saved and the new triangles are below the target and
    // they are better() for them, otherwise it restores them.
    class AngleRepair
    {
    public:
      AngleRepair(Mesh &mesh, double limit)
          : mesh_(mesh)
          , limit_(limit)
          , has_regions_(mesh.triangle_region.size() == mesh.n_triangles())
          , has_curves_(!mesh.vertex_curve.empty())
      {
        if (mesh_.constrained_edge.size() != mesh_.triangles.size())
          mesh_.constrained_edge.resize(mesh_.triangles.size(), 0);
        hint_.assign(mesh_.n_vertices(), invalid_index);
        for (Index i = 0; i < mesh_.triangles.size(); ++i)
          hint_[mesh_.triangles[i]] = static_cast<TriangleId>(i / 3);
      }

      // The smallest angle of triangle t.
      double angle(TriangleId t) const
      {
        const VertexId *v = &mesh_.triangles[3 * t];
        if (v[0] == invalid_index)
          return M_PI; // removed by a collapse
        return min_angle(mesh_.points[v[0]], mesh_.points[v[1]], mesh_.points[v[2]]);
      }

      // True if corner k of triangle t lies in a sector of the domain narrower than
      // the target: the input's own angle (the sector is bounded by constrained edges or
      // the border of the mesh, on both sides).
      bool input_angle(TriangleId t, int k) const
      {
        const VertexId v     = mesh_.triangles[3 * t + k];
        double         total = 0.0;
        // Counter-clockwise round v, then clockwise, summing the corners at v.
        for (int dir = 0; dir < 2; ++dir)
          {
            TriangleId s = t;
            for (std::size_t guard = 0; guard < 64; ++guard)
              {
                const Index i = detail::corner_slot(mesh_, s, v);
                if (dir == 0 || s != t)
                  total += corner_angle(mesh_.points[v], mesh_.points[mesh_.triangles[next_triangle_slot(i)]],
                                        mesh_.points[mesh_.triangles[previous_triangle_slot(i)]]);
                if (total >= limit_)
                  return false;
                // ccw: across the edge into v (slot before i); cw: the edge out of v (slot i).
                const Index e = dir == 0 ? previous_triangle_slot(i) : i;
                if (mesh_.constrained_edge[e] || mesh_.neighbors[e] == invalid_index)
                  break;
                s = mesh_.neighbors[e];
                if (s == t)
                  return false; // round v: an interior vertex
              }
          }
        return total < limit_;
      }

      // The triangles round free vertex v, counter-clockwise; false if v is on a
      // constrained edge or the border of the mesh (it must not move).
      bool star(VertexId v, std::vector<TriangleId> &out) const
      {
        out.clear();
        if (mesh_.vertex_flags[v] & vertex_boundary)
          return false;
        const TriangleId t = hint_[v];
        if (t == invalid_index)
          return false;
        TriangleId s = t;
        do
          {
            out.push_back(s);
            const Index e = previous_triangle_slot(detail::corner_slot(mesh_, s, v));
            if (mesh_.constrained_edge[e] || mesh_.neighbors[e] == invalid_index || out.size() > 64)
              return false;
            s = mesh_.neighbors[e];
          }
        while (s != t);
        return true;
      }

      // The triangles round vertex v, counter-clockwise; on the border of the mesh,
      // from one border edge to the other. False if the walk finds no end (a broken
      // mesh) or more than 64 triangles.
      bool fan(VertexId v, std::vector<TriangleId> &out) const
      {
        out.clear();
        const TriangleId t = hint_[v];
        if (t == invalid_index)
          return false;
        // Clockwise to the first triangle of the fan (or all the way round).
        TriangleId first = t;
        for (std::size_t guard = 0;; ++guard)
          {
            const TriangleId s = mesh_.neighbors[detail::corner_slot(mesh_, first, v)];
            if (s == invalid_index || s == t)
              break;
            if (guard > 64)
              return false;
            first = s;
          }
        TriangleId s = first;
        do
          {
            out.push_back(s);
            s = mesh_.neighbors[previous_triangle_slot(detail::corner_slot(mesh_, s, v))];
            if (out.size() > 64)
              return false;
          }
        while (s != invalid_index && s != first);
        return true;
      }

      // How the triangles of star_ would be with their vertex v at q.
      struct Score
      {
        double shortfall = 0.0, shape = 0.0, worst = M_PI;
      };
      Score score(VertexId v, Point q) const
      {
        Score r;
        for (const TriangleId s : star_)
          {
            const Index i  = detail::corner_slot(mesh_, s, v);
            const Point b  = mesh_.points[mesh_.triangles[next_triangle_slot(i)]],
                        c  = mesh_.points[mesh_.triangles[previous_triangle_slot(i)]];
            const double a = min_angle(q, b, c);
            r.worst        = std::min(r.worst, a);
            r.shortfall += shortfall(a);
            r.shape += 1.0 - detail::mean_ratio(q, b, c);
          }
        return r;
      }
      // Less shortfall, or as little and better shapes.
      static bool lower(const Score &x, const Score &y)
      {
        return x.shortfall < y.shortfall - 1e-12 || (x.shortfall <= y.shortfall + 1e-12 && x.shape < y.shape);
      }
      // Moves v to q within the transaction (the triangles of star_ saved).
      void move(VertexId v, Point q)
      {
        for (const TriangleId s : star_)
          save(s);
        save_point(v);
        mesh_.points[v] = q;
      }

      // (1) Moves free vertex v to where its star is furthest above the target: the
      // least total shortfall of the smallest angles below the target, then (among
      // positions as good) the best shapes, the sum of 1 − mean ratio (a move that
      // only maximised the smallest angle would distort the rest of the star); the
      // star's worst angle does not fall below min(its worst now, the target). A
      // compass search from its position. Unless `shape_too`, only a star below the
      // target moves. @return true if it moved.
      bool relocate(VertexId v, bool shape_too = false)
      {
        if (!star(v, star_))
          return false;
        const Point p0     = mesh_.points[v];
        double      length = 0.0;
        for (const TriangleId s : star_)
          {
            const Index i = detail::corner_slot(mesh_, s, v);
            const Point e = mesh_.points[mesh_.triangles[next_triangle_slot(i)]] - p0;
            length += std::sqrt(dot(e, e));
          }
        const Score f0 = score(v, p0);
        if (f0.shortfall <= 0.0 && !shape_too)
          return false; // every angle of the star meets the target
        const double floor = std::min(f0.worst, limit_);
        double       step  = 0.25 * length / static_cast<double>(star_.size());
        Point        best  = p0;
        Score        f     = f0;
        // Eight directions, the step halved when none improves, down to 2^-12 of it.
        static const Point dirs[8] = {
            {1, 0},  {0.70710678, 0.70710678},   {0, 1},  {-0.70710678, 0.70710678},
            {-1, 0}, {-0.70710678, -0.70710678}, {0, -1}, {0.70710678, -0.70710678}};
        for (int halvings = 0; halvings < 12;)
          {
            bool improved = false;
            for (const Point &d : dirs)
              {
                const Point q = best + step * d;
                const Score g = score(v, q);
                if (g.worst >= floor && lower(g, f))
                  f = g, best = q, improved = true;
              }
            if (!improved)
              step *= 0.5, ++halvings;
          }
        if (!(f.shortfall < f0.shortfall - 1e-12 || (shape_too && lower(f, f0))))
          return false;
        move(v, best);
        return true;
      }

      // True if v is a boundary node inside a straight input segment (no input vertex,
      // no curve) with exactly two constrained edges, to `ends`, on one straight line;
      // its fan in star_.
      bool segment_node(VertexId v, std::array<VertexId, 2> &ends)
      {
        if (!(mesh_.vertex_flags[v] & vertex_boundary) || (mesh_.vertex_flags[v] & vertex_input) ||
            (has_curves_ && mesh_.vertex_curve[v] != invalid_index) || !fan(v, star_))
          return false;
        int n_ends = 0;
        for (const TriangleId s : star_)
          {
            const Index i = detail::corner_slot(mesh_, s, v);
            for (const Index e : {i, previous_triangle_slot(i)})
              {
                if (!mesh_.constrained_edge[e] && mesh_.neighbors[e] != invalid_index)
                  continue;
                const VertexId w = mesh_.triangles[e == i ? next_triangle_slot(i) : e];
                if ((n_ends > 0 && ends[0] == w) || (n_ends > 1 && ends[1] == w))
                  continue;
                if (n_ends == 2)
                  return false; // more than two constrained edges
                ends[n_ends++] = w;
              }
          }
        if (n_ends != 2)
          return false;
        const Point  a = mesh_.points[ends[0]], d = mesh_.points[ends[1]] - a;
        const double l2 = dot(d, d);
        return l2 > 0.0 && std::abs(cross(d, mesh_.points[v] - a)) <= 1e-9 * l2;
      }

      // (1b) Slides boundary node v along its input segment, between its two
      // neighbours on it, to where its fan is furthest above the target (the measure of
      // (1), a compass search on the segment): a node the boundary stage placed too
      // near an input vertex for the triangle that closes the corner. Only nodes inside
      // a straight segment move (no input vertex, no curve); both sides of an interface
      // are in the fan. @return true if it moved.
      bool slide(VertexId v)
      {
        std::array<VertexId, 2> ends{};
        if (!segment_node(v, ends))
          return false;
        const Point  p0 = mesh_.points[v], a = mesh_.points[ends[0]], d = mesh_.points[ends[1]] - a;
        const double l2 = dot(d, d);
        const Score  f0 = score(v, p0);
        if (f0.shortfall <= 0.0)
          return false;
        const double floor = std::min(f0.worst, limit_);
        const double u0    = dot(p0 - a, d) / l2;
        double       u = u0, step = 0.125;
        Score        f = f0;
        for (int halvings = 0; halvings < 12;)
          {
            bool improved = false;
            for (const double sign : {1.0, -1.0})
              {
                const double w = u + sign * step;
                if (w < 0.05 || w > 0.95)
                  continue;
                const Score g = score(v, a + w * d);
                if (g.worst >= floor && lower(g, f))
                  f = g, u = w, improved = true;
              }
            if (!improved)
              step *= 0.5, ++halvings;
          }
        if (!(f.shortfall < f0.shortfall - 1e-12))
          return false;
        move(v, a + u * d);
        return true;
      }

      // (1c) Removes boundary node v: the edge to one of its two neighbours w on the
      // segment collapses (the triangles on it go, v becomes w in the others, the two
      // boundary edges one). For a node the boundary stage placed where the corner it
      // faces cannot take two triangles of the target (a sector under twice the target
      // split by an edge to it). Only if every triangle left is positively oriented and
      // the link condition holds (the vertices next to both v and w are just the apexes
      // of the triangles on v–w), the better end by (1)'s measure.
      // @return true if v was removed.
      bool remove_node(VertexId v)
      {
        std::array<VertexId, 2> ends{};
        if (!segment_node(v, ends))
          return false;
        const std::vector<TriangleId> fan_v = star_;
        VertexId                      best  = invalid_index;
        Score                         f_best;
        for (const VertexId w : ends)
          {
            Score       f;
            std::size_t n_left = 0;
            bool        valid  = true;
            for (const TriangleId s : fan_v)
              {
                const Index    i = detail::corner_slot(mesh_, s, v);
                const VertexId b = mesh_.triangles[next_triangle_slot(i)],
                               c = mesh_.triangles[previous_triangle_slot(i)];
                if (b == w || c == w)
                  continue;
                const double a = min_angle(mesh_.points[w], mesh_.points[b], mesh_.points[c]);
                valid          = valid && a > 0.0;
                f.worst        = std::min(f.worst, a);
                f.shortfall += shortfall(a);
                f.shape += 1.0 - detail::mean_ratio(mesh_.points[w], mesh_.points[b], mesh_.points[c]);
                ++n_left;
              }
            if (!valid || n_left == 0 || !link_condition(v, w, fan_v))
              continue;
            if (best == invalid_index || lower(f, f_best))
              best = w, f_best = f;
          }
        if (best == invalid_index)
          return false;
        collapse(v, best, fan_v);
        return true;
      }

      // The vertices next to both v and w are the apexes of the triangles of `fan_v`
      // on edge v–w (else the collapse would join two edges or fold the mesh).
      bool link_condition(VertexId v, VertexId w, const std::vector<TriangleId> &fan_v)
      {
        std::vector<TriangleId> &fan_w = scratch_;
        if (!fan(w, fan_w))
          return false;
        std::vector<VertexId> &ring = ring_;
        ring.clear();
        for (const TriangleId s : fan_w)
          for (int m = 0; m < 3; ++m)
            ring.push_back(mesh_.triangles[3 * s + m]);
        std::size_t n_apexes = 0, n_common = 0;
        for (const TriangleId s : fan_v)
          {
            const Index    i = detail::corner_slot(mesh_, s, v);
            const VertexId b = mesh_.triangles[next_triangle_slot(i)],
                           c = mesh_.triangles[previous_triangle_slot(i)];
            if (b == w || c == w)
              ++n_apexes;
          }
        // Each vertex of v's ring once (a fan lists its inner vertices twice).
        std::vector<VertexId> &ring_v = ring_v_;
        ring_v.clear();
        for (const TriangleId s : fan_v)
          for (int m = 0; m < 3; ++m)
            ring_v.push_back(mesh_.triangles[3 * s + m]);
        std::sort(ring_v.begin(), ring_v.end());
        ring_v.erase(std::unique(ring_v.begin(), ring_v.end()), ring_v.end());
        for (const VertexId x : ring_v)
          if (x != v && x != w && std::find(ring.begin(), ring.end(), x) != ring.end())
            ++n_common;
        return n_common == n_apexes;
      }

      // Collapses edge v–w of the fan `fan_v` of v into w (remove_node()).
      void collapse(VertexId v, VertexId w, const std::vector<TriangleId> &fan_v)
      {
        auto &tri = mesh_.triangles;
        auto &nb  = mesh_.neighbors;
        auto &con = mesh_.constrained_edge;
        for (const TriangleId s : fan_v)
          save_around(s);
        // Each triangle (v, w, x) goes: its neighbours across w–x and x–v meet.
        for (const TriangleId s : fan_v)
          {
            const Index    i = detail::corner_slot(mesh_, s, v);
            const VertexId b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
            if (b != w && c != w)
              continue;
            const Index        e_x = b == w ? previous_triangle_slot(i) : i; // the edge x–v
            const Index        e_w = next_triangle_slot(i);                  // the edge w–x
            const TriangleId   n_x = nb[e_x], n_w = nb[e_w];
            const std::uint8_t k = con[e_x] | con[e_w];
            for (const auto &[n, other] : {std::pair{n_x, n_w}, std::pair{n_w, n_x}})
              if (n != invalid_index)
                for (Index m = 3 * n; m < 3 * n + 3; ++m)
                  if (nb[m] == s)
                    nb[m] = other, con[m] = k;
            for (Index m = 3 * s; m < 3 * s + 3; ++m)
              tri[m] = invalid_index, nb[m] = invalid_index, con[m] = 0;
          }
        for (const TriangleId s : fan_v)
          if (tri[3 * s] != invalid_index)
            {
              tri[detail::corner_slot(mesh_, s, v)] = w;
              for (int m = 0; m < 3; ++m)
                hint_[tri[3 * s + m]] = s;
            }
        hint_[v] = invalid_index;
        // The boundary edges u–v and v–w become u–w.
        for (const std::size_t e : boundary_edges_of(v))
          {
            BoundaryEdge &be = mesh_.boundary_edges[e];
            saved_edges_.emplace_back(e, be);
            if (be.a == w || be.b == w)
              be.a = be.b = invalid_index; // gone: drop_removed() drops it
            else
              {
                (be.a == v ? be.a : be.b) = w;
                index_edge(w, e);
              }
          }
      }

      // The entries of Mesh::boundary_edges with end v: an index of the entries as they
      // were, made at the first call (O(n log n); the linear search it replaces took
      // half the time of a mesh with 5·10^4 attempts, `cdt/debug2`), and per vertex the
      // entries the kept changes gave it since; every candidate is checked against the
      // entry as it is now (an entry changed since the index was made is stale there).
      const std::vector<std::size_t> &boundary_edges_of(VertexId v)
      {
        const auto &edges = mesh_.boundary_edges;
        if (edge_index_.empty() && !edges.empty())
          {
            edge_index_.reserve(2 * edges.size());
            for (std::size_t e = 0; e < edges.size(); ++e)
              edge_index_.emplace_back(edges[e].a, e), edge_index_.emplace_back(edges[e].b, e);
            std::sort(edge_index_.begin(), edge_index_.end());
          }
        found_edges_.clear();
        const auto add = [&](std::size_t e) {
          if (e < edges.size() && (edges[e].a == v || edges[e].b == v) &&
              std::find(found_edges_.begin(), found_edges_.end(), e) == found_edges_.end())
            found_edges_.push_back(e);
        };
        const std::pair<VertexId, std::size_t> first(v, 0);
        for (auto it = std::lower_bound(edge_index_.begin(), edge_index_.end(), first);
             it != edge_index_.end() && it->first == v; ++it)
          add(it->second);
        const auto more = added_edges_.find(v);
        if (more != added_edges_.end())
          for (const std::size_t e : more->second)
            add(e);
        return found_edges_;
      }

      // Entry e of Mesh::boundary_edges now has end v (undone with the transaction).
      void index_edge(VertexId v, std::size_t e)
      {
        added_edges_[v].push_back(e);
        added_log_.push_back(v);
      }

      // (2) Flips the edge of slot i if that raises the smallest angle of its two
      // triangles. @return true if it flipped.
      bool flip_if_better(Index i)
      {
        const TriangleId t = i / 3, u = mesh_.neighbors[i];
        if (u == invalid_index || mesh_.constrained_edge[i] ||
            (has_regions_ && mesh_.triangle_region[t] != mesh_.triangle_region[u]))
          return false;
        const auto    &tri = mesh_.triangles;
        const auto    &pts = mesh_.points;
        const VertexId a = tri[i], b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
        const Index    j = detail::opposite_slot(mesh_, u, a, b);
        if (j == 3 * u + 3)
          return false;
        const VertexId d  = tri[previous_triangle_slot(j)];
        const double   b1 = min_angle(pts[a], pts[b], pts[c]), b2 = min_angle(pts[b], pts[a], pts[d]);
        const double   a1 = min_angle(pts[c], pts[a], pts[d]), a2 = min_angle(pts[d], pts[b], pts[c]);
        if (!better(shortfall(a1) + shortfall(a2), std::min(a1, a2), shortfall(b1) + shortfall(b2),
                    std::min(b1, b2)))
          return false;
        save_around(t);
        save_around(u);
        detail::flip_edge(mesh_, i, j);
        for (const VertexId w : {a, b, c, d})
          hint_[w] = w == b ? u : t;
        return true;
      }

      // (3) Splits the edge of slot i at its midpoint (two triangles become four).
      // @return the new vertex, or invalid_index if the edge is constrained, on the
      // border or between regions.
      VertexId split(Index i)
      {
        auto            &tri = mesh_.triangles;
        auto            &nb  = mesh_.neighbors;
        auto            &con = mesh_.constrained_edge;
        const TriangleId t = i / 3, u = nb[i];
        if (u == invalid_index || con[i] ||
            (has_regions_ && mesh_.triangle_region[t] != mesh_.triangle_region[u]))
          return invalid_index;
        const VertexId a = tri[i], b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
        const Index    j = detail::opposite_slot(mesh_, u, a, b);
        if (j == 3 * u + 3)
          return invalid_index;
        const VertexId d = tri[previous_triangle_slot(j)];
        save_around(t);
        save_around(u);
        const Index        i_bc = next_triangle_slot(i), i_ca = previous_triangle_slot(i);
        const Index        j_ad = next_triangle_slot(j), j_db = previous_triangle_slot(j);
        const TriangleId   n_bc = nb[i_bc], n_ca = nb[i_ca], n_ad = nb[j_ad], n_db = nb[j_db];
        const std::uint8_t c_bc = con[i_bc], c_ca = con[i_ca], c_ad = con[j_ad], c_db = con[j_db];
        const VertexId     p  = static_cast<VertexId>(mesh_.n_vertices());
        const TriangleId   t2 = static_cast<TriangleId>(mesh_.n_triangles()), u2 = t2 + 1;
        mesh_.points.push_back(0.5 * (mesh_.points[a] + mesh_.points[b]));
        mesh_.vertex_flags.push_back(0);
        if (has_curves_)
          mesh_.vertex_curve.push_back(invalid_index);
        hint_.push_back(t);
        tri.resize(tri.size() + 6), nb.resize(nb.size() + 6), con.resize(con.size() + 6);
        if (has_regions_)
          mesh_.triangle_region.insert(mesh_.triangle_region.end(),
                                       {mesh_.triangle_region[t], mesh_.triangle_region[u]});
        // t = (a, p, c), t2 = (p, b, c), u = (b, p, d), u2 = (p, a, d).
        const auto set = [&](TriangleId s, std::array<VertexId, 3> v, std::array<TriangleId, 3> n,
                             std::array<std::uint8_t, 3> k) {
          for (int m = 0; m < 3; ++m)
            tri[3 * s + m] = v[m], nb[3 * s + m] = n[m], con[3 * s + m] = k[m];
        };
        set(t, {a, p, c}, {u2, t2, n_ca}, {0, 0, c_ca});
        set(t2, {p, b, c}, {u, n_bc, t}, {0, c_bc, 0});
        set(u, {b, p, d}, {t2, u2, n_db}, {0, 0, c_db});
        set(u2, {p, a, d}, {t, n_ad, u}, {0, c_ad, 0});
        detail::relink(mesh_, n_bc, c, t, t2);
        detail::relink(mesh_, n_ad, d, u, u2);
        hint_[a] = t, hint_[b] = t2, hint_[c] = t, hint_[d] = u;
        return p;
      }

      // (4) Splits the border edge of slot i (on an input segment, one triangle) at its
      // midpoint: a new boundary node, the edge's entry of Mesh::boundary_edges in two.
      // @return the new vertex, or invalid_index if the edge is not on the border, lies
      // on a curve or has no boundary-edge entry.
      VertexId split_border(Index i)
      {
        auto            &tri = mesh_.triangles;
        auto            &nb  = mesh_.neighbors;
        auto            &con = mesh_.constrained_edge;
        const TriangleId t   = i / 3;
        if (nb[i] != invalid_index || !con[i])
          return invalid_index;
        const VertexId a = tri[i], b = tri[next_triangle_slot(i)], c = tri[previous_triangle_slot(i)];
        if (has_curves_ && (mesh_.vertex_curve[a] != invalid_index || mesh_.vertex_curve[b] != invalid_index))
          return invalid_index;
        std::size_t e = mesh_.boundary_edges.size();
        for (const std::size_t k : boundary_edges_of(a))
          if (mesh_.boundary_edges[k].a == b || mesh_.boundary_edges[k].b == b)
            e = k;
        if (e == mesh_.boundary_edges.size())
          return invalid_index;
        save_around(t);
        const Index        i_bc = next_triangle_slot(i), i_ca = previous_triangle_slot(i);
        const TriangleId   n_bc = nb[i_bc], n_ca = nb[i_ca];
        const std::uint8_t c_ab = con[i], c_bc = con[i_bc], c_ca = con[i_ca];
        const VertexId     p  = static_cast<VertexId>(mesh_.n_vertices());
        const TriangleId   t2 = static_cast<TriangleId>(mesh_.n_triangles());
        mesh_.points.push_back(0.5 * (mesh_.points[a] + mesh_.points[b]));
        mesh_.vertex_flags.push_back(vertex_boundary);
        if (has_curves_)
          mesh_.vertex_curve.push_back(invalid_index);
        hint_.push_back(t);
        tri.resize(tri.size() + 3), nb.resize(nb.size() + 3), con.resize(con.size() + 3);
        if (has_regions_)
          mesh_.triangle_region.push_back(mesh_.triangle_region[t]);
        // t = (a, p, c), t2 = (p, b, c).
        for (int m = 0; m < 3; ++m)
          {
            const std::array<VertexId, 3>     tv{a, p, c}, t2v{p, b, c};
            const std::array<TriangleId, 3>   tn{invalid_index, t2, n_ca}, t2n{invalid_index, n_bc, t};
            const std::array<std::uint8_t, 3> tk{c_ab, 0, c_ca}, t2k{c_ab, c_bc, 0};
            tri[3 * t + m] = tv[m], nb[3 * t + m] = tn[m], con[3 * t + m] = tk[m];
            tri[3 * t2 + m] = t2v[m], nb[3 * t2 + m] = t2n[m], con[3 * t2 + m] = t2k[m];
          }
        detail::relink(mesh_, n_bc, c, t, t2);
        hint_[a] = t, hint_[b] = t2, hint_[c] = t;
        // The boundary edge in two, in its direction.
        saved_edges_.emplace_back(e, mesh_.boundary_edges[e]);
        BoundaryEdge first = mesh_.boundary_edges[e], second = first;
        first.b                 = p;
        second.a                = p;
        mesh_.boundary_edges[e] = first;
        mesh_.boundary_edges.push_back(second);
        const std::size_t added = mesh_.boundary_edges.size() - 1;
        index_edge(p, e);
        index_edge(p, added);
        index_edge(second.b, added);
        return p;
      }

      // Starts a transaction.
      void begin()
      {
        added_log_.clear();
        saved_.clear();
        saved_points_.clear();
        saved_edges_.clear();
        n_boundary_edges_ = mesh_.boundary_edges.size();
        n_vertices_       = mesh_.n_vertices();
        n_triangles_      = mesh_.n_triangles();
        before_           = M_PI;
        before_shortfall_ = 0.0;
        before_bad_       = 0;
      }

      // Ends it: keeps the changes if fewer of the triangles they touched are below the
      // target and the change is better() for them, else restores the mesh.
      // @return true if kept.
      bool commit()
      {
        double      worst = M_PI, total = 0.0;
        std::size_t n_bad = 0;
        for_each_touched([&](TriangleId t) {
          const double a = angle(t);
          worst          = std::min(worst, a);
          total += shortfall(a);
          n_bad += a < limit_ ? 1 : 0;
        });
        if (!saved_.empty() && better(total, worst, before_shortfall_, before_) && n_bad < before_bad_)
          return true;
        for (auto it = saved_.rbegin(); it != saved_.rend(); ++it)
          for (int m = 0; m < 3; ++m)
            {
              mesh_.triangles[3 * it->t + m]        = it->v[m];
              mesh_.neighbors[3 * it->t + m]        = it->n[m];
              mesh_.constrained_edge[3 * it->t + m] = it->k[m];
            }
        for (auto it = saved_points_.rbegin(); it != saved_points_.rend(); ++it)
          mesh_.points[it->first] = it->second;
        for (auto it = saved_edges_.rbegin(); it != saved_edges_.rend(); ++it)
          mesh_.boundary_edges[it->first] = it->second;
        mesh_.boundary_edges.resize(n_boundary_edges_);
        for (auto it = added_log_.rbegin(); it != added_log_.rend(); ++it)
          added_edges_[*it].pop_back();
        mesh_.points.resize(n_vertices_);
        mesh_.vertex_flags.resize(n_vertices_);
        if (has_curves_)
          mesh_.vertex_curve.resize(n_vertices_);
        hint_.resize(n_vertices_);
        mesh_.triangles.resize(3 * n_triangles_);
        mesh_.neighbors.resize(3 * n_triangles_);
        mesh_.constrained_edge.resize(3 * n_triangles_);
        if (has_regions_)
          mesh_.triangle_region.resize(n_triangles_);
        for (const Saved &s : saved_)
          for (int m = 0; m < 3; ++m)
            hint_[s.v[m]] = s.t;
        return false;
      }

      // The triangles a transaction has touched (for the next attempts round them).
      template <class F> void for_each_touched(F f) const
      {
        for (const Saved &s : saved_)
          f(s.t);
        for (TriangleId t = static_cast<TriangleId>(n_triangles_); t < mesh_.n_triangles(); ++t)
          f(t);
      }

      const Mesh &mesh() const { return mesh_; }

    private:
      // How far angle a falls short of the target, aimed a margin above it: a search
      // that stops a hair under the target (29.99°) would lose the count of the commit.
      double shortfall(double a) const { return std::max(0.0, limit_ + aim_margin - a); }

      // A change is better if it lowers the total shortfall of the triangles it touches
      // and their worst angle does not fall, unless it stays at the target.
      bool better(double shortfall_after, double worst_after, double shortfall_before,
                  double worst_before) const
      {
        return shortfall_after < shortfall_before - 1e-12 &&
               (worst_after >= worst_before || worst_after >= limit_);
      }

      struct Saved
      {
        TriangleId                  t;
        std::array<VertexId, 3>     v;
        std::array<TriangleId, 3>   n;
        std::array<std::uint8_t, 3> k;
      };

      void save(TriangleId t)
      {
        if (t == invalid_index || t >= n_triangles_)
          return;
        for (const Saved &s : saved_)
          if (s.t == t)
            return;
        Saved s{t, {}, {}, {}};
        for (int m = 0; m < 3; ++m)
          s.v[m] = mesh_.triangles[3 * t + m], s.n[m] = mesh_.neighbors[3 * t + m],
          s.k[m] = mesh_.constrained_edge[3 * t + m];
        saved_.push_back(s);
        const double a = angle(t);
        before_        = std::min(before_, a);
        before_shortfall_ += shortfall(a);
        before_bad_ += a < limit_ ? 1 : 0;
      }

      // t and its neighbours, whose links a flip or a split rewrites.
      void save_around(TriangleId t)
      {
        save(t);
        for (int m = 0; m < 3; ++m)
          save(mesh_.neighbors[3 * t + m]);
      }

      void save_point(VertexId v)
      {
        if (v < n_vertices_)
          saved_points_.emplace_back(v, mesh_.points[v]);
      }

      Mesh                                                  &mesh_;
      const double                                           limit_;
      const bool                                             has_regions_, has_curves_;
      std::vector<TriangleId>                                hint_;           // a triangle of each vertex
      std::vector<TriangleId>                                star_, scratch_; // scratch
      std::vector<VertexId>                                  ring_, ring_v_;  // scratch
      std::vector<std::pair<VertexId, std::size_t>>          edge_index_;     // boundary_edges_of()
      std::unordered_map<VertexId, std::vector<std::size_t>> added_edges_;
      std::vector<VertexId>                                  added_log_; // the transaction's index_edge()
      std::vector<std::size_t>                               found_edges_;
      std::vector<Saved>                                     saved_;
      std::vector<std::pair<VertexId, Point>>                saved_points_;
      std::vector<std::pair<std::size_t, BoundaryEdge>>      saved_edges_;
      std::size_t                                            n_boundary_edges_ = 0;
      std::size_t                                            n_vertices_ = 0, n_triangles_ = 0;
      double                                                 before_ = M_PI, before_shortfall_ = 0.0;
      std::size_t                                            before_bad_ = 0;
    };
    // Drops the triangles, boundary edges and vertices the collapses of
    // repair_small_angles() removed, and numbers the rest in order.
    void drop_removed(Mesh &mesh)
    {
      std::vector<TriangleId> map(mesh.n_triangles(), invalid_index);
      TriangleId              next = 0;
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        if (mesh.triangles[3 * t] != invalid_index)
          {
            for (int m = 0; m < 3; ++m)
              {
                mesh.triangles[3 * next + m]        = mesh.triangles[3 * t + m];
                mesh.neighbors[3 * next + m]        = mesh.neighbors[3 * t + m];
                mesh.constrained_edge[3 * next + m] = mesh.constrained_edge[3 * t + m];
              }
            if (!mesh.triangle_region.empty())
              mesh.triangle_region[next] = mesh.triangle_region[t];
            map[t] = next++;
          }
      mesh.triangles.resize(3 * next);
      mesh.neighbors.resize(3 * next);
      mesh.constrained_edge.resize(3 * next);
      if (!mesh.triangle_region.empty())
        mesh.triangle_region.resize(next);
      for (TriangleId &n : mesh.neighbors)
        if (n != invalid_index)
          n = map[n];
      mesh.boundary_edges.erase(std::remove_if(mesh.boundary_edges.begin(), mesh.boundary_edges.end(),
                                               [](const BoundaryEdge &e) { return e.a == invalid_index; }),
                                mesh.boundary_edges.end());
      drop_unused_vertices(mesh);
    }
  } // namespace

  AngleRepairReport repair_small_angles(Mesh &mesh, double min_angle_deg, bool split_boundary)
  {
    AngleRepairReport       report;
    const double            limit = min_angle_deg * M_PI / 180.0;
    std::vector<TriangleId> bad;
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        int k = 0;
        if (smallest_angle(mesh, t, k) < limit)
          bad.push_back(t);
      }
    if (bad.empty())
      return report;
    if (mesh.neighbors.size() != mesh.triangles.size())
      compute_neighbors(mesh);
    AngleRepair             repair(mesh, limit);
    std::vector<TriangleId> next;
    std::vector<VertexId>   around, new_points;
    // A kept change puts the triangles it touched on the list of the next sweep.
    const auto finish = [&]() {
      if (!repair.commit())
        return false;
      repair.for_each_touched([&](TriangleId s) { next.push_back(s); });
      return true;
    };
    // Flips of every edge of the triangles the transaction has touched, once each.
    std::vector<TriangleId> touched;
    const auto              flip_touched = [&]() {
      touched.clear();
      repair.for_each_touched([&](TriangleId s) { touched.push_back(s); });
      for (const TriangleId s : touched)
        for (int m = 0; m < 3; ++m)
          repair.flip_if_better(3 * s + m);
    };
    // The vertices of the triangles it has touched (with repeats), in `around`.
    const auto touched_vertices = [&]() -> const std::vector<VertexId> & {
      around.clear();
      repair.for_each_touched([&](TriangleId s) {
        if (mesh.triangles[3 * s] != invalid_index) // not removed by a collapse
          for (int c = 0; c < 3; ++c)
            around.push_back(mesh.triangles[3 * s + c]);
      });
      return around;
    };
    // A transaction: `change` tried on the vertices of triangle t (up to the first that
    // changes the mesh if `first_only`), then the free vertices round what changed
    // moved; true if kept.
    const auto change_vertices = [&](TriangleId t, bool first_only, auto change) {
      repair.begin();
      bool changed = false;
      for (int m = 0; m < 3 && !(first_only && changed); ++m)
        changed = change(mesh.triangles[3 * t + m]) || changed;
      if (changed)
        for (const VertexId v : touched_vertices())
          repair.relocate(v);
      return finish();
    };
    // A few sweeps: a repair can leave a neighbour below the target, and the split
    // triangles get new ids.
    for (int sweep = 0; sweep < repair_sweeps && !bad.empty(); ++sweep)
      {
        next.clear();
        for (const TriangleId t : bad)
          {
            int        k         = 0;
            const auto still_bad = [&]() {
              return mesh.triangles[3 * t] != invalid_index && smallest_angle(mesh, t, k) < limit;
            };
            if (!still_bad())
              continue;
            if (repair.input_angle(t, k))
              {
                if (sweep == 0)
                  ++report.n_input_angles;
                continue;
              }
            ++report.n_attempts;
            // (1) the free vertices of t.
            repair.begin();
            for (int m = 0; m < 3; ++m)
              repair.relocate(mesh.triangles[3 * t + m]);
            bool kept = finish();
            // (1b) its boundary nodes along their segments, then its free vertices.
            if (split_boundary && still_bad() &&
                change_vertices(t, false, [&](VertexId v) { return repair.slide(v); }))
              {
                kept = true;
                ++report.n_boundary_slides;
              }
            // (1c) one of its boundary nodes removed, then the free vertices round it.
            if (split_boundary && still_bad() &&
                change_vertices(t, true, [&](VertexId v) { return repair.remove_node(v); }))
              {
                kept = true;
                ++report.n_boundary_removals;
              }
            // (2) a flip of one of t's edges, then the free vertices round it.
            if (still_bad())
              {
                repair.begin();
                bool flipped = false;
                for (int m = 0; m < 3 && !flipped; ++m)
                  flipped = repair.flip_if_better(3 * t + m);
                if (flipped)
                  for (const VertexId v : touched_vertices())
                    repair.relocate(v);
                kept = finish() || kept;
              }
            // (3) a Steiner point on the longest edge (opposite the largest angle),
            // placed by (1), with flips round it; while a triangle it touched is still
            // below the target (not at an input angle), another on that one's longest
            // edge, up to steiner_per_repair in one transaction (a corner between
            // input vertices can need two free vertices to open it).
            if (still_bad())
              {
                repair.begin();
                new_points.clear();
                TriangleId target = t;
                while (target != invalid_index && new_points.size() < steiner_per_repair)
                  {
                    Index  longest = 3 * target;
                    double l2      = -1.0;
                    for (int m = 0; m < 3; ++m)
                      {
                        const Point e = mesh.points[mesh.triangles[3 * target + (m + 1) % 3]] -
                                        mesh.points[mesh.triangles[3 * target + m]];
                        if (dot(e, e) > l2)
                          l2 = dot(e, e), longest = 3 * target + m;
                      }
                    const VertexId p = repair.split(longest);
                    if (p == invalid_index)
                      break;
                    new_points.push_back(p);
                    repair.relocate(p, true);
                    flip_touched();
                    for (const VertexId v : touched_vertices())
                      repair.relocate(v,
                                      std::find(new_points.begin(), new_points.end(), v) != new_points.end());
                    // The worst triangle it touched still below the target.
                    target       = invalid_index;
                    double worst = limit;
                    repair.for_each_touched([&](TriangleId s) {
                      int c = 0;
                      if (repair.angle(s) < worst) // π for a removed triangle
                        {
                          const double a = smallest_angle(mesh, s, c);
                          if (!repair.input_angle(s, c))
                            worst = a, target = s;
                        }
                    });
                  }
                if (finish())
                  {
                    kept = true;
                    report.n_steiner_points += new_points.size();
                  }
              }
            // (4) a boundary node splitting t's longest border edge, with flips and
            // moves round it: a corner of input edges of unequal length filled by one
            // triangle, whose small angle no free vertex can open.
            if (split_boundary && still_bad())
              {
                Index  longest = invalid_index;
                double l2      = -1.0;
                for (int m = 0; m < 3; ++m)
                  {
                    const Index i = 3 * t + m;
                    if (mesh.neighbors[i] != invalid_index || !mesh.constrained_edge[i])
                      continue;
                    const Point e =
                        mesh.points[mesh.triangles[next_triangle_slot(i)]] - mesh.points[mesh.triangles[i]];
                    if (dot(e, e) > l2)
                      l2 = dot(e, e), longest = i;
                  }
                if (longest != invalid_index)
                  {
                    repair.begin();
                    if (repair.split_border(longest) != invalid_index)
                      {
                        flip_touched();
                        flip_touched();
                        for (const VertexId v : touched_vertices())
                          repair.relocate(v);
                      }
                    if (finish())
                      {
                        kept = true;
                        ++report.n_steiner_points;
                        ++report.n_boundary_splits;
                      }
                  }
              }
            if (kept)
              ++report.n_repairs;
          }
        std::sort(next.begin(), next.end());
        next.erase(std::unique(next.begin(), next.end()), next.end());
        bad.clear();
        for (const TriangleId t : next)
          {
            int k = 0;
            if (mesh.triangles[3 * t] != invalid_index && smallest_angle(mesh, t, k) < limit)
              bad.push_back(t);
          }
      }
    if (report.n_boundary_removals > 0)
      drop_removed(mesh);
    return report;
  }
} // namespace afd
