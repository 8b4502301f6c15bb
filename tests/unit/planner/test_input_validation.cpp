// Input validation behind the parser (docs/input_validation.md): the LP coefficient check, the
// model-size guard, the decide line handler, the policy loader, delta at the edges.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/planner/decide_stream.hpp"
#include "rdv/planner/lp_checks.hpp"
#include "rdv/planner/model_size.hpp"
#include "rdv/planner/risk_bound.hpp"
#include "rdv/planner/solve.hpp"
#include "test_support.hpp"

namespace rdv::planner {
namespace {

using nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const rdv::Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LpCoefficients, ValidModelPasses) {
  const auto w = test::world("toy");
  EXPECT_NO_THROW(check_lp_coefficients(build_cmdp(w, test::disc(*w))));
}

TEST(LpCoefficients, HugeCostIsAClearErrorNotAnAbort) {
  const auto w = test::world("toy");
  Cmdp m = build_cmdp(w, test::disc(*w));
  m.cost[6] = 1e30;  // state 1, rendezvous_be: what recharge_s = 1e300 made before the ranges
  const std::string e = error_of([&] { check_lp_coefficients(m); });
  EXPECT_NE(e.find("the LP cannot be given to CLP: the duration [s] 1e+30 of action rendezvous_be at tour point k = 1"),
            std::string::npos)
      << e;
  m.cost[6] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_of([&] { check_lp_coefficients(m); }).find("outside [0, 1e15] s"), std::string::npos);
}

TEST(LpCoefficients, ProbabilitiesOutsideTheUnitIntervalAreRejected) {
  const auto w = test::world("toy");
  Cmdp m = build_cmdp(w, test::disc(*w));
  m.p_fail[0] = 1.5;
  EXPECT_NE(error_of([&] { check_lp_coefficients(m); }).find("the failure probability 1.5"), std::string::npos);
  m.p_fail[0] = 0.0;
  // Column 0's leg kernel, corrupted: its largest term now gives a successor probability 1.5.
  auto& k = m.kernels[static_cast<std::size_t>(m.col_kernel[0])];
  *std::max_element(k.p.begin(), k.p.end()) = 1.5;
  EXPECT_NE(error_of([&] { check_lp_coefficients(m); }).find("a transition probability 1.5"), std::string::npos);
}

TEST(ModelSize, ExactForSmallGridsAndCloseForLargeOnes) {
  const auto w = test::world("toy");
  const auto small = estimate_model_size(w, test::disc(*w, 21));
  const Cmdp m21 = build_cmdp(w, test::disc(*w, 21));
  EXPECT_TRUE(small.exact);
  EXPECT_EQ(small.states, m21.state_count());
  EXPECT_EQ(small.transitions, static_cast<double>(m21.transition_count()));
  // Extrapolated from the 41 and 61 level pilots: within 25 % of the model built at 121 levels.
  const auto big = estimate_model_size(w, test::disc(*w, 121));
  const Cmdp m121 = build_cmdp(w, test::disc(*w, 121));
  EXPECT_FALSE(big.exact);
  EXPECT_NEAR(big.states / m121.state_count(), 1.0, 0.25);
  EXPECT_NEAR(big.transitions / static_cast<double>(m121.transition_count()), 1.0, 0.25);
}

TEST(ModelSize, GuardStopsBeforeAllocating) {
  const auto w = test::world("isr_paper");
  SolveOptions opt;
  opt.disc = test::disc(*w, 100000);
  opt.max_memory_bytes = 4ULL << 30;
  const std::string e = error_of([&] { (void)solve(w, opt); });
  EXPECT_EQ(e.rfind("model too large: 100000 battery levels give an estimated ", 0), 0u) << e;
  EXPECT_NE(e.find("above --max-memory 4.00 GiB; use fewer --battery-levels"), std::string::npos) << e;
}

