// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file state_transfer.cpp
/// Patch recovery of point samples, their transfer to new points, and the removal of
/// cells from a mesh (see state_transfer.h).

#include <afd/core/errors.h>
#include <afd/core/topology.h>
#include <afd/solver_bridge/adaptive_loop.h>
#include <afd/solver_bridge/state_transfer.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>

namespace afd
{
  namespace
  {
    constexpr unsigned max_basis = 6;

    unsigned n_basis(unsigned degree)
    {
      return degree == 0 ? 1 : degree == 1 ? 3 : 6;
    }

    /// 1, ξ, η, ξ², ξη, η² at local coordinates (ξ, η).
    void basis(Point d, double *b)
    {
      b[0] = 1, b[1] = d.x, b[2] = d.y, b[3] = d.x * d.x, b[4] = d.x * d.y, b[5] = d.y * d.y;
    }

    /// Solves the symmetric positive semi-definite n×n system A x = B (m right-hand
    /// sides, column-major in B) by Cholesky; false when a pivot falls below `tol`
    /// times the largest diagonal entry (the samples do not determine the fit).
    bool cholesky_solve(std::array<double, max_basis * max_basis> A, unsigned n, double *B, unsigned m,
                        double tol)
    {
      double dmax = 0;
      for (unsigned i = 0; i < n; ++i)
        dmax = std::max(dmax, A[i * n + i]);
      if (!(dmax > 0))
        return false;
      for (unsigned j = 0; j < n; ++j)
        {
          double d = A[j * n + j];
          for (unsigned k = 0; k < j; ++k)
            d -= A[j * n + k] * A[j * n + k];
          if (!(d > tol * dmax))
            return false;
          const double l = std::sqrt(d);
          A[j * n + j]   = l;
          for (unsigned i = j + 1; i < n; ++i)
            {
              double s = A[i * n + j];
              for (unsigned k = 0; k < j; ++k)
                s -= A[i * n + k] * A[j * n + k];
              A[i * n + j] = s / l;
            }
        }
      for (unsigned r = 0; r < m; ++r)
        {
          double *x = B + r * n;
          for (unsigned i = 0; i < n; ++i)
            {
              for (unsigned k = 0; k < i; ++k)
                x[i] -= A[i * n + k] * x[k];
              x[i] /= A[i * n + i];
            }
          for (unsigned i = n; i-- > 0;)
            {
              for (unsigned k = i + 1; k < n; ++k)
                x[i] -= A[k * n + i] * x[k];
              x[i] /= A[i * n + i];
            }
        }
      return true;
    }

    /// Shape weights of x in cell c (barycentric / inverse bilinear by Newton).
    unsigned shape_weights(const CellMesh &mesh, std::size_t c, Point x, double *w)
    {
      const unsigned nv = mesh.n_cell_vertices(c);
      const Point    p0 = mesh.points[mesh.cell_vertex(c, 0)], p1 = mesh.points[mesh.cell_vertex(c, 1)],
                  p2 = mesh.points[mesh.cell_vertex(c, 2)];
      if (nv == 3)
        {
          const double a = cross(p1 - p0, p2 - p0);
          w[1]           = cross(x - p0, p2 - p0) / a;
          w[2]           = cross(p1 - p0, x - p0) / a;
          w[0]           = 1 - w[1] - w[2];
          return 3;
        }
      const Point p3 = mesh.points[mesh.cell_vertex(c, 3)];
      double      xi = 0.5, eta = 0.5;
      for (int it = 0; it < 12; ++it)
        {
          const Point y =
              (1 - xi) * (1 - eta) * p0 + xi * (1 - eta) * p1 + xi * eta * p2 + (1 - xi) * eta * p3;
          const Point  dxi  = (1 - eta) * (p1 - p0) + eta * (p2 - p3);
          const Point  deta = (1 - xi) * (p3 - p0) + xi * (p2 - p1);
          const Point  r    = x - y;
          const double det  = cross(dxi, deta);
          const double dx = (r.x * deta.y - r.y * deta.x) / det, de = (dxi.x * r.y - dxi.y * r.x) / det;
          xi += dx, eta += de;
          if (std::abs(dx) + std::abs(de) < 1e-14)
            break;
        }
      w[0] = (1 - xi) * (1 - eta), w[1] = xi * (1 - eta), w[2] = xi * eta, w[3] = (1 - xi) * eta;
      return 4;
    }
  } // namespace

