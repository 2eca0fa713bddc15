#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Builds the library, the CLI and the test suite with AddressSanitizer and
# UndefinedBehaviorSanitizer (AFD_SANITIZE=ON) in build-asan/ and runs the tests.
#   bash scripts/sanitize.sh               # the whole suite
#   FILTER='Validate*:Corpus*' bash scripts/sanitize.sh   # a part of it
#   BUILD=build-mine bash scripts/sanitize.sh             # another build directory
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
BUILD="${BUILD:-build-asan}"
# The core only: the deal.II bridge is left out (AFD_WITH_DEALII=OFF), whatever the
# main build does.
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAFD_SANITIZE=ON -DAFD_WITH_DEALII=OFF \
  -DAFD_BUILD_BENCHMARKS=OFF -DAFD_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$BUILD" -j"$JOBS" --target afd_tests afdmesh
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
"$BUILD"/bin/afd_tests --gtest_filter="${FILTER:-*}" --gtest_brief=1
