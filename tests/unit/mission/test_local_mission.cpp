// The bus-composed mission (rdv::mission::LocalMission: MissionPlanner + the UAV and UGV
// executors over the in-process SyncBus) against the simulator's rules written out once more,
// independently, as the trial loop the simulator used before it ran the mission cores
// (docs/simulation.md): same decisions, legs, rendezvous points, outcome, and times and
// distances to 1e-9 (relative), on many seeds, for the CMDP policy and a greedy baseline.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/mission/local_mission.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using nlohmann::json;
using planner::Action;

std::shared_ptr<const common::World> load_world(const std::string& name) {
  return std::make_shared<const common::World>(
      common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / (name + ".json")));
}

std::shared_ptr<const planner::Policy> policy_for(const std::shared_ptr<const common::World>& w) {
  planner::SolveOptions opt;
  opt.delta = 0.1;
  opt.disc = planner::discretization_of(w->scenario);
  auto r = planner::solve(w, opt);
  if (r.status != planner::SolveStatus::kOptimal) throw std::runtime_error("solve failed");
  return r.policy;
}

/// The rules of docs/simulation.md as one loop over the tour (leg by leg, the UGV advanced by
/// each leg's duration): the reference the mission cores must reproduce.
TrialResult reference_trial(const Decider& decider, std::uint64_t seed, std::uint64_t trial) {
  const common::World& w = decider.world();
  const common::Scenario& sc = w.scenario;
  TrialResult r;
  r.trial = trial;
  double time = 0.0;
  double energy = sc.uav.battery_j;
  common::UgvState ugv = w.ugv_start();
  std::uint64_t j = 0;
  auto fly = [&](const common::Vec2& from, const common::Vec2& to, double v, double e_before, DecisionEvent& ev) {
    const common::LegFlight f = common::fly_leg(sc.energy, from, to, v, e_before, common::leg_draw(sc.energy, seed, trial, j));
    ev.legs.push_back({static_cast<int>(j++), f});
    r.distance_m += f.flown_m;
    return f;
  };
  for (int k = 0; k < sc.legs(); ++k) {
    DecisionEvent ev;
    ev.k = k;
    ev.time_s = time;
    ev.energy_j = energy;
    ev.ugv = ugv;
    ev.u = common::decision_uniform(seed, trial, k);
    ev.level_u = common::level_uniform(seed, trial, k);
    ev.decision = decider.decide({k, energy, ugv, ev.u, ev.level_u});
    const auto& d = ev.decision;
    ++r.decisions;
    if (d.off_model) ++r.off_model;
    r.ugv_match_sum_m += d.ugv_match_m;
    const double v = common::uav_speed(sc, planner::is_best_range(d.action));
    bool depleted = false;
    if (!planner::is_rendezvous(d.action)) {
      const auto f = fly(sc.tour_point(k), sc.tour_point(k + 1), v, energy, ev);
      depleted = f.depleted;
      time += depleted ? f.flown_s : f.duration_s;
      if (!depleted) {
        energy = f.energy_after_j;
        ugv = w.patrol.advance(ugv, f.duration_s);
      }
    } else {
      ++r.rendezvous_count;
      const auto& rp = *d.rendezvous;
      ev.detour = common::plan_detour(w, ugv, rp);
      const auto f1 = fly(sc.tour_point(k), rp.xy, v, energy, ev);
      if (f1.depleted) {
        time += f1.flown_s;
        depleted = true;
      } else {
        const double depart = time + ev.detour->depart_s;
        const auto f2 = fly(rp.xy, sc.tour_point(k + 1), v, sc.uav.battery_j, ev);
        depleted = f2.depleted;
        time = depart + (depleted ? f2.flown_s : f2.duration_s);
        if (!depleted) {
          energy = f2.energy_after_j;
          ugv = w.patrol.advance(ev.detour->after, f2.duration_s);
        }
      }
    }
    ev.end_time_s = time;
    r.events.push_back(std::move(ev));
    if (depleted) {
      r.outcome = TrialOutcome::kUavDepleted;
      r.depleted_at_k = k;
      r.total_time_s = time;
      return r;
    }
  }
  r.total_time_s = time;
  r.final_energy_j = energy;
  return r;
}

void expect_near_rel(double a, double b, const std::string& what) {
  EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))) << what;
}

