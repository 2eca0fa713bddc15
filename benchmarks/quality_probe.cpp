// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The C++ side of benchmarks/quality_vs_gmsh.py: the size field of an input file as the
// command line builds it (--h, else the input's density points with its "size" options,
// else its "h"), and afdmesh's own quality measures applied to any triangle mesh, so that
// afdmesh's and Gmsh's meshes are judged by the same code against the same field.
//
// Usage:
//   quality_probe field INPUT [--h H]
//     "uniform H", or "grid X0 Y0 CELL NX NY" and then the NX·NY node values row by row:
//     the gradation-limited density field is bilinear between these nodes, so the grid
//     reproduces it exactly (the script checks that against "sample").
//   quality_probe sample INPUT [--h H] < points
//     h at each "x y" line of stdin, one value a line.
//   quality_probe measure INPUT MESH [--h H]
//     MESH: "n_points n_triangles", then "x y" lines, then "a b c" lines (0-based).
//     Prints one JSON object: triangles, mean / max f_T, min / max angle, the edges'
//     length / h(midpoint) median and share in [0.7, 1.4].

#include "rules.h"

#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/pipeline/quality.h>
#include <afd/sizing/size_field.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

namespace
{
  struct Field
  {
    std::unique_ptr<afd::SizeField> size;
    std::optional<double>           uniform;
    afd::DensityFieldOptions        options;
  };

  // As mesher/cli/main.cpp's make_size_field (without --paper-h or --density FILE).
  Field make_field(afd::InputModel &model, std::optional<double> h)
  {
    Field f;
    if (!h && model.density.empty())
      h = model.h;
    if (h)
      {
        f.uniform = *h;
        f.size    = std::make_unique<afd::UniformSizeField>(*h);
        return f;
      }
    if (model.density.empty())
      throw afd::OptionError("no element size given: use --h H, or \"h\" / \"density\" in the input");
    model.density_options.bounds = model.domain.bounding_box();
    f.options                    = model.density_options;
    f.size = std::make_unique<afd::DensitySizeField>(model.density, model.density_options);
    return f;
  }

  afd::Location in_file(const std::string &path)
  {
    afd::Location l;
    l.file = path;
    return l;
  }

  afd::Mesh read_mesh(const std::string &path)
  {
    std::ifstream in(path);
    std::size_t   np = 0, nt = 0;
    if (!(in >> np >> nt))
      throw afd::ParseError("cannot read the counts", in_file(path));
    afd::Mesh m;
    m.points.resize(np);
    for (afd::Point &p : m.points)
      in >> p.x >> p.y;
    m.triangles.resize(3 * nt);
    for (afd::VertexId &v : m.triangles)
      in >> v;
    if (!in)
      throw afd::ParseError("truncated mesh file", in_file(path));
    for (const afd::VertexId v : m.triangles)
      if (v >= np)
        throw afd::ParseError("vertex index out of range", in_file(path));
    m.vertex_flags.assign(np, 0);
    m.triangle_region.assign(nt, 0);
    return m;
  }
} // namespace

int main(int argc, char **argv)
{
  CLI::App    app{"Size field and quality measures for benchmarks/quality_vs_gmsh.py"};
  std::string mode, input, mesh_file;
  double      h = 0;
  app.add_option("mode", mode, "field, sample or measure")->required();
  app.add_option("input", input, "Domain file (.json or .poly)")->required();
  app.add_option("mesh", mesh_file, "measure: the mesh to judge");
  app.add_option("--h", h, "Uniform target edge length instead of the input's sizes");
  CLI11_PARSE(app, argc, argv);
  try
    {
      afd::InputModel model = afd::read_input(input);
      Field           field = make_field(model, h > 0 ? std::optional<double>(h) : std::nullopt);
      if (mode == "field")
        {
          if (field.uniform)
            {
              std::printf("uniform %.17g\n", *field.uniform);
              return 0;
            }
          const auto  *density = dynamic_cast<const afd::DensitySizeField *>(field.size.get());
          const double cell    = density->gradation_grid_spacing();
          if (!(cell > 0))
            throw afd::OptionError("quality_probe: a density field without a gradation limit is not "
                                   "gridded; give the input a \"size\": {\"gradation\": G}");
          // The grid of DensitySizeField::Impl::build_gradation_grid, rebuilt from the
          // public figures: the same padding and node count, checked by the script.
          const afd::BoundingBox &box   = field.options.bounds;
          const double            lower = density->h_min();
          const double            pad   = 0.02 * std::max(box.diagonal(), lower) + lower;
          const double            w = box.width() + 2 * pad, hgt = box.height() + 2 * pad;
          const std::size_t nx = std::max<std::size_t>(static_cast<std::size_t>(std::ceil(w / cell)) + 1, 2);
          const std::size_t ny =
              std::max<std::size_t>(static_cast<std::size_t>(std::ceil(hgt / cell)) + 1, 2);
          const double x0 = box.lo.x - pad, y0 = box.lo.y - pad;
          std::printf("grid %.17g %.17g %.17g %zu %zu\n", x0, y0, cell, nx, ny);
          for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i)
              std::printf("%.17g\n", field.size->h({x0 + double(i) * cell, y0 + double(j) * cell}));
          return 0;
        }
      if (mode == "sample")
        {
          double x = 0, y = 0;
          while (std::cin >> x >> y)
            std::printf("%.17g\n", field.size->h({x, y}));
          return 0;
        }
      if (mode == "measure")
        {
          if (mesh_file.empty())
            throw afd::OptionError("measure needs a mesh file");
          const afd::Mesh           m = read_mesh(mesh_file);
          const afd::QualityReport  q = afd::measure_quality(m);
          const afd::SizeConformity s = afd::measure_size_conformity(m, *field.size);
          std::printf("{\"triangles\": %zu, \"mean_f\": %.6f, \"max_f\": %.6f, \"min_angle\": %.4f, "
                      "\"max_angle\": %.4f, \"ratio_median\": %.5f, \"in_range\": %.6f, \"n_edges\": %zu}\n",
                      m.n_triangles(), q.triangles.mean, q.triangles.max, q.min_angle_deg, q.max_angle_deg,
                      s.median, s.share_in_range, s.n_edges);
          return 0;
        }
      throw afd::OptionError("unknown mode '" + mode + "': use field, sample or measure");
    }
  catch (const afd::Error &e)
    {
      std::fprintf(stderr, "quality_probe: %s\n", e.what());
      return 1;
    }
}
