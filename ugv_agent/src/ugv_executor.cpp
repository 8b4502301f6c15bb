#include "rdv/ugv/ugv_executor.hpp"

#include <cmath>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::ugv {

UgvExecutor::UgvExecutor(const common::World& world, VehicleInterface& vehicle, Scheduler& scheduler, Callbacks cb)
    : w_(world), vehicle_(vehicle), scheduler_(scheduler), cb_(std::move(cb)) {}

std::string UgvExecutor::on_decision_point(int k, double t_s, std::uint64_t request_id) {
  const int K = w_.scenario.legs();
  if (k < 0 || k >= K) return "k = " + std::to_string(k) + " outside [0, " + std::to_string(K) + ")";
  if (!std::isfinite(t_s) || t_s < 0.0) return "non-finite or negative sim time";
  if (request_id == 0) return "a decision point needs a non-zero request id";
  if (k < applied_ || answered_.count(k) || queries_.count(k)) return {};  // duplicate: already handled
  if (t_s < last_t_) return "sim time " + std::to_string(t_s) + " s is before an earlier decision point";
  queries_[k] = {t_s, request_id};
  process();
  return {};
}

std::string UgvExecutor::on_command(int k, std::uint64_t request_id, bool rendezvous) {
  const int K = w_.scenario.legs();
  if (k < 0 || k >= K) return "k = " + std::to_string(k) + " outside [0, " + std::to_string(K) + ")";
  if (k < applied_) return "k = " + std::to_string(k) + " is already decided";
  if (auto a = answered_.find(k); a != answered_.end() && a->second != request_id)
    return "request id " + std::to_string(request_id) + " does not match the decision point answered at k = " +
           std::to_string(k);
  auto& by_request = commands_[k];
  if (auto it = by_request.find(request_id); it != by_request.end() && it->second != rendezvous)
    return "a different command for k = " + std::to_string(k) + " was already received";
  if (by_request.size() >= 16) return "too many unmatched commands for k = " + std::to_string(k);
  by_request[request_id] = rendezvous;
  process();
  return {};
}

std::string UgvExecutor::on_plan(const Plan& p) {
  const int K = w_.scenario.legs();
  if (p.k < 0 || p.k >= K) return "plan k = " + std::to_string(p.k) + " outside [0, " + std::to_string(K) + ")";
  if (p.node < 0 || p.node >= w_.graph.node_count()) return "plan names an unknown road node";
  if (!std::isfinite(p.t0_s) || !std::isfinite(p.meet_time_s) || !std::isfinite(p.recharge_s) || p.recharge_s < 0.0 ||
      p.meet_time_s < p.t0_s)
    return "plan times are not finite or out of order";
  if (p.k < applied_) return {};  // already carried out (latched copy seen again)
  if (auto it = plans_.find(p.k); it != plans_.end()) {
    if (it->second.plan_id != p.plan_id) return "a different plan for k = " + std::to_string(p.k) + " was already received";
    return {};
  }
  plans_[p.k] = p;
  process();
  return {};
}

void UgvExecutor::process() {
  for (;;) {
    // Answer the query for the next decision once every earlier decision is carried out.
    if (auto q = queries_.find(applied_); q != queries_.end()) {
      const double t = q->second.t_s;
      answered_[applied_] = q->second.request_id;
      queries_.erase(q);
      last_t_ = t;
      StateAnswer a{applied_, t, vehicle_.state_at(t), vehicle_.phase_at(t)};
      if (cb_.on_state) cb_.on_state(a);
    }
    const auto answered = answered_.find(applied_);
    if (answered == answered_.end()) return;
    auto c = commands_.find(applied_);
    if (c == commands_.end()) return;
    auto cmd = c->second.find(answered->second);
    if (cmd == c->second.end()) return;
    if (cmd->second) {
      auto p = plans_.find(applied_);
      if (p == plans_.end()) return;
      const Plan plan = p->second;
      DetourOrder order{plan.t0_s, plan.node, plan.path, plan.meet_time_s, plan.meet_time_s + plan.recharge_s};
      const common::UgvState start = vehicle_.state_at(plan.t0_s);
      const double arrive =
          plan.t0_s + common::ShortestPathTree(w_.graph, start.position).distance_to(plan.node) / w_.scenario.ugv.speed_mps;
      try {
        vehicle_.execute(order);
      } catch (const Error& e) {
        if (cb_.on_rendezvous_status) cb_.on_rendezvous_status({plan.plan_id, plan.k, plan.t0_s, RendezvousStatus::kAborted});
        throw;
      }
      ++rendezvous_;
      if (cb_.on_rendezvous_status) {
        auto report = cb_.on_rendezvous_status;
        const StatusReport arrived{plan.plan_id, plan.k, arrive, RendezvousStatus::kArrived};
        const StatusReport charging{plan.plan_id, plan.k, plan.meet_time_s, RendezvousStatus::kCharging};
        const StatusReport done{plan.plan_id, plan.k, order.depart_time_s, RendezvousStatus::kDone};
        scheduler_.at_sim_time(arrived.t_s, [report, arrived] { report(arrived); });
        scheduler_.at_sim_time(charging.t_s, [report, charging] { report(charging); });
        scheduler_.at_sim_time(done.t_s, [report, done] { report(done); });
      }
      plans_.erase(p);
    }
    commands_.erase(c);
    answered_.erase(applied_);
    ++applied_;
  }
}

}  // namespace rdv::ugv