  void CellPointField::add_cell(const std::vector<Point> &cell_points, const std::vector<double> &cell_values)
  {
    if (cell_values.size() != n_components * cell_points.size())
      throw InputError("CellPointField::add_cell: " + std::to_string(cell_values.size()) + " values for " +
                       std::to_string(cell_points.size()) + " points of " + std::to_string(n_components) +
                       " components");
    if (offsets.empty())
      offsets.push_back(0);
    points.insert(points.end(), cell_points.begin(), cell_points.end());
    values.insert(values.end(), cell_values.begin(), cell_values.end());
    offsets.push_back(Index(points.size()));
  }

  PatchRecovery::PatchRecovery(const CellMesh &mesh, const CellPointField &field,
                               const PatchRecoveryOptions &options)
      : mesh_(mesh)
      , n_components_(field.n_components)
      , degree_(options.degree)
  {
    if (degree_ < 1 || degree_ > 2)
      throw OptionError("patch recovery: degree must be 1 or 2 (got " + std::to_string(degree_) + ")");
    if (field.n_cells() != mesh.n_cells() || field.n_components == 0 ||
        field.values.size() != field.n_components * field.points.size() ||
        field.offsets.back() != field.points.size())
      throw InputError("patch recovery: the field has " + std::to_string(field.n_cells()) + " cells and " +
                       std::to_string(field.values.size()) + " values, the mesh " +
                       std::to_string(mesh.n_cells()) + " cells");
    for (std::size_t i = 0; i < field.values.size(); ++i)
      if (!std::isfinite(field.values[i]))
        {
          Location loc;
          loc.where = field.points[i / field.n_components];
          throw InputError("patch recovery: a sample value is not finite", loc);
        }

    // Cells around each vertex (compressed rows).
    const std::size_t  nv = mesh.n_points();
    std::vector<Index> start(nv + 1, 0), cells;
    for (Index c : mesh.cell_vertices)
      ++start[c + 1];
    for (std::size_t v = 0; v < nv; ++v)
      start[v + 1] += start[v];
    cells.resize(start[nv]);
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      for (unsigned k = 0; k < mesh.n_cell_vertices(c); ++k)
        cells[fill[mesh.cell_vertex(c, k)]++] = Index(c);

    const unsigned nc = n_components_;
    coefficients_.assign(nv * nc * max_basis, 0.0);
    radius_.assign(nv, 1.0);
    std::array<double, max_basis> b{};
    std::vector<Index>            patch, mark(mesh.n_cells(), Index(-1));
    // Least-squares fit of degree `degree` over the samples of `patch` about x_v;
    // false when the samples do not determine it.
    auto fit = [&](std::size_t v, unsigned degree) {
      const Point xv = mesh.points[v];
      double      r  = 0;
      for (const Index c : patch)
        for (Index s = field.offsets[c]; s < field.offsets[c + 1]; ++s)
          r = std::max(r, distance(field.points[s], xv));
      radius_[v] = r > 0 ? r : 1.0;
      // Normal equations in scaled coordinates: well conditioned whatever the units.
      const unsigned                            n = n_basis(degree);
      std::array<double, max_basis * max_basis> A{};
      std::vector<double>                       B(n * nc, 0.0);
      std::size_t                               n_samples = 0;
      for (const Index c : patch)
        for (Index s = field.offsets[c]; s < field.offsets[c + 1]; ++s)
          {
            basis((1.0 / radius_[v]) * (field.points[s] - xv), b.data());
            for (unsigned a = 0; a < n; ++a)
              {
                for (unsigned e = 0; e < n; ++e)
                  A[a * n + e] += b[a] * b[e];
                for (unsigned j = 0; j < nc; ++j)
                  B[j * n + a] += b[a] * field.values[nc * s + j];
              }
            ++n_samples;
          }
      if (n_samples == 0)
        return false;
      // A fit needs more samples than unknowns to be a fit, not an interpolation of
      // possibly noisy values; the pivot test catches collinear samples.
      if (degree > 0 && (n_samples < n + 1 || !cholesky_solve(A, n, B.data(), nc, 1e-10)))
        return false;
      if (degree == 0)
        for (unsigned j = 0; j < nc; ++j)
          B[j] /= double(n_samples);
      for (unsigned j = 0; j < nc; ++j)
        for (unsigned a = 0; a < n; ++a)
          coefficients_[(v * nc + j) * max_basis + a] = B[j * n + a];
      return true;
    };
    for (std::size_t v = 0; v < nv; ++v)
      {
        if (start[v] == start[v + 1])
          continue; // not a cell vertex (a midside node): no patch
        patch.assign(cells.begin() + start[v], cells.begin() + start[v + 1]);
        if (fit(v, degree_))
          continue;
        // Too few samples around v (a corner, a boundary vertex with one or two
        // cells): the patch grows by the cells around its vertices, as Zienkiewicz
        // and Zhu recover boundary values from the neighbouring interior patches.
        for (const Index c : patch)
          mark[c] = Index(v);
        const std::size_t own = patch.size();
        for (std::size_t i = 0; i < own; ++i)
          for (unsigned k = 0; k < mesh.n_cell_vertices(patch[i]); ++k)
            {
              const VertexId w = mesh.cell_vertex(patch[i], k);
              for (Index j = start[w]; j < start[w + 1]; ++j)
                if (mark[cells[j]] != Index(v))
                  {
                    mark[cells[j]] = Index(v);
                    patch.push_back(cells[j]);
                  }
            }
        if (fit(v, degree_))
          continue;
        ++n_lowered_;
        for (unsigned degree = degree_; degree-- > 0;)
          if (fit(v, degree))
            break;
      }
  }

