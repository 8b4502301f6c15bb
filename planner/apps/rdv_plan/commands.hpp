#pragma once

// The subcommands of rdv_plan, one file each: add_X registers X and its options on `app`,
// filling `a` when parsed; run_X runs it and returns the exit code (options.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "options.hpp"
#include "plan.hpp"

namespace rdv::cli {

struct ValidateArgs {
  std::string scenario;
};
CLI::App* add_validate(CLI::App& app, ValidateArgs& a);
int run_validate(const ValidateArgs& a);

struct SolveArgs {
  ScenarioArgs sc;
  std::string out;
  bool json = false;
  bool cold = false;
  int mc_trials = 0;
  std::uint64_t seed = 1;
  std::string max_memory;
  double max_time = 0.0;
  std::string from;
};
CLI::App* add_solve(CLI::App& app, SolveArgs& a);
int run_solve(const SolveArgs& a);

struct DecideArgs {
  std::string policy;
  std::string scenario;
};
CLI::App* add_decide(CLI::App& app, DecideArgs& a);
int run_decide(const DecideArgs& a);

struct SimulateArgs {
  PlanArgs plan;
  std::uint64_t trial = 0;
  bool json = false;
};
CLI::App* add_simulate(CLI::App& app, SimulateArgs& a);
int run_simulate(const SimulateArgs& a);

struct EvaluateArgs {
  PlanArgs plan;
  int trials = 5000;
  std::string mode = "physical";
  int threads = 0;
  std::string convergence;
  std::string paper_results;
  bool json = false;
  /// A fleet's planner and binding (evaluate_fleet.cpp); empty: the defaults (joint, search).
  std::string fleet_planner;
  std::string fleet_binding;
  /// --fleet-disturbance VEHICLE=SPEC: a disturbance of one of the fleet's vehicles.
  std::vector<std::string> fleet_disturbances;
  /// --fleet-coupling shared|none: the UAVs fly against the same UGVs (default) or each against its own copy.
  std::string fleet_coupling;
  /// --fleet-conflicts disjoint_windows|ignore: the joint planner's conflict rule (docs/solver.md).
  std::string fleet_conflicts;
};
CLI::App* add_evaluate(CLI::App& app, EvaluateArgs& a);
int run_evaluate(const EvaluateArgs& a);
/// evaluate on a fleet scenario: the joint planner or the independent-pairs baseline (evaluate_fleet.cpp).
int run_evaluate_fleet(const EvaluateArgs& a);

struct CompareArgs {
  PlanArgs plan;
  int trials = 2000;
  std::string thresholds = "0.4,0.5,0.6,0.7";
  int threads = 0;
  std::string out;
};
CLI::App* add_compare(CLI::App& app, CompareArgs& a);
int run_compare(const CompareArgs& a);

struct SweepArgs {
  PlanArgs plan;
  std::string deltas = "0.01:0.5:0.01";
  int trials = 1000;
  int threads = 0;
  std::string out;
};
CLI::App* add_sweep(CLI::App& app, SweepArgs& a);
int run_sweep(const SweepArgs& a);

struct RenderArgs {
  PlanArgs plan;
  std::uint64_t trial = 0;
  std::string out;
};
CLI::App* add_render(CLI::App& app, RenderArgs& a);
int run_render(const RenderArgs& a);

}  // namespace rdv::cli
