#!/usr/bin/env bash
# The measurement of docs/evaluation.md, "Learning the energy model": rdv_plan evaluate with
# --learn-energy off, on (and conservative with LEARN_MODES) under the energy biases of issue 21,
# one table row per (scenario, delta, disturbance, mode).
# Usage: launch_scripts/learning_grid.sh [OUT_DIR]
#   SCENARIOS="isr_paper isr_paper_short" DELTAS="0.01 0.1 0.2" TRIALS=5000 THREADS=2
#   BIASES="none uav_energy_bias:0.95 ... uav_energy_bias_from:5:1.04" LEARN_MODES="off on"
# The full grid is about 2 h on 2 free cores (a learning run of 5000 isr_paper trials is 3-4 min,
# an unlearned one 10 s); give a bounded part with the variables above. Runs under nice.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
plan="${RDV_PLAN:-$root/build/bin/rdv_plan}"
out="${1:-$root/build/learning_grid}"
scenarios="${SCENARIOS:-isr_paper isr_paper_short}"
deltas="${DELTAS:-0.01 0.1 0.2}"
trials="${TRIALS:-5000}"
threads="${THREADS:-2}"
biases="${BIASES:-none uav_energy_bias:0.95 uav_energy_bias:0.98 uav_energy_bias:1.02 uav_energy_bias:1.04 uav_energy_bias:1.06 uav_energy_bias_from:5:1.04}"
modes="${LEARN_MODES:-off on}"
mkdir -p "$out"
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(uptime | sed 's/.*load average/load average/'), trials $trials, threads $threads"
echo "| scenario | delta | disturbance | learning | failure rate [95 % Wilson] | above delta | success time [s] | learning replans | final estimate |"
echo "|---|---|---|---|---|---|---|---|---|"
for sc in $scenarios; do
  for d in $deltas; do
    policy="$out/${sc}_${d}.json"
    [ -f "$policy" ] || nice -n 10 "$plan" solve --scenario "$root/scenarios/$sc.json" --delta "$d" --out "$policy" > /dev/null
    for b in $biases; do
      dist=()
      [ "$b" = none ] || dist=(--disturbance "$b")
      for m in $modes; do
        j="$out/${sc}_${d}_${b//:/_}_$m.json"
        nice -n 10 "$plan" evaluate --policy "$policy" --trials "$trials" --threads "$threads" --seed 1 \
          ${dist[@]+"${dist[@]}"} --learn-energy "$m" --json > "$j"
        python3 - "$j" "$sc" "$d" "$b" "$m" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); sc, d, b, m = sys.argv[2:6]
lo, hi = j["failure_rate_ci95"]
learn = (j.get("replanning") or {}).get("learning")
print(f"| {sc} | {d} | {b} | {m} | {j['failure_rate']:.4f} [{lo:.4f}, {hi:.4f}] | {'yes' if lo > float(d) else 'no'} | "
      f"{j['avg_time_success_s']:.1f} | {learn['learning_replans'] if learn else '-'} | "
      f"{'%.4f' % learn['energy_mean_avg'] if learn else '-'} |", flush=True)
PY
      done
    done
  done
done
