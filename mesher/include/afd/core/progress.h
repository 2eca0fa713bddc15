// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file progress.h
/// How a long stage reports how far it is: a StageProgress callback takes the fraction
/// done, and a ProgressTicker calls it from a hot loop at most about every 1 % of the
/// items, with one integer comparison per item otherwise.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>

namespace afd
{
  /// The fraction of a stage done, in [0, 1] and increasing.
  using StageProgress = std::function<void(double fraction)>;

  /// Maps items done out of `n_items` to the fractions [from, to] of a stage and reports
  /// them through `report` at most every 1 % of the range. An estimated `n_items` that
  /// turns out too small stops short of `to` (the stage's end reports 1 itself).
  class ProgressTicker
  {
  public:
    ProgressTicker(const StageProgress &report, double n_items, double from = 0.0, double to = 1.0)
        : report_(report ? &report : nullptr)
        , from_(from)
        , to_(to)
        , per_item_(n_items > 0.0 ? (to - from) / n_items : 0.0)
        , step_(std::max<std::size_t>(1, static_cast<std::size_t>(n_items / 100.0)))
        , next_(report_ ? step_ : static_cast<std::size_t>(-1))
    {
    }

    /// Items done so far (not decreasing); cheap unless a report is due.
    void operator()(std::size_t done)
    {
      if (done >= next_) // the only test in the common case
        fire(done);
    }

  private:
    void fire(std::size_t done)
    {
      next_ = done + step_;
      // Stops a little short of `to`: the next part of the stage (or its end) goes on.
      (*report_)(std::min(from_ + per_item_ * static_cast<double>(done), to_ - 1e-3 * (to_ - from_)));
    }

    const StageProgress *report_;
    double               from_, to_, per_item_;
    std::size_t          step_, next_;
  };
} // namespace afd
