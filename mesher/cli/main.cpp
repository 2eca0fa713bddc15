// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file main.cpp
/// The afdmesh command-line tool: read a domain, build the size field, mesh, write.
///
/// Exit codes: 0 success; 1 bad input (the message says what and where);
/// 2 bad command line; 3 a budget was exceeded; 4 the mesh failed its own check
/// (--check) or an unexpected internal error.
///
/// Every option value is checked while the command line is parsed (exit 2, the rule
/// stated: "--h: must be > 0 (got -1)"), and every file it names (input and density
/// files readable, output types known, output directories present) before anything
/// is read or meshed (exit 1, as the readers and writers would report them later).

#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/core/timer.h>
#include <afd/domain/validate.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>
#include <afd/version.h>

#include "rules.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <unistd.h>
#include <vector>

namespace
{
  using afd::must_be;

  struct Arguments
  {
    std::string                input;
    std::vector<std::string>   outputs;
    std::optional<double>      h;
    std::string                density_file;
    std::string                report;
    std::string                analysis;
    std::string                analysis_svg;
    bool                       paper_h = false;
    bool                       paper   = false;
    bool                       quiet   = false;
    bool                       check   = false;
    std::string                colour  = "region";
    std::optional<double>      h_min, h_max, gradation;
    std::optional<unsigned>    n_nearest;
    bool                       weighted = false;
    std::optional<unsigned>    smoothing_iterations;
    bool                       no_flips = false;
    std::optional<double>      spacing;
    std::optional<double>      gap_factor;
    std::optional<double>      gap_budget;   ///< --gap-budget
    std::optional<std::string> front_method; ///< --front-method
    std::optional<std::size_t> max_elements;
    std::optional<unsigned>    threads;        ///< --threads
    std::optional<double>      part_triangles; ///< --part-triangles
    std::optional<std::string> max_memory;     ///< --max-memory: bytes, or 8G (rules.h)
    bool                       merge_duplicates = false;
    std::vector<std::string>   repairs; ///< --repair: names of validation repairs to apply
    std::optional<unsigned>    improvement_rounds;
    std::optional<unsigned>    equilateral_iterations;
    std::optional<double>      min_angle;
    std::string                elements; ///< tri | mixed | quad (empty: the input's choice)
    std::optional<double>      quad_angle;
    std::optional<double>      quad_quality;
    std::optional<int>         order;               ///< --order: element order of every region
    bool                       msh_one_tag = false; ///< --msh-one-tag: .msh for deal.II 9.4
  };

  /// The extension of `path` after its last dot, lower case (the rule write_mesh uses).
  std::string lower_extension(const std::string &path)
  {
    const auto  dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? std::string() : path.substr(dot);
    for (char &c : ext)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
  }

  /// Refuses an input file that cannot be opened.
  void require_readable(const std::string &path, const std::string &what)
  {
    afd::Location loc;
    loc.file = path;
    std::error_code error;
    if (!std::ifstream(path) || std::filesystem::is_directory(path, error))
      throw afd::ParseError("cannot open the " + what + " (does it exist and is it readable?)", loc);
  }

  /// Refuses an output file whose directory does not exist.
  void require_directory(const std::string &path)
  {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::error_code             error;
    if (dir.empty() || std::filesystem::is_directory(dir, error))
      return;
    afd::Location loc;
    loc.file = path;
    throw afd::OptionError("the output directory '" + dir.string() + "' does not exist", loc);
  }

  /// Checks every file named on the command line before anything is read or meshed,
  /// so that a mistyped path costs nothing and writes nothing.
  void check_paths(const Arguments &args)
  {
    require_readable(args.input, "file");
    if (!args.density_file.empty())
      require_readable(args.density_file, "density file");
    for (const std::string &out : args.outputs)
      {
        const std::string ext = lower_extension(out);
        if (ext != ".msh" && ext != ".vtu" && ext != ".svg")
          {
            afd::Location loc;
            loc.file = out;
            throw afd::OptionError("unsupported output file type '" + ext +
                                       "': supported are .msh (Gmsh 4.1), .vtu (VTK) and .svg",
                                   loc);
          }
        require_directory(out);
      }
    for (const std::string *out : {&args.report, &args.analysis, &args.analysis_svg})
      if (!out->empty())
        require_directory(*out);
  }

