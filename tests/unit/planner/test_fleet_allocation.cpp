// The joint fleet planner (planner/fleet_allocation.hpp, docs/solver.md "Fleets: joint risk
// allocation"): exact values where the math gives them (identical pairs split δ equally, a
// one-UAV fleet is today's solve), the allocation against a grid of splits, Σ δ_i <= δ, the
// certificate of every UAV's part, monotonicity in δ, the binding search against every binding,
// and the joint planner against the independent pairs' δ/n split.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/planner/fleet_allocation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::planner {
namespace {

using nlohmann::json;

json read_json(const char* name) {
  std::ifstream in(std::filesystem::path(RDV_SCENARIO_DIR) / name);
  return json::parse(in);
}

/// toy.json as a fleet: one UAV per entry of `battery_scale` (toy's UAV with its battery times
/// the entry), toy's UGV, and with `two_ugvs` a second one patrolling from n3; with `floor`, 101
/// floor levels instead of toy's 21 cell levels.
common::Fleet toy_fleet(const std::vector<double>& battery_scale, bool two_ugvs, bool floor = false) {
  const json t = read_json("toy.json");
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

common::Fleet isr_fleet() { return common::parse_fleet(read_json("isr_fleet_3x2.json")); }

/// The exact single-pair solve of UAV i with UGV j at `delta`: its expected time (+inf when
/// infeasible).
double pair_time(const common::Fleet& f, int i, int j, double delta) {
  auto s = f.pair(i, j);
  const auto world = std::make_shared<const common::World>(std::move(s));
  SolveOptions o;
  o.delta = delta;
  o.disc = discretization_of(world->scenario);
  const auto r = solve(world, o);
  if (r.status == SolveStatus::kInfeasible) return std::numeric_limits<double>::infinity();
  EXPECT_EQ(r.status, SolveStatus::kOptimal);
  return r.policy->info.expected_time_s;
}

FleetPlanOptions fixed(std::vector<int> binding) {
  FleetPlanOptions o;
  o.binding = std::move(binding);
  return o;
}

/// Every UAV's exact solve: optimal, its risk <= δ_i, its value the allocation's V_i(δ_i); the
/// δ_i sum to <= δ (to δ when constrained) and the certified sum meets the dual bound.
void expect_certified(const FleetPlan& p) {
  const auto& a = p.search.allocation;
  ASSERT_NE(a.status, AllocationStatus::kInfeasible);
  ASSERT_EQ(p.uavs.size(), a.uavs.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < p.uavs.size(); ++i) {
    SCOPED_TRACE("UAV " + std::to_string(i));
    const auto& u = p.uavs[i];
    ASSERT_EQ(u.result.status, SolveStatus::kOptimal);
    EXPECT_LE(u.delta, a.uavs[i].delta);  // lowered by at most 1e-8 relative (FleetPlan::reallocated)
    EXPECT_GE(u.delta, a.uavs[i].delta * (1 - 1e-8));
    EXPECT_LE(u.result.policy->info.risk, u.delta);
    EXPECT_NEAR(u.result.policy->info.expected_time_s, a.uavs[i].expected_time_s, 1e-7 * a.uavs[i].expected_time_s);
    EXPECT_GE(a.uavs[i].delta, a.uavs[i].low.value.risk);
    if (a.status == AllocationStatus::kConstrained) {
      EXPECT_LE(a.uavs[i].delta, a.uavs[i].high.value.risk);
    }
    sum += u.delta;
  }
  EXPECT_LE(sum, p.delta);
  EXPECT_LE(sum, a.delta_sum);
  if (a.status == AllocationStatus::kConstrained) {
    EXPECT_NEAR(sum, p.delta, 1e-12);
  }
  EXPECT_LT(std::abs(p.gap), 1e-9) << "certified " << p.certified_time_s << ", dual bound " << a.lower_bound;
}

TEST(FleetAllocation, IdenticalPairsGetHalfTheBoundEach) {
  const auto f = toy_fleet({1.0, 1.0}, false);
  for (const double delta : {0.02, 0.1, 0.2, 0.5}) {
    SCOPED_TRACE("delta " + std::to_string(delta));
    const auto p = plan_fleet(f, delta, fixed({0, 0}));
    const auto& a = p.search.allocation;
    ASSERT_NE(a.status, AllocationStatus::kInfeasible);
    EXPECT_DOUBLE_EQ(a.uavs[0].delta, delta / 2);
    EXPECT_DOUBLE_EQ(a.uavs[1].delta, delta / 2);
    expect_certified(p);
    // Each UAV's part is today's single-pair optimum at δ/2 (what the baseline solves).
    EXPECT_NEAR(p.certified_time_s, 2 * pair_time(f, 0, 0, delta / 2), 1e-9 * p.certified_time_s);
  }
}

TEST(FleetAllocation, AOneUavFleetIsTodaysSolve) {
  const auto f = toy_fleet({1.0}, false);
  for (const double delta : {0.05, 0.2}) {
    const auto p = plan_fleet(f, delta, {});
    expect_certified(p);
    EXPECT_EQ(p.search.binding, std::vector<int>{0});
    EXPECT_EQ(p.uavs[0].delta, delta);
    EXPECT_NEAR(p.certified_time_s, pair_time(f, 0, 0, delta), 1e-12 * p.certified_time_s);
  }
}

// The allocation is optimal among all splits: no split x, δ − x on a grid does better (each
// side its exact solve), and the joint allocation is one of them (to 1e-9).
TEST(FleetAllocation, NoSplitOfAGridBeatsTheCommonMultiplier) {
  const auto f = toy_fleet({1.0, 0.92}, false);
  const double delta = 0.2;
  const auto p = plan_fleet(f, delta, fixed({0, 0}));
  expect_certified(p);
  const auto& a = p.search.allocation;
  EXPECT_EQ(a.status, AllocationStatus::kConstrained);
  EXPECT_GT(a.lambda, 0.0);
  EXPECT_NE(a.uavs[0].delta, a.uavs[1].delta);  // different UAVs, different shares
  double best_grid = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 40; ++k) {
    const double x = delta * k / 40.0;
    best_grid = std::min(best_grid, pair_time(f, 0, 0, x) + pair_time(f, 1, 0, delta - x));
  }
  EXPECT_LE(p.certified_time_s, best_grid + 1e-9 * best_grid);
  // The baseline's δ/2 split is one feasible allocation.
  EXPECT_LE(p.certified_time_s, pair_time(f, 0, 0, delta / 2) + pair_time(f, 1, 0, delta / 2) + 1e-9 * best_grid);
}

TEST(FleetAllocation, MonotoneInDelta) {
  const auto f = toy_fleet({1.0, 0.92, 1.05}, true);
  double last_time = std::numeric_limits<double>::infinity();
  std::vector<double> last_delta(3, 0.0);
  double last_lambda = std::numeric_limits<double>::infinity();
  for (const double delta : {0.03, 0.06, 0.1, 0.15, 0.2, 0.3, 0.5}) {
    SCOPED_TRACE("delta " + std::to_string(delta));
    const auto p = plan_fleet(f, delta, fixed({0, 1, 0}));
    expect_certified(p);
    const auto& a = p.search.allocation;
    EXPECT_LE(p.certified_time_s, last_time + 1e-9 * last_time);
    EXPECT_LE(a.lambda, last_lambda);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_GE(a.uavs[i].delta, last_delta[i] - 1e-15);
      last_delta[i] = a.uavs[i].delta;
    }
    last_time = p.certified_time_s;
    last_lambda = a.lambda;
  }
}

