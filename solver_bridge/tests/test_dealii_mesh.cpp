// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// afd::Mesh → deal.II: round trips (cells, area, ids), orientation checks, the nodal
// space, a Poisson solve that is exact for linear solutions and converges at the
// expected order for smooth ones, the Kelly wrapper, and the adaptive loop on a small
// case with a deal.II solve; and the mesher's .msh read back by deal.II's GridIn.
#include <afd/analysis/analysis.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/problems/l_shape_solution.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>

#include <deal.II/base/function.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <vector>

using namespace afd;

namespace
{
  /// The marker l_shape_domain() gives the boundary point p of the L-shape.
  int expected_marker(Point p)
  {
    const double eps = 1e-12;
    if (std::abs(p.x) < eps && p.y < 0)
      return 1;
    if (std::abs(p.y + 1) < eps)
      return 2;
    if (std::abs(p.x + 1) < eps)
      return 3;
    if (std::abs(p.y - 1) < eps)
      return 4;
    if (std::abs(p.x - 1) < eps)
      return 5;
    return 6; // y = 0, x > 0
  }

  Mesh mesh_of(const Domain &domain, double h)
  {
    return Mesher(domain).generate(UniformSizeField(h)).mesh;
  }

  /// Two regions (ids 3 and 7) side by side in the unit square, split at x = 0.5.
  Domain two_regions()
  {
    DomainBuilder builder("two regions");
    builder.add_loop({{0, 0}, {0.5, 0}, {0.5, 1}, {0, 1}}, LoopKind::region, 3, {1, 9, 1, 2});
    builder.add_loop({{0.5, 0}, {1, 0}, {1, 1}, {0.5, 1}}, LoopKind::region, 7, {1, 4, 1, 9});
    return builder.build();
  }

  /// A hand-made mixed mesh: the unit square as one quad [0,.5]×[0,1] and two triangles.
  Mesh mixed_square()
  {
    Mesh m;
    m.points          = {{0, 0}, {0.5, 0}, {0.5, 1}, {0, 1}, {1, 0}, {1, 1}};
    m.quads           = {0, 1, 2, 3};
    m.quad_region     = {0};
    m.triangles       = {1, 4, 5, 1, 5, 2};
    m.triangle_region = {0, 0};
    m.boundary_edges  = {{0, 1, 0, 1}, {1, 4, 0, 1}, {4, 5, 0, 2}, {5, 2, 0, 3}, {2, 3, 0, 3}, {3, 0, 0, 4}};
    return m;
  }

  class Linear : public dealii::Function<2>
  {
  public:
    double value(const dealii::Point<2> &p, unsigned = 0) const override
    {
      return 1.0 + 2.0 * p[0] - 3.0 * p[1];
    }
    dealii::Tensor<1, 2> gradient(const dealii::Point<2> &, unsigned = 0) const override
    {
      dealii::Tensor<1, 2> g;
      g[0] = 2.0;
      g[1] = -3.0;
      return g;
    }
  };

  /// u = sin(πx) sin(πy), −Δu = 2π² u.
  class Smooth : public dealii::Function<2>
  {
  public:
    double value(const dealii::Point<2> &p, unsigned = 0) const override
    {
      return std::sin(M_PI * p[0]) * std::sin(M_PI * p[1]);
    }
    dealii::Tensor<1, 2> gradient(const dealii::Point<2> &p, unsigned = 0) const override
    {
      dealii::Tensor<1, 2> g;
      g[0] = M_PI * std::cos(M_PI * p[0]) * std::sin(M_PI * p[1]);
      g[1] = M_PI * std::sin(M_PI * p[0]) * std::cos(M_PI * p[1]);
      return g;
    }
  };
  class SmoothRhs : public dealii::Function<2>
  {
  public:
    double value(const dealii::Point<2> &p, unsigned = 0) const override
    {
      return 2 * M_PI * M_PI * Smooth().value(p);
    }
  };

  double total_measure(const dealii::Triangulation<2> &tria)
  {
    double s = 0;
    for (const auto &cell : tria.active_cell_iterators())
      s += cell->measure();
    return s;
  }
} // namespace

