#include "rdv/dds/participant.hpp"

#include "rdv/dds/security.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace rdv::dds {

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kLoopback = "127.0.0.1";

rtps::Locator_t loopback_locator() {
  rtps::Locator_t locator;  // port 0: Fast DDS fills in the well-known port(s)
  locator.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(locator, kLoopback);
  return locator;
}

// UDPv4 on 127.0.0.1 only (optionally plus SHM), builtin transports off, discovery by
// unicast: metatraffic on 127.0.0.1 and initial peers 127.0.0.1 (Fast DDS expands a
// port-less peer to the ports of participant ids 0..maxInitialPeersRange-1), so no
// multicast is needed.
fdds::DomainParticipantQos loopback_qos(const DdsSettings& settings, bool with_shm) {
  // Start from the built-in defaults, not the factory's (which an XML file in the
  // environment may have changed): this transport must mean the same everywhere.
  fdds::DomainParticipantQos qos;
  qos.name(settings.participant_name);
  qos.transport().use_builtin_transports = false;

  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back(kLoopback);
  udp->maxInitialPeersRange = settings.max_initial_peers;
  qos.transport().user_transports.push_back(udp);
  if (with_shm) {
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }

  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(loopback_locator());
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(loopback_locator());
  qos.wire_protocol().participant_id = settings.participant_id;
  return qos;
}

fdds::DomainParticipantQos xml_qos(const DdsSettings& settings) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(settings.xml_profile_file) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot load Fast DDS XML profile file \"" + settings.xml_profile_file + "\"");
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(settings.xml_participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError("Fast DDS XML file \"" + settings.xml_profile_file +
                   "\" has no participant profile \"" + settings.xml_participant_profile + "\"");
  }
  if (!settings.participant_name.empty()) qos.name(settings.participant_name);
  return qos;
}

// DDS-Security 1.1 with Fast DDS's builtin plugins, from checked credentials.
void add_security(fdds::DomainParticipantQos& qos, const DdsSettings& settings) {
  const SecurityFiles f = security_files(settings.security_dir, settings.security_identity);
  check_credentials(f);
  auto& p = qos.properties().properties();
  const auto set = [&p](const std::string& name, const std::string& value) { p.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + f.identity_ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + f.certificate);
  set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + f.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + f.permissions_ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

fdds::DomainParticipantQos transport_qos(const DdsSettings& settings) {
  switch (settings.transport) {
    case Transport::kUdpLoopback:
      return loopback_qos(settings, false);
    case Transport::kUdpLoopbackShm:
      return loopback_qos(settings, true);
    case Transport::kBuiltin: {
      fdds::DomainParticipantQos qos =
          fdds::DomainParticipantFactory::get_instance()->get_default_participant_qos();
      qos.name(settings.participant_name);
      return qos;
    }
    case Transport::kXmlProfile:
      return xml_qos(settings);
  }
  throw DdsError("invalid DDS transport");
}

// Discovery Server CLIENT of the given servers (Fast DDS 2.9 API): the participant sends its
// announcement only to the servers and learns the other participants from them, so it needs no
// initial peers (they are cleared: a profile's would otherwise still be pinged) and no multicast.
// The transports stay the ones the settings chose.
void add_discovery_client(fdds::DomainParticipantQos& qos, const DdsSettings& settings) {
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
  builtin.discovery_config.m_DiscoveryServers.clear();
  builtin.initialPeersList.clear();
  for (const DiscoveryServer& s : settings.discovery_servers) {
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(static_cast<int>(s.id), server.guidPrefix)) {
      throw DdsError(std::string(kDiscoveryServerOption) + ": no GUID prefix for server id " + std::to_string(s.id));
    }
    rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(locator, s.address);
    locator.port = s.port;
    server.metatrafficUnicastLocatorList.push_back(locator);
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
}

fdds::DomainParticipantQos participant_qos(const DdsSettings& settings) {
  fdds::DomainParticipantQos qos = transport_qos(settings);
  if (!settings.discovery_servers.empty()) add_discovery_client(qos, settings);
  if (!settings.security_dir.empty()) add_security(qos, settings);
  return qos;
}

// True if nobody has the UDP port bound on 127.0.0.1 (probe bind, closed at once).
bool loopback_udp_port_free(std::uint32_t port) {
  if (port == 0 || port > 65535) return false;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool free = ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return free;
}

// Participant ids, lowest first, whose well-known unicast ports (metatraffic and user) are
// free on 127.0.0.1. Fast DDS 2.9 hands out ids from a per-process counter that never
// goes back, so without this a process that recreates participants (or several processes)
// ends up with ids beyond the initial-peer range and is never discovered without multicast.
std::vector<std::int32_t> free_participant_ids(const DdsSettings& settings,
                                               const fdds::DomainParticipantQos& qos) {
  const auto& port = qos.wire_protocol().port;
  std::vector<std::int32_t> ids;
  // A discovery-server client is found through the server whatever its id: any id whose ports
  // fit the domain's 250-port range will do (2 * 119 + 11 < 250).
  const std::uint32_t range = settings.discovery_servers.empty() ? settings.max_initial_peers : 120;
  for (std::uint32_t id = 0; id < range; ++id) {
    const std::uint32_t base =
        port.portBase + port.domainIDGain * settings.domain_id + port.participantIDGain * id;
    if (loopback_udp_port_free(base + port.offsetd1) &&
        loopback_udp_port_free(base + port.offsetd3)) {
      ids.push_back(static_cast<std::int32_t>(id));
    }
  }
  return ids;
}

fdds::DomainParticipant* create(std::uint32_t domain_id, const fdds::DomainParticipantQos& qos,
                                fdds::DomainParticipantListener* listener) {
  return fdds::DomainParticipantFactory::get_instance()->create_participant(
      domain_id, qos, listener, fdds::StatusMask::none());
}

ParticipantPrefix prefix_of(const rtps::GuidPrefix_t& p) {
  ParticipantPrefix out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = p.value[i];
  return out;
}

}  // namespace

