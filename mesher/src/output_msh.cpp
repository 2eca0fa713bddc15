// Stage 7 of Figure 1, output side: Gmsh MSH 4.1 ASCII.
//
// Reference: Gmsh reference manual, "MSH file format" (version 4.1).
//
// Specificities of this implementation:
// - Discrete entities only: one surface per region id, one curve per boundary
//   marker, each with one physical group ("region_<id>", "boundary_<marker>") and a
//   bounding box; no points and no bounding curves (none are needed to load).
// - All nodes are in one block, classified on the first surface: Gmsh, meshio and
//   deal.II's GridIn::read_msh read node blocks independently of the elements.
// - Physical tags = region ids and markers (see io.h), so that deal.II users find
//   material_id == region id and boundary_id == marker.
// - Coordinates in shortest round-trip form (std::to_chars), so they read back
//   bit-identical.

#include <afd/errors.h>
#include <afd/io.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <map>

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
      template <class Int, class = std::enable_if_t<std::is_integral_v<Int>>>
      TextOut &operator<<(Int v)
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
    write_msh(mesh, path, MshOptions{});
  }

  void write_msh(const Mesh &mesh, const std::string &path, const MshOptions &options)
  {
    const std::size_t n_triangles = mesh.n_triangles();
    auto              region_of   = [&](std::size_t t) {
      return t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0;
    };

    // Regions → surfaces, in increasing id order.
    std::vector<int> regions;
    for (std::size_t t = 0; t < n_triangles; ++t)
      regions.push_back(region_of(t));
    const std::size_t n_quads   = mesh.n_quads();
    auto              region_of_quad = [&](std::size_t q) { return q < mesh.quad_region.size() ? mesh.quad_region[q] : 0; };
    for (std::size_t q = 0; q < n_quads; ++q)
      regions.push_back(region_of_quad(q));
    std::sort(regions.begin(), regions.end());
    regions.erase(std::unique(regions.begin(), regions.end()), regions.end());
    const std::map<int, int> region_tag = physical_tags(regions);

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

    auto curve_of   = [&](int marker) { return 1 + (std::lower_bound(markers.begin(), markers.end(), marker) - markers.begin()); };
    auto surface_of = [&](int region) { return 1 + (std::lower_bound(regions.begin(), regions.end(), region) - regions.begin()); };

    std::vector<BoundingBox> surface_box(regions.size()), curve_box(markers.size());
    for (std::size_t t = 0; t < n_triangles; ++t)
      for (int k = 0; k < 3; ++k)
        surface_box[surface_of(region_of(t)) - 1].add(mesh.vertex(static_cast<TriangleId>(t), k));
    for (std::size_t q = 0; q < n_quads; ++q)
      for (int k = 0; k < 4; ++k)
        surface_box[surface_of(region_of_quad(q)) - 1].add(mesh.points[mesh.quads[4 * q + k]]);
    for (const BoundaryEdge &e : written)
      {
        curve_box[curve_of(e.marker) - 1].add(mesh.points[e.a]);
        curve_box[curve_of(e.marker) - 1].add(mesh.points[e.b]);
      }

    TextOut out(path);
    out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

    out << "$PhysicalNames\n" << regions.size() + markers.size() << '\n';
    for (int m : markers)
      out << "1 " << marker_tag.at(m) << " \"boundary_" << m << "\"\n";
    for (int r : regions)
      out << "2 " << region_tag.at(r) << " \"region_" << r << "\"\n";
    out << "$EndPhysicalNames\n";

    // $Entities: numPoints numCurves numSurfaces numVolumes, then each entity with its
    // bounding box, its physical tags and (none) bounding entities.
    out << "$Entities\n0 " << markers.size() << ' ' << regions.size() << " 0\n";
    auto box = [&](const BoundingBox &b) { out << b.lo.x << ' ' << b.lo.y << " 0 " << b.hi.x << ' ' << b.hi.y << " 0 "; };
    for (std::size_t c = 0; c < markers.size(); ++c)
      {
        out << c + 1 << ' ';
        box(curve_box[c]);
        out << "1 " << marker_tag.at(markers[c]) << " 0\n";
      }
    for (std::size_t s = 0; s < regions.size(); ++s)
      {
        out << s + 1 << ' ';
        box(surface_box[s]);
        out << "1 " << region_tag.at(regions[s]) << " 0\n";
      }
    out << "$EndEntities\n";

    // $Nodes: numEntityBlocks numNodes minNodeTag maxNodeTag; one block (tags 1..N).
    const std::size_t n_nodes = mesh.n_vertices();
    const bool        block   = n_nodes > 0;
    out << "$Nodes\n" << (block ? 1 : 0) << ' ' << n_nodes << ' ' << (block ? 1 : 0) << ' ' << n_nodes << '\n';
    if (block)
      {
        out << (regions.empty() ? 0 : 2) << " 1 0 " << n_nodes << '\n';
        for (std::size_t i = 0; i < n_nodes; ++i)
          out << i + 1 << '\n';
        for (const Point &p : mesh.points)
          out << p.x << ' ' << p.y << " 0\n";
      }
    out << "$EndNodes\n";

    // $Elements: triangles (type 2) per surface, quads (type 3) per surface, then lines
    // (type 1) per curve; empty blocks are left out.
    std::vector<std::vector<TriangleId>> by_region(regions.size());
    for (std::size_t t = 0; t < n_triangles; ++t)
      by_region[surface_of(region_of(t)) - 1].push_back(static_cast<TriangleId>(t));
    std::vector<std::vector<std::size_t>> by_marker(markers.size());
    for (std::size_t i = 0; i < written.size(); ++i)
      by_marker[curve_of(written[i].marker) - 1].push_back(i);
    std::vector<std::vector<std::size_t>> quads_by_region(regions.size());
    for (std::size_t q = 0; q < n_quads; ++q)
      quads_by_region[surface_of(region_of_quad(q)) - 1].push_back(q);
    std::size_t n_blocks = markers.size();
    for (std::size_t r = 0; r < regions.size(); ++r)
      n_blocks += (by_region[r].empty() ? 0 : 1) + (quads_by_region[r].empty() ? 0 : 1);
    const std::size_t n_elements = n_triangles + n_quads + written.size();
    out << "$Elements\n"
        << n_blocks << ' ' << n_elements << ' ' << (n_elements ? 1 : 0) << ' ' << n_elements
        << '\n';
    std::size_t tag = 1;
    for (std::size_t s = 0; s < regions.size(); ++s)
      {
        if (by_region[s].empty())
          continue;
        out << "2 " << s + 1 << " 2 " << by_region[s].size() << '\n';
        for (TriangleId t : by_region[s])
          out << tag++ << ' ' << mesh.triangles[3 * t] + 1 << ' ' << mesh.triangles[3 * t + 1] + 1 << ' '
              << mesh.triangles[3 * t + 2] + 1 << '\n';
      }
    for (std::size_t s = 0; s < regions.size(); ++s)
      {
        if (quads_by_region[s].empty())
          continue;
        out << "2 " << s + 1 << " 3 " << quads_by_region[s].size() << '\n';
        for (std::size_t q : quads_by_region[s])
          out << tag++ << ' ' << mesh.quads[4 * q] + 1 << ' ' << mesh.quads[4 * q + 1] + 1 << ' '
              << mesh.quads[4 * q + 2] + 1 << ' ' << mesh.quads[4 * q + 3] + 1 << '\n';
      }
    for (std::size_t c = 0; c < markers.size(); ++c)
      {
        out << "1 " << c + 1 << " 1 " << by_marker[c].size() << '\n';
        for (std::size_t i : by_marker[c])
          out << tag++ << ' ' << written[i].a + 1 << ' ' << written[i].b + 1 << '\n';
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
    throw OptionError("unsupported output file type '" + ext + "': supported are .msh (Gmsh 4.1), .vtu (VTK) and .svg",
                      loc);
  }
} // namespace afd
