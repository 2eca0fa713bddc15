// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/* ---------------------------------------------------------------------
 *
 * step6_remesh: deal.II's step-6 with remeshing instead of refinement.
 *
 * Introduction
 *
 * deal.II's step-6 solves Laplace's equation on a sequence of adaptively
 * refined meshes: solve, estimate the error of every cell with Kelly's
 * estimator, refine the cells with the largest indicators, and start over.
 * Refinement splits cells, so the new mesh is nested in the old one, carries
 * hanging nodes, and exists only for cells deal.II can split: triangles
 * (FE_SimplexP) cannot be refined adaptively in deal.II 9.4 at all.
 *
 * This program keeps step-6's structure and replaces one step. In
 * refine_grid() it hands the old triangulation and Kelly's indicators to
 * afd::RemeshTransfer, which turns the indicators into a size field
 * (equidistribution of the error over the cells of the next mesh) and meshes
 * the domain again from scratch with afdmesh: a new, unrelated, conforming
 * Triangulation<2> of triangles or of quadrilaterals, with no hanging nodes.
 * The same object then carries the old solution from the old DoFHandler to
 * the new one, for whatever element the program uses, and we use it as the
 * starting vector of the CG solver on the new mesh.
 *
 * The problem is the L-shape benchmark: -Laplace u = 0 on
 * Omega = (-1,1)^2 \ [0,1)x(-1,0], with the boundary values of
 * u = r^{2/3} sin(2 theta/3), which is then the exact solution. Its gradient
 * is infinite at the re-entrant corner at the origin, so uniform meshes
 * converge at a reduced rate and adaptivity pays. Because u is known, the
 * program reports the true H1 seminorm and L2 norm of the error on every mesh.
 *
 * The program runs for each element (P1, P2 on triangles; Q1, Q2 on quads)
 * and each method: "remesh" (afdmesh), and for quads also deal.II's own
 * refinement with the markings users start from: fixed_number 0.3/0.03 (as
 * step-6), fixed_fraction 0.3/0.03 and 0.6/0.03, and
 * refine_and_coarsen_optimize. All rows go to DIR/convergence.csv.
 *
 * Usage: step6_remesh [--out DIR] [--prm FILE]
 *   The parameters are read from FILE, else from ./step6_remesh.prm if it
 *   exists, else the defaults below (the same as the .prm in this folder).
 * ---------------------------------------------------------------------
 */

// The deal.II include files are those of step-6, plus the simplex elements,
// their mapping and quadratures, the parameter handler and the functions that
// compute the exact errors.
#include <deal.II/base/function.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_out.h>
#include <deal.II/grid/grid_refinement.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/precondition.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>

// From afdmesh: the remesh-and-transfer class (it brings afd::Domain and
// afd::DomainBuilder) and the mesh writers.
#include <afd/io/io.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace dealii;

// @sect3{The domain and the exact solution}

// afdmesh meshes a geometry, not a coarse mesh: the L-shape is one polygon
// (region 0), listed from the re-entrant corner, with one boundary id per
// side, 1..6 in the loop's order. Every mesh RemeshTransfer makes carries
// these ids on its boundary faces.
afd::Domain l_shape_domain()
{
  afd::DomainBuilder builder("L-shape");
  builder.add_loop({{0, 0}, {0, -1}, {-1, -1}, {-1, 1}, {1, 1}, {1, 0}}, afd::LoopKind::region, 0,
                   {1, 2, 3, 4, 5, 6});
  return builder.build();
}

// deal.II's refinement needs a coarse mesh to refine: the L-shape as three
// unit squares (GridGenerator::hyper_L cuts out another quadrant), all of its
// boundary faces with id 0.
void make_coarse_l_shape(Triangulation<2> &triangulation)
{
  const std::vector<Point<2>> vertices            = {{-1, -1}, {0, -1}, {-1, 0}, {0, 0},
                                                     {1, 0},   {-1, 1}, {0, 1},  {1, 1}};
  const unsigned int          cell_vertices[3][4] = {{0, 1, 2, 3}, {2, 3, 5, 6}, {3, 4, 6, 7}};
  std::vector<CellData<2>>    cells(3);
  for (unsigned int c = 0; c < 3; ++c)
    for (unsigned int v = 0; v < 4; ++v)
      cells[c].vertices[v] = cell_vertices[c][v];
  triangulation.create_triangulation(vertices, cells, SubCellData());
}

