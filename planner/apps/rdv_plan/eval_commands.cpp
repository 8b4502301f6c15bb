// rdv_plan simulate | evaluate | compare | sweep | render (docs/evaluation.md).
#include "eval_commands.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/mission/evaluation.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/planner/model_size.hpp"
#include "rdv/mission/reporting.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;
namespace ms = rdv::mission;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Thrown when delta is below the smallest achievable risk: exit code kExitInfeasible.
class Infeasible : public rdv::Error {
 public:
  using rdv::Error::Error;
};

struct EvalArgs {
  ScenarioArgs sc;
  std::string policy;
  std::optional<double> greedy;
  std::uint64_t seed = 1;
  std::uint64_t trial = 0;
  int trials = 5000;
  int cmp_trials = 2000;
  int sweep_trials = 1000;
  int threads = 0;
  std::string mode = "physical";
  bool json = false;
  std::string convergence;
  std::string paper_results;
  std::string thresholds = "0.4,0.5,0.6,0.7";
  std::string deltas = "0.01:0.5:0.01";
  std::string out;
  std::string solver = "lp";
  std::string max_memory;
  double max_time = 0.0;
  common::Disturbances disturbances;  ///< --disturbance (common/disturbance.hpp)
  std::string replan = "on";
  int replan_every = 0;
};

EvalArgs g_a;
/// The command's progress on stderr (a terminal, not --json; common/progress.hpp), else null.
std::unique_ptr<common::ProgressBar> g_bar;

/// --replan and --replan-every (docs/solver.md, "Replanning").
void add_replan_options(CLI::App* cmd) {
  cmd->add_option("--replan", g_a.replan,
                  "on (default): replan from the live state when a decision point is off-model, after a UAV "
                  "rendezvous request, and on --replan-every; off: fly the initial policy throughout")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--replan-every", g_a.replan_every, "Also replan at every K-th tour node (0: off, the default)")
      ->check(common::count_range(0, 100000));
}

void add_plan_options(CLI::App* cmd, bool allow_policy, bool allow_greedy) {
  add_scenario_options(cmd, g_a.sc, false);
  if (allow_policy)
    cmd->add_option("--policy", g_a.policy, "Policy file from `rdv_plan solve --out` (instead of solving)");
  if (allow_greedy)
    cmd->add_option("--greedy", g_a.greedy,
                    "Fly the greedy baseline with this state-of-charge threshold in [0, 1] instead")
        ->check(common::finite_range(0.0, 1.0));
  cmd->add_option("--seed", g_a.seed, "Seed of the counter-based streams")->check(common::count_range(0, kMaxIndex));
  add_max_memory_option(cmd, g_a.max_memory);
  add_max_time_option(cmd, g_a.max_time);
  cmd->add_option("--solver", g_a.solver,
                  "lp (Lagrangian + CLP certificate, default) or lagrangian (the Lagrangian policy alone: for grids "
                  "too large for CLP)")
      ->check(CLI::IsMember({"lp", "lagrangian"}));
}

/// --disturbance SPEC (repeatable): the world changes the policy does not know about.
void add_disturbance_option(CLI::App* cmd) {
  common::add_disturbance_option(*cmd, g_a.disturbances);
}

/// The --disturbance specs, checked against the scenario before anything is solved (a bad one:
/// exit 2).
void check_disturbance_option(const common::Scenario& s) {
  try {
    common::check_disturbances(g_a.disturbances, s);
  } catch (const InputError& e) {
    throw UsageError(std::string("--disturbance: ") + e.what());
  }
}

common::Scenario load_plan_scenario() {
  if (g_a.sc.scenario.empty()) throw UsageError("--scenario is required (or --policy)");
  return load_with_overrides(g_a.sc);
}

struct Planned {
  std::shared_ptr<const common::World> world;
  std::shared_ptr<const pl::Policy> policy;  ///< null for a greedy baseline
  std::shared_ptr<const pl::Cmdp> model;     ///< null when loaded from a file (built on demand)
  std::unique_ptr<ms::Decider> decider;
  double solve_s = 0.0;
};

/// The policy of a solve, or the typed error of an infeasible or unproven one.
std::shared_ptr<const pl::Policy> policy_of(const pl::SolveResult& r, double delta, std::shared_ptr<const pl::Cmdp>* model) {
  if (r.status == pl::SolveStatus::kInfeasible) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "infeasible: delta = %.9g is below the smallest achievable risk %.9g", delta,
                  r.policy->info.min_risk);
    throw Infeasible(buf);
  }
  if (r.status != pl::SolveStatus::kOptimal)
    throw rdv::Error(std::string("the LP solver did not prove optimality (") + pl::to_string(r.lp_status) + ")");
  if (model) *model = r.model;
  return r.policy;
}

std::shared_ptr<const pl::Policy> solve_policy(std::shared_ptr<const common::World> world, double delta,
                                               std::shared_ptr<const pl::Cmdp>* model, double* solve_s) {
  pl::SolveOptions opt;
  opt.delta = delta;
  opt.disc = pl::discretization_of(world->scenario);
  const auto t = Clock::now();
  const auto est = guard_solve(world, opt.disc, delta, g_a.max_memory, g_a.max_time);
  set_solve_progress(opt, g_bar.get(), est);
  auto r = g_a.solver == "lagrangian" ? pl::solve_lagrangian_only(world, opt) : pl::solve(world, opt);
  if (solve_s) *solve_s = since(t);
  return policy_of(r, delta, model);
}

