// The model of the rest of the tour built with what a replan knows (docs/solver.md,
// "Replanning"): a task point announced on leg K (the forward leg and the rendezvous return leg
// into K+1 go through it, as the simulated UAV flies them), the UGV's patrol speed factor (its
// patrol only; detours at the scenario's speed), the Replanner's cache key, and the budget rule
// for an announced task computed exactly on the model.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rdv/common/rendezvous.hpp"
#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/solve.hpp"
#include "test_support.hpp"

namespace rdv::planner {
namespace {

KnownChanges task_on(int k, common::Vec2 xy) { return {1.0, {common::ExtraTask{k, xy, true}}}; }

ModelStart start_with(KnownChanges known) {
  ModelStart st;
  st.known = std::move(known);
  return st;
}

/// How far apart two UGV states on one patrol are (either may be ahead).
double patrol_gap_m(const common::World& w, const common::UgvState& a, const common::UgvState& b) {
  return std::min(w.patrol.progress_m(a, b), w.patrol.progress_m(b, a));
}

/// The columns of epoch k of `m`, as (state, action) index pairs.
std::vector<std::int64_t> columns_of(const Cmdp& m, int k) {
  std::vector<std::int64_t> out;
  for (int s = m.layer_state_begin[static_cast<std::size_t>(k)]; s < m.layer_state_begin[static_cast<std::size_t>(k) + 1];
       ++s)
    for (int a = 0; a < kNumActions; ++a) out.push_back(static_cast<std::int64_t>(s) * kNumActions + a);
  return out;
}

TEST(KnownChanges, NothingKnownIsTheScenariosModelBitForBit) {
  const auto w = test::world("toy");
  const auto d = test::disc(*w);
  const Cmdp a = build_cmdp(w, d);
  const Cmdp b = build_cmdp(w, d, start_with(KnownChanges{}));
  const Cmdp c = build_cmdp(w, d, start_with(KnownChanges{1.0, {}}));
  for (const Cmdp* x : {&b, &c}) {
    EXPECT_EQ(a.state_g, x->state_g);
    EXPECT_EQ(a.state_b, x->state_b);
    EXPECT_EQ(a.cost, x->cost);
    EXPECT_EQ(a.p_fail, x->p_fail);
    EXPECT_EQ(a.col_scale, x->col_scale);
    EXPECT_EQ(a.transition_count(), x->transition_count());
  }
}

// Leg 1 of toy is (1500, 1500) -> (3000, 1500). A point on it, (2000, 1500), leaves the forward
// leg's length exactly 500 + 1000 = 1500 m: the forward columns are those of the scenario's model
// exactly, the rendezvous columns' return legs p -> (2000, 1500) -> a' are longer.
TEST(KnownChanges, APointOnTheLegKeepsTheForwardLegAndLengthensTheReturnLeg) {
  const auto w = test::world("toy");
  const auto& sc = w->scenario;
  const auto d = test::disc(*w);
  const common::Vec2 x{2000.0, 1500.0};
  ASSERT_EQ(common::distance(sc.tour_point(1), x) + common::distance(x, sc.tour_point(2)),
            common::distance(sc.tour_point(1), sc.tour_point(2)));
  const Cmdp a = build_cmdp(w, d);
  const Cmdp b = build_cmdp(w, d, start_with(task_on(1, x)));
  // Epochs 0 and 1 have the same states; epoch 0's columns are the same.
  ASSERT_GE(a.layer_state_begin.size(), 3u);
  const int s2 = a.layer_state_begin[2];
  ASSERT_EQ(s2, b.layer_state_begin[2]);
  EXPECT_TRUE(std::equal(a.state_g.begin(), a.state_g.begin() + s2, b.state_g.begin()));
  EXPECT_TRUE(std::equal(a.state_b.begin(), a.state_b.begin() + s2, b.state_b.begin()));
  for (const std::int64_t c : columns_of(a, 0)) {
    EXPECT_EQ(a.cost[static_cast<std::size_t>(c)], b.cost[static_cast<std::size_t>(c)]);
    EXPECT_EQ(a.p_fail[static_cast<std::size_t>(c)], b.p_fail[static_cast<std::size_t>(c)]);
  }
  int longer = 0;
  for (const std::int64_t c : columns_of(a, 1)) {
    const auto cu = static_cast<std::size_t>(c);
    const int s = static_cast<int>(c / kNumActions);
    const auto act = static_cast<Action>(c % kNumActions);
    if (!is_rendezvous(act)) {  // the same leg length: the same column, successors included
      EXPECT_EQ(a.cost[cu], b.cost[cu]);
      EXPECT_EQ(a.p_fail[cu], b.p_fail[cu]);
      const auto sa = a.successors(c);
      const auto sb = b.successors(c);
      ASSERT_EQ(sa.size(), sb.size());
      for (std::size_t i = 0; i < sa.size(); ++i) {
        EXPECT_EQ(sa[i].prob, sb[i].prob);
        EXPECT_EQ(a.state_b[static_cast<std::size_t>(sa[i].state)], b.state_b[static_cast<std::size_t>(sb[i].state)]);
      }
      continue;
    }
    // The return leg through the point: p chosen as the live decision chooses it.
    const double v = act == Action::kRendezvousBe ? sc.uav.speed_be_mps : sc.uav.speed_br_mps;
    const auto& ug = b.ugv[static_cast<std::size_t>(b.state_g[static_cast<std::size_t>(s)])].ugv;
    const auto rp = common::solve_rendezvous(w->graph, sc.tour_point(1), sc.tour_point(2), ug.position, v, sc.ugv.speed_mps);
    const double ret_m = common::distance(rp.xy, x) + common::distance(x, sc.tour_point(2));
    EXPECT_EQ(b.cost[cu], rp.meet_after_s + sc.recharge_s + ret_m / v);
    EXPECT_GE(b.p_fail[cu], a.p_fail[cu]);
    if (b.cost[cu] > a.cost[cu] + 1.0) ++longer;
  }
  EXPECT_GT(longer, 0);  // the point is off every rendezvous return leg here
}

// A point off the leg: the forward leg is |a - X| + |X - a'| long (time, UGV progress, energy).
TEST(KnownChanges, APointOffTheLegLengthensTheForwardLeg) {
  const auto w = test::world("toy");
  const auto& sc = w->scenario;
  const auto d = test::disc(*w);
  const common::Vec2 x{2250.0, 2000.0};
  const double len = common::distance(sc.tour_point(1), x) + common::distance(x, sc.tour_point(2));
  const Cmdp a = build_cmdp(w, d);
  const Cmdp b = build_cmdp(w, d, start_with(task_on(1, x)));
  double fail_a = 0.0, fail_b = 0.0;
  for (const std::int64_t c : columns_of(b, 1)) {
    const auto cu = static_cast<std::size_t>(c);
    const auto act = static_cast<Action>(c % kNumActions);
    if (is_rendezvous(act)) continue;
    const double v = act == Action::kForwardBe ? sc.uav.speed_be_mps : sc.uav.speed_br_mps;
    EXPECT_EQ(b.cost[cu], len / v);
    const int g = b.state_g[static_cast<std::size_t>(c / kNumActions)];
    const auto& step = b.ugv_steps[static_cast<std::size_t>(g)][static_cast<std::size_t>(act)];
    EXPECT_EQ(step.first_leg_m, len);
    const auto want = w->patrol.advance(b.ugv[static_cast<std::size_t>(g)].ugv, len / v);
    const auto& got = b.ugv[static_cast<std::size_t>(step.next_g)].ugv;
    EXPECT_LE(patrol_gap_m(*w, got, want), d.ugv_resolution_m);  // the model merges positions on its resolution
    fail_b += b.p_fail[cu];
  }
  for (const std::int64_t c : columns_of(a, 1))
    if (!is_rendezvous(static_cast<Action>(c % kNumActions))) fail_a += a.p_fail[static_cast<std::size_t>(c)];
  EXPECT_GT(fail_b, fail_a);  // 354 m more flown from the same levels
}

// The patrol speed factor scales the UGV's patrol (forward legs, and after a rendezvous), never
// its detour: the meeting times are the scenario's.
TEST(KnownChanges, ThePatrolFactorScalesThePatrolNotTheDetour) {
  const auto w = test::world("toy");
  const auto& sc = w->scenario;
  const auto d = test::disc(*w);
  const double f = 0.9;
  const Cmdp a = build_cmdp(w, d);
  const Cmdp b = build_cmdp(w, d, start_with(KnownChanges{f, {}}));
  // Epoch 0: one UGV state, the start, in both.
  const auto& ug = b.ugv[0].ugv;
  for (int act = 0; act < kNumActions; ++act) {
    const auto& sa = a.ugv_steps[0][static_cast<std::size_t>(act)];
    const auto& sb = b.ugv_steps[0][static_cast<std::size_t>(act)];
    EXPECT_EQ(sa.duration_s, sb.duration_s);  // the UAV's time is unchanged
    EXPECT_EQ(sa.meet_after_s, sb.meet_after_s);
    common::UgvState want;
    if (act < 2) {
      want = w->patrol.advance(ug, f * sb.duration_s);
    } else {
      const double v = act == 2 ? sc.uav.speed_be_mps : sc.uav.speed_br_mps;
      const auto rp = common::solve_rendezvous(w->graph, sc.tour_point(0), sc.tour_point(1), ug.position, v, sc.ugv.speed_mps);
      want = w->patrol.advance(w->patrol.normalize({common::RoadPosition::at(rp.node), ug.heading_task}), f * rp.return_s);
    }
    const auto& got = b.ugv[static_cast<std::size_t>(sb.next_g)].ugv;
    EXPECT_LE(patrol_gap_m(*w, got, want), 1e-9);  // epoch 1's first representatives
    const auto& unscaled = a.ugv[static_cast<std::size_t>(sa.next_g)].ugv;
    EXPECT_GT(w->patrol.progress_m(got, unscaled), 1.0);  // the slower UGV is behind
  }
}

TEST(KnownChanges, OnlyWhatLiesAheadOfTheStartCounts) {
  const KnownChanges k{0.9, {common::ExtraTask{3, {1, 2}, true}, common::ExtraTask{1, {5, 6}, true}}};
  EXPECT_EQ(k.from_node(2), (KnownChanges{0.9, {common::ExtraTask{3, {1, 2}, true}}}));
  EXPECT_EQ(k.from_node(0).tasks.front().after_k, 1);  // sorted by leg
  EXPECT_TRUE(KnownChanges{}.empty());
  EXPECT_FALSE(k.from_node(4).empty());  // the factor still counts
  EXPECT_TRUE((KnownChanges{1.0, {}}.from_node(0).empty()));
}

TEST(Replanner, TheCacheKeyHoldsTheKnownChanges) {
  const auto w = test::world("toy");
  SolveOptions base;
  base.disc = test::disc(*w);
  Replanner rp(w, base);
  ModelStart st;
  st.k = 1;
  st.ugv = w->patrol.advance(w->ugv_start(), 200.0);
  st.battery_level = 14;
  const auto plain = rp.solve(st, 0.05);
  st.known = task_on(1, {2250.0, 2000.0});
  const auto with_task = rp.solve(st, 0.05);
  EXPECT_FALSE(with_task.cached);
  EXPECT_NE(plain.plan, with_task.plan);
  st.known.ugv_patrol_factor = 0.9;
  EXPECT_FALSE(rp.solve(st, 0.05).cached);
  EXPECT_TRUE(rp.solve(st, 0.05).cached);
  // A task of an earlier leg does not change the model from k: the same plan.
  st.known = task_on(0, {2250.0, 2000.0});
  const auto past = rp.solve(st, 0.05);
  EXPECT_TRUE(past.cached);
  EXPECT_EQ(past.plan, plain.plan);
  EXPECT_EQ(rp.solves(), 3u);
  // The leg through the point takes longer than the plain one from the same state.
  EXPECT_GT(with_task.expected_time_s, plain.expected_time_s);
}

// The budget rule for an announced task (docs/solver.md, "Replanning"): before decision point K
// the world with the task and the scenario's are the same, so the mission replanned at K with
// budget R_pi0(s) at every state s it reaches fails with probability
//   P(F before K) + sum_s x(s) R_new(s) <= P(F before K) + sum_s x(s) R_pi0(s) = R_pi0(s0) <= delta
// where every budget is feasible; where one is not, the min-risk policy flies and the excess is
// the bound's only addition. Computed exactly on the models.
class NewTaskBudget : public ::testing::TestWithParam<double> {};

TEST_P(NewTaskBudget, TheMissionReplannedAtTheAnnouncementKeepsDeltaPlusTheStatedExcess) {
  const double delta = GetParam();
  const auto w = test::world("toy");
  SolveOptions o;
  o.delta = delta;
  o.disc = test::disc(*w);
  const auto r = solve(w, o);
  ASSERT_EQ(r.status, SolveStatus::kOptimal);
  const Cmdp& m = *r.model;
  const int k = 1;
  // 52 m more on the leg 1 -> 2 (1500 m): feasible from some states, not from all.
  const KnownChanges known = task_on(k, {2250.0, 1700.0});
  std::vector<double> x;
  evaluate(m, r.policy->probs, &x);
  const auto rtg = risk_to_go(m, r.policy->probs);
  double before = 0.0;
  for (int s = 0; s < m.layer_state_begin[static_cast<std::size_t>(k)]; ++s)
    for (int a = 0; a < kNumActions; ++a)
      before += x[static_cast<std::size_t>(s)] * r.policy->probs[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] *
                m.p_fail[static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a)];
  double replanned = before, excess = 0.0, unchanged = before;
  int reached = 0, infeasible = 0;
  for (int s = m.layer_state_begin[static_cast<std::size_t>(k)]; s < m.layer_state_begin[static_cast<std::size_t>(k) + 1];
       ++s) {
    const double xs = x[static_cast<std::size_t>(s)];
    if (xs <= 0.0) continue;
    ++reached;
    SolveOptions os = o;
    os.start = state_start(*r.policy, s);
    os.start.known = known;
    os.delta = std::min(1.0, rtg[static_cast<std::size_t>(s)] * (1.0 + kBudgetSlack));
    const auto re = solve(w, os);
    ASSERT_NE(re.status, SolveStatus::kLpFailed);
    if (re.status == SolveStatus::kInfeasible) {
      ++infeasible;
      excess += xs * std::max(0.0, re.policy->info.risk - os.delta);
    } else {
      EXPECT_LE(re.policy->info.risk, os.delta * (1.0 + 1e-9));
    }
    replanned += xs * re.policy->info.risk;
    unchanged += xs * rtg[static_cast<std::size_t>(s)];
  }
  EXPECT_GT(reached, 1);
  EXPECT_LT(infeasible, reached) << "no feasible budget: the bound's main case untested";
  EXPECT_NEAR(unchanged, r.policy->info.risk, 1e-9);  // the decomposition itself
  EXPECT_LE(replanned, r.policy->info.risk * (1.0 + 1e-9) + excess);
  EXPECT_LE(replanned, delta * (1.0 + 1e-9) + excess);
  std::printf("[new_task] toy delta %.3f: risk %.6f planned, %.6f replanned at k = %d with the task (%d states, %d "
              "infeasible, excess %.3g)\n",
              delta, r.policy->info.risk, replanned, k, reached, infeasible, excess);
}

INSTANTIATE_TEST_SUITE_P(Deltas, NewTaskBudget, ::testing::Values(0.01, 0.1, 0.2));

}  // namespace
}  // namespace rdv::planner
