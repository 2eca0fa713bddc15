// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file regions.h
/// Stage 2 of the pipeline, after the boundary nodes: their constrained triangulation,
/// its triangles labelled by region (fill rule, then hole and region seeds). It gives
/// the regions, the inside test and the initial front of stage 3.
#pragma once

#include <afd/pipeline/boundary_nodes.h>
#include <afd/pipeline/canonical_frame.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <vector>

namespace afd
{
  /// The constrained triangulation of the boundary nodes `bn` of `domain.canonical()`
  /// (every piece a constraint tagged with its canonical segment), every triangle
  /// labelled with its region id or Triangulation::no_label (outside the domain, in
  /// holes). `ids` receives the vertex id of each boundary node.
  /// @throws InputError for a region seed outside the domain, or in the same part as a
  /// hole seed or as a region seed with another id (named in the input's numbering).
  Triangulation triangulate_boundary(const BoundaryNodes &bn, const CanonicalDomain &domain,
                                     std::vector<VertexId> &ids);

  /// Area of the labelled triangles (the meshed domain).
  double labelled_area(const Triangulation &cdt);

  /// Expected number of triangles of the size field over the labelled triangles
  /// (add_expected_triangles over each of them, in triangle order).
  double expected_triangles(const Triangulation &cdt, const SizeField &size);
} // namespace afd