TEST(ToDealii, TrianglesAndQuadsKeepCellsAreaAndIds)
{
  const Domain domain = l_shape_domain();
  const Mesh   tri    = mesh_of(domain, 0.15);
  for (const Mesh &mesh : {tri, split_into_quads(tri)})
    {
      dealii::Triangulation<2> tria;
      to_dealii(mesh, tria);
      ASSERT_EQ(tria.n_active_cells(), mesh.n_triangles() + mesh.n_quads());
      ASSERT_EQ(tria.n_vertices(), mesh.n_vertices());
      for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
        {
          EXPECT_EQ(tria.get_vertices()[v][0], mesh.points[v].x);
          EXPECT_EQ(tria.get_vertices()[v][1], mesh.points[v].y);
        }
      EXPECT_NEAR(total_measure(tria), 3.0, 1e-12);
      std::size_t n_boundary_faces = 0;
      for (const auto &cell : tria.active_cell_iterators())
        {
          EXPECT_GT(cell->measure(), 0.0);
          for (const unsigned f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                ++n_boundary_faces;
                const auto c = cell->face(f)->center();
                EXPECT_EQ(int(cell->face(f)->boundary_id()), expected_marker({c[0], c[1]}))
                    << "face at " << c;
              }
        }
      EXPECT_EQ(n_boundary_faces, mesh.boundary_edges.size());
      // Cell order: triangles then quads, each with the mesh's vertex set.
      for (const auto &cell : tria.active_cell_iterators())
        {
          const std::size_t c = cell->active_cell_index();
          if (cell->n_vertices() == 3)
            for (unsigned k = 0; k < 3; ++k)
              EXPECT_EQ(cell->vertex_index(k), mesh.triangles[3 * c + k]);
          else
            {
              const VertexId *q = &mesh.quads[4 * (c - mesh.n_triangles())];
              for (unsigned k = 0; k < 4; ++k)
                EXPECT_NE(std::find(q, q + 4, cell->vertex_index(k)), q + 4);
            }
        }
    }
}

TEST(ToDealii, MaterialIdsFromRegionsAndManifoldIdsFromMarkers)
{
  const Mesh        mesh = mesh_of(two_regions(), 0.1);
  DealiiMeshOptions options;
  options.marker_manifold[4] = 12;
  dealii::Triangulation<2> tria;
  to_dealii(mesh, tria, options);
  std::size_t n_manifold_faces = 0;
  for (const auto &cell : tria.active_cell_iterators())
    {
      EXPECT_EQ(cell->material_id(), cell->center()[0] < 0.5 ? 3u : 7u);
      for (const unsigned f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          {
            const bool on_right = std::abs(cell->face(f)->center()[0] - 1.0) < 1e-12;
            EXPECT_EQ(cell->face(f)->manifold_id(), on_right ? 12u : dealii::numbers::flat_manifold_id);
            n_manifold_faces += on_right;
          }
    }
  EXPECT_GT(n_manifold_faces, 5u);
}

TEST(ToDealii, MixedMeshesConvert)
{
  dealii::Triangulation<2> tria;
  to_dealii(mixed_square(), tria);
  EXPECT_EQ(tria.n_active_cells(), 3u);
  EXPECT_NEAR(total_measure(tria), 1.0, 1e-14);
  EXPECT_TRUE(tria.all_reference_cells_are_hyper_cube() == false);
}

TEST(ToDealii, RejectsClockwiseTrianglesAndBowTieQuads)
{
  Mesh cw;
  cw.points    = {{0, 0}, {1, 0}, {0, 1}};
  cw.triangles = {0, 2, 1};
  dealii::Triangulation<2> tria;
  EXPECT_THROW(to_dealii(cw, tria), InputError);

  Mesh bow = mixed_square();
  bow.triangles.clear();
  bow.triangle_region.clear();
  bow.quads = {0, 1, 3, 2}; // lexicographic order given as if it were counter-clockwise
  EXPECT_THROW(to_dealii(bow, tria), InputError);

  Mesh negative            = mixed_square();
  negative.triangle_region = {-1, 0};
  EXPECT_THROW(to_dealii(negative, tria), InputError);
}

TEST(NodalSpace, NodalVectorsRoundTripAndLinearSolutionsAreExact)
{
  const Mesh tri = mesh_of(l_shape_domain(), 0.2);
  for (const Mesh &mesh : {tri, split_into_quads(tri), mixed_square()})
    {
      dealii::Triangulation<2> tria;
      to_dealii(mesh, tria);
      const NodalSpace space(tria);
      EXPECT_EQ(space.n_dofs(), mesh.n_vertices());
      std::vector<double> nodal(mesh.n_vertices());
      for (std::size_t v = 0; v < nodal.size(); ++v)
        nodal[v] = 1.0 + 2.0 * mesh.points[v].x - 3.0 * mesh.points[v].y;
      EXPECT_EQ(space.to_nodal(space.from_nodal(nodal)), nodal);

      const Linear exact;
      const auto u = solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, {0, 1, 2, 3, 4, 5, 6});
      const auto e = compute_errors(space, u, exact);
      EXPECT_LT(e.l2, 1e-10);
      EXPECT_LT(e.h1, 1e-9);
      const auto solved = space.to_nodal(u);
      for (std::size_t v = 0; v < nodal.size(); ++v)
        EXPECT_NEAR(solved[v], nodal[v], 1e-10);
    }
}