  /// Prints the repairs applied to the input (unless --quiet).
  void print_repairs(const std::vector<afd::Repair> &repairs, bool quiet)
  {
    for (const afd::Repair &r : repairs)
      if (!quiet)
        std::cerr << "afdmesh: repaired: " << r.what << '\n';
  }

  /// Command-line settings of the mesher override the file's.
  void apply_mesh_options(const Arguments &args, afd::MeshOptions &mo)
  {
    // --paper first: the other flags then change the paper's settings.
    if (args.paper)
      mo = afd::paper_method(mo);
    if (args.smoothing_iterations)
      mo.smoothing.max_iterations = *args.smoothing_iterations;
    if (args.no_flips)
      mo.smoothing.flips = false;
    if (args.spacing)
      mo.front.spacing = *args.spacing;
    if (args.gap_factor)
      mo.front.gap_factor = *args.gap_factor;
    if (args.gap_budget)
      mo.front.gap_budget = *args.gap_budget;
    if (args.front_method)
      afd::parse_front_method(*args.front_method, mo.front.method); // CLI11 checked the name
    if (args.max_elements)
      mo.max_elements = *args.max_elements;
    if (args.threads)
      mo.threads = *args.threads;
    if (args.part_triangles)
      mo.part_triangles = *args.part_triangles;
    // The memory budget is on by default: what this machine has (0 where unknown).
    mo.max_memory_bytes = args.max_memory ? *afd::parse_memory_size(*args.max_memory) // checked by CLI11
                                          : afd::available_memory_bytes();
    if (args.merge_duplicates)
      mo.merge_duplicates = true;
    for (const std::string &r : args.repairs)
      {
        const bool all = r == "all";
        if (all || r == "duplicates")
          mo.merge_duplicates = true;
        if (all || r == "zero-length")
          mo.drop_zero_length = true;
        if (all || r == "on-segment")
          mo.split_on_segment = true;
        if (all || r == "overlaps")
          mo.merge_overlaps = true;
        if (all || r == "crossings")
          mo.split_crossings = true;
      }
    if (args.equilateral_iterations)
      mo.smoothing.equilateral_iterations = *args.equilateral_iterations;
    if (args.improvement_rounds)
      mo.improvement_rounds = *args.improvement_rounds;
    if (args.min_angle)
      mo.min_angle_deg = *args.min_angle;
    if (!args.elements.empty())
      {
        // --elements sets every region (per-region kinds of the input are dropped).
        afd::parse_element_kind(args.elements, mo.quads.kind); // checked by CLI11
        mo.quads.region_kind.clear();
      }
    if (args.quad_angle)
      mo.quads.max_angle_deviation_deg = *args.quad_angle;
    if (args.quad_quality)
      mo.quads.max_quality = *args.quad_quality;
  }

  /// Command-line settings of the density field override the file's.
  void apply_density_options(const Arguments &args, afd::DensityFieldOptions &so)
  {
    if (args.h_min)
      so.h_min = *args.h_min;
    if (args.h_max)
      so.h_max = *args.h_max;
    if (args.gradation)
      so.gradation = *args.gradation;
    if (args.n_nearest)
      so.n_nearest = *args.n_nearest;
    if (args.weighted)
      so.weighted = true;
  }

  /// The size field: --h, else the density points (--density or the input's), else the input's "h".
  std::unique_ptr<afd::SizeField> make_size_field(const Arguments &args, afd::InputModel &model)
  {
    const double scale = args.paper_h ? 1.0 / afd::paper_h_per_edge : 1.0;
    if (!args.density_file.empty())
      {
        model.density = afd::read_density(args.density_file);
        // A file whose points all lie far from the domain is almost always in other units.
        afd::check_density_points(model.density, model.domain.bounding_box(), args.density_file);
      }
    if (args.h)
      return std::make_unique<afd::UniformSizeField>(*args.h * scale);
    if (!model.density.empty())
      {
        for (afd::DensityPoint &p : model.density)
          p.h *= scale;
        model.density_options.bounds = model.domain.bounding_box();
        return std::make_unique<afd::DensitySizeField>(model.density, model.density_options);
      }
    if (model.h)
      return std::make_unique<afd::UniformSizeField>(*model.h * scale);
    throw afd::OptionError(
        "no element size given: use --h H, --density FILE, or \"h\" / \"density\" in the input");
  }

