#pragma once

// The main() of an agent process (rdv_uav_agent, rdv_ugv_agent) around its own options.
// Header-only: include it only from an agent's main, which links CLI11, spdlog and
// rdv::dds_node.

#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>

#include "rdv/common/scenario.hpp"
#include "rdv/dds/cli_options.hpp"
#include "rdv/dds/node_support.hpp"

namespace rdv::dds {

/// The options every agent takes after its own: --planner-wait, the DDS process options
/// (add_process_options) and --quiet.
inline void add_agent_options(CLI::App& app, double& planner_wait_s, bool& quiet, DdsSettings& dds,
                              ProcessCliOptions& cli) {
  app.add_option("--planner-wait", planner_wait_s, "Exit if no mission is announced within this time [s] (0: wait)")
      ->check(wait_seconds());
  add_process_options(app, dds, cli);
  app.add_flag("--quiet", quiet, "No progress lines");
}

/// Runs an agent after argument parsing: applies the DDS process options, loads the scenario,
/// builds `Node(io, scenario, options)` on a fresh io_context that SIGINT / SIGTERM stop, and
/// returns `node.run()` (kExitSignal after a signal). Errors: one line on stderr, kExitError
/// (guarded_main). `Options` has a `dds` member (DdsSettings).
template <class Node, class Options>
int run_agent(const std::string& program, const ProcessCliOptions& cli, Options& options,
              const std::string& scenario_file) {
  return guarded_main(program, [&] {
    apply_process_options(cli, options.dds, program);
    auto scenario = common::load_scenario(scenario_file);
    boost::asio::io_context io;
    StopOnSignal signals(io);
    Node node(io, std::move(scenario), options);
    return signals.exit_code(node.run());
  });
}

}  // namespace rdv::dds
