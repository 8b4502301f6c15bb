#include "rdv/common/ugv_motion.hpp"

#include <algorithm>
#include <cmath>

#include "rdv/common/error.hpp"

namespace rdv::common {

namespace {
constexpr double kEpsM = 1e-9;
}

UgvPatrol::UgvPatrol(const RoadGraph& g, const std::vector<int>& task_nodes, double speed_mps)
    : g_(&g), tasks_(task_nodes), speed_(speed_mps) {
  if (tasks_.empty()) throw InputError("UGV patrol needs at least one task node");
  trees_.reserve(tasks_.size());
  for (int t : tasks_) trees_.emplace_back(g, RoadPosition::at(t));
  if (tasks_.size() > 1) {
    for (std::size_t i = 0; i < tasks_.size(); ++i)
      cycle_m_ += trees_[(i + 1) % tasks_.size()].distance_to(tasks_[i]);
  }
}

UgvState UgvPatrol::start(int start_node) const { return normalize({RoadPosition::at(start_node), 0}); }

UgvState UgvPatrol::normalize(UgvState s) const {
  if (tasks_.size() > 1 && s.position.at_node() && s.position.from == tasks_[static_cast<std::size_t>(s.heading_task)])
    s.heading_task = (s.heading_task + 1) % static_cast<int>(tasks_.size());
  return s;
}

double UgvPatrol::distance_to_task(const UgvState& s) const {
  return trees_[static_cast<std::size_t>(s.heading_task)].distance_to(s.position);
}

double UgvPatrol::progress_m(const UgvState& from, const UgvState& to) const {
  const UgvState a = normalize(from);
  const UgvState b = normalize(to);
  const double a_left = distance_to_task(a);
  const double b_left = distance_to_task(b);
  const int n = static_cast<int>(tasks_.size());
  if (a.heading_task == b.heading_task && b_left <= a_left + kEpsM) return std::max(0.0, a_left - b_left);
  if (n == 1) return 0.0;  // parked at its only task node
  // To a's task node, then task to task until the one b heads to.
  double d = a_left;
  for (int i = a.heading_task;; i = (i + 1) % n) {
    const int next = (i + 1) % n;
    const double leg = trees_[static_cast<std::size_t>(next)].distance_to(tasks_[static_cast<std::size_t>(i)]);
    if (next == b.heading_task) return d + std::max(0.0, leg - b_left);
    d += leg;
  }
}

UgvState UgvPatrol::advance(UgvState s, double dt_s) const {
  double remaining = dt_s * speed_;
  s = normalize(s);
  if (tasks_.size() == 1 && s.position.at_node() && s.position.from == tasks_[0]) return s;  // parked
  while (remaining > 0.0) {
    const auto& tree = trees_[static_cast<std::size_t>(s.heading_task)];
    const double to_task = tree.distance_to(s.position);
    if (to_task <= remaining + kEpsM) {
      remaining -= to_task;
      s.position = RoadPosition::at(tasks_[static_cast<std::size_t>(s.heading_task)]);
      s = normalize(s);
      if (tasks_.size() == 1) return s;
      // At a task node: skip whole patrol cycles at once.
      if (cycle_m_ > 0.0 && remaining > cycle_m_) remaining = std::fmod(remaining, cycle_m_);
      if (cycle_m_ <= 0.0) return s;
      continue;
    }
    // Move `remaining` metres toward the task node along the tree.
    auto& p = s.position;
    if (!p.at_node()) {
      const double len = g_->edge_length(p.from, p.to);
      const double via_from = p.offset_m + tree.distance_to(p.from);
      const double via_to = (len - p.offset_m) + tree.distance_to(p.to);
      if (via_from < via_to) {  // drive back toward `from`
        if (remaining < p.offset_m) {
          p.offset_m -= remaining;
          return s;
        }
        remaining -= p.offset_m;
        p = RoadPosition::at(p.from);
      } else {
        if (remaining < len - p.offset_m) {
          p.offset_m += remaining;
          return s;
        }
        remaining -= len - p.offset_m;
        p = RoadPosition::at(p.to);
      }
      s = normalize(s);
      continue;
    }
    const int next = tree.parent(p.from);
    if (next < 0) return s;  // unreachable task: validation prevents this
    const double len = g_->edge_length(p.from, next);
    if (remaining < len) {
      p = {p.from, next, remaining};
      return s;
    }
    remaining -= len;
    p = RoadPosition::at(next);
    s = normalize(s);
  }
  return s;
}

}  // namespace rdv::common
