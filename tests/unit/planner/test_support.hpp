#pragma once

#include <memory>
#include <string>

#include "rdv/common/world.hpp"
#include "rdv/planner/cmdp.hpp"

namespace rdv::test {

inline std::string scenario_path(const std::string& name) { return std::string(RDV_SCENARIO_DIR) + "/" + name + ".json"; }

inline std::shared_ptr<const common::World> world(const std::string& name) {
  return std::make_shared<const common::World>(common::load_scenario(scenario_path(name)));
}

inline std::shared_ptr<const common::World> world_with_battery(const std::string& name, double battery_j) {
  auto s = common::load_scenario(scenario_path(name));
  s.uav.battery_j = battery_j;
  return std::make_shared<const common::World>(std::move(s));
}

inline planner::Discretization disc(const common::World& w, int levels = 0) {
  auto d = planner::discretization_of(w.scenario);
  if (levels > 0) d.battery_levels = levels;
  return d;
}

}  // namespace rdv::test
