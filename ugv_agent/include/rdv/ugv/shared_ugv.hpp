#pragma once

// A UGV shared by several UAVs of a fleet (no DDS): the one implementation of the shared UGV's
// rules (docs/simulation.md, "Fleets: the coupled trial"), used by the coupled fleet trial
// (mission/fleet_simulation.cpp) and by the fleet executor below, the UGV agent's core for a
// fleet.
//
// SharedUgv is the vehicle: its patrol (common::UgvPatrol under its disturbances) and its
// rendezvous, carried out in the order they are committed. A stop is the UGV's detour to a
// meeting point and its stay there: it arrives at arrive_s after the stop's start t0, its
// `chargers` chargers serve the UAVs met there (each charge starting when the UAV's meeting
// time has come, the UGV is there and a charger is free), and it leaves when the last charge
// ends, resuming its patrol from the point (plan_detour's `after`). An order committed before
// the UGV left its stop is carried out after it: at the same point it joins the stop, elsewhere
// the UGV drives there from the point once it left. Asked where it is before it left, the UGV
// answers where it will resume from (the point, its heading task): the state every later order
// starts from.
//
// FleetUgvExecutor sequences the UAVs' messages for a SharedUgv when they come from separate
// processes, in any order: the answers and commits must be those of the coupled trial, whose
// one clock takes the UAVs' decisions in sim-time order, each decision's order committed
// before the next decision is answered. So the executor answers the decision point with the
// smallest (sim time, UAV index) only when
//   * no decision it answered still waits for its command (one decision at a time), and
//   * every other UAV bound to it is known to be past that time: it has finished, or it waits
//     at a decision point of a later time (or the same time and a higher index), or it reported
//     a later sim time (a phase change), or its last decision was at that time or later (its
//     next decision point comes after a leg; after a rendezvous, after the charge ends), or —
//     when the mission is paced — the mission's sim clock is past that time by a margin.
// No UAV waits on another's answer in a cycle: a UAV in the air reports its next decision point
// without the UGV, and a UAV waiting for a charger of this UGV is told when it is free at the
// commit (the status carries the sim time).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/world.hpp"
#include "rdv/ugv/ugv_executor.hpp"

namespace rdv::ugv {

class SharedUgv {
 public:
  /// `world`: the road network and this UGV (a UAV's pair world); must outlive the vehicle.
  /// `disturbances`: its ugv_stop / ugv_speed (the UGV's part is taken).
  SharedUgv(const common::World& world, const common::Disturbances& disturbances, int chargers);

  /// At the start, no stop, no order (the next trial).
  void restart();

  /// The state the UGV answers at sim time t (t never decreases).
  common::UgvState answer(double t);

  /// A rendezvous committed at sim time t_s (the decision's): meet at `node` at meet_time_s,
  /// charge for recharge_s.
  struct Order {
    double t_s = 0.0;
    int node = -1;
    double meet_time_s = 0.0;
    double recharge_s = 0.0;
  };
  /// What carrying out one order gave.
  struct Commit {
    double charger_s = 0.0;  ///< when the UGV is at the point with a charger free for this UAV
    double charge_s = 0.0;   ///< when the charge starts (max of that and the meeting time)
    double done_s = 0.0;     ///< when the charge ends
    bool conflict = false;   ///< the order came before the UGV left its last stop
    double charger_wait_s = 0.0;
  };
  Commit commit(const Order& o);

  int rendezvous() const { return rendezvous_; }
  /// What it is doing at sim time t (>= the last commit's time).
  Phase phase_at(double t) const;

 private:
  bool busy(double t) const { return stop_ && t < leave_; }
  void fold(double t);