Planned plan(bool allow_greedy = true, bool replan = true) {
  Planned p;
  if (!g_a.policy.empty()) {
    if (g_a.sc.delta || g_a.greedy) throw UsageError("give either --policy or --delta/--greedy, not both");
    p.policy = std::make_shared<const pl::Policy>(pl::Policy::load(g_a.policy));
    p.world = p.policy->world;
    check_disturbance_option(p.world->scenario);
    if (!g_a.sc.scenario.empty()) {
      const auto s = common::load_scenario(g_a.sc.scenario);
      if (s.hash != p.world->scenario.hash)
        throw InputError("policy " + g_a.policy + " was solved for scenario \"" + p.world->scenario.name + "\" (hash " +
                         p.world->scenario.hash + "), not for " + g_a.sc.scenario + " (hash " + s.hash + ")");
    }
  } else {
    p.world = std::make_shared<const common::World>(load_plan_scenario());
    check_disturbance_option(p.world->scenario);
    if (allow_greedy && g_a.greedy) {
      p.decider = std::make_unique<ms::GreedyDecider>(p.world, *g_a.greedy);
      return p;
    }
    p.policy = solve_policy(p.world, p.world->scenario.planning.delta, &p.model, &p.solve_s);
  }
  if (replan && g_a.replan == "on")
    p.decider = std::make_unique<ms::ReplanningDecider>(p.policy, p.model, ms::ReplanOptions{g_a.replan_every});
  else
    p.decider = std::make_unique<ms::CmdpDecider>(p.policy);
  return p;
}

/// Replans over a batch: how many, how many had an infeasible budget (the min-risk policy flew)
/// and the largest excess over the budget, and how many solves the replan cache did not save.
json replan_json(const Planned& p, const ms::EvalSummary& s) {
  const auto* rd = p.decider ? p.decider->replanning() : nullptr;
  if (!rd) return nullptr;
  return {{"replans", s.replans},
          {"infeasible_replans", s.infeasible_replans},
          {"max_excess", s.max_replan_excess},
          {"solves", rd->replanner().solves()},
          {"every", rd->options().every}};
}

std::vector<pl::TrialResult> run_trials(const ms::Decider& d, int trials, std::uint64_t seed, const std::string& label,
                                        double* elapsed, const common::Disturbances& disturbances = {}) {
  ms::BatchOptions opt;
  opt.disturbances = disturbances;
  opt.seed = seed;
  opt.trials = trials;
  opt.threads = g_a.threads;
  if (g_bar) {
    g_bar->begin(label, trials, "trials");
    opt.progress = [](int done, int) { g_bar->set(done); };
  }
  const auto t = Clock::now();
  auto out = ms::simulate_batch(d, opt);
  common::progress_end(g_bar.get());
  if (elapsed) *elapsed = since(t);
  return out;
}

