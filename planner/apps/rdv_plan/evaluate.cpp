// rdv_plan evaluate: Monte Carlo evaluation, the paper's Fig. 5 rows beside ours (docs/evaluation.md).
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/reporting.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;
namespace ms = rdv::mission;
namespace fs = std::filesystem;

CLI::App* add_evaluate(CLI::App& app, EvaluateArgs& a) {
  auto* cmd = app.add_subcommand("evaluate", "Monte Carlo evaluation: the paper's Fig. 5 rows, ours beside the paper's (a fleet scenario: the "
                                 "joint planner or the independent-pairs baseline, docs/evaluation.md)");
  add_plan_options(cmd, a.plan, true, true);
  add_disturbance_option(cmd, a.plan);
  cmd->add_option("--trials", a.trials, "Number of trials")->check(common::count_range(1, kMaxTrials));
  cmd->add_option("--mode", a.mode, "physical (continuous simulation) or model (the CMDP's own transitions)")
      ->check(CLI::IsMember({"physical", "model"}));
  cmd->add_option("--threads", a.threads, "Worker threads (0: all cores); results do not depend on it")
      ->check(common::count_range(0, kMaxThreads));
  cmd->add_option("--convergence", a.convergence,
                  "Also report the failure rate over the first N trials, e.g. 500,1000,3000,5000");
  cmd->add_option("--paper-results", a.paper_results,
                  "The paper's numbers (default: <scenario dir>/reference/paper_results.json, when it exists)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", a.json, "Print one JSON object");
  add_fleet_options(cmd, a.fleet);
  add_replan_options(cmd, a.plan);
  return cmd;
}

namespace {

/// --convergence: a comma-separated list of trial counts.
std::vector<int> parse_int_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    long long v = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc() || end != item.data() + item.size() || v <= 0 || v > kMaxTrials)
      throw UsageError("--convergence: \"" + item + "\" is not a trial count in [1, " + std::to_string(kMaxTrials) + "]");
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) throw UsageError("--convergence needs a comma-separated list of trial counts");
  return out;
}

fs::path default_paper_file(const EvaluateArgs& a) {
  if (!a.paper_results.empty()) return a.paper_results;
  if (a.plan.sc.scenario.empty()) return {};
  return fs::path(a.plan.sc.scenario).parent_path() / "reference" / "paper_results.json";
}

}  // namespace

int run_evaluate(const EvaluateArgs& a) {
  if (!a.plan.sc.scenario.empty() && common::is_fleet_file(a.plan.sc.scenario)) return run_evaluate_fleet(a);
  refuse_fleet_options(a.fleet);
  // Progress on stderr when it is a terminal, not under --json; cleared before any message.
  const auto bar = common::terminal_progress(a.json);
  const bool model_mode = a.mode == "model";
  std::vector<int> counts;
  if (!a.convergence.empty()) counts = parse_int_list(a.convergence);
  const int n = counts.empty() ? a.trials : *std::max_element(counts.begin(), counts.end());
  check_trials(counts.empty() ? "--trials" : "--convergence", n, a.plan.max_memory);
  Planned p = plan(a.plan, bar.get(), true, !model_mode);
  if (model_mode && !p.policy) throw UsageError("--mode model needs a CMDP policy (not --greedy)");
  const common::Disturbances& dist = a.plan.disturbances;
  if (model_mode && !dist.empty())
    throw UsageError("--disturbance changes the physical world: it needs --mode physical (the model knows none)");
  if (model_mode && !p.model) {
    auto m = std::make_shared<pl::Cmdp>(pl::build_cmdp(p.world, p.policy->disc, {}, bar.get()));
    if (m->state_count() != p.policy->state_count())
      throw InputError("the rebuilt model has " + std::to_string(m->state_count()) + " states, the policy " +
                       std::to_string(p.policy->state_count()));
    p.model = std::move(m);
  }
  const auto mode = model_mode ? ms::EvalMode::kModel : ms::EvalMode::kPhysical;

  double elapsed = 0.0;
  std::vector<pl::TrialResult> trials;
  if (model_mode) {
    const auto t = std::chrono::steady_clock::now();
    trials = ms::model_trials(*p.model, *p.policy, a.plan.seed, n, a.threads, bar.get());
    elapsed = seconds_since(t);
  } else {
    trials = run_trials(*p.decider, n, a.plan.seed, a.threads, "evaluate", bar.get(), &elapsed, dist);
  }
  const auto& sc = p.world->scenario;
  const auto base = ms::tour_baseline(sc);
  const pl::PolicyInfo* planned = p.policy ? &p.policy->info : nullptr;
  const auto ref = ms::load_paper_reference(default_paper_file(a), sc.name);
  std::optional<json> paper;
  if (ref && planned) paper = ms::paper_row(*ref, planned->delta);
  const auto paper_conv = ms::paper_convergence(ref, planned);
  const json* paper_table = paper_conv ? &*paper_conv : nullptr;
  const auto* replanning = p.decider->replanning();

  auto s = ms::summarize(trials, mode);
  s.elapsed_s = elapsed;
  if (a.json) {
    json j = ms::to_json(s, base, planned);
    j["scenario"] = sc.name;
    j["decider"] = p.decider->name();
    j["seed"] = a.plan.seed;
    j["disturbances"] = common::to_json(dist);
    j["replanning"] = ms::replanning_json(s, replanning);
    if (p.policy) {
      j["battery_levels"] = p.policy->disc.battery_levels;
      j["ugv_position_model"] = common::to_string(p.policy->disc.ugv_model);
      j["battery_rounding"] = common::to_string(p.policy->disc.rounding);
      j["states"] = p.policy->state_count();
      j["solve_s"] = p.solve_s;
    }
    if (paper) j["paper"] = *paper;
    if (!counts.empty()) j["convergence"] = ms::convergence_json(trials, mode, counts, paper_table);
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("scenario %s (hash %s), %s, seed %llu, %s mode, disturbances: %s\n", sc.name.c_str(), sc.hash.c_str(),
              p.decider->name().c_str(), static_cast<unsigned long long>(a.plan.seed), ms::to_string(mode),
              common::to_text(dist).c_str());
  if (p.policy)
    std::printf("policy   %d states, %d battery levels (%s), UGV %s%s\n", p.policy->state_count(),
                p.policy->disc.battery_levels, common::to_string(p.policy->disc.rounding),
                common::to_string(p.policy->disc.ugv_model),
                p.solve_s > 0 ? fmtd(", solved in %.2f s", p.solve_s).c_str() : "");
  if (replanning) std::printf("%s", ms::format_replanning(s, n, *replanning).c_str());
  std::printf("\n%s", ms::format_evaluation_table(s, base, planned, paper ? &*paper : nullptr).c_str());
  if (!counts.empty()) std::printf("%s", ms::format_convergence_table(trials, mode, counts, paper_table).c_str());
  return kExitOk;
}

}  // namespace rdv::cli
