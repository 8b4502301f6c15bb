// rdv_ugv_agent: the UGV process. Runs the simulated UGV through its executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>

#include "rdv/common/cli_checks.hpp"
#include "rdv/dds/agent_main.hpp"
#include "ugv_node.hpp"

int main(int argc, char** argv) {
  rdv::ugv_node::UgvOptions opt;
  return rdv::dds::agent_main<rdv::ugv_node::UgvNode>(
      argc, argv, rdv::dds::VehicleRole::kUgv, opt, opt.ids.team_id, opt.ids.ugv_id, [&](CLI::App& app) {
        app.add_option("--ugv-id", opt.ids.ugv_id, "This UGV's vehicle id")->check(rdv::common::identifier());
        app.add_option("--uav-id", opt.ids.uav_id, "The UAV this UGV serves")->check(rdv::common::identifier());
      });
}
