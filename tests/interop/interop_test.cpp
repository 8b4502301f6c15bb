// A foreign DDS stack in a mission, in both naming modes (docs/interop.md): the Cyclone DDS client
// (cyclone_client.c) reads every topic of an insecure mission and its samples agree with the
// planner's mission log; as a foreign UAV bridge its rendezvous request is honoured; with
// DDS-Security on it discovers nothing, receives nothing and its request changes nothing.
//   native: the mission as is, the client with idlc's types of idl/rdv_msgs.idl;
//   ros2:   every process with --ros2, the client (cyclone_client_ros2) with idlc's types of the
//           DDS IDL rosidl makes of ros2/rdv_msgs/msg/*.msg: what a ROS 2 node would register.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

// Cyclone on loopback with unicast discovery of the participant indices Fast DDS uses.
const char* kCycloneConfig =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>";

const std::vector<std::string> kTopics = {"rdv/mission_announcement", "rdv/uav_state",        "rdv/ugv_state",
                                          "rdv/uav_command",          "rdv/rendezvous_plan",  "rdv/rendezvous_status",
                                          "rdv/rendezvous_request",   "rdv/mission_event"};

enum class Naming { kNative, kRos2 };
std::string to_string(Naming n) { return n == Naming::kRos2 ? "ros2" : "native"; }
void PrintTo(Naming n, std::ostream* os) { *os << to_string(n); }

/// The DDS names the client must have used for rdv topic `topic` / IDL struct `type`.
std::string dds_topic(Naming n, const std::string& topic) { return n == Naming::kRos2 ? "rt/" + topic : topic; }
std::string dds_type(Naming n, const std::string& type) {
  return n == Naming::kRos2 ? "rdv_msgs::msg::dds_::" + type + "_" : "rdv::msg::" + type;
}
const std::map<std::string, std::string> kTypeOf = {
    {"rdv/mission_announcement", "MissionAnnouncement"}, {"rdv/uav_state", "UavState"},
    {"rdv/ugv_state", "UgvState"},                       {"rdv/uav_command", "UavCommand"},
    {"rdv/rendezvous_plan", "RendezvousPlan"},           {"rdv/rendezvous_status", "RendezvousStatus"},
    {"rdv/rendezvous_request", "RendezvousRequest"},     {"rdv/mission_event", "MissionEvent"}};

MissionSpec mission(Naming naming, std::uint64_t seed, double time_scale, const std::string& security_dir = "") {
  MissionSpec o = spec("isr_paper", seed, time_scale);
  o.timeout_s = 120.0;
  if (naming == Naming::kRos2) o.all_extra = {"--ros2"};
  if (!security_dir.empty()) {
    o.planner_extra = o.agent_extra = {"--security", security_dir};
  } else {
    // The UAV asks for a rendezvous itself below 35 % (so that rdv/rendezvous_request carries samples).
    o.uav_extra = {"--request-rendezvous-below", "0.35"};
  }
  return o;
}

/// The client's JSON lines; the last one is the summary.
struct ClientRun {
  std::vector<json> samples;
  json summary;
  std::string naming;
  bool request_sent = false;
};

ClientRun parse_client(const std::string& out) {
  ClientRun r;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '{') continue;
    const json j = json::parse(line);
    if (j.contains("summary")) {
      r.summary = j.at("summary");
      r.request_sent = j.at("request_sent").get<bool>();
      r.naming = j.at("naming").get<std::string>();
    } else if (j.contains("topic")) {
      r.samples.push_back(j);
    }
  }
  return r;
}

/// The client of `naming` on the mission's domain, reading its team (start it before the mission).
std::unique_ptr<Child> start_client(Naming naming, const Mission& m, double seconds,
                                    std::vector<std::string> extra = {}) {
  ::setenv("CYCLONEDDS_URI", kCycloneConfig, 1);
  std::vector<std::string> a{naming == Naming::kRos2 ? RDV_CYCLONE_CLIENT_ROS2_EXE : RDV_CYCLONE_CLIENT_EXE,
                             "--domain",
                             std::to_string(m.domain()),
                             "--team",
                             m.team(),
                             "--seconds",
                             std::to_string(seconds)};
  a.insert(a.end(), extra.begin(), extra.end());
  return std::make_unique<Child>("cyclone", a, m.dir());
}

class Interop : public ::testing::TestWithParam<Naming> {};

TEST_P(Interop, CycloneReadsEveryTopicAndAgreesWithTheMissionLog) {
  const Naming naming = GetParam();
  Mission m(mission(naming, 3, 500.0));  // ~15 s of wall time: the client joins well before the end
  auto client = start_client(naming, m, 90.0);
  m.start_all();
  m.expect_clean_exit(120s);
  ASSERT_TRUE(client->wait_exit(30s).has_value()) << client->output();
  const ClientRun seen = parse_client(client->output());
  ASSERT_TRUE(seen.summary.is_object()) << client->output();
  EXPECT_EQ(seen.naming, to_string(naming));
  for (const std::string& t : kTopics) {
    SCOPED_TRACE(t);
    const json& s = seen.summary.at(t);
    EXPECT_GT(s.at("team_samples").get<int>(), 0) << client->output();
    EXPECT_GT(s.at("team_writers").get<int>(), 0) << "no writer of the team's participants matched";
    // The names and key handling the client registered (and so matched the mission's writers with).
    EXPECT_EQ(s.at("dds_topic"), dds_topic(naming, t));
    EXPECT_EQ(s.at("type"), dds_type(naming, kTypeOf.at(t)));
    EXPECT_EQ(s.at("keyed").get<bool>(), naming == Naming::kNative);
  }
  // Every decision point the client read is one the planner logged, field for field.
  std::map<std::uint64_t, json> logged;
  for (const json& r : m.mission_log())
    if (r.value("kind", "") == "decision_point") logged[r.at("request_id").get<std::uint64_t>()] = r;
  int checked = 0;
  for (const json& s : seen.samples) {
    if (s.at("topic") != "rdv/uav_state" || s.at("request_id").get<std::uint64_t>() == 0) continue;
    const auto it = logged.find(s.at("request_id").get<std::uint64_t>());
    ASSERT_NE(it, logged.end()) << s.dump();
    EXPECT_EQ(s.at("k"), it->second.at("k"));
    EXPECT_DOUBLE_EQ(s.at("sim_time_s").get<double>(), it->second.at("t_s").get<double>());
    EXPECT_DOUBLE_EQ(s.at("energy_j").get<double>(), it->second.at("energy_j").get<double>());
    ++checked;
  }
  EXPECT_GE(checked, 10) << "the client read too few decision points";
}

