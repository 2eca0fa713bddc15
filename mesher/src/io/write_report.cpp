// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Output: the JSON report of one meshing run.
//
// Specificities of this implementation: every f_T statistic (eq. (8)) is given with
// the equivalent angle range the paper quotes ("60° ± 12.4°" for 0.376, §6), so a
// report reads like the paper's Table 1; times are per stage of Figure 1.

#include "io/output.h"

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

    /// Elements per region id, as a JSON object keyed by the id.
    json per_region(const std::vector<int> &region_of_element)
    {
      std::map<int, std::size_t> count;
      for (int r : region_of_element)
        ++count[r];
      json out = json::object();
      for (const auto &[id, n] : count)
        out[std::to_string(id)] = n;
      return out;
    }

    /// A bin's label "[lo, hi)", or "[lo, inf)" for an open last bin, with `decimals`
    /// digits after the point.
    std::string range_label(double lo, double hi, bool open, int decimals)
    {
      char label[64];
      if (open)
        std::snprintf(label, sizeof label, "[%.*f, inf)", decimals, lo);
      else
        std::snprintf(label, sizeof label, "[%.*f, %.*f)", decimals, lo, decimals, hi);
      return std::string(label);
    }

    /// Histogram bins as {label key: "[lo, hi)", "count": n}; the last bin is open.
    template <class Counts, class Label> json histogram(const Counts &counts, const char *key, Label label)
    {
      json bins = json::array();
      for (std::size_t b = 0; b < counts.size(); ++b)
        bins.push_back({{key, label(b, b + 1 == counts.size())}, {"count", counts[b]}});
      return bins;
    }

    /// Counts of vertices, elements, nodes and edges, triangles per region.
    json counts_json(const MeshResult &result)
    {
      const Mesh      &mesh = result.mesh;
      std::vector<int> triangle_regions(mesh.n_triangles());
      for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
        triangle_regions[t] = io_detail::region_of_triangle(mesh, t);
      json counts     = {{"vertices", mesh.n_vertices()},
                         {"triangles", mesh.n_triangles()},
                         {"boundary_nodes", result.n_boundary_nodes},
                         {"gap_segments", result.n_gap_segments},
                         {"gap_nodes", result.n_gap_nodes},
                         {"gap_nodes_refused", result.n_gap_nodes_refused},
                         {"interior_nodes", result.n_interior_nodes},
                         {"boundary_edges", mesh.boundary_edges.size()},
                         {"regions", regions_of(mesh)},
                         {"triangles_per_region", per_region(triangle_regions)}};
      counts["quads"] = mesh.n_quads();
      return counts;
    }

    /// The triangles' shape factors, angles and histograms.
    json triangle_quality_json(const QualityReport &q)
    {
      const json f_t    = histogram(q.histogram, "range", [](std::size_t b, bool last) {
        return range_label(b / 10.0, (b + 1) / 10.0, last, 1);
      });
      const json angles = histogram(q.min_angle_histogram, "range_deg", [](std::size_t b, bool) {
        return range_label(10.0 * b, 10.0 * (b + 1), false, 0);
      });
      return {{"f_T", stats(q.triangles, 3)},
              {"min_angle_deg", q.min_angle_deg},
              {"max_angle_deg", q.max_angle_deg},
              {"f_T_histogram", f_t},
              {"min_angle_histogram", angles}};
    }

    /// The quads' quality (into report["quality"]), counts per region and the
    /// recombination's counts.
    void add_quads(json &report, const MeshResult &result)
    {
      const Mesh          &mesh               = result.mesh;
      const QualityReport &q                  = result.quality;
      report["quality"]["f_Q"]                = stats(q.quads, 4);
      report["quality"]["quad_min_angle_deg"] = q.quad_min_angle_deg;
      report["quality"]["quad_max_angle_deg"] = q.quad_max_angle_deg;
      report["quality"]["quad_max_deviation_histogram"] =
          histogram(q.quad_deviation_histogram, "range_deg",
                    [](std::size_t b, bool last) { return range_label(15.0 * b, 15.0 * (b + 1), last, 0); });
      std::vector<int> quad_regions(mesh.n_quads());
      for (std::size_t k = 0; k < mesh.n_quads(); ++k)
        quad_regions[k] = io_detail::region_of_quad(mesh, k);
      report["counts"]["quads_per_region"] = per_region(quad_regions);
      const QuadReport &c                  = result.quads;
      report["quads"]                      = {{"candidates", c.n_candidates},
                                              {"greedy_pairs", c.n_greedy},
                                              {"augmentations", c.n_augmentations},
                                              {"merged_pairs", c.n_merged},
                                              {"patches", c.n_patches},
                                              {"split_triangles", c.n_split_triangles},
                                              {"split_quads", c.n_split_quads},
                                              {"bisected_triangles", c.n_bisected},
                                              {"midpoints_on_chord", c.n_midpoints_on_chord},
                                              {"chord_offset", c.chord_offset},
                                              {"smoothing_iterations", c.smoothing.iterations}};
    }

    /// Seconds per stage of Figure 1, in the order they run.
    json times_json(const StageTimes &t)
    {
      const std::pair<const char *, double> times[] = {{"validation", t.validation},
                                                       {"boundary_nodes", t.boundary_nodes},
                                                       {"boundary_triangulation", t.boundary_triangulation},
                                                       {"interior_nodes", t.interior_nodes},
                                                       {"triangulation", t.triangulation},
                                                       {"smoothing", t.smoothing},
                                                       {"quality", t.quality},
                                                       {"quads", t.quads},
                                                       {"cuts", t.cuts},
                                                       {"parts", t.parts},
                                                       {"total", t.total}};
      json                                  out     = json::object();
      for (const auto &[name, seconds] : times)
        out[name] = seconds;
      return out;
    }
  } // namespace

  void write_report(const MeshResult &result, const std::string &path)
  {
    const Mesh &mesh = result.mesh;
    json        report;
    report["counts"]  = counts_json(result);
    report["quality"] = triangle_quality_json(result.quality);
    if (result.quality.quads.n > 0)
      add_quads(report, result);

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

    // The decomposition (MeshOptions::part_triangles) and the elements along its cuts.
    const PartitionReport &pr = result.partition;
    report["partition"]       = {{"parts", pr.parts},
                                 {"cuts", pr.cuts},
                                 {"dropped_cuts", pr.dropped},
                                 {"cut_nodes", pr.cut_nodes},
                                 {"threads", pr.threads},
                                 {"cut_triangles", pr.n_cut_triangles},
                                 {"all_triangles", pr.n_all_triangles},
                                 {"cut_mean_f_T", pr.cut_mean_quality},
                                 {"all_mean_f_T", pr.all_mean_quality},
                                 {"cut_min_angle_deg", pr.cut_min_angle_deg},
                                 {"all_min_angle_deg", pr.all_min_angle_deg}};

    json repairs = json::array();
    for (const Repair &r : result.repairs)
      repairs.push_back(r.what);
    report["repairs"] = repairs;

    const StageTimes &t            = result.times;
    report["times_s"]              = times_json(t);
    report["triangles_per_second"] = t.total > 0 ? static_cast<double>(mesh.n_triangles()) / t.total : 0.0;

    std::ofstream out = io_detail::open_output(path, "report file");
    // Non-finite values (an empty mesh's statistics) are written as null, never as NaN.
    out << report.dump(2) << '\n';
    io_detail::close_output(out, path, "report file");
  }
} // namespace afd
