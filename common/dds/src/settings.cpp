#include "rdv/dds/settings.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <set>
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

namespace {

[[noreturn]] void bad_server(std::string_view text, const std::string& why) {
  throw DdsError(std::string(kDiscoveryServerOption) + " " + std::string(text) + ": " + why +
                 " (expected HOST:PORT[,HOST:PORT...], the i-th entry the server started with -i i)");
}

// The IPv4 address `host` is or resolves to; empty when it does not.
std::string ipv4_of(const std::string& host) {
  in_addr a{};
  if (::inet_pton(AF_INET, host.c_str(), &a) == 1) return host;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) return {};
  char buf[INET_ADDRSTRLEN] = {};
  const auto* sin = reinterpret_cast<const sockaddr_in*>(res->ai_addr);
  const bool ok = ::inet_ntop(AF_INET, &sin->sin_addr, buf, sizeof buf) != nullptr;
  ::freeaddrinfo(res);
  return ok ? std::string(buf) : std::string();
}

bool is_loopback_ipv4(const std::string& address) {
  in_addr a{};
  return ::inet_pton(AF_INET, address.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

}  // namespace

std::vector<DiscoveryServer> parse_discovery_servers(std::string_view text) {
  if (text.empty()) bad_server(text, "no server given");
  std::vector<DiscoveryServer> out;
  std::set<std::pair<std::string, std::uint16_t>> seen;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = text.find(',', from);
    const std::string entry(text.substr(from, comma == std::string_view::npos ? std::string_view::npos : comma - from));
    const std::string which = "entry " + std::to_string(out.size()) + " \"" + entry + "\"";
    if (entry.empty()) bad_server(text, "entry " + std::to_string(out.size()) + " is empty");
    const std::size_t colon = entry.rfind(':');
    if (colon == std::string::npos) bad_server(text, which + " has no :PORT");
    DiscoveryServer s;
    s.id = static_cast<std::uint32_t>(out.size());
    s.host = entry.substr(0, colon);
    const std::string port = entry.substr(colon + 1);
    if (s.host.empty()) bad_server(text, which + " has no host");
    if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
        std::stoul(port) < 1 || std::stoul(port) > 65535)
      bad_server(text, which + ": the port must be an integer in [1, 65535], got \"" + port + "\"");
    s.port = static_cast<std::uint16_t>(std::stoul(port));
    s.address = ipv4_of(s.host);
    if (s.address.empty()) bad_server(text, which + ": \"" + s.host + "\" is not an IPv4 address or a host name that resolves to one");
    if (!seen.emplace(s.address, s.port).second) bad_server(text, which + " is given twice");
    if (out.size() >= 256) bad_server(text, "more than 256 servers (server ids are 0..255)");
    out.push_back(std::move(s));
    if (comma == std::string_view::npos) break;
    from = comma + 1;
  }
  return out;
}

std::string to_string(const std::vector<DiscoveryServer>& servers) {
  std::string out;
  for (const auto& s : servers) out += (out.empty() ? "" : ",") + s.host + ":" + std::to_string(s.port);
  return out;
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
  if (!settings.discovery_servers.empty() && !settings.security_dir.empty()) {
    throw DdsError(std::string(kDiscoveryServerOption) +
                   " cannot be combined with --security: Fast DDS 2.9 has no secure Discovery Server (it came with "
                   "2.10; here a secure client finds nobody through a server and aborts in SecurityManager at exit, "
                   "a server given credentials aborts within seconds): use simple discovery with --security, or the "
                   "server without it (docs/security.md)");
  }
  if (settings.transport == Transport::kUdpLoopback || settings.transport == Transport::kUdpLoopbackShm) {
    for (const auto& s : settings.discovery_servers)
      if (!is_loopback_ipv4(s.address))
        throw DdsError(std::string(kDiscoveryServerOption) + " " + to_string(settings.discovery_servers) + ": server " +
                       s.host + ":" + std::to_string(s.port) + " is not on 127.0.0.0/8, and the " +
                       std::string(to_string(settings.transport)) +
                       " transport talks on 127.0.0.1 only: for a server on another host use --dds-profile FILE (or "
                       "--transport builtin)");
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
