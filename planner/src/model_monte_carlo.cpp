#include "rdv/planner/model_monte_carlo.hpp"

#include <cmath>

#include "rdv/common/rng.hpp"

namespace rdv::planner {

MonteCarloSummary model_monte_carlo(const Cmdp& m, const StochasticPolicy& policy, int trials, std::uint64_t seed) {
  MonteCarloSummary out;
  out.trials = trials;
  double sum_t = 0.0;
  double sum_t2 = 0.0;
  double sum_r = 0.0;
  for (int t = 0; t < trials; ++t) {
    int s = m.initial_state();
    double time = 0.0;
    for (int step = 0; s >= 0; ++step) {
      common::CounterRng rng(seed, static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(step));
      const auto& pi = policy[static_cast<std::size_t>(s)];
      const double ua = rng.uniform();
      int a = 0;
      double acc = pi[0];
      while (a + 1 < kNumActions && !(ua < acc)) acc += pi[static_cast<std::size_t>(++a)];
      const std::size_t c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      time += m.cost[c];
      if (is_rendezvous(static_cast<Action>(a))) sum_r += 1.0;
      double u = rng.uniform();
      if (u < m.p_fail[c]) {
        ++out.failures;
        break;
      }
      u -= m.p_fail[c];
      int next = -1;  // tour complete unless a successor is drawn
      for (auto i = m.succ_begin[c]; i < m.succ_begin[c + 1]; ++i) {
        const double p = m.succ_prob[static_cast<std::size_t>(i)];
        if (u < p) {
          next = m.succ_state[static_cast<std::size_t>(i)];
          break;
        }
        u -= p;
      }
      s = next;
    }
    sum_t += time;
    sum_t2 += time * time;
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
