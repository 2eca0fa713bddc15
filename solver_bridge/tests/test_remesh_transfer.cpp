// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of RemeshTransfer (remesh_transfer.h): remeshing from deal.II cell errors
// with ids carried over, the transfer of deal.II vectors for each element (a
// polynomial of the element's degree carried over to round-off), parameters through
// ParameterHandler, quadrature-point data carried by patch recovery, fixities and loads
// of the analysis model rebuilt for the user's element, and bad input refused with
// nothing changed.

#include <afd/check/mesh_check.h>
#include <afd/core/errors.h>
#include <afd/io/io.h>
#include <afd/solver_bridge/elasticity.h>
#include <afd/solver_bridge/remesh_transfer.h>

#include <deal.II/base/function.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_q_bubbles.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/hp/fe_values.h>
#include <deal.II/hp/mapping_collection.h>
#include <deal.II/hp/q_collection.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/numerics/vector_tools.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>

namespace
{
  using namespace afd;

  /// The L-shape (−1,1)² \ [0,1)×(−1,0], one region, markers 1..6: the domain of
  /// afd::l_shape_domain(), built here so that this file needs no test-problem target.
  Domain l_shape_domain()
  {
    DomainBuilder builder("L-shape");
    builder.add_loop({{0, 0}, {0, -1}, {-1, -1}, {-1, 1}, {1, 1}, {1, 0}}, LoopKind::region, 0,
                     {1, 2, 3, 4, 5, 6});
    return builder.build();
  }

  /// Every mesh a test makes goes through the invariant checker.
  void expect_valid(const RemeshTransfer &remesher)
  {
    for (const std::string &problem : check_mesh(remesher.mesh(), remesher.domain()))
      ADD_FAILURE() << problem;
  }

  /// A polynomial of total degree `degree` per component (contained in FE_SimplexP
  /// and in FE_Q on bilinear quads), a different one for each component.
  class Polynomial : public dealii::Function<2>
  {
  public:
    Polynomial(unsigned degree, unsigned n_components)
        : dealii::Function<2>(n_components)
        , degree_(degree)
    {
    }
    double value(const dealii::Point<2> &p, const unsigned c) const override
    {
      double s = 0.0;
      for (unsigned i = 0; i <= degree_; ++i)
        for (unsigned j = 0; i + j <= degree_; ++j)
          s += (1.0 + i + 2.0 * j + 3.0 * c) * std::pow(p[0], i) * std::pow(p[1], j) * (c % 2 == 0 ? 1 : -1);
      return s;
    }

  private:
    unsigned degree_;
  };

  /// A non-uniform cell error: large near the re-entrant corner at the origin.
  dealii::Vector<float> corner_error(const dealii::Triangulation<2> &tria)
  {
    dealii::Vector<float> error(tria.n_active_cells());
    for (const auto &cell : tria.active_cell_iterators())
      error[cell->active_cell_index()] = float(cell->measure() / (0.05 + cell->center().norm()));
    return error;
  }

  /// Elements (one per cell kind, or an hp pair on mixed meshes) and their mappings.
  struct Space
  {
    dealii::hp::FECollection<2>      fe;
    dealii::hp::MappingCollection<2> mapping;
  };

  /// The collection of `make(kind)` for the kinds the mesh has, in the order
  /// triangle, quad; each cell gets the element of its kind.
  using ElementMaker = std::function<std::unique_ptr<dealii::FiniteElement<2>>(bool simplex)>;
  Space make_space(const ElementMaker &make, bool triangles, bool quads)
  {
    Space space;
    if (triangles)
      {
        space.fe.push_back(*make(true));
        space.mapping.push_back(dealii::MappingFE<2>(dealii::FE_SimplexP<2>(1)));
      }
    if (quads)
      {
        space.fe.push_back(*make(false));
        space.mapping.push_back(dealii::MappingQ<2>(1));
      }
    return space;
  }

  /// Distributes the dofs of `space` on `dof`, each cell with the element of its kind.
  void distribute(dealii::DoFHandler<2> &dof, const Space &space)
  {
    const bool mixed = space.fe.size() == 2;
    for (const auto &cell : dof.active_cell_iterators())
      cell->set_active_fe_index(mixed && cell->n_vertices() == 4 ? 1 : 0);
    dof.distribute_dofs(space.fe);
  }

  bool has_kind(const dealii::Triangulation<2> &tria, unsigned n_vertices)
  {
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->n_vertices() == n_vertices)
        return true;
    return false;
  }

  /// max |a − b| / max |b|.
  double relative_difference(const dealii::Vector<double> &a, const dealii::Vector<double> &b)
  {
    dealii::Vector<double> d(a);
    d -= b;
    return d.linfty_norm() / b.linfty_norm();
  }

  /// Interpolates the polynomial on the initial mesh, remeshes twice with a
  /// non-uniform error and checks each transferred vector against interpolation of
  /// the same polynomial on the new mesh.
  void expect_exact_transfer(ElementKind kind, const ElementMaker &make, unsigned degree,
                             unsigned n_components)
  {
    RemeshParameters parameters;
    parameters.element_kind = kind;
    parameters.sizing.order = degree;
    parameters.initial_h    = 0.3;
    RemeshTransfer remesher(l_shape_domain(), parameters);

    dealii::Triangulation<2> tria[2];
    remesher.make_initial_mesh(tria[0]);
    expect_valid(remesher);
    const Polynomial polynomial(degree, n_components);
    for (int generation = 0; generation < 2; ++generation)
      {
        dealii::Triangulation<2> &old_tria = tria[generation % 2], &new_tria = tria[(generation + 1) % 2];
        const Space               old_space = make_space(make, has_kind(old_tria, 3), has_kind(old_tria, 4));
        dealii::DoFHandler<2>     old_dof(old_tria);
        distribute(old_dof, old_space);
        dealii::Vector<double> old_vector(old_dof.n_dofs());
        dealii::VectorTools::interpolate(old_space.mapping, old_dof, polynomial, old_vector);

        remesher.remesh(old_tria, corner_error(old_tria), new_tria);
        expect_valid(remesher);
        EXPECT_GT(new_tria.n_active_cells(), old_tria.n_active_cells());
        if (kind == ElementKind::mixed)
          {
            EXPECT_TRUE(has_kind(new_tria, 3) && has_kind(new_tria, 4));
          }

        const Space           new_space = make_space(make, has_kind(new_tria, 3), has_kind(new_tria, 4));
        dealii::DoFHandler<2> new_dof(new_tria);
        distribute(new_dof, new_space);
        dealii::Vector<double> transferred(new_dof.n_dofs()), expected(new_dof.n_dofs());
        remesher.interpolate(old_dof, old_vector, new_dof, transferred);
        dealii::VectorTools::interpolate(new_space.mapping, new_dof, polynomial, expected);
        EXPECT_LT(relative_difference(transferred, expected), 1e-10)
            << new_space.fe[0].get_name() << ", generation " << generation;
        old_dof.clear(); // before its triangulation is remeshed into
      }
  }

  template <class FE> ElementMaker scalar(unsigned p)
  {
    return [p](bool simplex) -> std::unique_ptr<dealii::FiniteElement<2>> {
      if (simplex)
        return std::make_unique<dealii::FE_SimplexP<2>>(p);
      return std::make_unique<dealii::FE_Q<2>>(p);
    };
  }

  ElementMaker system(unsigned p)
  {
    return [p](bool simplex) -> std::unique_ptr<dealii::FiniteElement<2>> {
      if (simplex)
        return std::make_unique<dealii::FESystem<2>>(dealii::FE_SimplexP<2>(p), 2);
      return std::make_unique<dealii::FESystem<2>>(dealii::FE_Q<2>(p), 2);
    };
  }
} // namespace

