// Planning a fleet with the joint planner (docs/solver.md, "Fleets: joint risk allocation";
// docs/evaluation.md, "Fleets: speed"): planner::plan_fleet as `rdv_plan evaluate` calls it on a
// fleet (the binding searched, the conflict rule disjoint_windows, every pair's model built on up
// to two threads, the allocation by one common multiplier, each UAV's exact solve at its δ_i), on
// isr_fleet_3x2 and fleet_8x3 at δ = 0.1 and 0.01; and one UAV's replan at a decision on its pair's
// world (the Replanner from the state of tour node k its certified policy occupies most, the
// budget its risk-to-go there, no replan cache: as bench_replan for a single pair).
// Issue 20's targets: 3 × 2 ≤ 3 s, 8 × 3 ≤ 15 s, a replan ≤ 0.3 s.
// Run: build/tests/bench/bench_fleet [--benchmark_repetitions=3]
#include <benchmark/benchmark.h>

#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "rdv/common/fleet.hpp"
#include "rdv/planner/fleet_allocation.hpp"
#include "replan_case.hpp"

namespace {

using namespace rdv;

const char* const kFleets[] = {"isr_fleet_3x2", "fleet_8x3"};

const common::Fleet& fleet(int i) {
  static const std::vector<common::Fleet> f = [] {
    std::vector<common::Fleet> out;
    for (const char* name : kFleets) out.push_back(common::load_fleet(std::string(RDV_SCENARIO_DIR) + "/" + name + ".json"));
    return out;
  }();
  return f[static_cast<std::size_t>(i)];
}

/// The options of `rdv_plan evaluate`'s joint planner (--fleet-binding search, --fleet-conflicts
/// disjoint_windows).
planner::FleetPlanOptions cli_options() {
  planner::FleetPlanOptions o;
  o.conflicts = planner::ConflictRule::kDisjointWindows;
  return o;
}

/// Args: the fleet (0: isr_fleet_3x2, 1: fleet_8x3), δ in thousandths.
void BM_PlanFleet(benchmark::State& state) {
  const common::Fleet& f = fleet(static_cast<int>(state.range(0)));
  const double delta = static_cast<double>(state.range(1)) / 1000.0;
  planner::FleetPlan plan;
  double cpu = 0.0;  // the process's, every thread (the column CPU is the main thread's)
  for (auto _ : state) {
    const std::clock_t c0 = std::clock();
    plan = planner::plan_fleet(f, delta, cli_options());
    cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    benchmark::DoNotOptimize(plan.uavs.data());
  }
  if (plan.uavs.empty()) {
    state.SkipWithError("infeasible");
    return;
  }
  std::string binding;
  for (const auto& u : plan.uavs) binding += std::to_string(u.ugv + 1);
  state.SetLabel(std::string(kFleets[state.range(0)]) + " " + plan.search.method + " binding " + binding);
  state.counters["process_cpu_s"] = cpu / static_cast<double>(state.iterations());
  state.counters["models_s"] = plan.models_s;
  state.counters["search_s"] = plan.search_s;
  state.counters["certify_s"] = plan.certify_s;
  state.counters["plans"] = plan.conflict_plans;
  state.counters["scored"] = plan.search.scored;
  state.counters["sum_ET_s"] = plan.certified_time_s;
}
BENCHMARK(BM_PlanFleet)
    ->Args({0, 100})
    ->Args({0, 10})
    ->Args({1, 100})
    ->Args({1, 10})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

/// A UAV of a fleet's joint plan at δ = 0.1: the largest pair model (the UAV with the most states).
struct FleetUav {
  std::string name;
  bench::Solved solved;
};

const FleetUav& fleet_uav(int i) {
  static std::vector<std::unique_ptr<FleetUav>> cache(std::size(kFleets));
  auto& slot = cache[static_cast<std::size_t>(i)];
  if (!slot) {
    const auto plan = planner::plan_fleet(fleet(i), 0.1, cli_options());
    std::size_t best = 0;
    for (std::size_t u = 1; u < plan.uavs.size(); ++u)
      if (plan.uavs[u].result.policy->state_count() > plan.uavs[best].result.policy->state_count()) best = u;
    slot = std::make_unique<FleetUav>();
    slot->name = fleet(i).uavs[best].id + "+" + fleet(i).ugvs[static_cast<std::size_t>(plan.uavs[best].ugv)].id;
    slot->solved = bench::solved_of(plan.uavs[best].world, plan.uavs[best].result);
  }
  return *slot;
}

/// Args: the fleet, the tour node k of the decision (the state its policy occupies most there).
void BM_FleetReplan(benchmark::State& state) {
  const FleetUav& u = fleet_uav(static_cast<int>(state.range(0)));
  const auto r = bench::measure_replan(state, u.solved, static_cast<int>(state.range(1)));
  state.counters["full_states"] = u.solved.result.policy->state_count();
  state.SetLabel(std::string(kFleets[state.range(0)]) + " " + u.name + " " + r.solver);
}
BENCHMARK(BM_FleetReplan)
    ->Args({0, 1})
    ->Args({0, 3})
    ->Args({0, 5})
    ->Args({1, 1})
    ->Args({1, 3})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
