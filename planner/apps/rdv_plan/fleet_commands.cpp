// simulate, compare, sweep and render on a fleet scenario (docs/evaluation.md, "Fleets"): the
// fleet planned as evaluate plans it (fleet.hpp: the joint planner or the independent-pairs
// baseline, the same options), then one trial with its events (simulate, render), both planners
// side by side (compare), or the planner at every delta of a list (sweep).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fleet.hpp"
#include "rdv/mission/reporting.hpp"
#include "rdv/mission/simulation.hpp"

namespace rdv::cli {

using nlohmann::json;
namespace pl = rdv::planner;
namespace ms = rdv::mission;
namespace fs = std::filesystem;

namespace {

/// The UAVs of a plan as the trial's reports name them.
std::vector<ms::FleetTrialUav> trial_uavs(const FleetPlanned& p, double delta) {
  std::vector<ms::FleetTrialUav> out;
  for (std::size_t i = 0; i < p.results.size(); ++i)
    out.push_back({p.results[i].uav_id, p.results[i].ugv_id, p.results[i].ugv, p.uav_delta(i, delta), p.worlds[i].get()});
  return out;
}

std::vector<std::string> ugv_ids(const common::Fleet& fleet) {
  std::vector<std::string> out;
  for (const auto& g : fleet.ugvs) out.push_back(g.id);
  return out;
}

/// Trial `trial` of a plan with its events: coupled, one simulate_fleet_trial; uncoupled, each
/// UAV's simulate_trial with its own copy of its UGV (the rendezvous per UGV summed from theirs).
ms::FleetTrial fly_one(const common::Fleet& fleet, const FleetPlanned& p, std::uint64_t trial) {
  if (p.shared) return ms::simulate_fleet_trial(fleet_setup(fleet, p), trial, true);
  ms::FleetTrial t;
  t.coupling.rendezvous_per_ugv.assign(fleet.ugvs.size(), 0);
  for (std::size_t i = 0; i < p.results.size(); ++i) {
    t.uavs.push_back(ms::simulate_trial(*p.deciders[i], p.results[i].seed, trial, true, p.disturbances[i]));
    t.coupling.rendezvous_per_ugv[static_cast<std::size_t>(p.results[i].ugv)] += t.uavs.back().rendezvous_count;
  }
  return t;
}

/// The plan's summary without trials: what format_fleet_plan prints of it.
ms::FleetEvalSummary plan_summary(const common::Fleet& fleet, double delta, const FleetPlanned& p) {
  FleetFlown none;
  none.trials.assign(p.results.size(), {});
  return summarize_flown(fleet, delta, p, none);
}

/// The planner's name in JSON and tables.
const char* planner_name(const FleetPlanned& p) { return p.joint ? "joint" : "independent_pairs"; }

}  // namespace

int run_simulate_fleet(const SimulateArgs& a) {
  refuse_pair_options(a.plan, "simulate");
  const auto bar = common::terminal_progress(a.json);
  const common::Fleet fleet = load_fleet_with_overrides(a.plan);
  const double delta = fleet.planning.delta;
  const FleetPlanned p = plan_fleet_uavs(fleet, delta, a.plan, a.fleet, bar.get());
  const ms::FleetTrial t = fly_one(fleet, p, a.trial);
  const auto uavs = trial_uavs(p, delta);
  if (a.json) {
    json j = ms::fleet_trial_json(t, uavs, ugv_ids(fleet), p.shared);
    j["fleet"] = fleet.name;
    j["hash"] = fleet.hash;
    j["planner"] = planner_name(p);
    j["delta"] = delta;
    j["allocation"] = p.allocation ? ms::to_json(*p.allocation) : json(nullptr);
    j["decider"] = p.decider;
    j["seed"] = a.plan.seed;
    j["trial"] = a.trial;
    j["disturbances"] = p.fleet_disturbances.json(fleet);
    j["plan_wall_s"] = p.plan_wall_s;
    std::cout << j.dump() << std::endl;
    return kExitOk;
  }
  std::printf("%s", fleet_header(fleet, delta, p, a.plan.seed, "trial " + std::to_string(a.trial)).c_str());
  std::printf("%s\n", ms::format_fleet_plan(plan_summary(fleet, delta, p)).c_str());
  std::printf("%s", ms::format_fleet_trial(t, uavs, ugv_ids(fleet), p.shared).c_str());
  return kExitOk;
}

int run_render_fleet(const RenderArgs& a) {
  refuse_pair_options(a.plan, "render");
  const auto bar = common::terminal_progress(false);
  const common::Fleet fleet = load_fleet_with_overrides(a.plan);
  const double delta = fleet.planning.delta;
  const FleetPlanned p = plan_fleet_uavs(fleet, delta, a.plan, a.fleet, bar.get());
  const ms::FleetTrial t = fly_one(fleet, p, a.trial);
  const auto uavs = trial_uavs(p, delta);
  // Every UGV's world: a pair of a UAV bound to it, else its pair with the first UAV (unused UGV).
  std::vector<std::shared_ptr<const common::World>> own;
  std::vector<const common::World*> ugv_worlds(fleet.ugvs.size(), nullptr);
  for (std::size_t i = 0; i < p.results.size(); ++i)
    if (!ugv_worlds[static_cast<std::size_t>(p.results[i].ugv)]) ugv_worlds[static_cast<std::size_t>(p.results[i].ugv)] = p.worlds[i].get();
  for (std::size_t g = 0; g < ugv_worlds.size(); ++g)
    if (!ugv_worlds[g]) {
      own.push_back(std::make_shared<const common::World>(fleet.pair(0, static_cast<int>(g))));
      ugv_worlds[g] = own.back().get();
    }
  const std::string prefix = out_prefix(a.out, "route_" + fleet.name);
  const fs::path png = prefix + ".png";
  const fs::path gp = prefix + ".gp";
  const json tj = ms::fleet_trial_json(t, uavs, ugv_ids(fleet), p.shared);
  std::string coupling = p.shared ? "coupled, " + std::to_string(t.coupling.conflicts) + " UGV conflicts" : "uncoupled";
  const std::string title = fleet.name + ": " + planner_name(p) + " planner, delta " + fmtd("%g", delta) + ", seed " +
                            std::to_string(a.plan.seed) + " trial " + std::to_string(a.trial) + " - " +
                            tj["joint_outcome"].get<std::string>() + fmtd(", sum %.0f s", tj["sum_time_s"].get<double>()) +
                            fmtd(", makespan %.0f s", tj["makespan_s"].get<double>()) + " (" + coupling + ")" +
                            (p.fleet_disturbances.empty() ? "" : "\\ndisturbances: " + p.fleet_disturbances.text(fleet));
  write_text(gp, ms::fleet_route_gnuplot(t, uavs, ugv_ids(fleet), ugv_worlds, title, png));
  const bool plotted = ms::run_gnuplot(gp);
  std::printf("trial %llu: %s, sum of tour times %.1f s, makespan %.1f s, %s; wrote %s\n",
              static_cast<unsigned long long>(a.trial), tj["joint_outcome"].get<std::string>().c_str(),
              tj["sum_time_s"].get<double>(), tj["makespan_s"].get<double>(), coupling.c_str(),
              plotted ? png.string().c_str() : (gp.string() + " (gnuplot failed)").c_str());
  return plotted ? kExitOk : kExitError;
}

int run_compare_fleet(const CompareArgs& a) {
  refuse_pair_options(a.plan, "compare");
  if (!a.thresholds.empty())
    throw UsageError("--thresholds: the greedy baseline with the nearest UGV is not built for fleets (a UAV flies "
                     "against the one UGV it is bound to); compare flies the joint planner and the independent pairs");
  const auto bar = common::terminal_progress(false);
  const common::Fleet fleet = load_fleet_with_overrides(a.plan);
  check_fleet_trials(fleet, a.trials, a.plan.max_memory);
  const double delta = fleet.planning.delta;
  struct Row {
    std::string name;
    std::optional<ms::FleetEvalSummary> s;
    std::string infeasible;
    double plan_s = 0.0;
  };
  std::vector<Row> rows;
  std::string first;
  for (const bool joint : {true, false}) {
    FleetArgs f = a.fleet;
    f.planner = joint ? "joint" : "independent";
    if (!joint) f.binding.clear(), f.conflicts.clear();  // the joint planner's options
    Row r;
    r.name = joint ? "joint" : "independent";
    try {
      FleetPlanned p = plan_fleet_uavs(fleet, delta, a.plan, f, bar.get());
      r.plan_s = p.plan_wall_s;
      const FleetFlown flown = fly_fleet(fleet, p, a.trials, a.threads, "compare " + r.name, bar.get());
      r.s = summarize_flown(fleet, delta, p, flown);
      if (first.empty()) first = fleet_header(fleet, delta, p, a.plan.seed, std::to_string(a.trials) + " trials each");
    } catch (const Infeasible& e) {
      r.infeasible = e.what();
    }
    rows.push_back(std::move(r));
  }
  if (!rows[0].s && !rows[1].s) throw Infeasible(rows[0].infeasible);
  std::printf("%s", first.c_str());
  std::printf("greedy thresholds with the nearest UGV: not built for fleets (docs/evaluation.md, \"Fleets: compare\")\n");
  for (const auto& r : rows) {
    std::printf("\n== %s ==\n", r.name == "joint" ? "joint planner" : "baseline: independent pairs");
    if (r.s)
      std::printf("%s", ms::format_fleet_report(*r.s).c_str());
    else
      std::printf("%s\n", r.infeasible.c_str());
  }
  std::vector<std::string> ids;
  for (const auto& u : fleet.uavs) ids.push_back(u.id);
  const std::string prefix = out_prefix(a.out, "compare_" + fleet.name);
  const fs::path csv = prefix + ".csv";
  std::string text = ms::fleet_rows_csv_header(ids);
  std::printf("\n%s", ms::format_fleet_rows_header().c_str());
  for (const auto& r : rows) {
    text += ms::fleet_row_csv(r.name, r.s ? &*r.s : nullptr, r.plan_s);
    std::printf("%s", ms::format_fleet_row(r.name, r.s ? &*r.s : nullptr, r.plan_s).c_str());
  }
  write_text(csv, text);
  if (rows[0].s && rows[1].s) {
    const auto& j = *rows[0].s;
    const auto& b = *rows[1].s;
    const bool jm = j.joint_failure_rate_ci95.lo <= delta, bm = b.joint_failure_rate_ci95.lo <= delta;
    std::printf("joint vs independent pairs: sum of tour times %+.1f s (%+.1f %%), makespan %+.1f s (%+.1f %%), "
                "joint failure rate %+.5f; within delta: joint %s, independent %s\n",
                j.avg_sum_time_all_s - b.avg_sum_time_all_s,
                100.0 * (j.avg_sum_time_all_s - b.avg_sum_time_all_s) / b.avg_sum_time_all_s,
                j.avg_makespan_all_s - b.avg_makespan_all_s,
                100.0 * (j.avg_makespan_all_s - b.avg_makespan_all_s) / b.avg_makespan_all_s,
                j.joint_failure_rate - b.joint_failure_rate, jm ? "yes" : "no", bm ? "yes" : "no");
  }
  std::printf("wrote %s\n", csv.string().c_str());
  return kExitOk;
}

int run_sweep_fleet(const SweepArgs& a, const std::vector<double>& deltas) {
  refuse_pair_options(a.plan, "sweep");
  const auto bar = common::terminal_progress(false);
  common::Fleet fleet = load_fleet_with_overrides(a.plan);
  check_fleet_trials(fleet, a.trials, a.plan.max_memory);
  const FleetDisturbances dist = parse_fleet_disturbances(a.fleet.disturbances, fleet);  // a bad one before the first plan
  std::vector<std::string> ids;
  for (const auto& u : fleet.uavs) ids.push_back(u.id);
  const std::string prefix = out_prefix(a.out, "sweep_" + fleet.name);
  const fs::path csv = prefix + ".csv";
  std::ofstream o(csv);  // flushed row by row: an interrupted sweep keeps the rows it finished
  if (!o) throw StorageError("cannot write " + csv.string());
  o << ms::fleet_rows_csv_header(ids);
  std::printf("%s%s",
              fleet_header(fleet,
                           std::string(a.fleet.joint() ? "joint planner" : "independent pairs") + ", deltas " +
                               fmtd("%g", deltas.front()) + " to " + fmtd("%g", deltas.back()) + " (" +
                               std::to_string(deltas.size()) + ")",
                           a.fleet.shared(), dist, a.plan.seed, std::to_string(a.trials) + " trials a delta")
                  .c_str(),
              ms::format_fleet_rows_header().c_str());
  std::size_t step = 0;
  for (const double d : deltas) {
    if (bar) bar->set_outer("sweep delta " + fmtd("%g", d), static_cast<double>(step++), deltas.size());
    fleet.planning.delta = d;
    const std::string label = fmtd("%g", d);
    std::optional<ms::FleetEvalSummary> s;
    double plan_s = 0.0;
    try {
      FleetPlanned p = plan_fleet_uavs(fleet, d, a.plan, a.fleet, bar.get());
      plan_s = p.plan_wall_s;
      const FleetFlown flown = fly_fleet(fleet, p, a.trials, a.threads, "trials", bar.get());
      s = summarize_flown(fleet, d, p, flown);
    } catch (const Infeasible&) {
    }
    o << ms::fleet_row_csv(label, s ? &*s : nullptr, plan_s);
    o.flush();
    if (bar) bar->hide();
    std::printf("%s", ms::format_fleet_row(label, s ? &*s : nullptr, plan_s).c_str());
    std::fflush(stdout);
  }
  if (bar) bar->clear_outer();
  plot_csv(o, csv, prefix, [&](const fs::path& png) {
    return ms::fleet_sweep_gnuplot(fleet.name, a.fleet.joint() ? "joint" : "independent-pairs", a.trials, csv, png);
  });
  return kExitOk;
}

}  // namespace rdv::cli
