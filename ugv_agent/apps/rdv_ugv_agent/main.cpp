// rdv_ugv_agent: the UGV process. Runs the simulated UGV through its executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>

#include "rdv/dds/agent_main.hpp"
#include "ugv_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rdv_ugv_agent: the UGV process of a distributed UAV-UGV rendezvous mission (Fast DDS)"};
  std::string scenario_file;
  rdv::ugv_node::UgvOptions opt;
  rdv::dds::ProcessCliOptions dds_cli;
  app.add_option("--scenario", scenario_file, "Scenario JSON file (must match the planner's)")->required();
  app.add_option("--team", opt.ids.team_id, "Team id (DDS key)");
  app.add_option("--ugv-id", opt.ids.ugv_id, "This UGV's vehicle id");
  app.add_option("--uav-id", opt.ids.uav_id, "The UAV this UGV serves");
  rdv::common::add_disturbance_option(app, opt.disturbances)
      ->description(std::string(rdv::common::kDisturbanceHelp) + ". This process applies the UGV's ones");
  rdv::dds::add_agent_options(app, opt.bounds, opt.state_dir, opt.quiet, opt.dds, dds_cli);
  if (const int rc = rdv::dds::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return rdv::dds::run_agent<rdv::ugv_node::UgvNode>("rdv_ugv_agent", dds_cli, opt, scenario_file);
}
