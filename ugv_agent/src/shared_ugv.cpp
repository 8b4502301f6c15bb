#include "rdv/ugv/shared_ugv.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::ugv {

namespace {
constexpr double kNever = -std::numeric_limits<double>::infinity();
}  // namespace

SharedUgv::SharedUgv(const common::World& world, const common::Disturbances& disturbances, int chargers)
    : w_(world), dist_(disturbances.ugv_part()), chargers_(chargers), trees_(world.graph), cursor_(world.ugv_start()) {
  if (chargers_ < 1) throw InputError("a UGV has at least one charger");
}

void SharedUgv::restart() {
  cursor_t_ = 0.0;
  cursor_ = w_.ugv_start();
  stop_ = false;
  ends_.clear();
  rendezvous_ = 0;
}

common::UgvState SharedUgv::answer(double t) {
  if (busy(t)) return detour_.after;
  fold(t);
  return cursor_;
}

Phase SharedUgv::phase_at(double t) const {
  if (!busy(t) || t < t0_) return Phase::kPatrolling;
  if (t < t0_ + detour_.arrive_s) return Phase::kDetouring;
  if (t < t0_ + detour_.meet_s) return Phase::kWaiting;
  return Phase::kCharging;
}

SharedUgv::Commit SharedUgv::commit(const Order& o) {
  ++rendezvous_;
  Commit c;
  const double t = o.t_s;
  const double meet = o.meet_time_s;
  const double recharge = o.recharge_s;
  c.conflict = busy(t);
  if (c.conflict && o.node == detour_.node) {
    // Joins the stop: the earliest free charger.
    const auto it = std::min_element(ends_.begin(), ends_.end());
    const double arrive = t0_ + detour_.arrive_s;
    const double both = std::max(meet, arrive);
    c.charger_s = std::max(arrive, *it);
    c.charge_s = std::max(both, *it);
    c.charger_wait_s = std::max(0.0, *it - both);
    *it = c.charge_s + recharge;
    c.done_s = *it;
    leave_ = std::max(leave_, *it);
    detour_.depart_s = leave_ - t0_;
    return c;
  }
  common::UgvState start;
  double t_start = t;
  if (c.conflict) {
    start = detour_.after;  // drives on once it left its stop
    t_start = leave_;
  } else {
    fold(t);
    start = cursor_;
  }
  std::optional<common::ShortestPathTree> own;
  const common::ShortestPathTree& tree = common::tree_from(w_.graph, start.position, &trees_, own);
  common::RendezvousPoint rp;
  rp.node = o.node;
  rp.xy = w_.graph.xy(o.node);
  rp.ugv_drive_m = tree.distance_to(o.node);
  rp.meet_after_s = meet - t_start;
  detour_ = common::plan_detour(w_, start, rp);
  t0_ = t_start;
  const double arrive = t0_ + detour_.arrive_s;
  c.charger_s = arrive;
  c.charge_s = std::max(meet, arrive);
  ends_.assign(static_cast<std::size_t>(chargers_), kNever);
  ends_[0] = c.charge_s + recharge;
  c.done_s = ends_[0];
  leave_ = ends_[0];
  detour_.meet_s = c.charge_s - t0_;
  detour_.depart_s = leave_ - t0_;  // as SimulatedUgv: the order's departure minus its start
  stop_ = true;
  return c;
}

/// The patrol up to t: after a stop it resumes from the point at the departure (the
/// simulator's own sum without UGV disturbances, as SimulatedUgv::state_at).
void SharedUgv::fold(double t) {
  if (stop_) {
    const double drive_s = dist_.affects_ugv() ? dist_.ugv_drive_s(leave_, t) : (t - t0_) - detour_.depart_s;
    cursor_ = w_.patrol.advance(detour_.after, drive_s);
    cursor_t_ = t;
    stop_ = false;
    return;
  }
  if (t <= cursor_t_) return;
  cursor_ = w_.patrol.advance(cursor_, dist_.ugv_drive_s(cursor_t_, t));
  cursor_t_ = t;
}

// ---------------------------------------------------------------------------------------------

FleetUgvExecutor::FleetUgvExecutor(const common::World& world, SharedUgv& ugv, Scheduler& scheduler, int uavs,
                                   Callbacks cb)
    : w_(world), ugv_(ugv), scheduler_(scheduler), cb_(std::move(cb)) {
  if (uavs < 1) throw InputError("a fleet UGV serves at least one UAV");
  uavs_.resize(static_cast<std::size_t>(uavs));
}

