#pragma once

// The evaluation of a fleet (docs/evaluation.md, "Fleets"): its two planners flown the same
// way. The "independent pairs" baseline: UAV i is bound to UGV i mod m and flies today's
// single-pair policy, solved for δ/n (n UAVs; the union bound gives P(any UAV fails) <= Σ δ/n =
// δ), blind to the other UAVs. The joint planner (planner/fleet_allocation.hpp): the binding
// searched and δ allocated by one common multiplier, Σ δ_i <= δ, each UAV's part certified by
// its exact single-pair solve at δ_i. Either way each UAV flies its pair's single-pair Scenario
// (common::Fleet::pair) in the single-pair physical simulator, as if its UGV served it alone:
// several UAVs may count on the same UGV at the same time (neither planner models that yet).
// This file only binds, seeds and summarizes.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/fleet.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/fleet_simulation.hpp"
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
  /// The risk bound its pair was solved for: δ/n for the baseline (summarize_fleet's default),
  /// δ_i for the joint planner.
  std::optional<double> delta;
  bool mixed = false;  ///< joint: its δ_i lies strictly between its policies of least and most risk at λ*
};

/// The joint planner's allocation and binding search, as reported (planner::FleetPlan).
struct FleetAllocationReport {
  std::string status;                ///< planner::AllocationStatus
  double lambda = 0.0;               ///< the common multiplier λ*
  double delta_sum = 0.0;            ///< Σ δ_i <= δ
  double relaxed_time_s = 0.0;       ///< Σ V_i(δ_i) of the allocation
  double certified_time_s = 0.0;     ///< Σ of the exact solves' expected times
  double lower_bound = 0.0;          ///< the binding's joint dual bound
  double gap = 0.0;                  ///< (certified − lower_bound) / certified
  std::optional<double> binding_gap; ///< against the relaxation over every binding (a search)
  double relaxed_lower_bound = 0.0;  ///< that relaxation's dual bound
  std::string binding;               ///< "search" or "round_robin"
  std::string search;                ///< "exhaustive", "local" or "fixed"
  std::int64_t bindings = 0;
  int scored = 0;
  std::int64_t pruned = 0;
  double round_robin_time_s = 0.0;   ///< Σ E[T] of the round-robin binding under the joint allocation
  int passes = 0;
  int reallocated = 0;               ///< UAVs certified at a δ_i lowered by <= 1e-8 relative
  bool lagrangian_only = false;      ///< the UAVs' solves are the Lagrangian's alone (--solver lagrangian)
  std::string conflict_rule = "ignore";  ///< planner::ConflictRule
  bool conflict_free = true;         ///< no two UAVs on one UGV with overlapping rendezvous windows
  int conflict_plans = 1;            ///< plans certified under the rule
  bool balanced = false;             ///< the rule's fallback chose the binding (at most ceil(n / m) UAVs per UGV)
  double models_s = 0.0, search_s = 0.0, certify_s = 0.0;
};

/// What the shared UGVs did over a coupled evaluation's trials (fleet_simulation.hpp), per trial.
struct FleetCouplingSummary {
  double conflicts_per_trial = 0.0;      ///< rendezvous ordered while the UGV was committed to another UAV
  int trials_with_conflict = 0;
  double charger_waits_per_trial = 0.0;  ///< charges delayed by a charger busy with another UAV
  double charger_wait_s_per_trial = 0.0; ///< the seconds of those delays, summed over the UAVs
  double late_wait_s_per_trial = 0.0;    ///< seconds on the ground past the commanded meeting time, for any reason
};
/// The coupling's summary of `trials`.
FleetCouplingSummary summarize_coupling(const std::vector<FleetTrial>& trials);

struct FleetEvalSummary {
  std::string fleet;
  std::string hash;
  std::string planner = "independent_pairs";  ///< or "joint"
  double delta = 0.0;       ///< the joint bound
  double pair_delta = 0.0;  ///< δ / n, each pair's (the baseline's)
  /// Σ of the UAVs' planned expected tour times (their solves' E[T_i]: the objective).
  double planned_sum_time_s = 0.0;
  std::optional<FleetAllocationReport> allocation;  ///< the joint planner's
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
  /// "shared" (one trial flies every UAV against the same UGVs: fleet_simulation.hpp) or "none"
  /// (each UAV with its own copy of its UGV); the caller sets it and, when shared, `coupling`.
  std::string coupling = "none";
  std::optional<FleetCouplingSummary> shared;
};

