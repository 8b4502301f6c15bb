#include "commands.hpp"
#include "eval_commands.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rdv/common/cli_checks.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/planner/decide_stream.hpp"
#include "rdv/planner/decision.hpp"
#include "rdv/planner/model_monte_carlo.hpp"
#include "rdv/planner/model_size.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;

namespace {

struct Options {
  ScenarioArgs sc;
  std::string out;
  std::string policy;
  bool json = false;
  bool cold = false;
  int mc_trials = 0;
  std::uint64_t seed = 1;
  std::string max_memory;
  double max_time = 0.0;
  std::string from;
};

Options g_opt;
std::map<const CLI::App*, std::function<int()>> g_run;


int cmd_validate() {
  const auto s = common::load_scenario(g_opt.sc.scenario);
  std::printf("%s: valid scenario \"%s\" (hash %s): %zu road nodes, %zu road edges, %d UAV legs (%.1f m), %zu UGV task nodes\n",
              g_opt.sc.scenario.c_str(), s.name.c_str(), s.hash.c_str(), s.road_nodes.size(), s.road_edges.size(), s.legs(),
              s.tour_length_m(), s.ugv.task_nodes.size());
  return kExitOk;
}

json solve_json(const pl::SolveResult& r, const std::optional<pl::MonteCarloSummary>& mc,
               const std::optional<pl::ModelSizeEstimate>& est) {
  const auto& i = r.policy->info;
  const auto& m = *r.model;
  json j = {{"scenario", m.world->scenario.name},
            {"scenario_hash", m.world->scenario.hash},
            {"status", to_string(r.status)},
            {"delta", i.delta},
            {"battery_levels", m.disc.battery_levels},
            {"ugv_position_model", common::to_string(m.disc.ugv_model)},
            {"ugv_position_resolution_m", m.disc.ugv_resolution_m},
            {"battery_rounding", common::to_string(m.disc.rounding)},
            {"states", m.state_count()},
            {"ugv_states", m.ugv.size()},
            {"transitions", m.transition_count()},
            {"lp_rows", i.lp.rows},
            {"lp_cols", i.lp.cols},
            {"lp_nonzeros", i.lp.nonzeros},
            {"lp_cols_loaded", i.lp_loaded.cols},
            {"lp_nonzeros_loaded", i.lp_loaded.nonzeros},
            {"lp_pricing_rounds", i.lp_pricing_rounds},
            {"expected_time_s", i.expected_time_s},
            {"risk", i.risk},
            {"expected_rendezvous", i.expected_rendezvous},
            {"min_risk", i.min_risk},
            {"lambda", i.lambda},
            {"lagrangian_lower_bound", i.lagrangian_lower_bound},
            {"lagrangian_status", to_string(r.lagrangian.status)},
            {"lagrangian_iterations", r.lagrangian.iterations},
            {"lp_status", to_string(r.lp_status)},
            {"lp_objective", i.lp_objective},
            {"lp_iterations", i.lp_iterations},
            {"solver", i.solver},
            {"size_estimate",
             est ? json{{"states", est->states},
                        {"lp_nonzeros", est->lp_nonzeros},
                        {"bytes", est->bytes},
                        {"exact", est->exact},
                        {"estimate_s", est->estimate_s}}
                 : json(nullptr)},
            {"timings",
             {{"transitions_s", i.timings.transitions_s},
              {"lp_load_s", i.timings.lp_load_s},
              {"lagrangian_s", i.timings.lagrangian_s},
              {"lp_solve_s", i.timings.lp_solve_s},
              {"total_s", i.timings.total_s}}}};
  if (mc)
    j["model_monte_carlo"] = {{"trials", mc->trials},
                              {"failure_rate", mc->failure_rate},
                              {"failure_rate_se", mc->failure_rate_se},
                              {"mean_time_s", mc->mean_time_s},
                              {"time_se_s", mc->time_se_s},
                              {"mean_rendezvous", mc->mean_rendezvous}};
  return j;
}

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

int cmd_solve() {
  auto world = std::make_shared<const common::World>(load_with_overrides(g_opt.sc));
  pl::SolveOptions opt;
  opt.delta = world->scenario.planning.delta;
  opt.disc = pl::discretization_of(world->scenario);
  std::optional<pl::SituationFile> from;
  if (!g_opt.from.empty()) {
    if (g_opt.sc.delta) throw UsageError("--from takes the risk budget from the situation file's risk_budget, not --delta");
    from = read_situation_file(g_opt.from, *world);
    opt.delta = from->risk_budget;
    opt.start = pl::model_start(from->situation, *world, opt.disc);
    opt.start.known = from->known;
  }
  opt.method = g_opt.cold ? pl::SolveMethod::kCold : pl::SolveMethod::kWarm;
  // The model-size and time guard, here rather than inside solve() so that the estimate is printed.
  const auto est = guard_solve(world, opt.disc, opt.delta, g_opt.max_memory, g_opt.max_time);
  // Progress on stderr when it is a terminal, not under --json (common/progress.hpp).
  const auto bar = common::terminal_progress(g_opt.json);
  set_solve_progress(opt, bar.get(), est);
  const auto r = pl::solve(world, opt);
  std::optional<pl::MonteCarloSummary> mc;
  if (g_opt.mc_trials > 0 && r.status == pl::SolveStatus::kOptimal) {
    common::progress_begin(bar.get(), "model Monte Carlo", 0.0, "");
    mc = pl::model_monte_carlo(*r.model, r.policy->probs, g_opt.mc_trials, g_opt.seed);
    common::progress_end(bar.get());
  }
  const auto& i = r.policy->info;
  json from_j = nullptr;
  std::vector<std::string> known_tasks;  // --from: the announced task points the model knows
  if (from) {
    common::Disturbances tasks;
    tasks.extra_tasks = from->known.tasks;
    known_tasks = tasks.specs();
    from_j = {{"k", opt.start.k},
              {"time_s", from->time_s},
              {"energy_j", from->situation.energy_j},
              {"battery_level", opt.start.battery_level},
              {"risk_budget", from->risk_budget},
              {"known", {{"tasks", known_tasks}, {"ugv_patrol_factor", from->known.ugv_patrol_factor}}},
              {"expected_end_s", from->time_s + i.expected_time_s}};
  }
  if (g_opt.json) {
    json j = solve_json(r, mc, est);
    j["from"] = from_j;
    std::cout << j.dump() << std::endl;
  } else {
    if (from) {
      std::printf("from            k = %d at %.3f s, %.1f J (level %d), risk budget %.9g; expected end %.3f s\n",
                  opt.start.k, from->time_s, from->situation.energy_j, opt.start.battery_level, from->risk_budget,
                  from->time_s + i.expected_time_s);
      std::printf("known           tasks %s, UGV patrol factor %.6g%s\n", common::specs_text(known_tasks).c_str(),
                  from->known.ugv_patrol_factor, from->known.empty() ? " (nothing beyond the scenario)" : "");
    }
    const auto& m = *r.model;
    std::printf("scenario        %s (hash %s), %d legs\n", world->scenario.name.c_str(), world->scenario.hash.c_str(), m.legs);
    std::printf("discretization  %d battery levels, UGV %s (%.3g m)\n", m.disc.battery_levels,
                common::to_string(m.disc.ugv_model), m.disc.ugv_resolution_m);
    std::printf("model           %d states (%zu UGV states), %lld transitions\n", m.state_count(), m.ugv.size(),
                static_cast<long long>(m.transition_count()));
    std::printf("LP              %d rows, %d cols, %lld nonzeros\n", i.lp.rows, i.lp.cols, static_cast<long long>(i.lp.nonzeros));
    if (i.lp_loaded.cols > 0 && i.lp_loaded.cols < i.lp.cols)
      std::printf("                CLP held %d cols, %lld nonzeros; the others priced out (%d pricing round%s)\n",
                  i.lp_loaded.cols, static_cast<long long>(i.lp_loaded.nonzeros), i.lp_pricing_rounds,
                  i.lp_pricing_rounds == 1 ? "" : "s");
    if (est)
      std::printf("size estimate   %.0f states, %.0f LP nonzeros, peak memory %s (%s, %.2f s; docs/input_validation.md)\n",
                  est->states, est->lp_nonzeros, pl::format_bytes(est->bytes).c_str(),
                  est->exact ? "counted" : "extrapolated", est->estimate_s);
    std::printf("status          %s (solver %s, lagrangian %s, %d passes, lambda %.6g, LP %s, %d iterations)\n",
                to_string(r.status), i.solver.c_str(), to_string(r.lagrangian.status), r.lagrangian.iterations, i.lambda,
                to_string(r.lp_status), i.lp_iterations);
    std::printf("delta           %.6g\n", i.delta);
    // %.9g, not %.9f: a risk of 4.5e-11 must not print as 0.000000000 (the message below agrees).
    std::printf("risk            %.9g   (smallest achievable %.9g)\n", i.risk, i.min_risk);
    std::printf("expected time   %.3f s   (Lagrangian lower bound %.3f s)\n", i.expected_time_s, i.lagrangian_lower_bound);
    std::printf("rendezvous      %.4f expected\n", i.expected_rendezvous);
    std::printf("timings [s]     transitions %.3f  lp_load %.3f  lagrangian %.3f  lp_solve %.3f  total %.3f\n",
                i.timings.transitions_s, i.timings.lp_load_s, i.timings.lagrangian_s, i.timings.lp_solve_s, i.timings.total_s);
    if (mc)
      std::printf("model MC        %d trials: failure rate %.5f +- %.5f, mean time %.2f +- %.2f s, %.3f rendezvous\n",
                  mc->trials, mc->failure_rate, mc->failure_rate_se, mc->mean_time_s, mc->time_se_s, mc->mean_rendezvous);
  }
  if (r.status == pl::SolveStatus::kInfeasible) {
    std::fprintf(stderr, "rdv_plan: infeasible: %s = %.9g is below the smallest achievable risk %.9g%s%s\n",
                 from ? "risk_budget" : "delta", i.delta, i.min_risk, from ? " from that state" : "",
                 g_opt.out.empty() ? "" : "; no policy written");
    return kExitInfeasible;
  }
  if (r.status != pl::SolveStatus::kOptimal) {
    std::cerr << "rdv_plan: error: optimality not proven (" << r.policy->info.status << ", LP " << to_string(r.lp_status)
              << ")"
              << (g_opt.out.empty() ? "" : "; no policy written") << '\n';
    return kExitError;
  }
  if (!g_opt.out.empty()) {
    r.policy->save(g_opt.out);
    if (!g_opt.json) std::printf("policy          written to %s\n", g_opt.out.c_str());
  }
  return kExitOk;
}

int cmd_decide() {
  auto policy = std::make_shared<const pl::Policy>(pl::Policy::load(g_opt.policy));
  if (!g_opt.sc.scenario.empty()) {
    const auto s = common::load_scenario(g_opt.sc.scenario);
    if (s.hash != policy->world->scenario.hash)
      throw InputError("policy " + g_opt.policy + " was solved for scenario \"" + policy->world->scenario.name + "\" (hash " +
                       policy->world->scenario.hash + "), not for " + g_opt.sc.scenario + " (\"" + s.name + "\", hash " +
                       s.hash + ")");
  }
  const pl::DecisionService service(policy);
  std::string line;
  long line_no = 0;
  while (std::getline(std::cin, line)) {
    const std::string answer = pl::decide_line(service, *policy, line, ++line_no);
    if (!answer.empty()) std::cout << answer << std::endl;
  }
  return kExitOk;
}

}  // namespace

