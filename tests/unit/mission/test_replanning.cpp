// Replanning in the mission core (docs/solver.md, "Replanning"): the MissionPlanner replans
// through a ReplanningDecider, logs each replan, stays reproducible (trial results do not depend
// on the thread count or on the replan cache), and without a reason to replan it flies exactly
// the initial policy.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/mission/local_mission.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::mission {
namespace {

struct Solved {
  std::shared_ptr<const common::World> world;
  planner::SolveResult result;
};

Solved solved(const std::string& name, double delta) {
  Solved s;
  s.world = std::make_shared<const common::World>(
      common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / (name + ".json")));
  planner::SolveOptions o;
  o.delta = delta;
  o.disc = planner::discretization_of(s.world->scenario);
  s.result = planner::solve(s.world, o);
  return s;
}

TEST(Replanning, WithoutAReasonTheMissionFliesTheInitialPolicy) {
  const auto s = solved("toy", 0.1);
  const CmdpDecider plain(s.result.policy);
  const ReplanningDecider replanning(s.result.policy, s.result.model);
  for (std::uint64_t t = 0; t < 40; ++t) {
    const auto a = simulate_trial(plain, 3, t);
    const auto b = simulate_trial(replanning, 3, t);
    ASSERT_EQ(a.off_model, 0) << "the toy mission stays on the model";
    EXPECT_EQ(b.replans, 0);
    EXPECT_EQ(a.outcome, b.outcome);
    EXPECT_EQ(a.total_time_s, b.total_time_s);
    EXPECT_EQ(a.rendezvous_count, b.rendezvous_count);
  }
}

TEST(Replanning, EveryNodeReplansAreLoggedWithTheirBudget) {
  const auto s = solved("toy", 0.1);
  const ReplanningDecider d(s.result.policy, s.result.model, ReplanOptions{1});
  std::vector<nlohmann::json> log;
  LocalMissionOptions opt;
  opt.seed = 3;
  opt.log = [&](const nlohmann::json& r) { log.push_back(r); };
  LocalMission m(d, opt);
  m.run();
  const int K = s.world->scenario.legs();
  EXPECT_EQ(m.planner().replan_count(), K - 1) << "k = 1 ... K-1";
  int seen = 0;
  for (const auto& r : log) {
    if (r.value("kind", "") != "replan") continue;
    ++seen;
    EXPECT_EQ(r.at("reason"), "every");
    EXPECT_EQ(r.at("budget_rule"), "risk_to_go");
    EXPECT_EQ(r.at("budget").get<double>(), r.at("old_risk_to_go").get<double>() * (1.0 + planner::kBudgetSlack));
    if (r.at("status") == "optimal") {
      EXPECT_LE(r.at("risk").get<double>(), r.at("budget").get<double>());
    }
    EXPECT_GT(r.at("expected_time_s").get<double>(), 0.0);
    EXPECT_GE(r.at("solve_s").get<double>(), 0.0);
  }
  EXPECT_EQ(seen, K - 1);
  EXPECT_EQ(m.planner().summary().at("replans"), K - 1);
}

TEST(Replanning, TrialsAreReproducibleWithTheCacheAndAnyThreadCount) {
  const auto s = solved("toy", 0.1);
  const ReplanningDecider shared(s.result.policy, s.result.model, ReplanOptions{2});
  BatchOptions o;
  o.seed = 11;
  o.trials = 64;
  o.threads = 1;
  const auto one = simulate_batch(shared, o);
  o.threads = 2;
  const auto two = simulate_batch(shared, o);  // every replan now comes from the cache
  EXPECT_LT(shared.replanner().solves(), 64u * 2u) << "the cache serves repeated start states";
  for (std::size_t i = 0; i < one.size(); ++i) {
    // A fresh decider (empty cache) for each trial alone: the same result.
    const ReplanningDecider alone(s.result.policy, s.result.model, ReplanOptions{2});
    const auto a = simulate_trial(alone, 11, i);
    EXPECT_EQ(one[i].total_time_s, two[i].total_time_s);
    EXPECT_EQ(one[i].total_time_s, a.total_time_s);
    EXPECT_EQ(one[i].replans, a.replans);
    EXPECT_GT(a.replans, 0);
    if (i >= 8) break;  // a few alone are enough; the batch comparison covers all 64
  }
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i].total_time_s, two[i].total_time_s);
}

TEST(Replanning, TheModelIsRebuiltFromAPolicyFile) {
  const auto s = solved("toy", 0.1);
  const ReplanningDecider from_file(s.result.policy, nullptr);
  EXPECT_EQ(from_file.initial()->risk_to_go.size(), static_cast<std::size_t>(s.result.policy->state_count()));
  EXPECT_NEAR(from_file.initial()->risk_to_go[0], s.result.policy->info.risk, 1e-12);
}

TEST(Replanning, APolicyOfTheRestOfTheTourFliesFromItsStart) {
  // A `solve --from` policy: its model is rebuilt from its own start, and a mission decided
  // through it replans when it meets decision points its model never built.
  const auto s = solved("toy", 0.1);
  planner::SolveOptions o;
  o.delta = 1.0;  // feasible from any state
  o.disc = s.result.policy->disc;
  o.start = planner::state_start(*s.result.policy, s.result.model->layer_state_begin[2]);
  const auto rest = planner::solve(s.world, o);
  ASSERT_EQ(rest.status, planner::SolveStatus::kOptimal);
  const ReplanningDecider d(rest.policy, nullptr);
  EXPECT_EQ(d.initial()->risk_to_go.size(), static_cast<std::size_t>(rest.policy->state_count()));
  EXPECT_NEAR(d.initial()->risk_to_go[0], rest.policy->info.risk, 1e-12);
  const auto t = simulate_trial(d, 3, 0);
  EXPECT_GE(t.replans, 1) << "k = 0 and 1 are not in its model";
}

}  // namespace
}  // namespace rdv::mission
