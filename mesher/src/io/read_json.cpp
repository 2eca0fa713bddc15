// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Input: afdmesh's own JSON format (docs/input-format.md,
// schema in docs/afdmesh-input.schema.json).
//
// Specificities of this implementation:
// - nlohmann::json parses; this file only interprets. Each key has one function
//   (read_loops, read_seeds, ...) listed in a table, so a new key (curves,
//   materials, loads, excavation stages) is one function and one table row.
// - Every error names the JSON path ("loops[2].points[5]") and, where it can, the
//   line. nlohmann's values carry no positions, so lines come from a small scanner
//   over the already validated text: one pass up front records the lines of the
//   shallow values (loops[i], constraints[i], ...) that the domain builder needs for
//   its own messages; the line of a deeper value is looked up only when an error
//   is thrown.
// - Unknown keys and duplicate keys are errors: both are usually typos that would
//   otherwise be silently ignored.
// - JSON has no NaN or infinity; the literals NaN/Infinity that some writers emit,
//   and numbers that overflow a double, raise NonFiniteError rather than a bare
//   syntax error.

#include <afd/core/errors.h>
#include <afd/domain/validate.h>
#include <afd/io/io.h>
#include <afd/io/read_dxf.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace afd
{
  namespace
  {
    using json = nlohmann::json;

    std::string child(const std::string &path, const std::string &key)
    {
      return path.empty() ? key : path + "." + key;
    }
    std::string child(const std::string &path, std::size_t index)
    {
      return path + "[" + std::to_string(index) + "]";
    }
    std::string shown(const std::string &path)
    {
      return path.empty() ? "the top level" : path;
    }
    std::string format_number(double x)
    {
      std::ostringstream out;
      out.precision(12);
      out << x;
      return out.str();
    }

    /// Walks valid JSON text without recursion (input may nest arbitrarily deep) and
    /// reports, for each value, its path and the line where it starts; also finds
    /// duplicate keys. Paths are spelt as `child` spells them.
    class LineScanner
    {
    public:
      explicit LineScanner(const std::string &text)
          : t_(text)
      {
      }

      /// Calls visit(path, line) for every value whose depth is at most max_depth;
      /// stops when visit returns true. On a duplicate key, sets duplicate_path/line.
      template <class Visit> void scan(std::size_t max_depth, Visit visit)
      {
        stack_.clear();
        i_                = t_.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0; // UTF-8 byte order mark
        line_             = 1;
        bool expect_value = true;
        while (true)
          {
            skip();
            if (i_ >= t_.size())
              return;
            const char c = t_[i_];
            if (expect_value)
              {
                if (stack_.size() <= max_depth && visit(path_of(), line_))
                  return;
                expect_value = false;
                if (c == '{' || c == '[')
                  {
                    if (!open_container(c, expect_value))
                      return;
                  }
                else if (c == '"')
                  read_string();
                else
                  while (i_ < t_.size() && std::string(" \t\r\n,]}").find(t_[i_]) == std::string::npos)
                    ++i_;
              }
            else if (c == ',' && !stack_.empty())
              {
                ++i_;
                if (stack_.back().object)
                  {
                    if (!read_key())
                      return;
                  }
                else
                  ++stack_.back().index;
                expect_value = true;
              }
            else if ((c == '}' || c == ']') && !stack_.empty())
              {
                ++i_;
                stack_.pop_back();
              }
            else
              return;
          }
      }

      std::string duplicate_path;
      int         duplicate_line = -1;

    private:
      /// One open object or array on the way to the current value.
      struct Frame
      {
        bool                  object = false;
        std::size_t           index  = 0;
        std::string           key;
        std::set<std::string> keys; // seen so far, for duplicates
      };

      /// Skips whitespace, counting lines.
      void skip()
      {
        while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r'))
          {
            if (t_[i_] == '\n')
              ++line_;
            ++i_;
          }
      }

      /// The string starting at the quote at i_, unescaped where it can be.
      std::string read_string()
      {
        const std::size_t start = i_++;
        while (i_ < t_.size() && t_[i_] != '"')
          i_ += t_[i_] == '\\' ? 2 : 1;
        ++i_;
        const std::string raw = t_.substr(start, std::min(i_, t_.size()) - start);
        if (raw.find('\\') == std::string::npos)
          return raw.size() >= 2 ? raw.substr(1, raw.size() - 2) : std::string();
        try
          {
            return json::parse(raw).get<std::string>();
          }
        catch (const json::exception &)
          {
            return raw;
          }
      }

      /// The path of the current value, spelt as `child` spells it.
      std::string path_of() const
      {
        std::string p;
        for (const Frame &f : stack_)
          p = f.object ? child(p, f.key) : child(p, f.index);
        return p;
      }

      /// Reads an object key and its ':'; false when there is no key. Records the
      /// first duplicate key.
      bool read_key()
      {
        skip();
        if (i_ >= t_.size() || t_[i_] != '"')
          return false;
        Frame &f = stack_.back();
        f.key    = read_string();
        if (!f.keys.insert(f.key).second && duplicate_line < 0)
          {
            duplicate_path = path_of();
            duplicate_line = line_;
          }
        skip();
        if (i_ < t_.size() && t_[i_] == ':')
          ++i_;
        return true;
      }

      /// Enters the object or array `c` opens at i_ (or steps over it when empty);
      /// sets expect_value when a member follows; false when an object's key is missing.
      bool open_container(char c, bool &expect_value)
      {
        ++i_;
        stack_.emplace_back();
        stack_.back().object = c == '{';
        skip();
        if (i_ < t_.size() && (t_[i_] == '}' || t_[i_] == ']'))
          {
            ++i_;
            stack_.pop_back();
          }
        else if (c == '[' || read_key())
          expect_value = true;
        else
          return false;
        return true;
      }

      const std::string &t_;
      std::vector<Frame> stack_;
      std::size_t        i_    = 0;
      int                line_ = 1;
    };

    int line_at_byte(const std::string &text, std::size_t byte)
    {
      byte = std::min(byte, text.size());
      return 1 + static_cast<int>(
                     std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
    }

    /// Edit distance, for "did you mean" on unknown keys.
    std::size_t edit_distance(const std::string &a, const std::string &b)
    {
      std::vector<std::size_t> row(b.size() + 1);
      for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
      for (std::size_t i = 1; i <= a.size(); ++i)
        {
          std::size_t diag = row[0];
          row[0]           = i;
          for (std::size_t j = 1; j <= b.size(); ++j)
            {
              const std::size_t up = row[j];
              row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
              diag   = up;
            }
        }
      return row[b.size()];
    }

    const char *type_name(const json &j)
    {
      switch (j.type())
        {
        case json::value_t::null:
          return "null";
        case json::value_t::object:
          return "an object";
        case json::value_t::array:
          return "an array";
        case json::value_t::string:
          return "a string";
        case json::value_t::boolean:
          return "a boolean";
        case json::value_t::number_integer:
        case json::value_t::number_unsigned:
          return "an integer";
        case json::value_t::number_float:
          return "a number";
        default:
          return "an unsupported value";
        }
    }

    /// "unknown key 'k'", with the closest allowed name (edit distance below 3) as a
    /// guess, and the list of the allowed names.
    template <class Allowed> std::string unknown_key_message(const std::string &key, const Allowed &allowed)
    {
      std::string list, guess;
      std::size_t best = 3;
      for (const char *a : allowed)
        {
          list += list.empty() ? "" : ", ";
          list += a;
          const std::size_t d = edit_distance(key, a);
          if (d < best)
            {
              best  = d;
              guess = a;
            }
        }
      return "unknown key '" + key + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
             "; allowed here: " + list;
    }

    /// The state of one read: the text (for lines), the builder and the model.
    class Reader
    {
    public:
      Reader(const std::string &text, const std::string &source)
          : text_(text)
          , source_(source)
          , builder_(source)
      {
      }

      const std::string &source() const { return source_; }
      DomainBuilder     &builder() { return builder_; }
      InputModel        &model() { return model_; }

      void index_shallow_lines()
      {
        LineScanner scanner(text_);
        // Only what the builder's messages need: top-level keys, loops[i], constraints[i]
        // (not every density point of a large file).
        scanner.scan(2, [&](const std::string &path, int line) {
          if (path.find('[') == std::string::npos || path.rfind("loops[", 0) == 0 ||
              path.rfind("constraints[", 0) == 0)
            shallow_lines_.emplace(path, line);
          return false;
        });
        if (scanner.duplicate_line >= 0)
          fail<ParseError>(scanner.duplicate_path, "the key is given twice (the second would silently win)",
                           scanner.duplicate_line);
      }

      int line_of(const std::string &path) const
      {
        const auto it = shallow_lines_.find(path);
        if (it != shallow_lines_.end())
          return it->second;
        int         found = -1;
        LineScanner scanner(text_);
        scanner.scan(std::numeric_limits<std::size_t>::max(), [&](const std::string &p, int line) {
          if (p != path)
            return false;
          found = line;
          return true;
        });
        return found;
      }

      template <class E = ParseError>
      [[noreturn]] void fail(const std::string &path, const std::string &message, int line = -2) const
      {
        Location loc;
        loc.file = source_;
        loc.line = line == -2 ? line_of(path) : line;
        throw E(shown(path) + ": " + message, loc);
      }

      // --- typed access -------------------------------------------------------------

      void expect_object(const json &j, const std::string &path) const
      {
        if (!j.is_object())
          fail(path, std::string("expected an object {...}, got ") + type_name(j));
      }
      void expect_array(const json &j, const std::string &path) const
      {
        if (!j.is_array())
          fail(path, std::string("expected an array [...], got ") + type_name(j));
      }

      /// visit(element, its path, its index) for every element of the array `j` at `path`,
      /// each checked first to be an object with only the `allowed` keys.
      template <class Visit>
      void each_object(const json &j, const std::string &path, std::initializer_list<const char *> allowed,
                       Visit visit)
      {
        expect_array(j, path);
        for (std::size_t i = 0; i < j.size(); ++i)
          {
            const std::string p = child(path, i);
            expect_object(j[i], p);
            check_keys(j[i], p, allowed);
            visit(j[i], p, i);
          }
      }

      /// Unknown keys are errors (typos); the message lists the keys allowed here.
      void check_keys(const json &j, const std::string &path,
                      std::initializer_list<const char *> allowed) const
      {
        check_keys_in(j, path, allowed);
      }

      /// check_keys for any range of allowed key names.
      template <class Allowed>
      void check_keys_in(const json &j, const std::string &path, const Allowed &allowed) const
      {
        for (const auto &item : j.items())
          if (std::none_of(std::begin(allowed), std::end(allowed),
                           [&](const char *a) { return item.key() == a; }))
            fail(child(path, item.key()), unknown_key_message(item.key(), allowed));
      }

      double number(const json &j, const std::string &path) const
      {
        if (!j.is_number())
          fail(path, std::string("expected a number, got ") + type_name(j));
        const double v = j.get<double>();
        if (!std::isfinite(v))
          fail<NonFiniteError>(path, "the number is not finite");
        return v;
      }

      long long integer(const json &j, const std::string &path, long long lo, long long hi) const
      {
        long long v = 0;
        if (j.is_number_unsigned())
          {
            const auto u = j.get<std::uint64_t>();
            if (u > static_cast<std::uint64_t>(hi))
              fail(path,
                   "the integer " + std::to_string(u) + " is too large (at most " + std::to_string(hi) + ")");
            v = static_cast<long long>(u);
          }
        else if (j.is_number_integer())
          v = j.get<long long>();
        else if (j.is_number_float() && std::isfinite(j.get<double>()) &&
                 j.get<double>() == std::floor(j.get<double>()) && std::abs(j.get<double>()) < 9.0e15)
          v = static_cast<long long>(j.get<double>());
        else
          fail(path, std::string("expected an integer, got ") + type_name(j) +
                         (j.is_number() ? " with a fractional part" : ""));
        if (v < lo || v > hi)
          fail(path, "the integer " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
        return v;
      }

      int int_id(const json &j, const std::string &path) const
      {
        return static_cast<int>(
            integer(j, path, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
      }

      bool boolean(const json &j, const std::string &path) const
      {
        if (!j.is_boolean())
          fail(path, std::string("expected true or false, got ") + type_name(j));
        return j.get<bool>();
      }

      std::string string(const json &j, const std::string &path) const
      {
        if (!j.is_string())
          fail(path, std::string("expected a string, got ") + type_name(j));
        return j.get<std::string>();
      }

      Point point(const json &j, const std::string &path) const
      {
        if (!j.is_array() || j.size() != 2)
          fail(path,
               std::string("expected a point [x, y], got ") +
                   (j.is_array() ? "an array of " + std::to_string(j.size()) + " values" : type_name(j)));
        return {number(j[0], child(path, 0)), number(j[1], child(path, 1))};
      }

      std::vector<Point> points(const json &j, const std::string &path) const
      {
        expect_array(j, path);
        std::vector<Point> out;
        out.reserve(j.size());
        for (std::size_t i = 0; i < j.size(); ++i)
          out.push_back(point(j[i], child(path, i)));
        return out;
      }

      /// A non-negative number; `what` says what it is for the message.
      double non_negative(const json &j, const std::string &path) const
      {
        const double v = number(j, path);
        if (v < 0.0)
          fail<SizeFieldError>(path, "must not be negative");
        return v;
      }

    private:
      const std::string                   &text_;
      std::string                          source_;
      DomainBuilder                        builder_;
      InputModel                           model_;
      std::unordered_map<std::string, int> shallow_lines_;
    };

    // --- one function per key -------------------------------------------------------

    void read_format(Reader &r, const json &j, const std::string &path)
    {
      if (r.string(j, path) != "afdmesh")
        r.fail(path, "this reader reads \"format\": \"afdmesh\" only, got \"" + j.get<std::string>() + "\"");
    }

    void read_version(Reader &r, const json &j, const std::string &path)
    {
      const long long v = r.integer(j, path, 0, std::numeric_limits<int>::max());
      if (v != 1)
        r.fail(path, "version " + std::to_string(v) + " is not supported (this reader reads version 1)");
    }

    /// One curve spec from point a to point b: {"type": "arc", "centre": [x, y], "ccw":
    /// true} or {"type": "arc", "through": [x, y]} or {"type": "spline", "through":
    /// [[x, y], ...]} (the inner points); null is a straight segment.
    std::vector<Curve> read_curve(Reader &r, const json &j, const std::string &path, Point a, Point b)
    {
      if (j.is_null())
        return {};
      r.expect_object(j, path);
      r.check_keys(j, path, {"type", "centre", "ccw", "through"});
      if (!j.contains("type"))
        r.fail(path, "a curve needs \"type\": \"arc\" or \"spline\"");
      const std::string type = r.string(j["type"], child(path, "type"));
      try
        {
          if (type == "arc")
            {
              if (j.contains("centre") == j.contains("through"))
                r.fail(path, "an arc needs either \"centre\" (with \"ccw\") or \"through\" (a point on it)");
              if (j.contains("through"))
                return {Curve::arc_through(a, r.point(j["through"], child(path, "through")), b)};
              const bool ccw = j.contains("ccw") ? r.boolean(j["ccw"], child(path, "ccw")) : true;
              return {Curve::arc(a, b, r.point(j["centre"], child(path, "centre")), ccw)};
            }
          if (type == "spline")
            {
              if (j.contains("centre") || j.contains("ccw"))
                r.fail(path, "a spline takes \"through\" only");
              std::vector<Point> inner;
              if (j.contains("through"))
                inner = r.points(j["through"], child(path, "through"));
              return {Curve::catmull_rom(a, inner, b)};
            }
        }
      catch (const ParseError &e)
        {
          if (e.reason().rfind(shown(path), 0) == 0)
            throw;
          r.fail(path, e.reason());
        }
      r.fail(child(path, "type"), "expected \"arc\" or \"spline\", got \"" + type + "\"");
    }

    /// Pieces of a loop (closed) or polyline from its points, per-segment curves and markers.
    std::vector<CurvedPiece> curved_pieces(Reader &r, const std::vector<Point> &pts, const json &curves,
                                           const std::string &path, const std::vector<int> &markers,
                                           bool closed)
    {
      r.expect_array(curves, path);
      const std::size_t n_seg = closed ? pts.size() : pts.size() - 1;
      if (curves.size() != n_seg)
        r.fail(path, "expected one entry per segment (" + std::to_string(n_seg) +
                         ", null for a straight one), got " + std::to_string(curves.size()));
      std::vector<CurvedPiece> pieces(pts.size());
      for (std::size_t i = 0; i < pts.size(); ++i)
        {
          pieces[i].start  = pts[i];
          pieces[i].marker = markers.empty() ? 0 : markers[std::min(i, markers.size() - 1)];
          if (i < n_seg)
            pieces[i].curve = read_curve(r, curves[i], child(path, i), pts[i], pts[(i + 1) % pts.size()]);
        }
      return pieces;
    }

    /// {"centre": [x, y], "radius": r, "arcs": n}: a circle of n equal arcs.
    std::vector<CurvedPiece> read_circle(Reader &r, const json &j, const std::string &path, int marker)
    {
      r.expect_object(j, path);
      r.check_keys(j, path, {"centre", "radius", "arcs"});
      if (!j.contains("centre") || !j.contains("radius"))
        r.fail(path, "a circle needs \"centre\": [x, y] and \"radius\": r");
      const Point  c      = r.point(j["centre"], child(path, "centre"));
      const double radius = r.number(j["radius"], child(path, "radius"));
      if (!(radius > 0))
        r.fail(child(path, "radius"), "the radius must be positive");
      const int n =
          j.contains("arcs") ? static_cast<int>(r.integer(j["arcs"], child(path, "arcs"), 3, 1000)) : 4;
      std::vector<Point> pts;
      for (int k = 0; k < n; ++k)
        {
          // Quarter points exact for the default of 4 arcs.
          const double th = 2.0 * M_PI * k / n;
          const double cx = (n % 4 == 0 && (4 * k) % n == 0) ? std::round(std::cos(th)) : std::cos(th);
          const double sy = (n % 4 == 0 && (4 * k) % n == 0) ? std::round(std::sin(th)) : std::sin(th);
          pts.push_back({c.x + radius * cx, c.y + radius * sy});
        }
      std::vector<CurvedPiece> pieces(n);
      for (int k = 0; k < n; ++k)
        {
          pieces[k].start  = pts[k];
          pieces[k].marker = marker;
          pieces[k].curve  = {Curve::arc(pts[k], pts[(k + 1) % n], c, true)};
        }
      return pieces;
    }

    void read_loop(Reader &r, const json &j, const std::string &path)
    {
      r.expect_object(j, path);
      r.check_keys(j, path, {"kind", "region", "points", "markers", "curves", "circle"});
      LoopKind kind = LoopKind::region;
      if (j.contains("kind"))
        {
          const std::string k = r.string(j["kind"], child(path, "kind"));
          if (k == "hole")
            kind = LoopKind::hole;
          else if (k != "region")
            r.fail(child(path, "kind"), "expected \"region\" or \"hole\", got \"" + k + "\"");
        }
      int region = 0;
      if (j.contains("region"))
        {
          if (kind == LoopKind::hole)
            r.fail(child(path, "region"),
                   "a hole loop has no region id (remove \"region\" or make it a region loop)");
          region = r.int_id(j["region"], child(path, "region"));
        }
      if (j.contains("circle"))
        {
          if (j.contains("points") || j.contains("curves"))
            r.fail(path, "give either \"circle\" or \"points\" (with \"curves\"), not both");
          int marker = 0;
          if (j.contains("markers"))
            marker = r.int_id(j["markers"], child(path, "markers"));
          r.builder().add_curved_loop(read_circle(r, j["circle"], child(path, "circle"), marker), kind,
                                      region, r.line_of(path));
          return;
        }
      if (!j.contains("points"))
        r.fail(path, "a loop needs \"points\": [[x, y], ...]");
      const std::vector<Point> pts = r.points(j["points"], child(path, "points"));
      const std::size_t        n_segments =
          pts.size() >= 2 && pts.front() == pts.back() ? pts.size() - 1 : pts.size();
      std::vector<int> markers;
      if (j.contains("markers"))
        {
          const json       &m  = j["markers"];
          const std::string mp = child(path, "markers");
          if (m.is_array())
            {
              if (m.size() != n_segments)
                r.fail(mp, "expected one marker per segment: " + std::to_string(n_segments) +
                               " (segment i joins point i "
                               "and i+1), got " +
                               std::to_string(m.size()) + "; or give one integer for all");
              for (std::size_t i = 0; i < m.size(); ++i)
                markers.push_back(r.int_id(m[i], child(mp, i)));
            }
          else
            markers.push_back(r.int_id(m, mp));
        }
      if (j.contains("curves"))
        {
          std::vector<Point> p = pts;
          if (p.size() >= 2 && p.front() == p.back())
            p.pop_back();
          r.builder().add_curved_loop(curved_pieces(r, p, j["curves"], child(path, "curves"), markers, true),
                                      kind, region, r.line_of(path));
          return;
        }
      r.builder().add_loop(pts, kind, region, markers, r.line_of(path));
    }

    void read_loops(Reader &r, const json &j, const std::string &path)
    {
      r.expect_array(j, path);
      for (std::size_t i = 0; i < j.size(); ++i)
        read_loop(r, j[i], child(path, i));
    }

    void read_constraints(Reader &r, const json &j, const std::string &path)
    {
      r.each_object(j, path, {"points", "marker", "curves"},
                    [&](const json &e, const std::string &p, std::size_t) {
                      if (!e.contains("points"))
                        r.fail(p, "a constraint needs \"points\": [[x, y], [x, y], ...]");
                      const std::vector<Point> pts = r.points(e["points"], child(p, "points"));
                      if (pts.size() < 2)
                        r.fail(child(p, "points"), "a constraint polyline needs at least 2 points");
                      const int marker = e.contains("marker") ? r.int_id(e["marker"], child(p, "marker")) : 0;
                      if (e.contains("curves"))
                        r.builder().add_curved_polyline(
                            curved_pieces(r, pts, e["curves"], child(p, "curves"), {marker}, false), false,
                            r.line_of(p));
                      else
                        r.builder().add_polyline(pts, marker, r.line_of(p));
                    });
    }

    void read_seeds(Reader &r, const json &j, const std::string &path)
    {
      r.expect_object(j, path);
      r.check_keys(j, path, {"holes", "regions"});
      if (j.contains("holes"))
        for (const Point &p : r.points(j["holes"], child(path, "holes")))
          r.builder().add_hole_seed(p);
      if (j.contains("regions"))
        {
          const json       &regions = j["regions"];
          const std::string rp      = child(path, "regions");
          r.expect_array(regions, rp);
          for (std::size_t i = 0; i < regions.size(); ++i)
            {
              const std::string p = child(rp, i);
              r.expect_object(regions[i], p);
              r.check_keys(regions[i], p, {"point", "region"});
              if (!regions[i].contains("point") || !regions[i].contains("region"))
                r.fail(p, "a region seed needs \"point\": [x, y] and \"region\": <id>");
              r.builder().add_region_seed(r.point(regions[i]["point"], child(p, "point")),
                                          r.int_id(regions[i]["region"], child(p, "region")));
            }
        }
    }

    void read_fill_rule(Reader &r, const json &j, const std::string &path)
    {
      const std::string rule = r.string(j, path);
      if (rule == "loops")
        r.builder().set_fill_rule(FillRule::loops);
      else if (rule == "even_odd")
        r.builder().set_fill_rule(FillRule::even_odd);
      else if (rule == "exterior")
        r.builder().set_fill_rule(FillRule::exterior);
      else
        r.fail(path, "expected \"loops\", \"even_odd\" or \"exterior\", got \"" + rule + "\"");
    }

    void read_h(Reader &r, const json &j, const std::string &path)
    {
      const double h = r.number(j, path);
      if (h <= 0.0)
        r.fail<SizeFieldError>(path, "the element size h must be positive");
      r.model().h = h;
    }

    void read_density_points(Reader &r, const json &j, const std::string &path)
    {
      r.expect_array(j, path);
      auto &density = r.model().density;
      density.reserve(j.size());
      for (std::size_t i = 0; i < j.size(); ++i)
        {
          const std::string p = child(path, i);
          if (!j[i].is_array() || (j[i].size() != 3 && j[i].size() != 4))
            r.fail(p, "expected a density point [x, y, h] or [x, y, h, w]");
          DensityPoint d;
          d.point = {r.number(j[i][0], child(p, 0)), r.number(j[i][1], child(p, 1))};
          d.h     = r.number(j[i][2], child(p, 2));
          if (d.h <= 0.0)
            r.fail<SizeFieldError>(child(p, 2), "the element size h must be positive");
          if (j[i].size() == 4)
            {
              d.weight = r.number(j[i][3], child(p, 3));
              // eq. (2) divides by (1 + ω): ω ≤ −1 gives an infinite or negative weight.
              if (d.weight <= -1.0)
                r.fail<SizeFieldError>(child(p, 3),
                                       "the weight w must be greater than -1 (eq. (2) divides by 1 + w)");
            }
          density.push_back(d);
        }
    }

    void read_size(Reader &r, const json &j, const std::string &path)
    {
      r.expect_object(j, path);
      r.check_keys(j, path, {"n_nearest", "weighted", "h_min", "h_max", "gradation"});
      DensityFieldOptions &o = r.model().density_options;
      if (j.contains("n_nearest"))
        o.n_nearest = static_cast<unsigned>(r.integer(j["n_nearest"], child(path, "n_nearest"), 1, 1000));
      if (j.contains("weighted"))
        o.weighted = r.boolean(j["weighted"], child(path, "weighted"));
      if (j.contains("h_min"))
        o.h_min = r.non_negative(j["h_min"], child(path, "h_min"));
      if (j.contains("h_max"))
        o.h_max = r.non_negative(j["h_max"], child(path, "h_max"));
      if (o.h_min > 0.0 && o.h_max > 0.0 && o.h_min > o.h_max)
        r.fail<SizeFieldError>(child(path, "h_min"), "h_min is larger than h_max");
      if (j.contains("gradation"))
        o.gradation = r.non_negative(j["gradation"], child(path, "gradation"));
    }

    void read_options(Reader &r, const json &j, const std::string &path)
    {
      r.expect_object(j, path);
      r.check_keys(j, path,
                   {"paper", "smoothing_iterations", "flips", "spacing", "front_method", "max_elements",
                    "merge_duplicates", "repair", "elements", "region_elements", "quad_angle",
                    "quad_quality"});
      MeshOptions &o = r.model().mesh_options;
      // "paper": true first (paper_method): the other keys then change its settings.
      if (j.contains("paper") && r.boolean(j["paper"], child(path, "paper")))
        o = paper_method(o);
      if (j.contains("smoothing_iterations"))
        o.smoothing.max_iterations = static_cast<unsigned>(
            r.integer(j["smoothing_iterations"], child(path, "smoothing_iterations"), 0, 100000));
      if (j.contains("flips"))
        o.smoothing.flips = r.boolean(j["flips"], child(path, "flips"));
      if (j.contains("spacing"))
        {
          const double s = r.number(j["spacing"], child(path, "spacing"));
          // §3.3: the spacing is a fraction of h; outside (0, 1.5] fronts either collide or never close.
          if (s <= 0.0 || s > 1.5)
            r.fail<OptionError>(child(path, "spacing"), "the spacing factor must lie in (0, 1.5]");
          o.front.spacing = s;
        }
      if (j.contains("front_method"))
        {
          const std::string name = r.string(j["front_method"], child(path, "front_method"));
          if (!parse_front_method(name, o.front.method))
            r.fail<OptionError>(child(path, "front_method"),
                                "unknown front method '" + name +
                                    "'; allowed: advancing-front, frontal-delaunay");
        }
      if (j.contains("max_elements"))
        o.max_elements = static_cast<std::size_t>(r.integer(j["max_elements"], child(path, "max_elements"), 0,
                                                            std::numeric_limits<long long>::max()));
      if (j.contains("merge_duplicates"))
        o.merge_duplicates = r.boolean(j["merge_duplicates"], child(path, "merge_duplicates"));
      // The repairs of validation by name, as afdmesh --repair: "repair": ["duplicates", ...].
      if (j.contains("repair"))
        {
          const std::string rp = child(path, "repair");
          r.expect_array(j["repair"], rp);
          for (std::size_t i = 0; i < j["repair"].size(); ++i)
            {
              const std::string name  = r.string(j["repair"][i], child(rp, i));
              const bool        all   = name == "all";
              bool              known = all;
              auto              set   = [&](const char *key, bool &flag) {
                if (all || name == key)
                  flag = known = true;
              };
              set("duplicates", o.merge_duplicates);
              set("zero-length", o.drop_zero_length);
              set("on-segment", o.split_on_segment);
              set("overlaps", o.merge_overlaps);
              set("crossings", o.split_crossings);
              if (!known)
                r.fail<OptionError>(child(rp, i),
                                    "unknown repair '" + name +
                                        "'; allowed: duplicates, zero-length, on-segment, overlaps, "
                                        "crossings, all");
            }
        }
      // Stage 7 (§5): element kinds, for all regions and per region id, and the quad limit.
      auto kind = [&](const json &v, const std::string &p) {
        ElementKind k = ElementKind::triangles;
        if (!parse_element_kind(r.string(v, p), k))
          r.fail<OptionError>(p, "the element kind must be \"tri\", \"mixed\" or \"quad\"");
        return k;
      };
      if (j.contains("elements"))
        o.quads.kind = kind(j["elements"], child(path, "elements"));
      if (j.contains("region_elements"))
        {
          const std::string rp = child(path, "region_elements");
          r.expect_object(j["region_elements"], rp);
          for (const auto &[id, v] : j["region_elements"].items())
            {
              char      *end    = nullptr;
              const long region = std::strtol(id.c_str(), &end, 10);
              if (id.empty() || *end != '\0')
                r.fail<OptionError>(child(rp, id), "a region_elements key must be a region id (an integer)");
              o.quads.region_kind[static_cast<int>(region)] = kind(v, child(rp, id));
            }
        }
      if (j.contains("quad_angle"))
        {
          const double a = r.number(j["quad_angle"], child(path, "quad_angle"));
          if (!(a > 0.0 && a <= 90.0))
            r.fail<OptionError>(child(path, "quad_angle"),
                                "quad_angle (degrees from 90) must lie in (0, 90]");
          o.quads.max_angle_deviation_deg = a;
        }
      if (j.contains("quad_quality"))
        o.quads.max_quality = r.non_negative(j["quad_quality"], child(path, "quad_quality"));
    }

    // --- the analysis model: materials, boundary conditions, loads, stresses, stages ---

    void read_materials(Reader &r, const json &j, const std::string &path)
    {
      r.each_object(j, path,
                    {"region", "name", "order", "properties", "unit_weight", "unit_weight_saturated", "K0"},
                    [&](const json &e, const std::string &p, std::size_t) {
                      if (!e.contains("region"))
                        r.fail(p, "a material needs \"region\": the region id it applies to");
                      MaterialSpec m;
                      m.region = r.int_id(e["region"], child(p, "region"));
                      if (e.contains("name"))
                        m.name = r.string(e["name"], child(p, "name"));
                      if (e.contains("order"))
                        m.order = static_cast<int>(r.integer(e["order"], child(p, "order"), 1, 2));
                      if (e.contains("properties"))
                        {
                          r.expect_object(e["properties"], child(p, "properties"));
                          m.properties_json = e["properties"].dump();
                        }
                      // For geostatic stress from the materials (checked there).
                      if (e.contains("unit_weight"))
                        m.unit_weight = r.number(e["unit_weight"], child(p, "unit_weight"));
                      if (e.contains("unit_weight_saturated"))
                        {
                          if (!e.contains("unit_weight"))
                            r.fail(child(p, "unit_weight_saturated"),
                                   "\"unit_weight_saturated\" (below the water table) needs \"unit_weight\" "
                                   "(above it)");
                          m.unit_weight_saturated =
                              r.number(e["unit_weight_saturated"], child(p, "unit_weight_saturated"));
                        }
                      if (e.contains("K0"))
                        m.k0 = r.number(e["K0"], child(p, "K0"));
                      r.model().analysis.materials.push_back(m);
                    });
    }

    /// Whether a boundary condition or load at `p` applies to its "marker" (segments)
    /// rather than its "point"; exactly one of the two must be given, else `message`.
    bool applies_to_marker(Reader &r, const json &e, const std::string &p, const std::string &message)
    {
      if (e.contains("marker") == e.contains("point"))
        r.fail(p, message);
      return e.contains("marker");
    }

    void read_boundary_conditions(Reader &r, const json &j, const std::string &path)
    {
      r.each_object(
          j, path, {"marker", "point", "fix", "value"},
          [&](const json &e, const std::string &p, std::size_t) {
            FixitySpec f;
            if (applies_to_marker(
                    r, e, p,
                    "a boundary condition applies to a \"marker\" (segments) or a \"point\", give one"))
              f.marker = r.int_id(e["marker"], child(p, "marker"));
            else
              f.point = r.point(e["point"], child(p, "point"));
            const std::string fix = e.contains("fix") ? r.string(e["fix"], child(p, "fix")) : "xy";
            if (fix == "x")
              f.components = fix_x;
            else if (fix == "y")
              f.components = fix_y;
            else if (fix == "xy")
              f.components = fix_x | fix_y;
            else
              r.fail(child(p, "fix"), "expected \"x\", \"y\" or \"xy\", got \"" + fix + "\"");
            if (e.contains("value"))
              f.value = r.point(e["value"], child(p, "value"));
            r.model().analysis.fixities.push_back(f);
          });
    }

    void read_loads(Reader &r, const json &j, const std::string &path)
    {
      r.each_object(
          j, path,
          {"marker", "point", "traction", "traction_end", "pressure", "pressure_end", "hydrostatic", "force"},
          [&](const json &e, const std::string &p, std::size_t) {
            LoadSpec l;
            if (applies_to_marker(
                    r, e, p,
                    "a load applies to a \"marker\" (distributed) or a \"point\" (point load), give one"))
              {
                l.marker = r.int_id(e["marker"], child(p, "marker"));
                if (!(e.contains("traction") || e.contains("pressure") || e.contains("hydrostatic")) ||
                    e.contains("force"))
                  r.fail(p,
                         "a distributed load needs \"traction\": [qx, qy] (force per length, optionally "
                         "\"traction_end\" at the segments' far ends), \"pressure\": p (normal, optionally "
                         "\"pressure_end\") or \"hydrostatic\": {\"unit_weight\", \"level\"}");
                if (e.contains("traction_end") && !e.contains("traction"))
                  r.fail(child(p, "traction_end"), "\"traction_end\" needs \"traction\" at the start");
                if (e.contains("pressure_end") && !e.contains("pressure"))
                  r.fail(child(p, "pressure_end"), "\"pressure_end\" needs \"pressure\" at the start");
                if (e.contains("traction"))
                  {
                    l.traction_start = r.point(e["traction"], child(p, "traction"));
                    l.traction_end   = e.contains("traction_end")
                                           ? r.point(e["traction_end"], child(p, "traction_end"))
                                           : l.traction_start;
                  }
                if (e.contains("pressure"))
                  {
                    l.pressure_start = r.number(e["pressure"], child(p, "pressure"));
                    l.pressure_end   = e.contains("pressure_end")
                                           ? r.number(e["pressure_end"], child(p, "pressure_end"))
                                           : l.pressure_start;
                  }
                if (e.contains("hydrostatic"))
                  {
                    const json       &h  = e["hydrostatic"];
                    const std::string hp = child(p, "hydrostatic");
                    r.expect_object(h, hp);
                    r.check_keys(h, hp, {"unit_weight", "level"});
                    if (!h.contains("unit_weight") || !h.contains("level"))
                      r.fail(hp, "a hydrostatic load needs \"unit_weight\" (of the water) and \"level\" (the "
                                 "water table's elevation)");
                    l.water_unit_weight = r.number(h["unit_weight"], child(hp, "unit_weight"));
                    if (!(l.water_unit_weight > 0.0))
                      r.fail(child(hp, "unit_weight"), "the unit weight of the water must be positive");
                    l.water_level = r.number(h["level"], child(hp, "level"));
                  }
              }
            else
              {
                l.point = r.point(e["point"], child(p, "point"));
                if (!e.contains("force") || e.contains("traction") || e.contains("pressure") ||
                    e.contains("hydrostatic"))
                  r.fail(p, "a point load needs \"force\": [fx, fy] (and no traction or pressure)");
                l.force = r.point(e["force"], child(p, "force"));
              }
            r.model().analysis.loads.push_back(l);
          });
    }

    /// A ground surface or water table: {"level": z} or {"points": [[x, z], ...]} with x
    /// non-decreasing (a repeated x is a vertical step), plus `extra` keys.
    Profile read_profile(Reader &r, const json &j, const std::string &path,
                         std::initializer_list<const char *> allowed)
    {
      r.expect_object(j, path);
      r.check_keys(j, path, allowed);
      if (j.contains("level") == j.contains("points"))
        r.fail(path, "give \"level\" (an elevation) or \"points\" ([[x, z], ...] from left to right)");
      Profile profile;
      if (j.contains("level"))
        {
          profile.points = {{0.0, r.number(j["level"], child(path, "level"))}};
          return profile;
        }
      const std::string pp = child(path, "points");
      profile.points       = r.points(j["points"], pp);
      if (profile.points.size() < 2)
        r.fail(pp, "a profile needs at least 2 points (or give \"level\")");
      for (std::size_t i = 1; i < profile.points.size(); ++i)
        {
          const double x0 = profile.points[i - 1].x, x1 = profile.points[i].x;
          if (x1 < x0)
            r.fail(child(pp, i), "the points go from left to right: x = " + format_number(x1) +
                                     " is left of the previous x = " + format_number(x0));
          if (x1 == x0 && i >= 2 && profile.points[i - 2].x == x0)
            r.fail(child(pp, i),
                   "three points at x = " + format_number(x0) + "; a vertical step is two points at one x");
        }
      return profile;
    }

    void read_initial_stress(Reader &r, const json &j, const std::string &path)
    {
      r.expect_object(j, path);
      r.check_keys(j, path, {"geostatic", "points", "n_nearest"});
      InitialStressSpec &s = r.model().analysis.initial_stress;
      if (j.contains("geostatic") == j.contains("points"))
        r.fail(path, "give \"geostatic\" (layers, or from the materials) or \"points\" ([x, y, sxx, syy, "
                     "sxy] values)");
      if (j.contains("geostatic"))
        {
          const json       &g  = j["geostatic"];
          const std::string gp = child(path, "geostatic");
          if (j.contains("n_nearest"))
            r.fail(child(path, "n_nearest"), "\"n_nearest\" is for scattered \"points\"");
          r.expect_object(g, gp);
          r.check_keys(g, gp, {"surface", "layers", "from", "ground", "water_table"});
          s.kind = InitialStressSpec::Kind::geostatic;
          if (g.contains("from"))
            {
              const std::string from = r.string(g["from"], child(gp, "from"));
              if (from != "materials")
                r.fail(child(gp, "from"),
                       "expected \"materials\" (or no \"from\" and \"layers\"), got \"" + from + "\"");
              if (g.contains("surface") || g.contains("layers"))
                r.fail(g.contains("surface") ? child(gp, "surface") : child(gp, "layers"),
                       "geostatic stress from the materials takes the ground from the mesh (or \"ground\") "
                       "and the unit weights from the materials: no \"surface\" or \"layers\"");
              s.from_materials = true;
              if (g.contains("ground"))
                s.ground = read_profile(r, g["ground"], child(gp, "ground"), {"level", "points"});
              if (g.contains("water_table"))
                {
                  const std::string wp = child(gp, "water_table");
                  s.water_table = read_profile(r, g["water_table"], wp, {"level", "points", "unit_weight"});
                  if (!g["water_table"].contains("unit_weight"))
                    r.fail(wp, "a water table needs \"unit_weight\" (of the water)");
                  s.water_unit_weight = r.number(g["water_table"]["unit_weight"], child(wp, "unit_weight"));
                  if (!(s.water_unit_weight > 0.0))
                    r.fail(child(wp, "unit_weight"), "the unit weight of the water must be positive");
                }
              return;
            }
          if (g.contains("ground") || g.contains("water_table"))
            r.fail(g.contains("ground") ? child(gp, "ground") : child(gp, "water_table"),
                   "\"ground\" and \"water_table\" are for geostatic stress \"from\": \"materials\"");
          if (!g.contains("surface") || !g.contains("layers"))
            r.fail(gp, "geostatic stress needs \"surface\" (its elevation) and \"layers\", or \"from\": "
                       "\"materials\"");
          s.surface            = r.number(g["surface"], child(gp, "surface"));
          const std::string lp = child(gp, "layers");
          r.expect_array(g["layers"], lp);
          for (std::size_t i = 0; i < g["layers"].size(); ++i)
            {
              const json       &l = g["layers"][i];
              const std::string p = child(lp, i);
              r.expect_object(l, p);
              r.check_keys(l, p, {"top", "gamma", "K0"});
              if (!l.contains("top") || !l.contains("gamma"))
                r.fail(p,
                       "a layer needs \"top\" (elevation) and \"gamma\" (unit weight); \"K0\" defaults to 1");
              InitialStressSpec::Layer layer;
              layer.top   = r.number(l["top"], child(p, "top"));
              layer.gamma = r.number(l["gamma"], child(p, "gamma"));
              layer.k0    = l.contains("K0") ? r.number(l["K0"], child(p, "K0")) : 1.0;
              if (!(layer.gamma >= 0.0))
                r.fail(child(p, "gamma"), "the unit weight is " + format_number(layer.gamma) +
                                              "; a unit weight must be zero or positive");
              if (!(layer.k0 > 0.0))
                r.fail(child(p, "K0"), "K0 = " + format_number(layer.k0) + "; K0 must be positive");
              if (!s.layers.empty() && !(layer.top < s.layers.back().top))
                r.fail(child(p, "top"),
                       "layers go from the top down: each top must be below the previous one");
              s.layers.push_back(layer);
            }
          if (s.layers.empty())
            r.fail(lp, "at least one layer is needed");
        }
      else
        {
          const std::string pp = child(path, "points");
          r.expect_array(j["points"], pp);
          s.kind = InitialStressSpec::Kind::points;
          for (std::size_t i = 0; i < j["points"].size(); ++i)
            {
              const json &v = j["points"][i];
              if (!v.is_array() || v.size() != 5)
                r.fail(child(pp, i), "expected [x, y, sxx, syy, sxy]");
              std::array<double, 5> a{};
              for (std::size_t k = 0; k < 5; ++k)
                a[k] = r.number(v[k], child(child(pp, i), k));
              s.points.push_back(a);
            }
          if (s.points.empty())
            r.fail(pp, "at least one point is needed");
          if (j.contains("n_nearest"))
            s.n_nearest = static_cast<unsigned>(r.integer(j["n_nearest"], child(path, "n_nearest"), 1, 1024));
        }
    }

    void read_stages(Reader &r, const json &j, const std::string &path)
    {
      r.each_object(
          j, path, {"name", "action", "material", "points", "curves", "circle"},
          [&](const json &e, const std::string &p, std::size_t i) {
            StageSpec st;
            st.name =
                e.contains("name") ? r.string(e["name"], child(p, "name")) : "stage " + std::to_string(i);
            const std::string action =
                e.contains("action") ? r.string(e["action"], child(p, "action")) : "excavate";
            if (action == "construct")
              st.action = StageSpec::Action::construct;
            else if (action != "excavate")
              r.fail(child(p, "action"), "expected \"excavate\" or \"construct\", got \"" + action + "\"");
            if (e.contains("material"))
              {
                const std::string mp = child(p, "material");
                if (st.action != StageSpec::Action::construct)
                  r.fail(mp, "\"material\" is for construct stages (the elements an excavation removes keep "
                             "theirs)");
                const int   id        = r.int_id(e["material"], mp);
                const auto &materials = r.model().analysis.materials;
                if (std::none_of(materials.begin(), materials.end(),
                                 [&](const MaterialSpec &m) { return m.region == id; }))
                  {
                    std::string known;
                    for (const MaterialSpec &m : materials)
                      known += (known.empty() ? "" : ", ") + std::to_string(m.region);
                    r.fail(mp,
                           "no material has region " + std::to_string(id) +
                               (known.empty() ? " (\"materials\" is empty)" : " (materials: " + known + ")"));
                  }
                st.material = id;
              }
            std::vector<CurvedPiece> pieces;
            if (e.contains("circle"))
              pieces = read_circle(r, e["circle"], child(p, "circle"), 0);
            else
              {
                if (!e.contains("points"))
                  r.fail(p, "a stage needs its outline: \"points\" (with optional \"curves\") or \"circle\"");
                std::vector<Point> pts = r.points(e["points"], child(p, "points"));
                if (pts.size() >= 2 && pts.front() == pts.back())
                  pts.pop_back();
                if (pts.size() < 3)
                  r.fail(child(p, "points"), "a stage outline needs at least 3 points");
                if (e.contains("curves"))
                  pieces = curved_pieces(r, pts, e["curves"], child(p, "curves"), {}, true);
                else
                  for (const Point &q : pts)
                    pieces.push_back({q, {}, 0});
              }
            st.segments = r.builder().add_curved_polyline(pieces, true, r.line_of(p));
            r.model().analysis.stages.push_back(st);
          });
    }

    using KeyReader = void (*)(Reader &, const json &, const std::string &);
    struct KeyEntry
    {
      const char *key;
      KeyReader   read;
    };
    // The order of this table is the order of reading (loops before seeds, the domain
    // before anything that needs its bounding box), whatever the order in the file.
    const KeyEntry top_level_keys[] = {
        {"format", read_format},
        {"version", read_version},
        {"loops", read_loops},
        {"constraints", read_constraints},
        {"seeds", read_seeds},
        {"fill_rule", read_fill_rule},
        {"materials", read_materials},
        {"boundary_conditions", read_boundary_conditions},
        {"loads", read_loads},
        {"initial_stress", read_initial_stress},
        {"stages", read_stages},
        {"h", read_h},
        {"density", read_density_points},
        {"size", read_size},
        {"options", read_options},
    };

    /// nlohmann's message without its prefix (our Location says where).
    std::string strip_nlohmann(const std::string &what)
    {
      std::string m  = what;
      const auto  br = m.find("] ");
      if (br != std::string::npos && m.rfind("[json.exception", 0) == 0)
        m = m.substr(br + 2);
      const auto colon = m.find(": ");
      if (m.rfind("parse error at line", 0) == 0 && colon != std::string::npos)
        m = m.substr(colon + 2);
      return m;
    }
    /// `text` parsed; a NonFiniteError for NaN, infinity or a number beyond a double,
    /// a ParseError with line and column for any other syntax error.
    json parse_document(const std::string &text, const std::string &source)
    {
      Location loc;
      loc.file = source;
      json doc;
      try
        {
          doc = json::parse(text);
        }
      catch (const json::parse_error &e)
        {
          // The offending token: NaN/Infinity from other writers is a NonFiniteError.
          const std::size_t at = e.byte == 0 ? 0 : std::min<std::size_t>(e.byte - 1, text.size());
          std::size_t       lo = at, hi = at;
          auto delimiter = [](char c) { return std::string(" \t\r\n,[]{}:").find(c) != std::string::npos; };
          while (lo > 0 && !delimiter(text[lo - 1]))
            --lo;
          while (hi < text.size() && !delimiter(text[hi]))
            ++hi;
          std::string token = text.substr(lo, std::min<std::size_t>(hi - lo, 40));
          std::transform(token.begin(), token.end(), token.begin(),
                         [](unsigned char c) { return std::tolower(c); });
          loc.line = line_at_byte(text, at);
          for (const char *bad : {"nan", "-nan", "infinity", "-infinity", "+infinity", "inf", "-inf", "+inf"})
            if (token == bad)
              throw NonFiniteError("JSON has no NaN or infinity; give a finite number instead of '" +
                                       text.substr(lo, hi - lo) + "'",
                                   loc);
          const std::size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
          const std::size_t column     = line_start == std::string::npos ? at + 1 : at - line_start;
          throw ParseError(
              "JSON syntax error at column " + std::to_string(column) + ": " + strip_nlohmann(e.what()), loc);
        }
      catch (const json::out_of_range &e)
        {
          // 406: a number too large for a double (it would be infinite).
          const std::string what = e.what();
          const auto        q    = what.find('\'');
          const auto        q2   = what.rfind('\'');
          const std::string token =
              q != std::string::npos && q2 > q ? what.substr(q + 1, q2 - q - 1) : std::string();
          if (!token.empty())
            {
              const auto pos = text.find(token);
              if (pos != std::string::npos)
                loc.line = line_at_byte(text, pos);
            }
          throw NonFiniteError("the number " + token + " does not fit a double (it would be infinite)", loc);
        }
      catch (const json::exception &e)
        {
          throw ParseError(strip_nlohmann(e.what()), loc);
        }
      return doc;
    }
  } // namespace

  InputModel read_json_string(const std::string &text, const std::string &source)
  {
    json   doc = parse_document(text, source);
    Reader r(text, source);
    r.index_shallow_lines();
    r.expect_object(doc, "");
    {
      std::vector<const char *> names;
      for (const KeyEntry &k : top_level_keys)
        names.push_back(k.key);
      r.check_keys_in(doc, "", names);
    }
    for (const KeyEntry &k : top_level_keys)
      if (doc.contains(k.key))
        k.read(r, doc[k.key], k.key);

    const bool has_loops       = doc.contains("loops") && !doc["loops"].empty();
    const bool has_constraints = doc.contains("constraints") && !doc["constraints"].empty();
    if (!has_loops && !has_constraints)
      r.fail("", "no geometry: give \"loops\" (closed boundaries) or \"constraints\" (polylines)", 1);

    InputModel model = std::move(r.model());
    model.domain     = r.builder().build();
    if (!model.domain.curves.empty())
      {
        // Crossing tests on the curves' polyline refinement (the straight chords alone
        // would miss a segment that crosses a bulge).
        Domain              refined = model.domain.refined();
        std::vector<Repair> ignored;
        validate_domain(refined, ValidationOptions{}, ignored);
      }
    if (const auto problem =
            check_initial_stress(model.analysis.initial_stress, model.analysis.materials, model.domain))
      {
        // Before anything is meshed or written.
        Location loc;
        loc.file  = source;
        loc.line  = r.line_of(problem->path);
        loc.where = problem->where;
        throw InputError(problem->path + ": " + problem->message, loc);
      }
    model.repairs                = r.builder().repairs();
    model.density_options.bounds = model.domain.bounding_box();
    check_density_points(model.density, model.density_options.bounds, source);
    return model;
  }

  InputModel read_json(const std::string &path)
  {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      {
        Location loc;
        loc.file = path;
        throw ParseError("cannot open the file (does it exist and is it readable?)", loc);
      }
    std::ostringstream text;
    text << in.rdbuf();
    return read_json_string(text.str(), path);
  }

  InputModel read_input(const std::string &path)
  {
    const auto  dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? std::string() : path.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".poly")
      return read_poly(path);
    if (ext == ".json")
      return read_json(path);
    if (ext == ".dxf")
      return read_dxf(path);
    Location loc;
    loc.file = path;
    throw ParseError("unsupported input file type '" + ext +
                         "': supported are .poly (Triangle), .json (afdmesh) and .dxf (CAD drawing)",
                     loc);
  }
} // namespace afd
