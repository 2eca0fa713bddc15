// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Output: Gmsh MSH 4.1 ASCII.
//
// Reference: Gmsh reference manual, "MSH file format" (version 4.1).
//
// Specificities of this implementation:
// - Discrete entities only, each with a bounding box and no bounding entities (none
//   are needed to load): a curve per boundary marker, a surface per region id and set
//   of stages the region's elements belong to (§7), a point per point-located fixity
//   or load. An element has the physical tags of its entity, so an entity carries
//   several: the region's (or marker's) first, which is what deal.II and meshio take
//   as material and boundary id, then those of the stage sets (surfaces) or the
//   boundary-condition groups on its marker (curves).
// - Physical names: the material's name or "region_<id>", "boundary_<marker>",
//   "stage_<i>_<name>", "fixity_<i>", "load_<i>" (i: index in the input's lists;
//   blanks and quotes in names become '_', so every name is one token). Tags of stage
//   sets and boundary-condition groups follow the largest region and marker tags.
//   deal.II 9.4's GridIn::read_msh refuses an entity with several physical tags (it
//   reads point entities): MshOptions::one_tag_per_entity leaves out the stage and
//   marker groups and keeps the point groups.
// - Quadratic elements (§7) as Gmsh's 6-node triangles (type 9), 8-node quads
//   (type 16) and 3-node lines (type 8) on their edges; node order corners, then the
//   midside nodes of edges 0–1, 1–2, 2–0 (Mesh::triangle_midside's order).
// - Transition elements (order 1 with midside nodes on the edges they share with
//   quadratic elements, make_higher_order) have no Gmsh type: they are written as
//   6-node triangles and 8-node quads whose other (linear) edges get a node at the
//   chord midpoint, one per edge, numbered after the mesh's nodes (node tags up to the
//   mesh's node count stay the mesh's vertices + 1). Such a node carries the mean of
//   its edge's ends; the analysis model (write_analysis) gives the exact elements
//   (tri4, tri5, quad5–quad7).
// - All nodes are in one block, classified on the first surface: Gmsh, meshio and
//   deal.II's GridIn::read_msh read node blocks independently of the elements.
// - Physical tags = region ids and markers (see io.h), so that deal.II users find
//   material_id == region id and boundary_id == marker.
// - Coordinates in shortest round-trip form (std::to_chars), so they read back
//   bit-identical.

#include "io/output.h"

#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/io/io.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <unordered_map>

namespace afd
{
  namespace
  {
    using io_detail::ParallelText;

    /// Positive physical tags for ids: an id ≥ 1 keeps its value, the others get the
    /// smallest positive values not used by any id.
    std::map<int, int> physical_tags(const std::vector<int> &sorted_ids)
    {
      std::map<int, int> tag;
      int                next = 1;
      auto used = [&](int t) { return std::binary_search(sorted_ids.begin(), sorted_ids.end(), t); };
      for (int id : sorted_ids)
        if (id >= 1)
          tag[id] = id;
        else
          {
            while (used(next))
              ++next;
            tag[id] = next++;
          }
      return tag;
    }
  } // namespace

  void write_msh(const Mesh &mesh, const std::string &path)
  {
    write_msh(mesh, AnalysisInput{}, {}, path, MshOptions{});
  }

  void write_msh(const Mesh &mesh, const std::string &path, const MshOptions &options)
  {
    write_msh(mesh, AnalysisInput{}, {}, path, options);
  }

  namespace
  {
    /// One token for $PhysicalNames: blanks and quotes become '_'.
    std::string name_token(const std::string &name)
    {
      std::string out = name;
      for (char &c : out)
        if (std::isspace(static_cast<unsigned char>(c)) || c == '"')
          c = '_';
      return out;
    }

  } // namespace

  namespace
  {
    using namespace io_detail;

