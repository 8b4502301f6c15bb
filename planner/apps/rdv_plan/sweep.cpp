// rdv_plan sweep: one model, every delta of a list: CSV and PNG (docs/evaluation.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/risk_bound.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/reporting.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;
namespace ms = rdv::mission;
namespace fs = std::filesystem;

CLI::App* add_sweep(CLI::App& app, SweepArgs& a) {
  auto* cmd = app.add_subcommand("sweep", "delta sweep: CSV and PNG (Pareto curve, failure rate vs delta; a fleet scenario: the joint failure rate, sum and makespan)");
  add_plan_options(cmd, a.plan, false, false);
  cmd->add_option("--deltas", a.deltas, "lo:hi:step or a comma-separated list");
  cmd->add_option("--trials", a.trials, "Physical trials per delta (default 1000)")
      ->check(common::count_range(1, kMaxTrials));
  cmd->add_option("--threads", a.threads, "Worker threads (0: all cores)")->check(common::count_range(0, kMaxThreads));
  cmd->add_option("--out", a.out, "Output prefix: PREFIX.csv, PREFIX.png, PREFIX.gp")->check(common::output_file());
  add_fleet_options(cmd, a.fleet);
  return cmd;
}

/// --deltas: lo:hi:step or a comma-separated list, each a risk bound, at most kMaxSweepPoints.
std::vector<double> parse_deltas(const std::string& s) {
  std::vector<double> out;
  if (s.find(':') == std::string::npos) {
    out = parse_double_list(s, "--deltas");
  } else {
    std::string list = s;
    std::replace(list.begin(), list.end(), ':', ',');
    const auto parts = parse_double_list(list, "--deltas");
    if (parts.size() != 3 || !(parts[2] > 0.0) || parts[1] < parts[0])
      throw UsageError("--deltas: expected lo:hi:step with step > 0 and hi >= lo, or a comma-separated list");
    // Each point is a full solve and a batch of trials: the count is checked before it is used.
    const double steps = std::floor((parts[1] - parts[0]) / parts[2] + 1e-9) + 1.0;
    if (!(steps <= kMaxSweepPoints))
      throw UsageError("--deltas " + s + " gives " + fmtd("%.6g", steps) + " points, more than " +
                       std::to_string(kMaxSweepPoints) + "; use a larger step");
    const int n = static_cast<int>(steps) - 1;
    for (int i = 0; i <= n; ++i) out.push_back(std::round((parts[0] + i * parts[2]) * 1e12) / 1e12);
  }
  if (out.size() > static_cast<std::size_t>(kMaxSweepPoints))
    throw UsageError("--deltas: " + std::to_string(out.size()) + " points, more than " +
                     std::to_string(kMaxSweepPoints));
  for (double d : out)
    if (!common::is_risk_bound(d)) throw UsageError(std::string("--deltas: every delta ") + common::kRiskBoundRule);
  return out;
}

int run_sweep(const SweepArgs& a) {
  const auto deltas = parse_deltas(a.deltas);
  if (!a.plan.sc.scenario.empty() && common::is_fleet_file(a.plan.sc.scenario)) return run_sweep_fleet(a, deltas);
  refuse_fleet_options(a.fleet);
  const auto bar = common::terminal_progress(false);  // progress on stderr when it is a terminal
  check_trials("--trials", a.trials, a.plan.max_memory);
  auto world = std::make_shared<const common::World>(load_plan_scenario(a.plan));
  const std::string prefix = out_prefix(a.out, "sweep_" + world->scenario.name);
  const fs::path csv = prefix + ".csv";
  std::ofstream o(csv);  // flushed row by row: an interrupted sweep keeps the rows it finished
  if (!o) throw StorageError("cannot write " + csv.string());
  o << ms::sweep_csv_header();
  std::printf("%s", ms::sweep_table_header().c_str());
  // One model and one LP for every delta; each delta warm-starts from the previous ones
  // (docs/solver.md). The first delta's solve_s includes building the model.
  std::unique_ptr<pl::ModelSolver> solver;
  // The progress shows the delta values as the outer step, each one's phases after it.
  std::size_t step = 0;
  const auto outer = [&] {
    if (bar) bar->set_outer("sweep delta " + fmtd("%g", deltas[step]), static_cast<double>(step), deltas.size());
  };
  outer();
  if (a.plan.solver != "lagrangian") {
    pl::SolveOptions opt;
    opt.disc = pl::discretization_of(world->scenario);
    const auto est = guard_solve(world, opt.disc, deltas.front(), a.plan.max_memory, a.plan.max_time);
    set_solve_progress(opt, bar.get(), est);
    solver = std::make_unique<pl::ModelSolver>(world, opt);
  }
  for (double d : deltas) {
    outer();
    ms::SweepRow row;
    row.delta = d;
    std::shared_ptr<const pl::Cmdp> model;
    std::shared_ptr<const pl::Policy> policy;
    try {
      if (solver) {
        const auto r = solver->solve(d);
        row.solve_s = r.policy->info.timings.total_s;
        policy = policy_of(r, d, &model);
      } else {
        policy = solve_policy(world, d, a.plan, bar.get(), &model, &row.solve_s);
      }
    } catch (const Infeasible&) {
      o << ms::sweep_csv_row(row);
      if (bar) bar->hide();
      std::printf("%s", ms::format_sweep_row(row).c_str());
      ++step;
      continue;
    }
    const ms::CmdpDecider dec(policy);
    const auto tr = run_trials(dec, a.trials, a.plan.seed, a.threads, "trials", bar.get(), nullptr);
    row.feasible = true;
    row.planned_risk = policy->info.risk;
    row.planned_expected_time_s = policy->info.expected_time_s;
    row.s = ms::summarize(tr, ms::EvalMode::kPhysical);
    row.states = policy->state_count();
    o << ms::sweep_csv_row(row);
    o.flush();
    if (bar) bar->hide();  // the row goes to stdout on the same terminal
    ++step;
    std::printf("%s", ms::format_sweep_row(row).c_str());
    std::fflush(stdout);
  }
  if (bar) bar->clear_outer();
  plot_csv(o, csv, prefix, [&](const fs::path& png) { return ms::sweep_gnuplot(world->scenario.name, a.trials, csv, png); });
  return kExitOk;
}

}  // namespace rdv::cli
