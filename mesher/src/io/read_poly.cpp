// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Input: Triangle's .poly (and .node) files.
//
// Reference: J. R. Shewchuk, "Triangle: A Two-Dimensional Quality Mesh Generator",
// file format pages for .poly and .node.
//
// Specificities of this implementation:
// - The file is read as records: one record per line, '#' starts a comment, blank
//   lines are skipped (as Triangle does). Every count is checked against what is left
//   in the file before anything is allocated, so a wrong count is a "file ends after
//   N of M vertices" error rather than a huge allocation.
// - Vertex ids may start at 0 or 1 (decided by the first vertex, like Triangle), but
//   unlike Triangle they must then be consecutive: segments refer to vertices by id,
//   and a gap would silently connect the wrong points.
// - Missing trailing attributes or markers default to 0 (Triangle's reading); extra
//   columns are ignored.
// - Vertex markers and attributes have no counterpart in a Domain and are dropped;
//   regional attributes become region ids (rounded). A region's maximum area A (the
//   fifth column; negative: none, as in Triangle) becomes a bound on the edge length
//   in that region, MeshOptions::region_h_max, the edge of the equilateral triangle of
//   area A: h = √(A / (√3/4)); the mesh's triangles then have areas about A, not below
//   it as Triangle's -a guarantees (docs/input-format.md has the measured spread).
//   Regions sharing an id share the smallest bound.
// - The fill rule is FillRule::exterior: Triangle's semantics for a bare PSLG.

#include <afd/core/errors.h>
#include <afd/io/io.h>

