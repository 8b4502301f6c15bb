#pragma once

// Route map of a mission flown: gnuplot data files and a script (map/route.gp) that
// renders <out>/route.png. launch_scripts/run_mission.sh runs gnuplot on it.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "rdv/common/world.hpp"

namespace rdv::planner_node {

/// Writes dir/{road,tasks,flown,rendezvous,ugv}.dat and dir/route.gp from a mission summary.
void write_route_map(const std::filesystem::path& dir, const common::World& w, const nlohmann::json& summary);

}  // namespace rdv::planner_node
