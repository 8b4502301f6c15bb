#pragma once

// What the subcommands of rdv_plan share: exit codes, the scenario and its overrides, and the
// solve's limits (--max-memory, --max-time) with the guard that checks them.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/progress.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/world.hpp"
#include "rdv/planner/model_size.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::cli {

/// Exit codes of rdv_plan.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitUsage = 2;  ///< bad command line (also every CLI11 parse error)
inline constexpr int kExitInfeasible = 3;

/// A bad command line found after parsing (e.g. an unparsable --deltas list): exit kExitUsage.
class UsageError : public rdv::Error {
 public:
  using rdv::Error::Error;
};

/// Ranges of the counting options (docs/input_validation.md).
inline constexpr long long kMaxIndex = 9'223'372'036'854'775'807LL;  ///< --seed, --trial: no wrap from "-1"
inline constexpr long long kMaxTrials = 2'147'483'647LL;             ///< the type's limit; memory is checked too
inline constexpr long long kMaxThreads = 1024;
inline constexpr int kMaxSweepPoints = 1000;  ///< each point is a solve and a trial batch

/// --max-memory on `cmd` (a size such as 8G; default 80 % of the available memory).
void add_max_memory_option(CLI::App* cmd, std::string& value);
/// The parsed --max-memory in bytes (the machine's default when empty).
std::uint64_t max_memory_bytes(const std::string& value);
/// The model-size guard's limit for a solve at `battery_levels`, 0 for none: the guard runs when
/// --max-memory is given, or for grids finer than kGuardFreeLevels (the pilots cost about a
/// second; the shipped grids, at most 101 levels, peak below 1 GiB: docs/input_validation.md).
inline constexpr int kGuardFreeLevels = 101;
std::uint64_t model_guard_bytes(const std::string& value, int battery_levels);

/// --max-time on `cmd`: refuse a solve estimated above S seconds (default 0: no limit).
void add_max_time_option(CLI::App* cmd, double& value);
/// The estimated solve time above which it is printed on stderr before the solve.
inline constexpr double kAnnounceSolveS = 5.0;
/// The model-size and time guard before a solve (docs/input_validation.md): when it runs (grids
/// finer than kGuardFreeLevels, or --max-memory or --max-time given), the estimate, checked
/// against both limits (ModelTooLarge, SolveTooLong: exit 1), its time printed on stderr when
/// above kAnnounceSolveS; nothing otherwise.
std::optional<planner::ModelSizeEstimate> guard_solve(const std::shared_ptr<const common::World>& world,
                                                      const planner::Discretization& disc, double delta,
                                                      const std::string& max_memory, double max_time_s);
/// The progress of a solve: `progress` and the sizes the estimate expects, when there is one.
void set_solve_progress(planner::SolveOptions& opt, common::Progress* progress,
                        const std::optional<planner::ModelSizeEstimate>& est);

/// The scenario and the planning overrides (common::ScenarioOverrides) every command that solves takes.
struct ScenarioArgs : common::ScenarioOverrides {
  std::string scenario;
};
/// --scenario (required or not), --delta, --battery-levels, --ugv-resolution, --ugv-model and
/// --battery-rounding on `cmd`.
void add_scenario_options(CLI::App* cmd, ScenarioArgs& a, bool required);
/// The scenario file with the overrides of `a` applied.
inline common::Scenario load_with_overrides(const ScenarioArgs& a) { return common::load_with_overrides(a.scenario, a); }

/// A comma-separated list of finite numbers; UsageError naming `what` otherwise.
std::vector<double> parse_double_list(const std::string& s, const char* what);

/// printf(f, v) as a string.
std::string fmtd(const char* f, double v);

}  // namespace rdv::cli
