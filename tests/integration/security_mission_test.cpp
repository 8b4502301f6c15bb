// The distributed mission with DDS-Security (docs/security.md): the three processes started
// with --security on credentials made by launch_scripts/make_credentials.sh fly exactly the
// mission they fly without it, and `rdv_plan simulate`'s.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>

#include "mission_fixture.hpp"
#include "rdv/dds/dds.hpp"

namespace {

using namespace rdv::itest;


MissionSpec mission(const std::string& scenario_name, std::uint64_t seed, const std::string& security_dir) {
  MissionSpec o = spec(scenario_name, seed);
  if (!security_dir.empty()) o.planner_extra = o.agent_extra = {"--security", security_dir};
  return o;
}

/// Wall seconds from the processes' start to the planner's "mission running".
double start_to_running(Mission& m) {
  const auto t0 = Clock::now();
  m.start_all();
  EXPECT_TRUE(wait_until([&] { return m.planner->output_contains("mission running"); }, 60s)) << m.planner->output();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class SecureMission : public ::testing::TestWithParam<std::pair<const char*, std::uint64_t>> {};

TEST_P(SecureMission, EqualsTheInsecureMissionAndTheSimulator) {
  const auto [scenario, seed] = GetParam();
  const fs::path cred = credentials(test_team());
  Mission plain(mission(scenario, seed, ""), "insecure");  // solves the policy before the clock starts
  const double plain_s = start_to_running(plain);
  plain.expect_clean_exit(120s);
  Mission secure(mission(scenario, seed, cred.string()), "secure");
  const double secure_s = start_to_running(secure);
  secure.expect_clean_exit(120s);
  std::cout << "[security] " << scenario << " seed " << seed << ": start -> mission running " << plain_s
            << " s insecure, " << secure_s << " s secure\n";

  expect_same_mission(secure.summary(), plain.summary());
  expect_same_mission(secure.summary(), simulate(scenario, seed, secure.dir()));
}

INSTANTIATE_TEST_SUITE_P(Seeds, SecureMission,
                         ::testing::Values(std::make_pair("isr_paper", 3), std::make_pair("isr_paper", 33),
                                           std::make_pair("toy", 5)),
                         [](const auto& info) { return std::string(info.param.first) + "_seed" + std::to_string(info.param.second); });

// A valid identity of another role cannot speak under a member's name: a compromised UGV node
// (the team's genuine UGV credentials) names its participant like the UAV and sends the planner
// a forged "storage_failed" event from uav1, which would end the mission as aborted. Its GUID
// comes from the UGV's certificate (DDS-Security's handshake sees to it), so the planner knows it
// is not the UAV: the event is rejected with its sender and the mission flies on.
TEST(SecureImpostor, AValidIdentityOfAnotherRoleCannotSpeakForTheUav) {
  const fs::path cred = credentials(test_team());
  MissionSpec o = spec("isr_paper", 3, 1000.0);
  o.planner_extra = o.agent_extra = {"--security", cred.string()};
  Mission m(o);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 3; }, 60s)) << m.planner->output();
  rdv::dds::DdsSettings ds;
  ds.domain_id = m.domain();
  ds.participant_name = rdv::dds::member_name(m.team(), "uav1");
  ds.security_dir = cred.string();
  ds.security_identity = "ugv";
  ds.liveliness_lease_s = kLease;
  rdv::dds::Participant rogue(ds);
  rdv::dds::Writer<rdv::msg::MissionEvent> events(rogue);
  ASSERT_TRUE(events.wait_for_matched(1, 30s)) << "the planner's event reader never matched the UGV identity";
  rdv::msg::MissionEvent e;
  e.team_id(m.team());
  e.source_id("uav1");
  e.kind("storage_failed");
  e.text("forged: cannot write the checkpoint");
  e.seq(1000000);
  ASSERT_TRUE(events.write(e));
  ASSERT_TRUE(events.wait_for_acknowledgments(5s));
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
  EXPECT_TRUE(m.log_has([](const json& r) {
    return r.value("kind", "") == "rejected" && r.value("message", "") == "mission_event" &&
           r.value("reason", "").find("authenticated as ugv") != std::string::npos;
  })) << "the planner's log has no rejected mission_event naming the UGV identity";
  EXPECT_TRUE(m.planner->output_contains("is not authenticated as uav (its certificate is ugv's)")) << m.planner->output();
}

}  // namespace
