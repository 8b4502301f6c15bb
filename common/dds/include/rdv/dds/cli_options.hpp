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

/// The participant profile --dds-profile selects when --dds-profile-name is not given (the name
/// launch_scripts/netns_hosts.sh writes).
inline constexpr const char* kDefaultXmlParticipantProfile = "rdv";

inline void add_process_options(CLI::App& app, DdsSettings& dds, ProcessCliOptions& o) {
  app.add_option("--domain", dds.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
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
  app.add_option("--lease", dds.liveliness_lease_s, "Liveliness lease [s]")->check(CLI::PositiveNumber);
  app.add_option("--log-level", o.log_level, "spdlog level (trace, debug, info, warn, error)");
}

/// The identity a process takes from a credentials folder: its role, from the program name
/// (rdv_planner -> planner, rdv_uav_agent -> uav, rdv_ugv_agent -> ugv).
inline std::string security_role(std::string program) {
  if (program.rfind("rdv_", 0) == 0) program.erase(0, 4);
  if (const auto n = program.size(); n > 6 && program.compare(n - 6, 6, "_agent") == 0) program.erase(n - 6);
  return program;
}

/// Applies the parsed options: log level, transport (throws DdsError on an unknown name), name.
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
  dds.participant_name = participant_name;
  if (!dds.security_dir.empty() && dds.security_identity.empty()) dds.security_identity = security_role(participant_name);
}

}  // namespace rdv::dds
