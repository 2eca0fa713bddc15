// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file mesher.cpp
/// The pipeline, stage by stage in the order it runs, with timing and progress: 1
/// validation and the canonical frame (canonical_frame.h), 2 boundary nodes and their
/// triangulation with the regions (boundary_nodes.h, regions.h), 3 interior nodes
/// (interior_front.h), 4 triangulation of all nodes (triangulation.h), 5 smoothing
/// (smoothing.h), 6 quality-improvement rounds (improvement.h), 7 quadrilaterals
/// (quads.h), 8 quality measures (quality.h).
///
/// Specificities of this implementation: every stage runs on the canonical copy of the
/// domain (CanonicalDomain), with the size field seen from it (CanonicalSizeField); the
/// mesh is mapped back to the input at the end. A large domain is cut into parts
/// (pipeline/partition.h) whose stages 3 to 6 run on std::thread: the parts are a
/// few coarse tasks handed out by one atomic counter, which needs no scheduler, and
/// the core library keeps no dependency beyond the standard library (TBB's work
/// stealing pays off for fine-grained loops, which this is not).

#include <afd/core/errors.h>
#include <afd/core/timer.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/improvement.h>
#include <afd/pipeline/interior_front.h>
#include <afd/pipeline/narrow_gaps.h>
#include <afd/pipeline/regions.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/boundary_size.h>
#include <afd/sizing/derived_size.h>
#include <afd/sizing/region_size.h>

#include "core/parallel.h"
#include "pipeline/partition.h"
#include "pipeline/share.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

namespace afd
{
  namespace
  {
    /// The peak resident memory of whole afdmesh runs writing .msh and .vtu
    /// (estimate_peak_bytes; the measured figures are in README, "Memory"): a fixed part
    /// that grows with the search grids until they reach their largest size at about
    /// 10^6 triangles, and bytes per expected triangle measured between 4·10^6 and
    /// 1.6·10^7 triangles (all-quad: 10^6 and 4·10^6 coarse triangles; 6-node triangles:
    /// the peak per triangle at 1.6·10^7, above the growth), all times the margin
    /// (benchmarks/memory_peaks.py; the writers hold a few chunks of their text).
    constexpr double base_bytes              = 12e6;
    constexpr double grid_bytes_per_triangle = 90;
    constexpr double grid_triangles          = 1e6;
    constexpr double bytes_triangle          = 83;
    constexpr double bytes_triangle_order2   = 175;
    constexpr double bytes_mixed             = 86;
    constexpr double bytes_mixed_order2      = 134;
    constexpr double bytes_all_quad          = 215;
    constexpr double bytes_all_quad_order2   = 432;
    constexpr double memory_margin           = 1.1;
    /// With the analysis model file, per element of the result (its JSON document is
    /// the peak): 920 B per triangle at 10^6 and 900 at 4·10^6, 1190 per 6-node
    /// triangle, 1030 per quad of an all-quad mesh (at 5·10^5 quads).
    constexpr double analysis_bytes_per_element        = 950;
    constexpr double analysis_bytes_per_element_order2 = 1250;
    /// Elements per expected triangle (estimate_elements).
    constexpr double quads_per_triangle_all_quad = 2.0;
    constexpr double elements_per_triangle_mixed = 0.52;

    /// The times of the stages and the progress callback: start() announces a stage,
    /// lap() returns the seconds since the previous lap.
    class StageClock
    {
    public:
      explicit StageClock(const std::function<void(const std::string &, double)> &progress)
          : progress_(progress)
      {
      }
      void start(const std::string &stage) const { report(stage, 0.0); }
      void report(const std::string &stage, double fraction) const
      {
        if (progress_)
          progress_(stage, fraction);
      }
      /// The progress of a part of `stage` that is its fractions [from, to]; empty
      /// without a callback, so that the stages skip their ticks.
      StageProgress part(const std::string &stage, double from = 0.0, double to = 1.0) const
      {
        if (!progress_)
          return {};
        return [this, stage, from, to](double f) { progress_(stage, from + (to - from) * f); };
      }
      double lap()
      {
        const double s = seconds_since(tick_);
        tick_          = Clock::now();
        return s;
      }
      double total() const { return seconds_since(t0_); }

    private:
      const std::function<void(const std::string &, double)> &progress_;
      const Clock::time_point                                 t0_   = Clock::now();
      Clock::time_point                                       tick_ = Clock::now();
    };

    /// The meshed domain's area from the boundary triangulation.
    /// @throws InputError when it is not positive (nothing enclosed, or all holes).
    double enclosed_area(const Triangulation &cdt, const std::string &source)
    {
      const double area = labelled_area(cdt);
      if (!(area > 0.0))
        {
          Location where;
          where.file = source;
          throw InputError(
              "the input encloses no area to mesh: no closed loop of segments (or every enclosed part "
              "is a hole); close the outer boundary or give region loops",
              where);
        }
      return area;
    }

    /// The expected triangles, elements and memory of a run whose boundary
    /// triangulation is `cdt`, at the sizes `size`.
    MeshEstimate estimate_run(const Triangulation &cdt, const SizeField &size, const MeshOptions &options)
    {
      MeshEstimate e;
      e.triangles  = expected_triangles(cdt, size);
      e.elements   = estimate_elements(e.triangles, options);
      e.peak_bytes = estimate_peak_bytes(e.triangles, options);
      return e;
    }

