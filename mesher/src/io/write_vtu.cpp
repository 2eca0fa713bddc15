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
    void write_points(ParallelText &out, const Mesh &mesh, std::size_t n_cells)
    {
      out << "<?xml version=\"1.0\"?>\n"
             "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
             "header_type=\"UInt64\">\n"
             "  <UnstructuredGrid>\n"
             "    <Piece NumberOfPoints=\""
          << mesh.n_vertices() << "\" NumberOfCells=\"" << n_cells
          << "\">\n      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
             "format=\"ascii\">\n";
      out.each(mesh.n_vertices(), [&](std::string &s, std::size_t i) {
        append_number(s, mesh.points[i].x);
        s += ' ';
        append_number(s, mesh.points[i].y);
        s += " 0\n";
      });
    }

    /// Cell c's nodes (corners, then midside nodes) and its VTK type: VTK_TRIANGLE (5),
    /// VTK_QUADRATIC_TRIANGLE (22), VTK_QUAD (9), VTK_QUADRATIC_QUAD (23); a transition
    /// element (order 1 with some midside nodes) is a VTK_POLYGON (7) through its
    /// corners and midside nodes in turn, VTK having no variable-number-of-nodes cells:
    /// its outline and nodes are exact.
    struct CellNodes
    {
      VertexId    node[8];
      std::size_t n    = 0;
      int         type = 0;
    };
    CellNodes cell_nodes(const Mesh &mesh, std::size_t c)
    {
      CellNodes         out;
      const std::size_t n_tri = mesh.n_triangles();
      const bool        tri   = c < n_tri;
      const std::size_t i = tri ? c : c - n_tri, n = tri ? 3 : 4;
      const VertexId   *corners = tri ? &mesh.triangles[3 * i] : &mesh.quads[4 * i];
      const bool        full    = tri ? quadratic_triangle(mesh, i) : quadratic_quad(mesh, i);
      const bool        part    = tri ? is_transition_triangle(mesh, i) : is_transition_quad(mesh, i);
      const VertexId   *midside =
          full || part ? (tri ? &mesh.triangle_midside[3 * i] : &mesh.quad_midside[4 * i]) : nullptr;
      if (part)
        {
          for (std::size_t k = 0; k < n; ++k)
            {
              out.node[out.n++] = corners[k];
              if (midside[k] != invalid_index)
                out.node[out.n++] = midside[k];
            }
          out.type = 7;
          return out;
        }
      for (std::size_t k = 0; k < n; ++k)
        out.node[out.n++] = corners[k];
      if (full)
        for (std::size_t k = 0; k < n; ++k)
          out.node[out.n++] = midside[k];
      out.type = tri ? (full ? 22 : 5) : (full ? 23 : 9);
      return out;
    }

    /// The cells: connectivity, offsets and types.
    void write_cells(ParallelText &out, const Mesh &mesh)
    {
      const std::size_t n_cells = mesh.n_triangles() + mesh.n_quads();
      out << "        </DataArray>\n      </Points>\n      <Cells>\n"
             "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
      out.each(n_cells, [&](std::string &s, std::size_t c) {
        const CellNodes cell = cell_nodes(mesh, c);
        for (std::size_t k = 0; k < cell.n; ++k)
          {
            append_number(s, static_cast<long long>(cell.node[k]));
            s += k + 1 == cell.n ? '\n' : ' ';
          }
      });
      // The offsets: each chunk's first from the node counts of the chunks before it.
      const std::size_t      chunk    = ParallelText::chunk_items;
      const std::size_t      n_chunks = (n_cells + chunk - 1) / chunk;
      std::vector<long long> base(n_chunks + 1, 0);
      detail::parallel_for(n_chunks, out.threads(), [&](std::size_t j) {
        for (std::size_t c = j * chunk; c < std::min(n_cells, (j + 1) * chunk); ++c)
          base[j + 1] += static_cast<long long>(cell_nodes(mesh, c).n);
      });
      for (std::size_t j = 0; j < n_chunks; ++j)
        base[j + 1] += base[j];
      out << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
      out.lines(n_cells, [&](std::string &s, std::size_t lo, std::size_t hi) {
        long long offset = base[lo / chunk];
        for (std::size_t c = lo; c < hi; ++c)
          {
            offset += static_cast<long long>(cell_nodes(mesh, c).n);
            append_number(s, offset);
            s += '\n';
          }
      });
      out << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
      out.each(n_cells, [&](std::string &s, std::size_t c) {
        append_number(s, static_cast<long long>(cell_nodes(mesh, c).type));
        s += '\n';
      });
    }

    /// Cell data: region and quality (f_T, f_Q).
    void write_region_and_quality(ParallelText &out, const Mesh &mesh)
    {
      const std::size_t n_tri = mesh.n_triangles(), n_cells = n_tri + mesh.n_quads();
      out << "        </DataArray>\n      </Cells>\n      <CellData Scalars=\"region\">\n"
             "        <DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n";
      out.each(n_cells, [&](std::string &s, std::size_t t) {
        append_number(s, static_cast<long long>(t < n_tri ? region_of_triangle(mesh, t)
                                                          : region_of_quad(mesh, t - n_tri)));
        s += '\n';
      });
      out << "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"quality\" format=\"ascii\">\n";
      out.each(n_cells, [&](std::string &s, std::size_t t) {
        if (t < n_tri)
          {
            const auto id = static_cast<TriangleId>(t);
            // eq. (8): f_T, 0 for an equilateral triangle.
            append_number(s, triangle_quality(mesh.vertex(id, 0), mesh.vertex(id, 1), mesh.vertex(id, 2)));
          }
        else
          {
            const VertexId *v = &mesh.quads[4 * (t - n_tri)];
            // eq. (7): f_Q, 0 for a square.
            append_number(
                s, quad_quality(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]));
          }
        s += '\n';
      });
    }

    /// Cell data of the stage sets: removed_by_stage and added_by_stage (§7: the first
    /// stage that removes (adds) an element is the one that does).
    void write_stage_data(ParallelText &out, const Mesh &mesh, const std::vector<StageSet> &stages)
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
          out << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"" << name
              << "\" format=\"ascii\">\n";
          const std::vector<int> &v = *values;
          out.each(v.size(), [&v](std::string &s, std::size_t c) {
            append_number(s, static_cast<long long>(v[c]));
            s += '\n';
          });
        }
    }

    /// Point data "boundary", and the closing tags.
    void write_point_data(ParallelText &out, const Mesh &mesh)
    {
      out << "        </DataArray>\n      </CellData>\n      <PointData>\n"
             "        <DataArray type=\"UInt8\" Name=\"boundary\" format=\"ascii\">\n";
      out.each(mesh.n_vertices(), [&](std::string &s, std::size_t i) {
        s += i < mesh.vertex_flags.size() && (mesh.vertex_flags[i] & vertex_boundary) ? "1\n" : "0\n";
      });
      out << "        </DataArray>\n      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    }
  } // namespace

  void write_vtu(const Mesh &mesh, const std::string &path)
  {
    write_vtu(mesh, {}, path);
  }

  void write_vtu(const Mesh &mesh, const std::vector<StageSet> &stages, const std::string &path)
  {
    write_vtu(mesh, stages, path, {});
  }

  void write_vtu(const Mesh &mesh, const std::vector<StageSet> &stages, const std::string &path,
                 const VtuOptions &options)
  {
    ParallelText      out(path, options.threads);
    const std::size_t n_cells = mesh.n_triangles() + mesh.n_quads();
    write_points(out, mesh, n_cells);
    write_cells(out, mesh);
    write_region_and_quality(out, mesh);
    if (!stages.empty())
      write_stage_data(out, mesh, stages);
    write_point_data(out, mesh);
    out.finish();
  }
} // namespace afd
