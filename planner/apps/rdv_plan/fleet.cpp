// The fleet's planning and flying shared by evaluate, simulate, compare, sweep and render
// (fleet.hpp): the joint planner (planner::plan_fleet: the binding searched, delta allocated by
// one common multiplier, each UAV certified by its exact solve at delta_i) or the "independent
// pairs" baseline (UAV i bound to UGV i mod m, each pair solved for delta / n).
#include "fleet.hpp"

#include <chrono>
#include <cstdio>
#include <functional>
#include <utility>

#include "rdv/planner/fleet_allocation.hpp"
#include "rdv/planner/model_size.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;
namespace ms = rdv::mission;

void add_fleet_options(CLI::App* cmd, FleetArgs& a, bool with_planner) {
  if (with_planner)
    cmd->add_option("--fleet-planner", a.planner,
                    "A fleet scenario's planner: joint (default: the binding searched, delta allocated by one common "
                    "multiplier, each UAV certified at its delta_i) or independent (the baseline: round robin, delta/n "
                    "each; docs/evaluation.md, \"Fleets\")")
        ->check(CLI::IsMember({"joint", "independent"}));
  cmd->add_option("--fleet-binding", a.binding,
                  "The joint planner's UAV -> UGV binding: search (default) or round_robin (UAV i -> UGV i mod m)")
      ->check(CLI::IsMember({"search", "round_robin"}));
  cmd->add_option("--fleet-disturbance", a.disturbances,
                  "VEHICLE=SPEC (repeatable): a disturbance of one vehicle of a fleet, unknown to the planner: a UGV's "
                  "ugv_stop / ugv_speed (flown by every UAV bound to it), a UAV's extra_task, new_task or "
                  "uav_energy_bias[_from] (docs/simulation.md; docs/evaluation.md, \"Fleets\")");
  cmd->add_option("--fleet-coupling", a.coupling,
                  "How a fleet's UAVs are flown: shared (default: one trial flies every UAV against the same UGVs, "
                  "which carry out the rendezvous in the order they are ordered and charge `chargers` UAVs at a time) "
                  "or none (each UAV with its own copy of its UGV, as if alone; docs/simulation.md, \"Fleets\")")
      ->check(CLI::IsMember({"shared", "none"}));
  cmd->add_option("--fleet-conflicts", a.conflicts,
                  "The joint planner's conflict rule: disjoint_windows (default: no two UAVs bound to one UGV may have "
                  "overlapping rendezvous windows; the search forbids such bindings, keeping the best plan when none is "
                  "free of them) or ignore (docs/solver.md, \"Fleets: the conflict rule\")")
      ->check(CLI::IsMember({"disjoint_windows", "ignore"}));
}

void refuse_fleet_options(const FleetArgs& a) {
  const char* given = !a.planner.empty()        ? "--fleet-planner"
                      : !a.binding.empty()      ? "--fleet-binding"
                      : !a.coupling.empty()     ? "--fleet-coupling"
                      : !a.conflicts.empty()    ? "--fleet-conflicts"
                      : !a.disturbances.empty() ? "--fleet-disturbance"
                                                : nullptr;
  if (given) throw UsageError(std::string(given) + ": the scenario is not a fleet (docs/scenario.md, \"Fleets\")");
}

void refuse_pair_options(const PlanArgs& a, const char* command) {
  const std::string c = command;
  if (!a.policy.empty())
    throw UsageError("--policy: a fleet needs one policy per UAV; " + c + " solves them (give --delta, or the scenario's)");
  if (a.greedy) throw UsageError("--greedy: the greedy baseline is not available on a fleet scenario yet");
  if (!a.disturbances.empty())
    throw UsageError("--disturbance: a fleet names the vehicle a disturbance is of: --fleet-disturbance VEHICLE=SPEC");
}

bool FleetDisturbances::empty() const {
  for (const auto& v : uav)
    if (!v.empty()) return false;
  for (const auto& v : ugv)
    if (!v.empty()) return false;
  return true;
}

