// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The adaptive helpers a Python finite element loop needs, on numpy arrays: the
// Zienkiewicz–Zhu recovery estimate from nodal values (error_estimators/), error →
// sizes as density points (size_from_error), nodal fields and their gradients carried
// to new points through the mesher's point locator (FieldEvaluator), and the split of
// every triangle into three quads.
//
// Cells are numbered as everywhere in afdmesh: the triangles, then the quads.

#include "bindings.h"

#include <afd/core/errors.h>
#include <afd/error_estimators/cell_mesh.h>
#include <afd/error_estimators/recovery_estimator.h>
#include <afd/error_estimators/size_from_error.h>
#include <afd/pipeline/quality.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/field_transfer.h>

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <memory>

namespace afd_python
{
  namespace
  {
    /// The cells of a Mesh, or of (points, cells) arrays with cells (c, 3) or (c, 4).
    afd::CellMesh cell_mesh(py::handle mesh)
    {
      if (py::isinstance<MeshData>(mesh))
        {
          const afd::Mesh &m = mesh.cast<const MeshData &>().result.mesh;
          return afd::make_mixed_cell_mesh(m);
        }
      if (!py::isinstance<py::tuple>(mesh) || py::len(mesh) != 2)
        throw py::type_error(
            "mesh: expected an afdmesh.Mesh or a tuple (points, cells) with points (n, 2) and "
            "cells (c, 3) triangles or (c, 4) quads");
      const py::tuple t = py::reinterpret_borrow<py::tuple>(mesh);
      afd::CellMesh   cm;
      std::size_t     k                  = 0;
      cm.points                          = read_points(t[0], "points");
      const std::vector<long long> cells = read_integer_rows(t[1], "cells", 3, 4, k);
      for (std::size_t c = 0; c < cells.size() / k; ++c)
        {
          for (std::size_t j = 0; j < k; ++j)
            {
              const long long v = cells[c * k + j];
              if (v < 0 || v >= (long long)cm.points.size())
                throw afd::InputError("cells: cell " + std::to_string(c) + " refers to point " +
                                      std::to_string(v) + ", but points has " +
                                      std::to_string(cm.points.size()) + " rows");
              cm.cell_vertices.push_back(afd::VertexId(v));
            }
          cm.cell_offsets.push_back(afd::Index(cm.cell_vertices.size()));
        }
      afd::validate_cell_mesh(cm);
      return cm;
    }

    /// Nodal values (n,) or (n, n_c) as interleaved doubles; n_components out.
    std::vector<double> nodal_values(py::handle values, std::size_t n_points, unsigned &n_components)
    {
      py::array a = py::module_::import("numpy").attr("asarray")(values);
      if (a.ndim() == 1)
        {
          n_components = 1;
          return read_reals(a, "values", n_points);
        }
      std::size_t cols = 0;
      if (a.ndim() != 2 || a.shape(0) != py::ssize_t(n_points))
        throw afd::InputError("values: expected " + std::to_string(n_points) +
                              " rows (one per node), got shape " +
                              py::str(a.attr("shape")).cast<std::string>());
      std::vector<double> v = read_real_rows(a, "values", 1, 64, cols);
      n_components          = unsigned(cols);
      return v;
    }

    py::array_t<double> shaped(const std::vector<double> &v, std::vector<py::ssize_t> shape)
    {
      py::array_t<double> a(shape);
      if (!v.empty())
        std::copy(v.begin(), v.end(), a.mutable_data());
      return a;
    }

