#include "rdv/mission/fleet_evaluation.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "rdv/common/error.hpp"
#include "rdv/common/rng.hpp"
#include "rdv/mission/reporting.hpp"
#include "rdv/mission/simulation.hpp"
#include "text.hpp"

namespace rdv::mission {

using nlohmann::json;

std::vector<int> round_robin_binding(int uavs, int ugvs) {
  if (uavs < 1 || ugvs < 1) throw InputError("round_robin_binding: a fleet needs at least one UAV and one UGV");
  std::vector<int> b(static_cast<std::size_t>(uavs));
  for (int i = 0; i < uavs; ++i) b[static_cast<std::size_t>(i)] = i % ugvs;
  return b;
}

std::uint64_t uav_seed(std::uint64_t seed, int uav) { return common::fleet_uav_seed(seed, uav); }

FleetCouplingSummary summarize_coupling(const std::vector<FleetTrial>& trials) {
  FleetCouplingSummary c;
  if (trials.empty()) return c;
  for (const auto& t : trials) {
    c.conflicts_per_trial += t.coupling.conflicts;
    if (t.coupling.conflicts > 0) ++c.trials_with_conflict;
    c.charger_waits_per_trial += t.coupling.charger_waits;
    c.charger_wait_s_per_trial += t.coupling.charger_wait_s;
    c.late_wait_s_per_trial += t.coupling.late_wait_s;
  }
  const double n = static_cast<double>(trials.size());
  c.conflicts_per_trial /= n;
  c.charger_waits_per_trial /= n;
  c.charger_wait_s_per_trial /= n;
  c.late_wait_s_per_trial /= n;
  return c;
}

FleetEvalSummary summarize_fleet(const common::Fleet& fleet, double delta, std::vector<FleetUavResult> results,
                                 const std::vector<std::vector<TrialResult>>& trials) {
  const std::size_t n = results.size();
  if (n != fleet.uavs.size() || trials.size() != n)
    throw InputError("summarize_fleet: " + std::to_string(n) + " results and " + std::to_string(trials.size()) +
                     " trial sets for " + std::to_string(fleet.uavs.size()) + " UAVs");
  FleetEvalSummary s;
  s.fleet = fleet.name;
  s.hash = fleet.hash;
  s.delta = delta;
  s.pair_delta = pair_delta(delta, fleet.uav_count());
  s.trials = n > 0 ? static_cast<int>(trials[0].size()) : 0;
  for (const auto& t : trials)
    if (static_cast<int>(t.size()) != s.trials) throw InputError("summarize_fleet: the UAVs flew different trial counts");
  for (const auto& g : fleet.ugvs) s.ugv_ids.push_back(g.id);
  s.ugv_uavs.assign(fleet.ugvs.size(), {});
  s.avg_rendezvous_per_ugv.assign(fleet.ugvs.size(), 0.0);
  double survive = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    auto& r = results[i];
    if (r.ugv < 0 || r.ugv >= fleet.ugv_count()) throw InputError("summarize_fleet: UAV bound to an unknown UGV");
    if (!r.delta) r.delta = s.pair_delta;
    s.ugv_uavs[static_cast<std::size_t>(r.ugv)].push_back(static_cast<int>(i));
    survive *= 1.0 - r.planned.risk;
    s.planned_joint_risk_union += r.planned.risk;
    s.planned_sum_time_s += r.planned.expected_time_s;
  }
  s.planned_joint_risk_independent = 1.0 - survive;
  double sum_all = 0.0, span_all = 0.0, sum_ok = 0.0, span_ok = 0.0;
  for (int t = 0; t < s.trials; ++t) {
    bool failed = false;
    double sum = 0.0, span = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& r = trials[i][static_cast<std::size_t>(t)];
      failed = failed || r.outcome != TrialOutcome::kCompleted;
      sum += r.total_time_s;
      span = std::max(span, r.total_time_s);
      s.avg_rendezvous_per_ugv[static_cast<std::size_t>(results[i].ugv)] += r.rendezvous_count;
    }
    sum_all += sum;
    span_all += span;
    if (failed) {
      ++s.joint_failures;
    } else {
      ++s.joint_successes;
      sum_ok += sum;
      span_ok += span;
    }
  }
  if (s.trials > 0) {
    s.joint_failure_rate = static_cast<double>(s.joint_failures) / s.trials;
    s.avg_sum_time_all_s = sum_all / s.trials;
    s.avg_makespan_all_s = span_all / s.trials;
    for (auto& r : s.avg_rendezvous_per_ugv) r /= s.trials;
  }
  s.joint_failure_rate_ci95 = wilson_interval(s.joint_failures, s.trials);
  if (s.joint_successes > 0) {
    s.avg_sum_time_success_s = sum_ok / s.joint_successes;
    s.avg_makespan_success_s = span_ok / s.joint_successes;
  }
  for (const auto& r : results) s.elapsed_s += r.summary.elapsed_s;
  s.uavs = std::move(results);
  return s;
}