/// The summary of a fleet's trials: `results[i]` is UAV i's result (its summary filled in; a
/// missing `delta` is δ/n), its trials `trials[i]` (the same count for every UAV, in trial
/// order). The joint planner's caller sets `planner` and `allocation` afterwards.
FleetEvalSummary summarize_fleet(const common::Fleet& fleet, double delta, std::vector<FleetUavResult> results,
                                 const std::vector<std::vector<TrialResult>>& trials);

/// One JSON object (docs/evaluation.md lists its fields).
nlohmann::json to_json(const FleetEvalSummary& s);
/// The joint planner's allocation as `evaluate --json` gives it (its `allocation` object).
nlohmann::json to_json(const FleetAllocationReport& a);
/// The text report: the planner and binding (with a note for every UGV several UAVs count on),
/// per-UAV rows, the joint rows.
std::string format_fleet_report(const FleetEvalSummary& s);
/// Its head alone: the planner (the joint planner's allocation, binding search and conflict rule,
/// or the baseline's split) and which UAVs every UGV serves.
std::string format_fleet_plan(const FleetEvalSummary& s);

/// One fleet evaluation a row (`compare` a planner a row, `sweep` a delta a row): the CSV's
/// header for the UAVs `uav_ids` and its row labelled `label` (the planner, or the delta), or,
/// without a summary, the row of a plan that was infeasible (`plan_s` either way).
std::string fleet_rows_csv_header(const std::vector<std::string>& uav_ids);
std::string fleet_row_csv(const std::string& label, const FleetEvalSummary* s, double plan_s);
/// The same as a table: its header line and one line a row (joint failure rate, its Wilson
/// interval and whether it reaches δ; planned Σ E[T]; Σ tour times and makespan over all trials
/// and over the trials all completed; UGV conflicts; per UAV its failure rate / δ_i).
std::string format_fleet_rows_header();
std::string format_fleet_row(const std::string& label, const FleetEvalSummary* s, double plan_s);
/// The gnuplot script of a fleet's δ sweep drawn from `csv` (fleet_rows_csv) into `png`: the
/// joint failure rate with its interval against y = δ, and Σ tour times and makespan against δ.
std::string fleet_sweep_gnuplot(const std::string& fleet, const std::string& planner, int trials,
                                const std::filesystem::path& csv, const std::filesystem::path& png);

/// One UAV of one fleet trial as `simulate` reports it (its result is the trial's).
struct FleetTrialUav {
  std::string uav_id;
  std::string ugv_id;
  int ugv = 0;
  double delta_i = 0.0;                  ///< the risk bound its policy was solved for
  const common::World* world = nullptr;  ///< its pair's world (the events' road network and UGV)
};
/// One fleet trial (`trial.uavs[i]` with its events is UAV i's) as `simulate --json` prints it:
/// `uavs` (per UAV single-pair simulate's object, to_json(TrialResult, World), with `uav_id`,
/// `ugv_id`, `delta_i`), `ugvs` (per UGV its UAVs and rendezvous), `coupling` ("shared" or
/// "none"), for a coupled trial `shared_ugvs` (conflicts, charger waits and their seconds, waits
/// past the meeting), `sum_time_s`, `makespan_s`, `joint_outcome` (uav_depleted when any UAV was)
/// and `failed_uavs`. Uncoupled, `trial.coupling` holds only the rendezvous per UGV.
nlohmann::json fleet_trial_json(const FleetTrial& trial, const std::vector<FleetTrialUav>& uavs,
                                const std::vector<std::string>& ugv_ids, bool coupled);
/// The same as text: per UAV a heading line, its events and outcome (format_trial_events) and its
/// decisions and replans; then the UGVs' rendezvous, the coupling and the sum and makespan.
std::string format_fleet_trial(const FleetTrial& trial, const std::vector<FleetTrialUav>& uavs,
                               const std::vector<std::string>& ugv_ids, bool coupled);

/// The gnuplot script that draws one fleet trial (its events recorded) on the road map into
/// `png` (reporting_trial.cpp): every UGV's patrol route (`ugv_worlds[j]`: a pair world of UGV j),
/// its task nodes and its detours to this trial's rendezvous (from the plans of the UAVs bound to
/// it), every UAV's tour and flights with its rendezvous points and state of charge, and where a
/// battery ran out; the legend gives each UAV's outcome, time and rendezvous.
std::string fleet_route_gnuplot(const FleetTrial& trial, const std::vector<FleetTrialUav>& uavs,
                                const std::vector<std::string>& ugv_ids,
                                const std::vector<const common::World*>& ugv_worlds, const std::string& title,
                                const std::filesystem::path& png);

}  // namespace rdv::mission
