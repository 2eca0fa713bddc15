// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file rules.h
/// Option checks for the command-line programs (afdmesh, the examples, the
/// benchmarks) that state their rule as a person would: "--h: must be > 0 (got -1)",
/// where CLI11's own range validators print the whole range, up to the largest double.
/// Header-only and not installed: the programs link the `afd::cli_rules` interface
/// target.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <string>
#include <type_traits>

namespace afd
{
  /// A check that states its rule as a person would: "--h: must be > 0 (got -1)"
  /// (CLI11 prefixes the option's name). The text is converted as CLI11 converts
  /// it for a `T`; unsigned options refuse a minus sign (CLI11 would wrap it).
  template <typename T, typename Rule> CLI::Validator must_be(const std::string &rule, Rule ok)
  {
    const std::string kind = std::is_integral_v<T> ? "a whole number " : "a number ";
    return CLI::Validator(
        [rule, ok, kind](std::string &text) -> std::string {
          T          value{};
          const bool negative = std::is_unsigned_v<T> && text.find('-') != std::string::npos;
          if (negative || !CLI::detail::lexical_cast(text, value))
            return "must be " + kind + rule + " (got " + text + ")";
          if constexpr (std::is_floating_point_v<T>)
            if (!std::isfinite(value))
              return "must be a finite number " + rule + " (got " + text + ")";
          return ok(value) ? std::string() : "must be " + rule + " (got " + text + ")";
        },
        rule);
  }

  /// "must be > 0": the rule of every length, size and factor.
  inline CLI::Validator positive_number()
  {
    return must_be<double>("> 0", [](double x) { return x > 0.0; });
  }
} // namespace afd