TEST(RemeshTransfer, SimplexP1CarriesLinearFunctionsExactly)
{
  expect_exact_transfer(ElementKind::triangles, scalar<dealii::FE_SimplexP<2>>(1), 1, 1);
}

TEST(RemeshTransfer, SimplexP2CarriesQuadraticsExactly)
{
  expect_exact_transfer(ElementKind::triangles, scalar<dealii::FE_SimplexP<2>>(2), 2, 1);
}

TEST(RemeshTransfer, FEQCarriesPolynomialsOfItsDegreeExactly)
{
  for (unsigned p = 1; p <= 3; ++p)
    expect_exact_transfer(ElementKind::quads, scalar<dealii::FE_Q<2>>(p), p, 1);
}

TEST(RemeshTransfer, FESystemCarriesTwoDifferentComponentsExactly)
{
  expect_exact_transfer(ElementKind::quads, system(2), 2, 2);
  expect_exact_transfer(ElementKind::triangles, system(2), 2, 2);
}

TEST(RemeshTransfer, HpCollectionOnMixedMeshesCarriesQuadraticsExactly)
{
  expect_exact_transfer(ElementKind::mixed, scalar<dealii::FE_Q<2>>(2), 2, 1);
  expect_exact_transfer(ElementKind::mixed, system(1), 1, 2);
}

namespace
{
  /// A field no element holds exactly, different in each component.
  class Wavy : public dealii::Function<2>
  {
  public:
    explicit Wavy(unsigned n_components)
        : dealii::Function<2>(n_components)
    {
    }
    double value(const dealii::Point<2> &p, const unsigned c) const override
    {
      return std::sin(3.0 * p[0] + c) * std::cos(2.0 * p[1]) + p[0] * std::pow(p[1], 3);
    }
  };

  /// Component c of the old function at x, found the slow, independent way: the first
  /// old cell whose inverse mapping puts x in its reference cell (to 1e-12), and the sum
  /// of its dof values times FiniteElement::shape_value_component there.
  double old_value_at(const Space &space, const dealii::DoFHandler<2> &dof, const dealii::Vector<double> &u,
                      const dealii::Point<2> &x, unsigned c)
  {
    std::vector<dealii::types::global_dof_index> dofs;
    for (const auto &cell : dof.active_cell_iterators())
      {
        const auto box = cell->bounding_box();
        if (x[0] < box.lower_bound(0) - 1e-12 || x[0] > box.upper_bound(0) + 1e-12 ||
            x[1] < box.lower_bound(1) - 1e-12 || x[1] > box.upper_bound(1) + 1e-12)
          continue;
        dealii::Point<2> r;
        try
          {
            r = space.mapping[cell->active_fe_index()].transform_real_to_unit_cell(cell, x);
          }
        catch (const dealii::ExceptionBase &)
          {
            continue; // x outside this quad, where the inverse map is not unique
          }
        const bool   simplex = cell->n_vertices() == 3;
        const double eps     = 1e-12;
        if (r[0] < -eps || r[1] < -eps ||
            (simplex ? r[0] + r[1] > 1 + eps : r[0] > 1 + eps || r[1] > 1 + eps))
          continue;
        const auto &fe = cell->get_fe();
        dofs.resize(fe.n_dofs_per_cell());
        cell->get_dof_indices(dofs);
        double value = 0.0;
        for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
          value += u[dofs[i]] * fe.shape_value_component(i, r, c);
        return value;
      }
    ADD_FAILURE() << "no old cell holds " << x;
    return 0.0;
  }
} // namespace

// The transfer's own evaluation (monomial tables, each dof once) against a brute-force
// evaluation of the old function at every new support point.
TEST(RemeshTransfer, ANonPolynomialFieldEqualsTheOldFunctionAtEverySupportPoint)
{
  for (const ElementKind kind : {ElementKind::triangles, ElementKind::quads, ElementKind::mixed})
    for (const unsigned n_components : {1u, 2u})
      {
        RemeshParameters parameters;
        parameters.element_kind = kind;
        parameters.initial_h    = 0.3;
        RemeshTransfer           remesher(l_shape_domain(), parameters);
        dealii::Triangulation<2> old_tria, new_tria;
        remesher.make_initial_mesh(old_tria);
        remesher.remesh(old_tria, corner_error(old_tria), new_tria);
        expect_valid(remesher);
        const ElementMaker    make      = n_components == 1 ? scalar<dealii::FE_Q<2>>(2) : system(2);
        const Space           old_space = make_space(make, has_kind(old_tria, 3), has_kind(old_tria, 4));
        const Space           new_space = make_space(make, has_kind(new_tria, 3), has_kind(new_tria, 4));
        dealii::DoFHandler<2> old_dof(old_tria), new_dof(new_tria);
        distribute(old_dof, old_space);
        distribute(new_dof, new_space);
        dealii::Vector<double> old_vector(old_dof.n_dofs()), transferred(new_dof.n_dofs());
        const Wavy             field(n_components);
        dealii::VectorTools::interpolate(old_space.mapping, old_dof, field, old_vector);
        remesher.interpolate(old_dof, old_vector, new_dof, transferred);

        std::vector<dealii::types::global_dof_index> dofs;
        std::size_t                                  n_checked = 0;
        std::vector<bool>                            seen(new_dof.n_dofs(), false);
        for (const auto &cell : new_dof.active_cell_iterators())
          {
            const auto &fe = cell->get_fe();
            dofs.resize(fe.n_dofs_per_cell());
            cell->get_dof_indices(dofs);
            const auto &mapping = new_space.mapping[cell->active_fe_index()];
            for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
              {
                if (seen[dofs[i]])
                  continue;
                seen[dofs[i]] = true;
                const dealii::Point<2> x =
                    mapping.transform_unit_to_real_cell(cell, fe.unit_support_point(i));
                const unsigned c = fe.system_to_component_index(i).first;
                EXPECT_NEAR(transferred[dofs[i]], old_value_at(old_space, old_dof, old_vector, x, c), 1e-11)
                    << fe.get_name() << " dof " << dofs[i] << " at " << x;
                ++n_checked;
              }
          }
        EXPECT_EQ(n_checked, new_dof.n_dofs());
        old_dof.clear();
        new_dof.clear();
      }
}

