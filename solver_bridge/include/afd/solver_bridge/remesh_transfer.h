// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file remesh_transfer.h
/// Remeshing and solution transfer on deal.II's own types, in the spirit of
/// dealii::SolutionTransfer: a deal.II program holds one RemeshTransfer across its
/// cycles, gives it the old triangulation and the cell error (as KellyErrorEstimator
/// produces it) and gets a new, unrelated triangulation made by afdmesh; then it
/// carries its solution vectors from the old DoFHandler to the new one, for any
/// element it chose (FE_SimplexP, FE_Q, FESystem of them, hp collections on mixed
/// meshes).
///
/// Specificities of this implementation:
/// - Generations. RemeshTransfer keeps the afd::Mesh it made last (mesh()) and the one
///   that mesh was made from (old_mesh()). A triangulation handed to it must be one of
///   them: same number of active cells and vertices, the same vertex coordinates
///   (compared exactly, which also accepts a copy made with copy_triangulation). The
///   triangulation is not converted back: the afd::Mesh keeps what deal.II has no
///   place for (input vertices, curve of each vertex).
/// - Sizes. The cell error goes through size_from_error on the old cells (h_K the edge
///   of the equilateral triangle of the cell's area), the sizes become density points,
///   and the mesher's h is scaled by the cells it made per cell the model predicted on
///   the last mesh (as AdaptiveLoop does, adaptive_loop.cpp), so budgets count cells
///   of the kind asked for.
/// - Transfer. For every new cell, the element's generalised support points are mapped
///   to real space by the cell's straight-sided map (affine for triangles, bilinear for
///   quads: what MappingFE(FE_SimplexP(1)) and MappingQ(1) do), located in the old mesh
///   by afdmesh's PointLocator (FieldEvaluator), and the old function is evaluated on
///   the old deal.II cell at the reference point derived from the locator's weights;
///   convert_generalized_support_point_values_to_dof_values gives the new cell's dof
///   values. Polynomials the old and new elements contain (total degree p for FE_Q(p)
///   on bilinear quads, FE_SimplexP(p) on triangles) are carried over to round-off.
///   Curved cells (MappingQ(p ≥ 2) on curve manifolds) are treated as straight: the
///   transfer is then interpolation of the old field, not exact. Lagrange elements
///   (FE_Q, FE_SimplexP, FE_DGQ, FESystem and hp collections of them) take a fast way
///   with the same result: each new dof once, the points located in Morton order, the
///   old function through monomial tables (lagrange_evaluation.h, ≥ 17× faster than
///   VectorTools::point_values with RemotePointEvaluation on P2, ~5× on Q2).
/// - Vectors. dealii::Vector<double> on serial triangulations;
///   LinearAlgebra::distributed::Vector<double>, TrilinosWrappers::MPI::Vector and
///   PETScWrappers::MPI::Vector on parallel::fullydistributed::Triangulation<2>, for
///   Lagrange elements. In parallel every rank holds the whole afd::Mesh (as
///   distributed.h does): make_initial_mesh and remesh are collective, the cell error
///   of each rank's own cells is summed over the communicator, every rank makes the
///   same mesh and builds its part of the new triangulation with to_distributed (METIS).
///   interpolate locates each locally owned new support point in the old afd::Mesh;
///   the old cell's owner evaluates the old function there and sends the value back
///   (Utilities::MPI::some_to_some, two rounds): only points, weights and values cross
///   the network, never the old vector. The old vector must have its ghost entries
///   (the locally relevant dofs: update_ghost_values(), or a Trilinos/PETSc vector
///   made with ghosts), the new one none (it is written and compressed).
/// - Quadrature-point data (stresses, history variables) is carried by the patch
///   recovery of state_transfer.h (transfer_point_field_by_region: fits per region,
///   so that jumps at material interfaces stay sharp), from the old cells' quadrature
///   points to the new ones'. Polynomials of the fit degree are carried to round-off
///   where every patch has enough samples (PatchRecovery::n_lowered() == 0), e.g.
///   linear fields with 3 points per triangle or 4 per quad. The equilibrium
///   residual of a transferred stress field: transfer it with transfer_point_data onto
///   ElasticitySolver::quadrature_points() of the new mesh and call
///   ElasticitySolver::equilibrium (degree 1 or 2 displacement elements); for other
///   elements this class does not compute it.
/// - Boundary conditions and loads of the analysis model (the input file's
///   boundary_conditions and loads) on the new mesh for the user's element: boundary
///   ids are the geometry's markers (to_dealii), so a marker fixity is
///   VectorTools::interpolate_boundary_values on that id with the fixed components'
///   mask; a point fixity constrains the vertex dofs at the mesh vertex nearest the
///   point (the node interpolate_analysis picks). Displacements are the components
///   first_component (x) and first_component + 1 (y) of the element; a scalar element
///   takes fixities of x only (its value.x), a fixity of y on it is a ContractError.
///   Tractions come from interpolate_analysis on the new mesh (LoadedEdge: the
///   traction at both ends of each loaded mesh edge, linear in arc length along the
///   segment) and are integrated with FEFaceValues, linear along each face; point
///   loads are F·N_i(x) at the point itself (located by PointLocator); body forces
///   per material id are integrated with FEValues. Each is consistent: the sum of
///   the x (y) entries is the exact resultant when the quadrature integrates the
///   integrand (straight-sided cells).
/// - Errors. Bad calls throw afd::ContractError (a vector of the wrong size, a
///   DoFHandler on another triangulation, mismatched components), bad data
///   afd::InputError (a cell error with a negative or non-finite value, an empty
///   domain); on an error nothing the caller passed is changed.
#pragma once