namespace {

bool joint(const FleetEvalSummary& s) { return s.planner == "joint"; }

/// The bound UAV u's pair was solved for (δ/n for the baseline).
double uav_delta(const FleetEvalSummary& s, const FleetUavResult& u) { return u.delta.value_or(s.pair_delta); }

}  // namespace

json to_json(const FleetAllocationReport& a) {
  return {{"status", a.status},
          {"lambda", a.lambda},
          {"delta_sum", a.delta_sum},
          {"relaxed_sum_time_s", a.relaxed_time_s},
          {"certified_sum_time_s", a.certified_time_s},
          {"lower_bound_s", a.lower_bound},
          {"gap", a.gap},
          {"binding_gap", a.binding_gap ? json(*a.binding_gap) : json(nullptr)},
          {"relaxed_lower_bound_s", a.relaxed_lower_bound},
          {"binding", a.binding},
          {"search", a.search},
          {"bindings", a.bindings},
          {"bindings_scored", a.scored},
          {"bindings_pruned", a.pruned},
          {"round_robin_sum_time_s", a.round_robin_time_s},
          {"passes", a.passes},
          {"reallocated", a.reallocated},
          {"solver", a.lagrangian_only ? "lagrangian" : "lp"},
          {"conflict_rule", a.conflict_rule},
          {"conflict_free", a.conflict_free},
          {"conflict_plans", a.conflict_plans},
          {"balanced_fallback", a.balanced},
          {"models_s", a.models_s},
          {"search_s", a.search_s},
          {"certify_s", a.certify_s}};
}

json to_json(const FleetEvalSummary& s) {
  json uavs = json::array();
  for (const auto& u : s.uavs) {
    json j = to_json(u.summary, u.base, &u.planned);
    j["uav"] = u.uav_id;
    j["ugv"] = u.ugv_id;
    j["seed"] = u.seed;
    j["solve_s"] = u.solve_s;
    j["uav_delta"] = uav_delta(s, u);
    j["replans"] = u.summary.replans;
    j["infeasible_replans"] = u.summary.infeasible_replans;
    j["max_replan_excess"] = u.summary.max_replan_excess;
    j["meets_uav_delta"] = meets_bound(u.summary, uav_delta(s, u));
    if (joint(s))
      j["mixed"] = u.mixed;
    else
      j["meets_pair_delta"] = meets_bound(u.summary, s.pair_delta);
    uavs.push_back(std::move(j));
  }
  json ugvs = json::array();
  for (std::size_t g = 0; g < s.ugv_ids.size(); ++g) {
    json bound = json::array();
    for (const int i : s.ugv_uavs[g]) bound.push_back(s.uavs[static_cast<std::size_t>(i)].uav_id);
    ugvs.push_back({{"ugv", s.ugv_ids[g]},
                    {"uavs", bound},
                    {"shared", s.ugv_uavs[g].size() > 1},
                    {"avg_rendezvous", s.avg_rendezvous_per_ugv[g]}});
  }
  json out = {{"fleet", s.fleet},
          {"hash", s.hash},
          {"planner", s.planner},
          {"delta", s.delta},
          {"planned_sum_time_s", s.planned_sum_time_s},
          {"trials", s.trials},
          {"joint_failures", s.joint_failures},
          {"joint_failure_rate", s.joint_failure_rate},
          {"joint_failure_rate_ci95", {s.joint_failure_rate_ci95.lo, s.joint_failure_rate_ci95.hi}},
          {"meets_delta", s.joint_failure_rate_ci95.lo <= s.delta},
          {"planned_joint_risk_independent", s.planned_joint_risk_independent},
          {"planned_joint_risk_union", s.planned_joint_risk_union},
          {"joint_successes", s.joint_successes},
          {"avg_sum_time_all_s", s.avg_sum_time_all_s},
          {"avg_makespan_all_s", s.avg_makespan_all_s},
          {"avg_sum_time_success_s", s.avg_sum_time_success_s},
          {"avg_makespan_success_s", s.avg_makespan_success_s},
          {"elapsed_s", s.elapsed_s},
          {"uavs", uavs},
          {"ugvs", ugvs},
          {"coupling", s.coupling}};
  if (s.shared)
    out["shared_ugvs"] = {{"conflicts_per_trial", s.shared->conflicts_per_trial},
                          {"trials_with_conflict", s.shared->trials_with_conflict},
                          {"charger_waits_per_trial", s.shared->charger_waits_per_trial},
                          {"charger_wait_s_per_trial", s.shared->charger_wait_s_per_trial},
                          {"late_wait_s_per_trial", s.shared->late_wait_s_per_trial}};
  if (joint(s) && s.allocation) {
    out["binding"] = s.allocation->binding == "search" ? "searched" : s.allocation->binding;
    out["allocation"] = to_json(*s.allocation);
  } else {
    out["baseline"] = "independent_pairs";
    out["binding"] = "round_robin";
    out["pair_delta"] = s.pair_delta;
  }
  return out;
}