// Regression: hanging-node constraints and boundary values must be built in one
// AffineConstraints before it is closed (a copy of the closed hanging-node object
// silently ignored the boundary values on locally refined meshes).
TEST(NodalSpace, LocallyRefinedQuadMeshesWithHangingNodesSolveLinearSolutionsExactly)
{
  dealii::Triangulation<2> tria;
  to_dealii(split_into_quads(mesh_of(l_shape_domain(), 0.4)), tria);
  for (int step = 0; step < 3; ++step)
    {
      tria.begin_active()->set_refine_flag();
      tria.execute_coarsening_and_refinement();
    }
  const NodalSpace space(tria);
  EXPECT_GT(space.hanging_node_constraints().n_constraints(), 0u);
  const Linear exact;
  const auto   e = compute_errors(
        space, solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, {1, 2, 3, 4, 5, 6}), exact);
  EXPECT_LT(e.h1, 1e-9);
  EXPECT_LT(e.l2, 1e-10);
}

TEST(NodalSpace, SmoothSolutionsConvergeAtTheExpectedOrder)
{
  const Domain square = two_regions();
  for (const bool quads : {false, true})
    {
      SCOPED_TRACE(quads ? "quads" : "triangles");
      ErrorNorms e[2];
      for (int level = 0; level < 2; ++level)
        {
          Mesh mesh = mesh_of(square, level == 0 ? 0.1 : 0.05);
          if (quads)
            mesh = split_into_quads(mesh);
          dealii::Triangulation<2> tria;
          to_dealii(mesh, tria);
          const NodalSpace space(tria);
          e[level] = compute_errors(space, solve_poisson(space, SmoothRhs(), Smooth(), {1, 2, 4}), Smooth());
        }
      EXPECT_GT(e[0].h1 / e[1].h1, 1.7);
      EXPECT_LT(e[0].h1 / e[1].h1, 2.4);
      EXPECT_GT(e[0].l2 / e[1].l2, 3.2);
    }
}

