// Physical simulator, greedy baselines and evaluation statistics (docs/simulation.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/energy_model.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using namespace rdv::planner;

std::shared_ptr<const common::World> load_world(const std::string& name) {
  return std::make_shared<const common::World>(
      common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / (name + ".json")));
}

struct Solved {
  std::shared_ptr<const common::World> world;
  SolveResult result;
};

/// Solved once per process and scenario (isr_paper_short takes about 1 s); `floor` forces the
/// conservative battery rounding, otherwise the scenario's own setting is used.
const Solved& solved(const std::string& name, double delta, bool floor = false) {
  static std::vector<std::pair<std::string, std::unique_ptr<Solved>>> cache;
  const std::string key = name + "@" + std::to_string(delta) + (floor ? "/floor" : "");
  for (auto& [k, v] : cache)
    if (k == key) return *v;
  auto s = std::make_unique<Solved>();
  s->world = load_world(name);
  SolveOptions opt;
  opt.delta = delta;
  opt.disc = discretization_of(s->world->scenario);
  if (floor) opt.disc.rounding = common::BatteryRounding::kFloor;
  s->result = solve(s->world, opt);
  if (s->result.status != SolveStatus::kOptimal) throw std::runtime_error("solve failed for " + key);
  cache.emplace_back(key, std::move(s));
  return *cache.back().second;
}

void expect_same(const TrialResult& a, const TrialResult& b) {
  EXPECT_EQ(a.trial, b.trial);
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.total_time_s, b.total_time_s);  // bit-identical, not just close
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.rendezvous_count, b.rendezvous_count);
  EXPECT_EQ(a.decisions, b.decisions);
  EXPECT_EQ(a.off_model, b.off_model);
  EXPECT_EQ(a.final_energy_j, b.final_energy_j);
}

// ------------------------------------------------------------------ determinism

TEST(Simulation, IdenticalResultsForOneAndTwoThreads) {
  const auto& s = solved("isr_paper_short", 0.1);
  const CmdpDecider cmdp(s.result.policy);
  const GreedyDecider greedy(s.world, 0.5);
  for (const Decider* d : {static_cast<const Decider*>(&cmdp), static_cast<const Decider*>(&greedy)}) {
    BatchOptions opt;
    opt.seed = 7;
    opt.trials = 600;
    opt.threads = 1;
    const auto one = simulate_batch(*d, opt);
    opt.threads = 2;
    const auto two = simulate_batch(*d, opt);
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t i = 0; i < one.size(); ++i) expect_same(one[i], two[i]);
    // The summary is a pure function of the ordered trials.
    const auto s1 = summarize(one, EvalMode::kPhysical);
    const auto s2 = summarize(two, EvalMode::kPhysical);
    EXPECT_EQ(s1.failures, s2.failures);
    EXPECT_EQ(s1.avg_time_success_s, s2.avg_time_success_s);
  }
}

TEST(Simulation, FixedSeedTrialIsReproducibleAlone) {
  const auto& s = solved("isr_paper_short", 0.1);
  const CmdpDecider cmdp(s.result.policy);
  BatchOptions opt;
  opt.seed = 11;
  opt.trials = 300;
  opt.threads = 2;
  const auto batch = simulate_batch(cmdp, opt);
  for (std::uint64_t t : {0ULL, 137ULL, 299ULL}) expect_same(simulate_trial(cmdp, 11, t), batch[t]);
  // A batch that starts elsewhere gives the same trials (trial t depends only on (seed, t)).
  opt.first_trial = 100;
  opt.trials = 50;
  const auto later = simulate_batch(cmdp, opt);
  for (std::size_t i = 0; i < later.size(); ++i) expect_same(later[i], batch[100 + i]);
  // Recording events does not change the trial.
  expect_same(simulate_trial(cmdp, 11, 137, true), batch[137]);
}

