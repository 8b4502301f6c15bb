#pragma once

// What the UGV executor needs from a vehicle. The simulated vehicle (simulated_ugv.hpp)
// follows common::UgvPatrol and common::mission_physics exactly; a bridge to a real ground
// robot (Nav2 action client, ...) implements the same calls. See docs/distributed.md.

#include <vector>

#include "rdv/common/ugv_motion.hpp"

namespace rdv::ugv {

enum class Phase { kPatrolling, kDetouring, kWaiting, kCharging, kReturning };
const char* to_string(Phase p);

/// A rendezvous the vehicle must carry out: from its state at `t0_s`, drive `path` to `node`,
/// wait there for the UAV until `meet_time_s`, charge it until `depart_time_s`, then resume
/// the patrol toward the task node it was heading to.
struct DetourOrder {
  double t0_s = 0.0;
  int node = -1;
  std::vector<int> path;
  double meet_time_s = 0.0;
  double depart_time_s = 0.0;
};

class VehicleInterface {
 public:
  virtual ~VehicleInterface() = default;

  /// The vehicle's state at sim time `t_s` (>= every time asked before, and >= the t0 of
  /// every order given). A simulated vehicle answers exactly from its plan; a real vehicle
  /// answers with its measured state when `t_s` is now (it is asked at decision points).
  virtual common::UgvState state_at(double t_s) = 0;
  virtual Phase phase_at(double t_s) const = 0;

  /// Takes a rendezvous order; its t0 must not be before a time already asked. Throws
  /// InputError when the order cannot be driven (unknown node, broken path).
  virtual void execute(const DetourOrder& order) = 0;
};

}  // namespace rdv::ugv
