// Learning the energy model in the mission core (docs/solver.md, "Learning the energy model"):
// the measured legs, the replan rule, and the properties the issue asks for — with the UAV on its
// model the estimate stays near 1 and the mission near today's; with every leg 4 % heavier the
// estimate finds 1.04 within its credible interval and the failure rate, twice delta without
// learning, comes back under delta.
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/local_mission.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::mission {
namespace {

using nlohmann::json;

struct Solved {
  std::shared_ptr<const common::World> world;
  planner::SolveResult result;
};

const Solved& short_paper() {  // isr_paper_short, delta 0.1: solved once for the whole file
  static const Solved s = [] {
    Solved r;
    r.world = std::make_shared<const common::World>(
        common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "isr_paper_short.json"));
    planner::SolveOptions o;
    o.delta = 0.1;
    o.disc = planner::discretization_of(r.world->scenario);
    r.result = planner::solve(r.world, o);
    return r;
  }();
  return s;
}

ReplanOptions learning(const std::string& mode) {
  ReplanOptions o;
  o.learn = learn_options(mode);
  return o;
}

TEST(LearnEnergy, ThePlannedMultiplierIsTheMeanOrTheCredibleBoundRoundedUp) {
  const LearnOptions mean = learn_options("on");
  const LearnOptions bound = learn_options("conservative");
  EXPECT_TRUE(mean.on);
  EXPECT_EQ(mean.z_plan, 0.0);
  EXPECT_EQ(bound.z_plan, 1.645);
  EXPECT_FALSE(learn_options("off").on);
  EXPECT_THROW(learn_options("maybe"), InputError);
  planner::EnergyEstimator e(planner::EnergyPrior{1.0, 0.05, 0.03});
  // The prior: the mean 1; the bound 1 + 1.645 * 0.05 = 1.08225 -> 1.09.
  EXPECT_EQ(planned_energy_factor(e, mean), 1.0);
  EXPECT_EQ(planned_energy_factor(e, bound), 1.09);
  // After y = 1.05 and 1.10 (c_v 0.04: precision 400 each): mean 1.05, sd 1/sqrt(1200) = 0.028868;
  // the bound 1.05 + 1.645 * 0.028868 = 1.097488 -> 1.10.
  e.observe(1050.0, 1000.0, 0.04);
  e.observe(2200.0, 2000.0, 0.04);
  EXPECT_EQ(planned_energy_factor(e, mean), 1.05);
  EXPECT_EQ(planned_energy_factor(e, bound), 1.1);
  // |1.05 - 1| = 0.05 > 1 sd (0.028868): the estimate rejects 1; replan with 1.05 (or 1.10).
  EXPECT_EQ(energy_replan_factor(e, 1.0, mean), std::optional<double>(1.05));
  EXPECT_EQ(energy_replan_factor(e, 1.0, bound), std::optional<double>(1.1));
  // It does not reject 1.04 (|1.05 - 1.04| = 0.01 < 0.028868), and at 2 sd (0.0577) not even 1.
  EXPECT_FALSE(energy_replan_factor(e, 1.04, mean));
  LearnOptions strict = mean;
  strict.z_trigger = 2.0;
  EXPECT_FALSE(energy_replan_factor(e, 1.0, strict));
  // A rejected plan whose new multiplier is within min_change (0.01) of its own is kept.
  LearnOptions any = mean;
  any.z_trigger = 0.0;
  EXPECT_EQ(energy_replan_factor(e, 1.015, any), std::optional<double>(1.05));
  EXPECT_FALSE(energy_replan_factor(e, 1.045, any));
  // Clamped to [0.5, 2].
  planner::EnergyEstimator far(planner::EnergyPrior{3.0, 0.05, 0.0});
  EXPECT_EQ(planned_energy_factor(far, mean), planner::kMaxEnergyFactor);
  planner::EnergyEstimator low(planner::EnergyPrior{0.2, 0.05, 0.0});
  EXPECT_EQ(planned_energy_factor(low, mean), planner::kMinEnergyFactor);
}

TEST(LearnEnergy, TheMeasuredLegIsTheReportedEnergyDropBesideTheModelsMean) {
  const Solved& s = short_paper();
  const auto& w = *s.world;
  const auto& sc = w.scenario;
  const std::array<common::PowerDistribution, 2> power{common::PowerDistribution(sc.energy, sc.uav.speed_be_mps),
                                                       common::PowerDistribution(sc.energy, sc.uav.speed_br_mps)};
  planner::DecisionEvent fwd;
  fwd.k = 2;
  fwd.energy_j = 150000.0;
  fwd.decision.action = planner::Action::kForwardBr;
  const auto leg = flown_leg(w, power, fwd, 120000.0, nullptr);
  ASSERT_TRUE(leg);
  const double l = common::distance(sc.tour_point(2), sc.tour_point(3));
  EXPECT_EQ(leg->measured_j, 30000.0);
  EXPECT_EQ(leg->length_m, l);
  EXPECT_EQ(leg->speed_mps, sc.uav.speed_br_mps);
  EXPECT_DOUBLE_EQ(leg->predicted_j, power[1].mean_w() * l / sc.uav.speed_br_mps);
  EXPECT_DOUBLE_EQ(leg->model_cv, power[1].sd_w() / power[1].mean_w());
  // Through an announced task point: the leg is a -> X -> a'.
  const common::ExtraTask task{2, {1000.0, 2000.0}, true};
  const auto through = flown_leg(w, power, fwd, 120000.0, &task);
  EXPECT_DOUBLE_EQ(through->length_m, common::distance(sc.tour_point(2), task.xy) + common::distance(task.xy, sc.tour_point(3)));
  // A rendezvous: its return leg p -> a', from a full battery.
  planner::DecisionEvent rdv = fwd;
  rdv.decision.action = planner::Action::kRendezvousBe;
  EXPECT_FALSE(flown_leg(w, power, rdv, 200000.0, nullptr)) << "no point, no leg";
  common::RendezvousPoint rp;
  rp.xy = {500.0, 700.0};
  rdv.decision.rendezvous = rp;
  const auto ret = flown_leg(w, power, rdv, 200000.0, nullptr);
  ASSERT_TRUE(ret);
  EXPECT_EQ(ret->measured_j, sc.uav.battery_j - 200000.0);
  EXPECT_EQ(ret->length_m, common::distance(rp.xy, sc.tour_point(3)));
  EXPECT_DOUBLE_EQ(ret->predicted_j, power[0].mean_w() * ret->length_m / sc.uav.speed_be_mps);
}

std::vector<json> trial_log(const Decider& d, std::uint64_t trial, const std::vector<std::string>& disturbances) {
  std::vector<json> log;
  LocalMissionOptions opt;
  opt.seed = 1;
  opt.trial = trial;
  opt.disturbances = common::parse_disturbances(disturbances);
  opt.log = [&](const json& r) { log.push_back(r); };
  LocalMission m(d, opt);
  m.run();
  return log;
}

// The log's estimates are the estimator fed the log's own legs, and each replan on the estimate
// is built with the bound of the estimate it was made at.
TEST(LearnEnergy, TheLogHoldsEachLegsEstimateAndTheReplansItCaused) {
  const Solved& s = short_paper();
  const ReplanningDecider d(s.result.policy, s.result.model, learning("on"));
  int replans = 0;
  for (std::uint64_t t = 0; t < 6; ++t) {
    planner::EnergyEstimator e;
    for (const json& r : trial_log(d, t, {"uav_energy_bias:1.06"})) {
      if (r.at("kind") == "energy_estimate") {
        ASSERT_TRUE(e.observe(r.at("measured_j"), r.at("predicted_j"), r.at("model_cv")));
        EXPECT_EQ(r.at("mean").get<double>(), e.mean());
        EXPECT_EQ(r.at("sd").get<double>(), e.sd());
        EXPECT_EQ(r.at("legs").get<int>(), e.legs());
      } else if (r.at("kind") == "replan" && r.at("reason") == "energy_estimate") {
        ++replans;
        EXPECT_EQ(r.at("known").at("energy_factor").get<double>(), planned_energy_factor(e, learn_options("on")));
        EXPECT_EQ(r.at("known").at("energy_estimate").at("mean").get<double>(), e.mean());
        // The full-tour policy of the learned multiplier where it goes, else a replan from the state.
        const std::string rule = r.at("budget_rule");
        EXPECT_TRUE(rule == "learned_full_tour" || rule == "risk_to_go") << rule;
        if (rule == "learned_full_tour") EXPECT_EQ(r.at("risk"), r.at("budget"));
      }
    }
  }
  EXPECT_GE(replans, 3) << "a 6 % heavier UAV is found within the tour";
}

struct Batch {
  EvalSummary s;
  std::vector<TrialResult> trials;
};
Batch batch(const Decider& d, int n, const std::vector<std::string>& disturbances) {
  BatchOptions o;
  o.seed = 1;
  o.trials = n;
  o.threads = 2;
  o.disturbances = common::parse_disturbances(disturbances);
  Batch b;
  b.trials = simulate_batch(d, o);
  b.s = summarize(b.trials, EvalMode::kPhysical);
  return b;
}

const Solved& paper() {  // isr_paper, delta 0.1
  static const Solved s = [] {
    Solved r;
    r.world = std::make_shared<const common::World>(
        common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "isr_paper.json"));
    planner::SolveOptions o;
    o.delta = 0.1;
    o.disc = planner::discretization_of(r.world->scenario);
    r.result = planner::solve(r.world, o);
    return r;
  }();
  return s;
}

