// Restart and resume (docs/distributed.md, "Lifecycle and recovery"): any one process killed
// with SIGKILL at a kill point of a paced mission and restarted with the same command line
// rejoins it, and the mission ends exactly as the uninterrupted one (`rdv_plan simulate` for
// the same seed, which the uninterrupted distributed mission equals: mission_test.cpp).

#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <map>
#include <string>

#include "mission_fixture.hpp"
#include "rdv/dds/participant.hpp"

namespace {

using namespace rdv::itest;

/// Where the mission is when the process is killed.
enum class KillPoint {
  kAfterFirstRendezvousDecision,  ///< decision k = 1 (rendezvous) logged: the UAV flies to the meeting point
  kDuringRendezvous,              ///< the UAV reported "arrived" at the first meeting point, not yet "done"
  kAtDecisionPoint2,              ///< the UAV's decision point k = 2 logged (after the first rendezvous)
};

struct ResumeCase {
  std::string process;  ///< planner | uav | ugv
  KillPoint point;
  bool at_once;  ///< restarted at once (within the lease) instead of after the loss is seen
  bool ros2 = false;  ///< every process with --ros2 (keyless types: the latched plan and announcement per writer)
};

std::string name(const ResumeCase& c) {
  std::string p = c.point == KillPoint::kAfterFirstRendezvousDecision ? "AfterDecision1"
                  : c.point == KillPoint::kDuringRendezvous          ? "DuringRendezvous"
                                                                     : "AtDecisionPoint2";
  return c.process + "_" + p + (c.at_once ? "_RestartAtOnce" : "_RestartAfterLoss") + (c.ros2 ? "_Ros2" : "");
}
void PrintTo(const ResumeCase& c, std::ostream* os) { *os << name(c); }

bool reached(const Mission& m, KillPoint p) {
  return m.log_has([p](const json& r) {
    const std::string kind = r.value("kind", "");
    switch (p) {
      case KillPoint::kAfterFirstRendezvousDecision: return kind == "decision" && r.value("k", -1) == 1;
      case KillPoint::kDuringRendezvous:
        return kind == "rendezvous_status" && r.value("vehicle", "") == "uav1" && r.value("status", "") == "arrived";
      case KillPoint::kAtDecisionPoint2: return kind == "decision_point" && r.value("k", -1) == 2;
    }
    return false;
  });
}

class Resume : public ::testing::TestWithParam<ResumeCase> {};

TEST_P(Resume, KillAndRestartEqualsTheUninterruptedMission) {
  const ResumeCase c = GetParam();
  // toy seed 1: 4 decisions, rendezvous at k = 1 and k = 2, 1373 s of sim time; at 400x real
  // time about 3.4 s of wall time.
  MissionSpec o = spec("toy", 1, 400.0);
  if (c.ros2) o.all_extra = {"--ros2"};
  Mission m(o);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return reached(m, c.point); }, 30s)) << m.planner->output();
  auto& victim = m.process(c.process);
  victim->signal(SIGKILL);
  ASSERT_TRUE(victim->wait_exit(5s).has_value());
  const auto killed_at = Clock::now();
  if (!c.at_once) {
    // Restart once the loss is seen: by the planner (an agent died) or by both agents.
    if (c.process == "planner") {
      ASSERT_TRUE(wait_until([&] { return m.uav->output_contains("planner lost") && m.ugv->output_contains("planner lost"); },
                             10s))
          << m.uav->output();
    } else {
      ASSERT_TRUE(wait_until(
          [&] {
            return m.log_has([&](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == c.process; });
          },
          10s))
          << m.planner->output();
    }
  }
  const double down_s = std::chrono::duration<double>(Clock::now() - killed_at).count();
  m.restart(c.process);
  m.expect_clean_exit(60s);
  const json dist = m.summary();
  expect_same_mission(dist, simulate("toy", 1, m.dir()));
  // The log is valid JSON lines from the first to the last (mission_log() parses every line)
  // and records the loss and the resume.
  const auto log = m.mission_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front().at("kind"), "mission_announced");
  EXPECT_EQ(log.back().at("kind"), "outcome");
  if (c.process == "planner") {
    EXPECT_TRUE(m.log_has_kind("restart"));
    EXPECT_TRUE(m.log_has_kind("resumed"));
    EXPECT_EQ(dist.value("planner_runs", 1), 2);
    // Appended, never truncated: the decisions of the first run are still there, once each.
    int decisions = 0;
    for (const auto& r : log)
      if (r.value("kind", "") == "decision") ++decisions;
    EXPECT_EQ(decisions, 4);
  } else {
    if (!c.at_once) {
      EXPECT_TRUE(m.log_has([&](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == c.process; }));
    }
    int joined = 0;
    for (const auto& r : log)
      if (r.value("kind", "") == "peer_joined" && r.value("peer", "") == c.process) ++joined;
    EXPECT_GE(joined, 2) << "the first start and the restart";
  }
  std::printf("[resume] %s: %s, total %.6f s, %d rendezvous; down %.2f s\n", name(c).c_str(),
              dist["outcome"].get<std::string>().c_str(), dist["total_time_s"].get<double>(),
              dist["rendezvous_count"].get<int>(), down_s);
}

