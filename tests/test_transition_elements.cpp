// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Element order per region that stays conforming: where a linear region meets a
// quadratic one, the linear elements on the interface become transition elements that
// share the quadratic neighbours' midside nodes (make_higher_order). The tests: both
// sides of every interface have the same nodes (straight and curved interfaces,
// triangles and quads), the checker finds a mesh where one side lacks the node, every
// output writes the transition elements, and a P1/P2 patch test across the interface
// reproduces a linear field to round-off (and fails without the transition elements).
#include <afd/analysis/analysis.h>
#include <afd/check/mesh_check.h>
#include <afd/core/topology.h>
#include <afd/io/io.h>
#include <afd/mesher.h>
#include <afd/sizing/size_field.h>

#include "support/test_util.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <set>

using namespace afd;

namespace
{
  /// A 2 × 2 square of region 1 (order 1) around a disk (straight: a square) of region
  /// 2 (order 2), meshed with triangles or all quads.
  struct Mixed
  {
    InputModel input;
    Domain     domain;
    MeshResult result;
  };

  Mixed mesh_mixed(bool curved, ElementKind kind, double h = 0.2)
  {
    const std::string inner = curved ? R"("circle": { "centre": [1, 1], "radius": 0.55 })"
                                     : R"("points": [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]])";
    Mixed             m;
    m.input = read_json_string(R"({ "loops": [
        { "region": 1, "points": [[0, 0], [2, 0], [2, 2], [0, 2]], "markers": 1 },
        { "region": 2, )" + inner +
                               R"( } ],
      "materials": [ { "region": 1, "order": 1 }, { "region": 2, "order": 2 } ] })");
    MeshOptions options;
    options.quads.kind = kind;
    Mesher mesher(m.input.domain, options);
    m.domain = mesher.domain();
    m.result = mesher.generate(UniformSizeField(h));
    make_higher_order(m.result.mesh, m.domain, m.input.analysis);
    return m;
  }

  /// Every element edge by key: the midside node of each element using it.
  std::map<std::uint64_t, std::vector<VertexId>> edge_nodes(const Mesh &mesh)
  {
    std::map<std::uint64_t, std::vector<VertexId>> out;
    auto add = [&](const std::vector<VertexId> &cells, const std::vector<VertexId> &midside, std::size_t n) {
      for (std::size_t c = 0; c < cells.size() / n; ++c)
        for (std::size_t k = 0; k < n; ++k)
          out[edge_key(cells[n * c + k], cells[n * c + (k + 1) % n])].push_back(
              midside.empty() ? invalid_index : midside[n * c + k]);
    };
    add(mesh.triangles, mesh.triangle_midside, 3);
    add(mesh.quads, mesh.quad_midside, 4);
    return out;
  }

  /// The interface checks of one mixed mesh: valid, transition elements present, every
  /// edge's node shared by all its elements, nodes only on quadratic elements' edges.
  void expect_conforming(const Mixed &m, const char *what)
  {
    const Mesh &mesh = m.result.mesh;
    SCOPED_TRACE(what);
    afd::test::expect_valid(mesh, m.domain);
    std::size_t n_transition = 0, n_quadratic = 0;
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        n_transition += is_transition_triangle(mesh, t);
        n_quadratic += mesh.element_order[t] == 2;
        EXPECT_EQ(mesh.element_order[t], mesh.triangle_region[t] == 2 ? 2 : 1) << what;
      }
    for (std::size_t q = 0; q < mesh.n_quads(); ++q)
      {
        n_transition += is_transition_quad(mesh, q);
        n_quadratic += mesh.quad_order[q] == 2;
      }
    EXPECT_GT(n_quadratic, 20u) << what;
    EXPECT_GT(n_transition, 8u) << what;
    // An edge's elements all have its node or none has; an edge has a node exactly when
    // a quadratic element uses it.
    std::set<std::uint64_t> quadratic_edges;
    auto mark = [&](const std::vector<VertexId> &cells, const std::vector<std::uint8_t> &order,
                    std::size_t n) {
      for (std::size_t c = 0; c < order.size(); ++c)
        if (order[c] == 2)
          for (std::size_t k = 0; k < n; ++k)
            quadratic_edges.insert(edge_key(cells[n * c + k], cells[n * c + (k + 1) % n]));
    };
    mark(mesh.triangles, mesh.element_order, 3);
    mark(mesh.quads, mesh.quad_order, 4);
    std::size_t n_interface = 0;
    for (const auto &[key, nodes] : edge_nodes(mesh))
      {
        for (VertexId v : nodes)
          EXPECT_EQ(v, nodes.front()) << what << ": edge " << key << " not shared";
        EXPECT_EQ(nodes.front() != invalid_index, quadratic_edges.count(key) == 1) << what;
        n_interface += nodes.size() == 2 && nodes.front() != invalid_index && quadratic_edges.count(key) == 1;
      }
    EXPECT_GT(n_interface, n_transition / 2) << what;
  }

  // Linear and quadratic Lagrange functions with transition elements: the shape
  // functions (and their gradients) of a triangle with midside nodes on some edges,
  // Bathe §5.3.1. Node order: corners, then the midside nodes present in edge order.
  struct ShapeValues
  {
    std::vector<VertexId> nodes;
    std::vector<Point>    gradients;
  };

  ShapeValues triangle_shape(const Mesh &mesh, std::size_t t, const double l[3])
  {
    const Point a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
    // ∇λ_i of the affine map (straight edges: the test domain's interfaces are).
    const double area2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    const Point  g[3]  = {{(b.y - c.y) / area2, (c.x - b.x) / area2},
                          {(c.y - a.y) / area2, (a.x - c.x) / area2},
                          {(a.y - b.y) / area2, (b.x - a.x) / area2}};
    ShapeValues  s;
    const bool   full = mesh.element_order[t] == 2;
    for (int i = 0; i < 3; ++i)
      {
        s.nodes.push_back(mesh.triangles[3 * t + i]);
        s.gradients.push_back(g[i]);
      }
    for (int k = 0; k < 3; ++k)
      {
        const VertexId m = mesh.triangle_midside[3 * t + k];
        if (m == invalid_index)
          continue;
        EXPECT_TRUE(full || is_transition_triangle(mesh, t));
        const int   i = k, j = (k + 1) % 3;
        const Point gm = 4.0 * (l[j] * g[i] + l[i] * g[j]); // ∇(4 λ_i λ_j)
        s.nodes.push_back(m);
        s.gradients.push_back(gm);
        s.gradients[i] = s.gradients[i] - 0.5 * gm;
        s.gradients[j] = s.gradients[j] - 0.5 * gm;
      }
    return s;
  }

  /// The Laplace patch test: u = 1 + 2x − 3y on the boundary nodes, the discrete
  /// harmonic extension inside (3-point rule, exact for these gradients on straight
  /// triangles); the largest nodal error.
  double patch_test_error(const Mesh &mesh)
  {
    const std::size_t                   n     = mesh.n_vertices();
    auto                                exact = [](Point p) { return 1.0 + 2.0 * p.x - 3.0 * p.y; };
    std::vector<Eigen::Triplet<double>> entries;
    const double                        gp[3][3] = {
                               {2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}};
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        const Point  a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
        const double area = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
        for (const auto &l : gp)
          {
            const ShapeValues s = triangle_shape(mesh, t, l);
            for (std::size_t i = 0; i < s.nodes.size(); ++i)
              for (std::size_t j = 0; j < s.nodes.size(); ++j)
                entries.emplace_back(s.nodes[i], s.nodes[j],
                                     area / 3.0 * dot(s.gradients[i], s.gradients[j]));
          }
      }
    Eigen::SparseMatrix<double> K(n, n);
    K.setFromTriplets(entries.begin(), entries.end());
    // Nodes used by elements; the outer boundary (x or y at 0 or 2) prescribed.
    std::vector<char> used(n, 0), fixed(n, 0);
    for (VertexId v : mesh.triangles)
      used[v] = 1;
    for (VertexId v : mesh.triangle_midside)
      if (v != invalid_index)
        used[v] = 1;
    std::vector<int> index(n, -1);
    int              n_free = 0;
    for (std::size_t v = 0; v < n; ++v)
      {
        const Point p = mesh.points[v];
        fixed[v]      = p.x < 1e-12 || p.y < 1e-12 || p.x > 2 - 1e-12 || p.y > 2 - 1e-12;
        if (used[v] && !fixed[v])
          index[v] = n_free++;
      }
    std::vector<Eigen::Triplet<double>> free_entries;
    Eigen::VectorXd                     rhs = Eigen::VectorXd::Zero(n_free);
    for (int k = 0; k < K.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(K, k); it; ++it)
        {
          const auto r = it.row(), c = it.col();
          if (index[r] < 0)
            continue;
          if (index[c] >= 0)
            free_entries.emplace_back(index[r], index[c], it.value());
          else if (used[c])
            rhs[index[r]] -= it.value() * exact(mesh.points[c]);
        }
    Eigen::SparseMatrix<double> A(n_free, n_free);
    A.setFromTriplets(free_entries.begin(), free_entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    EXPECT_EQ(solver.info(), Eigen::Success);
    const Eigen::VectorXd u     = solver.solve(rhs);
    double                error = 0.0;
    for (std::size_t v = 0; v < n; ++v)
      if (index[v] >= 0)
        error = std::max(error, std::abs(u[index[v]] - exact(mesh.points[v])));
    return error;
  }
} // namespace

