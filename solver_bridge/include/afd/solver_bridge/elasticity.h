// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file elasticity.h
/// Plane-strain linear elasticity on a triangulation made by to_dealii() (deal.II's
/// step-8, with the initial stresses of step-18): per-material E and ν, fixities and
/// loads from the mesher's analysis model (analysis.h: interpolate_analysis) or by
/// boundary id, initial stresses at the quadrature points, and the reactions and the
/// equilibrium residual afterwards. The analysis model of the paper's §7 ("stress and
/// boundary conditions ... at individual points or on defined segments ... are
/// interpolated accordingly") is what this solver consumes.
///
/// The problem: find u with
/// @f[ \int_\Omega \varepsilon(v) : \big(\sigma_0 + C\,\varepsilon(u)\big)\,dx
///     = \int_\Omega v \cdot b\,dx + \int_{\Gamma_N} v \cdot t\,ds + \sum_n v(x_n) \cdot F_n @f]
/// for all admissible v, u prescribed on the fixed components. C is the plane-strain
/// isotropic law, @f$\sigma = \lambda\,\mathrm{tr}(\varepsilon) I + 2\mu\varepsilon@f$,
/// @f$\lambda = E\nu/((1+\nu)(1-2\nu))@f$, @f$\mu = E/(2(1+\nu))@f$ (the out-of-plane
/// stress @f$\sigma_{zz} = \nu(\sigma_{xx} + \sigma_{yy})@f$ of the increment is not
/// stored). Stresses are tension-positive, as in analysis.h.
///
/// Specificities of this implementation:
/// - Elements of degree 1 or 2: FESystem of FE_SimplexP(p) (triangles, MappingFE of
///   the same degree, so curved faces follow the manifolds to_dealii() attached) and
///   FE_Q(p) (quads, MappingQ(p)), in hp collections like NodalSpace.
/// - Mesh nodes are matched to degrees of freedom topologically: corner node v is
///   triangulation vertex v (to_dealii), a midside node of Mesh::triangle_midside is
///   the line dof of its edge (degree 2). Nodal fixities and forces of the analysis
///   model therefore need no search and no tolerance.
/// - Reactions are not read off the matrix: they are the internal forces of the
///   computed stresses minus the applied loads, @f$R = \int B^T\sigma - f@f$, on the
///   constrained degrees of freedom; the same vector on the free ones is the
///   equilibrium residual (zero to solver accuracy after a solve, and the measure of
///   how far a transferred stress field is from equilibrium on a new mesh).
#pragma once

#include <afd/analysis/analysis.h>
#include <afd/core/mesh.h>

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/hp/mapping_collection.h>
#include <deal.II/hp/q_collection.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <functional>
#include <map>
#include <vector>

namespace afd
{
  /// Stress or strain in Voigt order (xx, yy, xy); strains with the tensor shear
  /// @f$\varepsilon_{xy}@f$ (not the engineering γ).
  using Stress = std::array<double, 3>;

  /// An isotropic linear elastic material under plane strain.
  struct ElasticMaterial
  {
    double youngs_modulus = 0.0; ///< E > 0
    double poisson_ratio  = 0.0; ///< −1 < ν < 1/2

