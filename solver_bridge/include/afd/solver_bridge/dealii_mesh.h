// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file dealii_mesh.h
/// afd::Mesh → dealii::Triangulation<2> (triangles, quads or both), and the nodal
/// P1/Q1 space a solver builds on it: one degree of freedom per vertex, so a nodal
/// vector of the afd::Mesh and a deal.II solution vector are the same numbers in
/// another order (NodalSpace::to_nodal / from_nodal). The only header of afdmesh that
/// includes deal.II.
///
/// Specificities of this implementation:
/// - Vertex v of the mesh is vertex v of the triangulation, and the active cells come
///   in the order triangles then quads (the numbering of make_mixed_cell_mesh and
///   FieldEvaluator), so per-cell vectors (Kelly, the recovery estimator) line up.
/// - deal.II numbers quad vertices lexicographically ((0,0),(1,0),(0,1),(1,1)), the
///   mesh counter-clockwise: quad (a,b,c,d) becomes cell (a,b,d,c). deal.II accepts a
///   wrongly ordered cell silently (a clockwise triangle has negative area, a quad in
///   the wrong order is a bow-tie), so to_dealii checks the Jacobian at every vertex
///   of every cell after the conversion (check_cell_orientation).
/// - Material ids are the region ids, boundary ids the markers of the boundary edges
///   (the geometry's segment markers: boundary conditions are rebuilt from them on
///   every mesh, never interpolated); manifold ids go on the boundary faces whose
///   marker the caller maps to a manifold (e.g. a circle), so that higher-order
///   mappings follow the curve.
/// - Mixed meshes use hp collections (FE_SimplexP(1) / FE_Q(1) with their mappings,
///   index 0 for triangles, 1 for quads). deal.II 9.4's KellyErrorEstimator takes a
///   single Mapping, which cannot serve both kinds of cell: kelly_cell_error() handles
///   all-triangle and all-quad meshes and refuses mixed ones (use the Zienkiewicz–Zhu
///   estimator of error_estimators/ there, which works on any mix).
#pragma once

#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>

#include <deal.II/base/function.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/hp/mapping_collection.h>
#include <deal.II/hp/q_collection.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/vector.h>

#include <map>
#include <set>
#include <vector>

namespace afd
{
  struct DealiiMeshOptions
  {
    /// Boundary faces whose marker is a key get the mapped manifold id (the caller
    /// attaches the manifold, e.g. tria.set_manifold(id, SphericalManifold<2>(c))).
    std::map<int, dealii::types::manifold_id> marker_manifold;
    /// When set, every face lying on a curved input segment (a boundary edge of
    /// Mesh::boundary_edges, boundary or interface, whose two end vertices lie on the
    /// same curve c of Mesh::vertex_curve, or one of them on c and the other an input
    /// vertex, i.e. an end of the curve) gets manifold id first_curve_manifold + c.
    /// attach_curve_manifolds() attaches the matching manifolds. A face whose two ends
    /// are both input vertices stays straight (it could be a chord: a curve meshed
    /// with a single edge cannot be told from a straight segment between two curves).
    /// Curve ids win over marker_manifold.
    bool                       curve_manifolds      = false;
    dealii::types::manifold_id first_curve_manifold = 1;
  };

  /// Builds `tria` from the triangles and quads of `mesh` (see the file comment).
  /// @throws InputError for a mesh without cells, a negative region id or marker, or
  ///         a cell that comes out with a non-positive Jacobian.
  void to_dealii(const Mesh &mesh, dealii::Triangulation<2> &tria, const DealiiMeshOptions &options = {});

  /// Attaches to `tria`, for every curve c of `domain` (Domain::curves), the manifold
  /// with id first_curve_manifold + c that DealiiMeshOptions::curve_manifolds puts on
  /// its faces: a SphericalManifold<2> about the centre for a circular arc, a manifold
  /// that projects onto the curve (Curve::project) for a Catmull–Rom spline. With
  /// them MappingQ(p), p ≥ 2, places the support points of those faces on the curve
  /// (the area of a disc then converges like h^4 instead of h^2). deal.II 9.4's
  /// MappingFE(FE_SimplexP(p)) ignores manifolds: triangles stay straight-sided.
  void attach_curve_manifolds(const Domain &domain, dealii::Triangulation<2> &tria,
                              dealii::types::manifold_id first_curve_manifold = 1);

