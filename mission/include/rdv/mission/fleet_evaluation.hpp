#pragma once

// The "independent pairs" baseline of a fleet (docs/evaluation.md, "Fleets: independent
// pairs"): UAV i is bound to UGV i mod m and flies today's single-pair policy, solved for
// δ/n (n UAVs; the union bound gives P(any UAV fails) <= Σ δ/n = δ), blind to the other UAVs.
// Several UAVs may count on the same UGV at the same time: the joint planner must fix that,
// this baseline only measures what the pairs promise. Each pair is the single-pair Scenario
// common::Fleet::pair builds, solved and flown by the single-pair machinery (solve,
// simulate_batch); this file only binds, seeds and summarizes.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/fleet.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/planner/policy.hpp"

namespace rdv::mission {

/// The UGV index of every UAV: UAV i -> UGV i mod `ugvs`.
std::vector<int> round_robin_binding(int uavs, int ugvs);

/// The risk bound of each pair: δ / n (the union bound over the n UAVs).
inline double pair_delta(double delta, int uavs) { return delta / static_cast<double>(uavs); }

/// The seed of UAV `uav`'s trials: UAV 0 flies `seed` itself (a one-UAV fleet flies the draws of
/// single-pair evaluate), UAV i > 0 common::mix64(seed ^ common::mix64(i)), so that no two UAVs
/// of a trial share an energy or decision stream.
std::uint64_t uav_seed(std::uint64_t seed, int uav);

/// One UAV of the baseline: its pair, its trials' summary, its plan.
struct FleetUavResult {
  std::string uav_id;
  std::string ugv_id;
  int ugv = 0;                ///< index of the UGV it is bound to
  std::uint64_t seed = 0;     ///< uav_seed
  EvalSummary summary;        ///< its own trials (its failure rate against δ/n)
  TourBaseline base;          ///< its tour at best range
  planner::PolicyInfo planned;  ///< its pair's solve
  double solve_s = 0.0;
};

struct FleetEvalSummary {
  std::string fleet;
  std::string hash;
  double delta = 0.0;       ///< the joint bound
  double pair_delta = 0.0;  ///< δ / n, each pair's
  int trials = 0;
  std::vector<FleetUavResult> uavs;
  /// Trial t fails jointly when any UAV failed in its trial t.
  int joint_failures = 0;
  double joint_failure_rate = 0.0;
  Interval joint_failure_rate_ci95;
  /// The planned joint risk under independence, 1 - Π(1 - risk_i), and the union bound Σ risk_i.
  double planned_joint_risk_independent = 0.0;
  double planned_joint_risk_union = 0.0;
  /// Over all trials (a failed UAV's time is its time to depletion): the sum of the tour times
  /// and their maximum (the makespan), averaged.
  double avg_sum_time_all_s = 0.0;
  double avg_makespan_all_s = 0.0;
  /// Over the trials where every UAV completed (0 when none did).
  int joint_successes = 0;
  double avg_sum_time_success_s = 0.0;
  double avg_makespan_success_s = 0.0;
  /// Per UGV: the UAVs bound to it (indices) and their rendezvous per trial (all trials).
  std::vector<std::string> ugv_ids;
  std::vector<std::vector<int>> ugv_uavs;
  std::vector<double> avg_rendezvous_per_ugv;
  double elapsed_s = 0.0;  ///< wall time of all trials
};

/// The summary of the baseline: `results[i]` is UAV i's result (its summary filled in), its
/// trials `trials[i]` (the same count for every UAV, in trial order).
FleetEvalSummary summarize_fleet(const common::Fleet& fleet, double delta, std::vector<FleetUavResult> results,
                                 const std::vector<std::vector<TrialResult>>& trials);

/// One JSON object (docs/evaluation.md lists its fields).
nlohmann::json to_json(const FleetEvalSummary& s);
/// The text report: the binding (with a note for every UGV several UAVs count on), per-UAV rows,
/// the joint rows.
std::string format_fleet_report(const FleetEvalSummary& s);

}  // namespace rdv::mission
