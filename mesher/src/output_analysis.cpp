// The analysis model file: what a solver reads to start an analysis from our output
// alone (nodes, elements with material, type and order, the interpolated boundary
// conditions and loads, initial stresses and stage sets). Format in
// docs/input-format.md, "Analysis model output".
#include <afd/analysis.h>
#include <afd/errors.h>

#include <nlohmann/json.hpp>

#include <fstream>

namespace afd
{
  void write_analysis(const Mesh          &mesh,
                      const Domain        &domain,
                      const AnalysisInput &input,
                      const AnalysisModel &model,
                      const std::string   &path)
  {
    using json = nlohmann::json;
    json doc;
    doc["format"]  = "afdmesh-analysis";
    doc["version"] = 1;
    json nodes     = json::array();
    for (const Point &p : mesh.points)
      nodes.push_back({p.x, p.y});
    doc["nodes"] = std::move(nodes);
    if (!mesh.vertex_curve.empty())
      {
        json vc = json::array();
        for (Index c : mesh.vertex_curve)
          vc.push_back(c == invalid_index ? -1 : static_cast<long long>(c));
        doc["node_curve"] = std::move(vc);
        json curves       = json::array();
        for (const Curve &c : domain.curves)
          {
            json j;
            if (c.kind() == Curve::Kind::arc)
              {
                j["type"]        = "arc";
                j["centre"]      = {c.centre().x, c.centre().y};
                j["radius"]      = c.radius();
                j["start_angle"] = c.start_angle();
                j["sweep"]       = c.sweep();
              }
            else
              {
                j["type"] = "spline";
                json pts  = json::array();
                for (const Point &p : c.through())
                  pts.push_back({p.x, p.y});
                j["through"] = std::move(pts);
              }
            j["length"] = c.length();
            curves.push_back(std::move(j));
          }
        doc["curves"] = std::move(curves);
      }
    json elements = json::array();
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        json e;
        const bool quadratic = !mesh.element_order.empty() && mesh.element_order[t] == 2;
        e["type"]     = quadratic ? "tri6" : "tri3";
        e["material"] = mesh.triangle_region.empty() ? 0 : mesh.triangle_region[t];
        json n        = json::array();
        for (int k = 0; k < 3; ++k)
          n.push_back(mesh.triangles[3 * t + k]);
        if (quadratic)
          for (int k = 0; k < 3; ++k)
            n.push_back(mesh.triangle_midside[3 * t + k]);
        e["nodes"] = std::move(n);
        if (!model.removed_by.empty() && model.removed_by[t] >= 0)
          e["removed_by_stage"] = model.removed_by[t];
        if (!model.added_by.empty() && model.added_by[t] >= 0)
          e["added_by_stage"] = model.added_by[t];
        elements.push_back(std::move(e));
      }
    for (std::size_t q = 0; q < mesh.n_quads(); ++q)
      {
        json       e;
        const bool quadratic = !mesh.quad_order.empty() && mesh.quad_order[q] == 2;
        e["type"]            = quadratic ? "quad8" : "quad4";
        e["material"]        = mesh.quad_region.empty() ? 0 : mesh.quad_region[q];
        json n               = json::array();
        for (int k = 0; k < 4; ++k)
          n.push_back(mesh.quads[4 * q + k]);
        if (quadratic)
          for (int k = 0; k < 4; ++k)
            n.push_back(mesh.quad_midside[4 * q + k]);
        e["nodes"] = std::move(n);
        elements.push_back(std::move(e));
      }
    doc["elements"] = std::move(elements);

    json materials = json::array();
    for (const MaterialSpec &m : input.materials)
      materials.push_back({{"region", m.region},
                           {"name", m.name},
                           {"order", m.order},
                           {"properties", json::parse(m.properties_json)}});
    doc["materials"] = std::move(materials);

    json fixities = json::array();
    for (const NodalFixity &f : model.fixities)
      fixities.push_back({{"node", f.node},
                          {"x", (f.components & fix_x) != 0},
                          {"y", (f.components & fix_y) != 0},
                          {"value", {f.value.x, f.value.y}}});
    doc["fixities"] = std::move(fixities);

    json forces = json::array();
    for (VertexId v = 0; v < model.nodal_forces.size(); ++v)
      if (model.nodal_forces[v].x != 0.0 || model.nodal_forces[v].y != 0.0)
        forces.push_back({v, model.nodal_forces[v].x, model.nodal_forces[v].y});
    doc["nodal_forces"] = std::move(forces);

    json edges = json::array();
    for (const LoadedEdge &e : model.loaded_edges)
      edges.push_back({{"marker", e.marker},
                       {"nodes", e.nodes},
                       {"length", e.length},
                       {"traction", {{e.traction_a.x, e.traction_a.y}, {e.traction_b.x, e.traction_b.y}}}});
    doc["loaded_edges"] = std::move(edges);
    doc["totals"]       = {{"distributed", {model.distributed_total.x, model.distributed_total.y}},
                           {"point", {model.point_total.x, model.point_total.y}},
                           {"nodal_sum", {model.nodal_total.x, model.nodal_total.y}}};

    if (!model.element_stress.empty())
      {
        json stress = json::array();
        for (TriangleId t = 0; t < model.element_stress.size(); ++t)
          {
            json g = json::array();
            for (std::size_t k = 0; k < model.gauss_stress[t].size(); ++k)
              g.push_back({{"point", {model.gauss_points[t][k].x, model.gauss_points[t][k].y}},
                           {"stress", model.gauss_stress[t][k]}});
            stress.push_back({{"element", t}, {"centroid", model.element_stress[t]}, {"gauss", std::move(g)}});
          }
        doc["initial_stress"] = {{"components", {"sxx", "syy", "sxy"}}, {"elements", std::move(stress)}};
      }

    json stages = json::array();
    for (const StageSet &s : model.stages)
      stages.push_back({{"name", s.name},
                        {"action", s.action == StageSpec::Action::excavate ? "excavate" : "construct"},
                        {"elements", s.elements},
                        {"nodes", s.nodes}});
    doc["stages"] = std::move(stages);

    std::ofstream out(path);
    if (!out)
      throw Error("cannot write the analysis model to '" + path + "'");
    out << doc.dump(1) << '\n';
    if (!out)
      throw Error("writing the analysis model to '" + path + "' failed");
  }
} // namespace afd
