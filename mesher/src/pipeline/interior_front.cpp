// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file interior_front.cpp
/// Stage 3 of the pipeline: interior nodes by an advancing front of points, the
/// paper's §3.3 with eq. (5).
///
/// Reference: A. El-Hamalawi, "A 2D combined advancing front–Delaunay mesh generation
/// scheme", §3.3 and Appendix A.
///
/// Specificities of this implementation:
/// - The initial front is read off the constrained triangulation of the boundary nodes:
///   every constrained edge of a labelled triangle, oriented counter-clockwise in that
///   triangle, has the domain on its left. Loop orientation, holes and sub-domains thus
///   need no connector lines (Figure 4): each front segment carries its region.
/// - The inside test (A.2) is a point location in that triangulation (exact, and it
///   also tells the region), started from the triangle of the segment's first node.
/// - Spacing checks (A.4) and the intersection check (A.3) against the boundary use
///   multi-level bucket grids, so each check is O(1) on average for graded fields.
/// - Front segments are kept in a table keyed by the undirected edge (EdgeTable): when
///   a segment's twin (b → a) is still on the front, both fronts have met and neither
///   is processed; an edge is never processed twice. That, and the spacing rule, bound the work.
/// - The front is processed first in, first out, so the nodes grow in layers and a
///   uniform field gives rows of near-equilateral triangles.

#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/pipeline/interior_front.h>