TEST(Kelly, OneValuePerCellAndMixedMeshesAreRefused)
{
  const Mesh tri = mesh_of(l_shape_domain(), 0.2);
  for (const Mesh &mesh : {tri, split_into_quads(tri)})
    {
      dealii::Triangulation<2> tria;
      to_dealii(mesh, tria);
      const NodalSpace space(tria);
      const auto       u     = solve_poisson(space, SmoothRhs(), Smooth(), {1, 2, 3, 4, 5, 6});
      const auto       error = kelly_cell_error(space, u);
      ASSERT_EQ(error.size(), tria.n_active_cells());
      double sum = 0;
      for (const double e : error)
        {
          EXPECT_GE(e, 0.0);
          sum += e;
        }
      EXPECT_GT(sum, 0.0);
      // A linear solution has no gradient jumps.
      const auto linear = kelly_cell_error(
          space, solve_poisson(space, dealii::Functions::ZeroFunction<2>(), Linear(), {1, 2, 3, 4, 5, 6}));
      for (const double e : linear)
        EXPECT_LT(e, 1e-8);
    }
  dealii::Triangulation<2> tria;
  to_dealii(mixed_square(), tria);
  const NodalSpace space(tria);
  EXPECT_THROW(kelly_cell_error(space, dealii::Vector<double>(space.n_dofs())), InputError);
}

// The loop with a deal.II solve on the L-shape: the H1 error falls each cycle and the
// recovery estimate tracks it.
TEST(AdaptiveLoopWithDealii, LShapeErrorFallsAndTheEstimateTracksIt)
{
  class Singular : public dealii::Function<2>
  {
  public:
    double value(const dealii::Point<2> &p, unsigned = 0) const override
    {
      double t = std::atan2(p[1], p[0]);
      if (t < 0)
        t += 2 * M_PI;
      return std::pow(p.norm(), 2.0 / 3.0) * std::sin(2.0 * t / 3.0);
    }
    dealii::Tensor<1, 2> gradient(const dealii::Point<2> &p, unsigned = 0) const override
    {
      double t = std::atan2(p[1], p[0]);
      if (t < 0)
        t += 2 * M_PI;
      const double         r  = std::max(p.norm(), 1e-300);
      const double         ur = 2.0 / 3.0 * std::pow(r, -1.0 / 3.0) * std::sin(2 * t / 3);
      const double         ut = 2.0 / 3.0 * std::pow(r, -1.0 / 3.0) * std::cos(2 * t / 3); // (1/r) ∂u/∂θ
      dealii::Tensor<1, 2> g;
      g[0] = ur * std::cos(t) - ut * std::sin(t);
      g[1] = ur * std::sin(t) + ut * std::cos(t);
      return g;
    }
  };
  AdaptiveLoopOptions options;
  options.initial_h  = 0.2;
  options.max_cycles = 4;
  options.growth     = 2.0;
  AdaptiveLoop        loop(l_shape_domain(), options);
  std::vector<double> h1;
  const auto          reports = loop.run([&](const CycleInput &in) {
    dealii::Triangulation<2> tria;
    to_dealii(*in.mesh, tria);
    const NodalSpace space(tria);
    const Singular   exact;
    const auto u = solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, {1, 2, 3, 4, 5, 6});
    h1.push_back(compute_errors(space, u, exact).h1);
    CycleSolution sol;
    sol.nodal = space.to_nodal(u);
    return sol;
  });
  ASSERT_EQ(reports.size(), 4u);
  for (std::size_t c = 0; c < reports.size(); ++c)
    {
      if (c > 0)
        {
          EXPECT_LT(h1[c], 0.85 * h1[c - 1]);
        }
      const double effectivity = reports[c].estimate / h1[c];
      EXPECT_GT(effectivity, 0.5);
      EXPECT_LT(effectivity, 1.5);
    }
}

// The mesher's own mixed and all-quad meshes (§5) go through the same path: every cell
// positively oriented in deal.II, linear solutions exact with the hp collections.
TEST(ToDealii, MesherMixedAndAllQuadMeshesConvertAndSolve)
{
  for (const ElementKind kind : {ElementKind::mixed, ElementKind::quads})
    {
      SCOPED_TRACE(element_kind_name(kind));
      MeshOptions options;
      options.quads.kind = kind;
      const Mesh mesh    = Mesher(l_shape_domain(), options).generate(UniformSizeField(0.2)).mesh;
      ASSERT_GT(mesh.n_quads(), 0u);
      EXPECT_EQ(mesh.n_triangles() == 0, kind == ElementKind::quads);
      dealii::Triangulation<2> tria;
      to_dealii(mesh, tria);
      EXPECT_EQ(tria.n_active_cells(), mesh.n_triangles() + mesh.n_quads());
      EXPECT_NEAR(total_measure(tria), 3.0, 1e-12);
      const NodalSpace space(tria);
      const Linear     exact;
      const auto       e = compute_errors(
                space, solve_poisson(space, dealii::Functions::ZeroFunction<2>(), exact, {1, 2, 3, 4, 5, 6}),
                exact);
      EXPECT_LT(e.h1, 1e-9);
    }
}

