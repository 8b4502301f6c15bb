#pragma once

// What the subcommands share on a fleet scenario (docs/evaluation.md, "Fleets"): the fleet
// options, the plan of every UAV (the joint planner or the independent-pairs baseline), and
// flying it (coupled against the shared UGVs, or each UAV with its own copy of its UGV).
// evaluate_fleet.cpp and fleet_commands.cpp (simulate, compare, sweep, render) run on it.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "plan.hpp"
#include "rdv/common/disturbance.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/progress.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
#include "rdv/mission/fleet_simulation.hpp"

namespace rdv::cli {

/// The fleet options of a subcommand; empty strings are the defaults (joint, search, shared,
/// disjoint_windows).
struct FleetArgs {
  std::string planner;   ///< --fleet-planner joint|independent
  std::string binding;   ///< --fleet-binding search|round_robin
  std::vector<std::string> disturbances;  ///< --fleet-disturbance VEHICLE=SPEC
  std::string coupling;  ///< --fleet-coupling shared|none
  std::string conflicts; ///< --fleet-conflicts disjoint_windows|ignore
  bool joint() const { return planner != "independent"; }
  bool shared() const { return coupling != "none"; }
};
/// --fleet-planner (when `with_planner`), --fleet-binding, --fleet-disturbance, --fleet-coupling
/// and --fleet-conflicts on `cmd`.
void add_fleet_options(CLI::App* cmd, FleetArgs& a, bool with_planner = true);
/// On a single-pair scenario: UsageError naming the first fleet option given.
void refuse_fleet_options(const FleetArgs& a);
/// The options of single-pair planning a fleet does not take (--policy, --greedy, --disturbance):
/// UsageError naming it. `command` is the subcommand's name.
void refuse_pair_options(const PlanArgs& a, const char* command);

/// --fleet-disturbance VEHICLE=SPEC, per vehicle id in the fleet's order: the specs of each UGV
/// (its ugv_stop and ugv_speed) and of each UAV (its extra_task, new_task, uav_energy_bias[_from]).
struct FleetDisturbances {
  std::vector<std::vector<std::string>> uav, ugv;
  bool empty() const;
  /// What UAV i bound to UGV g flies: its UGV's and its own (checked against its pair: exit 2).
  common::Disturbances of(int i, int g, const common::Scenario& pair) const;
  /// UGV g's (exit 2 on a bad one).
  common::Disturbances of_ugv(int g) const;
  /// "uav2 extra_task:…; ugv1 ugv_stop:…" (the report's line), and the JSON object vehicle -> specs.
  std::string text(const common::Fleet& fleet) const;
  nlohmann::json json(const common::Fleet& fleet) const;
};
FleetDisturbances parse_fleet_disturbances(const std::vector<std::string>& given, const common::Fleet& fleet);

/// The results of `trials` trials of every UAV of `fleet` are held in memory: checked against
/// --max-memory before they are allocated.
void check_fleet_trials(const common::Fleet& fleet, int trials, const std::string& max_memory);

/// The fleet file of `a` with the planning overrides applied.
common::Fleet load_fleet_with_overrides(const PlanArgs& a);

/// Every UAV's plan: its pair, policy and decider, bound to its UGV, in UAV order. Its
/// `results[i]` is UAV i's FleetUavResult without trials (ids, UGV, seed, planned, δ_i for the
/// joint planner, solve time).
struct FleetPlanned {
  bool joint = true;
  bool shared = true;
  std::vector<mission::FleetUavResult> results;
  std::vector<std::shared_ptr<const common::World>> worlds;      ///< per UAV its pair's world
  std::vector<std::shared_ptr<const mission::Decider>> deciders; ///< per UAV
  std::vector<common::Disturbances> disturbances;                ///< per UAV: its UGV's and its own
  FleetDisturbances fleet_disturbances;
  std::optional<mission::FleetAllocationReport> allocation;      ///< the joint planner's
  std::string decider;
  int battery_levels = 0;
  long long states = 0;
  double plan_wall_s = 0.0;
  /// δ_i of UAV i (δ/n for the baseline).
  double uav_delta(std::size_t i, double delta) const;
};
/// The plan of `fleet` for the joint bound `delta` by the planner `f` names (Infeasible naming the
/// pair or the fleet; UsageError for a baseline given joint-only options). The deciders replan
/// with --replan on.
FleetPlanned plan_fleet_uavs(const common::Fleet& fleet, double delta, const PlanArgs& a, const FleetArgs& f,
                             common::ProgressBar* bar);

/// The coupled trial's setup of a plan (the deciders are the plan's: it must outlive the setup).
mission::FleetSimSetup fleet_setup(const common::Fleet& fleet, const FleetPlanned& p);

/// Trials [0, trials) of a plan: per UAV its trials, in trial order; coupled (p.shared) with the
/// coupling's summary. Sets the UAVs' summaries in p.results.
struct FleetFlown {
  std::vector<std::vector<planner::TrialResult>> trials;
  std::optional<mission::FleetCouplingSummary> coupling;
  double elapsed_s = 0.0;
};
FleetFlown fly_fleet(const common::Fleet& fleet, FleetPlanned& p, int trials, int threads, const std::string& label,
                     common::ProgressBar* bar);

/// The evaluation's summary of a plan flown (mission::summarize_fleet with the planner, the
/// allocation and the coupling set).
mission::FleetEvalSummary summarize_flown(const common::Fleet& fleet, double delta, const FleetPlanned& p,
                                          const FleetFlown& flown);

/// The first line of a fleet report: the fleet, its vehicles, δ, the decider, the seed, the
/// coupling (and `what`: e.g. "5000 trials").
std::string fleet_header(const common::Fleet& fleet, double delta, const FleetPlanned& p, std::uint64_t seed,
                         const std::string& what);
/// The same with the plan's part as given (`plan`: e.g. "joint planner, deltas 0.01 to 0.2"), the
/// coupling and the disturbances.
std::string fleet_header(const common::Fleet& fleet, const std::string& plan, bool shared,
                         const FleetDisturbances& dist, std::uint64_t seed, const std::string& what);

}  // namespace rdv::cli