#include "core/huge_pages.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace afd
{
  namespace detail
  {
    std::vector<Point> frontal_delaunay_nodes(const Triangulation &boundary_cdt, const SizeField &size,
                                              const FrontOptions &options, const StageProgress &progress);
  }

  namespace
  {
    /// Buckets of items (points or short segments) on several grid levels: an item of
    /// size s sits on the coarsest-needed level with cell ≥ s, in the cell of its
    /// position. Intrusive doubly linked lists: insert and remove are O(1), no
    /// allocation per item.
    class LevelGrid
    {
    public:
      LevelGrid(const BoundingBox &box, double finest_size, std::size_t max_cells)
          : origin_(box.lo)
      {
        const double w = std::max(box.width(), 1e-300), hgt = std::max(box.height(), 1e-300);
        // The finest level must not exceed max_cells cells.
        base_    = std::max(finest_size, std::sqrt(w * hgt / static_cast<double>(max_cells)));
        base_    = std::max(base_, std::max(w, hgt) * 1e-7);
        double c = base_;
        do
          {
            Level level;
            level.cell = c;
            level.nx   = static_cast<int>(std::floor(w / c)) + 1;
            level.ny   = static_cast<int>(std::floor(hgt / c)) + 1;
            levels_.push_back(level);
            c *= 2.0;
          }
        while (c < 2.0 * std::max(w, hgt));
      }

      void reserve(std::size_t n)
      {
        detail::reserve_huge(next_, n);
        detail::reserve_huge(prev_, n);
        detail::reserve_huge(cell_, n);
        detail::reserve_huge(level_, n);
      }

      /// Inserts item `id` (ids are dense, 0, 1, 2, ...) of extent `size` at p.
      void insert(Index id, Point p, double size)
      {
        if (id >= next_.size())
          {
            next_.resize(id + 1, invalid_index);
            prev_.resize(id + 1, invalid_index);
            cell_.resize(id + 1, invalid_index);
            level_.resize(id + 1, 0);
          }
        int l = 0;
        while (l + 1 < static_cast<int>(levels_.size()) && levels_[l].cell < size)
          ++l;
        Level &level = levels_[l];
        if (level.head.empty())
          level.head.assign(static_cast<std::size_t>(level.nx) * level.ny, invalid_index);
        const Index c = cell_index(level, p);
        level_[id]    = static_cast<std::uint8_t>(l);
        cell_[id]     = c;
        prev_[id]     = invalid_index;
        next_[id]     = level.head[c];
        if (level.head[c] != invalid_index)
          prev_[level.head[c]] = id;
        level.head[c] = id;
        ++level.count;
      }

      void remove(Index id)
      {
        Level &level = levels_[level_[id]];
        if (prev_[id] != invalid_index)
          next_[prev_[id]] = next_[id];
        else
          level.head[cell_[id]] = next_[id];
        if (next_[id] != invalid_index)
          prev_[next_[id]] = prev_[id];
        --level.count;
      }

      /// Calls f(id) for every item whose position is within `radius` (+ its own
      /// extent when `extended`) of p, and possibly a few more (a superset).
      template <typename F> void query(Point p, double radius, bool extended, F &&f) const
      {
        for (const Level &level : levels_)
          {
            if (level.count == 0)
              continue;
            const double r   = radius + (extended ? level.cell : 0.0);
            const int    ix0 = clamp_x(level, p.x - r), ix1 = clamp_x(level, p.x + r);
            const int    iy0 = clamp_y(level, p.y - r), iy1 = clamp_y(level, p.y + r);
            for (int iy = iy0; iy <= iy1; ++iy)
              for (int ix = ix0; ix <= ix1; ++ix)
                for (Index id = level.head[static_cast<std::size_t>(iy) * level.nx + ix]; id != invalid_index;
                     id       = next_[id])
                  f(id);
          }
      }

    private:
      struct Level
      {
        double             cell = 0;
        int                nx = 0, ny = 0;
        std::size_t        count = 0;
        std::vector<Index> head;
      };

      int clamp_x(const Level &l, double x) const
      {
        const double i = std::floor((x - origin_.x) / l.cell);
        return static_cast<int>(std::clamp(i, 0.0, static_cast<double>(l.nx - 1)));
      }
      int clamp_y(const Level &l, double y) const
      {
        const double i = std::floor((y - origin_.y) / l.cell);
        return static_cast<int>(std::clamp(i, 0.0, static_cast<double>(l.ny - 1)));
      }
      Index cell_index(const Level &l, Point p) const
      {
        return static_cast<Index>(clamp_y(l, p.y)) * l.nx + static_cast<Index>(clamp_x(l, p.x));
      }

      Point                     origin_;
      double                    base_ = 1.0;
      std::vector<Level>        levels_;
      std::vector<Index>        next_, prev_, cell_;
      std::vector<std::uint8_t> level_;
    };

    /// The front segments seen so far, keyed by the undirected edge {a, b}: a list per
    /// smaller end vertex, in arrays. A new segment always ends at the newest nodes, so
    /// the lists touched are in cache, where a hash table over all edges would be probed
    /// at random. A vertex has few edges listed: each lookup walks a handful of entries.
    class EdgeTable
    {
    public:
      explicit EdgeTable(std::size_t expected)
      {
        detail::reserve_huge(other_, expected);
        detail::reserve_huge(value_, expected);
        detail::reserve_huge(next_, expected);
      }
      /// The value stored for {a, b}; if there is none, stores `value` and returns
      /// invalid_index.
      Index find_or_insert(VertexId a, VertexId b, Index value)
      {
        const VertexId lo = std::min(a, b), hi = std::max(a, b);
        if (lo >= head_.size())
          head_.resize(std::max<std::size_t>(lo + 1, 2 * head_.size()), invalid_index);
        for (Index e = head_[lo]; e != invalid_index; e = next_[e])
          if (other_[e] == hi)
            return value_[e];
        next_.push_back(head_[lo]);
        head_[lo] = static_cast<Index>(other_.size());
        other_.push_back(hi);
        value_.push_back(value);
        return invalid_index;
      }

    private:
      std::vector<Index>    head_;  // first entry of each smaller end vertex
      std::vector<VertexId> other_; // the larger end vertex of each entry
      std::vector<Index>    value_;
      std::vector<Index>    next_;
    };

    /// Distance from p to the segment ab (A.4, eq. (A2), clamped to the segment's ends).
    double distance_to_segment(Point p, Point a, Point b)
    {
      const Point  ab = b - a;
      const double l2 = dot(ab, ab);
      double       t  = l2 > 0 ? dot(p - a, ab) / l2 : 0.0;
      t               = std::clamp(t, 0.0, 1.0);
      return distance(p, a + t * ab);
    }

    struct Segment2
    {
      VertexId a, b;
      int      region;
      bool     live;
    };

    class Front
    {
    public:
      Front(const Triangulation &cdt, const SizeField &size, const FrontOptions &options)
          : cdt_(cdt)
          , size_(size)
          , options_(options)
          , edges_(1024)
      {
      }

      /// The interior nodes, in the order they were made.
      std::vector<Point> run(const StageProgress &progress);

    private:
      /// The boundary nodes, their triangle hints and the boundary pieces (constrained
      /// edges of labelled triangles); grows `box` over the nodes. Returns the
      /// estimated number of interior nodes, or −1 when nothing is labelled.
      double read_boundary(BoundingBox &box);
      /// The boundary nodes and pieces (each once) into their grids.
      void insert_boundary(std::size_t expected_nodes);
      /// The initial front: the constrained edges of labelled triangles,
      /// counter-clockwise in their triangle (domain on the left).
      void start_front(std::size_t expected_segments, std::size_t expected_nodes);
      /// The candidate node on the left bisector of AB (eq. (5) or equal legs).
      Point candidate(Point pa, Point pb) const;
      /// The interior node `near` takes the candidate c's place (moves towards c by
      /// merge_move, where that stays inside and clear of the boundary).
      void merge_into(VertexId near, Point c, int region);
      /// Processes front segment s: its candidate becomes a new node, merges with an
      /// interior node or is discarded; the new segments join the front.
      void advance(std::size_t s);

      /// Adds front segment a → b unless it or its twin was seen; a live twin means
      /// two fronts met: the twin dies and a → b is not added.
      void add_segment(VertexId a, VertexId b, int region)
      {
        if (a == b)
          return;
        const Index first = edges_.find_or_insert(a, b, static_cast<Index>(segments_.size()));
        if (first == invalid_index)
          {
            segments_.push_back({a, b, region, true});
            return;
          }
        // Seen before: the same segment again, or its twin b → a, whose front has met
        // this one; a live twin dies and neither is processed.
        Segment2 &seen = segments_[first];
        if (seen.a == b && seen.b == a)
          seen.live = false;
      }

      /// Region of the labelled triangle containing p (A.2), or no_label. Sets `t`.
      int region_at(Point p, TriangleId &t) const
      {
        t = cdt_.locate(p, t);
        if (t == invalid_index)
          return Triangulation::no_label;
        return cdt_.label(t);
      }

      /// Boundary checks for a node at c for the front segment a → b (or for a moved
      /// node, with a == b == invalid): far enough from boundary nodes and pieces
      /// (A.4), and, for a candidate, ac and cb cross no boundary piece (A.3).
      bool clear_of_boundary(Point c, double hc, VertexId a, VertexId b) const;

      /// The node part of the spacing check (A.4) in one grid query: false if a
      /// boundary node is closer than spacing·hc to c; else `near` is the nearest
      /// interior node closer than that, or invalid_index.
      bool clear_of_boundary_nodes(Point c, double hc, VertexId &near) const;

      /// The boundary-piece part of clear_of_boundary.
      bool clear_of_pieces(Point c, double hc, VertexId a, VertexId b) const;

      const Triangulation  &cdt_;
      const SizeField      &size_;
      const FrontOptions   &options_;
      EdgeTable             edges_;
      std::vector<Segment2> segments_;

      std::vector<Point>      nodes_; // boundary nodes first, then interior nodes
      std::vector<double>     node_h_;
      std::vector<TriangleId> node_hint_; // a boundary-triangulation triangle near the node
      std::size_t             n_boundary_ = 0;
      std::vector<VertexId>   piece_a_, piece_b_;
      LevelGrid              *node_grid_  = nullptr;
      LevelGrid              *piece_grid_ = nullptr;
    };

    bool Front::clear_of_boundary(Point c, double hc, VertexId a, VertexId b) const
    {
      VertexId near = invalid_index;
      return clear_of_boundary_nodes(c, hc, near) && clear_of_pieces(c, hc, a, b);
    }

    bool Front::clear_of_boundary_nodes(Point c, double hc, VertexId &near) const
    {
      // A boundary node closer than this is a reason to discard, an interior one a
      // reason to merge (§3.3).
      const double min_node = options_.spacing * hc;
      bool         ok       = true;
      double       near_d   = min_node * min_node;
      near                  = invalid_index;
      node_grid_->query(c, min_node, false, [&](Index id) {
        const double d2 = squared_distance(nodes_[id], c);
        if (id < n_boundary_)
          ok = ok && d2 >= min_node * min_node;
        else if (d2 < near_d)
          {
            near_d = d2;
            near   = id;
          }
      });
      return ok;
    }

    bool Front::clear_of_pieces(Point c, double hc, VertexId a, VertexId b) const
    {
      bool         ok        = true;
      const double min_piece = 0.75 * options_.spacing * hc;
      double       reach     = min_piece;
      if (a != invalid_index)
        reach = std::max({reach, distance(c, nodes_[a]), distance(c, nodes_[b])});
      piece_grid_->query(c, reach, true, [&](Index id) {
        if (!ok)
          return;
        const Point p = nodes_[piece_a_[id]], q = nodes_[piece_b_[id]];
        if (distance_to_segment(c, p, q) < min_piece)
          {
            ok = false;
            return;
          }
        if (a == invalid_index)
          return;
        // A.3: the new edges a–c and c–b may only meet a boundary piece at a or b.
        for (VertexId end : {a, b})
          {
            const auto hit = intersect_segments(nodes_[end], c, p, q);
            if (hit == SegmentIntersection::none)
              continue;
            if (hit == SegmentIntersection::touch && (piece_a_[id] == end || piece_b_[id] == end))
              continue;
            ok = false;
            return;
          }
      });
      return ok;
    }

    double Front::read_boundary(BoundingBox &box)
    {
      n_boundary_ = cdt_.n_vertices();
      nodes_.resize(n_boundary_);
      node_h_.resize(n_boundary_);
      node_hint_.assign(n_boundary_, invalid_index);
      for (VertexId v = 0; v < n_boundary_; ++v)
        {
          nodes_[v] = cdt_.point(v);
          box.add(nodes_[v]);
        }
      double area = 0.0, est_nodes = 0.0;
      for (TriangleId t = 0; t < cdt_.n_triangles(); ++t)
        {
          if (!cdt_.is_live(t) || cdt_.label(t) == Triangulation::no_label)
            continue;
          const VertexId v[3] = {cdt_.vertex(t, 0), cdt_.vertex(t, 1), cdt_.vertex(t, 2)};
          for (int k = 0; k < 3; ++k)
            {
              node_hint_[v[k]] = t;
              if (cdt_.constraint_tag(t, k) != invalid_index)
                {
                  piece_a_.push_back(v[k]);
                  piece_b_.push_back(v[(k + 1) % 3]);
                }
            }
          const Point  a = nodes_[v[0]], b = nodes_[v[1]], c = nodes_[v[2]];
          const double at = 0.5 * std::abs(cross(b - a, c - a));
          const double hc = size_.h((1.0 / 3.0) * (a + b + c));
          area += at;
          // Nodes ≈ triangles / 2, each triangle equilateral of edge h (size_field.h).
          est_nodes += at / (equilateral_area_per_edge2 * hc * hc) * 0.5;
        }
      return area == 0.0 ? -1.0 : est_nodes;
    }

    void Front::insert_boundary(std::size_t expected_nodes)
    {
      node_grid_->reserve(expected_nodes);
      for (VertexId v = 0; v < n_boundary_; ++v)
        {
          node_h_[v] = size_.h(nodes_[v]);
          node_grid_->insert(v, nodes_[v], options_.spacing * node_h_[v]);
        }
      // Each constrained edge was seen from both sides (or once on the outer boundary):
      // pieces only need to be stored once for the geometric checks.
      std::vector<std::pair<VertexId, VertexId>> unique;
      unique.reserve(piece_a_.size());
      for (std::size_t i = 0; i < piece_a_.size(); ++i)
        unique.emplace_back(std::min(piece_a_[i], piece_b_[i]), std::max(piece_a_[i], piece_b_[i]));
      std::sort(unique.begin(), unique.end());
      unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
      piece_a_.clear();
      piece_b_.clear();
      for (auto [p, q] : unique)
        {
          const Index id = static_cast<Index>(piece_a_.size());
          piece_a_.push_back(p);
          piece_b_.push_back(q);
          piece_grid_->insert(id, 0.5 * (nodes_[p] + nodes_[q]), distance(nodes_[p], nodes_[q]));
        }
    }

    void Front::start_front(std::size_t expected_segments, std::size_t expected_nodes)
    {
      edges_ = EdgeTable(expected_segments);
      detail::reserve_huge(segments_, expected_segments);
      detail::reserve_huge(nodes_, expected_nodes);
      detail::reserve_huge(node_h_, expected_nodes);
      for (TriangleId t = 0; t < cdt_.n_triangles(); ++t)
        {
          if (!cdt_.is_live(t) || cdt_.label(t) == Triangulation::no_label)
            continue;
          for (int k = 0; k < 3; ++k)
            if (cdt_.constraint_tag(t, k) != invalid_index)
              // Not through add_segment: an interface or a constraint inside one region
              // is a front on both sides, and the two must not cancel as meeting fronts
              // do. Later segments always end at an interior node, so they never
              // coincide with these.
              segments_.push_back({cdt_.vertex(t, k), cdt_.vertex(t, (k + 1) % 3), cdt_.label(t), true});
        }
    }

    Point Front::candidate(Point pa, Point pb) const
    {
      const Point  m  = 0.5 * (pa + pb);
      const double ab = distance(pa, pb);
      // eq. (5): the paper's h is the circumscribed-circle diameter.
      const double h_m = size_.h(m);
      double       d_mc;
      if (options_.equal_legs)
        // The isosceles triangle with legs h_m (see FrontOptions::equal_legs).
        d_mc = std::max(std::sqrt(std::max(h_m * h_m - 0.25 * ab * ab, 0.0)), 0.5 * ab);
      else
        {
          const double h_paper = paper_h_per_edge * h_m;
          const double arg     = std::clamp(1.0 - 2.0 * ab * ab / (h_paper * h_paper), -1.0, 1.0);
          // α = ½ acos(arg) and d_MC = AB / (2 tan(α/2)), by half-angle formulas:
          // cos α = √((1+arg)/2), sin α = √((1−arg)/2), tan(α/2) = sin α / (1 + cos α).
          const double cos_a = std::sqrt(0.5 * (1.0 + arg)), sin_a = std::sqrt(0.5 * (1.0 - arg));
          d_mc = ab * (1.0 + cos_a) / (2.0 * sin_a);
        }
      // Left perpendicular bisector of AB.
      const Point left{-(pb.y - pa.y) / ab, (pb.x - pa.x) / ab};
      return m + d_mc * left;
    }

    void Front::merge_into(VertexId near, Point c, int region)
    {
      // §3.3: the replacement node sits at the average position of C and P_i, if that
      // position is still inside and clear of the boundary.
      const Point moved = nodes_[near] + options_.merge_move * (c - nodes_[near]);
      TriangleId  mhint = node_hint_[near];
      if (options_.merge_move > 0.0 && region_at(moved, mhint) == region &&
          clear_of_boundary(moved, size_.h(moved), invalid_index, invalid_index))
        {
          node_grid_->remove(near);
          nodes_[near]     = moved;
          node_h_[near]    = size_.h(moved);
          node_hint_[near] = mhint;
          node_grid_->insert(near, moved, options_.spacing * node_h_[near]);
        }
    }

    void Front::advance(std::size_t s)
    {
      const VertexId a = segments_[s].a, b = segments_[s].b;
      const int      region = segments_[s].region;
      const Point    c      = candidate(nodes_[a], nodes_[b]);

      TriangleId hint = node_hint_[a];
      if (region_at(c, hint) != region)
        return; // A.2: outside the sub-domain being meshed
      const double hc = size_.h(c);
      // Spacing (A.4): the nearest interior node closer than spacing·h merges.
      VertexId near = invalid_index;
      if (!clear_of_boundary_nodes(c, hc, near) || !clear_of_pieces(c, hc, a, b))
        return;

      VertexId apex;
      if (near != invalid_index)
        {
          merge_into(near, c, region);
          apex = near;
        }
      else
        {
          apex = static_cast<VertexId>(nodes_.size());
          nodes_.push_back(c);
          node_h_.push_back(hc);
          node_hint_.push_back(hint);
          node_grid_->insert(apex, c, options_.spacing * hc);
        }
      // Γ_f^new = Γ_f^old ∪ {AC, CB}
      add_segment(a, apex, region);
      add_segment(apex, b, region);
    }

    std::vector<Point> Front::run(const StageProgress &progress)
    {
      BoundingBox  box;
      const double est_nodes = read_boundary(box);
      if (est_nodes < 0.0)
        return {}; // no labelled area

      // Grids: nodes by their exclusion radius, boundary pieces by their length.
      const double h_lo = std::max(size_.h_min(), box.diagonal() * 1e-9);
      LevelGrid    node_grid(box, options_.spacing * h_lo, std::size_t(1) << 22);
      LevelGrid    piece_grid(box, h_lo, std::size_t(1) << 20);
      node_grid_  = &node_grid;
      piece_grid_ = &piece_grid;
      insert_boundary(n_boundary_ + static_cast<std::size_t>(est_nodes * 1.2));
      start_front(static_cast<std::size_t>(est_nodes * 3.5) + 1024,
                  n_boundary_ + static_cast<std::size_t>(est_nodes * 1.2));

      // Clamped before the cast (a factor of 1e300 is a valid "no limit").
      const std::size_t budget = static_cast<std::size_t>(
          std::min(options_.budget_factor * (est_nodes + static_cast<double>(n_boundary_)), 1e18) + 10000);
      std::size_t    processed = 0;
      ProgressTicker tick(progress, est_nodes);
      // First in, first out: segments_ is itself the queue.
      for (std::size_t s = 0; s < segments_.size(); ++s)
        {
          if (!segments_[s].live)
            continue;
          segments_[s].live = false;
          if (++processed > budget)
            throw BudgetError("interior node generation exceeded its budget of " + std::to_string(budget) +
                              " front segments (" + std::to_string(nodes_.size() - n_boundary_) +
                              " nodes made); the size field may be too fine or inconsistent for this domain");
          advance(s);
          tick(nodes_.size() - n_boundary_);
        }
      node_grid_  = nullptr;
      piece_grid_ = nullptr;
      return std::vector<Point>(nodes_.begin() + static_cast<std::ptrdiff_t>(n_boundary_), nodes_.end());
    }
  } // namespace

  std::vector<Point> generate_interior_nodes(const Triangulation &boundary_cdt, const SizeField &size,
                                             const FrontOptions &options, const StageProgress &progress)
  {
    if (options.method == FrontMethod::frontal_delaunay)
      return detail::frontal_delaunay_nodes(boundary_cdt, size, options, progress);
    Front front(boundary_cdt, size, options);
    return front.run(progress);
  }
} // namespace afd
