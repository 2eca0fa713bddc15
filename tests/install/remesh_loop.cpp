// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Uses the installed afdmesh (component bridge, no deal.II header): adaptive remeshing
// in a loop of one's own: solve -> estimate -> sizes -> remesh -> transfer.
// The "solver" interpolates a function with a steep front; a real one would solve
// on `mesh` and hand back one value per vertex (starting from `u` transferred).
// Exits 1 if a mesh fails the checker, the estimate does not fall from one cycle to
// the next, or the transfer does not reproduce a linear field.
#include <afd/check/mesh_check.h>
#include <afd/error_estimators/cell_mesh.h>
#include <afd/error_estimators/recovery_estimator.h>
#include <afd/error_estimators/size_from_error.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/field_transfer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace
{
  /// One value per vertex of `mesh`: u = tanh(20 (x + y − 1)), a front along the diagonal.
  std::vector<double> solve(const afd::Mesh &mesh)
  {
    std::vector<double> u(mesh.n_vertices());
    for (std::size_t v = 0; v < u.size(); ++v)
      u[v] = std::tanh(20.0 * (mesh.points[v].x + mesh.points[v].y - 1.0));
    return u;
  }

  /// The unit square, one region, markers 1..4.
  afd::Domain unit_square()
  {
    afd::DomainBuilder builder("unit square");
    builder.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, afd::LoopKind::region, 1, {1, 2, 3, 4});
    return builder.build();
  }

  /// Largest difference between the transfer of the linear field 1 + 2x − 3y and the
  /// field itself at the new vertices (linear fields transfer exactly).
  double linear_transfer_error(const afd::Mesh &from, const afd::Mesh &to)
  {
    const auto          linear = [](afd::Point p) { return 1.0 + 2.0 * p.x - 3.0 * p.y; };
    std::vector<double> nodal(from.n_vertices());
    for (std::size_t v = 0; v < nodal.size(); ++v)
      nodal[v] = linear(from.points[v]);
    const std::vector<double> moved = afd::transfer_nodal_field(from, nodal, to);
    double                    worst = 0.0;
    for (std::size_t v = 0; v < moved.size(); ++v)
      worst = std::max(worst, std::abs(moved[v] - linear(to.points[v])));
    return worst;
  }
} // namespace

int main()
{
  // [loop]
  const afd::Mesher   mesher(unit_square());
  afd::Mesh           mesh = mesher.generate(afd::UniformSizeField(0.1)).mesh;
  std::vector<double> u;           // the solution on `mesh`
  std::vector<double> first_guess; // the previous solution transferred to `mesh`
  double              previous_estimate = 0.0;
  for (unsigned cycle = 0; cycle < 4; ++cycle)
    {
      u = solve(mesh); // a real solver would start from first_guess

      // Estimate: Zienkiewicz–Zhu recovery on the plain cell arrays, one η_K per triangle.
      const afd::CellMesh      cells = afd::make_cell_mesh(mesh);
      const afd::ErrorEstimate error = afd::zienkiewicz_zhu_estimate(cells, u);
      std::printf("cycle %u: %zu triangles, estimate %.4g\n", cycle, mesh.n_triangles(), error.global_error);
      if (!afd::check_mesh(mesh, mesher.domain()).empty() ||
          (cycle > 0 && error.global_error >= previous_estimate))
        return 1;
      previous_estimate = error.global_error;

      // Sizes: equidistribute the error over twice as many cells (or set
      // sizing.tolerance instead of a budget); density points for the mesher.
      afd::SizeFromErrorOptions sizing;
      sizing.target_n_cells                = 2.0 * double(cells.n_cells());
      sizing.h_min                         = 0.005;
      const afd::SizeFromErrorResult sizes = afd::size_from_error(cells, error.cell_error, sizing);

      // Remesh: the same Mesher (validated once) with the new size field.
      afd::DensityFieldOptions density; // bounds: the grid of a gradation limit, if one is set
      density.bounds = mesher.domain().bounding_box();
      const afd::DensitySizeField field(sizes.density_points, density);
      afd::Mesh                   next = mesher.generate(field).mesh;

      // Transfer: the nodal field of the old mesh at the new vertices.
      first_guess = afd::transfer_nodal_field(mesh, u, next);
      if (linear_transfer_error(mesh, next) > 1e-10)
        return 1;
      mesh = std::move(next);
    }
  // [loop]
  return 0;
}
