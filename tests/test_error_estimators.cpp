// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of error_estimators/: the plain-array mesh, the Zienkiewicz–Zhu recovery
// estimator (exactness on linear fields, effectivity against known solutions on
// structured, perturbed, quadrilateral and mixed meshes) and the error → size rule.
#include <afd/error_estimators/cell_mesh.h>
#include <afd/error_estimators/recovery_estimator.h>
#include <afd/error_estimators/size_from_error.h>

#include <afd/core/errors.h>
#include <afd/sizing/size_field.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>

namespace
{
  using namespace afd;
  constexpr double pi = 3.14159265358979323846;

  // ---- meshes of the unit square ------------------------------------------------

  /// Deterministic pseudo-random numbers in [−1, 1] (a small LCG, so the perturbed
  /// meshes are the same on every platform).
  struct Lcg
  {
    std::uint64_t state;
    double        next()
    {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(state >> 11) / static_cast<double>(1ull << 53) * 2.0 - 1.0;
    }
  };

  enum class CellKind
  {
    triangles, ///< every square cut along the same diagonal
    crossed,   ///< diagonals alternating (a "union jack"-like pattern)
    quads,
    mixed ///< quads in the left half, triangles in the right half
  };

  /// n × n squares of the unit square; interior points moved by up to
  /// `perturbation` × h in each direction.
  CellMesh square_mesh(int n, CellKind kind, double perturbation = 0.0)
  {
    CellMesh     mesh;
    const double h = 1.0 / n;
    Lcg          rng{12345};
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        {
          Point p{i * h, j * h};
          if (i > 0 && i < n && j > 0 && j < n)
            {
              p.x += perturbation * h * rng.next();
              p.y += perturbation * h * rng.next();
            }
          mesh.points.push_back(p);
        }
    auto id = [n](int i, int j) { return static_cast<VertexId>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        {
          const VertexId a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
          const bool     quad = kind == CellKind::quads || (kind == CellKind::mixed && 2 * i < n);
          if (quad)
            mesh.add_cell({a, b, c, d});
          else if (kind == CellKind::crossed && (i + j) % 2 == 1)
            {
              mesh.add_cell({a, b, d});
              mesh.add_cell({b, c, d});
            }
          else
            {
              mesh.add_cell({a, b, c});
              mesh.add_cell({a, c, d});
            }
        }
    return mesh;
  }

  // ---- an independent exact-error computation -----------------------------------

  /// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n).
  void gauss_legendre(int n, std::vector<double> &x, std::vector<double> &w)
  {
    x.assign(n, 0.0);
    w.assign(n, 0.0);
    for (int i = 0; i < n; ++i)
      {
        double z = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
        for (int it = 0; it < 100; ++it)
          {
            double p0 = 1.0, p1 = z;
            for (int k = 2; k <= n; ++k)
              {
                const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                p0              = p1;
                p1              = p2;
              }
            dp              = n * (z * p1 - p0) / (z * z - 1.0);
            const double dz = p1 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-15)
              break;
          }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
      }
  }

  struct Field
  {
    std::function<double(Point)> u;
    std::function<Point(Point)>  grad;
  };

  Field sine_field()
  {
    return {[](Point p) { return std::sin(pi * p.x) * std::sin(pi * p.y); },
            [](Point p) {
              return Point{pi * std::cos(pi * p.x) * std::sin(pi * p.y),
                           pi * std::sin(pi * p.x) * std::cos(pi * p.y)};
            }};
  }

  Field polynomial_field()
  {
    return {[](Point p) { return p.x * p.x + p.y * p.y * p.y; },
            [](Point p) {
              return Point{2.0 * p.x, 3.0 * p.y * p.y};
            }};
  }

  std::vector<double> interpolate(const CellMesh &mesh, const Field &f)
  {
    std::vector<double> u;
    for (Point p : mesh.points)
      u.push_back(f.u(p));
    return u;
  }

