#include "rdv/common/road_graph.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <queue>
#include <string>

#include "rdv/common/error.hpp"

namespace rdv::common {

RoadGraph::RoadGraph(const Scenario& s) {
  xy_.reserve(s.road_nodes.size());
  ids_.reserve(s.road_nodes.size());
  for (const auto& n : s.road_nodes) {
    xy_.push_back(n.xy);
    ids_.push_back(n.id);
  }
  adj_.resize(xy_.size());
  for (const auto& e : s.road_edges) {
    adj_[static_cast<std::size_t>(e.a)].push_back({e.b, e.length_m});
    adj_[static_cast<std::size_t>(e.b)].push_back({e.a, e.length_m});
  }
}

bool RoadGraph::has_edge(int a, int b) const {
  if (a < 0 || b < 0 || a >= node_count() || b >= node_count()) return false;
  const auto& arcs = adj_[static_cast<std::size_t>(a)];
  return std::any_of(arcs.begin(), arcs.end(), [b](const Arc& arc) { return arc.to == b; });
}

double RoadGraph::edge_length(int a, int b) const {
  if (a >= 0 && a < node_count()) {
    for (const auto& arc : adj_[static_cast<std::size_t>(a)])
      if (arc.to == b) return arc.length_m;
  }
  throw InputError("no road edge between node indices " + std::to_string(a) + " and " + std::to_string(b));
}

RoadPosition RoadGraph::normalize(const RoadPosition& p) const {
  if (p.from < 0 || p.from >= node_count() || p.to < 0 || p.to >= node_count())
    throw InputError("road position refers to an unknown node index");
  if (!(p.offset_m >= 0.0)) throw InputError("road position offset must be >= 0");
  if (p.at_node()) {
    if (p.offset_m != 0.0) throw InputError("road position at node " + id(p.from) + " must have offset 0");
    return p;
  }
  const double len = edge_length(p.from, p.to);
  if (p.offset_m > len * (1.0 + 1e-12) + 1e-9)
    throw InputError("road position offset " + std::to_string(p.offset_m) + " m exceeds the length " +
                     std::to_string(len) + " m of edge " + id(p.from) + "-" + id(p.to));
  if (p.offset_m == 0.0) return RoadPosition::at(p.from);
  if (p.offset_m >= len) return RoadPosition::at(p.to);
  return p;
}

Vec2 RoadGraph::position_xy(const RoadPosition& p) const {
  if (p.at_node()) return xy(p.from);
  return lerp(xy(p.from), xy(p.to), p.offset_m / edge_length(p.from, p.to));
}

ShortestPathTree::ShortestPathTree(const RoadGraph& g, const RoadPosition& source)
    : g_(&g), source_(g.normalize(source)) {
  const auto n = static_cast<std::size_t>(g.node_count());
  dist_.assign(n, std::numeric_limits<double>::infinity());
  parent_.assign(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  auto seed = [&](int node, double d) {
    if (d < dist_[static_cast<std::size_t>(node)]) {
      dist_[static_cast<std::size_t>(node)] = d;
      pq.push({d, node});
    }
  };
  if (source_.at_node()) {
    seed(source_.from, 0.0);
  } else {
    seed(source_.from, source_.offset_m);
    seed(source_.to, g.edge_length(source_.from, source_.to) - source_.offset_m);
  }
  while (!pq.empty()) {
    const auto [d, u] = pq.top();
    pq.pop();
    if (d > dist_[static_cast<std::size_t>(u)]) continue;
    for (const auto& arc : g.arcs(u)) {
      const double nd = d + arc.length_m;
      auto& dv = dist_[static_cast<std::size_t>(arc.to)];
      // Equal distances keep the first parent found; the order is deterministic.
      if (nd < dv) {
        dv = nd;
        parent_[static_cast<std::size_t>(arc.to)] = u;
        pq.push({nd, arc.to});
      }
    }
  }
}

double ShortestPathTree::distance_to(const RoadPosition& p) const {
  if (p.at_node()) return distance_to(p.from);
  const double len = g_->edge_length(p.from, p.to);
  double best = std::min(dist_[static_cast<std::size_t>(p.from)] + p.offset_m,
                         dist_[static_cast<std::size_t>(p.to)] + (len - p.offset_m));
  if (!source_.at_node()) {
    if (source_.from == p.from && source_.to == p.to) best = std::min(best, std::abs(source_.offset_m - p.offset_m));
    if (source_.from == p.to && source_.to == p.from)
      best = std::min(best, std::abs((len - source_.offset_m) - p.offset_m));
  }
  return best;
}

std::vector<int> ShortestPathTree::path_to(int node) const {
  std::vector<int> path;
  path_to(node, path);
  return path;
}

void ShortestPathTree::path_to(int node, std::vector<int>& out) const {
  std::size_t n = 0;  // sized first: one allocation at most
  for (int v = node; v >= 0; v = parent_[static_cast<std::size_t>(v)]) ++n;
  out.resize(n);
  for (int v = node; v >= 0; v = parent_[static_cast<std::size_t>(v)]) out[--n] = v;
}

bool ShortestPathTree::path_equals(int node, const std::vector<int>& path) const {
  std::size_t i = path.size();
  for (int v = node; v >= 0; v = parent_[static_cast<std::size_t>(v)])
    if (i == 0 || path[--i] != v) return false;
  return i == 0;
}

}  // namespace rdv::common

namespace rdv::common {

std::size_t PathTreeCache::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = k.offset_bits * 0x9E3779B97F4A7C15ULL;
  h ^= (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.from)) << 32 | static_cast<std::uint32_t>(k.to)) +
       0x632BE59BD9B4E019ULL + (h << 6) + (h >> 2);
  return static_cast<std::size_t>(h ^ (h >> 29));
}

PathTreeCache::PathTreeCache(const RoadGraph& g, std::size_t capacity) : g_(&g), capacity_(std::max<std::size_t>(1, capacity)) {
  trees_.reserve(capacity_);
  index_.reserve(capacity_);
}

const ShortestPathTree& PathTreeCache::tree(const RoadPosition& source) {
  const RoadPosition p = g_->normalize(source);
  const Key key{p.from, p.to, std::bit_cast<std::uint64_t>(p.offset_m)};
  if (key == last_key_) {
    ++hits_;
    return trees_[last_];
  }
  if (const auto it = index_.find(key); it != index_.end()) {
    ++hits_;
    last_key_ = key;
    last_ = it->second;
    return trees_[last_];
  }
  ++misses_;
  if (trees_.size() >= capacity_) {  // start afresh (no reference is held across calls)
    trees_.clear();
    index_.clear();
  }
  trees_.emplace_back(*g_, p);
  last_key_ = key;
  last_ = trees_.size() - 1;
  index_.emplace(key, last_);
  return trees_.back();
}

}  // namespace rdv::common
