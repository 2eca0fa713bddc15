// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Input: ASCII DXF drawings of a cross-section, with a JSON side file
// (docs/input-format.md, "DXF drawings").
//
// Reference: Autodesk, "DXF Reference" (AutoCAD 2012 and later): group codes, the
// ENTITIES section, LINE, LWPOLYLINE, POLYLINE/VERTEX/SEQEND, ARC, CIRCLE, SPLINE, and
// the bulge of a polyline vertex (the tangent of a quarter of the arc's included angle).
//
// Specificities of this implementation:
// - The reader is written here: Debian ships no C++ DXF library that is kept up (dxflib
//   and libdxfrw are old and unmaintained), and the subset a cross-section needs is
//   small. It reads group-code/value pairs, the ENTITIES section only; HEADER, TABLES,
//   BLOCKS and OBJECTS are skipped (block definitions are not geometry by themselves),
//   and a block reference (INSERT) in ENTITIES is refused: explode it in the CAD
//   program. Binary DXF is refused. z coordinates are ignored; entities whose
//   extrusion direction is not ±z are refused (an OCS with −z mirrors x, as CAD does).
// - Annotation entities (TEXT, MTEXT, DIMENSION, HATCH, POINT, ...) are skipped and
//   reported as repairs; any other entity type on a layer that is not ignored is an
//   error naming it.
// - Arcs (ARC, CIRCLE, bulges) become true arcs (Curve::arc_through with the arc's
//   midpoint), each cut into pieces of at most 90° and at least two, so every loop has
//   three distinct points even when it is one circle, and nodes lie on the circle.
//   A SPLINE is evaluated as the B-spline (NURBS) its control points, weights and knots
//   define, 16 points per knot span, and cut into three centripetal Catmull–Rom
//   pieces through those points; a spline with fit points only runs through them.
// - Endpoints closer than the join tolerance (1e-6 of the drawing's bounding-box
//   diagonal, or the side file's "tolerance") are one point: CAD endpoints are rarely
//   bit-equal. A piece drawn twice (a shared boundary drawn on both layers) is one
//   segment. The outlines of a region, hole or stage layer must close: a point where
//   one entity ends and no other continues is an UnclosedLoopError naming the entity
//   (type, handle, layer, line) and the point.
// - The model is then read by read_json_string: the side file's text with the loops,
//   constraints and stage outlines of the drawing spliced in on the lines of the
//   brace they follow, so every key of the JSON input has the same meaning here and
//   the side file's errors keep their own line numbers.

#include <afd/core/errors.h>
#include <afd/io/read_dxf.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

namespace afd
{
  namespace
  {
    using json = nlohmann::json;

    constexpr double pi = 3.14159265358979323846;

    std::string upper(std::string s)
    {
      std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
      return s;
    }

    std::string trim(const std::string &s)
    {
      std::size_t b = 0, e = s.size();
      while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
        ++b;
      while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
        --e;
      return s.substr(b, e - b);
    }