std::string fmtd(const char* f, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string ugv_text(const common::UgvState& s, const common::World& w) {
  const auto& g = w.graph;
  if (s.position.at_node())
    return "at " + g.id(s.position.from) + " heading " +
           g.id(w.scenario.ugv.task_nodes[static_cast<std::size_t>(s.heading_task)]);
  return g.id(s.position.from) + "->" + g.id(s.position.to) + fmtd(" +%.1f m", s.position.offset_m) + " heading " +
         g.id(w.scenario.ugv.task_nodes[static_cast<std::size_t>(s.heading_task)]);
}

fs::path default_paper_file() {
  if (!g_a.paper_results.empty()) return g_a.paper_results;
  if (g_a.sc.scenario.empty()) return {};
  return fs::path(g_a.sc.scenario).parent_path() / "reference" / "paper_results.json";
}

// ---------------------------------------------------------------------------------- simulate

int cmd_simulate() {
  const Planned p = plan();
  const auto& w = *p.world;
  const common::Disturbances& dist = g_a.disturbances;
  const auto r = ms::simulate_trial(*p.decider, g_a.seed, g_a.trial, true, dist);
  if (g_a.json) {
    json j = ms::to_json(r, w);
    j["scenario"] = w.scenario.name;
    j["decider"] = p.decider->name();
    j["seed"] = g_a.seed;
    j["disturbances"] = common::to_json(dist);
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("scenario %s, %s, seed %llu, trial %llu, disturbances: %s\n", w.scenario.name.c_str(),
              p.decider->name().c_str(), static_cast<unsigned long long>(g_a.seed),
              static_cast<unsigned long long>(g_a.trial), common::to_text(dist).c_str());
  for (const auto& e : r.events) {
    const auto& d = e.decision;
    std::printf("k=%-2d t=%8.1f s  E=%7.0f J (%5.1f %%)  UGV %s\n", e.k, e.time_s, e.energy_j,
                100.0 * e.energy_j / w.scenario.uav.battery_j, ugv_text(e.ugv, w).c_str());
    std::printf("      -> %-13s u=%.3f p=[%.3f %.3f %.3f %.3f] level %d state %d%s%s\n", pl::to_string(d.action), e.u,
                d.probabilities[0], d.probabilities[1], d.probabilities[2], d.probabilities[3], d.battery_level,
                d.state, d.off_model ? " OFF-MODEL" : "",
                d.ugv_g >= 0 ? fmtd(" ugv_match %.2f m", d.ugv_match_m).c_str() : "");
    if (d.rendezvous && e.detour) {
      const auto& rp = *d.rendezvous;
      std::printf(
          "         rendezvous at %s (%.0f, %.0f): UAV %.0f m, UGV %.0f m (arrives %.1f s), meet %.1f s, "
          "leave %.1f s, return %.0f m\n",
          w.graph.id(rp.node).c_str(), rp.xy.x, rp.xy.y, rp.uav_flight_m, rp.ugv_drive_m, e.detour->arrive_s,
          rp.meet_after_s, e.detour->depart_s, rp.return_flight_m);
    }
    for (const auto& l : e.legs)
      std::printf("         leg j=%-2d %7.0f m at %4.1f m/s: %8.0f J of %8.0f J%s\n", l.j, l.flight.length_m,
                  l.flight.speed_mps, l.flight.energy_j, l.flight.energy_before_j,
                  l.flight.depleted ? "  DEPLETED" : "");
  }
  std::printf("outcome %s: time %.1f s, distance %.1f m, %d rendezvous%s\n", pl::to_string(r.outcome), r.total_time_s,
              r.distance_m, r.rendezvous_count,
              r.outcome == pl::TrialOutcome::kUavDepleted
                  ? (" (depleted on the action at k=" + std::to_string(r.depleted_at_k) + ")").c_str()
                  : "");
  return kExitOk;
}

// ---------------------------------------------------------------------------------- evaluate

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

/// The results of `n` trials are held in memory (one TrialResult each): checked against
/// --max-memory before they are allocated.
void check_trials(const char* option, int n) {
  pl::check_batch_size(std::string(option) + " " + std::to_string(n), n, sizeof(pl::TrialResult),
                       max_memory_bytes(g_a.max_memory), "use fewer trials, or raise --max-memory");
}

int cmd_evaluate() {
  const bool model_mode = g_a.mode == "model";
  if (!g_a.convergence.empty()) {
    const auto c = parse_int_list(g_a.convergence);
    check_trials("--convergence", *std::max_element(c.begin(), c.end()));
  } else {
    check_trials("--trials", g_a.trials);
  }
  Planned p = plan(true, !model_mode);
  if (model_mode && !p.policy) throw UsageError("--mode model needs a CMDP policy (not --greedy)");
  const common::Disturbances& dist = g_a.disturbances;
  if (model_mode && !dist.empty())
    throw UsageError("--disturbance changes the physical world: it needs --mode physical (the model knows none)");
  if (model_mode && !p.model) {
    auto m = std::make_shared<pl::Cmdp>(pl::build_cmdp(p.world, p.policy->disc, {}, g_bar.get()));
    if (m->state_count() != p.policy->state_count())
      throw InputError("the rebuilt model has " + std::to_string(m->state_count()) + " states, the policy " +
                       std::to_string(p.policy->state_count()));
    p.model = std::move(m);
  }
  std::vector<int> counts;
  if (!g_a.convergence.empty()) counts = parse_int_list(g_a.convergence);
  const int n = counts.empty() ? g_a.trials : *std::max_element(counts.begin(), counts.end());
  const auto mode = model_mode ? ms::EvalMode::kModel : ms::EvalMode::kPhysical;

  double elapsed = 0.0;
  std::vector<pl::TrialResult> trials;
  if (model_mode) {
    const auto t = Clock::now();
    trials = ms::model_trials(*p.model, *p.policy, g_a.seed, n, g_a.threads, g_bar.get());
    elapsed = since(t);
  } else {
    trials = run_trials(*p.decider, n, g_a.seed, "evaluate", &elapsed, dist);
  }
  const auto& sc = p.world->scenario;
  const auto base = ms::tour_baseline(sc);
  const pl::PolicyInfo* planned = p.policy ? &p.policy->info : nullptr;
  const auto ref = ms::load_paper_reference(default_paper_file(), sc.name);
  std::optional<json> paper;
  if (ref && planned) paper = ms::paper_row(*ref, planned->delta);

  auto s = ms::summarize(trials, mode);
  s.elapsed_s = elapsed;
  if (g_a.json) {
    json j = ms::to_json(s, base, planned);
    j["scenario"] = sc.name;
    j["decider"] = p.decider->name();
    j["seed"] = g_a.seed;
    j["disturbances"] = common::to_json(dist);
    j["replanning"] = replan_json(p, s);
    if (p.policy) {
      j["battery_levels"] = p.policy->disc.battery_levels;
      j["ugv_position_model"] = common::to_string(p.policy->disc.ugv_model);
      j["battery_rounding"] = common::to_string(p.policy->disc.rounding);
      j["states"] = p.policy->state_count();
      j["solve_s"] = p.solve_s;
    }
    if (paper) j["paper"] = *paper;
    if (!counts.empty()) {
      json conv = json::array();
      for (int c : counts) {
        const auto sc2 = ms::summarize(trials, mode, c);
        json row = {{"trials", c},
                    {"failure_rate", sc2.failure_rate},
                    {"failure_rate_ci95", {sc2.failure_rate_ci95.lo, sc2.failure_rate_ci95.hi}}};
        if (ref && ref->contains("mc_convergence_delta_0.1") && planned && std::abs(planned->delta - 0.1) < 1e-9 &&
            (*ref)["mc_convergence_delta_0.1"].contains(std::to_string(c)))
          row["paper_failure_rate"] = (*ref)["mc_convergence_delta_0.1"][std::to_string(c)];
        conv.push_back(row);
      }
      j["convergence"] = conv;
    }
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("scenario %s (hash %s), %s, seed %llu, %s mode, disturbances: %s\n", sc.name.c_str(), sc.hash.c_str(),
              p.decider->name().c_str(), static_cast<unsigned long long>(g_a.seed), ms::to_string(mode),
              common::to_text(dist).c_str());
  if (p.policy)
    std::printf("policy   %d states, %d battery levels (%s), UGV %s%s\n", p.policy->state_count(),
                p.policy->disc.battery_levels, common::to_string(p.policy->disc.rounding),
                common::to_string(p.policy->disc.ugv_model),
                p.solve_s > 0 ? fmtd(", solved in %.2f s", p.solve_s).c_str() : "");
  if (const json rj = replan_json(p, s); !rj.is_null()) {
    std::printf("replans  %lld in %d trials (%zu solved, the rest from the cache of replans by discrete start state)\n",
                s.replans, n, rj["solves"].get<std::size_t>());
    std::printf("         %lld with an infeasible budget (the min-risk policy flew)%s\n", s.infeasible_replans,
                s.infeasible_replans > 0 ? fmtd(", largest excess over the budget %.6g", s.max_replan_excess).c_str()
                                         : "");
  }
  std::printf("\n%s", ms::format_evaluation_table(s, base, planned, paper ? &*paper : nullptr).c_str());
  if (!counts.empty()) {
    const bool with_paper =
        ref && ref->contains("mc_convergence_delta_0.1") && planned && std::abs(planned->delta - 0.1) < 1e-9;
    std::printf("\nConvergence (failure rate over the first N trials)%s\n",
                with_paper ? "; paper's Table II beside" : "");
    std::printf("%8s  %-10s %-22s %s\n", "N", "rate", "Wilson 95 %", with_paper ? "paper" : "");
    for (int c : counts) {
      const auto sc2 = ms::summarize(trials, mode, c);
      std::string paper_cell;
      if (with_paper && (*ref)["mc_convergence_delta_0.1"].contains(std::to_string(c)))
        paper_cell = fmtd("%.3f", (*ref)["mc_convergence_delta_0.1"][std::to_string(c)].get<double>());
      std::printf("%8d  %-10.5f [%.5f, %.5f]     %s\n", c, sc2.failure_rate, sc2.failure_rate_ci95.lo,
                  sc2.failure_rate_ci95.hi, paper_cell.c_str());
    }
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------- compare

std::vector<double> parse_double_list(const std::string& s, const char* what) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v))
      throw UsageError(std::string(what) + ": bad number \"" + item + "\"");
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(std::string(what) + ": empty list");
  return out;
}

std::string out_prefix(const std::string& fallback) { return g_a.out.empty() ? fallback : g_a.out; }

int cmd_compare() {
  check_trials("--trials", g_a.cmp_trials);
  auto world = std::make_shared<const common::World>(load_plan_scenario());
  const double delta = g_a.sc.delta.value_or(0.1);
  auto thresholds = parse_double_list(g_a.thresholds, "--thresholds");
  for (double& t : thresholds) {
    if (t > 1.0) t /= 100.0;  // 40 means 40 %
    if (!(t >= 0.0 && t <= 1.0)) throw UsageError("--thresholds: a threshold must be in [0, 1] (or a percentage)");
  }
  struct Row {
    std::string name;
    ms::EvalSummary s;
    bool meets = false;
  };
  std::vector<Row> rows;
  double solve_s = 0.0;
  std::shared_ptr<const pl::Cmdp> model;
  const auto policy = solve_policy(world, delta, &model, &solve_s);
  const ms::CmdpDecider cmdp(policy);
  std::vector<std::unique_ptr<ms::Decider>> deciders;
  for (double t : thresholds) deciders.push_back(std::make_unique<ms::GreedyDecider>(world, t));
  auto run_one = [&](const ms::Decider& d) {
    double el = 0.0;
    const auto tr = run_trials(d, g_a.cmp_trials, g_a.seed, d.name(), &el);
    Row r{d.name(), ms::summarize(tr, ms::EvalMode::kPhysical), false};
    r.s.elapsed_s = el;
    r.meets = ms::meets_bound(r.s, delta);
    return r;
  };
  rows.push_back(run_one(cmdp));
  rows.back().name = "CMDP";
  for (const auto& d : deciders) rows.push_back(run_one(*d));
  const auto base = ms::tour_baseline(world->scenario);

  const std::string prefix = out_prefix("compare_" + world->scenario.name);
  const fs::path csv = prefix + ".csv";
  {
    std::ofstream o(csv);
    o << "policy,trials,success_prob,success_ci_lo,success_ci_hi,avg_time_success_s,sd_time_success_s,avg_time_all_s,"
         "avg_rendezvous,meets_bound\n";
    for (const auto& r : rows)
      o << r.name << ',' << r.s.trials << ',' << 1.0 - r.s.failure_rate << ',' << 1.0 - r.s.failure_rate_ci95.hi << ','
        << 1.0 - r.s.failure_rate_ci95.lo << ',' << r.s.avg_time_success_s << ',' << r.s.sd_time_success_s << ','
        << r.s.avg_time_all_s << ',' << r.s.avg_rendezvous_success << ',' << (r.meets ? 1 : 0) << '\n';
  }
  const fs::path png = prefix + ".png";
  const fs::path gp = prefix + ".gp";
  {
    std::ofstream o(gp);
    o << "set terminal pngcairo size 1100,450 font 'Sans,10' noenhanced\nset output \"" << png.string() << "\"\n"
      << "set datafile separator ','\nset style fill solid 0.6 border -1\nset boxwidth 0.6\nset grid ytics\n"
      << "set multiplot layout 1,2 title \"" << world->scenario.name << ": CMDP (delta = " << delta
      << ") vs greedy baselines, " << g_a.cmp_trials << " physical trials each\"\n"
      << "set title 'Success probability'\nset key bottom right\nset yrange [0:1.05]\nset xtics rotate by -30\n"
      << "plot \"" << csv.string() << "\" every ::1 using 0:3:xtic(1) with boxes lc rgb '#4477aa' notitle, \\\n"
      << "  '' every ::1 using 0:3:4:5 with yerrorbars lc rgb 'black' pt 0 notitle, \\\n"
      << "  " << 1.0 - delta << " with lines dt 2 lc rgb 'red' title 'required 1 - delta'\n"
      << "set title 'Expected duration over successful trials [s]'\nset yrange [0:*]\n"
      << "plot \"" << csv.string() << "\" every ::1 using 0:6:xtic(1) with boxes lc rgb '#228833' notitle, \\\n"
      << "  '' every ::1 using 0:6:7 with yerrorbars lc rgb 'black' pt 0 title '+- 1 sd', \\\n"
      << "  " << base.time_br_s << " with lines dt 2 lc rgb 'black' title 'best-range tour, no battery limit'\n"
      << "unset multiplot\n";
  }
  const bool plotted = ms::run_gnuplot(gp);

  std::printf(
      "scenario %s, delta %g, %d physical trials each, seed %llu (CMDP: %d states, solved in %.2f s, planned risk "
      "%.5f, "
      "expected time %.1f s)\n\n",
      world->scenario.name.c_str(), delta, g_a.cmp_trials, static_cast<unsigned long long>(g_a.seed),
      policy->state_count(), solve_s, policy->info.risk, policy->info.expected_time_s);
  std::printf("%-10s %-26s %-22s %-14s %-11s %s\n", "policy", "success prob [95 %]", "duration (success) [s]",
              "duration (all)", "rendezvous", "meets 1-delta");
  for (const auto& r : rows)
    std::printf("%-10s %.4f [%.4f, %.4f]   %7.1f (sd %6.1f)      %8.1f       %5.2f       %s\n", r.name.c_str(),
                1.0 - r.s.failure_rate, 1.0 - r.s.failure_rate_ci95.hi, 1.0 - r.s.failure_rate_ci95.lo,
                r.s.avg_time_success_s, r.s.sd_time_success_s, r.s.avg_time_all_s, r.s.avg_rendezvous_success,
                r.meets ? "yes" : "no");
  bool cmdp_best = rows[0].meets;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].meets && rows[i].s.avg_time_success_s <= rows[0].s.avg_time_success_s) cmdp_best = false;
  std::printf("\n(meets 1-delta: the success probability's 95 %% interval reaches 1 - delta)\n"
              "CMDP meets its bound with a shorter duration than every greedy baseline that meets it: %s\n",
              cmdp_best ? "yes" : "no");
  std::printf("wrote %s%s%s\n", csv.string().c_str(), plotted ? ", " : " (gnuplot failed; script ",
              plotted ? png.string().c_str() : gp.string().c_str());
  if (!plotted) std::printf(")\n");
  return kExitOk;
}

