// Reports of one recorded trial (rdv/mission/reporting.hpp): its events as text and its route map.

#include <algorithm>
#include <sstream>

#include "rdv/common/mission_physics.hpp"
#include "rdv/mission/reporting.hpp"
#include "text.hpp"

namespace rdv::mission {

namespace {

std::string ugv_text(const common::UgvState& s, const common::World& w) {
  const auto& g = w.graph;
  if (s.position.at_node())
    return "at " + g.id(s.position.from) + " heading " +
           g.id(w.scenario.ugv.task_nodes[static_cast<std::size_t>(s.heading_task)]);
  return g.id(s.position.from) + "->" + g.id(s.position.to) + fmt(" +%.1f m", s.position.offset_m) + " heading " +
         g.id(w.scenario.ugv.task_nodes[static_cast<std::size_t>(s.heading_task)]);
}

/// Where a depleted flight ended: the part of the leg it flew.
common::Vec2 flight_end(const common::LegFlight& f) {
  return common::lerp(f.from, f.to, f.flown_m / std::max(1e-9, f.length_m));
}

}  // namespace

std::string format_trial_events(const TrialResult& r, const common::World& w) {
  std::string o;
  for (const auto& e : r.events) {
    const auto& d = e.decision;
    o += fmt("k=%-2d t=%8.1f s  E=%7.0f J (%5.1f %%)  UGV %s\n", e.k, e.time_s, e.energy_j,
             100.0 * e.energy_j / w.scenario.uav.battery_j, ugv_text(e.ugv, w).c_str());
    o += fmt("      -> %-13s u=%.3f p=[%.3f %.3f %.3f %.3f] level %d state %d%s%s\n", planner::to_string(d.action), e.u,
             d.probabilities[0], d.probabilities[1], d.probabilities[2], d.probabilities[3], d.battery_level, d.state,
             d.off_model ? " OFF-MODEL" : "", d.ugv_g >= 0 ? fmt(" ugv_match %.2f m", d.ugv_match_m).c_str() : "");
    if (d.rendezvous && e.detour) {
      const auto& rp = *d.rendezvous;
      o += fmt(
          "         rendezvous at %s (%.0f, %.0f): UAV %.0f m, UGV %.0f m (arrives %.1f s), meet %.1f s, "
          "leave %.1f s, return %.0f m\n",
          w.graph.id(rp.node).c_str(), rp.xy.x, rp.xy.y, rp.uav_flight_m, rp.ugv_drive_m, e.detour->arrive_s,
          rp.meet_after_s, e.detour->depart_s, rp.return_flight_m);
    }
    for (const auto& l : e.legs)
      o += fmt("         leg j=%-2d %7.0f m at %4.1f m/s: %8.0f J of %8.0f J%s\n", l.j, l.flight.length_m,
               l.flight.speed_mps, l.flight.energy_j, l.flight.energy_before_j, l.flight.depleted ? "  DEPLETED" : "");
  }
  o += fmt("outcome %s: time %.1f s, distance %.1f m, %d rendezvous%s\n", planner::to_string(r.outcome), r.total_time_s,
           r.distance_m, r.rendezvous_count,
           r.outcome == TrialOutcome::kUavDepleted
               ? (" (depleted on the action at k=" + std::to_string(r.depleted_at_k) + ")").c_str()
               : "");
  return o;
}

std::string route_gnuplot(const TrialResult& r, const common::World& w, const common::Disturbances& dist,
                          const std::string& caption, const std::filesystem::path& png) {
  const auto& sc = w.scenario;
  const auto& g = w.graph;
  std::ostringstream o;
  o << "set terminal pngcairo size 1250,950 font 'Sans,9' noenhanced\nset output \"" << png.string() << "\"\n"
    << "set size ratio -1\nset key outside right top box\n";
  o << "$roads << EOD\n";
  for (const auto& e : sc.road_edges) {
    o << g.xy(e.a).x << ' ' << g.xy(e.a).y << "\n" << g.xy(e.b).x << ' ' << g.xy(e.b).y << "\n\n";
  }
  o << "EOD\n$nodes << EOD\n";
  for (int n = 0; n < g.node_count(); ++n) o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << g.id(n) << '\n';
  o << "EOD\n$tasks << EOD\n";
  for (std::size_t i = 0; i < sc.ugv.task_nodes.size(); ++i) {
    const int n = sc.ugv.task_nodes[i];
    o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << static_cast<char>('A' + static_cast<int>(i % 26)) << '\n';
  }
  o << "EOD\n$tour << EOD\n";
  for (int k = 0; k <= sc.legs(); ++k) {
    if (k == sc.legs() && sc.uav.tour.front() == sc.uav.tour.back()) break;  // closed tour: number the start once
    o << sc.tour_point(k).x << ' ' << sc.tour_point(k).y << ' ' << k << '\n';
  }
  o << "EOD\n$flown << EOD\n";
  for (const auto& e : r.events)
    for (const auto& l : e.legs) {
      const auto end = l.flight.depleted ? flight_end(l.flight) : l.flight.to;
      o << l.flight.from.x << ' ' << l.flight.from.y << "\n" << end.x << ' ' << end.y << "\n\n";
    }
  o << "EOD\n$stars << EOD\n";
  for (const auto& e : r.events)
    if (e.decision.rendezvous) o << e.decision.rendezvous->xy.x << ' ' << e.decision.rendezvous->xy.y << '\n';
  o << "EOD\n$soc << EOD\n";
  for (const auto& e : r.events)
    if (e.decision.rendezvous)
      o << sc.tour_point(e.k).x << ' ' << sc.tour_point(e.k).y << ' '
        << fmt("%.0f%%", 100.0 * e.energy_j / sc.uav.battery_j) << '\n';
  o << "EOD\n$detours << EOD\n";
  for (const auto& e : r.events)
    if (e.detour) {
      for (const auto& pt : common::detour_polyline(w, *e.detour)) o << pt.x << ' ' << pt.y << '\n';
      o << "\n";
    }
  o << "EOD\n$ugvtrack << EOD\n";
  // The UGV's whole route during the mission: its patrol between decisions and its detours.
  for (const auto& e : r.events) {
    const double span = e.end_time_s - e.time_s;
    const int steps = std::max(2, static_cast<int>(span / 10.0));
    for (int i = 0; i <= steps; ++i) {
      const double tau = span * i / steps;
      // As the simulated UGV drives: its patrol advanced by the disturbed driving time.
      common::UgvState st;
      if (e.detour && tau <= e.detour->depart_s)
        st = common::detour_state_at(w, *e.detour, tau);
      else if (e.detour)
        st = w.patrol.advance(e.detour->after, dist.ugv_drive_s(e.time_s + e.detour->depart_s, e.time_s + tau));
      else
        st = w.patrol.advance(e.ugv, dist.ugv_drive_s(e.time_s, e.time_s + tau));
      const auto xy = g.position_xy(st.position);
      o << xy.x << ' ' << xy.y << '\n';
    }
  }
  o << "EOD\n$extra << EOD\n";
  for (const auto& x : dist.extra_tasks) o << x.xy.x << ' ' << x.xy.y << '\n';
  o << "EOD\n";
  if (r.outcome == TrialOutcome::kUavDepleted && !r.events.empty() && !r.events.back().legs.empty()) {
    const auto end = flight_end(r.events.back().legs.back().flight);
    o << "$crash << EOD\n" << end.x << ' ' << end.y << "\nEOD\n";
  }
  o << "set title \"" << sc.name << ": " << caption << " - " << planner::to_string(r.outcome)
    << fmt(", %.0f s", r.total_time_s) << fmt(", %.1f km", r.distance_m / 1000.0) << ", " << r.rendezvous_count
    << " rendezvous" << (dist.empty() ? "" : "\\ndisturbances: " + common::to_text(dist)) << "\"\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n"
    << "plot $roads with lines lc rgb '#999999' lw 2 title 'road network', \\\n"
    << "  $nodes using 1:2 with points pt 7 ps 0.5 lc rgb 'black' title 'road node', \\\n"
    << "  $ugvtrack with lines lc rgb '#7fb2ff' lw 6 title 'UGV route (this mission)', \\\n"
    << "  $detours with lines lc rgb '#1f5fbf' lw 3 dt 2 title 'UGV detour to rendezvous', \\\n"
    << "  $flown with lines lc rgb '#d62728' lw 1.5 title 'UAV flight', \\\n"
    << "  $tour using 1:2 with points pt 7 ps 1.2 lc rgb '#d62728' title 'UAV task point', \\\n"
    << "  $tour using 1:2:3 with labels offset 0.9,0.9 tc rgb '#8b0000' notitle, \\\n"
    << "  $tasks using 1:2 with points pt 5 ps 2 lc rgb '#1f5fbf' title 'UGV task node', \\\n"
    << "  $tasks using 1:2:3 with labels offset -1.2,-1.2 tc rgb '#1f5fbf' notitle, \\\n"
    << "  $stars using 1:2 with points pt 3 ps 3 lw 2 lc rgb '#ff8c00' title 'rendezvous point', \\\n"
    << "  $soc using 1:2:3 with labels offset 0,-1.3 tc rgb 'red' notitle";
  if (!dist.extra_tasks.empty())
    o << ", \\\n  $extra using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb '#9400d3' title 'extra task point (disturbance)'";
  if (r.outcome == TrialOutcome::kUavDepleted)
    o << ", \\\n  $crash using 1:2 with points pt 2 ps 3 lw 3 lc rgb 'black' title 'battery empty'";
  o << "\n";
  return o.str();
}

}  // namespace rdv::mission
