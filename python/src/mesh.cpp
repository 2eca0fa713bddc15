// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Meshing from arrays and from input files, the options as keywords, and the Mesh
// object: numpy views of the afd::Mesh arrays, the report, the writers.
//
// Specificities: the pipeline runs without the GIL (other Python threads, and other
// meshing calls, run meanwhile); MeshOptions::progress re-takes it to call the
// caller's callback and to check for Ctrl-C, so a long run can be interrupted
// between stages (the exception is carried out of the pipeline and raised here).

#include "bindings.h"

#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/domain/validate.h>
#include <afd/error_estimators/cell_mesh.h>
#include <afd/io/io.h>
#include <afd/pipeline/quality.h>
#include <afd/quads/quads.h>
#include <afd/sizing/size_field.h>
#include <afd/solver_bridge/adaptive_loop.h>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <unistd.h>

namespace afd_python
{
  static_assert(sizeof(afd::Point) == 2 * sizeof(double), "Point must be two packed doubles for the views");

  namespace
  {
    /// What the keywords of mesh() set.
    struct Settings
    {
      afd::MeshOptions         mesh;
      afd::DensityFieldOptions density;
      py::object               progress = py::none();
    };

    struct Option
    {
      const char                                               *name;
      const char                                               *doc;
      std::function<void(Settings &, py::handle, const char *)> set;
    };

    afd::OptionError option_error(const char *name, const std::string &what)
    {
      return afd::OptionError(std::string("option ") + name + ": " + what);
    }

    bool as_bool(py::handle v, const char *name)
    {
      // Python and numpy booleans only: 0/1 or "yes" are likely mistakes.
      if (PyBool_Check(v.ptr()) || py::isinstance(v, py::module_::import("numpy").attr("bool_")))
        return v.cast<bool>();
      throw option_error(name, "expected True or False, got " + py::repr(v).cast<std::string>());
    }

