// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file lagrange_evaluation.h
/// Fast evaluation of a finite element function at arbitrary reference points, for
/// RemeshTransfer::interpolate (private to the bridge).
///
/// Specificities of this implementation (written here because speed demands it):
/// - deal.II's FiniteElement::shape_value(i, p) is a virtual call per shape function
///   that rebuilds the 1D Lagrange polynomials (FE_Q) or the barycentric monomials
///   (FE_SimplexP) at every call; the transfer evaluates millions of points, one or a
///   few per old cell, so FEValues-style tables per cell do not pay either. Instead
///   each scalar base element is written once in the monomial basis of its space
///   (x^a y^b with a + b ≤ p on the triangle, a, b ≤ p on the quadrilateral): the
///   coefficients C solve C M^T = Φ, with M the monomials and Φ the shape values at
///   the element's own support points (unisolvent for a Lagrange element), and are
///   checked against shape_value() at other points. An element this cannot represent
///   exactly (another space, no support points, non-primitive) is not taken: the
///   caller falls back to shape_value().
/// - Quadrilateral elements whose shape functions are products of 1D Lagrange
///   polynomials on the distinct coordinates of their support points (FE_Q) are
///   evaluated that way instead (checked like the monomial table): for Q2, 6 1D
///   values and 9 products instead of 9 × 9 coefficients.
/// - A component of a vector-valued element (FESystem) is evaluated from the shape
///   functions of that component only, each through its base element's table; the
///   shape values of the last point are kept, so the components of one point and
///   several vectors evaluate them once.

#pragma once

#include <deal.II/base/point.h>
#include <deal.II/fe/fe.h>
#include <deal.II/hp/fe_collection.h>

#include <memory>
#include <vector>

namespace afd
{
  /// The shape functions of one scalar element as polynomials in monomials.
  class MonomialShapes
  {
  public:
    /// The table of `fe`, or null when `fe` is not a scalar Lagrange element whose
    /// shape functions span exactly the full polynomial space of its degree on its
    /// cell (triangle P_p or quadrilateral Q_p), to 1e-10.
    static std::unique_ptr<MonomialShapes> make(const dealii::FiniteElement<2> &fe);

    unsigned n_shapes() const { return n_; }
    /// values[i] = φ_i(p) for every shape function i. @pre values has n_shapes() entries.
    void values(const dealii::Point<2> &p, double *values) const;

  private:
    /// Whether values() equals fe.shape_value() at points off the support points.
    bool represents(const dealii::FiniteElement<2> &fe) const;
    /// The tensor-product form, if it represents the element (tensor_ set).
    bool try_tensor_product(const dealii::FiniteElement<2> &fe);

    unsigned n_       = 0; ///< shape functions = monomials
    unsigned degree_  = 0;
    bool     simplex_ = false;
    /// Tensor form: φ_i(x, y) = ℓ_{ta_[i]}(x) ℓ_{tb_[i]}(y), ℓ_a the 1D Lagrange
    /// polynomial of node a among nodes_ (scale_[a] = 1 / Π_{m≠a} (nodes_[a] − nodes_[m])).
    bool                        tensor_ = false;
    std::vector<double>         nodes_, scale_;
    std::vector<unsigned>       ta_, tb_;
    std::vector<unsigned>       a_, b_; ///< exponents of monomial k: x^a_[k] y^b_[k]
    std::vector<double>         c_;     ///< c_[n_ * i + k]: coefficient of monomial k in φ_i
    mutable std::vector<double> monomials_;
  };

  /// One component of every element of a collection, through MonomialShapes.
  class ComponentEvaluation
  {
  public:
    /// Tables for `fe` (every element and component), or null when one element has
    /// a non-primitive shape function or a base element MonomialShapes cannot take.
    static std::unique_ptr<ComponentEvaluation> make(const dealii::hp::FECollection<2> &fe);

    /// Σ_i u[dofs[i]] φ_i(p) over the shape functions i of component `component` of
    /// element `fe_index`, at reference point p; `dofs` the cell's dof indices.
    template <typename VectorType>
    double value(unsigned fe_index, unsigned component, const dealii::Point<2> &p,
                 const dealii::types::global_dof_index *dofs, const VectorType &u) const
    {
      const Component &c = components_[fe_index][component];
      if (c.shapes == nullptr)
        return 0.0; // this element has no shape function in the component
      double *phi = scratch_.data();
      if (c.shapes != last_shapes_ || p != last_point_)
        {
          c.shapes->values(p, phi);
          last_shapes_ = c.shapes;
          last_point_  = p;
        }
      double sum = 0.0;
      for (const auto &[i, j] : c.dofs)
        sum += u[dofs[i]] * phi[j];
      return sum;
    }

  private:
    struct Component
    {
      const MonomialShapes *shapes = nullptr;
      /// (the cell's dof i, its shape function j of the base element)
      std::vector<std::pair<unsigned, unsigned>> dofs;
    };
    std::vector<std::unique_ptr<MonomialShapes>> bases_;
    std::vector<std::vector<Component>>          components_; ///< [fe index][component]
    mutable std::vector<double>                  scratch_;
    mutable const MonomialShapes                *last_shapes_ = nullptr; ///< what scratch_ holds
    mutable dealii::Point<2>                     last_point_;
  };
} // namespace afd
