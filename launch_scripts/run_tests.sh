#!/usr/bin/env bash
# One command for a fresh machine: install dependencies (the tests' too), build everything, run
# every test through ctest, each once: a test that fails fails the run (no retry).
# Extra arguments go to ctest (e.g. -L unit, -R planner).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
./launch_scripts/setup.sh --tests
./launch_scripts/build.sh -DRDV_BUILD_TESTS=ON -DRDV_BUILD_BENCH=ON
ctest --test-dir "${RDV_BUILD_DIR:-$root/build}" --output-on-failure -j "$(nproc)" --timeout 600 "$@"