    /// Bytes as a person reads them, in the units of --max-memory: "1.23 GiB".
    std::string readable_bytes(double bytes)
    {
      const char *unit[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
      int         k      = 0;
      // At most 3 digits before the point: "1000 MiB" is "0.977 GiB".
      while (bytes >= 1000.0 && k < 5)
        bytes /= 1024.0, ++k;
      std::ostringstream s;
      s.precision(k == 0 ? 0 : 3);
      s << (k == 0 ? std::fixed : std::defaultfloat) << bytes << ' ' << unit[k];
      return s.str();
    }

    /// @throws BudgetError when the size field asks for more than `max_elements`
    /// triangles or more than `max_memory_bytes` of memory (0 = no limit).
    void check_budgets(const MeshEstimate &e, const MeshOptions &options)
    {
      const long long n = static_cast<long long>(e.triangles);
      if (options.max_elements != 0 && e.triangles > static_cast<double>(options.max_elements))
        throw BudgetError("the size field asks for about " + std::to_string(n) +
                          " triangles, more than the element budget of " +
                          std::to_string(options.max_elements) +
                          " (--max-elements); use a larger h or raise the budget");
      if (options.max_memory_bytes != 0 && e.peak_bytes > static_cast<double>(options.max_memory_bytes))
        throw BudgetError("the size field asks for about " + std::to_string(n) +
                          " triangles, which need about " + readable_bytes(e.peak_bytes) +
                          " of memory at the peak, more than the memory budget of " +
                          readable_bytes(static_cast<double>(options.max_memory_bytes)) +
                          " (--max-memory, by default the memory available); use a larger h (the memory "
                          "goes with 1/h^2) or, if the memory is there, raise the budget with --max-memory");
    }

    /// Stage 4: the mesh of the triangulation of all nodes, with the flags, curves and
    /// input vertices of the boundary nodes (vertex ids `ids`), unused vertices dropped.
    Mesh extract_mesh(const Triangulation &cdt, const CanonicalDomain &canonical, const BoundaryNodes &bn,
                      const std::vector<VertexId> &ids)
    {
      const Domain &domain = canonical.canonical();
      Mesh          mesh   = cdt.extract(canonical.tag_marker());
      mesh.vertex_flags.assign(mesh.points.size(), 0);
      mesh.input_vertex.resize(domain.points.size());
      if (!bn.point_curve.empty())
        mesh.vertex_curve.assign(mesh.points.size(), invalid_index);
      for (std::size_t i = 0; i < bn.points.size(); ++i)
        {
          mesh.vertex_flags[ids[i]] |= vertex_boundary;
          if (!bn.point_curve.empty())
            mesh.vertex_curve[ids[i]] = bn.point_curve[i];
          if (i < domain.points.size())
            {
              mesh.vertex_flags[ids[i]] |= vertex_input;
              mesh.input_vertex[i] = ids[i];
            }
        }
      drop_unused_vertices(mesh);
      return mesh;
    }

    /// Stages 4 to 6, repeated while elements worse than the angle target remain: the
    /// constrained Delaunay triangulation of all nodes (§4), smoothing (§5, eqs.
    /// (9)–(11)), then the nodes that make bad elements are merged or removed and the
    /// nodes triangulated again from the boundary triangulation (no local surgery).
    /// `cdt` is the boundary triangulation (`source` makes it again, and the mesh of a
    /// triangulation of all nodes); returns the best round's mesh.
    struct BoundarySource
    {
      std::function<Triangulation(std::vector<VertexId> &ids)>                        triangulate;
      std::function<Mesh(const Triangulation &cdt, const std::vector<VertexId> &ids)> extract;
    };

    Mesh triangulate_and_improve(const MeshOptions &options, const BoundarySource &source, Triangulation cdt,
                                 std::vector<VertexId> &ids, std::vector<Point> interior, MeshResult &result,
                                 StageClock &clock, bool whole_domain)
    {
      Mesh        best;
      std::size_t best_bad = std::numeric_limits<std::size_t>::max();
      for (unsigned round = 0;; ++round)
        {
          // Round 0 is the stages "triangulation" and "smoothing"; each further round is
          // one stage "improvement <round>": its node removal came first (below), then
          // the triangulation and smoothing.
          const std::string round_stage  = "improvement " + std::to_string(round);
          const std::string tri_stage    = round == 0 ? "triangulation" : round_stage;
          const std::string smooth_stage = round == 0 ? "smoothing" : round_stage;
          const double      tri_from = round == 0 ? 0.0 : 0.05, tri_to = round == 0 ? 1.0 : 0.5;
          if (round == 0)
            clock.start(tri_stage);
          if (round > 0)
            cdt = source.triangulate(ids);
          // The insertion is most of the stage; the extraction the rest.
          cdt.insert_points(interior, clock.part(tri_stage, tri_from, tri_from + 0.9 * (tri_to - tri_from)));
          clock.report(tri_stage, tri_from + 0.9 * (tri_to - tri_from));
          Mesh mesh = source.extract(cdt, ids);
          result.times.triangulation += clock.lap();

          if (round == 0)
            clock.start(smooth_stage);
          else
            clock.report(smooth_stage, 0.5);
          // The valence clean-up only for triangle meshes (smoothing.h).
          const SmoothingReport s = smooth(mesh, options.smoothing, !options.quads.any_quads(),
                                           clock.part(smooth_stage, round == 0 ? 0.0 : 0.5, 1.0));
          result.smoothing.iterations += s.iterations;
          result.smoothing.last_max_move = s.last_max_move;
          result.smoothing.n_flips += s.n_flips;
          result.smoothing.n_rejected += s.n_rejected;
          result.times.smoothing += clock.lap();

          // A round is kept only if it leaves fewer bad elements than the best so far.
          const std::size_t n_bad = count_bad_triangles(mesh, options.min_angle_deg);
          if (n_bad >= best_bad)
            break;
          best     = std::move(mesh);
          best_bad = n_bad;
          if (n_bad == 0 || round >= options.improvement_rounds)
            break;
          clock.start("improvement " + std::to_string(round + 1));
          std::vector<Point> improved;
          const std::size_t  n_changed = remove_bad_nodes(best, options.min_angle_deg, improved);
          result.times.improvement += clock.lap();
          if (n_changed == 0)
            break;
          result.n_improved_nodes += n_changed;
          interior = std::move(improved);
        }
      // What the rounds left below the target: local repairs (none if nothing is left).
      // Not for all-quad meshes: their triangles are split into quads, and the repairs
      // measured no better there (mean f_Q up and down by up to 0.025 on the corpus).
      if (best_bad > 0 && options.improvement_rounds > 0 && options.quads.triangle_size_factor() == 1.0)
        {
          clock.start("angle repair");
          // Boundary nodes only where the mesh is the whole domain's (parts must match).
          repair_small_angles(best, options.min_angle_deg, whole_domain);
          result.times.improvement += clock.lap();
        }
      return best;
    }

    /// Stages 3 to 6 of every part of `d` (on up to MeshOptions::threads threads), then
    /// the parts joined and smoothed across the cuts. The calling thread only waits and
    /// reports the parts done (the progress callback is called from it alone: a Python
    /// callback needs the interpreter's lock, which the workers do not hold).
    /// Parts [first, last) of `d`, each meshed on its own (stages 3 to 6), on the
    /// threads; the stage times summed into `result`.
    std::vector<Mesh> mesh_part_range(const detail::Decomposition &d, std::size_t first, std::size_t last,
                                      const MeshOptions &options, const SizeField &h_eff,
                                      std::size_t n_input_points, MeshResult &result, StageClock &clock)
    {
      const std::size_t n = last - first;
      unsigned threads    = options.threads != 0 ? options.threads : std::thread::hardware_concurrency();
      if (!h_eff.thread_safe())
        threads = 1;
      threads = static_cast<unsigned>(std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(n, 1)));
      result.partition.threads = threads;

      std::vector<Mesh>                                      meshes(n);
      std::vector<MeshResult>                                stats(n);
      std::vector<std::exception_ptr>                        errors(n);
      std::atomic<std::size_t>                               next{0};
      std::size_t                                            done = 0;
      std::mutex                                             mutex;
      std::condition_variable                                finished;
      const std::function<void(const std::string &, double)> silent;
      const auto                                             mesh_part = [&](std::size_t k) {
        StageClock            part_clock(silent);
        const detail::Part   &part = d.parts[first + k];
        std::vector<VertexId> ids;
        Triangulation         cdt = part.triangulate(ids);
        std::vector<Point>    interior = generate_interior_nodes(cdt, h_eff, options.front);
        stats[k].times.interior_nodes = part_clock.lap();
        const BoundarySource source{
            [&part](std::vector<VertexId> &part_ids) { return part.triangulate(part_ids); },
            [&](const Triangulation &c, const std::vector<VertexId> &part_ids) {
              Mesh m = part.extract(c, part_ids, d.tag_marker, n_input_points);
              drop_unused_vertices(m);
              return m;
            }};
        meshes[k] = triangulate_and_improve(options, source, std::move(cdt), ids, std::move(interior),
                                                                                        stats[k], part_clock, false);
      };
      const auto work = [&] {
        for (std::size_t k; (k = next++) < n;)
          {
            try
              {
                mesh_part(k);
              }
            catch (...)
              {
                errors[k] = std::current_exception();
              }
            {
              const std::lock_guard<std::mutex> lock(mutex);
              ++done;
            }
            finished.notify_all();
          }
      };

      clock.start("parts");
      const auto t0 = Clock::now();
      if (threads == 1)
        for (std::size_t k = 0; k < n; ++k)
          {
            mesh_part(k); // a failure goes on at once
            clock.report("parts", double(k + 1) / double(n));
          }
      else
        {
          std::vector<std::thread> pool;
          for (unsigned i = 0; i < threads; ++i)
            pool.emplace_back(work);
          std::exception_ptr interrupted;
          try
            {
              std::unique_lock<std::mutex> lock(mutex);
              for (std::size_t reported = 0; reported < n;)
                {
                  finished.wait(lock, [&] { return done > reported; });
                  reported = done;
                  lock.unlock();
                  clock.report("parts", double(reported) / double(n));
                  lock.lock();
                }
            }
          catch (...)
            {
              // The progress callback stopped the run (e.g. Ctrl-C in Python): no new
              // parts, then the workers are joined before the exception goes on.
              interrupted = std::current_exception();
              next        = n;
            }
          for (std::thread &t : pool)
            t.join();
          if (interrupted)
            std::rethrow_exception(interrupted);
        }
      result.times.parts = seconds_since(t0);
      // The first failure in part order, whatever the threads' timing.
      for (const std::exception_ptr &e : errors)
        if (e)
          std::rethrow_exception(e);
      for (const MeshResult &s : stats)
        {
          result.times.interior_nodes += s.times.interior_nodes;
          result.times.triangulation += s.times.triangulation;
          result.times.smoothing += s.times.smoothing;
          result.times.improvement += s.times.improvement;
          result.smoothing.iterations = std::max(result.smoothing.iterations, s.smoothing.iterations);
          result.smoothing.last_max_move =
              std::max(result.smoothing.last_max_move, s.smoothing.last_max_move);
          result.smoothing.n_flips += s.smoothing.n_flips;
          result.smoothing.n_rejected += s.smoothing.n_rejected;
          result.n_improved_nodes += s.n_improved_nodes;
        }
      clock.lap();
      return meshes;
    }