    double as_real(py::handle v, const char *name, double lo, double hi, bool lo_open = false)
    {
      if (PyBool_Check(v.ptr()) ||
          !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr()) || PyNumber_Check(v.ptr())))
        throw option_error(name, "expected a number, got " + py::repr(v).cast<std::string>());
      const double x = py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
      if (!std::isfinite(x) || x < lo || x > hi || (lo_open && x == lo))
        {
          std::ostringstream range;
          range << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
          throw option_error(name, "must lie in " + range.str() + ", got " + py::repr(v).cast<std::string>());
        }
      return x;
    }

    long long as_integer(py::handle v, const char *name, long long lo, long long hi)
    {
      if (PyBool_Check(v.ptr()) || !py::isinstance<py::int_>(v))
        {
          // numpy integers
          if (!py::hasattr(v, "__index__") || PyBool_Check(v.ptr()))
            throw option_error(name, "expected an integer, got " + py::repr(v).cast<std::string>());
        }
      const long long x = py::int_(py::reinterpret_borrow<py::object>(v)).cast<long long>();
      if (x < lo || x > hi)
        throw option_error(name, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                     "], got " + std::to_string(x));
      return x;
    }

    afd::ElementKind as_kind(py::handle v, const char *name)
    {
      afd::ElementKind kind = afd::ElementKind::triangles;
      if (!py::isinstance<py::str>(v) || !afd::parse_element_kind(v.cast<std::string>(), kind))
        throw option_error(name, "the element kind must be \"tri\", \"mixed\" or \"quad\", got " +
                                     py::repr(v).cast<std::string>());
      return kind;
    }

    constexpr double    inf       = std::numeric_limits<double>::infinity();
    constexpr long long max_count = 1LL << 31;

    // Setters for the option table.
    auto flag(bool afd::MeshOptions::*m)
    {
      return [m](Settings &s, py::handle v, const char *n) { s.mesh.*m = as_bool(v, n); };
    }
    template <class Get> auto flag_at(Get get)
    {
      return [get](Settings &s, py::handle v, const char *n) { get(s) = as_bool(v, n); };
    }
    template <class Get> auto real_at(Get get, double lo, double hi, bool lo_open = false)
    {
      return [=](Settings &s, py::handle v, const char *n) { get(s) = as_real(v, n, lo, hi, lo_open); };
    }
    template <class Get> auto count_at(Get get, long long hi = max_count)
    {
      return [=](Settings &s, py::handle v, const char *n) {
        get(s) = static_cast<std::remove_reference_t<decltype(get(s))>>(as_integer(v, n, 0, hi));
      };
    }

    void set_repair(Settings &s, py::handle v, const char *n)
    {
      const py::object seq   = py::reinterpret_borrow<py::object>(v);
      py::list         names = py::isinstance<py::str>(v) ? py::list(py::make_tuple(v)) : py::list(seq);
      for (py::handle item : names)
        {
          const std::string r     = py::str(item);
          const bool        all   = r == "all";
          bool              known = all;
          auto              set   = [&](const char *key, bool &f) {
            if (all || r == key)
              f = known = true;
          };
          set("duplicates", s.mesh.merge_duplicates);
          set("zero-length", s.mesh.drop_zero_length);
          set("on-segment", s.mesh.split_on_segment);
          set("overlaps", s.mesh.merge_overlaps);
          set("crossings", s.mesh.split_crossings);
          if (!known)
            throw option_error(
                n, "unknown repair '" + r +
                       "'; allowed: duplicates, zero-length, on-segment, overlaps, crossings, all");
        }
    }

    void set_region_elements(Settings &s, py::handle v, const char *n)
    {
      if (!py::isinstance<py::dict>(v))
        throw option_error(n, "expected a dict {region id: \"tri\" | \"mixed\" | \"quad\"}");
      for (auto item : py::reinterpret_borrow<py::dict>(v))
        {
          const long long region =
              as_integer(item.first, n, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
          s.mesh.quads.region_kind[int(region)] = as_kind(item.second, n);
        }
    }

    /// Every MeshOptions field (the nested ones as <struct>_<field>), the density
    /// field's options, and the names the JSON input and the command line use.
    const std::vector<Option> &option_table()
    {
      using S                                  = Settings;
      static const std::vector<Option> options = {
          // The paper's method exactly (afd::paper_method; applied before the others).
          {"paper",
           "True: exactly the paper's method (eq. (5), merging by averaging, eq. (9) smoothing only, no "
           "shape passes, flips, clean-up or improvement rounds), as afdmesh --paper; the other keywords "
           "then change it",
           [](S &, py::handle, const char *) {}},
          // Validation repairs (RepairOptions).
          {"merge_duplicates", "merge points closer than duplicate_tolerance x the bounding-box diagonal",
           flag(&afd::MeshOptions::merge_duplicates)},
          {"duplicate_tolerance", "relative distance below which points are duplicates (1e-12)",
           real_at([](S &s) -> double & { return s.mesh.duplicate_tolerance; }, 0, 1)},
          {"drop_zero_length", "drop zero-length segments", flag(&afd::MeshOptions::drop_zero_length)},
          {"split_on_segment", "split segments at input points on them",
           flag(&afd::MeshOptions::split_on_segment)},
          {"merge_overlaps", "merge collinear overlapping segments", flag(&afd::MeshOptions::merge_overlaps)},
          {"split_crossings", "split crossing interior constraints at their crossing",
           flag(&afd::MeshOptions::split_crossings)},
          {"max_repair_rounds", "rounds of the splitting repairs (8)",
           count_at([](S &s) -> unsigned & { return s.mesh.max_repair_rounds; })},
          {"repair",
           "repairs by name, as --repair: 'duplicates', 'zero-length', 'on-segment', 'overlaps', "
           "'crossings', 'all' (a string or a list)",
           set_repair},
          // Stage 3, the interior front (FrontOptions).
          {"front_spacing", "candidates closer than spacing x h to a node are merged or dropped (0.75)",
           real_at([](S &s) -> double & { return s.mesh.front.spacing; }, 0, 1.5, true)},
          {"front_merge_move", "how far a merged node moves to the candidate, 0.5 = the paper (0)",
           real_at([](S &s) -> double & { return s.mesh.front.merge_move; }, 0, 1)},
          {"front_equal_legs", "candidate at the apex of equal legs h (True) or by eq. (5) (False)",
           flag_at([](S &s) -> bool & { return s.mesh.front.equal_legs; })},
          {"front_method",
           "how the interior nodes are placed: 'advancing-front' (the paper's, default) or "
           "'frontal-delaunay' "
           "(Rebay's points on the Voronoi edges of the front, as Gmsh's Frontal-Delaunay)",
           [](S &s, py::handle v, const char *n) {
             if (!py::isinstance<py::str>(v) ||
                 !afd::parse_front_method(v.cast<std::string>(), s.mesh.front.method))
               throw option_error(n,
                                  "the front method must be 'advancing-front' or 'frontal-delaunay', got " +
                                      py::repr(v).cast<std::string>());
           }},
          {"front_accept_ratio",
           "frontal-delaunay: a triangle is done below this circumradius over the equilateral one's (1.22)",
           real_at([](S &s) -> double & { return s.mesh.front.accept_ratio; }, 1, 4, true)},
          {"front_budget_factor", "iteration budget per estimated node (50)",
           real_at([](S &s) -> double & { return s.mesh.front.budget_factor; }, 0, inf, true)},
          {"front_boundary_growth", "growth rate of h away from fine input vertices (0.3)",
           real_at([](S &s) -> double & { return s.mesh.front.boundary_growth; }, 0, inf, true)},
          {"front_boundary_step",
           "size next to input vertices closer than h steps to 0.85 h if within this factor (2; 1 = grade)",
           real_at([](S &s) -> double & { return s.mesh.front.boundary_step; }, 1, 10)},
          {"front_gap_factor",
           "boundary nodes at most this x the width of gaps narrower than h (1; 0 = off; else in [0.25, 4])",
           real_at([](S &s) -> double & { return s.mesh.front.gap_factor; }, 0, 4)},
          {"front_gap_budget",
           "the narrow gaps' nodes only if they add at most this x the other boundary nodes (4; 0 = no "
           "budget)",
           real_at([](S &s) -> double & { return s.mesh.front.gap_budget; }, 0, 1e15)},
          {"front_boundary_grading",
           "pull h down next to input vertices closer than h (True; False = the paper)",
           flag_at([](S &s) -> bool & { return s.mesh.front.boundary_grading; })},
          // Stage 5, smoothing (SmoothingOptions).
          {"smoothing_max_iterations", "passes of eq. (9) (2)",
           count_at([](S &s) -> unsigned & { return s.mesh.smoothing.max_iterations; })},
          {"smoothing_tolerance", "stop when the largest move is below this x the edge length (1e-3)",
           real_at([](S &s) -> double & { return s.mesh.smoothing.tolerance; }, 0, inf)},
          {"smoothing_flips", "Delaunay flips between smoothing passes (True)",
           flag_at([](S &s) -> bool & { return s.mesh.smoothing.flips; })},
          {"smoothing_keep_worst_shape", "refuse moves that worsen the worst triangle of a star (True)",
           flag_at([](S &s) -> bool & { return s.mesh.smoothing.keep_worst_shape; })},
          {"smoothing_equilateral_iterations", "passes towards equilateral apexes after eq. (9) (8)",
           count_at([](S &s) -> unsigned & { return s.mesh.smoothing.equilateral_iterations; })},
          {"smoothing_slide_boundary", "boundary nodes slide along straight segments (True)",
           flag_at([](S &s) -> bool & { return s.mesh.smoothing.slide_boundary; })},
          {"max_elements", "refuse size fields that would make more triangles (0 = no limit)",
           count_at([](S &s) -> std::size_t & { return s.mesh.max_elements; },
                    std::numeric_limits<long long>::max())},
          {"max_memory",
           "refuse runs whose estimated peak memory is above this many bytes, before meshing (0 = no limit; "
           "afdmesh.available_memory() is what the machine has)",
           count_at([](S &s) -> std::size_t & { return s.mesh.max_memory_bytes; },
                    std::numeric_limits<long long>::max())},
          {"region_h_max", "upper bound of h per region id: {2: 0.05} (graded around the region)",
           [](S &s, py::handle v, const char *n) {
             if (!py::isinstance<py::dict>(v))
               throw option_error(n, "expected a dict {region id: largest h}");
             for (auto item : py::reinterpret_borrow<py::dict>(v))
               s.mesh.region_h_max[int(as_integer(item.first, n, std::numeric_limits<int>::min(),
                                                  std::numeric_limits<int>::max()))] =
                   as_real(item.second, n, 0, inf, true);
           }},
          // Parallel meshing by decomposition (MeshOptions::part_triangles, threads).
          {"part_triangles",
           "cut a domain asking for at least twice this many triangles into parts of about this many, meshed "
           "apart and joined (500000; 0 = never cut)",
           real_at([](S &s) -> double & { return s.mesh.part_triangles; }, 0, inf)},
          {"threads", "threads that mesh the parts (0 = every core); the mesh is the same for every count",
           count_at([](S &s) -> unsigned & { return s.mesh.threads; })},
          // Stage 6, improvement rounds.
          {"improvement_rounds", "re-triangulation rounds removing nodes of small angles (3)",
           count_at([](S &s) -> unsigned & { return s.mesh.improvement_rounds; })},
          {"min_angle_deg", "angle target of the improvement rounds, degrees (30)",
           real_at([](S &s) -> double & { return s.mesh.min_angle_deg; }, 0, 60)},
          // Stage 7, quadrilaterals (QuadOptions; the kind is mesh()'s `elements`).
          {"region_elements", "element kind per region id: {1: 'mixed', 2: 'tri'}", set_region_elements},
          {"quads_max_angle_deviation_deg", "merged quads have every angle within 90 +- this (45)",
           real_at([](S &s) -> double & { return s.mesh.quads.max_angle_deviation_deg; }, 0, 90, true)},
          {"quads_max_quality", "also require f_Q <= this (0 = no bound)",
           real_at([](S &s) -> double & { return s.mesh.quads.max_quality; }, 0, inf)},
          {"quads_split_max_angle_deviation_deg", "the pairs' limit in all-quad regions (75)",
           real_at([](S &s) -> double & { return s.mesh.quads.split_max_angle_deviation_deg; }, 0, 90, true)},
          {"quads_augment", "improve the matching by augmenting paths (True)",
           flag_at([](S &s) -> bool & { return s.mesh.quads.augment; })},
          {"quads_max_augmenting_depth", "longest augmenting path, in pairs (6)",
           count_at([](S &s) -> unsigned & { return s.mesh.quads.max_augmenting_depth; })},
          {"quads_patches", "four triangles into three quads, Figure 7(b) (True)",
           flag_at([](S &s) -> bool & { return s.mesh.quads.patches; })},
          {"quads_smoothing_max_iterations", "eq. (9) passes after the conversion (2)",
           count_at([](S &s) -> unsigned & { return s.mesh.quads.smoothing.max_iterations; })},
          {"quads_smoothing_tolerance", "their move tolerance (1e-2)",
           real_at([](S &s) -> double & { return s.mesh.quads.smoothing.tolerance; }, 0, inf)},
          {"quads_smoothing_flips", "flips in that smoothing (True)",
           flag_at([](S &s) -> bool & { return s.mesh.quads.smoothing.flips; })},
          {"quads_smoothing_keep_worst_shape", "keep-worst-shape rule in that smoothing (True)",
           flag_at([](S &s) -> bool & { return s.mesh.quads.smoothing.keep_worst_shape; })},
          {"quads_smoothing_equilateral_iterations", "equilateral passes in that smoothing (8)",
           count_at([](S &s) -> unsigned & { return s.mesh.quads.smoothing.equilateral_iterations; })},
          {"quads_smoothing_slide_boundary", "boundary nodes slide in the mixed smoothing (True)",
           flag_at([](S &s) -> bool & { return s.mesh.quads.smoothing.slide_boundary; })},
          {"quads_shape_iterations", "shape passes of the mixed smoothing (8)",
           count_at([](S &s) -> unsigned & { return s.mesh.quads.shape_iterations; })},
          {"quads_smooth_before_split", "all-quad: smooth the merged mesh before the split (True)",
           flag_at([](S &s) -> bool & { return s.mesh.quads.smooth_before_split; })},
          {"quads_resmooth_angle_deviation_deg", "all-quad: re-smooth quads outside 90 +- this (37)",
           real_at([](S &s) -> double & { return s.mesh.quads.resmooth_angle_deviation_deg; }, 0, 90)},
          {"quads_presplit_shape_iterations", "shape passes before the split (4)",
           count_at([](S &s) -> unsigned & { return s.mesh.quads.presplit_shape_iterations; })},
          {"quads_resmooth_shape_iterations", "shape passes after the split (4)",
           count_at([](S &s) -> unsigned & { return s.mesh.quads.resmooth_shape_iterations; })},
          {"quads_all_quad_size_factor", "all-quad meshes: triangles made at this x h (2)",
           real_at([](S &s) -> double & { return s.mesh.quads.all_quad_size_factor; }, 0, inf, true)},
          // The density field (DensityFieldOptions), as the JSON "size" object.
          {"n_nearest", "density points per interpolation, eqs. (1)-(2) (4)",
           [](S &s, py::handle v, const char *n) {
             s.density.n_nearest = unsigned(as_integer(v, n, 1, 1000));
           }},
          {"weighted", "use eq. (2) with the density points' weights (False)",
           flag_at([](S &s) -> bool & { return s.density.weighted; })},
          {"h_min", "clamp the size field from below (0 = none)",
           real_at([](S &s) -> double & { return s.density.h_min; }, 0, inf)},
          {"h_max", "clamp the size field from above (0 = none)",
           real_at([](S &s) -> double & { return s.density.h_max; }, 0, inf)},
          {"gradation", "limit |grad h| (0 = none)",
           real_at([](S &s) -> double & { return s.density.gradation; }, 0, inf)},
          // The JSON input's and the command line's names for the same fields.
          {"spacing", "= front_spacing (JSON, --spacing)",
           real_at([](S &s) -> double & { return s.mesh.front.spacing; }, 0, 1.5, true)},
          {"smoothing_iterations", "= smoothing_max_iterations (JSON, --smoothing-iterations)",
           count_at([](S &s) -> unsigned & { return s.mesh.smoothing.max_iterations; })},
          {"equilateral_iterations", "= smoothing_equilateral_iterations (--equilateral-iterations)",
           count_at([](S &s) -> unsigned & { return s.mesh.smoothing.equilateral_iterations; })},
          {"flips", "= smoothing_flips (JSON; --no-flips)",
           flag_at([](S &s) -> bool & { return s.mesh.smoothing.flips; })},
          {"min_angle", "= min_angle_deg (--min-angle)",
           real_at([](S &s) -> double & { return s.mesh.min_angle_deg; }, 0, 60)},
          {"quad_angle", "= quads_max_angle_deviation_deg (JSON, --quad-angle)",
           real_at([](S &s) -> double & { return s.mesh.quads.max_angle_deviation_deg; }, 0, 90, true)},
          {"quad_quality", "= quads_max_quality (JSON, --quad-quality)",
           real_at([](S &s) -> double & { return s.mesh.quads.max_quality; }, 0, inf)},
          {"progress",
           "callable(stage: str, fraction: float), called at each stage's start, about every 1 % of the long "
           "stages and at the end",
           [](S &s, py::handle v, const char *n) {
             if (!v.is_none() && !PyCallable_Check(v.ptr()))
               throw option_error(n, "expected a callable(stage, fraction) or None");
             s.progress = py::reinterpret_borrow<py::object>(v);
           }},
      };
      return options;
    }

    void apply_options(Settings &s, const py::dict &options)
    {
      const auto &table = option_table();
      // paper=True first: the other keywords then change the paper's settings (as
      // afdmesh --paper with further flags).
      if (options.contains("paper"))
        if (as_bool(options["paper"], "paper"))
          s.mesh = afd::paper_method(s.mesh);
      for (auto item : options)
        {
          const std::string name = py::str(item.first);
          if (name == "paper")
            continue;
          const auto it =
              std::find_if(table.begin(), table.end(), [&](const Option &o) { return name == o.name; });
          if (it == table.end())
            throw afd::OptionError("unknown option '" + name + "' (afdmesh.options() lists them)");
          it->set(s, item.second, it->name);
        }
    }

    afd::ElementKind element_kind(py::handle elements)
    {
      return as_kind(elements, "elements");
    }

    int element_order(py::handle order)
    {
      return int(as_integer(order, "order", 1, 2));
    }

    /// A domain from arrays, numbered as given (no merging of equal points: a
    /// duplicate is a DuplicatePointError unless merge_duplicates). Triangle's rule
    /// for a bare PSLG: what is enclosed is meshed, holes and regions by seed points.
    afd::Domain domain_from_arrays(py::handle points, py::handle segments, py::handle holes,
                                   py::handle regions)
    {
      afd::Domain d;
      d.source                            = "<arrays>";
      d.fill_rule                         = afd::FillRule::exterior;
      d.points                            = read_points(points, "points");
      std::size_t                  n_cols = 0;
      const std::vector<long long> s      = read_integer_rows(segments, "segments", 2, 3, n_cols);
      const long long              n      = static_cast<long long>(d.points.size());
      for (std::size_t i = 0; i < s.size() / n_cols; ++i)
        {
          afd::Segment seg;
          for (std::size_t k = 0; k < 2; ++k)
            {
              const long long v = s[i * n_cols + k];
              if (v < 0 || v >= n)
                {
                  afd::Location loc;
                  loc.segment = int(i);
                  throw afd::InputError("segments: segment " + std::to_string(i) + " refers to point " +
                                            std::to_string(v) + ", but points has " + std::to_string(n) +
                                            " rows",
                                        loc);
                }
              (k == 0 ? seg.a : seg.b) = afd::VertexId(v);
            }
          if (n_cols == 3)
            {
              const long long marker = s[i * n_cols + 2];
              if (marker < std::numeric_limits<int>::min() || marker > std::numeric_limits<int>::max())
                {
                  afd::Location loc;
                  loc.segment = int(i);
                  throw afd::InputError("segments: the marker of segment " + std::to_string(i) +
                                            " does not fit in a 32-bit int",
                                        loc);
                }
              seg.marker = int(marker);
            }
          d.segments.push_back(seg);
          d.segment_loop.push_back(-1);
          d.segment_index.push_back(int(i));
        }
      d.point_line.assign(d.points.size(), -1);
      if (!holes.is_none())
        d.hole_seeds = read_points(holes, "holes");
      if (!regions.is_none())
        {
          std::size_t               cols = 0;
          const std::vector<double> r    = read_real_rows(regions, "regions", 3, 3, cols);
          for (std::size_t i = 0; i < r.size() / 3; ++i)
            {
              const double id = r[3 * i + 2];
              if (id != std::floor(id) || std::abs(id) > std::numeric_limits<int>::max())
                {
                  afd::Location loc;
                  loc.where = afd::Point{r[3 * i], r[3 * i + 1]};
                  throw afd::InputError("regions: row " + std::to_string(i) + " has region id " +
                                            std::to_string(id) + ", not an integer",
                                        loc);
                }
              d.region_seeds.push_back({{r[3 * i], r[3 * i + 1]}, int(id)});
            }
        }
      // A seed outside every segment's reach would silently do nothing (Triangle's rule
      // looks for the part around it): refuse the ones outside the bounding box.
      const afd::BoundingBox box     = d.bounding_box();
      auto                   outside = [&](afd::Point p) {
        return p.x < box.lo.x || p.x > box.hi.x || p.y < box.lo.y || p.y > box.hi.y;
      };
      for (std::size_t i = 0; i < d.hole_seeds.size(); ++i)
        if (outside(d.hole_seeds[i]))
          {
            afd::Location loc;
            loc.where = d.hole_seeds[i];
            throw afd::HoleOutsideError(
                "holes: hole " + std::to_string(i) + " lies outside the points' bounding box", loc);
          }
      for (std::size_t i = 0; i < d.region_seeds.size(); ++i)
        if (outside(d.region_seeds[i].point))
          {
            afd::Location loc;
            loc.where = d.region_seeds[i].point;
            throw afd::InputError(
                "regions: region seed " + std::to_string(i) + " lies outside the points' bounding box", loc);
          }
      return d;
    }

    std::vector<afd::DensityPoint> density_from_array(py::handle density)
    {
      std::size_t                    cols = 0;
      const std::vector<double>      v    = read_real_rows(density, "density", 3, 4, cols);
      std::vector<afd::DensityPoint> out(v.size() / cols);
      for (std::size_t i = 0; i < out.size(); ++i)
        {
          out[i].point = {v[cols * i], v[cols * i + 1]};
          out[i].h     = v[cols * i + 2];
          if (cols == 4)
            out[i].weight = v[cols * i + 3];
        }
      return out;
    }

    /// What makes one run: the domain, its sizes, options and analysis input.
    struct Job
    {
      afd::Domain                    domain;
      std::optional<double>          h;
      std::vector<afd::DensityPoint> density;
      Settings                       settings;
      afd::AnalysisInput             analysis;
    };

    /// Carries a Python exception raised in the progress callback out of the pipeline.
    struct Interrupted
    {
    };

    MeshData run(Job job)
    {
      if (job.h && !job.density.empty())
        throw afd::OptionError("give h or density, not both");
      std::unique_ptr<afd::SizeField> size;
      if (!job.density.empty())
        {
          // Points that all lie far from the domain are almost always in other units.
          afd::check_density_points(job.density, job.domain.bounding_box(), "density");
          job.settings.density.bounds = job.domain.bounding_box();
          size = std::make_unique<afd::DensitySizeField>(job.density, job.settings.density);
        }
      else if (job.h)
        {
          if (!(*job.h > 0.0) || !std::isfinite(*job.h))
            throw afd::SizeFieldError("h must be positive and finite, got " + std::to_string(*job.h));
          size = std::make_unique<afd::UniformSizeField>(*job.h);
        }
      else
        throw afd::OptionError("no element size given: pass h=H or density=array of (x, y, h[, w]) rows");

      // The callback and Ctrl-C: checked with the GIL at every progress report (each
      // stage's start and about every 1 % of the long stages).
      py::object       callback = job.settings.progress;
      py::object       error_type, error_value, error_trace;
      afd::MeshOptions options = job.settings.mesh;
      // The memory estimate counts the midside nodes of the orders asked for.
      options.estimate_order = job.analysis.default_order;
      for (const afd::MaterialSpec &m : job.analysis.materials)
        options.estimate_order = std::max(options.estimate_order, m.order);
      options.progress = [&](const std::string &stage, double fraction) {
        py::gil_scoped_acquire gil;
        bool                   failed = PyErr_CheckSignals() != 0;
        if (!failed && !callback.is_none())
          {
            PyObject *r = PyObject_CallFunction(callback.ptr(), "sd", stage.c_str(), fraction);
            failed      = r == nullptr;
            Py_XDECREF(r);
          }
        if (failed)
          {
            PyObject *t = nullptr, *v = nullptr, *tb = nullptr;
            PyErr_Fetch(&t, &v, &tb);
            error_type  = py::reinterpret_steal<py::object>(t);
            error_value = py::reinterpret_steal<py::object>(v);
            error_trace = py::reinterpret_steal<py::object>(tb);
            throw Interrupted{};
          }
      };

      MeshData data;
      try
        {
          py::gil_scoped_release no_gil;
          // The quad split puts new boundary nodes on the true curves; `curved` outlives the run.
          const afd::Domain curved = job.domain;
          if (!curved.curves.empty())
            options.quads.curve_midpoint = afd::curve_midpoints(curved);
          const afd::Mesher mesher(std::move(job.domain), options);
          data.result = mesher.generate(*size);
          data.domain = mesher.domain();
          data.result.repairs.insert(data.result.repairs.begin(), mesher.repairs().begin(),
                                     mesher.repairs().end());
          afd::make_higher_order(data.result.mesh, data.domain, job.analysis);
          data.stages = afd::compute_stage_sets(data.result.mesh, data.domain, job.analysis.stages);
        }
      catch (const Interrupted &)
        {
          PyErr_Restore(error_type.release().ptr(), error_value.release().ptr(), error_trace.release().ptr());
          throw py::error_already_set();
        }
      data.analysis = std::move(job.analysis);
      return data;
    }

    /// A unique temporary file name with extension `ext` (several threads may write at once).
    std::filesystem::path temporary_path(const std::string &ext)
    {
      static std::atomic<unsigned long> counter{0};
      return std::filesystem::temp_directory_path() /
             ("afdmesh-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext);
    }

    /// Runs `write(path)` on a temporary file and returns its content.
    template <class Write> std::string write_to_string(const std::string &ext, Write write)
    {
      const std::filesystem::path path = temporary_path(ext);
      struct Remove
      {
        const std::filesystem::path &p;
        ~Remove()
        {
          std::error_code e;
          std::filesystem::remove(p, e);
        }
      } remove{path};
      write(path.string());
      std::ifstream      in(path, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }

    std::string lower_extension(const std::string &path)
    {
      std::string ext = std::filesystem::path(path).extension().string();
      for (char &c : ext)
        c = char(std::tolower(static_cast<unsigned char>(c)));
      return ext;
    }

    void write_file(const MeshData &d, const std::string &path, const std::string &colour, bool one_tag,
                    bool interior_edges)
    {
      const std::string ext = lower_extension(path);
      if (ext == ".msh")
        {
          afd::MshOptions msh;
          msh.one_tag_per_entity = one_tag;
          msh.interior_edges     = interior_edges;
          afd::write_msh(d.result.mesh, d.analysis, d.stages, path, msh);
        }
      else if (ext == ".vtu")
        afd::write_vtu(d.result.mesh, d.stages, path);
      else if (ext == ".svg")
        {
          afd::SvgOptions svg;
          if (colour != "region" && colour != "quality")
            throw afd::OptionError("colour must be 'region' or 'quality', got '" + colour + "'");
          svg.colour =
              colour == "quality" ? afd::SvgOptions::Colour::quality : afd::SvgOptions::Colour::region;
          afd::write_svg(d.result.mesh, path, svg);
        }
      else
        {
          afd::Location loc;
          loc.file = path;
          throw afd::OptionError("unsupported output file type '" + ext +
                                     "': supported are .msh (Gmsh 4.1), .vtu (VTK) and .svg; the report and "
                                     "the analysis model have write_report() and write_analysis()",
                                 loc);
        }
    }

    py::dict times_dict(const afd::StageTimes &t)
    {
      py::dict d;
      d["validation"]             = t.validation;
      d["boundary_nodes"]         = t.boundary_nodes;
      d["boundary_triangulation"] = t.boundary_triangulation;
      d["interior_nodes"]         = t.interior_nodes;
      d["triangulation"]          = t.triangulation;
      d["smoothing"]              = t.smoothing;
      d["improvement"]            = t.improvement;
      d["quality"]                = t.quality;
      d["quads"]                  = t.quads;
      d["cuts"]                   = t.cuts;
      d["parts"]                  = t.parts;
      d["total"]                  = t.total;
      return d;
    }

    /// MeshResult::partition, with the names of the report's "partition" block.
    py::dict partition_dict(const afd::PartitionReport &p)
    {
      py::dict d;
      d["parts"]             = p.parts;
      d["cuts"]              = p.cuts;
      d["dropped_cuts"]      = p.dropped;
      d["cut_nodes"]         = p.cut_nodes;
      d["threads"]           = p.threads;
      d["cut_triangles"]     = p.n_cut_triangles;
      d["all_triangles"]     = p.n_all_triangles;
      d["cut_mean_f_T"]      = p.cut_mean_quality;
      d["all_mean_f_T"]      = p.all_mean_quality;
      d["cut_min_angle_deg"] = p.cut_min_angle_deg;
      d["all_min_angle_deg"] = p.all_min_angle_deg;
      return d;
    }

    /// The input model read from a file, before meshing.
    struct Input
    {
      afd::InputModel model;
    };

    Job job_from_input(const Input &in, py::handle h, py::handle density, py::handle elements,
                       py::handle order, const py::dict &options)
    {
      Job job;
      job.domain           = in.model.domain;
      job.settings.mesh    = in.model.mesh_options;
      job.settings.density = in.model.density_options;
      job.analysis         = in.model.analysis;
      apply_options(job.settings, options);
      if (!elements.is_none())
        {
          // As afdmesh --elements: every region (the input's per-region kinds dropped).
          job.settings.mesh.quads.kind = element_kind(elements);
          job.settings.mesh.quads.region_kind.clear();
        }
      if (!order.is_none())
        {
          job.analysis.default_order = element_order(order);
          for (afd::MaterialSpec &m : job.analysis.materials)
            m.order = job.analysis.default_order;
        }
      // Sizes as afdmesh: h, else density (the call's, else the file's), else the file's h.
      if (!density.is_none())
        job.density = density_from_array(density);
      if (!h.is_none())
        job.h = as_real(h, "h", 0, inf, true);
      if (job.density.empty() && !job.h)
        {
          if (!in.model.density.empty())
            job.density = in.model.density;
          else
            job.h = in.model.h;
        }
      return job;
    }

    py::array_t<double> density_array(const std::vector<afd::DensityPoint> &density)
    {
      py::array_t<double> a({py::ssize_t(density.size()), py::ssize_t(4)});
      auto                r = a.mutable_unchecked<2>();
      for (std::size_t i = 0; i < density.size(); ++i)
        {
          const py::ssize_t k = py::ssize_t(i);
          r(k, 0)             = density[i].point.x;
          r(k, 1)             = density[i].point.y;
          r(k, 2)             = density[i].h;
          r(k, 3)             = density[i].weight;
        }
      return a;
    }
  } // namespace

  py::object wrap_mesh(MeshData data)
  {
    return py::cast(std::make_shared<MeshData>(std::move(data)));
  }

  void init_mesh(py::module_ &m)
  {
    m.def("available_memory", &afd::available_memory_bytes,
          "Bytes of memory this process can still use (Linux: MemAvailable and the cgroup limit; 0 when "
          "unknown), for the max_memory option.");
    m.def(
        "_options",
        [] {
          py::dict d;
          for (const Option &o : option_table())
            d[o.name] = o.doc;
          return d;
        },
        "The keyword options of mesh() and Input.mesh(), name -> description.");

    m.def(
        "_mesh",
        [](py::handle points, py::handle segments, py::handle holes, py::handle regions, py::handle h,
           py::handle density, py::handle elements, py::handle order, const py::dict &options) {
          Job job;
          job.domain = domain_from_arrays(points, segments, holes, regions);
          apply_options(job.settings, options);
          job.settings.mesh.quads.kind = element_kind(elements);
          job.analysis.default_order   = element_order(order);
          if (!h.is_none())
            job.h = as_real(h, "h", 0, inf, true);
          if (!density.is_none())
            job.density = density_from_array(density);
          return wrap_mesh(run(std::move(job)));
        },
        py::arg("points"), py::arg("segments"), py::arg("holes"), py::arg("regions"), py::arg("h"),
        py::arg("density"), py::arg("elements"), py::arg("order"), py::arg("options"));

    py::class_<Input, std::shared_ptr<Input>>(
        m, "Input",
        "A domain read from a file (afdmesh.read): its geometry, sizes, "
        "options and analysis model. Input.mesh() meshes it.")
        .def_property_readonly(
            "points", [](const Input &in) { return points_array(in.model.domain.points); },
            "(n, 2) float64: the input points (copy)")
        .def_property_readonly(
            "segments",
            [](const Input &in) {
              std::vector<long long> s;
              for (const afd::Segment &seg : in.model.domain.segments)
                s.insert(s.end(), {(long long)seg.a, (long long)seg.b, (long long)seg.marker});
              return copy_array(s, 3);
            },
            "(m, 3) int64: segment end points and marker")
        .def_property_readonly(
            "holes", [](const Input &in) { return points_array(in.model.domain.hole_seeds); },
            "(k, 2) float64: hole seed points")
        .def_property_readonly(
            "regions",
            [](const Input &in) {
              std::vector<double> r;
              for (const afd::RegionSeed &s : in.model.domain.region_seeds)
                r.insert(r.end(), {s.point.x, s.point.y, double(s.region_id)});
              return copy_array(r, 3);
            },
            "(k, 3) float64: region seeds x, y, region id")
        .def_property_readonly(
            "h",
            [](const Input &in) { return in.model.h ? py::object(py::float_(*in.model.h)) : py::none(); },
            "the file's uniform h, or None")
        .def_property_readonly(
            "density",
            [](const Input &in) {
              return in.model.density.empty() ? py::object(py::none())
                                              : py::object(density_array(in.model.density));
            },
            "(k, 4) float64 density points x, y, h, w of the file, or None")
        .def_property_readonly(
            "n_curves", [](const Input &in) { return in.model.domain.curves.size(); },
            "number of curved segments' curves")
        .def_property_readonly(
            "source", [](const Input &in) { return in.model.domain.source; }, "the file read")
        .def_property_readonly(
            "repairs",
            [](const Input &in) {
              py::list l;
              for (const afd::Repair &r : in.model.repairs)
                l.append(r.what);
              return l;
            },
            "what the reader normalised (loop orientation, merged points)")
        .def_property_readonly(
            "has_analysis", [](const Input &in) { return !in.model.analysis.empty(); },
            "True when the file has materials, conditions, loads, stresses or stages")
        .def(
            "_mesh",
            [](const Input &in, py::handle h, py::handle density, py::handle elements, py::handle order,
               const py::dict &options) {
              return wrap_mesh(run(job_from_input(in, h, density, elements, order, options)));
            },
            py::arg("h"), py::arg("density"), py::arg("elements"), py::arg("order"), py::arg("options"));

    m.def(
        "_read",
        [](const std::string &path) {
          auto in   = std::make_shared<Input>();
          in->model = afd::read_input(path);
          return in;
        },
        py::arg("path"));
    m.def(
        "_read_json_string",
        [](const std::string &text, const std::string &source) {
          auto in   = std::make_shared<Input>();
          in->model = afd::read_json_string(text, source);
          return in;
        },
        py::arg("text"), py::arg("source"));
    m.def(
        "_read_density", [](const std::string &path) { return density_array(afd::read_density(path)); },
        py::arg("path"));

    using D = MeshData;
    py::class_<D, std::shared_ptr<D>> mesh(m, "Mesh");
    mesh.def_property_readonly(
            "points",
            [](py::object self) {
              const auto &p = self.cast<const D &>().result.mesh.points;
              return view<double>(p.data(), p.size(), 2, sizeof(afd::Point), sizeof(double), self);
            },
            "(n, 2) float64 view: node coordinates (corners, then the midside nodes of order 2)")
        .def_property_readonly(
            "vertex_flags",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.vertex_flags, 0, self);
            },
            "(n,) uint8 view: 1 = input point, 2 = on an input segment")
        .def_property_readonly(
            "triangles",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.triangles, 3, self);
            },
            "(t, 3) uint32 view: corner nodes, counter-clockwise")
        .def_property_readonly(
            "neighbors",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.neighbors, 3, self);
            },
            "(t, 3) uint32 view: the triangle across edge (v_k, v_k+1); 4294967295 on the boundary or where "
            "the neighbour is a quad")
        .def_property_readonly(
            "triangle_regions",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.triangle_region, 0, self);
            },
            "(t,) int32 view: region id per triangle")
        .def_property_readonly(
            "quads",
            [](py::object self) { return vector_view(self.cast<const D &>().result.mesh.quads, 4, self); },
            "(q, 4) uint32 view: corner nodes, counter-clockwise")
        .def_property_readonly(
            "quad_regions",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.quad_region, 0, self);
            },
            "(q,) int32 view: region id per quad")
        .def_property_readonly(
            "triangle_midside",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.triangle_midside, 3, self);
            },
            "(t, 3) uint32 view: node on edge (v_k, v_k+1) of each triangle (order 2, and the edges a "
            "transition element shares with order-2 ones; 4294967295 elsewhere; empty for order 1)")
        .def_property_readonly(
            "quad_midside",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.quad_midside, 4, self);
            },
            "(q, 4) uint32 view: midside nodes of the quads (order 2; empty for order 1)")
        .def_property_readonly(
            "quad_centre",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.quad_centre, 0, self);
            },
            "(q,) uint32 view: centre node of 9-node quads (4294967295 for 8-node ones; empty for order 1)")
        .def_property_readonly(
            "triangle_order",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.element_order, 0, self);
            },
            "(t,) uint8 view: 1 or 2 per triangle (empty: all linear)")
        .def_property_readonly(
            "quad_order",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.quad_order, 0, self);
            },
            "(q,) uint8 view: 1 or 2 per quad (empty: all linear)")
        .def_property_readonly(
            "boundary_edges",
            [](py::object self) {
              const auto &e = self.cast<const D &>().result.mesh.boundary_edges;
              return view<afd::VertexId>(e.empty() ? nullptr : &e[0].a, e.size(), 2,
                                         sizeof(afd::BoundaryEdge), sizeof(afd::VertexId), self);
            },
            "(e, 2) uint32 view: every mesh edge on an input segment (a, b), oriented as the segment")
        .def_property_readonly(
            "boundary_markers",
            [](py::object self) {
              const auto &e = self.cast<const D &>().result.mesh.boundary_edges;
              return view<int>(e.empty() ? nullptr : &e[0].marker, e.size(), 0, sizeof(afd::BoundaryEdge), 0,
                               self);
            },
            "(e,) int32 view: the marker of each boundary edge")
        .def_property_readonly(
            "boundary_segments",
            [](py::object self) {
              const auto &e = self.cast<const D &>().result.mesh.boundary_edges;
              return view<afd::SegmentId>(e.empty() ? nullptr : &e[0].segment, e.size(), 0,
                                          sizeof(afd::BoundaryEdge), 0, self);
            },
            "(e,) uint32 view: the input segment of each boundary edge")
        .def_property_readonly(
            "input_vertex",
            [](py::object self) {
              return vector_view(self.cast<const D &>().result.mesh.input_vertex, 0, self);
            },
            "(p,) uint32 view: the mesh node of each input point")
        .def_property_readonly(
            "stages",
            [](py::object self) {
              py::list out;
              for (const afd::StageSet &s : self.cast<const D &>().stages)
                {
                  py::dict d;
                  d["name"]      = s.name;
                  d["action"]    = s.action == afd::StageSpec::Action::excavate ? "excavate" : "construct";
                  d["triangles"] = vector_view(s.elements, 0, self);
                  d["quads"]     = vector_view(s.quads, 0, self);
                  d["nodes"]     = vector_view(s.nodes, 0, self);
                  d["material"]  = s.material ? py::object(py::int_(*s.material)) : py::none();
                  out.append(d);
                }
              return out;
            },
            "the stage sets of the input's stages: dicts with name, action ('excavate' | 'construct'), "
            "triangles, quads, nodes (uint32 views) and material (int or None)")
        .def_property_readonly(
            "n_nodes", [](const D &d) { return d.result.mesh.n_vertices(); }, "number of nodes")
        .def_property_readonly(
            "n_triangles", [](const D &d) { return d.result.mesh.n_triangles(); }, "number of triangles")
        .def_property_readonly(
            "n_quads", [](const D &d) { return d.result.mesh.n_quads(); }, "number of quads")
        .def_property_readonly(
            "domain_area", [](const D &d) { return d.result.domain_area; }, "area of the meshed domain")
        .def_property_readonly(
            "area",
            [](const D &d) {
              double a = 0.0;
              for (const double c : afd::cell_areas(afd::make_mixed_cell_mesh(d.result.mesh)))
                a += c;
              return a;
            },
            "total area of the triangles and quads (as straight-sided cells)")
        .def_property_readonly(
            "times", [](const D &d) { return times_dict(d.result.times); }, "seconds per stage")
        .def_property_readonly(
            "partition", [](const D &d) { return partition_dict(d.result.partition); },
            "how the domain was cut into parts (part_triangles=, threads=) and the triangles along the cuts "
            "against all")
        .def_property_readonly(
            "repairs",
            [](const D &d) {
              py::list l;
              for (const afd::Repair &r : d.result.repairs)
                l.append(r.what);
              return l;
            },
            "repairs validation applied (as asked by the repair options)")
        .def("_report_json",
             [](const D &d) {
               return write_to_string(".json", [&](const std::string &p) { afd::write_report(d.result, p); });
             })
        .def(
            "_svg",
            [](const D &d, const std::string &colour, double width) {
              afd::SvgOptions svg;
              svg.colour =
                  colour == "quality" ? afd::SvgOptions::Colour::quality : afd::SvgOptions::Colour::region;
              svg.width_px = width;
              return write_to_string(".svg",
                                     [&](const std::string &p) { afd::write_svg(d.result.mesh, p, svg); });
            },
            py::arg("colour") = "region", py::arg("width") = 600.0)
        .def(
            "write",
            [](const D &d, const std::string &path, const std::string &colour, bool one_tag,
               bool interior_edges) {
              py::gil_scoped_release no_gil;
              write_file(d, path, colour, one_tag, interior_edges);
            },
            py::arg("path"), py::arg("colour") = "region", py::arg("one_tag") = false,
            py::arg("interior_edges") = false,
            "Writes the mesh; the format follows the extension, as afdmesh -o:\n\n"
            "- .msh: Gmsh 4.1 ASCII with regions, boundary markers, the analysis groups and the stage sets "
            "as\n"
            "  physical groups (one_tag=True: one tag per entity, for deal.II 9.4 as --msh-one-tag;\n"
            "  interior_edges=True also writes marked edges inside the mesh);\n"
            "- .vtu: VTK with region, quality and stage cell data;\n"
            "- .svg: a picture coloured by colour='region' or 'quality'.\n\n"
            "The report (--report) and the analysis model (--analysis) have write_report() and\n"
            "write_analysis().")
        .def(
            "write_report", [](const D &d, const std::string &path) { afd::write_report(d.result, path); },
            py::arg("path"), "Writes the JSON report of afdmesh --report.")
        .def(
            "write_analysis",
            [](const D &d, const std::string &path, const std::string &svg) {
              const afd::AnalysisModel am = afd::interpolate_analysis(d.result.mesh, d.domain, d.analysis);
              afd::write_analysis(d.result.mesh, d.domain, d.analysis, am, path);
              if (!svg.empty())
                afd::write_analysis_svg(d.result.mesh, d.analysis, am, svg);
            },
            py::arg("path"), py::arg("svg") = "",
            "Writes the analysis model as afdmesh --analysis (and its picture as --analysis-svg when svg "
            "names "
            "a file).")
        .def(
            "check",
            [](const D &d) {
              py::gil_scoped_release no_gil;
              return afd::check_mesh(d.result.mesh, d.domain);
            },
            "Runs the invariant checker (orientation, conformity, boundary segments present, nothing outside "
            "the domain, area, Euler characteristic, midside nodes); returns the problems found, [] when "
            "valid.")
        .def_property_readonly(
            "split", [](const D &d) { return d.split; }, "True for a mesh made by split_into_quads")
        .def(
            "quality",
            [](const D &d) {
              const afd::Mesh    &g = d.result.mesh;
              std::vector<double> f(g.n_triangles() + g.n_quads());
              {
                py::gil_scoped_release no_gil;
                for (std::size_t t = 0; t < g.n_triangles(); ++t)
                  f[t] =
                      afd::triangle_quality(g.vertex(afd::TriangleId(t), 0), g.vertex(afd::TriangleId(t), 1),
                                            g.vertex(afd::TriangleId(t), 2));
                for (std::size_t q = 0; q < g.n_quads(); ++q)
                  {
                    const afd::VertexId *v = &g.quads[4 * q];
                    f[g.n_triangles() + q] =
                        afd::quad_quality(g.points[v[0]], g.points[v[1]], g.points[v[2]], g.points[v[3]]);
                  }
              }
              return copy_array(f);
            },
            "The paper's shape factor of every cell, triangles then quads: f_T of eq. (8) (0 for the\n"
            "equilateral triangle) and f_Q of eq. (7) (0 for the square), as the report's statistics and\n"
            "the .vtu's 'quality' use them.");
    init_analysis(mesh);
  }
} // namespace afd_python