// An old element the monomial tables cannot take (Q1 with a bubble) goes the general
// way (shape_value at the generalised support points) and is still exact.
TEST(RemeshTransfer, AnElementWithoutMonomialTableTakesTheGeneralPath)
{
  RemeshParameters parameters;
  parameters.element_kind = ElementKind::quads;
  parameters.initial_h    = 0.3;
  RemeshTransfer           remesher(l_shape_domain(), parameters);
  dealii::Triangulation<2> old_tria, new_tria;
  remesher.make_initial_mesh(old_tria);
  remesher.remesh(old_tria, corner_error(old_tria), new_tria);
  expect_valid(remesher);
  const dealii::FE_Q_Bubbles<2> old_fe(1);
  const dealii::FE_Q<2>         new_fe(2);
  dealii::DoFHandler<2>         old_dof(old_tria), new_dof(new_tria);
  old_dof.distribute_dofs(old_fe);
  new_dof.distribute_dofs(new_fe);
  const dealii::MappingQ<2> mapping(1);
  const Polynomial          bilinear(1, 1);
  dealii::Vector<double>    old_vector(old_dof.n_dofs()), transferred(new_dof.n_dofs()),
      expected(new_dof.n_dofs());
  dealii::VectorTools::interpolate(mapping, old_dof, bilinear, old_vector);
  remesher.interpolate(old_dof, old_vector, new_dof, transferred);
  dealii::VectorTools::interpolate(mapping, new_dof, bilinear, expected);
  EXPECT_LT(relative_difference(transferred, expected), 1e-10);
}

TEST(RemeshTransfer, SeveralVectorsAtOnce)
{
  RemeshParameters parameters;
  parameters.element_kind = ElementKind::quads;
  parameters.initial_h    = 0.3;
  RemeshTransfer           remesher(l_shape_domain(), parameters);
  dealii::Triangulation<2> old_tria, new_tria;
  remesher.make_initial_mesh(old_tria);
  const dealii::FE_Q<2> fe(1);
  dealii::DoFHandler<2> old_dof(old_tria);
  old_dof.distribute_dofs(fe);
  std::vector<dealii::Vector<double>> old_vectors(2, dealii::Vector<double>(old_dof.n_dofs()));
  dealii::VectorTools::interpolate(old_dof, Polynomial(1, 1), old_vectors[0]);
  dealii::VectorTools::interpolate(old_dof, dealii::Functions::ConstantFunction<2>(3.0), old_vectors[1]);

  remesher.remesh(old_tria, corner_error(old_tria), new_tria);
  expect_valid(remesher);
  dealii::DoFHandler<2> new_dof(new_tria);
  new_dof.distribute_dofs(fe);
  std::vector<dealii::Vector<double>> new_vectors(2, dealii::Vector<double>(new_dof.n_dofs()));
  remesher.interpolate(old_dof, old_vectors, new_dof, new_vectors);
  dealii::Vector<double> expected(new_dof.n_dofs());
  dealii::VectorTools::interpolate(new_dof, Polynomial(1, 1), expected);
  EXPECT_LT(relative_difference(new_vectors[0], expected), 1e-10);
  for (const double v : new_vectors[1])
    EXPECT_NEAR(v, 3.0, 1e-12);
}

TEST(RemeshTransfer, RemeshingTheSameOldMeshAgain)
{
  // A second remesh of the same old triangulation (e.g. with another error) starts
  // from old_mesh() again, and the transfer then maps to the latest new mesh.
  RemeshParameters parameters;
  parameters.initial_h    = 0.3;
  parameters.sizing.order = 2;
  RemeshTransfer           remesher(l_shape_domain(), parameters);
  dealii::Triangulation<2> old_tria, first, second;
  remesher.make_initial_mesh(old_tria);
  remesher.remesh(old_tria, corner_error(old_tria), first);
  dealii::Vector<double> uniform(old_tria.n_active_cells());
  uniform = 1.0;
  remesher.remesh(old_tria, uniform, second);
  expect_valid(remesher);
  EXPECT_EQ(remesher.mesh().n_triangles(), second.n_active_cells());

  const dealii::FE_SimplexP<2> fe(2);
  const dealii::MappingFE<2>   mapping(dealii::FE_SimplexP<2>(1));
  dealii::DoFHandler<2>        old_dof(old_tria), new_dof(second), first_dof(first);
  old_dof.distribute_dofs(fe);
  new_dof.distribute_dofs(fe);
  first_dof.distribute_dofs(fe);
  dealii::Vector<double> old_vector(old_dof.n_dofs()), transferred(new_dof.n_dofs()),
      expected(new_dof.n_dofs());
  dealii::VectorTools::interpolate(mapping, old_dof, Polynomial(2, 1), old_vector);
  remesher.interpolate(old_dof, old_vector, new_dof, transferred);
  dealii::VectorTools::interpolate(mapping, new_dof, Polynomial(2, 1), expected);
  EXPECT_LT(relative_difference(transferred, expected), 1e-10);
  // The first new mesh is no longer a generation of this object.
  dealii::Vector<double> on_first(first_dof.n_dofs());
  EXPECT_THROW(remesher.interpolate(old_dof, old_vector, first_dof, on_first), ContractError);
}

namespace
{
  /// A circle of radius r about the origin as four quarter arcs.
  std::vector<CurvedPiece> circle(double r, int marker)
  {
    const Point              corner[4] = {{r, 0}, {0, r}, {-r, 0}, {0, -r}};
    std::vector<CurvedPiece> pieces(4);
    for (int k = 0; k < 4; ++k)
      {
        pieces[k].start  = corner[k];
        pieces[k].curve  = {Curve::arc(corner[k], corner[(k + 1) % 4], {0, 0}, true)};
        pieces[k].marker = marker;
      }
    return pieces;
  }

