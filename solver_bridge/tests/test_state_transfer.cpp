// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Transfer of quadrature-point fields between unrelated meshes: constant, linear (and,
// with quadratic fits, quadratic) fields exactly on triangles and quads; a smooth field
// to the fit's order; a real stress field of a solve carried to a new mesh and found in
// equilibrium there, its reactions balancing the applied loads; removal of cells.
#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/mesher.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/dealii_mesh.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/state_transfer.h>

#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace afd;

namespace
{
  Domain rectangle(double w, double h)
  {
    DomainBuilder builder("rectangle");
    builder.add_loop({{0, 0}, {w, 0}, {w, h}, {0, h}}, LoopKind::region, 1, {1, 2, 3, 4});
    return builder.build();
  }

  Mesh checked_mesh(const Domain &domain, double h, bool quads = false)
  {
    MeshOptions options;
    if (quads)
      options.quads.kind = ElementKind::quads;
    Mesh mesh = Mesher(domain, options).generate(UniformSizeField(h)).mesh;
    for (const std::string &problem : check_mesh(mesh, domain))
      ADD_FAILURE() << problem;
    return mesh;
  }

  using Field = std::function<std::array<double, 2>(Point)>;

  /// Samples of f at three points inside every cell (not the vertices).
  CellPointField sample(const Mesh &mesh, const Field &f)
  {
    const CellMesh cells = make_mixed_cell_mesh(mesh);
    CellPointField field;
    field.n_components = 2;
    for (std::size_t c = 0; c < cells.n_cells(); ++c)
      {
        const unsigned     n = cells.n_cell_vertices(c);
        std::vector<Point> pts;
        for (unsigned k = 0; k < 3; ++k)
          {
            // Weights 4/6, 1/6, 1/6 of three of the cell's vertices, rotated.
            Point p;
            for (unsigned j = 0; j < n; ++j)
              p = p + ((j == k ? 0.6 : 0.4 / (n - 1)) * cells.points[cells.cell_vertex(c, j)]);
            pts.push_back(p);
          }
        std::vector<double> vals;
        for (const Point &p : pts)
          {
            const auto v = f(p);
            vals.insert(vals.end(), v.begin(), v.end());
          }
        field.add_cell(pts, vals);
      }
    return field;
  }

  double max_transfer_error(const Mesh &from, const Mesh &to, const Field &f, unsigned degree)
  {
    const CellPointField old = sample(from, f);
    const auto           out = transfer_point_field(from, old, to.points, {degree});
    double               err = 0;
    for (std::size_t i = 0; i < to.points.size(); ++i)
      {
        const auto e = f(to.points[i]);
        err          = std::max({err, std::abs(out[2 * i] - e[0]), std::abs(out[2 * i + 1] - e[1])});
      }
    return err;
  }
} // namespace

TEST(StateTransfer, ConstantAndLinearFieldsAreTransferredExactly)
{
  const Domain domain = rectangle(3, 2);
  const Mesh   coarse = checked_mesh(domain, 0.3), fine = checked_mesh(domain, 0.17);
  const Mesh   quads    = checked_mesh(domain, 0.25, true);
  const Field  constant = [](Point) { return std::array<double, 2>{{-4.5, 1.25}}; };
  const Field  linear   = [](Point p) {
    return std::array<double, 2>{{3 * p.x - 2 * p.y + 1, -p.x + 0.5 * p.y}};
  };
  for (unsigned degree : {1u, 2u})
    {
      EXPECT_LT(max_transfer_error(coarse, fine, constant, degree), 1e-12) << degree;
      EXPECT_LT(max_transfer_error(coarse, fine, linear, degree), 1e-11) << degree;
      EXPECT_LT(max_transfer_error(fine, coarse, linear, degree), 1e-11) << degree;
      EXPECT_LT(max_transfer_error(quads, fine, linear, degree), 1e-11) << degree;
    }
}