// The exact solution u = r^{2/3} sin(2 theta/3), theta in [0, 3 pi/2]
// measured from the positive x axis. It vanishes on the two sides that meet
// at the origin and is harmonic, so with its own boundary values it solves
// the problem. integrate_difference needs the gradient for the H1 error.
class ExactSolution : public Function<2>
{
public:
  static double angle(const Point<2> &p)
  {
    const double theta = std::atan2(p[1], p[0]);
    return theta < 0 ? theta + 2 * numbers::PI : theta;
  }

  double value(const Point<2> &p, const unsigned int = 0) const override
  {
    return std::pow(p.norm(), 2.0 / 3.0) * std::sin(2.0 * angle(p) / 3.0);
  }

  Tensor<1, 2> gradient(const Point<2> &p, const unsigned int = 0) const override
  {
    // du/dr and (1/r) du/dtheta, turned into x and y components. The
    // quadrature points never sit on the corner; the floor only avoids 0^(-1/3).
    const double theta = angle(p), r = std::max(p.norm(), 1e-300);
    const double u_r     = 2.0 / 3.0 * std::pow(r, -1.0 / 3.0) * std::sin(2 * theta / 3);
    const double u_theta = 2.0 / 3.0 * std::pow(r, -1.0 / 3.0) * std::cos(2 * theta / 3);
    Tensor<1, 2> g;
    g[0] = u_r * std::cos(theta) - u_theta * std::sin(theta);
    g[1] = u_r * std::sin(theta) + u_theta * std::cos(theta);
    return g;
  }
};

// @sect3{Run-time parameters}

// What the program runs, read through deal.II's ParameterHandler: the
// subsection "Remeshing" is RemeshTransfer's own (RemeshParameters), the
// subsection "Tutorial" is this program's.
struct Settings
{
  unsigned int             n_cycles;
  unsigned int             max_dofs;
  std::vector<std::string> methods;
  std::vector<std::string> elements;
  std::string              graphical_output;
  afd::RemeshParameters    remeshing;
  std::string              output_directory = ".";

  static void declare_parameters(ParameterHandler &prm)
  {
    afd::RemeshParameters::declare_parameters(prm);
    // A coarser first mesh than RemeshTransfer's default, as coarse as
    // deal.II's first mesh (three squares refined twice).
    prm.enter_subsection("Remeshing");
    prm.set("Initial size", "0.25");
    prm.leave_subsection();

    prm.enter_subsection("Tutorial");
    prm.declare_entry("Number of cycles", "30", Patterns::Integer(1), "At most this many meshes per run");
    prm.declare_entry("Maximum number of degrees of freedom", "20000", Patterns::Integer(1),
                      "A run stops after the first mesh with at least this many DoFs");
    prm.declare_entry(
        "Methods",
        "remesh, dealii_fixed_number, dealii_fixed_fraction_0.3, dealii_fixed_fraction_0.6, "
        "dealii_optimize",
        Patterns::List(Patterns::Selection("remesh|dealii_fixed_number|dealii_fixed_fraction_0.3|"
                                           "dealii_fixed_fraction_0.6|dealii_optimize")),
        "remesh (afdmesh) and deal.II's own refinement (quads only)");
    prm.declare_entry("Elements", "P1, P2, Q1, Q2", Patterns::List(Patterns::Selection("P1|P2|Q1|Q2")),
                      "FE_SimplexP(1), (2) on triangles; FE_Q(1), (2) on quads");
    prm.declare_entry("Graphical output", "last", Patterns::Selection("none|last|all"),
                      "Solution (.vtu) and mesh (.svg) of no cycle, the last one, or every one");
    prm.leave_subsection();
  }

