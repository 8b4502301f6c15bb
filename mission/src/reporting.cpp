#include "rdv/mission/reporting.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "text.hpp"

namespace rdv::mission {

using nlohmann::json;

std::optional<json> load_paper_reference(const std::filesystem::path& file, const std::string& scenario) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const json j = json::parse(in);
    if (!j.contains("scenarios") || !j["scenarios"].contains(scenario)) return std::nullopt;
    return j["scenarios"][scenario];
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::optional<json> paper_row(const json& reference, double delta) {
  if (!reference.contains("by_delta")) return std::nullopt;
  for (const auto& [key, row] : reference["by_delta"].items()) {
    char* end = nullptr;
    const double d = std::strtod(key.c_str(), &end);
    if (end != key.c_str() && std::abs(d - delta) < 1e-9) return row;
  }
  return std::nullopt;
}

std::optional<json> paper_convergence(const std::optional<json>& reference, const planner::PolicyInfo* planned) {
  constexpr const char* kTable = "mc_convergence_delta_0.1";
  if (!reference || !reference->contains(kTable) || !planned || !(std::abs(planned->delta - 0.1) < 1e-9))
    return std::nullopt;
  return (*reference)[kTable];
}

std::string format_evaluation_table(const EvalSummary& s, const TourBaseline& base, const planner::PolicyInfo* planned,
                                    const json* paper) {
  std::ostringstream o;
  auto row = [&](const std::string& name, const std::string& ours, const std::string& theirs) {
    char buf[256];
    if (paper)
      std::snprintf(buf, sizeof buf, "%-36s %-32s %s\n", name.c_str(), ours.c_str(), theirs.c_str());
    else
      std::snprintf(buf, sizeof buf, "%-36s %s\n", name.c_str(), ours.c_str());
    o << buf;
  };
  auto p = [&](const char* key, const char* f, double scale = 1.0) -> std::string {
    if (!paper || !paper->contains(key)) return "-";
    return fmt(f, (*paper)[key].get<double>() * scale);
  };
  row("", std::string("ours (") + to_string(s.mode) + ", " + std::to_string(s.trials) + " trials)",
      paper ? "paper" : "");
  row("Empirical failure rate",
      fmt("%.5f", s.failure_rate) + fmt(" [%.5f, ", s.failure_rate_ci95.lo) + fmt("%.5f]", s.failure_rate_ci95.hi),
      p("empirical_failure_rate", "%.5g"));
  row("Average route travel time", fmt("%.0f s", s.avg_time_success_s) + fmt(" (sd %.0f)", s.sd_time_success_s),
      p("avg_time_s", "%.0f s"));
  row("Route travel time overhead", fmt("%.1f %%", 100.0 * (s.avg_time_success_s / base.time_br_s - 1.0)),
      p("time_overhead_pct", "%.1f %%"));
  row("Average route travel distance", fmt("%.1f km", s.avg_distance_success_m / 1000.0),
      p("avg_distance_km", "%.1f km"));
  row("Travel distance overhead", fmt("%.1f %%", 100.0 * (s.avg_distance_success_m / base.length_m - 1.0)),
      p("distance_overhead_pct", "%.1f %%"));
  row("Average # of rendezvous",
      fmt("%.2f", s.avg_rendezvous_success) + fmt(" (all trials %.2f)", s.avg_rendezvous_all),
      p("avg_rendezvous", "%.1f"));
  o << "\n";
  row("Best-range tour (no battery limit)", fmt("%.0f s, ", base.time_br_s) + fmt("%.2f km", base.length_m / 1000.0),
      "");
  row("Mean time, all trials", fmt("%.1f s", s.avg_time_all_s) + fmt(" +- %.1f", s.time_all_se_s), "");
  if (planned) {
    row("LP planned risk", fmt("%.5f", planned->risk) + fmt("  (delta %.4g)", planned->delta), "");
    row("LP planned expected time", fmt("%.1f s", planned->expected_time_s), "");
    row("LP expected # of rendezvous", fmt("%.2f", planned->expected_rendezvous), "");
    row("Failure rate vs planned risk",
        fmt("z = %+.2f", s.failure_rate_se > 0 ? (s.failure_rate - planned->risk) / s.failure_rate_se : 0.0), "");
  }
  if (s.mode == EvalMode::kPhysical) {
    row("Off-model decisions", fmt("%.4f %%", 100.0 * s.off_model_share) + " of " + std::to_string(s.decisions), "");
    row("Mean UGV match distance", fmt("%.3f m", s.mean_ugv_match_m), "");
  }
  row("Wall time", fmt("%.3f s", s.elapsed_s) + fmt(" (%.0f trials/s)", s.elapsed_s > 0 ? s.trials / s.elapsed_s : 0.0),
      "");
  return o.str();
}

json to_json(const EvalSummary& s, const TourBaseline& base, const planner::PolicyInfo* planned) {
  json j = {{"mode", to_string(s.mode)},
            {"trials", s.trials},
            {"failures", s.failures},
            {"failure_rate", s.failure_rate},
            {"failure_rate_ci95", {s.failure_rate_ci95.lo, s.failure_rate_ci95.hi}},
            {"failure_rate_se", s.failure_rate_se},
            {"successes", s.successes},
            {"avg_time_success_s", s.avg_time_success_s},
            {"sd_time_success_s", s.sd_time_success_s},
            {"time_overhead_pct", 100.0 * (s.avg_time_success_s / base.time_br_s - 1.0)},
            {"avg_distance_success_m", s.avg_distance_success_m},
            {"distance_overhead_pct", 100.0 * (s.avg_distance_success_m / base.length_m - 1.0)},
            {"avg_rendezvous", s.avg_rendezvous_success},
            {"avg_rendezvous_all", s.avg_rendezvous_all},
            {"avg_time_all_s", s.avg_time_all_s},
            {"time_all_se_s", s.time_all_se_s},
            {"decisions", s.decisions},
            {"off_model_share", s.off_model_share},
            {"mean_ugv_match_m", s.mean_ugv_match_m},
            {"best_range_tour_time_s", base.time_br_s},
            {"tour_length_m", base.length_m},
            {"elapsed_s", s.elapsed_s},
            {"trials_per_s", s.elapsed_s > 0 ? s.trials / s.elapsed_s : 0.0},
            {"planned_risk", nullptr},
            {"planned_expected_time_s", nullptr}};
  if (planned) {
    j["delta"] = planned->delta;
    j["planned_risk"] = planned->risk;
    j["planned_expected_time_s"] = planned->expected_time_s;
    j["planned_expected_rendezvous"] = planned->expected_rendezvous;
    j["failure_rate_z_vs_planned"] = s.failure_rate_se > 0 ? (s.failure_rate - planned->risk) / s.failure_rate_se : 0.0;
  }
  return j;
}

json convergence_json(const std::vector<TrialResult>& trials, EvalMode mode, const std::vector<int>& counts,
                      const json* paper) {
  json conv = json::array();
  for (int c : counts) {
    const auto s = summarize(trials, mode, c);
    json row = {{"trials", c},
                {"failure_rate", s.failure_rate},
                {"failure_rate_ci95", {s.failure_rate_ci95.lo, s.failure_rate_ci95.hi}}};
    if (paper && paper->contains(std::to_string(c))) row["paper_failure_rate"] = (*paper)[std::to_string(c)];
    conv.push_back(row);
  }
  return conv;
}

std::string format_convergence_table(const std::vector<TrialResult>& trials, EvalMode mode,
                                     const std::vector<int>& counts, const json* paper) {
  std::string o = fmt("\nConvergence (failure rate over the first N trials)%s\n", paper ? "; paper's Table II beside" : "");
  o += fmt("%8s  %-10s %-22s %s\n", "N", "rate", "Wilson 95 %", paper ? "paper" : "");
  for (int c : counts) {
    const auto s = summarize(trials, mode, c);
    std::string paper_cell;
    if (paper && paper->contains(std::to_string(c)))
      paper_cell = fmt("%.3f", (*paper)[std::to_string(c)].get<double>());
    o += fmt("%8d  %-10.5f [%.5f, %.5f]     %s\n", c, s.failure_rate, s.failure_rate_ci95.lo, s.failure_rate_ci95.hi,
             paper_cell.c_str());
  }
  return o;
}

json replanning_json(const EvalSummary& s, const ReplanningDecider* rd) {
  if (!rd) return nullptr;
  json j = {{"replans", s.replans},
            {"infeasible_replans", s.infeasible_replans},
            {"max_excess", s.max_replan_excess},
            {"solves", rd->replanner().solves()},
            {"every", rd->options().every}};
  if (rd->options().learn.on)
    j["learning"] = {{"learning_replans", s.learning_replans},
                     {"trials", s.learned_trials},
                     {"energy_mean_avg", s.energy_mean_avg},
                     {"energy_mean_sd", s.energy_mean_sd},
                     {"energy_sd_avg", s.energy_sd_avg}};
  return j;
}

std::string format_replanning(const EvalSummary& s, int trials, const ReplanningDecider& rd) {
  return fmt("replans  %lld in %d trials (%zu solved, the rest from the cache of replans by discrete start state)\n",
             s.replans, trials, rd.replanner().solves()) +
         fmt("         %lld with an infeasible budget (the min-risk policy flew)%s\n", s.infeasible_replans,
             s.infeasible_replans > 0 ? fmt(", largest excess over the budget %.6g", s.max_replan_excess).c_str()
                                      : "") +
         (rd.options().learn.on
              ? fmt("learning %lld replans on the energy estimate; final multiplier estimate %.4f (sd over trials "
                    "%.4f, mean posterior sd %.4f)\n",
                    s.learning_replans, s.energy_mean_avg, s.energy_mean_sd, s.energy_sd_avg)
              : std::string());
}

std::string comparison_csv(const std::vector<ComparisonRow>& rows) {
  std::ostringstream o;
  o << "policy,trials,success_prob,success_ci_lo,success_ci_hi,avg_time_success_s,sd_time_success_s,avg_time_all_s,"
       "avg_rendezvous,meets_bound\n";
  for (const auto& r : rows)
    o << r.name << ',' << r.s.trials << ',' << 1.0 - r.s.failure_rate << ',' << 1.0 - r.s.failure_rate_ci95.hi << ','
      << 1.0 - r.s.failure_rate_ci95.lo << ',' << r.s.avg_time_success_s << ',' << r.s.sd_time_success_s << ','
      << r.s.avg_time_all_s << ',' << r.s.avg_rendezvous_success << ',' << (r.meets ? 1 : 0) << '\n';
  return o.str();
}

std::string format_comparison_table(const std::vector<ComparisonRow>& rows) {
  std::string o = fmt("%-10s %-26s %-22s %-14s %-11s %s\n", "policy", "success prob [95 %]", "duration (success) [s]",
                      "duration (all)", "rendezvous", "meets 1-delta");
  for (const auto& r : rows)
    o += fmt("%-10s %.4f [%.4f, %.4f]   %7.1f (sd %6.1f)      %8.1f       %5.2f       %s\n", r.name.c_str(),
             1.0 - r.s.failure_rate, 1.0 - r.s.failure_rate_ci95.hi, 1.0 - r.s.failure_rate_ci95.lo,
             r.s.avg_time_success_s, r.s.sd_time_success_s, r.s.avg_time_all_s, r.s.avg_rendezvous_success,
             r.meets ? "yes" : "no");
  bool cmdp_best = !rows.empty() && rows[0].meets;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].meets && rows[i].s.avg_time_success_s <= rows[0].s.avg_time_success_s) cmdp_best = false;
  o += fmt("\n(meets 1-delta: the success probability's 95 %% interval reaches 1 - delta)\n"
           "CMDP meets its bound with a shorter duration than every greedy baseline that meets it: %s\n",
           cmdp_best ? "yes" : "no");
  return o;
}

