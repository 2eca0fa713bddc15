// Input: scattered density points for the size field of
// §3.1, eqs. (1)–(2).
//
// Specificities of this implementation: one point per line, "x y h" or "x y h w"
// (w is the ω_j of eq. (2)); '#' starts a comment; blank lines are skipped; commas
// are accepted as separators so that CSV exports load too. Every value is checked
// here, with its line, so that the size field never sees a bad point.

#include <afd/core/errors.h>
#include <afd/io/io.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

namespace afd
{
  std::vector<DensityPoint> read_density(const std::string &path)
  {
    auto where = [&](int line) {
      Location loc;
      loc.file = path;
      loc.line = line;
      return loc;
    };
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw ParseError("cannot open the density file (does it exist and is it readable?)", where(-1));

    std::vector<DensityPoint> points;
    std::string               text;
    int                       line = 0;
    while (std::getline(in, text))
      {
        ++line;
        const auto hash = text.find('#');
        if (hash != std::string::npos)
          text.resize(hash);
        std::vector<std::string> tokens;
        std::size_t              i      = 0;
        auto                     is_sep = [](char c) {
          return c == ' ' || c == '\t' || c == '\r' || c == ',' || c == '\v' || c == '\f';
        };
        while (i < text.size())
          {
            while (i < text.size() && is_sep(text[i]))
              ++i;
            const std::size_t start = i;
            while (i < text.size() && !is_sep(text[i]))
              ++i;
            if (i > start)
              tokens.push_back(text.substr(start, i - start));
          }
        if (tokens.empty())
          continue;
        if (tokens.size() < 3 || tokens.size() > 4)
          throw ParseError("a density line holds 'x y h' or 'x y h w', this one has " +
                               std::to_string(tokens.size()) + " values",
                           where(line));
        double             v[4]     = {0, 0, 0, 0};
        static const char *names[4] = {"x", "y", "h", "w"};
        for (std::size_t k = 0; k < tokens.size(); ++k)
          {
            char *end = nullptr;
            v[k]      = std::strtod(tokens[k].c_str(), &end);
            if (end == tokens[k].c_str() || *end != '\0')
              {
                std::string shown = tokens[k].substr(0, 40);
                for (char &c : shown)
                  if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) >= 127)
                    c = '?';
                throw ParseError(std::string(names[k]) + " is not a number: '" + shown + "'", where(line));
              }
            if (!std::isfinite(v[k]))
              throw NonFiniteError(std::string(names[k]) + " is not finite", where(line));
          }
        Location loc = where(line);
        loc.where    = Point{v[0], v[1]};
        if (v[2] <= 0.0)
          throw SizeFieldError("the element size h must be positive, got " + tokens[2], loc);
        // eq. (2) divides by (1 + ω): ω ≤ −1 would give an infinite or negative weight.
        if (v[3] <= -1.0)
          throw SizeFieldError(
              "the weight w must be greater than -1 (eq. (2) divides by 1 + w), got " + tokens[3], loc);
        points.push_back({{v[0], v[1]}, v[2], v[3]});
      }
    if (points.empty())
      throw ParseError("the density file holds no point (expected lines 'x y h [w]')", where(line));
    return points;
  }
} // namespace afd
