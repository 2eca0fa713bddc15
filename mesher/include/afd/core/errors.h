// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
/// @file errors.h
/// Typed errors. Bad user input raises an InputError (or a subclass) that carries
/// what and where: file and line, loop and segment ids, coordinates. Internal
/// invariants are debug-only asserts (AFD_ASSERT); run-time conditions that do not
/// come from the input (exhausted budgets) raise a BudgetError.
#pragma once

#include <afd/core/types.h>

#include <cassert>
#include <optional>
#include <stdexcept>
#include <string>

namespace afd
{
  /// "(x, y)" with 17 significant digits, so a reported point can be typed back in
  /// exactly; the one formatter of points in messages.
  std::string format_point(Point p);

  /// Where in the input something is. Every field is optional; what() prints
  /// the ones that are set.
  struct Location
  {
    std::string          file;
    int                  line    = -1; ///< 1-based line in `file`
    int                  loop    = -1; ///< loop index as given in the input (0-based)
    int                  segment = -1; ///< segment index (within its loop when `loop` is set)
    int                  vertex  = -1; ///< vertex index as given in the input (0-based)
    std::optional<Point> where;        ///< coordinates of the offending item

    /// "file.json:12: loop 3, segment 7 at (1.5, 2)" (only the known parts).
    std::string to_string() const;
  };

  /// Base of every error afdmesh throws on purpose.
  class Error : public std::runtime_error
  {
  public:
    explicit Error(const std::string &message);
  };

  /// The input is wrong; the message says what and where and how to fix it.
  class InputError : public Error
  {
  public:
    InputError(const std::string &message, Location location = {});
    const Location &location() const { return location_; }
    /// The message without the location prefix.
    const std::string &reason() const { return reason_; }

  private:
    Location    location_;
    std::string reason_;
  };

  /// Malformed file: syntax, wrong counts, unknown keys, bad numbers.
  class ParseError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// A loop that does not close, or has fewer than three distinct vertices.
  class UnclosedLoopError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// Two input segments cross or overlap (in their interiors).
  class IntersectionError : public InputError
  {
  public:
    IntersectionError(const std::string &message, Location location, int other_segment, Point crossing);
    int   other_segment() const { return other_segment_; }
    Point crossing() const { return crossing_; }

  private:
    int   other_segment_;
    Point crossing_;
  };

  /// A hole (loop or seed) that lies outside every outer loop.
  class HoleOutsideError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// Two input points coincide (or nearly) and merging was not requested.
  class DuplicatePointError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// NaN or infinite coordinates or sizes.
  class NonFiniteError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// Zero, negative or non-finite h, bad clamps, bad density points.
  class SizeFieldError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// Bad option values or combinations (CLI or JSON "options").
  class OptionError : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// A caller's code broke the library's contract: a callback returned arrays of the
  /// wrong size, a field of another mesh was passed, ... — a bug in the calling program,
  /// not in its input files.
  class ContractError : public Error
  {
  public:
    using Error::Error;
  };

  /// An iteration or element budget ran out: the input asks for more work than allowed.
  class BudgetError : public Error
  {
  public:
    using Error::Error;
  };
} // namespace afd

/// Internal invariant, checked in debug builds only.
#define AFD_ASSERT(cond) assert(cond)
