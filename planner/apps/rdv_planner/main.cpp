// rdv_planner: loads a scenario, solves it (or loads a policy file), announces the mission
// and answers the UAV's decision points over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "planner_node.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/huge_pages.hpp"
#include "rdv/dds/cli_options.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/mission/fleet_mission.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/planner/solve.hpp"

namespace pl = rdv::planner;
namespace pn = rdv::planner_node;

int main(int argc, char** argv) {
  rdv::common::reexec_with_huge_pages(argv);  // the solves and replans on huge pages, as rdv_plan (docs/solver.md)
  CLI::App app{"rdv_planner: the planner process of a distributed UAV-UGV rendezvous mission (Fast DDS)"};
  std::string scenario_file;
  std::string policy_file;
  rdv::common::ScenarioOverrides overrides;  // --delta, --battery-levels
  pn::PlannerOptions opt;
  rdv::dds::ProcessCliOptions dds_cli;
  app.add_option("--scenario", scenario_file, "Scenario JSON file")->required();
  app.add_option("--policy", policy_file, "Policy file from `rdv_plan solve --out` (default: solve the scenario now)");
  app.add_option("--delta", overrides.delta, "Risk bound when solving")->check(rdv::common::risk_bound());
  app.add_option("--battery-levels", overrides.battery_levels, "Battery grid size when solving")->check(CLI::Range(2, 100000));
  app.add_option("--seed", opt.mission.seed, "Mission seed (trial 0 of this seed)")
      ->check(rdv::common::count_range(0, std::numeric_limits<std::int64_t>::max()));
  app.add_option("--time-scale", opt.mission.time_scale, "0: event-driven; x: x times real time")
      ->check(rdv::dds::time_scale());
  app.add_option("--team", opt.mission.team_id, "Team id (DDS key)")->check(rdv::common::identifier());
  app.add_option("--uav-id", opt.mission.uav_id, "UAV vehicle id")->check(rdv::common::identifier());
  app.add_option("--ugv-id", opt.mission.ugv_id, "UGV vehicle id")->check(rdv::common::identifier());
  app.add_option("--out", opt.out_dir, "Output folder: mission_log.jsonl, summary.json, map/")
      ->check(rdv::common::output_folder());
  app.add_option("--timeout", opt.timeout_s,
                 "Wall-clock limit of the whole mission [s] (0: none; every state is bounded by the options below)")
      ->check(rdv::dds::wait_seconds());
  rdv::dds::add_bound_options(app, opt.bounds, "--peer-wait",
                              "End the mission (aborted, peers_missing) if the team's UAV and UGV have not joined within "
                              "this time [s]");
  rdv::dds::add_process_options(app, opt.dds, dds_cli);
  app.add_flag("--quiet", opt.quiet, "No progress lines");
  std::string replan = "on";
  int replan_every = 0;
  app.add_option("--replan", replan,
                 "on (default): replan from the live state when a decision point is off-model, after a UAV rendezvous "
                 "request, and on --replan-every (docs/solver.md, \"Replanning\"); off: fly the initial policy throughout")
      ->check(CLI::IsMember({"on", "off"}));
  std::string learn_energy = "off";
  app.add_option("--learn-energy", learn_energy,
                 "on: learn the UAV's energy multiplier from the legs flown and replan with the posterior mean when "
                 "the estimate rejects the plan's (with --replan on; docs/solver.md, \"Learning the energy model\"); "
                 "conservative: replan with its 95 % upper credible bound instead; off (default): plan with the "
                 "scenario's energy model throughout")
      ->check(CLI::IsMember({"on", "conservative", "off"}));
  app.add_option("--replan-every", replan_every, "Also replan at every K-th tour node (0: off, the default)")
      ->check(CLI::Range(0, 100000));
  rdv::common::Disturbances disturbances;
  rdv::common::add_disturbance_option(app, disturbances)
      ->description(std::string(rdv::common::kDisturbanceHelp) +
                    ". This process applies the planner's ones: the announced task points (new_task)");
  if (const int rc = rdv::dds::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return rdv::dds::guarded_main("rdv_planner", [&] {
    rdv::dds::apply_process_options(dds_cli, opt.dds, "rdv_planner");
    boost::asio::io_context io;
    opt.decider_options = "--replan " + replan + " --replan-every " + std::to_string(replan_every) + " --learn-energy " + learn_energy;
    auto decider_of = [&](std::shared_ptr<const pl::Policy> policy,
                          std::shared_ptr<const pl::Cmdp> model) -> std::shared_ptr<const rdv::mission::Decider> {
      // Replanning needs the policy's model (its risk-to-go): built here, before the mission starts.
      if (replan != "on") return std::make_shared<const rdv::mission::CmdpDecider>(policy);
      rdv::mission::ReplanOptions ro;
      ro.every = replan_every;
      ro.learn = rdv::mission::learn_options(learn_energy);
      return std::make_shared<const rdv::mission::ReplanningDecider>(policy, model, ro);
    };
    if (rdv::common::is_fleet_file(scenario_file)) {
      // A fleet (docs/distributed.md, "Fleets"): planned jointly here, one MissionPlanner per UAV.
      if (!policy_file.empty()) throw rdv::InputError("--policy: a fleet is planned jointly by rdv_planner itself; give no --policy");
      if (app.count("--uav-id") > 0 || app.count("--ugv-id") > 0)
        throw rdv::InputError("--uav-id, --ugv-id: a fleet's vehicles are named by its scenario (" + scenario_file + ")");
      if (!disturbances.empty()) throw rdv::InputError("--disturbance: a fleet's planner is told of no disturbance yet");
      rdv::common::Fleet fleet = rdv::common::load_fleet(scenario_file);
      rdv::common::apply_overrides(fleet.planning, overrides);
      pl::FleetPlanOptions fo;  // the joint planner's defaults, as rdv_plan's on a fleet
      fo.conflicts = pl::ConflictRule::kDisjointWindows;
      const rdv::mission::FleetMissionPlan plan = rdv::mission::plan_fleet_mission(fleet, fo, opt.mission.seed);
      pn::FleetInfo info{fleet.name, fleet.hash, fleet.planning.delta, {}, {}, {}};
      std::vector<pn::PairSetup> pairs;
      for (const auto& u : plan.uavs) {
        rdv::mission::MissionConfig mc = opt.mission;
        mc.uav_id = u.uav_id;
        mc.ugv_id = u.ugv_id;
        mc.seed = u.seed;
        mc.plan_id_base = u.plan_id_base;
        pairs.push_back({mc, u.policy, decider_of(u.policy, u.model)});
        info.uav_ids.push_back(u.uav_id);
        info.ugv_ids.push_back(u.ugv_id);
        if (std::find(info.all_ugvs.begin(), info.all_ugvs.end(), u.ugv_id) == info.all_ugvs.end())
          info.all_ugvs.push_back(u.ugv_id);
        if (!opt.quiet)
          std::printf("[planner] %s with %s: delta_i %.6g, expected time %.1f s, risk %.6f\n", u.uav_id.c_str(),
                      u.ugv_id.c_str(), u.delta, u.policy->info.expected_time_s, u.policy->info.risk);
      }
      if (!opt.quiet)
        std::printf("[planner] planned fleet %s: %zu UAVs on %zu UGVs, joint delta %.4g, sum of expected times %.1f s%s\n",
                    fleet.name.c_str(), plan.uavs.size(), info.all_ugvs.size(), fleet.planning.delta,
                    plan.plan.certified_time_s, plan.plan.conflict_free ? "" : " (rendezvous windows overlap on a UGV)");
      opt.fleet = std::move(info);
      rdv::dds::StopOnSignal signals(io);
      pn::PlannerNode node(io, opt, std::move(pairs));
      return signals.exit_code(node.run());
    }
    rdv::common::Scenario sc = rdv::common::load_with_overrides(scenario_file, overrides);
    rdv::common::check_disturbances(disturbances, sc);  // as the agents check theirs
    opt.mission.announced = disturbances.planner_part();
    if (!opt.quiet && !opt.mission.announced.empty()) {
      std::printf("[planner] announced task points (told at their nodes K): %s\n",
                  rdv::common::to_text(opt.mission.announced).c_str());
    }
    std::shared_ptr<const pl::Policy> policy;
    std::shared_ptr<const pl::Cmdp> model;  // the policy's model, when solved here (replanning reuses it)
    if (!policy_file.empty()) {
      policy = std::make_shared<const pl::Policy>(pl::Policy::load(policy_file));
      if (policy->world->scenario.hash != sc.hash)
        throw rdv::InputError("policy " + policy_file + " was solved for scenario \"" + policy->world->scenario.name +
                              "\" (hash " + policy->world->scenario.hash + "), not for " + scenario_file);
      if (overrides.delta && std::abs(policy->info.delta - *overrides.delta) > 1e-12)
        throw rdv::InputError("policy " + policy_file + " was solved for delta " + std::to_string(policy->info.delta));
    } else {
      auto world = std::make_shared<const rdv::common::World>(sc);
      pl::SolveOptions so;
      so.delta = sc.planning.delta;
      so.disc = pl::discretization_of(sc);
      const auto r = pl::solve(world, so);
      if (r.status != pl::SolveStatus::kOptimal)
        throw rdv::InputError(std::string("the scenario could not be solved: ") + pl::to_string(r.status) +
                              (r.status == pl::SolveStatus::kInfeasible
                                   ? " (smallest achievable risk " + std::to_string(r.policy->info.min_risk) + ")"
                                   : std::string()));
      policy = r.policy;
      model = r.model;
      if (!opt.quiet)
        std::printf("[planner] solved %s: expected time %.1f s, risk %.5f (%.2f s)\n", sc.name.c_str(),
                    policy->info.expected_time_s, policy->info.risk, policy->info.timings.total_s);
    }
    rdv::dds::StopOnSignal signals(io);
    std::vector<pn::PairSetup> pairs;
    pairs.push_back({opt.mission, policy, decider_of(policy, model)});
    pn::PlannerNode node(io, opt, std::move(pairs));
    return signals.exit_code(node.run());
  });
}
