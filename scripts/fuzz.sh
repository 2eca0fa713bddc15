#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (AddressSanitizer and UndefinedBehaviorSanitizer
# on) in build-fuzz/ and runs each for a fixed number of executions.
#   bash scripts/fuzz.sh            # 2000 runs per target (what CI runs)
#   RUNS=200000 bash scripts/fuzz.sh  # longer, by hand
# Seeds come from examples/ and the external corpus when present; crashes are written
# to build-fuzz/findings/ (turn each into a regression test named after it).
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS="${RUNS:-2000}" # SEED=0: a random seed (the default 1 makes CI reproducible)
JOBS="${JOBS:-$(nproc)}"
bash scripts/install-deps.sh # clang and its sanitizer and fuzzer runtime (libclang-rt-14-dev)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DAFD_FUZZ=ON \
  -DAFD_BUILD_TESTS=OFF -DAFD_BUILD_BENCHMARKS=OFF -DAFD_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build-fuzz -j"$JOBS" --target fuzz_json fuzz_poly fuzz_density fuzz_mesher
mkdir -p build-fuzz/findings build-fuzz/seeds/json build-fuzz/seeds/poly build-fuzz/seeds/density build-fuzz/seeds/mesher
cp examples/*.json build-fuzz/seeds/json/ 2>/dev/null || true
cp examples/*.poly build-fuzz/seeds/poly/ 2>/dev/null || true
cp examples/*.txt examples/*.density build-fuzz/seeds/density/ 2>/dev/null || true
printf '0 0 0.1\n1 0 0.2 2\n0.5 0.5 0.05\n' > build-fuzz/seeds/density/small.txt
printf '\x1f\x08\x00\x00\xff\x00\xff\xff\x00\xff\xff\x40\x40\x80\x40\x80\x80\xfe\x10\x10\xf0\xf0' \
  > build-fuzz/seeds/mesher/square-hole-constraint.bin
status=0
for target in ${TARGETS:-json poly density mesher}; do
  echo "fuzz_$target: $RUNS runs"
  if ! build-fuzz/bin/fuzz_$target -runs="$RUNS" -seed="${SEED:-1}" -max_len=4096 -timeout=20 -rss_limit_mb=2048 \
       -artifact_prefix=build-fuzz/findings/"$target"- build-fuzz/seeds/$target >build-fuzz/fuzz_$target.log 2>&1; then
    echo "fuzz_$target: FINDING (see build-fuzz/fuzz_$target.log and build-fuzz/findings/)"
    tail -30 build-fuzz/fuzz_$target.log
    status=1
  else
    tail -1 build-fuzz/fuzz_$target.log
  fi
done
rm -f /tmp/afd_fuzz_*
exit $status
