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
//   (selected triangles connected across edges on no segment) the incentre of the
//   triangle with the largest inscribed circle, the point farthest from the part's
//   chords that a single triangle offers, so that a new mesh's chords, which differ
//   from these by their sagitta, still leave it inside the same part.
#include <afd/analysis.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace afd
{
  namespace
  {
    std::uint64_t edge_key(VertexId a, VertexId b)
    {
      return a < b ? (std::uint64_t(a) << 32 | b) : (std::uint64_t(b) << 32 | a);
    }

    /// The outline's edges joined into closed cycles, each the polygon of its points
    /// in order (what locate_in_loop reads). Every vertex of a closed outline
    /// has an even number of its edges, so the walk always closes; an open end (a
    /// broken outline) ends its cycle there.
    std::vector<std::vector<Point>> outline_cycles(const Mesh &mesh, const std::vector<std::pair<VertexId, VertexId>> &edges)
    {
      std::unordered_multimap<VertexId, std::size_t> at;
      for (std::size_t e = 0; e < edges.size(); ++e)
        {
          at.emplace(edges[e].first, e);
          at.emplace(edges[e].second, e);
        }
      std::vector<std::uint8_t> used(edges.size(), 0);
      std::vector<std::vector<Point>> cycles;
      for (std::size_t e0 = 0; e0 < edges.size(); ++e0)
        {
          if (used[e0])
            continue;
          used[e0]             = 1;
          const VertexId start = edges[e0].first;
          VertexId       v     = edges[e0].second;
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
  } // namespace

  std::vector<StageSet> compute_stage_sets(const Mesh &mesh, const std::vector<StageSpec> &stages)
  {
    const std::size_t n_tri = mesh.n_triangles(), n_quad = mesh.n_quads(), n_cell = n_tri + n_quad;
    // Cells: the triangles, then the quads. corner(c, k) is corner k of cell c, and
    // across[slot(c) + k] the cell across its edge (corner k, corner k+1).
    auto n_corners = [&](std::size_t c) { return c < n_tri ? 3 : 4; };
    auto slot      = [&](std::size_t c) { return c < n_tri ? 3 * c : 3 * n_tri + 4 * (c - n_tri); };
    auto corner    = [&](std::size_t c, int k) {
      return c < n_tri ? mesh.triangles[3 * c + k] : mesh.quads[4 * (c - n_tri) + k];
    };
    std::vector<Index> across(3 * n_tri + 4 * n_quad, invalid_index);
    if (n_quad == 0 && mesh.neighbors.size() == 3 * n_tri)
      across.assign(mesh.neighbors.begin(), mesh.neighbors.end());
    else
      {
        std::unordered_map<std::uint64_t, std::size_t> open; // edge → the slot that has it
        open.reserve(across.size());
        for (std::size_t c = 0; c < n_cell; ++c)
          for (int k = 0; k < n_corners(c); ++k)
            {
              const std::size_t i        = slot(c) + k;
              const auto [it, inserted] = open.emplace(edge_key(corner(c, k), corner(c, (k + 1) % n_corners(c))), i);
              if (inserted)
                continue;
              const std::size_t j = it->second;
              const std::size_t d = j < 3 * n_tri ? j / 3 : n_tri + (j - 3 * n_tri) / 4;
              across[i]           = static_cast<Index>(d);
              across[j]           = static_cast<Index>(c);
              open.erase(it);
            }
      }
    auto centroid = [&](std::size_t c) {
      Point sum{0, 0};
      for (int k = 0; k < n_corners(c); ++k)
        sum = sum + mesh.points[corner(c, k)];
      return (1.0 / n_corners(c)) * sum; // strictly inside: the cells are convex
    };

    std::vector<StageSet> out;
    std::vector<Index>    comp(n_cell);
    std::vector<Index>    stack;
    for (const StageSpec &stage : stages)
      {
        StageSet set;
        set.name     = stage.name;
        set.action   = stage.action;
        set.material = stage.material;
        std::unordered_set<SegmentId> segs(stage.segments.begin(), stage.segments.end());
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
            comp_inside.push_back(inside_cycles(cycles, centroid(seed)));
            comp[seed] = c;
            stack.assign(1, static_cast<Index>(seed));
            while (!stack.empty())
              {
                const std::size_t t = stack.back();
                stack.pop_back();
                for (int k = 0; k < n_corners(t); ++k)
                  {
                    const Index u = across[slot(t) + k];
                    if (u == invalid_index || comp[u] != invalid_index)
                      continue;
                    if (cut.count(edge_key(corner(t, k), corner(t, (k + 1) % n_corners(t)))))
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
            for (int k = 0; k < n_corners(c); ++k)
              set.nodes.push_back(corner(c, k));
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


  std::vector<Point> points_inside_parts(const Mesh &mesh, const std::vector<bool> &selected)
  {
    const std::size_t n_tri = mesh.n_triangles();
    if (selected.size() != n_tri)
      throw std::invalid_argument("points_inside_parts: " + std::to_string(selected.size()) +
                                  " flags for a mesh of " + std::to_string(n_tri) + " triangles");
    std::unordered_set<std::uint64_t> cut;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      cut.insert(edge_key(e.a, e.b));
    Mesh with_neighbours;
    const Mesh *m = &mesh;
    if (mesh.neighbors.size() != 3 * n_tri)
      {
        with_neighbours = mesh;
        compute_neighbors(with_neighbours);
        m = &with_neighbours;
      }
    std::vector<std::uint8_t> seen(n_tri, 0);
    std::vector<TriangleId>   stack;
    std::vector<Point>        out;
    for (TriangleId seed = 0; seed < n_tri; ++seed)
      {
        if (!selected[seed] || seen[seed])
          continue;
        seen[seed] = 1;
        stack.assign(1, seed);
        double best_r = -1.0;
        Point  best;
        while (!stack.empty())
          {
            const TriangleId t = stack.back();
            stack.pop_back();
            const Point  a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
            const double la = norm(b - c), lb = norm(c - a), lc = norm(a - b), perimeter = la + lb + lc;
            const double r  = 2.0 * std::abs(mesh.triangle_area(t)) / perimeter;
            if (r > best_r)
              {
                best_r = r;
                best   = (1.0 / perimeter) * (la * a + lb * b + lc * c);
              }
            for (int k = 0; k < 3; ++k)
              {
                if (cut.count(edge_key(mesh.triangles[3 * t + k], mesh.triangles[3 * t + (k + 1) % 3])))
                  continue;
                const TriangleId u = m->neighbors[3 * t + k];
                if (u == invalid_index || seen[u])
                  continue;
                if (!selected[u])
                  throw std::invalid_argument(
                    "points_inside_parts: selected triangle " + std::to_string(t) + " and unselected triangle " +
                    std::to_string(u) + " share an edge on no segment: the selection is not made of whole parts");
                seen[u] = 1;
                stack.push_back(u);
              }
          }
        out.push_back(best);
      }
    return out;
  }
} // namespace afd
