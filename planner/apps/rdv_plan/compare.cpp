// rdv_plan compare: the CMDP policy against the greedy baselines (paper Fig. 6; docs/evaluation.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/mission/reporting.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;
namespace ms = rdv::mission;
namespace fs = std::filesystem;

CLI::App* add_compare(CLI::App& app, CompareArgs& a) {
  auto* cmd = app.add_subcommand("compare", "CMDP policy vs the greedy baselines (paper Fig. 6): table, CSV and PNG (a fleet scenario: the joint planner vs independent pairs)");
  add_plan_options(cmd, a.plan, false, false);
  cmd->add_option("--trials", a.trials, "Physical trials per policy (default 2000, as the paper)")
      ->check(common::count_range(1, kMaxTrials));
  cmd->add_option("--thresholds", a.thresholds, "Greedy state-of-charge thresholds (fractions or percentages; default 0.4,0.5,0.6,0.7)");
  cmd->add_option("--threads", a.threads, "Worker threads (0: all cores)")->check(common::count_range(0, kMaxThreads));
  cmd->add_option("--out", a.out, "Output prefix: PREFIX.csv, PREFIX.png, PREFIX.gp (a fleet: PREFIX.csv)")
      ->check(common::output_file());
  add_fleet_options(cmd, a.fleet, false);
  return cmd;
}

int run_compare(const CompareArgs& a) {
  if (!a.plan.sc.scenario.empty() && common::is_fleet_file(a.plan.sc.scenario)) return run_compare_fleet(a);
  refuse_fleet_options(a.fleet);
  const auto bar = common::terminal_progress(false);  // progress on stderr when it is a terminal
  check_trials("--trials", a.trials, a.plan.max_memory);
  auto world = std::make_shared<const common::World>(load_plan_scenario(a.plan));
  const double delta = a.plan.sc.delta.value_or(0.1);
  auto thresholds = parse_double_list(a.thresholds.empty() ? "0.4,0.5,0.6,0.7" : a.thresholds, "--thresholds");
  for (double& t : thresholds) {
    if (t > 1.0) t /= 100.0;  // 40 means 40 %
    if (!(t >= 0.0 && t <= 1.0)) throw UsageError("--thresholds: a threshold must be in [0, 1] (or a percentage)");
  }
  std::vector<ms::ComparisonRow> rows;
  double solve_s = 0.0;
  std::shared_ptr<const pl::Cmdp> model;
  const auto policy = solve_policy(world, delta, a.plan, bar.get(), &model, &solve_s);
  const ms::CmdpDecider cmdp(policy);
  std::vector<std::unique_ptr<ms::Decider>> deciders;
  for (double t : thresholds) deciders.push_back(std::make_unique<ms::GreedyDecider>(world, t));
  auto run_one = [&](const ms::Decider& d) {
    double el = 0.0;
    const auto tr = run_trials(d, a.trials, a.plan.seed, a.threads, d.name(), bar.get(), &el);
    ms::ComparisonRow r{d.name(), ms::summarize(tr, ms::EvalMode::kPhysical), false};
    r.s.elapsed_s = el;
    r.meets = ms::meets_bound(r.s, delta);
    return r;
  };
  rows.push_back(run_one(cmdp));
  rows.back().name = "CMDP";
  for (const auto& d : deciders) rows.push_back(run_one(*d));
  const auto base = ms::tour_baseline(world->scenario);

  const std::string prefix = out_prefix(a.out, "compare_" + world->scenario.name);
  const fs::path csv = prefix + ".csv";
  write_text(csv, ms::comparison_csv(rows));
  const fs::path png = prefix + ".png";
  const fs::path gp = prefix + ".gp";
  write_text(gp, ms::comparison_gnuplot(world->scenario.name, delta, a.trials, base.time_br_s, csv, png));
  const bool plotted = ms::run_gnuplot(gp);

  std::printf(
      "scenario %s, delta %g, %d physical trials each, seed %llu (CMDP: %d states, solved in %.2f s, planned risk "
      "%.5f, "
      "expected time %.1f s)\n\n",
      world->scenario.name.c_str(), delta, a.trials, static_cast<unsigned long long>(a.plan.seed),
      policy->state_count(), solve_s, policy->info.risk, policy->info.expected_time_s);
  std::printf("%s", ms::format_comparison_table(rows).c_str());
  std::printf("wrote %s%s%s\n", csv.string().c_str(), plotted ? ", " : " (gnuplot failed; script ",
              plotted ? png.string().c_str() : gp.string().c_str());
  if (!plotted) std::printf(")\n");
  return kExitOk;
}

}  // namespace rdv::cli
