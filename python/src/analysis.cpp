// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Mesh.analysis(): the analysis model of the input (§2, §7: materials, fixities, loads,
// initial stresses, stages) interpolated onto the mesh, as numpy arrays per node, edge
// and cell (cells numbered triangles first, then quads, as in afd::AnalysisModel).

#include "bindings.h"

#include <afd/analysis/analysis.h>

#include <pybind11/stl.h>

#include <cstdint>

namespace afd_python
{
  namespace
  {
    py::array_t<double> pairs(const std::vector<afd::Point> &p)
    {
      return points_array(p);
    }

    py::array_t<double> triples(const std::vector<std::array<double, 3>> &v)
    {
      py::array_t<double> a({py::ssize_t(v.size()), py::ssize_t(3)});
      auto                r = a.mutable_unchecked<2>();
      for (std::size_t i = 0; i < v.size(); ++i)
        for (int k = 0; k < 3; ++k)
          r(py::ssize_t(i), k) = v[i][std::size_t(k)];
      return a;
    }

    py::dict analysis_dict(const MeshData &d)
    {
      const afd::Mesh         &mesh = d.result.mesh;
      const afd::AnalysisModel am   = afd::interpolate_analysis(mesh, d.domain, d.analysis);
      py::dict                 out;

      // Materials: the region of each cell (its material id) and the specs.
      std::vector<int> cell_region(mesh.triangle_region);
      cell_region.resize(mesh.n_triangles(), 0);
      cell_region.insert(cell_region.end(), mesh.quad_region.begin(), mesh.quad_region.end());
      cell_region.resize(mesh.n_triangles() + mesh.n_quads(), 0);
      out["cell_region"] = copy_array(cell_region);
      std::vector<int> order(mesh.n_triangles() + mesh.n_quads(), 1);
      for (std::size_t c = 0; c < order.size(); ++c)
        order[c] = d.analysis.order_of(cell_region[c]);
      out["cell_order"] = copy_array(order);
      py::object json   = py::module_::import("json");
      py::list   materials;
      for (const afd::MaterialSpec &m : d.analysis.materials)
        {
          py::dict e;
          e["region"]     = m.region;
          e["name"]       = m.name;
          e["order"]      = m.order;
          e["properties"] = json.attr("loads")(m.properties_json);
          // Geostatic stress from the materials: None where not given.
          auto optional = [](const std::optional<double> &v) {
            return v ? py::object(py::float_(*v)) : py::none();
          };
          e["unit_weight"]           = optional(m.unit_weight);
          e["unit_weight_saturated"] = optional(m.unit_weight_saturated);
          e["K0"]                    = optional(m.k0);
          materials.append(e);
        }
      out["materials"] = materials;

      // Fixities, one per node.
      std::vector<afd::VertexId> fix_node;
      std::vector<std::uint8_t>  fix_components;
      std::vector<afd::Point>    fix_value;
      for (const afd::NodalFixity &f : am.fixities)
        {
          fix_node.push_back(f.node);
          fix_components.push_back(f.components);
          fix_value.push_back(f.value);
        }
      out["fixed_nodes"]      = copy_array(fix_node);
      out["fixed_components"] = copy_array(fix_components);
      out["fixed_values"]     = pairs(fix_value);

      // Loads: nodal forces per node, the loaded edges.
      out["nodal_forces"] = pairs(am.nodal_forces);
      std::vector<long long>  edge_nodes;
      std::vector<int>        edge_marker;
      std::vector<double>     edge_length;
      std::vector<afd::Point> traction_a, traction_b;
      for (const afd::LoadedEdge &e : am.loaded_edges)
        {
          for (std::size_t k = 0; k < 3; ++k)
            edge_nodes.push_back(k < e.nodes.size() ? (long long)e.nodes[k] : -1);
          edge_marker.push_back(e.marker);
          edge_length.push_back(e.length);
          traction_a.push_back(e.traction_a);
          traction_b.push_back(e.traction_b);
        }
      out["loaded_edge_nodes"]      = copy_array(edge_nodes, 3);
      out["loaded_edge_markers"]    = copy_array(edge_marker);
      out["loaded_edge_lengths"]    = copy_array(edge_length);
      out["loaded_edge_traction_a"] = pairs(traction_a);
      out["loaded_edge_traction_b"] = pairs(traction_b);
      out["distributed_total"]      = py::make_tuple(am.distributed_total.x, am.distributed_total.y);
      out["point_total"]            = py::make_tuple(am.point_total.x, am.point_total.y);
      out["nodal_total"]            = py::make_tuple(am.nodal_total.x, am.nodal_total.y);

      // Initial stresses per cell and per integration point (flattened with offsets).
      out["cell_stress"] = triples(am.element_stress);
      std::vector<std::array<double, 3>> gauss_stress;
      std::vector<afd::Point>            gauss_points;
      std::vector<long long>             offsets{0};
      for (std::size_t c = 0; c < am.gauss_stress.size(); ++c)
        {
          gauss_stress.insert(gauss_stress.end(), am.gauss_stress[c].begin(), am.gauss_stress[c].end());
          if (c < am.gauss_points.size())
            gauss_points.insert(gauss_points.end(), am.gauss_points[c].begin(), am.gauss_points[c].end());
          offsets.push_back((long long)gauss_stress.size());
        }
      out["gauss_offsets"] = copy_array(offsets);
      out["gauss_points"]  = pairs(gauss_points);
      out["gauss_stress"]  = triples(gauss_stress);
      // Pore pressures at the same points, with a water table (else empty arrays).
      std::vector<double> gauss_pore;
      for (const std::vector<double> &u : am.gauss_pore_pressure)
        gauss_pore.insert(gauss_pore.end(), u.begin(), u.end());
      out["cell_pore_pressure"]  = copy_array(am.element_pore_pressure);
      out["gauss_pore_pressure"] = copy_array(gauss_pore);

      // Stages: per cell the stage that removes / adds it (-1 if none), and the sets.
      std::vector<int> removed(am.removed_by), added(am.added_by);
      removed.resize(mesh.n_triangles(), -1);
      added.resize(mesh.n_triangles(), -1);
      std::vector<int> quad_removed(am.quad_removed_by), quad_added(am.quad_added_by);
      quad_removed.resize(mesh.n_quads(), -1);
      quad_added.resize(mesh.n_quads(), -1);
      removed.insert(removed.end(), quad_removed.begin(), quad_removed.end());
      added.insert(added.end(), quad_added.begin(), quad_added.end());
      out["cell_removed_by"] = copy_array(removed);
      out["cell_added_by"]   = copy_array(added);
      py::list stages;
      for (const afd::StageSet &s : am.stages)
        {
          py::dict e;
          e["name"]      = s.name;
          e["action"]    = s.action == afd::StageSpec::Action::excavate ? "excavate" : "construct";
          e["triangles"] = copy_array(s.elements);
          e["quads"]     = copy_array(s.quads);
          e["nodes"]     = copy_array(s.nodes);
          e["material"]  = s.material ? py::object(py::int_(*s.material)) : py::none();
          stages.append(e);
        }
      out["stages"] = stages;
      return out;
    }
  } // namespace

