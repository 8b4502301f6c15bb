// DDS-Security over real Fast DDS on UDP loopback, with credentials made by
// launch_scripts/make_credentials.sh for this test process (docs/security.md): authenticated
// participants exchange data; a participant without credentials sees nothing and reaches
// nothing; a role cannot create endpoints its permissions do not grant; foreign, expired and
// badly signed credentials are refused in one line that names the file.

#include <arpa/inet.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "rdv/dds/dds.hpp"
#include "rdv/dds/security.hpp"
#include "rdv_test/test_domain.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace rdv::dds;
using rdv::msg::MissionAnnouncement;
using rdv::msg::UavCommand;

constexpr auto kTimeout = 20s;
// How long a participant that must see nothing is watched, while the secure ones do match.
constexpr auto kWatch = 3s;

std::uint32_t test_domain() { return rdv::test::unique_test_domain(); }
std::string test_team() { return "sec-" + std::to_string(::getpid()); }

fs::path work() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("rdv-security-test-" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

/// Credentials made once per name by the project's script; extra arguments go to it.
fs::path credentials(const std::string& name, const std::string& extra = "") {
  const fs::path dir = work() / name;
  if (fs::exists(dir / "governance.p7s")) return dir;
  const std::string cmd = std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/make_credentials.sh --out " + dir.string() +
                          " --team " + test_team() + " " + extra + " > " + (work() / (name + ".log")).string() + " 2>&1";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("make_credentials.sh failed: " + cmd);
  return dir;
}

/// A copy of credentials folder `from` as work()/name, to tamper with.
fs::path copy_of(const fs::path& from, const std::string& name) {
  const fs::path to = work() / name;
  fs::create_directories(to);
  fs::copy(from, to, fs::copy_options::overwrite_existing | fs::copy_options::recursive);
  return to;
}

DdsSettings secure(const std::string& identity, const fs::path& dir) {
  DdsSettings s;
  s.domain_id = test_domain();
  s.participant_name = "rdv_" + identity;
  s.security_dir = dir.string();
  s.security_identity = identity;
  return s;
}

DdsSettings insecure(const std::string& name) {
  DdsSettings s;
  s.domain_id = test_domain();
  s.participant_name = name;
  return s;
}

MissionAnnouncement announcement(std::uint64_t seq) {
  MissionAnnouncement a;
  a.team_id(test_team());
  a.seq(seq);
  a.scenario_name("toy");
  a.planner_id("planner");
  return a;
}

/// The one-line error of creating a participant with these settings ("" if it was created).
std::string refusal(const DdsSettings& s) {
  try {
    Participant p(s);
  } catch (const DdsError& e) {
    return e.what();
  }
  return "";
}

TEST(Security, AuthenticatedParticipantsExchangeEncryptedData) {
  const fs::path dir = credentials("team");
  Participant planner(secure("planner", dir));
  Participant uav(secure("uav", dir));
  std::atomic<int> got{0};
  Reader<MissionAnnouncement> reader(uav, [&](const MissionAnnouncement& m) {
    if (m.team_id() == test_team()) ++got;
  });
  Writer<MissionAnnouncement> writer(planner);
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout)) << "secure writer never matched the secure reader";
  ASSERT_TRUE(writer.write(announcement(1)));
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (got.load() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(got.load(), 1);
}

TEST(Security, ParticipantWithoutCredentialsDiscoversAndReachesNothing) {
  const fs::path dir = credentials("team");
  Participant planner(secure("planner", dir));
  Participant uav(secure("uav", dir));
  Participant rogue(insecure("rogue"));

  std::atomic<int> rogue_got{0}, uav_got{0};
  Reader<MissionAnnouncement> rogue_reader(rogue, [&](const MissionAnnouncement&) { ++rogue_got; });
  Writer<UavCommand> rogue_writer(rogue);
  Reader<UavCommand> uav_commands(uav, [&](const UavCommand&) { ++uav_got; });
  Reader<MissionAnnouncement> uav_reader(uav, [](const MissionAnnouncement&) {});
  Writer<MissionAnnouncement> writer(planner);

  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout)) << "the secure pair never matched";
  const auto until = std::chrono::steady_clock::now() + kWatch;
  std::uint64_t seq = 1;
  while (std::chrono::steady_clock::now() < until) {  // keep both sides talking while we watch
    writer.write(announcement(seq++));
    UavCommand c;
    c.team_id(test_team());
    c.vehicle_id("uav1");
    c.action(3);
    rogue_writer.write(c);
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(writer.matched_count(), 1u) << "the planner's writer matched a participant without credentials";
  EXPECT_EQ(rogue_reader.matched_count(), 0u);
  EXPECT_EQ(rogue_writer.matched_count(), 0u);
  EXPECT_EQ(uav_commands.matched_count(), 0u);
  EXPECT_EQ(rogue_got.load(), 0);
  EXPECT_EQ(uav_got.load(), 0);
}