    py::dict recovery_estimate(py::handle mesh, py::handle values, const std::string &quad_sampling,
                               const std::string &boundary)
    {
      if (py::isinstance<MeshData>(mesh))
        {
          const afd::Mesh &m = mesh.cast<const MeshData &>().result.mesh;
          if (!m.element_order.empty() || !m.quad_order.empty())
            throw afd::InputError(
                "recovery_estimate: the mesh has order-2 elements; the estimate is for nodal "
                "P1 / Q1 fields (pass (points, cells) of the corners to estimate from them)");
        }
      const afd::CellMesh  cm = cell_mesh(mesh);
      unsigned             nc = 1;
      const auto           u  = nodal_values(values, cm.n_points(), nc);
      afd::RecoveryOptions options;
      if (quad_sampling == "gauss_2x2")
        options.quad_sampling = afd::QuadSampling::gauss_2x2;
      else if (quad_sampling != "centroid")
        throw afd::OptionError("quad_sampling must be 'centroid' or 'gauss_2x2', got '" + quad_sampling +
                               "'");
      if (boundary == "own_patch")
        options.boundary = afd::BoundaryRecovery::own_patch;
      else if (boundary != "interior_patches")
        throw afd::OptionError("boundary must be 'interior_patches' or 'own_patch', got '" + boundary + "'");
      afd::ErrorEstimate e;
      {
        py::gil_scoped_release no_gil;
        e = afd::zienkiewicz_zhu_estimate(cm, u, nc, options);
      }
      py::dict out;
      out["cell_error"]   = copy_array(e.cell_error);
      out["global_error"] = e.global_error;
      out["recovered_gradient"] =
          shaped(e.recovered_gradient, {py::ssize_t(cm.n_points()), py::ssize_t(nc), py::ssize_t(2)});
      std::vector<std::uint8_t> how(e.vertex_recovery.size());
      for (std::size_t i = 0; i < how.size(); ++i)
        how[i] = std::uint8_t(e.vertex_recovery[i]);
      out["vertex_recovery"] = copy_array(how);
      return out;
    }

    py::dict size_from_error(py::handle mesh, py::handle cell_error, py::handle tolerance,
                             py::handle target_n_cells, unsigned order, const std::string &rule, double h_min,
                             double h_max, double max_refine, double max_coarsen, py::handle cell_size)
    {
      const afd::CellMesh       cm    = cell_mesh(mesh);
      const std::vector<double> error = read_reals(cell_error, "cell_error", cm.n_cells());
      afd::SizeFromErrorOptions o;
      if (rule == "zienkiewicz_zhu_1987")
        o.rule = afd::SizeRule::zienkiewicz_zhu_1987;
      else if (rule != "equidistribution")
        throw afd::OptionError("rule must be 'equidistribution' or 'zienkiewicz_zhu_1987', got '" + rule +
                               "'");
      o.order          = order;
      o.tolerance      = tolerance.is_none() ? 0.0 : tolerance.cast<double>();
      o.target_n_cells = target_n_cells.is_none() ? 0.0 : target_n_cells.cast<double>();
      o.h_min          = h_min;
      o.h_max          = h_max;
      o.max_refine     = max_refine;
      o.max_coarsen    = max_coarsen;
      afd::SizeFromErrorResult r;
      if (cell_size.is_none())
        r = afd::size_from_error(cm, error, o);
      else
        r = afd::size_from_error(error, read_reals(cell_size, "cell_size", cm.n_cells()), afd::cell_areas(cm),
                                 afd::cell_centroids(cm), o);
      py::dict out;
      out["h"] = copy_array(r.h);
      std::vector<double> density;
      for (const afd::DensityPoint &p : r.density_points)
        density.insert(density.end(), {p.point.x, p.point.y, p.h, p.weight});
      out["density"]           = copy_array(density, 4);
      out["cell_target"]       = r.cell_target;
      out["predicted_error"]   = r.predicted_error;
      out["predicted_n_cells"] = r.predicted_n_cells;
      out["target_met"]        = r.target_met;
      out["n_limited"]         = r.n_limited;
      return out;
    }

    /// An evaluator of nodal fields on one old mesh (FieldEvaluator over PointLocator).
    struct Evaluator
    {
      std::unique_ptr<afd::FieldEvaluator> evaluator;
      std::size_t                          n_vertices = 0;
    };

    std::shared_ptr<Evaluator> make_evaluator(const MeshData &d)
    {
      const afd::Mesh &m = d.result.mesh;
      if (!m.element_order.empty() || !m.quad_order.empty())
        throw afd::InputError("FieldEvaluator: the mesh has order-2 elements; nodal fields are evaluated on "
                              "linear (P1 / Q1) meshes");
      auto e        = std::make_shared<Evaluator>();
      e->n_vertices = m.n_vertices();
      py::gil_scoped_release no_gil;
      e->evaluator = std::make_unique<afd::FieldEvaluator>(m);
      return e;
    }

