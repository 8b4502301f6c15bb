// The attacks of docs/security.md in insecure mode (no DDS-Security): a rogue participant on the
// mission's domain answers the UAV's decision points with a rendezvous far away (hijack), or
// announces a false abort. The vehicles obey only the planner the announcement names (by its
// participant), so neither changes the outcome; each is logged with its sender. Without
// DDS-Security a participant may take the planner's name: the vehicles keep the planner whose
// announcement they accepted and refuse a second participant of that name while it lives
// (docs/security.md, "One holder per name"), before the mission or during it.

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdint>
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

/// A MISSION_ABORTED announcement of the mission's team, naming its planner and vehicles, newer
/// (incarnation and seq) than any the planner sends.
rdv::msg::MissionAnnouncement forged_abort(const Mission& m) {
  rdv::msg::MissionAnnouncement a;
  a.team_id(m.team());
  a.uav_id("uav1");
  a.ugv_id("ugv1");
  a.planner_id("planner");
  a.seq(1000000);
  a.incarnation(1000);
  a.state(rdv::msg::MISSION_ABORTED);
  return a;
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
  ASSERT_TRUE(announce.write(forged_abort(m)));
  ASSERT_TRUE(announce.wait_for_acknowledgments(5s));
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
  EXPECT_TRUE(m.uav->output_contains("rejected announcement")) << m.uav->output();
  EXPECT_TRUE(m.uav->output_contains("participant \"rogue\"")) << m.uav->output();
  EXPECT_TRUE(m.ugv->output_contains("participant \"rogue\"")) << m.ugv->output();
}

// A rogue answers the UAV's restore request with a forged copy of its checkpoint (a record that
// would replay a rendezvous at a made-up point), latched and with the request id the UAV sent in
// the clear (it reads the UAV's "joined" event): the UAV takes only its planner's answer. Killed
// mid-mission and restarted without its checkpoint, it resumes from the planner's copy and the
// mission equals the simulator's.
TEST(Attacks, AForgedCheckpointRestoreIsRefused) {
  Mission m(spec("toy", 1, 400.0));
  rdv::dds::Participant rogue(rogue_settings(m));
  rdv::dds::Writer<rdv::msg::CheckpointRestore> restore(
      rogue, {.topic_name = {}, .qos = rdv::dds::qos_latched(rogue.settings())});
  std::atomic<int> forged{0};
  rdv::dds::Reader<rdv::msg::MissionEvent> events(rogue, [&](const rdv::msg::MissionEvent& e) {
    if (e.team_id() != m.team() || e.kind() != "joined") return;
    const json payload = json::parse(e.json_payload(), nullptr, false);
    rdv::msg::CheckpointRestore r;
    r.team_id(m.team());
    r.vehicle_id(e.source_id());
    r.seq(1);
    r.request_id(payload.is_object() ? payload.value("request_id", std::uint64_t{0}) : 0);
    r.found(true);
    r.record_json(R"({"commands":[{"request_id":1,"k":0,"action":2,"x":5e6,"y":5e6,"node":"r5","meet_time_s":1,"off_model":false,"plan_id":7}]})");
    if (restore.write(r)) ++forged;
  });
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 2; }, 30s)) << m.planner->output();
  m.uav->signal(SIGKILL);
  ASSERT_TRUE(m.uav->wait_exit(5s).has_value());
  fs::remove(m.dir() / "state" / (rdv::dds::member_name(m.team(), "uav1") + ".checkpoint.jsonl"));
  m.restart("uav");
  m.expect_clean_exit(60s);
  expect_same_mission(m.summary(), simulate("toy", 1, m.dir()));
  EXPECT_GT(forged.load(), 0) << "the rogue never answered a restore request";
  // Logged by whichever run of the UAV matched the rogue's latched writer while it lived (the
  // restarted one may finish first; the first run lived through two decisions).
  const std::string both = read_file(m.dir() / "uav.log") + read_file(m.dir() / "uav.run2.log");
  EXPECT_NE(both.find("rejected CheckpointRestore: not from the team's planner: sent by participant \"rogue\""),
            std::string::npos)
      << both;
  EXPECT_TRUE(m.uav->output_contains("no checkpoint: resuming from the planner's copy of it")) << m.uav->output();
}

/// The UAV's and the UGV's line for a participant named like their planner while it lives.
std::string claim_line(const Mission& m) {
  return "dds: a second participant claims the name \"" + rdv::dds::member_name(m.team(), "planner") +
         "\": refused while the one holding it is alive";
}

