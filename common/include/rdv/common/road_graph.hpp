#pragma once

#include <string>
#include <vector>

#include "rdv/common/geometry.hpp"
#include "rdv/common/scenario.hpp"

namespace rdv::common {

/// A point on the road network: on the edge from node `from` toward node `to`, `offset_m`
/// metres past `from`. At a node: from == to and offset_m == 0.
struct RoadPosition {
  int from = 0;
  int to = 0;
  double offset_m = 0.0;

  bool at_node() const { return from == to; }
  static RoadPosition at(int node) { return {node, node, 0.0}; }
};

/// Undirected road network with Euclidean edge lengths.
class RoadGraph {
 public:
  struct Arc {
    int to;
    double length_m;
  };

  explicit RoadGraph(const Scenario& s);

  int node_count() const { return static_cast<int>(xy_.size()); }
  const Vec2& xy(int node) const { return xy_[static_cast<std::size_t>(node)]; }
  const std::string& id(int node) const { return ids_[static_cast<std::size_t>(node)]; }
  const std::vector<Arc>& arcs(int node) const { return adj_[static_cast<std::size_t>(node)]; }
  /// Length of edge (a, b); throws InputError if there is no such edge.
  double edge_length(int a, int b) const;
  bool has_edge(int a, int b) const;

  /// Validates and canonicalizes: offsets within [0, length]; an offset at either end
  /// becomes that node. Throws InputError when the edge does not exist or the offset is out
  /// of range.
  RoadPosition normalize(const RoadPosition& p) const;
  Vec2 position_xy(const RoadPosition& p) const;

 private:
  std::vector<Vec2> xy_;
  std::vector<std::string> ids_;
  std::vector<std::vector<Arc>> adj_;
};

/// Shortest-path tree over the road network from a road position (Dijkstra seeded with both
/// ends of the source's edge).
class ShortestPathTree {
 public:
  ShortestPathTree(const RoadGraph& g, const RoadPosition& source);

  double distance_to(int node) const { return dist_[static_cast<std::size_t>(node)]; }
  /// Road distance to another road position (handles the shared-edge case).
  double distance_to(const RoadPosition& p) const;
  /// Road nodes from the source to `node`: starts with the first node the source reaches (the
  /// source node itself when it is at a node), ends with `node`.
  std::vector<int> path_to(int node) const;
  /// Node toward the source from `node` (-1 at a root).
  int parent(int node) const { return parent_[static_cast<std::size_t>(node)]; }

 private:
  const RoadGraph* g_;
  RoadPosition source_;
  std::vector<double> dist_;
  std::vector<int> parent_;
};

}  // namespace rdv::common
