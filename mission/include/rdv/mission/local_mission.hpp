#pragma once

// One mission in one process: the three cores of the rdv_planner, rdv_uav_agent and
// rdv_ugv_agent processes — MissionPlanner, the UAV's MissionExecutor on a SimulatedUav and
// the UGV's UgvExecutor on a SimulatedUgv — wired over the in-process SyncBus as the nodes
// wire them over Fast DDS, on the event-driven EventScheduler. `rdv_plan simulate` and every
// Monte Carlo trial run through it, so the distributed mission and the simulator share every
// mission rule (docs/simulation.md).

#include <cstdint>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/mission/mission_planner.hpp"
#include "rdv/mission/sync_bus.hpp"
#include "rdv/planner/trial.hpp"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/simulated_uav.hpp"
#include "rdv/ugv/simulated_ugv.hpp"
#include "rdv/ugv/ugv_executor.hpp"

namespace rdv::mission {

/// The messages between the cores (the domain forms of the DDS topics UavState, UgvState,
/// UavCommand, RendezvousPlan, RendezvousStatus and the UAV's outcome MissionEvent).
using MissionBus = SyncBus<uav::StateReport, ugv::StateAnswer, CommandOut, PlanOut, RendezvousStatusIn, UavOutcome>;

struct LocalMissionOptions {
  std::uint64_t seed = 1;
  std::uint64_t trial = 0;
  bool record_legs = false;  ///< keep every leg the UAV flies, by tour node (legs())
  /// Changes to the world the planner does not know: the simulated UAV applies the UAV's
  /// part, the simulated UGV the UGV's, as the two agent processes do (docs/simulation.md).
  common::Disturbances disturbances;
  /// The planner's mission log; unset: no log record is built.
  std::function<void(const nlohmann::json&)> log;
};

class LocalMission {
 public:
  /// `decider` must outlive the mission.
  LocalMission(const Decider& decider, LocalMissionOptions opt);
  LocalMission(const LocalMission&) = delete;
  LocalMission& operator=(const LocalMission&) = delete;

  /// Runs the mission to the planner's outcome. A core rejecting a message of this mission,
  /// or the mission stalling, breaks a mission rule: it throws rdv::Error. Once per restart.
  void run();

  /// Back to the state after construction, for trial `trial` of `seed` (the same options
  /// otherwise): every core, vehicle, the bus and the clock restart, keeping their buffers'
  /// memory and the shortest-path trees, so that a thread flying trial after trial allocates
  /// (almost) nothing per trial. The next run() flies that trial exactly as a new mission would.
  void restart(std::uint64_t seed, std::uint64_t trial);

  const MissionPlanner& planner() const { return planner_; }
  const uav::MissionExecutor& uav() const { return uav_; }
  const ugv::UgvExecutor& ugv() const { return ugv_; }
  /// The legs flown for the decision at tour node k (record_legs only).
  const std::vector<std::vector<planner::LegRecord>>& legs() const { return legs_; }

 private:
  /// Sees every leg the simulated UAV flies (record_legs), then flies it.
  class LegRecorder final : public uav::VehicleInterface {
   public:
    explicit LegRecorder(LocalMission& m) : m_(m) {}
    double sim_time_s() const override { return m_.uav_vehicle_.sim_time_s(); }
    double energy_j() const override { return m_.uav_vehicle_.energy_j(); }
    common::Vec2 position() const override { return m_.uav_vehicle_.position(); }
    void fly_to(const common::Vec2& target, double speed_mps, std::function<void(const uav::FlightResult&)> done) override;
    void wait_until(double t_s, std::function<void()> done) override { m_.uav_vehicle_.wait_until(t_s, std::move(done)); }
    void recharge(double duration_s, std::function<void()> done) override {
      m_.uav_vehicle_.recharge(duration_s, std::move(done));
    }
    void flying_into_tour_node(int k) override { m_.uav_vehicle_.flying_into_tour_node(k); }

   private:
    LocalMission& m_;
  };

  void wire();
  [[noreturn]] void broken(const char* core, const char* message, const std::string& why) const;

  const common::World& w_;
  LocalMissionOptions opt_;
  MissionConfig cfg_;
  /// Shortest-path trees of w_.graph, shared by the planner, the UGV executor and the simulated
  /// UGV (one tree per UGV position for the decision, the rendezvous point, the UGV's arrival
  /// time and its path check) and kept across restarts.
  common::PathTreeCache trees_;
  EventScheduler scheduler_;
  MissionBus bus_;
  uav::SimulatedUav uav_vehicle_;
  LegRecorder recorder_;
  uav::MissionExecutor uav_;
  ugv::SimulatedUgv ugv_vehicle_;
  ugv::UgvExecutor ugv_;
  MissionPlanner planner_;
  std::uint64_t uav_plan_id_ = 0;  ///< the plan of the UAV's current rendezvous (as the UAV node keeps it)
  int uav_plan_node_ = -1;         ///< its road node
  std::vector<std::vector<planner::LegRecord>> legs_;
};

}  // namespace rdv::mission
