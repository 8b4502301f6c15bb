#!/usr/bin/env bash
# One command for a fresh machine: install dependencies, build, run every test through ctest.
# Extra arguments go to ctest (e.g. -L unit, -R planner).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
./launch_scripts/setup.sh
./launch_scripts/build.sh
ctest --test-dir "${RDV_BUILD_DIR:-$root/build}" --output-on-failure -j "$(nproc)" --timeout 600 "$@"