// ---------------------------------------------------------------------------------- sweep

std::vector<double> parse_range(const std::string& s) {
  if (s.find(':') == std::string::npos) return parse_double_list(s, "--deltas");
  const auto parts = parse_double_list(
      [&] {
        std::string t = s;
        std::replace(t.begin(), t.end(), ':', ',');
        return t;
      }(),
      "--deltas");
  if (parts.size() != 3 || !(parts[2] > 0.0) || parts[1] < parts[0])
    throw UsageError("--deltas: expected lo:hi:step with step > 0 and hi >= lo, or a comma-separated list");
  // Each point is a full solve and a batch of trials: the count is checked before it is used.
  const double steps = std::floor((parts[1] - parts[0]) / parts[2] + 1e-9) + 1.0;
  if (!(steps <= kMaxSweepPoints))
    throw UsageError("--deltas " + s + " gives " + fmtd("%.6g", steps) + " points, more than " +
                     std::to_string(kMaxSweepPoints) + "; use a larger step");
  std::vector<double> out;
  const int n = static_cast<int>(steps) - 1;
  for (int i = 0; i <= n; ++i) out.push_back(std::round((parts[0] + i * parts[2]) * 1e12) / 1e12);
  return out;
}

int cmd_sweep() {
  const auto deltas = parse_range(g_a.deltas);
  if (deltas.size() > static_cast<std::size_t>(kMaxSweepPoints))
    throw UsageError("--deltas: " + std::to_string(deltas.size()) + " points, more than " +
                     std::to_string(kMaxSweepPoints));
  for (double d : deltas)
    if (!(d >= 0.0 && d <= 1.0)) throw UsageError("--deltas: every delta must be in [0, 1]");
  check_trials("--trials", g_a.sweep_trials);
  auto world = std::make_shared<const common::World>(load_plan_scenario());
  const std::string prefix = out_prefix("sweep_" + world->scenario.name);
  const fs::path csv = prefix + ".csv";
  std::ofstream o(csv);
  o << "delta,status,planned_risk,planned_expected_time_s,trials,failure_rate,failure_ci_lo,failure_ci_hi,"
       "avg_time_success_s,sd_time_success_s,avg_time_all_s,avg_rendezvous,off_model_share,states,solve_s\n";
  std::printf("%-7s %-10s %-12s %-10s %-22s %-20s %-8s %s\n", "delta", "risk(LP)", "E[T](LP) s", "fail rate",
              "Wilson 95 %", "T success s (sd)", "rdv", "solve s");
  // One model and one LP for every delta; each delta warm-starts from the previous ones
  // (docs/solver.md). The first delta's solve_s includes building the model.
  std::unique_ptr<pl::ModelSolver> solver;
  // The progress shows the delta values as the outer step, each one's phases after it.
  std::size_t step = 0;
  const auto outer = [&] {
    if (g_bar) g_bar->set_outer("sweep delta " + fmtd("%g", deltas[step]), static_cast<double>(step), deltas.size());
  };
  outer();
  if (g_a.solver != "lagrangian") {
    pl::SolveOptions opt;
    opt.disc = pl::discretization_of(world->scenario);
    const auto est = guard_solve(world, opt.disc, deltas.front(), g_a.max_memory, g_a.max_time);
    set_solve_progress(opt, g_bar.get(), est);
    solver = std::make_unique<pl::ModelSolver>(world, opt);
  }
  for (double d : deltas) {
    outer();
    std::shared_ptr<const pl::Cmdp> model;
    double solve_s = 0.0;
    std::shared_ptr<const pl::Policy> policy;
    try {
      if (solver) {
        const auto r = solver->solve(d);
        solve_s = r.policy->info.timings.total_s;
        policy = policy_of(r, d, &model);
      } else {
        policy = solve_policy(world, d, &model, &solve_s);
      }
    } catch (const Infeasible&) {
      o << d << ",infeasible,,,,,,,,,,,,," << solve_s << '\n';
      if (g_bar) g_bar->hide();
      std::printf("%-7g infeasible\n", d);
      ++step;
      continue;
    }
    const ms::CmdpDecider dec(policy);
    double el = 0.0;
    const auto tr = run_trials(dec, g_a.sweep_trials, g_a.seed, "trials", &el);
    const auto s = ms::summarize(tr, ms::EvalMode::kPhysical);
    o << d << ",optimal," << policy->info.risk << ',' << policy->info.expected_time_s << ',' << s.trials << ','
      << s.failure_rate << ',' << s.failure_rate_ci95.lo << ',' << s.failure_rate_ci95.hi << ',' << s.avg_time_success_s
      << ',' << s.sd_time_success_s << ',' << s.avg_time_all_s << ',' << s.avg_rendezvous_success << ','
      << s.off_model_share << ',' << policy->state_count() << ',' << solve_s << '\n';
    o.flush();
    if (g_bar) g_bar->hide();  // the row goes to stdout on the same terminal
    ++step;
    std::printf("%-7g %-10.5f %-12.1f %-10.5f [%.5f, %.5f]   %7.1f (%6.1f)    %-8.2f %.2f\n", d, policy->info.risk,
                policy->info.expected_time_s, s.failure_rate, s.failure_rate_ci95.lo, s.failure_rate_ci95.hi,
                s.avg_time_success_s, s.sd_time_success_s, s.avg_rendezvous_success, solve_s);
    std::fflush(stdout);
  }
  if (g_bar) g_bar->clear_outer();
  o.close();
  const fs::path png = prefix + ".png";
  const fs::path gp = prefix + ".gp";
  {
    std::ofstream g(gp);
    g << "set terminal pngcairo size 1100,450 font 'Sans,10' noenhanced\nset output \"" << png.string() << "\"\n"
      << "set datafile separator ','\nset grid\nset key top right\n"
      << "set multiplot layout 1,2 title \"" << world->scenario.name << ": delta sweep, " << g_a.sweep_trials
      << " physical trials per delta\"\n"
      << "set title 'Risk tolerance vs task duration (successful trials)'\nset xlabel 'delta'\nset ylabel 'duration "
         "[s]'\n"
      << "plot \"" << csv.string()
      << "\" using 1:($9-$10):($9+$10) every ::1 with filledcurves fc rgb '#88cc88' fs transparent solid 0.5 title "
         "'mean +- 1 sd', \\\n"
      << "  '' using 1:9 every ::1 with lines lw 2 lc rgb '#117733' title 'mean', \\\n"
      << "  '' using 1:11 every ::1 with lines lw 1.5 lc rgb '#aa3377' title 'physical mean, all trials', \\\n"
      << "  '' using 1:4 every ::1 with lines dt 2 lc rgb 'black' title 'LP expected time (all trials)'\n"
      << "set title 'Empirical failure rate vs delta'\nset ylabel 'failure rate'\nset key top left\n"
      << "plot \"" << csv.string()
      << "\" using 1:6:7:8 every ::1 with yerrorbars pt 7 ps 0.5 lc rgb '#4477aa' title 'physical (Wilson 95 %)', \\\n"
      << "  x with lines dt 2 lc rgb 'red' title 'y = delta'\n"
      << "unset multiplot\n";
  }
  const bool plotted = ms::run_gnuplot(gp);
  std::printf("wrote %s%s%s\n", csv.string().c_str(),
              plotted ? ", " : " (gnuplot failed: ", plotted ? png.string().c_str() : gp.string().c_str());
  return kExitOk;
}

