// Distributed mission over real processes and real Fast DDS (UDP loopback only).
//
// Every test uses its own DDS domain and team id, starts rdv_planner, rdv_uav_agent and
// rdv_ugv_agent as child processes (killed with their process group if a test fails), and
// waits on events (files appearing, log lines, exits) with timeouts, never fixed sleeps.
// The reference for equality is `rdv_plan simulate --json` (the in-process physical
// simulator) for the same seed.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "mission_fixture.hpp"
#include "rdv/dds/dds.hpp"

namespace {

using namespace rdv::itest;
using rdv::itest::Child;

// ---------------------------------------------------------------- full mission

TEST(Mission, IsrPaperCompletesEventDrivenInSeconds) {
  Mission m(spec("isr_paper", 1));
  const auto t0 = rdv::itest::Clock::now();
  m.start_all();
  m.expect_clean_exit();
  const double wall = std::chrono::duration<double>(rdv::itest::Clock::now() - t0).count();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "completed");
  EXPECT_EQ(s.at("decisions"), 19);
  EXPECT_GT(s.at("rendezvous_count").get<int>(), 0);
  EXPECT_EQ(s.at("seed"), 1);
  EXPECT_LT(s.at("wall_time_s").get<double>(), 3.0) << "event-driven mission (after the agents matched)";
  EXPECT_LT(wall, 15.0) << "whole run including process start, discovery and policy loading";
  const auto& rt = s.at("uav").at("decision_round_trip_ms");
  EXPECT_EQ(rt.at("n"), 19);
  std::printf("[timing] isr_paper seed 1: mission %.3f s wall (event-driven), whole run %.2f s; decision round trip "
              "median %.3f ms, p99 %.3f ms\n",
              s["wall_time_s"].get<double>(), wall, rt["median"].get<double>(), rt["p99"].get<double>());
  // The mission log has a line per event, ending with the outcome.
  const auto log = m.mission_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().at("kind"), "outcome");
  EXPECT_TRUE(fs::exists(m.dir() / "map" / "route.gp"));
  // Every rendezvous has one plan id; the UAV (from its command) and the UGV (from its plan)
  // report their statuses under it and both finish it.
  std::set<std::uint64_t> plans;
  for (const auto& r : log)
    if (r.value("kind", "") == "decision" && r.contains("rendezvous") && r["rendezvous"].is_object())
      plans.insert(r["rendezvous"].at("plan_id").get<std::uint64_t>());
  EXPECT_EQ(plans.size(), s.at("rendezvous_count").get<std::size_t>());
  std::map<std::string, std::set<std::uint64_t>> done;
  for (const auto& r : log) {
    if (r.value("kind", "") != "rendezvous_status") continue;
    const auto id = r.at("plan_id").get<std::uint64_t>();
    EXPECT_TRUE(plans.count(id)) << r.dump();
    if (r.value("status", "") == "done") done[r.at("vehicle").get<std::string>()].insert(id);
  }
  EXPECT_EQ(done["uav1"], plans);
  EXPECT_EQ(done["ugv1"], plans);
}

TEST(Mission, UavRendezvousRequestsAreAnswered) {
  // The UAV asks for a rendezvous at every decision point below 99 % state of charge; the
  // planner answers each request with a best-endurance rendezvous at that (or the next) node.
  Mission m(spec("toy", 3, 0.0, {"--request-rendezvous-below", "0.99"}));
  m.start_all();
  m.expect_clean_exit();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "completed");
  EXPECT_TRUE(m.log_has([](const json& r) { return r.value("kind", "") == "rendezvous_request"; }));
  int forced = 0;
  for (const auto& e : s.at("events")) {
    if (!e.value("forced_by_request", false)) continue;
    ++forced;
    EXPECT_EQ(e.at("action"), "rendezvous_be");
    EXPECT_TRUE(e.at("rendezvous").is_object());
  }
  EXPECT_GE(s.at("rendezvous_count").get<int>(), 3) << "a rendezvous at every node after the first";
  std::printf("[requests] %d decisions changed to a rendezvous by a UAV request\n", forced);
}

// ---------------------------------------------------------------- equality with the simulator

struct SeedCase {
  std::string scenario;
  std::uint64_t seed;
  std::string expected_outcome;  ///< empty: whatever the simulator says
};
void PrintTo(const SeedCase& c, std::ostream* os) { *os << c.scenario << " seed " << c.seed; }

