#pragma once

// The coupled physical simulation of a fleet (docs/simulation.md, "Fleets: the coupled
// trial"): in one trial every UAV flies against the same UGV instances. Each UAV is today's
// mission core — its MissionPlanner (decisions, plans, replanning with the live budget), its
// MissionExecutor on a SimulatedUav (the legs, the landing, the wait for the charger, the
// recharge) — and each UGV is one shared vehicle that carries out the rendezvous it is
// ordered in the order the orders come (the UAVs' decisions in sim-time order): its detour for
// one UAV changes where it is for every other UAV bound to it, and its charger serves at most
// `chargers` UAVs at a time (a UAV landed at the meeting point waits on the ground, drawing no
// energy, until a charger is free: common/mission_physics.hpp's rule for waiting). All the
// vehicles run on one event-driven clock. With one UAV per UGV a trial is the single-pair
// trial of simulate_trial (tested), so the coupling is all that differs.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rdv/common/disturbance.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/planner/trial.hpp"

namespace rdv::mission {

/// One UAV of a coupled fleet trial.
struct FleetSimUav {
  const Decider* decider = nullptr;  ///< its pair's decider (world(): the pair's scenario); must outlive the run
  int ugv = 0;                       ///< the UGV it is bound to
  std::uint64_t seed = 1;            ///< its streams (uav_seed)
  common::Disturbances disturbances; ///< its own part (extra_task, new_task, energy bias) is flown; its UGV's part is ignored here
  std::string uav_id = "uav1";
};

/// One shared UGV.
struct FleetSimUgv {
  std::string id = "ugv1";
  int chargers = 1;                   ///< UAVs it recharges at a time
  common::Disturbances disturbances;  ///< its ugv_stop / ugv_speed
};

struct FleetSimSetup {
  std::vector<FleetSimUav> uavs;
  std::vector<FleetSimUgv> ugvs;  ///< every UGV a UAV is bound to must be listed
};

/// What the coupling did in one trial.
struct FleetTrialCoupling {
  /// Rendezvous ordered while the UGV was still committed to another UAV's rendezvous (it had
  /// not left that meeting point yet): the order waits for the earlier ones.
  int conflicts = 0;
  /// Rendezvous whose charge started after both the UAV and the UGV were at the meeting point
  /// because every charger was busy with another UAV, and the seconds so waited (summed).
  int charger_waits = 0;
  double charger_wait_s = 0.0;
  /// Seconds UAVs waited on the ground beyond their commanded meeting time, for any reason (a
  /// UGV late from an earlier commitment, or a busy charger), summed over the UAVs.
  double late_wait_s = 0.0;
  /// Rendezvous carried out per UGV.
  std::vector<int> rendezvous_per_ugv;
};

struct FleetTrial {
  std::vector<planner::TrialResult> uavs;  ///< per UAV, as simulate_trial's
  FleetTrialCoupling coupling;
};

/// Flies trial `trial` of the fleet (every UAV from its own seed's streams, trial `trial`).
/// With `record_events` every UAV's result has its decision events with their legs and detours,
/// as simulate_trial's with record_events. Throws rdv::Error when a core rejects a message (a
/// broken rule) or the mission stalls.
FleetTrial simulate_fleet_trial(const FleetSimSetup& setup, std::uint64_t trial, bool record_events = false);

/// Trials [first, first + count) on `threads` threads (0: all hardware threads), in trial order,
/// identical for any thread count. `progress(done, total)` as simulate_batch's.
std::vector<FleetTrial> simulate_fleet_batch(const FleetSimSetup& setup, std::uint64_t first_trial, int trials,
                                             int threads = 0, const std::function<void(int, int)>& progress = {});

}  // namespace rdv::mission