    /// The parts of `d` meshed (mesh_part_range), joined and smoothed across the cuts.
    Mesh mesh_parts(const detail::Decomposition &d, const MeshOptions &options, const SizeField &h_eff,
                    std::size_t n_input_points, std::size_t n_segments, MeshResult &result, StageClock &clock)
    {
      const std::size_t n       = d.parts.size();
      std::vector<Mesh> meshes  = mesh_part_range(d, 0, n, options, h_eff, n_input_points, result, clock);
      const unsigned    threads = result.partition.threads;

      // The join, and the smoothing across the cuts (two rings of free nodes on each
      // side of every cut node).
      clock.start("cuts");
      std::vector<VertexId> cut_vertices;
      std::vector<Index>    cut_line;
      Mesh mesh = detail::merge_parts(meshes, d, n_segments, n_input_points, cut_vertices, cut_line, threads);
      const SmoothingReport s =
          detail::smooth_cuts(mesh, cut_vertices, cut_line, options.smoothing, 2, threads);
      result.smoothing.n_flips += s.n_flips;
      result.smoothing.n_rejected += s.n_rejected;
      // All triangles measured here only when quads follow; else by stage 8 (generate).
      const bool               all = options.quads.any_quads();
      const detail::CutQuality q   = detail::measure_cut_quality(mesh, cut_vertices, all);
      PartitionReport         &pr  = result.partition;
      pr.parts                     = n;
      pr.cuts                      = d.n_cuts;
      pr.dropped                   = d.n_dropped;
      pr.cut_nodes                 = cut_vertices.size();
      pr.n_cut_triangles           = q.n_cut;
      pr.cut_mean_quality          = q.cut_mean_quality;
      pr.cut_min_angle_deg         = q.cut_min_angle_deg;
      if (all)
        {
          pr.n_all_triangles   = q.n_rest;
          pr.all_mean_quality  = q.rest_mean_quality;
          pr.all_min_angle_deg = q.rest_min_angle_deg;
        }
      result.times.cuts += clock.lap();
      return mesh;
    }

