// Replanning in the distributed mission (docs/solver.md, "Replanning"): the planner process
// replans from the live state (here on --replan-every, after a UAV rendezvous request, at an
// announced task point and for a slower UGV), logs each replan with its budget and the new
// policy's risk, and the mission equals `rdv_plan simulate` with the same seed and options.

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

/// `rdv_plan simulate --json` for trial 0 of `seed`, with `extra` options.
json simulate_with(const std::string& name, std::uint64_t seed, const fs::path& dir,
                   const std::vector<std::string>& extra) {
  std::vector<std::string> args{RDV_PLAN_EXE,     "simulate", "--scenario",         scenario(name), "--policy",
                                policy_for(name), "--seed",   std::to_string(seed), "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  Child sim("simulate-replan-" + std::to_string(seed), args, dir);
  const auto rc = sim.wait_exit(120s);
  if (!rc || *rc != 0) throw std::runtime_error("rdv_plan simulate failed: " + sim.output());
  return json::parse(sim.output());
}

/// The replan records of a mission log, each checked for the fields docs/solver.md names.
std::vector<json> replans_in(const std::vector<json>& log) {
  std::vector<json> out;
  for (const auto& r : log) {
    if (r.value("kind", "") != "replan") continue;
    for (const char* key : {"k", "t_s", "reason", "state", "budget_rule", "budget", "old_risk_to_go", "status", "risk",
                            "expected_time_s", "solve_s"})
      EXPECT_TRUE(r.contains(key)) << key << " missing in " << r.dump();
    if (r.at("status") == "optimal") {
      EXPECT_LE(r.at("risk").get<double>(), r.at("budget").get<double>()) << r.dump();
    }
    out.push_back(r);
  }
  return out;
}

struct ReplanCase {
  std::string scenario;
  std::uint64_t seed;
  int every;
};
void PrintTo(const ReplanCase& c, std::ostream* os) { *os << c.scenario << " seed " << c.seed << " every " << c.every; }

class ReplanMission : public ::testing::TestWithParam<ReplanCase> {};

TEST_P(ReplanMission, ReplansAreLoggedAndTheMissionEqualsRdvPlanSimulate) {
  const ReplanCase c = GetParam();
  MissionSpec sp = spec(c.scenario, c.seed);
  sp.planner_extra = {"--replan-every", std::to_string(c.every)};
  Mission m(sp);
  m.start_all();
  m.expect_clean_exit(90s);
  const json dist = m.summary();
  const auto replans = replans_in(m.mission_log());
  ASSERT_FALSE(replans.empty()) << "no replan in the mission log";
  EXPECT_EQ(dist.at("replans").get<std::size_t>(), replans.size());
  for (const auto& r : replans) {
    EXPECT_EQ(r.at("k").get<int>() % c.every, 0);
    EXPECT_EQ(r.at("reason"), "every");
    EXPECT_EQ(r.at("budget_rule"), "risk_to_go") << "an on-model replan budgets the current policy's risk-to-go";
    std::printf(
        "[replan] %s seed %llu: k = %d, old risk-to-go %.6g, budget %.6g, new risk %.6g, expected time %.1f s, "
        "solve %.3f s\n",
        c.scenario.c_str(), static_cast<unsigned long long>(c.seed), r["k"].get<int>(),
        r["old_risk_to_go"].get<double>(), r["budget"].get<double>(), r["risk"].get<double>(),
        r["expected_time_s"].get<double>(), r["solve_s"].get<double>());
  }
  const json sim = simulate_with(c.scenario, c.seed, m.dir(), {"--replan-every", std::to_string(c.every)});
  EXPECT_EQ(sim.at("replans"), dist.at("replans"));
  expect_same_mission(dist, sim);
}

INSTANTIATE_TEST_SUITE_P(Cases, ReplanMission,
                         ::testing::Values(ReplanCase{"toy", 3, 1}, ReplanCase{"toy", 5, 2},
                                           ReplanCase{"isr_paper", 1, 6}),
                         [](const auto& info) {
                           return info.param.scenario + "_seed" + std::to_string(info.param.seed) + "_every" +
                                  std::to_string(info.param.every);
                         });

TEST(ReplanMission, ARendezvousRequestChangesThePlanAndTheNextNodeReplans) {
  // The UAV asks for a rendezvous below 99 % state of charge: the forced rendezvous is not the
  // policy's plan, so the planner replans at the next decision point from the state it led to.
  Mission m(spec("toy", 3, 0.0, {"--request-rendezvous-below", "0.99"}));
  m.start_all();
  m.expect_clean_exit(90s);
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "completed");
  const auto replans = replans_in(m.mission_log());
  int after_request = 0;
  for (const auto& r : replans)
    if (r.at("reason") == "rendezvous_request") ++after_request;
  EXPECT_GE(after_request, 1) << "no replan after a forced rendezvous";
  EXPECT_EQ(s.at("replans").get<std::size_t>(), replans.size());
}

struct DisturbedCase {
  std::string scenario;
  std::uint64_t seed;
  std::vector<std::string> specs;
  std::vector<std::string> reasons;  ///< replan reasons the mission must log
};
void PrintTo(const DisturbedCase& c, std::ostream* os) { *os << c.scenario << " seed " << c.seed; }

class DisturbedReplanMission : public ::testing::TestWithParam<DisturbedCase> {};