  void parse_parameters(ParameterHandler &prm)
  {
    remeshing.parse_parameters(prm);
    prm.enter_subsection("Tutorial");
    n_cycles         = prm.get_integer("Number of cycles");
    max_dofs         = prm.get_integer("Maximum number of degrees of freedom");
    methods          = Utilities::split_string_list(prm.get("Methods"));
    elements         = Utilities::split_string_list(prm.get("Elements"));
    graphical_output = prm.get("Graphical output");
    prm.leave_subsection();
  }
};

// @sect3{The <code>Step6Remesh</code> class}

// As step-6's Step6 class, with the element chosen at run time (hence the
// pointers to the element, its mapping and quadratures) and two more
// members: the RemeshTransfer object that lives across the cycles, and the
// old solution carried over to the current mesh.
class Step6Remesh
{
public:
  Step6Remesh(const std::string &method, const std::string &element, const Settings &settings,
              std::ostream &convergence);
  void run();

private:
  void make_initial_grid();
  void setup_system();
  void assemble_system();
  void solve();
  void refine_grid();
  void output_results(const unsigned int cycle, const bool last) const;

  const std::string method, element;
  const Settings   &settings;
  std::ostream     &convergence;
  const bool        simplex;
  const unsigned    degree;

  Triangulation<2>                     triangulation;
  std::unique_ptr<FiniteElement<2>>    fe;
  std::unique_ptr<Mapping<2>>          mapping;
  std::unique_ptr<Quadrature<2>>       quadrature, error_quadrature;
  const QGauss<1>                      face_quadrature;
  DoFHandler<2>                        dof_handler;
  std::unique_ptr<afd::RemeshTransfer> remesher;
  const ExactSolution                  exact_solution;
  AffineConstraints<double>            constraints;
  SparsityPattern                      sparsity_pattern;
  SparseMatrix<double>                 system_matrix;
  Vector<double>                       solution, system_rhs, transferred_solution;
  unsigned int                         n_cg_iterations = 0;
};

// @sect3{The <code>Step6Remesh</code> class implementation}

// @sect4{Step6Remesh::Step6Remesh}

// P elements live on triangles, which need MappingFE(FE_SimplexP(1)) and the
// Gauss rules for simplices; Q elements on quads use MappingQ(1) and QGauss.
// Assembly uses degree+1 points per direction (exact for the stiffness
// matrix on straight cells); the error integrals of the singular solution
// use one more. For remeshing, the RemeshTransfer's cells and error model
// follow the element: triangles or all-quad meshes, error density like h^{2p}.
Step6Remesh::Step6Remesh(const std::string &method, const std::string &element, const Settings &settings,
                         std::ostream &convergence)
    : method(method)
    , element(element)
    , settings(settings)
    , convergence(convergence)
    , simplex(element[0] == 'P')
    , degree(element[1] - '0')
    , face_quadrature(degree + 1)
    , dof_handler(triangulation)
{
  if (simplex)
    {
      fe               = std::make_unique<FE_SimplexP<2>>(degree);
      mapping          = std::make_unique<MappingFE<2>>(FE_SimplexP<2>(1));
      quadrature       = std::make_unique<QGaussSimplex<2>>(degree + 1);
      error_quadrature = std::make_unique<QGaussSimplex<2>>(degree + 2);
    }
  else
    {
      fe               = std::make_unique<FE_Q<2>>(degree);
      mapping          = std::make_unique<MappingQ<2>>(1);
      quadrature       = std::make_unique<QGauss<2>>(degree + 1);
      error_quadrature = std::make_unique<QGauss<2>>(degree + 2);
    }
  if (method == "remesh")
    {
      afd::RemeshParameters parameters = settings.remeshing;
      parameters.element_kind          = simplex ? afd::ElementKind::triangles : afd::ElementKind::quads;
      parameters.sizing.order          = degree;
      remesher                         = std::make_unique<afd::RemeshTransfer>(l_shape_domain(), parameters);
    }
}