    /// Whether `s` is well-formed UTF-8 (no overlong forms, surrogates or values above U+10FFFF).
    bool is_utf8(const std::string &s)
    {
      for (std::size_t i = 0; i < s.size();)
        {
          const auto c = static_cast<unsigned char>(s[i]);
          if (c < 0x80)
            {
              ++i;
              continue;
            }
          const int n = c >= 0xC2 && c <= 0xDF   ? 1
                        : c >= 0xE0 && c <= 0xEF ? 2
                        : c >= 0xF0 && c <= 0xF4 ? 3
                                                 : -1;
          if (n < 0 || i + static_cast<std::size_t>(n) >= s.size())
            return false;
          std::uint32_t cp = c & (n == 1 ? 0x1F : n == 2 ? 0x0F : 0x07);
          for (int k = 1; k <= n; ++k)
            {
              const auto d = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
              if ((d & 0xC0) != 0x80)
                return false;
              cp = (cp << 6) | (d & 0x3F);
            }
          if ((n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) || cp > 0x10FFFF ||
              (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
          i += static_cast<std::size_t>(n) + 1;
        }
      return true;
    }

    /// `s` as UTF-8: as it is when it is UTF-8 already (DXF from AutoCAD 2007 on), else read
    /// as Windows-1252 (older drawings write layer names in the drawing's code page; the
    /// Western one is the usual, and every byte is some character in it).
    std::string to_utf8(const std::string &s)
    {
      if (is_utf8(s))
        return s;
      static const std::uint16_t cp1252[32] = {
          0x20AC, 0x0081, 0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021, 0x02C6, 0x2030, 0x0160,
          0x2039, 0x0152, 0x008D, 0x017D, 0x008F, 0x0090, 0x2018, 0x2019, 0x201C, 0x201D, 0x2022,
          0x2013, 0x2014, 0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, 0x009D, 0x017E, 0x0178};
      std::string out;
      for (const char ch : s)
        {
          const auto    c  = static_cast<unsigned char>(ch);
          std::uint32_t cp = c < 0x80 ? c : c < 0xA0 ? cp1252[c - 0x80] : c;
          if (cp < 0x80)
            out += static_cast<char>(cp);
          else if (cp < 0x800)
            {
              out += static_cast<char>(0xC0 | (cp >> 6));
              out += static_cast<char>(0x80 | (cp & 0x3F));
            }
          else
            {
              out += static_cast<char>(0xE0 | (cp >> 12));
              out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
              out += static_cast<char>(0x80 | (cp & 0x3F));
            }
        }
      return out;
    }

    // --- group-code/value pairs ------------------------------------------------------

    struct Pair
    {
      int         code = 0;
      std::string value;
      int         line = 0; ///< line of the group code (1-based)
    };

    Location at_line(const std::string &file, int line)
    {
      Location loc;
      loc.file = file;
      loc.line = line;
      return loc;
    }

    /// The pairs of the whole file: a group code line (an integer) and a value line.
    std::vector<Pair> read_pairs(const std::string &text, const std::string &source)
    {
      if (text.rfind("AutoCAD Binary DXF", 0) == 0)
        throw ParseError("binary DXF is not read: save the drawing as ASCII DXF", at_line(source, 1));
      std::vector<Pair> pairs;
      std::size_t       i         = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0; // UTF-8 byte order mark
      int               line      = 0;
      auto              next_line = [&](std::string &out) {
        if (i >= text.size())
          return false;
        std::size_t e = text.find('\n', i);
        if (e == std::string::npos)
          e = text.size();
        out = text.substr(i, e - i);
        if (!out.empty() && out.back() == '\r')
          out.pop_back();
        i = e + 1;
        ++line;
        return true;
      };
      std::string code_text, value;
      while (next_line(code_text))
        {
          const std::string c = trim(code_text);
          if (c.empty() && i >= text.size())
            break; // a final newline
          char *end       = nullptr;
          errno           = 0;
          const long code = std::strtol(c.c_str(), &end, 10);
          if (c.empty() || *end != '\0' || errno != 0 || code < -5 || code > 1071)
            throw ParseError(
                "expected a DXF group code (an integer from -5 to 1071), got '" + c.substr(0, 40) + "'" +
                    (pairs.empty() ? "" : " after group code " + std::to_string(pairs.back().code)),
                at_line(source, line));
          const int code_line = line;
          if (!next_line(value))
            throw ParseError("the file ends after group code " + std::to_string(code) +
                                 " without its value (truncated?)",
                             at_line(source, code_line));
          // Strings in UTF-8 (they go into messages and into the JSON the side file becomes).
          pairs.push_back(
              {static_cast<int>(code), to_utf8(code == 1 || code == 3 ? value : trim(value)), code_line});
        }
      return pairs;
    }

    // --- entities --------------------------------------------------------------------

    enum class PieceKind : std::uint8_t
    {
      line,
      arc,   ///< via: the arc's midpoint
      spline ///< via: the points between a and b the spline runs through
    };

    /// One piece of an entity: from a to b, straight or curved.
    struct Piece
    {
      Point              a, b;
      PieceKind          kind = PieceKind::line;
      std::vector<Point> via;
      int                entity = -1;
    };

    struct Entity
    {
      std::string type, handle, layer;
      int         line = 0;
    };

    /// "LWPOLYLINE (handle 2F) on layer 'CLAY'", for messages.
    std::string describe(const Entity &e)
    {
      return e.type + (e.handle.empty() ? std::string(" (no handle)") : " (handle " + e.handle + ")") +
             " on layer '" + e.layer + "'";
    }

    /// What the reader collected from the ENTITIES section.
    struct Drawing
    {
      std::vector<Entity> entities;
      std::vector<Piece>  pieces;
      std::vector<Repair> repairs;
    };

    /// Reads the entities of the ENTITIES section into pieces.
    class EntityReader
    {
    public:
      EntityReader(const std::vector<Pair> &pairs, const std::string &source)
          : pairs_(pairs)
          , source_(source)
      {
      }

      Drawing read()
      {
        const std::size_t          begin = find_entities();
        std::size_t                i     = begin;
        std::map<std::string, int> skipped;
        while (true)
          {
            if (i >= pairs_.size())
              throw ParseError("the file ends inside the ENTITIES section (truncated? no ENDSEC)",
                               at_line(source_, pairs_.empty() ? 1 : pairs_.back().line));
            if (pairs_[i].code != 0)
              throw ParseError("expected an entity (group code 0), got group code " +
                                   std::to_string(pairs_[i].code),
                               at_line(source_, pairs_[i].line));
            const std::string type = upper(pairs_[i].value);
            if (type == "ENDSEC")
              break;
            if (type == "EOF" || type == "SECTION")
              throw ParseError("the ENTITIES section does not end with ENDSEC before " + type +
                                   " (truncated?)",
                               at_line(source_, pairs_[i].line));
            const std::size_t end = entity_end(i + 1);
            if (end >= pairs_.size())
              throw ParseError("the file ends inside the ENTITIES section, in this " + type +
                                   " (truncated? no ENDSEC)",
                               at_line(source_, pairs_[i].line));
            Entity e;
            e.type     = type;
            e.line     = pairs_[i].line;
            e.layer    = "0";
            bool paper = false;
            for (std::size_t k = i + 1; k < end; ++k)
              if (pairs_[k].code == 5)
                e.handle = pairs_[k].value;
              else if (pairs_[k].code == 8)
                e.layer = pairs_[k].value;
              else if (pairs_[k].code == 67)
                paper = integer(pairs_[k], e) == 1;
            std::size_t next = end;
            if (type == "POLYLINE")
              next = polyline_end(end, e);
            if (paper)
              ++skipped["paper-space entities"];
            else if (is_annotation(type))
              ++skipped[type];
            else
              {
                current_ = static_cast<int>(drawing_.entities.size());
                drawing_.entities.push_back(e);
                if (type == "LINE")
                  read_line(i + 1, end, e);
                else if (type == "ARC" || type == "CIRCLE")
                  read_arc(i + 1, end, e);
                else if (type == "LWPOLYLINE")
                  read_lwpolyline(i + 1, end, e);
                else if (type == "POLYLINE")
                  read_polyline(i + 1, end, next, e);
                else if (type == "SPLINE")
                  read_spline(i + 1, end, e);
                else
                  unsupported_.push_back(current_);
              }
            i = next;
          }
        for (const auto &[what, n] : skipped)
          drawing_.repairs.push_back({"DXF: skipped " + std::to_string(n) + " " + what +
                                      " (annotations and paper space are not geometry)"});
        return std::move(drawing_);
      }

      /// Entities of a type this reader does not read (an error unless their layer is
      /// ignored).
      const std::vector<int> &unsupported() const { return unsupported_; }

    private:
      static bool is_annotation(const std::string &type)
      {
        static const std::set<std::string> types = {
            "TEXT",    "MTEXT",       "DIMENSION",  "HATCH",         "POINT",     "LEADER",
            "MLEADER", "MULTILEADER", "ATTDEF",     "VIEWPORT",      "IMAGE",     "WIPEOUT",
            "SOLID",   "TOLERANCE",   "ACAD_TABLE", "ARC_DIMENSION", "OLE2FRAME", "ATTRIB"};
        return types.count(type) > 0;
      }

      /// Index of the first pair after "0 SECTION / 2 ENTITIES".
      std::size_t find_entities() const
      {
        for (std::size_t i = 0; i + 1 < pairs_.size(); ++i)
          if (pairs_[i].code == 0 && upper(pairs_[i].value) == "SECTION" && pairs_[i + 1].code == 2 &&
              upper(pairs_[i + 1].value) == "ENTITIES")
            return i + 2;
        throw ParseError("no ENTITIES section: this is not a DXF drawing, or it is empty",
                         at_line(source_, pairs_.empty() ? 1 : pairs_.front().line));
      }

      std::size_t entity_end(std::size_t i) const
      {
        while (i < pairs_.size() && pairs_[i].code != 0)
          ++i;
        return i;
      }

      /// After a POLYLINE header ending at `i`: the index after its SEQEND.
      std::size_t polyline_end(std::size_t i, const Entity &e) const
      {
        while (i < pairs_.size())
          {
            const std::string t = upper(pairs_[i].value);
            if (pairs_[i].code == 0 && t == "SEQEND")
              return entity_end(i + 1);
            if (pairs_[i].code == 0 && t != "VERTEX")
              break;
            i = entity_end(i + 1);
          }
        throw ParseError(describe(e) + ": its VERTEX list does not end with SEQEND (truncated?)",
                         at_line(source_, e.line));
      }

      /// An error in the value of pair p: at the value's line.
      [[noreturn]] void fail(const Pair &p, const Entity &e, const std::string &message) const
      {
        throw ParseError(describe(e) + ": " + message, at_line(source_, p.line + 1));
      }

      double number(const Pair &p, const Entity &e) const
      {
        char *end      = nullptr;
        errno          = 0;
        const double v = std::strtod(p.value.c_str(), &end);
        if (p.value.empty() || *end != '\0')
          fail(p, e,
               "group code " + std::to_string(p.code) + ": expected a number, got '" + p.value.substr(0, 40) +
                   "'");
        if (!std::isfinite(v))
          throw NonFiniteError(describe(e) + ": group code " + std::to_string(p.code) + ": '" +
                                   p.value.substr(0, 40) + "' is not a finite number",
                               at_line(source_, p.line + 1));
        return v;
      }

      long integer(const Pair &p, const Entity &e) const
      {
        char *end    = nullptr;
        errno        = 0;
        const long v = std::strtol(p.value.c_str(), &end, 10);
        if (p.value.empty() || *end != '\0' || errno != 0)
          fail(p, e,
               "group code " + std::to_string(p.code) + ": expected an integer, got '" +
                   p.value.substr(0, 40) + "'");
        return v;
      }

      /// The extrusion direction (210/220/230) must be ±z; true when −z (x mirrored).
      bool mirrored(std::size_t b, std::size_t end, const Entity &e) const
      {
        double n[3] = {0.0, 0.0, 1.0};
        int    line = e.line;
        for (std::size_t k = b; k < end; ++k)
          if (pairs_[k].code == 210 || pairs_[k].code == 220 || pairs_[k].code == 230)
            {
              n[(pairs_[k].code - 210) / 10] = number(pairs_[k], e);
              line                           = pairs_[k].line;
            }
        const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(len > 0.0) || std::abs(n[0]) > 1e-9 * len || std::abs(n[1]) > 1e-9 * len)
          throw ParseError(describe(e) + ": its extrusion direction is not ±z: it is not drawn in the XY "
                                         "plane (draw the section in the XY plane)",
                           at_line(source_, line));
        return n[2] < 0.0;
      }

      /// The value of code `code` (the first one), or `fallback` when absent.
      double value(std::size_t b, std::size_t end, int code, const Entity &e, double fallback,
                   bool required = true) const
      {
        for (std::size_t k = b; k < end; ++k)
          if (pairs_[k].code == code)
            return number(pairs_[k], e);
        if (required)
          throw ParseError(describe(e) + ": group code " + std::to_string(code) + " is missing",
                           at_line(source_, e.line));
        return fallback;
      }

      void add_line(Point a, Point b) { drawing_.pieces.push_back({a, b, PieceKind::line, {}, current_}); }

      /// The arc about c of radius r from angle t0 by `sweep` (radians, signed), in
      /// pieces of at most 90° (at least two); `a`/`b` replace the computed ends when
      /// given (polyline vertices are exact).
      void add_arc(Point c, double r, double t0, double sweep, const Point *a = nullptr,
                   const Point *b = nullptr)
      {
        const int n    = std::max(2, static_cast<int>(std::ceil(std::abs(sweep) / (0.5 * pi) - 1e-9)));
        auto      at   = [&](double t) { return Point{c.x + r * std::cos(t), c.y + r * std::sin(t)}; };
        Point     prev = a != nullptr ? *a : at(t0);
        for (int k = 0; k < n; ++k)
          {
            const Point next = k + 1 == n && b != nullptr ? *b : at(t0 + sweep * (k + 1) / n);
            drawing_.pieces.push_back(
                {prev, next, PieceKind::arc, {at(t0 + sweep * (k + 0.5) / n)}, current_});
            prev = next;
          }
      }

      void read_line(std::size_t b, std::size_t end, const Entity &e)
      {
        const Point p{value(b, end, 10, e, 0), value(b, end, 20, e, 0)};
        const Point q{value(b, end, 11, e, 0), value(b, end, 21, e, 0)};
        add_line(p, q);
      }

      void read_arc(std::size_t b, std::size_t end, const Entity &e)
      {
        const bool   mirror = mirrored(b, end, e);
        Point        c{value(b, end, 10, e, 0), value(b, end, 20, e, 0)};
        const double r = value(b, end, 40, e, 0);
        if (!(r > 0.0))
          throw ParseError(describe(e) + ": the radius must be positive", at_line(source_, e.line));
        double t0 = 0.0, sweep = 2.0 * pi;
        if (e.type == "ARC")
          {
            t0              = value(b, end, 50, e, 0) * pi / 180.0;
            const double t1 = value(b, end, 51, e, 0) * pi / 180.0;
            sweep           = std::fmod(t1 - t0, 2.0 * pi);
            if (sweep <= 0.0)
              sweep += 2.0 * pi;
            if (!(sweep > 1e-12))
              throw ParseError(describe(e) + ": the arc has no length (start and end angles are equal)",
                               at_line(source_, e.line));
          }
        if (mirror)
          {
            // OCS with −z: x mirrored, so angles run the other way.
            c.x   = -c.x;
            t0    = pi - t0;
            sweep = -sweep;
          }
        add_arc(c, r, t0, sweep);
      }

      /// The pieces of a polyline through `v` with bulges `bulge` (closed: back to v[0]).
      void add_polyline(std::vector<Point> v, std::vector<double> bulge, bool closed, bool mirror,
                        const Entity &e)
      {
        if (v.size() < 2)
          throw ParseError(describe(e) + ": a polyline needs at least 2 vertices, it has " +
                               std::to_string(v.size()),
                           at_line(source_, e.line));
        if (mirror)
          for (std::size_t k = 0; k < v.size(); ++k)
            {
              v[k].x   = -v[k].x;
              bulge[k] = -bulge[k];
            }
        const std::size_t n = closed ? v.size() : v.size() - 1;
        for (std::size_t k = 0; k < n; ++k)
          {
            const Point  p = v[k], q = v[(k + 1) % v.size()];
            const double bk = bulge[k];
            const double d  = distance(p, q);
            // A bulge is tan(θ/4) of the included angle θ (positive: counter-clockwise);
            // a sagitta below rounding is a straight segment.
            if (bk == 0.0 || d == 0.0 || std::abs(bk) * d < 1e-12 * (norm(p) + norm(q) + d))
              {
                add_line(p, q);
                continue;
              }
            if (!(std::abs(bk) <= 1e6))
              throw ParseError(describe(e) + ": the bulge of vertex " + std::to_string(k) +
                                   " is beyond 10^6 (a full circle about a point)",
                               at_line(source_, e.line));
            const double theta = 4.0 * std::atan(bk);
            const Point  m     = 0.5 * (p + q);
            const Point  left{-(q.y - p.y) / d, (q.x - p.x) / d};
            // The centre is left of the chord by d (1 − b²) / (4 b) (signed).
            const Point  c = m + (d * (1.0 - bk * bk) / (4.0 * bk)) * left;
            const double r = distance(p, c);
            add_arc(c, r, std::atan2(p.y - c.y, p.x - c.x), theta, &p, &q);
          }
      }

      void read_lwpolyline(std::size_t b, std::size_t end, const Entity &e)
      {
        const bool          mirror = mirrored(b, end, e);
        std::vector<Point>  v;
        std::vector<double> bulge;
        bool                closed = false, have_y = true;
        long                count = -1;
        for (std::size_t k = b; k < end; ++k)
          {
            const Pair &p = pairs_[k];
            if (p.code == 70)
              closed = (integer(p, e) & 1) != 0;
            else if (p.code == 90)
              count = integer(p, e);
            else if (p.code == 10)
              {
                if (!have_y)
                  fail(p, e, "vertex " + std::to_string(v.size() - 1) + " has no y (group code 20)");
                v.push_back({number(p, e), 0.0});
                bulge.push_back(0.0);
                have_y = false;
              }
            else if (p.code == 20 || p.code == 42)
              {
                if (v.empty())
                  fail(p, e, "group code " + std::to_string(p.code) + " before the first vertex (10)");
                if (p.code == 20)
                  {
                    v.back().y = number(p, e);
                    have_y     = true;
                  }
                else
                  bulge.back() = number(p, e);
              }
          }
        if (!have_y)
          throw ParseError(describe(e) + ": the last vertex has no y (group code 20)",
                           at_line(source_, e.line));
        if (count >= 0 && static_cast<std::size_t>(count) != v.size())
          throw ParseError(describe(e) + ": group code 90 says " + std::to_string(count) + " vertices, " +
                               std::to_string(v.size()) + " are given",
                           at_line(source_, e.line));
        add_polyline(v, bulge, closed, mirror, e);
      }

      void read_polyline(std::size_t b, std::size_t end, std::size_t after, const Entity &e)
      {
        const bool mirror = mirrored(b, end, e);
        long       flags  = 0;
        for (std::size_t k = b; k < end; ++k)
          if (pairs_[k].code == 70)
            flags = integer(pairs_[k], e);
        if ((flags & (16 | 64)) != 0)
          throw ParseError(describe(e) + ": a polygon or polyface mesh is not a section outline",
                           at_line(source_, e.line));
        std::vector<Point>  v;
        std::vector<double> bulge;
        for (std::size_t k = end; k < after && upper(pairs_[k].value) == "VERTEX" && pairs_[k].code == 0;)
          {
            const std::size_t ve        = entity_end(k + 1);
            Entity            ve_entity = e;
            ve_entity.line              = pairs_[k].line;
            long vflags                 = 0;
            for (std::size_t j = k + 1; j < ve; ++j)
              if (pairs_[j].code == 70)
                vflags = integer(pairs_[j], ve_entity);
            // Spline-frame control points (16) are not on the curve; the fitted vertices are.
            if ((vflags & 16) == 0)
              {
                v.push_back({value(k + 1, ve, 10, ve_entity, 0), value(k + 1, ve, 20, ve_entity, 0)});
                bulge.push_back(value(k + 1, ve, 42, ve_entity, 0.0, false));
              }
            k = ve;
          }
        add_polyline(v, bulge, (flags & 1) != 0, mirror, e);
      }

      void read_spline(std::size_t b, std::size_t end, const Entity &e)
      {
        long                degree = 3, flags = 0;
        std::vector<double> knots, weights;
        std::vector<Point>  ctrl, fit;
        bool                ctrl_y = true, fit_y = true;
        for (std::size_t k = b; k < end; ++k)
          {
            const Pair &p = pairs_[k];
            switch (p.code)
              {
              case 70:
                flags = integer(p, e);
                break;
              case 71:
                degree = integer(p, e);
                break;
              case 40:
                knots.push_back(number(p, e));
                break;
              case 41:
                weights.push_back(number(p, e));
                break;
              case 10:
              case 11:
                {
                  bool &y = p.code == 10 ? ctrl_y : fit_y;
                  if (!y)
                    fail(p, e, "a point has no y (group code " + std::to_string(p.code + 10) + ")");
                  (p.code == 10 ? ctrl : fit).push_back({number(p, e), 0.0});
                  y = false;
                  break;
                }
              case 20:
              case 21:
                {
                  std::vector<Point> &pts = p.code == 20 ? ctrl : fit;
                  if (pts.empty() || (p.code == 20 ? ctrl_y : fit_y))
                    fail(p, e, "group code " + std::to_string(p.code) + " without its x");
                  pts.back().y                    = number(p, e);
                  (p.code == 20 ? ctrl_y : fit_y) = true;
                  break;
                }
              default:
                break;
              }
          }
        (void)flags;
        if (!ctrl_y || !fit_y)
          throw ParseError(describe(e) + ": the last point has no y", at_line(source_, e.line));
        std::vector<Point> samples;
        if (!ctrl.empty())
          samples = bspline_samples(ctrl, knots, weights, degree, e);
        else if (fit.size() >= 2)
          {
            if (fit.size() == 2)
              samples = fit;
            else
              {
                // Through the fit points: a Catmull–Rom spline through them, sampled
                // 16 times between consecutive fit points, which stay samples.
                const std::vector<Point> inner(fit.begin() + 1, fit.end() - 1);
                Curve                    c = spline_curve(fit.front(), inner, fit.back(), e);
                std::vector<double>      s_fit;
                for (const Point &q : fit)
                  s_fit.push_back(q == fit.back() ? c.length() : c.project(q));
                for (std::size_t k = 0; k + 1 < fit.size(); ++k)
                  {
                    samples.push_back(fit[k]);
                    for (int j = 1; j < 16 && s_fit[k + 1] > s_fit[k]; ++j)
                      samples.push_back(c.point_at(s_fit[k] + (s_fit[k + 1] - s_fit[k]) * j / 16.0));
                  }
                samples.push_back(fit.back());
              }
          }
        else
          throw ParseError(describe(e) + ": a spline needs control points (10/20) or fit points (11/21)",
                           at_line(source_, e.line));
        if (degree == 1 || samples.size() == 2)
          {
            for (std::size_t k = 0; k + 1 < samples.size(); ++k)
              add_line(samples[k], samples[k + 1]);
            return;
          }
        // Three pieces (a closed spline then has three distinct points).
        const std::size_t m = samples.size() - 1;
        for (std::size_t k = 0; k < 3; ++k)
          {
            const std::size_t i0 = m * k / 3, i1 = m * (k + 1) / 3;
            if (i1 <= i0)
              continue;
            Piece piece{samples[i0], samples[i1], PieceKind::spline, {}, current_};
            piece.via.assign(samples.begin() + static_cast<std::ptrdiff_t>(i0 + 1),
                             samples.begin() + static_cast<std::ptrdiff_t>(i1));
            if (piece.via.empty())
              piece.kind = PieceKind::line;
            drawing_.pieces.push_back(piece);
          }
      }

      Curve spline_curve(Point a, const std::vector<Point> &inner, Point b, const Entity &e) const
      {
        try
          {
            return Curve::catmull_rom(a, inner, b);
          }
        catch (const InputError &err)
          {
            throw ParseError(describe(e) + ": " + err.reason(), at_line(source_, e.line));
          }
      }

      /// Points of the B-spline (rational when weights are given): 16 per knot span.
      std::vector<Point> bspline_samples(const std::vector<Point> &ctrl, const std::vector<double> &knots,
                                         std::vector<double> weights, long degree, const Entity &e) const
      {
        auto bad = [&](const std::string &m) -> std::vector<Point> {
          throw ParseError(describe(e) + ": " + m, at_line(source_, e.line));
        };
        const std::size_t n = ctrl.size();
        if (degree < 1 || degree > 25)
          return bad("the degree (group code 71) must be 1 to 25, it is " + std::to_string(degree));
        const std::size_t p = static_cast<std::size_t>(degree);
        if (n < p + 1)
          return bad("a spline of degree " + std::to_string(p) + " needs at least " + std::to_string(p + 1) +
                     " control points, it has " + std::to_string(n));
        if (knots.size() != n + p + 1)
          return bad("expected " + std::to_string(n + p + 1) + " knots (control points + degree + 1), got " +
                     std::to_string(knots.size()));
        for (std::size_t k = 1; k < knots.size(); ++k)
          if (knots[k] < knots[k - 1])
            return bad("the knots (group code 40) decrease at knot " + std::to_string(k));
        if (!(knots[p] < knots[n]))
          return bad("the knot vector spans no parameter interval");
        if (weights.empty())
          weights.assign(n, 1.0);
        if (weights.size() != n)
          return bad("expected one weight (group code 41) per control point: " + std::to_string(n) +
                     ", got " + std::to_string(weights.size()));
        for (double w : weights)
          if (!(w > 0.0))
            return bad("the weights (group code 41) must be positive");
        // de Boor on homogeneous coordinates (x w, y w, w).
        std::vector<std::array<double, 3>> d(p + 1);
        auto                               eval = [&](double u, std::size_t span) {
          for (std::size_t j = 0; j <= p; ++j)
            {
              const std::size_t i = j + span - p;
              d[j] = {ctrl[i].x * weights[i], ctrl[i].y * weights[i], weights[i]};
            }
          for (std::size_t r = 1; r <= p; ++r)
            for (std::size_t j = p; j >= r; --j)
              {
                const double lo = knots[j + span - p], hi = knots[j + 1 + span - r];
                const double al = hi > lo ? (u - lo) / (hi - lo) : 0.0;
                for (int c = 0; c < 3; ++c)
                  d[j][c] = (1.0 - al) * d[j - 1][c] + al * d[j][c];
              }
          return Point{d[p][0] / d[p][2], d[p][1] / d[p][2]};
        };
        std::vector<Point> out;
        for (std::size_t span = p; span < n; ++span)
          {
            const double u0 = knots[span], u1 = knots[span + 1];
            if (!(u1 > u0))
              continue;
            const int per = 16;
            for (int k = out.empty() ? 0 : 1; k <= per; ++k)
              out.push_back(eval(u0 + (u1 - u0) * k / per, span));
          }
        for (const Point &q : out)
          if (!is_finite(q))
            return bad("the spline evaluates to non-finite points (degenerate weights or knots)");
        return out;
      }

      const std::vector<Pair> &pairs_;
      const std::string       &source_;
      Drawing                  drawing_;
      std::vector<int>         unsupported_;
      int                      current_ = -1;
    };

    // --- the side file ---------------------------------------------------------------

    enum class LayerKind : std::uint8_t
    {
      region,
      hole,
      boundary,
      constraint,
      stage,
      ignore
    };

    struct LayerSpec
    {
      std::string name; ///< as the side file spells it
      LayerKind   kind   = LayerKind::ignore;
      int         region = 0;
      int         marker = 0;
      int         line   = -1;
      bool        used   = false; ///< has an entity in the drawing
    };

    /// A member of a JSON object in the text: key and value spans.
    struct Member
    {
      std::string key;
      std::size_t key_begin = 0, value_begin = 0, value_end = 0;
    };

    std::size_t skip_ws(const std::string &t, std::size_t i)
    {
      while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r'))
        ++i;
      return i;
    }

    std::size_t string_end(const std::string &t, std::size_t i)
    {
      ++i;
      while (i < t.size() && t[i] != '"')
        i += t[i] == '\\' ? 2 : 1;
      return std::min(i + 1, t.size());
    }

    /// The end of the JSON value starting at i. @pre the text is valid JSON.
    std::size_t value_end(const std::string &t, std::size_t i)
    {
      if (i >= t.size())
        return i;
      if (t[i] == '"')
        return string_end(t, i);
      if (t[i] == '{' || t[i] == '[')
        {
          // Iterative: the input may nest deeply.
          int depth = 0;
          while (i < t.size())
            {
              const char c = t[i];
              if (c == '"')
                {
                  i = string_end(t, i);
                  continue;
                }
              if (c == '{' || c == '[')
                ++depth;
              else if (c == '}' || c == ']')
                {
                  if (--depth == 0)
                    return i + 1;
                }
              ++i;
            }
          return i;
        }
      while (i < t.size() && std::string(" \t\r\n,]}").find(t[i]) == std::string::npos)
        ++i;
      return i;
    }

    /// The members of the object whose '{' is at `open`. @pre valid JSON.
    std::vector<Member> members(const std::string &t, std::size_t open)
    {
      std::vector<Member> out;
      std::size_t         i = skip_ws(t, open + 1);
      while (i < t.size() && t[i] == '"')
        {
          Member m;
          m.key_begin         = i;
          const std::size_t e = string_end(t, i);
          m.key               = json::parse(t.substr(i, e - i)).get<std::string>();
          i                   = skip_ws(t, e);
          i                   = skip_ws(t, i + 1); // ':'
          m.value_begin       = i;
          m.value_end         = value_end(t, i);
          out.push_back(m);
          i = skip_ws(t, m.value_end);
          if (i < t.size() && t[i] == ',')
            i = skip_ws(t, i + 1);
        }
      return out;
    }

    /// The starts of the elements of the array whose '[' is at `open`. @pre valid JSON.
    std::vector<std::size_t> elements(const std::string &t, std::size_t open)
    {
      std::vector<std::size_t> out;
      std::size_t              i = skip_ws(t, open + 1);
      while (i < t.size() && t[i] != ']')
        {
          out.push_back(i);
          i = skip_ws(t, value_end(t, i));
          if (i < t.size() && t[i] == ',')
            i = skip_ws(t, i + 1);
        }
      return out;
    }

    int line_of(const std::string &t, std::size_t byte)
    {
      byte = std::min(byte, t.size());
      return 1 + static_cast<int>(std::count(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
    }

    /// Edits of the side file's text that keep its line numbers: members blanked to
    /// spaces (newlines kept) and one-line insertions.
    class TextEdits
    {
    public:
      /// Blanks member k of `ms` and the comma that joins it to a neighbour.
      void remove(const std::vector<Member> &ms, std::size_t k)
      {
        if (k + 1 < ms.size())
          blank_.push_back({ms[k].key_begin, ms[k + 1].key_begin});
        else if (k > 0)
          blank_.push_back({ms[k - 1].value_end, ms[k].value_end});
        else
          blank_.push_back({ms[k].key_begin, ms[k].value_end});
      }
      void insert(std::size_t at, std::string text) { insert_.emplace_back(at, std::move(text)); }

      std::string apply(std::string t) const
      {
        for (const auto &[b, e] : blank_)
          for (std::size_t i = b; i < e && i < t.size(); ++i)
            if (t[i] != '\n')
              t[i] = ' ';
        auto ins = insert_;
        std::sort(ins.begin(), ins.end(), [](const auto &x, const auto &y) { return x.first > y.first; });
        for (const auto &[at, text] : ins)
          t.insert(at, text);
        return t;
      }

    private:
      std::vector<std::pair<std::size_t, std::size_t>> blank_;
      std::vector<std::pair<std::size_t, std::string>> insert_;
    };

    // --- joining the pieces ----------------------------------------------------------

    /// A segment of the model: a piece with its ends snapped to shared points, stored
    /// once however many entities draw it.
    struct Edge
    {
      int                va = -1, vb = -1;
      PieceKind          kind = PieceKind::line;
      std::vector<Point> via;                ///< from va to vb
      int                entity        = -1; ///< the first entity that draws it
      int                marker        = 0;
      int                marker_entity = -1; ///< the entity that gave the marker
      bool               in_loop       = false;
      bool               on_constraint = false;
    };

    class Joiner
    {
    public:
      Joiner(Drawing &drawing, std::map<std::string, LayerSpec> &layers, const std::string &source,
             double tolerance)
          : d_(drawing)
          , layers_(layers)
          , source_(source)
          , tolerance_(tolerance)
      {
      }

      LayerSpec &layer_of(const Entity &e) { return layers_.at(upper(e.layer)); }

      [[noreturn]] void fail_entity(int entity, const std::string &message, std::optional<Point> where = {},
                                    bool unclosed = false) const
      {
        const Entity &e   = d_.entities[static_cast<std::size_t>(entity)];
        Location      loc = at_line(source_, e.line);
        loc.where         = where;
        if (unclosed)
          throw UnclosedLoopError(describe(e) + ": " + message, loc);
        throw ParseError(describe(e) + ": " + message, loc);
      }

      /// Snaps the pieces of every layer but boundary layers and makes the edges.
      void join()
      {
        BoundingBox box;
        for (const Piece &p : d_.pieces)
          {
            box.add(p.a);
            box.add(p.b);
            for (const Point &q : p.via)
              box.add(q);
          }
        if (!(box.diagonal() > 0.0) || !std::isfinite(box.diagonal()))
          throw ParseError("the drawing has no extent (all its points coincide) or is too large",
                           at_line(source_, -1));
        if (!(tolerance_ > 0.0))
          tolerance_ = 1e-6 * box.diagonal();
        box_                 = box;
        std::size_t n_merged = 0;
        piece_edge_.assign(d_.pieces.size(), -1);
        for (std::size_t k = 0; k < d_.pieces.size(); ++k)
          {
            const Piece     &p  = d_.pieces[k];
            const LayerSpec &ls = layer_of(d_.entities[static_cast<std::size_t>(p.entity)]);
            if (ls.kind == LayerKind::boundary || ls.kind == LayerKind::ignore)
              continue;
            bool      moved_a = false, moved_b = false;
            const int va = snap(p.a, moved_a), vb = snap(p.b, moved_b);
            n_merged += static_cast<std::size_t>(moved_a) + static_cast<std::size_t>(moved_b);
            if (va == vb)
              {
                d_.repairs.push_back({"DXF: dropped a piece of " +
                                      describe(d_.entities[static_cast<std::size_t>(p.entity)]) +
                                      " shorter than the join tolerance at " + format_point(p.a)});
                continue;
              }
            piece_edge_[k] = edge_for(va, vb, p);
          }
        if (n_merged > 0)
          {
            std::ostringstream tol;
            tol.precision(3);
            tol << tolerance_;
            d_.repairs.push_back({"DXF: " + std::to_string(n_merged) +
                                  " entity ends merged with points closer than the join tolerance " +
                                  tol.str()});
          }
      }

      /// The closed loops of a region, hole or stage layer, each a sequence of
      /// (edge, forward) steps.
      std::vector<std::vector<std::pair<int, bool>>> loops_of(const std::string &key)
      {
        const LayerSpec                &ls = layers_.at(key);
        std::vector<int>                edges;
        std::map<int, std::vector<int>> at; // point → its edges on this layer
        std::map<int, int>              edge_piece;
        std::set<int>                   seen;
        for (std::size_t k = 0; k < d_.pieces.size(); ++k)
          {
            const int e = piece_edge_[k];
            if (e < 0 || upper(d_.entities[static_cast<std::size_t>(d_.pieces[k].entity)].layer) != key)
              continue;
            if (!seen.insert(e).second)
              fail_entity(d_.pieces[k].entity,
                          "this piece is drawn twice on the layer (also by " +
                              describe(d_.entities[static_cast<std::size_t>(
                                  d_.pieces[static_cast<std::size_t>(edge_piece.at(e))].entity)]) +
                              ")",
                          d_.pieces[k].a);
            edge_piece[e] = static_cast<int>(k);
            edges.push_back(e);
            at[edges_[e].va].push_back(e);
            at[edges_[e].vb].push_back(e);
          }
        for (const auto &[v, list] : at)
          {
            if (list.size() == 2)
              continue;
            const Piece &p = d_.pieces[static_cast<std::size_t>(edge_piece.at(list.front()))];
            if (list.size() == 1)
              {
                // The nearest other open end on the layer: the other side of the gap.
                double best = std::numeric_limits<double>::infinity();
                int    near = -1;
                for (const auto &[w, l2] : at)
                  if (w != v && l2.size() == 1 && distance(points_[v], points_[w]) < best)
                    {
                      best = distance(points_[v], points_[w]);
                      near = w;
                    }
                std::ostringstream gap;
                gap.precision(6);
                if (near >= 0)
                  gap << "; the nearest other open end on the layer is " << format_point(points_[near])
                      << ", " << best << " away";
                gap << " (the join tolerance is " << tolerance_ << ")";
                fail_entity(p.entity,
                            "the outline is open: no other entity of layer '" + ls.name +
                                "' continues from its end at " + format_point(points_[v]) + gap.str(),
                            points_[v], true);
              }
            std::string others;
            for (int e : list)
              others += (others.empty() ? "" : ", ") +
                        describe(d_.entities[static_cast<std::size_t>(
                            d_.pieces[static_cast<std::size_t>(edge_piece.at(e))].entity)]);
            fail_entity(p.entity,
                        std::to_string(list.size()) + " pieces of layer '" + ls.name + "' meet at " +
                            format_point(points_[v]) + " (" + others +
                            "): the outlines of a region, hole or stage layer must be closed loops that do "
                            "not branch or touch (put a dividing line on a constraint layer)",
                        points_[v]);
          }
        std::vector<std::vector<std::pair<int, bool>>> out;
        std::set<int>                                  done;
        for (int e0 : edges)
          {
            if (done.count(e0))
              continue;
            std::vector<std::pair<int, bool>> loop;
            int                               e = e0, from = edges_[e0].va;
            while (!done.count(e))
              {
                done.insert(e);
                const bool fwd = edges_[e].va == from;
                loop.emplace_back(e, fwd);
                const int   to   = fwd ? edges_[e].vb : edges_[e].va;
                const auto &l    = at.at(to);
                const int   next = l[0] == e ? l[1] : l[0];
                from             = to;
                e                = next;
              }
            if (loop.size() < 3 && std::all_of(loop.begin(), loop.end(), [&](const auto &s) {
                  return edges_[s.first].kind == PieceKind::line;
                }))
              fail_entity(edges_[loop.front().first].entity,
                          "this outline of layer '" + ls.name + "' has only 2 points (a piece drawn twice?)",
                          points_[edges_[loop.front().first].va]);
            out.push_back(std::move(loop));
          }
        return out;
      }

      /// Marks the edges that lie along the entities of boundary layers.
      void mark()
      {
        std::map<int, std::vector<std::size_t>> by_entity;
        for (std::size_t k = 0; k < d_.pieces.size(); ++k)
          if (layer_of(d_.entities[static_cast<std::size_t>(d_.pieces[k].entity)]).kind ==
              LayerKind::boundary)
            by_entity[d_.pieces[k].entity].push_back(k);
        const double tol = 2.0 * tolerance_;
        for (const auto &item : by_entity)
          {
            const int                       entity = item.first;
            const std::vector<std::size_t> &pieces = item.second;
            const int          marker = layer_of(d_.entities[static_cast<std::size_t>(entity)]).marker;
            std::vector<Curve> curves;
            for (std::size_t k : pieces)
              curves.push_back(piece_curve(d_.pieces[k].a, d_.pieces[k].b, d_.pieces[k], entity));
            auto dist = [&](Point q) {
              double best = std::numeric_limits<double>::infinity();
              for (std::size_t i = 0; i < pieces.size(); ++i)
                best = std::min(best, distance_to(d_.pieces[pieces[i]].a, d_.pieces[pieces[i]].b,
                                                  d_.pieces[pieces[i]].kind, curves[i], q));
              return best;
            };
            std::vector<int> marked;
            for (std::size_t e = 0; e < edges_.size(); ++e)
              {
                Edge &ed = edges_[e];
                bool  on = true;
                for (int s = 0; s <= 4 && on; ++s)
                  on = dist(edge_point(ed, edge_curves_[e], s / 4.0)) <= tol;
                if (!on)
                  continue;
                if (ed.marker != 0 && ed.marker != marker)
                  fail_entity(entity,
                              "it gives marker " + std::to_string(marker) + " to a segment that " +
                                  describe(d_.entities[static_cast<std::size_t>(ed.marker_entity)]) +
                                  " gives marker " + std::to_string(ed.marker),
                              points_[ed.va]);
                ed.marker        = marker;
                ed.marker_entity = entity;
                marked.push_back(static_cast<int>(e));
              }
            // Every point of the entity must lie on a segment it marks (nothing half-marked).
            for (std::size_t i = 0; i < pieces.size(); ++i)
              for (int s = 0; s <= 4; ++s)
                {
                  const Piece &p    = d_.pieces[pieces[i]];
                  const Point  q    = piece_point(p, curves[i], s / 4.0);
                  double       best = std::numeric_limits<double>::infinity();
                  for (int e : marked)
                    best = std::min(best, distance_to(points_[edges_[e].va], points_[edges_[e].vb],
                                                      edges_[e].kind, edge_curves_[e], q));
                  if (!(best <= tol))
                    fail_entity(entity,
                                marked.empty()
                                    ? "it lies along no segment of an outline or constraint (a boundary "
                                      "layer's entities mark the segments they run along)"
                                    : "it runs beyond the segments it marks, at " + format_point(q) +
                                          " (split the outline there, or the marker line)",
                                q);
                }
          }
      }

      const std::vector<Point> &points() const { return points_; }
      std::vector<Edge>        &edges() { return edges_; }
      const std::vector<int>   &piece_edge() const { return piece_edge_; }
      int first_line(int point) const { return point_line_[static_cast<std::size_t>(point)]; }

      /// The curve of edge e, as the JSON input spells it, run forward or backward.
      json curve_json(int e, bool forward) const
      {
        const Edge &ed = edges_[static_cast<std::size_t>(e)];
        if (ed.kind == PieceKind::line)
          return nullptr;
        std::vector<Point> via = ed.via;
        if (!forward)
          std::reverse(via.begin(), via.end());
        if (ed.kind == PieceKind::arc)
          return {{"type", "arc"}, {"through", {via[0].x, via[0].y}}};
        json through = json::array();
        for (const Point &q : via)
          through.push_back({q.x, q.y});
        return {{"type", "spline"}, {"through", through}};
      }

    private:
      /// The shared point within the tolerance of p (a grid of cells of that size).
      int snap(Point p, bool &moved)
      {
        // Cells no smaller than 1e-9 of the drawing: integer cell indices stay small.
        const double cell = std::max(tolerance_, 1e-9 * box_.diagonal());
        const auto   ix   = static_cast<long long>(std::floor((p.x - box_.lo.x) / cell));
        const auto   iy   = static_cast<long long>(std::floor((p.y - box_.lo.y) / cell));
        int          best = -1;
        double       bd   = tolerance_;
        for (long long dx = -1; dx <= 1; ++dx)
          for (long long dy = -1; dy <= 1; ++dy)
            {
              const auto it = grid_.find({ix + dx, iy + dy});
              if (it == grid_.end())
                continue;
              for (int v : it->second)
                {
                  const double dd = distance(points_[static_cast<std::size_t>(v)], p);
                  if (dd <= bd)
                    {
                      bd   = dd;
                      best = v;
                    }
                }
            }
        moved = best >= 0 && points_[static_cast<std::size_t>(best)] != p;
        if (best >= 0)
          return best;
        points_.push_back(p);
        point_line_.push_back(-1);
        grid_[{ix, iy}].push_back(static_cast<int>(points_.size() - 1));
        return static_cast<int>(points_.size() - 1);
      }

      Curve piece_curve(Point a, Point b, const Piece &p, int entity) const
      {
        try
          {
            if (p.kind == PieceKind::arc)
              return Curve::arc_through(a, p.via[0], b);
            if (p.kind == PieceKind::spline)
              return Curve::catmull_rom(a, p.via, b);
          }
        catch (const InputError &err)
          {
            fail_entity(entity, err.reason(), a);
          }
        return {};
      }

      static double segment_distance(Point a, Point b, Point q)
      {
        const Point  ab = b - a;
        const double l2 = dot(ab, ab);
        const double t  = l2 > 0.0 ? std::clamp(dot(q - a, ab) / l2, 0.0, 1.0) : 0.0;
        return distance(q, a + t * ab);
      }

      static double distance_to(Point a, Point b, PieceKind kind, const Curve &c, Point q)
      {
        return kind == PieceKind::line ? segment_distance(a, b, q) : c.distance_to(q);
      }

      static Point piece_point(const Piece &p, const Curve &c, double t)
      {
        return p.kind == PieceKind::line ? p.a + t * (p.b - p.a) : c.point_at(t * c.length());
      }

      Point edge_point(const Edge &e, const Curve &c, double t) const
      {
        const Point a = points_[static_cast<std::size_t>(e.va)], b = points_[static_cast<std::size_t>(e.vb)];
        return e.kind == PieceKind::line ? a + t * (b - a) : c.point_at(t * c.length());
      }

      /// The edge between va and vb following piece p: an existing one when it has the
      /// same path (drawn twice), else a new one.
      int edge_for(int va, int vb, const Piece &p)
      {
        const auto  key = std::make_pair(std::min(va, vb), std::max(va, vb));
        const Point a = points_[static_cast<std::size_t>(va)], b = points_[static_cast<std::size_t>(vb)];
        const Curve c    = piece_curve(a, b, p, p.entity);
        const Point mid  = p.kind == PieceKind::line ? 0.5 * (a + b) : c.point_at(0.5 * c.length());
        auto       &list = edge_index_[key];
        for (int e : list)
          {
            const Edge  &ed = edges_[static_cast<std::size_t>(e)];
            const Curve &ec = edge_curves_[static_cast<std::size_t>(e)];
            const Point  em = ed.kind == PieceKind::line ? 0.5 * (a + b) : ec.point_at(0.5 * ec.length());
            if (distance(mid, em) <= 2.0 * tolerance_)
              return e;
            fail_entity(p.entity,
                        "it joins " + format_point(a) + " and " + format_point(b) + " as " +
                            describe(d_.entities[static_cast<std::size_t>(ed.entity)]) +
                            " does, along another path: two segments between the same two points (give "
                            "one of them an extra vertex)",
                        a);
          }
        Edge ed;
        ed.va     = va;
        ed.vb     = vb;
        ed.kind   = p.kind;
        ed.via    = p.via;
        ed.entity = p.entity;
        edges_.push_back(ed);
        edge_curves_.push_back(c);
        for (int v : {va, vb})
          if (point_line_[static_cast<std::size_t>(v)] < 0)
            point_line_[static_cast<std::size_t>(v)] = d_.entities[static_cast<std::size_t>(p.entity)].line;
        list.push_back(static_cast<int>(edges_.size() - 1));
        return list.back();
      }

      Drawing                                                    &d_;
      std::map<std::string, LayerSpec>                           &layers_;
      const std::string                                          &source_;
      double                                                      tolerance_;
      BoundingBox                                                 box_;
      std::vector<Point>                                          points_;
      std::vector<int>                                            point_line_;
      std::map<std::pair<long long, long long>, std::vector<int>> grid_;
      std::vector<Edge>                                           edges_;
      std::vector<Curve>                                          edge_curves_;
      std::map<std::pair<int, int>, std::vector<int>>             edge_index_;
      std::vector<int>                                            piece_edge_;
    };

    json point_json(Point p)
    {
      return json::array({p.x, p.y});
    }

    /// Rethrows `e` with `message` and `where`, keeping its type.
    [[noreturn]] void rethrow_as(const InputError &e, const std::string &message, const Location &where)
    {
      if (dynamic_cast<const UnclosedLoopError *>(&e))
        throw UnclosedLoopError(message, where);
      if (dynamic_cast<const NonFiniteError *>(&e))
        throw NonFiniteError(message, where);
      if (dynamic_cast<const DuplicatePointError *>(&e))
        throw DuplicatePointError(message, where);
      if (dynamic_cast<const HoleOutsideError *>(&e))
        throw HoleOutsideError(message, where);
      if (const auto *x = dynamic_cast<const IntersectionError *>(&e))
        throw IntersectionError(message, where, x->other_segment(), x->crossing());
      if (dynamic_cast<const ParseError *>(&e))
        throw ParseError(message, where);
      throw;
    }

    /// Reads the side file's "layers" and "tolerance" (the keys only DXF input has).
    class SideFile
    {
    public:
      SideFile(const std::string &text, const std::string &source)
          : text_(text)
          , source_(source)
      {
        try
          {
            doc_ = json::parse(text);
          }
        catch (const json::exception &)
          {
            // read_json's own message: line, column, NaN literals.
            read_json_string(text, source);
            throw ParseError("the side file is not valid JSON", at_line(source, -1));
          }
        if (!doc_.is_object())
          throw ParseError("the side file must be a JSON object { \"layers\": {...}, ... }",
                           at_line(source, 1));
        open_ = skip_ws(text_, text_.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0);
        top_  = members(text_, open_);
        for (std::size_t k = 0; k < top_.size(); ++k)
          {
            const Member &m = top_[k];
            if (m.key == "loops" || m.key == "constraints")
              fail(m.key_begin,
                   "\"" + m.key +
                       "\" is not allowed in a DXF side file: the geometry comes from the drawing");
            if (m.key == "layers" || m.key == "tolerance")
              {
                if (!dxf_keys_.insert(m.key).second)
                  fail(m.key_begin, m.key + ": the key is given twice (the second would silently win)");
                edits_.remove(top_, k);
              }
          }
        if (!doc_.contains("layers"))
          fail(open_, "the side file needs \"layers\": { \"LAYER\": { \"kind\": ... } } (what each layer of "
                      "the drawing is)");
        read_layers();
        if (doc_.contains("tolerance"))
          {
            const json &t = doc_["tolerance"];
            if (!t.is_number() || !(t.get<double>() > 0.0) || !std::isfinite(t.get<double>()))
              fail(member("tolerance").value_begin,
                   "tolerance: expected a positive number (the distance below "
                   "which entity ends are joined, in drawing units)");
            tolerance_ = t.get<double>();
          }
      }

      std::map<std::string, LayerSpec> &layers() { return layers_; }
      double                            tolerance() const { return tolerance_; }

      /// The side file's stages that name a "layer": their index, their layer key and
      /// where their object starts; the "layer" members are blanked.
      struct StageRef
      {
        std::size_t index = 0, open = 0;
        std::string layer;
        bool        has_other = false;
      };
      std::vector<StageRef> stage_refs()
      {
        std::vector<StageRef> out;
        if (!doc_.contains("stages") || !doc_["stages"].is_array())
          return out;
        const Member                  &sm    = member("stages");
        const std::vector<std::size_t> elems = elements(text_, sm.value_begin);
        for (std::size_t i = 0; i < elems.size() && i < doc_["stages"].size(); ++i)
          {
            const json &st = doc_["stages"][i];
            if (!st.is_object() || !st.contains("layer"))
              continue;
            const std::vector<Member> ms = members(text_, elems[i]);
            const std::string         p  = "stages[" + std::to_string(i) + "]";
            for (std::size_t k = 0; k < ms.size(); ++k)
              if (ms[k].key == "layer")
                {
                  if (!st["layer"].is_string())
                    fail(ms[k].value_begin, p + ".layer: expected a layer name (a string)");
                  if (st.contains("points") || st.contains("circle") || st.contains("curves"))
                    fail(ms[k].key_begin,
                         p + ": give the outline as \"layer\" or as \"points\"/\"circle\", not both");
                  const std::string key = upper(st["layer"].get<std::string>());
                  const auto        it  = layers_.find(key);
                  if (it == layers_.end() || it->second.kind != LayerKind::stage)
                    fail(ms[k].value_begin, p + ".layer: '" + st["layer"].get<std::string>() +
                                                "' is not a layer of kind \"stage\" in \"layers\"");
                  it->second.used = true;
                  out.push_back({i, elems[i], key, ms.size() > 1});
                  edits_.remove(ms, k);
                }
          }
        return out;
      }

      /// The text read_json_string reads: the DXF keys blanked, `top` (the loops and
      /// constraints) after the opening brace, `stage_outlines[i]` into stage i.
      std::string spliced(const std::string &top, const std::vector<StageRef> &refs,
                          const std::vector<std::string> &outlines)
      {
        const bool others = top_.size() > dxf_keys_.size();
        edits_.insert(open_ + 1, top + (others ? ", " : ""));
        for (std::size_t i = 0; i < refs.size(); ++i)
          edits_.insert(refs[i].open + 1, outlines[i] + (refs[i].has_other ? ", " : ""));
        return edits_.apply(text_);
      }

      [[noreturn]] void fail(std::size_t byte, const std::string &message) const
      {
        fail_line(line_of(text_, byte), message);
      }
      [[noreturn]] void fail_line(int line, const std::string &message) const
      {
        throw ParseError(message, at_line(source_, line));
      }

    private:
      const Member &member(const std::string &key) const
      {
        for (const Member &m : top_)
          if (m.key == key)
            return m;
        return top_.front();
      }

      void read_layers()
      {
        const json   &layers = doc_["layers"];
        const Member &lm     = member("layers");
        if (!layers.is_object() || layers.empty())
          fail(lm.value_begin,
               "layers: expected an object { \"LAYER\": { \"kind\": ... }, ... } with at least "
               "one layer");
        for (const Member &m : members(text_, lm.value_begin))
          {
            const std::string p   = "layers." + m.key;
            const std::string key = upper(m.key);
            if (layers_.count(key))
              fail(m.key_begin, p + ": the layer is given twice (layer names are compared without case)");
            const json &v = layers[m.key];
            if (!v.is_object() || !v.contains("kind") || !v["kind"].is_string())
              fail(m.value_begin, p + ": expected { \"kind\": \"region\" | \"hole\" | \"boundary\" | "
                                      "\"constraint\" | \"stage\" | \"ignore\", ... }");
            LayerSpec ls;
            ls.name                 = m.key;
            ls.line                 = line_of(text_, m.key_begin);
            const std::string     k = v["kind"].get<std::string>();
            std::set<std::string> allowed{"kind"};
            if (k == "region")
              {
                ls.kind = LayerKind::region;
                allowed.insert("region");
                ls.region = integer(v, "region", p, m, true);
              }
            else if (k == "hole")
              ls.kind = LayerKind::hole;
            else if (k == "boundary")
              {
                ls.kind = LayerKind::boundary;
                allowed.insert("marker");
                ls.marker = integer(v, "marker", p, m, true);
                if (ls.marker == 0)
                  fail(m.value_begin, p + ".marker: 0 is no marker (segments have marker 0 by default)");
              }
            else if (k == "constraint")
              {
                ls.kind = LayerKind::constraint;
                allowed.insert("marker");
                ls.marker = integer(v, "marker", p, m, false);
              }
            else if (k == "stage")
              ls.kind = LayerKind::stage;
            else if (k == "ignore")
              ls.kind = LayerKind::ignore;
            else
              fail(m.value_begin, p +
                                      ".kind: expected \"region\", \"hole\", \"boundary\", \"constraint\", "
                                      "\"stage\" or \"ignore\", got \"" +
                                      k + "\"");
            for (const auto &item : v.items())
              if (!allowed.count(item.key()))
                {
                  std::string list;
                  for (const std::string &a : allowed)
                    list += (list.empty() ? "" : ", ") + a;
                  fail(m.value_begin, p + "." + item.key() + ": unknown key for a layer of kind \"" + k +
                                          "\"; allowed: " + list);
                }
            layers_.emplace(key, ls);
          }
      }

      int integer(const json &v, const char *key, const std::string &p, const Member &m, bool required) const
      {
        if (!v.contains(key))
          {
            if (required)
              fail(m.value_begin, p + ": a layer of kind \"" + v["kind"].get<std::string>() + "\" needs \"" +
                                      key + "\": an integer");
            return 0;
          }
        const json &x = v[key];
        if (!x.is_number_integer() || x.get<long long>() < std::numeric_limits<int>::min() ||
            x.get<long long>() > std::numeric_limits<int>::max())
          fail(m.value_begin, p + "." + key + ": expected an integer");
        return static_cast<int>(x.get<long long>());
      }

      const std::string               &text_;
      const std::string               &source_;
      json                             doc_;
      std::size_t                      open_ = 0;
      std::vector<Member>              top_;
      std::set<std::string>            dxf_keys_;
      TextEdits                        edits_;
      std::map<std::string, LayerSpec> layers_;
      double                           tolerance_ = 0.0;
    };

    /// The side file the layer names make when there is none: REGION_<id>[_...],
    /// HOLE[_...], BOUNDARY_<marker>[_...], CONSTRAINT[_<marker>][_...],
    /// STAGE_<n>[_<name>] (excavation stages in the order of n), IGNORE[_...] (and
    /// DEFPOINTS, CAD's layer of dimension points).
    std::string naming_rule_side(const Drawing &drawing, const std::string &source,
                                 const std::string &side_source)
    {
      json                                                     layers = json::object();
      std::map<long long, std::pair<std::string, std::string>> stages; // n → (layer, name)
      for (const Entity &e : drawing.entities)
        {
          const std::string name = upper(e.layer);
          if (layers.contains(e.layer))
            continue;
          // The word before the first '_', and the integer after it if there is one.
          const auto        us    = name.find('_');
          const std::string word  = name.substr(0, us);
          std::string       rest  = us == std::string::npos ? std::string() : e.layer.substr(us + 1);
          long long         n     = 0;
          bool              has_n = false;
          {
            const auto  us2    = rest.find('_');
            std::string digits = rest.substr(0, us2);
            char       *end    = nullptr;
            errno              = 0;
            const long long v  = std::strtoll(digits.c_str(), &end, 10);
            if (!digits.empty() && *end == '\0' && errno == 0 && v >= std::numeric_limits<int>::min() &&
                v <= std::numeric_limits<int>::max())
              {
                n     = v;
                has_n = true;
                rest  = us2 == std::string::npos ? std::string() : rest.substr(us2 + 1);
              }
          }
          if (word == "REGION" && has_n)
            layers[e.layer] = {{"kind", "region"}, {"region", n}};
          else if (word == "HOLE")
            layers[e.layer] = {{"kind", "hole"}};
          else if (word == "BOUNDARY" && has_n && n != 0)
            layers[e.layer] = {{"kind", "boundary"}, {"marker", n}};
          else if (word == "CONSTRAINT")
            layers[e.layer] = {{"kind", "constraint"}, {"marker", has_n ? n : 0}};
          else if (word == "STAGE" && has_n && !stages.count(n))
            {
              layers[e.layer] = {{"kind", "stage"}};
              stages[n]       = {e.layer, rest.empty() ? "stage " + std::to_string(n) : rest};
            }
          else if (word == "IGNORE" || name == "DEFPOINTS")
            layers[e.layer] = {{"kind", "ignore"}};
          else
            throw ParseError(describe(e) + ": there is no side file " + side_source +
                                 ", and the layer name follows no naming rule: REGION_<id>, HOLE, "
                                 "BOUNDARY_<marker>, CONSTRAINT[_<marker>], STAGE_<n>[_<name>] or IGNORE, "
                                 "each optionally followed by _<anything> (docs/input-format.md, DXF)",
                             at_line(source, e.line));
        }
      json side = {{"layers", layers}};
      if (!stages.empty())
        {
          side["stages"] = json::array();
          for (const auto &st : stages)
            side["stages"].push_back({{"layer", st.second.first}, {"name", st.second.second}});
        }
      return side.dump(1);
    }

    std::string read_text(const std::string &path, const char *what)
    {
      std::ifstream in(path, std::ios::binary);
      if (!in)
        throw ParseError(std::string("cannot open the ") + what + " (does it exist and is it readable?)",
                         at_line(path, -1));
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }
  } // namespace

  InputModel read_dxf_string(const std::string &dxf, const std::string &side_json, const std::string &source,
                             const std::string &side_source)
  {
    const std::vector<Pair> pairs = read_pairs(dxf, source);
    EntityReader            reader(pairs, source);
    Drawing                 drawing = reader.read();
    // No side file: the layer names say what the layers are.
    const std::string side_text =
        side_json.empty() ? naming_rule_side(drawing, source, side_source) : side_json;
    const std::string side_name = side_json.empty() ? source + " (its layer names)" : side_source;
    SideFile          side(side_text, side_name);
    auto             &layers = side.layers();

    // Every entity's layer must be mapped; unsupported types only on ignored layers.
    for (std::size_t i = 0; i < drawing.entities.size(); ++i)
      {
        const Entity &e  = drawing.entities[i];
        const auto    it = layers.find(upper(e.layer));
        if (it == layers.end())
          {
            std::string known;
            for (const auto &[k, ls] : layers)
              known += (known.empty() ? "" : ", ") + ls.name;
            throw ParseError(describe(e) + ": the side file's \"layers\" does not map layer '" + e.layer +
                                 "' (it maps " + known + "); add \"" + e.layer +
                                 "\": { \"kind\": ... }, or { \"kind\": \"ignore\" } to skip it",
                             at_line(source, e.line));
          }
        it->second.used = true;
      }
    for (int i : reader.unsupported())
      {
        const Entity &e = drawing.entities[static_cast<std::size_t>(i)];
        if (layers.at(upper(e.layer)).kind != LayerKind::ignore)
          throw ParseError(describe(e) + ": entity type " + e.type +
                               " is not read (LINE, LWPOLYLINE, POLYLINE, ARC, CIRCLE and SPLINE are; "
                               "explode blocks, convert ellipses to splines, or ignore the layer)",
                           at_line(source, e.line));
      }
    std::vector<SideFile::StageRef> refs = side.stage_refs();
    for (const auto &item : layers)
      {
        const std::string &key = item.first;
        const LayerSpec   &ls  = item.second;
        if (!ls.used && ls.kind != LayerKind::ignore)
          side.fail_line(ls.line,
                         "layers." + ls.name + ": the drawing has no entity on this layer (a typo?)");
        if (ls.kind == LayerKind::stage &&
            std::none_of(refs.begin(), refs.end(), [&](const auto &r) { return r.layer == key; }))
          side.fail_line(ls.line,
                         "layers." + ls.name +
                             ": no stage of \"stages\" names this stage layer (give { \"layer\": \"" +
                             ls.name + "\", \"name\": ..., \"action\": ... })");
      }
    if (std::none_of(drawing.pieces.begin(), drawing.pieces.end(), [&](const Piece &p) {
          return layers.at(upper(drawing.entities[static_cast<std::size_t>(p.entity)].layer)).kind ==
                 LayerKind::region;
        }))
      throw ParseError("no entity is on a layer of kind \"region\": nothing to mesh", at_line(source, -1));

    Joiner joiner(drawing, layers, source, side.tolerance());
    joiner.join();
    joiner.mark();

    // The model as the JSON input spells it.
    std::vector<std::string>    loop_what; // for messages: the layer and first entity of each loop
    std::vector<int>            loop_line;
    json                        loops = json::array(), constraints = json::array();
    std::map<std::string, json> stage_outline;
    auto outline = [&](const std::vector<std::pair<int, bool>> &loop, json &points, json &curves,
                       json *markers) {
      points = json::array();
      curves = json::array();
      if (markers)
        *markers = json::array();
      for (const auto &[e, fwd] : loop)
        {
          const Edge &ed = joiner.edges()[static_cast<std::size_t>(e)];
          points.push_back(point_json(joiner.points()[static_cast<std::size_t>(fwd ? ed.va : ed.vb)]));
          curves.push_back(joiner.curve_json(e, fwd));
          if (markers)
            markers->push_back(ed.marker);
        }
    };
    std::vector<std::string> order; // layers in the order of their first entity
    for (const Entity &e : drawing.entities)
      if (std::find(order.begin(), order.end(), upper(e.layer)) == order.end())
        order.push_back(upper(e.layer));
    for (const std::string &key : order)
      {
        const LayerSpec &ls = layers.at(key);
        if (ls.kind != LayerKind::region && ls.kind != LayerKind::hole && ls.kind != LayerKind::stage)
          continue;
        const auto ls_loops = joiner.loops_of(key);
        if (ls.kind == LayerKind::stage)
          {
            if (ls_loops.size() != 1)
              side.fail_line(ls.line, "layers." + ls.name +
                                          ": a stage layer holds one closed outline, this one has " +
                                          std::to_string(ls_loops.size()));
            json pts, curves;
            outline(ls_loops[0], pts, curves, nullptr);
            stage_outline[key] = {{"points", pts}, {"curves", curves}};
            continue;
          }
        for (const auto &loop : ls_loops)
          {
            json l = json::object(), pts, curves, markers;
            outline(loop, pts, curves, &markers);
            l["kind"] = ls.kind == LayerKind::hole ? "hole" : "region";
            if (ls.kind == LayerKind::region)
              l["region"] = ls.region;
            l["points"]  = pts;
            l["markers"] = markers;
            l["curves"]  = curves;
            loops.push_back(l);
            for (const auto &[e, fwd] : loop)
              joiner.edges()[static_cast<std::size_t>(e)].in_loop = true;
            const Entity &first = drawing.entities[static_cast<std::size_t>(
                joiner.edges()[static_cast<std::size_t>(loop.front().first)].entity)];
            loop_what.push_back("the outline on layer '" + ls.name + "' that " + describe(first) + " starts");
            loop_line.push_back(first.line);
          }
      }
    // Constraint layers' pieces, and marked stage outlines (a stage carries no markers).
    for (std::size_t k = 0; k < drawing.pieces.size(); ++k)
      {
        const int e = joiner.piece_edge()[k];
        if (e < 0)
          continue;
        Edge            &ed = joiner.edges()[static_cast<std::size_t>(e)];
        const LayerSpec &ls =
            layers.at(upper(drawing.entities[static_cast<std::size_t>(drawing.pieces[k].entity)].layer));
        if (ls.kind == LayerKind::constraint && ed.marker == 0)
          {
            ed.marker        = ls.marker;
            ed.marker_entity = drawing.pieces[k].entity;
          }
        if (ls.kind == LayerKind::constraint ||
            (ls.kind == LayerKind::stage && ed.marker != 0 && !ed.in_loop))
          ed.on_constraint = true;
      }
    for (std::size_t e = 0; e < joiner.edges().size(); ++e)
      {
        const Edge &ed = joiner.edges()[e];
        if (!ed.on_constraint)
          continue;
        constraints.push_back({{"points",
                                {point_json(joiner.points()[static_cast<std::size_t>(ed.va)]),
                                 point_json(joiner.points()[static_cast<std::size_t>(ed.vb)])}},
                               {"marker", ed.marker},
                               {"curves", json::array({joiner.curve_json(static_cast<int>(e), true)})}});
      }

    std::string top = "\"loops\": " + loops.dump();
    if (!constraints.empty())
      top += ", \"constraints\": " + constraints.dump();
    std::vector<std::string> outlines;
    for (const auto &r : refs)
      {
        const json &o = stage_outline.at(r.layer);
        outlines.push_back("\"points\": " + o["points"].dump() + ", \"curves\": " + o["curves"].dump());
      }
    const std::string text = side.spliced(top, refs, outlines);

    InputModel model;
    try
      {
        model = read_json_string(text, side_name);
      }
    catch (const InputError &err)
      {
        // Errors about the generated loops: say which outline of the drawing it is.
        int l = err.location().loop;
        if (l < 0 && err.reason().rfind("loops[", 0) == 0)
          l = std::atoi(err.reason().c_str() + 6);
        if (l >= 0 && static_cast<std::size_t>(l) < loop_what.size() &&
            err.reason().rfind("stages", 0) != 0 && err.reason().rfind("materials", 0) != 0)
          {
            Location where = err.location();
            where.file     = source;
            where.line     = loop_line[static_cast<std::size_t>(l)];
            rethrow_as(err,
                       err.reason() + " (loop " + std::to_string(l) + " is " +
                           loop_what[static_cast<std::size_t>(l)] + ")",
                       where);
          }
        throw;
      }
    // Messages of the mesher name the drawing and its lines.
    model.domain.source = source;
    std::map<std::pair<double, double>, int> line_of_point;
    for (std::size_t v = 0; v < joiner.points().size(); ++v)
      line_of_point.emplace(std::make_pair(joiner.points()[v].x, joiner.points()[v].y),
                            joiner.first_line(static_cast<int>(v)));
    for (std::size_t v = 0; v < model.domain.points.size() && v < model.domain.point_line.size(); ++v)
      {
        const auto it              = line_of_point.find({model.domain.points[v].x, model.domain.points[v].y});
        model.domain.point_line[v] = it == line_of_point.end() ? -1 : it->second;
      }
    model.repairs.insert(model.repairs.begin(), drawing.repairs.begin(), drawing.repairs.end());
    return model;
  }

  InputModel read_dxf(const std::string &path)
  {
    const std::string dxf       = read_text(path, "DXF file");
    const std::string side_path = path + ".json";
    std::ifstream     probe(side_path);
    if (!probe)
      return read_dxf_string(dxf, "", path, side_path); // the naming rule
    const std::string side = read_text(side_path, "side file");
    if (trim(side).empty())
      throw ParseError("the side file is empty", at_line(side_path, 1));
    return read_dxf_string(dxf, side, path, side_path);
  }
} // namespace afd
