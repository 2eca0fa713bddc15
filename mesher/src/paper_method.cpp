// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file paper_method.cpp
/// afd::paper_method: the options that run exactly the method of the paper, every
/// departure the README lists ("What the pipeline does beyond the paper") turned off.

#include <afd/mesher.h>

namespace afd
{
  MeshOptions paper_method(MeshOptions options)
  {
    // §3.3: the apex of eq. (5), a candidate merged into a close node at their
    // average, the size field as given (no grading next to fine input vertices).
    options.front.equal_legs       = false;
    options.front.merge_move       = 0.5;
    options.front.boundary_grading = false;
    options.front.gap_factor       = 0.0;
    // §4, eq. (9): centroid smoothing alone, three passes ("three to four iterations
    // of smoothing were sufficient"), boundary nodes fixed, the triangulation's
    // topology kept (no flips between the passes, no valence clean-up), every move
    // made (no shape guard), no equilateral passes; no improvement rounds.
    options.smoothing.max_iterations         = 3;
    options.smoothing.flips                  = false;
    options.smoothing.keep_worst_shape       = false;
    options.smoothing.equilateral_iterations = 0;
    options.smoothing.slide_boundary         = false;
    options.improvement_rounds               = 0;
    // §5: the greedy merge by the best quality factor (Figure 7(a)) and the patches of
    // Figure 7(b); the mixed mesh smoothed again by eq. (9) (twice, as the paper
    // does), no shape passes. The all-quad split is not the paper's (it has none).
    options.quads.augment                          = false;
    options.quads.shape_iterations                 = 0;
    options.quads.presplit_shape_iterations        = 0;
    options.quads.resmooth_shape_iterations        = 0;
    options.quads.smoothing.max_iterations         = 2;
    options.quads.smoothing.flips                  = false;
    options.quads.smoothing.keep_worst_shape       = false;
    options.quads.smoothing.equilateral_iterations = 0;
    options.quads.smoothing.slide_boundary         = false;
    return options;
  }
} // namespace afd