    /// Stage 7 (§5, Figure 7): quadrilaterals where the regions ask for them.
    QuadReport make_quads(const CanonicalDomain &canonical, const QuadOptions &options, Mesh &mesh,
                          const StageProgress &progress)
    {
      // The curve midpoints know the input's curves and coordinates: the caller's, or
      // else those of the domain's own curves, so that split points on a curved
      // boundary are on the curve.
      QuadOptions quads = options;
      auto        input = quads.curve_midpoint;
      if (!input && !canonical.input().curves.empty())
        input = curve_midpoints(canonical.input());
      if (input)
        quads.curve_midpoint = [&canonical, input](Index curve, Point a, Point b) {
          const CoordinateFrame &frame = canonical.frame();
          return frame.to_canonical(
              input(canonical.input_curve(curve), frame.to_input(a), frame.to_input(b)));
        };
      QuadReport report = convert_to_quads(mesh, quads, canonical.canonical(), progress);
      // Split points the conversion could not put on their curve (no convex quads
      // with them there): counted, with how far off, in the input's units.
      const Domain          &domain = canonical.canonical();
      const CoordinateFrame &frame  = canonical.frame();
      std::vector<char>      seen(mesh.n_vertices(), 0);
      for (const BoundaryEdge &e : mesh.boundary_edges)
        {
          const Index c =
              e.segment < domain.segments.size() ? domain.segments[e.segment].curve : invalid_index;
          if (c == invalid_index)
            continue;
          const Curve &curve = canonical.input().curves[canonical.input_curve(c)];
          for (const VertexId v : {e.a, e.b})
            if (v < seen.size() && !seen[v] &&
                !(v < mesh.vertex_flags.size() && (mesh.vertex_flags[v] & vertex_input)))
              {
                seen[v]          = 1;
                const double off = curve.distance_to(frame.to_input(mesh.points[v]));
                if (off > 1e-9 * std::max(1.0, curve.length()))
                  {
                    ++report.n_midpoints_on_chord;
                    report.chord_offset = std::max(report.chord_offset, off);
                  }
              }
        }
      return report;
    }

    /// MeshOptions::region_h_max in the canonical frame.
    /// @throws OptionError for a bound that is not positive and finite.
    /// `factor` scales them as the requested size field is (all-quad meshes).
    std::map<int, double> canonical_region_bounds(const MeshOptions &options, const CoordinateFrame &frame,
                                                  double factor)
    {
      std::map<int, double> out;
      for (const auto &[region, h] : options.region_h_max)
        {
          if (!(std::isfinite(h) && h > 0.0))
            {
              std::ostringstream m;
              m << "the size bound of region " << region << " is " << h << "; it must be positive and finite";
              throw OptionError(m.str());
            }
          out[region] = frame.length_to_canonical(factor * h);
        }
      return out;
    }

