// rdv_ugv_agent: the UGV process. Runs the simulated UGV through its executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <iostream>

#include "rdv/common/error.hpp"
#include "ugv_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rdv_ugv_agent: the UGV process of a distributed UAV-UGV rendezvous mission (Fast DDS)"};
  std::string scenario_file;
  rdv::ugv_node::UgvOptions opt;
  std::string transport = "udp";
  std::string log_level = "warn";
  app.add_option("--scenario", scenario_file, "Scenario JSON file (must match the planner's)")->required();
  app.add_option("--team", opt.ids.team_id, "Team id (DDS key)");
  app.add_option("--ugv-id", opt.ids.ugv_id, "This UGV's vehicle id");
  app.add_option("--uav-id", opt.ids.uav_id, "The UAV this UGV serves");
  app.add_option("--planner-wait", opt.planner_wait_s, "Exit if no mission is announced within this time [s] (0: wait)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--domain", opt.dds.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--transport", transport, "DDS transport: udp (loopback, default), udp+shm, builtin");
  app.add_option("--lease", opt.dds.liveliness_lease_s, "Liveliness lease [s]")->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "spdlog level (trace, debug, info, warn, error)");
  app.add_flag("--quiet", opt.quiet, "No progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    spdlog::set_level(spdlog::level::from_str(log_level));
    opt.dds.transport = rdv::dds::parse_transport(transport);
    opt.dds.participant_name = "rdv_ugv_agent";
    auto scenario = rdv::common::load_scenario(scenario_file);
    boost::asio::io_context io;
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    int code = -1;
    signals.async_wait([&](const boost::system::error_code& ec, int) {
      if (ec) return;
      code = 130;
      io.stop();
    });
    rdv::ugv_node::UgvNode node(io, std::move(scenario), opt);
    const int rc = node.run();
    return code >= 0 ? code : rc;
  } catch (const rdv::Error& e) {
    std::cerr << "rdv_ugv_agent: error: " << e.what() << '\n';
    return rdv::ugv_node::kExitError;
  } catch (const std::exception& e) {
    std::cerr << "rdv_ugv_agent: internal error: " << e.what() << '\n';
    return rdv::ugv_node::kExitError;
  }
}
