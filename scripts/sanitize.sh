#!/usr/bin/env bash
# Builds the library, the CLI and the test suite with AddressSanitizer and
# UndefinedBehaviorSanitizer (AFD_SANITIZE=ON) in build-asan/ and runs the tests.
#   bash scripts/sanitize.sh               # the whole suite
#   FILTER='Validate*:Corpus*' bash scripts/sanitize.sh   # a part of it
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAFD_SANITIZE=ON \
  -DAFD_BUILD_BENCHMARKS=OFF -DAFD_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build-asan -j"$JOBS" --target afd_tests afdmesh
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
build-asan/bin/afd_tests --gtest_filter="${FILTER:-*}" --gtest_brief=1