/// A TrialRunner restarts one mission for every trial (LocalMission::restart) and keeps its
/// shortest-path trees: each trial equals the trial flown by a new mission, whatever trials the
/// runner flew before, with every decider and with disturbances on both vehicles.
TEST(Simulation, ARestartedMissionFliesEveryTrialAsANewOne) {
  const auto& s = solved("isr_paper_short", 0.1);
  const CmdpDecider cmdp(s.result.policy);
  const GreedyDecider greedy(s.world, 0.5);
  const ReplanningDecider replanning(s.result.policy, s.result.model, ReplanOptions{3});
  const common::Disturbances none;
  const common::Disturbances disturbed =
      common::parse_disturbances({"ugv_stop:900:400", "extra_task:4:1000:1500", "uav_energy_bias:1.05"});
  int rendezvous = 0, depleted = 0, replans = 0;
  for (const Decider* d : {static_cast<const Decider*>(&cmdp), static_cast<const Decider*>(&greedy),
                           static_cast<const Decider*>(&replanning)})
    for (const common::Disturbances* dist : {&none, &disturbed}) {
      TrialRunner runner(*d, 5, *dist);
      // Forward, then backward and again (a trial after a longer or a failed one).
      std::vector<std::uint64_t> order;
      for (std::uint64_t t = 0; t < 40; ++t) order.push_back(t);
      for (std::uint64_t t = 40; t-- > 0;) order.push_back(t);
      for (std::uint64_t t : order) {
        const TrialResult got = runner.run(t);
        const TrialResult fresh = simulate_trial(*d, 5, t, false, *dist);
        expect_same(got, fresh);
        EXPECT_EQ(got.depleted_at_k, fresh.depleted_at_k);
        EXPECT_EQ(got.ugv_match_sum_m, fresh.ugv_match_sum_m);
        EXPECT_EQ(got.replans, fresh.replans);
        EXPECT_EQ(got.infeasible_replans, fresh.infeasible_replans);
        EXPECT_EQ(got.max_replan_excess, fresh.max_replan_excess);
        rendezvous += got.rendezvous_count;
        depleted += got.outcome == TrialOutcome::kUavDepleted;
        replans += got.replans;
      }
    }
  EXPECT_GT(rendezvous, 400);
  EXPECT_GT(depleted, 5);
  EXPECT_GT(replans, 20);
}

TEST(Simulation, DifferentSeedsGiveDifferentTrials) {
  const auto& s = solved("toy", 0.1);
  const CmdpDecider cmdp(s.result.policy);
  int differ = 0;
  for (std::uint64_t t = 0; t < 50; ++t) {
    const auto a = simulate_trial(cmdp, 1, t);
    const auto b = simulate_trial(cmdp, 2, t);
    if (a.total_time_s != b.total_time_s || a.final_energy_j != b.final_energy_j) ++differ;
  }
  EXPECT_GT(differ, 45);
}

// ------------------------------------------------------------------ semantics

