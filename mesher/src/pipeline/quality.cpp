// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Stage 8 of the pipeline: element quality (the paper's §5).
//
// Reference: El-Hamalawi §5 (after El-Hamalawi 2000): the angle deviations of eq. (6),
// δθ = |π/3 − θ| for triangles and |π/2 − θ| for quadrilaterals, combined into the
// shape factors f_T (eq. (8)) and f_Q (eq. (7)); 0 is the equilateral / the square.
//
// Specificities of this implementation:
// - Interior angles come from atan2(cross, dot) of the two edge vectors, which is
//   accurate for every angle, including those near 0 and π where acos(dot/|a||b|)
//   loses half its digits.
// - The paper reports a factor f as an "angle range" 60° ± δ; δ = f/√n is the
//   deviation that, shared equally by the n angles, gives f.
// - Size conformity counts every mesh edge once and compares its length with h at its
//   midpoint; the percentiles use nth_element (O(n)), not a full sort.
#include <afd/core/errors.h>
#include <afd/pipeline/quality.h>

#include "../core/parallel.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

namespace afd
{
  namespace
  {
    constexpr double pi = 3.14159265358979323846;
    /// Triangles per task of the measures: from the count alone (never the thread
    /// count, so that the sums are the same for any), at least 4096, and about 128
    /// tasks for large meshes (the progress moves by the task).
    std::size_t quality_chunk(std::size_t n)
    {
      return std::max<std::size_t>(4096, (n + 127) / 128);
    }

    // The angle at vertex p between the edges to q and r, in [0, π].
    double angle_at(Point p, Point q, Point r)
    {
      const Point u = q - p, v = r - p;
      return std::atan2(std::abs(cross(u, v)), dot(u, v));
    }

    void triangle_angles(Point a, Point b, Point c, double theta[3])
    {
      theta[0] = angle_at(a, b, c);
      theta[1] = angle_at(b, c, a);
      // The angles sum to π: one atan2 fewer per triangle.
      theta[2] = std::max(0.0, pi - theta[0] - theta[1]);
    }

    // eqs. (6) and (8): f_T from the three interior angles.
    double triangle_factor(const double theta[3])
    {
      double sum = 0.0;
      for (int k = 0; k < 3; ++k)
        sum += (pi / 3 - theta[k]) * (pi / 3 - theta[k]);
      return std::sqrt(sum);
    }

    // The signed turn at p from the edge to `next` to the edge to `prev`, mapped to
    // [0, 2π): for a counter-clockwise quad this is the interior angle, reflex ones
    // (> π) included, so a non-convex quad scores as badly as it is.
    double quad_angle(Point p, Point next, Point prev)
    {
      const Point u = next - p, w = prev - p;
      return std::fmod(std::atan2(cross(u, w), dot(u, w)) + 2 * pi, 2 * pi);
    }

    // f_Q (eq. (7)) statistics, angle range and deviation histogram of the quads.
    void measure_quads(const Mesh &mesh, QualityReport &report)
    {
      const std::size_t n = mesh.n_quads();
      report.quads.n      = n;
      if (n == 0)
        return;
      double f_min = std::numeric_limits<double>::infinity(), f_max = 0.0, f_sum = 0.0;
      double a_min = 2 * pi, a_max = 0.0;
      for (std::size_t q = 0; q < n; ++q)
        {
          const VertexId *v   = &mesh.quads[4 * q];
          double          sum = 0.0, dev_max = 0.0;
          for (int k = 0; k < 4; ++k)
            {
              const double theta =
                  quad_angle(mesh.points[v[k]], mesh.points[v[(k + 1) % 4]], mesh.points[v[(k + 3) % 4]]);
              sum += (pi / 2 - theta) * (pi / 2 - theta); // eqs. (6), (7)
              dev_max = std::max(dev_max, std::abs(pi / 2 - theta));
              a_min   = std::min(a_min, theta);
              a_max   = std::max(a_max, theta);
            }
          const double f = std::sqrt(sum);
          f_min          = std::min(f_min, f);
          f_max          = std::max(f_max, f);
          f_sum += f;
          const double dev_deg = dev_max * (180.0 / pi);
          report
              .quad_deviation_histogram[std::min<std::size_t>(static_cast<std::size_t>(dev_deg / 15.0), 6)]++;
        }
      report.quads.min          = f_min;
      report.quads.max          = f_max;
      report.quads.mean         = f_sum / static_cast<double>(n);
      report.quad_min_angle_deg = a_min * (180.0 / pi);
      report.quad_max_angle_deg = a_max * (180.0 / pi);
    }
  } // namespace

  double triangle_quality(Point a, Point b, Point c)
  {
    double theta[3];
    triangle_angles(a, b, c, theta);
    return triangle_factor(theta);
  }

