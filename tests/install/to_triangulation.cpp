// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Uses the installed afdmesh (component bridge): an afd::Mesh as a
// dealii::Triangulation<2>, triangles and then the same mesh turned into quads.
// Exits 1 if the triangulation does not have the mesh's cells.
#include <afd/mesher.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>

#include <deal.II/grid/tria.h>

#include <iostream>

int main()
{
  // [to_dealii]
  afd::DomainBuilder builder("L-shape");
  builder.add_loop({{0, 0}, {0, -1}, {-1, -1}, {-1, 1}, {1, 1}, {1, 0}}, afd::LoopKind::region, 0,
                   {1, 2, 3, 4, 5, 6});
  const afd::Mesher mesher(builder.build());
  const afd::Mesh   mesh = mesher.generate(afd::UniformSizeField(0.2)).mesh;

  // Vertex v of the mesh is vertex v of the triangulation, cells come triangles first
  // then quads; material ids are region ids, boundary ids the segment markers.
  dealii::Triangulation<2> tria;
  afd::to_dealii(mesh, tria);
  // [to_dealii]
  std::cout << tria.n_active_cells() << " cells for " << mesh.n_triangles() << " triangles\n";
  if (tria.n_active_cells() != mesh.n_triangles() || tria.n_vertices() != mesh.n_vertices())
    return 1;

  // All quads: each triangle split into three (split_into_quads, adaptive_loop.h), then as before.
  const afd::Mesh          quads = afd::split_into_quads(mesh);
  dealii::Triangulation<2> quad_tria;
  afd::to_dealii(quads, quad_tria);
  std::cout << quad_tria.n_active_cells() << " cells for " << quads.n_quads() << " quads\n";
  return quad_tria.n_active_cells() == quads.n_quads() ? 0 : 1;
}