namespace
{
  /// Reads a .msh file with deal.II's own reader, as a deal.II user would.
  void read_with_grid_in(const std::string &path, dealii::Triangulation<2> &tria)
  {
    dealii::GridIn<2> grid_in;
    grid_in.attach_triangulation(tria);
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    grid_in.read_msh(in);
  }

  /// Checks a triangulation read back from a .msh against the mesh written: the same
  /// cells and area, material id = region of the mesh cell with the same corners,
  /// boundary id = marker of the mesh edge with the same ends. Vertices are matched by
  /// their coordinates, which the writer keeps bit for bit, not by their numbers.
  void expect_cells_and_ids_of(const Mesh &mesh, const dealii::Triangulation<2> &tria)
  {
    EXPECT_EQ(tria.n_active_cells(), mesh.n_triangles() + mesh.n_quads());
    std::map<std::pair<double, double>, VertexId> vertex_at;
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      vertex_at.emplace(std::make_pair(mesh.points[v].x, mesh.points[v].y), VertexId(v));
    auto mesh_vertex = [&](const dealii::Point<2> &p) {
      const auto it = vertex_at.find({p[0], p[1]});
      EXPECT_NE(it, vertex_at.end()) << "vertex " << p << " is not a mesh point";
      return it == vertex_at.end() ? invalid_index : it->second;
    };

    // Cells by their sorted corners; edges by their ends, counted to find the mesh
    // boundary (an edge of one cell).
    std::map<std::vector<VertexId>, int>         region_of;
    std::map<std::pair<VertexId, VertexId>, int> n_cells_at;
    double                                       area     = 0.0;
    auto                                         add_cell = [&](const VertexId *v, unsigned n, int region) {
      std::vector<VertexId> corners(v, v + n);
      for (unsigned k = 0; k < n; ++k)
        {
          const VertexId a = v[k], b = v[(k + 1) % n];
          ++n_cells_at[{std::min(a, b), std::max(a, b)}];
          area += 0.5 * (mesh.points[a].x * mesh.points[b].y - mesh.points[b].x * mesh.points[a].y);
        }
      std::sort(corners.begin(), corners.end());
      region_of[corners] = region;
    };
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      add_cell(&mesh.triangles[3 * t], 3, mesh.triangle_region[t]);
    for (std::size_t q = 0; q < mesh.n_quads(); ++q)
      add_cell(&mesh.quads[4 * q], 4, mesh.quad_region[q]);
    std::map<std::pair<VertexId, VertexId>, int> marker_of;
    for (const BoundaryEdge &e : mesh.boundary_edges)
      marker_of[{std::min(e.a, e.b), std::max(e.a, e.b)}] = e.marker;
    std::size_t n_mesh_boundary_edges = 0;
    for (const auto &[edge, n] : n_cells_at)
      n_mesh_boundary_edges += n == 1;

    double      measure          = 0.0;
    std::size_t n_boundary_faces = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        measure += cell->measure();
        std::vector<VertexId> corners;
        for (const unsigned k : cell->vertex_indices())
          corners.push_back(mesh_vertex(cell->vertex(k)));
        std::sort(corners.begin(), corners.end());
        const auto region = region_of.find(corners);
        ASSERT_NE(region, region_of.end()) << "cell at " << cell->center() << " is not a mesh cell";
        EXPECT_EQ(int(cell->material_id()), region->second) << "cell at " << cell->center();
        for (const unsigned f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              ++n_boundary_faces;
              const auto     face = cell->face(f);
              const VertexId a = mesh_vertex(face->vertex(0)), b = mesh_vertex(face->vertex(1));
              const auto     marker = marker_of.find({std::min(a, b), std::max(a, b)});
              ASSERT_NE(marker, marker_of.end()) << "face at " << face->center();
              EXPECT_EQ(int(face->boundary_id()), marker->second) << "face at " << face->center();
            }
      }
    EXPECT_NEAR(measure, area, 1e-12 * area);
    EXPECT_EQ(n_boundary_faces, n_mesh_boundary_edges);
  }
} // namespace

