// The distributed mission with DDS-Security (docs/security.md): the three processes started
// with --security on credentials made by launch_scripts/make_credentials.sh fly exactly the
// mission they fly without it, and `rdv_plan simulate`'s.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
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

// A valid identity of another role cannot speak under a member's name. A compromised UAV node
// (the team's genuine UAV credentials, whose permissions allow rendezvous statuses) names its
// participant like the UGV and keeps reporting the UGV's arrival for the first rendezvous plan
// (plan ids count from 1), which would let the UAV charge with no UGV there; the UGV itself is
// frozen (SIGSTOP) once the first rendezvous is decided. The rogue's GUID comes from the UAV's
// certificate (DDS-Security's handshake sees to it), so the UAV knows it is not the UGV: every
// report is rejected with its sender, the UAV waits out --charger-wait and the mission ends as
// charger_missing.
TEST(SecureImpostor, AValidIdentityOfAnotherRoleCannotReportTheUgvsArrival) {
  const fs::path cred = credentials(test_team());
  MissionSpec o = spec("toy", 1, 100.0, {"--charger-wait", "2"});
  o.planner_extra = o.agent_extra = {"--security", cred.string()};
  Mission m(o);
  rdv::dds::DdsSettings ds;
  ds.domain_id = m.domain();
  ds.participant_name = rdv::dds::member_name(m.team(), "ugv1");
  ds.security_dir = cred.string();
  ds.security_identity = "uav";
  ds.liveliness_lease_s = kLease;
  rdv::dds::Participant rogue(ds);
  rdv::dds::Writer<rdv::msg::RendezvousStatus> statuses(rogue);
  m.start_all();
  int forged = 0;
  auto last = Clock::now() - 1s;
  const auto forge = [&] {
    if (Clock::now() - last < 50ms) return;
    last = Clock::now();
    rdv::msg::RendezvousStatus st;
    st.team_id(m.team());
    st.vehicle_id("ugv1");
    st.sim_time_s(0.0);
    st.seq(1000000 + static_cast<std::uint64_t>(forged));
    st.plan_id(1);
    st.status(rdv::msg::RDV_ARRIVED);
    if (statuses.write(st)) ++forged;
  };
  // From the moment the UAV's status reader matched it (the authentication handshakes first)
  // until the mission ends, every 50 ms.
  ASSERT_TRUE(wait_until([&] { return statuses.matched_count() >= 2; }, 30s))
      << "the planner and the UAV never matched the rogue";
  ASSERT_TRUE(wait_until([&] {
    forge();
    return m.log_count("decision") >= 2;
  }, 60s)) << m.planner->output();
  m.ugv->signal(SIGSTOP);
  ASSERT_TRUE(wait_until([&] {
    forge();
    return m.has_summary();
  }, 60s)) << m.planner->output() << m.uav->output();
  m.ugv->signal(SIGCONT);
  for (Child* c : {m.planner.get(), m.uav.get(), m.ugv.get()}) EXPECT_TRUE(c->wait_exit(10s).has_value()) << c->name();
  EXPECT_GT(forged, 0);
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.value("reason", "").rfind("charger_missing: ugv1 did not report its arrival at ", 0), 0u) << s.dump();
  EXPECT_TRUE(m.uav->output_contains("not from the team's UGV: sent by participant \"" +
                                     rdv::dds::member_name(m.team(), "ugv1")))
      << m.uav->output();
  EXPECT_TRUE(m.uav->output_contains("; authenticated as uav)")) << m.uav->output();
}

}  // namespace
