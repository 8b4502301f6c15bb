// Lagrangian + CLP: exactness (warm = cold), bounds, feasibility, monotonicity, and the model
// Monte Carlo check of the LP's risk and expected time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "rdv/common/error.hpp"
#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/lp.hpp"
#include "rdv/planner/model_monte_carlo.hpp"
#include "rdv/planner/solve.hpp"
#include "test_support.hpp"

namespace rdv::planner {
namespace {

SolveResult run(const std::shared_ptr<const common::World>& w, double delta, int levels = 0,
                SolveMethod method = SolveMethod::kWarm, const common::BatteryRounding* rounding = nullptr) {
  SolveOptions o;
  o.delta = delta;
  o.disc = test::disc(*w, levels);
  if (rounding) o.disc.rounding = *rounding;
  o.method = method;
  return solve(w, o);
}

struct WarmColdCase {
  const char* scenario;
  int levels;
  double delta;
  common::BatteryRounding rounding = common::BatteryRounding::kCell;
};

class WarmVsCold : public ::testing::TestWithParam<WarmColdCase> {};

TEST_P(WarmVsCold, SameObjective) {
  const auto p = GetParam();
  const auto w = test::world(p.scenario);
  const auto warm = run(w, p.delta, p.levels, SolveMethod::kWarm, &p.rounding);
  const auto cold = run(w, p.delta, p.levels, SolveMethod::kCold, &p.rounding);
  ASSERT_EQ(warm.status, SolveStatus::kOptimal);
  ASSERT_EQ(cold.status, SolveStatus::kOptimal);
  const double a = warm.policy->info.lp_objective;
  const double b = cold.policy->info.lp_objective;
  EXPECT_NEAR(a, b, 1e-6 * std::abs(b)) << "warm " << a << " cold " << b;
  // The Lagrangian bound is a lower bound of the LP optimum, reached at the breakpoint.
  EXPECT_LE(warm.lagrangian.lower_bound, a + 1e-9 * a);
  EXPECT_NEAR(warm.lagrangian.lower_bound, a, 1e-9 * a);
  // The feasible pure policy bounds the optimum from above.
  EXPECT_GE(warm.lagrangian.feasible.value.expected_time_s, a - 1e-9 * a);
  // The one-state randomization of the Lagrangian solution has the LP's value.
  if (warm.lagrangian.mixed.mix_state >= 0) {
    EXPECT_NEAR(warm.lagrangian.mixed.value.expected_time_s, a, 1e-9 * a);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, WarmVsCold,
                         ::testing::Values(WarmColdCase{"toy", 0, 0.1}, WarmColdCase{"toy", 0, 0.02},
                                           WarmColdCase{"toy", 101, 0.3}, WarmColdCase{"isr_paper_short", 26, 0.1},
                                           WarmColdCase{"isr_paper_short", 26, 0.1, common::BatteryRounding::kFloor},
                                           WarmColdCase{"isr_paper_short", 26, 0.1, common::BatteryRounding::kInterpolate},
                                           // cold CLP: about 15 s here with floor levels, 2 min with cell levels
                                           WarmColdCase{"isr_paper", 26, 0.1, common::BatteryRounding::kFloor}));

/// The warm-start basis (the mixed Lagrangian policy) is optimal as it stands: with the values
/// of its actions under the Lagrangian cost c + lambda P_fail, no column of any state — reached
/// or not — has a negative reduced cost, and CLP certifies it without a pivot. Every rounding,
/// since each builds a different model.
TEST(Solver, WarmStartBasisIsDualFeasibleAndCertifiedWithoutPivots) {
  const auto w = test::world("isr_paper_short");
  for (const auto r : {common::BatteryRounding::kCell, common::BatteryRounding::kInterpolate, common::BatteryRounding::kFloor}) {
    const auto res = run(w, 0.1, 101, SolveMethod::kWarm, &r);
    ASSERT_EQ(res.status, SolveStatus::kOptimal) << common::to_string(r);
    EXPECT_EQ(res.policy->info.lp_iterations, 0) << common::to_string(r);
    const Cmdp& m = *res.model;
    const auto& lag = res.lagrangian;
    ASSERT_GE(lag.mixed.mix_state, 0);
    const auto& actions = lag.mixed.base;
    std::vector<double> v(static_cast<std::size_t>(m.state_count()));
    auto q = [&](int s, int a) {
      const auto c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      double x = m.cost[c] + lag.lambda * m.p_fail[c];
      for (const auto& su : m.successors(static_cast<std::int64_t>(c)))
        x += su.prob * v[static_cast<std::size_t>(su.state)];
      return x;
    };
    for (int s = m.state_count() - 1; s >= 0; --s) v[static_cast<std::size_t>(s)] = q(s, actions[static_cast<std::size_t>(s)]);
    int negative = 0;
    for (int s = 0; s < m.state_count(); ++s)
      for (int a = 0; a < kNumActions; ++a) negative += q(s, a) < v[static_cast<std::size_t>(s)] * (1.0 - 1e-9);
    EXPECT_EQ(negative, 0) << common::to_string(r);
    // Both actions of the mixing state are basic: they tie.
    EXPECT_NEAR(q(lag.mixed.mix_state, lag.mixed.mix_action), v[static_cast<std::size_t>(lag.mixed.mix_state)],
                1e-9 * v[static_cast<std::size_t>(lag.mixed.mix_state)]);
  }
}

/// solve() decides from CmdpLp::nonzeros whether CLP gets the LP: it must be the loaded count.
TEST(Solver, NonzeroCountWithoutBuildingTheLpIsExact) {
  for (const char* name : {"toy", "isr_paper_short"}) {
    const auto w = test::world(name);
    const Cmdp m = build_cmdp(w, test::disc(*w, 26));
    for (const auto form : {LpForm::kHubs, LpForm::kSparseRisk, LpForm::kPaper}) {
      const CmdpLp lp(m, 0.1, form);
      EXPECT_EQ(CmdpLp::nonzeros(m, form), lp.size().nonzeros) << name << " " << to_string(form);
      const LpSize shape = CmdpLp::shape(m, form);
      EXPECT_EQ(shape.rows, lp.size().rows) << name << " " << to_string(form);
      EXPECT_EQ(shape.cols, lp.size().cols) << name << " " << to_string(form);
    }
    // The hubs replace each routed rendezvous column's spread by one entry.
    EXPECT_LT(CmdpLp::nonzeros(m, LpForm::kHubs), CmdpLp::nonzeros(m, LpForm::kSparseRisk)) << name;
  }
}

/// The three LP forms are the same LP in y: warm (from the Lagrangian's basis) and cold CLP
/// reach the same optimum on each, warm in 0 pivots, and the occupancies of the warm solves
/// agree column by column.
TEST(Solver, LpFormsHaveTheSameOptimum) {
  struct Case {
    const char* scenario;
    int levels;
    double delta;
  };
  for (const Case c : {Case{"toy", 0, 0.1}, Case{"toy", 101, 0.3}, Case{"isr_paper_short", 26, 0.1}}) {
    const auto w = test::world(c.scenario);
    const Cmdp m = build_cmdp(w, test::disc(*w, c.levels));
    const auto lag = solve_lagrangian(m, c.delta);
    ASSERT_GE(lag.mixed.mix_state, 0) << c.scenario;
    std::vector<double> y_ref;
    double obj_ref = 0.0;
    for (const auto form : {LpForm::kSparseRisk, LpForm::kHubs, LpForm::kPaper}) {
      const auto label = std::string(c.scenario) + " " + std::to_string(c.levels) + " " + to_string(form);
      CmdpLp warm_lp(m, c.delta, form);
      const auto warm = warm_lp.solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
      CmdpLp cold_lp(m, c.delta, form);
      const auto cold = cold_lp.solve_cold();
      ASSERT_EQ(warm.status, LpStatus::kOptimal) << label;
      ASSERT_EQ(cold.status, LpStatus::kOptimal) << label;
      if (form != LpForm::kPaper) {
        EXPECT_EQ(warm.iterations, 0) << label;
      }
      EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * std::abs(cold.objective)) << label;
      if (y_ref.empty()) {
        y_ref = warm.y;
        obj_ref = warm.objective;
        continue;
      }
      EXPECT_NEAR(warm.objective, obj_ref, 1e-9 * std::abs(obj_ref)) << label;
      ASSERT_EQ(warm.y.size(), y_ref.size()) << label;
      double max_diff = 0.0;
      for (std::size_t i = 0; i < y_ref.size(); ++i) max_diff = std::max(max_diff, std::abs(warm.y[i] - y_ref[i]));
      if (form != LpForm::kPaper) {
        EXPECT_LT(max_diff, 1e-9) << label;
      }
    }
  }
}

/// The pricing's reduced costs are CLP's: after CLP certifies the full LP (every column held),
/// the reduced cost c - a^T pi computed from CLP's row duals is 0 on the basis's columns and no
/// column's is below the dual tolerance. A wrong sign or a missing entry breaks both.
TEST(PricedLp, ReducedCostsFromClpsDualsCertifyTheFullLp) {
  for (const auto form : {LpForm::kHubs, LpForm::kSparseRisk}) {
    const auto w = test::world("isr_paper_short");
    const Cmdp m = build_cmdp(w, test::disc(*w, 26));
    const auto lag = solve_lagrangian(m, 0.1);
    ASSERT_GE(lag.mixed.mix_state, 0);
    CmdpLp lp(m, 0.1, form);
    const auto sol = lp.solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
    ASSERT_EQ(sol.status, LpStatus::kOptimal) << to_string(form);
    const auto d = lp.reduced_costs();
    ASSERT_EQ(d.size(), static_cast<std::size_t>(m.column_count()));
    double basic_max = 0.0;
    double min_d = 0.0;
    for (int s = 0; s < m.state_count(); ++s) {
      basic_max = std::max(basic_max, std::abs(d[static_cast<std::size_t>(s) * kNumActions + lag.mixed.base[static_cast<std::size_t>(s)]]));
      for (int a = 0; a < kNumActions; ++a) min_d = std::min(min_d, d[static_cast<std::size_t>(s) * kNumActions + a]);
    }
    EXPECT_LT(basic_max, 1e-6) << to_string(form);
    EXPECT_GE(min_d, -CmdpLp::kDualTolerance) << to_string(form);
    // And some are clearly positive: the test could fail.
    EXPECT_GT(*std::max_element(d.begin(), d.end()), 1.0) << to_string(form);
  }
}

/// With priced columns CLP holds the basis's columns only, and certifies the same optimum and
/// occupancy as the full LP: one pricing round, nothing added.
TEST(PricedLp, FromTheLagrangiansBasisItHoldsOneColumnPerStateAndAgreesWithTheFullLp) {
  for (const auto& [name, levels, delta] : {std::tuple{"toy", 101, 0.3}, std::tuple{"isr_paper_short", 26, 0.1}}) {
    const auto w = test::world(name);
    const Cmdp m = build_cmdp(w, test::disc(*w, levels));
    const auto lag = solve_lagrangian(m, delta);
    ASSERT_GE(lag.mixed.mix_state, 0) << name;
    CmdpLp full(m, delta);
    const auto a = full.solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
    CmdpLp priced(m, delta, LpForm::kHubs, LpColumns::kPriced);
    EXPECT_EQ(priced.size().cols, full.size().cols) << name;
    EXPECT_EQ(priced.size().nonzeros, full.size().nonzeros) << name;
    const auto b = priced.solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
    ASSERT_EQ(b.status, LpStatus::kOptimal) << name;
    EXPECT_EQ(b.iterations, 0) << name;
    EXPECT_EQ(b.pricing_rounds, 1) << name;
    const int rim = full.size().cols - static_cast<int>(m.column_count());  // sinks and hubs
    EXPECT_EQ(b.loaded.cols, m.state_count() + 1 + rim) << name;
    EXPECT_LT(b.loaded.nonzeros, full.size().nonzeros / 2) << name;
    // CLP held exactly the basis: its size is the rows and the held entries.
    EXPECT_EQ(priced.basis_size(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action),
              full.size().rows + b.loaded.nonzeros)
        << name;
    EXPECT_NEAR(b.objective, a.objective, 1e-9 * std::abs(a.objective)) << name;
    ASSERT_EQ(b.y.size(), a.y.size());
    double max_diff = 0.0;
    for (std::size_t i = 0; i < a.y.size(); ++i) max_diff = std::max(max_diff, std::abs(a.y[i] - b.y[i]));
    EXPECT_LT(max_diff, 1e-9) << name;
  }
}

/// From a basis that is not optimal (the min-risk policy, risk row slack basic) the pricing
/// finds columns with negative reduced costs, CLP pivots with them, and the loop ends at the
/// optimum of the full LP from a cold start.
TEST(PricedLp, FromANonOptimalBasisThePricingAddsColumnsUntilTheFullLpsOptimum) {
  for (const auto& [name, levels, delta] : {std::tuple{"toy", 0, 0.1}, std::tuple{"isr_paper_short", 26, 0.1}}) {
    const auto w = test::world(name);
    const Cmdp m = build_cmdp(w, test::disc(*w, levels));
    const auto start = min_risk_policy(m);
    ASSERT_LE(start.value.risk, delta) << name;
    CmdpLp cold_lp(m, delta);
    const auto cold = cold_lp.solve_cold();
    ASSERT_EQ(cold.status, LpStatus::kOptimal) << name;
    CmdpLp priced(m, delta, LpForm::kHubs, LpColumns::kPriced);
    const auto sol = priced.solve_warm(start.action);
    ASSERT_EQ(sol.status, LpStatus::kOptimal) << name;
    EXPECT_GT(sol.pricing_rounds, 1) << name;
    EXPECT_GT(sol.iterations, 0) << name;
    EXPECT_GT(sol.loaded.cols, m.state_count() + 1) << name;
    EXPECT_NEAR(sol.objective, cold.objective, 1e-6 * std::abs(cold.objective)) << name;
    EXPECT_LT(sol.objective, start.value.expected_time_s - 1.0) << name;  // it did move
    const auto d = priced.reduced_costs();
    EXPECT_GE(*std::min_element(d.begin(), d.end()), -CmdpLp::kDualTolerance) << name;
  }
}

/// A sweep re-uses the priced LP: each delta adds the columns of its basis CLP does not hold,
/// and every delta's optimum equals a fresh full LP's.
TEST(PricedLp, ASweepAddsEachDeltasBasisAndKeepsTheFullLpsOptimum) {
  const auto w = test::world("isr_paper_short");
  const Cmdp m = build_cmdp(w, test::disc(*w, 26));
  CmdpLp priced(m, 0.05, LpForm::kHubs, LpColumns::kPriced);
  int loaded = 0;
  for (const double delta : {0.05, 0.1, 0.2, 0.3}) {
    const auto lag = solve_lagrangian(m, delta);
    ASSERT_GE(lag.mixed.mix_state, 0) << delta;
    priced.set_delta(delta);
    const auto b = priced.solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
    CmdpLp full(m, delta);
    const auto a = full.solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
    ASSERT_EQ(b.status, LpStatus::kOptimal) << delta;
    EXPECT_NEAR(b.objective, a.objective, 1e-9 * std::abs(a.objective)) << delta;
    EXPECT_GE(b.loaded.cols, loaded) << delta;  // the columns only grow
    loaded = b.loaded.cols;
  }
  EXPECT_GT(loaded, m.state_count() + 1 + (CmdpLp::shape(m).cols - static_cast<int>(m.column_count())))
      << "the deltas' bases differ";
}

/// A basis above the limit CLP can factorize is not given to CLP: the Lagrangian's policy is the
/// answer, certified by its dual bound, with the value CLP certifies when it is given the basis.
TEST(PricedLp, ABasisAboveClpsLimitIsCertifiedByTheDualBound) {
  const auto w = test::world("isr_paper_short");
  SolveOptions o;
  o.delta = 0.1;
  o.disc = test::disc(*w, 26);
  const auto clp = solve(w, o);
  o.max_clp_basis = 1000;
  const auto dual = solve(w, o);
  ASSERT_EQ(clp.status, SolveStatus::kOptimal);
  ASSERT_EQ(dual.status, SolveStatus::kOptimal);
  EXPECT_EQ(clp.lp_status, LpStatus::kOptimal);
  EXPECT_EQ(dual.lp_status, LpStatus::kNotRun);
  EXPECT_EQ(dual.policy->info.solver.rfind("lagrangian (basis of ", 0), 0u) << dual.policy->info.solver;
  EXPECT_NE(dual.policy->info.solver.find("above CLP's limit of 1000, certified by the dual bound"), std::string::npos)
      << dual.policy->info.solver;
  const double t = clp.policy->info.expected_time_s;
  EXPECT_NEAR(dual.policy->info.expected_time_s, t, 1e-9 * t);
  EXPECT_NEAR(dual.policy->info.risk, clp.policy->info.risk, 1e-12);
  EXPECT_NEAR(dual.policy->info.lagrangian_lower_bound, t, 1e-9 * t);
}

/// A cold start needs every column.
TEST(PricedLp, ColdStartIsRefused) {
  const auto w = test::world("toy");
  const Cmdp m = build_cmdp(w, test::disc(*w, 0));
  CmdpLp priced(m, 0.1, LpForm::kHubs, LpColumns::kPriced);
  EXPECT_THROW(priced.solve_cold(), InputError);
}

TEST(Solver, RiskWithinDeltaAndTimeNonIncreasingInDelta) {
  const auto w = test::world("isr_paper_short");
  double prev_time = std::numeric_limits<double>::infinity();
  double prev_risk = -1.0;
  for (double delta : {0.001, 0.005, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.0}) {
    const auto r = run(w, delta, 51);
    ASSERT_EQ(r.status, SolveStatus::kOptimal) << "delta " << delta;
    const auto& i = r.policy->info;
    EXPECT_LE(i.risk, delta + 1e-9) << "delta " << delta;
    EXPECT_LE(i.expected_time_s, prev_time + 1e-6) << "delta " << delta;
    EXPECT_GE(i.risk, prev_risk - 1e-9) << "delta " << delta;  // a looser bound is used, not wasted
    prev_time = i.expected_time_s;
    prev_risk = i.risk;
  }
}

TEST(Solver, ForwardPassOfPolicyMatchesLp) {
  const auto w = test::world("isr_paper_short");
  const auto r = run(w, 0.1, 51);
  ASSERT_EQ(r.status, SolveStatus::kOptimal);
  EXPECT_NEAR(r.policy->info.expected_time_s, r.policy->info.lp_objective, 1e-6 * r.policy->info.lp_objective);
  EXPECT_NEAR(r.policy->info.risk, 0.1, 1e-9);  // the constraint is active at the optimum
}

TEST(Solver, InfeasibleDeltaReportsTheSmallestRisk) {
  // With a small battery even the safest policy fails sometimes.
  const auto w = test::world_with_battery("toy", 50000.0);
  const Cmdp m = build_cmdp(w, test::disc(*w));
  const double min_risk = min_risk_policy(m).value.risk;
  ASSERT_GT(min_risk, 1e-6);
  ASSERT_LT(min_risk, 0.9);
  const auto r = run(w, 0.5 * min_risk);
  EXPECT_EQ(r.status, SolveStatus::kInfeasible);
  EXPECT_EQ(r.lagrangian.status, LagrangianStatus::kInfeasible);
  EXPECT_DOUBLE_EQ(r.policy->info.min_risk, min_risk);
  // Just above the smallest risk it is feasible again.
  const auto ok = run(w, min_risk * (1.0 + 1e-9) + 1e-12);
  EXPECT_EQ(ok.status, SolveStatus::kOptimal);
}

TEST(Solver, MinRiskPolicyIsNoWorseThanAnyBestResponse) {
  const auto w = test::world("isr_paper_short");
  const Cmdp m = build_cmdp(w, test::disc(*w, 26));
  const double mr = min_risk_policy(m).value.risk;
  for (double lambda : {0.0, 100.0, 1e4, 1e6}) EXPECT_LE(mr, best_response(m, lambda).value.risk + 1e-12);
  // Larger multipliers never increase the risk of the best response.
  double prev = 2.0;
  for (double lambda : {0.0, 10.0, 100.0, 1e3, 1e4, 1e5}) {
    const double r = best_response(m, lambda).value.risk;
    EXPECT_LE(r, prev + 1e-12);
    prev = r;
  }
}

TEST(Solver, UnconstrainedWhenDeltaIsOne) {
  const auto w = test::world("toy");
  const auto r = run(w, 1.0);
  ASSERT_EQ(r.status, SolveStatus::kOptimal);
  EXPECT_EQ(r.lagrangian.status, LagrangianStatus::kUnconstrained);
  const double t0 = best_response(*r.model, 0.0).value.expected_time_s;
  EXPECT_NEAR(r.policy->info.lp_objective, t0, 1e-9 * t0);
}

/// A sweep re-uses the model, the LP and the Lagrangian's best responses: every delta gets the
/// optimum of its own solve (to 1e-9), CLP still certifies it without pivots, and the sweep
/// makes fewer passes. Cold CLP on the same re-used LP agrees to 1e-6 (the cross-check).
TEST(Solver, SweepEqualsIndependentSolves) {
  const auto w = test::world("isr_paper_short");
  SolveOptions o;
  o.disc = test::disc(*w, 26);
  ModelSolver sweep(w, o);
  int sweep_passes = 0;
  int fresh_passes = 0;
  for (const double delta : {0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.3, 0.04}) {
    const auto a = sweep.solve(delta);
    const auto b = run(w, delta, 26);
    ASSERT_EQ(a.status, SolveStatus::kOptimal) << "delta " << delta;
    ASSERT_EQ(b.status, SolveStatus::kOptimal) << "delta " << delta;
    const double ta = a.policy->info.expected_time_s;
    const double tb = b.policy->info.expected_time_s;
    EXPECT_NEAR(ta, tb, 1e-9 * tb) << "delta " << delta;
    EXPECT_NEAR(a.policy->info.lp_objective, tb, 1e-9 * tb) << "delta " << delta;
    EXPECT_NEAR(a.policy->info.risk, b.policy->info.risk, 1e-9) << "delta " << delta;
    EXPECT_EQ(a.policy->info.lp_iterations, 0) << "delta " << delta;
    sweep_passes += a.lagrangian.iterations;
    fresh_passes += b.lagrangian.iterations;
  }
  EXPECT_LT(sweep_passes, fresh_passes / 2);
  SolveOptions cold_opt = o;
  cold_opt.method = SolveMethod::kCold;
  ModelSolver cold(w, cold_opt);
  for (const double delta : {0.05, 0.2}) {
    const auto c = cold.solve(delta);
    const auto b = run(w, delta, 26);
    ASSERT_EQ(c.status, SolveStatus::kOptimal) << "delta " << delta;
    EXPECT_NEAR(c.policy->info.lp_objective, b.policy->info.lp_objective, 1e-6 * b.policy->info.lp_objective);
  }
}

class ModelMonteCarlo : public ::testing::TestWithParam<double> {};

TEST_P(ModelMonteCarlo, AgreesWithLpWithinThreeSigma) {
  static const auto w = test::world("isr_paper");
  const double delta = GetParam();
  const auto r = run(w, delta);
  ASSERT_EQ(r.status, SolveStatus::kOptimal);
  const int n = 20000;
  const auto mc = model_monte_carlo(*r.model, r.policy->probs, n, 20261212);
  const auto& i = r.policy->info;
  const double risk_sigma = std::sqrt(std::max(i.risk * (1 - i.risk), 1e-12) / n);
  EXPECT_NEAR(mc.failure_rate, i.risk, 3 * risk_sigma) << "delta " << delta;
  EXPECT_NEAR(mc.mean_time_s, i.expected_time_s, 3 * mc.time_se_s + 1e-9) << "delta " << delta;
}

INSTANTIATE_TEST_SUITE_P(IsrPaper, ModelMonteCarlo, ::testing::Values(0.01, 0.1, 0.5));

}  // namespace
}  // namespace rdv::planner
