#pragma once

// The UGV's executor (no DDS). It answers "where are you at sim time t" for every UAV
// decision point, exactly, and carries out rendezvous orders, in decision order:
//
//   the answer for decision point k is given only once the planner's decisions for every
//   earlier tour node are known here (a forward command, or a rendezvous command plus its
//   plan), so the answer never depends on which message arrived first.

#include <cstdint>
#include <functional>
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

/// Why plan `p` cannot be carried out in `world` (tour node, road node, times); empty when it can.
std::string plan_problem(const Plan& p, const common::World& world);

struct StateAnswer {
  int k = 0;
  double t_s = 0.0;
  common::UgvState state;
  Phase phase = Phase::kPatrolling;
  std::uint64_t request_id = 0;  ///< the decision point's it answers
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

  /// `trees`: a cache of world.graph's shortest-path trees to use (the in-process mission shares
  /// one with the planner and the simulated UGV); null: each tree is built.
  UgvExecutor(const common::World& world, VehicleInterface& vehicle, Scheduler& scheduler, Callbacks cb,
              common::PathTreeCache* trees = nullptr);

  /// Back to the state after construction, for the next mission on the same vehicle and
  /// scheduler (the in-process simulator's next trial; both restarted too), keeping the
  /// buffers' memory.
  void restart();

  /// The UAV is at tour node k at sim time t and waits for the answer to `request_id`.
  /// Returns why it was rejected, or an empty string.
  std::string on_decision_point(int k, double t_s, std::uint64_t request_id);
  /// The planner decided at tour node k (rendezvous or not), answering `request_id`; only the
  /// command whose request id matches the decision point the UGV answered is carried out.
  std::string on_command(int k, std::uint64_t request_id, bool rendezvous);
  /// A rendezvous plan for tour node k.
  std::string on_plan(Plan p);

  int decisions_applied() const { return applied_; }
  int rendezvous_done() const { return rendezvous_; }

 private:
  void process();

  const common::World& w_;
  VehicleInterface& vehicle_;
  Scheduler& scheduler_;
  Callbacks cb_;
  common::PathTreeCache* trees_;
  // The mission's state (restart() resets every member below). The lists are keyed by tour
  // node k and hold a few entries at a time; kept as vectors so that a mission allocates
  // nothing once they have grown.
  int applied_ = 0;  ///< decisions k < applied_ are carried out
  int rendezvous_ = 0;
  struct Query {
    int k;
    double t_s;
    std::uint64_t request_id;
  };
  struct Answered {
    int k;
    std::uint64_t request_id;
  };
  struct CommandSeen {
    int k;
    std::uint64_t request_id;
    bool rendezvous;
  };
  std::vector<Query> queries_;         ///< decision points not yet answered (one per k)
  std::vector<Answered> answered_;     ///< request id answered, by k
  std::vector<CommandSeen> commands_;  ///< commands received, by (k, request id)
  std::vector<Plan> plans_;            ///< one per k
  /// Rendezvous statuses scheduled for their sim times (the events hold their index).
  std::vector<StatusReport> scheduled_;
  double last_t_ = -1.0;
};

}  // namespace rdv::ugv
