#pragma once

#include <vector>

#include "rdv/common/road_graph.hpp"

namespace rdv::common {

/// What a vehicle reports about a rendezvous it takes part in (UAV and UGV alike).
enum class RendezvousStatus { kArrived, kCharging, kDone, kAborted };
const char* to_string(RendezvousStatus s);

/// Solution of the paper's Problem 2 over the candidate points (all road nodes).
struct RendezvousPoint {
  int node = -1;
  Vec2 xy;
  double uav_flight_m = 0.0;   ///< |a - p|
  double ugv_drive_m = 0.0;    ///< d_G(g, p)
  double meet_after_s = 0.0;   ///< Delta = max(d_G / v_g, |a - p| / v)
  double return_flight_m = 0.0;  ///< |p - a'|
  double return_s = 0.0;       ///< |p - a'| / v
  std::vector<int> ugv_path;   ///< road nodes from the UGV's position to p
};

/// Minimizes Delta + |p - a'| / v over the road nodes p, with one shortest-path tree from
/// the UGV position. Ties: shorter UAV flight |a - p|, then lower node index.
RendezvousPoint solve_rendezvous(const RoadGraph& g, const Vec2& uav_at, const Vec2& uav_next,
                                 const RoadPosition& ugv_at, double uav_speed_mps, double ugv_speed_mps);
/// The same with the shortest-path tree from the UGV's position given (a PathTreeCache's).
RendezvousPoint solve_rendezvous(const RoadGraph& g, const ShortestPathTree& ugv_tree, const Vec2& uav_at,
                                 const Vec2& uav_next, double uav_speed_mps, double ugv_speed_mps);

/// The UAV's distances of Problem 2 for one leg a -> a', to every road node p: |a - p| and
/// |p - a'| (they depend on the leg, not on the UGV: computed once per leg, not per decision).
struct LegDistances {
  std::vector<double> to_node_m;    ///< |a - p|, by road node
  std::vector<double> from_node_m;  ///< |p - a'|, by road node
};
LegDistances leg_distances(const RoadGraph& g, const Vec2& uav_at, const Vec2& uav_next);
/// The same solution with the leg's distances given (equal to the one computing them).
RendezvousPoint solve_rendezvous(const RoadGraph& g, const ShortestPathTree& ugv_tree, const LegDistances& leg,
                                 double uav_speed_mps, double ugv_speed_mps);

}  // namespace rdv::common
