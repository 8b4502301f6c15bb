#pragma once

// The UAV's mission executor (no DDS): flies the tour through a VehicleInterface, stops at
// every task node for a decision, executes forward and rendezvous commands, and reports
// decision points, phase changes, rendezvous statuses and the outcome through callbacks.
//
// Time: a command takes effect at the sim time of the decision point it answers, whenever
// it arrives, so message latency never changes the outcome.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rdv/common/action.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/uav/vehicle_interface.hpp"

namespace rdv::uav {

enum class Phase { kAtTaskNode, kFlying, kFlyingToRendezvous, kLandedWaiting, kCharging, kCompleted, kDepleted };
const char* to_string(Phase p);

using common::RendezvousStatus;
using common::to_string;

/// The four actions (rdv/common/action.hpp), the solver's.
using common::Action;

/// A state report: at a decision point (request_id != 0) or on a phase change.
struct StateReport {
  double t_s = 0.0;
  int k = 0;  ///< tour node the UAV is at (decision point) or heading to
  double energy_j = 0.0;
  common::Vec2 xy;
  Phase phase = Phase::kAtTaskNode;
  std::uint64_t request_id = 0;
};

/// The planner's answer to one decision point.
struct Command {
  std::uint64_t request_id = 0;
  int k = 0;
  Action action = Action::kForwardBe;
  common::Vec2 rendezvous_xy;   ///< rendezvous actions only
  std::string rendezvous_node;  ///< road node id (for the log)
  double meet_time_s = 0.0;     ///< absolute sim time of the meeting
  bool off_model = false;
};

struct StatusReport {
  double t_s = 0.0;
  int k = 0;
  RendezvousStatus status = RendezvousStatus::kArrived;
  std::string node;
};

/// One executed decision (what the UAV did at tour node k).
struct NodeRecord {
  int k = 0;
  double t_s = 0.0;
  double energy_j = 0.0;
  Action action = Action::kForwardBe;
  std::string rendezvous_node;
  double meet_time_s = 0.0;
  bool off_model = false;
};

struct MissionResult {
  std::string outcome;  ///< "completed", "uav_depleted" or "aborted" (charger_missing)
  std::string reason;   ///< why, when "aborted"; empty otherwise
  double total_time_s = 0.0;
  double distance_m = 0.0;
  double energy_j = 0.0;
  int rendezvous_count = 0;
  int final_k = 0;  ///< K when completed; the tour node of the last decision when depleted
  common::Vec2 xy;
  std::uint64_t legs_flown = 0;
  std::vector<NodeRecord> nodes;
};

class MissionExecutor {
 public:
  struct Callbacks {
    std::function<void(const StateReport&)> on_state;             ///< decision points + phase changes
    std::function<void(const StatusReport&)> on_rendezvous_status;
    std::function<void(const MissionResult&)> on_finished;
    /// Landed at the meet time without the charger (await_charger): the node bounds the wait.
    std::function<void()> on_waiting_for_charger;
  };

  /// `scenario` and `vehicle` must outlive the executor. `await_charger`: a rendezvous charges
  /// only once on_charger_arrived said the UGV is there (the UAV node and the in-process
  /// mission); false: the UGV is taken to be there at the meet time (the vehicle alone, as in
  /// the executor's own tests).
  MissionExecutor(const common::Scenario& scenario, VehicleInterface& vehicle, Callbacks callbacks,
                  bool await_charger = false);

  /// Reports the first decision point (tour node 0). Call once.
  void start();

  /// Back to the state after construction, for the next mission on the same vehicle (the
  /// in-process simulator's next trial; the vehicle and its scheduler restarted too), keeping
  /// the memory of its buffers.
  void restart();

  /// Applies the planner's command. Returns an empty string when accepted, otherwise why it
  /// was rejected (no pending decision, request id or k mismatch, bad action or point); a
  /// rejected command changes nothing.
  std::string on_command(const Command& c);

  /// The UGV planned to meet the UAV reports its arrival at road node `node` at its sim time
  /// `t_s`. The UAV starts charging only after it (docs/distributed.md, "A charge needs a
  /// charger"): at max(the meet time, t_s), whether the report comes before the UAV is there (a
  /// fleet's UGV reports at once when its charger frees later for this UAV) or after. Returns
  /// an empty string when taken, otherwise why it was ignored (no rendezvous under way, another
  /// node, a non-finite time); an ignored arrival changes nothing.
  std::string on_charger_arrived(const std::string& node, double t_s);

  /// The node's bound on waiting for the charger ran out: reports the rendezvous aborted and
  /// finishes the mission with outcome "aborted" and `reason`. Returns an empty string when
  /// done, otherwise why nothing was done (not waiting for the charger).
  std::string charger_missing(const std::string& reason);

  /// The vehicle cannot go on (a real vehicle's bridge reports a fault: docs/px4.md): reports the
  /// rendezvous under way, if any, aborted and finishes the mission with outcome "aborted" and
  /// `reason`; the manoeuvre under way is abandoned (the vehicle calls no `done` after its fault).
  /// Returns an empty string when done, otherwise why nothing was done (the mission is over).
  std::string abort(const std::string& reason);

  /// Stops the mission (planner asked, or lost): nothing more is flown or reported.
  void stop() { stopped_ = true; }

  bool finished() const { return finished_; }
  bool waiting_for_command() const { return pending_request_ != 0; }
  /// Landed at the rendezvous node after the meet time, the UGV not arrived yet.
  bool waiting_for_charger() const { return rv_waiting_; }
  std::uint64_t pending_request() const { return pending_request_; }
  int k() const { return k_; }
  const MissionResult& result() const { return result_; }

 private:
  void decision_point();
  void after_leg(const FlightResult& r, bool to_next_node);
  void report(Phase phase, std::uint64_t request_id = 0);
  void finish(const std::string& outcome, const std::string& reason = {});
  void charge();
  std::string check_rendezvous(const Command& c, double v) const;

  const common::Scenario& sc_;
  VehicleInterface& vehicle_;
  Callbacks cb_;
  bool await_charger_ = false;
  double road_length_m_ = 0.0;  ///< all road edges together: no UGV drive is longer
  // The mission's state (restart() resets every member below).
  int k_ = 0;
  std::uint64_t next_request_ = 1;
  std::uint64_t pending_request_ = 0;
  double decision_time_s_ = 0.0;
  bool started_ = false;
  bool finished_ = false;
  bool stopped_ = false;
  MissionResult result_;
  /// The rendezvous under way (its steps' callbacks read it): the road node, the meet time, the
  /// next tour point and the speed; whether it waits for its charger (from the command until the
  /// charge starts), whether the UGV has reported its arrival, and whether the UAV waits for it
  /// landed past the meet time.
  std::string rv_node_;
  double rv_meet_s_ = 0.0;
  common::Vec2 rv_next_;
  double rv_v_ = 0.0;
  bool rv_open_ = false;
  bool rv_charger_ = false;
  double rv_charger_s_ = 0.0;  ///< the sim time the UGV reported it is there for this UAV
  bool rv_waiting_ = false;
  bool rv_active_ = false;  ///< from a rendezvous command until its charge is done
};

}  // namespace rdv::uav
