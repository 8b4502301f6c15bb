#pragma once

// A fleet mission's plan (docs/distributed.md, "Fleets"): the joint planner's binding and risk
// allocation (planner::plan_fleet), and what every UAV's mission core takes from it — its UGV,
// its certified policy at δ_i, its streams' seed and its plan ids. One implementation, used by
// the planner process (rdv_planner on a fleet scenario) and its in-process twin.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rdv/common/fleet.hpp"
#include "rdv/planner/cmdp.hpp"
#include "rdv/planner/fleet_allocation.hpp"
#include "rdv/planner/policy.hpp"

namespace rdv::mission {

using common::fleet_plan_id_base;  // (common/fleet.hpp: the agents tell their plans by it)

struct FleetMissionUav {
  std::string uav_id;
  std::string ugv_id;
  int ugv = 0;                  ///< the UGV's index
  std::uint64_t seed = 0;       ///< common::fleet_uav_seed(mission seed, i)
  std::uint64_t plan_id_base = 0;
  double delta = 0.0;           ///< δ_i, as certified
  std::shared_ptr<const planner::Policy> policy;
  std::shared_ptr<const planner::Cmdp> model;  ///< its policy's model (replanning needs it)
};

struct FleetMissionPlan {
  std::vector<FleetMissionUav> uavs;  ///< in the scenario's order
  planner::FleetPlan plan;            ///< the joint planner's report
};

/// Plans `fleet` at its planning.delta with `opt` for a mission of seed `seed`. Throws
/// InputError naming the fleet's smallest achievable joint risk when δ is below it, or the UAV
/// whose solve did not prove optimality.
FleetMissionPlan plan_fleet_mission(const common::Fleet& fleet, const planner::FleetPlanOptions& opt, std::uint64_t seed);

}  // namespace rdv::mission