void add_max_memory_option(CLI::App* cmd, std::string& value) {
  cmd->add_option("--max-memory", value,
                  "Stop before building a model, or holding trial results, estimated above this size (e.g. 8G, "
                  "512M; default 80 % of the available memory)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              (void)pl::parse_memory_size(text);
            } catch (const rdv::Error& e) {
              const std::string m = e.what();  // CLI11 names the option itself
              const std::string own = "--max-memory: ";
              return m.rfind(own, 0) == 0 ? m.substr(own.size()) : m;
            }
            return {};
          },
          "SIZE"));
}

void add_max_time_option(CLI::App* cmd, double& value) {
  cmd->add_option("--max-time", value,
                  "Stop before a solve estimated to take longer than this many seconds (the estimate is printed on "
                  "stderr when above 5 s; default 0: no limit)")
      ->check(common::finite_range(1.0, 1e9, " s", true));
}

std::optional<pl::ModelSizeEstimate> guard_solve(const std::shared_ptr<const common::World>& world,
                                                 const pl::Discretization& disc, double delta,
                                                 const std::string& max_memory, double max_time_s) {
  const auto limit = model_guard_bytes(max_memory, disc.battery_levels);
  if (limit == 0 && !(max_time_s > 0.0)) return std::nullopt;
  auto est = pl::estimate_model_size(world, disc, delta);
  pl::check_model_size(est, limit > 0 ? limit : max_memory_bytes(max_memory));
  pl::check_solve_time(est, max_time_s);
  if (est.time.total_s > kAnnounceSolveS) {
    const auto& t = est.time;
    std::fprintf(stderr,
                 "rdv_plan: estimated solve time %s (model %s, Lagrangian %s in ~%.0f passes, %s; "
                 "docs/input_validation.md)%s\n",
                 pl::format_seconds(t.total_s).c_str(), pl::format_seconds(t.build_s).c_str(),
                 pl::format_seconds(t.lagrangian_s).c_str(), est.work.passes,
                 est.work.clp ? ("CLP " + pl::format_seconds(t.clp_s)).c_str() : "certified by the dual bound",
                 max_time_s > 0.0 ? "" : "; --max-time S refuses longer ones");
  }
  return est;
}

