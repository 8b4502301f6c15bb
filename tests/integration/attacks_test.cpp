// The attacks of docs/security.md in insecure mode (no DDS-Security): a rogue participant on the
// mission's domain answers the UAV's decision points with a rendezvous far away (hijack), or
// announces a false abort. The vehicles obey only the planner the announcement names (by its
// participant), so neither changes the outcome; each is logged with its sender. Without
// DDS-Security a participant may take the planner's name: then its rendezvous is obeyed, but the
// UAV charges only when its UGV reports it is there (docs/distributed.md, "A charge needs a
// charger"), so the mission ends naming the missing charger.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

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

/// The answer to decision point `s`: rendezvous_br at road node `node`, point (x, y), meeting
/// `meet_after_s` after the decision, under plan `plan_id`.
rdv::msg::UavCommand rendezvous_answer(const rdv::msg::UavState& s, const std::string& node, double x, double y,
                                       double meet_after_s, std::uint64_t plan_id) {
  rdv::msg::UavCommand c;
  c.team_id(s.team_id());
  c.vehicle_id(s.vehicle_id());
  c.sim_time_s(s.sim_time_s());
  c.request_id(s.request_id());
  c.k(s.k());
  c.action(3);
  c.rendezvous_node(node);
  c.x(x);
  c.y(y);
  c.meet_time_s(s.sim_time_s() + meet_after_s);
  c.plan_id(plan_id);
  return c;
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
    if (commands.write(rendezvous_answer(s, "r5", 5e6, 5e6, 100.0, 1))) ++sent;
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

TEST(Attacks, AnImpostorPlannersRendezvousWithoutTheUgvEndsAsChargerMissing) {
  constexpr double kChargerWait = 2.0;  // --charger-wait [s]
  MissionSpec sp = spec("toy", 1, 100.0, {"--charger-wait", "2"});
  Mission m(sp);
  // Named like the team's planner (insecure: the name is all a sender check sees), there before it.
  rdv::dds::DdsSettings ds = rogue_settings(m);
  ds.participant_name = rdv::dds::member_name(m.team(), "planner");
  rdv::dds::Participant impostor(ds);
  rdv::dds::Writer<rdv::msg::UavCommand> commands(impostor);
  std::atomic<bool> sent{false};
  std::atomic<bool> arrived_at_node{false};
  std::mutex mu;
  std::vector<rdv::msg::RendezvousStatusKind> uav_statuses;
  // Answers the first decision point it sees at once with a rendezvous the UAV accepts: road node
  // n1 of the toy scenario, 200 s after the decision (from every toy tour point the UAV flies
  // there in less, and the UGV could drive anywhere in 889 s); the UGV is never told.
  rdv::dds::Reader<rdv::msg::UavState> states(impostor, [&](const rdv::msg::UavState& s) {
    if (s.team_id() != m.team() || s.request_id() == 0 || sent.exchange(true)) return;
    commands.write(rendezvous_answer(s, "n1", 1000.0, 0.0, 200.0, 999999));
  });
  rdv::dds::Reader<rdv::msg::RendezvousStatus> statuses(impostor, [&](const rdv::msg::RendezvousStatus& s) {
    if (s.team_id() != m.team() || s.vehicle_id() != "uav1" || s.plan_id() != 999999) return;
    std::lock_guard<std::mutex> lock(mu);
    uav_statuses.push_back(s.status());
    if (s.status() == rdv::msg::RDV_ARRIVED) arrived_at_node = true;
  });
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return arrived_at_node.load(); }, 60s)) << m.uav->output();
  const auto landed = Clock::now();
  ASSERT_TRUE(wait_until([&] { return m.has_summary(); }, 30s)) << m.planner->output() << m.uav->output();
  // The meet time (200 s of sim time at x100, from the decision) comes ~0.8 s after landing
  // (80 s of flight), then the charger wait.
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - landed).count(), kChargerWait) << "aborted before --charger-wait had passed";
  const auto rc = m.planner->wait_exit(10s);
  ASSERT_TRUE(rc.has_value()) << m.planner->output();
  EXPECT_EQ(*rc, 2) << m.planner->output();
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto crc = c->wait_exit(10s);
    ASSERT_TRUE(crc.has_value()) << c->name() << ":\n" << c->output();
    EXPECT_EQ(*crc, 0) << c->name() << ":\n" << c->output();
  }
  const std::string reason = "charger_missing: ugv1 did not report its arrival at n1 within 2 s";
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.at("reason"), reason);
  EXPECT_TRUE(m.uav->output_contains("uav: " + reason + " (--charger-wait)")) << m.uav->output();
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_EQ(uav_statuses, (std::vector<rdv::msg::RendezvousStatusKind>{rdv::msg::RDV_ARRIVED, rdv::msg::RDV_ABORTED}))
      << "the UAV must land, wait and give up: never charge";
}

}  // namespace