class SameAsSimulator : public ::testing::TestWithParam<SeedCase> {};

TEST_P(SameAsSimulator, DistributedMissionEqualsRdvPlanSimulate) {
  const SeedCase c = GetParam();
  Mission m(spec(c.scenario, c.seed));
  m.start_all();
  m.expect_clean_exit();
  const json dist = m.summary();
  const json sim = simulate(c.scenario, c.seed, m.dir());
  if (!c.expected_outcome.empty()) {
    EXPECT_EQ(sim.at("outcome"), c.expected_outcome) << "the seed no longer exercises this case";
  }
  expect_same_mission(dist, sim);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SameAsSimulator,
                         ::testing::Values(SeedCase{"isr_paper", 1, ""}, SeedCase{"isr_paper", 2, ""},
                                           SeedCase{"isr_paper", 33, ""}, SeedCase{"toy", 1, ""},
                                           SeedCase{"toy", 3, ""}, SeedCase{"toy", 5, ""}),
                         [](const auto& info) {
                           return info.param.scenario + "_seed" + std::to_string(info.param.seed);
                         });

// ROS 2 naming (--ros2 on every process: topics rt/rdv/*, keyless rosidl-named types;
// docs/interop.md) changes names only: the mission equals the native one and the simulator.
TEST(SameAsSimulatorRos2, Ros2NamingFliesTheNativeMission) {
  MissionSpec ros2 = spec("isr_paper", 2);
  ros2.all_extra = {"--ros2"};
  Mission r(ros2, "ros2");
  Mission n(spec("isr_paper", 2), "native");
  r.start_all();
  n.start_all();
  r.expect_clean_exit();
  n.expect_clean_exit();
  EXPECT_TRUE(r.planner->output_contains("ROS 2 naming: topics rt/rdv/*")) << "the planner did not say it runs with ROS 2 naming";
  const json sim = simulate("isr_paper", 2, r.dir());
  expect_same_mission(r.summary(), sim);
  expect_same_mission(n.summary(), sim);
  expect_same_mission(r.summary(), n.summary());
}

TEST(SameAsSimulatorDepleted, SeedWhereTheUavRunsOutOfEnergy) {
  // The first seed whose simulated trial 0 runs out of energy (the policy allows risk delta).
  const fs::path dir = work_dir();
  std::uint64_t seed = 0;
  json sim;
  for (std::uint64_t s = 1; s <= 200 && seed == 0; ++s) {
    json r = simulate("toy", s, dir);
    if (r.at("outcome") == "uav_depleted") {
      seed = s;
      sim = r;
    }
  }
  ASSERT_NE(seed, 0u) << "no toy seed in 1..200 depletes the UAV";
  std::printf("[seed] toy seed %llu: uav_depleted at k = %d\n", static_cast<unsigned long long>(seed),
              sim.value("depleted_at_k", -1));
  Mission m(spec("toy", seed));
  m.start_all();
  m.expect_clean_exit();
  const json dist = m.summary();
  EXPECT_EQ(dist.at("outcome"), "uav_depleted");
  expect_same_mission(dist, sim);
  EXPECT_EQ(dist.at("depleted_at_k"), sim.at("depleted_at_k"));
}

// ---------------------------------------------------------------- start order

enum class Last { kPlanner, kUav, kUgv };

class StartOrder : public ::testing::TestWithParam<Last> {};

TEST_P(StartOrder, AnyProcessMayStartLast) {
  Mission m(spec("toy", 3));
  const Last last = GetParam();
  // The first two start and settle (they say they are waiting), then the last one starts.
  if (last != Last::kPlanner) m.start_planner();
  if (last != Last::kUav) m.start_uav();
  if (last != Last::kUgv) m.start_ugv();
  for (Child* c : {m.planner.get(), m.uav.get(), m.ugv.get()})
    if (c) {
      ASSERT_TRUE(wait_until([&] { return c->output_contains("waiting for"); }, 20s)) << c->output();
    }
  if (last == Last::kPlanner) m.start_planner();
  if (last == Last::kUav) m.start_uav();
  if (last == Last::kUgv) m.start_ugv();
  m.expect_clean_exit();
  expect_same_mission(m.summary(), simulate("toy", 3, m.dir()));
}