    /// One .msh file: the entities and physical groups gathered in the constructor
    /// (one member function each), then written section by section.
    class MshWriter
    {
    public:
      MshWriter(const Mesh &mesh, const AnalysisInput &analysis, const std::vector<StageSet> &stages,
                const MshOptions &options)
          : mesh_(mesh)
          , analysis_(analysis)
          , stages_(stages)
          , options_(options)
          , n_triangles_(mesh.n_triangles())
          , n_quads_(mesh.n_quads())
      {
        collect_regions();
        collect_surfaces();
        collect_curves();
        collect_groups();
        collect_linear_midsides();
        compute_boxes();
      }

      void write(const std::string &path) const
      {
        ParallelText out(path, options_.threads);
        out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
        write_physical_names(out);
        write_entities(out);
        write_nodes(out);
        write_elements(out);
        out.finish();
      }

    private:
      /// The chord midpoints of the transition elements' edges without a midside node,
      /// numbered after the mesh's nodes.
      void collect_linear_midsides()
      {
        auto add = [&](std::size_t n, const VertexId *corners, const VertexId *midside) {
          for (std::size_t k = 0; k < n; ++k)
            if (midside[k] == invalid_index)
              {
                const VertexId a = corners[k], b = corners[(k + 1) % n];
                if (linear_midside_
                        .emplace(edge_key(a, b),
                                 static_cast<VertexId>(mesh_.n_vertices() + extra_points_.size()))
                        .second)
                  extra_points_.push_back(0.5 * (mesh_.points[a] + mesh_.points[b]));
              }
        };
        for (std::size_t t = 0; t < n_triangles_; ++t)
          if (is_transition_triangle(mesh_, t))
            add(3, &mesh_.triangles[3 * t], &mesh_.triangle_midside[3 * t]);
        for (std::size_t q = 0; q < n_quads_; ++q)
          if (is_transition_quad(mesh_, q))
            add(4, &mesh_.quads[4 * q], &mesh_.quad_midside[4 * q]);
      }

      /// The six (eight) nodes of a transition element as written.
      std::array<VertexId, 4> full_midsides(std::size_t n, const VertexId *corners,
                                            const VertexId *midside) const
      {
        std::array<VertexId, 4> out{};
        for (std::size_t k = 0; k < n; ++k)
          out[k] = midside[k] != invalid_index
                       ? midside[k]
                       : linear_midside_.at(edge_key(corners[k], corners[(k + 1) % n]));
        return out;
      }

      /// A boundary-condition group: 1D on a marker's curve, or 0D at one node.
      struct Group
      {
        std::string name;
        int         marker = 0;             ///< 1D groups
        VertexId    node   = invalid_index; ///< 0D groups
        int         tag    = 0;
      };

      /// Regions, in increasing id order, and their physical tags.
      void collect_regions()
      {
        regions_    = sorted_distinct(cell_regions(mesh_));
        region_tag_ = physical_tags(regions_);
      }