TEST(FleetAllocation, InfeasibleBelowTheSumOfTheSmallestRisks) {
  const auto f = toy_fleet({1.0, 0.92}, false);
  const auto p = plan_fleet(f, 0.0, fixed({0, 0}));
  const auto& a = p.search.allocation;
  ASSERT_EQ(a.status, AllocationStatus::kInfeasible);
  EXPECT_GT(a.min_risk, 0.0);
  EXPECT_TRUE(p.uavs.empty());
  // Just above it: feasible, every UAV at its min-risk policy's risk or more.
  const auto q = plan_fleet(f, a.min_risk * (1 + 1e-9), fixed({0, 0}));
  EXPECT_NE(q.search.allocation.status, AllocationStatus::kInfeasible);
  expect_certified(q);
}

TEST(FleetAllocation, UnconstrainedSharesTheSlack) {
  const auto f = toy_fleet({3.0, 3.0}, false);  // three times the battery: the fastest policy rarely fails
  const auto p = plan_fleet(f, 0.5, fixed({0, 0}));
  const auto& a = p.search.allocation;
  ASSERT_EQ(a.status, AllocationStatus::kUnconstrained);
  EXPECT_EQ(a.lambda, 0.0);
  EXPECT_DOUBLE_EQ(a.uavs[0].delta, 0.25);
  EXPECT_DOUBLE_EQ(a.uavs[1].delta, 0.25);
  expect_certified(p);
}

