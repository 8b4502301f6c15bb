#pragma once

// Command-line options every DDS process shares (domain, transport, lease, log level).
// Header-only: include it only from a process's main, which links CLI11 and spdlog.

#include <string>


#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "rdv/common/cli_checks.hpp"
#include "rdv/dds/settings.hpp"

namespace rdv::dds {

/// The stated range of every process duration and scale (docs/input_validation.md). Each is
/// finite: NaN, +-inf, negative and huge values are one clear error and exit 2.
inline constexpr double kMaxWaitS = 1e6;       ///< --timeout, --planner-wait: 11.6 days (0: none)
inline constexpr double kMinTimeScale = 1e-3;  ///< --time-scale: 0 (event-driven) or [1e-3, 1e3]
inline constexpr double kMaxTimeScale = 1e3;

/// A duration option [s]: 0 (off) or finite in (0, kMaxWaitS].
inline CLI::Validator wait_seconds() { return common::finite_range(0.0, kMaxWaitS, " s"); }
/// The pacing option: 0 (event-driven) or x times real time in [kMinTimeScale, kMaxTimeScale].
inline CLI::Validator time_scale() { return common::finite_range(kMinTimeScale, kMaxTimeScale, "", true); }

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
  std::string log_level = "warn";
};

inline void add_process_options(CLI::App& app, DdsSettings& dds, ProcessCliOptions& o) {
  app.add_option("--domain", dds.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--transport", o.transport, "DDS transport: udp (loopback, default), udp+shm, builtin");
  app.add_option("--lease", dds.liveliness_lease_s, "Liveliness lease [s]")
      ->check(common::finite_range(kMinLeaseS, kMaxLeaseS, " s"));
  app.add_option("--log-level", o.log_level, "spdlog level (trace, debug, info, warn, error)");
}

/// Applies the parsed options: log level, transport (throws DdsError on an unknown name), name.
inline void apply_process_options(const ProcessCliOptions& o, DdsSettings& dds, const std::string& participant_name) {
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  dds.transport = parse_transport(o.transport);
  dds.participant_name = participant_name;
}

}  // namespace rdv::dds