/// Decision by decision: same situation (to rounding), same decision, same legs.
void expect_same_trial(const TrialResult& got, const TrialResult& ref, const std::string& label) {
  ASSERT_EQ(got.outcome, ref.outcome) << label;
  ASSERT_EQ(got.events.size(), ref.events.size()) << label;
  EXPECT_EQ(got.decisions, ref.decisions) << label;
  EXPECT_EQ(got.rendezvous_count, ref.rendezvous_count) << label;
  EXPECT_EQ(got.off_model, ref.off_model) << label;
  EXPECT_EQ(got.depleted_at_k, ref.depleted_at_k) << label;
  expect_near_rel(got.total_time_s, ref.total_time_s, label + " total time");
  expect_near_rel(got.distance_m, ref.distance_m, label + " distance");
  expect_near_rel(got.final_energy_j, ref.final_energy_j, label + " final energy");
  for (std::size_t i = 0; i < ref.events.size(); ++i) {
    const auto& g = got.events[i];
    const auto& e = ref.events[i];
    const std::string at = label + " k=" + std::to_string(e.k);
    EXPECT_EQ(g.k, e.k) << at;
    EXPECT_EQ(g.u, e.u) << at;
    EXPECT_EQ(g.level_u, e.level_u) << at;
    expect_near_rel(g.time_s, e.time_s, at + " time");
    expect_near_rel(g.end_time_s, e.end_time_s, at + " end time");
    expect_near_rel(g.energy_j, e.energy_j, at + " energy");
    EXPECT_EQ(g.ugv.position.from, e.ugv.position.from) << at;
    EXPECT_EQ(g.ugv.position.to, e.ugv.position.to) << at;
    EXPECT_NEAR(g.ugv.position.offset_m, e.ugv.position.offset_m, 1e-6) << at;
    EXPECT_EQ(g.ugv.heading_task, e.ugv.heading_task) << at;
    EXPECT_EQ(g.decision.action, e.decision.action) << at;
    EXPECT_EQ(g.decision.state, e.decision.state) << at;
    EXPECT_EQ(g.decision.battery_level, e.decision.battery_level) << at;
    EXPECT_EQ(g.decision.rendezvous.has_value(), e.decision.rendezvous.has_value()) << at;
    if (g.decision.rendezvous && e.decision.rendezvous) {
      EXPECT_EQ(g.decision.rendezvous->node, e.decision.rendezvous->node) << at;
      EXPECT_EQ(g.decision.rendezvous->ugv_path, e.decision.rendezvous->ugv_path) << at;
      ASSERT_TRUE(g.detour.has_value()) << at;
      expect_near_rel(g.detour->depart_s, e.detour->depart_s, at + " departure");
    }
    ASSERT_EQ(g.legs.size(), e.legs.size()) << at;
    for (std::size_t l = 0; l < e.legs.size(); ++l) {
      EXPECT_EQ(g.legs[l].j, e.legs[l].j) << at;
      EXPECT_EQ(g.legs[l].flight.depleted, e.legs[l].flight.depleted) << at;
      expect_near_rel(g.legs[l].flight.energy_j, e.legs[l].flight.energy_j, at + " leg energy");
      expect_near_rel(g.legs[l].flight.energy_before_j, e.legs[l].flight.energy_before_j, at + " energy before");
      expect_near_rel(g.legs[l].flight.flown_m, e.legs[l].flight.flown_m, at + " flown");
    }
  }
}

TEST(LocalMission, EqualsTheSimulatorRulesOnManySeeds) {
  int rendezvous = 0;
  int depleted = 0;
  int trials = 0;
  for (const char* name : {"toy", "isr_paper_short"}) {
    const auto world = load_world(name);
    const CmdpDecider cmdp(policy_for(world));
    const GreedyDecider greedy(world, 0.45);
    for (const Decider* d : {static_cast<const Decider*>(&cmdp), static_cast<const Decider*>(&greedy)})
      for (std::uint64_t seed : {1ULL, 7ULL, 2026ULL})
        for (std::uint64_t t = 0; t < 60; ++t) {
          const auto got = simulate_trial(*d, seed, t, true);
          const auto ref = reference_trial(*d, seed, t);
          expect_same_trial(got, ref, std::string(name) + " " + d->name() + " seed " + std::to_string(seed) + " trial " +
                                          std::to_string(t));
          rendezvous += ref.rendezvous_count;
          depleted += ref.outcome == TrialOutcome::kUavDepleted;
          ++trials;
          if (::testing::Test::HasFatalFailure()) return;
        }
  }
  // The seeds exercise both outcomes and many rendezvous.
  EXPECT_EQ(trials, 720);
  EXPECT_GT(rendezvous, 300);
  EXPECT_GT(depleted, 20);
}