void set_solve_progress(pl::SolveOptions& opt, common::Progress* progress,
                        const std::optional<pl::ModelSizeEstimate>& est) {
  opt.progress = progress;
  if (est) {
    opt.progress_states = est->states;
    opt.progress_passes = std::round(est->work.passes);
  }
}

std::uint64_t max_memory_bytes(const std::string& value) {
  return value.empty() ? pl::default_max_memory_bytes() : pl::parse_memory_size(value);
}

std::uint64_t model_guard_bytes(const std::string& value, int battery_levels) {
  return value.empty() && battery_levels <= kGuardFreeLevels ? 0 : max_memory_bytes(value);
}

void add_scenario_options(CLI::App* cmd, ScenarioArgs& a, bool required) {
  auto* o = cmd->add_option("--scenario", a.scenario, "Scenario JSON file (see docs/scenario.md)");
  if (required) o->required();
  cmd->add_option("--delta", a.delta, "Risk tolerance: P(UAV runs out of energy) <= delta, in [0, 1]")
      ->check(common::finite_range(0.0, 1.0));
  cmd->add_option("--battery-levels", a.battery_levels, "Battery grid size B (levels i E/(B-1)); 26 is the paper's 4% grid")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--ugv-resolution", a.ugv_resolution_m, "Resolution [m] at which equal UGV positions merge")
      ->check(common::finite_range(common::limits::kResolutionMinM, common::limits::kResolutionMaxM, " m"));
  cmd->add_option("--ugv-model", a.ugv_model, "UGV position model: exact (default) or snap_to_node (the paper's)")
      ->check(CLI::IsMember({"exact", "snap_to_node"}));
  cmd->add_option("--battery-rounding", a.battery_rounding,
                  "Energy left after a leg -> level: cell (energy uniform inside a level), floor (conservative; without --battery-levels it takes " + std::to_string(kFloorDefaultLevels) + " levels) or interpolate; default: the scenario's")
      ->check(CLI::IsMember({"floor", "interpolate", "cell"}));
}

