// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Stage 7 of the pipeline: triangles into quadrilaterals (the paper's §5, Figure 7).
//
// Reference: El-Hamalawi §5: adjacent triangles are merged into quadrilaterals when the
// quad's factor f_Q (eq. (7)) is within a limit (Figure 7(a)); a patch of four
// triangles becomes three quads around a centroidal node (Figure 7(b)); a pure quad
// mesh comes from splitting every remaining triangle into three through its centroid
// and edge midpoints (§5, last paragraph). The mixed mesh is smoothed again.
//
// Specificities of this implementation (the phases are QuadConversion's, conversion.h):
// - The pairs are a matching on the triangle dual graph (matching.cpp), never across an
//   input segment; then patches (assembly.cpp).
// - The limit is per angle (every interior angle in 90° ± δ), which implies the paper's
//   f_Q ≤ 2δ, optionally with f_Q itself bounded. Quads are strictly convex by exact
//   orient2d. The acceptance test needs no trigonometry (|cos θ| ≤ tan δ · sin θ), and
//   the candidates' f_Q uses a polynomial arctangent.
// - All-quad regions: every edge of their elements gets a midpoint (split.cpp);
//   triangles of other regions that share such an edge are split into two to four
//   triangles so the mesh stays conforming; they are kept out of the matching, since a
//   quad with a hanging node is no element. Merging first halves the number of split
//   triangles, so the all-quad mesh has about 2 quads per triangle instead of 3. Their
//   pairs may be within the looser split_max_angle_deviation_deg: the smoothing
//   straightens them, while each triangle left over gives three quads with inner edges
//   of 0.58 h.
// - Re-smoothing: eq. (9) over triangles and quads (smooth_mixed), then shape passes
//   towards each element's ideal corner (smooth_mixed_shapes, mixed_smoothing.cpp), both
//   on one vertex adjacency and visiting only vertices whose star changed. With
//   all-quad regions, the merged mesh is smoothed before the split (it has far fewer
//   nodes, and the split of a smoothed quad is smooth), and after it only the elements
//   made from a merged element with a corner at a triangle left over, a bisected
//   triangle, a curve or a quad still outside 90° ± resmooth_angle_deviation_deg
//   (smooth_mixed_region: a sub-mesh, whose cut nodes stay).
#include <afd/core/errors.h>
#include <afd/core/predicates.h>
#include <afd/core/topology.h>
#include <afd/domain/geometry.h>
#include <afd/quads/mixed_smoothing.h>
#include <afd/quads/quads.h>