// ---------------------------------------------------------------------------------- render

int cmd_render() {
  const Planned p = plan();
  const auto& w = *p.world;
  const common::Disturbances& dist = g_a.disturbances;
  const auto r = ms::simulate_trial(*p.decider, g_a.seed, g_a.trial, true, dist);
  const auto& sc = w.scenario;
  const auto& g = w.graph;
  const std::string prefix = out_prefix("route_" + sc.name);
  const fs::path png = prefix + ".png";
  const fs::path gp = prefix + ".gp";
  std::ofstream o(gp);
  o << "set terminal pngcairo size 1250,950 font 'Sans,9' noenhanced\nset output \"" << png.string() << "\"\n"
    << "set size ratio -1\nset key outside right top box\n";
  o << "$roads << EOD\n";
  for (const auto& e : sc.road_edges) {
    o << g.xy(e.a).x << ' ' << g.xy(e.a).y << "\n" << g.xy(e.b).x << ' ' << g.xy(e.b).y << "\n\n";
  }
  o << "EOD\n$nodes << EOD\n";
  for (int n = 0; n < g.node_count(); ++n) o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << g.id(n) << '\n';
  o << "EOD\n$tasks << EOD\n";
  for (std::size_t i = 0; i < sc.ugv.task_nodes.size(); ++i) {
    const int n = sc.ugv.task_nodes[i];
    o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << static_cast<char>('A' + static_cast<int>(i % 26)) << '\n';
  }
  o << "EOD\n$tour << EOD\n";
  for (int k = 0; k <= sc.legs(); ++k) {
    if (k == sc.legs() && sc.uav.tour.front() == sc.uav.tour.back()) break;  // closed tour: number the start once
    o << sc.tour_point(k).x << ' ' << sc.tour_point(k).y << ' ' << k << '\n';
  }
  o << "EOD\n$flown << EOD\n";
  for (const auto& e : r.events)
    for (const auto& l : e.legs) {
      const auto end = l.flight.depleted ? common::lerp(l.flight.from, l.flight.to,
                                                        l.flight.flown_m / std::max(1e-9, l.flight.length_m))
                                         : l.flight.to;
      o << l.flight.from.x << ' ' << l.flight.from.y << "\n" << end.x << ' ' << end.y << "\n\n";
    }
  o << "EOD\n$stars << EOD\n";
  for (const auto& e : r.events)
    if (e.decision.rendezvous) o << e.decision.rendezvous->xy.x << ' ' << e.decision.rendezvous->xy.y << '\n';
  o << "EOD\n$soc << EOD\n";
  for (const auto& e : r.events)
    if (e.decision.rendezvous)
      o << sc.tour_point(e.k).x << ' ' << sc.tour_point(e.k).y << ' '
        << fmtd("%.0f%%", 100.0 * e.energy_j / sc.uav.battery_j) << '\n';
  o << "EOD\n$detours << EOD\n";
  for (const auto& e : r.events)
    if (e.detour) {
      for (const auto& pt : common::detour_polyline(w, *e.detour)) o << pt.x << ' ' << pt.y << '\n';
      o << "\n";
    }
  o << "EOD\n$ugvtrack << EOD\n";
  // The UGV's whole route during the mission: its patrol between decisions and its detours.
  for (const auto& e : r.events) {
    const double span = e.end_time_s - e.time_s;
    const int steps = std::max(2, static_cast<int>(span / 10.0));
    for (int i = 0; i <= steps; ++i) {
      const double tau = span * i / steps;
      // As the simulated UGV drives: its patrol advanced by the disturbed driving time.
      common::UgvState st;
      if (e.detour && tau <= e.detour->depart_s)
        st = common::detour_state_at(w, *e.detour, tau);
      else if (e.detour)
        st = w.patrol.advance(e.detour->after, dist.ugv_drive_s(e.time_s + e.detour->depart_s, e.time_s + tau));
      else
        st = w.patrol.advance(e.ugv, dist.ugv_drive_s(e.time_s, e.time_s + tau));
      const auto xy = g.position_xy(st.position);
      o << xy.x << ' ' << xy.y << '\n';
    }
  }
  o << "EOD\n$extra << EOD\n";
  for (const auto& x : dist.extra_tasks) o << x.xy.x << ' ' << x.xy.y << '\n';
  o << "EOD\n";
  if (r.outcome == pl::TrialOutcome::kUavDepleted && !r.events.empty() && !r.events.back().legs.empty()) {
    const auto& l = r.events.back().legs.back().flight;
    const auto end = common::lerp(l.from, l.to, l.flown_m / std::max(1e-9, l.length_m));
    o << "$crash << EOD\n" << end.x << ' ' << end.y << "\nEOD\n";
  }
  o << "set title \"" << sc.name << ": " << p.decider->name() << ", seed " << g_a.seed << " trial " << g_a.trial
    << " - " << pl::to_string(r.outcome) << fmtd(", %.0f s", r.total_time_s) << fmtd(", %.1f km", r.distance_m / 1000.0)
    << ", " << r.rendezvous_count << " rendezvous" << (dist.empty() ? "" : "\\ndisturbances: " + common::to_text(dist))
    << "\"\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n"
    << "plot $roads with lines lc rgb '#999999' lw 2 title 'road network', \\\n"
    << "  $nodes using 1:2 with points pt 7 ps 0.5 lc rgb 'black' title 'road node', \\\n"
    << "  $ugvtrack with lines lc rgb '#7fb2ff' lw 6 title 'UGV route (this mission)', \\\n"
    << "  $detours with lines lc rgb '#1f5fbf' lw 3 dt 2 title 'UGV detour to rendezvous', \\\n"
    << "  $flown with lines lc rgb '#d62728' lw 1.5 title 'UAV flight', \\\n"
    << "  $tour using 1:2 with points pt 7 ps 1.2 lc rgb '#d62728' title 'UAV task point', \\\n"
    << "  $tour using 1:2:3 with labels offset 0.9,0.9 tc rgb '#8b0000' notitle, \\\n"
    << "  $tasks using 1:2 with points pt 5 ps 2 lc rgb '#1f5fbf' title 'UGV task node', \\\n"
    << "  $tasks using 1:2:3 with labels offset -1.2,-1.2 tc rgb '#1f5fbf' notitle, \\\n"
    << "  $stars using 1:2 with points pt 3 ps 3 lw 2 lc rgb '#ff8c00' title 'rendezvous point', \\\n"
    << "  $soc using 1:2:3 with labels offset 0,-1.3 tc rgb 'red' notitle";
  if (!dist.extra_tasks.empty())
    o << ", \\\n  $extra using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb '#9400d3' title 'extra task point (disturbance)'";
  if (r.outcome == pl::TrialOutcome::kUavDepleted)
    o << ", \\\n  $crash using 1:2 with points pt 2 ps 3 lw 3 lc rgb 'black' title 'battery empty'";
  o << "\n";
  o.close();
  const bool plotted = ms::run_gnuplot(gp);
  std::printf("trial %llu: %s, %.1f s, %.1f km, %d rendezvous; wrote %s\n", static_cast<unsigned long long>(g_a.trial),
              pl::to_string(r.outcome), r.total_time_s, r.distance_m / 1000.0, r.rendezvous_count,
              plotted ? png.string().c_str() : (gp.string() + " (gnuplot failed)").c_str());
  return plotted ? kExitOk : kExitError;
}