std::string comparison_gnuplot(const std::string& scenario, double delta, int trials, double best_range_time_s,
                               const std::filesystem::path& csv, const std::filesystem::path& png) {
  std::ostringstream o;
  o << "set terminal pngcairo size 1100,450 font 'Sans,10' noenhanced\nset output \"" << png.string() << "\"\n"
    << "set datafile separator ','\nset style fill solid 0.6 border -1\nset boxwidth 0.6\nset grid ytics\n"
    << "set multiplot layout 1,2 title \"" << scenario << ": CMDP (delta = " << delta << ") vs greedy baselines, "
    << trials << " physical trials each\"\n"
    << "set title 'Success probability'\nset key bottom right\nset yrange [0:1.05]\nset xtics rotate by -30\n"
    << "plot \"" << csv.string() << "\" every ::1 using 0:3:xtic(1) with boxes lc rgb '#4477aa' notitle, \\\n"
    << "  '' every ::1 using 0:3:4:5 with yerrorbars lc rgb 'black' pt 0 notitle, \\\n"
    << "  " << 1.0 - delta << " with lines dt 2 lc rgb 'red' title 'required 1 - delta'\n"
    << "set title 'Expected duration over successful trials [s]'\nset yrange [0:*]\n"
    << "plot \"" << csv.string() << "\" every ::1 using 0:6:xtic(1) with boxes lc rgb '#228833' notitle, \\\n"
    << "  '' every ::1 using 0:6:7 with yerrorbars lc rgb 'black' pt 0 title '+- 1 sd', \\\n"
    << "  " << best_range_time_s << " with lines dt 2 lc rgb 'black' title 'best-range tour, no battery limit'\n"
    << "unset multiplot\n";
  return o.str();
}