std::string member_name(const std::string& team_id, const std::string& member_id) {
  return member_id + "@" + team_id;
}

void ParticipantDirectory::discovered(const ParticipantPrefix& prefix, std::string name) {
  std::lock_guard lock(mutex_);
  names_[prefix] = std::move(name);
}

void ParticipantDirectory::removed(const ParticipantPrefix& prefix) {
  std::lock_guard lock(mutex_);
  names_.erase(prefix);
}

std::optional<std::string> ParticipantDirectory::name_of(const ParticipantPrefix& prefix) const {
  std::lock_guard lock(mutex_);
  if (auto it = names_.find(prefix); it != names_.end()) return it->second;
  return std::nullopt;
}

std::string Participant::certified_role(const ParticipantPrefix& prefix) const {
  for (const auto& [role, key] : role_keys_)
    if (std::equal(key.begin(), key.end(), prefix.begin())) return role;
  return {};
}

void Participant::DiscoveryListener::on_participant_discovery(fdds::DomainParticipant*,
                                                             rtps::ParticipantDiscoveryInfo&& info) {
  try {
    const ParticipantPrefix prefix = prefix_of(info.info.m_guid.guidPrefix);
    switch (info.status) {
      case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
      case rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT:
        directory_.discovered(prefix, info.info.m_participantName.to_string());
        break;
      case rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      case rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        // Kept: a dropped participant's endpoints may still be reported lost afterwards and
        // must still be attributed to it. Prefixes are unique per participant incarnation.
        break;
      default:
        break;
    }
  } catch (...) {  // never into Fast DDS
  }
}

Participant::Participant(DdsSettings settings) : settings_(std::move(settings)) {
  validate(settings_);
  fdds::DomainParticipantQos qos = participant_qos(settings_);  // checks the credentials
  if (secure()) role_keys_ = role_identity_keys(settings_.security_dir);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (settings_.transport != Transport::kBuiltin && qos.wire_protocol().participant_id < 0) {
    // Unicast discovery only reaches ids below max_initial_peers: pick the lowest free one
    // ourselves; if another process takes it in the meantime, try the next.
    for (const std::int32_t id : free_participant_ids(settings_, qos)) {
      qos.wire_protocol().participant_id = id;
      participant_ = create(settings_.domain_id, qos, &discovery_listener_);
      if (participant_ != nullptr) break;
    }
    if (participant_ == nullptr) {
      spdlog::warn(
          "dds: no free participant id below {} on domain {}; letting Fast DDS choose (other "
          "processes may not discover this one without multicast)",
          settings_.max_initial_peers, settings_.domain_id);
      qos.wire_protocol().participant_id = -1;
    }
  }
  if (participant_ == nullptr) participant_ = create(settings_.domain_id, qos, &discovery_listener_);
  if (participant_ == nullptr) {
    throw DdsError("cannot create DDS participant \"" + settings_.participant_name +
                   "\" on domain " + std::to_string(settings_.domain_id) + " with transport " +
                   std::string(to_string(settings_.transport)) +
                   (settings_.discovery_servers.empty()
                        ? std::string()
                        : " as discovery server client of " + to_string(settings_.discovery_servers)) +
                   (settings_.security_dir.empty()
                        ? std::string()
                        : " and security " + settings_.security_dir + " (identity " + settings_.security_identity +
                              "): Fast DDS refused the credentials or the governance (its log says why)"));
  }
  directory_.discovered(prefix_of(participant_->guid().guidPrefix), settings_.participant_name);
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT, nullptr);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT, nullptr);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("cannot create DDS publisher/subscriber for participant \"" +
                   settings_.participant_name + "\"");
  }
  spdlog::debug("dds: participant \"{}\" on domain {} (transport {}, {})", settings_.participant_name,
                settings_.domain_id, to_string(settings_.transport),
                settings_.discovery_servers.empty() ? std::string("simple discovery")
                                                    : "discovery server client of " + to_string(settings_.discovery_servers));
}

Participant::~Participant() {
  if (const int n = live_endpoints_.load(); n != 0) {
    spdlog::error("dds: participant \"{}\" destroyed with {} Writer/Reader still alive",
                  settings_.participant_name, n);
  }
  // eProsima teardown order: contained entities (endpoints, publisher, subscriber, topics)
  // first, then the participant itself.
  if (participant_->delete_contained_entities() != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: participant \"{}\": delete_contained_entities failed",
                  settings_.participant_name);
  }
  if (fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_) !=
      ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: participant \"{}\": delete_participant failed", settings_.participant_name);
  }
}

fdds::Topic& Participant::topic(const std::string& name, fdds::TypeSupport type) {
  std::lock_guard lock(topics_mutex_);
  const std::string type_name = type.get_type_name();
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw DdsError("DDS topic \"" + name + "\" already has type " + it->second->get_type_name() +
                     ", not " + type_name);
    }
    return *it->second;
  }
  if (participant_->find_type(type_name).empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register DDS type " + type_name);
    }
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw DdsError("cannot create DDS topic \"" + name + "\" of type " + type_name);
  }
  topics_.emplace(name, topic);
  return *topic;
}

void set_intraprocess_delivery(bool enabled) {
  eprosima::fastrtps::LibrarySettingsAttributes attributes;
  attributes.intraprocess_delivery =
      enabled ? eprosima::fastrtps::INTRAPROCESS_FULL : eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(attributes);
}

}  // namespace rdv::dds
