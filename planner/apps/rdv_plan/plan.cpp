#include "plan.hpp"

#include <cstdio>
#include <fstream>

#include "rdv/common/cli_checks.hpp"
#include "rdv/common/durable_file.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/reporting.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;
namespace ms = rdv::mission;

void add_plan_options(CLI::App* cmd, PlanArgs& a, bool allow_policy, bool allow_greedy) {
  add_scenario_options(cmd, a.sc, false);
  if (allow_policy)
    cmd->add_option("--policy", a.policy, "Policy file from `rdv_plan solve --out` (instead of solving)");
  if (allow_greedy)
    cmd->add_option("--greedy", a.greedy,
                    "Fly the greedy baseline with this state-of-charge threshold in [0, 1] instead")
        ->check(common::finite_range(0.0, 1.0));
  cmd->add_option("--seed", a.seed, "Seed of the counter-based streams")->check(common::count_range(0, kMaxIndex));
  add_max_memory_option(cmd, a.max_memory);
  add_max_time_option(cmd, a.max_time);
  cmd->add_option("--solver", a.solver,
                  "lp (Lagrangian + CLP certificate, default) or lagrangian (the Lagrangian policy alone: for grids "
                  "too large for CLP)")
      ->check(CLI::IsMember({"lp", "lagrangian"}));
}

void add_disturbance_option(CLI::App* cmd, PlanArgs& a) { common::add_disturbance_option(*cmd, a.disturbances); }

void add_replan_options(CLI::App* cmd, PlanArgs& a) {
  cmd->add_option("--replan", a.replan,
                  "on (default): replan from the live state when a decision point is off-model, after a UAV "
                  "rendezvous request, and on --replan-every; off: fly the initial policy throughout")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--replan-every", a.replan_every, "Also replan at every K-th tour node (0: off, the default)")
      ->check(common::count_range(0, 100000));
  cmd->add_option("--learn-energy", a.learn_energy,
                  "on: learn the UAV's energy multiplier from the legs flown and replan with the posterior mean "
                  "when the estimate rejects the plan's (with --replan on; docs/solver.md, \"Learning the energy "
                  "model\"); conservative: replan with its 95 % upper credible bound instead; off (default): plan "
                  "with the scenario's energy model throughout")
      ->check(CLI::IsMember({"on", "conservative", "off"}));
}

namespace {

/// The --disturbance specs, checked against the scenario before anything is solved (a bad one:
/// exit 2).
void check_disturbance_option(const common::Disturbances& d, const common::Scenario& s) {
  try {
    common::check_disturbances(d, s);
  } catch (const InputError& e) {
    throw UsageError(std::string("--disturbance: ") + e.what());
  }
}

}  // namespace

common::Scenario load_plan_scenario(const PlanArgs& a) {
  if (a.sc.scenario.empty()) throw UsageError("--scenario is required (or --policy)");
  return load_with_overrides(a.sc);
}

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
                                               const PlanArgs& a, common::ProgressBar* bar,
                                               std::shared_ptr<const pl::Cmdp>* model, double* solve_s) {
  pl::SolveOptions opt;
  opt.delta = delta;
  opt.disc = pl::discretization_of(world->scenario);
  const auto t = std::chrono::steady_clock::now();
  const auto est = guard_solve(world, opt.disc, delta, a.max_memory, a.max_time);
  set_solve_progress(opt, bar, est);
  auto r = a.solver == "lagrangian" ? pl::solve_lagrangian_only(world, opt) : pl::solve(world, opt);
  if (solve_s) *solve_s = seconds_since(t);
  return policy_of(r, delta, model);
}

Planned plan(const PlanArgs& a, common::ProgressBar* bar, bool allow_greedy, bool replan) {
  Planned p;
  if (!a.policy.empty()) {
    if (a.sc.delta || a.greedy) throw UsageError("give either --policy or --delta/--greedy, not both");
    p.policy = std::make_shared<const pl::Policy>(pl::Policy::load(a.policy));
    p.world = p.policy->world;
    check_disturbance_option(a.disturbances, p.world->scenario);
    if (!a.sc.scenario.empty()) {
      const auto s = common::load_scenario(a.sc.scenario);
      if (s.hash != p.world->scenario.hash)
        throw InputError("policy " + a.policy + " was solved for scenario \"" + p.world->scenario.name + "\" (hash " +
                         p.world->scenario.hash + "), not for " + a.sc.scenario + " (hash " + s.hash + ")");
    }
  } else {
    p.world = std::make_shared<const common::World>(load_plan_scenario(a));
    check_disturbance_option(a.disturbances, p.world->scenario);
    if (allow_greedy && a.greedy) {
      p.decider = std::make_unique<ms::GreedyDecider>(p.world, *a.greedy);
      return p;
    }
    p.policy = solve_policy(p.world, p.world->scenario.planning.delta, a, bar, &p.model, &p.solve_s);
  }
  p.decider = policy_decider(p.policy, p.model, a, replan);
  return p;
}

std::unique_ptr<ms::Decider> policy_decider(std::shared_ptr<const pl::Policy> policy,
                                            std::shared_ptr<const pl::Cmdp> model, const PlanArgs& a, bool replan) {
  if (replan && a.replan == "on") {
    ms::ReplanOptions ro;
    ro.every = a.replan_every;
    ro.learn = ms::learn_options(a.learn_energy);
    return std::make_unique<ms::ReplanningDecider>(std::move(policy), std::move(model), ro);
  }
  return std::make_unique<ms::CmdpDecider>(std::move(policy));
}

void check_trials(const char* option, int n, const std::string& max_memory) {
  pl::check_batch_size(std::string(option) + " " + std::to_string(n), n, sizeof(pl::TrialResult),
                       max_memory_bytes(max_memory), "use fewer trials, or raise --max-memory");
}

std::vector<pl::TrialResult> run_trials(const ms::Decider& d, int trials, std::uint64_t seed, int threads,
                                        const std::string& label, common::ProgressBar* bar, double* elapsed,
                                        const common::Disturbances& disturbances) {
  ms::BatchOptions opt;
  opt.disturbances = disturbances;
  opt.seed = seed;
  opt.trials = trials;
  opt.threads = threads;
  if (bar) {
    bar->begin(label, trials, "trials");
    opt.progress = [bar](int done, int) { bar->set(done); };
  }
  const auto t = std::chrono::steady_clock::now();
  auto out = ms::simulate_batch(d, opt);
  common::progress_end(bar);
  if (elapsed) *elapsed = seconds_since(t);
  return out;
}

void write_text(const std::filesystem::path& path, const std::string& text) { common::write_file_atomically(path, text); }

bool plot_csv(std::ofstream& csv_out, const std::filesystem::path& csv, const std::string& prefix,
              const std::function<std::string(const std::filesystem::path& png)>& script) {
  csv_out.close();
  if (!csv_out) throw StorageError("cannot write " + csv.string() + " (the disk may be full)");
  const std::filesystem::path png = prefix + ".png";
  const std::filesystem::path gp = prefix + ".gp";
  write_text(gp, script(png));
  const bool plotted = mission::run_gnuplot(gp);
  std::printf("wrote %s%s%s\n", csv.string().c_str(), plotted ? ", " : " (gnuplot failed: ",
              plotted ? png.string().c_str() : gp.string().c_str());
  return plotted;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace rdv::cli