  /// A square of region 1 (markers 1..4) around a disc of region 2 (marker 5).
  Domain square_with_disc()
  {
    DomainBuilder builder("square with a disc");
    builder.add_loop({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, LoopKind::region, 1, {1, 2, 3, 4});
    builder.add_curved_loop(circle(1.0, 5), LoopKind::region, 2);
    return builder.build();
  }
} // namespace

TEST(RemeshTransfer, NewMeshHasMaterialBoundaryAndManifoldIds)
{
  for (const ElementKind kind : {ElementKind::triangles, ElementKind::mixed, ElementKind::quads})
    {
      RemeshParameters parameters;
      parameters.element_kind = kind;
      parameters.initial_h    = 0.5;
      RemeshTransfer           remesher(square_with_disc(), parameters);
      dealii::Triangulation<2> old_tria, new_tria;
      remesher.make_initial_mesh(old_tria);
      expect_valid(remesher);
      remesher.remesh(old_tria, corner_error(old_tria), new_tria);
      expect_valid(remesher);

      std::set<unsigned> materials, boundaries, manifolds;
      for (const auto &cell : new_tria.active_cell_iterators())
        {
          materials.insert(cell->material_id());
          for (const unsigned f : cell->face_indices())
            {
              if (cell->face(f)->at_boundary())
                boundaries.insert(cell->face(f)->boundary_id());
              if (cell->face(f)->manifold_id() != dealii::numbers::flat_manifold_id)
                manifolds.insert(cell->face(f)->manifold_id());
            }
        }
      EXPECT_EQ(materials, (std::set<unsigned>{1, 2}));
      EXPECT_EQ(boundaries, (std::set<unsigned>{1, 2, 3, 4}));
      EXPECT_EQ(manifolds, (std::set<unsigned>{1, 2, 3, 4})); // one per quarter arc
      for (const unsigned id : manifolds)
        EXPECT_NO_THROW(new_tria.get_manifold(id));
    }
}

TEST(RemeshTransfer, BuiltFromAnInputFile)
{
  const std::string text = R"({"format": "afdmesh", "version": 1, "loops": [{"kind": "region", "region": 3,
      "points": [[0, 0], [1, 0], [1, 1], [0, 1]], "markers": [1, 2, 3, 4]}]})";
  const auto        path = std::filesystem::temp_directory_path() / "afd_remesh_transfer_square.json";
  std::ofstream(path) << text;
  RemeshParameters parameters;
  parameters.initial_h = 0.2;
  RemeshTransfer           remesher(path.string(), parameters);
  dealii::Triangulation<2> tria;
  remesher.make_initial_mesh(tria);
  expect_valid(remesher);
  EXPECT_EQ(tria.begin_active()->material_id(), 3u);
  std::filesystem::remove(path);
}

TEST(RemeshTransfer, ParametersFromAPrmFile)
{
  dealii::ParameterHandler prm;
  RemeshParameters::declare_parameters(prm);
  prm.parse_input_from_string(R"(
subsection Remeshing
  set Element kind           = quad
  set Polynomial degree      = 2
  set Target error           = 1e-3
  set Target number of cells = 5000
  set Growth                 = 3
  set Initial size           = 0.05
  set Size rule              = zienkiewicz_zhu_1987
  set Minimum size           = 0.001
  set Maximum size           = 0.5
  set Maximum refinement     = 8
  set Maximum coarsening     = 1.5
  set Gradation              = 0.4
  set Nearest density points = 6
end
)");
  RemeshParameters p;
  p.parse_parameters(prm);
  EXPECT_EQ(p.element_kind, ElementKind::quads);
  EXPECT_EQ(p.sizing.order, 2u);
  EXPECT_EQ(p.sizing.tolerance, 1e-3);
  EXPECT_EQ(p.sizing.target_n_cells, 5000.0);
  EXPECT_EQ(p.growth, 3.0);
  EXPECT_EQ(p.initial_h, 0.05);
  EXPECT_EQ(p.sizing.rule, SizeRule::zienkiewicz_zhu_1987);
  EXPECT_EQ(p.sizing.h_min, 0.001);
  EXPECT_EQ(p.sizing.h_max, 0.5);
  EXPECT_EQ(p.sizing.max_refine, 8.0);
  EXPECT_EQ(p.sizing.max_coarsen, 1.5);
  EXPECT_EQ(p.density.gradation, 0.4);
  EXPECT_EQ(p.density.n_nearest, 6u);

  // The defaults parse back to the defaults.
  dealii::ParameterHandler defaults;
  RemeshParameters::declare_parameters(defaults);
  RemeshParameters d;
  d.parse_parameters(defaults);
  EXPECT_EQ(d.element_kind, RemeshParameters{}.element_kind);
  EXPECT_EQ(d.initial_h, RemeshParameters{}.initial_h);
  EXPECT_EQ(d.sizing.max_refine, RemeshParameters{}.sizing.max_refine);
}

// ------------------------------------------------------------------ bad input

namespace
{
  /// Two generations on the L-shape with P1 dofs on both, for the bad-input tests.
  struct TwoGenerations
  {
    RemeshTransfer           remesher{l_shape_domain(), [] {
                              RemeshParameters p;
                              p.initial_h = 0.3;
                              return p;
                            }()};
    dealii::Triangulation<2> old_tria, new_tria;
    dealii::FE_SimplexP<2>   fe{1};
    dealii::DoFHandler<2>    old_dof, new_dof;
    dealii::Vector<double>   old_vector, new_vector;

    TwoGenerations()
    {
      remesher.make_initial_mesh(old_tria);
      remesher.remesh(old_tria, corner_error(old_tria), new_tria);
      old_dof.reinit(old_tria);
      old_dof.distribute_dofs(fe);
      new_dof.reinit(new_tria);
      new_dof.distribute_dofs(fe);
      old_vector.reinit(old_dof.n_dofs());
      old_vector = 1.0;
      new_vector.reinit(new_dof.n_dofs());
      new_vector = 7.0;
    }

    /// new_vector and new_tria as the fixture left them.
    void expect_untouched() const
    {
      for (const double v : new_vector)
        ASSERT_EQ(v, 7.0);
      EXPECT_EQ(new_tria.n_active_cells(), remesher.mesh().n_triangles() + remesher.mesh().n_quads());
    }
  };
} // namespace

TEST(RemeshTransferBadInput, VectorOfTheWrongSize)
{
  TwoGenerations         g;
  dealii::Vector<double> short_old(g.old_dof.n_dofs() - 1);
  EXPECT_THROW(g.remesher.interpolate(g.old_dof, short_old, g.new_dof, g.new_vector), ContractError);
  g.expect_untouched();
  dealii::Vector<double> short_new(g.new_dof.n_dofs() - 1);
  short_new = 7.0;
  EXPECT_THROW(g.remesher.interpolate(g.old_dof, g.old_vector, g.new_dof, short_new), ContractError);
  for (const double v : short_new)
    EXPECT_EQ(v, 7.0);
}

