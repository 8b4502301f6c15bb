#include "rdv/common/rendezvous.hpp"

#include <algorithm>
#include <limits>

namespace rdv::common {

RendezvousPoint solve_rendezvous(const RoadGraph& g, const Vec2& uav_at, const Vec2& uav_next,
                                 const RoadPosition& ugv_at, double uav_speed_mps, double ugv_speed_mps) {
  return solve_rendezvous(g, ShortestPathTree(g, ugv_at), uav_at, uav_next, uav_speed_mps, ugv_speed_mps);
}

RendezvousPoint solve_rendezvous(const RoadGraph& g, const ShortestPathTree& tree, const Vec2& uav_at,
                                 const Vec2& uav_next, double uav_speed_mps, double ugv_speed_mps) {
  constexpr double kTieS = 1e-9;
  constexpr double kTieM = 1e-9;
  RendezvousPoint best;
  double best_obj = std::numeric_limits<double>::infinity();
  for (int p = 0; p < g.node_count(); ++p) {
    const double drive = tree.distance_to(p);
    if (!(drive < std::numeric_limits<double>::infinity())) continue;
    const double fly = distance(uav_at, g.xy(p));
    const double meet = std::max(drive / ugv_speed_mps, fly / uav_speed_mps);
    const double back = distance(g.xy(p), uav_next);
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