std::string format_fleet_plan(const FleetEvalSummary& s) {
  std::string out;
  if (joint(s) && s.allocation) {
    const auto& a = *s.allocation;
    out = fmt("joint planner: one common multiplier lambda* = %.6g over the %zu UAVs' Lagrangians (%s), sum of "
              "delta_i = %.6g <= delta %.6g\n",
              a.lambda, s.uavs.size(), a.status.c_str(), a.delta_sum, s.delta);
    if (a.search == "fixed")
      out += fmt("  binding round robin (UAV i -> UGV i mod %zu), fixed\n", s.ugv_ids.size());
    else
      out += fmt("  binding searched (%s): %d of %lld bindings allocated, %lld proven no better by their dual bound; "
                 "round robin would give %.1f s\n",
                 a.search.c_str(), a.scored, static_cast<long long>(a.bindings), static_cast<long long>(a.pruned),
                 a.round_robin_time_s);
    out += fmt("  sum of E[T_i] %.3f s from the UAVs' %s at their delta_i (allocation %.3f s); joint dual bound "
               "%.3f s, gap %.2g",
               a.certified_time_s, a.lagrangian_only ? "Lagrangian solves (--solver lagrangian)" : "exact solves", a.relaxed_time_s, a.lower_bound, a.gap);
    if (a.binding_gap) out += fmt("; over every binding %.3f s, gap %.2g", a.relaxed_lower_bound, *a.binding_gap);
    out += fmt("\n  conflict rule %s: %s (%d plan%s certified)", a.conflict_rule.c_str(),
               a.conflict_free ? "no two UAVs of one UGV have overlapping rendezvous windows"
               : a.conflict_rule == "ignore" ? "some UAVs of one UGV have overlapping rendezvous windows"
               : a.balanced ? "no binding tried is free of overlapping windows: the best binding with at most "
                              "ceil(n/m) UAVs per UGV instead (no bound claimed under coupling)"
                            : "no binding tried is free of overlapping windows: the best plan is kept (no bound claimed "
                              "under coupling)",
               a.conflict_plans, a.conflict_plans == 1 ? "" : "s");
    out += fmt("\n  %d backward passes; models %.2f s, allocation and search %.2f s, exact solves %.2f s\n", a.passes,
               a.models_s, a.search_s, a.certify_s);
  } else {
    out = fmt("baseline independent pairs (UAV i -> UGV i mod %zu), each pair solved for delta / %zu = %.6g, "
              "blind to the other UAVs\n",
              s.ugv_ids.size(), s.uavs.size(), s.pair_delta);
  }
  for (std::size_t g = 0; g < s.ugv_ids.size(); ++g) {
    std::string bound;
    for (const int i : s.ugv_uavs[g]) bound += (bound.empty() ? "" : ", ") + s.uavs[static_cast<std::size_t>(i)].uav_id;
    const bool shared = s.coupling == "shared";
    out += fmt("  %-8s serves %s%s\n", s.ugv_ids[g].c_str(), bound.empty() ? "no UAV" : bound.c_str(),
               s.ugv_uavs[g].size() <= 1 ? ""
               : shared ? ": several UAVs share this UGV (flown coupled: one UGV, its rendezvous in order, its chargers)"
               : joint(s) ? ": several UAVs count on this UGV, each flown with its own copy of it (--fleet-coupling none: "
                            "their rendezvous never collide here)"
                          : ": several UAVs count on this UGV, each flown with its own copy of it (--fleet-coupling none)");
  }
  return out;
}

