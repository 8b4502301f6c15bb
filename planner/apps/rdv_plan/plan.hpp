#pragma once

// What simulate, evaluate, compare, sweep and render share (docs/evaluation.md): the policy
// (solved now, or from --policy, or a greedy baseline), the decider that flies it, and the
// batches of physical trials.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "options.hpp"
#include "rdv/common/disturbance.hpp"
#include "rdv/common/progress.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/policy.hpp"

namespace rdv::cli {

/// Thrown when delta is below the smallest achievable risk: exit code kExitInfeasible.
class Infeasible : public rdv::Error {
 public:
  using rdv::Error::Error;
};

/// The plan of a command that flies one: the scenario or a policy file, a greedy baseline, the
/// seed, the solve's limits and solver, the disturbances and replanning.
struct PlanArgs {
  ScenarioArgs sc;
  std::string policy;
  std::optional<double> greedy;
  std::uint64_t seed = 1;
  std::string max_memory;
  double max_time = 0.0;
  std::string solver = "lp";
  common::Disturbances disturbances;  ///< --disturbance (common/disturbance.hpp)
  std::string replan = "on";
  int replan_every = 0;
  std::string learn_energy = "off";  ///< --learn-energy (docs/solver.md, "Learning the energy model")
};
/// The scenario options, --policy (`allow_policy`), --greedy (`allow_greedy`), --seed,
/// --max-memory, --max-time and --solver on `cmd`.
void add_plan_options(CLI::App* cmd, PlanArgs& a, bool allow_policy, bool allow_greedy);
/// --disturbance SPEC (repeatable): the world changes the policy does not know about.
void add_disturbance_option(CLI::App* cmd, PlanArgs& a);
/// --replan and --replan-every (docs/solver.md, "Replanning").
void add_replan_options(CLI::App* cmd, PlanArgs& a);

/// The scenario with its overrides; UsageError without --scenario.
common::Scenario load_plan_scenario(const PlanArgs& a);

/// A policy solved for `delta` with the solver of `a` (after guard_solve), or Infeasible, or the
/// error of an unproven one. Sets `model` and `solve_s` when not null.
std::shared_ptr<const planner::Policy> solve_policy(std::shared_ptr<const common::World> world, double delta,
                                                    const PlanArgs& a, common::ProgressBar* bar,
                                                    std::shared_ptr<const planner::Cmdp>* model, double* solve_s);
/// The policy of a solve, or Infeasible, or the error of an unproven one; sets `model` when not null.
std::shared_ptr<const planner::Policy> policy_of(const planner::SolveResult& r, double delta,
                                                 std::shared_ptr<const planner::Cmdp>* model);

/// A plan and the decider that flies it.
struct Planned {
  std::shared_ptr<const common::World> world;
  std::shared_ptr<const planner::Policy> policy;  ///< null for a greedy baseline
  std::shared_ptr<const planner::Cmdp> model;     ///< null when loaded from a file (built on demand)
  std::unique_ptr<mission::Decider> decider;
  double solve_s = 0.0;
};
/// The plan of `a`: --policy, else --greedy (when `allow_greedy`), else a solve; flown by the
/// replanning decider with --replan on (and `replan`), else by the policy alone.
Planned plan(const PlanArgs& a, common::ProgressBar* bar, bool allow_greedy = true, bool replan = true);
/// The decider of plan() for a solved `policy` (and its `model`, may be null): the replanning
/// decider with --replan on (and `replan`), else the policy alone.
std::unique_ptr<mission::Decider> policy_decider(std::shared_ptr<const planner::Policy> policy,
                                                 std::shared_ptr<const planner::Cmdp> model, const PlanArgs& a,
                                                 bool replan);

/// The results of `n` trials are held in memory (one TrialResult each): checked against
/// --max-memory before they are allocated.
void check_trials(const char* option, int n, const std::string& max_memory);

/// Trials [0, `trials`) of `seed` flown by `d` on `threads` threads (0: all cores) under
/// `disturbances`, their progress on `bar` (may be null) as phase `label`; their wall time in
/// `elapsed` when not null.
std::vector<planner::TrialResult> run_trials(const mission::Decider& d, int trials, std::uint64_t seed, int threads,
                                             const std::string& label, common::ProgressBar* bar, double* elapsed,
                                             const common::Disturbances& disturbances = {});

/// --out, or `fallback` without it.
inline std::string out_prefix(const std::string& out, const std::string& fallback) {
  return out.empty() ? fallback : out;
}

/// Writes `text` to `path` (a CSV file or a gnuplot script; gnuplot reports one it cannot read).
void write_text(const std::filesystem::path& path, const std::string& text);

/// Closes `csv_out`, a CSV file `csv` written row by row (StorageError when it was not all
/// written), writes `script(png)` to PREFIX.gp and runs gnuplot on it into PREFIX.png, and prints
/// "wrote CSV, PNG" (or that gnuplot failed, naming the script). Whether it plotted.
bool plot_csv(std::ofstream& csv_out, const std::filesystem::path& csv, const std::string& prefix,
              const std::function<std::string(const std::filesystem::path& png)>& script);

/// Seconds since `t` on the steady clock.
double seconds_since(std::chrono::steady_clock::time_point t);

}  // namespace rdv::cli
