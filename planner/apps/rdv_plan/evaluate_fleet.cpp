// rdv_plan evaluate on a fleet scenario: the "independent pairs" baseline (docs/evaluation.md,
// "Fleets: independent pairs"). Each UAV i is bound to UGV i mod m; its pair's single-pair
// scenario (common::Fleet::pair) is solved for delta / n and flown by the physical Monte Carlo,
// exactly as single-pair evaluate does; mission::summarize_fleet joins the trials.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
#include "rdv/planner/model_size.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;
namespace ms = rdv::mission;

namespace {

/// The options of single-pair evaluate a fleet does not take yet: a bad command line (exit 2).
void check_fleet_options(const EvaluateArgs& a) {
  const char* why = nullptr;
  if (!a.plan.policy.empty())
    why = "--policy: a fleet needs one policy per UAV; evaluate solves them (give --delta, or the scenario's)";
  else if (a.plan.greedy)
    why = "--greedy: the greedy baseline is not available on a fleet scenario yet";
  else if (a.mode != "physical")
    why = "--mode model: a fleet scenario is evaluated in physical mode only";
  else if (!a.convergence.empty())
    why = "--convergence: not available on a fleet scenario yet";
  else if (!a.paper_results.empty())
    why = "--paper-results: the paper has no fleet results";
  else if (!a.plan.disturbances.empty())
    why = "--disturbance: not available on a fleet scenario yet (a disturbance names one UAV's tour)";
  if (why) throw UsageError(why);
}

}  // namespace

int run_evaluate_fleet(const EvaluateArgs& a) {
  check_fleet_options(a);
  const auto bar = common::terminal_progress(a.json);
  common::Fleet fleet = common::load_fleet(a.plan.sc.scenario);
  common::apply_overrides(fleet.planning, a.plan.sc);
  const int n = fleet.uav_count();
  pl::check_batch_size("--trials " + std::to_string(a.trials) + " for " + std::to_string(n) + " UAVs",
                       static_cast<double>(a.trials) * n, sizeof(pl::TrialResult), max_memory_bytes(a.plan.max_memory),
                       "use fewer trials, or raise --max-memory");
  const double delta = fleet.planning.delta;
  const double pd = ms::pair_delta(delta, n);
  const auto binding = ms::round_robin_binding(n, fleet.ugv_count());

  std::vector<ms::FleetUavResult> results;
  std::vector<std::vector<pl::TrialResult>> trials;
  std::string decider;
  int battery_levels = 0;
  long long states = 0;
  for (int i = 0; i < n; ++i) {
    const int g = binding[static_cast<std::size_t>(i)];
    common::Scenario s = fleet.pair(i, g);
    s.planning.delta = pd;
    const auto world = std::make_shared<const common::World>(std::move(s));
    ms::FleetUavResult r;
    r.uav_id = fleet.uavs[static_cast<std::size_t>(i)].id;
    r.ugv_id = fleet.ugvs[static_cast<std::size_t>(g)].id;
    r.ugv = g;
    r.seed = ms::uav_seed(a.plan.seed, i);
    std::shared_ptr<const pl::Cmdp> model;
    std::shared_ptr<const pl::Policy> policy;
    try {
      policy = solve_policy(world, pd, a.plan, bar.get(), &model, &r.solve_s);
    } catch (const Infeasible& e) {
      throw Infeasible(r.uav_id + " (with " + r.ugv_id + "): " + e.what());
    } catch (const rdv::Error& e) {
      throw rdv::Error(r.uav_id + " (with " + r.ugv_id + "): " + e.what());
    }
    const auto d = policy_decider(policy, model, a.plan, true);
    double elapsed = 0.0;
    trials.push_back(run_trials(*d, a.trials, r.seed, a.threads, "evaluate " + r.uav_id, bar.get(), &elapsed));
    r.summary = ms::summarize(trials.back(), ms::EvalMode::kPhysical);
    r.summary.elapsed_s = elapsed;
    r.base = ms::tour_baseline(world->scenario);
    r.planned = policy->info;
    if (decider.empty()) decider = d->name();
    battery_levels = policy->disc.battery_levels;
    states += policy->state_count();
    results.push_back(std::move(r));
  }
  const auto s = ms::summarize_fleet(fleet, delta, std::move(results), trials);
  if (a.json) {
    json j = ms::to_json(s);
    j["scenario"] = fleet.name;
    j["decider"] = decider;
    j["seed"] = a.plan.seed;
    j["mode"] = "physical";
    j["battery_levels"] = battery_levels;
    j["states"] = states;
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("fleet %s (hash %s): %d UAV%s, %d UGV%s, joint delta %.6g, %s, seed %llu, physical mode, %d trials\n",
              fleet.name.c_str(), fleet.hash.c_str(), n, n == 1 ? "" : "s", fleet.ugv_count(),
              fleet.ugv_count() == 1 ? "" : "s", delta, decider.c_str(),
              static_cast<unsigned long long>(a.plan.seed), s.trials);
  std::printf("%s", ms::format_fleet_report(s).c_str());
  return kExitOk;
}

}  // namespace rdv::cli
