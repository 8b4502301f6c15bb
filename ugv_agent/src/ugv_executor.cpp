#include "rdv/ugv/ugv_executor.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::ugv {

namespace {
template <class V>
auto find_k(V& v, int k) {
  return std::find_if(v.begin(), v.end(), [k](const auto& e) { return e.k == k; });
}
}  // namespace

UgvExecutor::UgvExecutor(const common::World& world, VehicleInterface& vehicle, Scheduler& scheduler, Callbacks cb,
                         common::PathTreeCache* trees)
    : w_(world), vehicle_(vehicle), scheduler_(scheduler), cb_(std::move(cb)), trees_(trees) {}

void UgvExecutor::restart() {
  applied_ = 0;
  rendezvous_ = 0;
  queries_.clear();
  answered_.clear();
  commands_.clear();
  plans_.clear();
  scheduled_.clear();
  last_t_ = -1.0;
}

std::string UgvExecutor::on_decision_point(int k, double t_s, std::uint64_t request_id) {
  const int K = w_.scenario.legs();
  if (k < 0 || k >= K) return "k = " + std::to_string(k) + " outside [0, " + std::to_string(K) + ")";
  if (!std::isfinite(t_s) || t_s < 0.0) return "non-finite or negative sim time";
  if (request_id == 0) return "a decision point needs a non-zero request id";
  if (k < applied_ || find_k(answered_, k) != answered_.end() || find_k(queries_, k) != queries_.end())
    return {};  // duplicate: already handled
  if (t_s < last_t_) return "sim time " + std::to_string(t_s) + " s is before an earlier decision point";
  queries_.push_back({k, t_s, request_id});
  process();
  return {};
}

std::string UgvExecutor::on_command(int k, std::uint64_t request_id, bool rendezvous) {
  const int K = w_.scenario.legs();
  if (k < 0 || k >= K) return "k = " + std::to_string(k) + " outside [0, " + std::to_string(K) + ")";
  if (k < applied_) return "k = " + std::to_string(k) + " is already decided";
  if (auto a = find_k(answered_, k); a != answered_.end() && a->request_id != request_id)
    return "request id " + std::to_string(request_id) + " does not match the decision point answered at k = " +
           std::to_string(k);
  const auto same = std::find_if(commands_.begin(), commands_.end(),
                                 [&](const CommandSeen& c) { return c.k == k && c.request_id == request_id; });
  if (same != commands_.end() && same->rendezvous != rendezvous)
    return "a different command for k = " + std::to_string(k) + " was already received";
  if (std::count_if(commands_.begin(), commands_.end(), [k](const CommandSeen& c) { return c.k == k; }) >= 16)
    return "too many unmatched commands for k = " + std::to_string(k);
  if (same == commands_.end()) commands_.push_back({k, request_id, rendezvous});
  process();
  return {};
}

std::string plan_problem(const Plan& p, const common::World& w) {
  const int K = w.scenario.legs();
  if (p.k < 0 || p.k >= K) return "plan k = " + std::to_string(p.k) + " outside [0, " + std::to_string(K) + ")";
  if (p.node < 0 || p.node >= w.graph.node_count()) return "plan names an unknown road node";
  if (!std::isfinite(p.t0_s) || !std::isfinite(p.meet_time_s) || !std::isfinite(p.recharge_s) || p.recharge_s < 0.0 ||
      p.meet_time_s < p.t0_s)
    return "plan times are not finite or out of order";
  return {};
}

std::string UgvExecutor::on_plan(Plan p) {
  if (std::string why = plan_problem(p, w_); !why.empty()) return why;
  if (p.k < applied_) return {};  // already carried out (latched copy seen again)
  if (auto it = find_k(plans_, p.k); it != plans_.end()) {
    if (it->plan_id != p.plan_id) return "a different plan for k = " + std::to_string(p.k) + " was already received";
    return {};
  }
  plans_.push_back(std::move(p));
  process();
  return {};
}

void UgvExecutor::process() {
  for (;;) {
    // Answer the query for the next decision once every earlier decision is carried out.
    if (auto q = find_k(queries_, applied_); q != queries_.end()) {
      const double t = q->t_s;
      const std::uint64_t request_id = q->request_id;
      answered_.push_back({applied_, request_id});
      queries_.erase(q);
      last_t_ = t;
      StateAnswer a{applied_, t, vehicle_.state_at(t), vehicle_.phase_at(t), request_id};
      if (cb_.on_state) cb_.on_state(a);
    }
    const auto answered = find_k(answered_, applied_);
    if (answered == answered_.end()) return;
    const std::uint64_t request_id = answered->request_id;
    const auto cmd = std::find_if(commands_.begin(), commands_.end(), [&](const CommandSeen& c) {
      return c.k == applied_ && c.request_id == request_id;
    });
    if (cmd == commands_.end()) return;
    if (cmd->rendezvous) {
      auto p = find_k(plans_, applied_);
      if (p == plans_.end()) return;
      // The plan's path moves into the order (and back if the vehicle refuses it).
      DetourOrder order{p->t0_s, p->node, std::move(p->path), p->meet_time_s, p->meet_time_s + p->recharge_s};
      const std::uint64_t plan_id = p->plan_id;
      const int plan_k = p->k;
      const double meet = p->meet_time_s;
      const common::UgvState start = vehicle_.state_at(order.t0_s);
      std::optional<common::ShortestPathTree> own;
      const double arrive = order.t0_s + common::tree_from(w_.graph, start.position, trees_, own).distance_to(order.node) /
                                             w_.scenario.ugv.speed_mps;
      try {
        vehicle_.execute(order);
      } catch (const Error& e) {
        p->path = std::move(order.path);
        if (cb_.on_rendezvous_status) cb_.on_rendezvous_status({plan_id, plan_k, order.t0_s, RendezvousStatus::kAborted});
        throw;
      }
      plans_.erase(p);
      ++rendezvous_;
      if (cb_.on_rendezvous_status) {
        // Reported at their sim times; an event holds the index of its report (no allocation).
        const std::size_t first = scheduled_.size();
        scheduled_.push_back({plan_id, plan_k, arrive, RendezvousStatus::kArrived});
        scheduled_.push_back({plan_id, plan_k, meet, RendezvousStatus::kCharging});
        scheduled_.push_back({plan_id, plan_k, order.depart_time_s, RendezvousStatus::kDone});
        for (std::size_t i = first; i < first + 3; ++i)
          scheduler_.at_sim_time(scheduled_[i].t_s, [this, i] { cb_.on_rendezvous_status(scheduled_[i]); });
      }
    }
    commands_.erase(std::remove_if(commands_.begin(), commands_.end(), [this](const CommandSeen& c) { return c.k == applied_; }),
                    commands_.end());
    answered_.erase(find_k(answered_, applied_));
    ++applied_;
  }
}

}  // namespace rdv::ugv
