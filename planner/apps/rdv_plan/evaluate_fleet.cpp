// rdv_plan evaluate on a fleet scenario (docs/evaluation.md, "Fleets"): the joint planner
// (planner::plan_fleet: the binding searched, delta allocated by one common multiplier, each UAV
// certified by its exact solve at delta_i) or the "independent pairs" baseline (UAV i bound to UGV
// i mod m, each pair solved for delta / n). Either way each UAV's pair (common::Fleet::pair) is
// flown by the physical Monte Carlo exactly as single-pair evaluate does, and
// mission::summarize_fleet joins the trials.
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rdv/common/disturbance.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
#include "rdv/mission/fleet_simulation.hpp"
#include "rdv/planner/fleet_allocation.hpp"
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
    why = "--disturbance: a fleet names the vehicle a disturbance is of: --fleet-disturbance VEHICLE=SPEC";
  if (why) throw UsageError(why);
}


/// --fleet-disturbance VEHICLE=SPEC, per vehicle id in the fleet's order: the specs of each UGV
/// (its ugv_stop and ugv_speed) and of each UAV (its extra_task, new_task, uav_energy_bias[_from]).
struct FleetDisturbances {
  std::vector<std::vector<std::string>> uav, ugv;
  bool empty() const {
    for (const auto& v : uav)
      if (!v.empty()) return false;
    for (const auto& v : ugv)
      if (!v.empty()) return false;
    return true;
  }
  /// What UAV i bound to UGV g flies: its UGV's and its own (checked against its pair: exit 2).
  common::Disturbances of(int i, int g, const common::Scenario& pair) const {
    std::vector<std::string> specs = ugv[static_cast<std::size_t>(g)];
    specs.insert(specs.end(), uav[static_cast<std::size_t>(i)].begin(), uav[static_cast<std::size_t>(i)].end());
    try {
      auto d = common::parse_disturbances(specs);
      common::check_disturbances(d, pair);
      return d;
    } catch (const InputError& e) {
      throw UsageError(std::string("--fleet-disturbance: ") + e.what());
    }
  }
};

FleetDisturbances parse_fleet_disturbances(const std::vector<std::string>& given, const common::Fleet& fleet) {
  FleetDisturbances out;
  out.uav.resize(fleet.uavs.size());
  out.ugv.resize(fleet.ugvs.size());
  for (const auto& g : given) {
    const auto eq = g.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--fleet-disturbance: \"" + g + "\": expected VEHICLE=SPEC, e.g. ugv1=ugv_stop:300:600");
    const std::string id = g.substr(0, eq), spec = g.substr(eq + 1);
    common::Disturbances one;
    try {
      common::add_disturbance(one, spec);
    } catch (const InputError& e) {
      throw UsageError(std::string("--fleet-disturbance: ") + e.what());
    }
    bool found = false;
    for (std::size_t j = 0; j < fleet.ugvs.size() && !found; ++j)
      if (fleet.ugvs[j].id == id) {
        if (one.affects_uav())
          throw UsageError("--fleet-disturbance: \"" + g + "\": " + id + " is a UGV; \"" + spec + "\" disturbs a UAV");
        out.ugv[j].push_back(spec);
        found = true;
      }
    for (std::size_t i = 0; i < fleet.uavs.size() && !found; ++i)
      if (fleet.uavs[i].id == id) {
        if (one.affects_ugv())
          throw UsageError("--fleet-disturbance: \"" + g + "\": " + id + " is a UAV; \"" + spec + "\" disturbs a UGV");
        out.uav[i].push_back(spec);
        found = true;
      }
    if (!found) throw UsageError("--fleet-disturbance: \"" + g + "\": no vehicle \"" + id + "\" in fleet \"" + fleet.name + "\"");
  }
  return out;
}

/// What flying the UAVs' plans gathers: their results and trials, in UAV order. Coupled
/// (--fleet-coupling shared), the plans are kept (deciders, disturbances) and fly_coupled flies
/// them together once every UAV is planned.
struct Flown {
  bool shared = true;
  std::vector<ms::FleetUavResult> results;
  std::vector<std::vector<pl::TrialResult>> trials;
  std::vector<std::shared_ptr<const ms::Decider>> deciders;
  std::vector<common::Disturbances> disturbances;
  std::optional<ms::FleetCouplingSummary> coupling;
  std::string decider;
  int battery_levels = 0;
  long long states = 0;
};

