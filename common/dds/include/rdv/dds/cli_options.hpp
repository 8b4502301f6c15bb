#pragma once

// Command-line options every DDS process shares (domain, transport, lease, log level).
// Header-only: include it only from a process's main, which links CLI11 and spdlog.

#include <cmath>
#include <string>


#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "rdv/dds/lifecycle.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/dds/settings.hpp"

namespace rdv::dds {

/// The bounds every wait option shares [s]: at least 1 ms, at most a week (docs/input_validation.md).
inline constexpr double kMinWaitS = 0.001;
inline constexpr double kMaxWaitS = 7 * 24 * 3600.0;
/// --time-scale: 0 (event-driven) or x times real time in [kMinTimeScale, kMaxTimeScale].
inline constexpr double kMinTimeScale = 1e-3;
inline constexpr double kMaxTimeScale = 1e3;

/// A time or scale option: a finite number in [lo, hi]; with `zero_means` (what 0 stands for),
/// also exactly 0. NaN, inf, negative and huge values are one clear error (exit 2).
inline CLI::Validator finite_in(double lo, double hi, const std::string& zero_means = {}) {
  return common::finite_range(lo, hi, "", !zero_means.empty());
}
/// A duration option [s] where 0 means "none" (--timeout).
inline CLI::Validator wait_seconds() { return common::finite_range(kMinWaitS, kMaxWaitS, " s", true); }
/// The pacing option: 0 (event-driven) or x times real time.
inline CLI::Validator time_scale() { return common::finite_range(kMinTimeScale, kMaxTimeScale, "", true); }

struct ProcessCliOptions;

/// --peer-wait / --planner-wait and --recovery-timeout (the bounds of the lifecycle's waits).
inline void add_bound_options(CLI::App& app, LifecycleBounds& b, const std::string& peer_wait_name,
                              const std::string& peer_wait_help) {
  b.peer_wait_option = peer_wait_name;
  app.add_option(peer_wait_name, b.peer_wait_s, peer_wait_help)->check(finite_in(kMinWaitS, kMaxWaitS))->capture_default_str();
  app.add_option("--recovery-timeout", b.recovery_timeout_s,
                 "A lost peer (liveliness) must be back within this [s] or the mission ends naming it (0: at once)")
      ->check(finite_in(kMinWaitS, kMaxWaitS, "end at once"))
      ->capture_default_str();
}

/// Parses the command line; returns the exit code to end with (0 after --help, 2 for a bad
/// command line with CLI11's message), or -1 to go on.
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return common::usage_exit(app, e);
  }
  return -1;
}

struct ProcessCliOptions {
  std::string transport = "udp";
  std::string discovery_server;  ///< --discovery-server's value as given (empty: simple discovery)
  std::string log_level = "warn";
  bool ros2 = false;
};

/// The participant profile --dds-profile selects when --dds-profile-name is not given (the name
/// launch_scripts/netns_hosts.sh writes).
inline constexpr const char* kDefaultXmlParticipantProfile = "rdv";

inline void add_process_options(CLI::App& app, DdsSettings& dds, ProcessCliOptions& o) {
  app.add_option("--domain", dds.domain_id, "DDS domain id")->check(common::count_range(0, 232));
  app.add_option("--transport", o.transport,
                 "DDS transport: udp (loopback, default), udp+shm, builtin, xml (needs --dds-profile)");
  app.add_option("--dds-profile", dds.xml_profile_file,
                 "Fast DDS XML profile file for the participant (selects the xml transport), e.g. the "
                 "per-host files of launch_scripts/netns_hosts.sh")
      ->check(CLI::ExistingFile);
  app.add_option("--dds-profile-name", dds.xml_participant_profile,
                 std::string("Participant profile in --dds-profile (default \"") + kDefaultXmlParticipantProfile + "\")")
      ->needs("--dds-profile");
  app.add_option("--security", dds.security_dir,
                 "DDS-Security credentials folder (launch_scripts/make_credentials.sh); the process uses "
                 "its role's identity in it (docs/security.md)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--security-identity", dds.security_identity,
                 "Identity in --security to use instead of the process's role (planner, uav, ugv)")
      ->needs("--security");
  app.add_option("--lease", dds.liveliness_lease_s, "Liveliness lease [s] (a peer silent this long is lost)")
      ->check(common::finite_range(kMinLeaseS, kMaxLeaseS, " s"));
  app.add_option(kDiscoveryServerOption, o.discovery_server,
                 "Fast DDS Discovery Server(s) to discover the others through, HOST:PORT[,HOST:PORT...] (the i-th "
                 "the server started with `fast-discovery-server -i i`); the participant is their CLIENT and "
                 "probes no initial peers (docs/distributed.md, \"Discovery Server\")")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              (void)parse_discovery_servers(text);
              return {};
            } catch (const DdsError& e) {  // "--discovery-server TEXT: why": CLI11 names the option itself
              const std::string prefix = std::string(kDiscoveryServerOption) + " " + text + ": ";
              const std::string m = e.what();
              return m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m;
            }
          },
          "HOST:PORT[,HOST:PORT...]"));
  app.add_option("--max-initial-peers", dds.max_initial_peers,
                 "Simple discovery on the loopback transports: how many participant ids (ports) on 127.0.0.1 are "
                 "probed; keep it above the participants per host and domain (3 per team, the view 1 more)")
      ->check(common::count_range(1, 120))
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, "spdlog level (trace, debug, info, warn, error)");
  app.add_flag("--ros2", o.ros2,
               "ROS 2 naming: topics rt/rdv/..., types rdv_msgs::msg::dds_::..._, keyless (ros2/rdv_msgs, "
               "docs/interop.md); every process of the mission needs it");
}

/// The identity a process takes from a credentials folder: its role, from the program name
/// (rdv_planner -> planner, rdv_uav_agent -> uav, rdv_ugv_agent -> ugv).
inline std::string security_role(std::string program) {
  if (program.rfind("rdv_", 0) == 0) program.erase(0, 4);
  if (const auto n = program.size(); n > 6 && program.compare(n - 6, 6, "_agent") == 0) program.erase(n - 6);
  return program;
}

/// Applies the parsed options: log level, transport (throws DdsError on an unknown name), name,
/// naming mode.
inline void apply_process_options(const ProcessCliOptions& o, DdsSettings& dds, const std::string& participant_name) {
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  dds.transport = parse_transport(o.transport);
  if (!dds.xml_profile_file.empty()) {
    if (o.transport != "udp" && dds.transport != Transport::kXmlProfile) {
      throw DdsError("--dds-profile selects the xml transport; it cannot be combined with --transport " + o.transport);
    }
    dds.transport = Transport::kXmlProfile;
    if (dds.xml_participant_profile.empty()) dds.xml_participant_profile = kDefaultXmlParticipantProfile;
  }
  if (!o.discovery_server.empty()) dds.discovery_servers = parse_discovery_servers(o.discovery_server);
  dds.participant_name = participant_name;
  dds.naming = o.ros2 ? Naming::kRos2 : Naming::kNative;
  if (!dds.security_dir.empty() && dds.security_identity.empty()) dds.security_identity = security_role(participant_name);
  validate(dds);  // combinations (e.g. --discovery-server off loopback with the udp transport): before anything starts
}

}  // namespace rdv::dds
