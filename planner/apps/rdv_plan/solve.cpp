// rdv_plan solve: build the CMDP and solve its LP; print the summary, write the policy.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/mission/reporting.hpp"
#include "rdv/planner/model_monte_carlo.hpp"
#include "rdv/planner/replan.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;
namespace ms = rdv::mission;

CLI::App* add_solve(CLI::App& app, SolveArgs& a) {
  auto* cmd = app.add_subcommand("solve", "Build the CMDP and solve its LP exactly (Lagrangian warm start + CLP)");
  add_scenario_options(cmd, a.sc, true);
  cmd->add_option("--out", a.out, "Write the policy file here (atomically)")->check(common::output_file());
  cmd->add_flag("--json", a.json, "Print one JSON object instead of the summary");
  cmd->add_flag("--cold", a.cold, "Solve the LP with a cold-started CLP (slow; for cross-checks)");
  cmd->add_option("--mc-trials", a.mc_trials, "Also run a model Monte Carlo check with this many trials")
      ->check(common::count_range(0, kMaxTrials));
  cmd->add_option("--seed", a.seed, "Seed of the model Monte Carlo check")->check(common::count_range(0, kMaxIndex));
  add_max_memory_option(cmd, a.max_memory);
  add_max_time_option(cmd, a.max_time);
  cmd->add_option("--from", a.from,
                  "Solve the rest of the tour from a live situation: a JSON file with the `decide` situation's fields, "
                  "time_s and risk_budget (docs/solver.md, \"Replanning\")");
  return cmd;
}

namespace {

/// --from: the situation file (docs/solver.md, "Replanning").
pl::SituationFile read_situation_file(const std::string& path, const common::World& world) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("situation file " + path + ": cannot open");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError("situation file " + path + ": invalid JSON: " + e.what());
  }
  try {
    return pl::situation_file_from_json(j, world);
  } catch (const InputError& e) {
    throw InputError("situation file " + path + ": " + e.what());
  }
}

}  // namespace

int run_solve(const SolveArgs& a) {
  auto world = std::make_shared<const common::World>(load_with_overrides(a.sc));
  pl::SolveOptions opt;
  opt.delta = world->scenario.planning.delta;
  opt.disc = pl::discretization_of(world->scenario);
  std::optional<pl::SituationFile> from;
  if (!a.from.empty()) {
    if (a.sc.delta) throw UsageError("--from takes the risk budget from the situation file's risk_budget, not --delta");
    from = read_situation_file(a.from, *world);
    opt.delta = from->risk_budget;
    opt.start = pl::model_start(from->situation, *world, opt.disc);
    opt.start.known = from->known;
  }
  opt.method = a.cold ? pl::SolveMethod::kCold : pl::SolveMethod::kWarm;
  // The model-size and time guard, here rather than inside solve() so that the estimate is printed.
  const auto est = guard_solve(world, opt.disc, opt.delta, a.max_memory, a.max_time);
  // Progress on stderr when it is a terminal, not under --json (common/progress.hpp).
  const auto bar = common::terminal_progress(a.json);
  set_solve_progress(opt, bar.get(), est);
  const auto r = pl::solve(world, opt);
  std::optional<pl::MonteCarloSummary> mc;
  if (a.mc_trials > 0 && r.status == pl::SolveStatus::kOptimal) {
    common::progress_begin(bar.get(), "model Monte Carlo", 0.0, "");
    mc = pl::model_monte_carlo(*r.model, r.policy->probs, a.mc_trials, a.seed);
    common::progress_end(bar.get());
  }
  const auto& i = r.policy->info;
  if (a.json) {
    json j = ms::solve_json(r, mc, est);
    j["from"] = from ? ms::solve_from_json(*from, opt.start, i.expected_time_s) : json(nullptr);
    std::cout << j.dump() << std::endl;
  } else {
    if (from) std::printf("%s", ms::format_solve_from(*from, opt.start, i.expected_time_s).c_str());
    std::printf("%s", ms::format_solve_summary(r, mc, est).c_str());
  }
  if (r.status == pl::SolveStatus::kInfeasible) {
    std::fprintf(stderr, "rdv_plan: infeasible: %s = %.9g is below the smallest achievable risk %.9g%s%s\n",
                 from ? "risk_budget" : "delta", i.delta, i.min_risk, from ? " from that state" : "",
                 a.out.empty() ? "" : "; no policy written");
    return kExitInfeasible;
  }
  if (r.status != pl::SolveStatus::kOptimal) {
    std::cerr << "rdv_plan: error: optimality not proven (" << i.status << ", LP " << to_string(r.lp_status) << ")"
              << (a.out.empty() ? "" : "; no policy written") << '\n';
    return kExitError;
  }
  if (!a.out.empty()) {
    r.policy->save(a.out);
    if (!a.json) std::printf("policy          written to %s\n", a.out.c_str());
  }
  return kExitOk;
}

}  // namespace rdv::cli
