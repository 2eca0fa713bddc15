// Stage 7 of Figure 1, output side: VTK XML UnstructuredGrid (.vtu), ASCII, for
// ParaView and VisIt.
//
// Reference: "VTK File Formats", XML UnstructuredGrid (VTK_TRIANGLE = 5, VTK_QUAD = 9;
// triangles first, then quads).
//
// Specificities of this implementation: cell data "region" (Int32) and "quality"
// (f_T of eq. (8) for triangles, f_Q of eq. (7) for quads, Float64, from the corners),
// with stage sets also "removed_by_stage" and "added_by_stage" (Int32, the stage's
// index or −1, §7); point data "boundary" (UInt8: 1 on input segments) so a
// picture can show where the boundary nodes of §3.2 are. 6-node triangles are
// VTK_QUADRATIC_TRIANGLE (22) and 8-node quads VTK_QUADRATIC_QUAD (23): corners, then
// the midside nodes of edges 0–1, 1–2, ..., as Mesh stores them. Coordinates are
// written in shortest round-trip form.

#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/pipeline/quality.h>

#include <charconv>
#include <fstream>

namespace afd
{
  namespace
  {
    void append(std::string &s, double v)
    {
      char       buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      s.append(buf, static_cast<std::size_t>(r.ptr - buf));
    }
    void append(std::string &s, long long v)
    {
      char       buf[24];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      s.append(buf, static_cast<std::size_t>(r.ptr - buf));
    }
  } // namespace

  void write_vtu(const Mesh &mesh, const std::string &path)
  {
    write_vtu(mesh, {}, path);
  }

  void write_vtu(const Mesh &mesh, const std::vector<StageSet> &stages, const std::string &path)
  {
    std::ofstream out(path, std::ios::binary);
    Location      loc;
    loc.file = path;
    if (!out)
      throw OptionError("cannot open the output file for writing (does the directory exist?)", loc);

    const std::size_t n_points = mesh.n_vertices(), n_tri = mesh.n_triangles(),
                      n_cells = n_tri + mesh.n_quads();
    std::string s;
    s.reserve(64 * (n_points + n_cells) + 1024);
    s += "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
         "  <UnstructuredGrid>\n"
         "    <Piece NumberOfPoints=\"";
    append(s, static_cast<long long>(n_points));
    s += "\" NumberOfCells=\"";
    append(s, static_cast<long long>(n_cells));
    s += "\">\n      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (const Point &p : mesh.points)
      {
        append(s, p.x);
        s += ' ';
        append(s, p.y);
        s += " 0\n";
      }
    s += "        </DataArray>\n      </Points>\n      <Cells>\n"
         "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    auto quadratic = [&](std::size_t t) {
      return t < mesh.element_order.size() && mesh.element_order[t] == 2;
    };
    auto quadratic_quad = [&](std::size_t q) {
      return q < mesh.quad_order.size() && mesh.quad_order[q] == 2;
    };
    auto cell = [&](const VertexId *corners, const VertexId *midside, int n) {
      for (int k = 0; k < n; ++k)
        {
          append(s, static_cast<long long>(corners[k]));
          s += midside == nullptr && k == n - 1 ? '\n' : ' ';
        }
      if (midside != nullptr)
        for (int k = 0; k < n; ++k)
          {
            append(s, static_cast<long long>(midside[k]));
            s += k == n - 1 ? '\n' : ' ';
          }
    };
    for (std::size_t t = 0; t < n_tri; ++t)
      cell(&mesh.triangles[3 * t], quadratic(t) ? &mesh.triangle_midside[3 * t] : nullptr, 3);
    for (std::size_t q = 0; q < n_cells - n_tri; ++q)
      cell(&mesh.quads[4 * q], quadratic_quad(q) ? &mesh.quad_midside[4 * q] : nullptr, 4);
    s += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    long long offset = 0;
    for (std::size_t t = 0; t < n_cells; ++t)
      {
        offset += t < n_tri ? (quadratic(t) ? 6 : 3) : (quadratic_quad(t - n_tri) ? 8 : 4);
        append(s, offset);
        s += '\n';
      }
    s += "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    // VTK_TRIANGLE, VTK_QUADRATIC_TRIANGLE, VTK_QUAD, VTK_QUADRATIC_QUAD
    for (std::size_t t = 0; t < n_cells; ++t)
      s += t < n_tri ? (quadratic(t) ? "22\n" : "5\n") : (quadratic_quad(t - n_tri) ? "23\n" : "9\n");
    s += "        </DataArray>\n      </Cells>\n      <CellData Scalars=\"region\">\n"
         "        <DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < n_cells; ++t)
      {
        const std::size_t q = t - n_tri;
        append(s, static_cast<long long>(t < n_tri
                                             ? (t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0)
                                             : (q < mesh.quad_region.size() ? mesh.quad_region[q] : 0)));
        s += '\n';
      }
    s += "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"quality\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < n_tri; ++t)
      {
        const auto id = static_cast<TriangleId>(t);
        // eq. (8): f_T, 0 for an equilateral triangle.
        append(s, triangle_quality(mesh.vertex(id, 0), mesh.vertex(id, 1), mesh.vertex(id, 2)));
        s += '\n';
      }
    for (std::size_t q = 0; q < n_cells - n_tri; ++q)
      {
        const VertexId *v = &mesh.quads[4 * q];
        // eq. (7): f_Q, 0 for a square.
        append(s, quad_quality(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]));
        s += '\n';
      }
    if (!stages.empty())
      {
        // §7: the first stage that removes (adds) an element is the one that does.
        std::vector<int> removed(n_cells, -1), added(n_cells, -1);
        auto             mark = [&](std::size_t i, std::size_t c) {
          int &slot = stages[i].action == StageSpec::Action::excavate ? removed[c] : added[c];
          if (slot < 0)
            slot = static_cast<int>(i);
        };
        for (std::size_t i = 0; i < stages.size(); ++i)
          {
            for (TriangleId t : stages[i].elements)
              if (t < n_tri)
                mark(i, t);
            for (Index q : stages[i].quads)
              if (n_tri + q < n_cells)
                mark(i, n_tri + q);
          }
        for (const auto &[name, values] :
             {std::make_pair("removed_by_stage", &removed), std::make_pair("added_by_stage", &added)})
          {
            s += "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"";
            s += name;
            s += "\" format=\"ascii\">\n";
            for (int v : *values)
              {
                append(s, static_cast<long long>(v));
                s += '\n';
              }
          }
      }
    s += "        </DataArray>\n      </CellData>\n      <PointData>\n"
         "        <DataArray type=\"UInt8\" Name=\"boundary\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n_points; ++i)
      s += i < mesh.vertex_flags.size() && (mesh.vertex_flags[i] & vertex_boundary) ? "1\n" : "0\n";
    s += "        </DataArray>\n      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";

    out.write(s.data(), static_cast<std::streamsize>(s.size()));
    out.close();
    if (!out)
      throw OptionError("writing the output file failed (disk full?)", loc);
  }
} // namespace afd
