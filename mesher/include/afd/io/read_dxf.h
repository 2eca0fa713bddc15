// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file read_dxf.h
/// Input from CAD: ASCII DXF drawings of a cross-section (docs/input-format.md, "DXF").
///
/// The drawing gives the geometry: LINE, LWPOLYLINE and POLYLINE (with bulges), ARC,
/// CIRCLE and SPLINE entities of the ENTITIES section. A JSON side file beside it,
/// `section.dxf.json` for `section.dxf`, says what each layer is (a material region, a
/// hole, a boundary marker, an interior constraint, a stage outline, or ignored) and
/// holds the rest of the model with the keys of the JSON input (materials, boundary
/// conditions, loads, initial stress, stages, h, size, options). Without a side file the
/// layer names say what the layers are (a naming rule, for a mesh without an analysis).
#pragma once

#include <afd/io/io.h>

#include <string>

namespace afd
{
  /// Reads `path` (an ASCII DXF file) and its side file `path + ".json"`; without a side
  /// file, the layer names say what each layer is (REGION_<id>, HOLE, BOUNDARY_<marker>,
  /// CONSTRAINT[_<marker>], STAGE_<n>[_<name>], IGNORE, each with an optional _suffix).
  /// @throws ParseError (malformed DXF or side file, unknown layer, unsupported entity),
  /// UnclosedLoopError (an outline with a dangling end), NonFiniteError (NaN or infinite
  /// coordinates), each naming the file, line, entity (type, handle, layer) and point;
  /// and the errors of read_json for the side file's keys.
  InputModel read_dxf(const std::string &path);

  /// As read_dxf, from the texts of the drawing and of the side file (empty: the naming
  /// rule); `source` and `side_source` name them in messages.
  InputModel read_dxf_string(const std::string &dxf, const std::string &side_json,
                             const std::string &source = "<dxf>", const std::string &side_source = "<side>");
} // namespace afd
