#include "rdv/common/rendezvous.hpp"

#include <algorithm>
#include <limits>

#include "rdv/common/error.hpp"

namespace rdv::common {

RendezvousPoint solve_rendezvous(const RoadGraph& g, const Vec2& uav_at, const Vec2& uav_next,
                                 const RoadPosition& ugv_at, double uav_speed_mps, double ugv_speed_mps) {
  return solve_rendezvous(g, ShortestPathTree(g, ugv_at), uav_at, uav_next, uav_speed_mps, ugv_speed_mps);
}

namespace {

/// Problem 2 over the road nodes, with |a - p| = fly(p) and |p - a'| = back(p).
template <class Fly, class Back>
RendezvousPoint solve_with(const RoadGraph& g, const ShortestPathTree& tree, Fly fly_m, Back back_m, double uav_speed_mps,
                           double ugv_speed_mps) {
  constexpr double kTieS = 1e-9;
  constexpr double kTieM = 1e-9;
  RendezvousPoint best;
  double best_obj = std::numeric_limits<double>::infinity();
  for (int p = 0; p < g.node_count(); ++p) {
    const double drive = tree.distance_to(p);
    if (!(drive < std::numeric_limits<double>::infinity())) continue;
    const double fly = fly_m(p);
    const double meet = std::max(drive / ugv_speed_mps, fly / uav_speed_mps);
    const double back = back_m(p);
    const double obj = meet + back / uav_speed_mps;
    const bool better = obj < best_obj - kTieS || (obj <= best_obj + kTieS && fly < best.uav_flight_m - kTieM);
    if (best.node < 0 || better) {
      best_obj = obj;
      best.node = p;
      best.uav_flight_m = fly;
      best.ugv_drive_m = drive;
      best.meet_after_s = meet;
      best.return_flight_m = back;
      best.return_s = back / uav_speed_mps;
    }
  }
  if (best.node >= 0) {
    best.xy = g.xy(best.node);
    best.ugv_path = tree.path_to(best.node);
  }
  return best;
}

}  // namespace

RendezvousPoint solve_rendezvous(const RoadGraph& g, const ShortestPathTree& tree, const Vec2& uav_at,
                                 const Vec2& uav_next, double uav_speed_mps, double ugv_speed_mps) {
  return solve_with(
      g, tree, [&](int p) { return distance(uav_at, g.xy(p)); }, [&](int p) { return distance(g.xy(p), uav_next); },
      uav_speed_mps, ugv_speed_mps);
}

LegDistances leg_distances(const RoadGraph& g, const Vec2& uav_at, const Vec2& uav_next) {
  LegDistances d;
  d.to_node_m.reserve(static_cast<std::size_t>(g.node_count()));
  d.from_node_m.reserve(static_cast<std::size_t>(g.node_count()));
  for (int p = 0; p < g.node_count(); ++p) {
    d.to_node_m.push_back(distance(uav_at, g.xy(p)));
    d.from_node_m.push_back(distance(g.xy(p), uav_next));
  }
  return d;
}

RendezvousPoint solve_rendezvous(const RoadGraph& g, const ShortestPathTree& tree, const LegDistances& leg,
                                 double uav_speed_mps, double ugv_speed_mps) {
  if (leg.to_node_m.size() != static_cast<std::size_t>(g.node_count()) || leg.from_node_m.size() != leg.to_node_m.size())
    throw InputError("solve_rendezvous: the leg's distances are not the road graph's");
  return solve_with(
      g, tree, [&](int p) { return leg.to_node_m[static_cast<std::size_t>(p)]; },
      [&](int p) { return leg.from_node_m[static_cast<std::size_t>(p)]; }, uav_speed_mps, ugv_speed_mps);
}

const char* to_string(RendezvousStatus s) {
  switch (s) {
    case RendezvousStatus::kArrived: return "arrived";
    case RendezvousStatus::kCharging: return "charging";
    case RendezvousStatus::kDone: return "done";
    case RendezvousStatus::kAborted: return "aborted";
  }
  return "unknown";
}

}  // namespace rdv::common
