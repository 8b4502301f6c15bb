// Replanning from the live state (docs/solver.md, "Replanning"): the model of the rest of the
// tour (from the initial state it is today's model; from a later state it is the sub-model
// reachable from it), the risk-to-go, the budget rule, and the mission's overall risk with
// replanning computed exactly on the model.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <tuple>
#include <vector>

#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/solve.hpp"
#include "test_support.hpp"

namespace rdv::planner {
namespace {

SolveOptions options(const common::World& w, double delta, int levels, common::BatteryRounding rounding,
                     ModelStart start = {}) {
  SolveOptions o;
  o.delta = delta;
  o.disc = test::disc(w, levels);
  o.disc.rounding = rounding;
  o.start = start;
  return o;
}

struct Case {
  const char* scenario;
  int levels;
  common::BatteryRounding rounding;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.scenario << " B=" << c.levels << " " << common::to_string(c.rounding);
}

class ModelFrom : public ::testing::TestWithParam<Case> {};

TEST_P(ModelFrom, TheInitialStateGivesTodaysModel) {
  const Case c = GetParam();
  const auto w = test::world(c.scenario);
  const auto d = options(*w, 0.1, c.levels, c.rounding).disc;
  const Cmdp a = build_cmdp(w, d);
  const Cmdp b = build_cmdp(w, d, ModelStart{0, w->ugv_start(), d.battery_levels - 1, nullptr, {}});
  ASSERT_EQ(a.state_count(), b.state_count());
  EXPECT_EQ(a.state_g, b.state_g);
  EXPECT_EQ(a.state_b, b.state_b);
  EXPECT_EQ(a.layer_state_begin, b.layer_state_begin);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.p_fail, b.p_fail);
  EXPECT_EQ(a.transition_count(), b.transition_count());
  const auto ra = solve(w, options(*w, 0.1, c.levels, c.rounding));
  const auto rb = solve(w, options(*w, 0.1, c.levels, c.rounding, ModelStart{0, w->ugv_start(), d.battery_levels - 1, nullptr, {}}));
  ASSERT_EQ(ra.status, SolveStatus::kOptimal);
  ASSERT_EQ(rb.status, SolveStatus::kOptimal);
  EXPECT_NEAR(ra.policy->info.risk, rb.policy->info.risk, 1e-9);
  EXPECT_NEAR(ra.policy->info.expected_time_s, rb.policy->info.expected_time_s, 1e-9 * ra.policy->info.expected_time_s);
  // The risk-to-go at the initial state is the policy's risk.
  EXPECT_NEAR(risk_to_go(*ra.model, ra.policy->probs)[0], ra.policy->info.risk, 1e-12);
}

/// The states of `m` reachable from `s` under any action, by (UGV state, level).
std::vector<int> reachable_from(const Cmdp& m, int s) {
  std::vector<char> seen(static_cast<std::size_t>(m.state_count()), 0);
  seen[static_cast<std::size_t>(s)] = 1;
  std::vector<int> out;
  for (int i = s; i < m.state_count(); ++i) {
    if (!seen[static_cast<std::size_t>(i)]) continue;
    out.push_back(i);
    for (int a = 0; a < kNumActions; ++a)
      m.for_each_successor(static_cast<std::int64_t>(i) * kNumActions + a,
                           [&](std::int32_t s2, double) { seen[static_cast<std::size_t>(s2)] = 1; });
  }
  return out;
}

/// A key of a state that does not depend on the model's numbering: its epoch, level, heading
/// task and UGV position on the model's resolution (the builder merges positions closer than
/// that, keeping the first one it meets, so the full model and the model from a later state may
/// keep different representatives of one merged position).
using StateKey = std::tuple<int, int, int, long long, int, int>;
StateKey key_of(const Cmdp& m, int s) {
  const auto& u = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)])];
  auto p = u.ugv.position;
  const auto& g = m.world->graph;
  if (!p.at_node() && p.from > p.to) p = {p.to, p.from, g.edge_length(p.from, p.to) - p.offset_m};
  return {u.k,
          p.from,
          p.to,
          std::llround(p.offset_m / m.disc.ugv_resolution_m),
          u.ugv.heading_task,
          m.state_b[static_cast<std::size_t>(s)]};
}

