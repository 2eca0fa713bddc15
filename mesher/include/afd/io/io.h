// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file io.h
/// Input and output: input files (Triangle's .poly, our JSON, density files) and
/// output files (Gmsh .msh 4.1, VTK .vtu, .svg pictures, the JSON report).
/// Readers throw ParseError with file and line (or JSON path) on malformed input.
#pragma once

#include <afd/analysis/analysis.h>
#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>

#include <optional>
#include <string>
#include <vector>

namespace afd
{
  /// What an input file holds: the domain and, optionally, sizes and options.
  struct InputModel
  {
    Domain                    domain;
    std::vector<DensityPoint> density; ///< scattered (x, y, h) points, if any
    std::optional<double>     h;       ///< uniform target edge length, if given
    DensityFieldOptions       density_options;
    MeshOptions               mesh_options;
    std::vector<Repair>       repairs; ///< what the reader normalised (loop orientation...)
    /// Materials, boundary conditions, loads, initial stress and stages (JSON only).
    AnalysisInput analysis;
  };

  /// Triangle's .poly: vertices (with optional attributes and boundary markers),
  /// segments with markers, holes, regional attributes (attribute → region id; a
  /// maximum area A → MeshOptions::region_h_max of the region, √(A / (√3/4)), the
  /// equilateral triangle's edge). A vertex count of 0 (points in a separate .node) is read
  /// from the .node file beside it.
  InputModel read_poly(const std::string &path);
  /// Our JSON format (docs/input-format.md).
  InputModel read_json(const std::string &path);
  InputModel read_json_string(const std::string &text, const std::string &source = "<string>");
  /// By extension: .poly, .json or .dxf (read_dxf, afd/io/read_dxf.h).
  InputModel read_input(const std::string &path);

  /// Text lines "x y h" (extra columns: weight ω of eq. (2)); '#' starts a comment.
  std::vector<DensityPoint> read_density(const std::string &path);

  /// Gmsh MSH 4.1 ASCII: one entity per region (surface, physical group "region_<id>")
  /// and per boundary marker (curve, physical group "boundary_<marker>"), triangles
  /// and boundary line elements. Loads in Gmsh, meshio and deal.II GridIn::read_msh.
  ///
  /// Physical tags are what deal.II reads as material id (cells) and boundary id
  /// (faces): a region id ≥ 1 is its own tag, a marker ≥ 1 is its own tag; region id
  /// or marker ≤ 0 get the smallest unused positive tag (the name keeps the id).
  /// Curves and surfaces have separate tag spaces, so region 1 and marker 1 coexist.
  /// Only edges on the mesh boundary are written by default: deal.II refuses a
  /// boundary id on an interior face (interfaces, cracks); MshOptions::interior_edges
  /// writes them too, for Gmsh or meshio users.
  void write_msh(const Mesh &mesh, const std::string &path);

  struct MshOptions
  {
    /// Also write marked edges inside the mesh (sub-domain interfaces, constraints).
    bool interior_edges = false;
    /// Only the region's or marker's physical tag on each entity: no stage groups and
    /// no boundary-condition groups on markers (material names and the point groups,
    /// on point entities of their own, are kept). deal.II 9.4's
    /// GridIn::read_msh refuses an entity with more than one physical tag ("More than
    /// one tag is not supported!"), which the analysis groups need.
    bool one_tag_per_entity = false;
    /// Threads that format the nodes and elements (0 = every core); the file is the
    /// same for every count.
    unsigned threads = 0;
  };
  void write_msh(const Mesh &mesh, const std::string &path, const MshOptions &options);

  /// As write_msh, with the analysis model's groups (§7) as named physical groups:
  /// regions named after their material, a 1D group "fixity_<i>" / "load_<i>" on the
  /// boundary edges of each fixity or distributed load given by marker, a 0D group (a
  /// point element on the nearest node) for each one given at a point, and a 2D group
  /// "stage_<i>_<name>" per stage set. Each surface entity is one region with one
  /// combination of stage memberships and carries the region's tag first, then its
  /// stages' tags (tags above the largest region tag); each curve carries its
  /// marker's tag first, then its groups' (above the largest marker tag), so deal.II
  /// and meshio still read material id = region id and boundary id = marker.
  /// Quadratic elements are written as 6-node triangles (Gmsh type 9), 8-node quads
  /// (type 16), and 3-node lines (type 8) on their boundary edges.
  /// @pre `stages` numbers the triangles of `mesh` (compute_stage_sets).
  void write_msh(const Mesh &mesh, const AnalysisInput &analysis, const std::vector<StageSet> &stages,
                 const std::string &path, const MshOptions &options = {});

  /// VTK XML unstructured grid with cell data "region" and "quality" (f_T); 6-node
  /// triangles as VTK_QUADRATIC_TRIANGLE, 8-node quads as VTK_QUADRATIC_QUAD.
  void write_vtu(const Mesh &mesh, const std::string &path);
  /// As write_vtu, with cell data "removed_by_stage" and "added_by_stage": the index
  /// of the stage that removes (excavate) or adds (construct) the element, −1 if none
  /// (the first such stage when several do, as interpolate_analysis).
  void write_vtu(const Mesh &mesh, const std::vector<StageSet> &stages, const std::string &path);
  struct VtuOptions
  {
    /// Threads that format the points, cells and cell data (0 = every core); the file
    /// is the same for every count.
    unsigned threads = 0;
  };
  void write_vtu(const Mesh &mesh, const std::vector<StageSet> &stages, const std::string &path,
                 const VtuOptions &options);

  struct SvgOptions
  {
    enum class Colour
    {
      region,
      quality
    } colour        = Colour::region;
    double width_px = 1200; ///< picture width; height follows the aspect ratio
    bool   legend   = true;
  };
  void write_svg(const Mesh &mesh, const std::string &path, const SvgOptions &options = {});

  /// The JSON report: counts, quality (f_T min/mean/max with angle ranges, angles,
  /// histogram), size conformity, smoothing figures, and the time of each stage.
  void write_report(const MeshResult &result, const std::string &path);

  /// By extension: .msh, .vtu, .svg.
  void write_mesh(const Mesh &mesh, const std::string &path);
} // namespace afd