    /// @throws InputError naming the first bounded region that no part of the domain is.
    void check_bounded_regions_exist(const Triangulation &cdt, const std::map<int, double> &bounds,
                                     const MeshOptions &options, const std::string &source)
    {
      std::map<int, bool> found;
      for (const auto &[region, h] : bounds)
        found[region] = false;
      for (TriangleId t = 0; t < cdt.n_triangles(); ++t)
        if (cdt.is_live(t) && !cdt.touches_super(t))
          if (const auto it = found.find(cdt.label(t)); it != found.end())
            it->second = true;
      for (const auto &[region, any] : found)
        if (!any)
          {
            Location where;
            where.file = source;
            std::ostringstream m;
            m << "region " << region << " has a size bound (h at most " << options.region_h_max.at(region)
              << "), but no part of the domain is region " << region
              << ": check the region ids of the loops, seeds or regional attributes";
            throw InputError(m.str(), where);
          }
    }
    /// Stage 2 and the size fields of the later stages: the boundary nodes (§3.2, eqs.
    /// (3)–(4)) and their constrained triangulation, which gives the regions, the
    /// inside test and the initial front. Neither copied nor moved: the size fields
    /// refer to each other.
    struct BoundaryStage
    {
      BoundaryStage(const CanonicalDomain &domain, const MeshOptions &options, const SizeField &requested,
                    StageClock &clock, MeshResult &result)
          // All-quad meshes: splitting halves every edge, so the triangles are made coarser.
          : coarser(requested, options.quads.triangle_size_factor())
          // Every stage runs in the canonical frame (CanonicalDomain).
          , size(coarser.factor() != 1.0 ? static_cast<const SizeField &>(coarser) : requested,
                 domain.frame(), domain.input().source)
      {
        // Sizes bounded per region: the regions are read off a first boundary
        // triangulation at the requested sizes, then everything runs on the bounded field.
        if (!options.region_h_max.empty())
          {
            clock.start("boundary nodes");
            const std::map<int, double> bounds =
                canonical_region_bounds(options, domain.frame(), coarser.factor());
            std::vector<VertexId> first_ids;
            region_cdt.emplace(
                triangulate_boundary(place_boundary_nodes(domain.canonical(), size), domain, first_ids));
            check_bounded_regions_exist(*region_cdt, bounds, options, domain.input().source);
            bounded.emplace(size, *region_cdt, bounds, options.front.boundary_growth);
          }
        const SizeField &sized = bounded ? static_cast<const SizeField &>(*bounded) : size;

        clock.start("boundary nodes");
        // All-quad regions (meshed at twice h, then split): curves in pieces of at
        // most 90° (a 120° arc in one chord has no convex split).
        BoundaryNodeOptions node_options;
        if (coarser.factor() != 1.0)
          node_options.max_turn_deg = 90.0;
        bn = place_boundary_nodes(domain.canonical(), sized, node_options);
        // Narrow gaps: the segments that face another closer than h are placed again
        // with pieces as short as the gap (and so are they in the regrading below).
        std::optional<NarrowGaps>    gaps;
        std::optional<Triangulation> first_cdt;
        std::vector<VertexId>        first_ids;
        if (options.front.gap_factor > 0.0)
          {
            first_cdt.emplace(triangulate_boundary(bn, domain, first_ids));
            gaps.emplace(domain.canonical(), bn, *first_cdt, sized, options.front.gap_factor);
            if (gaps->n_affected() > 0)
              {
                // The budget (FrontOptions::gap_budget; touching-holes5 of the earcut
                // corpus needs 2.4 times): the caller hears how many nodes were refused
                // (at least).
                const std::size_t   before          = bn.points.size();
                BoundaryNodeOptions bounded_options = node_options;
                bounded_options.gaps                = &*gaps;
                bounded_options.max_nodes =
                    options.front.gap_budget > 0.0
                        ? static_cast<std::size_t>(std::min(1e15, std::ceil((options.front.gap_budget + 1.0) *
                                                                            static_cast<double>(before))))
                        : 0;
                BoundaryNodes     placed  = place_boundary_nodes(domain.canonical(), sized, bounded_options);
                const std::size_t added   = placed.points.size() > before ? placed.points.size() - before : 0;
                result.n_gap_segments     = gaps->n_affected();
                bounded_options.max_nodes = 0;
                if (!placed.over_budget)
                  {
                    bn                 = std::move(placed);
                    node_options       = bounded_options;
                    result.n_gap_nodes = added;
                    first_cdt.reset();
                  }
                else
                  result.n_gap_nodes_refused = added;
              }
          }
        // Where the input's own vertices are closer than h, the size follows them
        // (unless front.boundary_grading is off, as in the paper).
        if (options.front.boundary_grading)
          {
            graded.emplace(sized, bn, options.front.boundary_growth);
            // The boundary nodes grade towards such pieces too: placed again by the
            // graded size, so that a long segment next to a short input edge starts
            // with nodes as close as the edge.
            if (graded->n_sources() > 0)
              {
                BoundaryNodes regraded = place_boundary_nodes(domain.canonical(), *graded, node_options);
                bn                     = std::move(regraded);
                first_cdt.reset();
                graded.emplace(sized, bn, options.front.boundary_growth,
                               coarser.factor() != 1.0 ? 1.0 : options.front.boundary_step);
              }
          }
        h_eff_ = graded && graded->n_sources() > 0 ? static_cast<const SizeField *>(&*graded) : &sized;
        result.times.boundary_nodes = clock.lap();
        result.n_boundary_nodes     = bn.points.size();

        clock.start("boundary triangulation");
        if (first_cdt) // the nodes have not changed since
          {
            cdt.emplace(std::move(*first_cdt));
            ids = std::move(first_ids);
          }
        else
          cdt.emplace(triangulate_boundary(bn, domain, ids));
        result.domain_area                  = enclosed_area(*cdt, domain.input().source);
        result.times.boundary_triangulation = clock.lap();
      }
      BoundaryStage(const BoundaryStage &) = delete;

      /// The sizes of the later stages: bounded per region and graded near fine input.
      const SizeField &h_eff() const { return *h_eff_; }

      const ScaledSizeField                  coarser;
      const CanonicalSizeField               size;
      std::optional<Triangulation>           region_cdt;
      std::optional<RegionBoundedSizeField>  bounded;
      BoundaryNodes                          bn;
      std::optional<BoundaryGradedSizeField> graded;
      std::vector<VertexId>                  ids;
      std::optional<Triangulation>           cdt;