  /// Writes the mesh files (format by extension), the report and the analysis model.
  void write_outputs(const Arguments &args, const afd::MeshResult &result, const afd::Domain &domain,
                     const afd::AnalysisInput &analysis)
  {
    const std::vector<afd::StageSet> stage_sets =
        afd::compute_stage_sets(result.mesh, domain, analysis.stages);
    for (const std::string &out : args.outputs)
      {
        std::string ext = out.size() > 4 ? out.substr(out.size() - 4) : std::string();
        for (char &c : ext)
          c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (ext == ".svg")
          {
            afd::SvgOptions svg;
            svg.colour =
                args.colour == "quality" ? afd::SvgOptions::Colour::quality : afd::SvgOptions::Colour::region;
            afd::write_svg(result.mesh, out, svg);
          }
        else if (ext == ".msh") // materials, boundary-condition groups, stage sets as physical groups
          {
            afd::MshOptions msh;
            msh.one_tag_per_entity = args.msh_one_tag;
            msh.threads            = args.threads.value_or(0);
            afd::write_msh(result.mesh, analysis, stage_sets, out, msh);
          }
        else if (ext == ".vtu")
          {
            afd::VtuOptions vtu;
            vtu.threads = args.threads.value_or(0);
            afd::write_vtu(result.mesh, stage_sets, out, vtu);
          }
        else
          afd::write_mesh(result.mesh, out);
      }
    if (!args.report.empty())
      afd::write_report(result, args.report);
    if (!args.analysis.empty())
      {
        // The analysis model: interpolated conditions, stresses, stage sets.
        const afd::AnalysisModel am = afd::interpolate_analysis(result.mesh, domain, analysis);
        afd::write_analysis(result.mesh, domain, analysis, am, args.analysis);
        if (!args.analysis_svg.empty())
          afd::write_analysis_svg(result.mesh, analysis, am, args.analysis_svg);
      }
  }