TEST(StateTransfer, QuadraticFitsTransferQuadraticsAndConvergeOnSmoothFields)
{
  const Domain domain    = rectangle(2, 1);
  const Field  quadratic = [](Point p) {
    return std::array<double, 2>{{p.x * p.x - 3 * p.x * p.y + 2, 0.5 * p.y * p.y + p.x}};
  };
  const Mesh a = checked_mesh(domain, 0.2), b = checked_mesh(domain, 0.13);
  EXPECT_LT(max_transfer_error(a, b, quadratic, 2), 1e-10);
  // Linear fits cannot: a visible error that halves (at least) with h.
  const double e1 = max_transfer_error(a, b, quadratic, 1);
  EXPECT_GT(e1, 1e-3);
  const Field smooth = [](Point p) {
    return std::array<double, 2>{{std::sin(2 * p.x) * std::cos(3 * p.y), p.x * p.y}};
  };
  const Mesh   a2     = checked_mesh(domain, 0.1);
  const double coarse = max_transfer_error(a, b, smooth, 2), finer = max_transfer_error(a2, b, smooth, 2);
  EXPECT_LT(finer, coarse / 3.0) << coarse << " " << finer;
}

TEST(StateTransfer, TransferredStressIsInEquilibriumOnTheNewMesh)
{
  // Pure bending σ_xx = k y, solved exactly by quadratic elements on one mesh, carried
  // to another: a linear field, so the transfer is exact and the new mesh finds it in
  // equilibrium with the same loads, the reactions balancing them.
  DomainBuilder builder("beam");
  builder.add_loop({{0, -0.5}, {4, -0.5}, {4, 0.5}, {0, 0.5}, {0, 0}}, LoopKind::region, 1, {1, 2, 3, 4, 4});
  const Domain domain     = builder.build();
  const double k          = 5.0;
  auto         problem_on = [&](const Mesh &mesh) {
    ElasticityProblem p;
    p.materials[1] = {1000.0, 0.25};
    p.boundary_fixities.push_back({4, fix_x, {}});
    p.nodal_fixities.push_back({mesh.input_vertex[4], fix_y, {}});
    p.tractions.push_back({2, [k](Point x, Point) { return Point{k * x.y, 0}; }});
    return p;
  };
  const Mesh               old_mesh = checked_mesh(domain, 0.3), new_mesh = checked_mesh(domain, 0.2);
  dealii::Triangulation<2> old_tria, new_tria;
  to_dealii(old_mesh, old_tria);
  to_dealii(new_mesh, new_tria);
  const ElasticitySolver old_solver(old_tria, 2, &old_mesh), new_solver(new_tria, 2, &new_mesh);
  const ElasticSolution  s = old_solver.solve(problem_on(old_mesh));

  CellPointField field;
  field.n_components = 3;
  for (std::size_t c = 0; c < s.stress.size(); ++c)
    {
      std::vector<double> v;
      for (const Stress &q : s.stress[c])
        v.insert(v.end(), q.begin(), q.end());
      field.add_cell(old_solver.quadrature_points()[c], v);
    }
  std::vector<Point> new_points;
  for (const auto &cell : new_solver.quadrature_points())
    new_points.insert(new_points.end(), cell.begin(), cell.end());
  const auto                       moved = transfer_point_field(old_mesh, field, new_points, {1});
  std::vector<std::vector<Stress>> stress(new_solver.quadrature_points().size());
  std::size_t                      i     = 0;
  double                           worst = 0;
  for (std::size_t c = 0; c < stress.size(); ++c)
    for (const Point &x : new_solver.quadrature_points()[c])
      {
        stress[c].push_back({{moved[3 * i], moved[3 * i + 1], moved[3 * i + 2]}});
        worst = std::max({worst, std::abs(moved[3 * i] - k * x.y), std::abs(moved[3 * i + 1]),
                          std::abs(moved[3 * i + 2])});
        ++i;
      }
  EXPECT_LT(worst, 1e-9 * k);
  const EquilibriumReport eq = new_solver.equilibrium(problem_on(new_mesh), stress);
  EXPECT_LT(eq.relative_residual, 1e-9);
  EXPECT_NEAR(eq.reaction_total.x + eq.applied_total.x, 0.0, 1e-10);
  EXPECT_NEAR(eq.reaction_total.y + eq.applied_total.y, 0.0, 1e-10);

  // A stress that is not linear (the linear-element solution, piecewise constant) is
  // not: the residual of its transfer measures the transfer error.
  const ElasticitySolver old_linear(old_tria, 1, &old_mesh);
  const ElasticSolution  s1 = old_linear.solve(problem_on(old_mesh));
  CellPointField         f1;
  f1.n_components = 3;
  for (std::size_t c = 0; c < s1.stress.size(); ++c)
    {
      std::vector<double> v;
      for (const Stress &q : s1.stress[c])
        v.insert(v.end(), q.begin(), q.end());
      f1.add_cell(old_linear.quadrature_points()[c], v);
    }
  const auto moved1 = transfer_point_field(old_mesh, f1, new_points, {1});
  i                 = 0;
  for (auto &cell : stress)
    for (Stress &q : cell)
      q = {{moved1[3 * i], moved1[3 * i + 1], moved1[3 * i + 2]}}, ++i;
  EXPECT_GT(new_solver.equilibrium(problem_on(new_mesh), stress).relative_residual, 1e-6);
}

