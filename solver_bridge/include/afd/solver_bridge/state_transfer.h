// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file state_transfer.h
/// Quadrature-point history (stresses, as deal.II's step-18 keeps in its
/// CellDataStorage) carried from an old mesh to a new, unrelated one, and the removal
/// of excavated cells from a mesh. No deal.II type here: the fields are plain arrays
/// of values at points inside the cells (CellPointField), numbered like the cells of
/// make_mixed_cell_mesh, FieldEvaluator and to_dealii (triangles, then quads).
///
/// The transfer is superconvergent patch recovery (Zienkiewicz & Zhu 1992, Part 1 —
/// the patch fit of error_estimators/recovery_estimator.h, here of point samples
/// instead of the gradients of a nodal field) followed by evaluation at the new
/// points with the FieldEvaluator's point locator:
///
/// 1. at every vertex v of the old mesh, each component is fitted by least squares
///    over the samples of the cells around v with a polynomial @f$p_v@f$ of degree 1
///    or 2 in local coordinates @f$(x - x_v)/r_v@f$ (@f$r_v@f$ the patch radius);
///    where a patch cannot determine that degree (too few or collinear samples), the
///    degree is lowered, down to the patch mean;
/// 2. a new point x, located in old cell K, gets the conjoint value
///    @f[ \sigma^*(x) = \sum_{v \in K} N_v(x)\,p_v(x) , @f]
///    @f$N_v@f$ the P1/Q1 shape functions of K (they sum to 1). Unlike interpolating the
///    nodal values @f$p_v(x_v)@f$, this keeps the order of the fits: every polynomial
///    of the fit degree is transferred exactly.
///
/// The error it introduces: on a field that is a polynomial of the fit degree, none
/// (to round-off); otherwise that of a local least-squares fit, O(h^{k+1}) for degree
/// k on smooth fields, larger where the field has a kink (material interfaces: the
/// patches straddle them) and near boundaries (one-sided patches). Points outside
/// the old mesh (a rounding error outside a curved boundary) use the nearest cell,
/// i.e. extrapolate its fits. The transferred field is in general not in equilibrium
/// on the new mesh: ElasticitySolver::equilibrium measures by how much.
#pragma once

#include <afd/analysis/analysis.h>
#include <afd/core/mesh.h>
#include <afd/error_estimators/cell_mesh.h>
#include <afd/solver_bridge/field_transfer.h>

#include <vector>

namespace afd
{
  /// Values at points inside cells: cell c owns the points
  /// [offsets[c], offsets[c + 1]), point i has the values
  /// values[n_components * i + j].
  struct CellPointField
  {
    unsigned            n_components = 1;
    std::vector<Index>  offsets{0}; ///< n_cells() + 1 entries
    std::vector<Point>  points;
    std::vector<double> values;

    std::size_t n_cells() const { return offsets.empty() ? 0 : offsets.size() - 1; }
    std::size_t n_points() const { return points.size(); }
    /// Appends a cell with the given points and values (n_components per point).
    void add_cell(const std::vector<Point> &cell_points, const std::vector<double> &cell_values);
  };

  struct PatchRecoveryOptions
  {
    /// Degree of the patch polynomials, 1 or 2 (2 for the stresses of quadratic
    /// elements, whose error is then recovered to a higher order).
    unsigned degree = 1;
  };

  /// The patch fits of a CellPointField on a mesh (steps 1–2 of the file comment).
  class PatchRecovery
  {
  public:
    /// @param mesh the cells of `field` (e.g. make_mixed_cell_mesh of the old mesh).
    /// @throws InputError if the field's cells do not match the mesh, a value is
    ///         not finite, or the degree is not 1 or 2 (OptionError).
    PatchRecovery(const CellMesh &mesh, const CellPointField &field,
                  const PatchRecoveryOptions &options = {});