  /// ‖∇u − ∇u_h‖_{L²} with an n_q-point Gauss rule per direction (on triangles through
  /// the collapsed square), the FE gradient written here independently of the library.
  double exact_error(const CellMesh &mesh, const std::vector<double> &u, const Field &f, int n_q = 8)
  {
    std::vector<double> gx, gw;
    gauss_legendre(n_q, gx, gw);
    double sum = 0.0;
    for (std::size_t c = 0; c < mesh.n_cells(); ++c)
      {
        if (mesh.n_cell_vertices(c) == 3)
          {
            const Point p0 = mesh.points[mesh.cell_vertex(c, 0)], p1 = mesh.points[mesh.cell_vertex(c, 1)],
                        p2  = mesh.points[mesh.cell_vertex(c, 2)];
            const double u0 = u[mesh.cell_vertex(c, 0)], u1 = u[mesh.cell_vertex(c, 1)],
                         u2 = u[mesh.cell_vertex(c, 2)];
            // Solve [e1; e2] g = [u1 − u0; u2 − u0].
            const Point  e1 = p1 - p0, e2 = p2 - p0;
            const double det = e1.x * e2.y - e1.y * e2.x;
            const Point  gh{((u1 - u0) * e2.y - (u2 - u0) * e1.y) / det,
                           (e1.x * (u2 - u0) - e2.x * (u1 - u0)) / det};
            for (int i = 0; i < n_q; ++i)
              for (int j = 0; j < n_q; ++j)
                {
                  // Duffy: (s, t) ∈ [0,1]², ξ = s, η = t (1 − s), Jacobian (1 − s).
                  const double s = 0.5 * (gx[i] + 1), t = 0.5 * (gx[j] + 1);
                  const Point  x = p0 + s * e1 + (t * (1 - s)) * e2;
                  const Point  d = f.grad(x) - gh;
                  sum += 0.25 * gw[i] * gw[j] * (1 - s) * det * dot(d, d);
                }
          }
        else
          {
            Point  p[4];
            double uv[4];
            for (unsigned k = 0; k < 4; ++k)
              {
                p[k]  = mesh.points[mesh.cell_vertex(c, k)];
                uv[k] = u[mesh.cell_vertex(c, k)];
              }
            for (int i = 0; i < n_q; ++i)
              for (int j = 0; j < n_q; ++j)
                {
                  const double xi = gx[i], et = gx[j];
                  // x = ¼[(1−ξ)(1−η)p0 + (1+ξ)(1−η)p1 + (1+ξ)(1+η)p2 + (1−ξ)(1+η)p3]
                  const double dn_dxi[4]  = {-(1 - et) / 4, (1 - et) / 4, (1 + et) / 4, -(1 + et) / 4};
                  const double dn_deta[4] = {-(1 - xi) / 4, -(1 + xi) / 4, (1 + xi) / 4, (1 - xi) / 4};
                  const double nn[4]      = {(1 - xi) * (1 - et) / 4, (1 + xi) * (1 - et) / 4,
                                             (1 + xi) * (1 + et) / 4, (1 - xi) * (1 + et) / 4};
                  Point        x{0, 0}, xxi{0, 0}, xet{0, 0};
                  double       uxi = 0, uet = 0;
                  for (int k = 0; k < 4; ++k)
                    {
                      x   = x + nn[k] * p[k];
                      xxi = xxi + dn_dxi[k] * p[k];
                      xet = xet + dn_deta[k] * p[k];
                      uxi += dn_dxi[k] * uv[k];
                      uet += dn_deta[k] * uv[k];
                    }
                  const double det = xxi.x * xet.y - xet.x * xxi.y;
                  // [xxi xet]^T ∇u = (u_ξ, u_η)
                  const Point gh{(xet.y * uxi - xxi.y * uet) / det, (-xet.x * uxi + xxi.x * uet) / det};
                  const Point d = f.grad(x) - gh;
                  sum += gw[i] * gw[j] * det * dot(d, d);
                }
          }
      }
    return std::sqrt(sum);
  }

  double effectivity(const CellMesh &mesh, const Field &f, const RecoveryOptions &options = {})
  {
    const std::vector<double> u = interpolate(mesh, f);
    return zienkiewicz_zhu_estimate(mesh, u, options).global_error / exact_error(mesh, u, f);
  }
} // namespace

// ---- CellMesh --------------------------------------------------------------------