#include "line_parsing.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace afd
{
  namespace
  {
    using Record = io_detail::TokenLine;

    class RecordReader
    {
    public:
      explicit RecordReader(const std::string &path)
          : path_(path)
      {
        std::ifstream in(path, std::ios::binary);
        if (!in)
          throw ParseError("cannot open the file (does it exist and is it readable?)", where(-1));
        records_ = io_detail::read_token_lines(in, false, last_line_);
      }

      bool          at_end() const { return next_ >= records_.size(); }
      std::size_t   remaining() const { return records_.size() - next_; }
      const Record &peek() const { return records_[next_]; }

      /// The next record; `what` names what was expected, for the truncation message.
      const Record &next(const std::string &what)
      {
        if (at_end())
          throw ParseError("the file ends where " + what +
                               " was expected (truncated file, or a count too large?)",
                           where(last_line_));
        return records_[next_++];
      }

      Location where(int line) const
      {
        Location loc;
        loc.file = path_;
        loc.line = line;
        return loc;
      }

      const std::string &path() const { return path_; }

      double number(const Record &r, std::size_t k, const std::string &what) const
      {
        if (k >= r.tokens.size())
          throw ParseError("missing " + what + " (the line has only " + std::to_string(r.tokens.size()) +
                               " values)",
                           where(r.line));
        const std::string &tok = r.tokens[k];
        double             v   = 0.0;
        if (!io_detail::parse_number(tok, v))
          throw ParseError(what + " is not a number: '" + printable(tok) + "'", where(r.line));
        if (!std::isfinite(v))
          throw NonFiniteError(what + " is not finite: '" + printable(tok) + "'", where(r.line));
        return v;
      }

      long long integer(const Record &r, std::size_t k, const std::string &what) const
      {
        const double v = number(r, k, what);
        if (v != std::floor(v) || std::abs(v) > 9.0e15)
          throw ParseError(what + " must be an integer, got '" + printable(r.tokens[k]) + "'", where(r.line));
        return static_cast<long long>(v);
      }

      /// A count from a header line; at most `limit` (what the file can still hold).
      std::size_t count(const Record &r, std::size_t k, const std::string &what) const
      {
        const long long v = integer(r, k, what);
        if (v < 0)
          throw ParseError(what + " must not be negative, got " + std::to_string(v), where(r.line));
        return static_cast<std::size_t>(v);
      }

      /// A count of `what` (plural) from the header `r` must fit in the lines left;
      /// `hint` ends the message.
      void check_fits(std::size_t n, const std::string &what, const Record &r, const std::string &hint) const
      {
        if (n > remaining())
          throw ParseError("the header announces " + std::to_string(n) + " " + what +
                               " but the file has only " + std::to_string(remaining()) + " more lines" + hint,
                           where(r.line));
      }

      /// A number of boundary markers (`what`) from the header `r` must be 0 or 1.
      void check_zero_or_one(long long n, const std::string &what, const Record &r) const
      {
        if (n != 0 && n != 1)
          throw ParseError(what + " must be 0 or 1, got " + std::to_string(n), where(r.line));
      }

      /// Shortens a token for messages (it may be a long run of binary bytes).
      static std::string printable(const std::string &tok) { return io_detail::printable_token(tok, true); }

    private:
      std::string         path_;
      std::vector<Record> records_;
      std::size_t         next_      = 0;
      int                 last_line_ = 0;
    };

    /// The end of a count message for the vertex and segment sections.
    const char *const truncation_hint = " (wrong count, or truncated file?)";

    struct VertexTable
    {
      std::vector<VertexId> ids; ///< domain vertex of the i-th file vertex
      int                   first_id = 0;
    };

    /// Reads the vertex section (header + vertices) of a .node or .poly file.
    VertexTable read_vertices(RecordReader &in, DomainBuilder &builder, std::vector<Repair> &repairs,
                              const Record &header)
    {
      const std::size_t n_vertices = in.count(header, 0, "the number of vertices");
      const long long   dim        = header.tokens.size() > 1 ? in.integer(header, 1, "the dimension") : 2;
      const std::size_t n_attributes =
          header.tokens.size() > 2 ? in.count(header, 2, "the number of attributes") : 0;
      const long long n_markers =
          header.tokens.size() > 3 ? in.integer(header, 3, "the number of boundary markers") : 0;
      if (dim != 2)
        throw ParseError("the dimension must be 2, got " + std::to_string(dim), in.where(header.line));
      in.check_zero_or_one(n_markers, "the number of vertex boundary markers", header);
      in.check_fits(n_vertices, "vertices", header, truncation_hint);
      (void)n_attributes; // attributes and vertex markers have no counterpart in a Domain

      VertexTable table;
      table.ids.reserve(n_vertices);
      VertexId n_distinct = 0;
      for (std::size_t i = 0; i < n_vertices; ++i)
        {
          const Record   &r  = in.next("vertex " + std::to_string(i));
          const long long id = in.integer(r, 0, "the vertex id");
          if (i == 0)
            {
              if (id != 0 && id != 1)
                throw ParseError("the first vertex id must be 0 or 1, got " + std::to_string(id),
                                 in.where(r.line));
              table.first_id = static_cast<int>(id);
            }
          else if (id != table.first_id + static_cast<long long>(i))
            throw ParseError("vertex ids must be consecutive: expected " +
                                 std::to_string(table.first_id + static_cast<long long>(i)) + ", got " +
                                 std::to_string(id),
                             in.where(r.line));
          const Point p{in.number(r, 1, "the x coordinate"), in.number(r, 2, "the y coordinate")};
          // The builder numbers new points consecutively, so a smaller id is a merge.
          const VertexId v = builder.add_point(p, r.line);
          if (v < n_distinct)
            repairs.push_back({"vertex " + std::to_string(id) + " (line " + std::to_string(r.line) +
                               ") has the same coordinates as an earlier vertex: merged"});
          else
            ++n_distinct;
          table.ids.push_back(v);
        }
      return table;
    }

    std::string replace_extension(const std::string &path, const std::string &ext)
    {
      const auto slash = path.find_last_of("/\\");
      const auto dot   = path.find_last_of('.');
      if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return path + ext;
      return path.substr(0, dot) + ext;
    }

    /// The vertex section of the .poly file, or of the .node file beside it when the
    /// .poly file announces 0 vertices.
    VertexTable read_vertex_section(RecordReader &in, const std::string &path, DomainBuilder &builder,
                                    std::vector<Repair> &repairs)
    {
      // Vertices: "<#vertices> <dim> <#attributes> <#markers>"; 0 vertices → the .node file.
      const Record &header = in.next("the vertex header '<#vertices> 2 <#attributes> <0|1>'");
      VertexTable   vertices;
      if (in.count(header, 0, "the number of vertices") == 0)
        {
          RecordReader  node(replace_extension(path, ".node"));
          const Record &node_header = node.next("the vertex header '<#vertices> 2 <#attributes> <0|1>'");
          vertices                  = read_vertices(node, builder, repairs, node_header);
          if (!node.at_end())
            throw ParseError("unexpected content after the last vertex", node.where(node.peek().line));
        }
      else
        vertices = read_vertices(in, builder, repairs, header);
      if (vertices.ids.empty())
        throw ParseError("the file has no vertices", in.where(header.line));
      return vertices;
    }

    /// The segment section: "<#segments> <#markers>", then "id a b [marker]".
    void read_segments(RecordReader &in, const VertexTable &vertices, DomainBuilder &builder)
    {
      const std::size_t n_vertices = vertices.ids.size();
      const Record     &seg_header = in.next("the segment header '<#segments> <0|1>'");
      const std::size_t n_segments = in.count(seg_header, 0, "the number of segments");
      const long long   n_seg_markers =
          seg_header.tokens.size() > 1 ? in.integer(seg_header, 1, "the number of segment markers") : 0;
      in.check_zero_or_one(n_seg_markers, "the number of segment boundary markers", seg_header);
      in.check_fits(n_segments, "segments", seg_header, truncation_hint);
      for (std::size_t i = 0; i < n_segments; ++i)
        {
          const Record   &r        = in.next("segment " + std::to_string(i));
          const long long id       = in.integer(r, 0, "the segment id");
          auto            endpoint = [&](std::size_t k) {
            const long long v = in.integer(r, k, k == 1 ? "the first endpoint" : "the second endpoint");
            const long long local = v - vertices.first_id;
            if (local < 0 || local >= static_cast<long long>(n_vertices))
              {
                Location loc = in.where(r.line);
                loc.segment  = static_cast<int>(id);
                throw ParseError(
                               "segment " + std::to_string(id) + " refers to vertex " + std::to_string(v) +
                                   ", but vertex ids run from " + std::to_string(vertices.first_id) + " to " +
                                   std::to_string(vertices.first_id + static_cast<long long>(n_vertices) - 1),
                               loc);
              }
            return vertices.ids[static_cast<std::size_t>(local)];
          };
          const VertexId a = endpoint(1), b = endpoint(2);
          long long      marker = 0;
          if (n_seg_markers == 1 && r.tokens.size() > 3)
            marker = in.integer(r, 3, "the segment marker");
          if (std::abs(marker) > std::numeric_limits<int>::max())
            throw ParseError("the segment marker is out of range", in.where(r.line));
          if (a == b)
            {
              Location loc = in.where(r.line);
              loc.segment  = static_cast<int>(id);
              throw ParseError("segment " + std::to_string(id) + " joins a point to itself (zero length)",
                               loc);
            }
          builder.add_segment(a, b, static_cast<int>(marker), static_cast<int>(id));
        }
    }

    /// A section of seed points: the header "<#items>" (`item` is "hole" or
    /// "region"), then one record per item, passed to read_item.
    template <class ReadItem>
    void read_seed_section(RecordReader &in, const std::string &item, ReadItem read_item)
    {
      const Record     &header = in.next("the " + item + " header '<#" + item + "s>'");
      const std::size_t n      = in.count(header, 0, "the number of " + item + "s");
      in.check_fits(n, item + "s", header, "");
      for (std::size_t i = 0; i < n; ++i)
        read_item(in.next(item + " " + std::to_string(i)));
    }

    /// The hole section: "<#holes>", then "id x y".
    void read_holes(RecordReader &in, DomainBuilder &builder)
    {
      read_seed_section(in, "hole", [&](const Record &r) {
        builder.add_hole_seed(
            {in.number(r, 1, "the hole's x coordinate"), in.number(r, 2, "the hole's y coordinate")});
      });
    }

    /// The optional regional attributes: "<#regions>", then "id x y attribute [maxarea]".
    void read_regions(RecordReader &in, DomainBuilder &builder, std::map<int, double> &h_max)
    {
      read_seed_section(in, "region", [&](const Record &r) {
        const Point  p{in.number(r, 1, "the region's x coordinate"),
                      in.number(r, 2, "the region's y coordinate")};
        const double attribute = in.number(r, 3, "the regional attribute");
        if (std::abs(attribute) > std::numeric_limits<int>::max())
          throw ParseError("the regional attribute is too large for a region id", in.where(r.line));
        const int id = static_cast<int>(std::lround(attribute));
        builder.add_region_seed(p, id);
        if (r.tokens.size() > 4)
          {
            const double area = in.number(r, 4, "the region's maximum area");
            if (area == 0.0)
              throw ParseError("the region's maximum area is 0; give a positive area, or a negative one for "
                               "no constraint",
                               in.where(r.line));
            if (area > 0.0)
              {
                const double h         = std::sqrt(area / equilateral_area_per_edge2);
                const auto [it, added] = h_max.emplace(id, h);
                it->second             = std::min(it->second, h);
              }
          }
      });
    }
  } // namespace

  InputModel read_poly(const std::string &path)
  {
    RecordReader        in(path);
    DomainBuilder       builder(path);
    std::vector<Repair> repairs;

    const VertexTable vertices = read_vertex_section(in, path, builder, repairs);
    read_segments(in, vertices, builder);
    read_holes(in, builder);
    std::map<int, double> h_max;
    if (!in.at_end())
      read_regions(in, builder, h_max);
    if (!in.at_end())
      throw ParseError("unexpected content after the last section (a count too small?)",
                       in.where(in.peek().line));

    builder.set_fill_rule(FillRule::exterior);
    InputModel model;
    model.domain                    = builder.build();
    model.mesh_options.region_h_max = std::move(h_max);
    model.repairs                   = repairs;
    model.repairs.insert(model.repairs.end(), builder.repairs().begin(), builder.repairs().end());
    return model;
  }
} // namespace afd