// Property: on its model the estimate converges near 1, and learning costs at most 1 % of the
// success time (isr_paper, delta 0.1; docs/evaluation.md measures both scenarios at 5000 trials).
TEST(LearnEnergyProperty, OnTheModelTheEstimateStaysNearOneAndTheMissionAsFast) {
  const Solved& s = paper();
  const ReplanningDecider on(s.result.policy, s.result.model, learning("on"));
  const ReplanningDecider off(s.result.policy, s.result.model, learning("off"));
  const Batch a = batch(on, 300, {});
  const Batch b = batch(off, 300, {});
  EXPECT_NEAR(a.s.energy_mean_avg, 1.0, 0.005);
  int inside = 0;
  for (const auto& r : a.trials) inside += std::abs(r.energy_mean - 1.0) <= 1.96 * r.energy_sd;
  EXPECT_GE(inside, 0.9 * 300) << "the 95 % credible interval holds 1 in most trials";
  EXPECT_NEAR(a.s.avg_time_success_s, b.s.avg_time_success_s, 0.01 * b.s.avg_time_success_s)
      << "on " << a.s.avg_time_success_s << " s, failure " << a.s.failure_rate << "; off " << b.s.avg_time_success_s
      << " s, failure " << b.s.failure_rate;
  EXPECT_EQ(b.s.learned_trials, 0);
  EXPECT_EQ(a.s.learned_trials, 300);
}