// @sect4{Step6Remesh::make_initial_grid}

// The first mesh: RemeshTransfer meshes the domain uniformly ("Initial size"
// in the .prm); deal.II's refinement starts, as step-6, from a coarse mesh
// refined globally.
void Step6Remesh::make_initial_grid()
{
  if (remesher)
    remesher->make_initial_mesh(triangulation);
  else
    {
      make_coarse_l_shape(triangulation);
      triangulation.refine_global(2);
    }
}

// @sect4{Step6Remesh::setup_system}

// As step-6: distribute the dofs, then the constraints, first the hanging
// nodes (there are none on remeshed meshes, and the call then adds nothing)
// and then the Dirichlet values of the exact solution on every boundary id
// the mesh has (1..6 on remeshed meshes, 0 on deal.II's).
void Step6Remesh::setup_system()
{
  dof_handler.distribute_dofs(*fe);
  solution.reinit(dof_handler.n_dofs());
  system_rhs.reinit(dof_handler.n_dofs());

  constraints.clear();
  DoFTools::make_hanging_node_constraints(dof_handler, constraints);
  for (const types::boundary_id id : triangulation.get_boundary_ids())
    VectorTools::interpolate_boundary_values(*mapping, dof_handler, id, exact_solution, constraints);
  constraints.close();

  DynamicSparsityPattern dsp(dof_handler.n_dofs());
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, /*keep_constrained_dofs = */ false);
  sparsity_pattern.copy_from(dsp);
  system_matrix.reinit(sparsity_pattern);
}

// @sect4{Step6Remesh::assemble_system}

// The Laplace matrix, with the constraints applied while copying the cell
// matrix into the global one, as step-6 does. The right-hand side is zero on
// every cell; the boundary values enter the global right-hand side through the
// inhomogeneous constraints.
void Step6Remesh::assemble_system()
{
  FEValues<2> fe_values(*mapping, *fe, *quadrature, update_gradients | update_JxW_values);

  const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
  FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  Vector<double>     cell_rhs(dofs_per_cell);

  std::vector<types::global_dof_index> local_dof_indices(dofs_per_cell);

  for (const auto &cell : dof_handler.active_cell_iterators())
    {
      fe_values.reinit(cell);
      cell_matrix = 0;
      cell_rhs    = 0;
      for (const unsigned int q : fe_values.quadrature_point_indices())
        for (const unsigned int i : fe_values.dof_indices())
          for (const unsigned int j : fe_values.dof_indices())
            cell_matrix(i, j) += fe_values.shape_grad(i, q) * fe_values.shape_grad(j, q) * fe_values.JxW(q);
      cell->get_dof_indices(local_dof_indices);
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, local_dof_indices, system_matrix,
                                             system_rhs);
    }
}

// @sect4{Step6Remesh::solve}

// CG with SSOR, as step-6, to a tighter tolerance so that the errors we report
// are those of the discretisation. After a remesh, CG starts from the old
// solution carried over to the new mesh, which is already close; on the first
// mesh and with deal.II's refinement (which here carries nothing over) it
// starts from zero.
void Step6Remesh::solve()
{
  if (transferred_solution.size() == solution.size())
    solution = transferred_solution;

  SolverControl            solver_control(10 * dof_handler.n_dofs() + 100, 1e-12 * system_rhs.l2_norm());
  SolverCG<Vector<double>> solver(solver_control);

  PreconditionSSOR<SparseMatrix<double>> preconditioner;
  preconditioner.initialize(system_matrix, 1.2);

  solver.solve(system_matrix, solution, system_rhs, preconditioner);
  n_cg_iterations = solver_control.last_step();

  constraints.distribute(solution);
}

// @sect4{Step6Remesh::refine_grid}