    private:
      const SizeField *h_eff_ = nullptr;
    };

    /// The run's estimate (MeshResult::estimate), handed to MeshOptions::on_estimate.
    MeshEstimate announce_estimate(const BoundaryStage &boundary, const MeshOptions &options)
    {
      const MeshEstimate e = estimate_run(*boundary.cdt, boundary.h_eff(), options);
      if (options.on_estimate)
        options.on_estimate(e);
      return e;
    }

    /// The parts of a domain that asks for at least twice MeshOptions::part_triangles
    /// triangles (`expected`), cut in `cdt` (partition.h); none otherwise.
    detail::Decomposition cut_into_parts(Triangulation &cdt, const BoundaryStage &boundary,
                                         const std::vector<VertexId> &ids, const CanonicalDomain &domain,
                                         const MeshOptions &options, double expected)
    {
      if (!(options.part_triangles > 0 && expected >= 2 * options.part_triangles))
        return {};
      return detail::decompose(cdt, boundary.bn, ids, domain.canonical().points.size(),
                               domain.canonical().segments.size(), domain.tag_marker(), boundary.h_eff(),
                               expected, options.part_triangles);
    }
  } // namespace

  Mesher::Mesher(Domain domain, MeshOptions options)
      : options_(std::move(options))
  {
    // Stage 1: validation (and the requested repairs), then the canonical frame.
    const auto t0 = Clock::now();
    if (!(std::isfinite(options_.part_triangles) && options_.part_triangles >= 0.0))
      {
        std::ostringstream m;
        m << "part_triangles is " << options_.part_triangles
          << "; it must be a finite number of triangles per part, >= 0 (0 = never cut into parts)";
        throw OptionError(m.str());
      }
    // The graded field exists only for inputs with vertices closer than h: a bad value
    // is refused here whatever the input.
    BoundaryGradedSizeField::check_parameters(options_.front.boundary_growth, options_.front.boundary_step);
    if (!(options_.front.gap_factor == 0.0 ||
          (options_.front.gap_factor >= 0.25 && options_.front.gap_factor <= 4.0)))
      {
        std::ostringstream m;
        m << "front.gap_factor is " << options_.front.gap_factor
          << "; it must be 0 (no spacing bound in narrow gaps) or lie in [0.25, 4]";
        throw OptionError(m.str());
      }
    if (!(options_.front.gap_budget >= 0.0 && std::isfinite(options_.front.gap_budget)))
      {
        std::ostringstream m;
        m << "front.gap_budget is " << options_.front.gap_budget
          << "; it must be a finite ratio >= 0 (0 = no budget for the nodes of narrow gaps)";
        throw OptionError(m.str());
      }
    validate_domain(domain, options_, repairs_);
    domain_             = CanonicalDomain(std::move(domain));
    validation_seconds_ = seconds_since(t0);
  }

  MeshEstimate Mesher::estimate(const SizeField &requested) const
  {
    // No progress: the run proper reports its stages.
    const std::function<void(const std::string &, double)> no_progress;
    MeshResult                                             scratch;
    StageClock                                             clock(no_progress);
    const BoundaryStage boundary(domain_, options_, requested, clock, scratch);
    return estimate_run(*boundary.cdt, boundary.h_eff(), options_);
  }

