#!/usr/bin/env bash
# Configures (once) and builds the project in ./build with both cores.
# Usage: launch_scripts/build.sh [extra cmake -D options...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RDV_BUILD_DIR:-$root/build}"
if [ ! -f "$build/CMakeCache.txt" ] || [ $# -gt 0 ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${RDV_BUILD_TYPE:-Release}" "$@"
fi
cmake --build "$build" -j "$(nproc)"
