#pragma once

// The changes to the world a replan knows of and builds its model with (docs/solver.md,
// "Replanning"): read by build_cmdp where it takes a leg's length, a rendezvous's return leg and
// the UGV's patrol progress; part of the Replanner's cache key.

#include <vector>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/geometry.hpp"
#include "rdv/common/rendezvous.hpp"

namespace rdv::planner {

/// The range of the energy multiplier a model is built with (a `solve --from` situation file's
/// `known.energy_factor`; the mission's planned multipliers are clamped to it).
inline constexpr double kMinEnergyFactor = 0.5;
inline constexpr double kMaxEnergyFactor = 2.0;

/// The largest UGV patrol speed factor a model is built with: the mission's estimates are
/// clamped to [0, kMaxPatrolFactor] (mission/replanning.hpp), and a `solve --from` situation
/// file's `known.ugv_patrol_factor` must lie there.
inline constexpr double kMaxPatrolFactor = 2.0;

/// What a replan knows of the world beyond the scenario (docs/solver.md, "Replanning"): task
/// points announced to the planner (the UAV's flight into tour node k+1 — the forward leg, or the
/// return leg of a rendezvous decided at k — goes through the point, as the simulated UAV flies
/// it) and the UGV's estimated patrol speed factor (its patrol, not its rendezvous detours).
/// The UAV's energy multiplier to plan with (docs/solver.md, "Learning the energy model": the
/// learned credible bound) scales the energy of every leg the model flies, not its time.
/// Default: nothing changed, the scenario's model bit for bit.
struct KnownChanges {
  double ugv_patrol_factor = 1.0;        ///< patrol speed / the scenario's UGV speed
  std::vector<common::ExtraTask> tasks;  ///< at most one per tour node
  double energy_factor = 1.0;            ///< leg energy / the scenario's energy model (planned multiplier)

  bool empty() const { return ugv_patrol_factor == 1.0 && tasks.empty() && energy_factor == 1.0; }
  /// The length at which a leg of `length_m` costs its energy: energy_factor x length (P l / v is
  /// linear in l, so the model's energy of the leg scales by the factor; its time does not).
  double energy_length_m(double length_m) const { return energy_factor == 1.0 ? length_m : energy_factor * length_m; }
  /// The patrol's driving time in `dt_s` of sim time.
  double patrol_s(double dt_s) const { return ugv_patrol_factor * dt_s; }
  /// The length of the flight from `from` into tour node k+1 at `to` (through the task point of
  /// leg k, if one is known).
  double flight_into_m(int k, const common::Vec2& from, const common::Vec2& to) const;
  /// A rendezvous decided at k with its return leg through the task point of leg k (the point
  /// p itself is chosen as the live decision chooses it: common::solve_rendezvous).
  common::RendezvousPoint return_through_task(int k, common::RendezvousPoint rp, double uav_speed_mps,
                                              const common::Vec2& to) const;
  /// Without what lies before tour node k (a model from k never flies those legs): equal
  /// values give equal models from k.
  KnownChanges from_node(int k) const;
  bool operator==(const KnownChanges&) const = default;
};

}  // namespace rdv::planner