/// UAV i's plan (its pair with UGV g, its policy); uncoupled it is flown at once by the physical
/// Monte Carlo from uav_seed(seed, i), as single-pair evaluate flies one.
void fly(const common::Fleet& fleet, int i, int g, const std::shared_ptr<const common::World>& world,
         std::shared_ptr<const pl::Policy> policy, std::shared_ptr<const pl::Cmdp> model, double solve_s,
         const EvaluateArgs& a, const FleetDisturbances& dist, common::ProgressBar* bar, Flown& f,
         ms::FleetUavResult r) {
  r.uav_id = fleet.uavs[static_cast<std::size_t>(i)].id;
  r.ugv_id = fleet.ugvs[static_cast<std::size_t>(g)].id;
  r.ugv = g;
  r.seed = ms::uav_seed(a.plan.seed, i);
  r.solve_s = solve_s;
  std::shared_ptr<const ms::Decider> d = policy_decider(policy, std::move(model), a.plan, true);
  const common::Disturbances di = dist.of(i, g, world->scenario);
  if (!f.shared) {
    double elapsed = 0.0;
    f.trials.push_back(run_trials(*d, a.trials, r.seed, a.threads, "evaluate " + r.uav_id, bar, &elapsed, di));
    r.summary = ms::summarize(f.trials.back(), ms::EvalMode::kPhysical);
    r.summary.elapsed_s = elapsed;
  }
  r.base = ms::tour_baseline(world->scenario);
  r.planned = policy->info;
  if (f.decider.empty()) f.decider = d->name();
  f.battery_levels = policy->disc.battery_levels;
  f.states += policy->state_count();
  f.results.push_back(std::move(r));
  f.deciders.push_back(std::move(d));
  f.disturbances.push_back(di);
}

