// Reports of one recorded trial (rdv/mission/reporting.hpp): its events as text and its route map.

#include <algorithm>
#include <iterator>
#include <sstream>

#include "rdv/common/mission_physics.hpp"
#include "rdv/common/error.hpp"
#include "rdv/mission/fleet_evaluation.hpp"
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

/// The script's head (a PNG of `png`) and the road network's blocks ($roads, $nodes).
void map_head(std::ostringstream& o, const common::Scenario& sc, const common::RoadGraph& g, const std::filesystem::path& png) {
  o << "set terminal pngcairo size 1250,950 font 'Sans,9' noenhanced\nset output \"" << png.string() << "\"\n"
    << "set size ratio -1\nset key outside right top box\n";
  o << "$roads << EOD\n";
  for (const auto& e : sc.road_edges) {
    o << g.xy(e.a).x << ' ' << g.xy(e.a).y << "\n" << g.xy(e.b).x << ' ' << g.xy(e.b).y << "\n\n";
  }
  o << "EOD\n$nodes << EOD\n";
  for (int n = 0; n < g.node_count(); ++n) o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << g.id(n) << '\n';
  o << "EOD\n";
}

/// The rows of a tour block: its task points numbered (a closed tour's start once).
void tour_rows(std::ostringstream& o, const common::Scenario& sc) {
  for (int k = 0; k <= sc.legs(); ++k) {
    if (k == sc.legs() && sc.uav.tour.front() == sc.uav.tour.back()) break;  // closed tour: number the start once
    o << sc.tour_point(k).x << ' ' << sc.tour_point(k).y << ' ' << k << '\n';
  }
}

/// The rows of a flights block: every leg flown, each to where it ended.
void flown_rows(std::ostringstream& o, const TrialResult& r) {
  for (const auto& e : r.events)
    for (const auto& l : e.legs) {
      const auto end = l.flight.depleted ? flight_end(l.flight) : l.flight.to;
      o << l.flight.from.x << ' ' << l.flight.from.y << "\n" << end.x << ' ' << end.y << "\n\n";
    }
}