TEST(RemeshTransferBadInput, DoFHandlerOfAnotherTriangulation)
{
  TwoGenerations g;
  // Swapped handlers: each is on the other generation's triangulation.
  dealii::Vector<double> v(g.new_dof.n_dofs());
  EXPECT_THROW(g.remesher.interpolate(g.new_dof, v, g.new_dof, g.new_vector), ContractError);
  g.expect_untouched();
  // A triangulation this object never made.
  RemeshParameters p;
  p.initial_h = 0.25;
  RemeshTransfer           other(l_shape_domain(), p);
  dealii::Triangulation<2> foreign;
  other.make_initial_mesh(foreign);
  dealii::DoFHandler<2> foreign_dof(foreign);
  foreign_dof.distribute_dofs(g.fe);
  dealii::Vector<double> fv(foreign_dof.n_dofs());
  EXPECT_THROW(g.remesher.interpolate(foreign_dof, fv, g.new_dof, g.new_vector), ContractError);
  g.expect_untouched();
  EXPECT_THROW(g.remesher.remesh(foreign, corner_error(foreign), g.new_tria), ContractError);
  g.expect_untouched();
  // A handler without dofs.
  dealii::DoFHandler<2> empty;
  EXPECT_THROW(g.remesher.interpolate(empty, g.old_vector, g.new_dof, g.new_vector), ContractError);
  g.expect_untouched();
}

TEST(RemeshTransferBadInput, CellErrorOfTheWrongLengthNegativeOrNaN)
{
  TwoGenerations           g;
  const std::size_t        n_cells = g.new_tria.n_active_cells();
  dealii::Triangulation<2> next;
  dealii::Vector<float>    short_error(n_cells - 1);
  EXPECT_THROW(g.remesher.remesh(g.new_tria, short_error, next), ContractError);
  std::vector<double> negative(n_cells, 1.0);
  negative[3] = -1.0;
  EXPECT_THROW(g.remesher.remesh(g.new_tria, negative, next), InputError);
  dealii::Vector<double> nan(n_cells);
  nan    = 1.0;
  nan[5] = std::nan("");
  EXPECT_THROW(g.remesher.remesh(g.new_tria, nan, next), InputError);
  EXPECT_EQ(next.n_active_cells(), 0u);
  // The object still works: the same new_tria is remeshed from a good error.
  g.remesher.remesh(g.new_tria, corner_error(g.new_tria), next);
  expect_valid(g.remesher);
}

// Distributed vectors belong on parallel::fullydistributed triangulations (tested in
// test_distributed.cpp); other vector types are refused.
TEST(RemeshTransferBadInput, DistributedVectorOnASerialTriangulationOrAnotherVectorType)
{
  TwoGenerations                                     g;
  dealii::LinearAlgebra::distributed::Vector<double> old_v(g.old_dof.n_dofs()), new_v(g.new_dof.n_dofs());
  new_v = 3.0;
  EXPECT_THROW(g.remesher.interpolate(g.old_dof, old_v, g.new_dof, new_v), ContractError);
  EXPECT_EQ(new_v.linfty_norm(), 3.0);
  dealii::Vector<float> old_f(g.old_dof.n_dofs()), new_f(g.new_dof.n_dofs());
  EXPECT_THROW(g.remesher.interpolate(g.old_dof, old_f, g.new_dof, new_f), ContractError);
}

TEST(RemeshTransferBadInput, EmptyDomain)
{
  EXPECT_THROW(RemeshTransfer(Domain{}), InputError);
  RemeshParameters p;
  p.initial_h = 0.0;
  EXPECT_THROW(RemeshTransfer(l_shape_domain(), p), OptionError);
}

// ---------------------------------------------------------------- quadrature data,
// boundary conditions and loads on the new mesh