      /// Surfaces: one per (region, stages holding the element); without stages, one
      /// per region in increasing id order. Stage tags follow the largest region tag.
      void collect_surfaces()
      {
        // Each cell's key: its region and the stages holding it. Up to 64 stages as a
        // mask with stage 0 the highest bit, which orders the keys as the membership
        // vectors would order lexicographically (the order surfaces get their tags in).
        const std::size_t n_stages = stages_.size();
        if (n_stages <= 64)
          {
            std::vector<std::uint64_t> mask(n_triangles_ + n_quads_, 0);
            for (std::size_t i = 0; i < n_stages; ++i)
              {
                const std::uint64_t bit = std::uint64_t(1) << (n_stages - 1 - i);
                for (TriangleId t : stages_[i].elements)
                  if (t < n_triangles_)
                    mask[t] |= bit;
                for (Index q : stages_[i].quads)
                  if (q < n_quads_)
                    mask[n_triangles_ + q] |= bit;
              }
            using Key         = std::pair<int, std::uint64_t>;
            const auto key_of = [&](std::size_t c) {
              return Key{c < n_triangles_ ? region_of_triangle(mesh_, c)
                                          : region_of_quad(mesh_, c - n_triangles_),
                         mask[c]};
            };
            std::vector<Key> keys;
            for (std::size_t c = 0; c < mask.size(); ++c)
              if (const Key k = key_of(c); keys.empty() || keys.back() != k)
                keys.push_back(k);
            std::sort(keys.begin(), keys.end());
            keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
            for (const Key &k : keys)
              {
                std::vector<bool> member(n_stages);
                for (std::size_t i = 0; i < n_stages; ++i)
                  member[i] = (k.second >> (n_stages - 1 - i)) & 1;
                surfaces_.emplace_back(k.first, member);
              }
            triangle_surface_.resize(n_triangles_);
            quad_surface_.resize(n_quads_);
            for (std::size_t c = 0; c < mask.size(); ++c)
              {
                const std::size_t index =
                    std::lower_bound(keys.begin(), keys.end(), key_of(c)) - keys.begin();
                (c < n_triangles_ ? triangle_surface_[c] : quad_surface_[c - n_triangles_]) = index;
              }
          }
        else
          {
            std::vector<std::vector<bool>> member(n_triangles_, std::vector<bool>(n_stages, false));
            std::vector<std::vector<bool>> quad_member(n_quads_, std::vector<bool>(n_stages, false));
            for (std::size_t i = 0; i < n_stages; ++i)
              {
                for (TriangleId t : stages_[i].elements)
                  if (t < n_triangles_)
                    member[t][i] = true;
                for (Index q : stages_[i].quads)
                  if (q < n_quads_)
                    quad_member[q][i] = true;
              }
            std::map<std::pair<int, std::vector<bool>>, std::size_t> surface_index;
            for (std::size_t t = 0; t < n_triangles_; ++t)
              surface_index.emplace(std::make_pair(region_of_triangle(mesh_, t), member[t]), 0);
            for (std::size_t q = 0; q < n_quads_; ++q)
              surface_index.emplace(std::make_pair(region_of_quad(mesh_, q), quad_member[q]), 0);
            for (auto &[key, index] : surface_index)
              {
                index = surfaces_.size();
                surfaces_.push_back(key);
              }
            triangle_surface_.resize(n_triangles_);
            quad_surface_.resize(n_quads_);
            for (std::size_t t = 0; t < n_triangles_; ++t)
              triangle_surface_[t] = surface_index.at({region_of_triangle(mesh_, t), member[t]});
            for (std::size_t q = 0; q < n_quads_; ++q)
              quad_surface_[q] = surface_index.at({region_of_quad(mesh_, q), quad_member[q]});
          }
        int next_surface_tag = 1;
        for (const auto &[r, t] : region_tag_)
          next_surface_tag = std::max(next_surface_tag, t + 1);
        stage_tag_.resize(stages_.size());
        for (std::size_t i = 0; i < stages_.size(); ++i)
          stage_tag_[i] = next_surface_tag++;
      }

      /// Marked edges → curves. An edge of one element only is on the mesh boundary.
      void collect_curves()
      {
        // How many elements have each marked edge: only edges with both ends on marked
        // edges are looked up.
        std::unordered_map<std::uint64_t, int> elements_at;
        std::vector<char>                      on_marked(mesh_.n_vertices(), 0);
        for (const BoundaryEdge &e : mesh_.boundary_edges)
          {
            elements_at.emplace(edge_key(e.a, e.b), 0);
            on_marked[e.a] = on_marked[e.b] = 1;
          }
        const auto count = [&](const std::vector<VertexId> &cells, std::size_t i, std::size_t next) {
          const VertexId a = cells[i], b = cells[next];
          if (on_marked[a] && on_marked[b])
            if (const auto it = elements_at.find(edge_key(a, b)); it != elements_at.end())
              ++it->second;
        };
        for (std::size_t i = 0; i < mesh_.triangles.size(); ++i)
          count(mesh_.triangles, i, next_triangle_slot(i));
        for (std::size_t i = 0; i < mesh_.quads.size(); ++i)
          count(mesh_.quads, i, next_quad_slot(i));
        for (const BoundaryEdge &e : mesh_.boundary_edges)
          if (elements_at.at(edge_key(e.a, e.b)) == 1 || options_.interior_edges)
            written_.push_back(e);
        std::vector<int> markers;
        for (const BoundaryEdge &e : written_)
          markers.push_back(e.marker);
        markers_    = sorted_distinct(std::move(markers));
        marker_tag_ = physical_tags(markers_);
      }

