// The joint fleet planner flown (planner::plan_fleet, mission/fleet_evaluation.hpp,
// docs/evaluation.md "Fleets"): the property that its allocation Σ δ_i <= δ keeps the physical
// joint failure rate P(any UAV fails) consistent with <= δ on small fleets, that it plans a
// smaller Σ E[T] than the independent pairs at the same δ, and its report.

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/fleet.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/fleet_allocation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using nlohmann::json;

/// toy.json as a fleet: one UAV per entry of `battery_scale` (its battery times the entry),
/// toy's UGV, and with `two_ugvs` a second one patrolling from n3. `floor`: 101 floor levels
/// (the rounding whose single-pair model never overstates the energy, docs/solver.md), else
/// toy's 21 cell levels.
common::Fleet toy_fleet(const std::vector<double>& battery_scale, bool two_ugvs, bool floor) {
  std::ifstream in(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json");
  const json t = json::parse(in);
  json f = t;
  f.erase("uav");
  f.erase("ugv");
  f["name"] = "toy_fleet";
  if (floor) {
    f["planning"]["battery_rounding"] = "floor";
    f["planning"]["battery_levels"] = 101;
  }
  for (std::size_t i = 0; i < battery_scale.size(); ++i) {
    json u = t["uav"];
    u["id"] = "uav" + std::to_string(i + 1);
    u["battery_j"] = t["uav"]["battery_j"].get<double>() * battery_scale[i];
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

/// The joint planner as rdv_plan evaluate runs it (without replanning): plan_fleet, then each
/// UAV's certified policy flown for `trials` physical trials from uav_seed(seed, i).
FleetEvalSummary run_joint(const common::Fleet& fleet, double delta, int trials, std::uint64_t seed,
                           planner::FleetPlan* plan_out = nullptr) {
  const auto plan = planner::plan_fleet(fleet, delta, {});
  EXPECT_EQ(plan.uavs.size(), fleet.uavs.size());
  std::vector<FleetUavResult> results;
  std::vector<std::vector<TrialResult>> all;
  for (int i = 0; i < fleet.uav_count(); ++i) {
    const auto& p = plan.uavs[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.result.status, planner::SolveStatus::kOptimal);
    const CmdpDecider decider(p.result.policy);
    BatchOptions b;
    b.seed = uav_seed(seed, i);
    b.trials = trials;
    all.push_back(simulate_batch(decider, b));
    FleetUavResult u;
    u.uav_id = fleet.uavs[static_cast<std::size_t>(i)].id;
    u.ugv_id = fleet.ugvs[static_cast<std::size_t>(p.ugv)].id;
    u.ugv = p.ugv;
    u.seed = b.seed;
    u.delta = p.delta;
    u.mixed = plan.search.allocation.uavs[static_cast<std::size_t>(i)].mixed;
    u.summary = summarize(all.back(), EvalMode::kPhysical);
    u.base = tour_baseline(p.world->scenario);
    u.planned = p.result.policy->info;
    results.push_back(std::move(u));
  }
  auto s = summarize_fleet(fleet, delta, std::move(results), all);
  s.planner = "joint";
  FleetAllocationReport r;
  r.status = planner::to_string(plan.search.allocation.status);
  r.lambda = plan.search.allocation.lambda;
  r.delta_sum = plan.search.allocation.delta_sum;
  r.certified_time_s = plan.certified_time_s;
  r.binding = "search";
  r.search = plan.search.method;
  s.allocation = r;
  if (plan_out) *plan_out = plan;
  return s;
}

/// The baseline's planned Σ E[T]: each UAV with UGV i mod m, solved for δ/n.
double independent_pairs_time(const common::Fleet& fleet, double delta) {
  double sum = 0.0;
  const auto binding = round_robin_binding(fleet.uav_count(), fleet.ugv_count());
  for (int i = 0; i < fleet.uav_count(); ++i) {
    const auto world = std::make_shared<const common::World>(fleet.pair(i, binding[static_cast<std::size_t>(i)]));
    planner::SolveOptions o;
    o.delta = pair_delta(delta, fleet.uav_count());
    o.disc = planner::discretization_of(world->scenario);
    const auto r = planner::solve(world, o);
    EXPECT_EQ(r.status, planner::SolveStatus::kOptimal);
    sum += r.policy->info.expected_time_s;
  }
  return sum;
}

// The property of the joint planner: with Σ δ_i <= δ the joint failure rate's 95 % Wilson
// interval reaches down to δ, every UAV's reaches down to its δ_i, and the planned Σ E[T] is no
// more than the independent pairs' (whose δ/n split and round-robin binding are one of the
// allocations and bindings the joint planner chooses among). The union bound holds whatever the
// single-pair models' calibration; the physical rate is within δ_i per UAV only as far as its
// model is: floor levels never overstate the energy, toy's 21 cell levels are calibrated for
// toy's own battery (FleetBaseline's case) but flew 0.188 at a planned 0.137 with 0.92 of it
// (4000 trials; 0.148 at 101 cell levels): a single-pair model limit (docs/solver.md, "Battery
// rounding"), not the allocation's.
TEST(FleetJoint, TheJointFailureRateStaysWithinDelta) {
  struct Case {
    std::vector<double> batteries;
    bool two_ugvs;
    bool floor;
    double delta;
  };
  for (const Case& c : {Case{{1.0, 0.92}, false, true, 0.2}, Case{{1.0, 0.92, 1.05}, true, true, 0.3},
                        Case{{1.0, 1.0, 0.95}, true, true, 0.1}, Case{{1.0, 1.0}, false, false, 0.2},
                        Case{{1.0, 1.0, 1.0}, true, false, 0.3}}) {
    SCOPED_TRACE(std::to_string(c.batteries.size()) + " UAVs, delta " + std::to_string(c.delta) +
                 (c.floor ? ", floor" : ", cell"));
    const auto fleet = toy_fleet(c.batteries, c.two_ugvs, c.floor);
    const int trials = 1000;
    planner::FleetPlan plan;
    const auto s = run_joint(fleet, c.delta, trials, 11, &plan);
    ASSERT_EQ(s.trials, trials);
    EXPECT_LE(s.joint_failure_rate_ci95.lo, c.delta) << "joint rate " << s.joint_failure_rate;
    EXPECT_LE(s.planned_joint_risk_union, c.delta + 1e-12);
    for (const auto& u : s.uavs) {
      ASSERT_TRUE(u.delta);
      EXPECT_LE(u.planned.risk, *u.delta);
      EXPECT_LE(u.summary.failure_rate_ci95.lo, *u.delta) << u.uav_id;
    }
    EXPECT_GT(s.joint_failures, 0);  // δ = 0.1-0.3 at 1000 trials: failures happen, even with floor levels
    EXPECT_LE(s.planned_sum_time_s, independent_pairs_time(fleet, c.delta) * (1 + 1e-9));
    EXPECT_NEAR(s.planned_sum_time_s, plan.certified_time_s, 1e-9 * plan.certified_time_s);
  }
}

// A one-UAV fleet is today's single pair: δ_1 = δ, the same policy value, the same trials.
TEST(FleetJoint, AOneUavFleetFliesTodaysTrials) {
  const auto fleet = toy_fleet({1.0}, false, false);
  const double delta = 0.15;
  planner::FleetPlan plan;
  const auto s = run_joint(fleet, delta, 300, 7, &plan);
  ASSERT_EQ(plan.uavs.size(), 1u);
  EXPECT_EQ(plan.uavs[0].delta, delta);
  const auto world = std::make_shared<const common::World>(fleet.pair(0, 0));
  planner::SolveOptions o;
  o.delta = delta;
  o.disc = planner::discretization_of(world->scenario);
  const auto single = planner::solve(world, o);
  ASSERT_EQ(single.status, planner::SolveStatus::kOptimal);
  EXPECT_EQ(plan.uavs[0].result.policy->info.expected_time_s, single.policy->info.expected_time_s);
  EXPECT_EQ(plan.uavs[0].result.policy->probs, single.policy->probs);
  const CmdpDecider d(single.policy);
  BatchOptions b;
  b.seed = 7;
  b.trials = 300;
  const auto trials = simulate_batch(d, b);
  const auto one = summarize(trials, EvalMode::kPhysical);
  EXPECT_EQ(s.joint_failures, one.failures);
  EXPECT_EQ(s.uavs[0].summary.failures, one.failures);
  EXPECT_EQ(s.uavs[0].summary.avg_time_all_s, one.avg_time_all_s);
  EXPECT_EQ(s.avg_sum_time_all_s, one.avg_time_all_s);
}

TEST(FleetJoint, ReportAndJsonCarryTheAllocation) {
  const auto fleet = toy_fleet({1.0, 0.92}, false, false);
  const auto s = run_joint(fleet, 0.2, 50, 3);
  const json j = to_json(s);
  EXPECT_EQ(j["planner"], "joint");
  EXPECT_EQ(j["binding"], "searched");
  EXPECT_FALSE(j.contains("baseline"));
  EXPECT_FALSE(j.contains("pair_delta"));
  ASSERT_TRUE(j.contains("allocation"));
  EXPECT_EQ(j["allocation"]["status"], "constrained");
  EXPECT_EQ(j["allocation"]["search"], "exhaustive");
  ASSERT_EQ(j["uavs"].size(), 2u);
  const double d = j["uavs"][0]["uav_delta"].get<double>() + j["uavs"][1]["uav_delta"].get<double>();
  EXPECT_LE(d, 0.2);
  EXPECT_NEAR(d, 0.2, 1e-12);
  EXPECT_TRUE(j["uavs"][0].contains("mixed"));
  const std::string text = format_fleet_report(s);
  EXPECT_NE(text.find("joint planner: one common multiplier lambda* = "), std::string::npos) << text;
  EXPECT_NE(text.find("several UAVs count on this UGV, each flown with its own copy of it"), std::string::npos) << text;
  EXPECT_NE(text.find("Joint failure rate (any UAV failed)"), std::string::npos) << text;
}

}  // namespace
}  // namespace rdv::mission
