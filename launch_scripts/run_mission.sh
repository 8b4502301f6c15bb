#!/usr/bin/env bash
# The README's main command: install, build, then fly one distributed mission (rdv_planner,
# rdv_uav_agent, rdv_ugv_agent over Fast DDS on UDP loopback, a fresh domain) and show it.
# Usage: launch_scripts/run_mission.sh [--scenario F] [--delta D] [--seed S] [--time-scale X] [--out DIR]
#                                      [--domain N] [--timeout S] [--security DIR | --insecure]
#                                      [--ros2] [--dds-profile FILE [--dds-profile-name NAME]]
#                                      [--discovery-server]
#                                      [--view [--view-port P] [--view-linger S]]
#                                      [--disturbance SPEC ...]
#   --disturbance SPEC (repeatable): a change to the simulated world (ugv_stop:T:N, ugv_speed:F,
#   extra_task:K:X:Y, new_task:K:X:Y, uav_energy_bias:F; docs/simulation.md), passed to the three
#   processes (each applies its own part: the planner only the announced new_task) and to the
#   route map's `rdv_plan render`.
#   --time-scale 0 (default) runs event-driven, as fast as messages flow; X > 0 runs X times real time.
#   --domain N: the DDS domain (default: a free one is picked); --timeout S: wall-clock limit of the
#   mission (default 300 s event-driven; paced: 4 x the policy's expected time / X + 120 s).
#   Secure by default (docs/security.md): throw-away DDS-Security credentials are made for the
#   mission in DIR/credentials; --security DIR uses existing ones; --insecure runs without.
#   --ros2: ROS 2 naming (topics rt/rdv/..., types rdv_msgs::msg::dds_::..._; docs/interop.md), so
#   ROS 2 nodes with ros2/rdv_msgs see the mission (`ros2 topic echo /rdv/uav_state`).
#   --dds-profile FILE: a Fast DDS XML participant profile for every process instead of the built-in
#   UDP loopback setup (profile NAME, default "rdv"; docs/distributed.md).
#   --discovery-server: discover through a Fast DDS Discovery Server instead of simple discovery: starts
#   fast-discovery-server (package fastdds-tools, installed by setup.sh --discovery-server if missing)
#   on 127.0.0.1 on a free UDP port, passes --discovery-server 127.0.0.1:PORT to every process and
#   stops the server at the end (docs/distributed.md, "Discovery Server"). Its log: DIR/discovery_server.log.
#   Needs --insecure: Fast DDS 2.9 has no secure Discovery Server (docs/security.md).
#   --view also starts rdv_view, the live web view (docs/view.md), and prints its URL; P is its
#   port (default 8765; 0: any free port). After the mission it keeps serving the replay for S
#   seconds (--view-linger S), by default until Ctrl-C when run from a terminal, not at all otherwise.
# Leaves in DIR: planner.log uav.log ugv.log (view.log, discovery_server.log), mission_log.jsonl, summary.json, policy.json, route.png.
# Exit: 0 the mission ran to completed / uav_depleted; 2 it ended as ugv_lost / planner_lost /
# aborted; 1 it did not run to an outcome (or a build/setup step failed).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scenario="$root/scenarios/isr_paper.json"
delta=""
seed=1
time_scale=0
out="$root/out/mission"
domain=""
timeout=""
security=""
insecure=0
ros2=0
dds_profile=""
dds_profile_name=""
view=0
view_port=8765
view_linger=""
discovery_server=0
disturbances=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --delta) delta="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --time-scale) time_scale="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --security) security="$2"; shift 2 ;;
    --insecure) insecure=1; shift ;;
    --ros2) ros2=1; shift ;;
    --dds-profile) dds_profile="$2"; shift 2 ;;
    --dds-profile-name) dds_profile_name="$2"; shift 2 ;;
    --discovery-server) discovery_server=1; shift ;;
    --view) view=1; shift ;;
    --view-port) view_port="$2"; shift 2 ;;
    --view-linger) view_linger="$2"; shift 2 ;;
    --disturbance) disturbances+=(--disturbance "$2"); shift 2 ;;
    -h|--help) sed -n '2,32p' "$0"; exit 0 ;;
    *) echo "run_mission: unknown argument $1" >&2; exit 2 ;;
  esac
done
scenario="$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")"
if [ -n "$security" ] && [ "$insecure" = 1 ]; then echo "run_mission: --security and --insecure exclude each other" >&2; exit 2; fi
if [ "$discovery_server" = 1 ] && [ "$insecure" = 0 ]; then
  echo "run_mission: --discovery-server needs --insecure: Fast DDS 2.9 has no secure Discovery Server (docs/security.md, \"Discovery Server\")" >&2
  exit 2