std::string format_fleet_report(const FleetEvalSummary& s) {
  std::string out = format_fleet_plan(s);
  out += fmt("\n%-8s %-8s %9s %9s %9s %-19s %9s %9s %8s %8s\n", "UAV", "UGV", "delta_i", "planned", "failures",
             "rate [95% Wilson]", "time ok", "time all", "rdv", "solve");
  for (const auto& u : s.uavs) {
    const auto& m = u.summary;
    const double d = uav_delta(s, u);
    out += fmt("%-8s %-8s %9.5f %9.5f %9d %.4f [%.4f,%.4f] %8.0fs %8.0fs %8.2f %7.2fs%s%s\n", u.uav_id.c_str(),
               u.ugv_id.c_str(), d, u.planned.risk, m.failures, m.failure_rate, m.failure_rate_ci95.lo,
               m.failure_rate_ci95.hi, m.avg_time_success_s, m.avg_time_all_s, m.avg_rendezvous_all, u.solve_s,
               u.mixed ? "  mixed" : "", meets_bound(m, d) ? "" : (joint(s) ? "  above delta_i" : "  above delta/n"));
  }
  out += "\n";
  out += fmt("%-40s %.5f [%.5f, %.5f] (%d of %d trials)  delta %.6g%s\n", "Joint failure rate (any UAV failed)",
             s.joint_failure_rate, s.joint_failure_rate_ci95.lo, s.joint_failure_rate_ci95.hi, s.joint_failures, s.trials,
             s.delta, s.joint_failure_rate_ci95.lo <= s.delta ? "" : "  ABOVE delta");
  out += fmt("%-40s %.5f independent, %.5f union bound\n", "Planned joint risk", s.planned_joint_risk_independent,
             s.planned_joint_risk_union);
  out += fmt("%-40s %.1f s\n", "Planned sum of expected tour times", s.planned_sum_time_s);
  out += fmt("%-40s %.1f s (all trials), %.1f s (%d trials all completed)\n", "Sum of tour times", s.avg_sum_time_all_s,
             s.avg_sum_time_success_s, s.joint_successes);
  out += fmt("%-40s %.1f s (all trials), %.1f s (all completed)\n", "Makespan (longest tour)", s.avg_makespan_all_s,
             s.avg_makespan_success_s);
  for (std::size_t g = 0; g < s.ugv_ids.size(); ++g)
    out += fmt("%-40s %.2f per trial\n", ("Rendezvous with " + s.ugv_ids[g]).c_str(), s.avg_rendezvous_per_ugv[g]);
  if (s.shared) {
    const auto& c = *s.shared;
    out += fmt("%-40s %.3f per trial (%d of %d trials with one)\n", "UGV conflicts (ordered while committed)",
               c.conflicts_per_trial, c.trials_with_conflict, s.trials);
    out += fmt("%-40s %.3f per trial, %.1f s per trial\n", "Charger waits (every charger busy)", c.charger_waits_per_trial,
               c.charger_wait_s_per_trial);
    out += fmt("%-40s %.1f s per trial\n", "Waits past the meeting time", c.late_wait_s_per_trial);
  } else {
    out += fmt("%-40s none: each UAV flew its own copy of its UGV (--fleet-coupling none)\n", "Coupling");
  }
  out += fmt("%-40s %.3f s\n", "Wall time of the trials", s.elapsed_s);
  return out;
}

namespace {

/// The UAVs (their ids) bound to each UGV, and the sum and the longest of the UAVs' tour times.
struct TrialTotals {
  std::vector<std::vector<std::string>> bound;
  double sum_s = 0.0;
  double makespan_s = 0.0;
  std::vector<std::string> failed;
};
TrialTotals totals(const FleetTrial& t, const std::vector<FleetTrialUav>& uavs, std::size_t ugvs) {
  if (t.uavs.size() != uavs.size())
    throw InputError("fleet trial: " + std::to_string(t.uavs.size()) + " results for " + std::to_string(uavs.size()) + " UAVs");
  TrialTotals o;
  o.bound.assign(ugvs, {});
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    o.bound.at(static_cast<std::size_t>(uavs[i].ugv)).push_back(uavs[i].uav_id);
    o.sum_s += t.uavs[i].total_time_s;
    o.makespan_s = std::max(o.makespan_s, t.uavs[i].total_time_s);
    if (t.uavs[i].outcome != TrialOutcome::kCompleted) o.failed.push_back(uavs[i].uav_id);
  }
  return o;
}

