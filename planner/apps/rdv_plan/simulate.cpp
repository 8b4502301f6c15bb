// rdv_plan simulate: fly one physical trial, print its outcome and events (docs/evaluation.md).
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/mission/reporting.hpp"

namespace rdv::cli {

namespace ms = rdv::mission;

CLI::App* add_simulate(CLI::App& app, SimulateArgs& a) {
  auto* cmd = app.add_subcommand("simulate", "Fly one physical trial and print its outcome and events (a fleet scenario: one coupled trial of every UAV)");
  add_plan_options(cmd, a.plan, true, true);
  add_disturbance_option(cmd, a.plan);
  cmd->add_option("--trial", a.trial, "Trial index t (its draws depend only on seed and t)")
      ->check(common::count_range(0, kMaxIndex));
  cmd->add_flag("--json", a.json, "Print one JSON object");
  add_replan_options(cmd, a.plan);
  add_fleet_options(cmd, a.fleet);
  return cmd;
}

int run_simulate(const SimulateArgs& a) {
  if (!a.plan.sc.scenario.empty() && common::is_fleet_file(a.plan.sc.scenario)) return run_simulate_fleet(a);
  refuse_fleet_options(a.fleet);
  // Progress on stderr when it is a terminal, not under --json; cleared before any message.
  const auto bar = common::terminal_progress(a.json);
  const Planned p = plan(a.plan, bar.get());
  const auto& w = *p.world;
  const common::Disturbances& dist = a.plan.disturbances;
  const auto r = ms::simulate_trial(*p.decider, a.plan.seed, a.trial, true, dist);
  if (a.json) {
    nlohmann::json j = ms::to_json(r, w);
    j["scenario"] = w.scenario.name;
    j["decider"] = p.decider->name();
    j["seed"] = a.plan.seed;
    j["disturbances"] = common::to_json(dist);
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("scenario %s, %s, seed %llu, trial %llu, disturbances: %s\n", w.scenario.name.c_str(),
              p.decider->name().c_str(), static_cast<unsigned long long>(a.plan.seed),
              static_cast<unsigned long long>(a.trial), common::to_text(dist).c_str());
  std::printf("%s", ms::format_trial_events(r, w).c_str());
  return kExitOk;
}

}  // namespace rdv::cli