      /// The curve (1-based) of a marker's edges.
      std::size_t curve_of(int marker) const
      {
        return 1 + (std::lower_bound(markers_.begin(), markers_.end(), marker) - markers_.begin());
      }

      /// The element corner nearest to p (invalid_index when there is none).
      VertexId nearest_corner(Point p) const
      {
        VertexId best = invalid_index;
        double   d2   = std::numeric_limits<double>::infinity();
        auto     try_ = [&](VertexId v) {
          const double d = squared_distance(mesh_.points[v], p);
          if (d < d2)
            {
              d2   = d;
              best = v;
            }
        };
        for (VertexId v : mesh_.triangles)
          try_(v);
        for (VertexId v : mesh_.quads)
          try_(v);
        return best;
      }

      /// Boundary-condition groups: a 1D group per fixity / load on a marker that has
      /// written edges (on that marker's curve), a 0D group per one at a point (on a
      /// point entity holding the nearest node). 1D tags follow the largest marker tag.
      void collect_groups()
      {
        int next_curve_tag = 1;
        for (const auto &[m, t] : marker_tag_)
          next_curve_tag = std::max(next_curve_tag, t + 1);
        auto add_group = [&](const std::string &name, int marker, const std::optional<Point> &point) {
          if (point)
            {
              const VertexId v = nearest_corner(*point);
              if (v != invalid_index)
                point_groups_.push_back({name, 0, v, static_cast<int>(point_groups_.size()) + 1});
            }
          else if (!options_.one_tag_per_entity &&
                   std::binary_search(markers_.begin(), markers_.end(), marker))
            line_groups_.push_back({name, marker, invalid_index, next_curve_tag++});
        };
        for (std::size_t i = 0; i < analysis_.fixities.size(); ++i)
          add_group("fixity_" + std::to_string(i), analysis_.fixities[i].marker, analysis_.fixities[i].point);
        for (std::size_t i = 0; i < analysis_.loads.size(); ++i)
          add_group("load_" + std::to_string(i), analysis_.loads[i].marker, analysis_.loads[i].point);
      }

      /// The bounding box of each surface and curve.
      void compute_boxes()
      {
        surface_box_.resize(surfaces_.size());
        curve_box_.resize(markers_.size());
        for (std::size_t t = 0; t < n_triangles_; ++t)
          for (int k = 0; k < 3; ++k)
            surface_box_[triangle_surface_[t]].add(mesh_.vertex(static_cast<TriangleId>(t), k));
        for (std::size_t q = 0; q < n_quads_; ++q)
          for (int k = 0; k < 4; ++k)
            surface_box_[quad_surface_[q]].add(mesh_.points[mesh_.quads[4 * q + k]]);
        for (const BoundaryEdge &e : written_)
          {
            curve_box_[curve_of(e.marker) - 1].add(mesh_.points[e.a]);
            curve_box_[curve_of(e.marker) - 1].add(mesh_.points[e.b]);
          }
      }

      std::string material_name(int region) const
      {
        for (const MaterialSpec &m : analysis_.materials)
          if (m.region == region && !m.name.empty())
            return name_token(m.name);
        return "region_" + std::to_string(region);
      }