/// An independent re-computation of a forward-only trial from the streams and the energy model.
TEST(Simulation, ForwardOnlyTrialFollowsTheLegRules) {
  // The toy tour with a battery of about the mean energy of the whole tour at best range, so
  // that a forward-only UAV completes about half of the trials.
  auto j = nlohmann::json::parse(std::ifstream(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"));
  {
    const auto toy = common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json");
    const common::PowerDistribution dist(toy.energy, toy.uav.speed_br_mps);
    j["uav"]["battery_j"] = dist.mean_w() * toy.tour_length_m() / toy.uav.speed_br_mps;
  }
  const auto world = std::make_shared<const common::World>(common::parse_scenario(j));
  const auto& sc = world->scenario;
  const GreedyDecider never(world, 0.0);  // always forward at best range
  int completed = 0;
  int depleted = 0;
  for (std::uint64_t t = 0; t < 300; ++t) {
    const auto r = simulate_trial(never, 5, t);
    double energy = sc.uav.battery_j;
    double time = 0.0;
    double dist = 0.0;
    bool failed = false;
    int k = 0;
    for (; k < sc.legs(); ++k) {
      const double l = common::distance(sc.tour_point(k), sc.tour_point(k + 1));
      const double v = sc.uav.speed_br_mps;
      const double e =
          common::leg_energy_j(sc.energy, v, l, common::leg_draw(sc.energy, 5, t, static_cast<std::uint64_t>(k)));
      if (e > energy) {
        time += energy / e * (l / v);
        dist += energy / e * l;
        failed = true;
        break;
      }
      energy -= e;
      time += l / v;
      dist += l;
    }
    EXPECT_EQ(r.outcome, failed ? TrialOutcome::kUavDepleted : TrialOutcome::kCompleted) << "trial " << t;
    EXPECT_NEAR(r.total_time_s, time, 1e-9 * time);
    EXPECT_NEAR(r.distance_m, dist, 1e-9 * dist);
    EXPECT_EQ(r.rendezvous_count, 0);
    if (failed) {
      EXPECT_EQ(r.depleted_at_k, k);
      ++depleted;
    } else {
      EXPECT_NEAR(r.final_energy_j, energy, 1e-6);
      ++completed;
    }
  }
  // Both outcomes must occur (about half each).
  EXPECT_GT(completed, 50);
  EXPECT_GT(depleted, 50);
}

// ------------------------------------------------------------------ disturbances

/// The toy world with a battery no tour empties: a forward-only UAV flies every leg.
std::shared_ptr<const common::World> big_battery_toy() {
  auto j = nlohmann::json::parse(std::ifstream(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"));
  j["uav"]["battery_j"] = 1e9;
  return std::make_shared<const common::World>(common::parse_scenario(j));
}

TEST(Disturbances, AStoppedUgvIsReportedWhereTheDisturbedPatrolHasIt) {
  const auto world = big_battery_toy();
  const GreedyDecider never(world, 0.0);  // forward at best range: the UGV only patrols
  const auto d = common::parse_disturbances({"ugv_stop:150:400"});
  const auto plain = simulate_trial(never, 3, 0, true);
  const auto r = simulate_trial(never, 3, 0, true, d);
  ASSERT_EQ(r.events.size(), plain.events.size());
  EXPECT_EQ(r.total_time_s, plain.total_time_s);  // the UAV flies as before
  bool moved = false;
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    const auto& e = r.events[i];
    SCOPED_TRACE("k = " + std::to_string(e.k) + ", t = " + std::to_string(e.time_s));
    EXPECT_EQ(e.time_s, plain.events[i].time_s);
    // Where the scenario's patrol is after the time the UGV could drive: t, minus the stop.
    const double drive_s = e.time_s <= 150.0 ? e.time_s : std::max(150.0, e.time_s - 400.0);
    const common::UgvState want = world->patrol.advance(world->ugv_start(), drive_s);
    const auto got_xy = world->graph.position_xy(e.ugv.position);
    const auto want_xy = world->graph.position_xy(want.position);
    EXPECT_NEAR(got_xy.x, want_xy.x, 1e-6);
    EXPECT_NEAR(got_xy.y, want_xy.y, 1e-6);
    EXPECT_EQ(e.ugv.heading_task, want.heading_task);
    if (common::distance(got_xy, world->graph.position_xy(plain.events[i].ugv.position)) > 1.0) moved = true;
  }
  EXPECT_TRUE(moved) << "the stop changed no reported UGV position";
}

TEST(Disturbances, AnExtraTaskPointAddsItsDistanceTimeAndEnergyToOneLeg) {
  const auto world = big_battery_toy();
  const auto& sc = world->scenario;
  ASSERT_GE(sc.legs(), 2);
  const GreedyDecider never(world, 0.0);
  const common::Vec2 a = sc.tour_point(1), b = sc.tour_point(2);
  const common::Vec2 x{0.5 * (a.x + b.x), 0.5 * (a.y + b.y) + 700.0};
  const auto d = common::parse_disturbances({"extra_task:1:" + std::to_string(x.x) + ":" + std::to_string(x.y)});
  const auto plain = simulate_trial(never, 4, 2, true);
  const auto r = simulate_trial(never, 4, 2, true, d);
  ASSERT_EQ(r.outcome, TrialOutcome::kCompleted);
  const double extra_m = common::distance(a, x) + common::distance(x, b) - common::distance(a, b);
  const double v = sc.uav.speed_br_mps;
  EXPECT_NEAR(r.distance_m - plain.distance_m, extra_m, 1e-6);
  EXPECT_NEAR(r.total_time_s - plain.total_time_s, extra_m / v, 1e-6);
  ASSERT_EQ(r.events.size(), plain.events.size());
  // Leg 1 is flown in two parts with one draw; every decision before it is unchanged, every one
  // after it comes extra / v later with the extra energy spent.
  ASSERT_EQ(r.events[1].legs.size(), 2u);
  EXPECT_EQ(r.events[1].legs[0].j, 1);
  EXPECT_EQ(r.events[1].legs[1].j, 1);
  const common::LegDraw draw = common::leg_draw(sc.energy, 4, 2, 1);
  const double extra_j = r.events[1].legs[0].flight.energy_j + r.events[1].legs[1].flight.energy_j -
                         common::leg_energy_j(sc.energy, v, common::distance(a, b), draw);
  EXPECT_NEAR(extra_j, common::leg_energy_j(sc.energy, v, extra_m, draw), 1e-6);
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    SCOPED_TRACE("k = " + std::to_string(i));
    if (i <= 1) {
      EXPECT_EQ(r.events[i].time_s, plain.events[i].time_s);
      EXPECT_EQ(r.events[i].energy_j, plain.events[i].energy_j);
    } else {
      EXPECT_NEAR(r.events[i].time_s - plain.events[i].time_s, extra_m / v, 1e-6);
      EXPECT_NEAR(plain.events[i].energy_j - r.events[i].energy_j, extra_j, 1e-6);
      EXPECT_EQ(r.events[i].legs.size(), 1u);
    }
  }
  // The same batch with the disturbance is the same on any number of threads.
  BatchOptions opt;
  opt.seed = 4;
  opt.trials = 64;
  opt.disturbances = d;
  opt.threads = 1;
  const auto one = simulate_batch(never, opt);
  opt.threads = 2;
  const auto two = simulate_batch(never, opt);
  for (std::size_t i = 0; i < one.size(); ++i) expect_same(one[i], two[i]);
  expect_same(one[2], r);
}

/// Rendezvous at every node after the first: check the timeline against the rules
/// (meet at Delta, recharge T, return from full, UGV resumes from p) computed independently.
TEST(Simulation, RendezvousTimelineFollowsTheRules) {
  const auto world = load_world("toy");
  const auto& sc = world->scenario;
  const GreedyDecider always(world, 1.0);  // soc < 1 everywhere except at the start
  const double v = sc.uav.speed_br_mps;
  int checked = 0;
  for (std::uint64_t t = 0; t < 40; ++t) {
    const auto r = simulate_trial(always, 3, t, true);
    double time = 0.0;
    common::UgvState ugv = world->ugv_start();
    std::uint64_t j = 0;
    for (const auto& e : r.events) {
      EXPECT_NEAR(e.time_s, time, 1e-9 * std::max(1.0, time));
      EXPECT_EQ(e.ugv.position.from, ugv.position.from);
      EXPECT_EQ(e.ugv.position.to, ugv.position.to);
      EXPECT_NEAR(e.ugv.position.offset_m, ugv.position.offset_m, 1e-6);
      EXPECT_EQ(e.ugv.heading_task, ugv.heading_task);
      const auto a = sc.tour_point(e.k);
      const auto a2 = sc.tour_point(e.k + 1);
      ASSERT_FALSE(e.legs.empty());
      EXPECT_EQ(e.legs.front().j, static_cast<int>(j));
      if (e.k == 0) {
        EXPECT_EQ(e.decision.action, Action::kForwardBr);
        const double dur = common::distance(a, a2) / v;
        time += dur;
        ugv = world->patrol.advance(ugv, dur);
        j += 1;
        continue;
      }
      EXPECT_EQ(e.decision.action, Action::kRendezvousBr);
      const auto rp = common::solve_rendezvous(world->graph, a, a2, ugv.position, v, sc.ugv.speed_mps);
      ASSERT_TRUE(e.decision.rendezvous.has_value());
      EXPECT_EQ(e.decision.rendezvous->node, rp.node);
      ASSERT_EQ(e.legs.size(), 2u);
      EXPECT_EQ(e.legs[1].j, static_cast<int>(j + 1));
      EXPECT_EQ(e.legs[1].flight.energy_before_j, sc.uav.battery_j);  // the return starts full
      EXPECT_NEAR(e.legs[0].flight.length_m, rp.uav_flight_m, 1e-9);
      EXPECT_NEAR(e.legs[1].flight.length_m, rp.return_flight_m, 1e-9);
      EXPECT_NEAR(rp.meet_after_s, std::max(rp.ugv_drive_m / sc.ugv.speed_mps, rp.uav_flight_m / v), 1e-9);
      if (e.legs[1].flight.depleted) break;
      time += rp.meet_after_s + sc.recharge_s + rp.return_s;
      ugv = world->patrol.advance(world->patrol.normalize({common::RoadPosition::at(rp.node), ugv.heading_task}),
                                  rp.return_s);
      j += 2;
      ++checked;
    }
    if (r.outcome == TrialOutcome::kCompleted) {
      EXPECT_NEAR(r.total_time_s, time, 1e-9 * time);
    }
  }
  EXPECT_GT(checked, 40);
}

/// Every decision the simulator took is the DecisionService's answer to the live situation.
TEST(Simulation, DecisionsComeFromTheDecisionServiceOnLiveState) {
  const auto& s = solved("isr_paper_short", 0.1);
  const CmdpDecider cmdp(s.result.policy);
  const DecisionService& svc = cmdp.service();
  int rdv = 0;
  for (std::uint64_t t = 0; t < 30; ++t) {
    const auto r = simulate_trial(cmdp, 21, t, true);
    for (const auto& e : r.events) {
      EXPECT_EQ(e.u, common::decision_uniform(21, t, e.k));
      EXPECT_EQ(e.level_u, common::level_uniform(21, t, e.k));
      const auto d = svc.decide({e.k, e.energy_j, e.ugv, e.u, e.level_u});
      EXPECT_EQ(d.battery_level, e.decision.battery_level);
      EXPECT_EQ(d.action, e.decision.action);
      EXPECT_EQ(d.state, e.decision.state);
      if (d.rendezvous) {
        ++rdv;
        ASSERT_TRUE(e.detour.has_value());
        EXPECT_EQ(d.rendezvous->node, e.decision.rendezvous->node);
        EXPECT_EQ(e.detour->node, d.rendezvous->node);
        EXPECT_NEAR(e.detour->depart_s, d.rendezvous->meet_after_s + s.world->scenario.recharge_s, 1e-9);
      }
    }
  }
  EXPECT_GT(rdv, 0);
}

// ------------------------------------------------------------------ energy draws

/// Kolmogorov-Smirnov: the leg powers the simulator flew (P = e v / l) follow the model's
/// PowerDistribution at each speed, and each leg's energy is the one of its stream (seed, t, j).
TEST(Simulation, EnergyDrawsAgreeWithTheEnergyModel) {
  const auto& s = solved("toy", 0.1);
  const auto& sc = s.world->scenario;
  const CmdpDecider cmdp(s.result.policy);
  const GreedyDecider greedy(s.world, 0.45);
  std::vector<double> powers[2];
  for (const Decider* d : {static_cast<const Decider*>(&cmdp), static_cast<const Decider*>(&greedy)})
    for (std::uint64_t t = 0; t < 1500; ++t) {
      const auto r = simulate_trial(*d, 99, t, true);
      for (const auto& e : r.events)
        for (const auto& l : e.legs) {
          const auto draw = common::leg_draw(sc.energy, 99, t, static_cast<std::uint64_t>(l.j));
          EXPECT_EQ(l.flight.energy_j, common::leg_energy_j(sc.energy, l.flight.speed_mps, l.flight.length_m, draw));
          if (l.flight.length_m < 1.0) continue;
          const int sp = l.flight.speed_mps == sc.uav.speed_br_mps ? 1 : 0;
          powers[sp].push_back(l.flight.energy_j * l.flight.speed_mps / l.flight.length_m);
        }
    }
  const double speeds[2] = {sc.uav.speed_be_mps, sc.uav.speed_br_mps};
  for (int sp = 0; sp < 2; ++sp) {
    auto& p = powers[sp];
    if (p.size() < 500) continue;  // the policy may not use this speed much
    std::sort(p.begin(), p.end());
    const common::PowerDistribution dist(sc.energy, speeds[sp]);
    double dmax = 0.0;
    const double n = static_cast<double>(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double f = dist.cdf(p[i]);
      dmax = std::max({dmax, std::abs(f - i / n), std::abs((i + 1) / n - f)});
    }
    // 1.63 / sqrt(n): the 1 % critical value of the KS statistic.
    EXPECT_LT(dmax, 1.63 / std::sqrt(n)) << "speed " << speeds[sp] << ", " << p.size() << " legs";
  }
  EXPECT_GE(powers[1].size(), 500u);
}

// ------------------------------------------------------------------ model vs LP, physical vs delta

TEST(Evaluation, ModelModeMatchesTheLpWithinThreeSigma) {
  for (const char* name : {"toy", "isr_paper_short"}) {
    const auto& s = solved(name, 0.1);
    const auto& info = s.result.policy->info;
    const auto trials = model_trials(*s.result.model, *s.result.policy, 2024, 20000, 2);
    const auto sum = summarize(trials, EvalMode::kModel);
    const double sigma = std::sqrt(info.risk * (1.0 - info.risk) / sum.trials);
    EXPECT_LE(std::abs(sum.failure_rate - info.risk), 3.0 * sigma) << name;
    EXPECT_LE(std::abs(sum.avg_time_all_s - info.expected_time_s), 3.0 * sum.time_all_se_s) << name;
    EXPECT_NEAR(sum.avg_rendezvous_all, info.expected_rendezvous, 0.05 * info.expected_rendezvous + 0.02) << name;
  }
}

/// With floored battery levels the model never believes it has more energy than it has, so the
/// physical failure rate must not exceed delta (docs/solver.md, "Battery rounding").
TEST(Evaluation, PhysicalFailureRateRespectsDeltaWithFloorRounding) {
  const auto& s = solved("isr_paper_short", 0.1, true);
  ASSERT_EQ(s.result.policy->disc.rounding, common::BatteryRounding::kFloor);
  const CmdpDecider cmdp(s.result.policy);
  BatchOptions opt;
  opt.seed = 3;
  opt.trials = 3000;
  const auto sum = summarize(simulate_batch(cmdp, opt), EvalMode::kPhysical);
  EXPECT_LE(sum.failure_rate_ci95.lo, 0.1);
  EXPECT_GT(sum.successes, 0);
  EXPECT_LT(sum.off_model_share, 0.01);
}

/// The default cell levels (energy uniform inside a level) make the LP's risk what the vehicle
/// flies: the physical failure rate is neither above delta nor below 0.8 delta, beyond noise.
TEST(Evaluation, CellLevelsFlyBetweenEightyPercentOfDeltaAndDelta) {
  const auto& s = solved("isr_paper_short", 0.1);
  ASSERT_EQ(s.result.policy->disc.rounding, common::BatteryRounding::kCell);
  BatchOptions opt;
  opt.seed = 5;
  opt.trials = 3000;
  const auto sum = summarize(simulate_batch(CmdpDecider(s.result.policy), opt), EvalMode::kPhysical);
  EXPECT_LE(sum.failure_rate_ci95.lo, 0.1);
  EXPECT_GE(sum.failure_rate_ci95.hi, 0.08);
  EXPECT_LT(sum.off_model_share, 0.01);
}

/// Interpolated (unbiased) battery levels remove the floor's pessimism: the physical failure
/// rate comes closer to delta than with floored levels (docs/evaluation.md).
TEST(Evaluation, InterpolatedLevelsComeCloserToDeltaThanFloor) {
  const auto world = load_world("isr_paper_short");
  SolveOptions opt;
  opt.delta = 0.1;
  opt.disc = discretization_of(world->scenario);
  opt.disc.rounding = common::BatteryRounding::kInterpolate;
  const auto interp = solve(world, opt);
  ASSERT_EQ(interp.status, SolveStatus::kOptimal);
  const auto& floor = solved("isr_paper_short", 0.1, true);
  BatchOptions b;
  b.seed = 4;
  b.trials = 3000;
  const auto si = summarize(simulate_batch(CmdpDecider(interp.policy), b), EvalMode::kPhysical);
  const auto sf = summarize(simulate_batch(CmdpDecider(floor.result.policy), b), EvalMode::kPhysical);
  EXPECT_LT(std::abs(si.failure_rate - 0.1), std::abs(sf.failure_rate - 0.1));
  EXPECT_LT(si.off_model_share, 0.01);
}

// ------------------------------------------------------------------ greedy, physics, statistics

TEST(Greedy, RendezvousExactlyBelowTheThreshold) {
  const auto world = load_world("isr_paper_short");
  const auto& sc = world->scenario;
  const GreedyDecider g(world, 0.5);
  EXPECT_EQ(g.name(), "greedy-50");
  const auto ugv = world->ugv_start();
  const auto above = g.decide({3, 0.5 * sc.uav.battery_j, ugv, 0.3});
  EXPECT_EQ(above.action, Action::kForwardBr);
  EXPECT_FALSE(above.rendezvous.has_value());
  const auto below = g.decide({3, 0.499 * sc.uav.battery_j, ugv, 0.3});
  EXPECT_EQ(below.action, Action::kRendezvousBr);
  ASSERT_TRUE(below.rendezvous.has_value());
  const auto rp = common::solve_rendezvous(world->graph, sc.tour_point(3), sc.tour_point(4), ugv.position,
                                           sc.uav.speed_br_mps, sc.ugv.speed_mps);
  EXPECT_EQ(below.rendezvous->node, rp.node);
  EXPECT_THROW(GreedyDecider(world, 1.5), InputError);
}

TEST(MissionPhysics, DepletionStopsPartWayAlongTheLeg) {
  const common::EnergyParams p;
  const common::LegDraw draw{2.3, 1.0, 0.0};
  const common::Vec2 a{0, 0}, b{3000, 4000};
  const auto full = common::fly_leg(p, a, b, 14.0, 1e9, draw);
  EXPECT_FALSE(full.depleted);
  EXPECT_DOUBLE_EQ(full.length_m, 5000.0);
  EXPECT_DOUBLE_EQ(full.duration_s, 5000.0 / 14.0);
  EXPECT_DOUBLE_EQ(full.energy_after_j, 1e9 - full.energy_j);
  const auto part = common::fly_leg(p, a, b, 14.0, 0.25 * full.energy_j, draw);
  EXPECT_TRUE(part.depleted);
  EXPECT_NEAR(part.flown_m, 1250.0, 1e-9);
  EXPECT_NEAR(part.flown_s, 0.25 * full.duration_s, 1e-9);
  // Equality is not depletion.
  EXPECT_FALSE(common::fly_leg(p, a, b, 14.0, full.energy_j, draw).depleted);
}

TEST(MissionPhysics, DetourTimelineMovesAtUgvSpeedThenWaitsThenPatrols) {
  const auto world = load_world("isr_paper_short");
  const auto& sc = world->scenario;
  const auto start = world->patrol.advance(world->ugv_start(), 333.0);  // inside an edge
  const auto rp = common::solve_rendezvous(world->graph, sc.tour_point(5), sc.tour_point(6), start.position,
                                           sc.uav.speed_br_mps, sc.ugv.speed_mps);
  const auto d = common::plan_detour(*world, start, rp);
  ASSERT_GT(d.arrive_s, 10.0);
  const common::ShortestPathTree from_start(world->graph, start.position);
  for (double f : {0.1, 0.5, 0.9}) {
    const auto at = common::detour_state_at(*world, d, f * d.arrive_s);
    EXPECT_NEAR(from_start.distance_to(at.position), f * d.drive_m, 1e-6);
  }
  const auto at_p = common::detour_state_at(*world, d, 0.5 * (d.arrive_s + d.depart_s));
  EXPECT_TRUE(at_p.position.at_node());
  EXPECT_EQ(at_p.position.from, rp.node);
  const auto later = common::detour_state_at(*world, d, d.depart_s + 100.0);
  const auto expect = world->patrol.advance(d.after, 100.0);
  EXPECT_EQ(later.position.from, expect.position.from);
  EXPECT_NEAR(later.position.offset_m, expect.position.offset_m, 1e-9);
  EXPECT_DOUBLE_EQ(d.depart_s, rp.meet_after_s + sc.recharge_s);
}

TEST(Statistics, BoundIsMetWhenTheIntervalReachesDelta) {
  EvalSummary s;
  s.failure_rate_ci95 = wilson_interval(521, 5000);  // 0.1042 [0.0960, 0.1130]: consistent with 0.1
  EXPECT_TRUE(meets_bound(s, 0.1));
  s.failure_rate_ci95 = wilson_interval(574, 5000);  // 0.1148 [0.1063, 0.1239]: above 0.1
  EXPECT_FALSE(meets_bound(s, 0.1));
  s.failure_rate_ci95 = wilson_interval(0, 5000);
  EXPECT_TRUE(meets_bound(s, 0.0));
}

TEST(Statistics, WilsonIntervalMatchesReferenceValues) {
  // 10 of 100: the textbook Wilson 95 % interval is [0.0552, 0.1744].
  const auto a = wilson_interval(10, 100);
  EXPECT_NEAR(a.lo, 0.0552, 5e-5);
  EXPECT_NEAR(a.hi, 0.1744, 5e-5);
  // 0 of 50: [0, z^2 / (n + z^2)].
  const auto b = wilson_interval(0, 50);
  EXPECT_DOUBLE_EQ(b.lo, 0.0);
  EXPECT_NEAR(b.hi, 3.8415 / 53.8415, 1e-4);
  const auto c = wilson_interval(50, 50);
  EXPECT_NEAR(c.lo, 1.0 - b.hi, 1e-12);
}

}  // namespace
}  // namespace rdv::mission