    py::object evaluate(const Evaluator &e, py::handle values, py::handle points, bool gradients)
    {
      unsigned                      nc = 1;
      const std::vector<double>     u  = nodal_values(values, e.n_vertices, nc);
      const std::vector<afd::Point> p  = read_points(points, "points");
      std::vector<double>           v, g;
      {
        py::gil_scoped_release no_gil;
        if (gradients)
          e.evaluator->values_and_gradients(u, p, v, g, nc);
        else
          v = e.evaluator->values(u, p, nc);
      }
      const bool               scalar = py::module_::import("numpy").attr("ndim")(values).cast<int>() == 1;
      std::vector<py::ssize_t> shape{py::ssize_t(p.size())};
      if (!scalar)
        shape.push_back(py::ssize_t(nc));
      py::array_t<double> values_out = shaped(v, shape);
      if (!gradients)
        return values_out;
      shape.push_back(2);
      return py::make_tuple(values_out, shaped(g, shape));
    }

    py::tuple locate(const Evaluator &e, py::handle points)
    {
      const std::vector<afd::Point> p = read_points(points, "points");
      std::vector<long long>        cell(p.size());
      std::vector<double>           weights(4 * p.size());
      std::vector<std::uint8_t>     inside(p.size());
      {
        py::gil_scoped_release no_gil;
        afd::TriangleId        hint = afd::invalid_index;
        for (std::size_t i = 0; i < p.size(); ++i)
          {
            const afd::CellLocation l = e.evaluator->locate(p[i], hint);
            hint                      = l.hint;
            cell[i]                   = l.cell;
            inside[i]                 = l.inside;
            for (unsigned k = 0; k < 4; ++k)
              weights[4 * i + k] = k < l.n_vertices ? l.weights[k] : 0.0;
          }
      }
      py::array_t<bool> in(py::ssize_t(p.size()));
      for (std::size_t i = 0; i < p.size(); ++i)
        in.mutable_data()[i] = inside[i] != 0;
      return py::make_tuple(copy_array(cell), shaped(weights, {py::ssize_t(p.size()), 4}), in);
    }

    py::object split_into_quads(const MeshData &d)
    {
      const afd::Mesh &m = d.result.mesh;
      if (m.n_quads() > 0 || !m.element_order.empty())
        throw afd::InputError("split_into_quads: expected a linear triangle mesh, got " +
                              std::to_string(m.n_quads()) + " quads" +
                              (m.element_order.empty() ? "" : " and order-2 triangles"));
      MeshData out;
      out.domain   = d.domain;
      out.analysis = d.analysis;
      out.result   = d.result;
      out.split    = true;
      {
        py::gil_scoped_release no_gil;
        out.result.mesh    = afd::split_into_quads(m);
        out.result.quality = afd::measure_quality(out.result.mesh);
        out.stages         = afd::compute_stage_sets(out.result.mesh, out.domain, out.analysis.stages);
      }
      return wrap_mesh(std::move(out));
    }

    template <class F> py::array_t<double> per_cell(py::handle mesh, F f)
    {
      return copy_array(f(cell_mesh(mesh)));
    }
  } // namespace