/// The rows of a detours block: each rendezvous' UGV detour.
void detour_rows(std::ostringstream& o, const TrialResult& r, const common::World& w) {
  for (const auto& e : r.events)
    if (e.detour) {
      for (const auto& pt : common::detour_polyline(w, *e.detour)) o << pt.x << ' ' << pt.y << '\n';
      o << "\n";
    }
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
  map_head(o, sc, g, png);
  o << "$tasks << EOD\n";
  for (std::size_t i = 0; i < sc.ugv.task_nodes.size(); ++i) {
    const int n = sc.ugv.task_nodes[i];
    o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << static_cast<char>('A' + static_cast<int>(i % 26)) << '\n';
  }
  o << "EOD\n$tour << EOD\n";
  tour_rows(o, sc);
  o << "EOD\n$flown << EOD\n";
  flown_rows(o, r);
  o << "EOD\n$stars << EOD\n";
  for (const auto& e : r.events)
    if (e.decision.rendezvous) o << e.decision.rendezvous->xy.x << ' ' << e.decision.rendezvous->xy.y << '\n';
  o << "EOD\n$soc << EOD\n";
  for (const auto& e : r.events)
    if (e.decision.rendezvous)
      o << sc.tour_point(e.k).x << ' ' << sc.tour_point(e.k).y << ' '
        << fmt("%.0f%%", 100.0 * e.energy_j / sc.uav.battery_j) << '\n';
  o << "EOD\n$detours << EOD\n";
  detour_rows(o, r, w);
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

std::string fleet_route_gnuplot(const FleetTrial& t, const std::vector<FleetTrialUav>& uavs,
                                const std::vector<std::string>& ugv_ids,
                                const std::vector<const common::World*>& ugv_worlds, const std::string& title,
                                const std::filesystem::path& png) {
  if (uavs.empty() || t.uavs.size() != uavs.size() || ugv_worlds.size() != ugv_ids.size())
    throw InputError("fleet_route_gnuplot: " + std::to_string(t.uavs.size()) + " results for " +
                     std::to_string(uavs.size()) + " UAVs, " + std::to_string(ugv_worlds.size()) + " worlds for " +
                     std::to_string(ugv_ids.size()) + " UGVs");
  static const char* const kUavColours[] = {"#d62728", "#ff7f0e", "#8c564b", "#e377c2", "#bcbd22", "#9467bd", "#7f7f7f", "#17becf"};
  static const char* const kUgvColours[] = {"#1f5fbf", "#2ca02c", "#006d6d", "#4b0082"};
  const common::World& w0 = *uavs.front().world;
  const auto& g = w0.graph;
  std::ostringstream o;
  map_head(o, w0.scenario, g, png);
  std::string plot = "plot $roads with lines lc rgb '#999999' lw 2 title 'road network', \\\n"
                     "  $nodes using 1:2 with points pt 7 ps 0.5 lc rgb 'black' title 'road node'";
  for (std::size_t j = 0; j < ugv_ids.size(); ++j) {
    const common::World& w = *ugv_worlds[j];
    const std::string c = kUgvColours[j % std::size(kUgvColours)];
    // Its patrol loop: from its start through every task node and back to the first.
    o << "$patrol" << j << " << EOD\n";
    common::UgvState st = w.ugv_start();
    for (std::size_t leg = 0; leg <= w.scenario.ugv.task_nodes.size(); ++leg) {
      const double span = w.patrol.distance_to_task(st) / w.scenario.ugv.speed_mps;
      const int steps = std::max(2, static_cast<int>(span / 10.0));
      for (int i = 0; i <= steps; ++i) {
        const auto xy = g.position_xy(w.patrol.advance(st, span * i / steps).position);
        o << xy.x << ' ' << xy.y << '\n';
      }
      st = w.patrol.advance(st, span);
    }
    o << "EOD\n$detours" << j << " << EOD\n";
    for (std::size_t i = 0; i < uavs.size(); ++i)
      if (uavs[i].ugv == static_cast<int>(j)) detour_rows(o, t.uavs[i], *uavs[i].world);
    o << "EOD\n$tasks" << j << " << EOD\n";
    for (std::size_t k = 0; k < w.scenario.ugv.task_nodes.size(); ++k) {
      const int n = w.scenario.ugv.task_nodes[k];
      o << g.xy(n).x << ' ' << g.xy(n).y << ' ' << ugv_ids[j] << ':' << static_cast<char>('A' + static_cast<int>(k % 26)) << '\n';
    }
    o << "EOD\n";
    const int rdv = j < t.coupling.rendezvous_per_ugv.size() ? t.coupling.rendezvous_per_ugv[j] : 0;
    plot += ", \\\n  $patrol" + std::to_string(j) + " with lines lc rgb '" + c + "' lw 5 dt 1 title '" + ugv_ids[j] +
            " patrol route', \\\n  $detours" + std::to_string(j) + " with lines lc rgb '" + c + "' lw 3 dt 2 title '" +
            ugv_ids[j] + " detours (" + std::to_string(rdv) + " rendezvous)', \\\n  $tasks" + std::to_string(j) +
            " using 1:2 with points pt 5 ps 2 lc rgb '" + c + "' notitle, \\\n  $tasks" + std::to_string(j) +
            " using 1:2:3 with labels offset -1.5,-1.2 tc rgb '" + c + "' notitle";
  }
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    const auto& r = t.uavs[i];
    const auto& sc = uavs[i].world->scenario;
    const std::string c = kUavColours[i % std::size(kUavColours)];
    const std::string n = std::to_string(i);
    o << "$tour" << n << " << EOD\n";
    tour_rows(o, sc);
    o << "EOD\n$flown" << n << " << EOD\n";
    flown_rows(o, r);
    o << "EOD\n$stars" << n << " << EOD\n";
    for (const auto& e : r.events)
      if (e.decision.rendezvous)
        o << e.decision.rendezvous->xy.x << ' ' << e.decision.rendezvous->xy.y << ' '
          << fmt("%.0f%%", 100.0 * e.energy_j / sc.uav.battery_j) << '\n';
    o << "EOD\n";
    const bool crashed = r.outcome == TrialOutcome::kUavDepleted && !r.events.empty() && !r.events.back().legs.empty();
    if (crashed) {
      const auto end = flight_end(r.events.back().legs.back().flight);
      o << "$crash" << n << " << EOD\n" << end.x << ' ' << end.y << "\nEOD\n";
    }
    plot += ", \\\n  $flown" + n + " with lines lc rgb '" + c + "' lw 1.5 title '" + uavs[i].uav_id + " (" +
            uavs[i].ugv_id + "): " + planner::to_string(r.outcome) + fmt(", %.0f s, ", r.total_time_s) +
            std::to_string(r.rendezvous_count) + " rendezvous', \\\n  $tour" + n +
            " using 1:2 with points pt 7 ps 1.2 lc rgb '" + c + "' notitle, \\\n  $tour" + n +
            " using 1:2:3 with labels offset 0.9,0.9 tc rgb '" + c + "' notitle, \\\n  $stars" + n +
            " using 1:2 with points pt 3 ps 3 lw 2 lc rgb '" + c + "' notitle, \\\n  $stars" + n +
            " using 1:2:3 with labels offset 0,-1.3 tc rgb '" + c + "' notitle";
    if (crashed)
      plot += ", \\\n  $crash" + n + " using 1:2 with points pt 2 ps 3 lw 3 lc rgb 'black' title '" + uavs[i].uav_id +
              " battery empty'";
  }
  o << "set title \"" << title << "\"\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n" << plot << "\n";
  return o.str();
}

}  // namespace rdv::mission
