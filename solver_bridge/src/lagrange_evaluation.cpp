// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file lagrange_evaluation.cpp
/// Monomial tables of Lagrange elements (see lagrange_evaluation.h).

#include "lagrange_evaluation.h"

#include <deal.II/grid/reference_cell.h>
#include <deal.II/lac/full_matrix.h>

#include <algorithm>
#include <cmath>

namespace afd
{
  std::unique_ptr<MonomialShapes> MonomialShapes::make(const dealii::FiniteElement<2> &fe)
  {
    // Degree < 8: values() keeps the powers of x and y on the stack.
    if (fe.n_components() != 1 || !fe.has_support_points() || fe.n_dofs_per_cell() == 0 || fe.degree >= 8)
      return nullptr;
    const bool simplex = fe.reference_cell() == dealii::ReferenceCells::Triangle;
    if (!simplex && fe.reference_cell() != dealii::ReferenceCells::Quadrilateral)
      return nullptr;
    auto table       = std::unique_ptr<MonomialShapes>(new MonomialShapes);
    table->degree_   = fe.degree;
    table->simplex_  = simplex;
    const unsigned p = fe.degree;
    for (unsigned b = 0; b <= p; ++b)
      for (unsigned a = 0; a <= p; ++a)
        if (!simplex || a + b <= p)
          {
            table->a_.push_back(a);
            table->b_.push_back(b);
          }
    const unsigned n = unsigned(table->a_.size());
    if (n != fe.n_dofs_per_cell())
      return nullptr; // another space (bubbles, enriched): not a full P_p / Q_p
    table->n_ = n;
    table->monomials_.resize(n);

    // C M^T = Φ at the support points: C = Φ M^{-T}.
    const std::vector<dealii::Point<2>> &x = fe.get_unit_support_points();
    dealii::FullMatrix<double>           m(n, n), phi(n, n);
    for (unsigned j = 0; j < n; ++j)
      for (unsigned k = 0; k < n; ++k)
        {
          m(j, k)   = std::pow(x[j][0], table->a_[k]) * std::pow(x[j][1], table->b_[k]);
          phi(k, j) = fe.shape_value(k, x[j]);
        }
    try
      {
        m.gauss_jordan(); // m is now M^{-1}
      }
    catch (...)
      {
        return nullptr; // support points not unisolvent for the monomials
      }
    table->c_.assign(std::size_t(n) * n, 0.0);
    for (unsigned i = 0; i < n; ++i)
      for (unsigned k = 0; k < n; ++k)
        {
          double s = 0.0;
          for (unsigned j = 0; j < n; ++j)
            s += phi(i, j) * m(k, j);
          table->c_[std::size_t(n) * i + k] = s;
        }

    if (!table->represents(fe))
      return nullptr;
    if (!simplex && !table->try_tensor_product(fe))
      table->tensor_ = false; // the monomial table stays
    return table;
  }

  bool MonomialShapes::represents(const dealii::FiniteElement<2> &fe) const
  {
    // The representation must be exact: checked away from the support points.
    const dealii::Point<2> checks[] = {{0.13, 0.21}, {0.61, 0.17}, {0.27, 0.55}, {0.05, 0.9}, {0.4, 0.4}};
    std::vector<double>    v(n_);
    for (const dealii::Point<2> &q : checks)
      {
        const dealii::Point<2> c = simplex_ && q[0] + q[1] > 1 ? dealii::Point<2>(0.5 * q[0], 0.5 * q[1]) : q;
        values(c, v.data());
        for (unsigned i = 0; i < n_; ++i)
          if (std::abs(v[i] - fe.shape_value(i, c)) > 1e-10 * std::max(1.0, std::abs(v[i])))
            return false;
      }
    return true;
  }

