// Policy extraction and file round trip; the decision service's mapping of live situations.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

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
  // A risk tolerance outside [0, 1] is not a policy's.
  for (const double bad : {1.5, -0.1}) {
    auto k = solved("toy", 0.1)->to_json();
    k["info"]["delta"] = bad;
    write(k.dump());
    try {
      Policy::load(path);
      ADD_FAILURE() << "expected InputError for info.delta = " << bad;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("field info.delta = "));
      EXPECT_THAT(e.what(), HasSubstr("is outside [0, 1]"));
    }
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

/// The indexed UGV match equals a scan of every built UGV state of the epoch (nearest by road
/// distance, lowest g among equals), for live positions on built states, next to them, at
/// nodes and anywhere on the road network.
TEST(DecisionService, UgvMatchEqualsTheScanOfTheEpoch) {
  const auto p = solved("isr_paper_short", 0.1, 26);
  const DecisionService svc(p);
  const auto& w = *p->world;
  const auto& graph = w.graph;
  const int tasks = static_cast<int>(w.scenario.ugv.task_nodes.size());
  auto scan = [&](int k, const common::UgvState& live) {
    const common::ShortestPathTree tree(graph, live.position);
    int best_g = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int g = p->layer_g_begin[static_cast<std::size_t>(k)]; g < p->layer_g_begin[static_cast<std::size_t>(k) + 1]; ++g) {
      const auto& u = p->ugv[static_cast<std::size_t>(g)].ugv;
      if (u.heading_task != live.heading_task) continue;
      const double d = tree.distance_to(u.position);
      if (d < best) {
        best = d;
        best_g = g;
      }
    }
    return std::make_pair(best_g, best);
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  int exact_hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const int k = static_cast<int>(rng() % static_cast<std::uint64_t>(p->legs));
    common::UgvState live;
    const int kind = i % 3;
    if (kind == 0) {  // on (or 0.3 m beside) a built state of this epoch
      const int g0 = p->layer_g_begin[static_cast<std::size_t>(k)];
      const int n = p->layer_g_begin[static_cast<std::size_t>(k) + 1] - g0;
      live = p->ugv[static_cast<std::size_t>(g0 + static_cast<int>(rng() % static_cast<std::uint64_t>(n)))].ugv;
      if (!live.position.at_node() && i % 2)
        live.position.offset_m = std::min(graph.edge_length(live.position.from, live.position.to) - 0.01,
                                          live.position.offset_m + 0.3);
    } else {  // anywhere: a random edge and offset (or its end node), a random heading
      const int a = static_cast<int>(rng() % static_cast<std::uint64_t>(graph.node_count()));
      const auto& arcs = graph.arcs(a);
      if (arcs.empty()) continue;
      const auto& arc = arcs[rng() % arcs.size()];
      live.position = kind == 1 ? common::RoadPosition{a, arc.to, unit(rng) * arc.length_m} : common::RoadPosition::at(a);
      live.heading_task = static_cast<int>(rng() % static_cast<std::uint64_t>(tasks));
    }
    live.position = graph.normalize(live.position);
    const Decision d = svc.decide({k, 0.5 * w.scenario.uav.battery_j, live, 0.5});
    const auto [g, dist] = scan(k, live);
    EXPECT_EQ(d.ugv_g, g) << "k " << k << " case " << i;
    if (g >= 0) {
      EXPECT_EQ(d.ugv_match_m, dist) << "k " << k << " case " << i;
    }
    exact_hits += kind == 0 && dist == 0.0;
    ++checked;
  }
  EXPECT_GT(checked, 2500);
  EXPECT_GT(exact_hits, 300);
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
