// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Excavation and construction stages (§7): which elements each stage removes or adds.
//
// Specificities of this implementation:
// - The stage outlines are constraints of the mesh, so every triangle is entirely
//   inside or outside each outline. The triangles are split into connected
//   components by the outline's own mesh edges (a flood fill over Mesh::neighbors),
//   and one centroid per component is tested against those edges: the outline's edges
//   are joined into closed cycles of mesh vertices and the centroid located in each
//   with locate_in_loop (geometry.h: crossing number, A.2, with the exact orient2d),
//   on the chords the mesh holds, so the answer agrees with the mesh even where the
//   outline is curved. Inside means inside an odd number of cycles. Quads (mixed and
//   all-quad meshes) are cells like the triangles: the flood fill crosses the edges
//   they share with triangles and with each other (an edge map when the mesh has
//   quads; Mesh::neighbors otherwise), and their vertex average, strictly inside a
//   convex quad, is the point tested.
// - points_inside_parts gives hole seeds for the parts excavated for good: per part
//   (selected cells connected across edges on no segment) the incentre of the
//   triangle with the largest inscribed circle (for a quad, its vertex average and the
//   distance to its nearest edge), the point farthest from the part's chords that a
//   single cell offers, so that a new mesh's chords, which differ from these by their
//   sagitta, still leave it inside the same part.
#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace afd
{
  namespace
  {

    /// The outline's edges joined into closed cycles, each the polygon of its points
    /// in order (what locate_in_loop reads). Every vertex of a closed outline
    /// has an even number of its edges, so the walk always closes; an open end (a
    /// broken outline) ends its cycle there.
    std::vector<std::vector<Point>> outline_cycles(const Mesh                                       &mesh,
                                                   const std::vector<std::pair<VertexId, VertexId>> &edges)
    {
      std::unordered_multimap<VertexId, std::size_t> at;
      for (std::size_t e = 0; e < edges.size(); ++e)
        {
          at.emplace(edges[e].first, e);
          at.emplace(edges[e].second, e);
        }
      std::vector<std::uint8_t>       used(edges.size(), 0);
      std::vector<std::vector<Point>> cycles;
      for (std::size_t e0 = 0; e0 < edges.size(); ++e0)
        {
          if (used[e0])
            continue;
          used[e0]                 = 1;
          const VertexId     start = edges[e0].first;
          VertexId           v     = edges[e0].second;
          std::vector<Point> cycle{mesh.points[start]};
          while (v != start)
            {
              cycle.push_back(mesh.points[v]);
              std::size_t next  = edges.size();
              const auto  range = at.equal_range(v);
              for (auto it = range.first; it != range.second && next == edges.size(); ++it)
                if (!used[it->second])
                  next = it->second;
              if (next == edges.size())
                break;
              used[next] = 1;
              v          = edges[next].first == v ? edges[next].second : edges[next].first;
            }
          cycles.push_back(std::move(cycle));
        }
      return cycles;
    }

    /// Inside an odd number of the cycles. @pre p is on none of them (a centroid).
    bool inside_cycles(const std::vector<std::vector<Point>> &cycles, Point p)
    {
      bool inside = false;
      for (const std::vector<Point> &c : cycles)
        if (locate_in_loop(c, p) == LoopSide::inside)
          inside = !inside;
      return inside;
    }

    /// The cells of a mesh, the triangles then the quads, and their adjacency:
    /// across[slot(c) + k] is the cell across the edge (corner k, corner k + 1) of c.
    struct Cells
    {
      const Mesh        &mesh;
      std::size_t        n_tri, n_quad;
      std::vector<Index> across;

      explicit Cells(const Mesh &m)
          : mesh(m)
          , n_tri(m.n_triangles())
          , n_quad(m.n_quads())
          , across(3 * n_tri + 4 * n_quad, invalid_index)
      {
        if (n_quad == 0 && m.neighbors.size() == 3 * n_tri)
          {
            across.assign(m.neighbors.begin(), m.neighbors.end());
            return;
          }
        std::unordered_map<std::uint64_t, std::size_t> open; // edge → the slot that has it
        open.reserve(across.size());
        for (std::size_t c = 0; c < size(); ++c)
          for (int k = 0; k < n_corners(c); ++k)
            {
              const std::size_t i       = slot(c) + k;
              const auto [it, inserted] = open.emplace(edge(c, k), i);
              if (inserted)
                continue;
              const std::size_t j = it->second;
              across[i]           = static_cast<Index>(j < 3 * n_tri ? j / 3 : n_tri + (j - 3 * n_tri) / 4);
              across[j]           = static_cast<Index>(c);
              open.erase(it);
            }
      }
      std::size_t size() const { return n_tri + n_quad; }
      int         n_corners(std::size_t c) const { return c < n_tri ? 3 : 4; }
      std::size_t slot(std::size_t c) const { return c < n_tri ? 3 * c : 3 * n_tri + 4 * (c - n_tri); }
      VertexId    corner(std::size_t c, int k) const
      {
        return c < n_tri ? mesh.triangles[3 * c + k] : mesh.quads[4 * (c - n_tri) + k];
      }
      Point         point(std::size_t c, int k) const { return mesh.points[corner(c, k)]; }
      std::uint64_t edge(std::size_t c, int k) const
      {
        return edge_key(corner(c, k), corner(c, (k + 1) % n_corners(c)));
      }
      /// The vertex average: strictly inside, the cells being convex.
      Point centroid(std::size_t c) const
      {
        Point sum{0, 0};
        for (int k = 0; k < n_corners(c); ++k)
          sum = sum + point(c, k);
        return (1.0 / n_corners(c)) * sum;
      }
      /// A point well inside cell c and its distance to the cell's edges: the incentre
      /// and inradius of a triangle; the vertex average of a quad and its distance to
      /// the nearest edge line.
      std::pair<Point, double> inner_point(std::size_t c) const
      {
        if (c < n_tri)
          {
            const Point  a = point(c, 0), b = point(c, 1), d = point(c, 2);
            const double la = norm(b - d), lb = norm(d - a), lc = norm(a - b), perimeter = la + lb + lc;
            return {(1.0 / perimeter) * (la * a + lb * b + lc * d),
                    std::abs(cross(b - a, d - a)) / perimeter};
          }
        const Point x = centroid(c);
        double      r = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 4; ++k)
          {
            const Point p = point(c, k), q = point(c, (k + 1) % 4);
            r = std::min(r, std::abs(cross(q - p, x - p)) / norm(q - p));
          }
        return {x, r};
      }
    };
  } // namespace

  std::vector<StageSet> compute_stage_sets(const Mesh &mesh, const std::vector<StageSpec> &stages)
  {
    const Cells           cells(mesh);
    const std::size_t     n_tri = cells.n_tri, n_cell = cells.size();
    std::vector<StageSet> out;
    std::vector<Index>    comp(n_cell);
    std::vector<Index>    stack;
    for (const StageSpec &stage : stages)
      {
        StageSet set;
        set.name     = stage.name;
        set.action   = stage.action;
        set.material = stage.material;
        std::unordered_set<SegmentId>              segs(stage.segments.begin(), stage.segments.end());
        std::vector<std::pair<VertexId, VertexId>> edges;
        std::unordered_set<std::uint64_t>          cut;
        for (const BoundaryEdge &e : mesh.boundary_edges)
          if (segs.count(e.segment))
            {
              edges.emplace_back(e.a, e.b);
              cut.insert(edge_key(e.a, e.b));
            }
        const std::vector<std::vector<Point>> cycles = outline_cycles(mesh, edges);
        std::fill(comp.begin(), comp.end(), invalid_index);
        std::vector<std::uint8_t> comp_inside;
        for (std::size_t seed = 0; seed < n_cell; ++seed)
          {
            if (comp[seed] != invalid_index)
              continue;
            const Index c = static_cast<Index>(comp_inside.size());
            comp_inside.push_back(inside_cycles(cycles, cells.centroid(seed)));
            comp[seed] = c;
            stack.assign(1, static_cast<Index>(seed));
            while (!stack.empty())
              {
                const std::size_t t = stack.back();
                stack.pop_back();
                for (int k = 0; k < cells.n_corners(t); ++k)
                  {
                    const Index u = cells.across[cells.slot(t) + k];
                    if (u == invalid_index || comp[u] != invalid_index)
                      continue;
                    if (cut.count(cells.edge(t, k)))
                      continue;
                    comp[u] = c;
                    stack.push_back(u);
                  }
              }
          }
        for (std::size_t c = 0; c < n_cell; ++c)
          {
            if (!comp_inside[comp[c]])
              continue;
            for (int k = 0; k < cells.n_corners(c); ++k)
              set.nodes.push_back(cells.corner(c, k));
            if (c < n_tri)
              {
                set.elements.push_back(static_cast<TriangleId>(c));
                for (int k = 0; k < 3; ++k)
                  if (!mesh.triangle_midside.empty() && mesh.triangle_midside[3 * c + k] != invalid_index)
                    set.nodes.push_back(mesh.triangle_midside[3 * c + k]);
                continue;
              }
            const std::size_t q = c - n_tri;
            set.quads.push_back(static_cast<Index>(q));
            for (int k = 0; k < 4; ++k)
              if (!mesh.quad_midside.empty() && mesh.quad_midside[4 * q + k] != invalid_index)
                set.nodes.push_back(mesh.quad_midside[4 * q + k]);
            if (q < mesh.quad_centre.size() && mesh.quad_centre[q] != invalid_index)
              set.nodes.push_back(mesh.quad_centre[q]);
          }
        std::sort(set.nodes.begin(), set.nodes.end());
        set.nodes.erase(std::unique(set.nodes.begin(), set.nodes.end()), set.nodes.end());
        out.push_back(std::move(set));
      }
    return out;
  }

  std::vector<StageSet> compute_stage_sets(const Mesh &mesh, const Domain &domain,
                                           const std::vector<StageSpec> &stages)
  {
    std::vector<StageSpec> on_domain = stages;
    for (StageSpec &st : on_domain)
      st.segments = domain.segments_from(st.segments);
    std::vector<StageSet> sets = compute_stage_sets(mesh, on_domain);
    for (std::size_t i = 0; i < sets.size(); ++i)
      {
        if (!sets[i].elements.empty() || !sets[i].quads.empty())
          continue;
        // A hole seed inside the outline (crossing number over its pieces, curved ones
        // by their fine polylines: a seed left for a part may lie between a chord and
        // its arc, see points_inside_parts).
        const double                         tol = 1e-6 * std::max(domain.bounding_box().diagonal(), 1e-300);
        std::vector<std::pair<Point, Point>> edges;
        for (SegmentId s : on_domain[i].segments)
          {
            const Segment &g = domain.segments[s];
            if (g.curve >= domain.curves.size())
              {
                edges.emplace_back(domain.points[g.a], domain.points[g.b]);
                continue;
              }
            const std::vector<Point> line = domain.curves[g.curve].polyline(tol);
            for (std::size_t k = 0; k + 1 < line.size(); ++k)
              edges.emplace_back(line[k], line[k + 1]);
          }
        bool seeded = false;
        for (const Point &p : domain.hole_seeds)
          {
            bool inside = false; // half-open rule on y, the side by the exact orient2d
            for (const auto &[u, v] : edges)
              if ((u.y <= p.y) != (v.y <= p.y) && (orient2d(u, v, p) > 0) == (v.y > u.y))
                inside = !inside;
            seeded = seeded || (!edges.empty() && inside);
          }
        if (seeded)
          continue;
        Location where;
        where.file = domain.source;
        throw InputError("stage " + std::to_string(i) + " (\"" + stages[i].name + "\") selects no element: " +
                             (on_domain[i].segments.empty()
                                  ? std::string("its outline is none of the domain's segments")
                                  : "its outline (" + std::to_string(on_domain[i].segments.size()) +
                                        " segments) encloses no element of the mesh") +
                             "; draw it around the part of the domain it " +
                             (stages[i].action == StageSpec::Action::construct ? "adds" : "removes"),
                         where);
      }
    return sets;
  }

  std::vector<Point> points_inside_parts(const Mesh &mesh, const std::vector<bool> &selected,
                                         const std::vector<bool> &selected_quads)
  {
    const Cells cells(mesh);
    if (selected.size() != cells.n_tri || (!selected_quads.empty() && selected_quads.size() != cells.n_quad))
      throw InputError("points_inside_parts: " + std::to_string(selected.size()) + " triangle and " +
                       std::to_string(selected_quads.size()) + " quad flags for a mesh of " +
                       std::to_string(cells.n_tri) + " triangles and " + std::to_string(cells.n_quad) +
                       " quads");
    auto is_selected = [&](std::size_t c) {
      return c < cells.n_tri ? bool(selected[c]) : !selected_quads.empty() && selected_quads[c - cells.n_tri];
    };
    std::unordered_set<std::uint64_t> cut;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      cut.insert(edge_key(e.a, e.b));
    auto name = [&](std::size_t c) {
      return c < cells.n_tri ? "triangle " + std::to_string(c) : "quad " + std::to_string(c - cells.n_tri);
    };
    std::vector<std::uint8_t> seen(cells.size(), 0);
    std::vector<std::size_t>  stack;
    std::vector<Point>        out;
    for (std::size_t seed = 0; seed < cells.size(); ++seed)
      {
        if (!is_selected(seed) || seen[seed])
          continue;
        seen[seed] = 1;
        stack.assign(1, seed);
        std::pair<Point, double> best{Point{0, 0}, -1.0};
        while (!stack.empty())
          {
            const std::size_t c = stack.back();
            stack.pop_back();
            if (const auto inner = cells.inner_point(c); inner.second > best.second)
              best = inner;
            for (int k = 0; k < cells.n_corners(c); ++k)
              {
                if (cut.count(cells.edge(c, k)))
                  continue;
                const Index u = cells.across[cells.slot(c) + k];
                if (u == invalid_index || seen[u])
                  continue;
                if (!is_selected(u))
                  throw InputError("points_inside_parts: selected " + name(c) + " and unselected " + name(u) +
                                   " share an edge on no segment: the selection is not made of whole parts");
                seen[u] = 1;
                stack.push_back(u);
              }
          }
        out.push_back(best.first);
      }
    return out;
  }

} // namespace afd