// The time estimate (docs/input_validation.md, "Time estimate"): its arithmetic on given work,
// not a timed test.
TEST(SolveTime, PhasesAddUpAndScaleWithTheirWork) {
  SolveWork w;
  w.states = 265582;
  w.ugv_states = 42;
  w.columns = 1062328;
  w.transitions = 1.42e9;
  w.rows = 303708;
  w.held_nonzeros = 1.97e8;
  w.passes = 17.94;
  w.clp = false;  // the basis is above CLP's limit: the dual bound certifies
  const SolveTime t = solve_seconds(w);
  EXPECT_EQ(t.clp_s, 0.0);
  EXPECT_DOUBLE_EQ(t.total_s, t.build_s + t.lagrangian_s + t.clp_s);
  // toy at 30 001 levels, the work its pilots give: 50.9 s (measured 52.1 s).
  EXPECT_NEAR(t.total_s, 50.9, 0.1);
  SolveWork w2 = w;
  w2.passes *= 2.0;
  EXPECT_DOUBLE_EQ(solve_seconds(w2).lagrangian_s, 2.0 * t.lagrangian_s);
  EXPECT_DOUBLE_EQ(solve_seconds(w2).build_s, t.build_s);
  w2 = w;
  w2.clp = true;
  EXPECT_GT(solve_seconds(w2).clp_s, 0.0);
  // Monotone in every count.
  for (double SolveWork::*f : {&SolveWork::states, &SolveWork::ugv_states, &SolveWork::columns,
                               &SolveWork::transitions, &SolveWork::held_nonzeros, &SolveWork::passes}) {
    SolveWork more = w2;
    more.*f *= 1.5;
    EXPECT_GE(solve_seconds(more).total_s, solve_seconds(w2).total_s);
  }
  EXPECT_DOUBLE_EQ(extrapolate_passes(13, 61, 61), 13.0);
  EXPECT_DOUBLE_EQ(extrapolate_passes(13, 61, 30), 13.0);
  EXPECT_DOUBLE_EQ(extrapolate_passes(13, 61, 244), 15.0);  // one pass per doubling
}

TEST(SolveTime, EstimateGrowsWithTheGrid) {
  const auto w = test::world("toy");
  double last = 0.0;
  for (const int levels : {41, 121, 481, 1921}) {
    const auto e = estimate_model_size(w, test::disc(*w, levels));
    EXPECT_GT(e.time.total_s, last) << levels;
    EXPECT_GT(e.work.passes, 0.0);
    last = e.time.total_s;
  }
}

TEST(SolveTime, MaxTimeStopsBeforeBuilding) {
  const auto w = test::world("toy");
  SolveOptions opt;
  opt.disc = test::disc(*w, 100000);
  opt.max_time_s = 60.0;
  const std::string e = error_of([&] { (void)solve(w, opt); });
  EXPECT_EQ(e.rfind("solve too long: 100000 battery levels give an estimated ", 0), 0u) << e;
  EXPECT_NE(e.find("above --max-time 60 s; use fewer --battery-levels, or raise --max-time"), std::string::npos) << e;
  ModelSizeEstimate est;
  est.time.total_s = 100.0;
  EXPECT_NO_THROW(check_solve_time(est, 0.0));  // no limit
  EXPECT_NO_THROW(check_solve_time(est, 100.0));
  EXPECT_THROW(check_solve_time(est, 99.0), SolveTooLong);
  EXPECT_EQ(format_seconds(45.0), "45 s");
  EXPECT_EQ(format_seconds(612.0), "10.2 min");
  EXPECT_EQ(format_seconds(9000.0), "2.5 h");
}

/// Records the phases a core reports.
struct Recorder : common::Progress {
  std::mutex mu;
  std::vector<std::string> phases;
  std::vector<double> finals;  ///< per phase begun, the count its predecessor ended at
  double done = 0.0;
  void begin(std::string_view p, double, std::string_view) override {
    std::lock_guard l(mu);
    phases.emplace_back(p);
    finals.push_back(done);
    done = 0.0;
  }
  void set(double d) override {
    std::lock_guard l(mu);
    done = d;
  }
  void add(double n) override {
    std::lock_guard l(mu);
    done += n;
  }
  void end() override {}
};

TEST(SolveProgress, TheSolveReportsItsPhasesAndTheSameResult) {
  const auto w = test::world("toy");
  SolveOptions opt;
  opt.disc = test::disc(*w, 301);
  Recorder rec;
  opt.progress = &rec;
  opt.progress_passes = 12;
  const auto with = solve(w, opt);
  opt.progress = nullptr;
  const auto without = solve(w, opt);
  // (The mixing state's bisection is a phase of its own when the two policies differ in more
  // than one state; not on this grid.)
  const std::vector<std::string> expected{"model", "lagrangian", "CLP certificate", "pricing round 1"};
  EXPECT_EQ(rec.phases, expected);
  EXPECT_EQ(with.policy->info.expected_time_s, without.policy->info.expected_time_s);
  EXPECT_EQ(with.policy->info.risk, without.policy->info.risk);
  EXPECT_EQ(with.policy->probs, without.policy->probs);
  ASSERT_EQ(rec.finals.size(), expected.size());
  EXPECT_EQ(rec.finals[1], with.model->state_count());  // the model counted its states
  // Each best-response pass adds 1 (split over its epochs): the passes the solve reports.
  EXPECT_NEAR(rec.finals[2], with.lagrangian.iterations, 1e-9);
}