      void write_physical_names(ParallelText &out) const
      {
        out << "$PhysicalNames\n"
            << point_groups_.size() + markers_.size() + line_groups_.size() + regions_.size() + stages_.size()
            << '\n';
        for (const Group &g : point_groups_)
          out << "0 " << g.tag << " \"" << g.name << "\"\n";
        for (int m : markers_)
          out << "1 " << marker_tag_.at(m) << " \"boundary_" << m << "\"\n";
        for (const Group &g : line_groups_)
          out << "1 " << g.tag << " \"" << g.name << "\"\n";
        for (int r : regions_)
          out << "2 " << region_tag_.at(r) << " \"" << material_name(r) << "\"\n";
        for (std::size_t i = 0; i < stages_.size(); ++i)
          out << "2 " << stage_tag_[i] << " \"stage_" << i << (stages_[i].name.empty() ? "" : "_")
              << name_token(stages_[i].name) << "\"\n";
        out << "$EndPhysicalNames\n";
      }

      /// One curve or surface entity: its tag, bounding box, physical tags and (none)
      /// bounding entities.
      static void write_entity(ParallelText &out, std::size_t tag, const BoundingBox &b,
                               const std::vector<int> &tags)
      {
        out << tag << ' ';
        out << b.lo.x << ' ' << b.lo.y << " 0 " << b.hi.x << ' ' << b.hi.y << " 0 ";
        out << tags.size();
        for (int t : tags)
          out << ' ' << t;
        out << " 0\n";
      }

      /// $Entities: numPoints numCurves numSurfaces numVolumes, then each entity with its
      /// bounding box (points: coordinates), its physical tags and (none) bounding
      /// entities.
      void write_entities(ParallelText &out) const
      {
        out << "$Entities\n"
            << point_groups_.size() << ' ' << markers_.size() << ' ' << surfaces_.size() << " 0\n";
        for (std::size_t p = 0; p < point_groups_.size(); ++p)
          {
            const Point x = mesh_.points[point_groups_[p].node];
            out << p + 1 << ' ' << x.x << ' ' << x.y << " 0 1 " << point_groups_[p].tag << '\n';
          }
        for (std::size_t c = 0; c < markers_.size(); ++c)
          {
            std::vector<int> tags{marker_tag_.at(markers_[c])};
            for (const Group &g : line_groups_)
              if (g.marker == markers_[c])
                tags.push_back(g.tag);
            write_entity(out, c + 1, curve_box_[c], tags);
          }
        for (std::size_t s = 0; s < surfaces_.size(); ++s)
          {
            std::vector<int> tags{region_tag_.at(surfaces_[s].first)};
            for (std::size_t i = 0; i < stages_.size(); ++i)
              if (surfaces_[s].second[i])
                tags.push_back(stage_tag_[i]);
            write_entity(out, s + 1, surface_box_[s], tags);
          }
        out << "$EndEntities\n";
      }

      /// $Nodes: numEntityBlocks numNodes minNodeTag maxNodeTag; one block (tags 1..N),
      /// midside nodes included.
      void write_nodes(ParallelText &out) const
      {
        const std::size_t n_nodes = mesh_.n_vertices() + extra_points_.size();
        const bool        block   = n_nodes > 0;
        out << "$Nodes\n"
            << (block ? 1 : 0) << ' ' << n_nodes << ' ' << (block ? 1 : 0) << ' ' << n_nodes << '\n';
        if (block)
          {
            out << (surfaces_.empty() ? 0 : 2) << " 1 0 " << n_nodes << '\n';
            out.each(n_nodes, [](std::string &s, std::size_t i) {
              io_detail::append_number(s, static_cast<long long>(i + 1));
              s += '\n';
            });
            const std::size_t n_mesh = mesh_.n_vertices();
            out.each(n_nodes, [&](std::string &s, std::size_t i) {
              const Point &p = i < n_mesh ? mesh_.points[i] : extra_points_[i - n_mesh];
              io_detail::append_number(s, p.x);
              s += ' ';
              io_detail::append_number(s, p.y);
              s += " 0\n";
            });
          }
        out << "$EndNodes\n";
      }

