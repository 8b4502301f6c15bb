#!/usr/bin/env bash
# Discovery benchmark: N teams of a scenario (a single pair: planner + UAV + UGV, 3 N processes; a
# fleet, docs/distributed.md "Fleets": the planner and one agent per vehicle, e.g. 6 N for
# isr_fleet_3x2) on ONE DDS domain on this machine, with simple discovery (the loopback transport's
# unicast probing of --max-initial-peers participant ids) or through a Fast DDS Discovery Server
# (fast-discovery-server on 127.0.0.1, every process its client). Per process: CPU time (user +
# system) and peak RSS from GNU time (the server's from /proc before it is stopped); per team: discovery time, from the start of the team's
# processes to its planner's "mission running" line (every peer endpoint matched), and from its
# planner's announcement (its "waiting for the UAV and UGV agents" line: after a fleet's joint
# planning, which the first figure includes) to that line.
#
# Usage: launch_scripts/bench_discovery.sh [--teams N] [--runs R] [--discovery simple|server]
#                                          [--max-initial-peers M] [--scenario F] [--secure]
#                                          [--timeout S] [--out DIR]
#   --teams N (default 1), --runs R (default 3), --discovery (default simple),
#   --max-initial-peers M: simple discovery's probed ids (default: N x the team's processes + 2, what
#   N teams need),
#   --scenario F (default scenarios/isr_paper.json), --secure: DDS-Security (one credentials
#   folder per team, launch_scripts/make_credentials.sh); default insecure.
#   --timeout S: wall-clock limit of one run (default 300 s); processes still running are killed
#   and the run counts as failed.
# Needs the programs built (build/bin or $RDV_BUILD_DIR/bin) and, for --discovery server,
# fastdds-tools (launch_scripts/setup.sh --discovery-server).
# Prints one line per run and then the medians over the runs (of the per-run medians over the
# teams / processes). Raw figures: DIR/runs.csv (one line per process). Exit 0 when every team of
# every run reached "mission running" and completed; 1 otherwise.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RDV_BUILD_DIR:-$root/build}"
teams=1
runs=3
discovery=simple
mip=""
scenario="$root/scenarios/isr_paper.json"
secure=0
timeout=300
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --teams) teams="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --discovery) discovery="$2"; shift 2 ;;
    --max-initial-peers) mip="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --secure) secure=1; shift ;;
    --timeout) timeout="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "bench_discovery: unknown argument $1" >&2; exit 2 ;;
  esac
done
for v in teams runs timeout; do
  case "${!v}" in ''|*[!0-9]*|0) echo "bench_discovery: --${v} must be a positive integer, got ${!v}" >&2; exit 2 ;; esac
done
case "$discovery" in simple|server) ;; *) echo "bench_discovery: --discovery must be simple or server, got $discovery" >&2; exit 2 ;; esac
[ -f "$scenario" ] || { echo "bench_discovery: --scenario $scenario: no such file" >&2; exit 2; }
scenario="$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")"
for b in rdv_plan rdv_planner rdv_uav_agent rdv_ugv_agent; do
  [ -x "$build/bin/$b" ] || { echo "bench_discovery: $build/bin/$b missing (launch_scripts/build.sh)" >&2; exit 1; }