  const common::World& w_;
  common::Disturbances dist_;
  int chargers_;
  common::PathTreeCache trees_;
  double cursor_t_ = 0.0;
  common::UgvState cursor_;
  bool stop_ = false;  ///< a stop the patrol has not resumed from yet
  double t0_ = 0.0;    ///< its start (the order's time, or the departure from the stop before)
  common::UgvDetour detour_;
  std::vector<double> ends_;  ///< per charger, when its charge at the stop ends
  double leave_ = 0.0;
  int rendezvous_ = 0;
};

class FleetUgvExecutor {
 public:
  struct Callbacks {
    /// The answer to UAV `uav`'s decision point.
    std::function<void(int uav, const StateAnswer&)> on_state;
    /// A status of UAV `uav`'s rendezvous at its sim time: arrived (the UGV is at the point
    /// with a charger free for it), charging, done.
    std::function<void(int uav, const StatusReport&)> on_rendezvous_status;
  };

  /// `uavs`: how many UAVs are bound to the UGV (indices 0..uavs-1, in the fleet's order; ties
  /// of sim time go by index). `ugv` and `scheduler` must outlive the executor.
  FleetUgvExecutor(const common::World& world, SharedUgv& ugv, Scheduler& scheduler, int uavs, Callbacks cb);

  /// UAV `uav` is at tour node k at sim time t and waits for the answer to `request_id`.
  /// Returns why it was rejected, or an empty string (a duplicate is accepted and ignored).
  std::string on_decision_point(int uav, int k, double t_s, std::uint64_t request_id);
  /// The planner decided for UAV `uav` at tour node k, answering `request_id`.
  std::string on_command(int uav, int k, std::uint64_t request_id, bool rendezvous);
  /// A rendezvous plan of UAV `uav` for tour node k (the meeting point, time and recharge).
  std::string on_plan(int uav, Plan p);
  /// UAV `uav` reported sim time t (a phase change): it will not ask about an earlier time.
  void on_progress(int uav, double t_s);
  /// UAV `uav`'s mission is over: it asks nothing more.
  void on_finished(int uav);
  /// A paced mission's sim clock reads `now_s`, trustworthy up to `margin_s` (a message sent at
  /// a sim time before now_s - margin_s has arrived): every UAV is past now_s - margin_s.
  void on_clock(double now_s, double margin_s);

  int decisions_applied(int uav) const { return uavs_.at(static_cast<std::size_t>(uav)).applied; }
  int rendezvous_done() const { return ugv_.rendezvous(); }
  /// Commits that came while the UGV was still at an earlier stop, and charges delayed by a busy
  /// charger (their seconds summed).
  int conflicts() const { return conflicts_; }
  int charger_waits() const { return charger_waits_; }
  double charger_wait_s() const { return charger_wait_s_; }

 private:
  struct Query {
    int k = -1;
    double t_s = 0.0;
    std::uint64_t request_id = 0;
  };
  struct Uav {
    int applied = 0;        ///< decisions k < applied are carried out
    double known_t = -1.0;  ///< the latest sim time it reported
    /// Its next decision point comes after this (its last decision's time, or the end of the
    /// charge of the rendezvous it decided).
    double next_after = -1.0;
    bool finished = false;
    std::vector<Query> queries;     ///< not yet answered (one per k)
    std::optional<Query> answered;  ///< answered, its command not yet carried out
    struct CommandSeen {
      int k;
      std::uint64_t request_id;
      bool rendezvous;
    };
    std::vector<CommandSeen> commands;
    std::vector<Plan> plans;
  };
  void process();
  /// Whether UAV j is known to be past (t, i) (the order of decision points).
  bool past(int j, double t, int i) const;
  /// Carries out UAV i's answered decision once its command (and plan) is here; true if done.
  bool carry_out(int i);

  const common::World& w_;
  SharedUgv& ugv_;
  Scheduler& scheduler_;
  Callbacks cb_;
  std::vector<Uav> uavs_;
  double clock_past_ = -1.0;  ///< every UAV is past this sim time (a paced mission's clock)
  int busy_ = -1;             ///< the UAV whose answered decision waits for its command
  double last_t_ = -1.0;
  int conflicts_ = 0;
  int charger_waits_ = 0;
  double charger_wait_s_ = 0.0;
  std::vector<std::pair<int, StatusReport>> scheduled_;
};

}  // namespace rdv::ugv
