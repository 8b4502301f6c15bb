#include "rdv/ugv/simulated_ugv.hpp"

#include <cmath>
#include <optional>
#include <string>

#include "rdv/common/error.hpp"

namespace rdv::ugv {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kPatrolling: return "patrolling";
    case Phase::kDetouring: return "detouring";
    case Phase::kWaiting: return "waiting";
    case Phase::kCharging: return "charging";
    case Phase::kReturning: return "returning";
  }
  return "unknown";
}

SimulatedUgv::SimulatedUgv(const common::World& world, const common::Disturbances& disturbances,
                           common::PathTreeCache* trees)
    : w_(world), dist_(disturbances.ugv_part()), trees_(trees), cursor_(world.ugv_start()) {}

void SimulatedUgv::restart() {
  cursor_t_ = 0.0;
  cursor_ = w_.ugv_start();
  detouring_ = false;
  detour_t0_ = 0.0;
  last_query_t_ = 0.0;
}

common::UgvState SimulatedUgv::patrol_state_at(double t_s) const {
  if (t_s <= cursor_t_) return cursor_;
  return w_.patrol.advance(cursor_, dist_.ugv_drive_s(cursor_t_, t_s));
}

common::UgvState SimulatedUgv::state_at(double t_s) {
  if (!std::isfinite(t_s)) throw InputError("UGV state asked at a non-finite time");
  if (t_s > last_query_t_) last_query_t_ = t_s;
  if (detouring_) {
    const double rel = t_s - detour_t0_;
    if (rel <= detour_.depart_s) return common::detour_state_at(w_, detour_, rel);
    // The detour is over: the patrol resumes from `after` at the departure time. Advance by
    // the time since departure in one step (as the simulator does after a rendezvous).
    cursor_ = detour_.after;
    cursor_t_ = detour_t0_ + detour_.depart_s;
    // (Without UGV disturbances exactly rel - depart_s, the simulator's own sum.)
    const double drive_s = dist_.affects_ugv() ? dist_.ugv_drive_s(detour_t0_ + detour_.depart_s, t_s)
                                               : rel - detour_.depart_s;
    const common::UgvState s = w_.patrol.advance(detour_.after, drive_s);
    detouring_ = false;
    cursor_ = s;
    cursor_t_ = t_s;
    return s;
  }
  const common::UgvState s = patrol_state_at(t_s);
  cursor_ = s;
  cursor_t_ = t_s;
  return s;
}

Phase SimulatedUgv::phase_at(double t_s) const {
  if (!detouring_) return Phase::kPatrolling;
  const double rel = t_s - detour_t0_;
  if (rel < 0.0) return Phase::kPatrolling;
  if (rel < detour_.arrive_s) return Phase::kDetouring;
  if (rel < detour_.meet_s) return Phase::kWaiting;
  if (rel <= detour_.depart_s) return Phase::kCharging;
  // The simulated UGV has no return leg: it resumes its patrol at the rendezvous node (as the
  // model does), so after the departure it is patrolling, whether or not state_at has been
  // asked since. (kReturning is for a real vehicle's bridge that drives back to its route.)
  return Phase::kPatrolling;
}

void SimulatedUgv::execute(const DetourOrder& order) {
  if (!std::isfinite(order.t0_s) || order.t0_s < last_query_t_)
    throw InputError("rendezvous order starts at t0 = " + std::to_string(order.t0_s) +
                     " s, before a time already reported (" + std::to_string(last_query_t_) + " s)");
  if (order.node < 0 || order.node >= w_.graph.node_count()) throw InputError("rendezvous order: unknown node");
  if (!(order.meet_time_s >= order.t0_s) || !(order.depart_time_s >= order.meet_time_s))
    throw InputError("rendezvous order: times out of order");
  const common::UgvState start = state_at(order.t0_s);
  // Reconstruct the planner's rendezvous point: the path must be the shortest one from the
  // start to the node (the planner and the simulator both use the shortest-path tree).
  std::optional<common::ShortestPathTree> own;
  const common::ShortestPathTree& tree = common::tree_from(w_.graph, start.position, trees_, own);
  common::RendezvousPoint rp;  // its path goes straight into detour_.path below
  rp.node = order.node;
  rp.xy = w_.graph.xy(order.node);
  rp.ugv_drive_m = tree.distance_to(order.node);
  if (!order.path.empty() && !tree.path_equals(order.node, order.path))
    throw InputError("rendezvous order: the path is not the shortest road path from the UGV's position to " +
                     w_.graph.id(order.node));
  rp.meet_after_s = order.meet_time_s - order.t0_s;
  const double drive_s = rp.ugv_drive_m / w_.scenario.ugv.speed_mps;
  if (drive_s > rp.meet_after_s * (1.0 + 1e-9) + 1e-6)
    throw InputError("rendezvous order: the UGV cannot reach " + w_.graph.id(order.node) + " by the meet time");
  std::vector<int> path = std::move(detour_.path);
  if (order.path.empty())
    tree.path_to(order.node, path);
  else
    path.assign(order.path.begin(), order.path.end());
  detour_ = common::plan_detour(w_, start, rp);
  detour_.path = std::move(path);
  detour_.depart_s = order.depart_time_s - order.t0_s;
  detour_t0_ = order.t0_s;
  detouring_ = true;
}

}  // namespace rdv::ugv