  bool MonomialShapes::try_tensor_product(const dealii::FiniteElement<2> &fe)
  {
    // The 1D nodes: the distinct x coordinates of the support points, which must be
    // the distinct y coordinates too (p + 1 of them).
    const std::vector<dealii::Point<2>> &x = fe.get_unit_support_points();
    std::vector<double>                  nodes;
    for (const dealii::Point<2> &q : x)
      nodes.push_back(q[0]);
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    if (nodes.size() != degree_ + 1)
      return false;
    auto node_of = [&](double t) {
      for (unsigned a = 0; a < nodes.size(); ++a)
        if (t == nodes[a])
          return a;
      return unsigned(nodes.size());
    };
    nodes_ = nodes;
    scale_.assign(nodes.size(), 1.0);
    for (unsigned a = 0; a < nodes.size(); ++a)
      for (unsigned m = 0; m < nodes.size(); ++m)
        if (m != a)
          scale_[a] /= nodes[a] - nodes[m];
    ta_.clear();
    tb_.clear();
    for (const dealii::Point<2> &q : x)
      {
        ta_.push_back(node_of(q[0]));
        tb_.push_back(node_of(q[1]));
        if (ta_.back() == nodes.size() || tb_.back() == nodes.size())
          return false;
      }
    tensor_ = true;
    return represents(fe);
  }

  void MonomialShapes::values(const dealii::Point<2> &p, double *values) const
  {
    if (tensor_)
      {
        // ℓ_a(t) = scale_a Π_{m≠a} (t − t_m) in x and in y, then the products.
        const unsigned n1 = degree_ + 1;
        double         lx[8], ly[8];
        for (unsigned a = 0; a < n1; ++a)
          {
            double px = scale_[a], py = scale_[a];
            for (unsigned m = 0; m < n1; ++m)
              if (m != a)
                {
                  px *= p[0] - nodes_[m];
                  py *= p[1] - nodes_[m];
                }
            lx[a] = px;
            ly[a] = py;
          }
        for (unsigned i = 0; i < n_; ++i)
          values[i] = lx[ta_[i]] * ly[tb_[i]];
        return;
      }
    // Powers once, then each monomial a product and each shape a dot product
    // (n ≤ 16 for the cubic quadrilateral).
    double xp[8], yp[8];
    xp[0] = yp[0] = 1.0;
    for (unsigned d = 1; d <= degree_; ++d)
      {
        xp[d] = xp[d - 1] * p[0];
        yp[d] = yp[d - 1] * p[1];
      }
    double *mono = monomials_.data();
    for (unsigned k = 0; k < n_; ++k)
      mono[k] = xp[a_[k]] * yp[b_[k]];
    const double *c = c_.data();
    for (unsigned i = 0; i < n_; ++i, c += n_)
      {
        double s = 0.0;
        for (unsigned k = 0; k < n_; ++k)
          s += c[k] * mono[k];
        values[i] = s;
      }
  }

  std::unique_ptr<ComponentEvaluation>
  ComponentEvaluation::make(const dealii::hp::FECollection<2> &collection)
  {
    auto           evaluation   = std::unique_ptr<ComponentEvaluation>(new ComponentEvaluation);
    const unsigned n_components = collection.n_components();
    std::size_t    scratch      = 0;
    for (unsigned f = 0; f < collection.size(); ++f)
      {
        const dealii::FiniteElement<2> &fe = collection[f];
        evaluation->components_.emplace_back(n_components);
        std::vector<const MonomialShapes *> base_tables(fe.n_base_elements(), nullptr);
        for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
          {
            if (!fe.is_primitive(i))
              return nullptr;
            const auto     base      = fe.system_to_base_index(i);
            const unsigned base_no   = base.first.first;
            const unsigned component = fe.system_to_component_index(i).first;
            if (base_tables[base_no] == nullptr)
              {
                evaluation->bases_.push_back(MonomialShapes::make(fe.base_element(base_no)));
                if (!evaluation->bases_.back())
                  return nullptr;
                base_tables[base_no] = evaluation->bases_.back().get();
                scratch              = std::max<std::size_t>(scratch, base_tables[base_no]->n_shapes());
              }
            Component &c = evaluation->components_[f][component];
            if (c.shapes != nullptr && c.shapes != base_tables[base_no])
              return nullptr; // one component from two base elements: not a plain FESystem
            c.shapes = base_tables[base_no];
            c.dofs.emplace_back(i, base.second);
          }
      }
    evaluation->scratch_.resize(scratch);
    return evaluation;
  }
} // namespace afd
