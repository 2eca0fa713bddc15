// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file mesher.h
/// The whole pipeline for one domain, in the order it runs: 1 validation and the
/// canonical frame, 2 boundary nodes (and the boundary triangulation that gives the
/// regions), 3 interior nodes (advancing front), 4 constrained Delaunay triangulation,
/// 5 smoothing, 6 quality-improvement rounds, 7 quadrilaterals, 8 quality measures. A
/// Mesher is built once per domain (validation and set-up) and can generate many meshes
/// from different size fields: the adaptive remeshing loop.
#pragma once

#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>
#include <afd/domain/validate.h>
#include <afd/pipeline/canonical_frame.h>
#include <afd/pipeline/interior_front.h>
#include <afd/pipeline/quality.h>
#include <afd/pipeline/smoothing.h>
#include <afd/quads/quads.h>
#include <afd/sizing/size_field.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace afd
{
  /// The options of the pipeline. The repairs of validation (RepairOptions in
  /// validate.h: merge_duplicates, duplicate_tolerance, drop_zero_length, split_on_segment,
  /// merge_overlaps, split_crossings) are its own fields, each off by default and
  /// reported in MeshResult::repairs.
  struct MeshOptions : RepairOptions
  {
    FrontOptions     front;
    SmoothingOptions smoothing;
    /// Refuse size fields that would make more triangles than this (0 = no limit);
    /// the estimate is in the error message.
    std::size_t max_elements = 0;
    /// Stage 7 (§5): quadrilaterals per region (default: triangles only).
    QuadOptions quads;
    /// Stage 6, quality improvement: while triangles with a smallest angle below
    /// min_angle_deg remain (away from input angles and narrow passages, where the
    /// boundary nodes decide), the free nodes that make them are merged or removed and
    /// the nodes are triangulated and smoothed again, at most this many times.
    unsigned improvement_rounds = 3;
    double   min_angle_deg      = 30.0;
    /// Upper bounds on the target edge length per region id (the input's units): in a
    /// region with a bound, h(x) is at most the bound, and around it at most the bound
    /// plus front.boundary_growth × the distance from the region, so the sizes grade
    /// into it (RegionBoundedSizeField in sizing/region_size.h). Triangle's regional
    /// maximum areas come in as such bounds (read_poly). A bound for a region id no
    /// part of the domain has is an InputError naming it.
    std::map<int, double> region_h_max;
    /// Called at the start of each stage with its name and the fraction done (0 at
    /// every stage's start, 1 with "done" at the end).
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

  class Mesher
  {
  public:
    /// Validates the domain (throws an InputError subclass naming what and where) and
    /// makes its canonical copy (CanonicalDomain in canonical_frame.h).
    explicit Mesher(Domain domain, MeshOptions options = {});

    /// Meshes the domain for the size field `size`. Can be called again with another
    /// size field (remeshing) on the same Mesher.
    MeshResult generate(const SizeField &size) const;

    const Domain      &domain() const { return domain_.input(); }
    const MeshOptions &options() const { return options_; }
    /// What validation repaired (when repairs were requested).
    const std::vector<Repair> &repairs() const { return repairs_; }
    /// The canonical frame the pipeline runs in.
    const CoordinateFrame &frame() const { return domain_.frame(); }

  private:
    MeshOptions         options_;
    std::vector<Repair> repairs_;
    double              validation_seconds_ = 0.0;
    CanonicalDomain     domain_;
  };
} // namespace afd
