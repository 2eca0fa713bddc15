/// @file interior_front.h
/// Stage 3 of Figure 1 (§3.3): interior nodes by an advancing front of points.
#pragma once

#include <afd/mesher.h>
#include <afd/pipeline/triangulation.h>
#include <afd/sizing/size_field.h>

#include <vector>

namespace afd
{
  /// A front segment a → b with the domain on its left.
  struct FrontSegment
  {
    VertexId a, b;
  };

  /// Generates the interior nodes of the labelled part of `boundary_cdt` (the
  /// constrained triangulation of the boundary nodes, labelled by region), starting
  /// from the constrained edges as the initial front. Returns the new points.
  std::vector<Point> generate_interior_nodes(const Triangulation &boundary_cdt, const SizeField &size,
                                             const FrontOptions &options);
} // namespace afd
