/// @file mesh_check.h
/// The invariant checker every test runs on every mesh it makes (after
/// artem-ogre/CDT's VerifyTopology): orientation, conformity, boundary preserved,
/// nothing outside the domain, regions right, area and Euler characteristic.
#pragma once

#include <afd/geometry.h>
#include <afd/mesh.h>

#include <limits>
#include <string>
#include <vector>

namespace afd
{
  struct MeshCheckOptions
  {
    /// Relative tolerance of the total-area check (against the domain's area).
    double area_tolerance = 1e-9;
    /// Check that every triangle's region is the one the domain's loops say
    /// (FillRule::loops domains only).
    bool check_regions = true;
    /// How far a boundary-edge vertex may lie from its input segment, relative to
    /// the larger of the segment's length and its coordinates' magnitude: points
    /// placed along a segment by interpolation are on it only up to rounding.
    /// Default: 64 units in the last place.
    double collinear_tolerance = 64.0 * std::numeric_limits<double>::epsilon();
  };

  /// Every problem found, one message each; empty when the mesh is valid.
  std::vector<std::string> check_mesh(const Mesh             &mesh,
                                      const Domain           &domain,
                                      const MeshCheckOptions &options = {});
} // namespace afd
