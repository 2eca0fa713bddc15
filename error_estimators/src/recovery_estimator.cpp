// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Zienkiewicz–Zhu recovery estimator with superconvergent patch recovery (SPR).
//
// Reference: O. C. Zienkiewicz, J. Z. Zhu, "The superconvergent patch recovery and a
// posteriori error estimates", Parts 1 and 2, Int. J. Numer. Meth. Engng 33 (1992).
//
// Specificities of this implementation:
// - one patch per vertex (the cells around it), the gradient sampled at the
//   superconvergent points of each cell, a linear polynomial per gradient component
//   fitted by a rank-revealing QR (Eigen) in coordinates centred on the vertex and
//   scaled by the patch radius, so a degenerate patch is detected by its rank, not by
//   comparing a determinant with zero;
// - boundary vertices take the average of the interior patch polynomials that cover
//   them (Part 1), falling back to their own patch and then to the area-weighted
//   average of the sampled gradients;
// - η_K integrates |G* − ∇u_h|² exactly on straight triangles (edge-midpoint rule,
//   the integrand is quadratic) and on parallelograms (3×3 Gauss).
#include <afd/error_estimators/recovery_estimator.h>

#include <afd/core/errors.h>
#include <afd/core/topology.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace afd
{
  namespace
  {
    /// Bilinear shape functions on [-1,1]² (vertices counter-clockwise from (−1,−1))
    /// and their reference derivatives.
    struct QuadShape
    {
      std::array<double, 4> n, dxi, deta;
    };

    QuadShape quad_shape(double xi, double eta)
    {
      static constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
      QuadShape               s;
      for (int i = 0; i < 4; ++i)
        {
          s.n[i]    = 0.25 * (1 + sx[i] * xi) * (1 + sy[i] * eta);
          s.dxi[i]  = 0.25 * sx[i] * (1 + sy[i] * eta);
          s.deta[i] = 0.25 * sy[i] * (1 + sx[i] * xi);
        }
      return s;
    }

    /// Physical point, Jacobian determinant and shape-function gradients of a quad at
    /// a reference point.
    struct QuadPoint
    {
      Point                 x;
      double                det_j = 0.0;
      std::array<double, 4> n, dx, dy;
    };

    QuadPoint quad_point(const std::array<Point, 4> &v, double xi, double eta)
    {
      const QuadShape s = quad_shape(xi, eta);
      QuadPoint       q;
      double          j11 = 0, j12 = 0, j21 = 0, j22 = 0; // J = ∂(x,y)/∂(ξ,η)
      for (int i = 0; i < 4; ++i)
        {
          q.x = q.x + s.n[i] * v[i];
          j11 += s.dxi[i] * v[i].x;
          j12 += s.deta[i] * v[i].x;
          j21 += s.dxi[i] * v[i].y;
          j22 += s.deta[i] * v[i].y;
        }
      q.det_j = j11 * j22 - j12 * j21; // positive: validate_cell_mesh checked convexity
      for (int i = 0; i < 4; ++i)
        {
          // ∇N = J^{-T} ∇_ξ N
          q.dx[i] = (j22 * s.dxi[i] - j21 * s.deta[i]) / q.det_j;
          q.dy[i] = (-j12 * s.dxi[i] + j11 * s.deta[i]) / q.det_j;
        }
      q.n = s.n;
      return q;
    }

    /// Gradients of the three linear shape functions of a triangle, and its area.
    void triangle_gradients(const std::array<Point, 3> &v, std::array<double, 3> &dx,
                            std::array<double, 3> &dy, double &area)
    {
      const double twice = cross(v[1] - v[0], v[2] - v[0]);
      area               = 0.5 * twice;
      for (int i = 0; i < 3; ++i)
        {
          const Point a = v[(i + 1) % 3], b = v[(i + 2) % 3];
          dx[i] = (a.y - b.y) / twice;
          dy[i] = (b.x - a.x) / twice;
        }
    }

    constexpr double gauss_2 = 0.57735026918962576; // 1/√3

    /// The sampled finite element gradients: sample s of cell c is
    /// sample_offsets[c] + k; its position is sample_x[s] and its gradient
    /// sample_grad[(2 n_c) s + 2 j + d].
    struct Samples
    {
      std::vector<Index>  offsets;
      std::vector<Point>  x;
      std::vector<double> grad;
      std::vector<double> weight; // the area a sample stands for (fallback averaging)
    };

    Samples sample_gradients(const CellMesh &mesh, const std::vector<double> &u, unsigned nc,
                             QuadSampling quad_sampling)
    {
      Samples s;
      s.offsets.reserve(mesh.n_cells() + 1);
      s.offsets.push_back(0);
      const std::size_t stride = 2 * nc;
      for (std::size_t c = 0; c < mesh.n_cells(); ++c)
        {
          if (mesh.n_cell_vertices(c) == 3)
            {
              std::array<Point, 3>    v;
              std::array<VertexId, 3> id;
              for (unsigned k = 0; k < 3; ++k)
                v[k] = mesh.points[id[k] = mesh.cell_vertex(c, k)];
              std::array<double, 3> dx, dy;
              double                area;
              triangle_gradients(v, dx, dy, area);
              s.x.push_back((1.0 / 3.0) * (v[0] + v[1] + v[2]));
              s.weight.push_back(area);
              for (unsigned j = 0; j < nc; ++j)
                {
                  double gx = 0, gy = 0;
                  for (unsigned k = 0; k < 3; ++k)
                    {
                      gx += dx[k] * u[nc * id[k] + j];
                      gy += dy[k] * u[nc * id[k] + j];
                    }
                  s.grad.push_back(gx);
                  s.grad.push_back(gy);
                }
            }
          else
            {
              std::array<Point, 4>    v;
              std::array<VertexId, 4> id;
              for (unsigned k = 0; k < 4; ++k)
                v[k] = mesh.points[id[k] = mesh.cell_vertex(c, k)];
              const bool   centre    = quad_sampling == QuadSampling::centroid;
              const int    n_ref     = centre ? 1 : 4;
              const double ref[4][2] = {
                  {-gauss_2, -gauss_2}, {gauss_2, -gauss_2}, {gauss_2, gauss_2}, {-gauss_2, gauss_2}};
              for (int r = 0; r < n_ref; ++r)
                {
                  const QuadPoint q = centre ? quad_point(v, 0.0, 0.0) : quad_point(v, ref[r][0], ref[r][1]);
                  s.x.push_back(q.x);
                  s.weight.push_back(q.det_j * (centre ? 4.0 : 1.0));
                  for (unsigned j = 0; j < nc; ++j)
                    {
                      double gx = 0, gy = 0;
                      for (unsigned k = 0; k < 4; ++k)
                        {
                          gx += q.dx[k] * u[nc * id[k] + j];
                          gy += q.dy[k] * u[nc * id[k] + j];
                        }
                      s.grad.push_back(gx);
                      s.grad.push_back(gy);
                    }
                }
            }
          s.offsets.push_back(static_cast<Index>(s.x.size()));
        }
      AFD_ASSERT(s.grad.size() == stride * s.x.size());
      (void)stride;
      return s;
    }

    /// Vertices on the boundary of the meshed region: those of edges used by one cell.
    std::vector<std::uint8_t> boundary_vertices(const CellMesh &mesh)
    {
      std::vector<std::uint64_t> edges;
      edges.reserve(mesh.cell_vertices.size());
      for (std::size_t c = 0; c < mesh.n_cells(); ++c)
        {
          const unsigned n = mesh.n_cell_vertices(c);
          for (unsigned k = 0; k < n; ++k)
            edges.push_back(edge_key(mesh.cell_vertex(c, k), mesh.cell_vertex(c, (k + 1) % n)));
        }
      // Sorting brings the two copies of an interior edge together.
      std::sort(edges.begin(), edges.end());
      std::vector<std::uint8_t> boundary(mesh.n_points(), 0);
      for (std::size_t i = 0; i < edges.size();)
        {
          std::size_t j = i + 1;
          while (j < edges.size() && edges[j] == edges[i])
            ++j;
          if (j - i == 1)
            {
              boundary[edge_key_first(edges[i])]  = 1;
              boundary[edge_key_second(edges[i])] = 1;
            }
          i = j;
        }
      return boundary;
    }

    /// Linear polynomials fitted over one vertex patch, one per gradient component:
    /// value(x) = coef.row(0) + coef.row(1) (x − centre.x)/scale + coef.row(2) (y − centre.y)/scale.
    struct PatchFit
    {
      bool            ok = false;
      Point           centre;
      double          scale = 1.0;
      Eigen::MatrixXd coef; // 3 × 2n_c
    };
  } // namespace

  namespace
  {
    /// Refuses a field that is not n_c finite values per point.
    void check_field(const CellMesh &mesh, const std::vector<double> &u, unsigned nc)
    {
      const std::size_t n_pts = mesh.n_points();
      if (u.size() != nc * n_pts)
        throw InputError("zienkiewicz_zhu_estimate: the field has " + std::to_string(u.size()) +
                         " values; expected " + std::to_string(nc) + " per point × " + std::to_string(n_pts) +
                         " points");
      for (std::size_t i = 0; i < u.size(); ++i)
        if (!std::isfinite(u[i]))
          {
            Location where;
            where.vertex = static_cast<int>(i / nc);
            where.where  = mesh.points[i / nc];
            throw NonFiniteError(
                "zienkiewicz_zhu_estimate: non-finite field value at point " + std::to_string(i / nc), where);
          }
    }

    /// Vertex → cells, compressed rows: the cells of vertex v are cells[offsets[v] .. offsets[v+1]).
    struct VertexCells
    {
      std::vector<Index> offsets, cells;

      explicit VertexCells(const CellMesh &mesh)
          : offsets(mesh.n_points() + 1, 0)
          , cells(mesh.cell_vertices.size())
      {
        for (VertexId v : mesh.cell_vertices)
          ++offsets[v + 1];
        for (std::size_t i = 0; i < mesh.n_points(); ++i)
          offsets[i + 1] += offsets[i];
        std::vector<Index> fill(offsets.begin(), offsets.end() - 1);
        for (std::size_t c = 0; c < mesh.n_cells(); ++c)
          for (unsigned k = 0; k < mesh.n_cell_vertices(c); ++k)
            cells[fill[mesh.cell_vertex(c, k)]++] = static_cast<Index>(c);
      }
    };

    /// Least-squares fit over the patch of every vertex (Zienkiewicz & Zhu 1992, Part 1);
    /// a patch of fewer than three samples, or of (nearly) collinear ones, is not fitted.
    std::vector<PatchFit> fit_patches(const CellMesh &mesh, const Samples &samples, const VertexCells &vc,
                                      std::size_t stride)
    {
      const std::size_t     n_pts = mesh.n_points();
      std::vector<PatchFit> fits(n_pts);
      Eigen::MatrixXd       a, b; // reused scratch: samples × 3, samples × 2n_c
      for (std::size_t v = 0; v < n_pts; ++v)
        {
          Index n_samples = 0;
          for (Index i = vc.offsets[v]; i < vc.offsets[v + 1]; ++i)
            n_samples += samples.offsets[vc.cells[i] + 1] - samples.offsets[vc.cells[i]];
          if (n_samples < 3)
            continue;
          PatchFit &fit = fits[v];
          fit.centre    = mesh.points[v];
          double r2     = 0.0;
          for (Index i = vc.offsets[v]; i < vc.offsets[v + 1]; ++i)
            for (Index s = samples.offsets[vc.cells[i]]; s < samples.offsets[vc.cells[i] + 1]; ++s)
              r2 = std::max(r2, squared_distance(samples.x[s], fit.centre));
          fit.scale = std::sqrt(r2);
          a.resize(n_samples, 3);
          b.resize(n_samples, stride);
          Index row = 0;
          for (Index i = vc.offsets[v]; i < vc.offsets[v + 1]; ++i)
            for (Index s = samples.offsets[vc.cells[i]]; s < samples.offsets[vc.cells[i] + 1]; ++s, ++row)
              {
                a(row, 0) = 1.0;
                a(row, 1) = (samples.x[s].x - fit.centre.x) / fit.scale;
                a(row, 2) = (samples.x[s].y - fit.centre.y) / fit.scale;
                for (std::size_t k = 0; k < stride; ++k)
                  b(row, k) = samples.grad[stride * s + k];
              }
          Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
          // Scaled coordinates are O(1), so a pivot below 1e-8 of the largest one tells
          // a patch whose samples are (nearly) collinear.
          qr.setThreshold(1e-8);
          if (qr.rank() < 3)
            continue;
          fit.coef = qr.solve(b);
          fit.ok   = true;
        }
      return fits;
    }

    /// The recovered gradient G* at every vertex: its own patch's fit (interior
    /// vertices, or every vertex with BoundaryRecovery::own_patch), else the mean of
    /// the fits of the interior patches around it, else its own fit, else the
    /// weighted mean of the samples around it.
    void recover_gradients(const CellMesh &mesh, const Samples &samples, const VertexCells &vc,
                           const std::vector<PatchFit> &fits, const RecoveryOptions &options,
                           ErrorEstimate &result)
    {
      const std::size_t               n_pts    = mesh.n_points();
      const std::size_t               stride   = 2 * result.n_components;
      const std::vector<std::uint8_t> boundary = boundary_vertices(mesh);
      result.recovered_gradient.assign(stride * n_pts, 0.0);
      result.vertex_recovery.assign(n_pts, VertexRecovery::area_average);
      std::vector<std::size_t> stamp(n_pts, static_cast<std::size_t>(-1));
      for (std::size_t v = 0; v < n_pts; ++v)
        {
          double *g = &result.recovered_gradient[stride * v];
          if (vc.offsets[v] == vc.offsets[v + 1])
            continue; // a point of no cell: nothing to recover, leave 0
          const bool use_own =
              fits[v].ok && (!boundary[v] || options.boundary == BoundaryRecovery::own_patch);
          if (use_own)
            {
              for (std::size_t k = 0; k < stride; ++k)
                g[k] = fits[v].coef(0, k); // p(x_v): the constant term in centred coordinates
              result.vertex_recovery[v] = VertexRecovery::own_patch;
              continue;
            }
          // Average the polynomials of the interior patches that contain v.
          unsigned n_used = 0;
          for (Index i = vc.offsets[v]; i < vc.offsets[v + 1]; ++i)
            {
              const Index c = vc.cells[i];
              for (unsigned k = 0; k < mesh.n_cell_vertices(c); ++k)
                {
                  const VertexId w = mesh.cell_vertex(c, k);
                  if (w == v || boundary[w] || !fits[w].ok || stamp[w] == v)
                    continue;
                  stamp[w]           = v;
                  const PatchFit &f  = fits[w];
                  const double    px = (mesh.points[v].x - f.centre.x) / f.scale;
                  const double    py = (mesh.points[v].y - f.centre.y) / f.scale;
                  for (std::size_t m = 0; m < stride; ++m)
                    g[m] += f.coef(0, m) + f.coef(1, m) * px + f.coef(2, m) * py;
                  ++n_used;
                }
            }
          if (n_used > 0)
            {
              for (std::size_t m = 0; m < stride; ++m)
                g[m] /= n_used;
              result.vertex_recovery[v] = VertexRecovery::interior_neighbors;
              continue;
            }
          if (fits[v].ok)
            {
              for (std::size_t m = 0; m < stride; ++m)
                g[m] = fits[v].coef(0, m);
              result.vertex_recovery[v] = VertexRecovery::own_patch;
              continue;
            }
          double total = 0.0;
          for (Index i = vc.offsets[v]; i < vc.offsets[v + 1]; ++i)
            for (Index s = samples.offsets[vc.cells[i]]; s < samples.offsets[vc.cells[i] + 1]; ++s)
              {
                total += samples.weight[s];
                for (std::size_t m = 0; m < stride; ++m)
                  g[m] += samples.weight[s] * samples.grad[stride * s + m];
              }
          for (std::size_t m = 0; m < stride; ++m)
            g[m] /= total;
        }
    }

    /// η_K² of triangle c: G* linear between the vertex values against the constant
    /// ∇u_h, by the edge-midpoint rule.
    double triangle_error2(const CellMesh &mesh, const Samples &samples, const std::vector<double> &gs,
                           std::size_t stride, std::size_t c)
    {
      double                  e2 = 0.0;
      std::array<Point, 3>    v;
      std::array<VertexId, 3> id;
      for (unsigned k = 0; k < 3; ++k)
        v[k] = mesh.points[id[k] = mesh.cell_vertex(c, k)];
      const double         *gh = &samples.grad[stride * samples.offsets[c]];
      double                area;
      std::array<double, 3> dx, dy;
      triangle_gradients(v, dx, dy, area);
      // Edge midpoints: G* there is the mean of the two end values.
      for (unsigned k = 0; k < 3; ++k)
        for (std::size_t m = 0; m < stride; ++m)
          {
            const double d = 0.5 * (gs[stride * id[k] + m] + gs[stride * id[(k + 1) % 3] + m]) - gh[m];
            e2 += d * d;
          }
      e2 *= area / 3.0;
      return e2;
    }

    /// η_K² of quadrilateral c: bilinear G* against the bilinear ∇u_h, by 3 × 3 Gauss points.
    double quad_error2(const CellMesh &mesh, const std::vector<double> &u, unsigned nc,
                       const std::vector<double> &gs, std::size_t stride, std::size_t c)
    {
      double                  e2 = 0.0;
      std::array<Point, 4>    v;
      std::array<VertexId, 4> id;
      for (unsigned k = 0; k < 4; ++k)
        v[k] = mesh.points[id[k] = mesh.cell_vertex(c, k)];
      static constexpr double g3[3] = {-0.77459666924148338, 0.0, 0.77459666924148338};
      static constexpr double w3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
      for (int qi = 0; qi < 3; ++qi)
        for (int qj = 0; qj < 3; ++qj)
          {
            const QuadPoint q     = quad_point(v, g3[qi], g3[qj]);
            double          local = 0.0;
            for (unsigned j = 0; j < nc; ++j)
              {
                double gx = 0, gy = 0, rx = 0, ry = 0;
                for (unsigned k = 0; k < 4; ++k)
                  {
                    const double uk = u[nc * id[k] + j];
                    gx += q.dx[k] * uk;
                    gy += q.dy[k] * uk;
                    rx += q.n[k] * gs[stride * id[k] + 2 * j];
                    ry += q.n[k] * gs[stride * id[k] + 2 * j + 1];
                  }
                local += (rx - gx) * (rx - gx) + (ry - gy) * (ry - gy);
              }
            e2 += w3[qi] * w3[qj] * q.det_j * local;
          }
      return e2;
    }
  } // namespace

  ErrorEstimate zienkiewicz_zhu_estimate(const CellMesh &mesh, const std::vector<double> &u,
                                         unsigned n_components, const RecoveryOptions &options)
  {
    if (n_components == 0)
      throw InputError("zienkiewicz_zhu_estimate: n_components must be at least 1");
    validate_cell_mesh(mesh);
    const unsigned    nc     = n_components;
    const std::size_t stride = 2 * nc;
    check_field(mesh, u, nc);

    const Samples               samples = sample_gradients(mesh, u, nc, options.quad_sampling);
    const VertexCells           vc(mesh);
    const std::vector<PatchFit> fits = fit_patches(mesh, samples, vc, stride);
    ErrorEstimate               result;
    result.n_components = nc;
    recover_gradients(mesh, samples, vc, fits, options, result);

    // η_K² = ∫_K |G* − ∇u_h|² dx (Zienkiewicz & Zhu 1992, Part 2).
    result.cell_error.resize(mesh.n_cells());
    const std::vector<double> &gs  = result.recovered_gradient;
    double                     sum = 0.0;
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      {
        const double e2      = mesh.n_cell_vertices(c) == 3 ? triangle_error2(mesh, samples, gs, stride, c)
                                                            : quad_error2(mesh, u, nc, gs, stride, c);
        result.cell_error[c] = std::sqrt(e2);
        sum += e2;
      }
    result.global_error = std::sqrt(sum);
    return result;
  }

  ErrorEstimate zienkiewicz_zhu_estimate(const CellMesh &mesh, const std::vector<double> &u,
                                         const RecoveryOptions &options)
  {
    return zienkiewicz_zhu_estimate(mesh, u, 1, options);
  }
} // namespace afd
