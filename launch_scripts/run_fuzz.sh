#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) in build-fuzz/ with clang + ASan + UBSan and runs
# each for a bounded time from its seed corpus (tests/fuzz/corpus/<target>/).
# Fails on any crash, leak, timeout or out-of-memory; the reproducer is left in
# build-fuzz/fuzz-out/<target>/ (add it to the corpus with its fix).
# Usage: launch_scripts/run_fuzz.sh [seconds per target (default 60)] [target ...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RDV_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${1:-60}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(fuzz_scenario fuzz_policy fuzz_decide fuzz_planner_conversions fuzz_uav_conversions fuzz_ugv_conversions)
fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# A failed configure leaves CMakeCache.txt but no build system: configure again then.
if [ ! -f "$build/Makefile" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DRDV_FUZZ=ON \
    -DRDV_BUILD_TESTS=OFF -DRDV_BUILD_BENCH=OFF "${launcher[@]}"
fi
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
summary=()
for t in "${targets[@]}"; do
  out="$build/fuzz-out/$t"
  work="$build/fuzz-corpus/$t"  # the seed corpus plus what this run finds (the repository's stays as is)
  rm -rf "$out"
  mkdir -p "$out" "$work"
  log="$out/fuzz.log"
  echo "run_fuzz: $t for ${seconds} s"
  # -timeout: one input longer than 10 s is a hang; -rss_limit_mb: past 2 GB is an OOM; both fail.
  if ! "$build/tests/fuzz/$t" "$work" "$root/tests/fuzz/corpus/$t" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 -artifact_prefix="$out/" >"$log" 2>&1; then
    echo "run_fuzz: $t FAILED; reproducer and log in $out/"
    grep -E "ERROR|SUMMARY|Test unit written|==[0-9]+==" "$log" | head -20 || true
    status=1
  fi
  execs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' || echo 0)
  rate=$(grep -Eo 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -Eo '[0-9]+$' || echo 0)
  cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)
  summary+=("$(printf '%-26s %10s execs %8s execs/s   %s' "$t" "$execs" "$rate" "$cov")")
done
echo "run_fuzz: summary (${seconds} s each)"
printf '  %s\n' "${summary[@]}"
exit $status