TEST(Security, RoleCannotCreateEndpointsItsPermissionsDoNotGrant) {
  const fs::path dir = credentials("team");
  Participant ugv(secure("ugv", dir));
  for (const auto& make : {+[](Participant& p) { Writer<UavCommand> w(p); },
                           +[](Participant& p) { Writer<MissionAnnouncement> w(p); }}) {
    try {
      make(ugv);
      ADD_FAILURE() << "the UGV identity created a writer its permissions do not grant";
    } catch (const DdsError& e) {
      EXPECT_NE(std::string(e.what()).find("not permitted by the DDS-Security permissions of identity \"ugv\""),
                std::string::npos)
          << e.what();
    }
  }
  // What it is granted still works.
  EXPECT_NO_THROW({ Reader<UavCommand> r(ugv, [](const UavCommand&) {}); });
}

// A UGV whose own node was tampered with: its genuine identity, but a permissions document that
// grants it the UAV command topic, signed (with a re-signed governance) by a permissions CA of
// the attacker's. Its own participant accepts that, so it gets a writer past the local check;
// the mission's participants check its permissions against the real permissions CA and never
// match it.
TEST(Security, WriterForcedPastTheLocalCheckIsNotMatchedByOthers) {
  const fs::path team = credentials("team");
  const fs::path attacker = credentials("other-ca");
  const fs::path forced = work() / "forced";
  fs::create_directories(forced);
  for (const char* f : {"identity_ca.pem", "ugv.cert.pem", "ugv.key.pem", "governance.xml"})
    fs::copy_file(team / f, forced / f, fs::copy_options::overwrite_existing);
  fs::copy_file(attacker / "permissions_ca.pem", forced / "permissions_ca.pem", fs::copy_options::overwrite_existing);
  const std::string key = (attacker / "permissions_ca.key.pem").string();
  const std::string ca = (attacker / "permissions_ca.pem").string();
  const std::string f = forced.string();
  const std::string cmd =
      "sed 's|<topic>rdv/ugv_state</topic>|<topic>rdv/ugv_state</topic><topic>rdv/uav_command</topic>|' " +
      (team / "ugv.permissions.xml").string() + " > " + f + "/ugv.permissions.xml && " +
      "openssl smime -sign -in " + f + "/ugv.permissions.xml -text -out " + f + "/ugv.permissions.p7s -signer " + ca +
      " -inkey " + key + " && openssl smime -sign -in " + f + "/governance.xml -text -out " + f +
      "/governance.p7s -signer " + ca + " -inkey " + key;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  Participant uav(secure("uav", team));
  std::atomic<int> got{0};
  Reader<UavCommand> commands(uav, [&](const UavCommand&) { ++got; });
  Participant ugv(secure("ugv", forced));
  Writer<UavCommand> w(ugv);  // past its own (tampered) access control
  const auto until = std::chrono::steady_clock::now() + kWatch;
  while (std::chrono::steady_clock::now() < until) {
    UavCommand c;
    c.team_id(test_team());
    c.vehicle_id("uav1");
    c.action(3);
    w.write(c);
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(w.matched_count(), 0u);
  EXPECT_EQ(commands.matched_count(), 0u);
  EXPECT_EQ(got.load(), 0);
}

// With ROS 2 naming (topics rt/rdv/*, docs/interop.md) the same grants hold: the credentials name
// each topic both ways, and still only what the role needs.
TEST(Security, Ros2NamesAreGrantedPerRoleAsTheNativeOnes) {
  const fs::path dir = credentials("team");
  auto ros2 = [&](const std::string& identity) {
    DdsSettings s = secure(identity, dir);
    s.naming = Naming::kRos2;
    return s;
  };
  Participant planner(ros2("planner"));
  Participant uav(ros2("uav"));
  std::atomic<int> got{0};
  Reader<MissionAnnouncement> reader(uav, [&](const MissionAnnouncement& m) {
    if (m.team_id() == test_team()) ++got;
  });
  Writer<MissionAnnouncement> writer(planner);
  EXPECT_EQ(writer.topic_name(), "rt/rdv/mission_announcement");
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout)) << "secure ROS 2-named writer never matched";
  ASSERT_TRUE(writer.write(announcement(1)));
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (got.load() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(got.load(), 1);

  Participant ugv(ros2("ugv"));
  try {
    Writer<UavCommand> w(ugv);
    ADD_FAILURE() << "the UGV identity created a writer of rt/rdv/uav_command";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("rt/rdv/uav_command"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW({ Reader<UavCommand> r(ugv, [](const UavCommand&) {}); });
}

// The governance make_credentials.sh writes (docs/security.md, "Protection kinds"): only
// authenticated participants join; discovery and liveliness encrypted; every rdv topic, in both
// namings, with discovery and liveliness protection, read and write access control and its
// samples' payload encrypted — the one protection Fast DDS 2.9 enforces on what it receives (the
// test below) — and neither the submessage nor the RTPS-message layer on top of it.
TEST(Security, GovernanceEncryptsDiscoveryLivelinessAndEverySamplesPayload) {
  const fs::path dir = credentials("team");
  std::ifstream in(dir / "governance.xml");
  const std::string g((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto count = [&g](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = g.find(what); at != std::string::npos; at = g.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<allow_unauthenticated_participants>false<"), 1u);
  EXPECT_EQ(count("<enable_join_access_control>true<"), 1u);
  EXPECT_EQ(count("<discovery_protection_kind>ENCRYPT<"), 1u);
  EXPECT_EQ(count("<liveliness_protection_kind>ENCRYPT<"), 1u);
  EXPECT_EQ(count("<rtps_protection_kind>NONE<"), 1u);
  EXPECT_EQ(count("<topic_rule>"), 2u);
  EXPECT_EQ(count("<topic_expression>rdv/*<"), 1u);
  EXPECT_EQ(count("<topic_expression>rt/rdv/*<"), 1u);
  for (const char* on : {"<enable_discovery_protection>true<", "<enable_liveliness_protection>true<",
                         "<enable_read_access_control>true<", "<enable_write_access_control>true<",
                         "<data_protection_kind>ENCRYPT<", "<metadata_protection_kind>NONE<"})
    EXPECT_EQ(count(on), 2u) << on;
}

// A forged sample: an RTPS message built by hand, in the clear, that names the planner's command
// writer (its GUID, which the wire shows) and the next sequence number, sent to every user-data
// port of the domain on 127.0.0.1 — what anyone who can send UDP to the UAV can do without
// credentials. Without DDS-Security it is delivered (so the forgery is well-formed); with the
// governance of make_credentials.sh it must not be: Fast DDS 2.9 hands a clear submessage to a
// reader whose metadata is protected (it enforces nothing at that layer; later versions drop it),
// and only the payload protection (data_protection_kind, an AES-GCM tag on the serialized sample)
// makes the forged sample fail (docs/security.md, "Protection kinds").
namespace forge {

void put32(std::vector<unsigned char>& b, std::uint32_t v) {  // little endian
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

std::vector<unsigned char> message(const eprosima::fastrtps::rtps::GUID_t& writer, std::uint32_t sn,
                                   const UavCommand& sample) {
  auto type = type_support<UavCommand>(Naming::kNative);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.get_serialized_size_provider(
      const_cast<UavCommand*>(&sample))());
  if (!type.serialize(const_cast<UavCommand*>(&sample), &payload)) throw std::runtime_error("serialize");
  std::vector<unsigned char> b = {'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0f};
  b.insert(b.end(), writer.guidPrefix.value, writer.guidPrefix.value + 12);
  // DATA: flags E (little endian) | D (data), extraFlags 0, octetsToInlineQos 16, readerId
  // ENTITYID_UNKNOWN (every matched reader), writerId, writerSN, then the serialized payload.
  const std::uint32_t body = 4 + 4 + 4 + 8 + payload.length;
  b.push_back(0x15);
  b.push_back(0x05);
  b.push_back(static_cast<unsigned char>(body & 0xff));
  b.push_back(static_cast<unsigned char>(body >> 8));
  b.insert(b.end(), {0, 0, 16, 0});
  b.insert(b.end(), {0, 0, 0, 0});
  b.insert(b.end(), writer.entityId.value, writer.entityId.value + 4);
  put32(b, 0);
  put32(b, sn);
  b.insert(b.end(), payload.data, payload.data + payload.length);
  return b;
}

// To the user unicast port (7400 + 250 d + 11 + 2 i) of participant ids 0..15 on 127.0.0.1.
void send_to_domain(const std::vector<unsigned char>& m, std::uint32_t domain) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  for (std::uint32_t id = 0; id < 16; ++id) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * domain + 11 + 2 * id));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::sendto(fd, m.data(), m.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  ::close(fd);
}

/// Samples with vehicle id "forged" the UAV's reader delivered after one forged message.
int forged_delivered(const DdsSettings& planner_settings, const DdsSettings& uav_settings) {
  Participant planner(planner_settings);
  Participant uav(uav_settings);
  std::atomic<int> genuine{0}, forged{0};
  Reader<UavCommand> reader(uav, [&](const UavCommand& c) { ++(c.vehicle_id() == "forged" ? forged : genuine); });
  Writer<UavCommand> writer(planner);
  if (!writer.wait_for_matched(1, kTimeout)) throw std::runtime_error("the writer never matched the reader");
  UavCommand c;
  c.team_id(test_team());
  c.vehicle_id("uav1");
  c.request_id(1);
  if (!writer.write(c)) throw std::runtime_error("write failed");
  for (auto until = std::chrono::steady_clock::now() + kTimeout;
       genuine.load() == 0 && std::chrono::steady_clock::now() < until;)
    std::this_thread::sleep_for(5ms);
  if (genuine.load() != 1) throw std::runtime_error("the genuine sample was not delivered");
  if (!writer.wait_for_acknowledgments(std::chrono::milliseconds(5000))) throw std::runtime_error("not acknowledged");
  c.vehicle_id("forged");
  c.action(kActionRendezvousBr);
  c.x(5e6);
  c.y(5e6);
  send_to_domain(message(writer.native().guid(), 2, c), uav_settings.domain_id);
  std::this_thread::sleep_for(1s);
  return forged.load();
}

}  // namespace forge

TEST(Security, AForgedClearSampleInTheNameOfAMatchedWriterIsDeliveredOnlyWithoutSecurity) {
  EXPECT_EQ(forge::forged_delivered(insecure("rdv_planner"), insecure("rdv_uav")), 1)
      << "the forged message is not well-formed: even an insecure reader did not take it";
  const fs::path dir = credentials("team");
  EXPECT_EQ(forge::forged_delivered(secure("planner", dir), secure("uav", dir)), 0)
      << "a secure reader took a forged clear sample (is data_protection_kind ENCRYPT in " << dir << "/governance.xml?)";
}

TEST(Security, IdentityFromAnotherCaIsRefusedInOneLine) {
  const fs::path ours = credentials("team");
  const fs::path theirs = credentials("other-ca");
  const fs::path mixed = copy_of(ours, "mixed-ca");
  for (const char* f : {"uav.cert.pem", "uav.key.pem"})
    fs::copy_file(theirs / f, mixed / f, fs::copy_options::overwrite_existing);
  const std::string why = refusal(secure("uav", mixed));
  EXPECT_EQ(why, "security: " + (mixed / "uav.cert.pem").string() +
                     ": rejected: unable to get local issuer certificate (not issued by the identity CA " +
                     (mixed / "identity_ca.pem").string() + ")");
}

TEST(Security, ExpiredCertificateIsRefusedInOneLine) {
  const fs::path dir = credentials("expired", "--not-before 20200101000000Z --not-after 20200201000000Z");
  EXPECT_EQ(refusal(secure("uav", dir)),
            "security: " + (dir / "uav.cert.pem").string() + ": rejected: certificate has expired");
}

TEST(Security, PermissionsNotSignedByThePermissionsCaAreRefusedInOneLine) {
  const fs::path ours = credentials("team");
  const fs::path theirs = credentials("other-ca");
  const fs::path mixed = copy_of(ours, "mixed-permissions");
  fs::copy_file(theirs / "uav.permissions.p7s", mixed / "uav.permissions.p7s", fs::copy_options::overwrite_existing);
  EXPECT_EQ(refusal(secure("uav", mixed)), "security: " + (mixed / "uav.permissions.p7s").string() +
                                                ": is not signed by the permissions CA " +
                                                (mixed / "permissions_ca.pem").string());
}

TEST(Security, MissingFileIsNamed) {
  const fs::path dir = work() / "empty";
  fs::create_directories(dir);
  const std::string why = refusal(secure("uav", dir));
  EXPECT_EQ(why, "security: " + (dir / "identity_ca.pem").string() +
                     ": missing (make credentials with launch_scripts/make_credentials.sh)");
}

}  // namespace

int main(int argc, char** argv) {
  // Several participants in this one process: through UDP loopback as between processes (every
  // rdv process has one participant), not Fast DDS's intra-process delivery, whose paths between
  // two local participants have deadlocked in Fast DDS 2.x releases (eProsima/Fast-DDS#3115, #6193).
  rdv::dds::set_intraprocess_delivery(false);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
