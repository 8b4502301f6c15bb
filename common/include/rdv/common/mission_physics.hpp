#pragma once

// Vehicle physics of one mission, shared by the in-process physical simulator (planner) and
// the distributed UAV / UGV agents: leg flights with a continuous battery, and the UGV's
// rendezvous detour as a function of time. No planner types here (docs/simulation.md).

#include <vector>

#include "rdv/common/energy_model.hpp"
#include "rdv/common/geometry.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/common/world.hpp"

namespace rdv::common {

/// One straight leg flown at constant ground speed from a battery holding `energy_before_j`.
struct LegFlight {
  Vec2 from;
  Vec2 to;
  double length_m = 0.0;
  double speed_mps = 0.0;
  double duration_s = 0.0;  ///< l / v: the full leg
  double energy_j = 0.0;    ///< energy the whole leg needs (P l / v)
  double energy_before_j = 0.0;
  bool depleted = false;        ///< energy_j > energy_before_j
  double flown_s = 0.0;         ///< duration_s, or until the battery empties
  double flown_m = 0.0;         ///< length_m, or the part flown before it empties
  double energy_after_j = 0.0;  ///< energy_before_j - energy_j, or 0 when depleted
};

/// Flies the leg with the random inputs `draw` (docs/simulation.md: e = P(v_inf, w) l / v,
/// times `energy_factor`, which only the uav_energy_bias disturbance sets). When
/// e > energy_before_j the battery empties after the fraction energy_before_j / e of the leg
/// (power is constant along a leg), so flown_s = (energy_before_j / e) duration_s.
LegFlight fly_leg(const EnergyParams& p, const Vec2& from, const Vec2& to, double speed_mps, double energy_before_j,
                  const LegDraw& draw, double energy_factor = 1.0);

/// The UGV's side of one rendezvous, in time relative to the decision (t = 0 when the UAV
/// decides at its task node): drive the shortest road path to p, wait for the UAV, recharge
/// with it, leave at depart_s = meet_s + recharge_s in state `after` and resume the patrol.
struct UgvDetour {
  UgvState start;         ///< live UGV state at the decision
  int node = -1;          ///< rendezvous road node p
  std::vector<int> path;  ///< road nodes from the start position to p (as RendezvousPoint::ugv_path)
  double drive_m = 0.0;   ///< road distance start -> p
  double arrive_s = 0.0;  ///< drive_m / v_g
  double meet_s = 0.0;    ///< Delta = max(drive time, UAV flight time)
  double depart_s = 0.0;  ///< Delta + T
  UgvState after;         ///< normalize({at(p), start.heading_task}): the state that resumes the patrol
};

UgvDetour plan_detour(const World& w, const UgvState& start, const RendezvousPoint& rp);

/// Where the UGV is `t_s` seconds after the decision: on its path to p, waiting/charging at
/// p, then (t_s > depart_s) on its patrol from `after`.
UgvState detour_state_at(const World& w, const UgvDetour& d, double t_s);

/// The polyline (x, y) the UGV drives from `start` through `path` (for maps and logs).
std::vector<Vec2> detour_polyline(const World& w, const UgvDetour& d);

/// Speed of an action: best range when `best_range`, else best endurance.
inline double uav_speed(const Scenario& s, bool best_range) {
  return best_range ? s.uav.speed_br_mps : s.uav.speed_be_mps;
}

}  // namespace rdv::common
