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

#include <afd/types.h>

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
    std::vector<Point>      points;
    std::vector<Segment>    segments;
    std::vector<Loop>       loops;
    std::vector<Point>      hole_seeds;
    std::vector<RegionSeed> region_seeds;
    FillRule                fill_rule = FillRule::loops;

    /// Provenance for error messages: the file, and for each segment the loop it came
    /// from (-1 for interior constraints) and its index in that loop (or in the list of
    /// constraints), and for each point the input line (-1 if unknown).
    std::string      source;
    std::vector<int> segment_loop;
    std::vector<int> segment_index;
    std::vector<int> point_line;

    BoundingBox bounding_box() const;
    /// Signed area of loop `l` (positive when counter-clockwise).
    double loop_signed_area(std::size_t l) const;
    /// Area of the meshed domain computed from the loops (regions minus holes, with
    /// nesting): the value a mesh's total area must equal. Only meaningful for
    /// FillRule::loops and FillRule::even_odd domains made of closed loops.
    double area_from_loops() const;
  };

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
    int add_loop(const std::vector<Point> &points,
                 LoopKind                  kind,
                 int                       region_id,
                 const std::vector<int>   &markers = {},
                 int                       line    = -1);

    /// Adds an open polyline of interior constraint segments.
    void add_polyline(const std::vector<Point> &points, int marker = 0, int line = -1);

    /// Adds one segment between existing points (for PSLG inputs such as .poly).
    /// `index` is its number in the input, for messages.
    void add_segment(VertexId a, VertexId b, int marker, int index);

    void add_hole_seed(Point p) { domain_.hole_seeds.push_back(p); }
    void add_region_seed(Point p, int region_id) { domain_.region_seeds.push_back({p, region_id}); }
    void set_fill_rule(FillRule rule) { domain_.fill_rule = rule; }

    const std::vector<Repair> &repairs() const { return repairs_; }
    Domain                     build();

  private:
    void add_segment_from(VertexId a, VertexId b, int marker, int loop, int index);

    Domain                                         domain_;
    std::map<std::pair<double, double>, VertexId>  point_index_;
    std::map<std::pair<VertexId, VertexId>, Index> segment_index_;
    std::vector<Repair>                            repairs_;
    int                                            n_constraints_ = 0;
    int                                            n_constraint_segments_ = 0;
  };
} // namespace afd
