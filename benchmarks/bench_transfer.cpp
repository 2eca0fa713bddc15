// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Benchmark of RemeshTransfer's solution transfer against deal.II's own way of
// evaluating a field at the points of another mesh. A P2 field (FE_SimplexP(2) on
// triangles) and a Q2 field (FE_Q(2) on an all-quad mesh) on the unit square are
// carried from an old mesh (make_initial_mesh) to a new, unrelated one (remesh from a
// cell error that asks for smaller cells near one point):
// - ours: RemeshTransfer::interpolate (afdmesh's point locator on the old mesh);
// - deal.II: the new DoFHandler's support points (DoFTools::map_dofs_to_support_points
//   with the new mapping), VectorTools::point_values with a
//   Utilities::MPI::RemotePointEvaluation on the old mesh, the values written into the
//   new vector.
// Both evaluate the old field at the same points. The field is a quadratic, so the
// table prints the largest difference between the two and each one's largest error
// against the exact values. Medians of R runs each, ours and
// deal.II's alternating. The remesh step is also split: its call, and separately the
// conversion of the new mesh (to_dealii) and the point locator on the old mesh
// (FieldEvaluator) that the call also makes; meshing is what remains. deal.II's time
// includes building its own point search (RemotePointEvaluation::reinit), ours does not
// (remesh builds the locator), so the table gives the ratio with the locator added too.
//
// Usage: bench_transfer [--repeat R] [--element P2|Q2|both] [N1 N2 ...]   (N = target numbers of DoFs)

#include "rules.h"

#include <afd/core/timer.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/field_transfer.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi_remote_point_evaluation.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/vector_tools.h>
#include <deal.II/numerics/vector_tools_evaluate.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace
{
  using namespace dealii;

  double median(std::vector<double> v)
  {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

  /// The field carried over: a quadratic, which both elements contain (FE_Q(2) on
  /// bilinear quads too), so that the old field is known exactly at every new point and
  /// each result can be compared with it, not only with the other.
  class Field : public Function<2>
  {
  public:
    double value(const Point<2> &p, const unsigned = 0) const override
    {
      return 1.0 + p[0] - 2.0 * p[1] + 3.0 * p[0] * p[0] - p[0] * p[1] + 2.0 * p[1] * p[1];
    }
  };

  /// The unit square, one region.
  afd::Domain unit_square()
  {
    afd::DomainBuilder b("unit square");
    b.add_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, afd::LoopKind::region, 0);
    return b.build();
  }

  /// One element on its cells: FE_SimplexP(2) on triangles or FE_Q(2) on quads, with
  /// the straight-sided mapping RemeshTransfer assumes.
  struct Element
  {
    std::string                       name;
    afd::ElementKind                  kind;
    std::unique_ptr<FiniteElement<2>> fe;
    std::unique_ptr<Mapping<2>>       mapping;
    static Element                    make(bool simplex)
    {
      Element e;
      e.name = simplex ? "P2" : "Q2";
      e.kind = simplex ? afd::ElementKind::triangles : afd::ElementKind::quads;
      if (simplex)
        {
          e.fe      = std::make_unique<FE_SimplexP<2>>(2);
          e.mapping = std::make_unique<MappingFE<2>>(FE_SimplexP<2>(1));
        }
      else
        {
          e.fe      = std::make_unique<FE_Q<2>>(2);
          e.mapping = std::make_unique<MappingQ<2>>(1);
        }
      return e;
    }
  };

  /// The cell error of the remesh: the cell's area, ten times larger near (0.3, 0.6),
  /// so that the new mesh is graded and unrelated to the old one.
  Vector<double> cell_error(const Triangulation<2> &tria)
  {
    Vector<double> error(tria.n_active_cells());
    for (const auto &cell : tria.active_cell_iterators())
      {
        const Point<2> c                 = cell->center();
        const double   r2                = (c[0] - 0.3) * (c[0] - 0.3) + (c[1] - 0.6) * (c[1] - 0.6);
        error[cell->active_cell_index()] = cell->measure() * (1.0 + 9.0 * std::exp(-20.0 * r2));
      }
    return error;
  }

  /// deal.II's transfer: the old field at the new support points, written into `out`.
  void dealii_transfer(const Element &e, const DoFHandler<2> &old_dof, const Vector<double> &old_vector,
                       const DoFHandler<2> &new_dof, Vector<double> &out)
  {
    std::vector<Point<2>> points(new_dof.n_dofs());
    DoFTools::map_dofs_to_support_points(*e.mapping, new_dof, points);
    Utilities::MPI::RemotePointEvaluation<2> cache;
    const std::vector<double>                values =
        VectorTools::point_values<1>(*e.mapping, old_dof, old_vector, points, cache);
    if (!cache.all_points_found())
      std::printf("# deal.II: some points not found\n");
    for (unsigned i = 0; i < values.size(); ++i)
      out[i] = values[i];
  }

  /// h of make_initial_mesh for about `target` DoFs of `e` and the number of cells it
  /// makes, scaled from a small calibration mesh (cells and DoFs go like h^-2).
  std::pair<double, double> initial_h_for(const Element &e, double target)
  {
    const double          h0 = 0.05;
    afd::RemeshParameters p;
    p.element_kind = e.kind;
    p.initial_h    = h0;
    afd::RemeshTransfer remesher(unit_square(), p);
    Triangulation<2>    tria;
    remesher.make_initial_mesh(tria);
    DoFHandler<2> dof(tria);
    dof.distribute_dofs(*e.fe);
    const double scale = target / double(dof.n_dofs());
    return {h0 / std::sqrt(scale), scale * double(tria.n_active_cells())};
  }

  /// One row of the table: old mesh, remesh (timed), then R alternating transfers.
  void run_case(bool simplex, double target, int repeat)
  {
    const Element         e = Element::make(simplex);
    afd::RemeshParameters p;
    p.element_kind          = e.kind;
    const auto [h, n_cells] = initial_h_for(e, target);
    p.initial_h             = h;
    p.growth                = 1.5;
    p.sizing.order          = 2;
    p.sizing.target_n_cells = n_cells; // the new mesh about as large as the old one
    afd::RemeshTransfer sized(unit_square(), p);
    Triangulation<2>    old_tria, new_tria;
    sized.make_initial_mesh(old_tria);

    const afd::Clock::time_point start = afd::Clock::now();
    sized.remesh(old_tria, cell_error(old_tria), new_tria);
    const double     t_remesh = afd::seconds_since(start);
    Triangulation<2> copy;
    const auto       start_conversion = afd::Clock::now();
    afd::to_dealii(sized.mesh(), copy);
    const double t_conversion = afd::seconds_since(start_conversion);
    // remesh also builds the point locator on the old mesh that interpolate uses.
    const auto                start_locator = afd::Clock::now();
    const afd::FieldEvaluator locator(sized.old_mesh());
    const double              t_locator = afd::seconds_since(start_locator);

    DoFHandler<2> old_dof(old_tria), new_dof(new_tria);
    old_dof.distribute_dofs(*e.fe);
    new_dof.distribute_dofs(*e.fe);
    Vector<double> old_vector(old_dof.n_dofs()), ours(new_dof.n_dofs()), theirs(new_dof.n_dofs());
    VectorTools::interpolate(*e.mapping, old_dof, Field(), old_vector);

    std::vector<double> t_ours, t_theirs;
    for (int r = 0; r < repeat; ++r)
      {
        const auto a = afd::Clock::now();
        sized.interpolate(old_dof, old_vector, new_dof, ours);
        t_ours.push_back(afd::seconds_since(a));
        const auto b = afd::Clock::now();
        dealii_transfer(e, old_dof, old_vector, new_dof, theirs);
        t_theirs.push_back(afd::seconds_since(b));
      }
    std::vector<Point<2>> points(new_dof.n_dofs());
    DoFTools::map_dofs_to_support_points(*e.mapping, new_dof, points);
    double diff = 0.0, error_ours = 0.0, error_theirs = 0.0;
    for (unsigned i = 0; i < ours.size(); ++i)
      {
        const double exact = Field().value(points[i]);
        diff               = std::max(diff, std::abs(ours[i] - theirs[i]));
        error_ours         = std::max(error_ours, std::abs(ours[i] - exact));
        error_theirs       = std::max(error_theirs, std::abs(theirs[i] - exact));
      }
    const double mo = median(t_ours), md = median(t_theirs);
    std::printf("%-4s %9u %9u %9.4f %9.4f %7.1f %7.1f %10.2e %10.2e %10.2e   %8.3f %8.3f %8.3f %8.3f %8.3f\n",
                e.name.c_str(), old_dof.n_dofs(), new_dof.n_dofs(), mo, md, md / mo, md / (mo + t_locator),
                diff, error_ours, error_theirs, t_remesh, t_conversion, t_locator,
                t_remesh - t_conversion - t_locator, mo);
    std::fflush(stdout);
  }
} // namespace

