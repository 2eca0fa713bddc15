// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of meshing on MPI ranks (mesh_distributed, to_distributed of a MeshShare),
// run with 1, 2 and 4 processes (afd_distributed_tests): every rank meshes its own
// parts and builds its fully distributed triangulation from them, and the result is
// the serial mesh's — the same cells with the same coarse ids, the same vertices bit
// for bit with the same global ids, material, boundary and manifold ids as to_dealii
// gives the serial mesh, each cell owned once, the ghost layer exactly the cells of
// other ranks at a vertex of an owned one, and P1 and P2 DoF counts those of the
// serial mesh. The serial mesh (made on every rank for the comparison only) goes
// through the invariant checker.

#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/solver_bridge/distributed.h>

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>

#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>
#include <unordered_set>

namespace
{
  using namespace afd;
  using FullyDistributed = dealii::parallel::fullydistributed::Triangulation<2>;

  MPI_Comm world()
  {
    return MPI_COMM_WORLD;
  }

  /// A ground section: two layers (interface y = 1.2), a round tunnel in the lower
  /// one, markers 1 to 4 on the outer sides and 5 on the tunnel.
  Domain section()
  {
    DomainBuilder b("section");
    b.add_loop({{0, 0}, {6, 0}, {6, 1.2}, {0, 1.2}}, LoopKind::region, 1, {1, 2, 0, 4});
    b.add_loop({{0, 1.2}, {6, 1.2}, {6, 2}, {0, 2}}, LoopKind::region, 2, {0, 2, 3, 4});
    const dealii::Point<2>   centre(3.0, 0.7);
    const Point              c{centre[0], centre[1]};
    const Point              quarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    std::vector<CurvedPiece> pieces(4);
    for (int k = 0; k < 4; ++k)
      {
        pieces[k].start  = c + 0.3 * quarter[k];
        pieces[k].marker = 5;
      }
    for (int k = 0; k < 4; ++k)
      pieces[k].curve = {Curve::arc(pieces[k].start, pieces[(k + 1) % 4].start, c, true)};
    b.add_curved_loop(pieces, LoopKind::hole, 0);
    return b.build();
  }

  /// A GoogleTest failure unless `run` throws exactly an E whose message holds `part`.
  template <class E> void expect_refused(const std::function<void()> &run, const std::string &part)
  {
    try
      {
        run();
        ADD_FAILURE() << "nothing thrown; expected: " << part;
      }
    catch (const E &e)
      {
        EXPECT_EQ(typeid(e), typeid(E)) << e.what();
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      }
  }

  std::size_t n_edges(const Mesh &mesh)
  {
    std::unordered_set<std::uint64_t> edges;
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      for (int k = 0; k < 3; ++k)
        {
          const std::uint64_t a = mesh.triangles[3 * t + k], b = mesh.triangles[3 * t + (k + 1) % 3];
          edges.insert(std::min(a, b) << 32 | std::max(a, b));
        }
    return edges.size();
  }