// The mesher's .msh for deal.II users who read files rather than call to_dealii:
// deal.II 9.4's GridIn::read_msh refuses an entity with several physical tags, which
// the analysis groups (stage sets, groups on markers) give, and 6-node triangles (so
// the mesh here is linear). With MshOptions::one_tag_per_entity (afdmesh
// --msh-one-tag) it reads the file with material id = region id and boundary id =
// marker. The all-quad mesh goes through the plain writer.
TEST(ReadMsh, OneTagPerEntityReadsBackWithRegionsAndMarkers)
{
  // Two regions (1, 2) meeting at x = 2 (marker 7, inside: not written), markers 1..4
  // on the outside, a fixity on two markers and a point, a load on a marker, a stage.
  const InputModel            model  = read_json_string(R"({
    "loops": [ { "region": 1, "points": [[0, 0], [2, 0], [2, 2], [0, 2]], "markers": [1, 7, 3, 4] },
               { "region": 2, "points": [[2, 0], [4, 0], [4, 2], [2, 2]], "markers": [1, 2, 3, 7] } ],
    "materials": [ { "region": 1, "name": "sand" }, { "region": 2, "name": "clay" } ],
    "boundary_conditions": [ { "marker": 1, "fix": "xy" }, { "marker": 4, "fix": "x" },
                             { "point": [4, 2], "fix": "y" } ],
    "loads": [ { "marker": 3, "traction": [0, -10] } ],
    "stages": [ { "name": "pit", "points": [[2.5, 0.5], [3.5, 0.5], [3.5, 1.5], [2.5, 1.5]] } ] })");
  const Mesh                  mesh   = Mesher(model.domain).generate(UniformSizeField(0.25)).mesh;
  const std::vector<StageSet> stages = compute_stage_sets(mesh, model.analysis.stages);
  ASSERT_FALSE(stages.empty());
  ASSERT_FALSE(stages[0].elements.empty());
  MshOptions one_tag;
  one_tag.one_tag_per_entity = true;

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("afd_bridge_msh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "analysis.msh").string();
  write_msh(mesh, model.analysis, stages, path, one_tag);
  {
    dealii::Triangulation<2> tria;
    read_with_grid_in(path, tria);
    expect_cells_and_ids_of(mesh, tria);
    std::set<dealii::types::material_id> materials;
    for (const auto &cell : tria.active_cell_iterators())
      materials.insert(cell->material_id());
    EXPECT_EQ(materials, (std::set<dealii::types::material_id>{1, 2}));
  }
#if !DEAL_II_VERSION_GTE(9, 5, 0)
  // Without the option the same file has entities with two tags, which 9.4 refuses:
  // the case above really needs it.
  write_msh(mesh, model.analysis, stages, (dir / "groups.msh").string());
  {
    dealii::Triangulation<2> tria;
    EXPECT_ANY_THROW(read_with_grid_in((dir / "groups.msh").string(), tria));
  }
#endif

  MeshOptions quads;
  quads.quads.kind     = ElementKind::quads;
  const Mesh quad_mesh = Mesher(model.domain, quads).generate(UniformSizeField(0.25)).mesh;
  ASSERT_GT(quad_mesh.n_quads(), 0u);
  write_msh(quad_mesh, (dir / "quads.msh").string(), one_tag);
  {
    dealii::Triangulation<2> tria;
    read_with_grid_in((dir / "quads.msh").string(), tria);
    expect_cells_and_ids_of(quad_mesh, tria);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