/// Coupled: every UAV's plan flown in one trial against the fleet's shared UGVs
/// (mission::simulate_fleet_batch), the trials split per UAV.
void fly_coupled(const common::Fleet& fleet, const EvaluateArgs& a, const FleetDisturbances& dist,
                 common::ProgressBar* bar, Flown& f) {
  ms::FleetSimSetup setup;
  for (std::size_t i = 0; i < f.results.size(); ++i)
    setup.uavs.push_back({f.deciders[i].get(), f.results[i].ugv, f.results[i].seed, f.disturbances[i].uav_part(),
                          f.results[i].uav_id});
  for (std::size_t g = 0; g < fleet.ugvs.size(); ++g) {
    common::Disturbances d;
    try {
      d = common::parse_disturbances(dist.ugv[g]);
    } catch (const InputError& e) {
      throw UsageError(std::string("--fleet-disturbance: ") + e.what());
    }
    setup.ugvs.push_back({fleet.ugvs[g].id, fleet.ugvs[g].chargers, d});
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::function<void(int, int)> progress;
  if (bar) {
    bar->begin("evaluate fleet (coupled)", a.trials, "trials");
    progress = [bar](int done, int) { bar->set(done); };
  }
  const std::vector<ms::FleetTrial> trials = ms::simulate_fleet_batch(setup, 0, a.trials, a.threads, progress);
  if (bar) bar->end();
  const double elapsed = seconds_since(t0);
  f.trials.assign(f.results.size(), {});
  for (std::size_t i = 0; i < f.results.size(); ++i) {
    f.trials[i].reserve(trials.size());
    for (const auto& t : trials) f.trials[i].push_back(t.uavs[i]);
    f.results[i].summary = ms::summarize(f.trials[i], ms::EvalMode::kPhysical);
    f.results[i].summary.elapsed_s = i == 0 ? elapsed : 0.0;  // one batch for all: its wall time once
  }
  f.coupling = ms::summarize_coupling(trials);
}

/// The baseline: UAV i with UGV i mod m, its pair solved for delta / n.
Flown fly_independent_pairs(const common::Fleet& fleet, double delta, const EvaluateArgs& a,
                            const FleetDisturbances& dist, common::ProgressBar* bar) {
  const int n = fleet.uav_count();
  const double pd = ms::pair_delta(delta, n);
  const auto binding = ms::round_robin_binding(n, fleet.ugv_count());
  Flown f;
  f.shared = a.fleet_coupling != "none";
  for (int i = 0; i < n; ++i) {
    const int g = binding[static_cast<std::size_t>(i)];
    common::Scenario s = fleet.pair(i, g);
    s.planning.delta = pd;
    const auto world = std::make_shared<const common::World>(std::move(s));
    const std::string name = fleet.uavs[static_cast<std::size_t>(i)].id + " (with " + fleet.ugvs[static_cast<std::size_t>(g)].id + ")";
    std::shared_ptr<const pl::Cmdp> model;
    std::shared_ptr<const pl::Policy> policy;
    double solve_s = 0.0;
    try {
      policy = solve_policy(world, pd, a.plan, bar, &model, &solve_s);
    } catch (const Infeasible& e) {
      throw Infeasible(name + ": " + e.what());
    } catch (const rdv::Error& e) {
      throw rdv::Error(name + ": " + e.what());
    }
    fly(fleet, i, g, world, std::move(policy), std::move(model), solve_s, a, dist, bar, f, {});
  }
  return f;
}

/// The joint planner: planner::plan_fleet, then every UAV's certified policy flown.
Flown fly_joint(const common::Fleet& fleet, double delta, const EvaluateArgs& a, const FleetDisturbances& dist,
                common::ProgressBar* bar, ms::FleetAllocationReport& report) {
  const int n = fleet.uav_count();
  pl::FleetPlanOptions opt;
  opt.lagrangian_only = a.plan.solver == "lagrangian";
  opt.solve.progress = bar;
  if (a.fleet_binding == "round_robin") opt.binding = ms::round_robin_binding(n, fleet.ugv_count());
  opt.conflicts = a.fleet_conflicts == "ignore" ? pl::ConflictRule::kIgnore : pl::ConflictRule::kDisjointWindows;
  opt.before_model = [&](int, int, const std::shared_ptr<const common::World>& world) {
    (void)guard_solve(world, pl::discretization_of(world->scenario), delta, a.plan.max_memory, a.plan.max_time);
  };
  const pl::FleetPlan plan = pl::plan_fleet(fleet, delta, opt);
  const auto& alloc = plan.search.allocation;
  if (alloc.status == pl::AllocationStatus::kInfeasible) {
    std::string per;
    for (int i = 0; i < n; ++i) {
      const auto& u = alloc.uavs[static_cast<std::size_t>(i)];
      char risk[32];
      std::snprintf(risk, sizeof risk, " %.9g with ", u.low.value.risk);
      per += (i ? ", " : "") + fleet.uavs[static_cast<std::size_t>(i)].id + risk +
             fleet.ugvs[static_cast<std::size_t>(u.low.option)].id;
    }
    char buf[200];
    std::snprintf(buf, sizeof buf, "infeasible: delta = %.9g is below the fleet's smallest achievable joint risk %.9g",
                  delta, plan.search.method == "fixed" ? alloc.min_risk : plan.search.relaxed.min_risk);
    throw Infeasible(std::string(buf) + " (the sum of the UAVs' smallest risks: " + per + ")");
  }
  report.status = pl::to_string(alloc.status);
  report.lambda = alloc.lambda;
  report.delta_sum = alloc.delta_sum;
  report.relaxed_time_s = alloc.expected_time_s;
  report.certified_time_s = plan.certified_time_s;
  report.lower_bound = alloc.lower_bound;
  report.gap = plan.gap;
  report.binding_gap = plan.binding_gap;
  report.relaxed_lower_bound = plan.search.relaxed.lower_bound;
  report.binding = opt.binding ? "round_robin" : "search";
  report.search = plan.search.method;
  report.bindings = plan.search.bindings;
  report.scored = plan.search.scored;
  report.pruned = plan.search.pruned;
  report.round_robin_time_s = plan.search.start_time_s;
  report.passes = plan.passes;
  report.reallocated = plan.reallocated;
  report.lagrangian_only = opt.lagrangian_only;
  report.conflict_rule = pl::to_string(plan.conflicts);
  report.conflict_free = plan.conflict_free;
  report.conflict_plans = plan.conflict_plans;
  report.balanced = plan.balanced;
  report.models_s = plan.models_s;
  report.search_s = plan.search_s;
  report.certify_s = plan.certify_s;
  Flown f;
  f.shared = a.fleet_coupling != "none";
  for (int i = 0; i < n; ++i) {
    const auto& u = plan.uavs[static_cast<std::size_t>(i)];
    const std::string name = fleet.uavs[static_cast<std::size_t>(i)].id + " (with " + fleet.ugvs[static_cast<std::size_t>(u.ugv)].id + ")";
    std::shared_ptr<const pl::Cmdp> model;
    std::shared_ptr<const pl::Policy> policy;
    try {
      policy = policy_of(u.result, u.delta, &model);
    } catch (const Infeasible& e) {
      throw Infeasible(name + ": " + e.what());
    } catch (const rdv::Error& e) {
      throw rdv::Error(name + ": " + e.what());
    }
    ms::FleetUavResult r;
    r.delta = u.delta;
    r.mixed = alloc.uavs[static_cast<std::size_t>(i)].mixed;
    fly(fleet, i, u.ugv, u.world, std::move(policy), std::move(model), u.solve_s, a, dist, bar, f, std::move(r));
  }
  return f;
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
  const bool joint = a.fleet_planner != "independent";
  if (!joint && !a.fleet_conflicts.empty())
    throw UsageError("--fleet-conflicts: the independent-pairs baseline has no conflict rule (give --fleet-planner joint)");
  if (!joint && !a.fleet_binding.empty())
    throw UsageError("--fleet-binding: the independent-pairs baseline binds round robin (give --fleet-planner joint)");
  const FleetDisturbances dist = parse_fleet_disturbances(a.fleet_disturbances, fleet);
  const auto t0 = std::chrono::steady_clock::now();
  ms::FleetAllocationReport report;
  Flown f = joint ? fly_joint(fleet, delta, a, dist, bar.get(), report)
                  : fly_independent_pairs(fleet, delta, a, dist, bar.get());
  if (f.shared) fly_coupled(fleet, a, dist, bar.get(), f);
  const double wall_s = seconds_since(t0);
  auto& results = f.results;
  auto& trials = f.trials;
  const std::string& decider = f.decider;
  const int battery_levels = f.battery_levels;
  const long long states = f.states;
  auto s = ms::summarize_fleet(fleet, delta, std::move(results), trials);
  if (joint) {
    s.planner = "joint";
    s.allocation = report;
  }
  s.coupling = f.shared ? "shared" : "none";
  s.shared = f.coupling;
  if (a.json) {
    json j = ms::to_json(s);
    j["total_wall_s"] = wall_s;  // the plan and the trials
    json dj = json::object();
    for (std::size_t i = 0; i < dist.uav.size(); ++i)
      if (!dist.uav[i].empty()) dj[fleet.uavs[i].id] = dist.uav[i];
    for (std::size_t g = 0; g < dist.ugv.size(); ++g)
      if (!dist.ugv[g].empty()) dj[fleet.ugvs[g].id] = dist.ugv[g];
    j["disturbances"] = dj;
    j["scenario"] = fleet.name;
    j["decider"] = decider;
    j["seed"] = a.plan.seed;
    j["mode"] = "physical";
    j["battery_levels"] = battery_levels;
    j["states"] = states;
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("fleet %s (hash %s): %d UAV%s, %d UGV%s, joint delta %.6g, %s, seed %llu, physical mode, %d trials, %s\n",
              fleet.name.c_str(), fleet.hash.c_str(), n, n == 1 ? "" : "s", fleet.ugv_count(),
              fleet.ugv_count() == 1 ? "" : "s", delta, decider.c_str(),
              static_cast<unsigned long long>(a.plan.seed), s.trials,
              f.shared ? "coupled (the UAVs share the UGVs and their chargers)" : "uncoupled (each UAV its own copy of its UGV)");
  if (!dist.empty()) {
    std::string line;
    for (std::size_t i = 0; i < dist.uav.size(); ++i)
      if (!dist.uav[i].empty()) line += (line.empty() ? "" : "; ") + fleet.uavs[i].id + " " + common::specs_text(dist.uav[i]);
    for (std::size_t g = 0; g < dist.ugv.size(); ++g)
      if (!dist.ugv[g].empty()) line += (line.empty() ? "" : "; ") + fleet.ugvs[g].id + " " + common::specs_text(dist.ugv[g]);
    std::printf("disturbances %s (flown by the UAVs they concern, unknown to the planner but for announced task points)\n",
                line.c_str());
  }
  std::printf("%s", ms::format_fleet_report(s).c_str());
  std::printf("%-40s %.3f s\n", "Wall time (plan and trials)", wall_s);
  return kExitOk;
}

}  // namespace rdv::cli