  void init_adaptive(py::module_ &m)
  {
    m.def("recovery_estimate", &recovery_estimate, py::arg("mesh"), py::arg("values"),
          py::arg("quad_sampling") = "centroid", py::arg("boundary") = "interior_patches",
          "Zienkiewicz-Zhu recovery estimate of ||grad u - grad u_h||_L2 from nodal P1/Q1 values.\n\n"
          "mesh: an afdmesh.Mesh (linear) or a tuple (points (n, 2), cells (c, 3) or (c, 4)).\n"
          "values: (n,) for a scalar field or (n, n_c) for n_c components, one row per node.\n"
          "quad_sampling: 'centroid' (superconvergent for Q1) or 'gauss_2x2'.\n"
          "boundary: 'interior_patches' (boundary nodes from their interior neighbours' patches) or "
          "'own_patch'.\n\n"
          "Returns a dict: cell_error (c,) eta_K, global_error eta = sqrt(sum eta_K^2), recovered_gradient\n"
          "(n, n_c, 2) G* at the nodes, vertex_recovery (n,) uint8 (0 own patch, 1 interior neighbours, 2 "
          "area\n"
          "average).");
    m.def(
        "size_from_error", &size_from_error, py::arg("mesh"), py::arg("cell_error"),
        py::arg("tolerance") = py::none(), py::arg("target_n_cells") = py::none(), py::arg("order") = 1,
        py::arg("rule") = "equidistribution", py::arg("h_min") = 0.0, py::arg("h_max") = 0.0,
        py::arg("max_refine") = 4.0, py::arg("max_coarsen") = 2.0, py::arg("cell_size") = py::none(),
        "New element sizes from per-cell errors, as density points for mesh(density=...).\n\n"
        "mesh: an afdmesh.Mesh or (points, cells); cell_error: (c,) eta_K >= 0.\n"
        "tolerance / target_n_cells: exactly one: the global error the new mesh should have, or the number\n"
        "of cells it should have.\n"
        "order: polynomial order p of the elements (the error density model h^p).\n"
        "rule: 'equidistribution' (every new cell the same error, Li & Bettess 1995) or\n"
        "'zienkiewicz_zhu_1987'.\n"
        "h_min, h_max: absolute clamps (0 = none); max_refine, max_coarsen: h_K / max_refine <= h' <=\n"
        "max_coarsen h_K.\n"
        "cell_size: (c,) current h_K (default: the mean edge length of each cell).\n\n"
        "Returns a dict: h (c,) new sizes, density (c, 4) rows x, y, h, w at the cell centroids,\n"
        "cell_target, predicted_error, predicted_n_cells, target_met (bool), n_limited.");
    m.def(
        "cell_areas", [](py::handle mesh) { return per_cell(mesh, afd::cell_areas); }, py::arg("mesh"),
        "Area of every cell (triangles, then quads) of a Mesh or (points, cells).");
    m.def(
        "cell_sizes", [](py::handle mesh) { return per_cell(mesh, afd::cell_sizes); }, py::arg("mesh"),
        "Mean edge length of every cell (the measure of afdmesh's h).");
    m.def(
        "cell_centroids", [](py::handle mesh) { return points_array(afd::cell_centroids(cell_mesh(mesh))); },
        py::arg("mesh"), "Centroid of every cell, (c, 2).");

    py::class_<Evaluator, std::shared_ptr<Evaluator>>(
        m, "FieldEvaluator",
        "Evaluates nodal P1/Q1 fields of one (old) mesh at any points, through afdmesh's point locator: the\n"
        "transfer of an adaptive loop. Build it once per old mesh, then call values() for each field.")
        .def(py::init(&make_evaluator), py::arg("mesh"),
             "mesh: the (linear) afdmesh.Mesh the fields live on.")
        .def(
            "values", [](const Evaluator &e, py::handle v, py::handle p) { return evaluate(e, v, p, false); },
            py::arg("values"), py::arg("points"),
            "values: (n,) or (n, n_c) nodal values on the old mesh; points: (k, 2).\n"
            "Returns the field at the points, (k,) or (k, n_c). Points outside the old mesh get the value "
            "at\n"
            "the nearest point of the mesh.")
        .def(
            "values_and_gradients",
            [](const Evaluator &e, py::handle v, py::handle p) { return evaluate(e, v, p, true); },
            py::arg("values"), py::arg("points"),
            "As values(), and the gradient: returns (values, gradients) with gradients (k, 2) or (k, n_c, "
            "2).")
        .def("locate", &locate, py::arg("points"),
             "Returns (cell (k,) int64, weights (k, 4) shape-function weights of the cell's nodes, inside "
             "(k,)\n"
             "bool): the cell containing each point (triangles, then quads), the nearest one for points "
             "outside.");
    m.def(
        "transfer",
        [](const MeshData &old_mesh, py::handle values, py::handle points, bool gradients) {
          const auto e = make_evaluator(old_mesh);
          return evaluate(*e, values, points, gradients);
        },
        py::arg("old_mesh"), py::arg("values"), py::arg("points"), py::arg("gradients") = false,
        "Nodal values of old_mesh interpolated at points (e.g. new_mesh.points): FieldEvaluator(old_mesh)\n"
        ".values(values, points), or .values_and_gradients() when gradients=True. For several fields on\n"
        "the same old mesh, build one FieldEvaluator.");
    m.def("split_into_quads", &split_into_quads, py::arg("mesh"),
          "Every triangle of a linear triangle mesh split into three quads through its edge midpoints and\n"
          "centroid: an all-quad Mesh with the same boundary, markers and regions (boundary edges split in\n"
          "two). Its report() measures the quads' quality anew; times and size conformity are the triangle\n"
          "mesh's and are left out of it.");
  }
} // namespace afd_python