namespace {
template <class V>
auto find_k(V& v, int k) {
  return std::find_if(v.begin(), v.end(), [k](const auto& e) { return e.k == k; });
}
}  // namespace

std::string FleetUgvExecutor::on_decision_point(int uav, int k, double t_s, std::uint64_t request_id) {
  if (uav < 0 || uav >= static_cast<int>(uavs_.size())) return "unknown UAV index " + std::to_string(uav);
  Uav& u = uavs_[static_cast<std::size_t>(uav)];
  const int K = w_.scenario.legs();
  if (k < 0 || k >= K) return "k = " + std::to_string(k) + " outside [0, " + std::to_string(K) + ")";
  if (!std::isfinite(t_s) || t_s < 0.0) return "non-finite or negative sim time";
  if (request_id == 0) return "a decision point needs a non-zero request id";
  if (u.finished) return "the UAV's mission is over";
  if (k < u.applied || (u.answered && u.answered->k == k) || find_k(u.queries, k) != u.queries.end())
    return {};  // duplicate: already handled
  if (t_s < last_t_) return "sim time " + std::to_string(t_s) + " s is before a decision point already answered";
  if (u.queries.size() >= 16) return "too many decision points ahead of the decisions carried out";
  u.queries.push_back({k, t_s, request_id});
  u.known_t = std::max(u.known_t, t_s);
  process();
  return {};
}

std::string FleetUgvExecutor::on_command(int uav, int k, std::uint64_t request_id, bool rendezvous) {
  if (uav < 0 || uav >= static_cast<int>(uavs_.size())) return "unknown UAV index " + std::to_string(uav);
  Uav& u = uavs_[static_cast<std::size_t>(uav)];
  const int K = w_.scenario.legs();
  if (k < 0 || k >= K) return "k = " + std::to_string(k) + " outside [0, " + std::to_string(K) + ")";
  if (k < u.applied) return "k = " + std::to_string(k) + " is already decided";
  if (u.answered && u.answered->k == k && u.answered->request_id != request_id)
    return "request id " + std::to_string(request_id) +
           " does not match the decision point answered at k = " + std::to_string(k);
  const auto same = std::find_if(u.commands.begin(), u.commands.end(),
                                 [&](const Uav::CommandSeen& c) { return c.k == k && c.request_id == request_id; });
  if (same != u.commands.end() && same->rendezvous != rendezvous)
    return "a different command for k = " + std::to_string(k) + " was already received";
  if (std::count_if(u.commands.begin(), u.commands.end(), [k](const Uav::CommandSeen& c) { return c.k == k; }) >= 16)
    return "too many unmatched commands for k = " + std::to_string(k);
  if (same == u.commands.end()) u.commands.push_back({k, request_id, rendezvous});
  process();
  return {};
}

std::string FleetUgvExecutor::on_plan(int uav, Plan p) {
  if (uav < 0 || uav >= static_cast<int>(uavs_.size())) return "unknown UAV index " + std::to_string(uav);
  Uav& u = uavs_[static_cast<std::size_t>(uav)];
  if (std::string why = plan_problem(p, w_); !why.empty()) return why;
  if (p.k < u.applied) return {};  // already carried out (latched copy seen again)
  if (auto it = find_k(u.plans, p.k); it != u.plans.end()) {
    if (it->plan_id != p.plan_id) return "a different plan for k = " + std::to_string(p.k) + " was already received";
    return {};
  }
  u.plans.push_back(std::move(p));
  process();
  return {};
}

void FleetUgvExecutor::on_progress(int uav, double t_s) {
  if (uav < 0 || uav >= static_cast<int>(uavs_.size()) || !std::isfinite(t_s)) return;
  Uav& u = uavs_[static_cast<std::size_t>(uav)];
  if (t_s <= u.known_t) return;
  u.known_t = t_s;
  process();
}

void FleetUgvExecutor::on_finished(int uav) {
  if (uav < 0 || uav >= static_cast<int>(uavs_.size())) return;
  Uav& u = uavs_[static_cast<std::size_t>(uav)];
  if (u.finished) return;
  u.finished = true;
  u.queries.clear();
  if (busy_ == uav) {  // its answered decision will never be carried out
    u.answered.reset();
    busy_ = -1;
  }
  process();
}