  void init_analysis(py::class_<MeshData, std::shared_ptr<MeshData>> &mesh)
  {
    mesh.def(
        "analysis", &analysis_dict,
        "The analysis model of the input interpolated onto this mesh, as afdmesh --analysis computes it,\n"
        "as a dict of numpy arrays (cells are the triangles, then the quads):\n\n"
        "- cell_region, cell_order (c,): material (region id) and element order of each cell;\n"
        "  materials: list of {region, name, order, properties (dict), unit_weight,\n"
        "  unit_weight_saturated, K0 (None where not given)};\n"
        "- fixed_nodes (k,) uint32, fixed_components (k,) uint8 (1 = x, 2 = y, 3 = both),\n"
        "  fixed_values (k, 2): the prescribed displacements, one row per constrained node;\n"
        "- nodal_forces (n, 2): consistent nodal forces of every load, per node;\n"
        "  loaded_edge_nodes (e, 3) (ends, then the midside node or -1), loaded_edge_markers (e,),\n"
        "  loaded_edge_lengths (e,), loaded_edge_traction_a / _b (e, 2);\n"
        "  distributed_total, point_total, nodal_total: (x, y) totals (the last equals the sum of the\n"
        "  first two);\n"
        "- cell_stress (c, 3): initial sigma_xx, sigma_yy, sigma_xy at each centroid (empty without\n"
        "  initial stress); gauss_points (g, 2), gauss_stress (g, 3) with gauss_offsets (c + 1,): the\n"
        "  integration points of cell c are rows gauss_offsets[c]:gauss_offsets[c + 1]; the stresses\n"
        "  are total; with a water table cell_pore_pressure (c,) and gauss_pore_pressure (g,) hold\n"
        "  the pore pressure u (positive; effective stress = stress + u), else they are empty;\n"
        "- cell_removed_by, cell_added_by (c,): the stage that excavates / constructs each cell, -1 if\n"
        "  none; stages: list of {name, action, triangles, quads, nodes, material}.\n\n"
        "Raises InputError when a fixity's or load's marker has no mesh edge or its point lies outside.");
  }
} // namespace afd_python