std::vector<ResumeCase> cases() {
  std::vector<ResumeCase> out;
  for (const char* p : {"planner", "uav", "ugv"}) {
    for (KillPoint k : {KillPoint::kAfterFirstRendezvousDecision, KillPoint::kDuringRendezvous, KillPoint::kAtDecisionPoint2})
      out.push_back({p, k, false});
    out.push_back({p, KillPoint::kDuringRendezvous, true});
  }
  // With ROS 2 naming (keyless types) a restarted UGV must still get its current plan and a
  // restarted planner's vehicles its new announcement, each from its writer's latched history.
  out.push_back({"ugv", KillPoint::kAfterFirstRendezvousDecision, false, true});
  out.push_back({"planner", KillPoint::kDuringRendezvous, false, true});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Kill, Resume, ::testing::ValuesIn(cases()), [](const auto& info) { return name(info.param); });

// A process killed between a write and the message it precedes (docs/distributed.md, "What is
// on disk when"): the journal's fault-injection point (RDV_TEST_CRASH_AFTER_RECORD) kills it
// with SIGKILL right after the record is appended, before anything it precedes is sent. The
// restarted process (same command line, no injection) resumes, and the mission equals the
// uninterrupted one.
struct CrashCase {
  std::string process;  ///< planner | uav | ugv
  std::string file;     ///< the journal: mission_log | checkpoint
  std::string record;   ///< text the record contains
  int nth;              ///< the nth such record
  std::string label;
};

void PrintTo(const CrashCase& c, std::ostream* os) { *os << c.label; }

/// `o` with `c.process`'s first run killed by the journal's fault injection after `c`'s record.
MissionSpec crashing_after_record(MissionSpec o, const CrashCase& c) {
  auto injected = std::make_shared<bool>(false);
  o.wrap = [c, injected](const std::string& role, std::vector<std::string> args) {
    if (role != c.process || *injected) return args;
    *injected = true;  // the first run only
    std::vector<std::string> env{"/usr/bin/env", "RDV_TEST_CRASH_AFTER_RECORD=" + c.file + "|" + c.record + "|" +
                                                     std::to_string(c.nth)};
    env.insert(env.end(), args.begin(), args.end());
    return env;
  };
  return o;
}

class CrashAfterWrite : public ::testing::TestWithParam<CrashCase> {};

TEST_P(CrashAfterWrite, BeforeItsSendResumesToTheUninterruptedMission) {
  const CrashCase c = GetParam();
  Mission m(crashing_after_record(spec("toy", 1, 400.0), c));
  m.start_all();
  auto& victim = m.process(c.process);
  const auto rc = victim->wait_exit(30s);
  ASSERT_TRUE(rc.has_value()) << "the injected crash did not happen:\n" << victim->output();
  EXPECT_EQ(*rc, -SIGKILL) << victim->output();  // (Child reports a signal as its negative)
  m.restart(c.process);
  m.expect_clean_exit(60s);
  expect_same_mission(m.summary(), simulate("toy", 1, m.dir()));
  const auto log = m.mission_log();  // valid JSON lines to the last
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().at("kind"), "outcome");
  // Every decision is in the log once, wherever the process was killed: a decision the restarted
  // planner makes again from a logged decision point (killed between the two records) is logged.
  std::map<int, int> per_k;
  for (const auto& r : log)
    if (r.value("kind", "") == "decision") ++per_k[r.at("k").get<int>()];
  EXPECT_EQ(per_k, (std::map<int, int>{{0, 1}, {1, 1}, {2, 1}, {3, 1}}));
  std::printf("[resume] %s killed after its record #%d containing %s: mission equals simulate\n", c.process.c_str(), c.nth,
              c.record.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Journal, CrashAfterWrite,
    ::testing::Values(CrashCase{"planner", "mission_log", R"("kind":"decision")", 2, "planner_AfterDecision2"},
                      CrashCase{"planner", "mission_log", R"("kind":"decision_point")", 3, "planner_AfterDecisionPoint3"},
                      CrashCase{"uav", "checkpoint", R"("commands")", 2, "uav_AfterCommand2"},
                      CrashCase{"ugv", "checkpoint", R"("order":"decision_point")", 2, "ugv_AfterDecisionPoint2"},
                      CrashCase{"ugv", "checkpoint", R"("order":"plan")", 1, "ugv_AfterPlan1"}),
    [](const auto& info) { return info.param.label; });

// A vehicle restarted with an empty --state-dir (its disk replaced, another machine) gets the
// planner's copy of its checkpoint back and resumes from it (docs/distributed.md, "A vehicle
// without its state"): the mission ends exactly as the uninterrupted one.
class EmptyStateDir : public ::testing::TestWithParam<std::string> {};

fs::path checkpoint_file(const Mission& m, const std::string& id) {
  return m.dir() / "state" / (rdv::dds::member_name(m.team(), id) + ".checkpoint.jsonl");
}

