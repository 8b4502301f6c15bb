// rdv_plan evaluate on a fleet scenario (docs/evaluation.md, "Fleets"): the joint planner or the
// "independent pairs" baseline planned (fleet.hpp), every UAV flown by the physical Monte Carlo,
// coupled against the shared UGVs or each with its own copy of its UGV, and
// mission::summarize_fleet joining the trials.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fleet.hpp"
#include "rdv/planner/model_size.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;
namespace ms = rdv::mission;

namespace {

/// The options of single-pair evaluate a fleet does not take yet: a bad command line (exit 2).
void check_fleet_options(const EvaluateArgs& a) {
  refuse_pair_options(a.plan, "evaluate");
  const char* why = nullptr;
  if (a.mode != "physical")
    why = "--mode model: a fleet scenario is evaluated in physical mode only";
  else if (!a.convergence.empty())
    why = "--convergence: not available on a fleet scenario yet";
  else if (!a.paper_results.empty())
    why = "--paper-results: the paper has no fleet results";
  if (why) throw UsageError(why);
}

}  // namespace

int run_evaluate_fleet(const EvaluateArgs& a) {
  check_fleet_options(a);
  const auto bar = common::terminal_progress(a.json);
  const common::Fleet fleet = load_fleet_with_overrides(a.plan);
  check_fleet_trials(fleet, a.trials, a.plan.max_memory);
  const double delta = fleet.planning.delta;
  const auto t0 = std::chrono::steady_clock::now();
  FleetPlanned p = plan_fleet_uavs(fleet, delta, a.plan, a.fleet, bar.get());
  const FleetFlown flown = fly_fleet(fleet, p, a.trials, a.threads, "evaluate", bar.get());
  const double wall_s = seconds_since(t0);
  const auto s = summarize_flown(fleet, delta, p, flown);
  if (a.json) {
    json j = ms::to_json(s);
    j["total_wall_s"] = wall_s;  // the plan and the trials
    j["disturbances"] = p.fleet_disturbances.json(fleet);
    j["scenario"] = fleet.name;
    j["decider"] = p.decider;
    j["seed"] = a.plan.seed;
    j["mode"] = "physical";
    j["battery_levels"] = p.battery_levels;
    j["states"] = p.states;
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("%s", fleet_header(fleet, delta, p, a.plan.seed, std::to_string(s.trials) + " trials").c_str());
  std::printf("%s", ms::format_fleet_report(s).c_str());
  std::printf("%-40s %.3f s\n", "Wall time (plan and trials)", wall_s);
  return kExitOk;
}

}  // namespace rdv::cli
