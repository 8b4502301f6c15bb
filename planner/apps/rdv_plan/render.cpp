// rdv_plan render: draw one sample mission on the road map with gnuplot (docs/evaluation.md).
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/mission/reporting.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;
namespace ms = rdv::mission;
namespace fs = std::filesystem;

CLI::App* add_render(CLI::App& app, RenderArgs& a) {
  auto* cmd = app.add_subcommand("render", "Draw one sample mission (paper Fig. 2/5) as PNG with gnuplot (a fleet scenario: every UAV and UGV on one map)");
  add_plan_options(cmd, a.plan, true, true);
  add_disturbance_option(cmd, a.plan);
  cmd->add_option("--trial", a.trial, "Trial index t")->check(common::count_range(0, kMaxIndex));
  cmd->add_option("--out", a.out, "Output prefix: PREFIX.png and PREFIX.gp")->check(common::output_file());
  add_replan_options(cmd, a.plan);
  add_fleet_options(cmd, a.fleet);
  return cmd;
}

int run_render(const RenderArgs& a) {
  if (!a.plan.sc.scenario.empty() && common::is_fleet_file(a.plan.sc.scenario)) return run_render_fleet(a);
  refuse_fleet_options(a.fleet);
  const auto bar = common::terminal_progress(false);  // progress on stderr when it is a terminal
  const Planned p = plan(a.plan, bar.get());
  const auto& w = *p.world;
  const auto r = ms::simulate_trial(*p.decider, a.plan.seed, a.trial, true, a.plan.disturbances);
  const std::string prefix = out_prefix(a.out, "route_" + w.scenario.name);
  const fs::path png = prefix + ".png";
  const fs::path gp = prefix + ".gp";
  const std::string caption =
      p.decider->name() + ", seed " + std::to_string(a.plan.seed) + " trial " + std::to_string(a.trial);
  write_text(gp, ms::route_gnuplot(r, w, a.plan.disturbances, caption, png));
  const bool plotted = ms::run_gnuplot(gp);
  std::printf("trial %llu: %s, %.1f s, %.1f km, %d rendezvous; wrote %s\n", static_cast<unsigned long long>(a.trial),
              pl::to_string(r.outcome), r.total_time_s, r.distance_m / 1000.0, r.rendezvous_count,
              plotted ? png.string().c_str() : (gp.string() + " (gnuplot failed)").c_str());
  return plotted ? kExitOk : kExitError;
}

}  // namespace rdv::cli
