#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan; -O1 measured no
# faster to compile here than RelWithDebInfo) into build-fuzz and
# runs each for FUZZ_SECONDS (default 45) from its seed corpus in fuzz/corpus,
# with a fixed FUZZ_SEED (default 1) so a run repeats the same inputs: CI's
# shorter run is a prefix of a longer one made before committing.
# A crash, sanitizer report, leak, timeout or non-advpr exception fails the
# script; the input that caused it is left in build-fuzz/findings/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-45}
seed=${FUZZ_SEED:-1}
source scripts/compiler-cache.sh
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DADVPR_FUZZ=ON "${launcher[@]}" >/dev/null
cmake --build build-fuzz -j"$(nproc)" >/dev/null
mkdir -p build-fuzz/findings
targets=(manifest npy feature_csv positions_csv part model db_record)
# One target per core at a time (each fuzzer is one process): same inputs per
# target as running them one after another, in less wall time.
fuzz_one() {  # TARGET: runs it, leaves its status in build-fuzz/fuzz_TARGET.status
  local target=$1 corpus=build-fuzz/corpus/$1 status=0
  rm -rf "$corpus"; mkdir -p "$corpus"
  cp fuzz/corpus/$target/* "$corpus/"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    build-fuzz/bin/fuzz_$target "$corpus" -max_total_time="$seconds" -seed="$seed" -timeout=10 -rss_limit_mb=2048 \
    -max_len=8192 -artifact_prefix=build-fuzz/findings/$target- -print_final_stats=1 2>build-fuzz/fuzz_$target.log \
    || status=$?
  echo "$status" >build-fuzz/fuzz_$target.status
}
rm -f build-fuzz/fuzz_*.status
cores=$(nproc)
running=0
for target in "${targets[@]}"; do
  echo "fuzz_$target: ${seconds} s"
  fuzz_one "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$cores" ]; then wait -n || true; running=$((running - 1)); fi
done
wait
passed=0
for target in "${targets[@]}"; do
  if [ "$(cat build-fuzz/fuzz_$target.status 2>/dev/null || echo missing)" != 0 ]; then
    echo "fuzz_$target: FINDING (log: build-fuzz/fuzz_$target.log)"; tail -40 build-fuzz/fuzz_$target.log; exit 1
  fi
  echo "fuzz_$target: $(grep -E "^stat::number_of_executed_units" build-fuzz/fuzz_$target.log || true)"
  passed=$((passed + 1))
done
echo "fuzzing: no findings"
echo "fuzz: ${passed} passed, 0 failed"