TEST(CellMesh, FromMesherMeshKeepsTrianglesAndMeasures)
{
  Mesh mesh;
  mesh.points          = {{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  mesh.triangles       = {0, 1, 2, 0, 2, 3};
  const CellMesh cells = make_cell_mesh(mesh);
  ASSERT_EQ(cells.n_cells(), 2u);
  EXPECT_EQ(cells.n_cell_vertices(1), 3u);
  EXPECT_EQ(cells.cell_vertex(1, 2), 3u);
  EXPECT_NO_THROW(validate_cell_mesh(cells));
  const auto areas = cell_areas(cells);
  EXPECT_DOUBLE_EQ(areas[0], 1.0);
  EXPECT_DOUBLE_EQ(areas[1], 1.0);
  const auto sizes = cell_sizes(cells);
  EXPECT_DOUBLE_EQ(sizes[0], (2.0 + 1.0 + std::sqrt(5.0)) / 3.0);
  const auto centres = cell_centroids(cells);
  EXPECT_DOUBLE_EQ(centres[0].x, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(centres[0].y, 1.0 / 3.0);
}

TEST(CellMesh, QuadCentroidIsCentreOfArea)
{
  CellMesh mesh;
  mesh.points = {{0, 0}, {4, 0}, {1, 1}, {0, 1}}; // a trapezoid, not a parallelogram
  mesh.add_cell({0, 1, 2, 3});
  EXPECT_NO_THROW(validate_cell_mesh(mesh));
  EXPECT_DOUBLE_EQ(cell_areas(mesh)[0], 2.5);
  // Rectangle [0,1]² (area 1, centre (.5,.5)) plus triangle (1,0),(4,0),(1,1)
  // (area 1.5, centre (2, 1/3)).
  const Point g = cell_centroids(mesh)[0];
  EXPECT_NEAR(g.x, (0.5 + 1.5 * 2.0) / 2.5, 1e-14);
  EXPECT_NEAR(g.y, (0.5 + 1.5 / 3.0) / 2.5, 1e-14);
}

TEST(CellMesh, RejectsBadCells)
{
  CellMesh clockwise;
  clockwise.points = {{0, 0}, {0, 1}, {1, 0}};
  clockwise.add_cell({0, 1, 2});
  EXPECT_THROW(validate_cell_mesh(clockwise), InputError);

  CellMesh non_convex;
  non_convex.points = {{0, 0}, {2, 0}, {0.5, 0.5}, {0, 2}};
  non_convex.add_cell({0, 1, 2, 3});
  EXPECT_THROW(validate_cell_mesh(non_convex), InputError);

  CellMesh pentagon;
  pentagon.points = {{0, 0}, {1, 0}, {1.5, 1}, {0.5, 1.5}, {-0.5, 1}};
  pentagon.add_cell({0, 1, 2, 3, 4});
  try
    {
      validate_cell_mesh(pentagon);
      ADD_FAILURE() << "a pentagon was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("cell 0"), std::string::npos) << e.what();
    }

  CellMesh out_of_range;
  out_of_range.points = {{0, 0}, {1, 0}, {0, 1}};
  out_of_range.add_cell({0, 1, 7});
  EXPECT_THROW(validate_cell_mesh(out_of_range), InputError);
}

// ---- Zienkiewicz–Zhu estimator -------------------------------------------------

TEST(ZienkiewiczZhu, LinearFieldIsRecoveredExactly)
{
  const Field linear{[](Point p) { return 1.0 + 2.0 * p.x - 3.0 * p.y; },
                     [](Point) {
                       return Point{2.0, -3.0};
                     }};
  for (CellKind kind : {CellKind::triangles, CellKind::crossed, CellKind::quads, CellKind::mixed})
    for (double perturbation : {0.0, 0.3})
      for (QuadSampling sampling : {QuadSampling::centroid, QuadSampling::gauss_2x2})
        {
          const CellMesh  mesh = square_mesh(6, kind, perturbation);
          RecoveryOptions options;
          options.quad_sampling = sampling;
          const ErrorEstimate e = zienkiewicz_zhu_estimate(mesh, interpolate(mesh, linear), options);
          EXPECT_LT(e.global_error, 1e-12) << "kind " << static_cast<int>(kind);
          ASSERT_EQ(e.recovered_gradient.size(), 2 * mesh.n_points());
          for (std::size_t i = 0; i < mesh.n_points(); ++i)
            {
              EXPECT_NEAR(e.recovered_gradient[2 * i], 2.0, 1e-12);
              EXPECT_NEAR(e.recovered_gradient[2 * i + 1], -3.0, 1e-12);
            }
        }
}

TEST(ZienkiewiczZhu, CellErrorsSumToGlobalAndAreLocal)
{
  // A field with a kink along x = 0.5 (|x − 0.5|): the error sits next to the kink.
  const CellMesh      mesh = square_mesh(8, CellKind::mixed);
  std::vector<double> u;
  for (Point p : mesh.points)
    u.push_back(std::abs(p.x - 0.5));
  const ErrorEstimate e      = zienkiewicz_zhu_estimate(mesh, u);
  const auto          centre = cell_centroids(mesh);
  double              sum2 = 0.0, far = 0.0, near = 0.0;
  for (std::size_t c = 0; c < mesh.n_cells(); ++c)
    {
      sum2 += e.cell_error[c] * e.cell_error[c];
      (std::abs(centre[c].x - 0.5) < 0.25 ? near : far) += e.cell_error[c];
    }
  EXPECT_NEAR(std::sqrt(sum2), e.global_error, 1e-14);
  EXPECT_GT(e.global_error, 0.1);
  EXPECT_LT(far, 1e-12); // u is linear away from the kink, and so is the recovery
  EXPECT_GT(near, 0.1);
}

TEST(ZienkiewiczZhu, BoundaryVerticesUseInteriorPatches)
{
  const CellMesh      mesh = square_mesh(4, CellKind::quads);
  const ErrorEstimate e    = zienkiewicz_zhu_estimate(mesh, interpolate(mesh, sine_field()));
  for (std::size_t i = 0; i < mesh.n_points(); ++i)
    {
      const Point p        = mesh.points[i];
      const bool  boundary = p.x == 0 || p.x == 1 || p.y == 0 || p.y == 1;
      EXPECT_EQ(e.vertex_recovery[i],
                boundary ? VertexRecovery::interior_neighbors : VertexRecovery::own_patch)
          << "point " << i;
    }
  // With own_patch, a boundary edge vertex of a quad mesh has two centroid samples
  // (collinear), too few for a fit: it falls back to the interior patches too.
  RecoveryOptions own;
  own.boundary           = BoundaryRecovery::own_patch;
  const ErrorEstimate e2 = zienkiewicz_zhu_estimate(mesh, interpolate(mesh, sine_field()), own);
  EXPECT_EQ(e2.vertex_recovery[1], VertexRecovery::interior_neighbors);
}

TEST(ZienkiewiczZhu, SingleCellFallsBackToAverage)
{
  CellMesh mesh;
  mesh.points = {{0, 0}, {1, 0}, {0, 1}};
  mesh.add_cell({0, 1, 2});
  const ErrorEstimate e = zienkiewicz_zhu_estimate(mesh, {0.0, 1.0, 5.0});
  for (VertexRecovery r : e.vertex_recovery)
    EXPECT_EQ(r, VertexRecovery::area_average);
  EXPECT_DOUBLE_EQ(e.recovered_gradient[0], 1.0);
  EXPECT_DOUBLE_EQ(e.recovered_gradient[1], 5.0);
  EXPECT_EQ(e.global_error, 0.0); // G* = ∇u_h on the one cell
}

TEST(ZienkiewiczZhu, RejectsBadFields)
{
  const CellMesh mesh = square_mesh(2, CellKind::triangles);
  EXPECT_THROW(zienkiewicz_zhu_estimate(mesh, std::vector<double>(3, 0.0)), InputError);
  std::vector<double> u(mesh.n_points(), 0.0);
  u[4] = std::nan("");
  EXPECT_THROW(zienkiewicz_zhu_estimate(mesh, u), NonFiniteError);
  EXPECT_THROW(zienkiewicz_zhu_estimate(mesh, std::vector<double>(mesh.n_points(), 0.0), 0u), InputError);
}

TEST(ZienkiewiczZhu, VectorFieldSumsComponents)
{
  const CellMesh            mesh = square_mesh(8, CellKind::mixed, 0.2);
  const std::vector<double> a    = interpolate(mesh, sine_field());
  const std::vector<double> b    = interpolate(mesh, polynomial_field());
  std::vector<double>       ab;
  for (std::size_t i = 0; i < mesh.n_points(); ++i)
    {
      ab.push_back(a[i]);
      ab.push_back(b[i]);
    }
  const ErrorEstimate ea = zienkiewicz_zhu_estimate(mesh, a), eb = zienkiewicz_zhu_estimate(mesh, b);
  const ErrorEstimate e = zienkiewicz_zhu_estimate(mesh, ab, 2);
  ASSERT_EQ(e.recovered_gradient.size(), 4 * mesh.n_points());
  for (std::size_t c = 0; c < mesh.n_cells(); ++c)
    EXPECT_NEAR(e.cell_error[c], std::hypot(ea.cell_error[c], eb.cell_error[c]), 1e-12);
  for (std::size_t i = 0; i < mesh.n_points(); ++i)
    {
      EXPECT_DOUBLE_EQ(e.recovered_gradient[4 * i + 1], ea.recovered_gradient[2 * i + 1]);
      EXPECT_DOUBLE_EQ(e.recovered_gradient[4 * i + 2], eb.recovered_gradient[2 * i]);
    }
}

TEST(ZienkiewiczZhu, InteriorPatchesBeatOwnPatchAtTheBoundary)
{
  // The one-sided fit on a boundary patch overestimates the error there (measured
  // θ ≈ 1.21 against 1.008 on the 16 × 16 triangle mesh): the default must do better.
  RecoveryOptions own;
  own.boundary = BoundaryRecovery::own_patch;
  for (double perturbation : {0.0, 0.25})
    {
      const CellMesh mesh      = square_mesh(16, CellKind::triangles, perturbation);
      const double   theta     = effectivity(mesh, sine_field());
      const double   theta_own = effectivity(mesh, sine_field(), own);
      EXPECT_LT(std::abs(theta - 1.0), 0.5 * std::abs(theta_own - 1.0));
    }
}

/// Effectivity θ = η / ‖∇u − ∇u_h‖ over a refinement sequence, per mesh family.
struct EffectivityCase
{
  const char  *name;
  CellKind     kind;
  double       perturbation;
  bool         polynomial;
  double       tolerance_finest; ///< |θ − 1| allowed on the finest mesh
  bool         monotone;         ///< |θ − 1| must shrink with refinement
  QuadSampling sampling = QuadSampling::centroid;
};

class ZienkiewiczZhuEffectivity : public ::testing::TestWithParam<EffectivityCase>
{
};

TEST_P(ZienkiewiczZhuEffectivity, ApproachesOne)
{
  const EffectivityCase &c = GetParam();
  const Field            f = c.polynomial ? polynomial_field() : sine_field();
  std::vector<double>    theta;
  for (int n : {8, 16, 32, 64})
    {
      RecoveryOptions options;
      options.quad_sampling = c.sampling;
      theta.push_back(effectivity(square_mesh(n, c.kind, c.perturbation), f, options));
      std::printf("[ effectivity ] %-26s n = %2d  theta = %.4f\n", c.name, n, theta.back());
    }
  for (std::size_t i = 1; i < theta.size(); ++i)
    {
      EXPECT_GT(theta[i], 0.9) << c.name;
      EXPECT_LT(theta[i], 1.1) << c.name;
      if (c.monotone) // asymptotic exactness: superconvergent samples on uniform meshes
        {
          EXPECT_LT(std::abs(theta[i] - 1.0), std::abs(theta[i - 1] - 1.0) + 1e-4) << c.name;
        }
    }
  EXPECT_LT(std::abs(theta.back() - 1.0), c.tolerance_finest) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, ZienkiewiczZhuEffectivity,
    // Uniform meshes (every square cut the same way, or quads) are asymptotically exact;
    // alternating diagonals and perturbed points break the symmetry of the patches,
    // so there θ only has to stay close to 1.
    ::testing::Values(EffectivityCase{"triangles_sine", CellKind::triangles, 0.0, false, 0.01, true},
                      EffectivityCase{"triangles_poly", CellKind::triangles, 0.0, true, 0.01, true},
                      EffectivityCase{"crossed_sine", CellKind::crossed, 0.0, false, 0.01, false},
                      EffectivityCase{"quads_sine", CellKind::quads, 0.0, false, 0.01, true},
                      EffectivityCase{"quads_poly", CellKind::quads, 0.0, true, 0.01, true},
                      EffectivityCase{"quads_gauss_sine", CellKind::quads, 0.0, false, 0.02, false,
                                      QuadSampling::gauss_2x2},
                      EffectivityCase{"mixed_sine", CellKind::mixed, 0.0, false, 0.01, true},
                      EffectivityCase{"perturbed_triangles_sine", CellKind::triangles, 0.25, false, 0.02,
                                      false},
                      EffectivityCase{"perturbed_quads_sine", CellKind::quads, 0.25, false, 0.02, false},
                      EffectivityCase{"perturbed_quads_gauss_sine", CellKind::quads, 0.25, false, 0.05, false,
                                      QuadSampling::gauss_2x2},
                      EffectivityCase{"perturbed_mixed_poly", CellKind::mixed, 0.25, true, 0.02, false}),
    [](const ::testing::TestParamInfo<EffectivityCase> &param) { return std::string(param.param.name); });

// ---- error → size ------------------------------------------------------------------

namespace
{
  /// The model of size_from_error.h, evaluated here from the returned sizes.
  double model_error(const std::vector<double> &eta, const std::vector<double> &h,
                     const std::vector<double> &h_new, unsigned p)
  {
    double sum = 0.0;
    for (std::size_t k = 0; k < eta.size(); ++k)
      sum += eta[k] * eta[k] * std::pow(h_new[k] / h[k], 2.0 * p);
    return std::sqrt(sum);
  }

  double model_n_cells(const std::vector<double> &area, const std::vector<double> &h_new)
  {
    double n = 0.0;
    for (std::size_t k = 0; k < area.size(); ++k)
      n += area[k] / (std::sqrt(3.0) / 4.0 * h_new[k] * h_new[k]);
    return n;
  }
} // namespace

TEST(SizeFromError, UniformErrorScalesUniformly)
{
  const std::size_t   n = 50;
  std::vector<double> eta(n, 0.02), h(n, 0.1), area(n, 0.005);
  std::vector<Point>  centre(n);
  const double        eta_total = 0.02 * std::sqrt(static_cast<double>(n));
  for (unsigned p : {1u, 2u})
    for (double factor : {0.5, 1.5}) // ask for half / 1.5 × the current error
      {
        SizeFromErrorOptions options;
        options.order               = p;
        options.tolerance           = factor * eta_total;
        const SizeFromErrorResult r = size_from_error(eta, h, area, centre, options);
        // E = Σ η_K² r^{2p} = η_tol² with one ratio r for all: r = (η_tol / η)^{1/p}.
        const double expected = 0.1 * std::pow(factor, 1.0 / p);
        for (double hk : r.h)
          EXPECT_NEAR(hk, expected, 1e-9 * expected);
        EXPECT_NEAR(r.predicted_error, options.tolerance, 1e-9 * options.tolerance);
        EXPECT_TRUE(r.target_met);
        EXPECT_EQ(r.n_limited, 0u);
      }
}

TEST(SizeFromError, EquidistributesAndMeetsToleranceOnEstimatedErrors)
{
  // Errors from the estimator on a graded problem, so they vary over the mesh.
  const CellMesh      mesh = square_mesh(16, CellKind::mixed, 0.2);
  std::vector<double> u;
  for (Point p : mesh.points)
    u.push_back(std::exp(-20.0 * squared_distance(p, {0.3, 0.4})));
  const ErrorEstimate e    = zienkiewicz_zhu_estimate(mesh, u);
  const auto          h    = cell_sizes(mesh);
  const auto          area = cell_areas(mesh);

  SizeFromErrorOptions options;
  options.tolerance           = 0.5 * e.global_error;
  options.max_refine          = 1e6; // no step bound: the pure equidistribution rule
  options.max_coarsen         = 1e6;
  const SizeFromErrorResult r = size_from_error(mesh, e.cell_error, options);
  ASSERT_EQ(r.h.size(), mesh.n_cells());
  ASSERT_EQ(r.density_points.size(), mesh.n_cells());
  EXPECT_TRUE(r.target_met);
  // The tolerance is met by the model, computed here independently.
  EXPECT_NEAR(model_error(e.cell_error, h, r.h, 1), options.tolerance, 1e-8 * options.tolerance);
  EXPECT_NEAR(r.predicted_error, options.tolerance, 1e-8 * options.tolerance);
  const double n_new = model_n_cells(area, r.h);
  EXPECT_NEAR(r.predicted_n_cells, n_new, 1e-8 * n_new);
  // Every new cell carries λ = η_tol² / N_new (Li & Bettess).
  const double lambda = options.tolerance * options.tolerance / n_new;
  EXPECT_NEAR(r.cell_target * r.cell_target, lambda, 1e-7 * lambda);
  bool varied = false;
  for (std::size_t k = 0; k < mesh.n_cells(); ++k)
    {
      if (e.cell_error[k] == 0.0)
        continue;
      const double per_new_cell = e.cell_error[k] * e.cell_error[k] * std::pow(r.h[k] / h[k], 2.0) *
                                  (std::sqrt(3.0) / 4.0 * r.h[k] * r.h[k]) / area[k];
      EXPECT_NEAR(per_new_cell, lambda, 1e-7 * lambda) << "cell " << k;
      varied = varied || std::abs(r.h[k] - r.h[0]) > 0.1 * r.h[0];
      EXPECT_EQ(r.density_points[k].h, r.h[k]);
    }
  EXPECT_TRUE(varied) << "graded errors should give graded sizes";
  // Bigger errors get smaller cells.
  const std::size_t worst = std::max_element(e.cell_error.begin(), e.cell_error.end()) - e.cell_error.begin();
  EXPECT_EQ(std::min_element(r.h.begin(), r.h.end()) - r.h.begin(), static_cast<long>(worst));
}

TEST(SizeFromError, ClampsAndStepBounds)
{
  // Cell 0: large error, 1: tiny, 2: zero, 3: moderate.
  const std::vector<double> h(4, 0.1), area(4, 0.005);
  const std::vector<Point>  centre{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<double> eta{0.3, 1e-9, 0.0, 0.2};
  SizeFromErrorOptions      options;
  options.tolerance     = 0.25;
  options.max_refine    = 2.0;
  options.max_coarsen   = 1.5;
  SizeFromErrorResult r = size_from_error(eta, h, area, centre, options);
  // A reachable tolerance is met exactly even with bounds active: the free cells
  // absorb the difference.
  EXPECT_TRUE(r.target_met);
  EXPECT_NEAR(model_error(eta, h, r.h, 1), 0.25, 1e-9);
  EXPECT_DOUBLE_EQ(r.h[1], 0.1 * 1.5); // coarsening bound
  EXPECT_DOUBLE_EQ(r.h[2], 0.1 * 1.5); // no error: as coarse as allowed
  EXPECT_GT(r.h[3], r.h[0]);
  EXPECT_EQ(r.n_limited, 2u);
  for (double hk : r.h)
    {
      EXPECT_GE(hk, 0.1 / 2.0 * (1 - 1e-12));
      EXPECT_LE(hk, 0.1 * 1.5 * (1 + 1e-12));
    }
  EXPECT_EQ(r.density_points[3].point.x, 3.0);

  // Absolute clamps win over the step bounds.
  options.h_min = 0.06;
  options.h_max = 0.12;
  r             = size_from_error(eta, h, area, centre, options);
  EXPECT_TRUE(r.target_met);
  EXPECT_DOUBLE_EQ(r.h[1], 0.12);
  for (double hk : r.h)
    {
      EXPECT_GE(hk, 0.06);
      EXPECT_LE(hk, 0.12);
    }
  EXPECT_NEAR(r.predicted_error, model_error(eta, h, r.h, 1), 1e-12);

  // Unreachable in one step (cell 0 alone keeps 10 / 4 > 0.1): every cell as fine as
  // allowed, and the caller is told.
  const std::vector<double> big{10.0, 1e-9, 0.0, 0.05};
  SizeFromErrorOptions      tight;
  tight.tolerance  = 0.1;
  tight.max_refine = 4.0;
  r                = size_from_error(big, h, area, centre, tight);
  EXPECT_FALSE(r.target_met);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_DOUBLE_EQ(r.h[k], k == 2 ? 0.1 * tight.max_coarsen : 0.1 / 4.0) << "cell " << k;
  EXPECT_NEAR(r.predicted_error, 10.0 / 4.0, 1e-3);
  // h_min stops the refinement earlier.
  tight.h_min = 0.05;
  r           = size_from_error(big, h, area, centre, tight);
  EXPECT_DOUBLE_EQ(r.h[0], 0.05);
  // A cell far above h_max (its step range [h/4, 2h] misses [h_min, h_max]) gets h_max
  // at once: the absolute clamp wins over the step bound.
  SizeFromErrorOptions clamp_only;
  clamp_only.tolerance = 1.0;
  clamp_only.h_max     = 0.12;
  r = size_from_error({0.01, 0.01}, {1.0, 0.1}, {0.4, 0.005}, {{0, 0}, {1, 0}}, clamp_only);
  EXPECT_DOUBLE_EQ(r.h[0], 0.12);
  EXPECT_DOUBLE_EQ(r.h[1], 0.12);
}

TEST(SizeFromError, BudgetGivesTheRequestedNumberOfCells)
{
  const CellMesh      mesh = square_mesh(12, CellKind::triangles, 0.2);
  std::vector<double> u    = interpolate(mesh, sine_field());
  const ErrorEstimate e    = zienkiewicz_zhu_estimate(mesh, u);
  for (double budget : {150.0, 1000.0})
    {
      SizeFromErrorOptions options;
      options.target_n_cells      = budget;
      const SizeFromErrorResult r = size_from_error(mesh, e.cell_error, options);
      EXPECT_TRUE(r.target_met);
      EXPECT_NEAR(model_n_cells(cell_areas(mesh), r.h), budget, 1e-6 * budget);
    }
}

TEST(SizeFromError, ZienkiewiczZhu1987Rule)
{
  const std::size_t    n = 40;
  std::vector<double>  eta(n, 0.01), h(n, 0.1), area(n, 0.005);
  std::vector<Point>   centre(n);
  SizeFromErrorOptions options;
  options.rule          = SizeRule::zienkiewicz_zhu_1987;
  options.tolerance     = 0.5 * 0.01 * std::sqrt(static_cast<double>(n));
  SizeFromErrorResult r = size_from_error(eta, h, area, centre, options);
  // ē = η_tol / √N = 0.005, h' = h (ē / η_K)^{1/p} = 0.05.
  EXPECT_NEAR(r.cell_target, 0.005, 1e-12);
  for (double hk : r.h)
    EXPECT_NEAR(hk, 0.05, 1e-12);
  EXPECT_NEAR(r.predicted_error, options.tolerance, 1e-12);

  // On graded errors both rules meet the tolerance, equidistribution with fewer cells.
  const CellMesh      mesh = square_mesh(16, CellKind::triangles, 0.2);
  std::vector<double> u;
  for (Point p : mesh.points)
    u.push_back(std::exp(-20.0 * squared_distance(p, {0.3, 0.4})));
  const ErrorEstimate e = zienkiewicz_zhu_estimate(mesh, u);
  options.tolerance     = 0.3 * e.global_error;
  options.max_refine = options.max_coarsen = 1e6;
  const SizeFromErrorResult zz             = size_from_error(mesh, e.cell_error, options);
  options.rule                             = SizeRule::equidistribution;
  const SizeFromErrorResult eq             = size_from_error(mesh, e.cell_error, options);
  EXPECT_NEAR(zz.predicted_error, options.tolerance, 1e-9 * options.tolerance);
  EXPECT_NEAR(eq.predicted_error, options.tolerance, 1e-9 * options.tolerance);
  EXPECT_LT(eq.predicted_n_cells, 0.95 * zz.predicted_n_cells);
}

TEST(SizeFromError, DensityPointsFeedTheMesherSizeField)
{
  const CellMesh       mesh = square_mesh(6, CellKind::quads);
  const ErrorEstimate  e    = zienkiewicz_zhu_estimate(mesh, interpolate(mesh, sine_field()));
  SizeFromErrorOptions options;
  options.tolerance           = e.global_error;
  const SizeFromErrorResult r = size_from_error(mesh, e.cell_error, options);
  const DensitySizeField    field(r.density_points);
  const auto                centres = cell_centroids(mesh);
  for (std::size_t k = 0; k < mesh.n_cells(); ++k)
    EXPECT_NEAR(field.h(centres[k]), r.h[k], 1e-12 * r.h[k]); // eq. (1) interpolates
}

TEST(SizeFromError, RejectsBadInput)
{
  const std::vector<double> eta{0.1, 0.2}, h{0.1, 0.1}, area{0.01, 0.01};
  const std::vector<Point>  centre(2);
  SizeFromErrorOptions      options;
  EXPECT_THROW(size_from_error(eta, h, area, centre, options), OptionError); // no target
  options.tolerance      = 0.1;
  options.target_n_cells = 10;
  EXPECT_THROW(size_from_error(eta, h, area, centre, options), OptionError); // both
  options.target_n_cells = 0;
  EXPECT_THROW(size_from_error(eta, {0.1}, area, centre, options), InputError);
  EXPECT_THROW(size_from_error({0.1, -1.0}, h, area, centre, options), InputError);
  EXPECT_THROW(size_from_error(eta, {0.1, 0.0}, area, centre, options), InputError);
  SizeFromErrorOptions bad = options;
  bad.max_refine           = 0.5;
  EXPECT_THROW(size_from_error(eta, h, area, centre, bad), OptionError);
  bad       = options;
  bad.h_min = 0.2;
  bad.h_max = 0.1;
  EXPECT_THROW(size_from_error(eta, h, area, centre, bad), OptionError);
  bad       = options;
  bad.order = 0;
  EXPECT_THROW(size_from_error(eta, h, area, centre, bad), OptionError);
}