TEST_P(EmptyStateDir, AVehicleRestartedWithoutItsCheckpointResumesFromThePlannersCopy) {
  const std::string role = GetParam();
  const std::string id = role == "uav" ? "uav1" : "ugv1";
  Mission m(spec("toy", 1, 400.0));
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 2; }, 30s)) << m.planner->output();
  auto& victim = m.process(role);
  victim->signal(SIGKILL);
  ASSERT_TRUE(victim->wait_exit(5s).has_value());
  const fs::path checkpoint = checkpoint_file(m, id);
  ASSERT_TRUE(fs::exists(checkpoint)) << checkpoint;
  fs::remove(checkpoint);
  m.restart(role);
  m.expect_clean_exit(60s);
  expect_same_mission(m.summary(), simulate("toy", 1, m.dir()));
  EXPECT_TRUE(victim->output_contains("[" + role + "] no checkpoint: resuming from the planner's copy of it"))
      << victim->output();
  EXPECT_TRUE(m.planner->output_contains("[planner] " + id + " rejoined without its checkpoint: sent it the planner's copy"))
      << m.planner->output();
  EXPECT_TRUE(m.log_has([&](const json& r) {
    return r.value("kind", "") == "vehicle_event" && r.value("source", "") == id &&
           r.value("event", "") == "checkpoint_restored";
  }));
  const auto log = m.mission_log();  // valid JSON lines to the last
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().at("kind"), "outcome");
}

INSTANTIATE_TEST_SUITE_P(Vehicle, EmptyStateDir, ::testing::Values("uav", "ugv"),
                         [](const auto& info) { return info.param; });

// The copy lags the checkpoint when the vehicle dies between writing a record and sending its
// copy (the journal's fault-injection point, as in CrashAfterWrite): the vehicle restarted without
// its checkpoint resumes from the copy before, and the mission still equals the uninterrupted one.
class StaleCopy : public ::testing::TestWithParam<CrashCase> {};

TEST_P(StaleCopy, AVehicleWithoutItsCheckpointResumesFromTheCopyBeforeItsLastRecord) {
  const CrashCase c = GetParam();
  const std::string id = c.process == "uav" ? "uav1" : "ugv1";
  Mission m(crashing_after_record(spec("toy", 1, 400.0), c));
  m.start_all();
  auto& victim = m.process(c.process);
  const auto rc = victim->wait_exit(30s);
  ASSERT_TRUE(rc.has_value()) << "the injected crash did not happen:\n" << victim->output();
  EXPECT_EQ(*rc, -SIGKILL) << victim->output();
  const fs::path checkpoint = checkpoint_file(m, id);
  ASSERT_TRUE(fs::exists(checkpoint)) << checkpoint;
  fs::remove(checkpoint);
  m.restart(c.process);
  m.expect_clean_exit(60s);
  expect_same_mission(m.summary(), simulate("toy", 1, m.dir()));
  EXPECT_TRUE(victim->output_contains("no checkpoint: resuming from the planner's copy of it")) << victim->output();
  const auto log = m.mission_log();  // valid JSON lines to the last
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().at("kind"), "outcome");
}

INSTANTIATE_TEST_SUITE_P(
    EmptyStateDir, StaleCopy,
    ::testing::Values(CrashCase{"uav", "checkpoint", R"("commands")", 2, "uav_AfterCommand2"},
                      CrashCase{"ugv", "checkpoint", R"("order":"plan")", 1, "ugv_AfterPlan1"}),
    [](const auto& info) { return info.param.label; });

// The planner's copies live in its memory: a planner restarted while the UAV is down holds none
// of the UAV's (the UGV's comes again from its latched writer). The UAV restarted then without its
// checkpoint cannot carry on the mission: the planner ends it at once as aborted, naming it,
// well within the recovery timeout (30 s) instead of at --timeout.
TEST(EmptyStateDir, AVehicleWithoutItsCheckpointAfterThePlannerRestartedEndsTheMissionAsStateLost) {
  Mission m(spec("toy", 1, 400.0));
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 2; }, 30s)) << m.planner->output();
  m.uav->signal(SIGKILL);
  ASSERT_TRUE(m.uav->wait_exit(5s).has_value());
  m.planner->signal(SIGKILL);
  ASSERT_TRUE(m.planner->wait_exit(5s).has_value());
  const fs::path checkpoint = checkpoint_file(m, "uav1");
  ASSERT_TRUE(fs::exists(checkpoint)) << checkpoint;
  fs::remove(checkpoint);
  const auto restarted = Clock::now();
  m.restart("planner");
  m.restart("uav");
  ASSERT_TRUE(wait_until([&] { return m.has_summary(); }, 20s)) << m.planner->output() << m.uav->output();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - restarted).count(), 10.0);
  m.expect_aborted_exit();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  const std::string reason = s.value("reason", "");
  EXPECT_EQ(reason.rfind("state_lost: uav1 rejoined without its checkpoint after ", 0), 0u) << reason;
  EXPECT_NE(reason.find("this planner holds no copy of it"), std::string::npos) << reason;
  EXPECT_TRUE(m.planner->output_contains("planner: " + reason)) << m.planner->output();
  const auto log = m.mission_log();  // valid JSON lines to the last
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().at("kind"), "outcome");
}

}  // namespace