common::Scenario load_with_overrides(const ScenarioArgs& a) {
  common::Scenario s = common::load_scenario(a.scenario);
  if (a.delta) s.planning.delta = *a.delta;
  if (a.battery_levels) s.planning.battery_levels = *a.battery_levels;
  if (a.ugv_resolution_m) s.planning.ugv_position_resolution_m = *a.ugv_resolution_m;
  if (!a.ugv_model.empty())
    s.planning.ugv_position_model =
        a.ugv_model == "exact" ? common::UgvPositionModel::kExact : common::UgvPositionModel::kSnapToNode;
  if (!a.battery_rounding.empty()) {
    const auto rounding = common::battery_rounding_from_string(a.battery_rounding);
    if (rounding == common::BatteryRounding::kFloor && s.planning.battery_rounding != rounding && !a.battery_levels)
      s.planning.battery_levels = kFloorDefaultLevels;
    s.planning.battery_rounding = rounding;
  }
  return s;
}

void register_commands(CLI::App& app) {
  auto* validate = app.add_subcommand("validate", "Check a scenario file; print a one-line summary");
  validate->add_option("--scenario", g_opt.sc.scenario, "Scenario JSON file")->required();
  g_run[validate] = cmd_validate;

  auto* solve = app.add_subcommand("solve", "Build the CMDP and solve its LP exactly (Lagrangian warm start + CLP)");
  add_scenario_options(solve, g_opt.sc, true);
  solve->add_option("--out", g_opt.out, "Write the policy file here (atomically)");
  solve->add_flag("--json", g_opt.json, "Print one JSON object instead of the summary");
  solve->add_flag("--cold", g_opt.cold, "Solve the LP with a cold-started CLP (slow; for cross-checks)");
  solve->add_option("--mc-trials", g_opt.mc_trials, "Also run a model Monte Carlo check with this many trials")
      ->check(common::count_range(0, kMaxTrials));
  solve->add_option("--seed", g_opt.seed, "Seed of the model Monte Carlo check")->check(common::count_range(0, kMaxIndex));
  add_max_memory_option(solve, g_opt.max_memory);
  add_max_time_option(solve, g_opt.max_time);
  solve->add_option("--from", g_opt.from,
                    "Solve the rest of the tour from a live situation: a JSON file with the `decide` situation's fields, "
                    "time_s and risk_budget (docs/solver.md, \"Replanning\")");
  g_run[solve] = cmd_solve;

  auto* decide = app.add_subcommand("decide", "Answer JSON situations from stdin, one JSON decision per line on stdout");
  decide->add_option("--policy", g_opt.policy, "Policy file from `rdv_plan solve --out`")->required();
  decide->add_option("--scenario", g_opt.sc.scenario, "Check that the policy was solved for this scenario");
  g_run[decide] = cmd_decide;
  register_eval_commands(app, g_run);
}

int run_selected(CLI::App& app) {
  for (auto* sub : app.get_subcommands())
    if (auto it = g_run.find(sub); it != g_run.end()) return it->second();
  return kExitError;
}

}  // namespace rdv::cli
