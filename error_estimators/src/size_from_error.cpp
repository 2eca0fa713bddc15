// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Error → size: the next mesh's element sizes from per-cell error estimates.
//
// References: Zienkiewicz & Zhu, Int. J. Numer. Meth. Engng 24 (1987); Li & Bettess,
// Commun. Numer. Meth. Engng 11 (1995) (see size_from_error.h for the formulas).
//
// Specificities of this implementation: both rules are written as
// h'_K = clamp_K(g_K t^{1/q}) with one global parameter t (λ with q = 2p+2 for
// equidistribution, ē² with q = 2p for Zienkiewicz–Zhu 1987), computed in logarithms
// so that tiny or huge errors neither overflow nor underflow. The predicted error and
// number of cells are monotone in t, so the tolerance or the budget is met by
// bisection on log t over the bracket where some cell is not clamped.
#include <afd/error_estimators/size_from_error.h>

#include <afd/core/errors.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace afd
{
  namespace
  {
    constexpr double infinity = std::numeric_limits<double>::infinity();

    struct Prepared
    {
      std::vector<double>       log_g;  // log g_K (−∞… unused when η_K = 0)
      std::vector<double>       lo, hi; // admissible range of h'_K
      std::vector<std::uint8_t> zero_error;
      double                    q = 2.0;
    };

    double new_size(const Prepared &p, std::size_t k, double log_t)
    {
      if (p.zero_error[k])
        return p.hi[k]; // no error: as coarse as allowed
      const double h = std::exp(p.log_g[k] + log_t / p.q);
      return std::clamp(h, p.lo[k], p.hi[k]);
    }

    void check_array(const std::vector<double> &a, const char *name, bool allow_zero)
    {
      for (std::size_t k = 0; k < a.size(); ++k)
        if (!std::isfinite(a[k]) || a[k] < 0.0 || (!allow_zero && a[k] == 0.0))
          throw InputError(std::string("size_from_error: ") + name + " of cell " + std::to_string(k) +
                           " is " + std::to_string(a[k]) + "; expected " +
                           (allow_zero ? "a finite value ≥ 0" : "a finite value > 0"));
    }

    /// The per-cell arrays of size_from_error.
    struct CellArrays
    {
      const std::vector<double> &error, &size, &area;
      const std::vector<Point>  &centre;
    };

    /// Refuses per-cell arrays that are empty, of unequal length or with bad values,
    /// and options that set no target, both, or bad bounds.
    void check_inputs(const CellArrays &cells, const SizeFromErrorOptions &options)
    {
      const std::size_t n = cells.error.size();
      if (n == 0 || cells.size.size() != n || cells.area.size() != n || cells.centre.size() != n)
        throw InputError("size_from_error: the per-cell arrays must be non-empty and of equal "
                         "length (errors " +
                         std::to_string(n) + ", sizes " + std::to_string(cells.size.size()) + ", areas " +
                         std::to_string(cells.area.size()) + ", centres " +
                         std::to_string(cells.centre.size()) + ")");
      check_array(cells.error, "the error", true);
      check_array(cells.size, "the size", false);
      check_array(cells.area, "the area", false);
      const bool by_tolerance = options.tolerance > 0.0;
      const bool by_budget    = options.target_n_cells > 0.0;
      if (by_tolerance == by_budget || !std::isfinite(options.tolerance) ||
          !std::isfinite(options.target_n_cells))
        throw OptionError("size_from_error: set exactly one of tolerance (> 0) and "
                          "target_n_cells (> 0)");
      if (options.order < 1)
        throw OptionError("size_from_error: the element order must be at least 1");
      if (!(options.max_refine >= 1.0) || !(options.max_coarsen >= 1.0))
        throw OptionError("size_from_error: max_refine and max_coarsen must be ≥ 1 (got " +
                          std::to_string(options.max_refine) + ", " + std::to_string(options.max_coarsen) +
                          ")");
      if (options.h_min < 0.0 || options.h_max < 0.0 ||
          (options.h_max > 0.0 && options.h_min > options.h_max))
        throw OptionError("size_from_error: need 0 ≤ h_min ≤ h_max (got " + std::to_string(options.h_min) +
                          ", " + std::to_string(options.h_max) + ")");
    }

    /// Per cell the admissible range of h'_K and log g_K; [log_t_lo, log_t_hi] is
    /// where some cell is not clamped (empty, lo = ∞, when every error is zero).
    Prepared prepare(const CellArrays &cells, const SizeFromErrorOptions &options, double &log_t_lo,
                     double &log_t_hi)
    {
      const std::size_t n    = cells.error.size();
      const double      c    = equilateral_area_per_edge2;
      const bool        equi = options.rule == SizeRule::equidistribution;
      const double      p    = options.order;
      Prepared          prep;
      prep.q = equi ? 2.0 * p + 2.0 : 2.0 * p;
      prep.log_g.resize(n);
      prep.lo.resize(n);
      prep.hi.resize(n);
      prep.zero_error.resize(n);
      const double h_min = options.h_min > 0.0 ? options.h_min : 0.0;
      const double h_max = options.h_max > 0.0 ? options.h_max : infinity;
      log_t_lo           = infinity;
      log_t_hi           = -infinity;
      for (std::size_t k = 0; k < n; ++k)
        {
          // Step range intersected with the clamps; when they do not meet, the clamp on
          // the side of the step range wins.
          double lo = cells.size[k] / options.max_refine, hi = cells.size[k] * options.max_coarsen;
          if (lo > h_max)
            lo = hi = h_max;
          else if (hi < h_min)
            lo = hi = h_min;
          else
            {
              lo = std::max(lo, h_min);
              hi = std::min(hi, h_max);
            }
          prep.lo[k]         = lo;
          prep.hi[k]         = hi;
          prep.zero_error[k] = cells.error[k] == 0.0;
          if (prep.zero_error[k])
            continue;
          const double log_h = std::log(cells.size[k]), log_e2 = 2.0 * std::log(cells.error[k]);
          // equidistribution: h' = h_K (λ A_K / (c h_K² η_K²))^{1/(2p+2)}
          // ZZ 1987:          h' = h_K (ē² / η_K²)^{1/(2p)}
          prep.log_g[k] = equi ? log_h + (std::log(cells.area[k] / c) - 2.0 * log_h - log_e2) / prep.q
                               : log_h - log_e2 / prep.q;
          log_t_lo      = std::min(log_t_lo, prep.q * (std::log(lo) - prep.log_g[k]));
          log_t_hi      = std::max(log_t_hi, prep.q * (std::log(hi) - prep.log_g[k]));
        }
      return prep;
    }

    /// The predicted error² and number of cells of the sizes at log t.
    void predict(const Prepared &prep, const CellArrays &cells, double p, double log_t, double &error2,
                 double &n_cells)
    {
      const double c = equilateral_area_per_edge2;
      error2         = 0.0;
      n_cells        = 0.0;
      for (std::size_t k = 0; k < cells.error.size(); ++k)
        {
          const double h = new_size(prep, k, log_t);
          error2 += cells.error[k] * cells.error[k] * std::pow(h / cells.size[k], 2.0 * p);
          n_cells += cells.area[k] / (c * h * h);
        }
    }

    /// The log t that meets the tolerance or the budget: in closed form for the
    /// Zienkiewicz–Zhu rule with a tolerance, else by bisection over [log_t_lo, log_t_hi].
    double solve_log_t(const Prepared &prep, const CellArrays &cells, const SizeFromErrorOptions &options,
                       double log_t_lo, double log_t_hi)
    {
      const double p            = options.order;
      const bool   equi         = options.rule == SizeRule::equidistribution;
      const bool   by_tolerance = options.tolerance > 0.0;
      if (!(log_t_lo < infinity))
        return 0.0; // every cell takes its upper bound whatever t is
      if (!equi && by_tolerance)
        return 2.0 * std::log(options.tolerance / std::sqrt(static_cast<double>(cells.error.size())));
      // f(log t) = (predicted quantity) − target, increasing in log t.
      auto f = [&](double lt) {
        double e2, nc;
        predict(prep, cells, p, lt, e2, nc);
        return by_tolerance ? e2 - options.tolerance * options.tolerance : options.target_n_cells - nc;
      };
      double a = log_t_lo, b = log_t_hi;
      if (f(a) >= 0.0)
        return a; // even the finest admissible mesh is at or above the target
      if (f(b) <= 0.0)
        return b; // even the coarsest admissible mesh is at or below it
      for (int it = 0; it < 200 && b - a > 1e-13 * std::max(1.0, std::abs(a) + std::abs(b)); ++it)
        {
          const double m       = 0.5 * (a + b);
          (f(m) < 0.0 ? a : b) = m;
        }
      return 0.5 * (a + b);
    }
  } // namespace

  SizeFromErrorResult size_from_error(const std::vector<double>  &cell_error,
                                      const std::vector<double>  &cell_size,
                                      const std::vector<double>  &cell_area,
                                      const std::vector<Point>   &cell_centre,
                                      const SizeFromErrorOptions &options)
  {
    const CellArrays cells{cell_error, cell_size, cell_area, cell_centre};
    check_inputs(cells, options);
    const std::size_t n = cell_error.size();
    double            log_t_lo, log_t_hi;
    const Prepared    prep  = prepare(cells, options, log_t_lo, log_t_hi);
    const double      log_t = solve_log_t(prep, cells, options, log_t_lo, log_t_hi);

    SizeFromErrorResult result;
    double              error2, n_cells;
    predict(prep, cells, options.order, log_t, error2, n_cells);
    result.cell_target       = std::exp(0.5 * log_t);
    result.predicted_error   = std::sqrt(error2);
    result.predicted_n_cells = n_cells;
    const double rel_tol     = 1e-8;
    if (options.tolerance > 0.0)
      result.target_met = result.predicted_error <= options.tolerance * (1.0 + rel_tol);
    else
      result.target_met = std::abs(n_cells - options.target_n_cells) <= rel_tol * options.target_n_cells;
    result.h.resize(n);
    result.density_points.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      {
        const double h           = new_size(prep, k, log_t);
        result.h[k]              = h;
        result.density_points[k] = DensityPoint{cell_centre[k], h, 0.0};
        const bool free = !prep.zero_error[k] && std::exp(prep.log_g[k] + log_t / prep.q) > prep.lo[k] &&
                          std::exp(prep.log_g[k] + log_t / prep.q) < prep.hi[k];
        if (!free)
          ++result.n_limited;
      }
    return result;
  }

  SizeFromErrorResult size_from_error(const CellMesh &mesh, const std::vector<double> &cell_error,
                                      const SizeFromErrorOptions &options)
  {
    validate_cell_mesh(mesh);
    return size_from_error(cell_error, cell_sizes(mesh), cell_areas(mesh), cell_centroids(mesh), options);
  }
} // namespace afd
