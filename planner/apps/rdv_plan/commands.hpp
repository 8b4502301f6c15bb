#pragma once

// The subcommands of rdv_plan, one file each: add_X registers X and its options on `app`,
// filling `a` when parsed; run_X runs it and returns the exit code (options.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "fleet.hpp"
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
  FleetArgs fleet;
};
CLI::App* add_simulate(CLI::App& app, SimulateArgs& a);
int run_simulate(const SimulateArgs& a);
/// simulate on a fleet scenario: one coupled trial of the fleet's plan (fleet_commands.cpp).
int run_simulate_fleet(const SimulateArgs& a);

struct EvaluateArgs {
  PlanArgs plan;
  int trials = 5000;
  std::string mode = "physical";
  int threads = 0;
  std::string convergence;
  std::string paper_results;
  bool json = false;
  /// A fleet's planner, binding, disturbances, coupling and conflict rule (fleet.hpp).
  FleetArgs fleet;
};
CLI::App* add_evaluate(CLI::App& app, EvaluateArgs& a);
int run_evaluate(const EvaluateArgs& a);
/// evaluate on a fleet scenario: the joint planner or the independent-pairs baseline (evaluate_fleet.cpp).
int run_evaluate_fleet(const EvaluateArgs& a);

struct CompareArgs {
  PlanArgs plan;
  int trials = 2000;
  std::string thresholds;  ///< empty: 0.4,0.5,0.6,0.7 (a single pair's)
  int threads = 0;
  std::string out;
  FleetArgs fleet;  ///< its planner is not taken: compare flies both
};
CLI::App* add_compare(CLI::App& app, CompareArgs& a);
int run_compare(const CompareArgs& a);
/// compare on a fleet scenario: the joint planner against the independent-pairs baseline (fleet_commands.cpp).
int run_compare_fleet(const CompareArgs& a);

struct SweepArgs {
  PlanArgs plan;
  std::string deltas = "0.01:0.5:0.01";
  int trials = 1000;
  int threads = 0;
  std::string out;
  FleetArgs fleet;
};
CLI::App* add_sweep(CLI::App& app, SweepArgs& a);
int run_sweep(const SweepArgs& a);
/// sweep on a fleet scenario: the fleet's planner at every delta (fleet_commands.cpp).
int run_sweep_fleet(const SweepArgs& a, const std::vector<double>& deltas);
/// --deltas: lo:hi:step or a comma-separated list, each a risk bound (sweep.cpp).
std::vector<double> parse_deltas(const std::string& s);

struct RenderArgs {
  PlanArgs plan;
  std::uint64_t trial = 0;
  std::string out;
  FleetArgs fleet;
};
CLI::App* add_render(CLI::App& app, RenderArgs& a);
int run_render(const RenderArgs& a);
/// render on a fleet scenario: one coupled trial, every UAV and UGV on one map (fleet_commands.cpp).
int run_render_fleet(const RenderArgs& a);

}  // namespace rdv::cli