namespace
{
  /// The L-shape of l_shape_domain() as an input file with an analysis model: fixities
  /// on markers 3 (x = −1, length 2) and 1, a uniform traction on marker 4 (y = 1,
  /// length 2), a linear one on marker 3, a point load, unit weight 20.
  std::string l_shape_model(const std::string &fixities,
                            const std::string &loads = R"([{"marker": 4, "traction": [0, -10]},
                {"marker": 3, "traction": [1, 0], "traction_end": [5, 2]}, {"point": [0.5, 0.5], "force": [3, -4]}])")
  {
    return R"({"format": "afdmesh", "version": 1, "loops": [{"kind": "region", "region": 0,
      "points": [[0, 0], [0, -1], [-1, -1], [-1, 1], [1, 1], [1, 0]], "markers": [1, 2, 3, 4, 5, 6]}],
      "materials": [{"region": 0, "name": "soil", "properties": {"E": 1000, "nu": 0.3, "gamma": 20}}],
      "boundary_conditions": )" +
           fixities + R"(, "loads": )" + loads + "}";
  }
  const std::string vector_fixities =
      R"([{"marker": 3, "fix": "xy", "value": [0.1, -0.2]}, {"marker": 1, "fix": "y", "value": [0, 0.3]}])";
  const std::string scalar_fixities =
      R"([{"marker": 3, "fix": "x", "value": [0.7, 0]}, {"marker": 1, "fix": "x", "value": [-0.4, 0]}])";

  /// A remesher of `model` that has remeshed once: tria[0] old, tria[1] new.
  struct Remeshed
  {
    Remeshed(const InputModel &model, ElementKind kind)
        : remesher(model, parameters(kind))
    {
      remesher.make_initial_mesh(tria[0]);
      expect_valid(remesher);
      remesher.remesh(tria[0], corner_error(tria[0]), tria[1]);
      expect_valid(remesher);
      for (const std::string &problem : check_mesh(remesher.old_mesh(), remesher.domain()))
        ADD_FAILURE() << problem;
    }
    static RemeshParameters parameters(ElementKind kind)
    {
      RemeshParameters p;
      p.element_kind = kind;
      p.initial_h    = 0.3;
      return p;
    }
    RemeshTransfer           remesher;
    dealii::Triangulation<2> tria[2];
  };

  /// Gauss rules of n points per direction for the kinds of `tria` (triangle, quad).
  dealii::hp::QCollection<2> gauss_rules(const dealii::Triangulation<2> &tria, unsigned n)
  {
    dealii::hp::QCollection<2> q;
    if (has_kind(tria, 3))
      q.push_back(dealii::QGaussSimplex<2>(n));
    if (has_kind(tria, 4))
      q.push_back(dealii::QGauss<2>(n));
    return q;
  }

  /// A constant and a linear component (a stress field and a linear history variable).
  std::array<double, 2> state_at(const dealii::Point<2> &x)
  {
    return {{-3.5, 1.0 + 2.0 * x[0] - 3.0 * x[1]}};
  }

  /// The field of state_at at the quadrature points of `dof`.
  QuadratureData state_field(const dealii::DoFHandler<2> &dof, const Space &space,
                             const dealii::hp::QCollection<2> &q)
  {
    QuadratureData          data(dof.get_triangulation().n_active_cells());
    dealii::hp::FEValues<2> values(space.mapping, space.fe, q, dealii::update_quadrature_points);
    for (const auto &cell : dof.active_cell_iterators())
      {
        values.reinit(cell);
        for (const dealii::Point<2> &x : values.get_present_fe_values().get_quadrature_points())
          for (const double v : state_at(x))
            data[cell->active_cell_index()].push_back(v);
      }
    return data;
  }

  void expect_exact_state_transfer(ElementKind kind)
  {
    Remeshed              r(read_json_string(l_shape_model(vector_fixities)), kind);
    const Space           old_space = make_space(system(1), has_kind(r.tria[0], 3), has_kind(r.tria[0], 4));
    const Space           new_space = make_space(system(2), has_kind(r.tria[1], 3), has_kind(r.tria[1], 4));
    dealii::DoFHandler<2> old_dof(r.tria[0]), new_dof(r.tria[1]);
    distribute(old_dof, old_space);
    distribute(new_dof, new_space);
    // 3 points per triangle, 4 per quad: every vertex patch determines a linear fit.
    const auto           old_q = gauss_rules(r.tria[0], 2), new_q = gauss_rules(r.tria[1], 3);
    const QuadratureData moved    = r.remesher.transfer_quadrature_data(old_dof, old_space.mapping, old_q,
                                                                        state_field(old_dof, old_space, old_q),
                                                                        2, new_dof, new_space.mapping, new_q);
    const QuadratureData expected = state_field(new_dof, new_space, new_q);
    ASSERT_EQ(moved.size(), expected.size());
    double worst = 0.0;
    for (std::size_t c = 0; c < moved.size(); ++c)
      {
        ASSERT_EQ(moved[c].size(), expected[c].size()) << "cell " << c;
        for (std::size_t k = 0; k < moved[c].size(); ++k)
          worst = std::max(worst, std::abs(moved[c][k] - expected[c][k]));
      }
    EXPECT_LT(worst, 1e-10) << element_kind_name(kind);
  }

  /// Compares two sets of constraints dof by dof: same constrained dofs, no
  /// entries, same inhomogeneities.
  void expect_same_constraints(const dealii::AffineConstraints<double> &built,
                               const dealii::AffineConstraints<double> &direct, std::size_t n_dofs,
                               const std::string &what)
  {
    EXPECT_GT(direct.n_constraints(), 0u) << what;
    EXPECT_EQ(built.n_constraints(), direct.n_constraints()) << what;
    for (dealii::types::global_dof_index i = 0; i < n_dofs; ++i)
      {
        ASSERT_EQ(built.is_constrained(i), direct.is_constrained(i)) << what << ", dof " << i;
        if (!direct.is_constrained(i))
          continue;
        EXPECT_TRUE(built.is_inhomogeneously_constrained(i) == direct.is_inhomogeneously_constrained(i));
        EXPECT_EQ(built.get_inhomogeneity(i), direct.get_inhomogeneity(i)) << what << ", dof " << i;
        EXPECT_TRUE(built.get_constraint_entries(i)->empty());
      }
  }

  /// A constant vector of n components with `x` in component 0 and `y` in 1.
  class Constant : public dealii::Function<2>
  {
  public:
    Constant(double x, double y, unsigned n)
        : dealii::Function<2>(n)
        , x_(x)
        , y_(y)
    {
    }
    double value(const dealii::Point<2> &, unsigned c) const override { return c == 0 ? x_ : y_; }

  private:
    double x_, y_;
  };

  /// make_fixity_constraints against interpolate_boundary_values on markers 3 then 1.
  void expect_constraints_as_dealii(ElementKind kind, const ElementMaker &make, bool vector)
  {
    Remeshed    r(read_json_string(l_shape_model(vector ? vector_fixities : scalar_fixities)), kind);
    const Space space = make_space(make, has_kind(r.tria[1], 3), has_kind(r.tria[1], 4));
    dealii::DoFHandler<2> dof(r.tria[1]);
    distribute(dof, space);
    dealii::AffineConstraints<double> built, direct;
    r.remesher.make_fixity_constraints(dof, space.mapping, built);
    const unsigned          n = vector ? 2 : 1;
    const Constant          on3(vector ? 0.1 : 0.7, -0.2, n), on1(vector ? 0.0 : -0.4, 0.3, n);
    const std::vector<bool> mask3(n, true), mask1 = vector ? std::vector<bool>{false, true} : mask3;
    const std::map<dealii::types::boundary_id, const dealii::Function<2> *> marker3{{3, &on3}},
        marker1{{1, &on1}};
    dealii::VectorTools::interpolate_boundary_values(space.mapping, dof, marker3, direct,
                                                     dealii::ComponentMask(mask3));
    dealii::VectorTools::interpolate_boundary_values(space.mapping, dof, marker1, direct,
                                                     dealii::ComponentMask(mask1));
    expect_same_constraints(built, direct, dof.n_dofs(), space.fe[0].get_name());
  }

  /// The sums of the x and of the y entries of a load vector of a 2-component element.
  /// The vector component of every dof.
  std::vector<int> dof_components(const dealii::DoFHandler<2> &dof)
  {
    std::vector<int>                             component(dof.n_dofs(), -1);
    std::vector<dealii::types::global_dof_index> dofs;
    for (const auto &cell : dof.active_cell_iterators())
      {
        dofs.resize(cell->get_fe().n_dofs_per_cell());
        cell->get_dof_indices(dofs);
        for (unsigned i = 0; i < dofs.size(); ++i)
          component[dofs[i]] = int(cell->get_fe().system_to_component_index(i).first);
      }
    return component;
  }

  Point resultant(const dealii::DoFHandler<2> &dof, const dealii::Vector<double> &rhs)
  {
    const std::vector<int> component = dof_components(dof);
    Point                  sum;
    for (std::size_t i = 0; i < rhs.size(); ++i)
      (component[i] == 0 ? sum.x : sum.y) += rhs[i];
    return sum;
  }

  /// Resultants of the loads against the exact ones: uniform (0, −10) on length 2,
  /// linear (1, 0) → (5, 2) on length 2, the point load (3, −4), γ = 20 on area 3.
  void expect_exact_resultant(ElementKind kind, unsigned p)
  {
    const InputModel      model = read_json_string(l_shape_model(vector_fixities));
    Remeshed              r(model, kind);
    const Space           space = make_space(system(p), has_kind(r.tria[1], 3), has_kind(r.tria[1], 4));
    dealii::DoFHandler<2> dof(r.tria[1]);
    distribute(dof, space);
    const auto                 q = gauss_rules(r.tria[1], p + 1);
    dealii::hp::QCollection<1> face_q(dealii::QGauss<1>(p + 1));
    dealii::Vector<double>     surface(dof.n_dofs()), total(dof.n_dofs());
    r.remesher.assemble_loads(dof, space.mapping, q, face_q, {}, surface);
    const auto body = unit_weight_body_forces(model.analysis);
    r.remesher.assemble_loads(dof, space.mapping, q, face_q, body, total);
    const Point       s = resultant(dof, surface), t = resultant(dof, total);
    const double      exact_x = 6.0 + 3.0, exact_y = -20.0 + 2.0 - 4.0;
    const std::string what = space.fe[0].get_name();
    EXPECT_NEAR(s.x, exact_x, 1e-10 * std::abs(exact_x)) << what;
    EXPECT_NEAR(s.y, exact_y, 1e-10 * std::abs(exact_y)) << what;
    EXPECT_NEAR(t.x - s.x, 0.0, 1e-10 * 60.0) << what;
    EXPECT_NEAR(t.y - s.y, -60.0, 1e-10 * 60.0) << what;
  }

  /// Pressures normal to the boundary (positive into the material): linear 2 → 6 on
  /// marker 5 (x = 1, from (1, 1) to (1, 0): pushes towards −x, resultant −4) and water
  /// γw = 10 below y = 1 on marker 3 (x = −1, y from −1 to 1: 10 (1 − y), pushes towards
  /// +x, resultant 20). Resultants exact for every element order.
  void expect_exact_pressure_resultant(ElementKind kind, unsigned p)
  {
    const InputModel model =
        read_json_string(l_shape_model(vector_fixities, R"([{"marker": 5, "pressure": 2, "pressure_end": 6},
                             {"marker": 3, "hydrostatic": {"unit_weight": 10, "level": 1}}])"));
    Remeshed              r(model, kind);
    const Space           space = make_space(system(p), has_kind(r.tria[1], 3), has_kind(r.tria[1], 4));
    dealii::DoFHandler<2> dof(r.tria[1]);
    distribute(dof, space);
    const auto                 q = gauss_rules(r.tria[1], p + 1);
    dealii::hp::QCollection<1> face_q(dealii::QGauss<1>(p + 1));
    dealii::Vector<double>     load(dof.n_dofs());
    r.remesher.assemble_loads(dof, space.mapping, q, face_q, {}, load);
    const Point       s    = resultant(dof, load);
    const std::string what = space.fe[0].get_name();
    EXPECT_NEAR(s.x, -4.0 + 20.0, 1e-10 * 20.0) << what;
    EXPECT_NEAR(s.y, 0.0, 1e-10 * 20.0) << what;
    // The moment about the origin, Σ x_i × F_i over the support points (the elements
    // are isoparametric, Σ N_i x_i = x, so it is ∫ x × t ds): on x = 1, y = 1 − s, the
    // pressure 2 + 4 s pushes in −x, −∫ y F_x = ∫ (1 − s)(2 + 4 s) ds = 5/3; on x = −1
    // the water 10 (1 − y) pushes in +x, −∫ y 10 (1 − y) dy over [−1, 1] = 20/3.
    std::map<dealii::types::global_dof_index, dealii::Point<2>> support;
    dealii::DoFTools::map_dofs_to_support_points(space.mapping, dof, support);
    const std::vector<int> component = dof_components(dof);
    double                 moment    = 0.0;
    for (const auto &[i, x] : support)
      moment += component[i] == 0 ? -x[1] * load[i] : x[0] * load[i];
    EXPECT_NEAR(moment, 25.0 / 3.0, 1e-10 * 20.0) << what;
  }
} // namespace

