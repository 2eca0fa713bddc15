// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file analysis.h
/// From a mesh to an analysis model (§2, §7 of the paper): materials with element type
/// and order per region, boundary conditions and loads given on the geometry and
/// interpolated onto the mesh, initial stresses, and excavation/construction stages.
///
/// The geometry-side description (AnalysisInput) comes from the JSON input; after
/// meshing, make_higher_order adds midside nodes (on the true curve for curved
/// segments), compute_stage_sets finds the elements of each stage, and
/// interpolate_analysis turns fixities into nodal constraints, distributed loads into
/// consistent nodal forces (their sum equals the integral of the load), point loads
/// into nodal forces and stresses into element and integration-point values.
#pragma once

#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace afd
{
  /// Bits of a fixity's components.
  enum FixComponent : std::uint8_t
  {
    fix_x = 1,
    fix_y = 2
  };

  /// A material: the element type and order of a region, and properties passed on to
  /// the solver unread.
  struct MaterialSpec
  {
    int         region = 0;
    std::string name;
    int         order           = 1;    ///< 1: 3-node triangles, 2: 6-node (quads: 4 / 8)
    std::string properties_json = "{}"; ///< the input's "properties" object, verbatim
    /// For geostatic stress from the materials (InitialStressSpec::from_materials): the
    /// unit weight above the water table, the saturated one below it (none = the same),
    /// and K0 = σ'_h / σ'_v.
    std::optional<double> unit_weight = std::nullopt, unit_weight_saturated = std::nullopt, k0 = std::nullopt;
  };

  /// A prescribed displacement on all nodes of the segments with `marker`, or on the
  /// node nearest `point`.
  struct FixitySpec
  {
    int                  marker = 0;
    std::optional<Point> point;
    std::uint8_t         components = fix_x | fix_y;
    Point                value; ///< prescribed value of each fixed component
  };

  /// A distributed load on the segments with `marker` (force per unit length of the
  /// curve, global x/y components, varying linearly with arc length from each
  /// segment's a to its b), or a point load at `point`.
  ///
  /// A distributed load may also act normal to the segments: a pressure (force per unit
  /// length, linear in arc length from a to b, as the traction) and a hydrostatic
  /// pressure γ_w · (level − y) below a water level (zero above it). Both push into the
  /// elements on the mesh's boundary (a surcharge, water in a hole or on a wall), and on
  /// a segment with elements on both sides towards the left of its direction a → b (the
  /// order its points were given in). They add to the traction.
  struct LoadSpec
  {
    int                  marker = 0;
    std::optional<Point> point;
    Point                traction_start, traction_end;             ///< distributed: at a and at b
    Point                force;                                    ///< point load
    double               pressure_start = 0.0, pressure_end = 0.0; ///< normal, at a and at b
    /// Hydrostatic pressure: the unit weight of the water (0 = none) and the water level.
    double water_unit_weight = 0.0, water_level = 0.0;

    /// The pressure (normal) at p, arc length `s` of `length` from the segment's a.
    double pressure_at(Point p, double s, double length) const;
  };

  /// A profile z(x) over a range of x: a horizontal level, or a polyline with x
  /// non-decreasing (two points at one x make a vertical step; at the step's x the
  /// value on its right holds). Beyond its ends it keeps its end values.
  struct Profile
  {
    std::vector<Point> points; ///< one point = a level at points[0].y
    double             at(double x) const;
    /// The value just left of x (differs from at(x) only at a step).
    double left_of(double x) const;
  };

  /// Initial stress, compression negative, σ_xy = 0 for geostatic stress:
  /// - geostatic: σ_v = −Σ γ_i Δz_i over horizontal layers below one flat `surface`,
  ///   σ_h = K0 σ_v with the K0 of the layer at the point;
  /// - geostatic with `from_materials`: σ_v = −Σ γ_i Δz_i through the materials of
  ///   the mesh above the point up to the ground (the top of the mesh, or `ground`),
  ///   with each material's unit weight (saturated below the water table), and
  ///   effective stresses σ' = σ + u (u the pore pressure, positive), σ'_h = K0 σ'_v,
  ///   σ_h = σ'_h − u (InitialStressField evaluates it; it needs the mesh);
  /// - points: scattered values interpolated by eq. (1) over the `n_nearest` nearest
  ///   (NearestPointWeights, as the density field interpolates h).
  struct InitialStressSpec
  {
    struct Layer
    {
      double top = 0.0, gamma = 0.0, k0 = 1.0;
    };
    enum class Kind : std::uint8_t
    {
      none,
      geostatic,
      points
    } kind                     = Kind::none;
    double             surface = 0.0;
    std::vector<Layer> layers; ///< sorted by decreasing top; the last extends downwards
    /// Scattered stresses: x, y, σ_xx, σ_yy, σ_xy.
    std::vector<std::array<double, 5>> points;
    /// Number of nearest points of eq. (1) for `points` (the paper's 4).
    unsigned n_nearest = 4;

    /// Geostatic from the materials' unit weights and K0 (layers and surface unused).
    bool from_materials = false;
    /// The ground surface (from_materials): none = the top of the mesh above each point.
    std::optional<Profile> ground;
    /// The water table (from_materials): none = dry.
    std::optional<Profile> water_table;
    double                 water_unit_weight = 0.0; ///< γ_w, with the water table

    /// σ_xx, σ_yy, σ_xy at p for horizontal layers and for scattered points (which
    /// builds the search tree of eq. (1) on each call: for many points build an
    /// InitialStressField once). @throws ContractError for from_materials, which
    /// needs the mesh (InitialStressField).
    std::array<double, 3> at(Point p) const;
  };

  /// A stage domain: a closed outline whose segments are mesh constraints.
  struct StageSpec
  {
    enum class Action : std::uint8_t
    {
      excavate, ///< the stage removes the elements inside
      construct ///< the stage adds them
    };
    std::string            name;
    Action                 action = Action::excavate;
    std::vector<SegmentId> segments; ///< the outline (Domain::segments)
    /// Construct stages: the material (a MaterialSpec::region) of the elements the
    /// stage adds, e.g. a lining built where ground was excavated; none = the region
    /// the elements lie in.
    std::optional<int> material;
  };

  struct AnalysisInput
  {
    std::vector<MaterialSpec> materials;
    std::vector<FixitySpec>   fixities;
    std::vector<LoadSpec>     loads;
    InitialStressSpec         initial_stress;
    std::vector<StageSpec>    stages;
    /// Element order of the regions no material names (afdmesh --order sets it and
    /// every material's order).
    int default_order = 1;

    bool empty() const
    {
      return materials.empty() && fixities.empty() && loads.empty() && stages.empty() &&
             initial_stress.kind == InitialStressSpec::Kind::none;
    }
    /// Element order of a region: its material's, else default_order.
    int order_of(int region) const;
  };

  /// Arc length from segment s's a to p, a point on the segment (projection onto the
  /// curve when curved); exactly 0 and the length at its end points.
  double arc_length_on_segment(const Domain &domain, SegmentId s, Point p);

  /// Adds midside nodes to the triangles (and quads) of the regions whose order is 2:
  /// fills Mesh::triangle_midside / element_order (quad_midside / quad_order /
  /// quad_centre). A midside node on a curved segment is put on the curve at the
  /// arc-length midpoint of the edge's ends; on a straight one at the midpoint.
  /// A linear element next to a quadratic one becomes a transition element: its order
  /// stays 1 and it takes the neighbour's midside node on each shared edge (Bathe's
  /// variable-number-of-nodes elements: 4- or 5-node triangles, 5- to 7-node quads;
  /// is_transition_triangle / is_transition_quad).
  /// @post Every new node is shared by all the elements of its edge (conforming).
  void make_higher_order(Mesh &mesh, const Domain &domain, const AnalysisInput &input);

  /// Triangle t (quad q) is a transition element: order 1 with a midside node on at
  /// least one edge (make_higher_order).
  bool is_transition_triangle(const Mesh &mesh, std::size_t t);
  bool is_transition_quad(const Mesh &mesh, std::size_t q);

  /// The elements and nodes of one stage, numbered as in the mesh.
  struct StageSet
  {
    std::string             name;
    StageSpec::Action       action = StageSpec::Action::excavate;
    std::vector<TriangleId> elements; ///< triangles inside the outline
    std::vector<Index>      quads;    ///< quads inside the outline (Mesh::quads numbering)
    std::vector<VertexId>   nodes;    ///< their nodes (corners, midside, centre), sorted
    std::optional<int>      material; ///< StageSpec::material
  };

  /// Stage membership of every triangle and quad: the cells are split into connected
  /// components by the outline's mesh edges, and one centroid per component is tested
  /// against the outline's edges (crossing number with the exact orient2d).
  std::vector<StageSet> compute_stage_sets(const Mesh &mesh, const std::vector<StageSpec> &stages);

  /// As above for a mesh of `domain` (Mesher::domain(): after validation's repairs):
  /// each outline is the pieces its segments became (Domain::segments_from), so a
  /// stage crossing an interface that split_crossings split keeps its whole outline.
  /// @throws InputError naming the stage (index and name) whose set is empty, unless a
  /// hole seed of `domain` lies inside its outline (a part left unmeshed on purpose, as
  /// a remesh between stages leaves what is excavated for good).
  std::vector<StageSet> compute_stage_sets(const Mesh &mesh, const Domain &domain,
                                           const std::vector<StageSpec> &stages);

  /// One point strictly inside each part of the domain that the `selected` triangles
  /// (and `selected_quads`, empty = none) cover, a part being selected cells connected
  /// across edges on no domain segment (Mesh::boundary_edges): the incentre of the
  /// part's triangle with the largest inscribed circle (or a quad's vertex average,
  /// when it is farther from the quad's edges), so the point is at least that radius
  /// away from the part's mesh edges. As hole seeds of the same domain (DomainBuilder::add_hole_seed)
  /// they keep a new mesh out of those parts: what a remesh between stages gives the
  /// parts excavated for good, so that it does not mesh what is void. Parts come in the
  /// order of their lowest triangle.
  /// @throws InputError when the flags are not one per triangle (and per
  ///         quad), or a selected cell shares an edge on no segment with an unselected
  ///         one (the selection is then not made of whole parts: a seed would remove
  ///         more).
  std::vector<Point> points_inside_parts(const Mesh &mesh, const std::vector<bool> &selected,
                                         const std::vector<bool> &selected_quads = {});

  struct NodalFixity
  {
    VertexId     node       = invalid_index;
    std::uint8_t components = 0;
    Point        value;
  };

  /// A mesh edge carrying a distributed load: its nodes (ends, then midside if any) and
  /// the traction at its ends.
  struct LoadedEdge
  {
    std::vector<VertexId> nodes;
    int                   marker = 0;
    Point                 traction_a, traction_b;
    double                length = 0.0; ///< along the curve
  };

  struct AnalysisModel
  {
    std::vector<NodalFixity> fixities;     ///< sorted by node, one per node
    std::vector<Point>       nodal_forces; ///< one per mesh node (zero if unloaded)
    std::vector<LoadedEdge>  loaded_edges;
    /// Per element, the triangles then the quads: stress at the centroid (the image of
    /// the reference centre), and at the integration points (1 point for 3-node, 3
    /// for 6-node triangles; 2 × 2 Gauss points for 4-node, 3 × 3 for 8-node quads,
    /// ξ fastest); empty without initial stress.
    std::vector<std::array<double, 3>>              element_stress;
    std::vector<std::vector<std::array<double, 3>>> gauss_stress;
    std::vector<std::vector<Point>>                 gauss_points;
    /// The pore pressure u (positive) at the same points when a water table is given,
    /// else empty; the stresses above are total, the effective ones σ' = σ + u I.
    std::vector<double>              element_pore_pressure;
    std::vector<std::vector<double>> gauss_pore_pressure;
    std::vector<StageSet>            stages;
    /// Per triangle: the stage that removes / adds it, or -1.
    std::vector<int> removed_by, added_by;
    /// The same per quad (empty for meshes without quads).
    std::vector<int> quad_removed_by, quad_added_by;
    /// Totals: ∫ of the distributed loads over the geometry (exact, from the domain),
    /// the point loads, and the sum of the nodal forces (equals the two together).
    Point distributed_total, point_total, nodal_total;
  };

  /// Initial stress at any point of a mesh, for every kind of InitialStressSpec.
  ///
  /// Geostatic stress from the materials follows the vertical line through the point:
  /// it is cut where it crosses the edges between cells of different regions and the
  /// mesh's boundary (exactly, for the straight edges of the mesh; a curved boundary
  /// counts as its chords), and σ_v sums γ Δz over the pieces above the point up to
  /// the ground. A gap in the mesh below the ground — a tunnel or any hole, the air
  /// under an overhang — counts as ground (greenfield stress: the state before the
  /// excavation, as the initial state should be): its lower half of the material
  /// below it, its upper half of the material above. Above the top of the mesh up to
  /// an explicit `ground` the top material continues; points above the ground have
  /// no stress. A point beyond the mesh's x-range takes the column at its nearest end.
  class InitialStressField
  {
  public:
    /// @throws InputError (check_initial_stress, and a region of the mesh with no
    /// material, for from_materials, naming the region and a point of it).
    InitialStressField(const InitialStressSpec &spec, const Mesh &mesh,
                       const std::vector<MaterialSpec> &materials);
    ~InitialStressField();
    InitialStressField(InitialStressField &&) noexcept;

    /// σ_xx, σ_yy, σ_xy (total) at p.
    std::array<double, 3> stress(Point p) const { return at(p).stress; }
    /// Whether a water table is given (pore pressures are then reported).
    bool has_water() const;

    struct State
    {
      std::array<double, 3> stress{{0, 0, 0}}; ///< total, compression negative
      double                pore_pressure = 0.0;
    };
    State at(Point p) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };

  /// A problem of an initial-stress input with the materials and the domain: what,
  /// where (the input path: "initial_stress.geostatic.water_table", "materials[2]") and
  /// the point.
  struct InitialStressProblem
  {
    std::string          path;
    std::string          message;
    std::optional<Point> where;
  };
  /// Checks what can be checked before meshing (the reader calls it, so that nothing
  /// is written for bad input): for from_materials, every material's unit weights
  /// (≥ 0, saturated ≥ unit weight) and K0 (> 0) are given, every region loop and
  /// region seed of the domain has a material, the ground and water table cover the
  /// domain's x-range, and the water table is nowhere above the ground (the explicit
  /// one, or the top of the domain's segments). Ponding water is a load, not a pore
  /// pressure: a hydrostatic load.
  std::optional<InitialStressProblem> check_initial_stress(const InitialStressSpec         &spec,
                                                           const std::vector<MaterialSpec> &materials,
                                                           const Domain                    &domain);

  /// Interpolates the analysis input onto the mesh (after make_higher_order); `domain`
  /// is the mesh's (Mesher::domain()), whose repairs the stages follow.
  /// Throws InputError when a marker has no mesh edge, a point is outside the mesh, a
  /// stage selects no element (compute_stage_sets with the domain), or a material's
  /// region has no element and no construct stage makes it.
  AnalysisModel interpolate_analysis(const Mesh &mesh, const Domain &domain, const AnalysisInput &input);

  /// The analysis model file (docs/input-format.md, "Analysis model output").
  void write_analysis(const Mesh &mesh, const Domain &domain, const AnalysisInput &input,
                      const AnalysisModel &model, const std::string &path);

  /// A picture of the analysis model: elements coloured by material, supports as
  /// triangles (pointing along each fixed direction), nodal forces as arrows, stage
  /// outlines as dashed lines.
  void write_analysis_svg(const Mesh &mesh, const AnalysisInput &input, const AnalysisModel &model,
                          const std::string &path, double width_px = 1200);
} // namespace afd