// The foreign bridge asks for a rendezvous at a tour node where the policy flies on: the planner
// honours it at the first undecided decision point at or after that node.
TEST_P(Interop, CycloneBridgeRendezvousRequestIsHonoured) {
  const Naming naming = GetParam();
  MissionSpec o = mission(naming, 3, 500.0);
  o.uav_extra.clear();  // no rendezvous requests of the UAV's own
  Mission m(o);
  const json plain = simulate("isr_paper", 3, m.dir());
  int k_forward = -1;
  for (const json& e : plain.at("events"))
    if (e.at("k").get<int>() >= 9 && e.at("rendezvous").is_null()) {
      k_forward = e.at("k").get<int>();
      break;
    }
  ASSERT_GE(k_forward, 9) << "seed 3 has no forward decision after node 9";

  // A bridge for the team's UAV names its participant as the team's UAV ("uav1@<team>").
  auto client = start_client(naming, m, 90.0,
                             {"--request-k", std::to_string(k_forward), "--lease", "1", "--participant-name",
                              "uav1@" + m.team()});
  m.start_all();
  m.expect_clean_exit(120s);
  ASSERT_TRUE(client->wait_exit(30s).has_value());
  EXPECT_TRUE(parse_client(client->output()).request_sent) << client->output();
  bool request_logged = false, forced = false;
  for (const json& r : m.mission_log()) {
    if (r.value("kind", "") == "rendezvous_request" && r.at("k") == k_forward) request_logged = true;
    if (r.value("kind", "") == "decision" && r.value("forced_by_request", false) && r.at("k").get<int>() >= k_forward)
      forced = true;
  }
  EXPECT_TRUE(request_logged) << "the planner did not log the foreign request";
  EXPECT_TRUE(forced) << "no decision was forced by the request";
  EXPECT_GT(m.summary().at("rendezvous_count").get<int>(), plain.at("rendezvous_count").get<int>());
}

// A foreign participant that only copies the team and UAV ids into its request (the injection
// attack of docs/security.md) is not the team's UAV: its request is rejected and logged with its
// sender, and the mission flies exactly as without it.
TEST_P(Interop, ForeignRequestWithTheTeamsIdsIsRejectedWithItsSender) {
  const Naming naming = GetParam();
  MissionSpec o = mission(naming, 3, 500.0);
  o.uav_extra.clear();
  Mission m(o);
  auto client = start_client(naming, m, 90.0, {"--request-k", "9", "--lease", "1", "--participant-name", "intruder"});
  m.start_all();
  m.expect_clean_exit(120s);
  ASSERT_TRUE(client->wait_exit(30s).has_value());
  ASSERT_TRUE(parse_client(client->output()).request_sent) << client->output();
  bool rejected = false;
  for (const json& r : m.mission_log()) {
    EXPECT_NE(r.value("kind", ""), "rendezvous_request") << r.dump();
    if (r.value("kind", "") == "rejected" && r.value("message", "") == "rendezvous_request" &&
        r.value("sender", "") == "intruder")
      rejected = true;
  }
  EXPECT_TRUE(rejected) << "no rejection naming the sender in the mission log";
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
}

// With DDS-Security the same client (no credentials) sees nothing and changes nothing, and the
// secure mission (in ROS 2 naming: on the rt/rdv/* topics the credentials grant) flies as the
// simulator says.
TEST_P(Interop, CycloneWithoutCredentialsSeesNothingOfASecureMission) {
  const Naming naming = GetParam();
  const fs::path cred = credentials(test_team());
  Mission m(mission(naming, 3, 1000.0, cred.string()));
  auto client = start_client(naming, m, 12.0, {"--request-k", "9", "--lease", "1"});
  m.start_all();
  m.expect_clean_exit(120s);
  ASSERT_TRUE(client->wait_exit(30s).has_value());
  const ClientRun seen = parse_client(client->output());
  ASSERT_TRUE(seen.summary.is_object()) << client->output();
  // Counted by the team's own participants and samples: another test's insecure mission may
  // share the domain.
  for (const std::string& t : kTopics) {
    SCOPED_TRACE(t);
    EXPECT_EQ(seen.summary.at(t).at("team_samples").get<int>(), 0);
    EXPECT_EQ(seen.summary.at(t).at("team_writers").get<int>(), 0);
  }
  EXPECT_FALSE(seen.request_sent);
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
}

INSTANTIATE_TEST_SUITE_P(Naming, Interop, ::testing::Values(Naming::kNative, Naming::kRos2),
                         [](const auto& info) { return to_string(info.param); });

}  // namespace
