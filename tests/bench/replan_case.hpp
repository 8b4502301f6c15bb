#pragma once

// What bench_replan and bench_fleet share: a solved pair and the replan from the state of tour
// node k its policy occupies most, as the planner makes it (Replanner: the model of the rest of
// the tour with the cached power distributions, the Lagrangian certified by its dual bound, CLP
// only when it is not), with budget = the policy's risk-to-go there and no replan cache.

#include <benchmark/benchmark.h>

#include <ctime>
#include <memory>
#include <vector>

#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::bench {

struct Solved {
  std::shared_ptr<const common::World> world;
  planner::SolveResult result;
  std::vector<double> risk_to_go;
  std::vector<double> occupancy;
};

/// `result` (an optimal solve on `world`) with its risk-to-go and occupancy.
inline Solved solved_of(std::shared_ptr<const common::World> world, planner::SolveResult result) {
  Solved out;
  out.world = std::move(world);
  out.result = std::move(result);
  out.risk_to_go = planner::risk_to_go(*out.result.model, out.result.policy->probs);
  planner::evaluate(*out.result.model, out.result.policy->probs, &out.occupancy);
  return out;
}

/// The state of epoch k the policy occupies most.
inline int busiest_state(const Solved& s, int k) {
  const auto& m = *s.result.model;
  int best = -1;
  for (int st = m.layer_state_begin[static_cast<std::size_t>(k)]; st < m.layer_state_begin[static_cast<std::size_t>(k) + 1]; ++st)
    if (best < 0 || s.occupancy[static_cast<std::size_t>(st)] > s.occupancy[static_cast<std::size_t>(best)]) best = st;
  return best;
}

/// The benchmark loop of one replan at tour node k: every iteration solves; counters
/// process_cpu_s (both threads: the column CPU is the main thread's), states, risk, time_s and
/// budget; returns the last result (its solver is the label's).
inline planner::ReplanResult measure_replan(benchmark::State& state, const Solved& s, int k) {
  const int st = busiest_state(s, k);
  const auto start = planner::state_start(*s.result.policy, st);
  const double budget = s.risk_to_go[static_cast<std::size_t>(st)] * (1.0 + planner::kBudgetSlack);
  planner::SolveOptions base;
  base.disc = s.result.policy->disc;
  planner::Replanner rp(s.world, base, 0);  // no cache: every iteration solves
  planner::ReplanResult r;
  double cpu = 0.0;
  for (auto _ : state) {
    const std::clock_t c0 = std::clock();
    r = rp.solve(start, budget);
    cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    benchmark::DoNotOptimize(r.plan);
  }
  state.counters["process_cpu_s"] = cpu / static_cast<double>(state.iterations());
  state.counters["states"] = r.plan->policy->state_count();
  state.counters["risk"] = r.risk;
  state.counters["time_s"] = r.expected_time_s;
  state.counters["budget"] = budget;
  return r;
}

}  // namespace rdv::bench