// The search's binding is the best of all bindings (each allocated), and its Σ E[T] is no more
// than the round robin's and than the independent pairs' (δ/n each, round robin).
TEST(FleetBindingSearch, ExhaustiveFindsTheBestBindingOfTheIsrFleet) {
  const auto f = isr_fleet();
  for (const double delta : {0.05, 0.2}) {
    SCOPED_TRACE("delta " + std::to_string(delta));
    const auto p = plan_fleet(f, delta, {});
    EXPECT_EQ(p.search.method, "exhaustive");
    EXPECT_EQ(p.search.bindings, 8);
    EXPECT_EQ(p.search.scored + p.search.pruned, 8);
    expect_certified(p);
    double best = std::numeric_limits<double>::infinity();
    for (int b = 0; b < 8; ++b) {
      const std::vector<int> binding{b & 1, (b >> 1) & 1, (b >> 2) & 1};
      const auto q = plan_fleet(f, delta, fixed(binding));
      if (q.search.allocation.status == AllocationStatus::kInfeasible) continue;
      best = std::min(best, q.certified_time_s);
    }
    EXPECT_NEAR(p.certified_time_s, best, 1e-9 * best);
    ASSERT_TRUE(p.binding_gap);
    EXPECT_GE(*p.binding_gap, -1e-9);
    const auto rr = plan_fleet(f, delta, fixed({0, 1, 0}));
    EXPECT_NEAR(p.search.start_time_s, rr.search.allocation.expected_time_s, 1e-9 * best);
    EXPECT_LE(p.certified_time_s, rr.certified_time_s + 1e-9 * best);
    double pairs = 0.0;
    for (int i = 0; i < 3; ++i) pairs += pair_time(f, i, i % 2, delta / 3);
    EXPECT_LE(rr.certified_time_s, pairs + 1e-9 * pairs);
  }
}

TEST(FleetBindingSearch, LocalSearchIsNoWorseThanRoundRobinAndNoBetterThanTheBound) {
  const auto f = isr_fleet();
  FleetPlanOptions o;
  o.search.exhaustive_limit = 0;  // force the local search
  const auto p = plan_fleet(f, 0.1, o);
  EXPECT_EQ(p.search.method, "local");
  expect_certified(p);
  EXPECT_LE(p.certified_time_s, p.search.start_time_s + 1e-9 * p.certified_time_s);
  EXPECT_GE(p.certified_time_s, p.search.relaxed.lower_bound - 1e-9 * p.certified_time_s);
  const auto e = plan_fleet(f, 0.1, {});
  EXPECT_NEAR(p.certified_time_s, e.certified_time_s, 1e-9 * e.certified_time_s);
}

TEST(FleetBindingSearch, InfeasibleFleetIsReportedNotSearched) {
  const auto f = toy_fleet({1.0, 1.0}, false);
  const auto p = plan_fleet(f, 0.0, {});
  EXPECT_EQ(p.search.allocation.status, AllocationStatus::kInfeasible);
  EXPECT_EQ(p.search.relaxed.status, AllocationStatus::kInfeasible);
  EXPECT_TRUE(p.uavs.empty());
}

TEST(FleetAllocation, RejectsBadInput) {
  EXPECT_THROW((void)allocate_risk({}, 0.1), InputError);
  const auto f = toy_fleet({1.0}, false);
  EXPECT_THROW((void)plan_fleet(f, 0.1, fixed({1})), InputError);
  EXPECT_THROW((void)plan_fleet(f, 0.1, fixed({0, 0})), InputError);
  EXPECT_THROW((void)plan_fleet(f, 1.5, {}), Error);
}

// A δ_i that is a pure policy's risk to the last bit (uav1 here: its two policies at λ* are one),
// the forward pass's risk an ulp above the backward pass's: certified at the allocation's value
// (solve() once fell back to the min-risk policy there, 1323.6 s instead of 868.4 s; now
// enforce_risk_bound shifts the ulp: planner.DeltaEdges.APurePolicyAnUlpAboveDeltaKeepsItsValue).
TEST(FleetAllocation, APurePolicysRiskIsCertifiedAtItsValue) {
  const auto f = toy_fleet({1.0, 0.92, 1.05}, true, true);
  const auto p = plan_fleet(f, 0.3, fixed({1, 1, 1}));
  expect_certified(p);
  EXPECT_NEAR(p.certified_time_s, p.search.allocation.expected_time_s, 1e-9 * p.certified_time_s);
}

}  // namespace
}  // namespace rdv::planner