// Property: with every leg 4 % heavier the estimate finds 1.04 within its credible interval; the
// failure rate, far above delta without learning, falls with it, and with the conservative bound
// it is not above delta (Wilson 95 %).
TEST(LearnEnergyProperty, AFourPercentHeavierUavIsFoundAndTheChanceConstraintHolds) {
  const Solved& s = short_paper();
  const ReplanningDecider on(s.result.policy, s.result.model, learning("on"));
  const ReplanningDecider cons(s.result.policy, s.result.model, learning("conservative"));
  const ReplanningDecider off(s.result.policy, s.result.model, learning("off"));
  const int n = 200;
  const Batch a = batch(on, n, {"uav_energy_bias:1.04"});
  const Batch c = batch(cons, n, {"uav_energy_bias:1.04"});
  const Batch b = batch(off, n, {"uav_energy_bias:1.04"});
  auto said = [](const char* what, const EvalSummary& x) {
    return std::string(what) + " " + std::to_string(x.failure_rate) + " [" + std::to_string(x.failure_rate_ci95.lo) +
           ", " + std::to_string(x.failure_rate_ci95.hi) + "], time " + std::to_string(x.avg_time_success_s);
  };
  const std::string all = said("off", b.s) + "; on " + said("", a.s) + "; conservative " + said("", c.s);
  EXPECT_NEAR(a.s.energy_mean_avg, 1.04, 0.005) << all;
  int inside = 0;
  for (const auto& r : a.trials) inside += std::abs(r.energy_mean - 1.04) <= 1.96 * r.energy_sd;
  EXPECT_GE(inside, 0.9 * n) << "the 95 % credible interval holds 1.04 in most trials";
  EXPECT_GT(a.s.learning_replans, 0);
  EXPECT_GT(b.s.failure_rate_ci95.lo, 0.1) << "without learning the bias breaks the chance constraint: " << all;
  EXPECT_LT(a.s.failure_rate_ci95.hi, b.s.failure_rate_ci95.lo) << "learning lowers the failure rate: " << all;
  EXPECT_LE(c.s.failure_rate_ci95.lo, 0.1) << "the conservative bound keeps delta: " << all;
}

}  // namespace
}  // namespace rdv::mission