fi
if [ -n "$security" ]; then
  [ -d "$security" ] || { echo "run_mission: --security $security: no such folder" >&2; exit 2; }
  security="$(cd "$security" && pwd)"
fi
if [ -n "$dds_profile" ]; then
  [ -f "$dds_profile" ] || { echo "run_mission: --dds-profile $dds_profile: no such file" >&2; exit 2; }
  dds_profile="$(cd "$(dirname "$dds_profile")" && pwd)/$(basename "$dds_profile")"
elif [ -n "$dds_profile_name" ]; then
  echo "run_mission: --dds-profile-name needs --dds-profile" >&2; exit 2
fi
if [ -n "$domain" ]; then
  case "$domain" in *[!0-9]*) echo "run_mission: --domain must be 0..232, got $domain" >&2; exit 2 ;; esac
  [ "$domain" -le 232 ] || { echo "run_mission: --domain must be 0..232, got $domain" >&2; exit 2; }
fi

case "$view_port" in ''|*[!0-9]*) echo "run_mission: --view-port must be 0..65535, got $view_port" >&2; exit 2 ;; esac
[ "$view_port" -le 65535 ] || { echo "run_mission: --view-port must be 0..65535, got $view_port" >&2; exit 2; }
if [ -n "$view_linger" ]; then
  case "$view_linger" in *[!0-9]*|'') echo "run_mission: --view-linger must be whole seconds, got $view_linger" >&2; exit 2 ;; esac
fi

if [ "$discovery_server" = 1 ]; then
  ./launch_scripts/setup.sh --discovery-server  # what a mission needs and fastdds-tools (the server)
else
  ./launch_scripts/setup.sh  # only what a mission needs (the tests' packages: run_tests.sh)
fi
build="${RDV_BUILD_DIR:-$root/build}"
targets=(--target rdv_plan --target rdv_planner --target rdv_uav_agent --target rdv_ugv_agent)
[ "$view" = 1 ] && targets+=(--target rdv_view)
# A build folder configured for the tests (run_tests.sh) is used as it is; otherwise the
# programs only, without the tests and benchmarks (whose packages a mission does not install).
lean=()
grep -q '^RDV_BUILD_TESTS:BOOL=ON$' "$build/CMakeCache.txt" 2>/dev/null || lean=(-DRDV_BUILD_TESTS=OFF -DRDV_BUILD_BENCH=OFF)
./launch_scripts/build.sh "${targets[@]}" ${lean[@]+"${lean[@]}"}
plan="$build/bin/rdv_plan"
planner="$build/bin/rdv_planner"
uav="$build/bin/rdv_uav_agent"
ugv="$build/bin/rdv_ugv_agent"

mkdir -p "$out"
out="$(cd "$out" && pwd)"
rm -rf "$out/summary.json" "$out/mission_log.jsonl" "$out/route.png" "$out/state" "$out/view.log" "$out/discovery_server.log" \
  "$out/policy.json" "$out"/uav_*.log "$out"/ugv_*.log

# A fresh DDS domain unless --domain says which: one whose RTPS discovery port
# (7400 + 250 d + 10) nobody has bound.
port_in_use() { command -v ss >/dev/null 2>&1 && ss -Huan 2>/dev/null | awk '{print $4}' | grep -q ":$1\$"; }
if [ -z "$domain" ]; then
  for _ in $(seq 1 50); do
    d=$(( (RANDOM % 200) + 1 ))
    if ! port_in_use $((7400 + 250 * d + 10)); then domain=$d; break; fi
  done
  [ -n "$domain" ] || { echo "run_mission: no free DDS domain found" >&2; exit 1; }
fi
team="mission-$$"

