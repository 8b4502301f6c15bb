// rdv_plan validate: check a scenario file, print a one-line summary (a fleet: one more line per
// vehicle).
#include <cstdio>

#include "commands.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/scenario.hpp"

namespace rdv::cli {

CLI::App* add_validate(CLI::App& app, ValidateArgs& a) {
  auto* cmd = app.add_subcommand("validate", "Check a scenario file (one UAV and one UGV, or a fleet); print a summary");
  cmd->add_option("--scenario", a.scenario, "Scenario JSON file")->required();
  return cmd;
}

int run_validate(const ValidateArgs& a) {
  const auto f = common::load_fleet(a.scenario);
  if (f.single_form) {
    const auto s = f.pair(0, 0);
    std::printf("%s: valid scenario \"%s\" (hash %s): %zu road nodes, %zu road edges, %d UAV legs (%.1f m), %zu UGV task nodes\n",
                a.scenario.c_str(), s.name.c_str(), s.hash.c_str(), s.road_nodes.size(), s.road_edges.size(), s.legs(),
                s.tour_length_m(), s.ugv.task_nodes.size());
    return kExitOk;
  }
  std::printf("%s: valid fleet scenario \"%s\" (hash %s): %zu road nodes, %zu road edges, %d UAV%s, %d UGV%s\n",
              a.scenario.c_str(), f.name.c_str(), f.hash.c_str(), f.road_nodes.size(), f.road_edges.size(), f.uav_count(),
              f.uav_count() == 1 ? "" : "s", f.ugv_count(), f.ugv_count() == 1 ? "" : "s");
  for (int i = 0; i < f.uav_count(); ++i) {
    const auto s = f.pair(i, 0);  // its tour, whichever UGV
    const auto& u = f.uavs[static_cast<std::size_t>(i)];
    std::printf("  UAV %-8s %2d legs (%.1f m), battery %.0f J, speeds %.3g / %.3g m/s\n", u.id.c_str(), s.legs(),
                s.tour_length_m(), u.uav.battery_j, u.uav.speed_be_mps, u.uav.speed_br_mps);
  }
  for (const auto& g : f.ugvs) {
    std::string patrol;
    for (const int n : g.ugv.task_nodes) patrol += (patrol.empty() ? "" : " -> ") + f.road_nodes[static_cast<std::size_t>(n)].id;
    std::printf("  UGV %-8s %zu task nodes (%s), start %s, %.3g m/s, %d charger%s\n", g.id.c_str(), g.ugv.task_nodes.size(),
                patrol.c_str(), f.road_nodes[static_cast<std::size_t>(g.ugv.start_node)].id.c_str(), g.ugv.speed_mps,
                g.chargers, g.chargers == 1 ? "" : "s");
  }
  return kExitOk;
}

}  // namespace rdv::cli
