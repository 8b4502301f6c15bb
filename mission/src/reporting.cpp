#include "rdv/mission/reporting.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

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

namespace {

std::string fmt(const char* f, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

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
