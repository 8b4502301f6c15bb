#pragma once

// Reports of solves and evaluations: the paper's reference numbers, the tables people read,
// JSON for programs, CSV files and the gnuplot scripts that draw them (rdv_plan prints and
// writes what these render; docs/evaluation.md).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/world.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/planner/model_monte_carlo.hpp"
#include "rdv/planner/model_size.hpp"
#include "rdv/planner/policy.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::mission {

/// The paper's reported results for one scenario, from scenarios/reference/paper_results.json
/// (the "scenarios.<name>" object); nullopt when the file or the scenario is missing.
std::optional<nlohmann::json> load_paper_reference(const std::filesystem::path& file, const std::string& scenario);

/// The paper's Fig. 5 column for `delta` ("by_delta" key equal to delta within 1e-9).
std::optional<nlohmann::json> paper_row(const nlohmann::json& reference, double delta);

/// The paper's Table II (failure rate over the first N trials, keyed by N) when `planned` is a
/// delta = 0.1 policy and `reference` has the table; nullopt otherwise.
std::optional<nlohmann::json> paper_convergence(const std::optional<nlohmann::json>& reference,
                                                const planner::PolicyInfo* planned);

// ---------------------------------------------------------------------------------- solve

/// `rdv_plan solve --json`: the scenario, the discretization and the model's size, the policy's
/// info (planner::to_json, with the LP's sizes flat as lp_*), the solve's status, the size
/// estimate (null without one) and the model Monte Carlo check when it ran.
nlohmann::json solve_json(const planner::SolveResult& r, const std::optional<planner::MonteCarloSummary>& mc,
                          const std::optional<planner::ModelSizeEstimate>& est);
/// The summary `rdv_plan solve` prints: the same, one topic a line.
std::string format_solve_summary(const planner::SolveResult& r, const std::optional<planner::MonteCarloSummary>& mc,
                                 const std::optional<planner::ModelSizeEstimate>& est);

/// The start of a solve from a live situation (`solve --from`, docs/solver.md "Replanning"):
/// tour node, time, energy and level, the risk budget, what the model knows beyond the scenario
/// and the expected end (the situation's time plus the solve's `expected_time_s`).
nlohmann::json solve_from_json(const planner::SituationFile& from, const planner::ModelStart& start,
                               double expected_time_s);
/// The same as the two lines `rdv_plan solve --from` prints before the summary.
std::string format_solve_from(const planner::SituationFile& from, const planner::ModelStart& start,
                              double expected_time_s);

// ---------------------------------------------------------------------------------- one trial

/// The events of a recorded trial, two lines a decision (live state; action, draw and
/// probabilities) with the rendezvous and the legs flown below, then the outcome line.
std::string format_trial_events(const TrialResult& r, const common::World& world);

/// The gnuplot script that draws a recorded trial on the road map into `png`: roads, tour,
/// UGV task nodes, the flights, rendezvous points with the state of charge, the UGV's route and
/// detours, the disturbances' extra task points and where the battery ran out. The title is
/// "<scenario>: <caption> - <outcome>, time, distance, rendezvous" and the disturbances.
std::string route_gnuplot(const TrialResult& r, const common::World& world, const common::Disturbances& disturbances,
                          const std::string& caption, const std::filesystem::path& png);

// ---------------------------------------------------------------------------------- evaluation

/// The Fig. 5 rows (failure rate + Wilson 95 %, time over successes and its overhead against
/// the best-range tour, distance and its overhead against the tour length, rendezvous), the
/// LP's planned risk and expected time, off-model share and mean UGV match; with a `paper`
/// column when given.
std::string format_evaluation_table(const EvalSummary& s, const TourBaseline& base, const planner::PolicyInfo* planned,
                                    const nlohmann::json* paper);

nlohmann::json to_json(const EvalSummary& s, const TourBaseline& base, const planner::PolicyInfo* planned);

/// The failure rate and its Wilson interval over the first N trials for each N of `counts`,
/// with the paper's rate beside where `paper` (paper_convergence) has one for that N.
nlohmann::json convergence_json(const std::vector<TrialResult>& trials, EvalMode mode, const std::vector<int>& counts,
                                const nlohmann::json* paper);
/// The same as the table `rdv_plan evaluate --convergence` prints, under its heading.
std::string format_convergence_table(const std::vector<TrialResult>& trials, EvalMode mode,
                                     const std::vector<int>& counts, const nlohmann::json* paper);

/// The replans of a batch flown by `rd` (null: no replanning, the JSON is null): how many, how
/// many had an infeasible budget (the min-risk policy flew) and the largest excess over the
/// budget, how many solves the replan cache did not save, and --replan-every.
nlohmann::json replanning_json(const EvalSummary& s, const ReplanningDecider* rd);
/// The same as the two lines `rdv_plan evaluate` prints, for a batch of `trials` trials.
std::string format_replanning(const EvalSummary& s, int trials, const ReplanningDecider& rd);

// ---------------------------------------------------------------------------------- compare

/// One policy of `rdv_plan compare` (paper Fig. 6): its physical trials and whether it meets
/// the bound (meets_bound).
struct ComparisonRow {
  std::string name;
  EvalSummary s;
  bool meets = false;
};
/// The CSV file: a header, then per policy its success probability with the Wilson interval,
/// durations, rendezvous and meets_bound (0/1).
std::string comparison_csv(const std::vector<ComparisonRow>& rows);
/// The table, the first row the CMDP's, and whether the CMDP meets its bound with a shorter
/// duration than every greedy baseline that meets it.
std::string format_comparison_table(const std::vector<ComparisonRow>& rows);
/// The gnuplot script of the comparison (success probability against 1 - delta, duration
/// against the best-range tour) drawn from `csv` into `png`.
std::string comparison_gnuplot(const std::string& scenario, double delta, int trials, double best_range_time_s,
                               const std::filesystem::path& csv, const std::filesystem::path& png);

// ---------------------------------------------------------------------------------- sweep

/// One delta of `rdv_plan sweep`: the plan (none when `delta` is infeasible) and its physical
/// trials; `solve_s` either way.
struct SweepRow {
  double delta = 0.0;
  bool feasible = false;
  double planned_risk = 0.0;
  double planned_expected_time_s = 0.0;
  EvalSummary s;
  int states = 0;
  double solve_s = 0.0;
};
/// The CSV file's header line and one row a delta (written as they come).
std::string sweep_csv_header();
std::string sweep_csv_row(const SweepRow& row);
/// The table's header line and one line a delta.
std::string sweep_table_header();
std::string format_sweep_row(const SweepRow& row);
/// The gnuplot script of the sweep (duration and failure rate against delta, `trials` physical
/// trials a delta) drawn from `csv` into `png`.
std::string sweep_gnuplot(const std::string& scenario, int trials, const std::filesystem::path& csv,
                          const std::filesystem::path& png);

// ---------------------------------------------------------------------------------- gnuplot

/// Runs `gnuplot script`; returns false (and leaves the script) when gnuplot fails.
bool run_gnuplot(const std::filesystem::path& script);

/// Quotes a string for a gnuplot script.
std::string gnuplot_quote(const std::string& s);

}  // namespace rdv::mission
