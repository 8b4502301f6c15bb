// The vehicle node base's rules (rdv/dds/vehicle_node.hpp, VehicleMission), without DDS: which
// announcement a vehicle follows (its team's, from the planner it names, naming this vehicle,
// for the scenario loaded, newer than the one it has, of its mission once it started), which
// checkpoint it resumes (this mission's, under the same disturbances) and what the checkpoint
// record says who it is. The messages are the agents' log lines after "uav: " / "ugv: ".

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/dds/vehicle_node.hpp"

namespace {

using nlohmann::json;
using rdv::dds::Sender;
using rdv::dds::VehicleMission;
using rdv::dds::VehicleRole;
using rdv::dds::VehicleSpec;
using rdv::msg::MissionAnnouncement;
using Verdict = VehicleMission::Verdict;
using Resume = VehicleMission::Resume;

VehicleSpec uav_spec() {
  return {.role = VehicleRole::kUav,
          .team_id = "t1",
          .vehicle_id = "uav1",
          .uav_id = "uav1",
          .seeded = true,
          .waits_for_running = true};
}
VehicleSpec ugv_spec() {
  return {.role = VehicleRole::kUgv,
          .team_id = "t1",
          .vehicle_id = "ugv1",
          .uav_id = "uav1",
          .seeded = false,
          .waits_for_running = false};
}

rdv::common::Scenario toy() {
  rdv::common::Scenario s;
  s.name = "toy";
  s.hash = "h-toy";
  return s;
}

VehicleMission uav(const std::vector<std::string>& disturbances = {}) {
  return VehicleMission(uav_spec(), toy(), rdv::common::parse_disturbances(disturbances));
}
VehicleMission ugv(const std::vector<std::string>& disturbances = {}) {
  return VehicleMission(ugv_spec(), toy(), rdv::common::parse_disturbances(disturbances));
}

/// Team t1's announcement of mission `mission_id`, run `incarnation`, message `seq`.
MissionAnnouncement announcement(std::uint64_t mission_id = 7, std::uint32_t incarnation = 1, std::uint64_t seq = 1,
                                 rdv::msg::MissionState state = rdv::msg::MISSION_ANNOUNCED) {
  MissionAnnouncement m;
  m.team_id("t1");
  m.seq(seq);
  m.scenario_name("toy");
  m.scenario_hash("h-toy");
  m.seed(42);
  m.time_scale(0.0);
  m.uav_id("uav1");
  m.ugv_id("ugv1");
  m.planner_id("planner");
  m.state(state);
  m.mission_id(mission_id);
  m.incarnation(incarnation);
  return m;
}

/// A writer of participant `participant` (empty: not discovered).
Sender from(const std::string& participant) {
  Sender s;
  s.participant = participant;
  s.guid = "0f12.0003";
  return s;
}
const Sender kPlanner = from("planner@t1");

TEST(VehicleMission, ANewerAnnouncementSupersedesAnOlderOrTheSameOneDoesNot) {
  VehicleMission v = uav();
  EXPECT_EQ(v.consider(announcement(7, 1, 1), kPlanner, false).verdict, Verdict::kAccepted);
  EXPECT_EQ(v.consider(announcement(7, 1, 2, rdv::msg::MISSION_RUNNING), kPlanner, true).verdict, Verdict::kAccepted);
  EXPECT_EQ(v.mission()->state(), rdv::msg::MISSION_RUNNING);
  // The same message again (a latched copy), an older one: stale, silently.
  for (const auto& m : {announcement(7, 1, 2), announcement(7, 1, 1)}) {
    const auto d = v.consider(m, kPlanner, true);
    EXPECT_EQ(d.verdict, Verdict::kStale);
    EXPECT_EQ(d.message, "");
  }
  // A restarted planner (incarnation 2) starts its seq again: newer all the same.
  EXPECT_EQ(v.consider(announcement(7, 2, 1), kPlanner, true).verdict, Verdict::kAccepted);
  EXPECT_EQ(v.consider(announcement(7, 1, 99), kPlanner, true).verdict, Verdict::kStale);
  EXPECT_EQ(v.mission()->incarnation(), 2u);
  EXPECT_EQ(v.mission()->seq(), 1u);
  EXPECT_TRUE(rdv::dds::supersedes(announcement(7, 1, 1), std::nullopt));
}

TEST(VehicleMission, AnotherTeamsAnnouncementIsIgnored) {
  VehicleMission v = ugv();
  MissionAnnouncement m = announcement();
  m.team_id("t2");
  m.time_scale(std::nan(""));  // the team comes first: not even looked at
  const auto d = v.consider(m, from("planner@t2"), false);
  EXPECT_EQ(d.verdict, Verdict::kIgnored);
  EXPECT_EQ(d.message, "ignoring the announcement of team \"t2\"");
  EXPECT_FALSE(v.mission().has_value());
}

TEST(VehicleMission, AnAnnouncementNotFromThePlannerItNamesIsRefused) {
  VehicleMission v = uav();
  auto d = v.consider(announcement(), from("rogue"), false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(
      d.message,
      "rejected announcement (state 0) naming planner \"planner\": sent by participant \"rogue\" (writer 0f12.0003)");
  d = v.consider(announcement(7, 1, 1, rdv::msg::MISSION_ABORTED), from(""), false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(
      d.message,
      "rejected announcement (state 3) naming planner \"planner\": sent by unknown participant (writer 0f12.0003)");
  // Another team's planner naming this team: not this team's planner.
  d = v.consider(announcement(), from("planner@t2"), false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_FALSE(v.mission().has_value());

  // A mission keeps its planner: another member naming itself the planner is refused.
  ASSERT_EQ(v.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  MissionAnnouncement m = announcement(7, 5, 1, rdv::msg::MISSION_FINISHED);
  m.planner_id("planner2");
  d = v.consider(m, from("planner2@t1"), false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(d.message,
            "rejected announcement (state 2) naming planner \"planner2\": sent by participant \"planner2@t1\" (writer "
            "0f12.0003)");
  EXPECT_EQ(v.mission()->planner_id(), "planner");
}

TEST(VehicleMission, AnAnnouncementForAnotherVehicleIsRefused) {
  MissionAnnouncement m = announcement();
  m.uav_id("uav9");
  auto d = uav().consider(m, kPlanner, false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(d.message, "rejected announcement: it names UAV \"uav9\", this is \"uav1\"");
  // The UGV checks itself and the UAV it serves.
  d = ugv().consider(m, kPlanner, false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(d.message, "rejected announcement naming UGV \"ugv1\" / UAV \"uav9\"");
  m = announcement();
  m.ugv_id("ugv9");
  d = ugv().consider(m, kPlanner, false);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(d.message, "rejected announcement naming UGV \"ugv9\" / UAV \"uav1\"");
  // The UAV does not check the UGV's id (it only reaches whoever the mission names).
  EXPECT_EQ(uav().consider(m, kPlanner, false).verdict, Verdict::kAccepted);
}

TEST(VehicleMission, AnAnnouncementForAnotherScenarioEndsTheAgent) {
  MissionAnnouncement m = announcement();
  m.scenario_name("isr_paper");
  m.scenario_hash("h-isr");
  for (VehicleMission v : {uav(), ugv()}) {
    const auto d = v.consider(m, kPlanner, false);
    EXPECT_EQ(d.verdict, Verdict::kWrongScenario);
    EXPECT_EQ(d.message,
              "the mission is for scenario \"isr_paper\" (hash h-isr), this agent loaded \"toy\" (hash h-toy)");
    EXPECT_FALSE(v.mission().has_value());
  }
}

TEST(VehicleMission, AnAnnouncementWithABadTimeScaleIsRefused) {
  VehicleMission v = uav();
  for (const auto& [scale, text] : std::vector<std::pair<double, std::string>>{
           {std::nan(""), "nan"}, {-1.0, "-1"}, {std::numeric_limits<double>::infinity(), "inf"}}) {
    MissionAnnouncement m = announcement();
    m.time_scale(scale);
    const auto d = v.consider(m, kPlanner, false);
    EXPECT_EQ(d.verdict, Verdict::kRejected);
    EXPECT_EQ(d.message, "rejected announcement with time scale " + text);
  }
  MissionAnnouncement m = announcement();
  m.time_scale(400.0);
  EXPECT_EQ(v.consider(m, kPlanner, false).verdict, Verdict::kAccepted);
}

TEST(VehicleMission, AnotherMissionIsTakenBeforeTheStartAndRefusedOnceStarted) {
  for (VehicleMission v : {uav(), ugv()}) {
    ASSERT_EQ(v.consider(announcement(7, 1, 1), kPlanner, false).verdict, Verdict::kAccepted);
    // Not started yet: the newer announcement of another mission replaces it.
    ASSERT_EQ(v.consider(announcement(8, 1, 2), kPlanner, false).verdict, Verdict::kAccepted);
    EXPECT_EQ(v.mission()->mission_id(), 8u);
    const auto d = v.consider(announcement(9, 2, 1), kPlanner, true);
    EXPECT_EQ(d.verdict, Verdict::kRejected);
    EXPECT_EQ(d.message, v.spec().role == VehicleRole::kUav
                             ? "rejected announcement of another mission (9) while flying mission 8"
                             : "rejected announcement of another mission (9)");
    EXPECT_EQ(v.mission()->mission_id(), 8u);
    // Its own mission's next announcement still comes through.
    EXPECT_EQ(v.consider(announcement(8, 1, 3, rdv::msg::MISSION_FINISHED), kPlanner, true).verdict,
              Verdict::kAccepted);
  }
}

/// A vehicle on mission 7 (seed 42, scenario "toy") and the checkpoint it would have written.
json checkpoint_of(const VehicleMission& v) { return v.record({{"reports_sent", 3}}); }

TEST(VehicleResume, NoCheckpointStartsFresh) {
  VehicleMission v = uav();
  ASSERT_EQ(v.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  EXPECT_EQ(v.resume(std::nullopt).resume, Resume::kNothing);
}

TEST(VehicleResume, ThisMissionsCheckpointIsResumed) {
  for (VehicleMission v : {uav({"extra_task:1:10:20"}), ugv({"ugv_stop:300:120"})}) {
    ASSERT_EQ(v.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
    const auto r = v.resume(checkpoint_of(v));
    EXPECT_EQ(r.resume, Resume::kResume);
    EXPECT_EQ(r.message, "");
  }
}

TEST(VehicleResume, ACheckpointOfAnotherMissionIsIgnored) {
  VehicleMission v = uav();
  ASSERT_EQ(v.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  const json mine = checkpoint_of(v);
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, json>>{{"mission_id", 6}, {"scenario_hash", "h-isr"}, {"seed", 43}}) {
    json other = mine;
    other[key] = value;
    EXPECT_EQ(v.resume(other).resume, Resume::kOtherMission) << key;
    other.erase(key);
    EXPECT_EQ(v.resume(other).resume, Resume::kOtherMission) << "without " << key;
  }
  // The UGV does not draw from the seed: a checkpoint of another seed is its own past.
  VehicleMission g = ugv();
  ASSERT_EQ(g.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  json other = checkpoint_of(g);
  other["seed"] = 43;
  EXPECT_EQ(g.resume(other).resume, Resume::kResume);
  other["mission_id"] = 6;
  EXPECT_EQ(g.resume(other).resume, Resume::kOtherMission);
}

TEST(VehicleResume, ACheckpointWrittenUnderOtherDisturbancesIsRefused) {
  VehicleMission before = ugv();
  ASSERT_EQ(before.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  VehicleMission now = ugv({"ugv_speed:0.5"});
  ASSERT_EQ(now.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  const auto r = now.resume(checkpoint_of(before));
  EXPECT_EQ(r.resume, Resume::kRefused);
  EXPECT_EQ(r.message,
            "the checkpoint was written under disturbances [], this run has [\"ugv_speed:0.5\"]: not resuming");
  // A checkpoint without the key was written without disturbances.
  json old = checkpoint_of(before);
  old.erase("disturbances");
  EXPECT_EQ(now.resume(old).resume, Resume::kRefused);
  EXPECT_EQ(before.resume(old).resume, Resume::kResume);
}

TEST(VehicleResume, TheRecordNamesTheMissionTheVehicleAndItsWorld) {
  VehicleMission a = uav({"uav_energy_bias:1.1"});
  ASSERT_EQ(a.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  EXPECT_EQ(a.record({{"commands", json::array()}}), json({{"commands", json::array()},
                                                           {"mission_id", 7},
                                                           {"team_id", "t1"},
                                                           {"uav_id", "uav1"},
                                                           {"scenario_hash", "h-toy"},
                                                           {"seed", 42},
                                                           {"disturbances", {"uav_energy_bias:1.1"}}}));
  VehicleMission g = ugv();
  ASSERT_EQ(g.consider(announcement(), kPlanner, false).verdict, Verdict::kAccepted);
  EXPECT_EQ(g.record({{"orders", json::array()}}), json({{"orders", json::array()},
                                                         {"mission_id", 7},
                                                         {"team_id", "t1"},
                                                         {"ugv_id", "ugv1"},
                                                         {"scenario_hash", "h-toy"},
                                                         {"disturbances", json::array()}}));
}

}  // namespace
