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
#include <afd/domain/validate.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>
#include <afd/version.h>

#include "rules.h"

#include <CLI/CLI.hpp>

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
    bool                       quiet   = false;
    bool                       check   = false;
    std::string                colour  = "region";
    std::optional<double>      h_min, h_max, gradation;
    std::optional<unsigned>    n_nearest;
    bool                       weighted = false;
    std::optional<unsigned>    smoothing_iterations;
    bool                       no_flips = false;
    std::optional<double>      spacing;
    std::optional<std::size_t> max_elements;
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
    if (args.smoothing_iterations)
      mo.smoothing.max_iterations = *args.smoothing_iterations;
    if (args.no_flips)
      mo.smoothing.flips = false;
    if (args.spacing)
      mo.front.spacing = *args.spacing;
    if (args.max_elements)
      mo.max_elements = *args.max_elements;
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
            afd::write_msh(result.mesh, analysis, stage_sets, out, msh);
          }
        else if (ext == ".vtu")
          afd::write_vtu(result.mesh, stage_sets, out);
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
    if (!args.quiet)
      mo.progress = [](const std::string &stage, double fraction) {
        std::fprintf(stderr, "afdmesh: %-24s %3.0f%%\n", stage.c_str(), 100.0 * fraction);
      };
    const std::unique_ptr<afd::SizeField> size = make_size_field(args, model);

    const afd::Domain domain = model.domain;
    // All-quad splits put their new boundary nodes on the true curves (the checker
    // wants them there); `domain` outlives the mesher.
    if (!mo.quads.curve_midpoint && !domain.curves.empty())
      mo.quads.curve_midpoint = afd::curve_midpoints(domain);
    const afd::Mesher mesher(std::move(model.domain), mo);
    afd::MeshResult   result = mesher.generate(*size);
    print_repairs(mesher.repairs(), args.quiet);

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
    app.add_option("input", args.input, "Domain file: Triangle .poly or afdmesh .json")->required();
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
    app.add_option("--max-elements", args.max_elements, "Refuse size fields that would make more triangles")
        ->check(must_be<std::size_t>(">= 0", [](std::size_t) { return true; }));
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
      std::cerr << "afdmesh: error: " << e.what() << '\n';
      return 1;
    }
  catch (const afd::BudgetError &e)
    {
      std::cerr << "afdmesh: error: " << e.what() << '\n';
      return 3;
    }
  catch (const std::exception &e)
    {
      std::cerr << "afdmesh: internal error: " << e.what() << '\n';
      return 4;
    }
}