      /// The midside node of each element edge that has one, by edge key.
      std::unordered_map<std::uint64_t, VertexId> edge_midside() const
      {
        std::unordered_map<std::uint64_t, VertexId> out;
        for (std::size_t i = 0; i < mesh_.triangle_midside.size() && i < 3 * n_triangles_; ++i)
          if (mesh_.triangle_midside[i] != invalid_index)
            out.emplace(edge_key(mesh_.triangles[i], mesh_.triangles[next_triangle_slot(i)]),
                        mesh_.triangle_midside[i]);
        for (std::size_t i = 0; i < mesh_.quad_midside.size() && i < 4 * n_quads_; ++i)
          if (mesh_.quad_midside[i] != invalid_index)
            out.emplace(edge_key(mesh_.quads[i], mesh_.quads[next_quad_slot(i)]), mesh_.quad_midside[i]);
        return out;
      }

      /// Appends the node tags of an element: its corners, then its midside nodes.
      static void write_cell_nodes(std::string &out, const VertexId *corners, const VertexId *midside, int n)
      {
        for (int k = 0; k < n; ++k)
          {
            out += ' ';
            io_detail::append_number(out, static_cast<long long>(corners[k]) + 1);
          }
        if (midside != nullptr)
          for (int k = 0; k < n; ++k)
            {
              out += ' ';
              io_detail::append_number(out, static_cast<long long>(midside[k]) + 1);
            }
      }

      /// $Elements: per surface its triangles (type 2, or 9 when quadratic) and quads
      /// (3, or 16), then per curve its lines (1, or 8 on the edge of a quadratic
      /// element), then the point elements (15); empty blocks are left out.
      void write_elements(ParallelText &out) const
      {
        const auto midsides   = edge_midside();
        auto       midside_of = [&](const BoundaryEdge &e) {
          const auto it = midsides.find(edge_key(e.a, e.b));
          return it == midsides.end() ? invalid_index : it->second;
        };
        // Blocks: (entity dim, entity tag, element type) → items.
        std::map<std::tuple<int, std::size_t, int>, std::vector<std::size_t>> blocks;
        for (std::size_t t = 0; t < n_triangles_; ++t)
          blocks[{2, triangle_surface_[t] + 1,
                  quadratic_triangle(mesh_, t) || is_transition_triangle(mesh_, t) ? 9 : 2}]
              .push_back(t);
        for (std::size_t q = 0; q < n_quads_; ++q)
          blocks[{2, quad_surface_[q] + 1, quadratic_quad(mesh_, q) || is_transition_quad(mesh_, q) ? 16 : 3}]
              .push_back(q);
        for (std::size_t i = 0; i < written_.size(); ++i)
          blocks[{1, curve_of(written_[i].marker), midside_of(written_[i]) == invalid_index ? 1 : 8}]
              .push_back(i);
        for (std::size_t p = 0; p < point_groups_.size(); ++p)
          blocks[{0, p + 1, 15}].push_back(p);
        const std::size_t n_elements = n_triangles_ + n_quads_ + written_.size() + point_groups_.size();
        out << "$Elements\n"
            << blocks.size() << ' ' << n_elements << ' ' << (n_elements ? 1 : 0) << ' ' << n_elements << '\n';
        std::size_t tag = 1;
        // Surfaces first, then curves, then points (the order of the element tags so far).
        for (int dim : {2, 1, 0})
          for (const auto &[key, items] : blocks)
            {
              if (std::get<0>(key) != dim)
                continue;
              const auto [d, entity, type] = key;
              out << d << ' ' << entity << ' ' << type << ' ' << items.size() << '\n';
              const std::size_t               first_tag = tag;
              const std::vector<std::size_t> &list      = items;
              const int                       kind      = type;
              tag += list.size();
              out.each(list.size(), [&, kind](std::string &s, std::size_t j) {
                const std::size_t i = list[j];
                io_detail::append_number(s, static_cast<long long>(first_tag + j));
                if (kind == 9 && is_transition_triangle(mesh_, i))
                  write_cell_nodes(
                      s, &mesh_.triangles[3 * i],
                      full_midsides(3, &mesh_.triangles[3 * i], &mesh_.triangle_midside[3 * i]).data(), 3);
                else if (kind == 16 && is_transition_quad(mesh_, i))
                  write_cell_nodes(s, &mesh_.quads[4 * i],
                                   full_midsides(4, &mesh_.quads[4 * i], &mesh_.quad_midside[4 * i]).data(),
                                   4);
                else if (kind == 2 || kind == 9)
                  write_cell_nodes(s, &mesh_.triangles[3 * i],
                                   kind == 9 ? &mesh_.triangle_midside[3 * i] : nullptr, 3);
                else if (kind == 3 || kind == 16)
                  write_cell_nodes(s, &mesh_.quads[4 * i], kind == 16 ? &mesh_.quad_midside[4 * i] : nullptr,
                                   4);
                else if (kind == 1 || kind == 8)
                  {
                    const VertexId ends[3] = {written_[i].a, written_[i].b, midside_of(written_[i])};
                    write_cell_nodes(s, ends, nullptr, kind == 8 ? 3 : 2);
                  }
                else
                  write_cell_nodes(s, &point_groups_[i].node, nullptr, 1);
                s += '\n';
              });
            }
        out << "$EndElements\n";
      }