// Kelly's estimator, as in step-6, gives one indicator per active cell. What
// happens next is where the methods differ.
//
// deal.II's methods mark cells with GridRefinement and refine (and coarsen)
// them: the 30% of the cells with the largest indicators (fixed_number, as
// step-6), the cells holding 30% or 60% of the total (fixed_fraction), or the
// number of cells that minimises the predicted error times N^{order/d}
// (optimize; it is given the squared indicators and order 2p, the rate of the
// squared H1 error of elements of degree p).
//
// "remesh" hands the indicators to RemeshTransfer::remesh, which makes a new
// triangulation of the whole domain; interpolate then carries the solution
// from the old DoFHandler to one on the new mesh. Finally the new mesh
// becomes the program's triangulation: the DoFHandler lets go of the old one,
// which is replaced by a copy of the new one. distribute_dofs numbers the
// copy's dofs as it numbered the new mesh's, so the carried-over vector fits,
// and RemeshTransfer recognises the copy as the mesh it made in the next cycle.
void Step6Remesh::refine_grid()
{
  Vector<float> estimated_error_per_cell(triangulation.n_active_cells());
  KellyErrorEstimator<2>::estimate(*mapping, dof_handler, face_quadrature, {}, solution,
                                   estimated_error_per_cell);

  if (!remesher)
    {
      if (method == "dealii_fixed_number")
        GridRefinement::refine_and_coarsen_fixed_number(triangulation, estimated_error_per_cell, 0.3, 0.03);
      else if (method == "dealii_fixed_fraction_0.3")
        GridRefinement::refine_and_coarsen_fixed_fraction(triangulation, estimated_error_per_cell, 0.3, 0.03);
      else if (method == "dealii_fixed_fraction_0.6")
        GridRefinement::refine_and_coarsen_fixed_fraction(triangulation, estimated_error_per_cell, 0.6, 0.03);
      else
        {
          for (float &eta : estimated_error_per_cell)
            eta *= eta;
          GridRefinement::refine_and_coarsen_optimize(triangulation, estimated_error_per_cell, 2 * degree);
        }
      triangulation.execute_coarsening_and_refinement();
      return;
    }

  Triangulation<2> new_triangulation;
  remesher->remesh(triangulation, estimated_error_per_cell, new_triangulation);

  DoFHandler<2> new_dof_handler(new_triangulation);
  new_dof_handler.distribute_dofs(*fe);
  transferred_solution.reinit(new_dof_handler.n_dofs());
  remesher->interpolate(dof_handler, solution, new_dof_handler, transferred_solution);

  new_dof_handler.clear();
  dof_handler.clear();
  triangulation.clear();
  triangulation.copy_triangulation(new_triangulation);
}

// @sect4{Step6Remesh::output_results}

// One row of DIR/convergence.csv per cycle, with the exact errors: the H1
// seminorm and the L2 norm of u - u_h, from integrate_difference with the
// exact solution. On the last cycle (or every cycle, as the .prm says) also
// the solution as .vtu and the mesh as .svg: afdmesh's own picture of the
// mesh it made, GridOut's for deal.II's refined meshes.
void Step6Remesh::output_results(const unsigned int cycle, const bool last) const
{
  Vector<float> difference_per_cell(triangulation.n_active_cells());
  VectorTools::integrate_difference(*mapping, dof_handler, solution, exact_solution, difference_per_cell,
                                    *error_quadrature, VectorTools::H1_seminorm);
  const double h1_error =
      VectorTools::compute_global_error(triangulation, difference_per_cell, VectorTools::H1_seminorm);
  VectorTools::integrate_difference(*mapping, dof_handler, solution, exact_solution, difference_per_cell,
                                    *error_quadrature, VectorTools::L2_norm);
  const double l2_error =
      VectorTools::compute_global_error(triangulation, difference_per_cell, VectorTools::L2_norm);

  convergence << method << ',' << element << ',' << cycle << ',' << triangulation.n_active_cells() << ','
              << dof_handler.n_dofs() << ',' << std::setprecision(6) << h1_error << ',' << l2_error
              << std::endl;
  std::cout << "   Number of CG iterations:      " << n_cg_iterations << std::endl
            << "   H1 error: " << h1_error << ", L2 error: " << l2_error << std::endl;

  if (settings.graphical_output == "none" || (settings.graphical_output == "last" && !last))
    return;
  const std::string stem = settings.output_directory + "/" + method + "-" + element +
                           (settings.graphical_output == "all" ? "-" + std::to_string(cycle) : "");
  if (remesher)
    afd::write_svg(remesher->mesh(), stem + ".svg");
  else
    {
      std::ofstream svg(stem + ".svg");
      GridOut().write_svg(triangulation, svg);
    }

  DataOut<2> data_out;
  data_out.attach_dof_handler(dof_handler);
  data_out.add_data_vector(solution, "solution");
  data_out.build_patches(*mapping);
  std::ofstream vtu(stem + ".vtu");
  data_out.write_vtu(vtu);
}

