// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file rules.h
/// Option checks for the command-line programs (afdmesh, the examples, the
/// benchmarks) that state their rule as a person would: "--h: must be > 0 (got -1)",
/// where CLI11's own range validators print the whole range, up to the largest double.
/// Header-only and not installed: the programs link the `afd::cli_rules` interface
/// target.
#pragma once

#include <CLI/CLI.hpp>

#include <cctype>
#include <cmath>
#include <optional>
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

  /// An amount of memory: a whole number of bytes, or a number with K, M, G or T
  /// (powers of 1024, "B" or "iB" after it allowed): "8G", "1.5GiB", "500M", "0".
  /// Nothing for anything else (negative, not a number, an unknown unit, too large).
  inline std::optional<std::size_t> parse_memory_size(const std::string &text)
  {
    std::size_t end = 0;
    while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.'))
      ++end;
    double value = 0;
    if (end == 0 || !CLI::detail::lexical_cast(text.substr(0, end), value))
      return std::nullopt;
    std::string unit;
    for (char c : text.substr(end))
      unit += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    double factor = 1;
    if (!unit.empty() && unit != "B")
      {
        const std::string prefixes = "KMGT";
        const auto        k        = prefixes.find(unit[0]);
        if (k == std::string::npos || !(unit.size() == 1 || unit.substr(1) == "B" || unit.substr(1) == "IB"))
          return std::nullopt;
        factor = std::pow(1024.0, static_cast<double>(k + 1));
      }
    const double bytes = value * factor;
    if (!(bytes < 1.8e19) || (unit.empty() && value != std::floor(value)))
      return std::nullopt;
    return static_cast<std::size_t>(bytes);
  }

  /// The rule of parse_memory_size, stated as the other rules are.
  inline CLI::Validator memory_size()
  {
    return CLI::Validator(
        [](std::string &text) -> std::string {
          return parse_memory_size(text)
                     ? std::string()
                     : "must be a whole number of bytes >= 0 or a number with K, M, G or T "
                       "(powers of 1024), e.g. 8G (got " +
                           text + ")";
        },
        "BYTES|8G");
  }

  /// "must be > 0": the rule of every length, size and factor.
  inline CLI::Validator positive_number()
  {
    return must_be<double>("> 0", [](double x) { return x > 0.0; });
  }
} // namespace afd