INSTANTIATE_TEST_SUITE_P(Order, StartOrder, ::testing::Values(Last::kPlanner, Last::kUav, Last::kUgv),
                         [](const auto& info) {
                           switch (info.param) {
                             case Last::kPlanner: return std::string("PlannerLast");
                             case Last::kUav: return std::string("UavLast");
                             case Last::kUgv: return std::string("UgvLast");
                           }
                           return std::string("?");
                         });

// ---------------------------------------------------------------- faults

TEST(Faults, UgvKilledMidMissionEndsWithUgvLostWithinTheLease) {
  // Paced (1000x real time: the isr_paper mission would take ~7 s) so there is a "mid".
  // --recovery-timeout 0: the planner ends the mission as soon as the UGV is lost.
  MissionSpec sp = spec("isr_paper", 1, 1000.0);
  sp.planner_extra = {"--recovery-timeout", "0"};
  Mission m(sp);
  m.start_all();
  // Mid-mission: the planner has taken a few decisions.
  ASSERT_TRUE(wait_until([&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", 0) >= 3; }); },
                         30s))
      << m.planner->output();
  m.ugv->signal(SIGKILL);
  const auto killed_at = rdv::itest::Clock::now();
  // The outcome is decided when summary.json appears; the planner then exits.
  ASSERT_TRUE(wait_until([&] { return fs::exists(m.dir() / "summary.json"); }, 10s))
      << "the planner hung after the UGV died:\n" << m.planner->output();
  const double detect_s = std::chrono::duration<double>(rdv::itest::Clock::now() - killed_at).count();
  const auto rc = m.planner->wait_exit(10s);
  ASSERT_TRUE(rc.has_value()) << "the planner did not exit:\n" << m.planner->output();
  EXPECT_EQ(*rc, 2) << "planner exit code for an aborted mission";
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "ugv_lost");
  EXPECT_LT(detect_s, kLease + 1.0) << "detected through liveliness within the lease (plus scheduling slack)";
  std::printf("[timing] UGV kill detected and mission ended %.3f s after SIGKILL (lease %.1f s)\n", detect_s, kLease);
  // The UAV is told and exits normally: nobody else crashes.
  const auto uav_rc = m.uav->wait_exit(10s);
  ASSERT_TRUE(uav_rc.has_value()) << m.uav->output();
  EXPECT_EQ(*uav_rc, 0) << m.uav->output();
  EXPECT_TRUE(m.log_has([](const json& r) { return r.value("kind", "") == "liveliness"; }));
}

TEST(Faults, PlannerKilledMidMissionAgentsExitWithPlannerLost) {
  MissionSpec sp = spec("isr_paper", 1, 1000.0);
  sp.agent_extra = {"--recovery-timeout", "0"};
  Mission m(sp);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", 0) >= 2; }); },
                         30s));
  m.planner->signal(SIGKILL);
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto rc = c->wait_exit(10s);
    ASSERT_TRUE(rc.has_value()) << c->name() << " hung after the planner died:\n" << c->output();
    EXPECT_EQ(*rc, 3) << c->name() << " exit code for planner_lost:\n" << c->output();
  }
}