# A fleet scenario (docs/scenario.md, "Fleets"): one agent per vehicle it lists, the planner plans
# the fleet jointly itself; a single pair: the policy solved here.
source "$root/launch_scripts/fleet_vehicles.sh"
fleet_vehicles "$plan" "$scenario" || exit 1
if [ "$fleet" = 1 ]; then
  echo "run_mission: fleet $(basename "$scenario"): UAVs ${uav_ids[*]}, UGVs ${ugv_ids[*]}; rdv_planner plans it jointly${delta:+ at delta $delta}"
  if [ "$view" = 1 ] || [ ${#disturbances[@]} -gt 0 ]; then
    echo "run_mission: --view and --disturbance do not take a fleet yet (docs/distributed.md, \"Fleets\")" >&2
    exit 2
  fi
else
  args=(--scenario "$scenario")
  [ -n "$delta" ] && args+=(--delta "$delta")
  echo "run_mission: solving $(basename "$scenario")${delta:+ at delta $delta}"
  "$plan" solve "${args[@]}" --out "$out/policy.json" | sed 's/^/  /'
fi

# Children run in their own process groups (setsid); the trap kills every group on any exit.
pids=()
progress_pid=""
ds_pid=""
cleanup() {
  [ -n "$progress_pid" ] && kill "$progress_pid" 2>/dev/null || true
  if [ -n "$ds_pid" ] && kill -0 "$ds_pid" 2>/dev/null; then
    kill -TERM -- "-$ds_pid" 2>/dev/null || true
    echo "run_mission: discovery server stopped (pid $ds_pid)"
  fi
  for p in "${pids[@]:-}"; do
    [ -n "$p" ] && kill -TERM -- "-$p" 2>/dev/null || true
  done
  sleep 0.2 2>/dev/null || true
  for p in "${pids[@]:-}"; do
    [ -n "$p" ] && kill -KILL -- "-$p" 2>/dev/null || true
  done
  [ -n "$ds_pid" ] && kill -KILL -- "-$ds_pid" 2>/dev/null || true
}
trap cleanup EXIT
trap 'echo "run_mission: interrupted" >&2; exit 130' INT TERM

# wait_for_line FILE PATTERN PID: true once PATTERN is in FILE; false after 30 s or once PID has exited.
wait_for_line() {
  for _ in $(seq 1 600); do
    grep -q "$2" "$1" && return 0
    kill -0 "$3" 2>/dev/null || break
    sleep 0.05
  done
  grep -q "$2" "$1"
}
common=(--scenario "$scenario" --team "$team" --domain "$domain")
transport_note="UDP loopback"
discovery_note="simple discovery"
if [ "$discovery_server" = 1 ]; then
  # Fast DDS's discovery server, id 0, on loopback on a free UDP port: a port another process
  # takes between the check and the server's bind makes the server exit, and another is tried.
  server_bin="$(command -v fast-discovery-server || true)"
  [ -n "$server_bin" ] || { echo "run_mission: fast-discovery-server not found (setup.sh --discovery-server installs fastdds-tools)" >&2; exit 1; }
  ds_port=""
  for _ in $(seq 1 20); do
    p=$(( 20000 + RANDOM % 20000 ))
    port_in_use "$p" && continue
    setsid "$server_bin" -i 0 -l 127.0.0.1 -p "$p" > "$out/discovery_server.log" 2>&1 &
    ds_pid=$!
    if wait_for_line "$out/discovery_server.log" 'Server is running' "$ds_pid" && kill -0 "$ds_pid" 2>/dev/null; then
      ds_port=$p
      break
    fi
    wait "$ds_pid" 2>/dev/null || true
    ds_pid=""
  done
  [ -n "$ds_port" ] || { echo "run_mission: the discovery server did not start (see $out/discovery_server.log)" >&2; exit 1; }
  common+=(--discovery-server "127.0.0.1:$ds_port")
  discovery_note="discovery server 127.0.0.1:$ds_port"
  echo "run_mission: Fast DDS discovery server on 127.0.0.1:$ds_port ($server_bin -i 0, pid $ds_pid, log $out/discovery_server.log); every process is its client"
fi
if [ -n "$dds_profile" ]; then
  common+=(--dds-profile "$dds_profile")
  [ -n "$dds_profile_name" ] && common+=(--dds-profile-name "$dds_profile_name")
  transport_note="Fast DDS profile $dds_profile"
fi
naming_note="topics rdv/*"
if [ "$ros2" = 1 ]; then
  common+=(--ros2)
  naming_note="ROS 2 naming: topics rt/rdv/* (ROS /rdv/*), types rdv_msgs::msg::dds_::*_"
fi
if [ "$insecure" = 1 ]; then
  security_note="insecure"
else
  if [ -z "$security" ]; then  # throw-away credentials for this mission only
    security="$out/credentials"
    rm -rf "$security"
    fleet_ids=()
    [ "$fleet" = 1 ] && fleet_ids=(--uavs "${uav_ids[*]}" --ugvs "${ugv_ids[*]}")  # one identity per vehicle
    ./launch_scripts/make_credentials.sh --out "$security" --team "$team" --days 2 ${fleet_ids[@]+"${fleet_ids[@]}"} | sed 's/^/  /'
  fi
  common+=(--security "$security")
  security_note="DDS-Security on ($security)"
fi
# Always a wall-clock limit: event-driven 300 s; paced 4 x the policy's expected mission time
# at this pace + 120 s for start-up and discovery (a mission never waits forever).
if [ -z "$timeout" ]; then
  if awk -v x="$time_scale" 'BEGIN { exit !(x + 0 == 0) }'; then
    timeout=300
  else
    expected=$(grep -o '"expected_time_s":[0-9.eE+-]*' "$out/policy.json" 2>/dev/null | head -1 | cut -d: -f2 || true)
    timeout=$(awk -v e="${expected:-10000}" -v x="$time_scale" 'BEGIN { printf "%d", 4 * e / x + 120 }')
  fi
fi
timeout_args=(--timeout "$timeout")
[ ${#disturbances[@]} -gt 0 ] && echo "run_mission: disturbances (the vehicles apply them; the planner is told only of new_task): ${disturbances[*]}"
echo "run_mission: seed $seed, time scale $time_scale, DDS domain $domain ($transport_note, $discovery_note, $naming_note), $security_note, timeout ${timeout} s, output $out"
: > "$out/planner.log"  # exists before tail follows it
view_url=""
view_pid=""
if [ "$view" = 1 ]; then
  # The view first: it must be listening before the planner's first mission-log record.
  : > "$out/view.log"
  setsid "$build/bin/rdv_view" "${common[@]}" --port "$view_port" > "$out/view.log" 2>&1 &
  view_pid=$!
  pids+=($view_pid)
  wait_for_line "$out/view.log" 'http://' "$view_pid" || true
  view_url=$(grep -o 'http://[^ ]*' "$out/view.log" | head -1 || true)
  if [ -z "$view_url" ]; then
    echo "run_mission: rdv_view did not start: $(tail -1 "$out/view.log")" >&2
    exit 1
  fi
  echo "run_mission: live view at $view_url"
fi
start_vehicles() {
  if [ "$fleet" = 1 ]; then  # one agent per vehicle, its log uav_ID.log / ugv_ID.log
    local id
    for id in "${uav_ids[@]}"; do
      setsid "$uav" "${common[@]}" --uav-id "$id" --planner-wait 120 --state-dir "$out/state" > "$out/uav_$id.log" 2>&1 &
      pids+=($!)
    done
    for id in "${ugv_ids[@]}"; do
      setsid "$ugv" "${common[@]}" --ugv-id "$id" --planner-wait 120 --state-dir "$out/state" > "$out/ugv_$id.log" 2>&1 &
      pids+=($!)
    done
    return
  fi
  setsid "$uav" "${common[@]}" ${disturbances[@]+"${disturbances[@]}"} --planner-wait 120 --state-dir "$out/state" > "$out/uav.log" 2>&1 &
  pids+=($!)
  setsid "$ugv" "${common[@]}" ${disturbances[@]+"${disturbances[@]}"} --planner-wait 120 --state-dir "$out/state" > "$out/ugv.log" 2>&1 &
  pids+=($!)
}
start_planner() {
  local policy=(--policy "$out/policy.json")
  if [ "$fleet" = 1 ]; then policy=(); [ -n "$delta" ] && policy=(--delta "$delta"); fi
  setsid "$planner" "${common[@]}" "${policy[@]}" --seed "$seed" --time-scale "$time_scale" \
    --out "$out" "${timeout_args[@]}" ${disturbances[@]+"${disturbances[@]}"} > "$out/planner.log" 2>&1 &
  planner_pid=$!
  pids+=($planner_pid)
}
if [ "$view" = 1 ]; then
  # The vehicles only once the view has the planner's announcement: an event-driven mission takes
  # well under a second, less than discovery (and, with DDS-Security, the handshake) of the view.
  start_planner
  wait_for_line "$out/view.log" ' announced' "$view_pid" || echo "run_mission: the view has not seen the planner's announcement (30 s, or it exited: see $out/view.log); starting the vehicles anyway" >&2
  start_vehicles
else
  start_vehicles
  start_planner
fi

# Live progress: tour node, state of charge, every rendezvous (the planner's progress lines).
# (in the background: `wait` is interruptible, so Ctrl-C reaches the trap at once).
tail -n +1 -f --pid="$planner_pid" "$out/planner.log" 2>/dev/null | grep --line-buffered '^\[planner\]' &
progress_pid=$!
planner_rc=0
wait "$planner_pid" || planner_rc=$?
wait "$progress_pid" 2>/dev/null || true
progress_pid=""
for p in "${pids[@]}"; do
  [ "$p" = "$planner_pid" ] && continue
  # The agents leave on the planner's final announcement (or when they lose the planner).
  for _ in $(seq 1 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.05; done
done

if [ ! -f "$out/summary.json" ]; then
  echo "run_mission: the planner (exit $planner_rc) wrote no summary: the mission did not run to an outcome" >&2
  printf '{\n  "outcome": "planner_lost",\n  "seed": %s,\n  "reason": "rdv_planner exited with %s before writing a summary"\n}\n' \
    "$seed" "$planner_rc" > "$out/summary.json"
  exit 1
fi

if [ "$fleet" = 1 ]; then
  # A fleet's summary: the fleet's figures, then each UAV's (docs/distributed.md, "Fleets").
  echo "run_mission: summary ($out/summary.json):"
  grep -E '^  "(outcome|reason|sum_time_s|makespan_s|rendezvous_count|decisions|seed|delta)"' "$out/summary.json" |
    sed 's/^ /  /; s/,$//'
  awk '/^    {/ { u = ""; o = ""; t = ""; r = "" }
       /^      "uav_id"/ { u = $2 } /^      "outcome"/ { o = $2 } /^      "total_time_s"/ { t = $2 }
       /^      "rendezvous_count"/ { r = $2 }
       /^    }/ && u != "" { gsub(/[",]/, "", u); gsub(/[",]/, "", o); gsub(/,/, "", t); gsub(/,/, "", r);
                          printf "run_mission:   %s %s, total time %.3f s, %d rendezvous\n", u, o, t, r }' "$out/summary.json"
  logs="planner.log"
  for id in "${uav_ids[@]}"; do logs+=" uav_$id.log"; done
  for id in "${ugv_ids[@]}"; do logs+=" ugv_$id.log"; done
  echo "run_mission: logs $logs mission_log.jsonl in $out"
  case "$planner_rc" in 0) exit 0 ;; 2) exit 2 ;; *) exit 1 ;; esac
fi

# Route map of the mission flown.
if "$plan" render --help >/dev/null 2>&1 &&
   "$plan" render --scenario "$scenario" --policy "$out/policy.json" --seed "$seed" \
     ${disturbances[@]+"${disturbances[@]}"} --out "$out/route" >/dev/null 2>&1 &&
   [ -f "$out/route.png" ]; then
  map="$out/route.png (rdv_plan render)"
elif command -v gnuplot >/dev/null 2>&1 && gnuplot "$out/map/route.gp" 2>/dev/null && [ -f "$out/route.png" ]; then
  map="$out/route.png"
else
  map="(none: gnuplot missing; data in $out/map)"
fi

echo "run_mission: summary ($out/summary.json):"
grep -E '^  "(outcome|reason|total_time_s|rendezvous_count|distance_m|decisions|off_model_decisions|seed|delta|wall_time_s)"' \
  "$out/summary.json" | sed 's/^ /  /; s/,$//'
rt=$(grep -A4 '"decision_round_trip_ms"' "$out/summary.json" | grep -E '"(median|p99|n)"' | tr -d ' \n' | sed 's/,$//')
[ -n "$rt" ] && echo "run_mission: decision round trip (UAV state sent -> command received) [ms]: $rt"
ap=$(grep -A4 '"decision_apply_ms"' "$out/summary.json" | grep -E '"(median|p99|n)"' | tr -d ' \n' | sed 's/,$//')
[ -n "$ap" ] && echo "run_mission: command applied by the UAV (received -> applied, checkpoint appended) [ms]: $ap"
echo "run_mission: route map $map"
echo "run_mission: logs planner.log uav.log ugv.log mission_log.jsonl in $out"
if [ -n "$view_pid" ] && kill -0 "$view_pid" 2>/dev/null; then
  if [ -n "$view_linger" ]; then
    echo "run_mission: the view keeps serving the replay at $view_url for $view_linger s"
    sleep "$view_linger"
  elif [ -t 0 ]; then
    echo "run_mission: the view keeps serving the replay at $view_url; Ctrl-C to stop it"
    trap 'echo "run_mission: view stopped"' INT
    wait "$view_pid" || true
  fi
fi
case "$planner_rc" in
  0) exit 0 ;;
  2) exit 2 ;;
  *) exit 1 ;;
esac
