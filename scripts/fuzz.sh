#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Builds the libFuzzer targets with clang (AddressSanitizer and UndefinedBehaviorSanitizer
# on) in build-fuzz/ and runs each for a fixed number of executions.
#   bash scripts/fuzz.sh            # 20000 runs per target (what CI runs: about 25 s of runs)
#   RUNS=1000000 SEED=0 nice -n 19 bash scripts/fuzz.sh  # longer, random seed, by hand
#   TARGETS=mesher BUILD=build-mine bash scripts/fuzz.sh  # one target, another build directory
#   SANITIZERS=undefined BUILD=build-fuzz-ub ...          # no ASan: ~5x faster for long runs
# Seeds come from examples/ and the external corpus when present; crashes are written
# to $BUILD/findings/ (turn each into a regression test named after it).
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS="${RUNS:-20000}" # SEED=0: a random seed (the default 1 makes CI reproducible)
JOBS="${JOBS:-$(nproc)}"
BUILD="${BUILD:-build-fuzz}"
bash scripts/install-deps.sh # clang and its sanitizer and fuzzer runtime (libclang-rt-14-dev)
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DAFD_FUZZ=ON \
  -DAFD_FUZZ_SANITIZERS="${SANITIZERS:-address,undefined}" \
  -DAFD_BUILD_TESTS=OFF -DAFD_BUILD_BENCHMARKS=OFF -DAFD_BUILD_EXAMPLES=OFF >/dev/null
targets="${TARGETS:-json poly dxf density mesher}"
cmake --build "$BUILD" -j"$JOBS" --target $(for t in $targets; do printf 'fuzz_%s ' "$t"; done)
mkdir -p "$BUILD"/findings "$BUILD"/seeds/json "$BUILD"/seeds/poly "$BUILD"/seeds/dxf "$BUILD"/seeds/density \
  "$BUILD"/seeds/mesher
cp examples/*.json "$BUILD"/seeds/json/ 2>/dev/null || true
cp examples/*.poly "$BUILD"/seeds/poly/ 2>/dev/null || true
# DXF: small drawings (ENTITIES only), each with its side file after a NUL byte
# (tests/fuzz/dxf_seeds/make_seeds.py writes them with python3-ezdxf).
cp tests/fuzz/dxf_seeds/*.bin "$BUILD"/seeds/dxf/
cp examples/*.txt examples/*.density "$BUILD"/seeds/density/ 2>/dev/null || true
printf '0 0 0.1\n1 0 0.2 2\n0.5 0.5 0.05\n' > "$BUILD"/seeds/density/small.txt
printf '\x1f\x08\x00\x00\xff\x00\xff\xff\x00\xff\xff\x40\x40\x80\x40\x80\x80\xfe\x10\x10\xf0\xf0' \
  > "$BUILD"/seeds/mesher/square-hole-constraint.bin
# A square with a constraint circle, its horizontal diameter and a hole seed on each
# side of it (the diameter then lies in no meshed part).
printf '\x1f\x08\x00\x00\xfa\x00\xfa\xfa\x00\xfa\xfc\x80\x80\xf0\xfe\x43\x80\xbd\x80\xfd\x80\xa0\xfd\x80\x60' \
  > "$BUILD"/seeds/mesher/circle-diameter-two-holes.bin
# The inputs fuzz_mesher found (each a regression test in tests/test_validate.cpp or
# tests/test_mesher.cpp)
# start every run, so a change that brings one back fails at once.
for f in tests/fuzz/regressions/mesher-*; do
  [ -e "$f" ] && cp "$f" "$BUILD"/seeds/mesher/
done
status=0
for target in $targets; do
  echo "fuzz_$target: $RUNS runs"
  if ! "$BUILD"/bin/fuzz_$target -runs="$RUNS" -seed="${SEED:-1}" -max_len=4096 -timeout=20 -rss_limit_mb=2048 \
       -artifact_prefix="$BUILD"/findings/"$target"- "$BUILD"/seeds/$target >"$BUILD"/fuzz_$target.log 2>&1; then
    echo "fuzz_$target: FINDING (see $BUILD/fuzz_$target.log and $BUILD/findings/)"
    tail -30 "$BUILD"/fuzz_$target.log
    status=1
  else
    tail -1 "$BUILD"/fuzz_$target.log
  fi
done
rm -f /tmp/afd_fuzz_*
exit $status
