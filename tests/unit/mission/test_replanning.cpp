// Replanning in the mission core (docs/solver.md, "Replanning"): the MissionPlanner replans
// through a ReplanningDecider, logs each replan, stays reproducible (trial results do not depend
// on the thread count or on the replan cache), and without a reason to replan it flies exactly
// the initial policy.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/mission/evaluation.hpp"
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

TEST(PatrolFactor, EstimatedFromTheObservedPatrolProgress) {
  const auto s = solved("toy", 0.1);
  const auto& p = s.world->patrol;  // n0 <-> n3, 3000 m each way at 4.5 m/s
  const common::UgvState a = p.advance(s.world->ugv_start(), 100.0);
  // Uniformly slower, within one task-to-task leg and across a task node (heading changes).
  EXPECT_EQ(estimate_patrol_factor(p, a, p.advance(a, 0.9 * 300.0), 300.0), 0.9);
  const common::UgvState far = p.advance(a, 0.73 * 1000.0);
  ASSERT_NE(far.heading_task, a.heading_task);
  EXPECT_EQ(estimate_patrol_factor(p, a, far, 1000.0), 0.73);
  // As planned; a UGV that stood still the whole interval; one stopped for part of it.
  EXPECT_EQ(estimate_patrol_factor(p, a, p.advance(a, 500.0), 500.0), 1.0);
  EXPECT_EQ(estimate_patrol_factor(p, a, a, 500.0), 0.0);
  EXPECT_EQ(estimate_patrol_factor(p, a, p.advance(a, 380.0), 500.0), 0.76);
  // Rounded to 0.01 (the cache key): 0.904 and 0.896 are 0.9.
  EXPECT_EQ(estimate_patrol_factor(p, a, p.advance(a, 0.904 * 300.0), 300.0), 0.9);
  EXPECT_EQ(estimate_patrol_factor(p, a, p.advance(a, 0.896 * 300.0), 300.0), 0.9);
  // Too short an interval of patrol tells nothing.
  EXPECT_FALSE(estimate_patrol_factor(p, a, p.advance(a, 0.5), 0.5).has_value());
  EXPECT_FALSE(estimate_patrol_factor(p, a, a, -20.0).has_value());
}

/// The mission-log records of one in-process trial.
std::vector<nlohmann::json> trial_log(const Decider& d, std::uint64_t seed, std::uint64_t trial,
                                      const std::vector<std::string>& disturbances, const MissionPlanner** out = nullptr) {
  std::vector<nlohmann::json> log;
  LocalMissionOptions opt;
  opt.seed = seed;
  opt.trial = trial;
  opt.disturbances = common::parse_disturbances(disturbances);
  opt.log = [&](const nlohmann::json& r) { log.push_back(r); };
  LocalMission m(d, opt);
  m.run();
  (void)out;
  return log;
}

std::vector<nlohmann::json> replans_of(const std::vector<nlohmann::json>& log) {
  std::vector<nlohmann::json> out;
  for (const auto& r : log)
    if (r.value("kind", "") == "replan") out.push_back(r);
  return out;
}

TEST(Replanning, AnAnnouncedTaskReplansAtItsNodeWithTheChangedLeg) {
  const auto s = solved("toy", 0.1);
  const ReplanningDecider d(s.result.policy, s.result.model);
  int trials_on_model_after = 0;
  for (std::uint64_t t = 0; t < 20; ++t) {
    const auto rs = replans_of(trial_log(d, 5, t, {"new_task:1:2250:2000"}));
    ASSERT_GE(rs.size(), 1u) << "trial " << t;
    const auto& r = rs.front();
    EXPECT_EQ(r.at("k"), 1);
    EXPECT_EQ(r.at("reason"), "new_task");
    EXPECT_EQ(r.at("known").at("tasks"), nlohmann::json::array({"new_task:1:2250:2000"}));
    EXPECT_EQ(r.at("budget_rule"), "risk_to_go");
    EXPECT_FALSE(r.at("reused").get<bool>());
    if (r.at("status") == "optimal") {
      EXPECT_LE(r.at("risk").get<double>(), r.at("budget").get<double>());
      EXPECT_TRUE(r.at("excess").is_null());
    } else {
      EXPECT_EQ(r.at("status"), "infeasible");
      EXPECT_GT(r.at("excess").get<double>(), 0.0);
    }
    // The model knew the leg: the next decision points are on it.
    if (rs.size() == 1) ++trials_on_model_after;
  }
  EXPECT_GE(trials_on_model_after, 18);
  // The same point unannounced is not a reason to replan at k = 1.
  for (std::uint64_t t = 0; t < 20; ++t)
    for (const auto& r : replans_of(trial_log(d, 5, t, {"extra_task:1:2250:2000"}))) EXPECT_NE(r.at("reason"), "new_task");
  // Without replanning the announced task is flown as the unannounced one.
  const CmdpDecider plain(s.result.policy);
  for (std::uint64_t t = 0; t < 20; ++t) {
    const auto a = simulate_trial(plain, 5, t, false, common::parse_disturbances({"new_task:1:2250:2000"}));
    const auto b = simulate_trial(plain, 5, t, false, common::parse_disturbances({"extra_task:1:2250:2000"}));
    EXPECT_EQ(a.total_time_s, b.total_time_s);
    EXPECT_EQ(a.outcome, b.outcome);
  }
}

