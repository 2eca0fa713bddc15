// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file conversion.h
/// The internals of convert_to_quads (stage 7 of the pipeline), shared by the files of
/// the quads room: quads.cpp (the driver, the preparation, the smoothing and the
/// write-back), matching.cpp (candidates and matching), assembly.cpp (merged pairs and
/// patches) and split.cpp (the split of all-quad regions).
#pragma once

#include <afd/core/timer.h>
#include <afd/quads/quads.h>

#include <cstdint>
#include <vector>

namespace afd::detail
{
  constexpr double pi = 3.14159265358979323846;

  /// The interior-angle limit of a quad: every angle within 90° ± `rad`.
  struct AngleLimit
  {
    double rad = pi / 4, tan = 1.0;
    explicit AngleLimit(double radians);
  };

  /// The quad abcd is strictly convex (exact orient2d where the floating cross product
  /// is near round-off), every interior angle θ is within 90° ± limit (tested as
  /// |cos θ| ≤ tan(limit) sin θ, no trigonometry) and, if max_quality > 0, f_Q ≤
  /// max_quality; f receives f_Q (eq. (7)) of the deviations |90° − θ| = atan(|u·w| /
  /// (u × w)), by std::atan if `exact`, else by a polynomial arctangent (not computed if
  /// f is null and max_quality ≤ 0).
  bool quad_within(Point a, Point b, Point c, Point d, const AngleLimit &limit, double max_quality,
                   bool exact, double *f);

  /// The slot (3t + k) of triangle u whose edge joins a and b, or invalid_index.
  Index twin_slot(const Mesh &mesh, TriangleId u, VertexId a, VertexId b);

  /// One run of convert_to_quads: the arrays its phases hand on to each other, and the
  /// phases, in the order the driver calls them.
  struct QuadConversion
  {
    Mesh              &mesh;
    const QuadOptions &options;
    /// The domain the mesh was made from (its segments' curves), or null.
    const Domain     *domain = nullptr;
    QuadReport        report;
    Clock::time_point start = Clock::now();

    std::size_t n_t = 0;
    /// The mesh had constrained_edge (without it, an interface edge is known by its
    /// boundary edge only).
    bool constraints_known = false;
    bool has_curves        = false;

    /// The kind of each triangle's region.
    std::vector<ElementKind> kind;
    /// split[3t+k]: edge k of t gets a midpoint (an edge of an all-quad element).
    std::vector<std::uint8_t> split;
    bool                      any_split = false;
    /// The regions of kind mixed, sorted.
    std::vector<int> mixed_regions;
    /// Triangles outside all-quad regions with a split edge: split into triangles
    /// later, never merged.
    std::vector<std::uint8_t> interface;

    /// Mixed regions keep their quads as merged: the user's limit. All-quad regions
    /// smooth them and split them into four, and a triangle left over costs three quads
    /// with short inner edges, so they merge within the looser split limit.
    AngleLimit mixed_limit, split_limit;
    /// A quad with a corner outside 90° ± this after the smoothing before the split gets
    /// its four quads smoothed again after it.
    AngleLimit resmooth_limit;

    /// Bit k of cand_edges[t]: edge k of t is a candidate (its partner the neighbour
    /// there). A byte a triangle, where a partner a slot would take twelve.
    std::vector<std::uint8_t> cand_edges;
    /// The matched partner of each triangle, or invalid_index.
    std::vector<TriangleId> mate;
    /// One Index a triangle edge slot of scratch: the sort's buffer in the matching, the
    /// midpoints' slots in the split (fresh pages are dear).
    std::vector<Index> scratch;
    Clock::time_point  matched;

    /// The merged mesh: quads from pairs and patches, and which triangles they used.
    std::vector<VertexId>     new_quads;
    std::vector<int>          new_quad_region;
    std::vector<std::uint8_t> used;
    /// With a split, one triangle edge slot a quad, from which the split finds the slots
    /// of its edges (where the midpoints are looked up): a pair's shared edge in its
    /// lower triangle t (3t + k), a patch quad's in its outer triangle.
    std::vector<Index> quad_slots;

    /// The merged mesh is smoothed before the split.
    bool   presmooth            = false;
    double seconds_presmoothing = 0.0;
    /// Nodes of the merged mesh around which the split makes something anew, and the
    /// elements of the new mesh made from a merged element with such a corner.
    std::vector<std::uint8_t> near;
    std::vector<Index>        region_quads, region_triangles;

    /// The triangles of the new mesh.
    std::vector<VertexId> new_triangles;
    std::vector<int>      new_triangle_region;
    Clock::time_point     assembled;

    QuadConversion(Mesh &mesh_in, const QuadOptions &options_in);

    /// Neighbours, constraint flags, regions, vertex flags and curves sized to the mesh.
    void prepare_mesh();
    /// The kinds of the triangles, the edges that get a midpoint and the interface
    /// triangles.
    void classify_triangles();
    /// A triangle that may be merged: in a mixed or all-quad region, not at an interface.
    bool mergeable(TriangleId t) const { return kind[t] != ElementKind::triangles && !interface[t]; }
    /// The quad of a pair or patch is within the limit of its region's kind `k`; f
    /// receives f_Q (polynomial arctangent).
    bool acceptable(ElementKind k, Point a, Point b, Point c, Point d, double &f) const;
    /// The quad (a, d, b, c) of t = (a, b, c) and its neighbour u across edge k = a→b
    /// with apex d, into q. @return u's slot of the shared edge.
    Index quad_of(TriangleId t, Index k, TriangleId u, VertexId q[4]) const;

    /// options.smoothing with the limits of the mixed regions' quads (the merge's
    /// max_angle_deviation_deg and max_quality), which the re-smoothing keeps.
    SmoothingOptions limited_smoothing() const;

    /// Candidates and matching (matching.cpp): greedy by best f_Q, then augmenting paths.
    void match();
    /// Quads from the matched pairs, Figure 7(a) (assembly.cpp).
    void merge_pairs();
    /// Figure 7(b): four free triangles into three quads (assembly.cpp).
    void make_patches();
    /// The merged mesh smoothed before the split, with all-quad regions.
    void smooth_before_split();
    /// The nodes around which the split makes something anew (split.cpp).
    void mark_near_nodes();
    /// The triangles left over, as they are (no split).
    void keep_triangles();
    /// All-quad elements into quads through midpoints and centroids, interface
    /// triangles bisected, boundary edges split (split.cpp).
    void split_elements();
    /// The new elements into the mesh, constraint flags and neighbours rebuilt.
    void write_back();
    /// §5: the mixed mesh smoothed again (where it was smoothed before the split, only
    /// what the split made anew).
    void resmooth();
  };
} // namespace afd::detail
