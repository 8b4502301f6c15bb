// The view model on a hand-made mission of the toy scenario: where it puts the UAV and the
// UGV at given sim times (worked out by hand below from the scenario's geometry and speeds),
// the state of charge, the plan in force, the outcome, the live clock, and the record
// checks with their messages.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "rdv/common/scenario.hpp"
#include "rdv/view/mission_view.hpp"

namespace {

using nlohmann::json;
using rdv::view::MissionView;
using rdv::view::RecordError;

// Toy: road n0 (0,0) - n1 (1000,0) - n2 (2000,0) - n3 (3000,0), spur n2 - n4 (2000,1000);
// tour P0 (0,500) -> P1 (1500,1500) -> P2 (3000,1500) -> P3 (3000,-500) -> P4 (1000,-800);
// UAV 9.8 m/s (be) / 14 m/s (br), battery 60 kJ; UGV 4.5 m/s patrolling n0 <-> n3 from n0;
// recharge 300 s.
constexpr double kVbe = 9.8, kVbr = 14.0, kVg = 4.5, kRecharge = 300.0;
const double kLeg0 = std::hypot(1500.0, 1000.0);  // P0 -> P1
const double kT1 = kLeg0 / kVbe;                  // arrival at P1 (183.957 s)
const double kUgvAtT1 = kVg * kT1;                // UGV on n0 -> n1, 827.8 m from n0
// Decision at P1: rendezvous_br at n2 (2000, 0), then on to P2.
const double kFly = std::hypot(500.0, 1500.0);     // P1 -> n2
const double kDrive = 2000.0 - kUgvAtT1;           // UGV -> n2 on the road
const double kMeet = std::max(kDrive / kVg, kFly / kVbr);  // the UGV is later: kDrive / kVg
const double kReturn = std::hypot(1000.0, 1500.0);  // n2 -> P2
const double kReturnS = kReturn / kVbr;
const double kT2 = kT1 + kMeet + kRecharge + kReturnS;  // arrival at P2

std::shared_ptr<const rdv::common::World> toy() {
  static auto w =
      std::make_shared<const rdv::common::World>(rdv::common::load_scenario(std::string(RDV_SCENARIO_DIR) + "/toy.json"));
  return w;
}

json ugv_json(const std::string& from, const std::string& to, double offset, int heading) {
  return {{"edge", {from, to}}, {"offset_m", offset}, {"heading_task", heading}};
}

json announcement(double time_scale = 10.0) {
  return {{"kind", "mission_announced"}, {"scenario_hash", toy()->scenario.hash}, {"time_scale", time_scale},
          {"delta", 0.1},                {"policy_risk", 0.05},                   {"team_id", "t1"}};
}

json forward0() {
  return {{"kind", "decision"}, {"t_s", 0.0},   {"k", 0},   {"energy_j", 60000.0}, {"soc", 1.0}, {"action", "forward_be"},
          {"probabilities", {0.9, 0.1, 0.0, 0.0}}, {"off_model", false}, {"ugv", ugv_json("n0", "n0", 0.0, 1)},
          {"rendezvous", nullptr}};
}

json rendezvous1() {
  json r = {{"kind", "decision"}, {"t_s", kT1},   {"k", 1},   {"energy_j", 40000.0}, {"soc", 40000.0 / 60000.0},
            {"action", "rendezvous_br"}, {"probabilities", {0.0, 0.2, 0.0, 0.8}}, {"off_model", false},
            {"ugv", ugv_json("n0", "n1", kUgvAtT1, 1)}};
  r["rendezvous"] = {{"node", "n2"},          {"x", 2000.0},         {"y", 0.0},        {"uav_flight_m", kFly},
                     {"ugv_drive_m", kDrive}, {"meet_after_s", kMeet}, {"return_flight_m", kReturn},
                     {"return_s", kReturnS},  {"ugv_path", {"n1", "n2"}}, {"plan_id", 1}};
  return r;
}

/// The hand-made mission: announced, forward at P0, rendezvous at P1, forward at P2, and the
/// battery empties on that leg (outcome uav_depleted at kT2 + 100 s).
MissionView mission() {
  MissionView v(toy());
  v.ingest(announcement(), 100.0);
  v.ingest({{"kind", "decision_point"}, {"t_s", 0.0}, {"k", 0}, {"energy_j", 60000.0}}, 100.0);
  v.ingest({{"kind", "ugv_state"}, {"t_s", 0.0}, {"edge", {"n0", "n0"}}, {"offset_m", 0.0}, {"heading_task", 1}}, 100.0);
  v.ingest(forward0(), 100.0);
  v.ingest({{"kind", "decision_point"}, {"t_s", kT1}, {"k", 1}, {"energy_j", 40000.0}}, 100.0 + kT1 / 10.0 + 0.3);
  v.ingest(rendezvous1(), 100.0 + kT1 / 10.0 + 0.31);
  v.ingest({{"kind", "rendezvous_status"}, {"t_s", kT1 + kMeet}, {"vehicle", "ugv1"}, {"status", "arrived"}, {"plan_id", 1}});
  json d2 = forward0();
  d2["t_s"] = kT2;
  d2["k"] = 2;
  d2["energy_j"] = 55000.0;
  d2["ugv"] = ugv_json("n2", "n3", kVg * (kT2 - (kT1 + kMeet + kRecharge)), 1);
  v.ingest({{"kind", "decision_point"}, {"t_s", kT2}, {"k", 2}, {"energy_j", 55000.0}});
  v.ingest(d2);
  v.ingest({{"kind", "outcome"}, {"outcome", "uav_depleted"}, {"reason", ""}, {"total_time_s", kT2 + 100.0},
            {"rendezvous_count", 1}, {"distance_m", 5000.0}});
  return v;
}

void expect_at(const rdv::view::Pose& p, double x, double y, const std::string& phase) {
  EXPECT_NEAR(p.xy.x, x, 1e-9);
  EXPECT_NEAR(p.xy.y, y, 1e-9);
  EXPECT_EQ(p.phase, phase);
}

TEST(MissionView, UavFliesEachLegAtTheDecidedSpeed) {
  const MissionView v = mission();
  expect_at(v.uav_at(-5.0), 0.0, 500.0, "at_task_node");
  // Leg 0 at 9.8 m/s: 490 m along P0 -> P1 after 50 s.
  const double f = 50.0 * kVbe / kLeg0;
  expect_at(v.uav_at(50.0), 1500.0 * f, 500.0 + 1000.0 * f, "flying");
  expect_at(v.uav_at(kT1), 1500.0, 1500.0, "to_rendezvous");
  // Rendezvous at 14 m/s: P1 -> n2 for kFly / 14 s, waits until kMeet, charges 300 s, n2 -> P2.
  const double g = 50.0 * kVbr / kFly;
  expect_at(v.uav_at(kT1 + 50.0), 1500.0 + 500.0 * g, 1500.0 - 1500.0 * g, "to_rendezvous");
  expect_at(v.uav_at(kT1 + kFly / kVbr + 1.0), 2000.0, 0.0, "waiting");
  expect_at(v.uav_at(kT1 + kMeet + 10.0), 2000.0, 0.0, "charging");
  const double h = 30.0 / kReturnS;
  expect_at(v.uav_at(kT1 + kMeet + kRecharge + 30.0), 2000.0 + 1000.0 * h, 1500.0 * h, "returning");
  // Leg 2 P2 -> P3 (straight down), then the battery ran out at kT2 + 100 s: it stays there.
  expect_at(v.uav_at(kT2 + 60.0), 3000.0, 1500.0 - 60.0 * kVbe, "flying");
  expect_at(v.uav_at(kT2 + 100.0), 3000.0, 1500.0 - 100.0 * kVbe, "depleted");
  expect_at(v.uav_at(kT2 + 5000.0), 3000.0, 1500.0 - 100.0 * kVbe, "depleted");
}

TEST(MissionView, UgvPatrolsAndDrivesItsDetour) {
  const MissionView v = mission();
  expect_at(v.ugv_at(50.0), kVg * 50.0, 0.0, "patrolling");
  // Detour from kUgvAtT1 on n0-n1 through n1 to n2 at 4.5 m/s.
  expect_at(v.ugv_at(kT1 + 100.0), kUgvAtT1 + 450.0, 0.0, "detouring");
  expect_at(v.ugv_at(kT1 + kMeet + 1.0), 2000.0, 0.0, "charging");
  // Leaves n2 with the UAV at kT1 + kMeet + 300 s and resumes its patrol toward n3.
  expect_at(v.ugv_at(kT1 + kMeet + kRecharge + 20.0), 2000.0 + 20.0 * kVg, 0.0, "patrolling");
  // From the state reported with the decision at P2 on: patrol toward n3 ...
  const double at_t2 = 2000.0 + kVg * (kT2 - (kT1 + kMeet + kRecharge));
  expect_at(v.ugv_at(kT2 + 10.0), at_t2 + 45.0, 0.0, "patrolling");
  // ... which it reaches before the end (kT2 + 100 s) and turns back toward n0; after the
  // outcome the UGV stays where it was at the end.
  ASSERT_GT(at_t2 + 100.0 * kVg, 3000.0);
  expect_at(v.ugv_at(kT2 + 5000.0), 3000.0 - (at_t2 + 100.0 * kVg - 3000.0), 0.0, "patrolling");
}

TEST(MissionView, StateOfChargePlanAndOutcome) {
  const MissionView v = mission();
  EXPECT_DOUBLE_EQ(v.soc_at(10.0), 1.0);
  EXPECT_DOUBLE_EQ(v.soc_at(kT1 + 10.0), 40000.0 / 60000.0);
  EXPECT_DOUBLE_EQ(v.soc_at(kT1 + kMeet + kRecharge + 1.0), 1.0);  // recharged
  EXPECT_DOUBLE_EQ(v.soc_at(kT2 + 1.0), 55000.0 / 60000.0);

  const json during = v.state(kT1 + 100.0);
  EXPECT_EQ(during.at("decision").at("action"), "rendezvous_br");
  EXPECT_EQ(during.at("decision").at("probabilities"), json({0.0, 0.2, 0.0, 0.8}));
  EXPECT_EQ(during.at("risk").at("delta"), 0.1);
  const json& plan = during.at("plan");
  EXPECT_EQ(plan.at("node"), "n2");
  EXPECT_NEAR(plan.at("meet_time_s").get<double>(), kT1 + kMeet, 1e-9);
  // The detour drawn: from the UGV's place at the decision through n1 to n2.
  EXPECT_EQ(plan.at("detour_xy"), json({{kUgvAtT1, 0.0}, {1000.0, 0.0}, {2000.0, 0.0}}));
  EXPECT_TRUE(during.at("outcome").is_null());
  EXPECT_EQ(during.at("decisions"), 2);

  EXPECT_TRUE(v.state(kT2 + 1.0).at("plan").is_null());
  const json end = v.state(kT2 + 100.0);
  EXPECT_EQ(end.at("outcome").at("outcome"), "uav_depleted");
  EXPECT_EQ(end.at("decisions"), 3);
  EXPECT_EQ(end.at("rendezvous_count"), 1);
  EXPECT_TRUE(v.finished());
  EXPECT_DOUBLE_EQ(*v.end_time(), kT2 + 100.0);
}

TEST(MissionView, LiveClockRunsAtTheMissionsPaceFromTheEarliestOrigin) {
  MissionView v(toy());
  EXPECT_DOUBLE_EQ(v.live_sim_time(50.0), 0.0);  // nothing known yet
  v.ingest(announcement(10.0), 99.0);
  v.ingest({{"kind", "decision_point"}, {"t_s", 0.0}, {"k", 0}, {"energy_j", 60000.0}}, 100.2);
  v.ingest(forward0(), 100.0);  // received earlier than the other: the origin is at most 100.0
  v.ingest({{"kind", "decision_point"}, {"t_s", 100.0}, {"k", 1}, {"energy_j", 50000.0}}, 111.0);  // late: ignored
  EXPECT_DOUBLE_EQ(v.live_sim_time(112.5), 125.0);
  MissionView fast(toy());
  fast.ingest(announcement(0.0), 1.0);
  fast.ingest({{"kind", "decision_point"}, {"t_s", 77.0}, {"k", 0}, {"energy_j", 60000.0}}, 2.0);
  EXPECT_DOUBLE_EQ(fast.live_sim_time(500.0), 77.0);  // event-driven: the latest sim time
}

TEST(MissionView, PositionsPastTheLastDecidedLegArePending) {
  MissionView v(toy());
  EXPECT_FALSE(v.pending_at(0.0));
  EXPECT_TRUE(v.pending_at(1.0));  // the first decision has not come
  v.ingest(announcement());
  v.ingest(forward0());
  EXPECT_FALSE(v.pending_at(kT1 - 1e-6));
  EXPECT_TRUE(v.pending_at(kT1 + 1e-6));  // at P1, the decision there not yet received
  expect_at(v.uav_at(kT1 + 5.0), 1500.0, 1500.0, "at_task_node");
  v.ingest(rendezvous1());
  EXPECT_FALSE(v.pending_at(kT2 - 1e-6));
  EXPECT_TRUE(v.pending_at(kT2 + 1e-6));
  EXPECT_FALSE(mission().pending_at(kT2 + 1e6));  // over: nothing more to come
}

TEST(MissionView, ResumedPlannerRecordsAreNotCountedTwice) {
  MissionView v = mission();
  v.ingest(forward0());  // a restarted planner logs its restored decisions again
  EXPECT_EQ(v.state(kT2 + 1.0).at("decisions"), 3);
  expect_at(v.uav_at(50.0), 1500.0 * 50.0 * kVbe / kLeg0, 500.0 + 1000.0 * 50.0 * kVbe / kLeg0, "flying");
}

TEST(MissionView, TheAnnouncementTopicIsNoRecordAndTheLogsAnnouncementReplacesIt) {
  // The planner's announcement topic may reach the view before the log's own record: it paces the
  // view until then, but only the log's lines are records (counted, served by /api/log).
  MissionView v(toy());
  v.observe(announcement(25.0), 1.0);
  EXPECT_DOUBLE_EQ(v.time_scale(), 25.0);
  EXPECT_EQ(v.state(0.0).at("records"), 0);
  v.ingest(announcement(10.0), 2.0);
  v.observe(announcement(25.0), 3.0);  // a late topic sample changes nothing
  EXPECT_DOUBLE_EQ(v.time_scale(), 10.0);
  EXPECT_EQ(v.state(0.0).at("records"), 1);
  json other = announcement();
  other["scenario_hash"] = "0000000000000000";
  EXPECT_THROW(MissionView(toy()).observe(other), RecordError);
}

void expect_rejected(const std::string& text, const std::string& fragment) {
  try {
    rdv::view::parse_record(text, "line 3");
    FAIL() << "accepted: " << text;
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("line 3", 0), 0u) << e.what();
  }
}

