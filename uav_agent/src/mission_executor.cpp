#include "rdv/uav/mission_executor.hpp"

#include <algorithm>

#include <cmath>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::uav {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kAtTaskNode: return "at_task_node";
    case Phase::kFlying: return "flying";
    case Phase::kFlyingToRendezvous: return "flying_to_rendezvous";
    case Phase::kLandedWaiting: return "landed_waiting";
    case Phase::kCharging: return "charging";
    case Phase::kCompleted: return "completed";
    case Phase::kDepleted: return "depleted";
  }
  return "unknown";
}

MissionExecutor::MissionExecutor(const common::Scenario& scenario, VehicleInterface& vehicle, Callbacks callbacks,
                                 bool await_charger)
    : sc_(scenario), vehicle_(vehicle), cb_(std::move(callbacks)), await_charger_(await_charger) {
  if (sc_.legs() < 1) throw InputError("UAV mission: the tour has no legs");
  for (const auto& e : sc_.road_edges) road_length_m_ += e.length_m;
}

// A rendezvous command must be one the planner can have computed (docs/security.md): the point
// a road node of the scenario, and the meeting neither before the UAV can fly there nor later
// than the UGV could drive anywhere on the road network (Problem 2 meets at
// max(drive / v_ugv, flight / v), and no shortest road path is longer than all roads together).
std::string MissionExecutor::check_rendezvous(const Command& c, double v) const {
  const int index = sc_.node_index(c.rendezvous_node);
  if (index < 0) return "rendezvous point \"" + c.rendezvous_node + "\" is not a road node of the scenario";
  const common::RoadNode* node = &sc_.road_nodes[static_cast<std::size_t>(index)];
  const double tol = 1e-6 * std::max(1.0, std::max(std::abs(node->xy.x), std::abs(node->xy.y)));
  if (std::abs(node->xy.x - c.rendezvous_xy.x) > tol || std::abs(node->xy.y - c.rendezvous_xy.y) > tol)
    return "rendezvous point (" + std::to_string(c.rendezvous_xy.x) + ", " + std::to_string(c.rendezvous_xy.y) +
           ") is not where road node " + node->id + " is";
  const double flight_s = common::distance(vehicle_.position(), node->xy) / v;
  const double earliest = decision_time_s_ + flight_s;
  const double latest = decision_time_s_ + std::max(flight_s, road_length_m_ / sc_.ugv.speed_mps);
  const double slack = 1e-6 * std::max(1.0, latest);
  if (c.meet_time_s < earliest - slack || c.meet_time_s > latest + slack)
    return "meet time " + std::to_string(c.meet_time_s) + " s is outside what the scenario allows for node " + node->id +
           " ([" + std::to_string(earliest) + ", " + std::to_string(latest) + "] s)";
  return {};
}

void MissionExecutor::restart() {
  k_ = 0;
  next_request_ = 1;
  pending_request_ = 0;
  decision_time_s_ = 0.0;
  started_ = false;
  finished_ = false;
  stopped_ = false;
  std::vector<NodeRecord> nodes = std::move(result_.nodes);
  nodes.clear();
  result_ = MissionResult{};
  result_.nodes = std::move(nodes);
  rv_node_.clear();
  rv_meet_s_ = 0.0;
  rv_next_ = {};
  rv_v_ = 0.0;
  rv_open_ = false;
  rv_charger_ = false;
  rv_waiting_ = false;
  rv_active_ = false;
}

void MissionExecutor::start() {
  if (started_) throw InputError("UAV mission: already started");
  started_ = true;
  decision_point();
}

void MissionExecutor::report(Phase phase, std::uint64_t request_id) {
  if (!cb_.on_state) return;
  StateReport s;
  s.t_s = vehicle_.sim_time_s();
  s.k = k_;
  s.energy_j = vehicle_.energy_j();
  s.xy = vehicle_.position();
  s.phase = phase;
  s.request_id = request_id;
  cb_.on_state(s);
}

void MissionExecutor::decision_point() {
  if (stopped_) return;
  pending_request_ = next_request_++;
  decision_time_s_ = vehicle_.sim_time_s();
  report(Phase::kAtTaskNode, pending_request_);
}

void MissionExecutor::finish(const std::string& outcome, const std::string& reason) {
  finished_ = true;
  pending_request_ = 0;
  result_.outcome = outcome;
  result_.reason = reason;
  result_.total_time_s = vehicle_.sim_time_s();
  result_.energy_j = vehicle_.energy_j();
  result_.final_k = k_;
  result_.xy = vehicle_.position();
  if (outcome == "completed" || outcome == "uav_depleted")
    report(outcome == "completed" ? Phase::kCompleted : Phase::kDepleted);  // aborted: it stays landed
  if (cb_.on_finished) cb_.on_finished(result_);
}