TEST(ModelSize, MemorySizes) {
  EXPECT_EQ(parse_memory_size("8G"), 8ULL << 30);
  EXPECT_EQ(parse_memory_size("512M"), 512ULL << 20);
  EXPECT_EQ(parse_memory_size("2.5GiB"), static_cast<std::uint64_t>(2.5 * (1ULL << 30)));
  EXPECT_THROW(parse_memory_size("12X"), InputError);
  EXPECT_THROW(parse_memory_size("nan"), InputError);
  EXPECT_THROW(parse_memory_size("-1G"), InputError);
  EXPECT_GT(default_max_memory_bytes(), 0u);
}

class DecideLine : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto w = test::world("toy");
    SolveOptions opt;
    opt.disc = test::disc(*w);
    policy_ = solve(w, opt).policy;
    service_ = std::make_unique<DecisionService>(policy_);
  }
  static json answer(std::string_view line) { return json::parse(decide_line(*service_, *policy_, line, 7)); }
  static std::string error(std::string_view line) {
    const json j = answer(line);
    return j.contains("error") ? j["error"].get<std::string>() : "(answered: " + j.dump() + ")";
  }
  static inline std::shared_ptr<const Policy> policy_;
  static inline std::unique_ptr<DecisionService> service_;
};

TEST_F(DecideLine, EveryBadLineIsAnsweredWithItsReason) {
  const std::string ugv = R"("ugv": {"edge": ["n0", "n1"], "offset_m": 120.5, "heading_task": 1})";
  EXPECT_TRUE(answer(R"({"k": 1, "energy_j": 30000.0, )" + ugv + "}").contains("action"));
  EXPECT_EQ(error(R"({"k": 4294967297, "energy_j": 1.0, )" + ugv + "}"), "line 7: k = 4294967297 is outside [0, 3]");
  EXPECT_EQ(error(R"({"k": 2147483648, "energy_j": 1.0, )" + ugv + "}"), "line 7: k = 2147483648 is outside [0, 3]");
  EXPECT_EQ(error(R"({"k": -1, "energy_j": 1.0, )" + ugv + "}"), "line 7: k = -1 is outside [0, 3]");
  EXPECT_EQ(error(R"({"k": 1, "energy_j": 1.0, "ugv": {"edge": ["n0", "n1"], "offset_m": 1, "heading_task": 4294967297}})"),
            "line 7: ugv.heading_task = 4294967297 is outside [0, 1]");
  EXPECT_EQ(error(R"({"k": 1, "energy_j": -0.5, )" + ugv + "}"),
            "line 7: energy_j = -0.5 J is outside [0, 60000.0] J (a measured energy cannot be negative or above the "
            "battery's capacity)");
  EXPECT_EQ(error(R"({"k": 1, "energy_j": 60001, )" + ugv + "}").rfind("line 7: energy_j = 60001 J is outside [0, 60000.0] J", 0), 0u);
  EXPECT_EQ(error(R"({"k": 1, "energy_j": 1.0, "ugv": {"edge": ["n0", "n3"], "offset_m": 1, "heading_task": 1}})"),
            "line 7: ugv.edge: no road joins \"n0\" and \"n3\"");
  EXPECT_EQ(error(R"({"k": 1, "energy_j": 1.0, "u": 1.0, )" + ugv + "}"), "line 7: u = 1.0 is outside [0, 1)");
  EXPECT_EQ(error(R"({"k": 1, "energy_j": 1e400, )" + ugv + "}").rfind("line 7: number out of range: ", 0), 0u);
  EXPECT_EQ(error("{\"k\": 1, \"energy_j\": 1.0, \"note\": \"\xff\xfe\"}").rfind("line 7: invalid JSON: ", 0), 0u);
  EXPECT_EQ(error("[1, 2]"), "line 7: a situation must be a JSON object");
  EXPECT_EQ(decide_line(*service_, *policy_, "  \t\r", 3), "");
}

