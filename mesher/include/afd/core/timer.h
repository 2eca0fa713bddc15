// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file timer.h
/// Wall-clock time of the stages, as the pipeline, the bridge, the examples and the
/// benchmarks report it.
#pragma once

#include <chrono>

namespace afd
{
  using Clock = std::chrono::steady_clock;

  /// Seconds from t0 to now, on the steady clock.
  inline double seconds_since(Clock::time_point t0)
  {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }
} // namespace afd
