// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file mesh_check.h
/// The invariant checker every test runs on every mesh it makes (after
/// artem-ogre/CDT's VerifyTopology): orientation, conformity, boundary preserved,
/// nothing outside the domain, regions right, area and Euler characteristic.
///
/// Curved segments are judged against the true curve: the mesh vertices of their
/// boundary edges lie on it, the edges form a chain whose arc lengths increase from
/// the segment's a to its b, regions are classified on the mesh's own chords, and the
/// total area equals the curved area up to the area between each chord and its piece
/// of curve (computed, not guessed). Higher-order elements (6-node triangles, 8-node
/// quads) have their midside nodes checked: one per edge, shared by both elements of
/// the edge, at the chord midpoint or, on a curved segment, on the curve halfway in
/// arc length between the edge's ends.
#pragma once

#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>

#include <limits>
#include <string>
#include <vector>

namespace afd
{
  struct MeshCheckOptions
  {
    /// Relative tolerance of the total-area check (against the domain's area).
    double area_tolerance = 1e-9;
    /// Check that every triangle's region is the one the domain's loops say
    /// (FillRule::loops domains only).
    bool check_regions = true;
    /// How far a boundary-edge vertex may lie from its input segment, relative to
    /// the larger of the segment's length and its coordinates' magnitude: points
    /// placed along a segment by interpolation are on it only up to rounding.
    /// Default: 64 units in the last place.
    double collinear_tolerance = 64.0 * std::numeric_limits<double>::epsilon();
    /// How far a vertex on a curved segment may lie from the curve, and how far a
    /// midside node's arc length may be from the mean of its edge ends', relative to
    /// the larger of the curve's length and its end points' magnitude: arc lengths are
    /// inverted by Newton steps to about 1e-12 (Curve).
    double curve_tolerance = 1e-9;
  };

  /// Signed area between the piece [s0, s1] of `curve` (arc lengths, s0 < s1) and its
  /// chord, positive when the piece bulges to the right of the chord from
  /// point_at(s0) to point_at(s1) (the sign convention of Curve::bulge_area):
  /// \f$\tfrac12\int_{s_0}^{s_1} (P(s) - P(s_0)) \times P'(s)\,ds\f$ by adaptive
  /// Gauss–Legendre quadrature (splines' curvature jumps where their spans meet).
  double curve_piece_bulge(const Curve &curve, double s0, double s1);

  /// Every problem found, one message each; empty when the mesh is valid.
  std::vector<std::string> check_mesh(const Mesh &mesh, const Domain &domain,
                                      const MeshCheckOptions &options = {});
} // namespace afd
