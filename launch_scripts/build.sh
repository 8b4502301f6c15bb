#!/usr/bin/env bash
# Configures (once, and again after a configure that failed) and builds the project in ./build
# with both cores.
# Usage: launch_scripts/build.sh [--target T ...] [extra cmake -D options...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RDV_BUILD_DIR:-$root/build}"
targets=()
options=()
while [ $# -gt 0 ]; do
  case "$1" in
    --target) [ $# -ge 2 ] || { echo "build.sh: --target needs a name" >&2; exit 2; }; targets+=(--target "$2"); shift 2 ;;
    *) options+=("$1"); shift ;;
  esac
done
# A failed configure leaves CMakeCache.txt but no build system: configure again then, and
# whenever a -DNAME=VALUE option differs from the cache.
configure=0
{ [ -f "$build/Makefile" ] || [ -f "$build/build.ninja" ]; } || configure=1
for o in ${options[@]+"${options[@]}"}; do
  case "$o" in
    -D*=*) kv="${o#-D}"; grep -q "^${kv%%=*}:[A-Z]*=${kv#*=}\$" "$build/CMakeCache.txt" 2>/dev/null || configure=1 ;;
    *) configure=1 ;;
  esac
done
if [ "$configure" = 1 ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${RDV_BUILD_TYPE:-Release}" ${options[@]+"${options[@]}"}
fi
cmake --build "$build" -j "$(nproc)" "${targets[@]}"
