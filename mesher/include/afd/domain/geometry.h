// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file geometry.h
/// The domain to be meshed (the paper's §2: Ω = ∪ Ω_i with boundary Γ = Γ_out ∪ Γ_int).
///
/// Specificities of this implementation: the domain is held as a planar straight-line
/// graph (points and segments) plus the information that says which parts of the
/// plane are meshed and with which region id. Outer loops, holes, interfaces between
/// sub-domains and interior constraints are all segments; a segment shared by two
/// sub-domains is stored once, so it is discretised once and both regions conform
/// (§3.2). Loop orientation is normalised rather than rejected: the mesher never
/// relies on it (fronts are oriented from the triangulation of the boundary nodes).
#pragma once

#include <afd/core/types.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace afd
{
  /// An input segment between two domain points. `marker` is the boundary id users
  /// attach boundary conditions to (Triangle's segment marker, Gmsh's physical group).
  struct Segment
  {
    VertexId a      = invalid_index;
    VertexId b      = invalid_index;
    int      marker = 0;
    /// The curve the segment follows (Domain::curves index, parametrised from a to b),
    /// or invalid_index for a straight segment.
    Index curve = invalid_index;
  };

  /// A curved segment's geometry: a circular arc or a centripetal Catmull–Rom spline
  /// through given points. Both run from the segment's a to its b and are
  /// parametrised by arc length s ∈ [0, length()], so that the boundary nodes of
  /// eqs. (3)–(4) can be marched along the true curve.
  ///
  /// The arc length of a spline is integrated with Gauss–Legendre quadrature on a
  /// table of sub-intervals and inverted with Newton steps: a point at arc length s is
  /// on the curve to rounding (the parametric formula is evaluated), its s to ~1e-12
  /// relative.
  class Curve
  {
  public:
    enum class Kind : std::uint8_t
    {
      arc,        ///< circular arc about a centre
      catmull_rom ///< centripetal Catmull–Rom spline (C¹) through the points
    };

    /// The arc from `a` to `b` about `centre`, counter-clockwise if `ccw`. The radius
    /// is |a − centre|; throws InputError when |b − centre| differs from it by more
    /// than 1e-9 relative.
    static Curve arc(Point a, Point b, Point centre, bool ccw);
    /// The arc from `a` through `via` to `b` (three distinct, non-collinear points).
    static Curve arc_through(Point a, Point via, Point b);
    /// The spline through a, the `inner` points in order, and b.
    static Curve catmull_rom(Point a, const std::vector<Point> &inner, Point b);

    Kind   kind() const { return kind_; }
    double length() const { return length_; }
    /// The point at arc length s from the start (s clamped to [0, length()]).
    Point point_at(double s) const;
    /// Unit tangent at arc length s (direction of increasing s).
    Point tangent_at(double s) const;
    /// Arc length of the curve point nearest to p.
    double project(Point p) const;
    /// Distance from p to the curve.
    double distance_to(Point p) const { return distance(p, point_at(project(p))); }
    /// Points along the curve, start and end included, such that no chord is further
    /// than `tolerance` from the curve (at least `min_pieces` chords). The inside and
    /// crossing tests of curved domains run on this refinement.
    std::vector<Point> polyline(double tolerance, std::size_t min_pieces = 8) const;
    /// The same curve run from its end to its start.
    Curve reversed() const;
    /// Exact signed area between the curve and its chord (positive when the curve
    /// bulges to the right of the chord start→end, i.e. adds area to a
    /// counter-clockwise loop that runs along it).
    double bulge_area() const;

    /// Arc parameters (kind arc): centre, radius, start angle and signed sweep (rad).
    Point  centre() const { return centre_; }
    double radius() const { return radius_; }
    double start_angle() const { return angle0_; }
    double sweep() const { return sweep_; }
    /// Spline through points (kind catmull_rom), first and last included.
    const std::vector<Point> &through() const { return through_; }

  private:
    void build_spline_tables();
    // Spline span i at local parameter u ∈ [0,1]: cubic Hermite form.
    Point  span_point(std::size_t i, double u) const;
    Point  span_derivative(std::size_t i, double u) const;
    double span_length(std::size_t i, double u0, double u1) const;
    // Spline: span and local parameter of arc length s.
    void locate(double s, std::size_t &span, double &u) const;

    Kind                kind_ = Kind::arc;
    Point               centre_;
    double              radius_ = 0.0, angle0_ = 0.0, sweep_ = 0.0;
    std::vector<Point>  through_;
    std::vector<Point>  tangent_a_, tangent_b_; ///< Hermite end tangents of each span
    std::vector<double> table_s_;               ///< arc length at the table's sub-interval ends
    std::size_t         table_per_span_ = 16;
    double              length_         = 0.0;
  };

  enum class LoopKind : std::uint8_t
  {
    region, ///< encloses (part of) a sub-domain with id `region_id`
    hole    ///< encloses a part of the plane that is not meshed
  };

  /// A closed loop of domain points, as the user gave it (kept for classification and
  /// for error messages that name the loop).
  struct Loop
  {
    std::vector<VertexId> vertices; ///< closed implicitly: last connects to first
    LoopKind              kind      = LoopKind::region;
    int                   region_id = 0;
  };

  /// A point that marks a connected part of the domain (Triangle's regional attribute).
  struct RegionSeed
  {
    Point point;
    int   region_id = 0;
  };

  /// How the parts of the plane cut out by the segments are classified.
  enum class FillRule : std::uint8_t
  {
    /// By the loops: a part belongs to the innermost loop that contains it (a hole
    /// loop removes it, a region loop gives it that loop's id); outside every loop it
    /// is not meshed. Seeds, if any, override.
    loops,
    /// Even–odd over closed loops: a part is meshed when it is separated from the
    /// exterior by an odd number of segments (the usual reading of a bare PSLG).
    even_odd,
    /// Triangle's default for .poly files: everything not connected to the exterior
    /// without crossing a segment is meshed; holes and regions come from seeds.
    exterior
  };

  struct Domain
  {
    /// The input points; segments and loops index them.
    std::vector<Point> points;
    /// Every boundary and constraint segment, straight or curved.
    std::vector<Segment> segments;
    /// Geometry of curved segments (Segment::curve indexes it); empty for
    /// straight-line domains.
    std::vector<Curve> curves;
    /// Closed loops of points: region boundaries and holes.
    std::vector<Loop> loops;
    /// Which parts the loops and seeds make the domain.
    FillRule fill_rule = FillRule::loops;
    /// Points inside holes (the part around each is not meshed).
    std::vector<Point> hole_seeds;
    /// Points that give the part around each its region id.
    std::vector<RegionSeed> region_seeds;

    /// Provenance for error messages: the file, and for each segment the loop it came
    /// from (-1 for interior constraints) and its index in that loop (or in the list of
    /// constraints), and for each point the input line (-1 if unknown).
    std::string      source;
    std::vector<int> segment_loop;
    std::vector<int> segment_index;
    std::vector<int> point_line;
    /// Filled by validate_domain when repairs are requested (they split, merge and
    /// drop segments, so the numbering changes): for each segment, the segments of the
    /// domain as given (the DomainBuilder's ids) that it is a piece of, sorted; two
    /// when an overlap kept one piece for both. Empty: each segment is its own origin.
    /// What refers to segments by id (stage outlines) goes through it (segments_from).
    std::vector<std::vector<SegmentId>> segment_origins;

    /// The segments that are pieces of the given ones (ids of the domain as given,
    /// see segment_origins), in increasing order.
    std::vector<SegmentId> segments_from(const std::vector<SegmentId> &given) const;

    BoundingBox bounding_box() const;
    /// Signed area of loop `l` (positive when counter-clockwise).
    double loop_signed_area(std::size_t l) const;
    /// Area of the meshed domain computed from the loops (regions minus holes, with
    /// nesting): the value a mesh's total area must equal. Only meaningful for
    /// FillRule::loops and FillRule::even_odd domains made of closed loops.
    double area_from_loops() const;

    /// The point of segment s at arc length `s_along` from its a (along the curve when
    /// curved), s_along clamped to [0, segment_length(s)].
    Point segment_point(SegmentId s, double s_along) const;
    /// Length of segment s along its curve (chord length when straight).
    double segment_length(SegmentId s) const;
    /// Loop l as a polygon, curved segments replaced by their polyline refinement
    /// (Curve::polyline with `tolerance`, relative to the bounding-box diagonal).
    std::vector<Point> loop_polygon(std::size_t l, double tolerance = 1e-4) const;
    /// Exact area of the meshed domain for FillRule::loops with curved segments: as
    /// area_from_loops, each loop's area corrected by the bulges of its curves.
    double curved_area_from_loops() const;
    /// The domain with every curved segment replaced by its polyline refinement
    /// (straight segments carrying the curve's marker and provenance): what the
    /// crossing tests of validation run on.
    Domain refined(double tolerance = 1e-4) const;
  };

  /// One piece of a loop or polyline given to DomainBuilder::add_curved_loop: from
  /// this point to the next, straight when `curve` is empty.
  struct CurvedPiece
  {
    Point              start;
    std::vector<Curve> curve; ///< zero or one curve, from `start` to the next piece's start
    int                marker = 0;
  };

  /// Where a point is with respect to a closed loop of the domain.
  enum class LoopSide
  {
    outside,
    inside,
    on
  };

  /// Crossing number (A.2) with the exact orient2d deciding the side of each edge
  /// (half-open rule on y, so a vertex on the ray counts once); points on the loop
  /// are reported as `on`.
  LoopSide locate_in_loop(const Domain &domain, const Loop &loop, Point p);
  /// The same test against a closed polygon given by its corners (the last joins the
  /// first): the chord polygon of a curved loop, or any point sequence.
  LoopSide locate_in_loop(const std::vector<Point> &polygon, Point p);

  /// A repair or normalisation the builder applied, reported to the user.
  struct Repair
  {
    std::string what;
  };

  /// Builds a Domain from loops and polylines given by coordinates: merges points
  /// with identical coordinates (shared boundaries of sub-domains), stores a segment
  /// shared by two loops once, normalises loop orientation (outer/region loops
  /// counter-clockwise, holes clockwise, as §2 asks) and records what it did.
  class DomainBuilder
  {
  public:
    explicit DomainBuilder(std::string source = {});

    /// Adds the point (or finds the one with the same coordinates) and returns its id.
    VertexId add_point(Point p, int line = -1);

    /// Adds a closed loop through `points` (not repeated at the end; a repeated
    /// first point at the end is dropped). `markers` holds one marker per segment
    /// (segment i joins point i and i+1), or one for all, or none (marker 0).
    /// Returns the loop index.
    int add_loop(const std::vector<Point> &points, LoopKind kind, int region_id,
                 const std::vector<int> &markers = {}, int line = -1);

    /// Adds an open polyline of interior constraint segments.
    void add_polyline(const std::vector<Point> &points, int marker = 0, int line = -1);

    /// Adds one segment between existing points (for PSLG inputs such as .poly).
    /// `index` is its number in the input, for messages.
    void add_segment(VertexId a, VertexId b, int marker, int index);

    /// As add_loop, with curved pieces (closed: the last piece runs back to the first
    /// start). A segment shared with an earlier loop must follow the same curve.
    int add_curved_loop(const std::vector<CurvedPiece> &pieces, LoopKind kind, int region_id, int line = -1);
    /// An interior constraint (open, or closed when `closed`) made of curved pieces;
    /// returns the segment ids, in order. Stage outlines are closed ones.
    std::vector<SegmentId> add_curved_polyline(const std::vector<CurvedPiece> &pieces, bool closed,
                                               int line = -1);

    void add_hole_seed(Point p) { domain_.hole_seeds.push_back(p); }
    void add_region_seed(Point p, int region_id) { domain_.region_seeds.push_back({p, region_id}); }
    void set_fill_rule(FillRule rule) { domain_.fill_rule = rule; }

    const std::vector<Repair> &repairs() const { return repairs_; }
    Domain                     build();

  private:
    SegmentId add_segment_from(VertexId a, VertexId b, int marker, int loop, int index,
                               const Curve *curve = nullptr, int line = -1);

    Domain                                         domain_;
    std::map<std::pair<double, double>, VertexId>  point_index_;
    std::map<std::pair<VertexId, VertexId>, Index> segment_index_;
    std::vector<Repair>                            repairs_;
    int                                            n_constraints_         = 0;
    int                                            n_constraint_segments_ = 0;
  };
} // namespace afd
