// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file quads.h
/// Stage 7 of the pipeline (the paper's §5, Figure 7): triangles into quadrilaterals. Pairs of
/// adjacent triangles are merged where the quad's shape is within a limit (Figure 7(a)),
/// chosen by a matching on the dual graph rather than first come first served; patches
/// of four triangles become three quads around a centroidal node (Figure 7(b)); and,
/// where an all-quad mesh is asked for, every remaining triangle is split into three
/// quads and every quad into four through edge midpoints and centroids (§5, last
/// paragraph), so the mesh is conforming and has no triangle at all.
#pragma once

#include <afd/core/mesh.h>
#include <afd/pipeline/smoothing.h>
#include <afd/sizing/derived_size.h>
#include <afd/sizing/size_field.h>

#include <cstdint>
#include <functional>
#include <map>
#include <string>

namespace afd
{
  /// What a region is meshed with.
  enum class ElementKind : std::uint8_t
  {
    triangles, ///< triangles only (the paper's default)
    mixed,     ///< triangles merged into quads where good enough (Figures 12, 14)
    quads      ///< quads only: merged, then every element split (§5, last paragraph)
  };

  /// Parses "tri"/"triangles", "mixed", "quad"/"quads" (the CLI and JSON names).
  /// @return false for anything else.
  bool        parse_element_kind(const std::string &text, ElementKind &kind);
  const char *element_kind_name(ElementKind kind);

  struct QuadOptions
  {
    /// The kind of every region not listed in `region_kind`.
    ElementKind kind = ElementKind::triangles;
    /// Per-region kinds (region id → kind), as in the paper's Figure 16(b).
    std::map<int, ElementKind> region_kind;
    /// A merged or patch quad is accepted only if each of its interior angles is
    /// within 90° ± this (the paper's "maximum quadrilateral interior angle range";
    /// Zhu et al.'s acceptable range is ± 45°).
    double max_angle_deviation_deg = 45.0;
    /// If > 0, also require f_Q (eq. (7)) ≤ this. The paper states its limits as
    /// angle ranges ±δ with f_Q ≤ 2δ (radians): ± 45° ↔ f_Q ≤ π/2.
    double max_quality = 0.0;
    /// The limit of the pairs merged in all-quad regions, which are split into four and
    /// smoothed again afterwards (so the limit above does not bound them; max_quality
    /// does not apply). Looser, because every triangle left unpaired becomes three quads
    /// with inner edges of 0.58 h, and a looser limit leaves fewer unpaired; the
    /// smoothing before the split straightens the pairs.
    double split_max_angle_deviation_deg = 75.0;
    /// Improve the greedy matching by augmenting paths (more quads); false = greedy
    /// by best f_Q only.
    bool augment = true;
    /// Longest augmenting path searched, in matched pairs crossed.
    unsigned max_augmenting_depth = 6;
    /// Figure 7(b): four unmatched triangles (one and its three neighbours) become three
    /// quads around a new centroidal node, if those are within the limit.
    bool patches = true;
    /// Re-smoothing after the conversion (the paper smooths mixed meshes twice: after
    /// the triangulation and after the conversion); `smoothing.max_iterations = 0` skips
    /// it. Two passes: the shape passes below do the rest, and more passes of eq. (9)
    /// barely change the quads. Moves below 1 % of the local edge length are not made
    /// (tolerance 10⁻², where the triangle smoothing has 10⁻³): the quads come out as
    /// good, and fewer nodes move.
    SmoothingOptions smoothing{2, 1e-2};
    /// Then this many passes of smooth_mixed_shapes (0 = eq. (9) alone): each node moves
    /// towards the right-angled corner its quads ask for, boundary nodes sliding along
    /// straight segments (`smoothing.slide_boundary`).
    unsigned shape_iterations = 8;
    /// All-quad regions: smooth the merged mesh before the split (far fewer nodes),
    /// then after it only around what the split makes anew: the three quads of
    /// each triangle left over, bisected triangles, midpoints on curves and the four
    /// quads of a quad with a corner outside 90° ± resmooth_angle_deviation_deg.
    /// false = smooth the whole split mesh.
    bool   smooth_before_split          = true;
    double resmooth_angle_deviation_deg = 37.0;
    /// The shape passes (after `smoothing`'s eq. (9) passes) of the smoothing before the
    /// split and of the one after it, at most shape_iterations (0 turns the shape
    /// passes off everywhere). Fewer than shape_iterations: the worst angles and the
    /// edge lengths come out the same, at a slightly higher mean f_Q, for less time.
    unsigned presplit_shape_iterations = 4;
    unsigned resmooth_shape_iterations = 4;
    /// Where a split edge lies on a curve (both ends have the same Mesh::vertex_curve),
    /// the new node is this function of (curve, a, b); empty = the straight midpoint
    /// for convert_to_quads, and the point on the domain's own curve
    /// (curve_midpoints) for Mesher::generate. Hook for the curve projection of the
    /// geometry stage.
    std::function<Point(Index curve, Point a, Point b)> curve_midpoint;