TEST(Faults, InvalidMessagesAreRejectedLoggedAndNotActedOn) {
  // 968 s of sim time at 50x: ~19 s of wall time once running. A faulty peer on the same
  // domain, there before the mission starts, so it is discovered while the mission's own
  // processes discover each other. Discovery between participants that start apart can take
  // the default participant announcement period (3 s): joining mid-mission a 400x mission
  // (2.5 s), the vehicles were gone before its writers matched them (failed 1 run in 2).
  Mission m(spec("toy", 3, 50.0));
  rdv::dds::DdsSettings ds;
  ds.domain_id = m.domain();
  ds.participant_name = "faulty-peer";
  ds.liveliness_lease_s = kLease;  // an offered lease longer than the requested one would not match
  rdv::dds::Participant peer(ds);
  // The planner watches the vehicles' state writers with MANUAL_BY_TOPIC liveliness.
  auto manual = rdv::dds::qos_state(ds);
  manual.writer.liveliness().kind = eprosima::fastdds::dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  rdv::dds::Writer<rdv::msg::UavState> uav_w(peer, {.topic_name = {}, .qos = manual});
  rdv::dds::Writer<rdv::msg::UgvState> ugv_w(peer, {.topic_name = {}, .qos = manual});
  rdv::dds::Writer<rdv::msg::UavCommand> cmd_w(peer);
  rdv::dds::Writer<rdv::msg::RendezvousPlan> plan_w(peer);
  m.start_all();
  ASSERT_TRUE(uav_w.wait_for_matched(2, 30s));
  ASSERT_TRUE(ugv_w.wait_for_matched(1, 30s));
  ASSERT_TRUE(cmd_w.wait_for_matched(2, 30s));
  ASSERT_TRUE(plan_w.wait_for_matched(1, 30s));
  // Mid-mission: after the first decision.
  ASSERT_TRUE(wait_until([&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision"; }); }, 30s));

  auto uav_state = [&](const std::string& team, const std::string& vehicle, std::uint32_t k, double energy) {
    rdv::msg::UavState s;
    s.team_id(team);
    s.vehicle_id(vehicle);
    s.sim_time_s(1e6);
    s.k(k);
    s.energy_j(energy);
    s.request_id(9999);
    s.phase(rdv::msg::UAV_AT_TASK_NODE);
    return s;
  };
  ASSERT_TRUE(uav_w.write(uav_state("no-such-team", "uav1", 1, 1000.0)));
  ASSERT_TRUE(uav_w.write(uav_state(m.team(), "uav9", 1, 1000.0)));
  ASSERT_TRUE(uav_w.write(uav_state(m.team(), "uav1", 999, 1000.0)));
  ASSERT_TRUE(uav_w.write(uav_state(m.team(), "uav1", 2, std::nan(""))));
  rdv::msg::UgvState g;
  g.team_id(m.team());
  g.vehicle_id("ugv1");
  g.sim_time_s(1e6);
  g.edge_from("no-such-node");
  g.edge_to("n1");
  ASSERT_TRUE(ugv_w.write(g));
  g.edge_from("n0");
  g.offset_m(std::nan(""));
  ASSERT_TRUE(ugv_w.write(g));
  rdv::msg::UavCommand c;
  c.team_id(m.team());
  c.vehicle_id("uav1");
  c.request_id(424242);
  c.k(1);
  c.action(7);
  ASSERT_TRUE(cmd_w.write(c));
  c.action(0);  // a valid action answering no pending request
  ASSERT_TRUE(cmd_w.write(c));
  c.action(3);  // a rendezvous that names no plan
  c.rendezvous_node("n1");
  c.meet_time_s(100.0);
  ASSERT_TRUE(cmd_w.write(c));
  rdv::msg::RendezvousPlan p;
  p.team_id(m.team());
  p.ugv_id("ugv1");
  p.plan_id(777);
  p.k(1);
  p.node_id("no-such-node");
  p.sim_time_s(0.0);
  ASSERT_TRUE(plan_w.write(p));
  ASSERT_TRUE(uav_w.wait_for_acknowledgments(5s));
  ASSERT_TRUE(cmd_w.wait_for_acknowledgments(5s));

  m.expect_clean_exit();
  // Not acted on: the mission is exactly the simulator's.
  expect_same_mission(m.summary(), simulate("toy", 3, m.dir()));
  // Rejected and logged.
  int rejected = 0;
  for (const auto& r : m.mission_log())
    if (r.value("kind", "") == "rejected") ++rejected;
  EXPECT_GE(rejected, 6) << read_file(m.dir() / "mission_log.jsonl");
  EXPECT_TRUE(m.log_has([](const json& r) {
    return r.value("kind", "") == "rejected" && r.value("reason", "").find("unknown team") != std::string::npos;
  }));
  // The peer is not a member of the team: what it writes under the team's ids is rejected by
  // its sender (docs/security.md), and the log names it.
  EXPECT_TRUE(m.log_has([](const json& r) {
    return r.value("kind", "") == "rejected" && r.value("message", "") == "ugv_state" &&
           r.value("sender", "") == "faulty-peer";
  })) << read_file(m.dir() / "mission_log.jsonl");
  EXPECT_TRUE(m.uav->output_contains("rejected UavCommand")) << m.uav->output();
  EXPECT_TRUE(m.uav->output_contains("not from the team's planner: sent by participant \"faulty-peer\"")) << m.uav->output();
  EXPECT_TRUE(m.ugv->output_contains("RendezvousPlan")) << m.ugv->output();
  EXPECT_TRUE(m.ugv->output_contains("faulty-peer")) << m.ugv->output();
}

}  // namespace