TEST(RemeshTransferConditions, PressureLoadsHaveExactResultantsAndMoments)
{
  expect_exact_pressure_resultant(ElementKind::triangles, 1);
  expect_exact_pressure_resultant(ElementKind::triangles, 2);
  expect_exact_pressure_resultant(ElementKind::quads, 1);
  expect_exact_pressure_resultant(ElementKind::quads, 2);
}

TEST(RemeshTransferState, ConstantAndLinearFieldsAtQuadraturePointsCarriedExactly)
{
  expect_exact_state_transfer(ElementKind::triangles);
  expect_exact_state_transfer(ElementKind::quads);
  expect_exact_state_transfer(ElementKind::mixed);
}

TEST(RemeshTransferConditions, ConstraintsEqualInterpolateBoundaryValues)
{
  expect_constraints_as_dealii(ElementKind::triangles, scalar<dealii::FE_SimplexP<2>>(1), false);
  expect_constraints_as_dealii(ElementKind::triangles, scalar<dealii::FE_SimplexP<2>>(2), false);
  expect_constraints_as_dealii(ElementKind::quads, scalar<dealii::FE_Q<2>>(1), false);
  expect_constraints_as_dealii(ElementKind::quads, scalar<dealii::FE_Q<2>>(2), false);
  expect_constraints_as_dealii(ElementKind::quads, system(2), true);
  expect_constraints_as_dealii(ElementKind::triangles, system(2), true);
  expect_constraints_as_dealii(ElementKind::mixed, system(1), true);
}

TEST(RemeshTransferConditions, PointFixityConstrainsTheNearestVertex)
{
  Remeshed    r(read_json_string(l_shape_model(R"([{"point": [-1, 1], "fix": "y", "value": [0, 0.25]}])")),
                ElementKind::triangles);
  const Space space = make_space(system(2), true, false);
  dealii::DoFHandler<2> dof(r.tria[1]);
  distribute(dof, space);
  dealii::AffineConstraints<double> constraints;
  r.remesher.make_fixity_constraints(dof, space.mapping, constraints);
  ASSERT_EQ(constraints.n_constraints(), 1u);
  for (const auto &cell : dof.active_cell_iterators())
    for (const unsigned k : cell->vertex_indices())
      if (cell->vertex(k).distance(dealii::Point<2>(-1, 1)) < 1e-12)
        {
          EXPECT_TRUE(constraints.is_constrained(cell->vertex_dof_index(k, 1)));
          EXPECT_EQ(constraints.get_inhomogeneity(cell->vertex_dof_index(k, 1)), 0.25);
        }
}

