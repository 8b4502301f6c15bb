// Disturbances in the distributed mission (docs/simulation.md, "Disturbances"): the UGV process
// applies the UGV's, the UAV process the UAV's, the planner knows none, and the mission equals
// `rdv_plan simulate` with the same seed and disturbances; a UGV restarted inside its stop
// window is still stopped (its checkpoint replays under the same disturbances).

#include <gtest/gtest.h>
#include <signal.h>

#include <string>
#include <vector>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

std::vector<std::string> disturbance_args(const std::vector<std::string>& specs) {
  std::vector<std::string> out;
  for (const auto& s : specs) out.insert(out.end(), {"--disturbance", s});
  return out;
}

/// The two simulated missions differ somewhere a decision can see (else the test proves nothing).
bool differ(const json& a, const json& b) {
  if (a.at("total_time_s") != b.at("total_time_s") || a.at("events").size() != b.at("events").size()) return true;
  for (std::size_t i = 0; i < a.at("events").size(); ++i)
    if (a["events"][i].at("ugv") != b["events"][i].at("ugv") || a["events"][i].at("energy_j") != b["events"][i].at("energy_j"))
      return true;
  return false;
}

TEST(DisturbedMission, EqualsSimulateWithTheSameSeedAndDisturbances) {
  // isr_paper, seed 9: a 2-minute UGV stop at 5 min and an extra task point on the leg 11 -> 12
  // (the magnitudes of docs/evaluation.md's disturbance table); trial 0 of seed 9 reaches node 12,
  // and each of the two changes the mission.
  const std::vector<std::string> specs{"ugv_stop:300:120", "extra_task:11:17000:4500"};
  MissionSpec s = spec("isr_paper", 9);
  s.agent_extra = disturbance_args(specs);
  Mission m(s);
  m.start_all();
  m.expect_clean_exit(90s);
  const json dist = m.summary();
  const json sim = simulate("isr_paper", 9, m.dir(), disturbance_args(specs));
  ASSERT_TRUE(differ(sim, simulate("isr_paper", 9, m.dir(), disturbance_args({specs[0]}))))
      << "the UAV's extra task changed nothing in trial 0 of seed 9";
  ASSERT_TRUE(differ(sim, simulate("isr_paper", 9, m.dir(), disturbance_args({specs[1]}))))
      << "the UGV's stop changed nothing in trial 0 of seed 9";
  expect_same_mission(dist, sim);
  EXPECT_EQ(sim.at("disturbances"), json(specs));
  // Each vehicle applied and reported its own part; the UAV's is in the summary.
  EXPECT_EQ(dist.at("uav").at("disturbances"), json::array({"extra_task:11:17000:4500"}));
  EXPECT_TRUE(m.uav->output_contains("disturbances in force: extra_task:11:17000:4500")) << m.uav->output();
  EXPECT_TRUE(m.ugv->output_contains("disturbances in force: ugv_stop:300:120")) << m.ugv->output();
}

TEST(DisturbedMission, UgvRestartedDuringItsStopIsStillStopped) {
  // toy seed 1: the UGV leaves its first rendezvous at 541.7 s and is asked where it is at the
  // decision k = 2 (720.3 s); it stands still in [545, 715] s. Killed inside that window and
  // restarted with the same command line, it must answer k = 2 as the uninterrupted UGV does.
  const std::vector<std::string> specs{"ugv_stop:545:170"};
  MissionSpec s = spec("toy", 1, 200.0);
  s.ugv_extra = disturbance_args(specs);
  Mission m(s);
  m.start_all();
  ASSERT_TRUE(wait_until(
      [&] {
        return m.log_has([](const json& r) {
          return r.value("kind", "") == "rendezvous_status" && r.value("vehicle", "") == "ugv1" &&
                 r.value("status", "") == "done";
        });
      },
      30s))
      << m.planner->output();
  m.ugv->signal(SIGKILL);
  ASSERT_TRUE(m.ugv->wait_exit(5s).has_value());
  m.restart("ugv");
  m.expect_clean_exit(60s);
  EXPECT_TRUE(m.ugv->output_contains("resumed from the checkpoint")) << m.ugv->output();
  EXPECT_TRUE(m.ugv->output_contains("disturbances in force: ugv_stop:545:170")) << m.ugv->output();
  const json sim = simulate("toy", 1, m.dir(), disturbance_args(specs));
  ASSERT_TRUE(differ(sim, simulate("toy", 1, m.dir()))) << "the stop changed nothing in trial 0 of seed 1";
  // The UGV was killed after its first rendezvous ended (541.7 s) and restarted: its checkpoint
  // replayed under the stop.
  const json dist = m.summary();
  expect_same_mission(dist, sim);
  // The k = 2 answer is the stopped UGV's: 170 s of patrol (765 m) behind the undisturbed one.
  const json plain = simulate("toy", 1, m.dir());
  EXPECT_NEAR(dist.at("events").at(2).at("ugv").at("x").get<double>(), sim.at("events").at(2).at("ugv").at("x").get<double>(),
              1e-6);
  EXPECT_NEAR(plain.at("events").at(2).at("ugv").at("x").get<double>() - dist.at("events").at(2).at("ugv").at("x").get<double>(),
              170.0 * 4.5, 1e-6);
}

TEST(DisturbedMission, ACheckpointOfAnotherWorldIsNotResumed) {
  // The UGV killed mid-mission and restarted under other disturbances refuses its checkpoint.
  MissionSpec s = spec("toy", 1, 200.0);
  Mission m(s);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", -1) == 1; }); },
                         30s))
      << m.planner->output();
  m.ugv->signal(SIGKILL);
  ASSERT_TRUE(m.ugv->wait_exit(5s).has_value());
  std::vector<std::string> args{RDV_UGV_EXE, "--scenario", scenario("toy"), "--team", m.team(), "--domain",
                                std::to_string(m.domain()), "--lease", std::to_string(kLease), "--state-dir",
                                (m.dir() / "state").string(), "--disturbance", "ugv_speed:0.5"};
  Child other("ugv.other", args, m.dir());
  const auto rc = other.wait_exit(30s);
  ASSERT_TRUE(rc.has_value()) << other.output();
  EXPECT_EQ(*rc, 1);
  EXPECT_TRUE(other.output_contains("the checkpoint was written under disturbances [], this run has [\"ugv_speed:0.5\"]"))
      << other.output();
}

}  // namespace