std::string sweep_csv_header() {
  return "delta,status,planned_risk,planned_expected_time_s,trials,failure_rate,failure_ci_lo,failure_ci_hi,"
         "avg_time_success_s,sd_time_success_s,avg_time_all_s,avg_rendezvous,off_model_share,states,solve_s\n";
}

std::string sweep_csv_row(const SweepRow& r) {
  std::ostringstream o;
  if (!r.feasible) {
    o << r.delta << ",infeasible,,,,,,,,,,,,," << r.solve_s << '\n';
    return o.str();
  }
  const auto& s = r.s;
  o << r.delta << ",optimal," << r.planned_risk << ',' << r.planned_expected_time_s << ',' << s.trials << ','
    << s.failure_rate << ',' << s.failure_rate_ci95.lo << ',' << s.failure_rate_ci95.hi << ',' << s.avg_time_success_s
    << ',' << s.sd_time_success_s << ',' << s.avg_time_all_s << ',' << s.avg_rendezvous_success << ','
    << s.off_model_share << ',' << r.states << ',' << r.solve_s << '\n';
  return o.str();
}

std::string sweep_table_header() {
  return fmt("%-7s %-10s %-12s %-10s %-22s %-20s %-8s %s\n", "delta", "risk(LP)", "E[T](LP) s", "fail rate",
             "Wilson 95 %", "T success s (sd)", "rdv", "solve s");
}