TEST(RemeshTransferConditions, LoadResultantsAreExact)
{
  expect_exact_resultant(ElementKind::triangles, 1);
  expect_exact_resultant(ElementKind::triangles, 2);
  expect_exact_resultant(ElementKind::quads, 1);
  expect_exact_resultant(ElementKind::quads, 2);
  expect_exact_resultant(ElementKind::mixed, 2);
}

TEST(RemeshTransferConditionsBadInput, HandlerOfAnotherTriangulationOrComponentsThatDoNotFit)
{
  Remeshed              r(read_json_string(l_shape_model(vector_fixities)), ElementKind::triangles);
  const Space           old_space = make_space(system(1), true, false);
  dealii::DoFHandler<2> old_dof(r.tria[0]);
  distribute(old_dof, old_space);
  dealii::AffineConstraints<double> constraints;
  constraints.add_line(0);
  const auto                 q = gauss_rules(r.tria[1], 2);
  dealii::hp::QCollection<1> face_q(dealii::QGauss<1>(2));
  // The old mesh's handler given where the new one is expected.
  EXPECT_THROW(r.remesher.make_fixity_constraints(old_dof, old_space.mapping, constraints), ContractError);
  dealii::Vector<double> rhs(old_dof.n_dofs());
  EXPECT_THROW(r.remesher.assemble_loads(old_dof, old_space.mapping, q, face_q, {}, rhs), ContractError);
  EXPECT_EQ(rhs.linfty_norm(), 0.0);
  // A scalar element with an xy fixity; loads need two components.
  const Space           scalar_space = make_space(scalar<dealii::FE_SimplexP<2>>(2), true, false);
  dealii::DoFHandler<2> scalar_dof(r.tria[1]);
  distribute(scalar_dof, scalar_space);
  EXPECT_THROW(r.remesher.make_fixity_constraints(scalar_dof, scalar_space.mapping, constraints),
               ContractError);
  dealii::Vector<double> scalar_rhs(scalar_dof.n_dofs());
  EXPECT_THROW(r.remesher.assemble_loads(scalar_dof, scalar_space.mapping, q, face_q, {}, scalar_rhs),
               ContractError);
  EXPECT_EQ(scalar_rhs.linfty_norm(), 0.0);
  // A load vector of the wrong size.
  const Space           space = make_space(system(1), true, false);
  dealii::DoFHandler<2> dof(r.tria[1]);
  distribute(dof, space);
  dealii::Vector<double> short_rhs(dof.n_dofs() - 1);
  EXPECT_THROW(r.remesher.assemble_loads(dof, space.mapping, q, face_q, {}, short_rhs), ContractError);
  EXPECT_EQ(short_rhs.linfty_norm(), 0.0);
  EXPECT_EQ(constraints.n_constraints(), 1u);
  EXPECT_TRUE(constraints.is_constrained(0));
}

TEST(RemeshTransferStateBadInput, QuadratureFieldOfTheWrongSize)
{
  Remeshed    r(read_json_string(l_shape_model(vector_fixities)), ElementKind::quads);
  const Space old_space = make_space(system(1), false, true), new_space = make_space(system(1), false, true);
  dealii::DoFHandler<2> old_dof(r.tria[0]), new_dof(r.tria[1]);
  distribute(old_dof, old_space);
  distribute(new_dof, new_space);
  const auto     old_q = gauss_rules(r.tria[0], 2), new_q = gauss_rules(r.tria[1], 2);
  QuadratureData data     = state_field(old_dof, old_space, old_q);
  auto           transfer = [&](const QuadratureData &d, unsigned n) {
    return r.remesher.transfer_quadrature_data(old_dof, old_space.mapping, old_q, d, n, new_dof,
                                                         new_space.mapping, new_q);
  };
  EXPECT_EQ(transfer(data, 2).size(), r.tria[1].n_active_cells());
  EXPECT_THROW(transfer(data, 3), ContractError); // 2 values per point given
  QuadratureData short_data(data.begin(), data.end() - 1);
  EXPECT_THROW(transfer(short_data, 2), ContractError);
  data[4].pop_back();
  EXPECT_THROW(transfer(data, 2), ContractError);
  // Handlers swapped.
  EXPECT_THROW(r.remesher.transfer_quadrature_data(new_dof, new_space.mapping, new_q, data, 2, old_dof,
                                                   old_space.mapping, old_q),
               ContractError);
  data[4].push_back(std::nan(""));
  EXPECT_THROW(transfer(data, 2), InputError);
}

TEST(RemeshTransferState, EquilibriumOfTransferredStressesThroughTheElasticitySolver)
{
  Remeshed               r(read_json_string(l_shape_model(vector_fixities)), ElementKind::triangles);
  const ElasticitySolver old_solver(r.tria[0], 2, &r.remesher.old_mesh()),
      new_solver(r.tria[1], 2, &r.remesher.mesh());
  // σ = (−2, 1, 0.5) everywhere, and a field with div σ = (1, 0) ≠ 0.
  auto field_at = [](const Point &x, bool uniform) -> Stress {
    return uniform ? Stress{{-2.0, 1.0, 0.5}} : Stress{{x.x, 0.0, 0.0}};
  };
  for (const bool uniform : {true, false})
    {
      QuadratureData old_data;
      for (const auto &points : old_solver.quadrature_points())
        {
          old_data.emplace_back();
          for (const Point &x : points)
            for (const double s : field_at(x, uniform))
              old_data.back().push_back(s);
        }
      const QuadratureData moved = r.remesher.transfer_point_data(old_solver.quadrature_points(), old_data, 3,
                                                                  new_solver.quadrature_points());
      std::vector<std::vector<Stress>> stress(moved.size());
      for (std::size_t c = 0; c < moved.size(); ++c)
        for (std::size_t q = 0; q < moved[c].size(); q += 3)
          stress[c].push_back({{moved[c][q], moved[c][q + 1], moved[c][q + 2]}});
      // The tractions σ·n of the field on the whole boundary (markers 1..6), no supports.
      ElasticityProblem problem;
      problem.materials[0] = ElasticMaterial{1000.0, 0.3};
      for (dealii::types::boundary_id b = 1; b <= 6; ++b)
        problem.tractions.push_back({b, [&, uniform](Point x, Point n) {
                                       const Stress s = field_at(x, uniform);
                                       return Point{s[0] * n.x + s[2] * n.y, s[2] * n.x + s[1] * n.y};
                                     }});
      const EquilibriumReport report = new_solver.equilibrium(problem, stress);
      if (uniform)
        EXPECT_LT(report.relative_residual, 1e-10);
      else
        EXPECT_GT(report.relative_residual, 1e-3); // out of equilibrium without a body force
    }
}
