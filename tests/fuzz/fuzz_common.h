// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file fuzz_common.h
/// Shared by the libFuzzer targets: the contract they check is that afdmesh either
/// succeeds or throws an afd::Error (a typed, located message); any other exception,
/// crash, sanitizer report or mesh failing the invariant checker is a finding.
#pragma once

#include <afd/core/errors.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace afd::fuzz
{
  /// Writes the input to a file of this process (the file readers take paths).
  inline std::string write_temp(const std::uint8_t *data, std::size_t size, const char *extension)
  {
    const std::string path = "/tmp/afd_fuzz_" + std::to_string(getpid()) + extension;
    std::ofstream     out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
    return path;
  }

  /// A finding that is not a crash by itself (e.g. an invalid mesh): report and abort
  /// so libFuzzer keeps the input.
  [[noreturn]] inline void fail(const std::string &what)
  {
    std::fprintf(stderr, "afd fuzz finding: %s\n", what.c_str());
    std::abort();
  }
} // namespace afd::fuzz
