#include "rdv/mission/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "rdv/common/error.hpp"
#include "rdv/planner/model_monte_carlo.hpp"

namespace rdv::mission {

Interval wilson_interval(long long x, long long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(x) / nn;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  // Exact ends at x = 0 and x = n (the formula gives them only up to rounding).
  return {x == 0 ? 0.0 : std::max(0.0, centre - half), x == n ? 1.0 : std::min(1.0, centre + half)};
}

const char* to_string(EvalMode m) { return m == EvalMode::kPhysical ? "physical" : "model"; }

EvalSummary summarize(const std::vector<TrialResult>& trials, EvalMode mode, int count) {
  EvalSummary s;
  s.mode = mode;
  const int n = count < 0 ? static_cast<int>(trials.size()) : std::min<int>(count, static_cast<int>(trials.size()));
  s.trials = n;
  double t_ok = 0.0, t_ok2 = 0.0, t_all = 0.0, t_all2 = 0.0, d_ok = 0.0, r_ok = 0.0, r_all = 0.0, match = 0.0;
  long long off = 0;
  double e_sum = 0.0, e_sum2 = 0.0, e_sd = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto& r = trials[static_cast<std::size_t>(i)];
    t_all += r.total_time_s;
    t_all2 += r.total_time_s * r.total_time_s;
    r_all += r.rendezvous_count;
    s.decisions += r.decisions;
    off += r.off_model;
    match += r.ugv_match_sum_m;
    s.replans += r.replans;
    s.infeasible_replans += r.infeasible_replans;
    s.max_replan_excess = std::max(s.max_replan_excess, r.max_replan_excess);
    if (r.learned) {
      ++s.learned_trials;
      s.learning_replans += r.learning_replans;
      e_sum += r.energy_mean;
      e_sum2 += r.energy_mean * r.energy_mean;
      e_sd += r.energy_sd;
    }
    if (r.outcome == TrialOutcome::kCompleted) {
      ++s.successes;
      t_ok += r.total_time_s;
      t_ok2 += r.total_time_s * r.total_time_s;
      d_ok += r.distance_m;
      r_ok += r.rendezvous_count;
    } else {
      ++s.failures;
    }
  }
  if (s.learned_trials > 0) {
    const double m = s.learned_trials;
    s.energy_mean_avg = e_sum / m;
    s.energy_mean_sd = std::sqrt(std::max(0.0, e_sum2 / m - s.energy_mean_avg * s.energy_mean_avg));
    s.energy_sd_avg = e_sd / m;
  }
  if (n > 0) {
    s.failure_rate = static_cast<double>(s.failures) / n;
    s.failure_rate_se = std::sqrt(s.failure_rate * (1.0 - s.failure_rate) / n);
    s.failure_rate_ci95 = wilson_interval(s.failures, n);
    s.avg_time_all_s = t_all / n;
    s.time_all_se_s = std::sqrt(std::max(0.0, t_all2 / n - s.avg_time_all_s * s.avg_time_all_s) / n);
    s.avg_rendezvous_all = r_all / n;
  }
  if (s.successes > 0) {
    const double k = s.successes;
    s.avg_time_success_s = t_ok / k;
    s.sd_time_success_s = std::sqrt(std::max(0.0, t_ok2 / k - s.avg_time_success_s * s.avg_time_success_s));
    s.avg_distance_success_m = d_ok / k;
    s.avg_rendezvous_success = r_ok / k;
  }
  if (s.decisions > 0) {
    s.off_model_share = static_cast<double>(off) / static_cast<double>(s.decisions);
    s.mean_ugv_match_m = match / static_cast<double>(s.decisions);
  }
  return s;
}

std::vector<TrialResult> model_trials(const planner::Cmdp& m, const planner::Policy& policy, std::uint64_t seed, int trials,
                                      int threads, common::Progress* progress) {
  if (policy.state_count() != m.state_count()) throw InputError("model_trials: the policy was not built on this model");
  common::progress_begin(progress, "model trials", trials, "trials");
  std::vector<TrialResult> out(static_cast<std::size_t>(std::max(0, trials)));
  int nt = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  nt = std::max(1, std::min(nt, std::max(1, trials / 64)));
  std::atomic<int> next{0};
  auto work = [&] {
    for (;;) {
      const int b = next.fetch_add(64);
      if (b >= trials) return;
      for (int i = b; i < std::min(trials, b + 64); ++i)
        out[static_cast<std::size_t>(i)] = planner::model_trial(m, policy.probs, seed, static_cast<std::uint64_t>(i));
      common::progress_add(progress, std::min(trials, b + 64) - b);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < nt; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  common::progress_end(progress);
  return out;
}

TourBaseline tour_baseline(const common::Scenario& s) {
  TourBaseline b;
  b.length_m = s.tour_length_m();
  b.time_br_s = b.length_m / s.uav.speed_br_mps;
  return b;
}

}  // namespace rdv::mission