TEST(TransitionElements, InterfacesHaveTheSameNodesOnBothSides)
{
  expect_conforming(mesh_mixed(false, ElementKind::triangles), "triangles, straight interface");
  expect_conforming(mesh_mixed(true, ElementKind::triangles), "triangles, curved interface");
  expect_conforming(mesh_mixed(false, ElementKind::quads), "all quads, straight interface");
  expect_conforming(mesh_mixed(true, ElementKind::mixed), "mixed, curved interface");
}

// On a curved interface the shared node lies on the curve, and the transition element
// uses it: both sides follow the same curved edge (no gap, no overlap).
TEST(TransitionElements, CurvedInterfaceNodesAreOnTheCurve)
{
  const Mixed m          = mesh_mixed(true, ElementKind::triangles);
  const Mesh &mesh       = m.result.mesh;
  std::size_t n_on_curve = 0;
  for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
    if (is_transition_triangle(mesh, t))
      for (int k = 0; k < 3; ++k)
        if (const VertexId v = mesh.triangle_midside[3 * t + k]; v != invalid_index)
          {
            EXPECT_NEAR(distance(mesh.points[v], Point{1, 1}), 0.55, 1e-9);
            ++n_on_curve;
          }
  EXPECT_GT(n_on_curve, 10u);
}

