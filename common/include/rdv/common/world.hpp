#pragma once

#include "rdv/common/road_graph.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/ugv_motion.hpp"

namespace rdv::common {

/// A validated scenario with its road graph and UGV patrol: everything that moves the
/// vehicles. Not copyable or movable (the patrol refers to the graph); hold it by pointer.
struct World {
  explicit World(Scenario s)
      : scenario(std::move(s)), graph(scenario), patrol(graph, scenario.ugv.task_nodes, scenario.ugv.speed_mps) {}
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  UgvState ugv_start() const { return patrol.start(scenario.ugv.start_node); }

  Scenario scenario;
  RoadGraph graph;
  UgvPatrol patrol;
};

}  // namespace rdv::common
