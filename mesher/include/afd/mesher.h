/// @file mesher.h
/// The whole pipeline of the paper's Figure 1 for one domain: size field → boundary
/// nodes → interior nodes (advancing front) → constrained Delaunay triangulation →
/// smoothing → quality. A Mesher is built once per domain (validation and set-up) and
/// can generate many meshes from different size fields: the adaptive remeshing loop.
#pragma once

#include <afd/geometry.h>
#include <afd/mesh.h>
#include <afd/quality.h>
#include <afd/size_field.h>
#include <afd/smoothing.h>

#include <functional>
#include <string>
#include <vector>

namespace afd
{
  struct FrontOptions
  {
    /// A candidate closer than spacing·h to an interior node is merged with it
    /// (moved to the average position); closer than spacing·h to a boundary node or
    /// boundary segment, it is discarded (§3.3).
    double spacing = 0.75;
    /// Iteration budget: front segments processed at most this many times the
    /// estimated node count (BudgetError beyond).
    double budget_factor = 50.0;
  };

  struct MeshOptions
  {
    FrontOptions     front;
    SmoothingOptions smoothing;
    /// Refuse size fields that would make more triangles than this (0 = no limit);
    /// the estimate is in the error message.
    std::size_t max_elements = 0;
    /// Merge input points closer than this (relative to the bounding-box diagonal)
    /// instead of rejecting them; 0 = merge exact duplicates only when asked.
    bool   merge_duplicates    = false;
    double duplicate_tolerance = 1e-12;
    /// Progress on stderr: stage name and percentage.
    std::function<void(const std::string &stage, double fraction)> progress;
  };

  /// Seconds spent in each stage.
  struct StageTimes
  {
    double validation = 0, boundary_nodes = 0, boundary_triangulation = 0, interior_nodes = 0,
           triangulation = 0, smoothing = 0, quality = 0, total = 0;
  };

  struct MeshResult
  {
    Mesh                mesh;
    StageTimes          times;
    QualityReport       quality;
    SizeConformity      conformity;
    SmoothingReport     smoothing;
    std::size_t         n_boundary_nodes = 0;
    std::size_t         n_interior_nodes = 0;
    /// Area of the meshed domain from the boundary triangulation (the mesh's total
    /// area must equal it).
    double              domain_area = 0.0;
    std::vector<Repair> repairs;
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

  private:
    Domain              domain_;
    MeshOptions         options_;
    std::vector<Repair> repairs_;
    double              validation_seconds_ = 0.0;
  };
} // namespace afd
