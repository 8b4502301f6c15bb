#pragma once

#include <vector>

#include "rdv/common/road_graph.hpp"

namespace rdv::common {

/// The UGV's deterministic state: where it is, and which task node it is heading to.
struct UgvState {
  RoadPosition position;
  int heading_task = 0;  ///< index into the scenario's ugv.task_nodes
};

/// Constant-speed patrol on shortest road paths, cycling the task nodes in order.
/// Reaching the task node it heads to advances `heading_task` to the next one (so a UGV
/// that starts on the first task node heads to the second).
class UgvPatrol {
 public:
  UgvPatrol(const RoadGraph& g, const std::vector<int>& task_nodes, double speed_mps);

  /// The start state: at `start_node`, heading to task 0 (normalized).
  UgvState start(int start_node) const;
  /// Advances heading_task when the UGV stands on its heading task node.
  UgvState normalize(UgvState s) const;
  /// Where the UGV is after driving its patrol for `dt_s` seconds.
  UgvState advance(UgvState s, double dt_s) const;
  /// Road distance from the state's position to its heading task node.
  double distance_to_task(const UgvState& s) const;
  /// How far the patrol drives from `from` to reach `to` (a state on its way, less than one
  /// patrol cycle ahead: the patrol's progress between two observed states).
  double progress_m(const UgvState& from, const UgvState& to) const;

  const RoadGraph& graph() const { return *g_; }
  double speed_mps() const { return speed_; }
  const std::vector<int>& task_nodes() const { return tasks_; }

 private:
  const RoadGraph* g_;
  std::vector<int> tasks_;
  double speed_;
  double cycle_m_ = 0.0;
  std::vector<ShortestPathTree> trees_;  ///< one per task node, rooted at it
};

}  // namespace rdv::common
