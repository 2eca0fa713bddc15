// Stage 7 of Figure 1, output side: the JSON report of one meshing run.
//
// Specificities of this implementation: every f_T statistic (eq. (8)) is given with
// the equivalent angle range the paper quotes ("60° ± 12.4°" for 0.376, §6), so a
// report reads like the paper's Table 1; times are per stage of Figure 1.

#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/pipeline/quality.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace afd
{
  namespace
  {
    using json = nlohmann::json;

    /// A shape factor with the angle range it stands for (n = 3 triangles, 4 quads).
    json factor(double f, int n_angles)
    {
      const double ideal = n_angles == 3 ? 60.0 : 90.0;
      const double delta = equivalent_angle_deviation_deg(f, n_angles);
      char         range[64];
      std::snprintf(range, sizeof range, "%.0f\xC2\xB0 \xC2\xB1 %.1f\xC2\xB0", ideal, delta);
      return {{"value", f}, {"angle_deviation_deg", delta}, {"angle_range", range}};
    }

    json stats(const QualityStats &s, int n_angles)
    {
      return {{"n", s.n},
              {"min", factor(s.min, n_angles)},
              {"mean", factor(s.mean, n_angles)},
              {"max", factor(s.max, n_angles)}};
    }

    /// Distinct region ids over triangles and quads.
    std::size_t regions_of(const Mesh &mesh)
    {
      std::vector<int> ids(mesh.triangle_region.begin(), mesh.triangle_region.end());
      ids.insert(ids.end(), mesh.quad_region.begin(), mesh.quad_region.end());
      std::sort(ids.begin(), ids.end());
      return static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
    }
  } // namespace

  void write_report(const MeshResult &result, const std::string &path)
  {
    const Mesh                &mesh = result.mesh;
    std::map<int, std::size_t> per_region;
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      ++per_region[t < mesh.triangle_region.size() ? mesh.triangle_region[t] : 0];
    json regions = json::object();
    for (const auto &[id, n] : per_region)
      regions[std::to_string(id)] = n;

    json report;
    report["counts"] = {{"vertices", mesh.n_vertices()},
                        {"triangles", mesh.n_triangles()},
                        {"boundary_nodes", result.n_boundary_nodes},
                        {"interior_nodes", result.n_interior_nodes},
                        {"boundary_edges", mesh.boundary_edges.size()},
                        {"regions", regions_of(mesh)},
                        {"triangles_per_region", regions}};

    const QualityReport &q              = result.quality;
    json                 histogram_bins = json::array(), angle_bins = json::array();
    for (std::size_t b = 0; b < q.histogram.size(); ++b)
      {
        char label[32];
        if (b + 1 < q.histogram.size())
          std::snprintf(label, sizeof label, "[%.1f, %.1f)", b / 10.0, (b + 1) / 10.0);
        else
          std::snprintf(label, sizeof label, "[%.1f, inf)", b / 10.0);
        histogram_bins.push_back({{"range", label}, {"count", q.histogram[b]}});
      }
    for (std::size_t b = 0; b < q.min_angle_histogram.size(); ++b)
      {
        char label[32];
        std::snprintf(label, sizeof label, "[%zu, %zu)", 10 * b, 10 * (b + 1));
        angle_bins.push_back({{"range_deg", label}, {"count", q.min_angle_histogram[b]}});
      }
    report["quality"]         = {{"f_T", stats(q.triangles, 3)},
                                 {"min_angle_deg", q.min_angle_deg},
                                 {"max_angle_deg", q.max_angle_deg},
                                 {"f_T_histogram", histogram_bins},
                                 {"min_angle_histogram", angle_bins}};
    report["counts"]["quads"] = mesh.n_quads();
    if (q.quads.n > 0)
      {
        report["quality"]["f_Q"]                = stats(q.quads, 4);
        report["quality"]["quad_min_angle_deg"] = q.quad_min_angle_deg;
        report["quality"]["quad_max_angle_deg"] = q.quad_max_angle_deg;
        json dev_bins                           = json::array();
        for (std::size_t b = 0; b < q.quad_deviation_histogram.size(); ++b)
          {
            char label[32];
            if (b + 1 < q.quad_deviation_histogram.size())
              std::snprintf(label, sizeof label, "[%zu, %zu)", 15 * b, 15 * (b + 1));
            else
              std::snprintf(label, sizeof label, "[%zu, inf)", 15 * b);
            dev_bins.push_back({{"range_deg", label}, {"count", q.quad_deviation_histogram[b]}});
          }
        report["quality"]["quad_max_deviation_histogram"] = dev_bins;
        std::map<int, std::size_t> quads_per_region;
        for (std::size_t k = 0; k < mesh.n_quads(); ++k)
          ++quads_per_region[k < mesh.quad_region.size() ? mesh.quad_region[k] : 0];
        json qr = json::object();
        for (const auto &[id, n] : quads_per_region)
          qr[std::to_string(id)] = n;
        report["counts"]["quads_per_region"] = qr;
        const QuadReport &c                  = result.quads;
        report["quads"]                      = {{"candidates", c.n_candidates},
                                                {"greedy_pairs", c.n_greedy},
                                                {"augmentations", c.n_augmentations},
                                                {"merged_pairs", c.n_merged},
                                                {"patches", c.n_patches},
                                                {"split_triangles", c.n_split_triangles},
                                                {"split_quads", c.n_split_quads},
                                                {"bisected_triangles", c.n_bisected},
                                                {"smoothing_iterations", c.smoothing.iterations}};
      }

    const SizeConformity &c   = result.conformity;
    report["size_conformity"] = {{"n_edges", c.n_edges},
                                 {"median", c.median},
                                 {"p05", c.p05},
                                 {"p95", c.p95},
                                 {"share_in_range", c.share_in_range},
                                 {"range", {0.7, 1.4}}};

    const SmoothingReport &s = result.smoothing;
    report["smoothing"]      = {{"iterations", s.iterations},
                                {"last_max_move", s.last_max_move},
                                {"flips", s.n_flips},
                                {"rejected", s.n_rejected}};

    json repairs = json::array();
    for (const Repair &r : result.repairs)
      repairs.push_back(r.what);
    report["repairs"] = repairs;

    const StageTimes &t            = result.times;
    report["times_s"]              = {{"validation", t.validation},
                                      {"boundary_nodes", t.boundary_nodes},
                                      {"boundary_triangulation", t.boundary_triangulation},
                                      {"interior_nodes", t.interior_nodes},
                                      {"triangulation", t.triangulation},
                                      {"smoothing", t.smoothing},
                                      {"quality", t.quality},
                                      {"quads", t.quads},
                                      {"total", t.total}};
    report["triangles_per_second"] = t.total > 0 ? static_cast<double>(mesh.n_triangles()) / t.total : 0.0;

    std::ofstream out(path, std::ios::binary);
    Location      loc;
    loc.file = path;
    if (!out)
      throw OptionError("cannot open the report file for writing (does the directory exist?)", loc);
    // Non-finite values (an empty mesh's statistics) are written as null, never as NaN.
    out << report.dump(2) << '\n';
    out.close();
    if (!out)
      throw OptionError("writing the report file failed (disk full?)", loc);
  }
} // namespace afd