/// With a log sink the planner writes the mission log the process writes: decision points,
/// decisions, rendezvous statuses from both vehicles for the plans it issued, the outcome.
TEST(LocalMission, LogsTheMissionLikeThePlannerProcess) {
  const auto world = load_world("toy");
  const GreedyDecider always(world, 1.0);
  std::vector<json> log;
  LocalMissionOptions opt;
  opt.seed = 3;
  opt.log = [&](const json& r) { log.push_back(r); };
  LocalMission m(always, opt);
  m.run();
  ASSERT_TRUE(m.planner().finished());
  const int K = world->scenario.legs();
  int points = 0, decisions = 0;
  std::vector<std::pair<std::string, std::uint64_t>> done;
  for (const auto& r : log) {
    const std::string kind = r.at("kind");
    EXPECT_NE(kind, "rejected") << r.dump();
    if (kind == "decision_point") ++points;
    if (kind == "decision") ++decisions;
    if (kind == "rendezvous_status" && r.at("status") == "done")
      done.emplace_back(r.at("vehicle").get<std::string>(), r.at("plan_id").get<std::uint64_t>());
  }
  EXPECT_EQ(points, m.planner().decisions());
  EXPECT_EQ(decisions, m.planner().decisions());
  EXPECT_EQ(log.back().at("kind"), "outcome");
  const int rdv = m.planner().rendezvous_count();
  EXPECT_GT(rdv, 0);
  if (m.planner().outcome() == "completed") {
    EXPECT_EQ(m.planner().decisions(), K);
    // Every plan was carried out by both vehicles (the UGV's "done" may come after the UAV
    // landed at the last node only for a rendezvous at the last leg).
    int uav_done = 0;
    for (const auto& [v, id] : done) uav_done += v == "uav1";
    EXPECT_EQ(uav_done, rdv);
  }
  // The summary's events agree with the simulator's JSON of the same trial.
  const auto trial = simulate_trial(always, 3, 0, true);
  const json sim = to_json(trial, *world);
  const json s = m.planner().summary();
  EXPECT_EQ(s.at("outcome"), sim.at("outcome"));
  EXPECT_EQ(s.at("decisions"), sim.at("decisions"));
  ASSERT_EQ(s.at("events").size(), sim.at("events").size());
  for (std::size_t i = 0; i < s.at("events").size(); ++i)
    for (const char* key : {"k", "time_s", "energy_j", "ugv", "u", "level_u", "action", "probabilities", "state", "end_time_s"})
      EXPECT_EQ(s.at("events")[i].at(key), sim.at("events")[i].at(key)) << key << " at event " << i;
}

