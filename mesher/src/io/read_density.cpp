// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Input: scattered density points for the size field of
// §3.1, eqs. (1)–(2).
//
// Specificities of this implementation: one point per line, "x y h" or "x y h w"
// (w is the ω_j of eq. (2)); '#' starts a comment; blank lines are skipped; commas
// are accepted as separators so that CSV exports load too. Every value is checked
// here, with its line, so that the size field never sees a bad point.

#include <afd/core/errors.h>
#include <afd/io/io.h>

#include "line_parsing.h"

#include <cmath>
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
    int                       line = 0;
    for (const io_detail::TokenLine &record : io_detail::read_token_lines(in, true, line))
      {
        const std::vector<std::string> &tokens = record.tokens;
        if (tokens.size() < 3 || tokens.size() > 4)
          throw ParseError("a density line holds 'x y h' or 'x y h w', this one has " +
                               std::to_string(tokens.size()) + " values",
                           where(record.line));
        double             v[4]     = {0, 0, 0, 0};
        static const char *names[4] = {"x", "y", "h", "w"};
        for (std::size_t k = 0; k < tokens.size(); ++k)
          {
            if (!io_detail::parse_number(tokens[k], v[k]))
              throw ParseError(std::string(names[k]) + " is not a number: '" +
                                   io_detail::printable_token(tokens[k], false) + "'",
                               where(record.line));
            if (!std::isfinite(v[k]))
              throw NonFiniteError(std::string(names[k]) + " is not finite", where(record.line));
          }
        Location loc = where(record.line);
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
