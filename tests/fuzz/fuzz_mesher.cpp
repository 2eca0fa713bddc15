// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// libFuzzer target: the whole pipeline on random polygons. The bytes give the options
// (repairs on or off, the front method, h) and then vertices on a 256 × 256 grid (so collinear runs,
// duplicates, touching and crossing edges are frequent): the first loop is the outer
// boundary, a 0xFF byte starts a hole loop, 0xFE an interior constraint; 0xFD x y puts
// a hole seed at (x + 1/4, y + 1/4), 0xFC x y r a closed constraint circle of four arcs
// about (x, y) with radius 1 + r / 4 (seeds and arcs together make parts between
// curves that no element holds). Every input is meshed (and the mesh must pass the
// invariant checker) or rejected with an afd::Error.
#include <afd/check/mesh_check.h>
#include <afd/mesher.h>

#include "fuzz_common.h"

#include <array>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  if (size < 8)
    return 0;
  const std::uint8_t flags = data[0];
  const double       h     = 256.0 / (4 + data[1] % 28);
  afd::MeshOptions   options;
  options.merge_duplicates = flags & 1;
  options.drop_zero_length = flags & 2;
  options.split_on_segment = flags & 4;
  options.merge_overlaps   = flags & 8;
  options.split_crossings  = flags & 16;
  if (flags & 32)
    options.front.method = afd::FrontMethod::frontal_delaunay;
  options.max_elements = 20000; // bounded work per input

  std::vector<std::vector<afd::Point>> loops(1), polylines;
  std::vector<afd::Point>              seeds;
  std::vector<std::array<double, 3>>   circles;
  std::vector<afd::Point>             *current = &loops.back();
  for (std::size_t i = 2; i + 1 < size; i += 2)
    {
      if (data[i] == 0xFD && i + 2 < size)
        {
          seeds.push_back({data[i + 1] + 0.25, data[i + 2] + 0.25});
          ++i; // three bytes
          continue;
        }
      if (data[i] == 0xFC && i + 3 < size)
        {
          circles.push_back({double(data[i + 1]), double(data[i + 2]), 1.0 + data[i + 3] / 4.0});
          i += 2; // four bytes
          continue;
        }
      if (data[i] == 0xFF || data[i] == 0xFE)
        {
          if (data[i] == 0xFF)
            loops.emplace_back(), current = &loops.back();
          else
            polylines.emplace_back(), current = &polylines.back();
          --i; // a marker is one byte
          continue;
        }
      current->push_back({double(data[i]), double(data[i + 1])});
    }
  try
    {
      afd::DomainBuilder builder("fuzz");
      for (std::size_t l = 0; l < loops.size(); ++l)
        builder.add_loop(loops[l], l == 0 ? afd::LoopKind::region : afd::LoopKind::hole, 0);
      for (const auto &p : polylines)
        builder.add_polyline(p);
      for (const auto &[x, y, r] : circles)
        {
          const afd::Point              c{x, y};
          const afd::Point              quarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}}; // exact
          std::vector<afd::CurvedPiece> pieces(4);
          for (int k = 0; k < 4; ++k)
            pieces[k].start = c + r * quarter[k];
          for (int k = 0; k < 4; ++k)
            pieces[k].curve = {afd::Curve::arc(pieces[k].start, pieces[(k + 1) % 4].start, c, true)};
          builder.add_curved_polyline(pieces, true);
        }
      for (const afd::Point &p : seeds)
        builder.add_hole_seed(p);
      const afd::Mesher              mesher(builder.build(), options);
      const afd::MeshResult          r        = mesher.generate(afd::UniformSizeField(h));
      const std::vector<std::string> problems = afd::check_mesh(r.mesh, mesher.domain());
      if (!problems.empty())
        afd::fuzz::fail("invalid mesh: " + problems.front());
    }
  catch (const afd::Error &)
    {
    }
  return 0;
}
