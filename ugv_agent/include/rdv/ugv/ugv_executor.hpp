#pragma once

// The UGV's executor (no DDS). It answers "where are you at sim time t" for every UAV
// decision point, exactly, and carries out rendezvous orders, in decision order:
//
//   the answer for decision point k is given only once the planner's decisions for every
//   earlier tour node are known here (a forward command, or a rendezvous command plus its
//   plan), so the answer never depends on which message arrived first.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rdv/common/rendezvous.hpp"
#include "rdv/common/world.hpp"
#include "rdv/ugv/vehicle_interface.hpp"

namespace rdv::ugv {

/// Runs `fn` when the sim clock reaches `t_s` (at once for event-driven pacing).
class Scheduler {
 public:
  virtual ~Scheduler() = default;
  virtual void at_sim_time(double t_s, std::function<void()> fn) = 0;
};

using common::RendezvousStatus;
using common::to_string;

/// The planner's rendezvous plan, already converted to road node indices.
struct Plan {
  std::uint64_t plan_id = 0;
  int k = 0;
  double t0_s = 0.0;  ///< sim time of the decision the plan answers
  int node = -1;
  std::vector<int> path;
  double meet_time_s = 0.0;
  double recharge_s = 0.0;
};

struct StateAnswer {
  int k = 0;
  double t_s = 0.0;
  common::UgvState state;
  Phase phase = Phase::kPatrolling;
};

struct StatusReport {
  std::uint64_t plan_id = 0;
  int k = 0;
  double t_s = 0.0;
  RendezvousStatus status = RendezvousStatus::kArrived;
};

class UgvExecutor {
 public:
  struct Callbacks {
    std::function<void(const StateAnswer&)> on_state;
    std::function<void(const StatusReport&)> on_rendezvous_status;
  };

  UgvExecutor(const common::World& world, VehicleInterface& vehicle, Scheduler& scheduler, Callbacks cb);

  /// The UAV is at tour node k at sim time t and waits for the answer to `request_id`.
  /// Returns why it was rejected, or an empty string.
  std::string on_decision_point(int k, double t_s, std::uint64_t request_id);
  /// The planner decided at tour node k (rendezvous or not), answering `request_id`; only the
  /// command whose request id matches the decision point the UGV answered is carried out.
  std::string on_command(int k, std::uint64_t request_id, bool rendezvous);
  /// A rendezvous plan for tour node k.
  std::string on_plan(const Plan& p);

  int decisions_applied() const { return applied_; }
  int rendezvous_done() const { return rendezvous_; }

 private:
  void process();

  const common::World& w_;
  VehicleInterface& vehicle_;
  Scheduler& scheduler_;
  Callbacks cb_;
  int applied_ = 0;  ///< decisions k < applied_ are carried out
  int rendezvous_ = 0;
  struct Query {
    double t_s;
    std::uint64_t request_id;
  };
  std::map<int, Query> queries_;                               ///< k -> decision point, not yet answered
  std::map<int, std::uint64_t> answered_;                      ///< k -> request id answered
  std::map<int, std::map<std::uint64_t, bool>> commands_;      ///< k -> request id -> rendezvous?
  std::map<int, Plan> plans_;
  double last_t_ = -1.0;
};

}  // namespace rdv::ugv