  /// Checks that every active cell has a positive Jacobian determinant at each of its
  /// vertices (for straight-sided cells: counter-clockwise triangles, convex
  /// counter-clockwise quads) and a positive measure.
  /// @throws InputError naming the first bad cell and its centre.
  void check_cell_orientation(const dealii::Triangulation<2> &tria);

  /// The continuous P1/Q1 space on a (possibly mixed, possibly locally refined)
  /// triangulation, with its hanging-node constraints.
  class NodalSpace
  {
  public:
    /// @param quadrature_points_1d Gauss points per direction of the cell quadratures.
    explicit NodalSpace(const dealii::Triangulation<2> &tria, unsigned quadrature_points_1d = 2);

    const dealii::DoFHandler<2>             &dof_handler() const { return dof_handler_; }
    const dealii::hp::FECollection<2>       &fe() const { return fe_; }
    const dealii::hp::MappingCollection<2>  &mapping() const { return mapping_; }
    const dealii::hp::QCollection<2>        &quadrature() const { return quadrature_; }
    const dealii::hp::QCollection<1>        &face_quadrature() const { return face_quadrature_; }
    const dealii::AffineConstraints<double> &hanging_node_constraints() const { return hanging_; }
    bool                                     has_triangles() const { return has_triangles_; }
    bool                                     has_quads() const { return has_quads_; }
    dealii::types::global_dof_index          n_dofs() const { return dof_handler_.n_dofs(); }

    /// The degree of freedom of each triangulation vertex (invalid for unused ones).
    const std::vector<dealii::types::global_dof_index> &vertex_dof() const { return vertex_dof_; }
    /// One value per triangulation vertex (0 for unused vertices).
    std::vector<double> to_nodal(const dealii::Vector<double> &solution) const;
    /// @pre nodal.size() == number of triangulation vertices.
    dealii::Vector<double> from_nodal(const std::vector<double> &nodal) const;

  private:
    dealii::hp::FECollection<2>                  fe_;
    dealii::hp::MappingCollection<2>             mapping_;
    dealii::hp::QCollection<2>                   quadrature_;
    dealii::hp::QCollection<1>                   face_quadrature_;
    dealii::DoFHandler<2>                        dof_handler_;
    dealii::AffineConstraints<double>            hanging_;
    std::vector<dealii::types::global_dof_index> vertex_dof_;
    bool                                         has_triangles_ = false, has_quads_ = false;
  };

  /// Solves −Δu = f with u = g on the faces with the given boundary ids (and the
  /// natural condition ∂u/∂n = 0 elsewhere), the hanging nodes constrained.
  dealii::Vector<double> solve_poisson(const NodalSpace &space, const dealii::Function<2> &f,
                                       const dealii::Function<2>                  &g,
                                       const std::set<dealii::types::boundary_id> &dirichlet_ids);

  struct ErrorNorms
  {
    double l2 = 0.0; ///< @f$\|u - u_h\|_{L^2}@f$
    double h1 = 0.0; ///< @f$|u - u_h|_{H^1}@f$ (the seminorm, the energy norm of −Δ)
  };

  /// Errors against an exact solution that implements value() and gradient(), with a
  /// Gauss rule of `quadrature_points_1d` points per direction.
  ErrorNorms compute_errors(const NodalSpace &space, const dealii::Vector<double> &solution,
                            const dealii::Function<2> &exact, unsigned quadrature_points_1d = 4);

  /// deal.II's KellyErrorEstimator (gradient jumps across faces), one value per active
  /// cell (active_cell_index order).
  /// @throws InputError on a mixed triangle/quad mesh (see the file comment).
  std::vector<double> kelly_cell_error(const NodalSpace &space, const dealii::Vector<double> &solution);
} // namespace afd