    unsigned n_components() const { return n_components_; }
    /// @f$p_v(x_v)@f$ for every vertex, n_components per vertex (a nodal P1/Q1 field).
    std::vector<double> nodal() const;
    /// @f$p_v(x)@f$: the fit of vertex v evaluated anywhere (n_components values).
    void evaluate_fit(VertexId v, Point x, double *out) const;
    /// The conjoint value @f$\sum_k w_k\,p_{v_k}(x)@f$ with the shape weights of a
    /// located point (FieldEvaluator::locate).
    void evaluate(const CellLocation &location, Point x, double *out) const;
    /// The conjoint value at a point of cell c (its shape weights computed here:
    /// barycentric on triangles, the inverse bilinear map on quads).
    void evaluate_in_cell(std::size_t c, Point x, double *out) const;
    /// Number of vertices whose fit fell below the requested degree.
    std::size_t n_lowered() const { return n_lowered_; }

  private:
    CellMesh            mesh_;
    unsigned            n_components_ = 1, degree_ = 1;
    std::vector<double> coefficients_; ///< 6 per component and vertex (unused ones 0)
    std::vector<double> radius_;       ///< scaling of the local coordinates
    std::size_t         n_lowered_ = 0;
  };

  /// The field of the old mesh at the new points (n_components values per point, in
  /// the order of `new_points`). `old_mesh` is the afd::Mesh of the field's cells.
  std::vector<double> transfer_point_field(const Mesh &old_mesh, const CellPointField &old_field,
                                           const std::vector<Point>   &new_points,
                                           const PatchRecoveryOptions &options = {});

  /// As above, fitted and evaluated region by region: new point i takes the fits of
  /// the old cells of region new_point_region[i] only (Mesh::triangle_region /
  /// quad_region). Stresses jump across material interfaces (K0 changes, a lining is
  /// stiffer), and a patch straddling one would smear the jump into both sides; the
  /// interfaces are constraints of every mesh, so each region's new points lie in
  /// that region's old cells (up to the chords of curved interfaces).
  /// @throws InputError if a region of new_point_region has no old cell, or the sizes
  ///         of new_points and new_point_region differ.
  std::vector<double> transfer_point_field_by_region(const Mesh &old_mesh, const CellPointField &old_field,
                                                     const std::vector<Point>   &new_points,
                                                     const std::vector<int>     &new_point_region,
                                                     const PatchRecoveryOptions &options = {});

  /// Which triangles are in the model after the first `n_done` stages (0: the
  /// initial model), stages taken in order. A triangle whose first stage adds it
  /// (`construct`: a fill or a lining not yet built) is void from the start; every
  /// stage whose set holds it removes (`excavate`) or adds (`construct`) it then. A
  /// lining built where ground was excavated is in an excavate and a later construct
  /// set: ground first, void in between, lining after.
  /// @pre every set numbers triangles below n_triangles (compute_stage_sets).
  std::vector<bool> in_model_after(const std::vector<StageSet> &stages, std::size_t n_triangles,
                                   std::size_t n_done);
  /// The same for the quads of a mixed or all-quad mesh (StageSet::quads).
  std::vector<bool> quads_in_model_after(const std::vector<StageSet> &stages, std::size_t n_quads,
                                         std::size_t n_done);

  /// A mesh with some cells removed (excavation), and how it maps to the original.
  struct MeshSubset
  {
    Mesh mesh;
    /// Old vertex → new vertex (invalid_index for vertices no kept cell uses).
    std::vector<VertexId> vertex_map;
    /// New triangle → old triangle, new quad → old quad.
    std::vector<TriangleId> triangle_origin;
    std::vector<Index>      quad_origin;
  };

  /// Removes the flagged triangles and quads. Vertices no remaining cell uses are
  /// dropped (midside nodes included); boundary edges are kept where both ends
  /// survive and a remaining cell has the edge (the outline of an excavation stage
  /// is a constraint of the mesh, so the new free boundary carries its marker);
  /// neighbours are recomputed. input_vertex entries of dropped points become
  /// invalid_index.
  /// @pre remove_triangle.size() == n_triangles(), remove_quad.size() == n_quads()
  ///      or empty (throws InputError otherwise, or when nothing would remain).
  MeshSubset remove_cells(const Mesh &mesh, const std::vector<bool> &remove_triangle,
                          const std::vector<bool> &remove_quad = {});
} // namespace afd