  TEST(DistributedMeshing, EveryRankMeshesItsPartsAndTheCellsAreTheSerialOnes)
  {
    const unsigned rank = dealii::Utilities::MPI::this_mpi_process(world());
    MeshOptions    o;
    o.part_triangles = 2500;
    o.threads        = 1;
    const Mesher           mesher(section(), o);
    const UniformSizeField h(0.03);
    const MeshResult       serial = mesher.generate(h);
    for (const std::string &problem : check_mesh(serial.mesh, mesher.domain()))
      ADD_FAILURE() << problem;
    ASSERT_GE(serial.partition.parts, 4u);
    DealiiMeshOptions mo;
    mo.curve_manifolds = true;
    // Marker 0 (the interface) mapped to a manifold: the faces on the rim of a rank's
    // ghost layer, which have no marker, must not get it.
    mo.marker_manifold[0] = 9;
    dealii::Triangulation<2> reference;
    to_dealii(serial.mesh, reference, mo);
    std::vector<dealii::Triangulation<2>::active_cell_iterator> reference_cell(reference.n_active_cells());
    for (const auto &cell : reference.active_cell_iterators())
      reference_cell[cell->active_cell_index()] = cell;

    FullyDistributed tria(world());
    const MeshShare  share = mesh_distributed(mesher, h, tria, mo);
    ASSERT_FALSE(share.whole);
    EXPECT_EQ(tria.n_global_active_cells(), serial.mesh.n_triangles());
    // Nobody holds the whole mesh (with more than one rank).
    if (dealii::Utilities::MPI::n_mpi_processes(world()) > 1)
      {
        EXPECT_LT(share.mesh.n_triangles(), serial.mesh.n_triangles());
      }

    // Owners of every cell, from every rank.
    std::vector<unsigned> owner(serial.mesh.n_triangles(), 0);
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        owner[cell->id().get_coarse_cell_id()] = rank + 1;
    dealii::Utilities::MPI::max(owner, world(), owner);
    for (std::size_t g = 0; g < owner.size(); ++g)
      ASSERT_NE(owner[g], 0u) << "cell " << g << " is owned by no rank";
    std::vector<char> at_own(serial.mesh.n_vertices(), 0);
    for (std::size_t g = 0; g < owner.size(); ++g)
      if (owner[g] == rank + 1)
        for (int k = 0; k < 3; ++k)
          at_own[serial.mesh.triangles[3 * g + k]] = 1;
    std::set<std::uint64_t> expected_ghosts, ghosts;
    for (std::size_t g = 0; g < owner.size(); ++g)
      if (owner[g] != rank + 1)
        for (int k = 0; k < 3; ++k)
          if (at_own[serial.mesh.triangles[3 * g + k]])
            expected_ghosts.insert(g);

    for (const auto &cell : tria.active_cell_iterators())
      {
        if (cell->is_artificial())
          continue;
        const std::uint64_t g = cell->id().get_coarse_cell_id();
        ASSERT_LT(g, serial.mesh.n_triangles());
        const auto &ref = reference_cell[g];
        for (unsigned k = 0; k < 3; ++k)
          {
            const VertexId v = serial.mesh.triangles[3 * g + k];
            ASSERT_EQ(share.global_vertex.at(cell->vertex_index(k)), v) << "cell " << g;
            ASSERT_EQ(cell->vertex(k)[0], serial.mesh.points[v].x) << "cell " << g;
            ASSERT_EQ(cell->vertex(k)[1], serial.mesh.points[v].y) << "cell " << g;
          }
        EXPECT_EQ(cell->material_id(), ref->material_id());
        for (unsigned f = 0; f < cell->n_faces(); ++f)
          {
            // A ghost's face towards cells this rank does not see is a boundary of the
            // local triangulation, as in any fully distributed one.
            if (cell->is_ghost() && cell->at_boundary(f) && !ref->at_boundary(f))
              {
                EXPECT_EQ(cell->face(f)->manifold_id(), dealii::numbers::flat_manifold_id) << "cell " << g;
                continue;
              }
            EXPECT_EQ(cell->face(f)->boundary_id(), ref->face(f)->boundary_id())
                << "cell " << g << " face " << f;
            EXPECT_EQ(cell->face(f)->manifold_id(), ref->face(f)->manifold_id())
                << "cell " << g << " face " << f;
          }
        if (cell->is_ghost())
          {
            ghosts.insert(g);
            EXPECT_EQ(cell->subdomain_id() + 1, owner[g]);
          }
      }
    EXPECT_EQ(ghosts, expected_ghosts) << "rank " << rank;

    // The same spaces: P1 has a DoF per vertex, P2 one more per edge.
    const dealii::FE_SimplexP<2> p1(1), p2(2);
    dealii::DoFHandler<2>        dofs(tria);
    dofs.distribute_dofs(p1);
    EXPECT_EQ(dofs.n_dofs(), serial.mesh.n_vertices());
    dofs.distribute_dofs(p2);
    EXPECT_EQ(dofs.n_dofs(), serial.mesh.n_vertices() + n_edges(serial.mesh));
  }

  TEST(DistributedMeshingBadInput, TooFewPartsAndRanksThatDisagreeAreRefusedOnEveryRank)
  {
    const unsigned n    = dealii::Utilities::MPI::n_mpi_processes(world());
    const unsigned rank = dealii::Utilities::MPI::this_mpi_process(world());
    MeshOptions    o;
    o.part_triangles = 12000; // 2 parts at h = 0.03 (3·10^4 triangles)
    const Mesher           mesher(section(), o);
    const UniformSizeField h(0.03);
    {
      FullyDistributed tria(world());
      const MeshShare  share = [&] {
        MpiMeshComm comm(world());
        return mesher.generate_share(h, comm);
      }();
      ASSERT_GE(share.n_parts, 2u);
      ASSERT_LT(share.n_parts, 4u);
      if (n > share.n_parts)
        expect_refused<OptionError>([&] { to_distributed(share, tria); }, "parts, fewer than the");
      else
        {
          to_distributed(share, tria);
          EXPECT_EQ(tria.n_global_active_cells(), share.n_global_triangles);
        }
    }
    if (n > 1)
      {
        // Rank 0 asks for other sizes than the rest: every rank says so, none hangs.
        FullyDistributed tria(world());
        expect_refused<Error>(
            [&] { mesh_distributed(mesher, UniformSizeField(rank == 0 ? 0.03 : 0.031), tria); },
            "cut the domain differently");
        EXPECT_EQ(tria.n_active_cells(), 0u);
      }
  }
} // namespace