done
# The team's vehicles: a fleet's by id (rdv_plan validate lists them), a single pair's UAV and UGV.
source "$root/launch_scripts/fleet_vehicles.sh"
fleet_vehicles "$build/bin/rdv_plan" "$scenario" || exit 1
per_team=$((1 + ${#uav_ids[@]} + ${#ugv_ids[@]}))
[ -n "$mip" ] || mip=$((per_team * teams + 2))
[ -x /usr/bin/time ] || { echo "bench_discovery: /usr/bin/time (GNU time, Debian package time) is missing" >&2; exit 1; }
server_bin=""
if [ "$discovery" = server ]; then
  server_bin="$(command -v fast-discovery-server || true)"
  [ -n "$server_bin" ] || { echo "bench_discovery: fast-discovery-server missing (launch_scripts/setup.sh --discovery-server)" >&2; exit 1; }
fi
[ -n "$out" ] || out="$root/out/bench_discovery/${discovery}-${teams}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
csv="$out/runs.csv"
echo "run,team,role,discovery,teams,max_initial_peers,start_to_running_s,cpu_s,max_rss_kb,exit,outcome,announce_to_running_s" > "$csv"

port_in_use() { ss -Huan 2>/dev/null | awk '{print $4}' | grep -q ":$1\$"; }
free_domain() {
  local d
  for _ in $(seq 1 100); do
    d=$(( (RANDOM % 200) + 1 ))
    port_in_use $((7400 + 250 * d + 10)) || { echo "$d"; return 0; }
  done
  return 1
}

policy_args=()  # a fleet's planner plans it itself
if [ "$fleet" = 0 ]; then
  policy="$out/policy.json"
  [ -f "$policy" ] || "$build/bin/rdv_plan" solve --scenario "$scenario" --out "$policy" > "$out/solve.log"
  policy_args=(--policy "$policy")
fi

group_pids=()
ds_pid=""
cleanup() {
  for p in "${group_pids[@]:-}"; do [ -n "$p" ] && kill -KILL -- "-$p" 2>/dev/null || true; done
  [ -n "$ds_pid" ] && kill -KILL -- "-$ds_pid" 2>/dev/null || true
}
trap cleanup EXIT
trap 'echo "bench_discovery: interrupted" >&2; exit 130' INT TERM

# stamp FILE: copies stdin to FILE, each line prefixed with the wall time it arrived at
# ($EPOCHREALTIME: no process per line).
stamp() { while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done > "$1"; }

median() { sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) { print "nan"; exit } if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

ok=1
echo "bench_discovery: $teams team(s) of $(basename "$scenario") ($per_team processes each), $discovery discovery$([ "$discovery" = simple ] && echo " (--max-initial-peers $mip)"), $([ "$secure" = 1 ] && echo secure || echo insecure), $runs run(s); load: $(uptime | sed 's/.*load average/load average/')"
for r in $(seq 1 "$runs"); do
  rd="$out/run$r"
  rm -rf "$rd"
  mkdir -p "$rd"
  domain="$(free_domain)" || { echo "bench_discovery: no free DDS domain" >&2; exit 1; }
  ds_args=()
  if [ "$discovery" = server ]; then
    ds_port=""
    for _ in $(seq 1 20); do
      p=$(( 20000 + RANDOM % 20000 ))
      port_in_use "$p" && continue
      setsid "$server_bin" -i 0 -l 127.0.0.1 -p "$p" > "$rd/discovery_server.log" 2>&1 &
      ds_pid=$!
      for _ in $(seq 1 200); do grep -q 'Server is running' "$rd/discovery_server.log" && break; kill -0 "$ds_pid" 2>/dev/null || break; sleep 0.05; done
      if kill -0 "$ds_pid" 2>/dev/null && grep -q 'Server is running' "$rd/discovery_server.log"; then ds_port=$p; break; fi
      wait "$ds_pid" 2>/dev/null || true
      ds_pid=""
    done
    [ -n "$ds_port" ] || { echo "bench_discovery: the discovery server did not start ($rd/discovery_server.log)" >&2; exit 1; }
    ds_args=(--discovery-server "127.0.0.1:$ds_port")
  else
    ds_args=(--max-initial-peers "$mip")
  fi
  group_pids=()
  declare -A t_start=()
  for t in $(seq 1 "$teams"); do
    team="bench$$r${r}t$t"
    td="$rd/t$t"
    mkdir -p "$td/state"
    sec=()
    if [ "$secure" = 1 ]; then
      ids=()
      [ "$fleet" = 1 ] && ids=(--uavs "${uav_ids[*]}" --ugvs "${ugv_ids[*]}")
      "$root/launch_scripts/make_credentials.sh" --out "$td/credentials" --team "$team" --days 1 ${ids[@]+"${ids[@]}"} > /dev/null
      sec=(--security "$td/credentials")
    fi
    common=(--scenario "$scenario" --team "$team" --domain "$domain" ${sec[@]+"${sec[@]}"} "${ds_args[@]}")
    t_start[$t]=$EPOCHREALTIME
    for role in uav ugv; do
      ids_var="${role}_ids[@]"
      for id in "${!ids_var}"; do
        # One agent per vehicle: uav.uav1.time, ... (a single pair's with its default id).
        id_arg=()
        [ "$fleet" = 1 ] && id_arg=(--"$role"-id "$id")
        setsid /usr/bin/time -f "%e %U %S %M" -o "$td/$role.$id.time" "$build/bin/rdv_${role}_agent" "${common[@]}" \
          ${id_arg[@]+"${id_arg[@]}"} --planner-wait 120 --state-dir "$td/state" > "$td/$role.$id.log" 2>&1 &
        group_pids+=($!)
      done
    done
    setsid /usr/bin/time -f "%e %U %S %M" -o "$td/planner.time" "$build/bin/rdv_planner" "${common[@]}" \
      ${policy_args[@]+"${policy_args[@]}"} --seed "$t" --out "$td" --timeout "$timeout" --peer-wait 120 < /dev/null \
      > >(stamp "$td/planner.log") 2>&1 &
    group_pids+=($!)
  done
  # Bounded: every process has its own limit (--timeout, --peer-wait, --planner-wait); the run's
  # own limit kills what is left.
  deadline=$(( $(date +%s) + timeout + 30 ))
  while :; do
    alive=0
    for p in "${group_pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1 && break; done
    [ "$alive" = 0 ] && break
    if [ "$(date +%s)" -ge "$deadline" ]; then echo "bench_discovery: run $r: timeout, killing what is left" >&2; cleanup; ok=0; break; fi
    sleep 0.5
  done
  for p in "${group_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  sleep 0.2  # the stamps write the planners' last lines
  if [ -n "$ds_pid" ]; then
    # The server's CPU time (utime + stime) and peak RSS (VmHWM) from /proc, before it is stopped.
    if [ -r "/proc/$ds_pid/stat" ]; then
      cpu=$(awk -v hz="$(getconf CLK_TCK)" '{ sub(/^.*\) /, ""); printf "%.2f", ($12 + $13) / hz }' "/proc/$ds_pid/stat")
      rss=$(awk '/^VmHWM:/ { print $2 }' "/proc/$ds_pid/status")
      echo "$r,0,server,$discovery,$teams,$mip,nan,$cpu,$rss,0,running,nan" >> "$csv"
    fi
    kill -TERM -- "-$ds_pid" 2>/dev/null || true
    wait "$ds_pid" 2>/dev/null || true
    ds_pid=""
  fi
  for t in $(seq 1 "$teams"); do
    td="$rd/t$t"
    running=$(grep -m1 'mission running' "$td/planner.log" | cut -d' ' -f1 || true)
    announced=$(grep -m1 'waiting for the UAV and UGV agents' "$td/planner.log" | cut -d' ' -f1 || true)
    dt=nan
    da=nan
    [ -n "$running" ] && dt=$(awk -v a="$running" -v b="${t_start[$t]}" 'BEGIN { printf "%.3f", a - b }')
    [ -n "$running" ] && [ -n "$announced" ] && da=$(awk -v a="$running" -v b="$announced" 'BEGIN { printf "%.3f", a - b }')
    outcome=$(grep -o '"outcome": *"[a-z_]*"' "$td/summary.json" 2>/dev/null | head -1 | sed 's/.*"\([a-z_]*\)"$/\1/' || true)
    [ -n "$outcome" ] || outcome=none
    { [ "$dt" = nan ] || [ "$outcome" != completed ] && [ "$outcome" != uav_depleted ]; } && ok=0
    for f in "$td/planner.time" "$td"/uav.*.time "$td"/ugv.*.time; do
      role="$(basename "$f" .time)"
      role="${role%%.*}"  # the kind: planner, uav, ugv
      read -r _el us sy rss < <(grep -E '^[0-9.]+ [0-9.]+ [0-9.]+ [0-9]+$' "$f" 2>/dev/null || echo "nan nan nan nan")
      code=$(grep -o 'exited with non-zero status [0-9]*' "$f" 2>/dev/null | grep -o '[0-9]*$' || echo 0)
      cpu=$(awk -v u="$us" -v s="$sy" 'BEGIN { printf "%.2f", u + s }')
      echo "$r,$t,$role,$discovery,$teams,$mip,$dt,$cpu,$rss,$code,$outcome,$da" >> "$csv"
    done
  done
  unset t_start
  line="run $r (domain $domain):"
  line+=" start->running median $(awk -F, -v r="$r" '$1 == r && $3 == "planner" && $7 != "nan" { print $7 }' "$csv" | median) s"
  line+=" max $(awk -F, -v r="$r" '$1 == r && $3 == "planner" && $7 != "nan" { print $7 }' "$csv" | sort -g | tail -1) s"
  line+=" ($(awk -F, -v r="$r" '$1 == r && $3 == "planner" && $7 != "nan"' "$csv" | wc -l) of $teams teams running);"
  line+=" announce->running median $(awk -F, -v r="$r" '$1 == r && $3 == "planner" && $12 != "nan" { print $12 }' "$csv" | median) s;"
  roles=(planner uav ugv)
  [ "$discovery" = server ] && roles+=(server)
  for role in "${roles[@]}"; do
    line+=" $role cpu $(awk -F, -v r="$r" -v x="$role" '$1 == r && $3 == x { print $8 }' "$csv" | median) s"
    line+=" rss $(awk -F, -v r="$r" -v x="$role" '$1 == r && $3 == x { print $9 / 1024 }' "$csv" | median) MB;"
  done
  line+=" outcomes: $(awk -F, -v r="$r" '$1 == r && $3 == "planner" { print $11 }' "$csv" | sort | uniq -c | awk '{ printf "%s%s x%s", (NR > 1 ? ", " : ""), $2, $1 }')"
  echo "bench_discovery: $line"
done

# Medians over the runs of each run's median over its teams / processes.
per_run() {  # $1 = column, $2 = role, $3 = scale
  for r in $(seq 1 "$runs"); do
    awk -F, -v r="$r" -v x="$2" -v c="$1" -v k="${3:-1}" '$1 == r && $3 == x && $c != "nan" { print $c / k }' "$csv" | median
  done | median
}
echo "bench_discovery: RESULT teams=$teams discovery=$discovery max_initial_peers=$mip runs=$runs" \
  "start_to_running_s=$(per_run 7 planner) announce_to_running_s=$(per_run 12 planner)" \
  "cpu_s(planner,uav,ugv)=$(per_run 8 planner),$(per_run 8 uav),$(per_run 8 ugv)" \
  "rss_mb(planner,uav,ugv)=$(per_run 9 planner 1024),$(per_run 9 uav 1024),$(per_run 9 ugv 1024)" \
  "server_cpu_s=$(per_run 8 server) server_rss_mb=$(per_run 9 server 1024)" \
  "load: $(uptime | sed 's/.*load average: //')"
[ "$ok" = 1 ] || { echo "bench_discovery: some team did not reach mission running or did not complete (see $csv)" >&2; exit 1; }