#include "core/huge_pages.h"
#include "quads/conversion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace afd
{
  namespace detail
  {
    namespace
    {
      // arctan on [0, ∞): Abramowitz & Stegun 4.4.49 on [0, 1] (|error| ≤ 2·10⁻⁸) and
      // atan x = π/2 − atan(1/x) above; cheaper than std::atan, for
      // ranking the candidates.
      inline double fast_atan(double x)
      {
        const bool   inv = x > 1.0;
        const double t = inv ? 1.0 / x : x, t2 = t * t;
        const double p =
            t * (1.0 + t2 * (-0.3333314528 +
                             t2 * (0.1999355085 +
                                   t2 * (-0.1420889944 +
                                         t2 * (0.1065626393 +
                                               t2 * (-0.0752896400 +
                                                     t2 * (0.0429096138 +
                                                           t2 * (-0.0161657367 + t2 * 0.0028662257))))))));
        return inv ? pi / 2 - p : p;
      }

    } // namespace

    AngleLimit::AngleLimit(double radians)
        : rad(radians)
        , tan(radians >= pi / 2 ? std::numeric_limits<double>::infinity() : std::tan(radians))
    {
    }

    bool quad_within(Point a, Point b, Point c, Point d, const AngleLimit &limit, double max_quality,
                     bool exact, double *f)
    {
      const Point v[4] = {a, b, c, d};
      double      ratio[4];
      for (int k = 0; k < 4; ++k)
        {
          const Point  u = v[(k + 1) % 4] - v[k], w = v[(k + 3) % 4] - v[k];
          const double cr = cross(u, w), dt = std::abs(dot(u, w));
          if (!(cr > 1e-10 * (dot(u, u) + dot(w, w))) && orient2d(v[(k + 3) % 4], v[k], v[(k + 1) % 4]) <= 0)
            return false;
          if (!(dt <= limit.tan * cr))
            return false;
          ratio[k] = dt / cr;
        }
      if (!f && max_quality <= 0.0)
        return true;
      double sum = 0.0;
      for (int k = 0; k < 4; ++k)
        {
          const double dev = exact ? std::atan(ratio[k]) : fast_atan(ratio[k]); // eq. (6)
          sum += dev * dev;
        }
      const double f_q = std::sqrt(sum); // eq. (7)
      if (f)
        *f = f_q;
      return max_quality <= 0.0 || f_q <= max_quality;
    }

    Index twin_slot(const Mesh &mesh, TriangleId u, VertexId a, VertexId b)
    {
      for (Index s = 3 * u; s < 3 * u + 3; ++s)
        {
          const VertexId p = mesh.triangles[s], q = mesh.triangles[next_triangle_slot(s)];
          if ((p == a && q == b) || (p == b && q == a))
            return s;
        }
      return invalid_index;
    }

    QuadConversion::QuadConversion(Mesh &mesh_in, const QuadOptions &options_in)
        : mesh(mesh_in)
        , options(options_in)
        , n_t(mesh_in.n_triangles())
        , mixed_limit(options_in.max_angle_deviation_deg * (pi / 180.0))
        , split_limit(options_in.split_max_angle_deviation_deg * (pi / 180.0))
        , resmooth_limit(options_in.resmooth_angle_deviation_deg * (pi / 180.0))
    {
    }

    SmoothingOptions QuadConversion::limited_smoothing() const
    {
      SmoothingOptions o             = options.smoothing;
      o.quad_max_angle_deviation_deg = options.max_angle_deviation_deg;
      o.quad_max_quality             = options.max_quality;
      // With all-quad regions, only the mixed regions' quads: the all-quad ones are
      // merged within the split limit and smoothed on its terms.
      o.quad_limit_regions.clear();
      if (any_split)
        {
          o.quad_limit_regions = mixed_regions;
          if (mixed_regions.empty())
            o.quad_max_angle_deviation_deg = 0.0;
        }
      return o;
    }

    void QuadConversion::prepare_mesh()
    {
      if (mesh.neighbors.size() != mesh.triangles.size())
        compute_neighbors(mesh);
      constraints_known = mesh.constrained_edge.size() == mesh.triangles.size();
      if (!constraints_known)
        mesh.constrained_edge.assign(mesh.triangles.size(), 0);
      if (mesh.triangle_region.size() != n_t)
        mesh.triangle_region.resize(n_t, 0);
      if (mesh.vertex_flags.size() != mesh.n_vertices())
        mesh.vertex_flags.resize(mesh.n_vertices(), 0);
      has_curves = !mesh.vertex_curve.empty();
      if (has_curves)
        mesh.vertex_curve.resize(mesh.n_vertices(), invalid_index);
    }

    void QuadConversion::classify_triangles()
    {
      detail::assign_huge(kind, n_t, ElementKind::triangles);
      std::map<int, ElementKind> cache;
      for (TriangleId t = 0; t < n_t; ++t)
        {
          const int r  = mesh.triangle_region[t];
          auto      it = cache.find(r);
          if (it == cache.end())
            it = cache.emplace(r, options.kind_of(r)).first;
          kind[t] = it->second;
        }
      for (const auto &[region, k] : cache) // sorted, as the smoothing wants them
        if (k == ElementKind::mixed)
          mixed_regions.push_back(region);
      // Both slots of every edge of an all-quad element.
      detail::assign_huge(split, mesh.triangles.size(), std::uint8_t(0));
      for (TriangleId t = 0; t < n_t; ++t)
        if (kind[t] == ElementKind::quads)
          for (Index i = 3 * t; i < 3 * t + 3; ++i)
            {
              any_split          = true;
              split[i]           = 1;
              const TriangleId u = mesh.neighbors[i];
              if (u != invalid_index && kind[u] != ElementKind::quads)
                {
                  const Index s =
                      twin_slot(mesh, u, mesh.triangles[i], mesh.triangles[next_triangle_slot(i)]);
                  AFD_ASSERT(s != invalid_index);
                  split[s] = 1;
                }
            }
      detail::assign_huge(interface, n_t, std::uint8_t(0));
      for (TriangleId t = 0; t < n_t; ++t)
        if (kind[t] != ElementKind::quads)
          interface[t] = split[3 * t] | split[3 * t + 1] | split[3 * t + 2];
    }

    bool QuadConversion::acceptable(ElementKind k, Point a, Point b, Point c, Point d, double &f) const
    {
      return k == ElementKind::quads ? quad_within(a, b, c, d, split_limit, 0.0, false, &f)
                                     : quad_within(a, b, c, d, mixed_limit, options.max_quality, false, &f);
    }

    Index QuadConversion::quad_of(TriangleId t, Index k, TriangleId u, VertexId q[4]) const
    {
      const Index    i = 3 * t + k;
      const VertexId a = mesh.triangles[i], b = mesh.triangles[next_triangle_slot(i)],
                     c = mesh.triangles[previous_triangle_slot(i)];
      const Index s    = twin_slot(mesh, u, a, b);
      AFD_ASSERT(s != invalid_index);
      const VertexId d = mesh.triangles[previous_triangle_slot(s)];
      q[0] = a, q[1] = d, q[2] = b, q[3] = c;
      return s;
    }

    // The merged mesh (quads, patches, the triangles left over) has far fewer nodes than
    // the split one; smoothed here, the split of its quads is already smooth, and after
    // the split only the neighbourhood of what the split makes anew (a triangle's three
    // quads, bisected triangles, midpoints on curves, quads split from a poor one) is
    // smoothed again.
    void QuadConversion::smooth_before_split()
    {
      presmooth = any_split && options.smooth_before_split;
      if (!presmooth)
        return;
      const auto t0 = Clock::now();
      Mesh       coarse;
      auto       swap_shared = [&] {
        coarse.points.swap(mesh.points);
        coarse.vertex_flags.swap(mesh.vertex_flags);
        coarse.vertex_curve.swap(mesh.vertex_curve);
        coarse.boundary_edges.swap(mesh.boundary_edges);
        coarse.quads.swap(new_quads);
        coarse.quad_region.swap(new_quad_region); // the limit of the mixed regions' quads
      };
      swap_shared();
      coarse.triangles.reserve(3 * (n_t - 2 * report.n_merged - 4 * report.n_patches));
      for (TriangleId t = 0; t < n_t; ++t)
        if (!used[t])
          coarse.triangles.insert(coarse.triangles.end(), &mesh.triangles[3 * t], &mesh.triangles[3 * t] + 3);
      report.smoothing = smooth_mixed_all(
          coarse, std::min(options.shape_iterations, options.presplit_shape_iterations), limited_smoothing());
      swap_shared();
      seconds_presmoothing = seconds_since(t0);
    }

    void QuadConversion::write_back()
    {
      mesh.triangles.swap(new_triangles);
      mesh.triangle_region.swap(new_triangle_region);
      mesh.quads.swap(new_quads);
      mesh.quad_region.swap(new_quad_region);
      // Constrained edges: those on boundary edges (sorted keys, binary search).
      std::vector<std::uint64_t> constrained;
      constrained.reserve(mesh.boundary_edges.size());
      for (const BoundaryEdge &e : mesh.boundary_edges)
        constrained.push_back(edge_key(e.a, e.b));
      std::sort(constrained.begin(), constrained.end());
      mesh.constrained_edge.assign(mesh.triangles.size(), 0);
      for (Index i = 0; i < mesh.triangles.size(); ++i)
        mesh.constrained_edge[i] =
            std::binary_search(constrained.begin(), constrained.end(),
                               edge_key(mesh.triangles[i], mesh.triangles[next_triangle_slot(i)]))
                ? 1
                : 0;
      compute_neighbors(mesh);
    }

    void QuadConversion::resmooth()
    {
      if (!presmooth)
        report.smoothing = smooth_mixed_all(mesh, options.shape_iterations, limited_smoothing());
      else
        {
          const SmoothingReport again = smooth_mixed_region(
              mesh, region_quads, region_triangles,
              std::min(options.shape_iterations, options.resmooth_shape_iterations), limited_smoothing());
          report.smoothing.iterations += again.iterations;
          report.smoothing.last_max_move = again.last_max_move;
          report.smoothing.n_rejected += again.n_rejected;
          report.smoothing.n_not_improving += again.n_not_improving;
        }
    }
  } // namespace detail

  bool parse_element_kind(const std::string &text, ElementKind &kind)
  {
    if (text == "tri" || text == "triangles")
      kind = ElementKind::triangles;
    else if (text == "mixed")
      kind = ElementKind::mixed;
    else if (text == "quad" || text == "quads")
      kind = ElementKind::quads;
    else
      return false;
    return true;
  }

  const char *element_kind_name(ElementKind kind)
  {
    switch (kind)
      {
      case ElementKind::triangles:
        return "tri";
      case ElementKind::mixed:
        return "mixed";
      case ElementKind::quads:
        return "quad";
      }
    return "tri";
  }

  bool QuadOptions::any_quads() const
  {
    if (kind != ElementKind::triangles)
      return true;
    for (const auto &rk : region_kind)
      if (rk.second != ElementKind::triangles)
        return true;
    return false;
  }

  double QuadOptions::triangle_size_factor() const
  {
    if (kind != ElementKind::quads)
      return 1.0;
    for (const auto &rk : region_kind)
      if (rk.second != ElementKind::quads)
        return 1.0;
    return all_quad_size_factor > 0.0 ? all_quad_size_factor : 1.0;
  }

  bool acceptable_quad(Point a, Point b, Point c, Point d, const QuadOptions &options, double &f)
  {
    return detail::quad_within(a, b, c, d,
                               detail::AngleLimit(options.max_angle_deviation_deg * (detail::pi / 180.0)),
                               options.max_quality, true, &f);
  }

  std::function<Point(Index, Point, Point)> curve_midpoints(const Domain &domain)
  {
    return [&domain](Index curve, Point a, Point b) {
      if (curve >= domain.curves.size())
        return 0.5 * (a + b);
      const Curve &c = domain.curves[curve];
      return c.point_at(0.5 * (c.project(a) + c.project(b)));
    };
  }

  namespace
  {
    QuadReport convert(Mesh &mesh, const QuadOptions &options, const Domain *domain,
                       const StageProgress &progress)
    {
      detail::QuadConversion c(mesh, options);
      c.domain = domain;
      AFD_ASSERT(mesh.quads.empty());
      if (c.n_t == 0 || !options.any_quads())
        return c.report;
      c.prepare_mesh();
      c.classify_triangles();
      c.match();
      c.matched                 = Clock::now();
      c.report.seconds_matching = std::chrono::duration<double>(c.matched - c.start).count();
      // Progress at the steps' ends, in about the shares of their times at 10^6 triangles.
      if (progress)
        progress(0.3);

      c.merge_pairs();
      c.make_patches();
      c.smooth_before_split();
      c.mark_near_nodes();
      c.new_triangles.reserve(3 * c.n_t);
      if (c.any_split)
        c.split_elements();
      else
        c.keep_triangles();
      c.write_back();
      c.assembled = Clock::now();
      c.report.seconds_assembly =
          std::chrono::duration<double>(c.assembled - c.matched).count() - c.seconds_presmoothing;
      if (progress)
        progress(0.6);

      c.resmooth();
      c.report.seconds_smoothing = c.seconds_presmoothing + seconds_since(c.assembled);
      c.report.seconds           = seconds_since(c.start);
      return c.report;
    }
  } // namespace

  QuadReport convert_to_quads(Mesh &mesh, const QuadOptions &options, const StageProgress &progress)
  {
    return convert(mesh, options, nullptr, progress);
  }

  QuadReport convert_to_quads(Mesh &mesh, const QuadOptions &options, const Domain &domain,
                              const StageProgress &progress)
  {
    return convert(mesh, options, &domain, progress);
  }
} // namespace afd
