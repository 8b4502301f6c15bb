// rdv_uav_agent: the UAV process. Runs the simulated UAV through the mission executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>

#include "rdv/common/cli_checks.hpp"
#include "rdv/dds/agent_main.hpp"
#include "uav_node.hpp"

int main(int argc, char** argv) {
  rdv::uav_node::UavOptions opt;
  return rdv::dds::agent_main<rdv::uav_node::UavNode>(
      argc, argv, rdv::dds::VehicleRole::kUav, opt, opt.ids.team_id, [&](CLI::App& app) {
        app.add_option("--uav-id", opt.ids.uav_id, "This UAV's vehicle id")->check(rdv::common::identifier());
        app.add_option("--request-rendezvous-below", opt.request_rendezvous_below_soc,
                       "Ask the planner for a rendezvous at a decision point below this state of charge (0: never)")
            ->check(rdv::common::finite_range(0.0, 1.0));
        app.add_option("--charger-wait", opt.charger_wait_s,
                       "Landed at a rendezvous past the meet time, wait this long [s, wall] for the UGV's arrival, "
                       "then abort the mission (charger_missing)")
            ->check(rdv::dds::finite_in(rdv::dds::kMinWaitS, rdv::dds::kMaxWaitS))
            ->capture_default_str();
      });
}
