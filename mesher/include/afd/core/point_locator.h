// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file point_locator.h
/// A fast point locator over a finished Mesh: which triangle contains x, and its
/// barycentric coordinates. Used to transfer fields from an old mesh to a new one.
#pragma once

#include <afd/core/mesh.h>

#include <array>
#include <memory>

namespace afd
{
  struct Location2D
  {
    TriangleId            triangle = invalid_index;
    std::array<double, 3> barycentric{};  ///< weights of the triangle's vertices 0,1,2
    bool                  inside = false; ///< false: p is outside the mesh, triangle is the nearest
  };

  class PointLocator
  {
  public:
    /// Builds a bucket grid over the mesh. The mesh must outlive the locator.
    explicit PointLocator(const Mesh &mesh);
    ~PointLocator();

    /// Locates p. Expected O(1) for points spread like the mesh; `hint` (e.g. the
    /// previous answer for coherent queries) makes it faster. Points outside the mesh
    /// get the nearest triangle and clamped barycentric coordinates.
    Location2D locate(Point p, TriangleId hint = invalid_index) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };
} // namespace afd
