#!/usr/bin/env bash
# The sanitizer stage (CI runs it after the README's test command; README "Sanitizers and fuzzers").
#   1. builds gapf into build-asan with clang 14 and
#        -fsanitize=address,undefined,float-cast-overflow
#        -fno-sanitize-recover=undefined,float-cast-overflow
#      plus -fsanitize=fuzzer-no-link (coverage for the fuzz targets of tests/fuzz), at -O1: the
#      target gapf_suite (tests/CMakeLists.txt: the gapf executable, every test executable the
#      stage runs, the fuzz targets), without the test executables labelled slow or benchmark
#      (GAPF_BUILD_SLOW_TESTS=OFF) and without the tools no test starts (the first stage builds them);
#   2. runs the suite there, except the tests labelled "slow" or "benchmark" (the accuracy runs of
#      the bundled model and the end-to-end runs on rendered flights, tests/CMakeLists.txt
#      GAPF_SLOW_TESTS; the first stage runs them), and prints the test count;
#   3. runs each fuzz target for FUZZ_SECONDS (default 20) on a copy of its seed corpus, JOBS
#      targets at a time.
# Options (environment): JOBS (default nproc), FUZZ_SECONDS, SKIP_SUITE=1, SKIP_FUZZ=1.
# A long fuzz run: tests/fuzz/README.md.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bash "$here/install-deps.sh" --sanitize
cd "$root"
jobs="${JOBS:-$(nproc)}"
t0=$(date +%s)

san="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow"
flags="$san -fsanitize=fuzzer-no-link -fno-omit-frame-pointer -O1 -gline-tables-only -Wno-unknown-warning-option"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS_SANITIZE="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$san" -DCMAKE_SHARED_LINKER_FLAGS="$san" \
  -DGAPF_BUILD_BENCHMARKS=OFF -DGAPF_BUILD_SLOW_TESTS=OFF -DGAPF_FUZZ=ON "${launcher[@]}" >/dev/null
cmake --build build-asan -j"$jobs" --target gapf_suite
t1=$(date +%s)
echo "sanitize: build $((t1 - t0)) s"

export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

if [[ "${SKIP_SUITE:-0}" != 1 ]]; then
  (cd build-asan && ctest -LE 'slow|benchmark' --output-on-failure -j"$jobs" --timeout 1800)
  echo "sanitize: suite $(($(date +%s) - t1)) s"
fi

t2=$(date +%s)
if [[ "${SKIP_FUZZ:-0}" != 1 ]]; then
  secs="${FUZZ_SECONDS:-20}"
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  # One fuzz target for $secs on a copy of its seed corpus; its log in $work/<name>.log.
  fuzz_one() {
    local name="$1"
    mkdir -p "$work/$name"
    cp tests/fuzz/corpus/"$name"/* "$work/$name/"
    # -max_len: the seeds reach 28 KB (a path document); -rss_limit_mb: ASan's shadow included.
    build-asan/tests/fuzz/fuzz_"$name" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=4096 -print_final_stats=1 \
      "$work/$name" >"$work/$name.log" 2>&1
  }
  # JOBS targets at a time (each libFuzzer run is one process on one core), reported in order.
  names=()
  for corpus in tests/fuzz/corpus/*/; do names+=("$(basename "$corpus")"); done
  for ((i = 0; i < ${#names[@]}; i += jobs)); do
    pids=()
    for name in "${names[@]:i:jobs}"; do
      fuzz_one "$name" &
      pids+=($!)
    done
    k=0
    for name in "${names[@]:i:jobs}"; do
      if ! wait "${pids[k]}"; then
        kill "${pids[@]}" 2>/dev/null || true
        tail -n 60 "$work/$name.log"
        echo "sanitize: fuzz target $name FAILED (crash input in $(pwd))" >&2
        exit 1
      fi
      k=$((k + 1))
      echo "sanitize: fuzz $name: $(grep -m1 'stat::number_of_executed_units' "$work/$name.log" | awk '{print $2}') executions in $secs s, no crash"
    done
  done
  echo "sanitize: fuzz $(($(date +%s) - t2)) s"
fi
echo "sanitize: total $(($(date +%s) - t0)) s"