std::string MissionExecutor::on_command(const Command& c) {
  if (finished_) return "the mission is over";
  if (pending_request_ == 0) return "no decision is pending";
  if (c.request_id != pending_request_)
    return "request id " + std::to_string(c.request_id) + " does not match the pending " +
           std::to_string(pending_request_);
  if (c.k != k_) return "k = " + std::to_string(c.k) + " but the UAV is at tour node " + std::to_string(k_);
  const int a = static_cast<int>(c.action);
  if (!common::action_from_index(a)) return "unknown action " + std::to_string(a);
  const bool rendezvous = common::is_rendezvous(c.action);
  if (rendezvous && !(std::isfinite(c.rendezvous_xy.x) && std::isfinite(c.rendezvous_xy.y) &&
                      std::isfinite(c.meet_time_s) && c.meet_time_s >= decision_time_s_))
    return "rendezvous command with a non-finite point or a meet time before the decision";
  if (stopped_) return "the mission was stopped";
  const bool br = common::is_best_range(c.action);
  const double v = br ? sc_.uav.speed_br_mps : sc_.uav.speed_be_mps;
  if (rendezvous) {
    if (const std::string why = check_rendezvous(c, v); !why.empty()) return why;
  }

  pending_request_ = 0;
  NodeRecord rec{k_, decision_time_s_, vehicle_.energy_j(), c.action, c.rendezvous_node, c.meet_time_s, c.off_model};
  result_.nodes.push_back(rec);
  const common::Vec2 next = sc_.tour_point(k_ + 1);
  if (!rendezvous) {
    report(Phase::kFlying);
    vehicle_.flying_into_tour_node(k_ + 1);
    vehicle_.fly_to(next, v, [this](const FlightResult& r) { after_leg(r, true); });
    return {};
  }
  ++result_.rendezvous_count;
  // The steps below run one after the other (the next command comes after the last of them), so
  // they read the rendezvous from members and their callbacks capture only `this`.
  rv_node_ = c.rendezvous_node;
  rv_meet_s_ = c.meet_time_s;
  rv_next_ = next;
  rv_v_ = v;
  rv_open_ = await_charger_;
  rv_charger_ = !await_charger_;
  rv_charger_s_ = 0.0;
  rv_waiting_ = false;
  rv_active_ = true;
  report(Phase::kFlyingToRendezvous);
  vehicle_.fly_to(c.rendezvous_xy, v, [this](const FlightResult& r) {
    if (stopped_) return;
    result_.distance_m += r.distance_m;
    result_.legs_flown += 1;
    if (r.depleted) {
      rv_active_ = false;
      if (cb_.on_rendezvous_status) cb_.on_rendezvous_status({r.end_time_s, k_, RendezvousStatus::kAborted, rv_node_});
      finish("uav_depleted");
      return;
    }
    if (cb_.on_rendezvous_status) cb_.on_rendezvous_status({r.end_time_s, k_, RendezvousStatus::kArrived, rv_node_});
    report(Phase::kLandedWaiting);
    vehicle_.wait_until(rv_meet_s_, [this] {
      if (stopped_) return;
      if (rv_charger_) {
        if (rv_charger_s_ <= rv_meet_s_) {  // there first (a single pair's UGV always is)
          charge();
          return;
        }
        // Reported before the meet time came, free for this UAV only later (a fleet's UGV
        // charging another UAV first): the charge starts then.
        vehicle_.wait_until(rv_charger_s_, [this] {
          if (!stopped_) charge();
        });
        return;
      }
      rv_waiting_ = true;  // on_charger_arrived charges, or charger_missing ends the mission
      if (cb_.on_waiting_for_charger) cb_.on_waiting_for_charger();
    });
  });
  return {};
}

void MissionExecutor::charge() {
  rv_open_ = rv_charger_ = rv_waiting_ = false;
  if (cb_.on_rendezvous_status)
    cb_.on_rendezvous_status({vehicle_.sim_time_s(), k_, RendezvousStatus::kCharging, rv_node_});
  report(Phase::kCharging);
  vehicle_.recharge(sc_.recharge_s, [this] {
    if (stopped_) return;
    rv_active_ = false;
    if (cb_.on_rendezvous_status)
      cb_.on_rendezvous_status({vehicle_.sim_time_s(), k_, RendezvousStatus::kDone, rv_node_});
    report(Phase::kFlying);
    vehicle_.flying_into_tour_node(k_ + 1);
    vehicle_.fly_to(rv_next_, rv_v_, [this](const FlightResult& r2) { after_leg(r2, true); });
  });
}

std::string MissionExecutor::on_charger_arrived(const std::string& node, double t_s) {
  if (finished_ || stopped_ || !rv_open_) return "no rendezvous is under way";
  if (node != rv_node_) return "the rendezvous under way is at " + rv_node_ + ", not " + node;
  if (!std::isfinite(t_s)) return "non-finite arrival time";
  if (rv_charger_) return "the charger's arrival at " + node + " is known already";
  rv_charger_ = true;
  rv_charger_s_ = t_s;
  if (rv_waiting_) {
    rv_waiting_ = false;
    vehicle_.wait_until(t_s, [this] {
      if (!stopped_) charge();
    });
  }
  return {};
}

std::string MissionExecutor::charger_missing(const std::string& reason) {
  if (!rv_waiting_ || finished_ || stopped_) return "not waiting for the charger";
  rv_open_ = rv_waiting_ = rv_active_ = false;
  if (cb_.on_rendezvous_status)
    cb_.on_rendezvous_status({vehicle_.sim_time_s(), k_, RendezvousStatus::kAborted, rv_node_});
  finish("aborted", reason);
  return {};
}

std::string MissionExecutor::abort(const std::string& reason) {
  if (finished_ || stopped_) return "the mission is over";
  const bool rendezvous = rv_active_;
  rv_open_ = rv_charger_ = rv_waiting_ = rv_active_ = false;
  if (rendezvous && cb_.on_rendezvous_status)
    cb_.on_rendezvous_status({vehicle_.sim_time_s(), k_, RendezvousStatus::kAborted, rv_node_});
  finish("aborted", reason);
  return {};
}

void MissionExecutor::after_leg(const FlightResult& r, bool to_next_node) {
  if (stopped_) return;
  result_.distance_m += r.distance_m;
  result_.legs_flown += 1;
  if (r.depleted) {
    finish("uav_depleted");
    return;
  }
  if (to_next_node) k_ += 1;
  if (k_ >= sc_.legs()) {
    finish("completed");
    return;
  }
  decision_point();
}

}  // namespace rdv::uav
