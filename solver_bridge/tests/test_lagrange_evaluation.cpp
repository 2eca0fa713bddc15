// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the monomial tables behind RemeshTransfer's fast transfer
// (src/lagrange_evaluation.h): every Lagrange element they take evaluates as deal.II's
// own shape_value does, and the elements they cannot represent exactly are refused
// (the transfer then takes the general path).

#include "lagrange_evaluation.h"

#include <deal.II/fe/fe_dgq.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_q_bubbles.h>
#include <deal.II/fe/fe_raviart_thomas.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_simplex_p_bubbles.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/lac/vector.h>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace
{
  using afd::ComponentEvaluation;
  using afd::MonomialShapes;

  /// Points of the reference cell (inside the triangle x + y ≤ 1 when `simplex`),
  /// vertices and edges included.
  std::vector<dealii::Point<2>> reference_points(bool simplex)
  {
    std::vector<dealii::Point<2>> points;
    for (int i = 0; i <= 7; ++i)
      for (int j = 0; j <= 7; ++j)
        if (!simplex || i + j <= 7)
          points.emplace_back(i / 7.0, j / 7.0);
    return points;
  }

  void expect_table_matches(const dealii::FiniteElement<2> &fe, bool simplex)
  {
    const std::unique_ptr<MonomialShapes> table = MonomialShapes::make(fe);
    ASSERT_TRUE(table) << fe.get_name();
    ASSERT_EQ(table->n_shapes(), fe.n_dofs_per_cell());
    std::vector<double> v(table->n_shapes());
    for (const dealii::Point<2> &p : reference_points(simplex))
      {
        table->values(p, v.data());
        for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
          EXPECT_NEAR(v[i], fe.shape_value(i, p), 1e-12) << fe.get_name() << " shape " << i << " at " << p;
      }
  }
} // namespace

TEST(MonomialShapes, LagrangeElementsEvaluateAsShapeValue)
{
  for (unsigned p = 1; p <= 3; ++p)
    {
      expect_table_matches(dealii::FE_Q<2>(p), false);
      expect_table_matches(dealii::FE_DGQ<2>(p), false);
    }
  for (unsigned p = 1; p <= 2; ++p)
    expect_table_matches(dealii::FE_SimplexP<2>(p), true);
}

TEST(MonomialShapes, ElementsOfOtherSpacesAreRefused)
{
  EXPECT_FALSE(MonomialShapes::make(dealii::FE_Q_Bubbles<2>(1)));        // Q1 + a bubble
  EXPECT_FALSE(MonomialShapes::make(dealii::FE_SimplexP_Bubbles<2>(2))); // P2 + a bubble
  EXPECT_FALSE(MonomialShapes::make(dealii::FE_RaviartThomas<2>(0)));    // vector-valued
  EXPECT_FALSE(MonomialShapes::make(dealii::FESystem<2>(dealii::FE_Q<2>(1), 2)));
}

TEST(ComponentEvaluation, EachComponentOfASystemIsItsOwnShapeFunctions)
{
  // A Taylor–Hood-like pair: component 0 quadratic, component 1 linear.
  const dealii::FESystem<2>         fe(dealii::FE_Q<2>(2), 1, dealii::FE_Q<2>(1), 1);
  const dealii::hp::FECollection<2> collection(fe);
  const auto                        evaluation = ComponentEvaluation::make(collection);
  ASSERT_TRUE(evaluation);
  std::vector<dealii::types::global_dof_index> dofs(fe.n_dofs_per_cell());
  dealii::Vector<double>                       u(fe.n_dofs_per_cell());
  for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
    {
      dofs[i]    = fe.n_dofs_per_cell() - 1 - i; // a permutation, as a cell's global dofs are
      u[dofs[i]] = std::sin(1.0 + i);
    }
  for (const dealii::Point<2> &p : reference_points(false))
    for (unsigned c = 0; c < 2; ++c)
      {
        double expected = 0.0;
        for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
          expected += u[dofs[i]] * fe.shape_value_component(i, p, c);
        EXPECT_NEAR(evaluation->value(0, c, p, dofs.data(), u), expected, 1e-12) << "component " << c;
      }
}

TEST(ComponentEvaluation, CollectionsWithAnElementItCannotTakeAreRefused)
{
  dealii::hp::FECollection<2> with_bubbles(dealii::FE_Q<2>(2));
  with_bubbles.push_back(dealii::FE_Q_Bubbles<2>(2));
  EXPECT_FALSE(ComponentEvaluation::make(with_bubbles));
  EXPECT_FALSE(ComponentEvaluation::make(dealii::hp::FECollection<2>(dealii::FE_RaviartThomas<2>(0))));
  dealii::hp::FECollection<2> mixed(dealii::FE_SimplexP<2>(2));
  mixed.push_back(dealii::FE_Q<2>(2));
  EXPECT_TRUE(ComponentEvaluation::make(mixed));
}