TEST(PolicyLoader, TypeAndRangeErrorsAreInputErrors) {
  const auto w = test::world("toy");
  SolveOptions opt;
  opt.disc = test::disc(*w);
  const json good = solve(w, opt).policy->to_json();
  json j = good;
  j["info"]["lambda"] = nullptr;  // what a delta = 0 solve used to write
  EXPECT_NE(error_of([&] { (void)Policy::from_json(j); }).find("policy file: "), std::string::npos);
  j = good;
  j["discretization"]["battery_levels"] = 4294967317LL;  // would wrap to 21
  EXPECT_EQ(error_of([&] { (void)Policy::from_json(j); }),
            "policy file: discretization.battery_levels = 4294967317 is outside [2, 100000]");
  j = good;
  j["states"][0][0] = 4294967296LL;  // would wrap to g = 0
  EXPECT_EQ(error_of([&] { (void)Policy::from_json(j); }), "policy file: states[0]: g = 4294967296 is outside [0, " +
                                                               std::to_string(j["ugv_states"].size() - 1) + "]");
}

TEST(DeltaEdges, ToyDeltaZeroIsInfeasibleWithItsSmallestRisk) {
  const auto w = test::world("toy");
  SolveOptions opt;
  opt.delta = 0.0;
  opt.disc = test::disc(*w);
  const auto r = solve(w, opt);
  ASSERT_EQ(r.status, SolveStatus::kInfeasible);
  EXPECT_GT(r.policy->info.min_risk, 0.0);
  EXPECT_EQ(r.policy->info.min_risk, r.lagrangian.min_risk.value.risk);
  EXPECT_TRUE(std::isfinite(r.policy->info.lambda));
}

TEST(DeltaEdges, DeltaAtTheSmallestRiskGivesAPolicyWithinDelta) {
  const auto w = test::world("toy");
  SolveOptions opt;
  opt.disc = test::disc(*w);
  opt.delta = 0.0;
  const double min_risk = solve(w, opt).policy->info.min_risk;
  for (const double delta : {min_risk, min_risk * (1 + 1e-9), min_risk * 1.5, 1e-6}) {
    SCOPED_TRACE(delta);
    opt.delta = delta;
    const auto r = solve(w, opt);
    ASSERT_EQ(r.status, SolveStatus::kOptimal);
    EXPECT_LE(r.policy->info.risk, delta);  // exactly as computed, no tolerance
    EXPECT_TRUE(std::isfinite(r.policy->info.lambda));
    EXPECT_GE(r.policy->info.expected_time_s, r.policy->info.lagrangian_lower_bound * (1 - 1e-9));
    EXPECT_NO_THROW((void)Policy::from_json(json::parse(r.policy->to_json().dump())));
  }
}

// A pure policy whose risk is delta to rounding (delta computed by another pass, an ulp below
// the forward pass's risk): the excess is shifted from its single-action states to their
// min-risk action, at the policy's value to 1e-9, not given up for the min-risk policy (which
// took 1323.6 s for 868.4 s on a toy fleet's pair).
TEST(DeltaEdges, APurePolicyAnUlpAboveDeltaKeepsItsValue) {
  const auto w = test::world("toy");
  SolveOptions opt;
  opt.disc = test::disc(*w);
  opt.delta = 1.0;  // unconstrained: the fastest policy
  const auto r = solve(w, opt);
  ASSERT_EQ(r.status, SolveStatus::kOptimal);
  StochasticPolicy probs = r.policy->probs;
  const PolicyValue pure = evaluate(*r.model, probs);
  ASSERT_GT(pure.risk, 0.0);
  for (const auto& row : probs) {  // it is pure
    int used = 0;
    for (double p : row) used += p > 0.0;
    ASSERT_EQ(used, 1);
  }
  const double delta = std::nextafter(pure.risk, 0.0);
  const PolicyValue v = enforce_risk_bound(*r.model, delta, probs, r.policy->min_risk_action);
  EXPECT_LE(v.risk, delta);
  EXPECT_NEAR(v.expected_time_s, pure.expected_time_s, 1e-9 * pure.expected_time_s);
  const PolicyValue min_risk = evaluate(*r.model, r.policy->min_risk_action);
  EXPECT_GT(min_risk.expected_time_s, pure.expected_time_s * (1 + 1e-6)) << "the test would not tell the two apart";
}

}  // namespace
}  // namespace rdv::planner