// The checker catches the crack the transition elements close: a linear element that
// lacks its quadratic neighbour's node on their shared edge.
TEST(TransitionElements, CheckerReportsAnEdgeWithTheNodeOnOneSideOnly)
{
  Mixed m    = mesh_mixed(false, ElementKind::triangles);
  Mesh &mesh = m.result.mesh;
  for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
    if (is_transition_triangle(mesh, t))
      {
        for (int k = 0; k < 3; ++k)
          mesh.triangle_midside[3 * t + k] = invalid_index;
        break;
      }
  const auto problems = check_mesh(mesh, m.domain);
  ASSERT_FALSE(problems.empty());
  bool named = false;
  for (const std::string &p : problems)
    named = named || p.find("not conforming") != std::string::npos;
  EXPECT_TRUE(named) << problems.front();
}

// A P1/P2 patch test across the interface: a linear field is reproduced to round-off
// with the transition elements; without them (the quadratic side's interface nodes
// left free, the old behaviour) it is not.
TEST(TransitionElements, PatchTestAcrossTheInterface)
{
  Mixed        m    = mesh_mixed(false, ElementKind::triangles, 0.25);
  const double with = patch_test_error(m.result.mesh);
  EXPECT_LT(with, 1e-10);
  Mesh cracked = m.result.mesh;
  for (std::size_t t = 0; t < cracked.n_triangles(); ++t)
    if (cracked.element_order[t] == 1)
      for (int k = 0; k < 3; ++k)
        cracked.triangle_midside[3 * t + k] = invalid_index;
  EXPECT_FALSE(check_mesh(cracked, m.domain).empty());
  EXPECT_GT(patch_test_error(cracked), 1e-4);
}

