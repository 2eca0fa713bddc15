// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The analysis model file: what a solver reads to start an analysis from our output
// alone (nodes, elements with material, type and order, the interpolated boundary
// conditions and loads, initial stresses and stage sets). Format in
// docs/input-format.md, "Analysis model output".
#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <unordered_set>

namespace afd
{
  namespace
  {
    using json = nlohmann::json;

    /// The nodes, and where the mesh has curved segments the curve of each node and
    /// the curves themselves.
    void add_nodes(json &doc, const Mesh &mesh, const Domain &domain)
    {
      json nodes = json::array();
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
    }

    /// One element: type, material, nodes (corners then midside nodes) and the stages
    /// that remove or add it (−1: none). A transition element (`transition`: order 1
    /// with midside nodes on some edges) is named by its node count ("tri4", "quad6",
    /// ...) and lists the edges its midside nodes are on (`midside_edges`, edge k from
    /// corner k to k + 1), its nodes the corners then those midside nodes.
    json element_json(const char *type, int material, const VertexId *corners, const VertexId *midside, int n,
                      int removed_by, int added_by, bool transition = false)
    {
      json e;
      json nodes = json::array();
      for (int k = 0; k < n; ++k)
        nodes.push_back(corners[k]);
      json edges = json::array();
      if (midside != nullptr)
        for (int k = 0; k < n; ++k)
          if (!transition || midside[k] != invalid_index)
            {
              nodes.push_back(midside[k]);
              edges.push_back(k);
            }
      e["type"]     = transition ? std::string(n == 3 ? "tri" : "quad") + std::to_string(nodes.size()) : type;
      e["material"] = material;
      e["nodes"]    = std::move(nodes);
      if (transition)
        e["midside_edges"] = std::move(edges);
      if (removed_by >= 0)
        e["removed_by_stage"] = removed_by;
      if (added_by >= 0)
        e["added_by_stage"] = added_by;
      return e;
    }

    /// The elements: the triangles, then the quads.
    json elements_json(const Mesh &mesh, const AnalysisModel &model)
    {
      json elements = json::array();
      for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
        {
          const bool quadratic  = !mesh.element_order.empty() && mesh.element_order[t] == 2;
          const bool transition = is_transition_triangle(mesh, t);
          elements.push_back(element_json(
              quadratic ? "tri6" : "tri3", mesh.triangle_region.empty() ? 0 : mesh.triangle_region[t],
              &mesh.triangles[3 * t], quadratic || transition ? &mesh.triangle_midside[3 * t] : nullptr, 3,
              model.removed_by.empty() ? -1 : model.removed_by[t],
              model.added_by.empty() ? -1 : model.added_by[t], transition));
        }
      for (std::size_t q = 0; q < mesh.n_quads(); ++q)
        {
          const bool quadratic  = !mesh.quad_order.empty() && mesh.quad_order[q] == 2;
          const bool transition = is_transition_quad(mesh, q);
          elements.push_back(
              element_json(quadratic ? "quad8" : "quad4", mesh.quad_region.empty() ? 0 : mesh.quad_region[q],
                           &mesh.quads[4 * q], quadratic || transition ? &mesh.quad_midside[4 * q] : nullptr,
                           4, q < model.quad_removed_by.size() ? model.quad_removed_by[q] : -1,
                           q < model.quad_added_by.size() ? model.quad_added_by[q] : -1, transition));
        }
      return elements;
    }

    /// Materials, fixities, nodal forces, loaded edges and the load totals.
    void add_boundary_conditions(json &doc, const AnalysisInput &input, const AnalysisModel &model)
    {
      json materials = json::array();
      for (const MaterialSpec &m : input.materials)
        {
          materials.push_back({{"region", m.region},
                               {"name", m.name},
                               {"order", m.order},
                               {"properties", json::parse(m.properties_json)}});
          // The weights and K0 the initial stress came from, when given.
          if (m.unit_weight)
            materials.back()["unit_weight"] = *m.unit_weight;
          if (m.unit_weight_saturated)
            materials.back()["unit_weight_saturated"] = *m.unit_weight_saturated;
          if (m.k0)
            materials.back()["K0"] = *m.k0;
        }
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
    }