TEST(Replanning, TheEvaluationCountsTheInfeasibleBudgetReplansOfTheLog) {
  // The evaluation summary's replans, infeasible-budget replans and largest excess are those of
  // the trials' mission-log records. On toy at delta 0.2, new_task:1:2250:2000 costs more than
  // the old plan's risk-to-go at node 1 allows in some trials and not in others; the point
  // 1 km off the leg from node 2 is always feasible (every trial replans there).
  const auto s = solved("toy", 0.2);
  const ReplanningDecider d(s.result.policy, s.result.model);
  struct Case {
    std::string spec;
    bool infeasible;
  };
  for (const Case& c : {Case{"new_task:1:2250:2000", true}, Case{"new_task:2:2250:1000", false}}) {
    SCOPED_TRACE(c.spec);
    BatchOptions o;
    o.seed = 5;
    o.trials = 60;
    o.threads = 2;
    o.disturbances = common::parse_disturbances({c.spec});
    const auto batch = simulate_batch(d, o);
    long long replans = 0, infeasible = 0;
    double max_excess = 0.0;
    for (std::uint64_t t = 0; t < 60; ++t) {
      int trial_infeasible = 0;
      double trial_excess = 0.0;
      const auto rs = replans_of(trial_log(d, 5, t, {c.spec}));
      for (const auto& r : rs) {
        if (r.at("status") != "infeasible") {
          EXPECT_TRUE(r.at("excess").is_null());
          continue;
        }
        ++trial_infeasible;
        trial_excess = std::max(trial_excess, r.at("excess").get<double>());
      }
      EXPECT_EQ(batch[t].replans, static_cast<int>(rs.size())) << "trial " << t;
      EXPECT_EQ(batch[t].infeasible_replans, trial_infeasible) << "trial " << t;
      EXPECT_EQ(batch[t].max_replan_excess, trial_excess) << "trial " << t;
      replans += static_cast<long long>(rs.size());
      infeasible += trial_infeasible;
      max_excess = std::max(max_excess, trial_excess);
    }
    const EvalSummary sum = summarize(batch, EvalMode::kPhysical);
    EXPECT_EQ(sum.replans, replans);
    EXPECT_EQ(sum.infeasible_replans, infeasible);
    EXPECT_EQ(sum.max_replan_excess, max_excess);
    EXPECT_EQ(sum.replans, 60) << "one replan per trial, at the announcement";
    if (c.infeasible) {
      EXPECT_GT(sum.infeasible_replans, 0);
      EXPECT_LT(sum.infeasible_replans, sum.replans) << "some trials can pay for the point";
      EXPECT_GT(sum.max_replan_excess, 0.01);
    } else {
      EXPECT_EQ(sum.infeasible_replans, 0);
      EXPECT_EQ(sum.max_replan_excess, 0.0);
    }
    // Over the first trials only: what those trials had.
    const EvalSummary first = summarize(batch, EvalMode::kPhysical, 10);
    long long first_infeasible = 0;
    for (int t = 0; t < 10; ++t) first_infeasible += batch[static_cast<std::size_t>(t)].infeasible_replans;
    EXPECT_EQ(first.replans, 10);
    EXPECT_EQ(first.infeasible_replans, first_infeasible);
  }
}

TEST(Replanning, ASlowerUgvIsOnTheModelAfterOneReplan) {
  const auto s = solved("toy", 0.1);
  const ReplanningDecider d(s.result.policy, s.result.model);
  int with_replans = 0;
  for (std::uint64_t t = 0; t < 20; ++t) {
    const auto rs = replans_of(trial_log(d, 5, t, {"ugv_speed:0.9"}));
    if (rs.empty()) continue;
    ++with_replans;
    const auto& first = rs.front();
    EXPECT_EQ(first.at("reason"), "ugv_off_model");
    EXPECT_EQ(first.at("known").at("patrol_factor_estimate"), 0.9);
    EXPECT_EQ(first.at("known").at("ugv_patrol_factor"), 0.9);
    EXPECT_EQ(rs.size(), 1u) << "trial " << t << ": on the model of a 0.9 x UGV after the first replan";
  }
  EXPECT_GE(with_replans, 10);
}

TEST(Replanning, AStoppedThenResumedUgvIsEstimatedAtFullSpeedAgain) {
  const auto s = solved("toy", 0.1);
  const ReplanningDecider d(s.result.policy, s.result.model);
  int back_to_one = 0;
  for (std::uint64_t t = 0; t < 20; ++t) {
    const auto rs = replans_of(trial_log(d, 5, t, {"ugv_stop:100:120"}));
    if (rs.size() < 2) continue;
    EXPECT_LT(rs.front().at("known").at("ugv_patrol_factor").get<double>(), 1.0);
    if (rs.back().at("known").at("ugv_patrol_factor") == 1.0) ++back_to_one;
  }
  EXPECT_GT(back_to_one, 0);
}

}  // namespace
}  // namespace rdv::mission
