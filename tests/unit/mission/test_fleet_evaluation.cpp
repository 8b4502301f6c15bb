// The independent-pairs baseline of a fleet (mission/fleet_evaluation.hpp, docs/evaluation.md
// "Fleets: independent pairs"): binding, seeds, and the property that solving every pair for
// δ/n keeps the joint failure rate P(any UAV fails) consistent with <= δ.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/fleet.hpp"
#include "rdv/common/world.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using nlohmann::json;

/// toy.json as a fleet: `uavs` copies of its UAV; its UGV, and with `two_ugvs` a second one
/// patrolling the same line from n3.
common::Fleet toy_fleet(int uavs, bool two_ugvs) {
  std::ifstream in(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json");
  const json t = json::parse(in);
  json f = t;
  f.erase("uav");
  f.erase("ugv");
  f["name"] = "toy_fleet";
  for (int i = 0; i < uavs; ++i) {
    json u = t["uav"];
    u["id"] = "uav" + std::to_string(i + 1);
    f["uavs"].push_back(u);
  }
  json g = t["ugv"];
  g["id"] = "ugv1";
  f["ugvs"].push_back(g);
  if (two_ugvs) {
    g["id"] = "ugv2";
    g["start_node"] = "n3";
    f["ugvs"].push_back(g);
  }
  return common::parse_fleet(f);
}

/// The baseline as rdv_plan evaluate runs it: each pair solved for `pair_delta`, flown for
/// `trials` physical trials from uav_seed(seed, i).
FleetEvalSummary run_pairs(const common::Fleet& fleet, double delta, double pair_delta, int trials, std::uint64_t seed,
                           std::vector<std::vector<TrialResult>>* out = nullptr) {
  const auto binding = round_robin_binding(fleet.uav_count(), fleet.ugv_count());
  std::vector<FleetUavResult> results;
  std::vector<std::vector<TrialResult>> all;
  for (int i = 0; i < fleet.uav_count(); ++i) {
    const int g = binding[static_cast<std::size_t>(i)];
    auto s = fleet.pair(i, g);
    s.planning.delta = pair_delta;
    const auto world = std::make_shared<const common::World>(std::move(s));
    planner::SolveOptions opt;
    opt.delta = pair_delta;
    opt.disc = planner::discretization_of(world->scenario);
    const auto r = planner::solve(world, opt);
    EXPECT_EQ(r.status, planner::SolveStatus::kOptimal);
    const CmdpDecider decider(r.policy);
    BatchOptions b;
    b.seed = uav_seed(seed, i);
    b.trials = trials;
    all.push_back(simulate_batch(decider, b));
    FleetUavResult u;
    u.uav_id = fleet.uavs[static_cast<std::size_t>(i)].id;
    u.ugv_id = fleet.ugvs[static_cast<std::size_t>(g)].id;
    u.ugv = g;
    u.seed = b.seed;
    u.summary = summarize(all.back(), EvalMode::kPhysical);
    u.base = tour_baseline(world->scenario);
    u.planned = r.policy->info;
    results.push_back(std::move(u));
  }
  auto s = summarize_fleet(fleet, delta, std::move(results), all);
  if (out) *out = std::move(all);
  return s;
}

TEST(FleetBaseline, RoundRobinBinding) {
  EXPECT_EQ(round_robin_binding(3, 2), (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(round_robin_binding(8, 3), (std::vector<int>{0, 1, 2, 0, 1, 2, 0, 1}));
  EXPECT_EQ(round_robin_binding(2, 5), (std::vector<int>{0, 1}));
  EXPECT_THROW((void)round_robin_binding(0, 1), InputError);
  EXPECT_DOUBLE_EQ(pair_delta(0.1, 4), 0.025);
}

TEST(FleetBaseline, EveryUavHasItsOwnStreams) {
  EXPECT_EQ(uav_seed(7, 0), 7u);  // UAV 0 flies single-pair evaluate's draws
  std::set<std::uint64_t> seeds;
  for (std::uint64_t seed : {0ull, 1ull, 2ull})
    for (int i = 0; i < 16; ++i) seeds.insert(uav_seed(seed, i));
  EXPECT_EQ(seeds.size(), 48u);
}

// The property of the baseline: with δ/n per pair the joint failure rate's 95 % Wilson interval
// reaches down to δ, and the bookkeeping of the joint rows is the per-trial one.
TEST(FleetBaseline, IndependentPairsKeepTheJointRiskWithinDelta) {
  struct Case {
    int uavs;
    bool two_ugvs;
    double delta;
  };
  for (const Case c : {Case{2, false, 0.2}, Case{3, true, 0.3}}) {
    SCOPED_TRACE(std::to_string(c.uavs) + " UAVs");
    const auto fleet = toy_fleet(c.uavs, c.two_ugvs);
    const int trials = 400;
    std::vector<std::vector<TrialResult>> all;
    const auto s = run_pairs(fleet, c.delta, pair_delta(c.delta, c.uavs), trials, 11, &all);
    ASSERT_EQ(s.trials, trials);
    ASSERT_EQ(s.uavs.size(), static_cast<std::size_t>(c.uavs));
    EXPECT_LE(s.joint_failure_rate_ci95.lo, c.delta) << "joint rate " << s.joint_failure_rate;
    EXPECT_LE(s.planned_joint_risk_union, c.delta + 1e-9);
    EXPECT_LE(s.planned_joint_risk_independent, s.planned_joint_risk_union + 1e-12);
    int joint = 0, max_one = 0, sum_one = 0;
    double rdv = 0.0;
    for (int t = 0; t < trials; ++t) {
      bool any = false;
      for (const auto& u : all) any = any || u[static_cast<std::size_t>(t)].outcome != TrialOutcome::kCompleted;
      joint += any;
    }
    for (const auto& u : s.uavs) {
      EXPECT_LE(u.planned.risk, s.pair_delta + 1e-9);
      EXPECT_LE(u.summary.failure_rate_ci95.lo, s.pair_delta) << u.uav_id;
      max_one = std::max(max_one, u.summary.failures);
      sum_one += u.summary.failures;
      rdv += u.summary.avg_rendezvous_all;
    }
    EXPECT_EQ(s.joint_failures, joint);
    EXPECT_GE(s.joint_failures, max_one);
    EXPECT_LE(s.joint_failures, sum_one);
    EXPECT_GT(s.joint_failures, 0);  // δ = 0.2-0.3 at 400 trials: failures happen
    double per_ugv = 0.0;
    for (double r : s.avg_rendezvous_per_ugv) per_ugv += r;
    EXPECT_NEAR(per_ugv, rdv, 1e-9);
    EXPECT_LE(s.avg_makespan_all_s, s.avg_sum_time_all_s);
    EXPECT_GE(s.avg_makespan_all_s * c.uavs, s.avg_sum_time_all_s);
    // The UAVs' trials are not copies of one another (their own streams).
    int differ = 0;
    for (int t = 0; t < trials; ++t)
      differ += all[0][static_cast<std::size_t>(t)].total_time_s != all[1][static_cast<std::size_t>(t)].total_time_s;
    EXPECT_GT(differ, trials / 2);
  }
}

// The control that shows the property test can fail: each pair solved for the whole δ (no union
// bound) makes the joint failure rate significantly exceed δ.
TEST(FleetBaseline, PairsSolvedForTheWholeDeltaExceedIt) {
  const auto fleet = toy_fleet(3, true);
  const double delta = 0.2;
  const auto s = run_pairs(fleet, delta, delta, 400, 11);
  EXPECT_GT(s.joint_failure_rate_ci95.lo, delta) << "joint rate " << s.joint_failure_rate;
}

TEST(FleetBaseline, JsonNamesEveryUavAndEveryUgv) {
  const auto fleet = toy_fleet(2, false);
  const auto s = run_pairs(fleet, 0.2, 0.1, 50, 3);
  const json j = to_json(s);
  EXPECT_EQ(j["baseline"], "independent_pairs");
  EXPECT_EQ(j["trials"], 50);
  EXPECT_DOUBLE_EQ(j["pair_delta"].get<double>(), 0.1);
  ASSERT_EQ(j["uavs"].size(), 2u);
  EXPECT_EQ(j["uavs"][1]["uav"], "uav2");
  EXPECT_EQ(j["uavs"][1]["ugv"], "ugv1");
  ASSERT_EQ(j["ugvs"].size(), 1u);
  EXPECT_EQ(j["ugvs"][0]["shared"], true);
  EXPECT_EQ(j["ugvs"][0]["uavs"], json::array({"uav1", "uav2"}));
  const std::string text = format_fleet_report(s);
  EXPECT_NE(text.find("ugv1     serves uav1, uav2: several UAVs count on this UGV"), std::string::npos) << text;
  EXPECT_NE(text.find("Joint failure rate (any UAV failed)"), std::string::npos) << text;
}

}  // namespace
}  // namespace rdv::mission