TEST(Attacks, AnImpostorNamedLikeThePlannerBeforeItStartsIsRefused) {
  Mission m(spec("toy", 1, 100.0));
  // Named like the team's planner, there before it (insecure: the name is all a sender check
  // sees). The vehicles hold the planner's name for the participant whose announcement they
  // accepted, so the impostor is a claimant: its rendezvous, one the UAV would accept (road
  // node n1 of the toy scenario, 200 s after the decision), is never handed to the executor.
  rdv::dds::DdsSettings ds = rogue_settings(m);
  ds.participant_name = rdv::dds::member_name(m.team(), "planner");
  rdv::dds::Participant impostor(ds);
  rdv::dds::Writer<rdv::msg::UavCommand> commands(impostor);
  std::atomic<int> sent{0};
  std::atomic<int> impostor_statuses{0};
  rdv::dds::Reader<rdv::msg::UavState> states(impostor, [&](const rdv::msg::UavState& s) {
    if (s.team_id() != m.team() || s.request_id() == 0) return;
    if (commands.write(rendezvous_answer(s, "n1", 1000.0, 0.0, 200.0, 999999))) ++sent;
  });
  rdv::dds::Reader<rdv::msg::RendezvousStatus> statuses(impostor, [&](const rdv::msg::RendezvousStatus& s) {
    if (s.team_id() == m.team() && s.plan_id() == 999999) ++impostor_statuses;
  });
  m.start_all();
  m.expect_clean_exit(120s);
  EXPECT_GT(sent.load(), 0) << "the impostor answered no decision point";
  EXPECT_EQ(impostor_statuses.load(), 0) << "the UAV flew the impostor's rendezvous";
  expect_same_mission(m.summary(), simulate("toy", 1, m.dir()));
  EXPECT_TRUE(m.uav->output_contains(claim_line(m))) << m.uav->output();
}

TEST(Attacks, AnImpostorNamedLikeThePlannerMidMissionIsRefused) {
  Mission m(spec("isr_paper", 3, 1000.0));
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 3; }, 60s)) << m.planner->output();
  // Joins mid-mission under the planner's name: a forged abort (a higher incarnation and seq)
  // and a rendezvous far away at every decision point. Both are a claimant's: held, never used.
  rdv::dds::DdsSettings ds = rogue_settings(m);
  ds.participant_name = rdv::dds::member_name(m.team(), "planner");
  rdv::dds::Participant impostor(ds);
  rdv::dds::Writer<rdv::msg::MissionAnnouncement> announce(
      impostor, {.topic_name = {}, .qos = rdv::dds::with_manual_liveliness(rdv::dds::qos_latched(impostor.settings()))});
  rdv::dds::Writer<rdv::msg::UavCommand> commands(impostor);
  std::atomic<int> sent{0};
  rdv::dds::Reader<rdv::msg::UavState> states(impostor, [&](const rdv::msg::UavState& s) {
    if (s.team_id() != m.team() || s.request_id() == 0) return;
    if (commands.write(rendezvous_answer(s, "r5", 5e6, 5e6, 100.0, 1))) ++sent;
  });
  ASSERT_TRUE(announce.wait_for_matched(2, 30s));
  ASSERT_TRUE(announce.write(forged_abort(m)));
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", 3, m.dir()));
  EXPECT_TRUE(m.uav->output_contains(claim_line(m))) << m.uav->output();
  EXPECT_TRUE(m.ugv->output_contains(claim_line(m))) << m.ugv->output();
}

// A charge needs a charger (docs/distributed.md), whoever commanded the rendezvous: the UGV is
// frozen (SIGSTOP) once the planner decided the first rendezvous, so it never reaches the meeting
// point; the UAV lands there, does not charge, gives up after --charger-wait and tells the
// planner, which ends the mission as aborted with that reason (well before the UGV's loss would,
// after --recovery-timeout, 30 s).
TEST(ChargerCheck, AUavWhoseUgvNeverArrivesNeverChargesAndTheMissionEndsAsChargerMissing) {
  Mission m(spec("toy", 1, 100.0, {"--charger-wait", "2"}));
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 2; }, 60s)) << m.planner->output();
  ASSERT_TRUE(m.log_has([](const json& r) {
    return r.value("kind", "") == "decision" && r.value("k", -1) == 1 &&
           r.value("action", "").rfind("rendezvous", 0) == 0;
  })) << "toy seed 1 no longer meets at k = 1";
  m.ugv->signal(SIGSTOP);
  ASSERT_TRUE(wait_until([&] { return m.has_summary(); }, 60s)) << m.planner->output() << m.uav->output();
  m.ugv->signal(SIGCONT);
  m.expect_aborted_exit();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  const std::string reason = s.value("reason", "");
  EXPECT_EQ(reason.rfind("charger_missing: ugv1 did not report its arrival at ", 0), 0u) << reason;
  EXPECT_NE(reason.find(" within 2 s"), std::string::npos) << reason;
  EXPECT_TRUE(m.uav->output_contains("uav: " + reason + " (--charger-wait)")) << m.uav->output();
  EXPECT_FALSE(m.log_has([](const json& r) {
    return r.value("kind", "") == "rendezvous_status" && r.value("vehicle", "") == "uav1" &&
           r.value("status", "") == "charging";
  })) << "the UAV charged without its UGV";
}

}  // namespace
