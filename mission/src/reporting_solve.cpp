// Reports of a solve (rdv/mission/reporting.hpp): `rdv_plan solve`'s summary and JSON.

#include "rdv/mission/reporting.hpp"
#include "text.hpp"

namespace rdv::mission {

using nlohmann::json;
namespace pl = rdv::planner;

namespace {

/// The announced task points the model of a solve from `from` knows, as disturbance specs.
std::vector<std::string> known_task_specs(const pl::SituationFile& from) {
  common::Disturbances tasks;
  tasks.extra_tasks = from.known.tasks;
  return tasks.specs();
}

}  // namespace

json solve_json(const pl::SolveResult& r, const std::optional<pl::MonteCarloSummary>& mc,
                const std::optional<pl::ModelSizeEstimate>& est) {
  const auto& i = r.policy->info;
  const auto& m = *r.model;
  json j = pl::to_json(i);
  j.erase("lp");  // solve --json names the LP's sizes flat
  j.update({{"scenario", m.world->scenario.name},
            {"scenario_hash", m.world->scenario.hash},
            {"status", to_string(r.status)},
            {"battery_levels", m.disc.battery_levels},
            {"ugv_position_model", common::to_string(m.disc.ugv_model)},
            {"ugv_position_resolution_m", m.disc.ugv_resolution_m},
            {"battery_rounding", common::to_string(m.disc.rounding)},
            {"states", m.state_count()},
            {"ugv_states", m.ugv.size()},
            {"transitions", m.transition_count()},
            {"lp_rows", i.lp.rows},
            {"lp_cols", i.lp.cols},
            {"lp_nonzeros", i.lp.nonzeros},
            {"lp_cols_loaded", i.lp_loaded.cols},
            {"lp_nonzeros_loaded", i.lp_loaded.nonzeros},
            {"lp_pricing_rounds", i.lp_pricing_rounds},
            {"lagrangian_status", to_string(r.lagrangian.status)},
            {"lagrangian_iterations", r.lagrangian.iterations},
            {"lp_status", to_string(r.lp_status)},
            {"size_estimate",
             est ? json{{"states", est->states},
                        {"lp_nonzeros", est->lp_nonzeros},
                        {"bytes", est->bytes},
                        {"exact", est->exact},
                        {"estimate_s", est->estimate_s}}
                 : json(nullptr)}});
  if (mc)
    j["model_monte_carlo"] = {{"trials", mc->trials},
                              {"failure_rate", mc->failure_rate},
                              {"failure_rate_se", mc->failure_rate_se},
                              {"mean_time_s", mc->mean_time_s},
                              {"time_se_s", mc->time_se_s},
                              {"mean_rendezvous", mc->mean_rendezvous}};
  return j;
}

std::string format_solve_summary(const pl::SolveResult& r, const std::optional<pl::MonteCarloSummary>& mc,
                                 const std::optional<pl::ModelSizeEstimate>& est) {
  const auto& i = r.policy->info;
  const auto& m = *r.model;
  const auto& sc = m.world->scenario;
  std::string o = fmt("scenario        %s (hash %s), %d legs\n", sc.name.c_str(), sc.hash.c_str(), m.legs);
  o += fmt("discretization  %d battery levels, UGV %s (%.3g m)\n", m.disc.battery_levels,
           common::to_string(m.disc.ugv_model), m.disc.ugv_resolution_m);
  o += fmt("model           %d states (%zu UGV states), %lld transitions\n", m.state_count(), m.ugv.size(),
           static_cast<long long>(m.transition_count()));
  o += fmt("LP              %d rows, %d cols, %lld nonzeros\n", i.lp.rows, i.lp.cols,
           static_cast<long long>(i.lp.nonzeros));
  if (i.lp_loaded.cols > 0 && i.lp_loaded.cols < i.lp.cols)
    o += fmt("                CLP held %d cols, %lld nonzeros; the others priced out (%d pricing round%s)\n",
             i.lp_loaded.cols, static_cast<long long>(i.lp_loaded.nonzeros), i.lp_pricing_rounds,
             i.lp_pricing_rounds == 1 ? "" : "s");
  if (est)
    o += fmt("size estimate   %.0f states, %.0f LP nonzeros, peak memory %s (%s, %.2f s; docs/input_validation.md)\n",
             est->states, est->lp_nonzeros, pl::format_bytes(est->bytes).c_str(),
             est->exact ? "counted" : "extrapolated", est->estimate_s);
  o += fmt("status          %s (solver %s, lagrangian %s, %d passes, lambda %.6g, LP %s, %d iterations)\n",
           to_string(r.status), i.solver.c_str(), to_string(r.lagrangian.status), r.lagrangian.iterations, i.lambda,
           to_string(r.lp_status), i.lp_iterations);
  o += fmt("delta           %.6g\n", i.delta);
  // %.9g, not %.9f: a risk of 4.5e-11 must not print as 0.000000000 (rdv_plan's infeasible message agrees).
  o += fmt("risk            %.9g   (smallest achievable %.9g)\n", i.risk, i.min_risk);
  o += fmt("expected time   %.3f s   (Lagrangian lower bound %.3f s)\n", i.expected_time_s, i.lagrangian_lower_bound);
  o += fmt("rendezvous      %.4f expected\n", i.expected_rendezvous);
  o += fmt("timings [s]     transitions %.3f  lp_load %.3f  lagrangian %.3f  lp_solve %.3f  total %.3f\n",
           i.timings.transitions_s, i.timings.lp_load_s, i.timings.lagrangian_s, i.timings.lp_solve_s,
           i.timings.total_s);
  if (mc)
    o += fmt("model MC        %d trials: failure rate %.5f +- %.5f, mean time %.2f +- %.2f s, %.3f rendezvous\n",
             mc->trials, mc->failure_rate, mc->failure_rate_se, mc->mean_time_s, mc->time_se_s, mc->mean_rendezvous);
  return o;
}

json solve_from_json(const pl::SituationFile& from, const pl::ModelStart& start, double expected_time_s) {
  json known = {{"tasks", known_task_specs(from)}, {"ugv_patrol_factor", from.known.ugv_patrol_factor}};
  if (from.known.energy_factor != 1.0) known["energy_factor"] = from.known.energy_factor;  // a learned multiplier
  return {{"k", start.k},
          {"time_s", from.time_s},
          {"energy_j", from.situation.energy_j},
          {"battery_level", start.battery_level},
          {"risk_budget", from.risk_budget},
          {"known", std::move(known)},
          {"expected_end_s", from.time_s + expected_time_s}};
}

std::string format_solve_from(const pl::SituationFile& from, const pl::ModelStart& start, double expected_time_s) {
  return fmt("from            k = %d at %.3f s, %.1f J (level %d), risk budget %.9g; expected end %.3f s\n", start.k,
             from.time_s, from.situation.energy_j, start.battery_level, from.risk_budget,
             from.time_s + expected_time_s) +
         fmt("known           tasks %s, UGV patrol factor %.6g%s%s\n",
             common::specs_text(known_task_specs(from)).c_str(), from.known.ugv_patrol_factor,
             from.known.energy_factor == 1.0 ? "" : fmt(", UAV energy factor %.6g", from.known.energy_factor).c_str(),
             from.known.empty() ? " (nothing beyond the scenario)" : "");
}

}  // namespace rdv::mission
