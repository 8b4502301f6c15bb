#include "rdv/planner/model_monte_carlo.hpp"

#include <algorithm>
#include <cmath>

#include "rdv/common/rng.hpp"

namespace rdv::planner {

TrialResult model_trial(const Cmdp& m, const StochasticPolicy& policy, std::uint64_t seed, std::uint64_t t) {
  TrialResult r;
  r.trial = t;
  int s = m.initial_state();
  for (int step = 0; s >= 0; ++step) {
    common::CounterRng rng(seed, t, static_cast<std::uint64_t>(step));
    const auto& pi = policy[static_cast<std::size_t>(s)];
    const double ua = rng.uniform();
    int a = 0;
    double acc = pi[0];
    while (a + 1 < kNumActions && !(ua < acc)) acc += pi[static_cast<std::size_t>(++a)];
    const std::size_t c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
    const int g = m.state_g[static_cast<std::size_t>(s)];
    const UgvStep& st = m.ugv_steps[static_cast<std::size_t>(g)][static_cast<std::size_t>(a)];
    ++r.decisions;
    r.total_time_s += m.cost[c];
    r.distance_m += st.first_leg_m + st.second_leg_m;
    if (is_rendezvous(static_cast<Action>(a))) ++r.rendezvous_count;
    double u = rng.uniform();
    if (u < m.p_fail[c]) {
      r.outcome = TrialOutcome::kUavDepleted;
      r.depleted_at_k = m.ugv[static_cast<std::size_t>(g)].k;
      return r;
    }
    u -= m.p_fail[c];
    int next = -1;
    m.for_each_successor(static_cast<std::int64_t>(c), [&](std::int32_t s2, double p) {
      if (next >= 0) return;
      if (u < p) next = s2;
      else u -= p;
    });
    s = next;
  }
  r.outcome = TrialOutcome::kCompleted;
  return r;
}

MonteCarloSummary model_monte_carlo(const Cmdp& m, const StochasticPolicy& policy, int trials, std::uint64_t seed) {
  MonteCarloSummary out;
  out.trials = trials;
  double sum_t = 0.0;
  double sum_t2 = 0.0;
  double sum_r = 0.0;
  for (int t = 0; t < trials; ++t) {
    const TrialResult r = model_trial(m, policy, seed, static_cast<std::uint64_t>(t));
    if (r.outcome == TrialOutcome::kUavDepleted) ++out.failures;
    sum_t += r.total_time_s;
    sum_t2 += r.total_time_s * r.total_time_s;
    sum_r += r.rendezvous_count;
  }
  const double n = trials;
  out.failure_rate = out.failures / n;
  out.failure_rate_se = std::sqrt(out.failure_rate * (1.0 - out.failure_rate) / n);
  out.mean_time_s = sum_t / n;
  out.time_se_s = std::sqrt(std::max(0.0, sum_t2 / n - out.mean_time_s * out.mean_time_s) / n);
  out.mean_rendezvous = sum_r / n;
  return out;
}

}  // namespace rdv::planner