  void PatchRecovery::evaluate_fit(VertexId v, Point x, double *out) const
  {
    std::array<double, max_basis> b{};
    basis((1.0 / radius_[v]) * (x - mesh_.points[v]), b.data());
    for (unsigned j = 0; j < n_components_; ++j)
      {
        const double *a = &coefficients_[(std::size_t(v) * n_components_ + j) * max_basis];
        out[j]          = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
      }
  }

  std::vector<double> PatchRecovery::nodal() const
  {
    std::vector<double> out(mesh_.n_points() * n_components_);
    for (std::size_t v = 0; v < mesh_.n_points(); ++v)
      for (unsigned j = 0; j < n_components_; ++j)
        out[v * n_components_ + j] = coefficients_[(v * n_components_ + j) * max_basis];
    return out;
  }

  void PatchRecovery::evaluate(const CellLocation &location, Point x, double *out) const
  {
    std::vector<double> fit(n_components_);
    for (unsigned j = 0; j < n_components_; ++j)
      out[j] = 0;
    for (unsigned k = 0; k < location.n_vertices; ++k)
      {
        evaluate_fit(mesh_.cell_vertex(location.cell, k), x, fit.data());
        for (unsigned j = 0; j < n_components_; ++j)
          out[j] += location.weights[k] * fit[j];
      }
  }

  void PatchRecovery::evaluate_in_cell(std::size_t c, Point x, double *out) const
  {
    CellLocation loc;
    loc.cell       = Index(c);
    loc.n_vertices = shape_weights(mesh_, c, x, loc.weights.data());
    evaluate(loc, x, out);
  }

  std::vector<double> transfer_point_field(const Mesh &old_mesh, const CellPointField &old_field,
                                           const std::vector<Point>   &new_points,
                                           const PatchRecoveryOptions &options)
  {
    const PatchRecovery  recovery(make_mixed_cell_mesh(old_mesh), old_field, options);
    const FieldEvaluator evaluator(old_mesh);
    const unsigned       nc = old_field.n_components;
    std::vector<double>  out(new_points.size() * nc);
    TriangleId           hint = invalid_index;
    for (std::size_t i = 0; i < new_points.size(); ++i)
      {
        const CellLocation loc = evaluator.locate(new_points[i], hint);
        hint                   = loc.hint;
        recovery.evaluate(loc, new_points[i], &out[i * nc]);
      }
    return out;
  }

