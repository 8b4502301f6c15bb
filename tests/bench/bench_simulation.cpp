// Physical Monte Carlo throughput: trials of the long isr_paper tour (delta = 0.1, 101 levels).
#include <filesystem>
#include <memory>
#include <thread>

#include <benchmark/benchmark.h>

#include "rdv/common/scenario.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace {

using namespace rdv;

const planner::SolveResult& isr_policy() {
  static const planner::SolveResult r = [] {
    auto world = std::make_shared<const common::World>(
        common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "isr_paper.json"));
    planner::SolveOptions opt;
    opt.delta = 0.1;
    opt.disc = planner::discretization_of(world->scenario);
    return planner::solve(world, opt);
  }();
  return r;
}

/// 5000 physical trials per iteration on `state.range(0)` threads (simulate_batch: evaluate's path).
void BM_PhysicalTrialsIsrPaper(benchmark::State& state) {
  const mission::CmdpDecider decider(isr_policy().policy);
  mission::BatchOptions opt;
  opt.seed = 1;
  opt.trials = 5000;
  opt.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto r = mission::simulate_batch(decider, opt);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations() * opt.trials);
  state.counters["trials_per_s"] =
      benchmark::Counter(static_cast<double>(opt.trials), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PhysicalTrialsIsrPaper)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// One trial after another on one thread through one restarted mission (TrialRunner, as each
/// thread of simulate_batch flies them): the cost of 19 decisions and about 27 legs.
void BM_RestartedTrialIsrPaper(benchmark::State& state) {
  const mission::CmdpDecider decider(isr_policy().policy);
  mission::TrialRunner runner(decider, 1);
  std::uint64_t t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(runner.run(t++ % 100000));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RestartedTrialIsrPaper)->Unit(benchmark::kMicrosecond);

/// The greedy baseline the same way: physics and rendezvous solver without the policy lookup.
void BM_RestartedTrialGreedy(benchmark::State& state) {
  const mission::GreedyDecider decider(isr_policy().policy->world, 0.5);
  mission::TrialRunner runner(decider, 1);
  std::uint64_t t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(runner.run(t++ % 100000));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RestartedTrialGreedy)->Unit(benchmark::kMicrosecond);

/// One trial alone (simulate_trial: a new mission, its cores and trees built for it), events
/// not recorded.
void BM_SingleTrialIsrPaper(benchmark::State& state) {
  const mission::CmdpDecider decider(isr_policy().policy);
  std::uint64_t t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(mission::simulate_trial(decider, 1, t++));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SingleTrialIsrPaper)->Unit(benchmark::kMicrosecond);

/// The greedy baseline: physics and rendezvous solver without the policy lookup.
void BM_SingleTrialGreedy(benchmark::State& state) {
  const mission::GreedyDecider decider(isr_policy().policy->world, 0.5);
  std::uint64_t t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(mission::simulate_trial(decider, 1, t++));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SingleTrialGreedy)->Unit(benchmark::kMicrosecond);

/// The decision service alone.
void BM_DecisionIsrPaper(benchmark::State& state) {
  const mission::CmdpDecider decider(isr_policy().policy);
  const auto& w = decider.world();
  const planner::Situation s{5, 0.6 * w.scenario.uav.battery_j, w.patrol.advance(w.ugv_start(), 1500.0), 0.5};
  for (auto _ : state) benchmark::DoNotOptimize(decider.decide(s));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecisionIsrPaper)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
