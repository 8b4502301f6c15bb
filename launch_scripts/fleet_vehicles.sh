# Sourced by run_mission.sh and bench_discovery.sh: the vehicles of a scenario, as
# `rdv_plan validate` lists them (docs/scenario.md, "Fleets").
#   fleet_vehicles RDV_PLAN SCENARIO
# sets fleet=1 and uav_ids / ugv_ids to a fleet's ids, or fleet=0 and the single pair's uav1 / ugv1;
# returns 1 (validate printed why) for a scenario that is not valid.
fleet_vehicles() {
  local validated
  fleet=0
  uav_ids=(uav1)
  ugv_ids=(ugv1)
  validated="$("$1" validate --scenario "$2")" || return 1
  if grep -q 'valid fleet scenario' <<< "$validated"; then
    fleet=1
    read -r -a uav_ids <<< "$(awk '$1 == "UAV" { printf "%s ", $2 }' <<< "$validated")"
    read -r -a ugv_ids <<< "$(awk '$1 == "UGV" { printf "%s ", $2 }' <<< "$validated")"
  fi
}
