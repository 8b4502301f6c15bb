// Replanning latency on isr_paper (docs/solver.md, "Replanning"): the re-solve from a state at
// tour node k of the default policy (delta 0.1), as the planner makes it (Replanner: the model
// of the rest of the tour with the cached power distributions, the Lagrangian certified by its
// dual bound, CLP only when it is not), with budget = the policy's risk-to-go there and no
// replan cache. Run: build/tests/bench/bench_replan [--benchmark_repetitions=3]
#include <benchmark/benchmark.h>

#include <array>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "replan_case.hpp"

namespace {

using namespace rdv;
using bench::busiest_state;
using bench::Solved;

const Solved& solved() {
  static const Solved s = [] {
    auto world = std::make_shared<const common::World>(
        common::load_scenario(std::string(RDV_SCENARIO_DIR) + "/isr_paper.json"));
    planner::SolveOptions o;
    o.delta = 0.1;
    o.disc = planner::discretization_of(world->scenario);
    auto r = planner::solve(world, o);
    return bench::solved_of(std::move(world), std::move(r));
  }();
  return s;
}

void BM_Replan(benchmark::State& state) {
  const auto r = bench::measure_replan(state, solved(), static_cast<int>(state.range(0)));
  state.SetLabel(r.solver);
}
BENCHMARK(BM_Replan)->Arg(1)->Arg(3)->Arg(6)->Arg(10)->Arg(15)->Arg(18)->Unit(benchmark::kMillisecond)->Iterations(1);

/// The same re-solve, phase by phase (the Replanner's steps as public calls): the model of the
/// rest of the tour, the Lagrangian on it (its passes counted), the Lagrangian-only solve
/// (model + Lagrangian + policy: the policy phase is its time minus the two before), and the
/// PlanContext (risk-to-go and time-to-go). The second argument 0 drops the multiplier hint
/// (as a replan from a live situation, model_start, has none).
void BM_ReplanPhases(benchmark::State& state) {
  const Solved& s = solved();
  const int k = static_cast<int>(state.range(0));
  const int st = busiest_state(s, k);
  auto start = planner::state_start(*s.result.policy, st);
  if (state.range(1) == 0) start.lambda_hint = 0.0;
  const auto& sc = s.world->scenario;
  start.power = std::make_shared<const std::array<common::PowerDistribution, 2>>(
      std::array<common::PowerDistribution, 2>{common::PowerDistribution(sc.energy, sc.uav.speed_be_mps),
                                               common::PowerDistribution(sc.energy, sc.uav.speed_br_mps)});
  planner::SolveOptions opt;
  opt.disc = s.result.policy->disc;
  opt.delta = s.risk_to_go[static_cast<std::size_t>(st)] * (1.0 + planner::kBudgetSlack);
  opt.start = start;
  // Process CPU time (both threads) per phase; wall time is the benchmark's column.
  auto cpu = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  double build = 0, lag = 0, only = 0, ctx = 0;
  int passes = 0;
  for (auto _ : state) {
    const double t0 = cpu();
    const auto m = planner::build_cmdp(s.world, opt.disc, start);
    const double t1 = cpu();
    const auto l = planner::solve_lagrangian(m, opt.delta);
    const double t2 = cpu();
    const auto r = planner::solve_lagrangian_only(s.world, opt);
    const double t3 = cpu();
    const planner::PlanContext c(r.policy, *r.model);
    const double t4 = cpu();
    benchmark::DoNotOptimize(c.risk_to_go.data());
    build += t1 - t0;
    lag += t2 - t1;
    only += t3 - t2;
    ctx += t4 - t3;
    passes = l.iterations;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["build_cpu_s"] = build / n;
  state.counters["lagrangian_cpu_s"] = lag / n;
  state.counters["policy_cpu_s"] = (only - build - lag) / n;
  state.counters["context_cpu_s"] = ctx / n;
  state.counters["passes"] = passes;
}
BENCHMARK(BM_ReplanPhases)
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({6, 1})
    ->Args({6, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

