// The coupled fleet trial (mission/fleet_simulation.hpp, docs/simulation.md "Fleets: the
// coupled trial"): one UAV per UGV flies the single-pair trials bit for bit; two UAVs ordering
// the same UGV at once wait for it exactly as the rule says (one charger: the second waits the
// first's recharge; two chargers: nobody waits; another point: the UGV drives there once it
// left); and the joint planner's coupled joint failure rate on a small fleet whose UAVs have a
// UGV each stays within δ.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/fleet.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/common/world.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
#include "rdv/mission/fleet_simulation.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/fleet_allocation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using nlohmann::json;

/// toy.json as a fleet: `uavs` copies of its UAV (battery times `battery_scale`), its UGV, and
/// with `two_ugvs` a second one from n3; `chargers` for every UGV.
common::Fleet toy_fleet(int uavs, bool two_ugvs, double battery_scale = 1.0, int chargers = 1) {
  std::ifstream in(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json");
  const json t = json::parse(in);
  json f = t;
  f.erase("uav");
  f.erase("ugv");
  f["name"] = "toy_fleet";
  for (int i = 0; i < uavs; ++i) {
    json u = t["uav"];
    u["id"] = "uav" + std::to_string(i + 1);
    u["battery_j"] = t["uav"]["battery_j"].get<double>() * battery_scale;
    f["uavs"].push_back(u);
  }
  json g = t["ugv"];
  g["id"] = "ugv1";
  g["chargers"] = chargers;
  f["ugvs"].push_back(g);
  if (two_ugvs) {
    g["id"] = "ugv2";
    g["start_node"] = "n3";
    f["ugvs"].push_back(g);
  }
  return common::parse_fleet(f);
}

/// A scripted decider: a best-range rendezvous at tour node `k_rdv` at road node `node`, forward
/// at best range everywhere else (its meeting time from the live UGV, as the CMDP decider's).
class ScriptDecider final : public Decider {
 public:
  ScriptDecider(std::shared_ptr<const common::World> w, int k_rdv, int node) : w_(std::move(w)), k_(k_rdv), node_(node) {}
  planner::Decision decide(const planner::Situation& s) const override {
    planner::Decision d;
    d.k = s.k;
    d.action = s.k == k_ ? planner::Action::kRendezvousBr : planner::Action::kForwardBr;
    d.probabilities[static_cast<std::size_t>(d.action)] = 1.0;
    if (s.k == k_) {
      const auto& sc = w_->scenario;
      const common::ShortestPathTree tree(w_->graph, w_->graph.normalize(s.ugv.position));
      common::RendezvousPoint rp;
      rp.node = node_;
      rp.xy = w_->graph.xy(node_);
      rp.uav_flight_m = common::distance(sc.tour_point(s.k), rp.xy);
      rp.ugv_drive_m = tree.distance_to(node_);
      rp.return_flight_m = common::distance(rp.xy, sc.tour_point(s.k + 1));
      rp.return_s = rp.return_flight_m / sc.uav.speed_br_mps;
      rp.meet_after_s = std::max(rp.ugv_drive_m / sc.ugv.speed_mps, rp.uav_flight_m / sc.uav.speed_br_mps);
      tree.path_to(node_, rp.ugv_path);
      d.rendezvous = rp;
    }
    return d;
  }
  std::string name() const override { return "script"; }
  const common::World& world() const override { return *w_; }

 private:
  std::shared_ptr<const common::World> w_;
  int k_;
  int node_;
};

std::shared_ptr<const common::World> pair_world(const common::Fleet& f, int i, int g) {
  return std::make_shared<const common::World>(f.pair(i, g));
}

/// The pair's exact solve at `delta`.
planner::SolveResult solve_at(const std::shared_ptr<const common::World>& w, double delta) {
  planner::SolveOptions o;
  o.disc = planner::discretization_of(w->scenario);
  o.delta = delta;
  return planner::solve(w, o);
}

TEST(FleetCoupled, OneUavPerUgvFliesTheSinglePairTrials) {
  const auto fleet = toy_fleet(2, true);
  std::vector<std::unique_ptr<CmdpDecider>> deciders;
  FleetSimSetup setup;
  for (int i = 0; i < 2; ++i) {
    planner::SolveOptions o;
    const auto w = pair_world(fleet, i, i);
    o.disc = planner::discretization_of(w->scenario);
    o.delta = 0.2;
    const auto r = planner::solve(w, o);
    ASSERT_EQ(r.status, planner::SolveStatus::kOptimal);
    deciders.push_back(std::make_unique<CmdpDecider>(r.policy));
    setup.uavs.push_back({deciders.back().get(), i, uav_seed(7, i), {}, fleet.uavs[static_cast<std::size_t>(i)].id});
  }
  for (const auto& g : fleet.ugvs) setup.ugvs.push_back({g.id, g.chargers, {}});
  const auto coupled = simulate_fleet_batch(setup, 0, 300, 2);
  int rendezvous = 0;
  for (int i = 0; i < 2; ++i) {
    BatchOptions b;
    b.seed = uav_seed(7, i);
    b.trials = 300;
    const auto alone = simulate_batch(*deciders[static_cast<std::size_t>(i)], b);
    for (int t = 0; t < 300; ++t) {
      const auto& c = coupled[static_cast<std::size_t>(t)].uavs[static_cast<std::size_t>(i)];
      const auto& a = alone[static_cast<std::size_t>(t)];
      ASSERT_EQ(c.outcome, a.outcome) << "UAV " << i << " trial " << t;
      ASSERT_EQ(c.total_time_s, a.total_time_s) << "UAV " << i << " trial " << t;  // bit for bit
      ASSERT_EQ(c.distance_m, a.distance_m);
      ASSERT_EQ(c.rendezvous_count, a.rendezvous_count);
      ASSERT_EQ(c.final_energy_j, a.final_energy_j);
      rendezvous += c.rendezvous_count;
    }
  }
  EXPECT_GT(rendezvous, 0);
  for (const auto& t : coupled) {
    EXPECT_EQ(t.coupling.conflicts, 0);
    EXPECT_EQ(t.coupling.charger_waits, 0);
    EXPECT_EQ(t.coupling.late_wait_s, 0.0);
  }
  // Identical for any thread count.
  const auto one = simulate_fleet_batch(setup, 0, 300, 1);
  for (int t = 0; t < 300; ++t)
    for (int i = 0; i < 2; ++i)
      ASSERT_EQ(one[static_cast<std::size_t>(t)].uavs[static_cast<std::size_t>(i)].total_time_s,
                coupled[static_cast<std::size_t>(t)].uavs[static_cast<std::size_t>(i)].total_time_s);
}

// A one-UAV fleet's trial with its events (simulate_fleet_trial's record_events, what
// `rdv_plan simulate` prints on a fleet) is the single-pair trial of simulate_trial with its
// events: the same decisions, legs, detours and outcome, for the policy alone and replanning.
TEST(FleetCoupled, AOneUavFleetRecordsTheSinglePairTrialsEvents) {
  const auto w = pair_world(toy_fleet(1, false), 0, 0);
  const auto r = solve_at(w, 0.2);
  ASSERT_EQ(r.status, planner::SolveStatus::kOptimal);
  const CmdpDecider alone(r.policy);
  ReplanOptions every;
  every.every = 1;  // a replan at every tour node
  const ReplanningDecider replanning(r.policy, r.model, every);
  int events = 0, rendezvous = 0, replans = 0;
  for (const Decider* d : {static_cast<const Decider*>(&alone), static_cast<const Decider*>(&replanning)}) {
    FleetSimSetup setup;
    setup.uavs.push_back({d, 0, uav_seed(7, 0), {}, "uav1"});
    setup.ugvs.push_back({"ugv1", 1, {}});
    for (std::uint64_t t = 0; t < 40; ++t) {
      const auto fleet_trial = simulate_fleet_trial(setup, t, true);
      ASSERT_EQ(fleet_trial.uavs.size(), 1u);
      const auto pair_trial = simulate_trial(*d, 7, t, true);
      ASSERT_EQ(to_json(fleet_trial.uavs[0], *w).dump(), to_json(pair_trial, *w).dump()) << d->name() << " trial " << t;
      ASSERT_EQ(fleet_trial.coupling.rendezvous_per_ugv, std::vector<int>{pair_trial.rendezvous_count});
      events += static_cast<int>(pair_trial.events.size());
      rendezvous += pair_trial.rendezvous_count;
      replans += pair_trial.replans;
    }
  }
  EXPECT_GT(events, 0);
  EXPECT_GT(rendezvous, 0);
  EXPECT_GT(replans, 0);
  // Without record_events the trial has no events (the batch's form).
  FleetSimSetup setup;
  setup.uavs.push_back({&alone, 0, 7, {}, "uav1"});
  setup.ugvs.push_back({"ugv1", 1, {}});
  EXPECT_TRUE(simulate_fleet_trial(setup, 0).uavs[0].events.empty());
}

/// Two UAVs on one UGV, both ordering it at tour node 0 (UAV 0 first) at `node0` and `node1`;
/// their trial and each one's trial alone.
struct Overlap {
  FleetTrial coupled;
  std::vector<planner::TrialResult> alone;
  double recharge_s = 0.0;
  /// UAV 0's meeting time (the UGV from its start), and UAV 1's as planned: the UGV answered
  /// it where it resumes from, at node0 (UAV 1 decides after UAV 0's order is committed).
  double meet0_s = 0.0;
  double meet1_planned_s = 0.0;
};
Overlap overlap(int chargers, int node0, int node1) {
  // A big battery: nobody depletes, so times are the rules' alone.
  const auto fleet = toy_fleet(2, false, 10.0, chargers);
  std::vector<std::unique_ptr<ScriptDecider>> d;
  FleetSimSetup setup;
  for (int i = 0; i < 2; ++i) {
    d.push_back(std::make_unique<ScriptDecider>(pair_world(fleet, i, 0), 0, i == 0 ? node0 : node1));
    setup.uavs.push_back({d.back().get(), 0, uav_seed(3, i), {}, fleet.uavs[static_cast<std::size_t>(i)].id});
  }
  setup.ugvs.push_back({"ugv1", chargers, {}});
  Overlap o;
  o.coupled = simulate_fleet_trial(setup, 0);
  for (int i = 0; i < 2; ++i) o.alone.push_back(simulate_trial(*d[static_cast<std::size_t>(i)], uav_seed(3, i), 0));
  o.recharge_s = fleet.recharge_s;
  const common::World w(fleet.pair(0, 0));
  const auto& sc = w.scenario;
  const double v = sc.uav.speed_br_mps, vg = sc.ugv.speed_mps;
  const common::ShortestPathTree from_start(w.graph, w.ugv_start().position);
  const common::ShortestPathTree from_node0(w.graph, common::RoadPosition::at(node0));
  o.meet0_s = std::max(from_start.distance_to(node0) / vg, common::distance(sc.tour_point(0), w.graph.xy(node0)) / v);
  o.meet1_planned_s =
      std::max(from_node0.distance_to(node1) / vg, common::distance(sc.tour_point(0), w.graph.xy(node1)) / v);
  return o;
}

TEST(FleetCoupled, OneChargerMakesTheSecondUavWaitExactlyTheFirstsRecharge) {
  const Overlap o = overlap(1, 2, 2);
  ASSERT_EQ(o.coupled.uavs.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(o.coupled.uavs[static_cast<std::size_t>(i)].outcome, planner::TrialOutcome::kCompleted);
    EXPECT_EQ(o.alone[static_cast<std::size_t>(i)].outcome, planner::TrialOutcome::kCompleted);
  }
  // The first is served as if alone; the second waits the first's charge, T.
  EXPECT_EQ(o.coupled.uavs[0].total_time_s, o.alone[0].total_time_s);
  EXPECT_NEAR(o.coupled.uavs[1].total_time_s - o.alone[1].total_time_s, o.recharge_s, 1e-6);
  EXPECT_EQ(o.coupled.coupling.conflicts, 1);
  EXPECT_EQ(o.coupled.coupling.charger_waits, 1);
  EXPECT_NEAR(o.coupled.coupling.charger_wait_s, o.recharge_s, 1e-6);
  // UAV 1 was told the UGV stands at the point already: it waits for the UGV, then for the charger.
  EXPECT_NEAR(o.coupled.coupling.late_wait_s, o.meet0_s + o.recharge_s - o.meet1_planned_s, 1e-6);
  ASSERT_EQ(o.coupled.coupling.rendezvous_per_ugv.size(), 1u);
  EXPECT_EQ(o.coupled.coupling.rendezvous_per_ugv[0], 2);
  // Waiting on the ground draws no energy: both end with the energy of their trial alone.
  EXPECT_EQ(o.coupled.uavs[1].final_energy_j, o.alone[1].final_energy_j);
}

TEST(FleetCoupled, TwoChargersServeBothAtOnce) {
  const Overlap o = overlap(2, 2, 2);
  EXPECT_EQ(o.coupled.uavs[0].total_time_s, o.alone[0].total_time_s);
  EXPECT_NEAR(o.coupled.uavs[1].total_time_s, o.alone[1].total_time_s, 1e-6);
  EXPECT_EQ(o.coupled.coupling.conflicts, 1);
  EXPECT_EQ(o.coupled.coupling.charger_waits, 0);
  EXPECT_NEAR(o.coupled.coupling.late_wait_s, o.meet0_s - o.meet1_planned_s, 1e-6);  // for the UGV only
}

TEST(FleetCoupled, ABusyUgvDrivesToTheNextPointOnceItLeft) {
  // UAV 0 meets the UGV at n1, UAV 1 (ordering it at the same time) at n3: the UGV reaches n3
  // 2000 m after leaving n1 at UAV 0's meeting time + T.
  const Overlap o = overlap(1, 1, 3);
  const auto fleet = toy_fleet(2, false, 10.0, 1);
  const common::World w(fleet.pair(0, 0));
  const auto& sc = w.scenario;
  const common::ShortestPathTree from_start(w.graph, w.ugv_start().position);
  const double v = sc.uav.speed_br_mps, vg = sc.ugv.speed_mps;
  const double fly1 = common::distance(sc.tour_point(0), w.graph.xy(1)) / v;
  const double fly3 = common::distance(sc.tour_point(0), w.graph.xy(3)) / v;
  const double meet0 = std::max(from_start.distance_to(1) / vg, fly1);
  const double meet1_alone = std::max(from_start.distance_to(3) / vg, fly3);
  const double meet1_planned = std::max(2000.0 / vg, fly3);  // from n1, as the UGV answered
  const double charge1 = std::max(meet1_planned, meet0 + o.recharge_s + 2000.0 / vg);
  EXPECT_EQ(o.coupled.uavs[0].total_time_s, o.alone[0].total_time_s);
  EXPECT_NEAR(o.coupled.uavs[1].total_time_s - o.alone[1].total_time_s, charge1 - meet1_alone, 1e-6);
  EXPECT_EQ(o.coupled.coupling.conflicts, 1);
  EXPECT_EQ(o.coupled.coupling.charger_waits, 0);
  EXPECT_NEAR(o.coupled.coupling.late_wait_s, charge1 - meet1_planned, 1e-6);
}

TEST(FleetCoupled, TheJointPlannersCoupledRateStaysWithinDeltaWithAUgvPerUav) {
  // Two UAVs (batteries 1 and 0.9 of toy's) and two UGVs: the joint planner's plan flown
  // coupled; the property: the joint Wilson interval reaches down to δ.
  auto fleet = toy_fleet(2, true);
  fleet.uavs[1].uav.battery_j *= 0.9;
  for (const double delta : {0.1, 0.3}) {
    planner::FleetPlanOptions opt;
    opt.binding = std::vector<int>{0, 1};  // a UGV per UAV
    const auto plan = planner::plan_fleet(fleet, delta, opt);
    ASSERT_EQ(plan.uavs.size(), 2u);
    std::vector<std::unique_ptr<CmdpDecider>> d;
    FleetSimSetup setup;
    for (int i = 0; i < 2; ++i) {
      d.push_back(std::make_unique<CmdpDecider>(plan.uavs[static_cast<std::size_t>(i)].result.policy));
      setup.uavs.push_back({d.back().get(), plan.uavs[static_cast<std::size_t>(i)].ugv, uav_seed(11, i), {},
                            fleet.uavs[static_cast<std::size_t>(i)].id});
    }
    for (const auto& g : fleet.ugvs) setup.ugvs.push_back({g.id, g.chargers, {}});
    const auto trials = simulate_fleet_batch(setup, 0, 1000, 2);
    int failures = 0;
    for (const auto& t : trials) {
      bool failed = false;
      for (const auto& u : t.uavs) failed = failed || u.outcome != planner::TrialOutcome::kCompleted;
      failures += failed ? 1 : 0;
    }
    const Interval ci = wilson_interval(failures, 1000);
    EXPECT_LE(ci.lo, delta) << "delta " << delta << ": " << failures << " of 1000";
  }
}

TEST(FleetConflictRule, WindowsHoldEveryRendezvousTheSinglePairTrialsOrder) {
  // Every rendezvous a policy orders in its own (uncoupled, on-model) trials starts at a decision
  // time and ends its use of the UGV (meeting + T) inside one of its windows.
  const auto fleet = toy_fleet(1, false);
  const auto w = pair_world(fleet, 0, 0);
  const auto r = solve_at(w, 0.2);
  ASSERT_EQ(r.status, planner::SolveStatus::kOptimal);
  const auto windows = planner::rendezvous_windows(*r.model, *r.policy);
  ASSERT_FALSE(windows.empty());
  const CmdpDecider d(r.policy);
  int seen = 0;
  for (std::uint64_t t = 0; t < 200; ++t) {
    const auto tr = simulate_trial(d, 5, t, true);
    for (const auto& e : tr.events) {
      if (!planner::is_rendezvous(e.decision.action)) continue;
      const double from = e.time_s, to = e.time_s + e.decision.rendezvous->meet_after_s + fleet.recharge_s;
      bool inside = false;
      for (const auto& x : windows) inside = inside || (x.from_s <= from + 1e-6 && to <= x.to_s + 1e-6);
      EXPECT_TRUE(inside) << "trial " << t << ": [" << from << ", " << to << "]";
      ++seen;
    }
  }
  EXPECT_GT(seen, 0);
}

TEST(FleetConflictRule, DisjointWindowsOnOneUgvFlyWithoutConflictsAndWithinDelta) {
  // One UGV, two UAVs: uav1 toy's, uav2 with ten times the battery (it never needs the UGV: no
  // windows). The rule accepts the binding; coupled, nobody is ever ordered a committed UGV, and
  // the joint rate's interval reaches down to δ.
  auto fleet = toy_fleet(2, false);
  fleet.uavs[1].uav.battery_j *= 10.0;
  for (const double delta : {0.1, 0.3}) {
    planner::FleetPlanOptions opt;
    opt.conflicts = planner::ConflictRule::kDisjointWindows;
    const auto plan = planner::plan_fleet(fleet, delta, opt);
    ASSERT_EQ(plan.uavs.size(), 2u);
    EXPECT_TRUE(plan.conflict_free);
    EXPECT_FALSE(plan.balanced);
    EXPECT_TRUE(plan.uavs[1].windows.empty());
    EXPECT_FALSE(plan.uavs[0].windows.empty());
    std::vector<std::unique_ptr<CmdpDecider>> d;
    FleetSimSetup setup;
    for (int i = 0; i < 2; ++i) {
      d.push_back(std::make_unique<CmdpDecider>(plan.uavs[static_cast<std::size_t>(i)].result.policy));
      setup.uavs.push_back({d.back().get(), 0, uav_seed(13, i), {}, fleet.uavs[static_cast<std::size_t>(i)].id});
    }
    setup.ugvs.push_back({"ugv1", 1, {}});
    const auto trials = simulate_fleet_batch(setup, 0, 1000, 2);
    int failures = 0;
    for (const auto& t : trials) {
      EXPECT_EQ(t.coupling.conflicts, 0);
      bool failed = false;
      for (const auto& u : t.uavs) failed = failed || u.outcome != planner::TrialOutcome::kCompleted;
      failures += failed ? 1 : 0;
    }
    EXPECT_LE(wilson_interval(failures, 1000).lo, delta) << "delta " << delta << ": " << failures << " of 1000";
  }
}

TEST(FleetConflictRule, OverlappingWindowsAreReportedAndIgnoreKeepsThePlan) {
  const auto fleet = toy_fleet(2, false);  // two identical UAVs, one UGV: the same windows
  planner::FleetPlanOptions opt;
  opt.conflicts = planner::ConflictRule::kIgnore;
  const auto a = planner::plan_fleet(fleet, 0.2, opt);
  EXPECT_FALSE(a.conflict_free);
  EXPECT_EQ(a.conflict_plans, 1);
  opt.conflicts = planner::ConflictRule::kDisjointWindows;
  const auto b = planner::plan_fleet(fleet, 0.2, opt);
  EXPECT_FALSE(b.conflict_free);  // the only binding: kept, marked
  EXPECT_EQ(b.search.binding, a.search.binding);
  EXPECT_EQ(b.certified_time_s, a.certified_time_s);
  EXPECT_TRUE(planner::windows_overlap(a.uavs[0].windows, a.uavs[1].windows));
}

}  // namespace
}  // namespace rdv::mission