  MeshResult Mesher::generate(const SizeField &requested) const
  {
    MeshResult result;
    result.repairs          = repairs_;
    result.times.validation = validation_seconds_;
    StageClock    clock(options_.progress);
    BoundaryStage boundary(domain_, options_, requested, clock, result);
    // The budgets, before the interior nodes: the rest of the run is what costs.
    const SizeField &h_eff = boundary.h_eff();
    result.estimate        = announce_estimate(boundary, options_);
    check_budgets(result.estimate, options_);
    const BoundaryNodes   &bn      = boundary.bn;
    const ScaledSizeField &coarser = boundary.coarser;
    std::vector<VertexId>  ids     = std::move(boundary.ids);
    Triangulation          cdt     = std::move(*boundary.cdt);

    // A large domain in parts (MeshOptions::part_triangles), each meshed on its own.
    const std::size_t     n_input_points = domain_.canonical().points.size();
    const std::size_t     n_segments     = domain_.canonical().segments.size();
    detail::Decomposition parts;
    if (options_.part_triangles > 0 && result.estimate.triangles >= 2 * options_.part_triangles)
      {
        clock.start("cuts");
        parts = cut_into_parts(cdt, boundary, ids, domain_, options_, result.estimate.triangles);
        result.partition.dropped = parts.n_dropped;
        // Cut pieces that split nothing: the boundary triangulation without them.
        if (parts.parts.empty() && parts.n_pieces > 0)
          cdt = triangulate_boundary(bn, domain_, ids);
        result.times.cuts = clock.lap();
      }
    if (!parts.parts.empty())
      result.mesh = mesh_parts(parts, options_, h_eff, n_input_points, n_segments, result, clock);
    else
      {
        // Stage 3 (§3.3): interior nodes by the advancing front, eq. (5).
        clock.start("interior nodes");
        std::vector<Point> interior =
            generate_interior_nodes(cdt, h_eff, options_.front, clock.part("interior nodes"));
        result.times.interior_nodes = clock.lap();

        // Stages 4 to 6: triangulation, smoothing and the improvement rounds.
        const BoundarySource source{[&](std::vector<VertexId> &boundary_ids) {
                                      return triangulate_boundary(bn, domain_, boundary_ids);
                                    },
                                    [&](const Triangulation &c, const std::vector<VertexId> &boundary_ids) {
                                      return extract_mesh(c, domain_, bn, boundary_ids);
                                    }};
        result.mesh = triangulate_and_improve(options_, source, std::move(cdt), ids, std::move(interior),
                                              result, clock, true);
      }
    result.n_interior_nodes = static_cast<std::size_t>(
        std::count_if(result.mesh.vertex_flags.begin(), result.mesh.vertex_flags.end(),
                      [](std::uint8_t f) { return !(f & vertex_boundary); }));

    // Stage 7 (§5, Figure 7): quadrilaterals where the regions ask for them.
    if (options_.quads.any_quads())
      {
        clock.start("quads");
        result.quads       = make_quads(domain_, options_.quads, result.mesh, clock.part("quads"));
        result.times.quads = clock.lap();
      }

    // Stage 8 (§5): quality, eqs. (6)–(8), and size conformity.
    clock.start("quality");
    // The angles take about 0.4 of the stage, the edge lengths and percentiles the rest.
    const unsigned threads = detail::thread_count(options_.threads);
    result.quality         = measure_quality(result.mesh, clock.part("quality", 0.0, 0.4), threads);
    result.conformity = measure_size_conformity(result.mesh, ScaledSizeField(h_eff, 1.0 / coarser.factor()),
                                                clock.part("quality", 0.4, 0.95), threads);
    result.times.quality = clock.lap();
    if (result.partition.parts > 1 && !options_.quads.any_quads())
      {
        result.partition.n_all_triangles   = result.mesh.n_triangles();
        result.partition.all_mean_quality  = result.quality.triangles.mean;
        result.partition.all_min_angle_deg = result.quality.min_angle_deg;
      }
    // Back to the input's coordinates (measured in the canonical frame, the quality
    // and size figures are the same for every translation, scaling and quarter turn).
    domain_.map_to_input(result.mesh);
    const CoordinateFrame &frame = domain_.frame();
    result.domain_area           = frame.length_to_input(frame.length_to_input(result.domain_area));
    result.times.total           = clock.total();
    clock.report("done", 1.0);
    return result;
  }
  MeshShare Mesher::generate_share(const SizeField &requested, MeshComm &comm) const
  {
    const auto t0 = Clock::now();
    MeshResult result;
    StageClock clock(options_.progress);
    // Up to the cuts every process works alone; a failure on one (bad options, memory,
    // a progress callback that stops the run) is told to all at the first collective
    // instead of leaving them waiting in it.
    std::optional<BoundaryStage> boundary;
    std::optional<Triangulation> cdt;
    std::vector<VertexId>        ids;
    detail::Decomposition        parts;
    std::exception_ptr           failed;
    const std::size_t            n_input_points = domain_.canonical().points.size();
    const std::size_t            n_segments     = domain_.canonical().segments.size();
    try
      {
        if (options_.quads.any_quads())
          throw OptionError("generate_share makes triangles only: quadrilaterals are made from the whole "
                            "mesh (stage 7); ask for triangles, or mesh on one process");
        boundary.emplace(domain_, options_, requested, clock, result);
        result.estimate = announce_estimate(*boundary, options_);
        // The element budget is the whole mesh's; the memory budget this process's (below).
        MeshOptions whole_budget      = options_;
        whole_budget.max_memory_bytes = 0;
        check_budgets(result.estimate, whole_budget);
        ids = std::move(boundary->ids);
        cdt.emplace(std::move(*boundary->cdt));
        parts = cut_into_parts(*cdt, *boundary, ids, domain_, options_, result.estimate.triangles);
      }
    catch (...)
      {
        failed = std::current_exception();
      }
    // With a fingerprint of the decomposition: processes that were given another
    // domain, size field or options would join parts that do not fit.
    std::uint64_t fingerprint = 1469598103934665603ull;
    const auto    mix         = [&fingerprint](double x) {
      std::uint64_t u = 0;
      std::memcpy(&u, &x, sizeof u);
      fingerprint = (fingerprint ^ u) * 1099511628211ull;
    };
    mix(double(parts.parts.size()));
    for (const Point &p : parts.cut_nodes)
      mix(p.x), mix(p.y);
    for (const detail::Part &part : parts.parts)
      mix(part.expected_triangles);
    const std::vector<std::vector<std::uint64_t>> plans =
        comm.all_gather({failed ? 1u : 0u, parts.parts.size(), fingerprint});
    if (failed)
      std::rethrow_exception(failed);
    for (unsigned q = 0; q < plans.size(); ++q)
      if (plans[q].size() != 3 || plans[q][0] != 0)
        throw Error("generate_share: process " + std::to_string(q) +
                    " failed before meshing its parts (its own error says why)");
    for (const std::vector<std::uint64_t> &w : plans)
      if (w[1] != parts.parts.size() || w[2] != fingerprint)
        throw Error("generate_share: the processes cut the domain differently (they must mesh the same "
                    "domain with the same options and size field)");
    const SizeField &h_eff = boundary->h_eff();
    MeshShare        share;
    share.expected_triangles = result.estimate.triangles;
    if (parts.parts.empty())
      {
        // Small enough for every process: the whole mesh, numbered as it is.
        MeshResult whole = generate(requested);
        share.whole      = true;
        share.mesh       = std::move(whole.mesh);
        share.global_vertex.resize(share.mesh.n_vertices());
        std::iota(share.global_vertex.begin(), share.global_vertex.end(), std::uint64_t(0));
        share.global_triangle.resize(share.mesh.n_triangles());
        std::iota(share.global_triangle.begin(), share.global_triangle.end(), std::uint64_t(0));
        share.n_global_vertices  = share.mesh.n_vertices();
        share.n_global_triangles = share.n_owned_triangles = share.mesh.n_triangles();
        share.expected_own_triangles                       = share.expected_triangles;
        share.setup_seconds                                = seconds_since(t0);
        return share;
      }
    const std::vector<std::size_t> blocks = detail::part_blocks(parts, comm.size());
    const std::size_t              first = blocks[comm.rank()], last = blocks[comm.rank() + 1];
    double                         own_expected = 0;
    for (std::size_t k = first; k < last; ++k)
      own_expected += parts.parts[k].expected_triangles;
    MeshEstimate mine         = result.estimate;
    mine.peak_bytes           = estimate_peak_bytes(own_expected, options_);
    MeshOptions share_budget  = options_;
    share_budget.max_elements = 0;
    const double setup        = seconds_since(t0);

    // The parts; a failure on one process is reported on all (none waits for it).
    std::vector<Mesh> meshes;
    try
      {
        check_budgets(mine, share_budget);
        meshes = mesh_part_range(parts, first, last, options_, h_eff, n_input_points, result, clock);
      }
    catch (...)
      {
        failed = std::current_exception();
      }
    const std::vector<std::vector<std::uint64_t>> status = comm.all_gather({failed ? 1u : 0u});
    if (failed)
      std::rethrow_exception(failed);
    for (unsigned q = 0; q < status.size(); ++q)
      if (status[q].empty() || status[q][0] != 0)
        throw Error("generate_share: process " + std::to_string(q) + " failed meshing its parts (" +
                    std::to_string(blocks[q]) + " to " + std::to_string(blocks[q + 1] - 1) +
                    "); its own error says why");
    const double t_parts = seconds_since(t0) - setup;

    std::vector<Index> snap_segment;
    share = detail::join_share(meshes, parts, blocks, n_segments, n_input_points, options_.smoothing,
                               result.partition.threads, comm, snap_segment);
    domain_.map_share_to_input(share.mesh, snap_segment);
    share.expected_triangles     = result.estimate.triangles;
    share.expected_own_triangles = own_expected;
    share.setup_seconds          = setup;
    share.parts_seconds          = t_parts;
    share.join_seconds           = seconds_since(t0) - setup - t_parts;
    clock.report("done", 1.0);
    return share;
  }

