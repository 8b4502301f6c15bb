#!/usr/bin/env bash
# The README's main command: install, build, then plan the default scenario.
# Usage: launch_scripts/run_mission.sh [--scenario F] [--delta D] [--seed S] [--time-scale X] [--out DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scenario="$root/scenarios/isr_paper.json"
delta=""
seed=1
time_scale=0
out="$root/out/mission"
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --delta) delta="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --time-scale) time_scale="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) echo "run_mission: unknown argument $1" >&2; exit 2 ;;
  esac
done
./launch_scripts/setup.sh
./launch_scripts/build.sh
plan="${RDV_BUILD_DIR:-$root/build}/planner/cli/rdv_plan"
mkdir -p "$out"
args=(--scenario "$scenario")
[ -n "$delta" ] && args+=(--delta "$delta")
"$plan" solve "${args[@]}" --out "$out/policy.json"
echo "run_mission: policy in $out/policy.json (seed $seed, time scale $time_scale)"