TEST_P(DisturbedReplanMission, TheAnnouncedTaskAndTheSlowerUgvAreReplannedAsSimulateDoes) {
  // Every process gets the same --disturbance list (run_mission.sh passes it on): the vehicles
  // fly their parts, the planner is told of the announced task point at its node and replans
  // there with the leg through it; a slower UGV is replanned with its estimated patrol factor.
  const DisturbedCase c = GetParam();
  std::vector<std::string> args;
  for (const auto& sp : c.specs) args.insert(args.end(), {"--disturbance", sp});
  MissionSpec sp = spec(c.scenario, c.seed);
  sp.all_extra = args;
  Mission m(sp);
  m.start_all();
  m.expect_clean_exit(120s);
  const json dist = m.summary();
  const auto replans = replans_in(m.mission_log());
  ASSERT_FALSE(replans.empty()) << "no replan in the mission log";
  EXPECT_EQ(dist.at("replans").get<std::size_t>(), replans.size());
  for (const auto& want : c.reasons) {
    const auto it = std::find_if(replans.begin(), replans.end(), [&](const json& r) { return r.at("reason") == want; });
    ASSERT_NE(it, replans.end()) << "no replan for " << want;
    const json& r = *it;
    EXPECT_TRUE(r.contains("known") && r.contains("excess")) << r.dump();
    if (want == "new_task") {
      EXPECT_TRUE(m.planner->output_contains("announced task points (told at their nodes K): new_task:"))
          << m.planner->output();
      EXPECT_EQ(r.at("budget_rule"), "risk_to_go");
      EXPECT_EQ(r.at("known").at("tasks").size(), 1u) << r.dump();
    }
    std::printf("[replan] %s seed %llu: k = %d, %s, known %s, budget %.6g, new risk %.6g (%s), solve %.3f s\n",
                c.scenario.c_str(), static_cast<unsigned long long>(c.seed), r["k"].get<int>(),
                r["reason"].get<std::string>().c_str(), r["known"].dump().c_str(), r["budget"].get<double>(),
                r["risk"].get<double>(), r["status"].get<std::string>().c_str(), r["solve_s"].get<double>());
  }
  // The announcement record names the announced task points (a restart is checked against them).
  std::vector<std::string> announced;
  for (const auto& spec : c.specs)
    if (spec.rfind("new_task:", 0) == 0) announced.push_back(spec);
  const auto log = m.mission_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front().at("kind"), "mission_announced");
  EXPECT_EQ(log.front().at("announced_tasks"), json(announced)) << log.front().dump();
  const json sim = simulate_with(c.scenario, c.seed, m.dir(), args);
  EXPECT_EQ(sim.at("disturbances"), json(c.specs));
  EXPECT_EQ(sim.at("replans"), dist.at("replans"));
  EXPECT_EQ(sim.at("infeasible_replans"), dist.at("infeasible_replans"));
  EXPECT_EQ(sim.at("max_replan_excess"), dist.at("max_replan_excess"));
  expect_same_mission(dist, sim);
}

TEST(RestartedReplanMission, APlannerRestartedWithTheSameAnnouncedTaskReplaysItsReplan) {
  // The planner killed after the replan at the announced task point and its decision there,
  // restarted at once with the same command line: the log's announced_tasks are the ones it is
  // told of, so it resumes, re-solves that replan while it replays, and the mission ends as the
  // uninterrupted one (rdv_plan simulate with the same disturbance).
  const std::vector<std::string> args{"--disturbance", "new_task:1:2250:2000"};
  MissionSpec sp = spec("toy", 1, 400.0);
  sp.all_extra = args;
  Mission m(sp);
  m.start_all();
  ASSERT_TRUE(wait_until(
      [&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", -1) == 1; }); },
      30s))
      << m.planner->output();
  ASSERT_TRUE(m.log_has([](const json& r) { return r.value("kind", "") == "replan" && r.value("reason", "") == "new_task"; }));
  m.planner->signal(SIGKILL);
  ASSERT_TRUE(m.planner->wait_exit(5s).has_value());
  m.restart("planner");
  m.expect_clean_exit(60s);
  EXPECT_FALSE(m.planner->output_contains("was flown with the announced task points")) << m.planner->output();
  const json dist = m.summary();
  EXPECT_EQ(dist.value("planner_runs", 1), 2);
  const auto log = m.mission_log();
  EXPECT_EQ(log.front().at("announced_tasks"), json::array({"new_task:1:2250:2000"}));
  EXPECT_TRUE(m.log_has_kind("resumed"));
  const json sim = simulate_with("toy", 1, m.dir(), args);
  EXPECT_EQ(sim.at("replans"), dist.at("replans"));
  EXPECT_EQ(sim.at("infeasible_replans"), dist.at("infeasible_replans"));
  EXPECT_GE(dist.at("replans").get<int>(), 1);
  expect_same_mission(dist, sim);
}

INSTANTIATE_TEST_SUITE_P(Cases, DisturbedReplanMission,
                         ::testing::Values(DisturbedCase{"toy", 5, {"ugv_speed:0.9", "new_task:2:3500:500"},
                                                         {"ugv_off_model", "new_task"}},
                                           DisturbedCase{"isr_paper", 1, {"new_task:11:17000:4500"}, {"new_task"}}),
                         [](const auto& info) { return info.param.scenario + "_seed" + std::to_string(info.param.seed); });

}  // namespace
