// rdv_plan validate: check a scenario file, print a one-line summary.
#include <cstdio>

#include "commands.hpp"
#include "rdv/common/scenario.hpp"

namespace rdv::cli {

CLI::App* add_validate(CLI::App& app, ValidateArgs& a) {
  auto* cmd = app.add_subcommand("validate", "Check a scenario file; print a one-line summary");
  cmd->add_option("--scenario", a.scenario, "Scenario JSON file")->required();
  return cmd;
}

int run_validate(const ValidateArgs& a) {
  const auto s = common::load_scenario(a.scenario);
  std::printf("%s: valid scenario \"%s\" (hash %s): %zu road nodes, %zu road edges, %d UAV legs (%.1f m), %zu UGV task nodes\n",
              a.scenario.c_str(), s.name.c_str(), s.hash.c_str(), s.road_nodes.size(), s.road_edges.size(), s.legs(),
              s.tour_length_m(), s.ugv.task_nodes.size());
  return kExitOk;
}

}  // namespace rdv::cli
