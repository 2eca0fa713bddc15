// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
#include <afd/core/errors.h>

#include <sstream>

namespace afd
{
  std::string format_point(Point p)
  {
    std::ostringstream out;
    out.precision(17);
    out << '(' << p.x << ", " << p.y << ')';
    return out.str();
  }

  std::string Location::to_string() const
  {
    std::ostringstream out;
    out.precision(17);
    bool any = false;
    auto sep = [&]() -> std::ostringstream & {
      if (any)
        out << ", ";
      any = true;
      return out;
    };
    if (!file.empty())
      {
        out << file;
        if (line >= 0)
          out << ':' << line;
        any = true;
      }
    else if (line >= 0)
      sep() << "line " << line;
    if (loop >= 0)
      sep() << "loop " << loop;
    if (segment >= 0)
      sep() << "segment " << segment;
    if (vertex >= 0)
      sep() << "vertex " << vertex;
    if (where)
      sep() << "at " << format_point(*where);
    return out.str();
  }

  Error::Error(const std::string &message)
      : std::runtime_error(message)
  {
  }

  static std::string with_location(const std::string &message, const Location &location)
  {
    const std::string where = location.to_string();
    return where.empty() ? message : where + ": " + message;
  }

  InputError::InputError(const std::string &message, Location location)
      : Error(with_location(message, location))
      , location_(std::move(location))
      , reason_(message)
  {
  }

  IntersectionError::IntersectionError(const std::string &message, Location location, int other_segment,
                                       Point crossing)
      : InputError(message, std::move(location))
      , other_segment_(other_segment)
      , crossing_(crossing)
  {
  }
} // namespace afd
