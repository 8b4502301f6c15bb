#include "rdv/mission/fleet_mission.hpp"

#include <cstdio>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::mission {

FleetMissionPlan plan_fleet_mission(const common::Fleet& fleet, const planner::FleetPlanOptions& opt, std::uint64_t seed) {
  FleetMissionPlan out;
  const double delta = fleet.planning.delta;
  out.plan = planner::plan_fleet(fleet, delta, opt);
  if (out.plan.uavs.empty()) {
    const auto& a = out.plan.search.method == "fixed" ? out.plan.search.allocation : out.plan.search.relaxed;
    char buf[200];
    std::snprintf(buf, sizeof buf, "the fleet %s cannot be planned: delta = %.9g is below its smallest achievable joint risk %.9g",
                  fleet.name.c_str(), delta, a.min_risk);
    throw InputError(buf);
  }
  for (int i = 0; i < fleet.uav_count(); ++i) {
    auto& u = out.plan.uavs[static_cast<std::size_t>(i)];
    FleetMissionUav m;
    m.uav_id = fleet.uavs[static_cast<std::size_t>(i)].id;
    m.ugv = u.ugv;
    m.ugv_id = fleet.ugvs[static_cast<std::size_t>(u.ugv)].id;
    m.seed = common::fleet_uav_seed(seed, i);
    m.plan_id_base = fleet_plan_id_base(i);
    m.delta = u.delta;
    if (u.result.status != planner::SolveStatus::kOptimal)
      throw InputError(m.uav_id + " (with " + m.ugv_id + "): its solve at delta_i = " + std::to_string(u.delta) +
                       " did not prove optimality (" + planner::to_string(u.result.status) + ")");
    m.policy = u.result.policy;
    m.model = u.result.model;
    out.uavs.push_back(std::move(m));
  }
  return out;
}

}  // namespace rdv::mission
