// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file derived_size.cpp
/// The size fields made from another one (derived_size.h).
#include <afd/core/errors.h>
#include <afd/sizing/derived_size.h>

#include <cmath>
#include <sstream>

namespace afd
{
  double CanonicalSizeField::h(Point q) const
  {
    const Point  p = frame_.to_input(q);
    const double h = input_.h(p);
    if (!(std::isfinite(h) && h > 0.0))
      {
        Location where;
        where.file  = source_;
        where.where = p;
        std::ostringstream out;
        out.precision(17);
        out << "the size field returned h = " << h << " at " << format_point(p)
            << "; h must be positive and finite";
        throw SizeFieldError(out.str(), where);
      }
    return frame_.length_to_canonical(h);
  }
} // namespace afd