/// restart() gives the mission of another trial exactly as a new LocalMission flies it: the
/// same mission log record for record, the same summary, the same legs.
TEST(LocalMission, ARestartedMissionLogsAndSummarizesLikeANewOne) {
  const auto world = load_world("isr_paper_short");
  const CmdpDecider cmdp(policy_for(world));
  const GreedyDecider greedy(world, 0.45);
  for (const Decider* d : {static_cast<const Decider*>(&cmdp), static_cast<const Decider*>(&greedy)}) {
    std::vector<json> log;
    LocalMissionOptions opt;
    opt.seed = 9;
    opt.record_legs = true;
    opt.log = [&](const json& r) { log.push_back(r); };
    LocalMission reused(*d, opt);  // trial 0
    bool first = true;
    for (std::uint64_t t : {0ULL, 17ULL, 3ULL, 3ULL, 44ULL}) {
      if (!first) reused.restart(9, t);
      first = false;
      log.clear();
      reused.run();
      const std::vector<json> got = log;
      log.clear();
      LocalMissionOptions o2 = opt;
      o2.trial = t;
      LocalMission fresh(*d, o2);
      fresh.run();
      const std::string at = d->name() + " trial " + std::to_string(t);
      ASSERT_EQ(got.size(), log.size()) << at;
      for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], log[i]) << at << " record " << i;
      json a = reused.planner().summary();
      json b = fresh.planner().summary();
      EXPECT_EQ(a, b) << at;
      ASSERT_EQ(reused.legs().size(), fresh.legs().size());
      for (std::size_t k = 0; k < fresh.legs().size(); ++k) {
        ASSERT_EQ(reused.legs()[k].size(), fresh.legs()[k].size()) << at;
        for (std::size_t l = 0; l < fresh.legs()[k].size(); ++l) {
          EXPECT_EQ(reused.legs()[k][l].j, fresh.legs()[k][l].j);
          EXPECT_EQ(reused.legs()[k][l].flight.energy_j, fresh.legs()[k][l].flight.energy_j);
        }
      }
      EXPECT_EQ(reused.uav().result().legs_flown, fresh.uav().result().legs_flown);
      EXPECT_EQ(reused.ugv().rendezvous_done(), fresh.ugv().rendezvous_done());
    }
  }
}

/// Deciding with a cache of shortest-path trees is deciding without one: the same decision,
/// rendezvous point and UGV path, for live situations all over the tour.
TEST(LocalMission, DecisionsWithCachedTreesEqualDecisionsWithout) {
  const auto world = load_world("isr_paper_short");
  const CmdpDecider cmdp(policy_for(world));
  const GreedyDecider greedy(world, 0.6);
  common::PathTreeCache trees(world->graph, 64);  // small: it starts afresh along the way
  common::UgvState ugv = world->ugv_start();
  int rendezvous = 0;
  for (int i = 0; i < 600; ++i) {
    ugv = world->patrol.advance(ugv, 37.0 + (i % 7));
    const int k = i % world->scenario.legs();
    const double e = world->scenario.uav.battery_j * (0.05 + 0.9 * ((i * 37) % 100) / 100.0);
    const planner::Situation s{k, e, ugv, ((i * 61) % 100) / 100.0, ((i * 13) % 100) / 100.0};
    for (const Decider* d : {static_cast<const Decider*>(&cmdp), static_cast<const Decider*>(&greedy)})
      for (int again = 0; again < 2; ++again) {
        const planner::Decision a = d->decide(s);
        const planner::Decision b = d->decide(s, trees);
        ASSERT_EQ(a.action, b.action);
        ASSERT_EQ(a.probabilities, b.probabilities);
        ASSERT_EQ(a.state, b.state);
        ASSERT_EQ(a.ugv_g, b.ugv_g);
        ASSERT_EQ(a.ugv_match_m, b.ugv_match_m);
        ASSERT_EQ(a.off_model, b.off_model);
        ASSERT_EQ(a.rendezvous.has_value(), b.rendezvous.has_value());
        if (a.rendezvous) {
          ++rendezvous;
          EXPECT_EQ(a.rendezvous->node, b.rendezvous->node);
          EXPECT_EQ(a.rendezvous->ugv_drive_m, b.rendezvous->ugv_drive_m);
          EXPECT_EQ(a.rendezvous->meet_after_s, b.rendezvous->meet_after_s);
          EXPECT_EQ(a.rendezvous->ugv_path, b.rendezvous->ugv_path);
        }
      }
  }
  EXPECT_GT(rendezvous, 100);
  EXPECT_GT(trees.hits(), 0u);
}

TEST(LocalMission, ADeciderErrorAbortsTheTrialWithAnError) {
  // A decider that claims a rendezvous without a point: the planner aborts, simulate_trial throws.
  class Broken final : public Decider {
   public:
    explicit Broken(std::shared_ptr<const common::World> w) : w_(std::move(w)) {}
    planner::Decision decide(const planner::Situation&) const override {
      planner::Decision d;
      d.action = Action::kRendezvousBr;
      return d;
    }
    std::string name() const override { return "broken"; }
    const common::World& world() const override { return *w_; }

   private:
    std::shared_ptr<const common::World> w_;
  };
  const Broken broken(load_world("toy"));
  EXPECT_THROW(simulate_trial(broken, 1, 0), InputError);
}

}  // namespace
}  // namespace rdv::mission
