#pragma once

// Monte Carlo evaluation of a policy or baseline: physical (simulate_batch) or model
// (sampling the CMDP's own transitions), summarized like the paper's Fig. 5 table.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rdv/planner/cmdp.hpp"
#include "rdv/planner/policy.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::mission {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

/// Wilson score interval of a binomial proportion x / n (z = 1.96: 95 %).
Interval wilson_interval(long long x, long long n, double z = 1.959963984540054);

enum class EvalMode { kPhysical, kModel };
const char* to_string(EvalMode m);

struct EvalSummary {
  EvalMode mode = EvalMode::kPhysical;
  int trials = 0;
  int failures = 0;
  double failure_rate = 0.0;
  Interval failure_rate_ci95;
  double failure_rate_se = 0.0;
  int successes = 0;
  double avg_time_success_s = 0.0;  ///< over completed trials (the paper's "average route travel time")
  double sd_time_success_s = 0.0;
  double avg_time_all_s = 0.0;  ///< over all trials (time to depletion for failures)
  double time_all_se_s = 0.0;
  double avg_distance_success_m = 0.0;
  double avg_rendezvous_success = 0.0;  ///< over completed trials
  double avg_rendezvous_all = 0.0;
  long long decisions = 0;
  double off_model_share = 0.0;   ///< share of live decisions that were off_model
  double mean_ugv_match_m = 0.0;  ///< mean road distance live UGV -> matched built UGV state
  /// Replans from the live state (docs/solver.md, "Replanning"), over all trials; of those, the
  /// ones whose budget was infeasible (the min-risk policy flew), and the largest excess of such
  /// a replan's risk over its budget (0: none).
  long long replans = 0;
  long long infeasible_replans = 0;
  double max_replan_excess = 0.0;
  /// Learning the energy model (trials whose planner learned it): how many, their replans on the
  /// estimate, and the final posterior mean's average and spread over those trials, with the
  /// average posterior sd.
  int learned_trials = 0;
  long long learning_replans = 0;
  double energy_mean_avg = 0.0;
  double energy_mean_sd = 0.0;
  double energy_sd_avg = 0.0;
  double elapsed_s = 0.0;         ///< wall time of the trials
};

/// Summary of the first `count` trials (all when count < 0), in trial order.
EvalSummary summarize(const std::vector<TrialResult>& trials, EvalMode mode, int count = -1);

/// The chance constraint holds within the 95 % interval: the failure rate's Wilson interval
/// reaches down to delta (a policy flying exactly delta passes, whichever side of delta its
/// sample lands on; one significantly above delta fails).
inline bool meets_bound(const EvalSummary& s, double delta) { return s.failure_rate_ci95.lo <= delta; }

/// Model-mode trials: the CMDP's own transitions sampled under `policy` (trial t, step j
/// draws from CounterRng(seed, t, j), as model_monte_carlo). Time is the LP's cost (full
/// action durations, also for the failing action), distance the model's leg lengths.
/// Parallel and identical for any thread count. `progress`: the phase "model trials", in trials.
std::vector<TrialResult> model_trials(const planner::Cmdp& m, const planner::Policy& policy, std::uint64_t seed, int trials,
                                      int threads = 0, common::Progress* progress = nullptr);

/// The mission without battery limits: the tour at best-range speed.
struct TourBaseline {
  double length_m = 0.0;
  double time_br_s = 0.0;
};
TourBaseline tour_baseline(const common::Scenario& s);

}  // namespace rdv::mission