  double estimate_elements(double triangles, const MeshOptions &options)
  {
    // Measured on the unit square: an all-quad mesh splits every element of the coarser
    // triangulation (MeshOptions::quads, triangle_size_factor), about 2 quads per
    // triangle; a mixed one merges nearly all pairs.
    if (options.quads.triangle_size_factor() != 1.0)
      return quads_per_triangle_all_quad * triangles;
    if (options.quads.any_quads())
      return elements_per_triangle_mixed * triangles;
    return triangles;
  }

  double estimate_peak_bytes(double triangles, const MeshOptions &options)
  {
    // Above the measured peaks by 10 to 20 % from 10^6 triangles on (the margin, and
    // the fixed part, which not every peak includes), more below.
    const bool   order2       = options.estimate_order >= 2;
    const bool   all          = options.quads.triangle_size_factor() != 1.0;
    const bool   mixed        = !all && options.quads.any_quads();
    const double per_triangle = all     ? (order2 ? bytes_all_quad_order2 : bytes_all_quad)
                                : mixed ? (order2 ? bytes_mixed_order2 : bytes_mixed)
                                        : (order2 ? bytes_triangle_order2 : bytes_triangle);
    const double n            = std::max(triangles, 0.0);
    const double mesh = memory_margin * (base_bytes + grid_bytes_per_triangle * std::min(n, grid_triangles) +
                                         per_triangle * n);
    if (!options.estimate_analysis)
      return mesh;
    const double per_element = order2 ? analysis_bytes_per_element_order2 : analysis_bytes_per_element;
    return std::max(mesh, memory_margin * (base_bytes + per_element * estimate_elements(n, options)));
  }

  namespace
  {
    /// The value of `key` (in kB) in /proc/meminfo, in bytes; 0 if absent.
    std::size_t meminfo_bytes(const char *key)
    {
      std::ifstream in("/proc/meminfo");
      std::string   name;
      std::size_t   kb = 0;
      std::string   unit;
      while (in >> name >> kb)
        {
          std::getline(in, unit);
          if (name == key)
            return kb * 1024;
        }
      return 0;
    }

    /// The first number in `path`, or nothing ("max", absent, unreadable).
    std::optional<double> read_number(const char *path)
    {
      std::ifstream in(path);
      double        x = 0;
      if (in >> x)
        return x;
      return std::nullopt;
    }

    /// What the control group's memory limit leaves, or nothing without a limit.
    std::optional<double> cgroup_room()
    {
      for (const auto &[limit, usage] :
           {std::pair{"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"},
            std::pair{"/sys/fs/cgroup/memory/memory.limit_in_bytes",
                      "/sys/fs/cgroup/memory/memory.usage_in_bytes"}})
        {
          const std::optional<double> l = read_number(limit), u = read_number(usage);
          // cgroup v1 says "no limit" with a huge number (2^63 rounded to pages).
          if (l && u && *l < 1e18)
            return std::max(*l - *u, 0.0);
        }
      return std::nullopt;
    }
  } // namespace

  std::size_t available_memory_bytes()
  {
    double room = static_cast<double>(meminfo_bytes("MemAvailable:"));
    if (room <= 0.0)
      return 0;
    if (const std::optional<double> cg = cgroup_room())
      room = std::min(room, *cg);
    return static_cast<std::size_t>(room);
  }
} // namespace afd