std::function<int()> guarded(int (*f)()) {
  return [f] {
    // Progress on stderr when it is a terminal, not under --json; cleared before any message.
    g_bar = common::terminal_progress(g_a.json);
    try {
      const int code = f();
      g_bar.reset();
      return code;
    } catch (const Infeasible& e) {
      g_bar.reset();
      std::cerr << "rdv_plan: " << e.what() << '\n';
      return kExitInfeasible;
    } catch (...) {
      g_bar.reset();
      throw;
    }
  };
}

}  // namespace

void register_eval_commands(CLI::App& app, std::map<const CLI::App*, std::function<int()>>& run) {
  auto* sim = app.add_subcommand("simulate", "Fly one physical trial and print its outcome and events");
  add_plan_options(sim, true, true);
  add_disturbance_option(sim);
  sim->add_option("--trial", g_a.trial, "Trial index t (its draws depend only on seed and t)")
      ->check(common::count_range(0, kMaxIndex));
  sim->add_flag("--json", g_a.json, "Print one JSON object");
  add_replan_options(sim);
  run[sim] = guarded(cmd_simulate);

  auto* ev = app.add_subcommand("evaluate", "Monte Carlo evaluation: the paper's Fig. 5 rows, ours beside the paper's");
  add_plan_options(ev, true, true);
  add_disturbance_option(ev);
  ev->add_option("--trials", g_a.trials, "Number of trials")->check(common::count_range(1, kMaxTrials));
  ev->add_option("--mode", g_a.mode, "physical (continuous simulation) or model (the CMDP's own transitions)")
      ->check(CLI::IsMember({"physical", "model"}));
  ev->add_option("--threads", g_a.threads, "Worker threads (0: all cores); results do not depend on it")
      ->check(common::count_range(0, kMaxThreads));
  ev->add_option("--convergence", g_a.convergence,
                 "Also report the failure rate over the first N trials, e.g. 500,1000,3000,5000");
  ev->add_option("--paper-results", g_a.paper_results,
                 "The paper's numbers (default: <scenario dir>/reference/paper_results.json)");
  ev->add_flag("--json", g_a.json, "Print one JSON object");
  add_replan_options(ev);
  run[ev] = guarded(cmd_evaluate);

  auto* cmp = app.add_subcommand("compare", "CMDP policy vs the greedy baselines (paper Fig. 6): table, CSV and PNG");
  add_plan_options(cmp, false, false);
  cmp->add_option("--trials", g_a.cmp_trials, "Physical trials per policy (default 2000, as the paper)")
      ->check(common::count_range(1, kMaxTrials));
  cmp->add_option("--thresholds", g_a.thresholds, "Greedy state-of-charge thresholds (fractions or percentages)");
  cmp->add_option("--threads", g_a.threads, "Worker threads (0: all cores)")->check(common::count_range(0, kMaxThreads));
  cmp->add_option("--out", g_a.out, "Output prefix: PREFIX.csv, PREFIX.png, PREFIX.gp");
  run[cmp] = guarded(cmd_compare);

  auto* sw = app.add_subcommand("sweep", "delta sweep: CSV and PNG (Pareto curve, failure rate vs delta)");
  add_plan_options(sw, false, false);
  sw->add_option("--deltas", g_a.deltas, "lo:hi:step or a comma-separated list");
  sw->add_option("--trials", g_a.sweep_trials, "Physical trials per delta (default 1000)")
      ->check(common::count_range(1, kMaxTrials));
  sw->add_option("--threads", g_a.threads, "Worker threads (0: all cores)")->check(common::count_range(0, kMaxThreads));
  sw->add_option("--out", g_a.out, "Output prefix: PREFIX.csv, PREFIX.png, PREFIX.gp");
  run[sw] = guarded(cmd_sweep);

  auto* rd = app.add_subcommand("render", "Draw one sample mission (paper Fig. 2/5) as PNG with gnuplot");
  add_plan_options(rd, true, true);
  add_disturbance_option(rd);
  rd->add_option("--trial", g_a.trial, "Trial index t")->check(common::count_range(0, kMaxIndex));
  rd->add_option("--out", g_a.out, "Output prefix: PREFIX.png and PREFIX.gp");
  add_replan_options(rd);
  run[rd] = guarded(cmd_render);
}

}  // namespace rdv::cli
