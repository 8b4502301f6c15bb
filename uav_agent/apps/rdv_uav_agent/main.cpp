// rdv_uav_agent: the UAV process. Runs the simulated UAV through the mission executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>

#include "rdv/dds/agent_main.hpp"
#include "uav_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rdv_uav_agent: the UAV process of a distributed UAV-UGV rendezvous mission (Fast DDS)"};
  std::string scenario_file;
  rdv::uav_node::UavOptions opt;
  rdv::dds::ProcessCliOptions dds_cli;
  app.add_option("--scenario", scenario_file, "Scenario JSON file (must match the planner's)")->required();
  app.add_option("--team", opt.ids.team_id, "Team id (DDS key)");
  app.add_option("--uav-id", opt.ids.uav_id, "This UAV's vehicle id");
  app.add_option("--request-rendezvous-below", opt.request_rendezvous_below_soc,
                 "Ask the planner for a rendezvous at a decision point below this state of charge (0: never)")
      ->check(rdv::common::finite_range(0.0, 1.0));
  rdv::common::add_disturbance_option(app, opt.disturbances)
      ->description(std::string(rdv::common::kDisturbanceHelp) + ". This process applies the UAV's ones");
  rdv::dds::add_agent_options(app, opt.bounds, opt.state_dir, opt.quiet, opt.dds, dds_cli);
  if (const int rc = rdv::dds::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return rdv::dds::run_agent<rdv::uav_node::UavNode>("rdv_uav_agent", dds_cli, opt, scenario_file);
}
