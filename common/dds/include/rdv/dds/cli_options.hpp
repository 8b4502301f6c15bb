#pragma once

// Command-line options every DDS process shares (domain, transport, lease, log level).
// Header-only: include it only from a process's main, which links CLI11 and spdlog.

#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "rdv/dds/settings.hpp"

namespace rdv::dds {

struct ProcessCliOptions {
  std::string transport = "udp";
  std::string log_level = "warn";
};

inline void add_process_options(CLI::App& app, DdsSettings& dds, ProcessCliOptions& o) {
  app.add_option("--domain", dds.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--transport", o.transport, "DDS transport: udp (loopback, default), udp+shm, builtin");
  app.add_option("--lease", dds.liveliness_lease_s, "Liveliness lease [s]")->check(CLI::PositiveNumber);
  app.add_option("--log-level", o.log_level, "spdlog level (trace, debug, info, warn, error)");
}

/// Applies the parsed options: log level, transport (throws DdsError on an unknown name), name.
inline void apply_process_options(const ProcessCliOptions& o, DdsSettings& dds, const std::string& participant_name) {
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  dds.transport = parse_transport(o.transport);
  dds.participant_name = participant_name;
}

}  // namespace rdv::dds
