#!/usr/bin/env bash
# One command for a fresh machine: install dependencies, build, run every test through ctest.
# Extra arguments go to ctest (e.g. -L unit, -R planner).
# A test that fails is run once more (--repeat until-pass:2; both runs are in the output): two
# multi-process DDS tests failed once each on the 2-core CI machine under the full parallel run
# and passed on every re-run (the closing note of 2026-12-21 names them); a real failure fails twice.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
./launch_scripts/setup.sh
./launch_scripts/build.sh
ctest --test-dir "${RDV_BUILD_DIR:-$root/build}" --output-on-failure -j "$(nproc)" --timeout 600 --repeat until-pass:2 "$@"
