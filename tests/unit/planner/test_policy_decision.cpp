// Policy extraction and file round trip; the decision service's mapping of live situations.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "rdv/common/error.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/planner/decision.hpp"
#include "rdv/planner/solve.hpp"
#include "test_support.hpp"

namespace rdv::planner {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<const Policy> solved(const char* name, double delta, int levels = 0) {
  const auto w = test::world(name);
  SolveOptions o;
  o.delta = delta;
  o.disc = test::disc(*w, levels);
  auto r = solve(w, o);
  EXPECT_EQ(r.status, SolveStatus::kOptimal);
  return r.policy;
}

TEST(Policy, ProbabilitiesSumToOneAndUnoccupiedStatesTakeTheMinRiskAction) {
  const auto p = solved("isr_paper_short", 0.1, 26);
  int occupied = 0;
  int randomized = 0;
  for (int s = 0; s < p->state_count(); ++s) {
    const auto& q = p->probs[static_cast<std::size_t>(s)];
    double sum = 0.0;
    int support = 0;
    for (double x : q) {
      EXPECT_GE(x, 0.0);
      sum += x;
      support += x > 0.0;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    if (p->occupied[static_cast<std::size_t>(s)]) {
      ++occupied;
      randomized += support > 1;
    } else {
      EXPECT_EQ(q[p->min_risk_action[static_cast<std::size_t>(s)]], 1.0);
    }
  }
  EXPECT_GT(occupied, 0);
  EXPECT_LT(occupied, p->state_count());
  EXPECT_LE(randomized, 2);  // an LP vertex randomizes in at most one state (plus numerical ties)
}

TEST(Policy, SaveLoadRoundTrip) {
  const auto p = solved("toy", 0.1);
  const auto path = std::filesystem::temp_directory_path() / ("rdv_policy_test_" + std::to_string(::getpid()) + ".json");
  p->save(path);
  const Policy q = Policy::load(path);
  std::filesystem::remove(path);
  EXPECT_EQ(q.world->scenario.hash, p->world->scenario.hash);
  EXPECT_EQ(q.state_count(), p->state_count());
  EXPECT_EQ(q.ugv.size(), p->ugv.size());
  EXPECT_EQ(q.info.delta, p->info.delta);
  EXPECT_EQ(q.info.expected_time_s, p->info.expected_time_s);
  EXPECT_EQ(q.info.risk, p->info.risk);
  EXPECT_EQ(q.info.solver, p->info.solver);
  for (int s = 0; s < p->state_count(); ++s) {
    EXPECT_EQ(q.probs[static_cast<std::size_t>(s)], p->probs[static_cast<std::size_t>(s)]);
    EXPECT_EQ(q.min_risk_action[static_cast<std::size_t>(s)], p->min_risk_action[static_cast<std::size_t>(s)]);
  }
}

TEST(Policy, LoadRejectsBrokenFiles) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto path = dir / ("rdv_policy_bad_" + std::to_string(::getpid()) + ".json");
  auto write = [&](const std::string& text) {
    std::ofstream(path) << text;
  };
  write("{not json");
  EXPECT_THROW(Policy::load(path), InputError);
  write(R"({"format": "something-else"})");
  EXPECT_THROW(Policy::load(path), InputError);
  // A tampered scenario no longer matches its recorded hash.
  auto j = solved("toy", 0.1)->to_json();
  j["scenario"]["recharge_s"] = 10.0;
  write(j.dump());
  try {
    Policy::load(path);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenario_hash"));
  }
  std::filesystem::remove(path);
  EXPECT_THROW(Policy::load(dir / "rdv_no_such_policy.json"), InputError);
}

TEST(DecisionService, OnModelSituationUsesThePolicyRow) {
  const auto p = solved("isr_paper_short", 0.1, 26);
  const DecisionService svc(p);
  const auto& w = *p->world;
  Situation s{0, w.scenario.uav.battery_j, w.ugv_start(), 0.5};
  const Decision d = svc.decide(s);
  EXPECT_FALSE(d.off_model);
  EXPECT_EQ(d.state, 0);
  EXPECT_EQ(d.ugv_g, 0);
  EXPECT_EQ(d.battery_level, p->battery.levels - 1);
  EXPECT_EQ(d.probabilities, p->probs[0]);
  EXPECT_DOUBLE_EQ(d.ugv_match_m, 0.0);
}

TEST(DecisionService, InverseCdfInTheFixedActionOrder) {
  const auto p = solved("toy", 0.1);
  auto pol = std::make_shared<Policy>(*p);
  pol->probs[0] = {0.25, 0.0, 0.5, 0.25};
  const DecisionService svc(pol);
  const auto& w = *p->world;
  auto at = [&](double u) { return svc.decide({0, w.scenario.uav.battery_j, w.ugv_start(), u}).action; };
  EXPECT_EQ(at(0.0), Action::kForwardBe);
  EXPECT_EQ(at(0.2499), Action::kForwardBe);
  EXPECT_EQ(at(0.25), Action::kRendezvousBe);
  EXPECT_EQ(at(0.7499), Action::kRendezvousBe);
  EXPECT_EQ(at(0.75), Action::kRendezvousBr);
  EXPECT_EQ(at(0.999999), Action::kRendezvousBr);
}

TEST(DecisionService, RendezvousComesFromTheLivePositions) {
  const auto p = solved("toy", 0.1);
  auto pol = std::make_shared<Policy>(*p);
  pol->probs[0] = {0.0, 0.0, 0.0, 1.0};
  const DecisionService svc(pol);
  const auto& w = *p->world;
  // The UGV is live 300 m into edge n0-n1: not where the model put it.
  const common::UgvState live{{0, 1, 300.0}, 1};
  const Decision d = svc.decide({0, w.scenario.uav.battery_j, live, 0.3});
  ASSERT_EQ(d.action, Action::kRendezvousBr);
  ASSERT_TRUE(d.rendezvous.has_value());
  const auto expect = common::solve_rendezvous(w.graph, w.scenario.tour_point(0), w.scenario.tour_point(1), live.position,
                                               w.scenario.uav.speed_br_mps, w.scenario.ugv.speed_mps);
  EXPECT_EQ(d.rendezvous->node, expect.node);
  EXPECT_DOUBLE_EQ(d.rendezvous->meet_after_s, expect.meet_after_s);
  EXPECT_EQ(d.rendezvous->ugv_path, expect.ugv_path);
  EXPECT_NEAR(d.ugv_match_m, 300.0, 1e-9);
}

TEST(DecisionService, UnbuiltStateIsAnsweredOffModel) {
  const auto p = solved("isr_paper_short", 0.1, 26);
  const DecisionService svc(p);
  const auto& w = *p->world;
  // At k = 3 the UAV cannot have a full battery under the model unless it just recharged; a
  // tiny energy is never built: the answer is flagged off-model and still an action.
  const Decision low = svc.decide({3, 1.0, w.patrol.advance(w.ugv_start(), 2000.0), 0.1});
  EXPECT_TRUE(low.off_model);
  EXPECT_EQ(low.action, Action::kRendezvousBe);
  // A heading the model never saw at k = 1 has no built UGV state: off-model, BE rendezvous.
  common::UgvState odd = w.ugv_start();
  odd.heading_task = 2;
  const Decision d = svc.decide({1, w.scenario.uav.battery_j, odd, 0.1});
  EXPECT_TRUE(d.off_model);
  EXPECT_EQ(d.ugv_g, -1);
  EXPECT_EQ(d.action, Action::kRendezvousBe);
  ASSERT_TRUE(d.rendezvous.has_value());
}

TEST(DecisionService, RejectsOutOfRangeSituations) {
  const auto p = solved("toy", 0.1);
  const DecisionService svc(p);
  const auto& w = *p->world;
  EXPECT_THROW(svc.decide({-1, 1000.0, w.ugv_start(), 0.1}), InputError);
  EXPECT_THROW(svc.decide({p->legs, 1000.0, w.ugv_start(), 0.1}), InputError);
  EXPECT_THROW(svc.decide({0, std::nan(""), w.ugv_start(), 0.1}), InputError);
  EXPECT_THROW(svc.decide({0, 1000.0, w.ugv_start(), 1.0}), InputError);
  common::UgvState bad = w.ugv_start();
  bad.heading_task = 7;
  EXPECT_THROW(svc.decide({0, 1000.0, bad, 0.1}), InputError);
  EXPECT_THROW(svc.decide({0, 1000.0, {{0, 1, 5000.0}, 0}, 0.1}), InputError);  // beyond the edge
}

TEST(DecisionService, SituationJsonErrorsNameTheField) {
  const auto p = solved("toy", 0.1);
  const auto& w = *p->world;
  auto err = [&](const char* text) {
    try {
      (void)situation_from_json(nlohmann::json::parse(text), w);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(err(R"({"energy_j": 1, "ugv": {}})"), HasSubstr("k"));
  EXPECT_THAT(err(R"({"k": 0, "energy_j": "x", "ugv": {}})"), HasSubstr("energy_j"));
  EXPECT_THAT(err(R"({"k": 0, "energy_j": 1, "ugv": {"edge": ["n0", "zz"], "offset_m": 0, "heading_task": 0}})"),
              HasSubstr("unknown road node \"zz\""));
  EXPECT_THAT(err(R"({"k": 0, "energy_j": 1, "ugv": {"edge": ["n0", "n1"], "heading_task": 0}})"), HasSubstr("offset_m"));
  EXPECT_THAT(err(R"([1, 2])"), HasSubstr("object"));
}

}  // namespace
}  // namespace rdv::planner
