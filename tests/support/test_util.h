// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file test_util.h
/// Helpers shared by the tests: the invariant checker as GoogleTest failures, the
/// external corpus and its loaders, and small hand-made meshes and domains.
#pragma once

#include <afd/check/mesh_check.h>
#include <afd/core/mesh.h>
#include <afd/domain/geometry.h>
#include <afd/io/io.h>
#include <afd/sizing/size_field.h>

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

namespace afd::test
{
  /// Whether point c is inside stage s of the small tunnel of the stage tests (a
  /// ground block [-5, 5] × [-6, 0]; stage 0 the top heading, the upper half of the
  /// unit disk about (0, -3); 1 the bench [-1, 1] × [-4, -3]; 2 an embankment
  /// [2, 4] × [-1, 0]). @pre c on no outline (a centroid).
  bool in_small_tunnel_stage(int s, Point c);

  /// A fresh directory under the system's temporary directory, named `prefix`, the
  /// process id and a counter; removed when the test program exits.
  std::string temp_dir(const std::string &prefix);
  /// Writes `text` to `path` (binary) and returns `path`.
  std::string write_file(const std::string &path, const std::string &text);
  /// The whole file (binary), empty if it cannot be read.
  std::string read_file(const std::string &path);
  /// Element count per Gmsh element type in the $Elements of a .msh file (4.1).
  std::map<int, std::size_t> msh_element_types(const std::string &path);
  /// Cell count per VTK cell type in the "types" array of a .vtu file.
  std::map<int, std::size_t> vtu_cell_types(const std::string &path);

  /// examples/inputs/<file> read, and the size field the command line builds from it
  /// (uniform h, or the density points over the domain's box).
  InputModel read_example(const std::string &file, std::unique_ptr<SizeField> &size);

  /// Runs check_mesh and adds one GoogleTest failure per problem found.
  void expect_valid(const Mesh &mesh, const Domain &domain, const MeshCheckOptions &options = {});

  /// Runs `run` and adds GoogleTest failures unless it throws an afd::Error of exactly
  /// `type` whose message contains each of `parts` (the bad-input tables' check).
  void expect_rejected(const std::function<void()> &run, std::type_index type,
                       const std::vector<std::string> &parts);

  /// The external corpus (AFD_CORPUS_DIR). Tests skip with GTEST_SKIP() when
  /// corpus_available() is false.
  std::string corpus_dir();
  bool        corpus_available();

  /// The regular files of corpus_dir()/folder whose names end in `extension` and do
  /// not start with '_' (licences, expected results), sorted by name.
  std::vector<std::string> corpus_files(const std::string &folder, const std::string &extension);

  /// An earcut fixture: a JSON array of rings [[[x,y],...],...], ring 0 the outer
  /// boundary (region loop, region id 0), the rest hole loops; rings are not closed
  /// and have arbitrary orientation. FillRule::loops.
  ///
  /// Hole rings with fewer than 3 distinct points enclose nothing (earcut gives them
  /// no triangles): one distinct point becomes a free point of the domain (earcut's
  /// Steiner point), two are dropped; each is reported in `repairs` when given.
  /// @throws ParseError on malformed JSON; the builder's errors for a degenerate outer ring.
  Domain load_earcut(const std::string &path, std::vector<Repair> *repairs = nullptr);

  /// A CDT test input: "nVerts nEdges", then "x y" per vertex, then "v1 v2" per
  /// constraint edge (0-based). FillRule::even_odd; points and segments as given.
  /// @throws ParseError naming the file and line on malformed input.
  Domain load_cdt_txt(const std::string &path);

  /// The rectangle [lo, hi] as one counter-clockwise region loop: points 0..3 are
  /// the corners lo, (hi.x, lo.y), hi, (lo.x, hi.y); segment i joins corner i and
  /// i + 1 (bottom, right, top, left) and has marker i + 1.
  Domain rectangle_domain(Point lo = {0, 0}, Point hi = {1, 1}, int region_id = 0);

  /// A structured mesh of rectangle_domain(lo, hi, region_id): nx × ny cells, each
  /// cut into two counter-clockwise triangles along its diagonal, with neighbours,
  /// constrained edges, boundary edges (oriented as the segments, with their markers),
  /// vertex flags and input vertices filled in. Vertex (i, j) is j (nx + 1) + i.
  Mesh make_grid_mesh(int nx, int ny, Point lo = {0, 0}, Point hi = {1, 1}, int region_id = 0);

  /// Fills mesh.boundary_edges, constrained_edge and input_vertex from `domain` by
  /// geometry: every mesh edge lying on an input segment becomes a boundary edge of
  /// it (oriented as the segment), every input point is found by its coordinates
  /// (invalid_index if absent). O(edges × segments): for small hand-made meshes.
  /// Also recomputes neighbours.
  void attach_domain(Mesh &mesh, const Domain &domain);
} // namespace afd::test