    /// Splitting halves every edge, so the triangles of an all-quad mesh are made at
    /// this multiple of the requested size (edges of the result ≈ h). Applied only when
    /// every region is all-quad; 1 = triangles at h.
    double all_quad_size_factor = 2.0;

    /// The factor the triangulation's size field is multiplied by: all_quad_size_factor
    /// if every region is ElementKind::quads, else 1.
    double triangle_size_factor() const;
    /// The kind of region `region`.
    ElementKind kind_of(int region) const
    {
      const auto it = region_kind.find(region);
      return it == region_kind.end() ? kind : it->second;
    }
    /// True if some region may get quads.
    bool any_quads() const;
  };

  struct QuadReport
  {
    std::size_t n_candidates      = 0; ///< triangle pairs whose quad is within the limit
    std::size_t n_greedy          = 0; ///< pairs matched by the greedy pass
    std::size_t n_augmentations   = 0; ///< augmenting paths applied (each one pair more)
    std::size_t n_merged          = 0; ///< pairs merged into quads (Figure 7(a))
    std::size_t n_patches         = 0; ///< four-triangle patches made three quads (Figure 7(b))
    std::size_t n_split_triangles = 0; ///< triangles split into three quads
    std::size_t n_split_quads     = 0; ///< quads split into four
    std::size_t n_bisected        = 0; ///< triangles of triangle/mixed regions split at an interface
    /// Boundary nodes of curved segments the split could not put on their curve (a
    /// midpoint left on its chord: no convex quads with it on the curve), and the
    /// largest distance to the curve, in the input's units (Mesher::generate fills
    /// them; check_mesh reports such nodes). 0 is what a mesh should have.
    std::size_t     n_midpoints_on_chord = 0;
    double          chord_offset         = 0.0;
    SmoothingReport smoothing;
    double          seconds           = 0.0; ///< the whole conversion, the three stages below included
    double          seconds_matching  = 0.0; ///< candidates and matching
    double          seconds_assembly  = 0.0; ///< quads, patches, splits, neighbours
    double          seconds_smoothing = 0.0; ///< re-smoothing
  };

  /// The quad of eq. (7) and whether it may be used: strictly convex (exact orient2d)
  /// and every interior angle within 90° ± options.max_angle_deviation_deg (and f_Q
  /// within options.max_quality when set). `f` receives f_Q.
  bool acceptable_quad(Point a, Point b, Point c, Point d, const QuadOptions &options, double &f);

  struct Domain;

  /// A QuadOptions::curve_midpoint for the curves of `domain`: the point of curve c
  /// halfway in arc length between a and b (their arc lengths by projection), where
  /// make_higher_order puts midside nodes too. `domain` must outlive the function and
  /// be the one the mesh was made from (Mesher::domain()).
  std::function<Point(Index curve, Point a, Point b)> curve_midpoints(const Domain &domain);

  /// Converts the triangles of `mesh` to quads region by region as `options` say.
  /// Triangles of `ElementKind::triangles` regions stay triangles, except those with an
  /// edge on a split interface edge, which are split into two to four triangles so the
  /// mesh stays conforming. New boundary nodes get vertex_boundary, and boundary edges
  /// are split into two with the same segment and marker; on a curve (both ends with
  /// the same vertex_curve, or one an input point) the new node is
  /// options.curve_midpoint's. Where that makes a quad non-convex, the element's centre
  /// goes to the centroid of its corners and midpoints, else the node slides along the
  /// curve (3/8, 5/8, 1/4, 3/4, 1/8, 7/8 of the way), and only where none of these
  /// helps is the straight midpoint kept (off the curve: the checker reports it).
  /// @pre `mesh` is a linear triangle mesh without quads, `neighbors` valid or empty.
  /// @post `quads` counter-clockwise and strictly convex; `neighbors` of the remaining
  /// triangles valid among triangles (invalid_index across a triangle–quad edge too);
  /// `constrained_edge` and regions consistent. `progress` gets the fraction done after
  /// the matching, the assembly and during the re-smoothing.
  QuadReport convert_to_quads(Mesh &mesh, const QuadOptions &options, const StageProgress &progress = {});
  /// As above, with the domain the mesh was made from (its segment numbering in
  /// Mesh::boundary_edges, its curves in Mesh::vertex_curve): a split boundary edge
  /// takes its curve from its segment (Domain::segments[s].curve) rather than from its
  /// ends, which cannot name it where a curved segment is a single edge between two
  /// input points (an input point names at most one of its curves); its midpoint then
  /// goes on that curve too.
  QuadReport convert_to_quads(Mesh &mesh, const QuadOptions &options, const Domain &domain,
                              const StageProgress &progress = {});
} // namespace afd