/// The largest differences between the full model and the model from a later state.
struct SubModelDiff {
  double cost_s = 0.0;
  double prob = 0.0;
  double ugv_m = 0.0;
};
SubModelDiff g_diff;

/// States of the full model `m` (sub-model from state `s`) mapped to those of `sub`; fails the
/// test unless the two agree state by state and column by column.
/// `exact`: every state matches; otherwise at most 0.1 % may fall on the other side of a
/// resolution step (merged positions with different representatives).
std::vector<int> expect_sub_model(const Cmdp& m, int s, const Cmdp& sub, bool exact = true) {
  const auto reach = reachable_from(m, s);
  if (exact) {
    EXPECT_EQ(static_cast<int>(reach.size()), sub.state_count());
  }
  std::size_t missing = 0;
  std::map<StateKey, int> sub_index;
  for (int i = 0; i < sub.state_count(); ++i) sub_index[key_of(sub, i)] = i;
  std::vector<int> map(static_cast<std::size_t>(m.state_count()), -1);
  for (int i : reach) {
    const auto it = sub_index.find(key_of(m, i));
    if (it == sub_index.end()) {
      ++missing;
      continue;
    }
    map[static_cast<std::size_t>(i)] = it->second;
    const auto& a = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(i)])].ugv.position;
    const auto& b = sub.ugv[static_cast<std::size_t>(sub.state_g[static_cast<std::size_t>(it->second)])].ugv.position;
    const common::ShortestPathTree tree(m.world->graph, a);
    g_diff.ugv_m = std::max(g_diff.ugv_m, tree.distance_to(b));
  }
  if (exact) {
    EXPECT_EQ(missing, 0u);
  } else {
    EXPECT_LE(missing, reach.size() / 200) << "of " << reach.size();
  }
  for (int i : reach) {
    const int j = map[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    for (int a = 0; a < kNumActions; ++a) {
      const auto ci = static_cast<std::size_t>(i) * kNumActions + static_cast<std::size_t>(a);
      const auto cj = static_cast<std::size_t>(j) * kNumActions + static_cast<std::size_t>(a);
      g_diff.cost_s = std::max(g_diff.cost_s, std::abs(m.cost[ci] - sub.cost[cj]));
      g_diff.prob = std::max(g_diff.prob, std::abs(m.p_fail[ci] - sub.p_fail[cj]));
      std::map<int, double> pi, pj;
      bool complete = true;
      m.for_each_successor(static_cast<std::int64_t>(ci), [&](std::int32_t t, double p) {
        complete = complete && map[static_cast<std::size_t>(t)] >= 0;
        pi[map[static_cast<std::size_t>(t)]] += p;
      });
      sub.for_each_successor(static_cast<std::int64_t>(cj), [&](std::int32_t t, double p) { pj[t] += p; });
      if (!complete || !exact) continue;  // only the exact case compares columns
      EXPECT_EQ(pi.size(), pj.size());
      for (const auto& [t, p] : pi) g_diff.prob = std::max(g_diff.prob, std::abs(p - pj[t]));
    }
  }
  return map;
}

/// Some states of epoch k the solved policy reaches (occupancy > 0), and their occupancy.
std::vector<std::pair<int, double>> occupied_states(const Cmdp& m, const StochasticPolicy& probs, int k, int count) {
  std::vector<double> x;
  evaluate(m, probs, &x);
  std::vector<std::pair<int, double>> out;
  for (int s = m.layer_state_begin[static_cast<std::size_t>(k)];
       s < m.layer_state_begin[static_cast<std::size_t>(k) + 1]; ++s)
    if (x[static_cast<std::size_t>(s)] > 0.0) out.emplace_back(s, x[static_cast<std::size_t>(s)]);
  if (count > 0 && static_cast<int>(out.size()) > count) {  // spread over the epoch
    std::vector<std::pair<int, double>> pick;
    for (int i = 0; i < count; ++i)
      pick.push_back(out[out.size() * static_cast<std::size_t>(i) / static_cast<std::size_t>(count)]);
    out = pick;
  }
  return out;
}

ModelStart start_of(const Cmdp& m, int s) {
  const auto& u = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)])];
  return {u.k, u.ugv, m.state_b[static_cast<std::size_t>(s)], nullptr, {}};
}