int main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  int                              repeat = 3;
  std::vector<double>              sizes;
  std::string                      element = "both";
  CLI::App app{"bench_transfer: RemeshTransfer::interpolate against deal.II's point_values with "
               "RemotePointEvaluation, P2 triangles and Q2 quads"};
  app.add_option("--repeat", repeat, "runs per case (the median is reported)")
      ->check(afd::must_be<int>("> 0", [](int n) { return n > 0; }));
  app.add_option("sizes", sizes, "target numbers of DoFs (default 1e5 1e6)")->check(afd::positive_number());
  app.add_option("--element", element, "P2, Q2 or both (default)")
      ->check(CLI::IsMember({"P2", "Q2", "both"}));
  CLI11_PARSE(app, argc, argv);
  if (sizes.empty())
    sizes = {1e5, 1e6};
  std::printf("# unit square; old mesh uniform, new mesh graded; medians of %d runs, seconds\n", repeat);
  std::printf(
      "# remesh = the remesh call; convert = to_dealii of the new mesh alone; locator = the point "
      "locator on the old mesh alone (remesh builds it, interpolate uses it); meshing = remesh - convert "
      "- locator (the size model included)\n");
  std::printf("# ratio = deal.II / ours; ratio+loc = deal.II / (ours + locator)\n");
  std::printf("# max|diff| = max |ours - deal.II|; err = max |result - exact field| at the new points\n");
  std::printf("%-4s %9s %9s %9s %9s %7s %7s %10s %10s %10s   %8s %8s %8s %8s %8s\n", "elem", "old_dofs",
              "new_dofs", "ours", "deal.II", "ratio", "+loc", "max|diff|", "err_ours", "err_dealii", "remesh",
              "convert", "locator", "meshing", "transfer");
  for (double n : sizes)
    for (bool simplex : {true, false})
      if (element == "both" || (element == "P2") == simplex)
        run_case(simplex, n, repeat);
  return 0;
}
