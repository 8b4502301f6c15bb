#include "rdv/planner/known_changes.hpp"

#include <algorithm>

namespace rdv::planner {

double KnownChanges::flight_into_m(int k, const common::Vec2& from, const common::Vec2& to) const {
  for (const auto& t : tasks)
    if (t.after_k == k) return common::distance(from, t.xy) + common::distance(t.xy, to);
  return common::distance(from, to);
}

common::RendezvousPoint KnownChanges::return_through_task(int k, common::RendezvousPoint rp, double uav_speed_mps,
                                                          const common::Vec2& to) const {
  if (tasks.empty()) return rp;
  rp.return_flight_m = flight_into_m(k, rp.xy, to);
  rp.return_s = rp.return_flight_m / uav_speed_mps;
  return rp;
}

KnownChanges KnownChanges::from_node(int k) const {
  KnownChanges out{ugv_patrol_factor, {}, energy_factor};
  for (const auto& t : tasks)
    if (t.after_k >= k) out.tasks.push_back(t);
  std::sort(out.tasks.begin(), out.tasks.end(), [](const auto& a, const auto& b) { return a.after_k < b.after_k; });
  return out;
}

}  // namespace rdv::planner