  std::vector<double> transfer_point_field_by_region(const Mesh &old_mesh, const CellPointField &old_field,
                                                     const std::vector<Point>   &new_points,
                                                     const std::vector<int>     &new_point_region,
                                                     const PatchRecoveryOptions &options)
  {
    if (new_point_region.size() != new_points.size())
      throw InputError("transfer_point_field_by_region: " + std::to_string(new_point_region.size()) +
                       " regions for " + std::to_string(new_points.size()) + " points");
    const std::size_t n_tri = old_mesh.n_triangles(), n_quad = old_mesh.n_quads();
    if (old_field.n_cells() != n_tri + n_quad)
      throw InputError("transfer_point_field_by_region: the field has " +
                       std::to_string(old_field.n_cells()) + " cells, the mesh " +
                       std::to_string(n_tri + n_quad));
    auto region_of = [&](std::size_t c) {
      return c < n_tri ? (old_mesh.triangle_region.empty() ? 0 : old_mesh.triangle_region[c])
                       : (old_mesh.quad_region.empty() ? 0 : old_mesh.quad_region[c - n_tri]);
    };
    std::vector<int> regions = new_point_region;
    std::sort(regions.begin(), regions.end());
    regions.erase(std::unique(regions.begin(), regions.end()), regions.end());
    const unsigned      nc = old_field.n_components;
    std::vector<double> out(new_points.size() * nc);
    for (const int r : regions)
      {
        // The old cells of region r as a mesh of their own, and their samples.
        std::vector<bool> drop_tri(n_tri), drop_quad(n_quad);
        bool              any = false;
        for (std::size_t c = 0; c < n_tri + n_quad; ++c)
          {
            const bool keep                                  = region_of(c) == r;
            any                                              = any || keep;
            (c < n_tri ? drop_tri[c] : drop_quad[c - n_tri]) = !keep;
          }
        if (!any)
          throw InputError("transfer_point_field_by_region: region " + std::to_string(r) +
                           " has new points but no old cell");
        const MeshSubset sub = remove_cells(old_mesh, drop_tri, drop_quad);
        CellPointField   field;
        field.n_components = nc;
        auto add           = [&](std::size_t c) {
          const Index b = old_field.offsets[c], e = old_field.offsets[c + 1];
          field.add_cell({old_field.points.begin() + b, old_field.points.begin() + e},
                                   {old_field.values.begin() + std::ptrdiff_t(nc) * b,
                          old_field.values.begin() + std::ptrdiff_t(nc) * e});
        };
        for (const TriangleId t : sub.triangle_origin)
          add(t);
        for (const Index q : sub.quad_origin)
          add(n_tri + q);
        std::vector<Point>       points;
        std::vector<std::size_t> where;
        for (std::size_t i = 0; i < new_points.size(); ++i)
          if (new_point_region[i] == r)
            points.push_back(new_points[i]), where.push_back(i);
        const std::vector<double> values = transfer_point_field(sub.mesh, field, points, options);
        for (std::size_t i = 0; i < where.size(); ++i)
          std::copy_n(values.begin() + std::ptrdiff_t(nc * i), nc,
                      out.begin() + std::ptrdiff_t(nc * where[i]));
      }
    return out;
  }

  namespace
  {
    /// in_model_after over the cells a set lists in `member` (its triangles or quads).
    template <typename Cells>
    std::vector<bool> cells_in_model_after(const std::vector<StageSet> &stages, Cells StageSet::*member,
                                           std::size_t n_cells, std::size_t n_done)
    {
      std::vector<bool> in(n_cells, true), seen(n_cells, false);
      for (const StageSet &s : stages) // void from the start: first named by a construct stage
        for (const auto c : s.*member)
          {
            assert(c < n_cells);
            if (!seen[c])
              in[c] = s.action == StageSpec::Action::excavate;
            seen[c] = true;
          }
      for (std::size_t k = 0; k < std::min(n_done, stages.size()); ++k)
        for (const auto c : stages[k].*member)
          in[c] = stages[k].action == StageSpec::Action::construct;
      return in;
    }
  } // namespace

  std::vector<bool> in_model_after(const std::vector<StageSet> &stages, std::size_t n_triangles,
                                   std::size_t n_done)
  {
    return cells_in_model_after(stages, &StageSet::elements, n_triangles, n_done);
  }

  std::vector<bool> quads_in_model_after(const std::vector<StageSet> &stages, std::size_t n_quads,
                                         std::size_t n_done)
  {
    return cells_in_model_after(stages, &StageSet::quads, n_quads, n_done);
  }