    double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
    double lame_lambda() const
    {
      return youngs_modulus * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio));
    }
    /// @f$\sigma = C\varepsilon@f$ (plane strain, in-plane components).
    Stress stress(const Stress &strain) const;
    /// @f$s : C^{-1} s@f$ for an in-plane stress s (plane strain, @f$\varepsilon_{zz} = 0@f$):
    /// twice the complementary energy density; the integrand of the energy norm.
    double energy_product(const Stress &s) const;
    /// @throws InputError (naming the region) unless E > 0 and −1 < ν < 1/2.
    void validate(int region) const;
  };

  /// E and ν of every material of the analysis input (its "properties" object must
  /// hold numbers "E" and "nu"), keyed by region id.
  /// @throws InputError naming the region when one is missing or out of range.
  std::map<int, ElasticMaterial> elastic_materials(const AnalysisInput &input);

  /// A displacement prescribed on the faces with a boundary id (a geometry marker).
  struct BoundaryFixity
  {
    dealii::types::boundary_id boundary   = 0;
    std::uint8_t               components = fix_x | fix_y; ///< FixComponent bits
    Point                      value;
  };

  /// A traction (force per unit length, global components) on the faces with a
  /// boundary id, as a function of the point and the outward unit normal there.
  struct BoundaryTraction
  {
    dealii::types::boundary_id                  boundary = 0;
    std::function<Point(Point x, Point normal)> traction;
  };

  /// Everything the solver needs besides the triangulation.
  struct ElasticityProblem
  {
    /// Per material id (= region id of the mesh). Every material id of the
    /// triangulation must be present.
    std::map<int, ElasticMaterial> materials;
    std::vector<BoundaryFixity>    boundary_fixities;
    std::vector<BoundaryTraction>  tractions;
    /// The analysis model's fixities and nodal forces, by mesh node (corners and, for
    /// degree 2, the midside nodes of Mesh::triangle_midside). nodal_forces is empty
    /// or has one entry per mesh node.
    std::vector<NodalFixity> nodal_fixities;
    std::vector<Point>       nodal_forces;
    /// Force per unit volume by material id, e.g. gravity (0, −γ); integrated with
    /// the cell quadrature as consistent nodal forces (exact for straight-sided cells).
    /// Materials not listed have none.
    std::map<int, Point> body_forces;
    /// Initial stress @f$\sigma_0@f$ at each quadrature point:
    /// initial_stress[active_cell_index][q] (the layout of ElasticitySolver::
    /// quadrature_points); empty = none.
    std::vector<std::vector<Stress>> initial_stress;
  };

  /// Fixities, nodal forces and materials of an analysis model made by
  /// interpolate_analysis on the mesh the triangulation was made from. Initial
  /// stresses are not copied: the model gives them at its own integration points;
  /// evaluate AnalysisInput::initial_stress at ElasticitySolver::quadrature_points()
  /// instead (initial_stress_from).
  ElasticityProblem problem_from_analysis(const AnalysisInput &input, const AnalysisModel &model);

  /// What a solve gives back.
  struct ElasticSolution
  {
    dealii::Vector<double> displacement;
    /// Total stress @f$\sigma_0 + C\varepsilon(u)@f$ at the quadrature points,
    /// stress[active_cell_index][q].
    std::vector<std::vector<Stress>> stress;
    /// Sum of the support forces acting on the body, and of the applied loads
    /// (body forces and tractions integrated plus nodal forces); they cancel in
    /// equilibrium.
    Point reaction_total, applied_total;
    /// @f$\max_i |r_i|@f$ of the residual on the free degrees of freedom, relative to
    /// the largest applied or internal nodal force.
    double relative_residual = 0.0;
    /// @f$\tfrac12\int \varepsilon(u) : C\varepsilon(u)\,dx@f$ of the increment.
    double strain_energy = 0.0;
  };

  /// Equilibrium of a stress field on the solver's mesh (see the file comment).
  struct EquilibriumReport
  {
    Point  reaction_total, applied_total;
    double relative_residual = 0.0; ///< as ElasticSolution::relative_residual
    double residual_norm     = 0.0; ///< @f$\|r\|_2@f$ on the free degrees of freedom
    double load_norm         = 0.0; ///< @f$\|f\|_2@f$ of the applied loads
  };

  /// The finite element space of displacements on one triangulation, and the
  /// assembly and solve of ElasticityProblem on it.
  class ElasticitySolver
  {
  public:
    /// @param tria made by to_dealii() from `mesh` (triangles, quads or both).
    /// @param degree 1 or 2 (throws OptionError otherwise).
    /// @param mesh the afd::Mesh behind `tria`, for nodal fixities and forces; may be
    ///        null when the problem has none.
    ElasticitySolver(const dealii::Triangulation<2> &tria, unsigned degree, const Mesh *mesh = nullptr);
    /// Degree per material: each cell gets the order its region has in `orders`
    /// (AnalysisInput::order_of: the material's "order", else default_order), in an hp
    /// collection; where a degree-1 cell meets a degree-2 one, the degree-2 side's
    /// interface dofs are constrained to the linear trace (deal.II's hp constraints),
    /// so the space is conforming. The mesh's transition elements (make_higher_order)
    /// are degree-1 cells here; their interface midside nodes are those constrained
    /// dofs. @throws InputError naming the region whose order is not 1 or 2.
    ElasticitySolver(const dealii::Triangulation<2> &tria, const AnalysisInput &orders,
                     const Mesh *mesh = nullptr);

    /// The highest degree of the cells.
    unsigned                                degree() const { return degree_; }
    dealii::types::global_dof_index         n_dofs() const { return dof_handler_.n_dofs(); }
    const dealii::DoFHandler<2>            &dof_handler() const { return dof_handler_; }
    const dealii::hp::MappingCollection<2> &mapping() const { return mapping_; }

    /// Quadrature points (real coordinates) of every active cell, where initial
    /// stresses are given and stresses returned.
    const std::vector<std::vector<Point>> &quadrature_points() const { return points_; }
    /// Their weights (JxW) on the mapped cells.
    const std::vector<std::vector<double>> &quadrature_weights() const { return weights_; }

    /// Assembles and solves (sparse direct solver).
    /// @throws InputError if a material id has no material, a nodal fixity or force
    ///         names a node with no degree of freedom, or sizes do not match.
    ElasticSolution solve(const ElasticityProblem &problem) const;

    /// The residual @f$\int B^T\sigma - f@f$ of a given stress field (laid out as
    /// ElasticSolution::stress) against the problem's loads and constraints.
    EquilibriumReport equilibrium(const ElasticityProblem                &problem,
                                  const std::vector<std::vector<Stress>> &stress) const;

    /// Displacement at every triangulation vertex, interleaved (u_x, u_y) per vertex
    /// (zero at unused vertices): the layout FieldEvaluator and CellPointField read.
    std::vector<double> vertex_displacements(const dealii::Vector<double> &displacement) const;

    /// Displacement of mesh node n (a corner, or with degree 2 a midside node of
    /// Mesh::triangle_midside / quad_midside).
    /// @throws InputError if the node has no degree of freedom.
    Point node_displacement(const dealii::Vector<double> &displacement, VertexId node) const;

    /// Energy norm of the difference to an exact stress field,
    /// @f$(\int (\sigma_h - \sigma)\!:\!C^{-1}(\sigma_h - \sigma)\,dx)^{1/2}@f$, on the
    /// solver's quadrature.
    double energy_error(const ElasticityProblem &problem, const std::vector<std::vector<Stress>> &stress,
                        const std::function<Stress(Point)> &exact) const;

  private:
    /// The hp collections, the dofs, the quadrature points and the node → dof map.
    void setup(const std::function<unsigned(int)> &degree_of);
    void check_materials(const ElasticityProblem &problem) const;
    /// The degrees of freedom (x, y) of mesh node n, or invalid.
    std::array<dealii::types::global_dof_index, 2> node_dofs(VertexId n) const;

    unsigned                         degree_;
    const Mesh                      *mesh_;
    dealii::hp::FECollection<2>      fe_;
    dealii::hp::MappingCollection<2> mapping_;
    dealii::hp::QCollection<2>       quadrature_;
    dealii::hp::QCollection<1>       face_quadrature_;
    dealii::DoFHandler<2>            dof_handler_;
    std::vector<std::vector<Point>>  points_;
    std::vector<std::vector<double>> weights_;
    /// dofs of each mesh node (corner: from the vertices; midside: from the lines).
    std::vector<std::array<dealii::types::global_dof_index, 2>> node_dofs_;
  };

  /// @f$\sigma_0@f$ at every quadrature point of the solver from a function of the
  /// position (e.g. AnalysisInput::initial_stress.at).
  std::vector<std::vector<Stress>> initial_stress_from(const ElasticitySolver             &solver,
                                                       const std::function<Stress(Point)> &sigma0);
} // namespace afd