// Every output carries the transition elements: the analysis model names them by node
// count with their midside edges, the .msh writes them as 6-node triangles (their
// linear edges' nodes at the chord midpoints, after the mesh's nodes), the .vtu as
// polygons through all their nodes.
TEST(TransitionElements, EveryOutputWritesThem)
{
  const Mixed       m    = mesh_mixed(false, ElementKind::triangles);
  const Mesh       &mesh = m.result.mesh;
  const std::string dir  = afd::test::temp_dir("transition");
  write_analysis(mesh, m.domain, m.input.analysis, interpolate_analysis(mesh, m.domain, m.input.analysis),
                 dir + "/model.json");
  std::ifstream           in(dir + "/model.json");
  const nlohmann::json    j            = nlohmann::json::parse(in);
  std::size_t             n_transition = 0, n_extra_expected = 0;
  std::set<std::uint64_t> linear_edges;
  for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
    {
      const auto &e = j["elements"][t];
      if (!is_transition_triangle(mesh, t))
        {
          EXPECT_EQ(e["type"], mesh.element_order[t] == 2 ? "tri6" : "tri3");
          continue;
        }
      ++n_transition;
      std::size_t n_mid = 0;
      for (int k = 0; k < 3; ++k)
        if (mesh.triangle_midside[3 * t + k] != invalid_index)
          ++n_mid;
        else
          linear_edges.insert(edge_key(mesh.triangles[3 * t + k], mesh.triangles[3 * t + (k + 1) % 3]));
      EXPECT_EQ(e["type"], "tri" + std::to_string(3 + n_mid));
      ASSERT_EQ(e["nodes"].size(), 3 + n_mid);
      ASSERT_EQ(e["midside_edges"].size(), n_mid);
      for (std::size_t i = 0; i < n_mid; ++i)
        EXPECT_EQ(e["nodes"][3 + i], mesh.triangle_midside[3 * t + e["midside_edges"][i].get<int>()]);
    }
  n_extra_expected = linear_edges.size();
  ASSERT_GT(n_transition, 0u);

  write_mesh(mesh, dir + "/mesh.msh");
  std::ifstream msh(dir + "/mesh.msh");
  std::string   line;
  while (std::getline(msh, line) && line != "$Nodes")
    {
    }
  std::size_t blocks = 0, n_nodes = 0;
  msh >> blocks >> n_nodes;
  EXPECT_EQ(n_nodes, mesh.n_vertices() + n_extra_expected);
  const auto        msh_types   = afd::test::msh_element_types(dir + "/mesh.msh");
  const std::size_t n_nine      = msh_types.count(9) ? msh_types.at(9) : 0;
  std::size_t       n_quadratic = 0;
  for (std::uint8_t o : mesh.element_order)
    n_quadratic += o == 2;
  EXPECT_EQ(n_nine, n_quadratic + n_transition);

  write_mesh(mesh, dir + "/mesh.vtu");
  const auto        vtk       = afd::test::vtu_cell_types(dir + "/mesh.vtu");
  const std::size_t n_polygon = vtk.count(7) ? vtk.at(7) : 0;
  EXPECT_EQ(n_polygon, n_transition);
  for (const char *f : {"/model.json", "/mesh.msh", "/mesh.vtu"})
    std::remove((dir + f).c_str());
}
