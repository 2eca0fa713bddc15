// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file adaptive_loop.h
/// The adaptive remeshing loop: solve → estimate → sizes → remesh → transfer, until a
/// tolerance on the estimate or a budget of cells is reached (the paper's §7: the
/// density points come from an error criterion of an adaptive finite element program).
///
/// Specificities of this implementation: the loop knows no solver. The caller's solve
/// callback gets the new afd::Mesh (turn it into a deal.II triangulation with
/// to_dealii(), dealii_mesh.h, and rebuild boundary conditions and loads from the
/// boundary ids, which come from the geometry's markers and are therefore exact on
/// every mesh) and the previous solution interpolated at its vertices; it returns the
/// nodal solution and, optionally, its own per-cell error (deal.II's Kelly estimator,
/// say). Without one the loop uses the Zienkiewicz–Zhu recovery estimator.
/// The mesher is built once per domain (validation and set-up once), every cycle is
/// one Mesher::generate with a DensitySizeField of the new sizes at the old cells'
/// centroids.
#pragma once

#include <afd/error_estimators/cell_mesh.h>
#include <afd/error_estimators/size_from_error.h>
#include <afd/mesher.h>

#include <functional>
#include <vector>

namespace afd
{
  struct AdaptiveLoopOptions
  {
    /// Uniform target edge length of the first mesh (> 0).
    double initial_h = 0.0;
    /// At most this many solves.
    unsigned max_cycles = 10;
    /// Stop when the estimate is at or below it (0 = no tolerance: budget mode).
    double tolerance = 0.0;
    /// The next mesh is sized for tolerance_safety · tolerance: the a-priori model of
    /// size_from_error is optimistic by a few per cent on graded meshes, and aiming
    /// exactly at the tolerance then misses it forever by that much.
    double tolerance_safety = 0.85;
    /// Budget of cells (0 = none): no mesh is sized for more, and the loop stops once a
    /// mesh has more than max_cells / 1.2 (a further step would remesh at about the
    /// same size).
    std::size_t max_cells = 0;
    /// Each new mesh has at most `growth` times as many cells as the current one
    /// (and, in budget mode, about that many): keeps each step within the range where
    /// the a-priori error model of size_from_error holds.
    double growth = 2.0;
    /// Rule, order, clamps and step bounds (tolerance / target_n_cells are set by the
    /// loop each cycle).
    SizeFromErrorOptions sizing;
    /// Interpolation of the sizes between density points (eqs. (1)–(2)); the bounds of
    /// the gradation grid are set to the domain's bounding box.
    DensityFieldOptions density;
    /// Applied to every new mesh before it is handed to the solver (e.g.
    /// split_into_quads for an all-quad mesh).
    std::function<Mesh(Mesh)> post_process;
  };

  /// What the solve callback gets.
  struct CycleInput
  {
    unsigned    cycle = 0;
    const Mesh *mesh  = nullptr;
    /// The previous cycle's solution at this mesh's vertices (empty in cycle 0), as
    /// n_components values per vertex.
    const std::vector<double> *transferred = nullptr;
  };

  /// What the solve callback returns.
  struct CycleSolution
  {
    /// n_components values per vertex of the mesh, interleaved.
    std::vector<double> nodal;
    unsigned            n_components = 1;
    /// Per-cell error (triangles, then quads), or empty for the Zienkiewicz–Zhu
    /// estimate of the loop.
    std::vector<double> cell_error;
  };

  struct CycleReport
  {
    unsigned    cycle      = 0;
    std::size_t n_cells    = 0;
    std::size_t n_vertices = 0;
    /// @f$\eta = (\sum_K \eta_K^2)^{1/2}@f$ on this cycle's mesh.
    double estimate = 0.0;
    /// Predicted cell count of the next mesh (0 in the last cycle).
    double predicted_n_cells = 0.0;
    double mesh_seconds = 0.0, solve_seconds = 0.0, estimate_seconds = 0.0, transfer_seconds = 0.0;
  };

  /// The cells of a mixed mesh as a CellMesh: triangles first, then quads (the
  /// numbering of FieldEvaluator and to_dealii()).
  CellMesh make_mixed_cell_mesh(const Mesh &mesh);

  /// Every triangle split into three quadrilaterals through its edge midpoints and
  /// centroid (an all-quad mesh with the same boundary and regions; boundary edges
  /// split in two, markers kept). The quads are strictly convex, counter-clockwise.
  Mesh split_into_quads(const Mesh &mesh);

  class AdaptiveLoop
  {
  public:
    using Solver = std::function<CycleSolution(const CycleInput &)>;
    /// Called after each cycle's estimate with the mesh and the solution.
    using Monitor = std::function<void(const CycleReport &, const Mesh &, const CycleSolution &)>;

    /// @throws InputError from the domain's validation; OptionError if initial_h ≤ 0
    ///         or growth ≤ 1.
    AdaptiveLoop(Domain domain, AdaptiveLoopOptions options, MeshOptions mesh_options = {});

    /// Runs the loop from a uniform mesh of size initial_h.
    /// @throws InputError if `solve` returns cell errors that are not one per cell.
    std::vector<CycleReport> run(const Solver &solve, const Monitor &monitor = {});

    /// One remesh of the domain for the given density points (with post_process).
    Mesh remesh(const std::vector<DensityPoint> &density_points) const;

    const Mesher &mesher() const { return mesher_; }
    /// The last mesh of run().
    const Mesh &mesh() const { return mesh_; }

  private:
    Mesher              mesher_;
    AdaptiveLoopOptions options_;
    Mesh                mesh_;
  };
} // namespace afd