  /// Bytes as a person reads them, in the units of --max-memory: "1.23 GiB".
  std::string readable_bytes(double bytes)
  {
    const char *unit[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
    int         k      = 0;
    // At most 3 digits before the point: "1000 MiB" is "0.977 GiB".
    while (bytes >= 1000.0 && k < 5)
      bytes /= 1024.0, ++k;
    char text[32];
    std::snprintf(text, sizeof text, k == 0 ? "%.0f %s" : "%.3g %s", bytes, unit[k]);
    return text;
  }

  /// A count as a person reads it, to 3 digits: "612 million", "1.2 billion", "99800".
  std::string readable_count(double n)
  {
    // To 3 digits first, so that 999 600 is "1 million".
    const double unit = n >= 1000.0 ? std::pow(10.0, std::floor(std::log10(n)) - 2.0) : 1.0;
    n                 = unit * std::round(n / unit);
    char text[32];
    if (n >= 1e9)
      std::snprintf(text, sizeof text, "%.3g billion", n / 1e9);
    else if (n >= 1e6)
      std::snprintf(text, sizeof text, "%.3g million", n / 1e6);
    else
      std::snprintf(text, sizeof text, "%.0f", n);
    return text;
  }

  /// True while a progress line on a terminal waits for its end (an error message
  /// starts on a new line then).
  bool progress_line_open = false;

  /// The progress of the run on stderr: on a terminal one line updated in place, else a
  /// line at each stage's start, then at most every 2 s and only after 10 % more or
  /// 10 s; each with the stage, its percent, the elements expected and the time left.
  /// The time left scales the time spent by the stages' shares of a run, measured at
  /// 10^8 triangles: interior nodes 37 s, triangulation 66 s, smoothing 59 s, quality
  /// 16 s (an improvement round is a triangulation and a smoothing more).
  class ProgressDisplay
  {
  public:
    ProgressDisplay(double expected_elements, bool quads)
        : terminal_(::isatty(::fileno(stderr)) != 0)
        , elements_(expected_elements)
        , total_weight_(37.0 + 66.0 + 59.0 + 16.0 + (quads ? quads_weight : 0.0))
    {
    }

    void operator()(const std::string &stage, double fraction)
    {
      const double now = afd::seconds_since(t0_);
      if (stage != stage_)
        {
          done_weight_ += weight(stage_);
          if (stage.rfind("improvement ", 0) == 0)
            total_weight_ += weight(stage); // not known beforehand
          stage_      = stage;
          last_shown_ = -1.0;
        }
      const bool new_stage = last_shown_ < 0.0;
      if (stage == "done")
        show(stage, 1.0, now, true);
      else if (terminal_ ? (new_stage || now - last_time_ >= 0.1)
                         : (new_stage || (now - last_time_ >= 2.0 &&
                                          (fraction - last_shown_ >= 0.1 || now - last_time_ >= 10.0))))
        show(stage, fraction, now, false);
    }

  private:
    static constexpr double quads_weight = 30.0;

    static double weight(const std::string &stage)
    {
      if (stage == "interior nodes")
        return 37.0;
      if (stage == "triangulation")
        return 66.0;
      if (stage == "smoothing")
        return 59.0;
      if (stage == "quality")
        return 16.0;
      if (stage == "quads")
        return quads_weight;
      if (stage.rfind("improvement ", 0) == 0)
        return 66.0 + 59.0;
      return 0.0; // the boundary stages: a small part of a run
    }

    void show(const std::string &stage, double fraction, double now, bool last)
    {
      last_shown_           = fraction;
      last_time_            = now;
      const double share    = std::min((done_weight_ + weight(stage) * fraction) / total_weight_, 1.0);
      char         left[48] = "";
      if (last)
        std::snprintf(left, sizeof left, ", %.1f s in all", now);
      else if (share >= 0.02 && now >= 1.0)
        {
          const long s = std::lround(now * (1.0 - share) / share);
          if (s < 120)
            std::snprintf(left, sizeof left, ", %ld s left", s);
          else
            std::snprintf(left, sizeof left, ", %ld min %02ld s left", s / 60, s % 60);
        }
      // Under 80 characters, so that a terminal does not wrap the line.
      char line[160];
      std::snprintf(line, sizeof line, "afdmesh: %-14s %3.0f%%, %s elements expected%s", stage.c_str(),
                    100.0 * fraction, readable_count(elements_).c_str(), left);
      if (terminal_)
        {
          // Back to the line's start; spaces clear what a longer line left.
          std::fprintf(stderr, "\r%-79s", line);
          progress_line_open = !last;
          if (last)
            std::fputc('\n', stderr);
        }
      else
        std::fprintf(stderr, "%s\n", line);
      std::fflush(stderr);
    }

    const bool                   terminal_;
    const double                 elements_;
    double                       total_weight_;
    double                       done_weight_ = 0.0;
    std::string                  stage_;
    double                       last_shown_ = -1.0;
    double                       last_time_  = 0.0;
    const afd::Clock::time_point t0_         = afd::Clock::now();
  };

  /// Ends an open progress line, so that a message after it starts on its own line.
  void end_progress_line()
  {
    if (progress_line_open)
      std::fputc('\n', stderr);
    progress_line_open = false;
  }

  /// The expected elements and memory, before the meshing starts.
  void print_estimate(const afd::MeshEstimate &e, const afd::MeshOptions &mo)
  {
    char budget[96];
    if (mo.max_memory_bytes > 0)
      std::snprintf(budget, sizeof budget, "budget %s, --max-memory",
                    readable_bytes(static_cast<double>(mo.max_memory_bytes)).c_str());
    else
      std::snprintf(budget, sizeof budget, "no budget");
    const std::string elements =
        mo.quads.any_quads() ? " (about " + readable_count(e.elements) + " elements with the quads)" : "";
    std::fprintf(stderr, "afdmesh: expected about %s triangles%s, peak memory about %s (%s)\n",
                 readable_count(e.triangles).c_str(), elements.c_str(), readable_bytes(e.peak_bytes).c_str(),
                 budget);
  }

  /// The one-line summary of the mesh and its quality on stderr.
  void print_summary(const afd::MeshResult &result)
  {
    const auto &q = result.quality.triangles;
    std::fprintf(stderr,
                 "afdmesh: %zu nodes, %zu triangles in %.3f s; f_T min/mean/max %.3f/%.3f/%.3f, "
                 "angles %.1f..%.1f deg, %.1f%% of edges within [0.7, 1.4] h\n",
                 result.mesh.n_vertices(), result.mesh.n_triangles(), result.times.total, q.min, q.mean,
                 q.max, result.quality.min_angle_deg, result.quality.max_angle_deg,
                 100.0 * result.conformity.share_in_range);
    if (result.n_gap_segments > 0 && result.n_gap_nodes_refused == 0)
      std::fprintf(stderr,
                   "afdmesh: %zu segments face another across a gap narrower than h: %zu more boundary "
                   "nodes there (--gap-factor)\n",
                   result.n_gap_segments, result.n_gap_nodes);
    if (result.mesh.n_quads() > 0)
      {
        const auto &fq = result.quality.quads;
        std::fprintf(stderr,
                     "afdmesh: %zu quads in %.3f s; f_Q min/mean/max %.3f/%.3f/%.3f, angles %.1f..%.1f deg\n",
                     result.mesh.n_quads(), result.times.quads, fq.min, fq.mean, fq.max,
                     result.quality.quad_min_angle_deg, result.quality.quad_max_angle_deg);
      }
  }

  int run(const Arguments &args)
  {
    check_paths(args);
    afd::InputModel model = afd::read_input(args.input);
    print_repairs(model.repairs, args.quiet);

    afd::MeshOptions &mo = model.mesh_options;
    apply_mesh_options(args, mo);
    if (args.order)
      {
        // --order sets every region (the materials' own orders are dropped).
        model.analysis.default_order = *args.order;
        for (afd::MaterialSpec &m : model.analysis.materials)
          m.order = *args.order;
      }
    apply_density_options(args, model.density_options);
    // The memory estimate counts the midside nodes of 6- and 8-node elements.
    mo.estimate_analysis = !args.analysis.empty();
    mo.estimate_order    = model.analysis.default_order;
    for (const afd::MaterialSpec &m : model.analysis.materials)
      mo.estimate_order = std::max(mo.estimate_order, m.order);
    const std::unique_ptr<afd::SizeField> size = make_size_field(args, model);

    const afd::Domain domain = model.domain;
    // All-quad splits put their new boundary nodes on the true curves (the checker
    // wants them there); `domain` outlives the mesher.
    if (!mo.quads.curve_midpoint && !domain.curves.empty())
      mo.quads.curve_midpoint = afd::curve_midpoints(domain);
    // The progress shows the expected elements: the display is made when the run has
    // its estimate, after the boundary stages (which are quick).
    std::optional<ProgressDisplay> display;
    if (!args.quiet)
      {
        mo.progress = [&display](const std::string &stage, double fraction) {
          if (display)
            (*display)(stage, fraction);
        };
        mo.on_estimate = [&display, &mo](const afd::MeshEstimate &estimate) {
          print_estimate(estimate, mo);
          display.emplace(estimate.elements, mo.quads.any_quads());
        };
      }
    const afd::Mesher mesher(std::move(model.domain), mo);
    afd::MeshResult   result = mesher.generate(*size);
    print_repairs(mesher.repairs(), args.quiet);
    // Said even with --quiet: the triangles across those gaps may be below 30°.
    if (result.n_gap_nodes_refused > 0)
      std::cerr << "afdmesh: warning: " << result.n_gap_segments
                << " segments face another across gaps narrower than h, but placing their boundary nodes as "
                   "close as those gaps are wide would add "
                << result.n_gap_nodes_refused << " nodes, more than " << mo.front.gap_budget
                << " times the others: not done, so triangles across them may stay below 30 degrees "
                   "(--gap-budget 0 lifts the budget; a smaller h resolves them too)\n";
    // Said even with --quiet: the mesh is not what was asked for there.
    if (result.quads.n_midpoints_on_chord > 0)
      std::cerr << "afdmesh: warning: " << result.quads.n_midpoints_on_chord
                << " boundary node(s) of the split into quads left on their chord, up to "
                << result.quads.chord_offset
                << " off the curve (no convex quads with them on it; --check fails): a smaller h near "
                   "the curve avoids it\n";

    // Element orders (the materials' "order", --order): midside nodes before any
    // output, so every file has the same 6-node elements.
    afd::make_higher_order(result.mesh, mesher.domain(), model.analysis);

    if (args.check)
      {
        const std::vector<std::string> problems = afd::check_mesh(result.mesh, mesher.domain());
        for (const std::string &p : problems)
          std::cerr << "afdmesh: check: " << p << '\n';
        if (!problems.empty())
          return 4;
      }
    write_outputs(args, result, mesher.domain(), model.analysis);
    if (!args.quiet)
      print_summary(result);
    return 0;
  }

  /// Declares every option and flag of afdmesh, each stored in `args`.
  void add_options(CLI::App &app, Arguments &args)
  {
    const CLI::Validator positive = must_be<double>("> 0", [](double x) { return x > 0.0; });
    const CLI::Validator count    = must_be<unsigned>(">= 0", [](unsigned) { return true; });
    app.add_option("input", args.input,
                   "Domain file: Triangle .poly, afdmesh .json, or .dxf (with its side file .dxf.json)")
        ->required();
    app.add_option("-o,--output", args.outputs,
                   "Output file(s), format by extension: .msh (Gmsh 4.1), .vtu, .svg")
        ->take_all();
    auto *h_opt = app.add_option("--h", args.h, "Uniform target edge length")->check(positive);
    app.add_option("--density", args.density_file, "Density points file: lines 'x y h [w]'")->excludes(h_opt);
    app.add_option("--report", args.report,
                   "Write a JSON report: counts, quality, size conformity, stage times");
    app.add_option(
        "--analysis", args.analysis,
        "Write the analysis model (JSON): nodes, elements with material and order, interpolated boundary "
        "conditions and loads, initial stresses, stage sets");
    app.add_option(
        "--analysis-svg", args.analysis_svg,
        "With --analysis: a picture of the model (materials, supports, nodal forces, stage outlines)");
    app.add_option("--svg-colour,--svg-color", args.colour, "Colour SVG triangles by 'region' or 'quality'")
        ->check(CLI::IsMember({"region", "quality"}));
    app.add_flag("--paper-h", args.paper_h, "Read h values as the paper's h (circumscribed-circle diameter)");
    app.add_flag(
        "--paper", args.paper,
        "Exactly the paper's method: eq. (5), merging by averaging, eq. (9) smoothing only (3 passes), "
        "no shape passes, flips, clean-up, improvement rounds or spacing bound in narrow gaps; later flags "
        "change it");
    app.add_option("--h-min", args.h_min, "Clamp the density field from below")->check(positive);
    app.add_option("--h-max", args.h_max, "Clamp the density field from above")->check(positive);
    app.add_option("--gradation", args.gradation, "Limit |grad h| (growth of h per unit length)")
        ->check(positive);
    app.add_option("--n-nearest", args.n_nearest, "Density points used by eq. (1) (default 4)")
        ->check(must_be<unsigned>("from 1 to 64", [](unsigned n) { return n >= 1 && n <= 64; }));
    app.add_flag("--weighted", args.weighted, "Use the weighted interpolation of eq. (2)");
    app.add_option("--smoothing-iterations", args.smoothing_iterations,
                   "Passes of the centroid smoothing, eq. (9) (default 2)")
        ->check(count);
    app.add_option("--equilateral-iterations", args.equilateral_iterations,
                   "Smoothing passes towards equilateral targets after the centroid passes (default 8)")
        ->check(count);
    app.add_flag("--no-flips", args.no_flips, "No Delaunay edge flips between smoothing passes");
    app.add_option("--spacing", args.spacing, "Front node spacing factor (default 0.75)")
        ->check(must_be<double>("between 0.3 and 0.99", [](double x) { return x >= 0.3 && x <= 0.99; }));
    app.add_option("--gap-factor", args.gap_factor,
                   "Where segments face each other across a gap narrower than h, boundary nodes at most "
                   "this times the gap's width apart, so that the triangles across it keep 30 degrees "
                   "(default 1; 0 = off, as --paper)")
        ->check(must_be<double>("0 or between 0.25 and 4",
                                [](double x) { return x == 0.0 || (x >= 0.25 && x <= 4.0); }));
    app.add_option("--gap-budget", args.gap_budget,
                   "The nodes of --gap-factor only if they add at most this times the other boundary nodes "
                   "(default 4; 0 = no budget)")
        ->check(
            must_be<double>("a finite number >= 0", [](double x) { return x >= 0.0 && std::isfinite(x); }));
    app.add_option("--front-method", args.front_method,
                   "How the interior nodes are placed: advancing-front (the paper's, default) or "
                   "frontal-delaunay (Rebay's points on the Voronoi edges of the front, as Gmsh's "
                   "Frontal-Delaunay)")
        ->check(CLI::IsMember({"advancing-front", "frontal-delaunay"}));
    app.add_option("--max-elements", args.max_elements, "Refuse size fields that would make more triangles")
        ->check(must_be<std::size_t>(">= 0", [](std::size_t) { return true; }));
    app.add_option(
           "--threads", args.threads,
           "Threads that mesh the parts of a large domain and write the .msh and .vtu files (default 0: "
           "every core); the mesh and the files are the same for every count")
        ->check(count);
    app.add_option("--part-triangles", args.part_triangles,
                   "Cut a domain whose size field asks for at least twice this many triangles into parts of "
                   "about this many (fewer, larger ones beyond 10^7 triangles), meshed apart and joined "
                   "(default 500000; "
                   "0 = never cut)")
        ->check(must_be<double>(">= 0", [](double x) { return x >= 0 && std::isfinite(x); }));
    app.add_option(
           "--max-memory", args.max_memory,
           "Refuse runs whose estimated peak memory is above this, before meshing (exit 3): bytes, or "
           "with K, M, G or T (powers of 1024), e.g. 8G; 0 = no limit; default: the memory available "
           "(Linux MemAvailable and the cgroup limit; no limit where unknown)")
        ->check(afd::memory_size());
    app.add_flag("--merge-duplicates", args.merge_duplicates,
                 "Merge (near-)duplicate input points instead of failing");
    app.add_option(
           "--repair", args.repairs,
           "Repairs of the input instead of failing, comma-separated: duplicates, zero-length, on-segment "
           "(split segments at points on them), overlaps (merge collinear overlaps), crossings (split "
           "crossing constraints), all; each applied repair is reported")
        ->delimiter(',')
        ->check(CLI::IsMember({"duplicates", "zero-length", "on-segment", "overlaps", "crossings", "all"}));
    app.add_option("--improvement-rounds", args.improvement_rounds,
                   "Re-triangulation rounds that remove nodes making angles below --min-angle (default 3)")
        ->check(count);
    app.add_option("--min-angle", args.min_angle,
                   "Angle target of the improvement rounds, degrees (default 30)")
        ->check(must_be<double>("between 0 and 40", [](double x) { return x >= 0.0 && x <= 40.0; }));
    app.add_option("--elements", args.elements,
                   "Element kind of every region: tri, mixed (merged quads) or quad (all quads)")
        ->check(CLI::IsMember({"tri", "mixed", "quad"}));
    app.add_option(
           "--quad-angle", args.quad_angle,
           "Merge triangles into quads only if every quad angle is within 90 +- DEG degrees (default 45)")
        ->check(must_be<double>("between 1 and 90", [](double x) { return x >= 1.0 && x <= 90.0; }));
    app.add_option("--quad-quality", args.quad_quality, "Also require the quad factor f_Q (eq. 7) <= this")
        ->check(positive);
    app.add_option("--order", args.order,
                   "Element order of every region: 1 (3-node triangles) or 2 (6-node triangles, 8-node "
                   "quads) in every output; default: each material's \"order\" in the input, else 1")
        ->check(must_be<int>("1 or 2", [](int n) { return n == 1 || n == 2; }));
    app.add_flag(
        "--msh-one-tag", args.msh_one_tag,
        "One physical tag per .msh entity (region / marker only, no stage or boundary-condition groups): "
        "deal.II 9.4's GridIn::read_msh refuses more");
    app.add_flag("--check", args.check, "Run the mesh invariant checker on the result (exit 4 if it fails)");
    app.add_flag("-q,--quiet", args.quiet, "No progress or summary on stderr");
  }
} // namespace

int main(int argc, char **argv)
{
  CLI::App  app{"afdmesh: 2D triangle meshes by the combined advancing-front / Delaunay scheme.\n"
                "Sizes h are target edge lengths (--paper-h reads them as circumscribed-circle diameters)."};
  Arguments args;
  add_options(app, args);
  app.set_version_flag("--version", std::string("afdmesh ") + afd::version_string());
  try
    {
      app.parse(argc, argv);
    }
  catch (const CLI::ParseError &e)
    {
      const int code = app.exit(e);
      return code == 0 ? 0 : 2;
    }
  try
    {
      return run(args);
    }
  catch (const afd::InputError &e)
    {
      end_progress_line();
      std::cerr << "afdmesh: error: " << e.what() << '\n';
      return 1;
    }
  catch (const afd::BudgetError &e)
    {
      end_progress_line();
      std::cerr << "afdmesh: error: " << e.what() << '\n';
      return 3;
    }
  catch (const std::exception &e)
    {
      end_progress_line();
      std::cerr << "afdmesh: internal error: " << e.what() << '\n';
      return 4;
    }
}
