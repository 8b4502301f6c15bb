// Learning the energy multiplier (rdv/planner/energy_estimate.hpp, docs/solver.md, "Learning the
// energy model"): the conjugate normal update, against posteriors computed by hand, and the model
// built with a known multiplier (energy scaled, time not).
#include <cmath>
#include <filesystem>
#include <memory>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/planner/cmdp.hpp"
#include "rdv/planner/energy_estimate.hpp"
#include "rdv/planner/known_changes.hpp"
#include "rdv/planner/replan.hpp"

namespace rdv::planner {
namespace {

TEST(EnergyEstimate, ThePriorBeforeAnyLeg) {
  const EnergyEstimator e;
  EXPECT_EQ(e.mean(), 1.0);
  EXPECT_DOUBLE_EQ(e.sd(), 0.05);
  EXPECT_EQ(e.legs(), 0);
  EXPECT_DOUBLE_EQ(e.bound(2.0), 1.1);
}

// By hand: prior N(1, 0.05^2): precision 400, weighted sum 400. Legs with c_v = 0.04 and
// sigma_m = 0.03 have s^2 = 0.0016 + 0.0009 = 0.0025, precision 400 each.
//   leg 1, y = 1050 / 1000 = 1.05: precision 800, sum 400 + 420 = 820, mean 1.025, sd 1/sqrt(800)
//   leg 2, y = 2200 / 2000 = 1.10: precision 1200, sum 820 + 440 = 1260, mean 1.05, sd 1/sqrt(1200)
TEST(EnergyEstimate, TheConjugateUpdateGivesThePosteriorComputedByHand) {
  EnergyEstimator e(EnergyPrior{1.0, 0.05, 0.03});
  ASSERT_TRUE(e.observe(1050.0, 1000.0, 0.04));
  EXPECT_NEAR(e.mean(), 1.025, 1e-14);
  EXPECT_NEAR(e.sd(), 1.0 / std::sqrt(800.0), 1e-15);
  EXPECT_NEAR(e.last_ratio(), 1.05, 1e-15);
  ASSERT_TRUE(e.observe(2200.0, 2000.0, 0.04));
  EXPECT_NEAR(e.mean(), 1.05, 1e-14);
  EXPECT_NEAR(e.sd(), 1.0 / std::sqrt(1200.0), 1e-15);
  EXPECT_EQ(e.legs(), 2);
  EXPECT_NEAR(e.bound(1.645), 1.05 + 1.645 / std::sqrt(1200.0), 1e-14);
  e.reset();
  EXPECT_EQ(e.mean(), 1.0);
  EXPECT_EQ(e.legs(), 0);
}

// Unequal noise: leg precision 1 / (0.03^2 + 0) = 1111.1..., a prior of sd 0.1 (precision 100) and
// mean 1: after y = 0.97 the mean is (100 + 1111.11 * 0.97) / 1211.11 = 0.972477064..., i.e.
// (100 * 0.0009 + 0.97) / (100 * 0.0009 + 1) = 1.06 / 1.09.
TEST(EnergyEstimate, ANoisyLegWeighsLessThanAPreciseOne) {
  EnergyEstimator e(EnergyPrior{1.0, 0.1, 0.0});
  ASSERT_TRUE(e.observe(970.0, 1000.0, 0.03));
  EXPECT_NEAR(e.mean(), 1.06 / 1.09, 1e-14);
  EXPECT_NEAR(e.sd(), 1.0 / std::sqrt(100.0 + 1.0 / 0.0009), 1e-15);
  // A best-range leg (c_v 0.074) moves it less than a best-endurance one (0.033).
  EnergyEstimator be, br;
  be.observe(1100.0, 1000.0, 0.033);
  br.observe(1100.0, 1000.0, 0.074);
  EXPECT_GT(be.mean(), br.mean());
  EXPECT_LT(be.sd(), br.sd());
}

TEST(EnergyEstimate, WhatIsNotAnObservationIsIgnored) {
  EnergyEstimator e;
  EXPECT_FALSE(e.observe(100.0, 0.0, 0.03));
  EXPECT_FALSE(e.observe(NAN, 100.0, 0.03));
  EXPECT_FALSE(e.observe(100.0, 100.0, -1.0));
  EXPECT_FALSE(EnergyEstimator(EnergyPrior{1.0, 0.05, 0.0}).observe(100.0, 100.0, 0.0));
  EXPECT_EQ(e.legs(), 0);
  EXPECT_EQ(e.mean(), 1.0);
  EXPECT_THROW(EnergyEstimator(EnergyPrior{1.0, 0.0, 0.01}), InputError);
  EXPECT_THROW(EnergyEstimator(EnergyPrior{-1.0, 0.05, 0.01}), InputError);
  EXPECT_THROW(EnergyEstimator(EnergyPrior{1.0, 0.05, -0.01}), InputError);
}

std::shared_ptr<const common::World> toy() {
  return std::make_shared<const common::World>(
      common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"));
}

// The model with a known multiplier: every column's time is the scenario's, its failure
// probability is never lower (a leg needs more energy), and the factor 1 is the scenario's model
// bit for bit.
TEST(EnergyEstimate, AKnownMultiplierScalesTheModelsEnergyNotItsTime) {
  const auto w = toy();
  const Discretization disc = discretization_of(w->scenario);
  const Cmdp base = build_cmdp(w, disc);
  ModelStart one;
  one.known.energy_factor = 1.0;
  const Cmdp same = build_cmdp(w, disc, one);
  ASSERT_EQ(same.state_count(), base.state_count());
  EXPECT_EQ(same.cost, base.cost);
  EXPECT_EQ(same.p_fail, base.p_fail);
  ModelStart more;
  more.known.energy_factor = 1.2;
  const Cmdp heavy = build_cmdp(w, disc, more);
  // The same start column: its time unchanged, its failure not lower.
  for (int a = 0; a < kNumActions; ++a) {
    EXPECT_EQ(heavy.cost[static_cast<std::size_t>(a)], base.cost[static_cast<std::size_t>(a)]);
    EXPECT_GE(heavy.p_fail[static_cast<std::size_t>(a)], base.p_fail[static_cast<std::size_t>(a)]);
  }
  double fail_base = 0.0, fail_heavy = 0.0;
  for (double f : base.p_fail) fail_base += f;
  for (double f : heavy.p_fail) fail_heavy += f;
  EXPECT_GT(fail_heavy / heavy.p_fail.size(), fail_base / base.p_fail.size());
  EXPECT_EQ(KnownChanges{}.energy_length_m(123.5), 123.5);
  EXPECT_EQ((KnownChanges{1.0, {}, 1.5}.energy_length_m(100.0)), 150.0);
  EXPECT_FALSE((KnownChanges{1.0, {}, 1.5}.empty()));
  EXPECT_EQ((KnownChanges{1.0, {}, 1.5}.from_node(2).energy_factor), 1.5);
}

// `solve --from`'s situation file names the multiplier as a replan record's `known` does.
TEST(EnergyEstimate, ASituationFileMayKnowTheEnergyMultiplier) {
  const auto w = toy();
  EXPECT_EQ(known_changes_from_json(nlohmann::json::parse(R"({"energy_factor": 1.05})"), *w, 0).energy_factor, 1.05);
  EXPECT_EQ(known_changes_from_json(nlohmann::json::object(), *w, 0).energy_factor, 1.0);
  try {
    known_changes_from_json(nlohmann::json::parse(R"({"energy_factor": 3})"), *w, 0);
    ADD_FAILURE() << "3 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "known.energy_factor = 3 is outside [0.5, 2.0] (the UAV's leg energy over the energy model's)");
  }
  EXPECT_THROW(known_changes_from_json(nlohmann::json::parse(R"({"energy_factor": "x"})"), *w, 0), InputError);
}

}  // namespace
}  // namespace rdv::planner
