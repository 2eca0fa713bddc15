// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file huge_pages.h
/// Large work arrays backed by transparent huge pages where the system offers them.
///
/// The first touch of fresh memory costs a page fault per 4 KiB page, which is dear on
/// virtual machines (the README's Quadrilaterals section has the figures). Linux gives
/// an anonymous range 2 MiB pages when asked with madvise(MADV_HUGEPAGE), which its
/// default transparent huge page setting ("madvise") honours: a 512th of the faults.
/// Elsewhere (or with huge pages off, -DAFD_NO_HUGE_PAGES) these calls only reserve.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace afd::detail
{
  /// Asks for huge pages on the whole 2 MiB pages inside [p, p + bytes); memory already
  /// touched keeps its pages. A no-op for ranges under 4 MiB and off Linux.
  inline void advise_huge_pages(void *p, std::size_t bytes)
  {
#if defined(__linux__) && defined(MADV_HUGEPAGE) && !defined(AFD_NO_HUGE_PAGES)
    constexpr std::uintptr_t huge = std::uintptr_t(1) << 21;
    if (p == nullptr || bytes < 2 * huge)
      return;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1);
    const std::uintptr_t end   = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(huge - 1);
    if (end > begin)
      madvise(reinterpret_cast<void *>(begin), end - begin,
              MADV_HUGEPAGE); // advice only: failure is harmless
#else
    (void)p;
    (void)bytes;
#endif
  }

  /// v.reserve(n), the new storage advised huge before anything touches it.
  template <class T> void reserve_huge(std::vector<T> &v, std::size_t n)
  {
    if (v.capacity() >= n)
      return;
    // Fresh storage, advised before the old elements are copied in (copying first
    // would touch their pages at 4 KiB).
    std::vector<T> fresh;
    fresh.reserve(n);
    advise_huge_pages(fresh.data(), fresh.capacity() * sizeof(T));
    fresh.insert(fresh.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
    v.swap(fresh);
  }

  /// v.assign(n, value) into storage advised huge (fresh if it must grow).
  template <class T> void assign_huge(std::vector<T> &v, std::size_t n, const T &value)
  {
    if (v.capacity() < n)
      {
        std::vector<T>().swap(v);
        reserve_huge(v, n);
      }
    v.assign(n, value);
  }
} // namespace afd::detail