int rendezvous_of(const FleetTrial& t, std::size_t g) {
  return g < t.coupling.rendezvous_per_ugv.size() ? t.coupling.rendezvous_per_ugv[g] : 0;
}

}  // namespace

json fleet_trial_json(const FleetTrial& t, const std::vector<FleetTrialUav>& uavs, const std::vector<std::string>& ugv_ids,
                      bool coupled) {
  const TrialTotals tt = totals(t, uavs, ugv_ids.size());
  json ju = json::array();
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    json j = to_json(t.uavs[i], *uavs[i].world);
    j["uav_id"] = uavs[i].uav_id;
    j["ugv_id"] = uavs[i].ugv_id;
    j["delta_i"] = uavs[i].delta_i;
    ju.push_back(std::move(j));
  }
  json jg = json::array();
  for (std::size_t g = 0; g < ugv_ids.size(); ++g)
    jg.push_back({{"ugv", ugv_ids[g]}, {"uavs", tt.bound[g]}, {"rendezvous", rendezvous_of(t, g)}});
  json out = {{"uavs", ju},
              {"ugvs", jg},
              {"coupling", coupled ? "shared" : "none"},
              {"sum_time_s", tt.sum_s},
              {"makespan_s", tt.makespan_s},
              {"joint_outcome", tt.failed.empty() ? "completed" : "uav_depleted"},
              {"failed_uavs", tt.failed}};
  if (coupled)
    out["shared_ugvs"] = {{"conflicts", t.coupling.conflicts},
                          {"charger_waits", t.coupling.charger_waits},
                          {"charger_wait_s", t.coupling.charger_wait_s},
                          {"late_wait_s", t.coupling.late_wait_s}};
  return out;
}

std::string format_fleet_trial(const FleetTrial& t, const std::vector<FleetTrialUav>& uavs,
                               const std::vector<std::string>& ugv_ids, bool coupled) {
  const TrialTotals tt = totals(t, uavs, ugv_ids.size());
  std::string out;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    const auto& r = t.uavs[i];
    out += fmt("%s%s with %s, delta_i %.6g\n", i ? "\n" : "", uavs[i].uav_id.c_str(), uavs[i].ugv_id.c_str(),
               uavs[i].delta_i);
    out += format_trial_events(r, *uavs[i].world);
    out += fmt("decisions %d, off-model %d, replans %d (%d infeasible)\n", r.decisions, r.off_model, r.replans,
               r.infeasible_replans);
  }
  out += "\n";
  for (std::size_t g = 0; g < ugv_ids.size(); ++g) {
    std::string bound;
    for (const auto& id : tt.bound[g]) bound += (bound.empty() ? "" : ", ") + id;
    out += fmt("%-40s %d (serves %s)\n", ("Rendezvous with " + ugv_ids[g]).c_str(), rendezvous_of(t, g),
               bound.empty() ? "no UAV" : bound.c_str());
  }
  if (coupled) {
    out += fmt("%-40s %d\n", "UGV conflicts (ordered while committed)", t.coupling.conflicts);
    out += fmt("%-40s %d, %.1f s\n", "Charger waits (every charger busy)", t.coupling.charger_waits,
               t.coupling.charger_wait_s);
    out += fmt("%-40s %.1f s\n", "Waits past the meeting time", t.coupling.late_wait_s);
  } else {
    out += fmt("%-40s none: each UAV flew its own copy of its UGV (--fleet-coupling none)\n", "Coupling");
  }
  std::string failed;
  for (const auto& id : tt.failed) failed += (failed.empty() ? "" : ", ") + id;
  out += fmt("%-40s %s\n", "Joint outcome",
             tt.failed.empty() ? "completed (every UAV)" : ("uav_depleted (" + failed + ")").c_str());
  out += fmt("%-40s %.1f s\n", "Sum of tour times", tt.sum_s);
  out += fmt("%-40s %.1f s\n", "Makespan (longest tour)", tt.makespan_s);
  return out;
}

std::string fleet_rows_csv_header(const std::vector<std::string>& uav_ids) {
  std::string h =
      "label,status,trials,joint_failure_rate,joint_ci_lo,joint_ci_hi,meets_delta,delta,planned_sum_time_s,"
      "avg_sum_time_all_s,avg_sum_time_success_s,avg_makespan_all_s,avg_makespan_success_s,conflicts_per_trial,"
      "charger_wait_s_per_trial,plan_s";
  for (const auto& id : uav_ids) h += "," + id + "_ugv," + id + "_delta_i," + id + "_failure_rate";
  return h + "\n";
}

