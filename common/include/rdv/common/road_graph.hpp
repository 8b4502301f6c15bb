#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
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
  /// The same path into `out` (its memory reused).
  void path_to(int node, std::vector<int>& out) const;
  /// Whether `path` is path_to(node).
  bool path_equals(int node, const std::vector<int>& path) const;
  /// Node toward the source from `node` (-1 at a root).
  int parent(int node) const { return parent_[static_cast<std::size_t>(node)]; }

 private:
  const RoadGraph* g_;
  RoadPosition source_;
  std::vector<double> dist_;
  std::vector<int> parent_;
};

/// Shortest-path trees of one road graph, kept by source position for reuse. A tree depends on
/// its source alone, and the UGV's motion is deterministic given the decisions, so the trials
/// of a Monte Carlo meet the UGV at the same positions again and again (one tree per decision
/// and one per rendezvous, each built once per position instead of once per use). tree(p) is
/// the ShortestPathTree(graph, p) built on p's first use, bit for bit (a pure function of p).
/// At `capacity` trees the cache starts afresh. Not thread-safe: one per thread or per core.
class PathTreeCache {
 public:
  static constexpr std::size_t kDefaultCapacity = 4096;

  /// `g` must outlive the cache.
  explicit PathTreeCache(const RoadGraph& g, std::size_t capacity = kDefaultCapacity);
  PathTreeCache(const PathTreeCache&) = delete;
  PathTreeCache& operator=(const PathTreeCache&) = delete;

  /// The tree from `source` (normalized as ShortestPathTree does; InputError as it throws).
  /// The reference is valid until the next call.
  const ShortestPathTree& tree(const RoadPosition& source);

  const RoadGraph& graph() const { return *g_; }
  std::size_t size() const { return trees_.size(); }
  std::uint64_t hits() const { return hits_; }
  std::uint64_t misses() const { return misses_; }

 private:
  struct Key {
    int from;
    int to;
    std::uint64_t offset_bits;
    bool operator==(const Key& o) const { return from == o.from && to == o.to && offset_bits == o.offset_bits; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };

  const RoadGraph* g_;
  std::size_t capacity_;
  std::vector<ShortestPathTree> trees_;  ///< reserved to capacity_: references stay valid while it grows
  std::unordered_map<Key, std::size_t, KeyHash> index_;
  /// The last tree returned (a decision's rendezvous asks for it again from three cores).
  Key last_key_{-1, -1, 0};
  std::size_t last_ = 0;
  std::uint64_t hits_ = 0;
  std::uint64_t misses_ = 0;
};

/// The tree from `source`: from `cache` when it is one of `g`'s, else built (into `own`).
inline const ShortestPathTree& tree_from(const RoadGraph& g, const RoadPosition& source, PathTreeCache* cache,
                                         std::optional<ShortestPathTree>& own) {
  if (cache && &cache->graph() == &g) return cache->tree(source);
  return own.emplace(g, source);
}

}  // namespace rdv::common