TEST_P(ModelFrom, ALaterStateGivesTheSubModelReachableFromIt) {
  const Case c = GetParam();
  const auto w = test::world(c.scenario);
  const auto o = options(*w, 0.1, c.levels, c.rounding);
  const auto full = solve(w, o);
  ASSERT_EQ(full.status, SolveStatus::kOptimal);
  const Cmdp& m = *full.model;
  const auto r = risk_to_go(m, full.policy->probs);
  g_diff = {};
  double risk_diff = 0.0;
  const bool exact = std::string(c.scenario) == "toy";  // no merged positions with two representatives there
  for (int k : {1, m.legs / 2, m.legs - 1}) {
    for (const auto& [s, occ] : occupied_states(m, full.policy->probs, k, 3)) {
      SCOPED_TRACE("k = " + std::to_string(k) + ", state " + std::to_string(s));
      const Cmdp sub = build_cmdp(w, o.disc, start_of(m, s));
      const auto map = expect_sub_model(m, s, sub, exact);
      // The old policy flown on the sub-model from its start has the old risk-to-go.
      StochasticPolicy moved(static_cast<std::size_t>(sub.state_count()));
      for (int i = 0; i < m.state_count(); ++i)
        if (map[static_cast<std::size_t>(i)] >= 0)
          moved[static_cast<std::size_t>(map[static_cast<std::size_t>(i)])] =
              full.policy->probs[static_cast<std::size_t>(i)];
      risk_diff = std::max(risk_diff, std::abs(evaluate(sub, moved).risk - r[static_cast<std::size_t>(s)]));
      EXPECT_NEAR(risk_to_go(sub, moved)[0], evaluate(sub, moved).risk, 1e-12);
    }
  }
  std::printf(
      "[sub-model] %s B=%d: largest difference to the full model: UGV %.3g m, cost %.3g s, probability %.3g, "
      "old policy's risk-to-go %.3g\n",
      c.scenario, c.levels, g_diff.ugv_m, g_diff.cost_s, g_diff.prob, risk_diff);
  // The representatives of merged UGV positions may differ by less than the resolution; all
  // else follows from the positions.
  EXPECT_LT(g_diff.ugv_m, o.disc.ugv_resolution_m);
  if (exact) {
    EXPECT_EQ(g_diff.ugv_m, 0.0);
    EXPECT_EQ(g_diff.cost_s, 0.0);
    EXPECT_LT(g_diff.prob, 1e-12);
  }
  EXPECT_LT(risk_diff, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Grids, ModelFrom,
                         ::testing::Values(Case{"toy", 21, common::BatteryRounding::kCell},
                                           Case{"toy", 41, common::BatteryRounding::kFloor},
                                           Case{"toy", 21, common::BatteryRounding::kInterpolate},
                                           Case{"isr_paper_short", 26, common::BatteryRounding::kCell}),
                         [](const auto& info) {
                           return std::string(info.param.scenario) + "_B" + std::to_string(info.param.levels) + "_" +
                                  common::to_string(info.param.rounding);
                         });

TEST(ReplanBudget, TheRiskToGoIsAFeasibleBudgetAndNoSlower) {
  // toy, where the model from a later state is exactly the sub-model (ModelFrom above).
  const auto w = test::world("toy");
  const auto o = options(*w, 0.1, 41, common::BatteryRounding::kCell);
  const auto full = solve(w, o);
  ASSERT_EQ(full.status, SolveStatus::kOptimal);
  const Cmdp& m = *full.model;
  const auto r = risk_to_go(m, full.policy->probs);
  int checked = 0;
  for (int k : {1, 2, 3}) {
    for (const auto& [s, occ] : occupied_states(m, full.policy->probs, k, 4)) {
      SCOPED_TRACE("k = " + std::to_string(k) + ", state " + std::to_string(s));
      auto ob = o;
      ob.delta =
          std::min(1.0, r[static_cast<std::size_t>(s)] * (1.0 + kBudgetSlack));  // the rule's budget (replan.hpp)
      ob.start = start_of(m, s);
      const auto re = solve(w, ob);
      // The old policy from s is feasible for this budget, so the new one exists, keeps it,
      // and is no slower than the old policy's time-to-go from s.
      ASSERT_NE(re.status, SolveStatus::kLpFailed);
      EXPECT_LE(re.policy->info.min_risk, ob.delta * (1.0 + 1e-9) + 1e-15);
      if (re.status == SolveStatus::kOptimal) {
        EXPECT_LE(re.policy->info.risk, ob.delta);
        const Cmdp sub = build_cmdp(w, o.disc, ob.start);
        const auto map = expect_sub_model(m, s, sub);
        StochasticPolicy moved(static_cast<std::size_t>(sub.state_count()));
        for (int i = 0; i < m.state_count(); ++i)
          if (map[static_cast<std::size_t>(i)] >= 0)
            moved[static_cast<std::size_t>(map[static_cast<std::size_t>(i)])] =
                full.policy->probs[static_cast<std::size_t>(i)];
        const double old_time = evaluate(sub, moved).expected_time_s;
        EXPECT_LE(re.policy->info.expected_time_s, old_time * (1.0 + 1e-9));
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 6);
}

TEST(ReplanLagrangian, TheOldMultiplierAsStartGivesTheSameOptimum) {
  // The Lagrangian started at the replanned policy's multiplier (ModelStart::lambda_hint, as
  // state_start sets it) against the search from lambda = 0 on the same model, with the rule's
  // budget and budgets around it (the probes on both sides): the same value and risk to 1e-9,
  // both certified by their dual bounds, and at most 3 passes more. With the rule's budget the
  // hint is (nearly) optimal: the hinted searches take at most 2/3 of the passes in all (measured:
  // 77 against 131; 3 passes, min-risk and the two at the hint, at 13 of the 20 states).
  int compared = 0;
  int passes_plain = 0;
  int passes_hinted = 0;
  for (const auto& [name, levels] : {std::pair{"toy", 41}, std::pair{"isr_paper_short", 26}}) {
    const auto w = test::world(name);
    const auto o = options(*w, 0.1, levels, common::BatteryRounding::kCell);
    const auto full = solve(w, o);
    ASSERT_EQ(full.status, SolveStatus::kOptimal);
    ASSERT_GT(full.policy->info.lambda, 0.0);
    const Cmdp& m = *full.model;
    const auto r = risk_to_go(m, full.policy->probs);
    for (int k : {1, 2, 3, 5}) {
      if (k >= m.legs) continue;
      for (const auto& [s, occ] : occupied_states(m, full.policy->probs, k, 3)) {
        const ModelStart hinted = state_start(*full.policy, s);
        EXPECT_EQ(hinted.lambda_hint, full.policy->info.lambda);
        ModelStart plain = hinted;
        plain.lambda_hint = 0.0;
        const double rule = std::min(1.0, r[static_cast<std::size_t>(s)] * (1.0 + kBudgetSlack));
        for (double f : {1.0, 0.5, 0.9, 1.1, 2.0}) {
          SCOPED_TRACE(std::string(name) + " k = " + std::to_string(k) + ", state " + std::to_string(s) +
                       ", budget x " + std::to_string(f));
          auto oa = o;
          oa.delta = std::min(1.0, rule * f);
          oa.start = plain;
          auto ob = oa;
          ob.start = hinted;
          const auto a = solve_lagrangian_only(w, oa);
          const auto b = solve_lagrangian_only(w, ob);
          ASSERT_EQ(a.status, b.status);
          if (a.status != SolveStatus::kOptimal) continue;
          const auto& ia = a.policy->info;
          const auto& ib = b.policy->info;
          EXPECT_NEAR(ib.expected_time_s, ia.expected_time_s, 1e-9 * ia.expected_time_s);
          EXPECT_NEAR(ib.risk, ia.risk, 1e-9 * ia.risk + 1e-15);
          EXPECT_LE(ib.risk, oa.delta);
          EXPECT_NEAR(ib.lagrangian_lower_bound, ib.expected_time_s, 1e-9 * ib.expected_time_s);
          EXPECT_NEAR(ia.lagrangian_lower_bound, ia.expected_time_s, 1e-9 * ia.expected_time_s);
          if (f == 1.0) {
            passes_plain += a.lagrangian.iterations;
            passes_hinted += b.lagrangian.iterations;
          }
          EXPECT_LE(b.lagrangian.iterations, a.lagrangian.iterations + 3);
          ++compared;
        }
      }
    }
  }
  EXPECT_GE(compared, 30);
  EXPECT_LE(3 * passes_hinted, 2 * passes_plain) << passes_hinted << " passes hinted, " << passes_plain << " from 0";
}

TEST(ReplanBudget, MonotoneInTheBudget) {
  const auto w = test::world("isr_paper_short");
  const auto o = options(*w, 0.1, 26, common::BatteryRounding::kCell);
  const auto full = solve(w, o);
  const Cmdp& m = *full.model;
  const auto states = occupied_states(m, full.policy->probs, 4, 2);
  ASSERT_FALSE(states.empty());
  for (const auto& [s, occ] : states) {
    auto ob = o;
    ob.start = start_of(m, s);
    double last_time = 1e300;
    double last_risk = -1.0;
    for (double budget : {0.0, 0.01, 0.03, 0.1, 0.2, 0.5, 1.0}) {
      ob.delta = budget;
      const auto re = solve(w, ob);
      ASSERT_NE(re.status, SolveStatus::kLpFailed);
      if (re.status == SolveStatus::kInfeasible) continue;  // below the min risk from s
      const auto& i = re.policy->info;
      EXPECT_LE(i.risk, budget);
      EXPECT_LE(i.expected_time_s, last_time * (1.0 + 1e-9)) << "budget " << budget;
      EXPECT_GE(i.risk, last_risk - 1e-12) << "budget " << budget;
      last_time = i.expected_time_s;
      last_risk = i.risk;
    }
    EXPECT_LT(last_time, 1e300);
  }
}

TEST(ReplanBudget, RulePicksTheRiskToGoOrThePredictedState) {
  const auto w = test::world("toy");
  const auto o = options(*w, 0.1, 21, common::BatteryRounding::kCell);
  const auto full = solve(w, o);
  const PlanContext plan(full.policy, *full.model);
  const Cmdp& m = *full.model;
  // On-model: the risk-to-go of the state decided in.
  Decision d;
  d.k = 1;
  d.state = m.layer_state_begin[1];
  d.battery_level = m.state_b[static_cast<std::size_t>(d.state)];
  auto b = replan_budget(plan, d, std::nullopt);
  EXPECT_EQ(b.rule, BudgetRule::kRiskToGo);
  EXPECT_EQ(b.risk_to_go, plan.risk_to_go[static_cast<std::size_t>(d.state)]);
  EXPECT_EQ(b.budget, b.risk_to_go * (1.0 + kBudgetSlack));
  // Off-model after a step from s0: the state the model predicted (the step's UGV successor at the live level).
  d.off_model = true;
  d.state = -1;
  const int g = plan.next_g[0][static_cast<std::size_t>(Action::kForwardBe)];
  ASSERT_GE(g, 0);
  int level = -1;
  for (int lv = m.battery.levels - 1; lv >= 0 && level < 0; --lv)
    if (m.state_index(g, lv) >= 0) level = lv;
  d.battery_level = level;
  b = replan_budget(plan, d, PlanStep{0, Action::kForwardBe});
  EXPECT_EQ(b.rule, BudgetRule::kPredictedState);
  EXPECT_EQ(b.state, m.state_index(g, level));
  // Nothing known: the least risk achievable.
  b = replan_budget(plan, d, std::nullopt);
  EXPECT_EQ(b.rule, BudgetRule::kMinRisk);
  EXPECT_EQ(b.budget, 0.0);
}

/// The mission's risk when it replans at every state of the epochs in `epochs` it reaches
/// (each replan with budget = the current policy's risk-to-go there), computed exactly: the
/// failures before the first replan epoch plus, for every state reached there, its
/// probability times the risk of the mission replanned from it.
double risk_with_replans(const std::shared_ptr<const common::World>& w, const SolveOptions& o, const SolveResult& r,
                         const std::vector<int>& epochs, std::size_t next, int* solves) {
  const Cmdp& m = *r.model;
  if (next == epochs.size()) return r.policy->info.risk;
  const int k = epochs[next];
  std::vector<double> x;
  evaluate(m, r.policy->probs, &x);
  const auto rtg = risk_to_go(m, r.policy->probs);
  double risk = 0.0;
  for (int s = 0; s < m.layer_state_begin[static_cast<std::size_t>(k)]; ++s)  // failures before epoch k
    for (int a = 0; a < kNumActions; ++a)
      risk += x[static_cast<std::size_t>(s)] *
              r.policy->probs[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] *
              m.p_fail[static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a)];
  for (int s = m.layer_state_begin[static_cast<std::size_t>(k)];
       s < m.layer_state_begin[static_cast<std::size_t>(k) + 1]; ++s) {
    if (x[static_cast<std::size_t>(s)] <= 0.0) continue;
    auto os = o;
    os.start = start_of(m, s);
    os.delta = std::min(1.0, rtg[static_cast<std::size_t>(s)] * (1.0 + kBudgetSlack));
    const auto re = solve(w, os);
    ++*solves;
    EXPECT_NE(re.status, SolveStatus::kLpFailed);
    risk += x[static_cast<std::size_t>(s)] * risk_with_replans(w, o, re, epochs, next + 1, solves);
  }
  return risk;
}

class OverallRisk : public ::testing::TestWithParam<double> {};

TEST_P(OverallRisk, ReplanningKeepsTheMissionsChanceConstraint) {
  const double delta = GetParam();
  const auto w = test::world("toy");
  const auto o = options(*w, delta, 21, common::BatteryRounding::kCell);
  const auto r = solve(w, o);
  ASSERT_EQ(r.status, SolveStatus::kOptimal);
  int solves = 0;
  const double once = risk_with_replans(w, o, r, {2}, 0, &solves);
  const double twice = risk_with_replans(w, o, r, {1, 3}, 0, &solves);
  EXPECT_GT(solves, 2);
  EXPECT_LE(once, delta * (1.0 + 1e-9));
  EXPECT_LE(twice, delta * (1.0 + 1e-9));
  std::printf("[replan] toy delta %.3f: risk %.6f without, %.6f replanning at k = 2, %.6f at k = 1 and 3 (%d solves)\n",
              delta, r.policy->info.risk, once, twice, solves);
}

INSTANTIATE_TEST_SUITE_P(Deltas, OverallRisk, ::testing::Values(0.01, 0.1, 0.2));

TEST(Replanner, CachesByDiscreteStartStateAndBudget) {
  const auto w = test::world("toy");
  SolveOptions base = options(*w, 0.1, 21, common::BatteryRounding::kCell);
  Replanner rp(w, base);
  Situation s;
  s.k = 1;
  s.energy_j = 0.7 * w->scenario.uav.battery_j;
  s.ugv = w->ugv_start();
  const auto a = rp.solve(s, 0.05);
  EXPECT_FALSE(a.cached);
  s.energy_j += 1e-6;  // the same level
  const auto b = rp.solve(s, 0.05);
  EXPECT_TRUE(b.cached);
  EXPECT_EQ(a.plan, b.plan);
  const auto c = rp.solve(s, 0.06);
  EXPECT_FALSE(c.cached);
  EXPECT_EQ(rp.solves(), 2u);
  // The plan starts at the live state: deciding there is on-model.
  s.u = 0.5;
  const Decision d = a.plan->service.decide(s);
  EXPECT_FALSE(d.off_model);
  EXPECT_EQ(d.state, 0);
  EXPECT_LE(a.plan->policy->info.risk, 0.05);
  EXPECT_NEAR(a.plan->risk_to_go[0], a.plan->policy->info.risk, 1e-12);
}

TEST(SituationFile, NamesTheBadField) {
  const auto w = test::world("toy");
  nlohmann::json j = {{"k", 1},
                      {"energy_j", 30000.0},
                      {"ugv", {{"edge", {"g0", "g0"}}, {"offset_m", 0.0}, {"heading_task", 0}}},
                      {"time_s", 120.0},
                      {"risk_budget", 0.05}};
  j["ugv"]["edge"] = {w->graph.id(w->ugv_start().position.from), w->graph.id(w->ugv_start().position.to)};
  const auto f = situation_file_from_json(j, *w);
  EXPECT_EQ(f.situation.k, 1);
  EXPECT_EQ(f.time_s, 120.0);
  EXPECT_EQ(f.risk_budget, 0.05);
  auto bad = [&](const char* key, const nlohmann::json& v, const std::string& needle) {
    auto b = j;
    if (v.is_null())
      b.erase(key);
    else
      b[key] = v;
    try {
      situation_file_from_json(b, *w);
      ADD_FAILURE() << key << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  bad("risk_budget", 1.5, "risk_budget");
  bad("risk_budget", nullptr, "risk_budget");
  bad("time_s", -1.0, "time_s");
  bad("time_s", "noon", "time_s");
  bad("k", 99, "k");
}

}  // namespace
}  // namespace rdv::planner
