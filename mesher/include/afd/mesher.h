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
#include <afd/mesh_share.h>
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
  struct MeshEstimate;

  struct MeshOptions : RepairOptions
  {
    FrontOptions     front;
    SmoothingOptions smoothing;
    /// Refuse size fields that would make more triangles than this (0 = no limit);
    /// the estimate is in the error message.
    std::size_t max_elements = 0;
    /// Refuse runs whose estimated peak memory (estimate_peak_bytes) is above this many
    /// bytes (0 = no limit), right after the boundary triangulation, with the estimate
    /// in the error message: a request that cannot fit stops at once instead of
    /// running into the out-of-memory killer. available_memory_bytes() is what this
    /// machine has.
    std::size_t max_memory_bytes = 0;
    /// The element order the caller makes afterwards (make_higher_order), for the
    /// memory estimate only: 2 counts the midside nodes and the larger outputs.
    int estimate_order = 1;
    /// The caller writes the analysis model file (write_analysis, afdmesh --analysis),
    /// for the memory estimate only: its JSON document takes about 1 kB per element at
    /// the peak, several times the mesh.
    bool estimate_analysis = false;
    /// Stage 7 (§5): quadrilaterals per region (default: triangles only).
    QuadOptions quads;
    /// Stage 6, quality improvement: while triangles with a smallest angle below
    /// min_angle_deg remain (away from input angles and narrow passages, where the
    /// boundary nodes decide), the free nodes that make them are merged or removed and
    /// the nodes are triangulated and smoothed again, at most this many times. Then
    /// what is left below it gets a local repair (repair_small_angles of
    /// pipeline/improvement.h, the stage "angle repair"), unless this is 0 or the mesh
    /// is all-quad.
    unsigned improvement_rounds = 3;
    double   min_angle_deg      = 30.0;
    /// Upper bounds on the target edge length per region id (the input's units): in a
    /// region with a bound, h(x) is at most the bound, and around it at most the bound
    /// plus front.boundary_growth × the distance from the region, so the sizes grade
    /// into it (RegionBoundedSizeField in sizing/region_size.h). Triangle's regional
    /// maximum areas come in as such bounds (read_poly). A bound for a region id no
    /// part of the domain has is an InputError naming it.
    std::map<int, double> region_h_max;
    /// Called with a stage's name and the fraction of it done: 0 at its start, then
    /// increasing fractions below 1 as it goes (about every 1 % of the long stages:
    /// interior nodes, triangulation, smoothing, the improvement rounds, quads,
    /// quality), and 1 with "done" at the end. Improvement rounds are the stages
    /// "improvement 1", "improvement 2", ... (node removal, triangulation, smoothing),
    /// then "angle repair" if anything is left to repair.
    std::function<void(const std::string &stage, double fraction)> progress;
    /// Called once by generate with the run's estimate (MeshResult::estimate), right
    /// after the boundary triangulation and before the budget checks: what a caller
    /// shows before the long stages (afdmesh prints it and sizes its progress display
    /// with it), without the boundary stages run twice as by a call of estimate().
    std::function<void(const MeshEstimate &)> on_estimate;
    /// Parallel meshing by domain decomposition (the paper's sub-domains meshed apart
    /// along shared boundaries whose nodes are placed first, §2–3.2): a domain whose
    /// size field asks for at least twice part_triangles triangles is cut by straight
    /// lines into about expected / part_triangles parts of equal expected count (at most
    /// √(20 expected / part_triangles) of them, so that the cut nodes stay near 1 % of
    /// the nodes: 20 parts at 10^7 triangles, 63 at 10^8); the
    /// cut lines get their nodes like boundary segments, every part is meshed on its
    /// own (stages 3 to 6), the parts are joined at their common nodes and the band
    /// along the cuts smoothed again (MeshResult::partition tells how the elements
    /// there compare with the rest). The parts follow from the problem alone, so the
    /// mesh is the same for any number of threads. 0 = never cut.
    double part_triangles = 5e5;
    /// Threads that mesh the parts (0 = every core). Parts are meshed one after the
    /// other when the size field is not thread_safe() (size_field.h) or has region
    /// bounds (region_h_max).
    unsigned threads = 0;
  };

  /// What a run is expected to make and to need, known before the interior nodes.
  struct MeshEstimate
  {
    /// Triangles the size field asks for over the domain (expected_triangles), before
    /// any merging or splitting into quads.
    double triangles = 0;
    /// Elements of the result: the triangles, or the quads and the triangles left.
    double elements = 0;
    /// Peak memory of the run in bytes (estimate_peak_bytes).
    double peak_bytes = 0;
  };

  /// Estimated peak resident memory, in bytes, of a run whose size field asks for
  /// `triangles` triangles (MeshEstimate::triangles) with `options` (element kinds,
  /// MeshOptions::estimate_order), from the measured peaks of whole afdmesh runs writing
  /// .msh and .vtu, 10^5 to 1.6·10^7 triangles: 10 to 20 % above them from 10^6
  /// triangles on (README, "Memory"), about 120 bytes per triangle for triangles, 340
  /// with 6-node ones; with MeshOptions::estimate_analysis about 1 kB per element.
  double estimate_peak_bytes(double triangles, const MeshOptions &options);

  /// `options` set to run exactly the paper's method (afdmesh --paper): the apex of
  /// eq. (5), a merged node moved to the average, the size field as given, three
  /// passes of eq. (9) alone with the boundary nodes fixed and the topology kept, no
  /// improvement rounds; quads by the greedy merge and the patches of Figure 7, then
  /// two passes of eq. (9), no shape passes. Everything else (element kinds, repairs,
  /// budgets, progress) is kept; the fields can be changed afterwards (e.g. the number
  /// of smoothing passes for the paper's Figures 9–11).
  MeshOptions paper_method(MeshOptions options = {});

  /// Expected elements of the result for `triangles` triangles (MeshEstimate::elements).
  double estimate_elements(double triangles, const MeshOptions &options);

  /// The memory this process can still use, in bytes: on Linux MemAvailable of
  /// /proc/meminfo, lowered to what the control group's memory limit leaves (cgroup v2
  /// memory.max − memory.current, or v1 memory.limit_in_bytes − memory.usage_in_bytes);
  /// 0 when unknown (other systems, or /proc not readable).
  std::size_t available_memory_bytes();

  /// Seconds spent in each stage.
  struct StageTimes
  {
    double validation = 0, boundary_nodes = 0, boundary_triangulation = 0, interior_nodes = 0,
           triangulation = 0, smoothing = 0, improvement = 0, quality = 0, total = 0;
    double quads = 0; ///< conversion to quadrilaterals, its re-smoothing included
    /// With a decomposed domain (MeshOptions::part_triangles): the cutting (cut lines,
    /// their nodes, the parts), and the join with the smoothing across the cuts; the
    /// wall time of meshing the parts (interior_nodes, triangulation, smoothing and
    /// improvement are then summed over the parts, i.e. thread seconds).
    double cuts = 0, parts = 0;
  };

  /// How the domain was cut into parts (MeshOptions::part_triangles) and how the
  /// elements along the cuts compare with the rest.
  struct PartitionReport
  {
    std::size_t parts = 1; ///< 1: meshed whole
    std::size_t cuts  = 0; ///< cut lines placed
    /// Cut lines given up: no clean way across the domain (a piece crossing a
    /// constraint, or meeting the boundary at less than 35°, at every try), or closer
    /// than 8 h to the previous line.
    std::size_t dropped   = 0;
    std::size_t cut_nodes = 0;
    unsigned    threads   = 1; ///< threads that meshed the parts
    /// Triangles with a corner on a cut, and all triangles: their number, mean f_T
    /// (eq. (8), 0 is best) and smallest angle (degrees), after the smoothing across the
    /// cuts (before any quads).
    std::size_t n_cut_triangles = 0, n_all_triangles = 0;
    double      cut_mean_quality = 0, all_mean_quality = 0;
    double      cut_min_angle_deg = 0, all_min_angle_deg = 0;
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
    /// Input segments that face another segment across a gap narrower than h
    /// (FrontOptions::gap_factor), and the boundary nodes their spacing bound added.
    std::size_t n_gap_segments = 0, n_gap_nodes = 0;
    /// If the bound would have added more than 4 times the boundary nodes placed
    /// without it, it is not applied (the triangles across those gaps may stay below
    /// 30°): the nodes it had added when it stopped (more than 4 times); 0 otherwise.
    std::size_t n_gap_nodes_refused = 0;
    std::size_t n_interior_nodes    = 0;
    /// Free nodes merged or removed by the quality improvement.
    std::size_t n_improved_nodes = 0;
    /// Area of the meshed domain from the boundary triangulation (the mesh's total
    /// area must equal it).
    double              domain_area = 0.0;
    std::vector<Repair> repairs;
    /// What was expected before the interior nodes (Mesher::estimate).
    MeshEstimate    estimate;
    PartitionReport partition;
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

    /// This process's share of the mesh generate(size) makes, made by the processes
    /// of `comm` together (every one calls it with the same domain, options and size
    /// field): the decomposition into parts (MeshOptions::part_triangles) is made on
    /// each, each meshes a contiguous block of parts of about equal expected count,
    /// and the join (numbering, the smoothing across the cuts, the ghost layer) passes
    /// only what lies along the cuts between processes (mesh_share.h). The triangles
    /// and vertices are generate()'s, bit for bit, with its numbering. A domain that
    /// is not cut (fewer than 2·part_triangles triangles) is meshed whole by every
    /// process (MeshShare::whole). Triangles only.
    /// @throws OptionError if quadrilaterals are asked for; InputError, BudgetError as
    ///         generate() (the memory budget for this process's share); Error on every
    ///         process if one of them failed.
    MeshShare generate_share(const SizeField &size, MeshComm &comm) const;

    /// The expected triangles, elements and peak memory of generate(size), from the
    /// boundary nodes and their triangulation only (stage 2, a small part of a run).
    /// @throws InputError as generate() does for a domain that encloses no area.
    MeshEstimate estimate(const SizeField &size) const;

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