common::Disturbances FleetDisturbances::of(int i, int g, const common::Scenario& pair) const {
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

common::Disturbances FleetDisturbances::of_ugv(int g) const {
  try {
    return common::parse_disturbances(ugv[static_cast<std::size_t>(g)]);
  } catch (const InputError& e) {
    throw UsageError(std::string("--fleet-disturbance: ") + e.what());
  }
}

std::string FleetDisturbances::text(const common::Fleet& fleet) const {
  std::string line;
  for (std::size_t i = 0; i < uav.size(); ++i)
    if (!uav[i].empty()) line += (line.empty() ? "" : "; ") + fleet.uavs[i].id + " " + common::specs_text(uav[i]);
  for (std::size_t g = 0; g < ugv.size(); ++g)
    if (!ugv[g].empty()) line += (line.empty() ? "" : "; ") + fleet.ugvs[g].id + " " + common::specs_text(ugv[g]);
  return line;
}

nlohmann::json FleetDisturbances::json(const common::Fleet& fleet) const {
  nlohmann::json dj = nlohmann::json::object();
  for (std::size_t i = 0; i < uav.size(); ++i)
    if (!uav[i].empty()) dj[fleet.uavs[i].id] = uav[i];
  for (std::size_t g = 0; g < ugv.size(); ++g)
    if (!ugv[g].empty()) dj[fleet.ugvs[g].id] = ugv[g];
  return dj;
}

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

void check_fleet_trials(const common::Fleet& fleet, int trials, const std::string& max_memory) {
  const int n = fleet.uav_count();
  pl::check_batch_size("--trials " + std::to_string(trials) + " for " + std::to_string(n) + " UAVs",
                       static_cast<double>(trials) * n, sizeof(pl::TrialResult), max_memory_bytes(max_memory),
                       "use fewer trials, or raise --max-memory");
}

common::Fleet load_fleet_with_overrides(const PlanArgs& a) {
  common::Fleet fleet = common::load_fleet(a.sc.scenario);
  common::apply_overrides(fleet.planning, a.sc);
  return fleet;
}

double FleetPlanned::uav_delta(std::size_t i, double delta) const {
  return results[i].delta.value_or(ms::pair_delta(delta, static_cast<int>(results.size())));
}

namespace {

/// UAV i's plan (its pair with UGV g, its policy) added to `p`.
void add_uav(const common::Fleet& fleet, int i, int g, const std::shared_ptr<const common::World>& world,
             std::shared_ptr<const pl::Policy> policy, std::shared_ptr<const pl::Cmdp> model, double solve_s,
             const PlanArgs& a, FleetPlanned& p, ms::FleetUavResult r) {
  r.uav_id = fleet.uavs[static_cast<std::size_t>(i)].id;
  r.ugv_id = fleet.ugvs[static_cast<std::size_t>(g)].id;
  r.ugv = g;
  r.seed = ms::uav_seed(a.seed, i);
  r.solve_s = solve_s;
  std::shared_ptr<const ms::Decider> d = policy_decider(policy, std::move(model), a, true);
  p.disturbances.push_back(p.fleet_disturbances.of(i, g, world->scenario));
  r.base = ms::tour_baseline(world->scenario);
  r.planned = policy->info;
  if (p.decider.empty()) p.decider = d->name();
  p.battery_levels = policy->disc.battery_levels;
  p.states += policy->state_count();
  p.results.push_back(std::move(r));
  p.worlds.push_back(world);
  p.deciders.push_back(std::move(d));
}

/// The name of UAV i's pair in messages: "uav1 (with ugv1)".
std::string pair_name(const common::Fleet& fleet, int i, int g) {
  return fleet.uavs[static_cast<std::size_t>(i)].id + " (with " + fleet.ugvs[static_cast<std::size_t>(g)].id + ")";
}

/// The baseline: UAV i with UGV i mod m, its pair solved for delta / n.
void plan_independent_pairs(const common::Fleet& fleet, double delta, const PlanArgs& a, common::ProgressBar* bar,
                            FleetPlanned& p) {
  const int n = fleet.uav_count();
  const double pd = ms::pair_delta(delta, n);
  const auto binding = ms::round_robin_binding(n, fleet.ugv_count());
  for (int i = 0; i < n; ++i) {
    const int g = binding[static_cast<std::size_t>(i)];
    common::Scenario s = fleet.pair(i, g);
    s.planning.delta = pd;
    const auto world = std::make_shared<const common::World>(std::move(s));
    std::shared_ptr<const pl::Cmdp> model;
    std::shared_ptr<const pl::Policy> policy;
    double solve_s = 0.0;
    try {
      policy = solve_policy(world, pd, a, bar, &model, &solve_s);
    } catch (const Infeasible& e) {
      throw Infeasible(pair_name(fleet, i, g) + ": " + e.what());
    } catch (const rdv::Error& e) {
      throw rdv::Error(pair_name(fleet, i, g) + ": " + e.what());
    }
    add_uav(fleet, i, g, world, std::move(policy), std::move(model), solve_s, a, p, {});
  }
}

/// The joint planner: planner::plan_fleet, then every UAV's certified policy.
void plan_joint(const common::Fleet& fleet, double delta, const PlanArgs& a, const FleetArgs& f,
                common::ProgressBar* bar, FleetPlanned& p) {
  const int n = fleet.uav_count();
  pl::FleetPlanOptions opt;
  opt.lagrangian_only = a.solver == "lagrangian";
  opt.solve.progress = bar;
  if (f.binding == "round_robin") opt.binding = ms::round_robin_binding(n, fleet.ugv_count());
  opt.conflicts = f.conflicts == "ignore" ? pl::ConflictRule::kIgnore : pl::ConflictRule::kDisjointWindows;
  opt.before_model = [&](int, int, const std::shared_ptr<const common::World>& world) {
    (void)guard_solve(world, pl::discretization_of(world->scenario), delta, a.max_memory, a.max_time);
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
  ms::FleetAllocationReport report;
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
  p.allocation = report;
  for (int i = 0; i < n; ++i) {
    const auto& u = plan.uavs[static_cast<std::size_t>(i)];
    std::shared_ptr<const pl::Cmdp> model;
    std::shared_ptr<const pl::Policy> policy;
    try {
      policy = policy_of(u.result, u.delta, &model);
    } catch (const Infeasible& e) {
      throw Infeasible(pair_name(fleet, i, u.ugv) + ": " + e.what());
    } catch (const rdv::Error& e) {
      throw rdv::Error(pair_name(fleet, i, u.ugv) + ": " + e.what());
    }
    ms::FleetUavResult r;
    r.delta = u.delta;
    r.mixed = alloc.uavs[static_cast<std::size_t>(i)].mixed;
    add_uav(fleet, i, u.ugv, u.world, std::move(policy), std::move(model), u.solve_s, a, p, std::move(r));
  }
}

}  // namespace

FleetPlanned plan_fleet_uavs(const common::Fleet& fleet, double delta, const PlanArgs& a, const FleetArgs& f,
                             common::ProgressBar* bar) {
  if (!f.joint() && !f.conflicts.empty())
    throw UsageError("--fleet-conflicts: the independent-pairs baseline has no conflict rule (give --fleet-planner joint)");
  if (!f.joint() && !f.binding.empty())
    throw UsageError("--fleet-binding: the independent-pairs baseline binds round robin (give --fleet-planner joint)");
  FleetPlanned p;
  p.joint = f.joint();
  p.shared = f.shared();
  p.fleet_disturbances = parse_fleet_disturbances(f.disturbances, fleet);
  const auto t0 = std::chrono::steady_clock::now();
  if (p.joint)
    plan_joint(fleet, delta, a, f, bar, p);
  else
    plan_independent_pairs(fleet, delta, a, bar, p);
  p.plan_wall_s = seconds_since(t0);
  return p;
}

ms::FleetSimSetup fleet_setup(const common::Fleet& fleet, const FleetPlanned& p) {
  ms::FleetSimSetup setup;
  for (std::size_t i = 0; i < p.results.size(); ++i)
    setup.uavs.push_back({p.deciders[i].get(), p.results[i].ugv, p.results[i].seed, p.disturbances[i].uav_part(),
                          p.results[i].uav_id});
  for (std::size_t g = 0; g < fleet.ugvs.size(); ++g)
    setup.ugvs.push_back({fleet.ugvs[g].id, fleet.ugvs[g].chargers, p.fleet_disturbances.of_ugv(static_cast<int>(g))});
  return setup;
}

FleetFlown fly_fleet(const common::Fleet& fleet, FleetPlanned& p, int trials, int threads, const std::string& label,
                     common::ProgressBar* bar) {
  FleetFlown f;
  const auto t0 = std::chrono::steady_clock::now();
  if (!p.shared) {
    // Each UAV by the physical Monte Carlo of single-pair evaluate, from uav_seed(seed, i).
    for (std::size_t i = 0; i < p.results.size(); ++i) {
      auto& r = p.results[i];
      double elapsed = 0.0;
      f.trials.push_back(
          run_trials(*p.deciders[i], trials, r.seed, threads, label + " " + r.uav_id, bar, &elapsed, p.disturbances[i]));
      r.summary = ms::summarize(f.trials.back(), ms::EvalMode::kPhysical);
      r.summary.elapsed_s = elapsed;
    }
    f.elapsed_s = seconds_since(t0);
    return f;
  }
  // Coupled: every UAV's plan flown in one trial against the fleet's shared UGVs, split per UAV.
  const ms::FleetSimSetup setup = fleet_setup(fleet, p);
  std::function<void(int, int)> progress;
  if (bar) {
    bar->begin(label + " fleet (coupled)", trials, "trials");
    progress = [bar](int done, int) { bar->set(done); };
  }
  const std::vector<ms::FleetTrial> flown = ms::simulate_fleet_batch(setup, 0, trials, threads, progress);
  if (bar) bar->end();
  f.elapsed_s = seconds_since(t0);
  f.trials.assign(p.results.size(), {});
  for (std::size_t i = 0; i < p.results.size(); ++i) {
    f.trials[i].reserve(flown.size());
    for (const auto& t : flown) f.trials[i].push_back(t.uavs[i]);
    p.results[i].summary = ms::summarize(f.trials[i], ms::EvalMode::kPhysical);
    p.results[i].summary.elapsed_s = i == 0 ? f.elapsed_s : 0.0;  // one batch for all: its wall time once
  }
  f.coupling = ms::summarize_coupling(flown);
  return f;
}

ms::FleetEvalSummary summarize_flown(const common::Fleet& fleet, double delta, const FleetPlanned& p,
                                     const FleetFlown& flown) {
  auto s = ms::summarize_fleet(fleet, delta, p.results, flown.trials);
  if (p.joint) {
    s.planner = "joint";
    s.allocation = p.allocation;
  }
  s.coupling = p.shared ? "shared" : "none";
  s.shared = flown.coupling;
  return s;
}

std::string fleet_header(const common::Fleet& fleet, double delta, const FleetPlanned& p, std::uint64_t seed,
                         const std::string& what) {
  return fleet_header(fleet, "joint delta " + fmtd("%.6g", delta) + ", " + p.decider, p.shared, p.fleet_disturbances,
                      seed, what);
}

std::string fleet_header(const common::Fleet& fleet, const std::string& plan, bool shared,
                         const FleetDisturbances& dist, std::uint64_t seed, const std::string& what) {
  const int n = fleet.uav_count();
  std::string out = "fleet " + fleet.name + " (hash " + fleet.hash + "): " + std::to_string(n) + " UAV" +
                    (n == 1 ? "" : "s") + ", " + std::to_string(fleet.ugv_count()) + " UGV" +
                    (fleet.ugv_count() == 1 ? "" : "s") + ", " + plan + ", seed " + std::to_string(seed) +
                    ", physical mode, " + what + ", " +
                    (shared ? "coupled (the UAVs share the UGVs and their chargers)"
                            : "uncoupled (each UAV its own copy of its UGV)") +
                    "\n";
  if (!dist.empty())
    out += "disturbances " + dist.text(fleet) +
           " (flown by the UAVs they concern, unknown to the planner but for announced task points)\n";
  return out;
}

}  // namespace rdv::cli
