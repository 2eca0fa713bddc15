// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file adaptive_loop.cpp
/// The adaptive remeshing driver (see adaptive_loop.h).
///
/// Specificities of this implementation: the size rule sees every cell's size as the
/// edge of the equilateral triangle of the same area, @f$h_K = (A_K/c)^{1/2}@f$, the
/// measure in which size_from_error predicts cell counts. The mesher's h is that size
/// times @f$\sqrt{k}@f$, k the number of cells the last remesh made per cell the model
/// predicted for its size field: 1 for ideal equilateral triangles, about 3 when
/// post_process splits triangles into quads, about 0.43 for the mesher's own quads of
/// edge h. Budgets and growth thus count the cells the solver sees, whatever the
/// element kind.

#include <afd/core/errors.h>
#include <afd/core/timer.h>
#include <afd/core/topology.h>
#include <afd/error_estimators/recovery_estimator.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/field_transfer.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace afd
{
  CellMesh make_mixed_cell_mesh(const Mesh &mesh)
  {
    CellMesh cm;
    cm.points = mesh.points;
    cm.cell_offsets.reserve(mesh.n_triangles() + mesh.n_quads() + 1);
    cm.cell_vertices = mesh.triangles;
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      cm.cell_offsets.push_back(Index(3 * (t + 1)));
    cm.cell_vertices.insert(cm.cell_vertices.end(), mesh.quads.begin(), mesh.quads.end());
    for (std::size_t q = 0; q < mesh.n_quads(); ++q)
      cm.cell_offsets.push_back(Index(mesh.triangles.size() + 4 * (q + 1)));
    return cm;
  }

  Mesh split_into_quads(const Mesh &mesh)
  {
    Mesh out;
    out.points       = mesh.points;
    out.vertex_flags = mesh.vertex_flags;
    out.vertex_flags.resize(mesh.points.size(), 0);
    out.input_vertex     = mesh.input_vertex;
    const std::size_t nt = mesh.n_triangles();
    out.points.reserve(mesh.points.size() + 3 * nt);
    // One midpoint per undirected edge, keyed by (min, max) vertex.
    std::unordered_map<std::uint64_t, VertexId> midpoint;
    midpoint.reserve(3 * nt);
    auto mid = [&](VertexId a, VertexId b) {
      const auto [it, fresh] = midpoint.try_emplace(edge_key(a, b), VertexId(out.points.size()));
      if (fresh)
        {
          out.points.push_back(0.5 * (mesh.points[a] + mesh.points[b]));
          out.vertex_flags.push_back(0);
        }
      return it->second;
    };
    for (const BoundaryEdge &e : mesh.boundary_edges)
      {
        const VertexId m = mid(e.a, e.b);
        out.vertex_flags[m] |= vertex_boundary;
        out.boundary_edges.push_back({e.a, m, e.segment, e.marker});
        out.boundary_edges.push_back({m, e.b, e.segment, e.marker});
      }
    out.quads.reserve(12 * nt);
    out.quad_region.reserve(3 * nt);
    for (std::size_t t = 0; t < nt; ++t)
      {
        const VertexId v[3] = {mesh.triangles[3 * t], mesh.triangles[3 * t + 1], mesh.triangles[3 * t + 2]};
        const VertexId m[3] = {mid(v[0], v[1]), mid(v[1], v[2]), mid(v[2], v[0])};
        const VertexId c    = VertexId(out.points.size());
        out.points.push_back((1.0 / 3.0) * (mesh.points[v[0]] + mesh.points[v[1]] + mesh.points[v[2]]));
        out.vertex_flags.push_back(0);
        // Quad k: vertex k, midpoint of its outgoing edge, centroid, midpoint of its
        // incoming edge — counter-clockwise when the triangle is.
        for (int k = 0; k < 3; ++k)
          {
            out.quads.insert(out.quads.end(), {v[k], m[k], c, m[(k + 2) % 3]});
            out.quad_region.push_back(mesh.triangle_region.empty() ? 0 : mesh.triangle_region[t]);
          }
      }
    return out;
  }

  AdaptiveLoop::AdaptiveLoop(Domain domain, AdaptiveLoopOptions options, MeshOptions mesh_options)
      : mesher_(std::move(domain), std::move(mesh_options))
      , options_(std::move(options))
  {
    if (!(options_.initial_h > 0.0) || !std::isfinite(options_.initial_h))
      throw OptionError("adaptive loop: initial_h must be positive, got " +
                        std::to_string(options_.initial_h));
    if (!(options_.growth > 1.0))
      throw OptionError("adaptive loop: growth must exceed 1, got " + std::to_string(options_.growth));
    options_.density.bounds = mesher_.domain().bounding_box();
  }

  Mesh AdaptiveLoop::remesh(const std::vector<DensityPoint> &density_points) const
  {
    const DensitySizeField field(density_points, options_.density);
    Mesh                   mesh = mesher_.generate(field).mesh;
    return options_.post_process ? options_.post_process(std::move(mesh)) : mesh;
  }

  std::vector<CycleReport> AdaptiveLoop::run(const Solver &solve, const Monitor &monitor)
  {
    std::vector<CycleReport> reports;
    auto                     t0          = Clock::now();
    Mesh                     generated   = mesher_.generate(UniformSizeField(options_.initial_h)).mesh;
    auto                     finish_mesh = [&](Mesh m) {
      mesh_ = options_.post_process ? options_.post_process(std::move(m)) : std::move(m);
    };
    finish_mesh(std::move(generated));
    // Cells made per model cell (see the file comment), first from the uniform mesh.
    double cells_per_model_cell = 0.0;
    {
      const std::vector<double> area  = cell_areas(make_mixed_cell_mesh(mesh_));
      double                    total = 0.0;
      for (const double a : area)
        total += a;
      const double model   = total / (equilateral_area_per_edge2 * options_.initial_h * options_.initial_h);
      cells_per_model_cell = double(area.size()) / model;
    }
    double              mesh_seconds     = seconds_since(t0);
    double              transfer_seconds = 0.0;
    std::vector<double> transferred;

    for (unsigned cycle = 0; cycle < options_.max_cycles; ++cycle)
      {
        CycleReport report;
        report.cycle            = cycle;
        report.mesh_seconds     = mesh_seconds;
        report.transfer_seconds = transfer_seconds;
        report.n_vertices       = mesh_.n_vertices();
        report.n_cells          = mesh_.n_triangles() + mesh_.n_quads();

        t0                      = Clock::now();
        const CycleSolution sol = solve(CycleInput{cycle, &mesh_, &transferred});
        report.solve_seconds    = seconds_since(t0);

        t0                        = Clock::now();
        const CellMesh      cm    = make_mixed_cell_mesh(mesh_);
        std::vector<double> error = sol.cell_error;
        if (error.empty())
          error = zienkiewicz_zhu_estimate(cm, sol.nodal, sol.n_components).cell_error;
        if (error.size() != cm.n_cells())
          throw ContractError("adaptive loop: the solver returned " + std::to_string(error.size()) +
                              " cell errors for " + std::to_string(cm.n_cells()) + " cells");
        double sum = 0.0;
        for (const double e : error)
          sum += e * e;
        report.estimate = std::sqrt(sum);

        const bool converged = options_.tolerance > 0.0 && report.estimate <= options_.tolerance;
        const bool last      = cycle + 1 == options_.max_cycles;
        // Within 20% of the budget a further step would only remesh at the same size.
        const bool over_budget =
            options_.max_cells > 0 && 1.2 * double(report.n_cells) >= double(options_.max_cells);
        if (converged || last || over_budget)
          {
            report.estimate_seconds = seconds_since(t0);
            reports.push_back(report);
            if (monitor)
              monitor(report, mesh_, sol);
            break;
          }

        // Sizes: area-equivalent edge lengths (see the file comment).
        const std::vector<double> area = cell_areas(cm);
        std::vector<double>       size(area.size());
        for (std::size_t c = 0; c < area.size(); ++c)
          size[c] = std::sqrt(area[c] / equilateral_area_per_edge2);
        double target = options_.growth * double(report.n_cells);
        if (options_.max_cells > 0)
          target = std::min(target, double(options_.max_cells));
        SizeFromErrorOptions sizing = options_.sizing;
        SizeFromErrorResult  sizes;
        if (options_.tolerance > 0.0)
          {
            sizing.tolerance      = options_.tolerance_safety * options_.tolerance;
            sizing.target_n_cells = 0.0;
            sizes                 = size_from_error(error, size, area, cell_centroids(cm), sizing);
          }
        if (options_.tolerance <= 0.0 || sizes.predicted_n_cells > target)
          {
            sizing.tolerance      = 0.0;
            sizing.target_n_cells = target;
            sizes                 = size_from_error(error, size, area, cell_centroids(cm), sizing);
          }
        report.predicted_n_cells = sizes.predicted_n_cells;
        const double scale       = std::sqrt(cells_per_model_cell);
        for (DensityPoint &p : sizes.density_points)
          p.h *= scale;
        report.estimate_seconds = seconds_since(t0);
        reports.push_back(report);
        if (monitor)
          monitor(report, mesh_, sol);

        t0 = Clock::now();
        const DensitySizeField field(sizes.density_points, options_.density);
        Mesh                   next = mesher_.generate(field).mesh;
        const Mesh             old  = std::move(mesh_);
        finish_mesh(std::move(next));
        mesh_seconds = seconds_since(t0);
        // The mesher's size field predicted predicted_n_cells / k model cells.
        cells_per_model_cell *= double(mesh_.n_triangles() + mesh_.n_quads()) / sizes.predicted_n_cells;

        t0               = Clock::now();
        transferred      = FieldEvaluator(old).values(sol.nodal, mesh_.points, sol.n_components);
        transfer_seconds = seconds_since(t0);
      }
    return reports;
  }
} // namespace afd
