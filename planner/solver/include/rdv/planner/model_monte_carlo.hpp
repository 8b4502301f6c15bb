#pragma once

#include <cstdint>

#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/trial.hpp"

namespace rdv::planner {

struct MonteCarloSummary {
  int trials = 0;
  int failures = 0;
  double failure_rate = 0.0;
  double failure_rate_se = 0.0;  ///< standard error of the failure rate
  double mean_time_s = 0.0;      ///< over all trials (the LP's objective counts failing actions too)
  double time_se_s = 0.0;
  double mean_rendezvous = 0.0;
};

/// One trial on the model's own transitions under `policy`: step j of trial t draws the action
/// and the outcome from CounterRng(seed, t, j). Its time counts every action taken in full,
/// the failing one too (the LP's objective); its distance is the model's leg lengths.
TrialResult model_trial(const Cmdp& m, const StochasticPolicy& policy, std::uint64_t seed, std::uint64_t t);

/// Samples the model's own transitions under `policy` (counter-based: trial t, step j draws
/// from (seed, t, j)); its averages estimate the LP's risk and expected time.
MonteCarloSummary model_monte_carlo(const Cmdp& m, const StochasticPolicy& policy, int trials, std::uint64_t seed);

}  // namespace rdv::planner
