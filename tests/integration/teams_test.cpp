// Several teams on one DDS domain (docs/distributed.md, "Peers"): each team's processes judge
// matching, joining and liveliness on their own team's participants only, so one team's
// start, end, abort or crash changes nothing for another.

#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <string>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

MissionSpec team_spec(std::uint64_t seed, double time_scale, bool ros2) {
  MissionSpec o = spec("toy", seed, time_scale);
  if (ros2) o.all_extra = {"--ros2"};
  return o;
}

void expect_three_teams_each_equal_their_solo_runs(bool ros2) {
  // Different seeds and paces: team A (event-driven) ends first while B and C still fly.
  Mission a(team_spec(1, 0.0, ros2), "A");
  Mission b(team_spec(3, 400.0, ros2), "B");
  Mission c(team_spec(7, 300.0, ros2), "C");
  ASSERT_EQ(a.domain(), b.domain());
  for (Mission* m : {&a, &b, &c}) m->start_all();
  for (Mission* m : {&a, &b, &c}) m->expect_clean_exit(60s);
  expect_same_mission(a.summary(), simulate("toy", 1, a.dir()));
  expect_same_mission(b.summary(), simulate("toy", 3, b.dir()));
  expect_same_mission(c.summary(), simulate("toy", 7, c.dir()));
  for (Mission* m : {&a, &b, &c}) {
    EXPECT_FALSE(m->log_has_kind("peer_lost")) << m->team() << ": another team's end counted as a loss";
    EXPECT_FALSE(m->log_has([](const json& r) { return r.value("kind", "") == "peer_joined" && r.value("peer", "") == ""; }));
  }
}

TEST(Teams, ThreeTeamsOnOneDomainEachEqualsItsSoloRun) { expect_three_teams_each_equal_their_solo_runs(false); }

// ROS 2 naming: the types are keyless, so all teams' samples share one instance per topic and
// every reader tells the teams apart by the team and vehicle ids in the samples (and the sender).
TEST(Teams, ThreeTeamsWithRos2NamingEachEqualsItsSoloRun) { expect_three_teams_each_equal_their_solo_runs(true); }

TEST(Teams, KillingOneTeamsUgvIsSeenByThatTeamAlone) {
  MissionSpec sb = spec("toy", 3, 200.0);
  sb.planner_extra = {"--recovery-timeout", "1"};
  Mission a(spec("toy", 1, 300.0), "A");
  Mission b(sb, "B");
  Mission c(spec("toy", 7, 300.0), "C");
  for (Mission* m : {&a, &b, &c}) m->start_all();
  ASSERT_TRUE(wait_until([&] { return b.log_has_kind("decision"); }, 30s));
  b.ugv->signal(SIGKILL);
  const auto t0 = Clock::now();
  ASSERT_TRUE(wait_until(
      [&] { return b.log_has([](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == "ugv"; }); },
      std::chrono::milliseconds(static_cast<int>(1000 * (kLease + 1.0)))))
      << "team B's planner did not see its UGV lost within lease + 1 s:\n" << b.planner->output();
  const double detect_s = std::chrono::duration<double>(Clock::now() - t0).count();
  // Team B aborts (ugv_lost after its 1 s recovery timeout); A and C fly on undisturbed.
  const auto rc = b.planner->wait_exit(10s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  EXPECT_EQ(b.summary().at("outcome"), "ugv_lost");
  const auto urc = b.uav->wait_exit(10s);
  ASSERT_TRUE(urc.has_value());
  EXPECT_EQ(*urc, 0);
  for (Mission* m : {&a, &c}) m->expect_clean_exit(60s);
  expect_same_mission(a.summary(), simulate("toy", 1, a.dir()));
  expect_same_mission(c.summary(), simulate("toy", 7, c.dir()));
  for (Mission* m : {&a, &c}) EXPECT_FALSE(m->log_has_kind("peer_lost")) << m->team() << " saw team B's UGV as its own";
  std::printf("[teams] team B's UGV killed: seen by team B's planner %.3f s later (lease %.1f s); teams A and C "
              "completed as their solo runs\n",
              detect_s, kLease);
}

}  // namespace