void FleetUgvExecutor::on_clock(double now_s, double margin_s) {
  const double past = now_s - margin_s;
  if (!std::isfinite(past) || past <= clock_past_) return;
  clock_past_ = past;
  process();
}

bool FleetUgvExecutor::past(int j, double t, int i) const {
  const Uav& u = uavs_[static_cast<std::size_t>(j)];
  if (u.finished) return true;
  // Its next decision point is here: (t, i) is the smallest, so it comes after.
  if (find_k(u.queries, u.applied) != u.queries.end()) return true;
  if (u.known_t > t || (u.known_t == t && j > i)) return true;
  // Its next decision point comes strictly after its last decision (a leg takes time), and
  // after the charge of a rendezvous committed for it.
  if (u.applied > 0 && u.next_after >= t) return true;
  return clock_past_ > t;
}

bool FleetUgvExecutor::carry_out(int i) {
  Uav& u = uavs_[static_cast<std::size_t>(i)];
  const Query q = *u.answered;
  const auto cmd = std::find_if(u.commands.begin(), u.commands.end(),
                                [&](const Uav::CommandSeen& c) { return c.k == q.k && c.request_id == q.request_id; });
  if (cmd == u.commands.end()) return false;
  u.next_after = std::max(u.next_after, q.t_s);
  if (cmd->rendezvous) {
    const auto p = find_k(u.plans, q.k);
    if (p == u.plans.end()) return false;
    const SharedUgv::Commit c = ugv_.commit({p->t0_s, p->node, p->meet_time_s, p->recharge_s});
    u.next_after = std::max(u.next_after, c.done_s);
    if (c.conflict) ++conflicts_;
    if (c.charger_wait_s > 0.0) {
      ++charger_waits_;
      charger_wait_s_ += c.charger_wait_s;
    }
    if (cb_.on_rendezvous_status) {
      // Reported at their sim times (the arrival not before the decision); an event holds the
      // index of its report.
      const std::size_t first = scheduled_.size();
      scheduled_.push_back({i, {p->plan_id, q.k, std::max(c.charger_s, p->t0_s), RendezvousStatus::kArrived}});
      scheduled_.push_back({i, {p->plan_id, q.k, c.charge_s, RendezvousStatus::kCharging}});
      scheduled_.push_back({i, {p->plan_id, q.k, c.done_s, RendezvousStatus::kDone}});
      for (std::size_t e = first; e < first + 3; ++e)
        scheduler_.at_sim_time(scheduled_[e].second.t_s,
                               [this, e] { cb_.on_rendezvous_status(scheduled_[e].first, scheduled_[e].second); });
    }
    u.plans.erase(p);
  }
  u.commands.erase(
      std::remove_if(u.commands.begin(), u.commands.end(), [&](const Uav::CommandSeen& c) { return c.k == q.k; }),
      u.commands.end());
  u.answered.reset();
  ++u.applied;
  return true;
}

void FleetUgvExecutor::process() {
  for (;;) {
    if (busy_ >= 0) {
      if (!carry_out(busy_)) return;
      busy_ = -1;
    }
    // The next decision point of every UAV; the smallest (sim time, index) is answered next.
    int best = -1;
    Query q;
    for (int i = 0; i < static_cast<int>(uavs_.size()); ++i) {
      Uav& u = uavs_[static_cast<std::size_t>(i)];
      if (u.finished) continue;
      const auto it = find_k(u.queries, u.applied);
      if (it == u.queries.end()) continue;
      if (best < 0 || it->t_s < q.t_s) {
        best = i;
        q = *it;
      }
    }
    if (best < 0) return;
    for (int j = 0; j < static_cast<int>(uavs_.size()); ++j)
      if (j != best && !past(j, q.t_s, best)) return;
    Uav& u = uavs_[static_cast<std::size_t>(best)];
    u.queries.erase(find_k(u.queries, q.k));
    u.answered = q;
    busy_ = best;
    last_t_ = q.t_s;
    const StateAnswer a{q.k, q.t_s, ugv_.answer(q.t_s), ugv_.phase_at(q.t_s), q.request_id};
    if (cb_.on_state) cb_.on_state(best, a);
  }
}

}  // namespace rdv::ugv
