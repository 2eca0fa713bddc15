// Excavation and construction stages (§7): which elements each stage removes or adds.
//
// Specificities of this implementation:
// - The stage outlines are constraints of the mesh, so every triangle is entirely
//   inside or outside each outline. The triangles are split into connected
//   components by the outline's own mesh edges (a flood fill over Mesh::neighbors),
//   and one centroid per component is tested against those edges: a crossing-number
//   test (A.2) whose side test is the exact orient2d, on the chords the mesh holds,
//   so the answer agrees with the mesh even where the outline is curved.
#include <afd/analysis.h>
#include <afd/predicates.h>

#include <algorithm>
#include <unordered_set>

namespace afd
{
  namespace
  {
    std::uint64_t edge_key(VertexId a, VertexId b)
    {
      return a < b ? (std::uint64_t(a) << 32 | b) : (std::uint64_t(b) << 32 | a);
    }

    /// Crossing number of the ray from p to +x against the edges (any order, any
    /// orientation: only the parity matters). @pre p is on none of the edges.
    bool inside_edges(const Mesh &mesh, const std::vector<std::pair<VertexId, VertexId>> &edges, Point p)
    {
      bool inside = false;
      for (const auto &[ia, ib] : edges)
        {
          Point a = mesh.points[ia], b = mesh.points[ib];
          if ((a.y > p.y) == (b.y > p.y))
            continue;
          if (a.y > b.y)
            std::swap(a, b);
          if (orient2d(a, b, p) > 0)
            inside = !inside;
        }
      return inside;
    }
  } // namespace

  std::vector<StageSet> compute_stage_sets(const Mesh &mesh, const std::vector<StageSpec> &stages)
  {
    const std::size_t     n_tri = mesh.n_triangles();
    std::vector<StageSet> out;
    std::vector<Index>    comp(n_tri);
    std::vector<TriangleId> stack;
    for (const StageSpec &stage : stages)
      {
        StageSet set;
        set.name   = stage.name;
        set.action = stage.action;
        std::unordered_set<SegmentId> segs(stage.segments.begin(), stage.segments.end());
        std::vector<std::pair<VertexId, VertexId>> edges;
        std::unordered_set<std::uint64_t>          cut;
        for (const BoundaryEdge &e : mesh.boundary_edges)
          if (segs.count(e.segment))
            {
              edges.emplace_back(e.a, e.b);
              cut.insert(edge_key(e.a, e.b));
            }
        std::fill(comp.begin(), comp.end(), invalid_index);
        std::vector<std::uint8_t> comp_inside;
        for (TriangleId seed = 0; seed < n_tri; ++seed)
          {
            if (comp[seed] != invalid_index)
              continue;
            const Index c = static_cast<Index>(comp_inside.size());
            const Point centroid = (1.0 / 3.0) * (mesh.vertex(seed, 0) + mesh.vertex(seed, 1) + mesh.vertex(seed, 2));
            comp_inside.push_back(inside_edges(mesh, edges, centroid));
            comp[seed] = c;
            stack.assign(1, seed);
            while (!stack.empty())
              {
                const TriangleId t = stack.back();
                stack.pop_back();
                for (int k = 0; k < 3; ++k)
                  {
                    const TriangleId u = mesh.neighbors.empty() ? invalid_index : mesh.neighbors[3 * t + k];
                    if (u == invalid_index || comp[u] != invalid_index)
                      continue;
                    if (cut.count(edge_key(mesh.triangles[3 * t + k], mesh.triangles[3 * t + (k + 1) % 3])))
                      continue;
                    comp[u] = c;
                    stack.push_back(u);
                  }
              }
          }
        for (TriangleId t = 0; t < n_tri; ++t)
          if (comp_inside[comp[t]])
            {
              set.elements.push_back(t);
              for (int k = 0; k < 3; ++k)
                {
                  set.nodes.push_back(mesh.triangles[3 * t + k]);
                  if (!mesh.triangle_midside.empty() && mesh.triangle_midside[3 * t + k] != invalid_index)
                    set.nodes.push_back(mesh.triangle_midside[3 * t + k]);
                }
            }
        std::sort(set.nodes.begin(), set.nodes.end());
        set.nodes.erase(std::unique(set.nodes.begin(), set.nodes.end()), set.nodes.end());
        out.push_back(std::move(set));
      }
    return out;
  }
} // namespace afd