#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>
#include <afd/error_estimators/size_from_error.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/quads/quads.h>
#include <afd/sizing/size_field.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/base/index_set.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/mapping_collection.h>
#include <deal.II/hp/q_collection.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace afd
{
  class FieldEvaluator;
  class ComponentEvaluation;

  /// Values at the quadrature points of every active cell:
  /// data[active_cell_index][n_components * q + j] is component j at point q.
  using QuadratureData = std::vector<std::vector<double>>;

  /// Body forces (0, −γ) per region from the unit weight "gamma" of each material's
  /// properties (regions without one get none): gravity for ElasticityProblem::
  /// body_forces and RemeshTransfer::assemble_loads.
  /// @throws InputError for a "gamma" that is not a number.
  std::map<int, Point> unit_weight_body_forces(const AnalysisInput &analysis);

  /// What RemeshTransfer meshes with and how it sizes.
  struct RemeshParameters
  {
    /// Triangles, quads (all-quad) or mixed, for every region.
    ElementKind element_kind = ElementKind::triangles;
    /// At most growth × the current number of cells in one step (> 1).
    double growth = 2.0;
    /// The size model: `order` is the polynomial degree p of the solver's element
    /// (error density like h^{2p}); the next mesh aims at the estimate `tolerance`
    /// (0 = none) or else at `target_n_cells` cells (0 = none; with neither, growth ×
    /// the current number), never more than growth × the current; the rule, the clamps
    /// h_min / h_max and the step bounds max_refine / max_coarsen as size_from_error
    /// takes them. max_refine is 16 here (size_from_error's own default is 4): a
    /// singular solution needs its sizes to shrink fast near the singularity, and with
    /// 4 the budget went to the smooth part instead (step6_remesh, Q2 at H1 error 1e-4:
    /// 26 400 DoFs with 16, 51 000 with 4, deal.II's best 34 600).
    SizeFromErrorOptions sizing = [] {
      SizeFromErrorOptions s;
      s.max_refine = 16.0;
      return s;
    }();
    /// Interpolation of the sizes (n_nearest, weighted, gradation); `bounds` is set to
    /// the domain's bounding box.
    DensityFieldOptions density;
    /// Uniform target edge length of make_initial_mesh (> 0).
    double initial_h = 0.1;

    /// Declares the entries of subsection "Remeshing" with these defaults.
    static void declare_parameters(dealii::ParameterHandler &prm);
    /// Reads subsection "Remeshing".
    /// @throws OptionError for an unknown element kind or size rule.
    void parse_parameters(dealii::ParameterHandler &prm);
  };

  /// The distributed vector types RemeshTransfer::interpolate takes.
  template <typename VectorType> struct is_distributed_vector : std::false_type
  {
  };
  template <>
  struct is_distributed_vector<dealii::LinearAlgebra::distributed::Vector<double>> : std::true_type
  {
  };
  template <> struct is_distributed_vector<dealii::TrilinosWrappers::MPI::Vector> : std::true_type
  {
  };
#ifdef DEAL_II_WITH_PETSC
  template <> struct is_distributed_vector<dealii::PETScWrappers::MPI::Vector> : std::true_type
  {
  };
#endif

  /// Remeshes a domain from deal.II cell errors and carries deal.II vectors over (see
  /// the file comment).
  class RemeshTransfer
  {
  public:
    /// @throws InputError (a subclass) from the domain's validation, e.g. an empty
    ///         domain; OptionError for bad parameters.
    explicit RemeshTransfer(const Domain &domain, const RemeshParameters &parameters = {});
    /// The domain of an input file (afd::read_input: .json or .poly, with regions,
    /// markers and curves) meshed with the file's mesh options, the element kind of
    /// `parameters` replacing the file's default kind.
    explicit RemeshTransfer(const InputModel &model, const RemeshParameters &parameters = {});
    /// The same, reading the file at `input_path`.
    explicit RemeshTransfer(const std::string &input_path, const RemeshParameters &parameters = {});
    ~RemeshTransfer();

    /// The first mesh, of uniform size initial_h, into `tria` (cleared first).
    /// @post mesh() is its afd::Mesh; there is no old mesh.
    /// `tria` may be a parallel::fullydistributed::Triangulation<2>: the call is then
    /// collective and every rank builds its part (see the file comment).
    void make_initial_mesh(dealii::Triangulation<2> &tria);

    /// A new mesh from the error of `old_tria`'s cells, into `new_tria`: material ids
    /// from regions, boundary ids from markers, manifold ids on curved segments (the
    /// curve manifolds attached; see attach_curve_manifolds).
    /// @param old_tria mesh() or old_mesh() as a triangulation (see the file comment).
    /// @param cell_error @f$\eta_K \ge 0@f$ per active cell, in active cell order. On
    ///        parallel::fullydistributed triangulations (both; collective) one entry
    ///        per locally stored cell, of which the locally owned ones are read, as
    ///        KellyErrorEstimator gives it.
    /// @pre &old_tria != &new_tria.
    /// @post old_mesh() is old_tria's mesh, mesh() new_tria's; interpolate() maps
    ///       from old_tria to new_tria.
    /// @throws ContractError for a triangulation not made by this object or a cell
    ///         error of the wrong length; InputError for negative or non-finite errors;
    ///         new_tria is then untouched.
    void remesh(const dealii::Triangulation<2> &old_tria, const dealii::Vector<float> &cell_error,
                dealii::Triangulation<2> &new_tria);
    void remesh(const dealii::Triangulation<2> &old_tria, const dealii::Vector<double> &cell_error,
                dealii::Triangulation<2> &new_tria);
    void remesh(const dealii::Triangulation<2> &old_tria, const std::vector<double> &cell_error,
                dealii::Triangulation<2> &new_tria);

    /// `old_vector` on `old_dof` (a DoFHandler on old_tria of the last remesh) as a
    /// vector on `new_dof` (on new_tria), by evaluation at the new element's
    /// generalised support points (see the file comment). With a distributed vector
    /// type (on a parallel::fullydistributed triangulation) the call is collective.
    /// @pre new_vector.size() == new_dof.n_dofs(); the elements of both handlers have
    ///      the same number of vector components; a distributed old_vector has its
    ///      ghost entries, a distributed new_vector owns new_dof's locally owned dofs
    ///      and has no ghosts.
    /// @throws ContractError otherwise, for a vector type that does not fit the
    ///         triangulation, or a distributed transfer of a non-Lagrange element;
    ///         new_vector is then untouched.
    template <typename VectorType>
    void interpolate(const dealii::DoFHandler<2> &old_dof, const VectorType &old_vector,
                     const dealii::DoFHandler<2> &new_dof, VectorType &new_vector) const
    {
      if constexpr (std::is_same_v<VectorType, dealii::Vector<double>>)
        interpolate_vectors(old_dof, {&old_vector}, new_dof, {&new_vector});
      else if constexpr (is_distributed_vector<VectorType>::value)
        {
          // The old values this rank's cells need (readable from a vector with ghosts, or
          // from one without when the rank's cells need none), then the new owned values.
          const dealii::IndexSet relevant = dealii::DoFTools::extract_locally_relevant_dofs(old_dof);
          check_distributed_vectors(
              old_dof, old_vector.size(),
              old_vector.has_ghost_elements() || relevant == old_dof.locally_owned_dofs(), new_dof,
              new_vector.size(), new_vector.locally_owned_elements(), new_vector.has_ghost_elements());
          std::vector<double> old_values(relevant.n_elements());
          for (std::size_t k = 0; k < old_values.size(); ++k)
            old_values[k] = old_vector(relevant.nth_index_in_set(k));
          const std::vector<double> values = interpolate_distributed(old_dof, relevant, old_values, new_dof);
          const dealii::IndexSet   &owned  = new_dof.locally_owned_dofs();
          for (std::size_t k = 0; k < values.size(); ++k)
            new_vector(owned.nth_index_in_set(k)) = values[k];
          new_vector.compress(dealii::VectorOperation::insert);
        }
      else
        refuse_vector_type();
    }

    /// Several vectors on the same pair of handlers at once (each support point is
    /// located once). @pre old_vectors.size() == new_vectors.size().
    template <typename VectorType>
    void interpolate(const dealii::DoFHandler<2> &old_dof, const std::vector<VectorType> &old_vectors,
                     const dealii::DoFHandler<2> &new_dof, std::vector<VectorType> &new_vectors) const
    {
      if constexpr (std::is_same_v<VectorType, dealii::Vector<double>>)
        {
          std::vector<const dealii::Vector<double> *> in;
          std::vector<dealii::Vector<double> *>       out;
          for (const VectorType &v : old_vectors)
            in.push_back(&v);
          for (VectorType &v : new_vectors)
            out.push_back(&v);
          interpolate_vectors(old_dof, in, new_dof, out);
        }
      else if constexpr (is_distributed_vector<VectorType>::value)
        {
          if (old_vectors.size() != new_vectors.size())
            throw ContractError("RemeshTransfer::interpolate: " + std::to_string(old_vectors.size()) +
                                " old vectors but " + std::to_string(new_vectors.size()) + " new ones");
          for (std::size_t v = 0; v < old_vectors.size(); ++v)
            interpolate(old_dof, old_vectors[v], new_dof, new_vectors[v]);
        }
      else
        refuse_vector_type();
    }

    /// Quadrature data of the old cells carried to the new cells' quadrature points
    /// by patch recovery (see the file comment). Each handler's cells use the mapping
    /// and quadrature of their active fe index (or the only one of a collection).
    /// @param old_data on old_dof's triangulation (old_tria of the last remesh), laid
    ///        out as QuadratureData with n_components values per point.
    /// @return the data at new_dof's quadrature points, same layout.
    /// @throws ContractError before a remesh, for handlers on other triangulations,
    ///         collections that do not fit the elements, or old_data of the wrong size;
    ///         InputError for non-finite values.
    QuadratureData transfer_quadrature_data(const dealii::DoFHandler<2>            &old_dof,
                                            const dealii::hp::MappingCollection<2> &old_mapping,
                                            const dealii::hp::QCollection<2>       &old_quadrature,
                                            const QuadratureData &old_data, unsigned n_components,
                                            const dealii::DoFHandler<2>            &new_dof,
                                            const dealii::hp::MappingCollection<2> &new_mapping,
                                            const dealii::hp::QCollection<2>       &new_quadrature,
                                            const PatchRecoveryOptions             &options = {}) const;
    /// The same with the points given: old_points[c] for old cell c (of old_mesh()),
    /// new_points[c] for new cell c (of mesh()), e.g. ElasticitySolver::
    /// quadrature_points() to measure the equilibrium of transferred stresses.
    QuadratureData transfer_point_data(const std::vector<std::vector<Point>> &old_points,
                                       const QuadratureData &old_data, unsigned n_components,
                                       const std::vector<std::vector<Point>> &new_points,
                                       const PatchRecoveryOptions            &options = {}) const;

    /// Adds the fixities of the analysis model (see the file comment) to
    /// `constraints` for the dofs of `dof` (on the triangulation of mesh()); a dof
    /// already constrained keeps its constraint (as interpolate_boundary_values).
    /// @pre constraints is not closed.
    /// @throws ContractError for a handler on another triangulation, a mapping
    ///         collection that does not fit, or a fixed component the element does not
    ///         have (see the file comment); constraints are then unchanged.
    void make_fixity_constraints(const dealii::DoFHandler<2>            &dof,
                                 const dealii::hp::MappingCollection<2> &mapping,
                                 dealii::AffineConstraints<double>      &constraints,
                                 unsigned                                first_component = 0) const;

    /// Adds the loads of the analysis model (tractions, point loads) and
    /// `body_forces` (force per unit area by material id, e.g.
    /// unit_weight_body_forces) to `rhs` as consistent nodal forces of `dof`'s element.
    /// @pre rhs.size() == dof.n_dofs(); the element has components first_component
    ///      and first_component + 1.
    /// @throws ContractError otherwise or for a handler on another triangulation;
    ///         InputError from interpolate_analysis for a load marker no segment
    ///         carries; rhs is then unchanged.
    void assemble_loads(const dealii::DoFHandler<2> &dof, const dealii::hp::MappingCollection<2> &mapping,
                        const dealii::hp::QCollection<2> &quadrature,
                        const dealii::hp::QCollection<1> &face_quadrature,
                        const std::map<int, Point> &body_forces, dealii::Vector<double> &rhs,
                        unsigned first_component = 0) const;

    /// The analysis model of the input (empty when built from a Domain).
    const AnalysisInput &analysis() const { return analysis_; }

    /// The afd::Mesh of the last mesh made (check it with afd::check_mesh).
    /// @throws ContractError before make_initial_mesh.
    const Mesh &mesh() const;
    /// The mesh the last remesh started from. @throws ContractError before a remesh.
    const Mesh             &old_mesh() const;
    const Domain           &domain() const { return mesher_.domain(); }
    const RemeshParameters &parameters() const { return parameters_; }
    /// The size model's prediction of the last remesh (size_from_error).
    const SizeFromErrorResult &last_sizes() const { return sizes_; }

  private:
    /// Another vector type: throws ContractError naming the ones taken.
    [[noreturn]] static void refuse_vector_type();

    /// The vector-valued core of interpolate (checks everything, then writes).
    void interpolate_vectors(const dealii::DoFHandler<2>                       &old_dof,
                             const std::vector<const dealii::Vector<double> *> &old_vectors,
                             const dealii::DoFHandler<2>                       &new_dof,
                             const std::vector<dealii::Vector<double> *>       &new_vectors) const;
    /// interpolate_vectors for Lagrange elements: each new dof once, the old function
    /// through `old_values` (see lagrange_evaluation.h).
    void interpolate_nodal(const ComponentEvaluation &old_values, const dealii::DoFHandler<2> &old_dof,
                           const std::vector<const dealii::Vector<double> *> &old_vectors,
                           const dealii::DoFHandler<2>                       &new_dof,
                           std::vector<dealii::Vector<double>>               &result) const;
    /// interpolate_vectors for any element: the generalised support points of every
    /// new cell, FiniteElement::shape_value on the old cells.
    void interpolate_generalised(const dealii::DoFHandler<2>                       &old_dof,
                                 const std::vector<const dealii::Vector<double> *> &old_vectors,
                                 const dealii::DoFHandler<2>                       &new_dof,
                                 std::vector<dealii::Vector<double>>               &result) const;
    /// ContractError (on every rank) unless both handlers are on
    /// parallel::fullydistributed triangulations of the last remesh and the vectors
    /// fit (see interpolate). Collective.
    void check_distributed_vectors(const dealii::DoFHandler<2>    &old_dof,
                                   dealii::types::global_dof_index old_size, bool old_readable,
                                   const dealii::DoFHandler<2>    &new_dof,
                                   dealii::types::global_dof_index new_size,
                                   const dealii::IndexSet &new_owned, bool new_has_ghosts) const;
    /// The distributed transfer: the values at new_dof's locally owned dofs (in the
    /// order of locally_owned_dofs()) from `old_values` at the `old_relevant` dofs.
    /// Collective.
    std::vector<double> interpolate_distributed(const dealii::DoFHandler<2> &old_dof,
                                                const dealii::IndexSet      &old_relevant,
                                                const std::vector<double>   &old_values,
                                                const dealii::DoFHandler<2> &new_dof) const;
    /// The sizes of the next mesh from the error of `old`'s cells (not yet scaled).
    SizeFromErrorResult sizes_for(const Mesh &old, const std::vector<double> &cell_error) const;
    /// The mesher's output for `size` as a Triangulation (strong guarantee).
    Mesh generate_into(const SizeField &size, dealii::Triangulation<2> &tria) const;
    /// ContractError for any argument of interpolate that does not fit.
    void check_transfer_arguments(const dealii::DoFHandler<2>                       &old_dof,
                                  const std::vector<const dealii::Vector<double> *> &old_vectors,
                                  const dealii::DoFHandler<2>                       &new_dof,
                                  const std::vector<dealii::Vector<double> *>       &new_vectors) const;

    /// ContractError unless `dof` is on the triangulation of mesh() and `mapping` has
    /// one entry or one per element.
    void check_new_handler(const dealii::DoFHandler<2> &dof, const dealii::hp::MappingCollection<2> &mapping,
                           const std::string &what) const;

    RemeshParameters      parameters_;
    Mesher                mesher_;
    AnalysisInput         analysis_;
    std::unique_ptr<Mesh> mesh_, old_mesh_;
    /// Locator on old_mesh_, built by remesh.
    std::unique_ptr<FieldEvaluator> old_evaluator_;
    /// Cells the mesher makes per cell the size model predicts (see the file comment).
    double              cells_per_model_cell_ = 1.0;
    SizeFromErrorResult sizes_;
  };
} // namespace afd