  double quad_quality(Point a, Point b, Point c, Point d)
  {
    const Point v[4] = {a, b, c, d};
    double      sum  = 0.0;
    for (int k = 0; k < 4; ++k)
      {
        const double theta = quad_angle(v[k], v[(k + 1) % 4], v[(k + 3) % 4]);
        sum += (pi / 2 - theta) * (pi / 2 - theta); // eqs. (6), (7)
      }
    return std::sqrt(sum);
  }

  double smallest_angle(const Mesh &mesh, TriangleId t, int &k_min)
  {
    double best = 10.0;
    for (int k = 0; k < 3; ++k)
      {
        const double angle =
            angle_at(mesh.vertex(t, k), mesh.vertex(t, (k + 1) % 3), mesh.vertex(t, (k + 2) % 3));
        if (angle < best)
          {
            best  = angle;
            k_min = k;
          }
      }
    return best;
  }

  double equivalent_angle_deviation_deg(double f, int n_angles)
  {
    AFD_ASSERT(n_angles > 0);
    return f / std::sqrt(static_cast<double>(n_angles)) * (180.0 / pi);
  }

  QualityReport measure_quality(const Mesh &mesh, const StageProgress &progress, unsigned threads)
  {
    QualityReport     report;
    const std::size_t n = mesh.n_triangles();
    report.triangles.n  = n;
    measure_quads(mesh, report);
    if (n == 0)
      return report;
    // Chunks of a fixed number of triangles, each with its own sums, added in chunk
    // order: the same figures for every thread count.
    struct Sums
    {
      double                      f_min = std::numeric_limits<double>::infinity(), f_max = 0.0, f_sum = 0.0;
      double                      a_min = pi, a_max = 0.0;
      std::array<std::size_t, 11> histogram{};
      std::array<std::size_t, 6>  min_angle_histogram{};
    };
    const std::size_t        chunk    = quality_chunk(n);
    const std::size_t        n_chunks = (n + chunk - 1) / chunk;
    std::vector<Sums>        sums(n_chunks);
    const std::thread::id    caller = std::this_thread::get_id();
    std::atomic<std::size_t> done{0}; // triangles measured
    ProgressTicker           tick(progress, static_cast<double>(n));
    detail::parallel_for(n_chunks, threads, [&](std::size_t k) {
      Sums             s; // on this thread's stack: no cache line shared with another chunk's
      const TriangleId begin = static_cast<TriangleId>(k * chunk);
      const TriangleId end   = static_cast<TriangleId>(std::min(n, (k + 1) * chunk));
      // The callback from the calling thread only (a Python one needs its lock), with
      // the triangles measured by all threads before this chunk and of it so far.
      const bool        ticks = std::this_thread::get_id() == caller;
      const std::size_t base  = ticks ? done.load() : 0;
      for (TriangleId t = begin; t < end; ++t)
        {
          if (ticks)
            tick(base + (t - begin));
          const Point a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
          double      theta[3];
          triangle_angles(a, b, c, theta);
          const double f = triangle_factor(theta); // eq. (8), angles computed once for both uses
          s.f_min        = std::min(s.f_min, f);
          s.f_max        = std::max(s.f_max, f);
          s.f_sum += f;
          const double lo = std::min({theta[0], theta[1], theta[2]});
          const double hi = std::max({theta[0], theta[1], theta[2]});
          s.a_min         = std::min(s.a_min, lo);
          s.a_max         = std::max(s.a_max, hi);
          s.histogram[std::min<std::size_t>(static_cast<std::size_t>(f / 0.1), 10)]++;
          const double lo_deg = lo * (180.0 / pi);
          s.min_angle_histogram[std::min<std::size_t>(static_cast<std::size_t>(lo_deg / 10.0), 5)]++;
        }
      sums[k] = s;
      done += end - begin;
    });
    double f_min = std::numeric_limits<double>::infinity(), f_max = 0.0, f_sum = 0.0;
    double a_min = pi, a_max = 0.0;
    for (const Sums &s : sums)
      {
        f_min = std::min(f_min, s.f_min);
        f_max = std::max(f_max, s.f_max);
        f_sum += s.f_sum;
        a_min = std::min(a_min, s.a_min);
        a_max = std::max(a_max, s.a_max);
        for (std::size_t b = 0; b < s.histogram.size(); ++b)
          report.histogram[b] += s.histogram[b];
        for (std::size_t b = 0; b < s.min_angle_histogram.size(); ++b)
          report.min_angle_histogram[b] += s.min_angle_histogram[b];
      }
    report.triangles.min  = f_min;
    report.triangles.max  = f_max;
    report.triangles.mean = f_sum / static_cast<double>(n);
    report.min_angle_deg  = a_min * (180.0 / pi);
    report.max_angle_deg  = a_max * (180.0 / pi);
    return report;
  }

