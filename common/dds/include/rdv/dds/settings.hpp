#pragma once

// DDS settings shared by every rdv process: domain, transport, participant name and the
// liveliness lease. Parsed from the command line by the node mains.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rdv/common/error.hpp"

namespace rdv::dds {

/// Misuse or failure of the DDS layer (bad transport name, participant or endpoint that
/// could not be created, topic re-registered with another type). Caught at `main`.
class DdsError : public rdv::Error {
 public:
  using rdv::Error::Error;
};

/// How a participant talks to the others.
enum class Transport {
  /// UDPv4 restricted to the 127.0.0.1 interface, Fast DDS builtin transports disabled,
  /// discovery by unicast to 127.0.0.1 (no multicast needed). Always works; the default.
  kUdpLoopback,
  /// As kUdpLoopback plus the shared-memory transport for user data between processes of
  /// one host. Needs a working /dev/shm; if shared memory cannot be set up Fast DDS logs
  /// an error and the participant runs on UDP alone.
  kUdpLoopbackShm,
  /// Fast DDS defaults (UDPv4 on every interface + SHM, multicast discovery). Honours
  /// FASTRTPS_DEFAULT_PROFILES_FILE / DEFAULT_FASTRTPS_PROFILES.xml like any Fast DDS app.
  kBuiltin,
  /// Participant QoS taken from a Fast DDS XML profile file (`xml_profile_file`) and a
  /// named participant profile (`xml_participant_profile`); see launch_scripts/fastdds_*.xml.
  kXmlProfile,
};

/// How the rdv topics and types are named on the wire (docs/interop.md). The C++ types, the
/// serialized bytes and the QoS are the same in both modes; only the names and the key differ.
enum class Naming {
  /// Topic `rdv/<name>`, type `rdv::msg::<Type>` (the IDL's scoped name), keyed by the IDL's
  /// @key fields (team, vehicle). The default.
  kNative,
  /// ROS 2 (rosidl/rmw) conventions: topic `rt/rdv/<name>` (ROS topic `/rdv/<name>`), type
  /// `rdv_msgs::msg::dds_::<Type>_`, keyless (ROS 2 messages have no keys; the team and vehicle
  /// ids stay fields every reader filters on). Matches the package ros2/rdv_msgs.
  kRos2,
};

/// The liveliness lease's range [s]: a shorter lease spins a core on heartbeats (1e-9 s did),
/// a longer one detects a lost peer only after an hour.
inline constexpr double kMinLeaseS = 0.1;
inline constexpr double kMaxLeaseS = 3600.0;

/// One Fast DDS Discovery Server a participant is a client of (--discovery-server). The server's
/// GUID prefix is the one `fast-discovery-server -i ID` (`fastdds discovery -i ID`) gives it: the
/// position of the server in the option's list, as in ROS_DISCOVERY_SERVER.
struct DiscoveryServer {
  std::uint32_t id = 0;   ///< server id (0..255): its GUID prefix 44.53.<id>.5f.45.50.52.4f.53.49.4d.41
  std::string host;       ///< as written (an IPv4 address or a host name)
  std::string address;    ///< the IPv4 address it resolved to
  std::uint16_t port = 0; ///< its UDP port (`-p`; fast-discovery-server's default is 11811)
};

/// The option's name, used in every message about it.
inline constexpr const char* kDiscoveryServerOption = "--discovery-server";

/// Settings for one DomainParticipant.
struct DdsSettings {
  std::uint32_t domain_id = 0;
  Transport transport = Transport::kUdpLoopback;
  /// Participant name as seen by discovery tools. For kXmlProfile an empty name keeps the
  /// profile's name.
  std::string participant_name = "rdv";
  /// Writer liveliness lease (AUTOMATIC kind) used by every QoS helper. A reader reports a
  /// writer as lost when it is silent for this long (or at once if it leaves cleanly).
  double liveliness_lease_s = 2.0;
  /// Only for kXmlProfile: the Fast DDS XML file and the participant profile in it, e.g.
  /// launch_scripts/fastdds_udp_loopback.xml / "rdv_udp_loopback" or
  /// launch_scripts/fastdds_udp_shm.xml / "rdv_udp_shm".
  std::string xml_profile_file;
  std::string xml_participant_profile;
  /// RTPS participant id (selects the participant's well-known ports). -1: for the loopback
  /// and XML transports the lowest id in [0, max_initial_peers) whose unicast ports on
  /// 127.0.0.1 are free (Fast DDS 2.9 itself never reuses ids within a process); for
  /// kBuiltin Fast DDS's own choice.
  std::int32_t participant_id = -1;
  /// Loopback transports: how many participant ids (ports) on 127.0.0.1 are probed during
  /// discovery. Processes whose participants get a higher id are not found without
  /// multicast, so keep this above the number of participants per host and domain.
  std::uint32_t max_initial_peers = 16;
  /// DDS-Security (docs/security.md): a folder made by launch_scripts/make_credentials.sh, or
  /// empty for none. With it the participant authenticates (PKI-DH), is access-controlled
  /// (Access-Permissions) and encrypts (AES-GCM-GMAC) as the governance says.
  std::string security_dir;
  /// Whose identity in security_dir the participant takes: the file prefix (planner, uav, ugv).
  std::string security_identity;
  /// Topic and type naming (native rdv names, or ROS 2's); every process of a mission must use
  /// the same, or they do not see each other.
  Naming naming = Naming::kNative;
  /// Empty: simple discovery (unicast probing of max_initial_peers ids for the loopback
  /// transports, the transport's or profile's own otherwise). Else the participant is a Fast DDS
  /// Discovery Server CLIENT of these servers (docs/distributed.md, "Discovery Server"): it
  /// announces itself only to them and learns the others from them; initial peers are not used.
  std::vector<DiscoveryServer> discovery_servers;
};

/// Parses --discovery-server's value: HOST:PORT[,HOST:PORT...], the i-th entry being the server
/// started with `-i i`. HOST is an IPv4 address or a name that resolves to one; PORT 1..65535.
/// Throws DdsError (the message names the option and the bad entry) otherwise.
std::vector<DiscoveryServer> parse_discovery_servers(std::string_view text);

/// "127.0.0.1:11811,10.0.0.2:11811" (the servers as the option takes them).
std::string to_string(const std::vector<DiscoveryServer>& servers);

/// Parses a transport name: "udp" (or "udp_loopback"), "udp+shm" (or "udp_loopback_shm"),
/// "builtin", "xml" (or "xml_profile"). Throws DdsError naming the bad value otherwise.
Transport parse_transport(std::string_view text);

/// Canonical CLI name of a transport ("udp", "udp+shm", "builtin", "xml").
std::string_view to_string(Transport transport) noexcept;

/// "native" or "ros2".
std::string_view to_string(Naming naming) noexcept;

/// Throws DdsError if the settings cannot work (e.g. kXmlProfile without a file, a lease
/// outside [kMinLeaseS, kMaxLeaseS] or NaN, a domain id above 232).
void validate(const DdsSettings& settings);

/// Why a DataWriter/DataReader may have been refused: " (inconsistent QoS?)", and with security
/// on also that the identity's permissions may not allow the topic.
std::string endpoint_refusal_hint(const DdsSettings& settings);

}  // namespace rdv::dds