TEST(RecordParser, RejectsMalformedRecordsNamingTheField) {
  expect_rejected("{\"kind\": \"decision\", ", "not JSON");
  expect_rejected("[1, 2]", "expected a JSON object, got array");
  expect_rejected("{\"t_s\": 1}", "\"kind\": expected a string");
  json d = forward0();
  d.erase("probabilities");
  expect_rejected(d.dump(), "line 3 (decision): \"probabilities\": expected 4 non-negative numbers");
  d = forward0();
  d["probabilities"] = {0.5, 0.5};
  expect_rejected(d.dump(), "\"probabilities\"");
  d = forward0();
  d["action"] = "hover";
  expect_rejected(d.dump(), "\"action\": unknown action \"hover\"");
  d = forward0();
  d["t_s"] = "soon";
  expect_rejected(d.dump(), "\"t_s\": expected a finite number");
  d = rendezvous1();
  d["rendezvous"] = nullptr;
  expect_rejected(d.dump(), "\"rendezvous\": expected an object for action rendezvous_br");
  d = rendezvous1();
  d["rendezvous"].erase("meet_after_s");
  expect_rejected(d.dump(), "\"meet_after_s\"");
  expect_rejected(R"({"kind": "ugv_state", "t_s": 1, "edge": ["n0"], "offset_m": 0, "heading_task": 0})",
                  "(ugv_state): \"edge\": expected two road node ids");
  expect_rejected(R"({"kind": "mission_announced", "scenario_hash": "x", "time_scale": -1, "delta": 0.1})",
                  "\"time_scale\": negative");
  // Other kinds are kept as they are (the event log shows them).
  EXPECT_EQ(rdv::view::parse_record(R"({"kind": "peer_lost", "peer": "uav"})", "line 3").at("peer"), "uav");
}

TEST(RecordParser, RejectsRecordsThatContradictTheScenario) {
  MissionView v(toy());
  json other = announcement();
  other["scenario_hash"] = "0123456789abcdef";
  EXPECT_THROW(v.ingest(other), RecordError);
  json d = rendezvous1();
  d["rendezvous"]["node"] = "r99";
  try {
    v.ingest(d);
    FAIL();
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown road node \"r99\""), std::string::npos) << e.what();
  }
  d = forward0();
  d["k"] = 4;  // toy has 4 legs: decisions at k = 0..3
  EXPECT_THROW(v.ingest(d), RecordError);
  d = forward0();
  d["ugv"]["edge"] = {"n0", "n3"};  // no such road edge
  EXPECT_THROW(v.ingest(d), RecordError);
}

}  // namespace
