// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Output: VTK XML UnstructuredGrid (.vtu), ASCII, for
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

#include "io/output.h"

#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/pipeline/quality.h>

#include <charconv>
#include <fstream>

namespace afd
{
  namespace
  {
    using namespace io_detail;

    /// The header and the points, with z = 0.
    void append_points(std::string &s, const Mesh &mesh, std::size_t n_cells)
    {
      s += "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n"
           "  <UnstructuredGrid>\n"
           "    <Piece NumberOfPoints=\"";
      append_number(s, static_cast<long long>(mesh.n_vertices()));
      s += "\" NumberOfCells=\"";
      append_number(s, static_cast<long long>(n_cells));
      s += "\">\n      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
           "format=\"ascii\">\n";
      for (const Point &p : mesh.points)
        {
          append_number(s, p.x);
          s += ' ';
          append_number(s, p.y);
          s += " 0\n";
        }
    }

    /// The cells: connectivity (corners, then midside nodes), offsets and types.
    void append_cells(std::string &s, const Mesh &mesh)
    {
      const std::size_t n_tri = mesh.n_triangles(), n_cells = n_tri + mesh.n_quads();
      // A cell's nodes and VTK type: VTK_TRIANGLE (5), VTK_QUADRATIC_TRIANGLE (22),
      // VTK_QUAD (9), VTK_QUADRATIC_QUAD (23); a transition element (order 1 with some
      // midside nodes) is a VTK_POLYGON (7) through its corners and midside nodes in turn,
      // VTK having no variable-number-of-nodes cells: its outline and nodes are exact.
      std::vector<VertexId> nodes;
      auto                  cell = [&](std::size_t c) {
        nodes.clear();
        const bool        tri = c < n_tri;
        const std::size_t i = tri ? c : c - n_tri, n = tri ? 3 : 4;
        const VertexId   *corners = tri ? &mesh.triangles[3 * i] : &mesh.quads[4 * i];
        const bool        full = tri ? quadratic_triangle(mesh, i) : quadratic_quad(mesh, i);
        const bool        part = tri ? is_transition_triangle(mesh, i) : is_transition_quad(mesh, i);
        const VertexId   *midside =
            full || part ? (tri ? &mesh.triangle_midside[3 * i] : &mesh.quad_midside[4 * i]) : nullptr;
        if (part)
          {
            for (std::size_t k = 0; k < n; ++k)
              {
                nodes.push_back(corners[k]);
                if (midside[k] != invalid_index)
                  nodes.push_back(midside[k]);
              }
            return 7;
          }
        nodes.assign(corners, corners + n);
        if (full)
          nodes.insert(nodes.end(), midside, midside + n);
        return tri ? (full ? 22 : 5) : (full ? 23 : 9);
      };
      s += "        </DataArray>\n      </Points>\n      <Cells>\n"
           "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
      for (std::size_t c = 0; c < n_cells; ++c)
        {
          cell(c);
          for (std::size_t k = 0; k < nodes.size(); ++k)
            {
              append_number(s, static_cast<long long>(nodes[k]));
              s += k + 1 == nodes.size() ? '\n' : ' ';
            }
        }
      s += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
      long long offset = 0;
      for (std::size_t c = 0; c < n_cells; ++c)
        {
          cell(c);
          offset += static_cast<long long>(nodes.size());
          append_number(s, offset);
          s += '\n';
        }
      s += "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
      for (std::size_t c = 0; c < n_cells; ++c)
        {
          append_number(s, static_cast<long long>(cell(c)));
          s += '\n';
        }
    }

    /// Cell data: region and quality (f_T, f_Q).
    void append_region_and_quality(std::string &s, const Mesh &mesh)
    {
      const std::size_t n_tri = mesh.n_triangles(), n_cells = n_tri + mesh.n_quads();
      s += "        </DataArray>\n      </Cells>\n      <CellData Scalars=\"region\">\n"
           "        <DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n";
      for (std::size_t t = 0; t < n_cells; ++t)
        {
          append_number(s, static_cast<long long>(t < n_tri ? region_of_triangle(mesh, t)
                                                            : region_of_quad(mesh, t - n_tri)));
          s += '\n';
        }
      s += "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"quality\" format=\"ascii\">\n";
      for (std::size_t t = 0; t < n_tri; ++t)
        {
          const auto id = static_cast<TriangleId>(t);
          // eq. (8): f_T, 0 for an equilateral triangle.
          append_number(s, triangle_quality(mesh.vertex(id, 0), mesh.vertex(id, 1), mesh.vertex(id, 2)));
          s += '\n';
        }
      for (std::size_t q = 0; q < n_cells - n_tri; ++q)
        {
          const VertexId *v = &mesh.quads[4 * q];
          // eq. (7): f_Q, 0 for a square.
          append_number(
              s, quad_quality(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]));
          s += '\n';
        }
    }

    /// Cell data of the stage sets: removed_by_stage and added_by_stage (§7: the first
    /// stage that removes (adds) an element is the one that does).
    void append_stage_data(std::string &s, const Mesh &mesh, const std::vector<StageSet> &stages)
    {
      const std::size_t n_tri = mesh.n_triangles(), n_cells = n_tri + mesh.n_quads();
      std::vector<int>  removed(n_cells, -1), added(n_cells, -1);
      auto              mark = [&](std::size_t i, std::size_t c) {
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
              append_number(s, static_cast<long long>(v));
              s += '\n';
            }
        }
    }

    /// Point data "boundary", and the closing tags.
    void append_point_data(std::string &s, const Mesh &mesh)
    {
      s += "        </DataArray>\n      </CellData>\n      <PointData>\n"
           "        <DataArray type=\"UInt8\" Name=\"boundary\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < mesh.n_vertices(); ++i)
        s += i < mesh.vertex_flags.size() && (mesh.vertex_flags[i] & vertex_boundary) ? "1\n" : "0\n";
      s += "        </DataArray>\n      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    }
  } // namespace

  void write_vtu(const Mesh &mesh, const std::string &path)
  {
    write_vtu(mesh, {}, path);
  }

  void write_vtu(const Mesh &mesh, const std::vector<StageSet> &stages, const std::string &path)
  {
    std::ofstream     out      = open_output(path);
    const std::size_t n_points = mesh.n_vertices(), n_cells = mesh.n_triangles() + mesh.n_quads();
    std::string       s;
    s.reserve(64 * (n_points + n_cells) + 1024);
    append_points(s, mesh, n_cells);
    append_cells(s, mesh);
    append_region_and_quality(s, mesh);
    if (!stages.empty())
      append_stage_data(s, mesh, stages);
    append_point_data(s, mesh);
    write_and_close(out, s, path);
  }
} // namespace afd