  SizeConformity measure_size_conformity(const Mesh &mesh, const SizeField &size,
                                         const StageProgress &progress, unsigned threads)
  {
    SizeConformity    result;
    const std::size_t n_half = mesh.triangles.size();
    // The ratios, written in place by the chunks (no zeroing pass over them first).
    std::unique_ptr<double[]> ratio;
    std::size_t               n = 0, in_range = 0;
    const auto                ratio_of = [&](VertexId u, VertexId v) {
      const Point p = mesh.points[u], q = mesh.points[v];
      return distance(p, q) / size.h(0.5 * (p + q));
    };
    if (mesh.neighbors.size() == n_half && mesh.quads.empty())
      {
        // An interior edge is seen from both triangles: counted from the lower id.
        // Chunks of slots: their edges counted, then measured into their own range.
        const std::size_t        chunk    = 3 * quality_chunk(n_half / 3);
        const std::size_t        n_chunks = (n_half + chunk - 1) / chunk;
        const unsigned           t        = size.thread_safe() ? threads : 1u;
        std::vector<std::size_t> offset(n_chunks + 1, 0), in(n_chunks, 0);
        const auto               counted = [&](Index i) {
          const TriangleId nb = mesh.neighbors[i];
          return nb == invalid_index || i / 3 < nb;
        };
        detail::parallel_for(n_chunks, t, [&](std::size_t k) {
          std::size_t c   = 0;
          const Index end = static_cast<Index>(std::min(n_half, (k + 1) * chunk));
          for (Index i = static_cast<Index>(k * chunk); i < end; ++i)
            c += counted(i) ? 1 : 0;
          offset[k + 1] = c;
        });
        for (std::size_t k = 0; k < n_chunks; ++k)
          offset[k + 1] += offset[k];
        n = offset[n_chunks];
        ratio.reset(new double[std::max<std::size_t>(n, 1)]);
        const std::thread::id    caller = std::this_thread::get_id();
        std::atomic<std::size_t> done{0}; // slots measured
        ProgressTicker           tick(progress, static_cast<double>(n_half));
        detail::parallel_for(n_chunks, t, [&](std::size_t k) {
          const Index       begin = static_cast<Index>(k * chunk);
          const Index       end   = static_cast<Index>(std::min(n_half, (k + 1) * chunk));
          const bool        ticks = std::this_thread::get_id() == caller;
          const std::size_t base  = ticks ? done.load() : 0;
          double           *out   = ratio.get() + offset[k];
          std::size_t       good  = 0;
          for (Index i = begin; i < end; ++i)
            {
              if (ticks)
                tick(base + (i - begin));
              if (counted(i))
                {
                  const double r = ratio_of(mesh.triangles[i], mesh.triangles[i % 3 == 2 ? i - 2 : i + 1]);
                  *out++         = r;
                  good += (r >= 0.7 && r <= 1.4) ? 1 : 0;
                }
            }
          in[k] = good;
          done += end - begin;
        });
        for (const std::size_t g : in)
          in_range += g;
      }
    else
      {
        // No neighbours (or quads, which have none): deduplicate the edges by sorting
        // their vertex pairs.
        std::vector<std::pair<VertexId, VertexId>> edges(n_half);
        for (Index i = 0; i < n_half; ++i)
          {
            const VertexId a = mesh.triangles[i], b = mesh.triangles[i % 3 == 2 ? i - 2 : i + 1];
            edges[i] = {std::min(a, b), std::max(a, b)};
          }
        for (Index i = 0; i < mesh.quads.size(); ++i)
          {
            const VertexId a = mesh.quads[i], b = mesh.quads[i % 4 == 3 ? i - 3 : i + 1];
            edges.emplace_back(std::min(a, b), std::max(a, b));
          }
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        n = edges.size();
        ratio.reset(new double[std::max<std::size_t>(n, 1)]);
        for (std::size_t e = 0; e < n; ++e)
          {
            ratio[e] = ratio_of(edges[e].first, edges[e].second);
            in_range += (ratio[e] >= 0.7 && ratio[e] <= 1.4) ? 1 : 0;
          }
      }

    result.n_edges = n;
    if (n == 0)
      return result;
    result.share_in_range = static_cast<double>(in_range) / static_cast<double>(n);
    // Nearest-rank percentiles, the element at index round(q·(n − 1)): the median
    // first, then the 5th percentile among the values below it and the 95th among
    // those above it, the two at once.
    const auto rank = [&](double q) {
      return static_cast<std::size_t>(std::lround(q * static_cast<double>(n - 1)));
    };
    double           *r   = ratio.get();
    const std::size_t k50 = rank(0.5), k05 = rank(0.05), k95 = rank(0.95);
    std::nth_element(r, r + k50, r + n);
    detail::parallel_for(2, threads, [&](std::size_t side) {
      if (side == 0 && k05 < k50)
        std::nth_element(r, r + k05, r + k50);
      if (side == 1 && k95 > k50)
        std::nth_element(r + k50 + 1, r + k95, r + n);
    });
    result.median = r[k50];
    result.p05    = r[k05];
    result.p95    = r[k95];
    return result;
  }
} // namespace afd
