// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Uses the installed afdmesh: mesh a domain, check the mesh, write it.
//   mesh_domain                  a plate with a hole (DomainBuilder), h = 0.1
//   mesh_domain INPUT [OUT.msh]  a .json or .poly input at its own sizes (h = 0.1 if none)
// Exits 1 if the mesh fails the invariant checker, 2 on an afdmesh error.
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>
#include <afd/version.h>

#include <iostream>
#include <memory>
#include <string>

// [domain]
// A 2 × 1 plate (region 1, markers 1..4 counter-clockwise from the bottom) with a
// square hole.
afd::Domain plate_with_hole()
{
  afd::DomainBuilder builder("plate");
  builder.add_loop({{0, 0}, {2, 0}, {2, 1}, {0, 1}}, afd::LoopKind::region, 1, {1, 2, 3, 4});
  builder.add_loop({{0.8, 0.3}, {1.2, 0.3}, {1.2, 0.7}, {0.8, 0.7}}, afd::LoopKind::hole, 0, {5});
  return builder.build();
}
// [domain]

int main(int argc, char **argv)
{
  std::cout << "afdmesh " << afd::version_string() << '\n';
  try
    {
      // [mesh]
      // The domain, its sizes and options: from a file (.json or .poly) or built in code.
      afd::InputModel input;
      if (argc > 1)
        input = afd::read_input(argv[1]);
      else
        input.domain = plate_with_hole();

      // The size field: the file's density points, else its uniform h, else h = 0.1.
      std::unique_ptr<afd::SizeField> size;
      if (!input.density.empty())
        size = std::make_unique<afd::DensitySizeField>(input.density, input.density_options);
      else
        size = std::make_unique<afd::UniformSizeField>(input.h.value_or(0.1));

      // Validation happens once, in the constructor (typed InputError subclasses name
      // what is wrong and where); generate() can be called again with other sizes.
      const afd::Mesher     mesher(input.domain, input.mesh_options);
      const afd::MeshResult result = mesher.generate(*size);
      const afd::Mesh      &mesh   = result.mesh;
      std::cout << mesh.n_vertices() << " vertices, " << mesh.n_triangles() << " triangles, "
                << "smallest angle " << result.quality.min_angle_deg << " degrees" << '\n';

      // Every test of afdmesh runs the invariant checker on its meshes; so can you.
      const std::vector<std::string> problems = afd::check_mesh(mesh, mesher.domain());
      for (const std::string &p : problems)
        std::cerr << "check_mesh: " << p << '\n';
      if (!problems.empty())
        return 1;

      afd::write_msh(mesh, argc > 2 ? argv[2] : "mesh_domain.msh");
      // [mesh]
    }
  catch (const afd::InputError &e) // bad input: the message says what and where
    {
      std::cerr << "input error: " << e.what() << '\n';
      return 2;
    }
  catch (const std::exception &e) // budgets, options, internal errors
    {
      std::cerr << "error: " << e.what() << '\n';
      return 2;
    }
  return 0;
}
