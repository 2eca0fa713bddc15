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
/// mesh is mapped back to the input at the end.

#include <afd/core/errors.h>
#include <afd/core/timer.h>
#include <afd/mesher.h>
#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/improvement.h>
#include <afd/pipeline/interior_front.h>
#include <afd/pipeline/regions.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/boundary_size.h>
#include <afd/sizing/derived_size.h>
#include <afd/sizing/region_size.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

namespace afd
{
  namespace
  {
    /// The times of the stages and the progress callback: start() announces a stage,
    /// lap() returns the seconds since the previous lap.
    class StageClock
    {
    public:
      explicit StageClock(const std::function<void(const std::string &, double)> &progress)
          : progress_(progress)
      {
      }
      void start(const char *stage) const { report(stage, 0.0); }
      void report(const char *stage, double fraction) const
      {
        if (progress_)
          progress_(stage, fraction);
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

    /// @throws BudgetError when the size field asks for more than `max_elements`
    /// triangles (0 = no limit).
    void check_element_budget(const Triangulation &cdt, const SizeField &size, std::size_t max_elements)
    {
      if (max_elements == 0)
        return;
      const double estimate = expected_triangles(cdt, size);
      if (estimate > static_cast<double>(max_elements))
        throw BudgetError("the size field asks for about " +
                          std::to_string(static_cast<long long>(estimate)) +
                          " triangles, more than the element budget of " + std::to_string(max_elements) +
                          " (--max-elements); use a larger h or raise the budget");
    }

    /// Removes vertices that no element uses (input points of a bare PSLG outside the
    /// meshed part, the nodes of segments inside holes) and renumbers the rest in
    /// order, with everything numbered by vertex.
    void drop_unused_vertices(Mesh &mesh)
    {
      std::vector<VertexId> map(mesh.n_vertices(), invalid_index);
      for (VertexId v : mesh.triangles)
        map[v] = 0;
      VertexId next = 0;
      for (VertexId &m : map)
        if (m == 0)
          m = next++;
      if (next == mesh.n_vertices())
        return;
      for (VertexId v = 0; v < mesh.n_vertices(); ++v)
        if (map[v] != invalid_index)
          {
            mesh.points[map[v]]       = mesh.points[v];
            mesh.vertex_flags[map[v]] = mesh.vertex_flags[v];
            if (!mesh.vertex_curve.empty())
              mesh.vertex_curve[map[v]] = mesh.vertex_curve[v];
          }
      mesh.points.resize(next);
      mesh.vertex_flags.resize(next);
      if (!mesh.vertex_curve.empty())
        mesh.vertex_curve.resize(next);
      for (VertexId &v : mesh.triangles)
        v = map[v];
      for (BoundaryEdge &e : mesh.boundary_edges)
        e.a = map[e.a], e.b = map[e.b];
      for (VertexId &v : mesh.input_vertex)
        if (v != invalid_index)
          v = map[v];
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
    /// `cdt` is the boundary triangulation; returns the best round's mesh.
    Mesh triangulate_and_improve(const CanonicalDomain &canonical, const MeshOptions &options,
                                 const BoundaryNodes &bn, Triangulation cdt, std::vector<VertexId> &ids,
                                 std::vector<Point> interior, MeshResult &result, StageClock &clock)
    {
      Mesh        best;
      std::size_t best_bad = std::numeric_limits<std::size_t>::max();
      for (unsigned round = 0;; ++round)
        {
          clock.start("triangulation");
          if (round > 0)
            cdt = triangulate_boundary(bn, canonical, ids);
          cdt.insert_points(interior);
          Mesh mesh = extract_mesh(cdt, canonical, bn, ids);
          result.times.triangulation += clock.lap();

          clock.start("smoothing");
          // The valence clean-up only for triangle meshes (smoothing.h).
          const SmoothingReport s = smooth(mesh, options.smoothing, !options.quads.any_quads());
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
          std::vector<Point> improved;
          const std::size_t  n_changed = remove_bad_nodes(best, options.min_angle_deg, improved);
          result.times.improvement += clock.lap();
          if (n_changed == 0)
            break;
          result.n_improved_nodes += n_changed;
          interior = std::move(improved);
        }
      return best;
    }

    /// Stage 7 (§5, Figure 7): quadrilaterals where the regions ask for them.
    QuadReport make_quads(const CanonicalDomain &canonical, const QuadOptions &options, Mesh &mesh)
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
      return convert_to_quads(mesh, quads);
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
  } // namespace

  Mesher::Mesher(Domain domain, MeshOptions options)
      : options_(std::move(options))
  {
    // Stage 1: validation (and the requested repairs), then the canonical frame.
    const auto t0 = Clock::now();
    validate_domain(domain, options_, repairs_);
    domain_             = CanonicalDomain(std::move(domain));
    validation_seconds_ = seconds_since(t0);
  }

  MeshResult Mesher::generate(const SizeField &requested) const
  {
    // All-quad meshes: splitting halves every edge, so the triangles are made coarser.
    const ScaledSizeField coarser(requested, options_.quads.triangle_size_factor());
    const SizeField      &size_input =
        coarser.factor() != 1.0 ? static_cast<const SizeField &>(coarser) : requested;
    // Every stage runs in the canonical frame (CanonicalDomain).
    const CanonicalSizeField size(size_input, domain_.frame(), domain_.input().source);
    MeshResult               result;
    result.repairs          = repairs_;
    result.times.validation = validation_seconds_;
    StageClock clock(options_.progress);

    // Sizes bounded per region: the regions are read off a first boundary
    // triangulation at the requested sizes, then everything runs on the bounded field.
    std::optional<Triangulation>          region_cdt;
    std::optional<RegionBoundedSizeField> bounded;
    if (!options_.region_h_max.empty())
      {
        clock.start("boundary nodes");
        const std::map<int, double> bounds =
            canonical_region_bounds(options_, domain_.frame(), coarser.factor());
        std::vector<VertexId> first_ids;
        region_cdt.emplace(
            triangulate_boundary(place_boundary_nodes(domain_.canonical(), size), domain_, first_ids));
        check_bounded_regions_exist(*region_cdt, bounds, options_, domain_.input().source);
        bounded.emplace(size, *region_cdt, bounds, options_.front.boundary_growth);
      }
    const SizeField &sized = bounded ? static_cast<const SizeField &>(*bounded) : size;

    // Stage 2 (§3.2): boundary nodes, eqs. (3)–(4).
    clock.start("boundary nodes");
    const BoundaryNodes bn = place_boundary_nodes(domain_.canonical(), sized);
    // Where the input's own vertices are closer than h, the size follows them.
    const BoundaryGradedSizeField graded(sized, bn, options_.front.boundary_growth);
    const SizeField &h_eff      = graded.n_sources() > 0 ? static_cast<const SizeField &>(graded) : sized;
    result.times.boundary_nodes = clock.lap();
    result.n_boundary_nodes     = bn.points.size();

    // Stage 2, continued: the constrained triangulation of the boundary nodes gives the
    // regions, the inside test and the initial front.
    clock.start("boundary triangulation");
    std::vector<VertexId> ids;
    Triangulation         cdt           = triangulate_boundary(bn, domain_, ids);
    result.domain_area                  = enclosed_area(cdt, domain_.input().source);
    result.times.boundary_triangulation = clock.lap();
    check_element_budget(cdt, h_eff, options_.max_elements);

    // Stage 3 (§3.3): interior nodes by the advancing front, eq. (5).
    clock.start("interior nodes");
    std::vector<Point> interior = generate_interior_nodes(cdt, h_eff, options_.front);
    result.times.interior_nodes = clock.lap();

    // Stages 4 to 6: triangulation, smoothing and the improvement rounds.
    result.mesh = triangulate_and_improve(domain_, options_, bn, std::move(cdt), ids, std::move(interior),
                                          result, clock);
    result.n_interior_nodes = static_cast<std::size_t>(
        std::count_if(result.mesh.vertex_flags.begin(), result.mesh.vertex_flags.end(),
                      [](std::uint8_t f) { return !(f & vertex_boundary); }));

    // Stage 7 (§5, Figure 7): quadrilaterals where the regions ask for them.
    if (options_.quads.any_quads())
      {
        clock.start("quads");
        result.quads       = make_quads(domain_, options_.quads, result.mesh);
        result.times.quads = clock.lap();
      }

    // Stage 8 (§5): quality, eqs. (6)–(8), and size conformity.
    clock.start("quality");
    result.quality    = measure_quality(result.mesh);
    result.conformity = measure_size_conformity(result.mesh, ScaledSizeField(h_eff, 1.0 / coarser.factor()));
    result.times.quality = clock.lap();
    // Back to the input's coordinates (measured in the canonical frame, the quality
    // and size figures are the same for every translation, scaling and quarter turn).
    domain_.map_to_input(result.mesh);
    const CoordinateFrame &frame = domain_.frame();
    result.domain_area           = frame.length_to_input(frame.length_to_input(result.domain_area));
    result.times.total           = clock.total();
    clock.report("done", 1.0);
    return result;
  }
} // namespace afd
