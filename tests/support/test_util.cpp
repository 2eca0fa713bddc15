// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
#include "support/test_util.h"

#include <afd/core/errors.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <unistd.h>

namespace afd::test
{
  InputModel read_example(const std::string &file, std::unique_ptr<SizeField> &size)
  {
    InputModel model = read_input(std::string(AFD_SOURCE_DIR) + "/examples/inputs/" + file);
    if (model.h)
      size = std::make_unique<UniformSizeField>(*model.h);
    else
      {
        model.density_options.bounds = model.domain.bounding_box();
        size = std::make_unique<DensitySizeField>(model.density, model.density_options);
      }
    return model;
  }

  bool in_small_tunnel_stage(int s, Point c)
  {
    if (s == 0)
      return c.y > -3 && std::hypot(c.x, c.y + 3) < 1;
    if (s == 1)
      return c.x > -1 && c.x < 1 && c.y < -3 && c.y > -4;
    return c.x > 2 && c.x < 4 && c.y > -1;
  }

  std::string temp_dir(const std::string &prefix)
  {
    namespace fs = std::filesystem;
    struct Registry
    {
      std::vector<fs::path> dirs;
      ~Registry()
      {
        std::error_code ec;
        for (const fs::path &d : dirs)
          fs::remove_all(d, ec);
      }
    };
    static Registry         registry;
    static std::atomic<int> counter{0};
    const fs::path          dir =
        fs::temp_directory_path() / (prefix + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(dir);
    registry.dirs.push_back(dir);
    return dir.string();
  }

  std::string write_file(const std::string &path, const std::string &text)
  {
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  std::string read_file(const std::string &path)
  {
    std::ifstream      in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::map<int, std::size_t> msh_element_types(const std::string &path)
  {
    std::ifstream              in(path);
    std::map<int, std::size_t> types;
    std::string                word;
    while (in >> word && word != "$Elements")
      ;
    std::size_t blocks = 0, n = 0, lo = 0, hi = 0;
    in >> blocks >> n >> lo >> hi;
    for (std::size_t b = 0; b < blocks; ++b)
      {
        int         dim = 0, tag = 0, type = 0;
        std::size_t count = 0;
        in >> dim >> tag >> type >> count;
        types[type] += count;
        std::string line;
        std::getline(in, line);
        for (std::size_t e = 0; e < count; ++e)
          std::getline(in, line);
      }
    return types;
  }

  std::map<int, std::size_t> vtu_cell_types(const std::string &path)
  {
    const std::string          vtu  = read_file(path);
    const std::size_t          from = vtu.find("Name=\"types\"");
    std::map<int, std::size_t> types;
    if (from == std::string::npos)
      return types;
    const std::size_t  start = vtu.find('>', from) + 1;
    std::istringstream cells(vtu.substr(start, vtu.find("</DataArray>", from) - start));
    for (int type; cells >> type;)
      ++types[type];
    return types;
  }

  void expect_valid(const Mesh &mesh, const Domain &domain, const MeshCheckOptions &options)
  {
    for (const std::string &problem : check_mesh(mesh, domain, options))
      ADD_FAILURE() << (domain.source.empty() ? std::string() : domain.source + ": ") << problem;
  }

  void expect_rejected(const std::function<void()> &run, std::type_index type,
                       const std::vector<std::string> &parts)
  {
    try
      {
        run();
        ADD_FAILURE() << "accepted";
      }
    catch (const Error &e)
      {
        EXPECT_EQ(std::type_index(typeid(e)), type) << "thrown: " << typeid(e).name() << ": " << e.what();
        for (const std::string &part : parts)
          EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
              << "message lacks '" << part << "': " << e.what();
      }
  }

  std::string corpus_dir()
  {
#ifdef AFD_CORPUS_DIR
    return AFD_CORPUS_DIR;
#else
    return "../shared/corpus";
#endif
  }

  bool corpus_available()
  {
    std::error_code error;
    return std::filesystem::is_directory(corpus_dir(), error);
  }

  std::vector<std::string> corpus_files(const std::string &folder, const std::string &extension)
  {
    std::vector<std::string>    files;
    std::error_code             error;
    const std::filesystem::path dir = std::filesystem::path(corpus_dir()) / folder;
    for (auto it = std::filesystem::directory_iterator(dir, error);
         !error && it != std::filesystem::directory_iterator(); it.increment(error))
      {
        const std::string name = it->path().filename().string();
        if (it->is_regular_file() && name.front() != '_' && name.size() > extension.size() &&
            name.compare(name.size() - extension.size(), extension.size(), extension) == 0)
          files.push_back(it->path().string());
      }
    std::sort(files.begin(), files.end());
    return files;
  }

  namespace
  {
    Point read_point(const nlohmann::json &value, const std::string &path, std::size_t ring, std::size_t i)
    {
      if (!value.is_array() || value.size() < 2 || !value[0].is_number() || !value[1].is_number())
        {
          Location where;
          where.file   = path;
          where.loop   = static_cast<int>(ring);
          where.vertex = static_cast<int>(i);
          throw ParseError("expected a point [x, y]", where);
        }
      return {value[0].get<double>(), value[1].get<double>()};
    }
  } // namespace

  Domain load_earcut(const std::string &path, std::vector<Repair> *repairs)
  {
    std::ifstream in(path);
    Location      file_only;
    file_only.file = path;
    if (!in)
      throw ParseError("cannot open the file", file_only);
    nlohmann::json rings;
    try
      {
        rings = nlohmann::json::parse(in);
      }
    catch (const nlohmann::json::exception &e)
      {
        throw ParseError(std::string("malformed JSON: ") + e.what(), file_only);
      }
    if (!rings.is_array() || rings.empty())
      throw ParseError("expected a non-empty array of rings", file_only);
    DomainBuilder builder(path);
    for (std::size_t r = 0; r < rings.size(); ++r)
      {
        if (!rings[r].is_array())
          {
            Location where = file_only;
            where.loop     = static_cast<int>(r);
            throw ParseError("ring " + std::to_string(r) + " is not an array of points", where);
          }
        std::vector<Point> ring;
        for (std::size_t i = 0; i < rings[r].size(); ++i)
          ring.push_back(read_point(rings[r][i], path, r, i));
        std::vector<Point> distinct = ring;
        std::sort(distinct.begin(), distinct.end(),
                  [](Point a, Point b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
        distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
        if (r > 0 && distinct.size() == 1)
          {
            builder.add_point(ring.front()); // earcut's Steiner point: a one-point "hole"
            if (repairs)
              repairs->push_back({"ring " + std::to_string(r) + " is a single point: kept as a free point"});
            continue;
          }
        if (r > 0 && distinct.size() == 2)
          {
            if (repairs)
              repairs->push_back({"ring " + std::to_string(r) + " has only 2 distinct points: dropped"});
            continue;
          }
        builder.add_loop(ring, r == 0 ? LoopKind::region : LoopKind::hole, 0);
      }
    builder.set_fill_rule(FillRule::loops);
    return builder.build();
  }

  Domain load_cdt_txt(const std::string &path)
  {
    std::ifstream in(path);
    Location      where;
    where.file = path;
    if (!in)
      throw ParseError("cannot open the file", where);
    // Reads the next non-empty line into `fields`, tracking the line number.
    int         line_no = 0;
    std::string line;
    auto        next_line = [&](std::istringstream &fields) {
      while (std::getline(in, line))
        {
          ++line_no;
          if (line.find_first_not_of(" \t\r") != std::string::npos)
            {
              fields.clear();
              fields.str(line);
              return true;
            }
        }
      return false;
    };
    auto fail = [&](const std::string &what) {
      Location at = where;
      at.line     = line_no;
      throw ParseError(what, at);
    };
    std::istringstream fields;
    long               n_vertices = -1, n_edges = -1;
    if (!next_line(fields) || !(fields >> n_vertices >> n_edges) || n_vertices < 0 || n_edges < 0)
      fail("expected the header \"nVerts nEdges\"");
    DomainBuilder         builder(path);
    std::vector<VertexId> ids;
    ids.reserve(n_vertices);
    for (long v = 0; v < n_vertices; ++v)
      {
        Point p;
        if (!next_line(fields) || !(fields >> p.x >> p.y))
          fail("expected \"x y\" of vertex " + std::to_string(v));
        ids.push_back(builder.add_point(p, line_no));
      }
    for (long e = 0; e < n_edges; ++e)
      {
        long a = -1, b = -1;
        if (!next_line(fields) || !(fields >> a >> b))
          fail("expected \"v1 v2\" of edge " + std::to_string(e));
        if (a < 0 || b < 0 || a >= n_vertices || b >= n_vertices)
          fail("edge " + std::to_string(e) + " refers to a vertex out of range 0.." +
               std::to_string(n_vertices - 1));
        builder.add_segment(ids[a], ids[b], 0, static_cast<int>(e));
      }
    builder.set_fill_rule(FillRule::even_odd);
    return builder.build();
  }

  Domain rectangle_domain(Point lo, Point hi, int region_id)
  {
    DomainBuilder builder;
    builder.add_loop({lo, {hi.x, lo.y}, hi, {lo.x, hi.y}}, LoopKind::region, region_id, {1, 2, 3, 4});
    return builder.build();
  }

  Mesh make_grid_mesh(int nx, int ny, Point lo, Point hi, int region_id)
  {
    Mesh       mesh;
    const auto id = [&](int i, int j) { return static_cast<VertexId>(j * (nx + 1) + i); };
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        {
          // Corners and sides exactly at lo/hi, so they match the domain's points.
          const double x = i == nx ? hi.x : lo.x + (hi.x - lo.x) * i / nx;
          const double y = j == ny ? hi.y : lo.y + (hi.y - lo.y) * j / ny;
          mesh.points.push_back({x, y});
          const bool side   = i == 0 || i == nx || j == 0 || j == ny;
          const bool corner = (i == 0 || i == nx) && (j == 0 || j == ny);
          mesh.vertex_flags.push_back(
              static_cast<std::uint8_t>((side ? vertex_boundary : 0) | (corner ? vertex_input : 0)));
        }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        {
          const VertexId a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
          mesh.triangles.insert(mesh.triangles.end(), {a, b, c, a, c, d});
          mesh.triangle_region.insert(mesh.triangle_region.end(), {region_id, region_id});
        }
    compute_neighbors(mesh);
    // Segments of rectangle_domain: 0 bottom, 1 right, 2 top, 3 left, marker = id + 1.
    for (int i = 0; i < nx; ++i)
      {
        mesh.boundary_edges.push_back({id(i, 0), id(i + 1, 0), 0, 1});
        mesh.boundary_edges.push_back({id(nx - i, ny), id(nx - i - 1, ny), 2, 3});
      }
    for (int j = 0; j < ny; ++j)
      {
        mesh.boundary_edges.push_back({id(nx, j), id(nx, j + 1), 1, 2});
        mesh.boundary_edges.push_back({id(0, ny - j), id(0, ny - j - 1), 3, 4});
      }
    mesh.constrained_edge.assign(mesh.triangles.size(), 0);
    for (std::size_t s = 0; s < mesh.triangles.size(); ++s)
      if (mesh.neighbors[s] == invalid_index)
        mesh.constrained_edge[s] = 1; // the rectangle's sides are the only segments
    mesh.input_vertex = {id(0, 0), id(nx, 0), id(nx, ny), id(0, ny)};
    return mesh;
  }
} // namespace afd::test

#include <afd/core/predicates.h>

namespace afd::test
{
  void attach_domain(Mesh &mesh, const Domain &domain)
  {
    compute_neighbors(mesh);
    mesh.boundary_edges.clear();
    mesh.constrained_edge.assign(mesh.triangles.size(), 0);
    for (std::size_t s = 0; s < mesh.triangles.size(); ++s)
      {
        const VertexId u = mesh.triangles[s], v = mesh.triangles[s % 3 == 2 ? s - 2 : s + 1];
        for (SegmentId g = 0; g < domain.segments.size(); ++g)
          {
            const Point a = domain.points[domain.segments[g].a], b = domain.points[domain.segments[g].b];
            if (!on_segment(a, b, mesh.points[u]) || !on_segment(a, b, mesh.points[v]))
              continue;
            mesh.constrained_edge[s] = 1;
            // Each edge once: from the triangle with the lower slot, or the only one.
            const TriangleId n = mesh.neighbors[s];
            if (n != invalid_index && n < s / 3)
              break;
            // Oriented as the segment: u before v along a → b.
            const bool forward = dot(mesh.points[v] - mesh.points[u], b - a) > 0;
            mesh.boundary_edges.push_back({forward ? u : v, forward ? v : u, g, domain.segments[g].marker});
            break;
          }
      }
    mesh.input_vertex.assign(domain.points.size(), invalid_index);
    for (std::size_t i = 0; i < domain.points.size(); ++i)
      for (VertexId v = 0; v < mesh.points.size(); ++v)
        if (mesh.points[v] == domain.points[i])
          mesh.input_vertex[i] = v;
  }
} // namespace afd::test
