// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// What the sources of the Python module share: the mesh object behind afdmesh.Mesh,
// numpy views of its arrays (no copies: the Python Mesh is each view's base), and the
// checks that turn caller arrays into afdmesh's types with a clear error.
#pragma once

#include <afd/analysis/analysis.h>
#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>
#include <afd/mesher.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <string>
#include <vector>

namespace afd_python
{
  namespace py = pybind11;

  /// A finished mesh with what its outputs need: the run's report, the validated
  /// domain (curves, markers), the analysis input and the stage sets.
  struct MeshData
  {
    afd::MeshResult            result;
    afd::Domain                domain;
    afd::AnalysisInput         analysis;
    std::vector<afd::StageSet> stages;
    /// Made from another mesh by split_into_quads: the run's report (times, size
    /// conformity) is that mesh's, its quality is measured anew.
    bool split = false;
  };

  /// A read-only numpy view of `n_rows` rows of `n_cols` items of type T starting at
  /// `data`, `row_stride` bytes apart (items within a row `col_stride` apart); `base`
  /// keeps the memory alive. `n_cols` 0 makes a 1-D array.
  template <class T>
  py::array view(const void *data, std::size_t n_rows, std::size_t n_cols, std::size_t row_stride,
                 std::size_t col_stride, py::handle base)
  {
    std::vector<py::ssize_t> shape{py::ssize_t(n_rows)}, strides{py::ssize_t(row_stride)};
    if (n_cols > 0)
      {
        shape.push_back(py::ssize_t(n_cols));
        strides.push_back(py::ssize_t(col_stride));
      }
    // numpy needs a pointer even for an empty array; any aligned address will do.
    static const T empty{};
    py::array      a(py::dtype::of<T>(), shape, strides, n_rows == 0 ? &empty : data, base);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }

  /// A view of a vector<T> as an (n / n_cols, n_cols) array (1-D when n_cols is 0).
  template <class T> py::array vector_view(const std::vector<T> &v, std::size_t n_cols, py::handle base)
  {
    const std::size_t cols = n_cols == 0 ? 1 : n_cols;
    return view<T>(v.data(), v.size() / cols, n_cols, cols * sizeof(T), sizeof(T), base);
  }

  /// A numpy array that owns a copy of `v` (results computed on request).
  template <class T> py::array_t<T> copy_array(const std::vector<T> &v, std::size_t n_cols = 0)
  {
    const std::size_t        cols = n_cols == 0 ? 1 : n_cols;
    std::vector<py::ssize_t> shape{py::ssize_t(v.size() / cols)};
    if (n_cols > 0)
      shape.push_back(py::ssize_t(n_cols));
    py::array_t<T> a(shape);
    if (!v.empty())
      std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
  }

  /// Points as an (n, 2) float64 array (copied).
  py::array_t<double> points_array(const std::vector<afd::Point> &points);

  /// `object` as an (n, 2) array of finite coordinates, any real dtype, any strides.
  /// @throws TypeError (dtype), afd::InputError (shape), afd::NonFiniteError naming the row.
  std::vector<afd::Point> read_points(py::handle object, const char *name);
  /// `object` as an (n, k) array of real numbers (k in [min_cols, max_cols]), row-major.
  std::vector<double> read_real_rows(py::handle object, const char *name, std::size_t min_cols,
                                     std::size_t max_cols, std::size_t &n_cols);
  /// `object` as a 1-D array of n real numbers (n = expected unless expected is 0).
  std::vector<double> read_reals(py::handle object, const char *name, std::size_t expected);
  /// `object` as an (n, k) integer array (k in [min_cols, max_cols]), values as int64.
  std::vector<long long> read_integer_rows(py::handle object, const char *name, std::size_t min_cols,
                                           std::size_t max_cols, std::size_t &n_cols);

  /// The Python Mesh around `data`.
  py::object wrap_mesh(MeshData data);

  void init_errors(py::module_ &m);
  void init_mesh(py::module_ &m);
  void init_adaptive(py::module_ &m);
  void init_analysis(py::class_<MeshData, std::shared_ptr<MeshData>> &mesh);
} // namespace afd_python
