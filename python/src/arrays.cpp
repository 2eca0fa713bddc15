// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Caller arrays to afdmesh's types. Every check names the argument and, for values,
// the row: a wrong dtype is a TypeError, a wrong shape an afdmesh.InputError, a
// non-finite coordinate an afdmesh.NonFiniteError. Arrays of any strides and
// read-only arrays are read as they are (they are copied into the C++ types, never
// written), so a slice or a view needs no np.ascontiguousarray first.

#include "bindings.h"

#include <afd/core/errors.h>

#include <cmath>
#include <string>

namespace afd_python
{
  namespace
  {
    std::string shape_string(const py::array &a)
    {
      std::string s = "(";
      for (py::ssize_t d = 0; d < a.ndim(); ++d)
        s += (d ? ", " : "") + std::to_string(a.shape(d));
      return s + (a.ndim() == 1 ? ",)" : ")");
    }

    /// np.asarray(object) (no copy for arrays), refusing dtypes that are not numbers.
    py::array as_array(py::handle object, const char *name, bool integers)
    {
      py::array  a    = py::module_::import("numpy").attr("asarray")(object);
      const char kind = a.dtype().kind();
      const bool ok   = integers ? (kind == 'i' || kind == 'u') : (kind == 'i' || kind == 'u' || kind == 'f');
      if (!ok)
        throw py::type_error(std::string(name) + ": expected an array of " +
                             (integers ? "integers" : "real numbers") + ", got dtype " +
                             py::str(a.dtype()).cast<std::string>());
      return a;
    }

    /// The column count of an (n, k) array, k in [lo, hi]; a 1-D array of length k is
    /// one row when `one_row` (never for (n, 2) point lists: ambiguous).
    std::size_t columns(const py::array &a, const char *name, std::size_t lo, std::size_t hi)
    {
      const std::string want =
          lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi);
      if (a.ndim() != 2 || a.shape(1) < py::ssize_t(lo) || a.shape(1) > py::ssize_t(hi))
        throw afd::InputError(std::string(name) + ": expected an (n, " + (lo == hi ? want : "k") + ") array" +
                              (lo == hi ? "" : " with k from " + want) + ", got shape " + shape_string(a));
      return std::size_t(a.shape(1));
    }
  } // namespace

  py::array_t<double> points_array(const std::vector<afd::Point> &points)
  {
    py::array_t<double> a({py::ssize_t(points.size()), py::ssize_t(2)});
    auto                r = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        r(py::ssize_t(i), 0) = points[i].x;
        r(py::ssize_t(i), 1) = points[i].y;
      }
    return a;
  }

  std::vector<double> read_real_rows(py::handle object, const char *name, std::size_t min_cols,
                                     std::size_t max_cols, std::size_t &n_cols)
  {
    const py::array a = as_array(object, name, false);
    n_cols            = columns(a, name, min_cols, max_cols);
    // forcecast converts the dtype (a copy only when it differs); unchecked follows strides.
    const auto          d = py::array_t<double, py::array::forcecast>::ensure(a);
    const auto          r = d.unchecked<2>();
    std::vector<double> out(std::size_t(r.shape(0)) * n_cols);
    for (py::ssize_t i = 0; i < r.shape(0); ++i)
      for (std::size_t k = 0; k < n_cols; ++k)
        {
          const double v = r(i, py::ssize_t(k));
          if (!std::isfinite(v))
            {
              afd::Location loc;
              loc.vertex = int(i);
              throw afd::NonFiniteError(std::string(name) + ": row " + std::to_string(i) + ", column " +
                                            std::to_string(k) + " is " + (std::isnan(v) ? "NaN" : "infinite"),
                                        loc);
            }
          out[std::size_t(i) * n_cols + k] = v;
        }
    return out;
  }

  std::vector<afd::Point> read_points(py::handle object, const char *name)
  {
    std::size_t               n_cols = 0;
    const std::vector<double> v      = read_real_rows(object, name, 2, 2, n_cols);
    std::vector<afd::Point>   out(v.size() / 2);
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = {v[2 * i], v[2 * i + 1]};
    return out;
  }

  std::vector<double> read_reals(py::handle object, const char *name, std::size_t expected)
  {
    const py::array a = as_array(object, name, false);
    if (a.ndim() != 1 || (expected > 0 && a.shape(0) != py::ssize_t(expected)))
      throw afd::InputError(std::string(name) + ": expected a 1-D array" +
                            (expected > 0 ? " of " + std::to_string(expected) + " values" : std::string()) +
                            ", got shape " + shape_string(a));
    const auto          d = py::array_t<double, py::array::forcecast>::ensure(a);
    const auto          r = d.unchecked<1>();
    std::vector<double> out(std::size_t(r.shape(0)));
    for (py::ssize_t i = 0; i < r.shape(0); ++i)
      {
        if (!std::isfinite(r(i)))
          throw afd::NonFiniteError(std::string(name) + ": entry " + std::to_string(i) + " is not finite");
        out[std::size_t(i)] = r(i);
      }
    return out;
  }

  std::vector<long long> read_integer_rows(py::handle object, const char *name, std::size_t min_cols,
                                           std::size_t max_cols, std::size_t &n_cols)
  {
    const py::array a = as_array(object, name, true);
    n_cols            = columns(a, name, min_cols, max_cols);
    if (a.dtype().kind() == 'u' && a.dtype().itemsize() == 8)
      {
        // uint64 values above INT64_MAX would wrap when cast; refuse them by value.
        const auto d = py::array_t<unsigned long long, py::array::forcecast>::ensure(a);
        const auto r = d.unchecked<2>();
        for (py::ssize_t i = 0; i < r.shape(0); ++i)
          for (std::size_t k = 0; k < n_cols; ++k)
            if (r(i, py::ssize_t(k)) > 0x7fffffffffffffffULL)
              throw afd::InputError(std::string(name) + ": row " + std::to_string(i) + " holds " +
                                    std::to_string(r(i, py::ssize_t(k))) + ", out of range");
      }
    const auto             d = py::array_t<long long, py::array::forcecast>::ensure(a);
    const auto             r = d.unchecked<2>();
    std::vector<long long> out(std::size_t(r.shape(0)) * n_cols);
    for (py::ssize_t i = 0; i < r.shape(0); ++i)
      for (std::size_t k = 0; k < n_cols; ++k)
        out[std::size_t(i) * n_cols + k] = r(i, py::ssize_t(k));
    return out;
  }
} // namespace afd_python