std::string format_sweep_row(const SweepRow& r) {
  if (!r.feasible) return fmt("%-7g infeasible\n", r.delta);
  return fmt("%-7g %-10.5f %-12.1f %-10.5f [%.5f, %.5f]   %7.1f (%6.1f)    %-8.2f %.2f\n", r.delta, r.planned_risk,
             r.planned_expected_time_s, r.s.failure_rate, r.s.failure_rate_ci95.lo, r.s.failure_rate_ci95.hi,
             r.s.avg_time_success_s, r.s.sd_time_success_s, r.s.avg_rendezvous_success, r.solve_s);
}

std::string sweep_gnuplot(const std::string& scenario, int trials, const std::filesystem::path& csv,
                          const std::filesystem::path& png) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1100,450 font 'Sans,10' noenhanced\nset output \"" << png.string() << "\"\n"
    << "set datafile separator ','\nset grid\nset key top right\n"
    << "set multiplot layout 1,2 title \"" << scenario << ": delta sweep, " << trials << " physical trials per delta\"\n"
    << "set title 'Risk tolerance vs task duration (successful trials)'\nset xlabel 'delta'\nset ylabel 'duration "
       "[s]'\n"
    << "plot \"" << csv.string()
    << "\" using 1:($9-$10):($9+$10) every ::1 with filledcurves fc rgb '#88cc88' fs transparent solid 0.5 title "
       "'mean +- 1 sd', \\\n"
    << "  '' using 1:9 every ::1 with lines lw 2 lc rgb '#117733' title 'mean', \\\n"
    << "  '' using 1:11 every ::1 with lines lw 1.5 lc rgb '#aa3377' title 'physical mean, all trials', \\\n"
    << "  '' using 1:4 every ::1 with lines dt 2 lc rgb 'black' title 'LP expected time (all trials)'\n"
    << "set title 'Empirical failure rate vs delta'\nset ylabel 'failure rate'\nset key top left\n"
    << "plot \"" << csv.string()
    << "\" using 1:6:7:8 every ::1 with yerrorbars pt 7 ps 0.5 lc rgb '#4477aa' title 'physical (Wilson 95 %)', \\\n"
    << "  x with lines dt 2 lc rgb 'red' title 'y = delta'\n"
    << "unset multiplot\n";
  return g.str();
}

bool run_gnuplot(const std::filesystem::path& script) {
  const std::string cmd = "gnuplot " + gnuplot_quote(script.string()) + " 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}

std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

}  // namespace rdv::mission