      const Mesh                                    &mesh_;
      const AnalysisInput                           &analysis_;
      const std::vector<StageSet>                   &stages_;
      const MshOptions                              &options_;
      const std::size_t                              n_triangles_, n_quads_;
      std::vector<int>                               regions_;
      std::map<int, int>                             region_tag_;
      std::vector<std::pair<int, std::vector<bool>>> surfaces_; ///< (region, stage membership)
      std::vector<std::size_t>                       triangle_surface_, quad_surface_;
      std::vector<int>                               stage_tag_;
      std::vector<BoundaryEdge>                      written_; ///< the boundary edges written as lines
      std::vector<int>                               markers_;
      std::map<int, int>                             marker_tag_;
      std::vector<Group>                             line_groups_, point_groups_;
      std::vector<BoundingBox>                       surface_box_, curve_box_;
      std::unordered_map<std::uint64_t, VertexId>    linear_midside_; ///< transition elements' linear edges
      std::vector<Point>                             extra_points_;   ///< their nodes, in number order
    };
  } // namespace

  void write_msh(const Mesh &mesh, const AnalysisInput &analysis, const std::vector<StageSet> &all_stages,
                 const std::string &path, const MshOptions &options)
  {
    // One tag per entity: no stage surfaces and no groups on marker curves; deal.II
    // reads point entities with one tag, so the point groups stay.
    const std::vector<StageSet> no_stages;
    MshWriter(mesh, analysis, options.one_tag_per_entity ? no_stages : all_stages, options).write(path);
  }
} // namespace afd

namespace afd
{
  void write_mesh(const Mesh &mesh, const std::string &path)
  {
    const auto  dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? std::string() : path.substr(dot);
    for (char &c : ext)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".msh")
      return write_msh(mesh, path);
    if (ext == ".vtu")
      return write_vtu(mesh, path);
    if (ext == ".svg")
      return write_svg(mesh, path);
    Location loc;
    loc.file = path;
    throw OptionError("unsupported output file type '" + ext +
                          "': supported are .msh (Gmsh 4.1), .vtu (VTK) and .svg",
                      loc);
  }
} // namespace afd
