// Stage 7 of Figure 1, output side: VTK XML UnstructuredGrid (.vtu), ASCII, for
// ParaView and VisIt.
//
// Reference: "VTK File Formats", XML UnstructuredGrid (VTK_TRIANGLE = 5, VTK_QUAD = 9;
// triangles first, then quads).
//
// Specificities of this implementation: cell data "region" (Int32) and "quality"
// (f_T of eq. (8) for triangles, f_Q of eq. (7) for quads, Float64), point data "boundary" (UInt8: 1 on input segments) so a
// picture can show where the boundary nodes of §3.2 are. Coordinates are written in
// shortest round-trip form.

#include <afd/errors.h>
#include <afd/io.h>
#include <afd/quality.h>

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
    std::ofstream out(path, std::ios::binary);
    Location      loc;
    loc.file = path;
    if (!out)
      throw OptionError("cannot open the output file for writing (does the directory exist?)", loc);

    const std::size_t n_points = mesh.n_vertices(), n_tri = mesh.n_triangles(), n_cells = n_tri + mesh.n_quads();
    std::string       s;
    s.reserve(64 * (n_points + n_cells) + 1024);
    s += "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <UnstructuredGrid>\n"
         "    <Piece NumberOfPoints=\"";
    append(s, static_cast<long long>(n_points));
    s += "\" NumberOfCells=\"";
    append(s, static_cast<long long>(n_cells));
    s += "\">\n      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Point &p : mesh.points)
      {
        append(s, p.x);
        s += ' ';
        append(s, p.y);
        s += " 0\n";
      }
    s += "        </DataArray>\n      </Points>\n      <Cells>\n"
         "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < n_tri; ++t)
      for (int k = 0; k < 3; ++k)
        {
          append(s, static_cast<long long>(mesh.triangles[3 * t + k]));
          s += k == 2 ? '\n' : ' ';
        }
    for (std::size_t q = 0; q < n_cells - n_tri; ++q)
      for (int k = 0; k < 4; ++k)
        {
          append(s, static_cast<long long>(mesh.quads[4 * q + k]));
          s += k == 3 ? '\n' : ' ';
        }
    s += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < n_cells; ++t)
      {
        append(s, static_cast<long long>(t < n_tri ? 3 * (t + 1) : 3 * n_tri + 4 * (t - n_tri + 1)));
        s += '\n';
      }
    s += "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < n_cells; ++t)
      s += t < n_tri ? "5\n" : "9\n"; // VTK_TRIANGLE, VTK_QUAD
    s += "        </DataArray>\n      </Cells>\n      <CellData Scalars=\"region\">\n"
         "        <DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < n_cells; ++t)
      {
        const std::size_t q = t - n_tri;
        append(s, static_cast<long long>(t < n_tri ? (t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0)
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