std::string fleet_row_csv(const std::string& label, const FleetEvalSummary* s, double plan_s) {
  std::ostringstream o;
  o.precision(10);
  if (!s) {
    o << label << ",infeasible,,,,,,,,,,,,,," << plan_s << '\n';
    return o.str();
  }
  o << label << ",optimal," << s->trials << ',' << s->joint_failure_rate << ',' << s->joint_failure_rate_ci95.lo << ','
    << s->joint_failure_rate_ci95.hi << ',' << (s->joint_failure_rate_ci95.lo <= s->delta ? 1 : 0) << ',' << s->delta
    << ',' << s->planned_sum_time_s << ',' << s->avg_sum_time_all_s << ',' << s->avg_sum_time_success_s << ','
    << s->avg_makespan_all_s << ',' << s->avg_makespan_success_s << ','
    << (s->shared ? s->shared->conflicts_per_trial : 0.0) << ',' << (s->shared ? s->shared->charger_wait_s_per_trial : 0.0)
    << ',' << plan_s;
  for (const auto& u : s->uavs) o << ',' << u.ugv_id << ',' << uav_delta(*s, u) << ',' << u.summary.failure_rate;
  o << '\n';
  return o.str();
}

std::string format_fleet_rows_header() {
  return fmt("%-12s %-8s %-29s %-9s %-15s %-15s %-9s %-7s %s\n", "row", "delta", "joint rate [Wilson 95 %]",
             "plan E[T]", "sum all / ok", "makespan all/ok", "conflicts", "plan s", "per UAV: rate / delta_i");
}

std::string format_fleet_row(const std::string& label, const FleetEvalSummary* s, double plan_s) {
  if (!s) return fmt("%-12s infeasible (plan %.2f s)\n", label.c_str(), plan_s);
  std::string per;
  for (const auto& u : s->uavs)
    per += fmt("%s%.4f/%.4f%s", per.empty() ? "" : " ", u.summary.failure_rate, uav_delta(*s, u),
               meets_bound(u.summary, uav_delta(*s, u)) ? "" : "!");
  return fmt("%-12s %-8.4g %.4f [%.4f, %.4f]%-5s %8.0fs %7.0f/%-7.0f %7.0f/%-7.0f %-9s %-7.2f %s\n", label.c_str(),
             s->delta, s->joint_failure_rate, s->joint_failure_rate_ci95.lo, s->joint_failure_rate_ci95.hi,
             s->joint_failure_rate_ci95.lo <= s->delta ? "" : " HIGH", s->planned_sum_time_s, s->avg_sum_time_all_s,
             s->avg_sum_time_success_s, s->avg_makespan_all_s, s->avg_makespan_success_s,
             s->shared ? fmt("%.2f", s->shared->conflicts_per_trial).c_str() : "none", plan_s, per.c_str());
}

std::string fleet_sweep_gnuplot(const std::string& fleet, const std::string& planner, int trials,
                                const std::filesystem::path& csv, const std::filesystem::path& png) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1100,450 font 'Sans,10' noenhanced\nset output \"" << png.string() << "\"\n"
    << "set datafile separator ','\nset grid\nset key top right\n"
    << "set multiplot layout 1,2 title \"" << fleet << ": delta sweep of the " << planner << " planner, " << trials
    << " coupled trials per delta\"\n"
    << "set title 'Sum of tour times and makespan vs delta (all trials)'\nset xlabel 'delta'\nset ylabel 'time [s]'\n"
    << "plot \"" << csv.string() << "\" using 1:10 every ::1 with linespoints lw 2 lc rgb '#117733' title 'sum of tour times', \\\n"
    << "  '' using 1:12 every ::1 with linespoints lw 2 lc rgb '#aa3377' title 'makespan', \\\n"
    << "  '' using 1:9 every ::1 with lines dt 2 lc rgb 'black' title 'planned sum of E[T_i]'\n"
    << "set title 'Joint failure rate vs delta'\nset ylabel 'P(any UAV failed)'\nset key top left\n"
    << "plot \"" << csv.string()
    << "\" using 1:4:5:6 every ::1 with yerrorbars pt 7 ps 0.5 lc rgb '#4477aa' title 'coupled (Wilson 95 %)', \\\n"
    << "  x with lines dt 2 lc rgb 'red' title 'y = delta'\n"
    << "unset multiplot\n";
  return g.str();
}

}  // namespace rdv::mission
