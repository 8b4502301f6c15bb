#pragma once

// What the UAV mission executor needs from a vehicle. The simulated vehicle
// (simulated_uav.hpp) implements it with the physics of the in-process simulator; a bridge to
// a real autopilot (MAVLink, PX4 offboard, ...) implements the same four calls. See
// docs/distributed.md, "VehicleInterface", for a bridge example.
//
// Every call is asynchronous: it starts the manoeuvre and returns at once; the vehicle calls
// `done` exactly once, on the executor's thread, when the manoeuvre has finished (for the
// simulated vehicle: when the pacing clock reaches the manoeuvre's end). Times are sim times
// in seconds since the mission started; positions are scenario metres.

#include <functional>

#include "rdv/common/geometry.hpp"

namespace rdv::uav {

/// Result of one flight leg.
struct FlightResult {
  bool depleted = false;      ///< the battery ran out before the target was reached
  double end_time_s = 0.0;    ///< arrival time, or the time the battery ran out
  double energy_j = 0.0;      ///< energy left (0 when depleted)
  double distance_m = 0.0;    ///< distance flown on this leg (the part flown when depleted)
  common::Vec2 position;      ///< where the leg ended
  double leg_energy_j = 0.0;  ///< energy the whole leg needs / needed
};

class VehicleInterface {
 public:
  virtual ~VehicleInterface() = default;

  /// Sim time, battery energy [J] and position now.
  virtual double sim_time_s() const = 0;
  virtual double energy_j() const = 0;
  virtual common::Vec2 position() const = 0;

  /// Fly straight to `target` at ground speed `speed_mps`, starting now.
  virtual void fly_to(const common::Vec2& target, double speed_mps,
                      std::function<void(const FlightResult&)> done) = 0;
  /// Said just before the fly_to that ends at tour node `k` (the forward leg, or the return
  /// leg of a rendezvous). The simulated vehicle flies an extra task point there when one is
  /// set (docs/simulation.md, "Disturbances"); a real vehicle's bridge may ignore it.
  virtual void flying_into_tour_node(int k) { (void)k; }
  /// Land where the vehicle is and stay on the ground (no energy used) until sim time `t_s`.
  virtual void wait_until(double t_s, std::function<void()> done) = 0;
  /// Recharge on the ground for `duration_s`; the battery is full afterwards.
  virtual void recharge(double duration_s, std::function<void()> done) = 0;
};

/// Runs `fn` when the sim clock reaches `t_s` (at once for event-driven pacing). The node
/// implements it over its io_context; cores and tests may use ImmediateScheduler.
class Scheduler {
 public:
  virtual ~Scheduler() = default;
  virtual void at_sim_time(double t_s, std::function<void()> fn) = 0;
};

}  // namespace rdv::uav
