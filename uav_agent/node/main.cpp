// rdv_uav_agent: the UAV process. Runs the simulated UAV through the mission executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <iostream>

#include "rdv/common/error.hpp"
#include "rdv/dds/cli_options.hpp"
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
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--planner-wait", opt.planner_wait_s, "Exit if no mission is announced within this time [s] (0: wait)")
      ->check(CLI::NonNegativeNumber);
  rdv::dds::add_process_options(app, opt.dds, dds_cli);
  app.add_flag("--quiet", opt.quiet, "No progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    rdv::dds::apply_process_options(dds_cli, opt.dds, "rdv_uav_agent");
    auto scenario = rdv::common::load_scenario(scenario_file);
    boost::asio::io_context io;
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    int code = -1;
    signals.async_wait([&](const boost::system::error_code& ec, int) {
      if (ec) return;
      code = 130;
      io.stop();
    });
    rdv::uav_node::UavNode node(io, std::move(scenario), opt);
    const int rc = node.run();
    return code >= 0 ? code : rc;
  } catch (const rdv::Error& e) {
    std::cerr << "rdv_uav_agent: error: " << e.what() << '\n';
    return rdv::uav_node::kExitError;
  } catch (const std::exception& e) {
    std::cerr << "rdv_uav_agent: internal error: " << e.what() << '\n';
    return rdv::uav_node::kExitError;
  }
}
