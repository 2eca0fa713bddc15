/// @file mesher.h
/// The whole pipeline of the paper's Figure 1 for one domain: size field → boundary
/// nodes → interior nodes (advancing front) → constrained Delaunay triangulation →
/// smoothing → quality. A Mesher is built once per domain (validation and set-up) and
/// can generate many meshes from different size fields: the adaptive remeshing loop.
#pragma once

#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>
#include <afd/pipeline/quality.h>
#include <afd/pipeline/smoothing.h>
#include <afd/quads/quads.h>
#include <afd/sizing/size_field.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace afd
{
  class Triangulation;
  struct BoundaryNodes;

  struct FrontOptions
  {
    /// A candidate closer than spacing·h to an interior node is merged with it
    /// (moved to the average position); closer than spacing·h to a boundary node or
    /// boundary segment, it is discarded (§3.3).
    double spacing = 0.75;
    /// How far a merged node moves towards the candidate: 0.5 is the paper's average
    /// position (§3.3); 0 (the default) keeps the node where it is. Averaging perturbs
    /// every lattice node a little, the perturbations add up layer after layer and the
    /// rows of a uniform field melt after ~15 layers (unit square at 40k triangles:
    /// mean f_T 0.153 with 0.5, 0.030 with 0).
    double merge_move = 0.0;
    /// Where the candidate goes on the bisector of AB. false: eq. (5), the triangle
    /// whose circumscribed circle has the paper's diameter h. true (the default): the
    /// isosceles triangle whose two new edges have length h (at most a right angle at
    /// the candidate). Equal for |AB| = h; they differ in how an error in |AB| moves
    /// the candidate: with eq. (5) a longer AB gives a lower apex (∂d/∂|AB| ≈ −0.89),
    /// which makes the row-by-row growth of a uniform front unstable — a zig-zag
    /// perturbation grows by ≈ 1.75 per layer, so round-off becomes visible after ~50
    /// layers and the lattice melts in the middle of large domains; with equal legs
    /// (∂d/∂|AB| = −1/(2√3)) the linearised growth factor is exactly 1.
    bool equal_legs = true;
    /// Iteration budget: front segments processed at most this many times the
    /// estimated node count (BudgetError beyond).
    double budget_factor = 50.0;
    /// Where input vertices make boundary pieces shorter than h, the size grows away
    /// from them at this rate (|∇h| ≤ boundary_growth); see boundary_size.h.
    double boundary_growth = 0.3;
  };

  struct MeshOptions
  {
    FrontOptions     front;
    SmoothingOptions smoothing;
    /// Refuse size fields that would make more triangles than this (0 = no limit);
    /// the estimate is in the error message.
    std::size_t max_elements = 0;
    /// Stage 7 (§5): quadrilaterals per region (default: triangles only).
    QuadOptions quads;
    /// Quality improvement: while triangles with a smallest angle below min_angle_deg
    /// remain (away from input angles and narrow passages, where the boundary nodes
    /// decide), the free nodes that make them are merged or removed and the nodes are
    /// triangulated and smoothed again, at most this many times.
    unsigned improvement_rounds = 3;
    double   min_angle_deg      = 30.0;
    /// Merge input points closer than this (relative to the bounding-box diagonal)
    /// instead of rejecting them; 0 = merge exact duplicates only when asked.
    bool   merge_duplicates    = false;
    double duplicate_tolerance = 1e-12;
    /// The other repairs of validation (ValidationOptions in validate.h), each off by
    /// default and reported in MeshResult::repairs: drop zero-length segments, split
    /// segments at input points on their interior, merge overlapping collinear
    /// segments, split crossing interior constraints at their crossing.
    bool drop_zero_length = false;
    bool split_on_segment = false;
    bool merge_overlaps   = false;
    bool split_crossings  = false;
    /// Progress on stderr: stage name and percentage.
    std::function<void(const std::string &stage, double fraction)> progress;
  };

  /// Seconds spent in each stage.
  struct StageTimes
  {
    double validation = 0, boundary_nodes = 0, boundary_triangulation = 0, interior_nodes = 0,
           triangulation = 0, smoothing = 0, improvement = 0, quality = 0, total = 0;
    double quads = 0; ///< conversion to quadrilaterals, its re-smoothing included
  };

  struct MeshResult
  {
    Mesh            mesh;
    StageTimes      times;
    QualityReport   quality;
    SizeConformity  conformity;
    SmoothingReport smoothing;
    QuadReport      quads; ///< the conversion to quadrilaterals (empty for triangles)
    std::size_t     n_boundary_nodes = 0;
    std::size_t     n_interior_nodes = 0;
    /// Free nodes merged or removed by the quality improvement.
    std::size_t n_improved_nodes = 0;
    /// Area of the meshed domain from the boundary triangulation (the mesh's total
    /// area must equal it).
    double              domain_area = 0.0;
    std::vector<Repair> repairs;
  };

  /// The similarity the pipeline runs in. Before meshing, the domain is translated,
  /// scaled by a power of two and turned by a multiple of 90°, all exact in floating
  /// point, into a canonical frame:
  /// \f$x_c = R^{k}\,2^{-e}(x - o)\f$ with \f$R\f$ the quarter turn
  /// \f$(x, y) \mapsto (-y, x)\f$; the mesh is made there and mapped back. So the mesh
  /// of a translated, scaled (by \f$2^{j}\f$) or quarter-turned input is the map of the
  /// mesh, and every tolerance of the pipeline is relative to a unit-sized domain.
  ///
  /// - \f$e\f$: the exponent of the bounding box's larger side (canonical
  ///   coordinates in \f$[-1, 1)\f$).
  /// - \f$o\f$: the bounding-box centre, per axis, when subtracting it is exact for
  ///   every input point and curve parameter (dyadic inputs, and any input far from
  ///   the origin compared with its size, by Sterbenz's lemma); 0 on an axis where it
  ///   is not, so the canonical domain is always the input up to rounding-free maps.
  /// - \f$k\f$: the quarter turn whose image of the domain comes last in a fixed
  ///   order (points sorted by y then x, then segments, compared lexicographically),
  ///   so any quarter turn of an input gives the same canonical domain. For inputs
  ///   symmetric under a quarter turn the choice is the smallest such k (the mesh is
  ///   then invariant only up to that symmetry).
  ///
  /// In the canonical frame the points are also renumbered in lexicographic order,
  /// segments run from the lower to the higher id and are sorted, loops start at their
  /// lowest id and are sorted, and seeds are sorted: the pipeline never sees the input
  /// order, so permuting the input's points, segments or loops, or starting a loop at
  /// another vertex, gives the same mesh.
  struct CoordinateFrame
  {
    Point origin{0.0, 0.0};
    int   exponent      = 0;
    int   quarter_turns = 0; ///< k in 0..3

    /// Input coordinates → canonical (exact when the frame's translation is).
    Point to_canonical(Point p) const;
    /// Canonical coordinates → input (rounded once, by the translation).
    Point to_input(Point q) const;
    /// Lengths scale by 2^-exponent.
    double length_to_canonical(double l) const { return std::ldexp(l, -exponent); }
    double length_to_input(double l) const { return std::ldexp(l, exponent); }
  };

  class Mesher
  {
  public:
    /// Validates the domain (throws an InputError subclass naming what and where).
    explicit Mesher(Domain domain, MeshOptions options = {});

    /// Meshes the domain for the size field `size`. Can be called again with another
    /// size field (remeshing) on the same Mesher.
    MeshResult generate(const SizeField &size) const;

    const Domain      &domain() const { return domain_; }
    const MeshOptions &options() const { return options_; }
    /// What validation repaired (when repairs were requested).
    const std::vector<Repair> &repairs() const { return repairs_; }
    /// The canonical frame the pipeline runs in.
    const CoordinateFrame &frame() const { return frame_; }

  private:
    Triangulation boundary_triangulation(const BoundaryNodes &bn, std::vector<VertexId> &ids) const;
    std::size_t remove_bad_nodes(const Mesh &mesh, double min_angle_deg, std::vector<Point> &interior) const;

    Domain              domain_;
    MeshOptions         options_;
    std::vector<Repair> repairs_;
    double              validation_seconds_ = 0.0;
    std::vector<int>    tag_marker_; ///< marker of each canonical segment (constraint tag)

    // The canonical domain (CoordinateFrame) and how its items map to domain_'s.
    void make_canonical();
    void map_to_input(Mesh &mesh) const;

    CoordinateFrame        frame_;
    Domain                 canonical_;
    std::vector<VertexId>  canonical_of_point_; ///< domain_ point → canonical point
    std::vector<SegmentId> input_segment_;      ///< canonical segment → domain_ segment
    std::vector<bool>      segment_reversed_;   ///< canonical segment runs b → a of its input
    std::vector<Index>     input_curve_;        ///< canonical curve → domain_ curve
    std::vector<Index>     input_region_seed_;  ///< canonical region seed → domain_ seed
  };
} // namespace afd