TEST(StateTransfer, RemoveCellsKeepsTheRestAndTheNewBoundary)
{
  // A square ground with a square "tunnel" region 2 inside, its outline marker 7.
  DomainBuilder builder("excavation");
  builder.add_loop({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, LoopKind::region, 1, {1, 2, 3, 4});
  builder.add_loop({{1.5, 1.5}, {2.5, 1.5}, {2.5, 2.5}, {1.5, 2.5}}, LoopKind::region, 2, {7});
  const Domain      domain = builder.build();
  const Mesh        mesh   = checked_mesh(domain, 0.3);
  std::vector<bool> remove(mesh.n_triangles());
  double            removed_area = 0;
  for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
    if ((remove[t] = mesh.triangle_region[t] == 2))
      removed_area += mesh.triangle_area(TriangleId(t));
  const MeshSubset sub = remove_cells(mesh, remove);
  EXPECT_NEAR(removed_area, 1.0, 1e-12);
  EXPECT_NEAR(sub.mesh.total_area(), 15.0, 1e-12);
  ASSERT_EQ(sub.triangle_origin.size(), sub.mesh.n_triangles());
  for (std::size_t t = 0; t < sub.mesh.n_triangles(); ++t)
    {
      EXPECT_EQ(sub.mesh.triangle_region[t], 1);
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(sub.mesh.points[sub.mesh.triangles[3 * t + k]],
                  mesh.points[mesh.triangles[3 * sub.triangle_origin[t] + k]]);
    }
  // Every vertex is used; the wall is a boundary of the remaining mesh, with marker 7,
  // its length the outline's 4.
  std::vector<int> used(sub.mesh.n_vertices(), 0);
  for (const VertexId v : sub.mesh.triangles)
    used[v] = 1;
  for (const int u : used)
    EXPECT_EQ(u, 1);
  double wall = 0;
  for (const BoundaryEdge &e : sub.mesh.boundary_edges)
    if (e.marker == 7)
      wall += distance(sub.mesh.points[e.a], sub.mesh.points[e.b]);
  EXPECT_NEAR(wall, 4.0, 1e-12);
  std::size_t open = 0;
  for (const TriangleId n : sub.mesh.neighbors)
    open += n == invalid_index;
  EXPECT_EQ(open, sub.mesh.boundary_edges.size()); // neighbours recomputed: open exactly on the boundary
  dealii::Triangulation<2> tria;
  to_dealii(sub.mesh, tria);
  std::size_t wall_faces = 0;
  for (const auto &cell : tria.active_cell_iterators())
    for (const unsigned f : cell->face_indices())
      wall_faces += cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 7;
  EXPECT_GT(wall_faces, 8u);
  EXPECT_THROW(remove_cells(mesh, std::vector<bool>(3)), InputError);
  EXPECT_THROW(remove_cells(mesh, std::vector<bool>(mesh.n_triangles(), true)), InputError);
}
