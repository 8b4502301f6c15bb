#pragma once

// The main() of a vehicle agent process (rdv_uav_agent, rdv_ugv_agent) around its own options.
// Header-only: include it only from an agent's main, which links CLI11, spdlog and
// rdv::dds_node.

#include <functional>
#include <optional>
#include <vector>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>

#include "rdv/common/cli_checks.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/dds/cli_options.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/dds/vehicle_node.hpp"

namespace rdv::dds {

/// The options every agent takes after its own: --disturbance (of which it applies `vehicle`'s,
/// e.g. "UAV"), --planner-wait, --recovery-timeout, --state-dir, the DDS process options
/// (add_process_options) and --quiet.
inline void add_agent_options(CLI::App& app, VehicleOptions& opt, const std::string& vehicle, ProcessCliOptions& cli) {
  common::add_disturbance_option(app, opt.disturbances)
      ->description(std::string(common::kDisturbanceHelp) + ". This process applies the " + vehicle + "'s ones");
  add_bound_options(app, opt.bounds, "--planner-wait",
                    "Exit (status 3) if no mission is announced and matched within this time [s]");
  app.add_option("--state-dir", opt.state_dir,
                 "Folder of this vehicle's checkpoint (restart and resume); default: state/ in the working folder")
      ->check(common::output_folder())
      ->capture_default_str();
  add_process_options(app, opt.dds, cli);
  app.add_flag("--quiet", opt.quiet, "No progress lines");
}

/// The main() of the agent of `role` (rdv_uav_agent, rdv_ugv_agent): --scenario, --team (into
/// `team_id`), the agent's own options (`own_options`: its vehicle ids, ...), the agent options
/// (add_agent_options); then, after parsing, the DDS process options applied, the scenario
/// loaded, `Node(io, scenario, options)` built on a fresh io_context that SIGINT / SIGTERM stop,
/// and `node.run()` returned (kExitSignal after a signal). A bad command line: CLI11's message,
/// exit 2; errors: one line on stderr, kExitError (guarded_main).
///
/// A fleet scenario (docs/distributed.md, "Fleets"): the vehicle `vehicle_id` names must be one
/// of its UAVs (or UGVs); the node gets its pair's scenario (the UAV with the fleet's first UGV,
/// the UGV with the fleet's first UAV: the vehicle's own part is what it flies or drives) and the
/// fleet's name and hash in `options` (the announcement's), and under DDS-Security it
/// authenticates with its own identity (DIR/<vehicle id>.cert.pem) unless --security-identity
/// names another.
template <class Node, class Options>
int agent_main(int argc, char** argv, VehicleRole role, Options& options, std::string& team_id,
               const std::string& vehicle_id, const std::function<void(CLI::App&)>& own_options) {
  const std::string program = std::string("rdv_") + to_string(role) + "_agent";
  const std::string vehicle = role == VehicleRole::kUav ? "UAV" : "UGV";
  CLI::App app{program + ": the " + vehicle + " process of a distributed UAV-UGV rendezvous mission (Fast DDS)"};
  std::string scenario_file;
  ProcessCliOptions cli;
  app.add_option("--scenario", scenario_file, "Scenario JSON file (must match the planner's)")->required();
  app.add_option("--team", team_id, "Team id (DDS key)")->check(common::identifier());
  own_options(app);
  add_agent_options(app, options, vehicle, cli);
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  return guarded_main(program, [&] {
    std::optional<common::Scenario> pair;
    if (common::is_fleet_file(scenario_file)) {
      const common::Fleet fleet = common::load_fleet(scenario_file);
      std::vector<std::string> ids;
      int index = -1;
      const int n = role == VehicleRole::kUav ? fleet.uav_count() : fleet.ugv_count();
      for (int i = 0; i < n; ++i) {
        const std::string& id = role == VehicleRole::kUav ? fleet.uavs[static_cast<std::size_t>(i)].id
                                                          : fleet.ugvs[static_cast<std::size_t>(i)].id;
        ids.push_back(id);
        if (id == vehicle_id) index = i;
      }
      if (index < 0) {
        std::string list;
        for (const auto& id : ids) list += (list.empty() ? "" : ", ") + id;
        throw InputError(std::string("--") + to_string(role) + "-id " + vehicle_id + ": not a " + vehicle + " of fleet " +
                         fleet.name + " (" + list + ")");
      }
      pair = role == VehicleRole::kUav ? fleet.pair(index, 0) : fleet.pair(0, index);
      options.fleet_name = fleet.name;
      options.fleet_hash = fleet.hash;
      if (role == VehicleRole::kUgv) options.fleet_chargers = fleet.ugvs[static_cast<std::size_t>(index)].chargers;
      if (!options.dds.security_dir.empty() && options.dds.security_identity.empty())
        options.dds.security_identity = vehicle_id;
    }
    apply_process_options(cli, options.dds, program);
    auto scenario = pair ? std::move(*pair) : common::load_scenario(scenario_file);
    boost::asio::io_context io;
    StopOnSignal signals(io);
    Node node(io, std::move(scenario), options);
    return signals.exit_code(node.run());
  });
}

}  // namespace rdv::dds
