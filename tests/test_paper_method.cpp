// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// paper_method(): the options that run exactly the paper's method (afdmesh --paper).
// On the Figure 8 analogue: the paper's Figures 9–11 (0, 1 and 2 passes of eq. (9))
// and the mixed columns of its Table 1 (quads within 90° ± 50° and ± 45°).

#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>

#include <gtest/gtest.h>
#include <support/test_util.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace afd
{
  namespace
  {
    InputModel fig8()
    {
      return read_input(std::string(AFD_SOURCE_DIR) + "/examples/inputs/fig8_part.json");
    }

    std::unique_ptr<SizeField> size_of(InputModel &model)
    {
      model.density_options.bounds = model.domain.bounding_box();
      return std::make_unique<DensitySizeField>(model.density, model.density_options);
    }

    MeshResult mesh_with(InputModel &model, const MeshOptions &options)
    {
      const std::unique_ptr<SizeField> size = size_of(model);
      const Mesher                     mesher(model.domain, options);
      MeshResult                       r = mesher.generate(*size);
      test::expect_valid(r.mesh, mesher.domain());
      return r;
    }
  } // namespace

  TEST(PaperMethod, TurnsEveryDepartureOffAndKeepsTheRest)
  {
    MeshOptions base;
    base.quads.kind       = ElementKind::mixed;
    base.split_crossings  = true;
    base.max_elements     = 1000;
    const MeshOptions p   = paper_method(base);
    const MeshOptions def = {};
    // The defaults depart from the paper (README, "What the pipeline does beyond the
    // paper"); paper_method turns each departure off.
    EXPECT_TRUE(def.front.equal_legs && def.front.boundary_grading && def.smoothing.flips);
    EXPECT_FALSE(p.front.equal_legs);
    EXPECT_EQ(p.front.merge_move, 0.5);
    EXPECT_FALSE(p.front.boundary_grading);
    EXPECT_EQ(p.smoothing.max_iterations, 3u);
    EXPECT_FALSE(p.smoothing.flips);
    EXPECT_FALSE(p.smoothing.keep_worst_shape);
    EXPECT_EQ(p.smoothing.equilateral_iterations, 0u);
    EXPECT_FALSE(p.smoothing.slide_boundary);
    EXPECT_EQ(p.improvement_rounds, 0u);
    EXPECT_FALSE(p.quads.augment);
    EXPECT_EQ(p.quads.shape_iterations, 0u);
    EXPECT_FALSE(p.quads.smoothing.flips);
    EXPECT_EQ(p.quads.smoothing.equilateral_iterations, 0u);
    // What is not the algorithm stays as given.
    EXPECT_EQ(p.quads.kind, ElementKind::mixed);
    EXPECT_TRUE(p.split_crossings);
    EXPECT_EQ(p.max_elements, 1000u);
  }

  TEST(PaperMethod, JsonOptionsPaperFirstThenTheOtherKeys)
  {
    const std::string square =
        R"({"loops": [{"kind": "region", "points": [[0, 0], [1, 0], [1, 1], [0, 1]]}], "h": 0.1,
                                   "options": {"smoothing_iterations": 1, "paper": true}})";
    const MeshOptions o = read_json_string(square).mesh_options;
    EXPECT_FALSE(o.front.equal_legs);
    EXPECT_FALSE(o.smoothing.flips);
    EXPECT_EQ(o.smoothing.max_iterations, 1u) << "the other keys change the paper's settings";
    const MeshOptions off =
        read_json_string(R"({"loops": [{"kind": "region", "points": [[0, 0], [1, 0], [1, 1], [0, 1]]}],
                                                 "h": 0.1, "options": {"paper": false}})")
            .mesh_options;
    EXPECT_TRUE(off.front.equal_legs);
    test::expect_rejected(
        [] {
          read_json_string(
              R"({"loops": [{"kind": "region", "points": [[0, 0], [1, 0], [1, 1], [0, 1]]}], "h": 0.1,
                               "options": {"paper": 1}})");
        },
        typeid(ParseError), {"options.paper", "expected true or false"});
  }

  TEST(PaperMethod, Figures9To11SmoothingMovesNodesOnlyAndImprovesTheElements)
  {
    // The paper's Figures 9, 10 and 11: its Figure 8 part after 0, 1 and 2 passes of
    // eq. (9). Without flips, clean-up or improvement rounds the passes move nodes
    // only: every mesh has the same triangles.
    InputModel model = fig8();
    MeshResult r[3];
    for (unsigned passes = 0; passes < 3; ++passes)
      {
        MeshOptions o              = paper_method(model.mesh_options);
        o.smoothing.max_iterations = passes;
        r[passes]                  = mesh_with(model, o);
        EXPECT_EQ(r[passes].smoothing.n_flips, 0u);
        EXPECT_EQ(r[passes].smoothing.n_valence_flips, 0u);
        EXPECT_EQ(r[passes].n_improved_nodes, 0u);
        std::printf("paper, %u passes: %zu triangles, mean f_T %.3f, max %.3f, angles %.1f-%.1f deg\n",
                    passes, r[passes].mesh.n_triangles(), r[passes].quality.triangles.mean,
                    r[passes].quality.triangles.max, r[passes].quality.min_angle_deg,
                    r[passes].quality.max_angle_deg);
      }
    EXPECT_EQ(r[1].mesh.triangles, r[0].mesh.triangles);
    EXPECT_EQ(r[2].mesh.triangles, r[0].mesh.triangles);
    EXPECT_NE(r[1].mesh.points, r[0].mesh.points);
    // Boundary nodes stay where the boundary stage put them.
    for (VertexId v = 0; v < r[0].mesh.n_vertices(); ++v)
      if (r[0].mesh.vertex_flags[v] & vertex_boundary)
        {
          EXPECT_EQ(r[2].mesh.points[v], r[0].mesh.points[v]) << "boundary node " << v;
        }
    // As in the paper, smoothing improves the mean and the worst element; the first
    // pass does most of it.
    EXPECT_LT(r[1].quality.triangles.mean, r[0].quality.triangles.mean - 0.02);
    EXPECT_LE(r[2].quality.triangles.mean, r[1].quality.triangles.mean + 1e-3);
    EXPECT_LT(r[1].quality.triangles.max, r[0].quality.triangles.max);
    EXPECT_LT(r[2].quality.triangles.max, r[1].quality.triangles.max);
    EXPECT_GT(r[1].quality.min_angle_deg, r[0].quality.min_angle_deg);
    // The departures from the paper are worth having: the default pipeline's mesh of
    // the same input is better than the paper's method after three passes.
    MeshOptions      o3    = paper_method(model.mesh_options);
    const MeshResult paper = mesh_with(model, o3);
    const MeshResult ours  = mesh_with(model, model.mesh_options);
    EXPECT_LT(ours.quality.triangles.mean, paper.quality.triangles.mean - 0.03);
    EXPECT_GT(ours.quality.min_angle_deg, paper.quality.min_angle_deg);
  }

  TEST(PaperMethod, Table1MixedColumnsKeepTheAngleLimits)
  {
    // Table 1's mixed columns: triangles merged into quads whose interior angles are
    // within 90° ± 50° and ± 45°, the mixed mesh smoothed again by eq. (9). The
    // tighter limit converts fewer triangles (the paper: 327 and 57 quads); every
    // quad keeps the limit through the re-smoothing, f_Q ≤ 2δ (the paper's equivalence
    // of the two), and, as in the paper, the re-smoothing leaves the remaining
    // triangles worse on average than the triangle mesh was.
    InputModel       model     = fig8();
    const MeshResult triangles = mesh_with(model, paper_method(model.mesh_options));
    std::size_t      quads_at[2];
    const double     limits[2] = {50.0, 45.0};
    for (int k = 0; k < 2; ++k)
      {
        MeshOptions o                   = paper_method(model.mesh_options);
        o.quads.kind                    = ElementKind::mixed;
        o.quads.max_angle_deviation_deg = limits[k];
        const MeshResult r              = mesh_with(model, o);
        quads_at[k]                     = r.mesh.n_quads();
        const double delta              = limits[k] * M_PI / 180.0;
        EXPECT_GT(r.mesh.n_quads(), r.mesh.n_triangles()) << "± " << limits[k];
        EXPECT_GE(r.quality.quad_min_angle_deg, 90.0 - limits[k] - 1e-9);
        EXPECT_LE(r.quality.quad_max_angle_deg, 90.0 + limits[k] + 1e-9);
        EXPECT_LE(r.quality.quads.max, 2.0 * delta);
        EXPECT_GT(r.quality.triangles.mean, triangles.quality.triangles.mean);
        std::printf(
            "paper, mixed +-%.0f: %zu triangles / %zu quads, mean f_T %.3f, f_Q %.3f (max %.3f), quad "
            "angles %.1f-%.1f deg\n",
            limits[k], r.mesh.n_triangles(), r.mesh.n_quads(), r.quality.triangles.mean, r.quality.quads.mean,
            r.quality.quads.max, r.quality.quad_min_angle_deg, r.quality.quad_max_angle_deg);
      }
    EXPECT_LE(quads_at[1], quads_at[0]);
  }
} // namespace afd
