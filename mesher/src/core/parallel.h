// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file parallel.h
/// Private to the mesher: a loop over independent tasks on std::thread, for the parts
/// of a decomposed domain and the chunks of the global stages (quality, the join).
/// Not installed.
///
/// Results must not depend on the thread count: callers give every task its own output
/// and combine them in task order; tasks are fixed by the problem (a part, a chunk of
/// fixed size), never by the number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace afd::detail
{
  /// The threads a stage may use: `requested` (0 = every core), at least 1.
  inline unsigned thread_count(unsigned requested)
  {
    const unsigned n = requested != 0 ? requested : std::thread::hardware_concurrency();
    return std::max(1u, n);
  }

  /// Calls task(k) for k = 0 .. n − 1 on up to `threads` threads (the caller's among
  /// them), each k once. The first exception in task order is rethrown after all tasks
  /// have run.
  template <class Task> void parallel_for(std::size_t n, unsigned threads, const Task &task)
  {
    if (threads <= 1 || n <= 1)
      {
        for (std::size_t k = 0; k < n; ++k)
          task(k);
        return;
      }
    std::vector<std::exception_ptr> errors(n);
    std::atomic<std::size_t>        next{0};
    const auto                      work = [&] {
      for (std::size_t k; (k = next++) < n;)
        try
          {
            task(k);
          }
        catch (...)
          {
            errors[k] = std::current_exception();
          }
    };
    std::vector<std::thread> pool;
    const std::size_t        extra = std::min<std::size_t>(threads, n) - 1;
    for (std::size_t i = 0; i < extra; ++i)
      pool.emplace_back(work);
    work();
    for (std::thread &t : pool)
      t.join();
    for (const std::exception_ptr &e : errors)
      if (e)
        std::rethrow_exception(e);
  }
} // namespace afd::detail
