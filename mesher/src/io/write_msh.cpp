// Stage 7 of Figure 1, output side: Gmsh MSH 4.1 ASCII.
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
// - All nodes are in one block, classified on the first surface: Gmsh, meshio and
//   deal.II's GridIn::read_msh read node blocks independently of the elements.
// - Physical tags = region ids and markers (see io.h), so that deal.II users find
//   material_id == region id and boundary_id == marker.
// - Coordinates in shortest round-trip form (std::to_chars), so they read back
//   bit-identical.

#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/io/io.h>

#include <algorithm>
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
    /// Appends to a string and flushes in large blocks: millions of lines otherwise
    /// spend their time in ostream formatting.
    class TextOut
    {
    public:
      explicit TextOut(const std::string &path)
          : out_(path, std::ios::binary)
          , path_(path)
      {
        if (!out_)
          {
            Location loc;
            loc.file = path;
            throw OptionError("cannot open the output file for writing (does the directory exist?)", loc);
          }
        buffer_.reserve(1 << 20);
      }
      ~TextOut() { flush(); }

      TextOut &operator<<(const std::string &s) { return append(s.data(), s.size()); }
      TextOut &operator<<(const char *s) { return append(s, std::char_traits<char>::length(s)); }
      TextOut &operator<<(char c) { return append(&c, 1); }
      TextOut &operator<<(double v)
      {
        char       buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return append(buf, static_cast<std::size_t>(r.ptr - buf));
      }
      template <class Int, class = std::enable_if_t<std::is_integral_v<Int>>> TextOut &operator<<(Int v)
      {
        char       buf[24];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return append(buf, static_cast<std::size_t>(r.ptr - buf));
      }

      void finish()
      {
        flush();
        out_.close();
        if (!out_)
          {
            Location loc;
            loc.file = path_;
            throw OptionError("writing the output file failed (disk full?)", loc);
          }
      }

    private:
      TextOut &append(const char *s, std::size_t n)
      {
        buffer_.append(s, n);
        if (buffer_.size() > (1u << 20))
          flush();
        return *this;
      }
      void flush()
      {
        out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
        buffer_.clear();
      }

      std::ofstream out_;
      std::string   path_;
      std::string   buffer_;
    };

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

    /// Edge keys (min, max) of all triangle edges, sorted, to tell boundary from interior.
    std::vector<std::pair<VertexId, VertexId>> sorted_edges(const Mesh &mesh)
    {
      std::vector<std::pair<VertexId, VertexId>> e;
      e.reserve(mesh.triangles.size() + mesh.quads.size());
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        {
          const VertexId a = mesh.triangles[i], b = mesh.triangles[i % 3 == 2 ? i - 2 : i + 1];
          e.emplace_back(std::min(a, b), std::max(a, b));
        }
      for (std::size_t i = 0; i < mesh.quads.size(); ++i)
        {
          const VertexId a = mesh.quads[i], b = mesh.quads[i % 4 == 3 ? i - 3 : i + 1];
          e.emplace_back(std::min(a, b), std::max(a, b));
        }
      std::sort(e.begin(), e.end());
      return e;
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

  void write_msh(const Mesh &mesh, const AnalysisInput &analysis, const std::vector<StageSet> &all_stages,
                 const std::string &path, const MshOptions &options)
  {
    // One tag per entity: no stage surfaces and no groups on marker curves; deal.II
    // reads point entities with one tag, so the point groups stay.
    const std::vector<StageSet>  no_stages;
    const std::vector<StageSet> &stages      = options.one_tag_per_entity ? no_stages : all_stages;
    const std::size_t            n_triangles = mesh.n_triangles(), n_quads = mesh.n_quads();
    auto                         region_of = [&](std::size_t t) {
      return t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0;
    };
    auto region_of_quad = [&](std::size_t q) {
      return q < mesh.quad_region.size() ? mesh.quad_region[q] : 0;
    };
    auto quadratic = [&](std::size_t t) {
      return t < mesh.element_order.size() && mesh.element_order[t] == 2;
    };
    auto quadratic_quad = [&](std::size_t q) {
      return q < mesh.quad_order.size() && mesh.quad_order[q] == 2;
    };

    // Regions, in increasing id order.
    std::vector<int> regions;
    for (std::size_t t = 0; t < n_triangles; ++t)
      regions.push_back(region_of(t));
    for (std::size_t q = 0; q < n_quads; ++q)
      regions.push_back(region_of_quad(q));
    std::sort(regions.begin(), regions.end());
    regions.erase(std::unique(regions.begin(), regions.end()), regions.end());
    const std::map<int, int> region_tag = physical_tags(regions);

    // Surfaces: one per (region, stages holding the element); without stages, one per
    // region in increasing id order.
    std::vector<std::vector<bool>> member(n_triangles, std::vector<bool>(stages.size(), false));
    std::vector<std::vector<bool>> quad_member(n_quads, std::vector<bool>(stages.size(), false));
    for (std::size_t i = 0; i < stages.size(); ++i)
      {
        for (TriangleId t : stages[i].elements)
          if (t < n_triangles)
            member[t][i] = true;
        for (Index q : stages[i].quads)
          if (q < n_quads)
            quad_member[q][i] = true;
      }
    std::map<std::pair<int, std::vector<bool>>, std::size_t> surface_index;
    for (std::size_t t = 0; t < n_triangles; ++t)
      surface_index.emplace(std::make_pair(region_of(t), member[t]), 0);
    for (std::size_t q = 0; q < n_quads; ++q)
      surface_index.emplace(std::make_pair(region_of_quad(q), quad_member[q]), 0);
    std::vector<std::pair<int, std::vector<bool>>> surfaces;
    for (auto &[key, index] : surface_index)
      {
        index = surfaces.size();
        surfaces.push_back(key);
      }
    std::vector<std::size_t> triangle_surface(n_triangles), quad_surface(n_quads);
    for (std::size_t t = 0; t < n_triangles; ++t)
      triangle_surface[t] = surface_index.at({region_of(t), member[t]});
    for (std::size_t q = 0; q < n_quads; ++q)
      quad_surface[q] = surface_index.at({region_of_quad(q), quad_member[q]});
    auto surface_of       = [&](std::size_t t) { return triangle_surface[t]; };
    auto surface_of_quad  = [&](std::size_t q) { return quad_surface[q]; };
    int  next_surface_tag = 1;
    for (const auto &[r, t] : region_tag)
      next_surface_tag = std::max(next_surface_tag, t + 1);
    std::vector<int> stage_tag(stages.size());
    for (std::size_t i = 0; i < stages.size(); ++i)
      stage_tag[i] = next_surface_tag++;

    // Marked edges → curves. An edge of one triangle only is on the mesh boundary.
    const auto                edges = sorted_edges(mesh);
    std::vector<BoundaryEdge> written;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      {
        const auto key   = std::make_pair(std::min(e.a, e.b), std::max(e.a, e.b));
        const auto range = std::equal_range(edges.begin(), edges.end(), key);
        if (range.second - range.first == 1 || options.interior_edges)
          written.push_back(e);
      }
    std::vector<int> markers;
    for (const BoundaryEdge &e : written)
      markers.push_back(e.marker);
    std::sort(markers.begin(), markers.end());
    markers.erase(std::unique(markers.begin(), markers.end()), markers.end());
    const std::map<int, int> marker_tag = physical_tags(markers);
    auto                     curve_of   = [&](int marker) {
      return 1 + (std::lower_bound(markers.begin(), markers.end(), marker) - markers.begin());
    };

    // Boundary-condition groups: a 1D group per fixity / load on a marker that has
    // written edges (on that marker's curve), a 0D group per one at a point (on a
    // point entity holding the nearest node).
    struct Group
    {
      std::string name;
      int         marker = 0;             ///< 1D groups
      VertexId    node   = invalid_index; ///< 0D groups
      int         tag    = 0;
    };
    std::vector<Group> line_groups, point_groups;
    int                next_curve_tag = 1;
    for (const auto &[m, t] : marker_tag)
      next_curve_tag = std::max(next_curve_tag, t + 1);
    auto nearest_corner = [&](Point p) {
      VertexId best = invalid_index;
      double   d2   = std::numeric_limits<double>::infinity();
      auto     try_ = [&](VertexId v) {
        const double d = squared_distance(mesh.points[v], p);
        if (d < d2)
          {
            d2   = d;
            best = v;
          }
      };
      for (VertexId v : mesh.triangles)
        try_(v);
      for (VertexId v : mesh.quads)
        try_(v);
      return best;
    };
    auto add_group = [&](const std::string &name, int marker, const std::optional<Point> &point) {
      if (point)
        {
          const VertexId v = nearest_corner(*point);
          if (v != invalid_index)
            point_groups.push_back({name, 0, v, static_cast<int>(point_groups.size()) + 1});
        }
      else if (!options.one_tag_per_entity && std::binary_search(markers.begin(), markers.end(), marker))
        line_groups.push_back({name, marker, invalid_index, next_curve_tag++});
    };
    for (std::size_t i = 0; i < analysis.fixities.size(); ++i)
      add_group("fixity_" + std::to_string(i), analysis.fixities[i].marker, analysis.fixities[i].point);
    for (std::size_t i = 0; i < analysis.loads.size(); ++i)
      add_group("load_" + std::to_string(i), analysis.loads[i].marker, analysis.loads[i].point);

    std::vector<BoundingBox> surface_box(surfaces.size()), curve_box(markers.size());
    for (std::size_t t = 0; t < n_triangles; ++t)
      for (int k = 0; k < 3; ++k)
        surface_box[surface_of(t)].add(mesh.vertex(static_cast<TriangleId>(t), k));
    for (std::size_t q = 0; q < n_quads; ++q)
      for (int k = 0; k < 4; ++k)
        surface_box[surface_of_quad(q)].add(mesh.points[mesh.quads[4 * q + k]]);
    for (const BoundaryEdge &e : written)
      {
        curve_box[curve_of(e.marker) - 1].add(mesh.points[e.a]);
        curve_box[curve_of(e.marker) - 1].add(mesh.points[e.b]);
      }

    TextOut out(path);
    out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

    auto material_name = [&](int region) {
      for (const MaterialSpec &m : analysis.materials)
        if (m.region == region && !m.name.empty())
          return name_token(m.name);
      return "region_" + std::to_string(region);
    };
    out << "$PhysicalNames\n"
        << point_groups.size() + markers.size() + line_groups.size() + regions.size() + stages.size() << '\n';
    for (const Group &g : point_groups)
      out << "0 " << g.tag << " \"" << g.name << "\"\n";
    for (int m : markers)
      out << "1 " << marker_tag.at(m) << " \"boundary_" << m << "\"\n";
    for (const Group &g : line_groups)
      out << "1 " << g.tag << " \"" << g.name << "\"\n";
    for (int r : regions)
      out << "2 " << region_tag.at(r) << " \"" << material_name(r) << "\"\n";
    for (std::size_t i = 0; i < stages.size(); ++i)
      out << "2 " << stage_tag[i] << " \"stage_" << i << (stages[i].name.empty() ? "" : "_")
          << name_token(stages[i].name) << "\"\n";
    out << "$EndPhysicalNames\n";

    // $Entities: numPoints numCurves numSurfaces numVolumes, then each entity with its
    // bounding box (points: coordinates), its physical tags and (none) bounding entities.
    out << "$Entities\n" << point_groups.size() << ' ' << markers.size() << ' ' << surfaces.size() << " 0\n";
    auto box = [&](const BoundingBox &b) {
      out << b.lo.x << ' ' << b.lo.y << " 0 " << b.hi.x << ' ' << b.hi.y << " 0 ";
    };
    for (std::size_t p = 0; p < point_groups.size(); ++p)
      {
        const Point x = mesh.points[point_groups[p].node];
        out << p + 1 << ' ' << x.x << ' ' << x.y << " 0 1 " << point_groups[p].tag << '\n';
      }
    for (std::size_t c = 0; c < markers.size(); ++c)
      {
        out << c + 1 << ' ';
        box(curve_box[c]);
        std::vector<int> tags{marker_tag.at(markers[c])};
        for (const Group &g : line_groups)
          if (g.marker == markers[c])
            tags.push_back(g.tag);
        out << tags.size();
        for (int t : tags)
          out << ' ' << t;
        out << " 0\n";
      }
    for (std::size_t s = 0; s < surfaces.size(); ++s)
      {
        out << s + 1 << ' ';
        box(surface_box[s]);
        std::vector<int> tags{region_tag.at(surfaces[s].first)};
        for (std::size_t i = 0; i < stages.size(); ++i)
          if (surfaces[s].second[i])
            tags.push_back(stage_tag[i]);
        out << tags.size();
        for (int t : tags)
          out << ' ' << t;
        out << " 0\n";
      }
    out << "$EndEntities\n";

    // $Nodes: numEntityBlocks numNodes minNodeTag maxNodeTag; one block (tags 1..N),
    // midside nodes included.
    const std::size_t n_nodes = mesh.n_vertices();
    const bool        block   = n_nodes > 0;
    out << "$Nodes\n"
        << (block ? 1 : 0) << ' ' << n_nodes << ' ' << (block ? 1 : 0) << ' ' << n_nodes << '\n';
    if (block)
      {
        out << (surfaces.empty() ? 0 : 2) << " 1 0 " << n_nodes << '\n';
        for (std::size_t i = 0; i < n_nodes; ++i)
          out << i + 1 << '\n';
        for (const Point &p : mesh.points)
          out << p.x << ' ' << p.y << " 0\n";
      }
    out << "$EndNodes\n";

    // $Elements: per surface its triangles (type 2, or 9 when quadratic) and quads
    // (3, or 16), then per curve its lines (1, or 8 on the edge of a quadratic
    // element), then the point elements (15); empty blocks are left out.
    std::unordered_map<std::uint64_t, VertexId> edge_midside;
    for (std::size_t i = 0; i < mesh.triangle_midside.size() && i < 3 * n_triangles; ++i)
      if (mesh.triangle_midside[i] != invalid_index)
        edge_midside.emplace(edge_key(mesh.triangles[i], mesh.triangles[i % 3 == 2 ? i - 2 : i + 1]),
                             mesh.triangle_midside[i]);
    for (std::size_t i = 0; i < mesh.quad_midside.size() && i < 4 * n_quads; ++i)
      if (mesh.quad_midside[i] != invalid_index)
        edge_midside.emplace(edge_key(mesh.quads[i], mesh.quads[i % 4 == 3 ? i - 3 : i + 1]),
                             mesh.quad_midside[i]);
    auto midside_of = [&](const BoundaryEdge &e) {
      const auto it = edge_midside.find(edge_key(e.a, e.b));
      return it == edge_midside.end() ? invalid_index : it->second;
    };

    // Blocks: (entity dim, entity tag, element type) → items.
    std::map<std::tuple<int, std::size_t, int>, std::vector<std::size_t>> blocks;
    for (std::size_t t = 0; t < n_triangles; ++t)
      blocks[{2, surface_of(t) + 1, quadratic(t) ? 9 : 2}].push_back(t);
    for (std::size_t q = 0; q < n_quads; ++q)
      blocks[{2, surface_of_quad(q) + 1, quadratic_quad(q) ? 16 : 3}].push_back(q);
    for (std::size_t i = 0; i < written.size(); ++i)
      blocks[{1, static_cast<std::size_t>(curve_of(written[i].marker)),
              midside_of(written[i]) == invalid_index ? 1 : 8}]
          .push_back(i);
    for (std::size_t p = 0; p < point_groups.size(); ++p)
      blocks[{0, p + 1, 15}].push_back(p);
    const std::size_t n_elements = n_triangles + n_quads + written.size() + point_groups.size();
    out << "$Elements\n"
        << blocks.size() << ' ' << n_elements << ' ' << (n_elements ? 1 : 0) << ' ' << n_elements << '\n';
    std::size_t tag = 1;
    // Surfaces first, then curves, then points (the order of the element tags so far).
    std::vector<const std::pair<const std::tuple<int, std::size_t, int>, std::vector<std::size_t>> *> order;
    for (int dim : {2, 1, 0})
      for (const auto &b : blocks)
        if (std::get<0>(b.first) == dim)
          order.push_back(&b);
    for (const auto *b : order)
      {
        const auto [dim, entity, type] = b->first;
        out << dim << ' ' << entity << ' ' << type << ' ' << b->second.size() << '\n';
        for (std::size_t i : b->second)
          {
            out << tag++;
            if (type == 2 || type == 9)
              {
                for (int k = 0; k < 3; ++k)
                  out << ' ' << mesh.triangles[3 * i + k] + 1;
                if (type == 9)
                  for (int k = 0; k < 3; ++k)
                    out << ' ' << mesh.triangle_midside[3 * i + k] + 1;
              }
            else if (type == 3 || type == 16)
              {
                for (int k = 0; k < 4; ++k)
                  out << ' ' << mesh.quads[4 * i + k] + 1;
                if (type == 16)
                  for (int k = 0; k < 4; ++k)
                    out << ' ' << mesh.quad_midside[4 * i + k] + 1;
              }
            else if (type == 1 || type == 8)
              {
                out << ' ' << written[i].a + 1 << ' ' << written[i].b + 1;
                if (type == 8)
                  out << ' ' << midside_of(written[i]) + 1;
              }
            else
              out << ' ' << point_groups[i].node + 1;
            out << '\n';
          }
      }
    out << "$EndElements\n";
    out.finish();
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
