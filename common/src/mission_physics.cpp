#include "rdv/common/mission_physics.hpp"

#include <algorithm>

#include "rdv/common/error.hpp"

namespace rdv::common {

LegFlight fly_leg(const EnergyParams& p, const Vec2& from, const Vec2& to, double speed_mps, double energy_before_j,
                  const LegDraw& draw, double energy_factor) {
  if (!(speed_mps > 0.0)) throw InputError("fly_leg: speed must be > 0");
  LegFlight f;
  f.from = from;
  f.to = to;
  f.length_m = distance(from, to);
  f.speed_mps = speed_mps;
  f.duration_s = f.length_m / speed_mps;
  f.energy_j = energy_factor * leg_energy_j(p, speed_mps, f.length_m, draw);
  f.energy_before_j = energy_before_j;
  if (f.energy_j > energy_before_j) {
    f.depleted = true;
    const double frac = f.energy_j > 0.0 ? std::clamp(energy_before_j / f.energy_j, 0.0, 1.0) : 0.0;
    f.flown_s = frac * f.duration_s;
    f.flown_m = frac * f.length_m;
    f.energy_after_j = 0.0;
  } else {
    f.flown_s = f.duration_s;
    f.flown_m = f.length_m;
    f.energy_after_j = energy_before_j - f.energy_j;
  }
  return f;
}

UgvDetour plan_detour(const World& w, const UgvState& start, const RendezvousPoint& rp) {
  if (rp.node < 0 || rp.node >= w.graph.node_count()) throw InputError("plan_detour: no rendezvous node");
  UgvDetour d;
  d.start = {w.graph.normalize(start.position), start.heading_task};
  d.node = rp.node;
  d.path = rp.ugv_path;
  d.drive_m = rp.ugv_drive_m;
  d.arrive_s = rp.ugv_drive_m / w.scenario.ugv.speed_mps;
  d.meet_s = rp.meet_after_s;
  d.depart_s = rp.meet_after_s + w.scenario.recharge_s;
  d.after = w.patrol.normalize({RoadPosition::at(rp.node), start.heading_task});
  return d;
}

namespace {

/// The road position `s_m` metres along the detour (clamped to p).
RoadPosition along_path(const World& w, const UgvDetour& d, double s_m) {
  const auto& g = w.graph;
  if (d.path.empty()) return RoadPosition::at(d.node);
  const RoadPosition& st = d.start.position;
  const int first = d.path.front();
  if (!st.at_node()) {
    const double len = g.edge_length(st.from, st.to);
    const bool toward_from = first == st.from;
    const double d0 = toward_from ? st.offset_m : len - st.offset_m;
    if (s_m < d0) return g.normalize({st.from, st.to, toward_from ? st.offset_m - s_m : st.offset_m + s_m});
    s_m -= d0;
  }
  for (std::size_t i = 0; i + 1 < d.path.size(); ++i) {
    const double len = g.edge_length(d.path[i], d.path[i + 1]);
    if (s_m < len) return g.normalize({d.path[i], d.path[i + 1], std::max(0.0, s_m)});
    s_m -= len;
  }
  return RoadPosition::at(d.path.back());
}

}  // namespace

UgvState detour_state_at(const World& w, const UgvDetour& d, double t_s) {
  if (t_s <= 0.0) return d.start;
  if (t_s < d.arrive_s) return {along_path(w, d, t_s * w.scenario.ugv.speed_mps), d.start.heading_task};
  if (t_s <= d.depart_s) return d.after;
  return w.patrol.advance(d.after, t_s - d.depart_s);
}

std::vector<Vec2> detour_polyline(const World& w, const UgvDetour& d) {
  std::vector<Vec2> pts;
  pts.push_back(w.graph.position_xy(d.start.position));
  for (int n : d.path) pts.push_back(w.graph.xy(n));
  return pts;
}

}  // namespace rdv::common
