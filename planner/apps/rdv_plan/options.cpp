#include "options.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "rdv/common/cli_checks.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;

void add_max_memory_option(CLI::App* cmd, std::string& value) {
  cmd->add_option("--max-memory", value,
                  "Stop before building a model, or holding trial results, estimated above this size (e.g. 8G, "
                  "512M; default 80 % of the available memory)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              (void)pl::parse_memory_size(text);
            } catch (const rdv::Error& e) {
              const std::string m = e.what();  // CLI11 names the option itself
              const std::string own = "--max-memory: ";
              return m.rfind(own, 0) == 0 ? m.substr(own.size()) : m;
            }
            return {};
          },
          "SIZE"));
}

void add_max_time_option(CLI::App* cmd, double& value) {
  cmd->add_option("--max-time", value,
                  "Stop before a solve estimated to take longer than this many seconds (the estimate is printed on "
                  "stderr when above 5 s; default 0: no limit)")
      ->check(common::finite_range(1.0, 1e9, " s", true));
}

std::optional<pl::ModelSizeEstimate> guard_solve(const std::shared_ptr<const common::World>& world,
                                                 const pl::Discretization& disc, double delta,
                                                 const std::string& max_memory, double max_time_s) {
  const auto limit = model_guard_bytes(max_memory, disc.battery_levels);
  if (limit == 0 && !(max_time_s > 0.0)) return std::nullopt;
  auto est = pl::estimate_model_size(world, disc, delta);
  pl::check_model_size(est, limit > 0 ? limit : max_memory_bytes(max_memory));
  pl::check_solve_time(est, max_time_s);
  if (est.time.total_s > kAnnounceSolveS) {
    const auto& t = est.time;
    std::fprintf(stderr,
                 "rdv_plan: estimated solve time %s (model %s, Lagrangian %s in ~%.0f passes, %s; "
                 "docs/input_validation.md)%s\n",
                 pl::format_seconds(t.total_s).c_str(), pl::format_seconds(t.build_s).c_str(),
                 pl::format_seconds(t.lagrangian_s).c_str(), est.work.passes,
                 est.work.clp ? ("CLP " + pl::format_seconds(t.clp_s)).c_str() : "certified by the dual bound",
                 max_time_s > 0.0 ? "" : "; --max-time S refuses longer ones");
  }
  return est;
}

void set_solve_progress(pl::SolveOptions& opt, common::Progress* progress,
                        const std::optional<pl::ModelSizeEstimate>& est) {
  opt.progress = progress;
  if (est) {
    opt.progress_states = est->states;
    opt.progress_passes = std::round(est->work.passes);
  }
}

std::uint64_t max_memory_bytes(const std::string& value) {
  return value.empty() ? pl::default_max_memory_bytes() : pl::parse_memory_size(value);
}

std::uint64_t model_guard_bytes(const std::string& value, int battery_levels) {
  return value.empty() && battery_levels <= kGuardFreeLevels ? 0 : max_memory_bytes(value);
}

void add_scenario_options(CLI::App* cmd, ScenarioArgs& a, bool required) {
  auto* o = cmd->add_option("--scenario", a.scenario, "Scenario JSON file (see docs/scenario.md)");
  if (required) o->required();
  cmd->add_option("--delta", a.delta, "Risk tolerance: P(UAV runs out of energy) <= delta, in [0, 1]")
      ->check(common::risk_bound());
  cmd->add_option("--battery-levels", a.battery_levels, "Battery grid size B (levels i E/(B-1)); 26 is the paper's 4% grid")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--ugv-resolution", a.ugv_resolution_m, "Resolution [m] at which equal UGV positions merge")
      ->check(common::finite_range(common::limits::kResolutionMinM, common::limits::kResolutionMaxM, " m"));
  cmd->add_option("--ugv-model", a.ugv_model, "UGV position model: exact (default) or snap_to_node (the paper's)")
      ->check(CLI::IsMember({"exact", "snap_to_node"}));
  cmd->add_option("--battery-rounding", a.battery_rounding,
                  "Energy left after a leg -> level: cell (energy uniform inside a level), floor (conservative; without --battery-levels it takes " + std::to_string(common::kFloorDefaultLevels) + " levels) or interpolate; default: the scenario's")
      ->check(CLI::IsMember({"floor", "interpolate", "cell"}));
}

std::vector<double> parse_double_list(const std::string& s, const char* what) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v))
      throw UsageError(std::string(what) + ": bad number \"" + item + "\"");
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(std::string(what) + ": empty list");
  return out;
}

std::string fmtd(const char* f, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace rdv::cli