    /// Initial stresses (when given) and the stage sets.
    void add_stress_and_stages(json &doc, const Mesh &mesh, const AnalysisModel &model)
    {
      if (!model.element_stress.empty())
        {
          json stress = json::array();
          for (TriangleId t = 0; t < model.element_stress.size(); ++t)
            {
              // With a water table, the pore pressure beside each (total) stress.
              const bool water = !model.element_pore_pressure.empty();
              json       g     = json::array();
              for (std::size_t k = 0; k < model.gauss_stress[t].size(); ++k)
                {
                  g.push_back({{"point", {model.gauss_points[t][k].x, model.gauss_points[t][k].y}},
                               {"stress", model.gauss_stress[t][k]}});
                  if (water)
                    g.back()["pore_pressure"] = model.gauss_pore_pressure[t][k];
                }
              stress.push_back(
                  {{"element", t}, {"centroid", model.element_stress[t]}, {"gauss", std::move(g)}});
              if (water)
                stress.back()["centroid_pore_pressure"] = model.element_pore_pressure[t];
            }
          doc["initial_stress"] = {{"components", {"sxx", "syy", "sxy"}}, {"elements", std::move(stress)}};
          if (!model.element_pore_pressure.empty())
            doc["initial_stress"]["stress"] =
                "total; effective = stress + pore_pressure (compression negative)";
        }

      json stages = json::array();
      for (const StageSet &s : model.stages)
        {
          // Element numbers as in "elements": the triangles, then the quads.
          std::vector<std::size_t> cells(s.elements.begin(), s.elements.end());
          for (const Index q : s.quads)
            cells.push_back(mesh.n_triangles() + q);
          json st = {{"name", s.name},
                     {"action", s.action == StageSpec::Action::excavate ? "excavate" : "construct"},
                     {"elements", cells},
                     {"nodes", s.nodes}};
          if (s.material)
            st["material"] = *s.material;
          stages.push_back(std::move(st));
        }
      doc["stages"] = std::move(stages);
    }
  } // namespace

