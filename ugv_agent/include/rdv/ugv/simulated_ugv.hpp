#pragma once

// The simulated UGV: the patrol of common::UgvPatrol and the rendezvous detour of
// common::mission_physics (plan_detour / detour_state_at), the same physics as the
// in-process simulator. Its state at any sim time follows from its plan.
//
// Disturbances (the UGV's part of common::Disturbances, unknown to the planner): the patrol
// advances by Disturbances::ugv_drive_s — not at all inside a ugv_stop window, at
// ugv_speed's fraction of the scenario's speed otherwise. A rendezvous detour, once ordered,
// is driven as planned (docs/simulation.md, "Disturbances", says why).

#include <optional>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/world.hpp"
#include "rdv/ugv/vehicle_interface.hpp"

namespace rdv::ugv {

class SimulatedUgv final : public VehicleInterface {
 public:
  /// `world` must outlive the vehicle. Starts at world.ugv_start() at time 0. `trees`: a cache
  /// of world.graph's shortest-path trees to use (null: each tree is built).
  explicit SimulatedUgv(const common::World& world, const common::Disturbances& disturbances = {},
                        common::PathTreeCache* trees = nullptr);

  /// Back at world.ugv_start() at time 0 with no order, as constructed (the in-process
  /// simulator's next trial), keeping the memory of its buffers.
  void restart();

  common::UgvState state_at(double t_s) override;
  Phase phase_at(double t_s) const override;
  void execute(const DetourOrder& order) override;

 private:
  common::UgvState patrol_state_at(double t_s) const;

  const common::World& w_;
  common::Disturbances dist_;  ///< the UGV's part
  common::PathTreeCache* trees_;
  // The mission's state (restart() resets every member below).
  /// The patrol segment: from `cursor_` at `cursor_t_` (moved forward at every query, so the
  /// state is advanced leg by leg like the simulator does).
  double cursor_t_ = 0.0;
  common::UgvState cursor_;
  bool detouring_ = false;     ///< detour_ is the order being carried out
  common::UgvDetour detour_;   ///< the last order's (its path's memory kept for the next)
  double detour_t0_ = 0.0;
  double last_query_t_ = 0.0;
};

}  // namespace rdv::ugv
