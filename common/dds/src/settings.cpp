#include "rdv/dds/settings.hpp"

#include <string>

namespace rdv::dds {

Transport parse_transport(std::string_view text) {
  if (text == "udp" || text == "udp_loopback") return Transport::kUdpLoopback;
  if (text == "udp+shm" || text == "udp_loopback_shm") return Transport::kUdpLoopbackShm;
  if (text == "builtin") return Transport::kBuiltin;
  if (text == "xml" || text == "xml_profile") return Transport::kXmlProfile;
  throw DdsError("unknown DDS transport \"" + std::string(text) +
                 "\" (expected udp, udp+shm, builtin or xml)");
}

std::string_view to_string(Transport transport) noexcept {
  switch (transport) {
    case Transport::kUdpLoopback:
      return "udp";
    case Transport::kUdpLoopbackShm:
      return "udp+shm";
    case Transport::kBuiltin:
      return "builtin";
    case Transport::kXmlProfile:
      return "xml";
  }
  return "unknown";
}

std::string_view to_string(Naming naming) noexcept {
  switch (naming) {
    case Naming::kNative:
      return "native";
    case Naming::kRos2:
      return "ros2";
  }
  return "unknown";
}

void validate(const DdsSettings& settings) {
  // RTPS well-known ports: 7400 + 250 * domain + offsets must stay below 65536.
  if (settings.domain_id > 232) {
    throw DdsError("DDS domain id " + std::to_string(settings.domain_id) +
                   " out of range (0..232)");
  }
  if (!(settings.liveliness_lease_s > 0.0)) {
    throw DdsError("DDS liveliness lease must be positive, got " +
                   std::to_string(settings.liveliness_lease_s) + " s");
  }
  if (!(settings.liveliness_lease_s >= kMinLeaseS && settings.liveliness_lease_s <= kMaxLeaseS)) {
    throw DdsError("DDS liveliness lease must be in [" + std::to_string(kMinLeaseS) + ", " +
                   std::to_string(kMaxLeaseS) + "] s, got " + std::to_string(settings.liveliness_lease_s) + " s");
  }
  if (settings.transport == Transport::kXmlProfile) {
    if (settings.xml_profile_file.empty()) {
      throw DdsError("DDS transport xml needs an XML profile file");
    }
    if (settings.xml_participant_profile.empty()) {
      throw DdsError("DDS transport xml needs a participant profile name (e.g. rdv_udp_loopback)");
    }
  }
  if (!settings.security_dir.empty() && settings.security_identity.empty()) {
    throw DdsError("DDS security needs an identity (planner, uav or ugv) besides the folder " +
                   settings.security_dir);
  }
  if (settings.max_initial_peers == 0) {
    throw DdsError("DDS max_initial_peers must be at least 1");
  }
}

std::string endpoint_refusal_hint(const DdsSettings& settings) {
  if (settings.security_dir.empty()) return " (inconsistent QoS?)";
  return " (not permitted by the DDS-Security permissions of identity \"" + settings.security_identity + "\" in " +
         settings.security_dir + ", or inconsistent QoS)";
}

}  // namespace rdv::dds
