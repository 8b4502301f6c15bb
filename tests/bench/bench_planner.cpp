// Planning-core phases on isr_paper: transitions (CMDP build), LP load, Lagrangian solve,
// warm-started CLP solve, and the cold-started CLP for comparison (26 levels only: it takes
// minutes on the default grid). Run: build/tests/bench/bench_planner [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/lp.hpp"
#include "rdv/planner/solve.hpp"

namespace {

using namespace rdv;

constexpr double kDelta = 0.1;

std::shared_ptr<const common::World> isr_world() {
  static const auto w =
      std::make_shared<const common::World>(common::load_scenario(std::string(RDV_SCENARIO_DIR) + "/isr_paper.json"));
  return w;
}

planner::Discretization disc(int levels) {
  auto d = planner::discretization_of(isr_world()->scenario);
  d.battery_levels = levels;
  return d;
}

struct Prepared {
  planner::Cmdp model;
  planner::LagrangianResult lag;
};

const Prepared& prepared(int levels) {
  static std::map<int, std::unique_ptr<Prepared>> cache;
  auto& p = cache[levels];
  if (!p) {
    auto m = planner::build_cmdp(isr_world(), disc(levels));
    auto lag = planner::solve_lagrangian(m, kDelta);
    p = std::make_unique<Prepared>(Prepared{std::move(m), std::move(lag)});
  }
  return *p;
}

void counters(benchmark::State& st, const planner::Cmdp& m) {
  st.counters["states"] = m.state_count();
  st.counters["transitions"] = static_cast<double>(m.transition_count());
}

void BM_Transitions(benchmark::State& st) {
  const int levels = static_cast<int>(st.range(0));
  for (auto _ : st) {
    auto m = planner::build_cmdp(isr_world(), disc(levels));
    benchmark::DoNotOptimize(m.col_kernel.data());
  }
  counters(st, prepared(levels).model);
}

void BM_LpLoad(benchmark::State& st) {
  const auto& p = prepared(static_cast<int>(st.range(0)));
  planner::LpSize size;
  for (auto _ : st) {
    planner::CmdpLp lp(p.model, kDelta);
    size = lp.size();
    benchmark::DoNotOptimize(size);
  }
  st.counters["lp_rows"] = size.rows;
  st.counters["lp_cols"] = size.cols;
  st.counters["lp_nonzeros"] = static_cast<double>(size.nonzeros);
}

void BM_Lagrangian(benchmark::State& st) {
  const auto& p = prepared(static_cast<int>(st.range(0)));
  int passes = 0;
  for (auto _ : st) {
    auto r = planner::solve_lagrangian(p.model, kDelta);
    passes = r.iterations;
    benchmark::DoNotOptimize(r.lambda);
  }
  st.counters["passes"] = passes;
}

void BM_ClpWarm(benchmark::State& st) {
  const auto& p = prepared(static_cast<int>(st.range(0)));
  int iterations = 0;
  for (auto _ : st) {
    st.PauseTiming();
    planner::CmdpLp lp(p.model, kDelta);
    st.ResumeTiming();
    const auto sol = lp.solve_warm(p.lag.mixed.base, p.lag.mixed.mix_state, p.lag.mixed.mix_action);
    if (sol.status != planner::LpStatus::kOptimal) st.SkipWithError("CLP did not prove optimality");
    iterations = sol.iterations;
  }
  st.counters["clp_iterations"] = iterations;
}

/// What solve() runs after the Lagrangian: CLP holds the basis's columns only (LpColumns::kPriced),
/// loaded here, then certifies, then every other column is priced with CLP's duals.
void BM_ClpWarmPriced(benchmark::State& st) {
  const auto& p = prepared(static_cast<int>(st.range(0)));
  planner::LpSolution sol;
  for (auto _ : st) {
    st.PauseTiming();
    planner::CmdpLp lp(p.model, kDelta, planner::LpForm::kHubs, planner::LpColumns::kPriced);
    st.ResumeTiming();
    sol = lp.solve_warm(p.lag.mixed.base, p.lag.mixed.mix_state, p.lag.mixed.mix_action);
    if (sol.status != planner::LpStatus::kOptimal) st.SkipWithError("CLP did not prove optimality");
  }
  st.counters["clp_iterations"] = sol.iterations;
  st.counters["pricing_rounds"] = sol.pricing_rounds;
  st.counters["loaded_cols"] = sol.loaded.cols;
  st.counters["loaded_nonzeros"] = static_cast<double>(sol.loaded.nonzeros);
  st.counters["load_ms"] = sol.load_s * 1e3;
  st.counters["pricing_ms"] = sol.pricing_s * 1e3;
}

void BM_ClpCold(benchmark::State& st) {
  const auto& p = prepared(static_cast<int>(st.range(0)));
  int iterations = 0;
  for (auto _ : st) {
    st.PauseTiming();
    planner::CmdpLp lp(p.model, kDelta);
    st.ResumeTiming();
    const auto sol = lp.solve_cold();
    if (sol.status != planner::LpStatus::kOptimal) st.SkipWithError("CLP did not prove optimality");
    iterations = sol.iterations;
  }
  st.counters["clp_iterations"] = iterations;
}

void BM_SolveEndToEnd(benchmark::State& st) {
  planner::SolveOptions o;
  o.delta = kDelta;
  o.disc = disc(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    auto r = planner::solve(isr_world(), o);
    benchmark::DoNotOptimize(r.policy);
  }
}

/// 50 delta (0.01 ... 0.50) on one model: the LP and the Lagrangian's best responses are
/// re-used, and each delta warm-starts from the previous ones. The model's build is excluded.
void BM_Sweep50(benchmark::State& st) {
  planner::SolveOptions o;
  o.disc = disc(static_cast<int>(st.range(0)));
  int lp_iterations = 0;
  int passes = 0;
  for (auto _ : st) {
    st.PauseTiming();
    planner::ModelSolver solver(isr_world(), o);
    st.ResumeTiming();
    lp_iterations = 0;
    passes = 0;
    for (int i = 1; i <= 50; ++i) {
      const auto r = solver.solve(0.01 * i);
      if (r.status != planner::SolveStatus::kOptimal) st.SkipWithError("a delta was not solved");
      lp_iterations += r.policy->info.lp_iterations;
      passes += r.lagrangian.iterations;
    }
  }
  st.counters["clp_iterations"] = lp_iterations;
  st.counters["passes"] = passes;
}

BENCHMARK(BM_Transitions)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_LpLoad)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Lagrangian)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ClpWarm)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ClpWarmPriced)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_SolveEndToEnd)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Sweep50)->Arg(26)->Arg(101)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(1);
BENCHMARK(BM_ClpCold)->Arg(26)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