// @sect4{Step6Remesh::run}

// step-6's loop: a first mesh, then refine_grid before every later cycle;
// set up, assemble, solve and output on each. A run ends after its last cycle
// or on the first mesh with at least the .prm's maximum number of DoFs.
void Step6Remesh::run()
{
  for (unsigned int cycle = 0; cycle < settings.n_cycles; ++cycle)
    {
      std::cout << method << ' ' << element << ", cycle " << cycle << ':' << std::endl;
      if (cycle == 0)
        make_initial_grid();
      else
        refine_grid();
      std::cout << "   Number of active cells:       " << triangulation.n_active_cells() << std::endl;

      setup_system();
      std::cout << "   Number of degrees of freedom: " << dof_handler.n_dofs() << std::endl;
      assemble_system();
      solve();

      const bool last = cycle + 1 == settings.n_cycles || dof_handler.n_dofs() >= settings.max_dofs;
      output_results(cycle, last);
      if (last)
        break;
    }
}

// @sect3{The <code>main</code> function}

// Reads the command line and the parameters, opens convergence.csv and runs
// every method with every element it applies to: deal.II's refinement is
// skipped on triangles, which it cannot refine adaptively. Bad arguments or
// parameters print a message and exit with status 2, as afdmesh's command
// line does; any other error exits with 1.
int main(int argc, char **argv)
{
  Settings    settings;
  std::string prm_file;
  try
    {
      for (int i = 1; i < argc; ++i)
        {
          const std::string arg = argv[i];
          if (arg == "--help" || arg == "-h")
            {
              std::cout << "usage: step6_remesh [--out DIR] [--prm FILE]" << std::endl;
              return 0;
            }
          if ((arg == "--out" || arg == "--prm") && i + 1 < argc)
            (arg == "--out" ? settings.output_directory : prm_file) = argv[++i];
          else
            throw std::invalid_argument("unknown or incomplete argument '" + arg + "'");
        }
      ParameterHandler prm;
      Settings::declare_parameters(prm);
      if (prm_file.empty() && std::filesystem::exists("step6_remesh.prm"))
        prm_file = "step6_remesh.prm";
      if (!prm_file.empty() && !std::ifstream(prm_file))
        throw std::invalid_argument("cannot read the parameter file '" + prm_file + "'");
      if (!prm_file.empty())
        prm.parse_input(prm_file);
      settings.parse_parameters(prm);
      std::filesystem::create_directories(settings.output_directory);
    }
  catch (const std::exception &exc)
    {
      std::cerr << "step6_remesh: " << exc.what() << std::endl;
      std::cerr << "usage: step6_remesh [--out DIR] [--prm FILE]" << std::endl;
      return 2;
    }

  try
    {
      std::ofstream convergence(settings.output_directory + "/convergence.csv");
      convergence << "method,element,cycle,n_cells,n_dofs,h1_error,l2_error" << std::endl;
      for (const std::string &method : settings.methods)
        for (const std::string &element : settings.elements)
          if (method == "remesh" || element[0] == 'Q')
            {
              Step6Remesh step6(method, element, settings, convergence);
              step6.run();
            }
    }
  catch (const std::exception &exc)
    {
      std::cerr << std::endl << "Exception on processing: " << std::endl << exc.what() << std::endl;
      return 1;
    }
  return 0;
}