  void write_analysis(const Mesh &mesh, const Domain &domain, const AnalysisInput &input,
                      const AnalysisModel &model, const std::string &path)
  {
    json doc;
    doc["format"]  = "afdmesh-analysis";
    doc["version"] = 1;
    add_nodes(doc, mesh, domain);
    doc["elements"] = elements_json(mesh, model);
    add_boundary_conditions(doc, input, model);
    add_stress_and_stages(doc, mesh, model);

    std::ofstream out(path);
    if (!out)
      throw Error("cannot write the analysis model to '" + path + "'");
    out << doc.dump(1) << '\n';
    if (!out)
      throw Error("writing the analysis model to '" + path + "' failed");
  }
  void write_analysis_svg(const Mesh &mesh, const AnalysisInput &input, const AnalysisModel &model,
                          const std::string &path, double width_px)
  {
    BoundingBox box;
    for (const Point &p : mesh.points)
      box.add(p);
    const double diag   = std::max(box.diagonal(), 1e-300);
    const double margin = 0.08 * diag;
    const double scale  = width_px / (box.width() + 2 * margin);
    const double height = (box.height() + 2 * margin) * scale;
    auto         X      = [&](Point p) { return (p.x - box.lo.x + margin) * scale; };
    auto         Y      = [&](Point p) { return (box.hi.y - p.y + margin) * scale; };
    std::FILE   *f      = std::fopen(path.c_str(), "w");
    if (!f)
      throw Error("cannot write the picture to '" + path + "'");
    std::fprintf(f,
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\">\n"
                 "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                 width_px, height);
    // Elements by material.
    static const char *palette[] = {"#c6dbef", "#fdd0a2", "#c7e9c0", "#dadaeb",
                                    "#fcbba1", "#fdae6b", "#9ecae1", "#a1d99b"};
    std::map<int, int> colour;
    for (int r : mesh.triangle_region)
      colour.emplace(r, static_cast<int>(colour.size()) % 8);
    std::fprintf(f, "<g stroke=\"#555\" stroke-width=\"0.4\">\n");
    for (TriangleId t = 0; t < mesh.n_triangles(); ++t)
      {
        const int   r = mesh.triangle_region.empty() ? 0 : mesh.triangle_region[t];
        const Point a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
        std::fprintf(f, "<path d=\"M%.1f %.1fL%.1f %.1fL%.1f %.1fZ\" fill=\"%s\"/>\n", X(a), Y(a), X(b), Y(b),
                     X(c), Y(c), palette[colour[r]]);
      }
    std::fprintf(f, "</g>\n");
    // Stage outlines.
    static const char *stage_colour[] = {"#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
    for (std::size_t s = 0; s < input.stages.size(); ++s)
      {
        std::unordered_set<SegmentId> segs(input.stages[s].segments.begin(), input.stages[s].segments.end());
        std::fprintf(f, "<g stroke=\"%s\" stroke-width=\"3\" stroke-dasharray=\"8 4\">\n",
                     stage_colour[s % 5]);
        for (const BoundaryEdge &e : mesh.boundary_edges)
          if (segs.count(e.segment))
            std::fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", X(mesh.points[e.a]),
                         Y(mesh.points[e.a]), X(mesh.points[e.b]), Y(mesh.points[e.b]));
        std::fprintf(f, "</g>\n");
      }
    // Supports: a small triangle whose apex is the node, pointing along the fixed direction.
    const double sz = std::max(4.0, 0.008 * width_px);
    std::fprintf(f, "<g fill=\"#2ca02c\" stroke=\"#145214\" stroke-width=\"0.5\">\n");
    for (const NodalFixity &n : model.fixities)
      {
        const double x = X(mesh.points[n.node]), y = Y(mesh.points[n.node]);
        if (n.components & fix_y)
          std::fprintf(f, "<path d=\"M%.1f %.1fl%.1f %.1fh%.1fZ\"/>\n", x, y, -0.6 * sz, sz, 1.2 * sz);
        if (n.components & fix_x)
          std::fprintf(f, "<path d=\"M%.1f %.1fl%.1f %.1fv%.1fZ\"/>\n", x, y, -sz, -0.6 * sz, 1.2 * sz);
      }
    std::fprintf(f, "</g>\n");
    // Nodal forces as arrows, the largest 6% of the picture's diagonal.
    double f_max = 0;
    for (const Point &v : model.nodal_forces)
      f_max = std::max(f_max, norm(v));
    if (f_max > 0)
      {
        const double len = 0.06 * diag * scale / f_max;
        std::fprintf(f, "<g stroke=\"#1f77b4\" stroke-width=\"1.5\" fill=\"#1f77b4\">\n");
        for (VertexId v = 0; v < model.nodal_forces.size(); ++v)
          {
            const Point  F = model.nodal_forces[v];
            const double l = norm(F);
            if (l == 0)
              continue;
            // Arrow ends at the node; screen y points down.
            const double x1 = X(mesh.points[v]), y1 = Y(mesh.points[v]);
            const double dx = F.x * len, dy = -F.y * len, x0 = x1 - dx, y0 = y1 - dy;
            const double ux = dx / (l * len), uy = dy / (l * len), hs = std::min(6.0, 0.4 * l * len);
            std::fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", x0, y0, x1, y1);
            std::fprintf(f, "<path d=\"M%.1f %.1fL%.1f %.1fL%.1f %.1fZ\"/>\n", x1, y1,
                         x1 - hs * ux - 0.5 * hs * uy, y1 - hs * uy + 0.5 * hs * ux,
                         x1 - hs * ux + 0.5 * hs * uy, y1 - hs * uy - 0.5 * hs * ux);
          }
        std::fprintf(f, "</g>\n");
      }
    // Legend: materials and stages (names escaped for XML).
    auto escape = [](const std::string &in) {
      std::string out;
      for (char c : in)
        out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
      return out;
    };
    double ly = 18;
    for (const auto &[r, c] : colour)
      {
        std::string name = "region " + std::to_string(r);
        for (const MaterialSpec &m : input.materials)
          if (m.region == r && !m.name.empty())
            name = m.name;
        std::fprintf(f,
                     "<rect x=\"8\" y=\"%.0f\" width=\"14\" height=\"14\" fill=\"%s\" stroke=\"#555\"/>"
                     "<text x=\"28\" y=\"%.0f\" font-family=\"sans-serif\" font-size=\"13\">%s</text>\n",
                     ly - 11, palette[c], ly, escape(name).c_str());
        ly += 18;
      }
    for (std::size_t s = 0; s < input.stages.size(); ++s, ly += 18)
      std::fprintf(f,
                   "<line x1=\"8\" y1=\"%.0f\" x2=\"22\" y2=\"%.0f\" stroke=\"%s\" stroke-width=\"3\" "
                   "stroke-dasharray=\"4 2\"/><text x=\"28\" y=\"%.0f\" font-family=\"sans-serif\" "
                   "font-size=\"13\">stage %zu: %s</text>\n",
                   ly - 4, ly - 4, stage_colour[s % 5], ly, s, escape(input.stages[s].name).c_str());
    std::fprintf(f, "</svg>\n");
    if (std::fclose(f) != 0)
      throw Error("writing the picture to '" + path + "' failed");
  }
} // namespace afd
