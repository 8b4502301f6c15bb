// The attacks of docs/security.md in insecure mode (no DDS-Security): a rogue participant on the
// mission's domain answers the UAV's decision points with a rendezvous far away (hijack), or
// announces a false abort. The vehicles obey only the planner the announcement names (by its
// participant), so neither changes the outcome; each is logged with its sender.

#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include "mission_fixture.hpp"
#include "rdv/dds/dds.hpp"

namespace {

using namespace rdv::itest;

/// A participant on the mission's domain that is not a member of its team.
rdv::dds::DdsSettings rogue_settings(const Mission& m) {
  rdv::dds::DdsSettings ds;
  ds.domain_id = m.domain();
  ds.participant_name = "rogue";
  ds.liveliness_lease_s = kLease;
  return ds;
}

TEST(Attacks, HijackingCommandsFromAnotherParticipantAreIgnoredAndLogged) {
  Mission m(spec("isr_paper", 3, 1000.0));  // ~8 s of wall time
  rdv::dds::Participant rogue(rogue_settings(m));
  rdv::dds::Writer<rdv::msg::UavCommand> commands(rogue);
  std::atomic<int> sent{0};
  // Answers every decision point at once (before the planner can) with a rendezvous at
  // (5e6 m, 5e6 m): the attack that used to end the mission as uav_depleted.
  rdv::dds::Reader<rdv::msg::UavState> states(rogue, [&](const rdv::msg::UavState& s) {
    if (s.team_id() != m.team() || s.request_id() == 0) return;
    rdv::msg::UavCommand c;
    c.team_id(s.team_id());
    c.vehicle_id(s.vehicle_id());
    c.sim_time_s(s.sim_time_s());
    c.request_id(s.request_id());
    c.k(s.k());
    c.action(3);
    c.rendezvous_node("r5");
    c.x(5e6);
    c.y(5e6);
    c.meet_time_s(s.sim_time_s() + 100.0);
    c.plan_id(1);
    if (commands.write(c)) ++sent;
  });
  m.start_all();
  m.expect_clean_exit(120s);
  EXPECT_GT(sent.load(), 5) << "the rogue answered too few decision points to mean anything";
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
  EXPECT_TRUE(m.uav->output_contains("not from the team's planner: sent by participant \"rogue\"")) << m.uav->output();
  EXPECT_TRUE(m.log_has([](const json& r) {
    return r.value("kind", "") == "vehicle_event" && r.value("event", "") == "rejected" &&
           r.value("text", "").find("\"rogue\"") != std::string::npos;
  })) << "the planner's log does not record the rejected command with its sender";
}

TEST(Attacks, ForgedAbortAnnouncementChangesNothing) {
  Mission m(spec("isr_paper", 3, 1000.0));
  // The rogue is there before the mission starts (discovered while the mission's processes
  // discover each other: discovery between participants that start apart can take the default
  // participant announcement period, 3 s, of a mission that runs ~8 s) and writes mid-mission.
  rdv::dds::Participant rogue(rogue_settings(m));
  rdv::dds::Writer<rdv::msg::MissionAnnouncement> announce(
      rogue, {.topic_name = {}, .qos = rdv::dds::with_manual_liveliness(rdv::dds::qos_latched(rogue.settings()))});
  m.start_all();
  ASSERT_TRUE(announce.wait_for_matched(2, 30s));
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 3; }, 60s)) << m.planner->output();
  rdv::msg::MissionAnnouncement a;
  a.team_id(m.team());
  a.uav_id("uav1");
  a.ugv_id("ugv1");
  a.planner_id("planner");
  a.seq(1000000);
  a.incarnation(1000);
  a.state(rdv::msg::MISSION_ABORTED);
  ASSERT_TRUE(announce.write(a));
  ASSERT_TRUE(announce.wait_for_acknowledgments(5s));
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
  EXPECT_TRUE(m.uav->output_contains("rejected announcement")) << m.uav->output();
  EXPECT_TRUE(m.uav->output_contains("participant \"rogue\"")) << m.uav->output();
  EXPECT_TRUE(m.ugv->output_contains("participant \"rogue\"")) << m.ugv->output();
}

}  // namespace