  MeshSubset remove_cells(const Mesh &mesh, const std::vector<bool> &remove_triangle,
                          const std::vector<bool> &remove_quad)
  {
    if (remove_triangle.size() != mesh.n_triangles() ||
        (!remove_quad.empty() && remove_quad.size() != mesh.n_quads()))
      throw InputError("remove_cells: " + std::to_string(remove_triangle.size()) + " triangle and " +
                       std::to_string(remove_quad.size()) + " quad flags for a mesh of " +
                       std::to_string(mesh.n_triangles()) + " triangles and " +
                       std::to_string(mesh.n_quads()) + " quads");
    MeshSubset out;
    out.vertex_map.assign(mesh.n_vertices(), invalid_index);
    Mesh &m   = out.mesh;
    auto  use = [&](VertexId v) {
      if (v == invalid_index)
        return invalid_index;
      if (out.vertex_map[v] == invalid_index)
        {
          out.vertex_map[v] = VertexId(m.points.size());
          m.points.push_back(mesh.points[v]);
          m.vertex_flags.push_back(mesh.vertex_flags.empty() ? 0 : mesh.vertex_flags[v]);
          if (!mesh.vertex_curve.empty())
            m.vertex_curve.push_back(mesh.vertex_curve[v]);
        }
      return out.vertex_map[v];
    };
    const bool higher_tri = !mesh.triangle_midside.empty(), higher_quad = !mesh.quad_midside.empty();
    // The n renumbered vertices of cell c of `from`, appended to `to`.
    auto copy_corners = [&](const std::vector<VertexId> &from, std::vector<VertexId> &to, std::size_t c,
                            int n) {
      for (int k = 0; k < n; ++k)
        to.push_back(use(from[n * c + k]));
    };
    for (std::size_t t = 0; t < mesh.n_triangles(); ++t)
      {
        if (remove_triangle[t])
          continue;
        out.triangle_origin.push_back(TriangleId(t));
        copy_corners(mesh.triangles, m.triangles, t, 3);
        if (!mesh.triangle_region.empty())
          m.triangle_region.push_back(mesh.triangle_region[t]);
        if (!mesh.constrained_edge.empty())
          for (int k = 0; k < 3; ++k)
            m.constrained_edge.push_back(mesh.constrained_edge[3 * t + k]);
        if (higher_tri)
          copy_corners(mesh.triangle_midside, m.triangle_midside, t, 3);
        if (!mesh.element_order.empty())
          m.element_order.push_back(mesh.element_order[t]);
      }
    for (std::size_t q = 0; q < mesh.n_quads(); ++q)
      {
        if (!remove_quad.empty() && remove_quad[q])
          continue;
        out.quad_origin.push_back(Index(q));
        copy_corners(mesh.quads, m.quads, q, 4);
        if (!mesh.quad_region.empty())
          m.quad_region.push_back(mesh.quad_region[q]);
        if (higher_quad)
          copy_corners(mesh.quad_midside, m.quad_midside, q, 4);
        if (!mesh.quad_centre.empty())
          m.quad_centre.push_back(use(mesh.quad_centre[q]));
        if (!mesh.quad_order.empty())
          m.quad_order.push_back(mesh.quad_order[q]);
      }
    if (m.n_triangles() + m.n_quads() == 0)
      throw InputError("remove_cells: every cell of the mesh would be removed");
    compute_neighbors(m);

    // A boundary edge survives when a remaining cell has it.
    std::vector<std::uint8_t>  has_edge;
    std::vector<std::uint64_t> edges;
    for (std::size_t t = 0; t < m.n_triangles(); ++t)
      for (int k = 0; k < 3; ++k)
        edges.push_back(edge_key(m.triangles[3 * t + k], m.triangles[3 * t + (k + 1) % 3]));
    for (std::size_t q = 0; q < m.n_quads(); ++q)
      for (int k = 0; k < 4; ++k)
        edges.push_back(edge_key(m.quads[4 * q + k], m.quads[4 * q + (k + 1) % 4]));
    std::sort(edges.begin(), edges.end());
    for (const BoundaryEdge &e : mesh.boundary_edges)
      {
        const VertexId a = out.vertex_map[e.a], b = out.vertex_map[e.b];
        if (a == invalid_index || b == invalid_index ||
            !std::binary_search(edges.begin(), edges.end(), edge_key(a, b)))
          continue;
        m.boundary_edges.push_back({a, b, e.segment, e.marker});
      }
    for (const VertexId v : mesh.input_vertex)
      m.input_vertex.push_back(v == invalid_index ? invalid_index : out.vertex_map[v]);
    return out;
  }
} // namespace afd
