#include "rdv/planner/decision.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "rdv/common/error.hpp"

namespace rdv::planner {

using nlohmann::json;

namespace {

/// (lower node, upper node, offset from the lower node) of a position inside an edge.
struct EdgeOffset {
  std::pair<int, int> edge;
  double offset_m;
};
EdgeOffset edge_offset(const common::RoadGraph& graph, const common::RoadPosition& p) {
  if (p.from < p.to) return {{p.from, p.to}, p.offset_m};
  return {{p.to, p.from}, graph.edge_length(p.from, p.to) - p.offset_m};
}

}  // namespace

DecisionService::DecisionService(std::shared_ptr<const Policy> policy) : policy_(std::move(policy)) {
  if (!policy_) throw InputError("decision service needs a policy");
  const Policy& p = *policy_;
  const auto& world = *p.world;
  const auto tasks = world.scenario.ugv.task_nodes.size();
  index_.assign(static_cast<std::size_t>(p.legs), std::vector<EpochIndex>(tasks));
  legs_.reserve(static_cast<std::size_t>(p.legs));
  for (int k = 0; k < p.legs; ++k)
    legs_.push_back(common::leg_distances(world.graph, world.scenario.tour_point(k), world.scenario.tour_point(k + 1)));
  for (int k = 0; k < p.legs; ++k) {
    for (int g = p.layer_g_begin[static_cast<std::size_t>(k)]; g < p.layer_g_begin[static_cast<std::size_t>(k) + 1]; ++g) {
      const auto& u = p.ugv[static_cast<std::size_t>(g)].ugv;
      if (u.heading_task < 0 || static_cast<std::size_t>(u.heading_task) >= tasks) continue;
      auto& ix = index_[static_cast<std::size_t>(k)][static_cast<std::size_t>(u.heading_task)];
      if (u.position.at_node()) {
        ix.at_node.emplace(u.position.from, g);  // the first (lowest) g at this node
      } else {
        const auto eo = edge_offset(world.graph, u.position);
        ix.on_edge[eo.edge].emplace_back(eo.offset_m, g);
      }
    }
    for (auto& ix : index_[static_cast<std::size_t>(k)])
      for (auto& [edge, list] : ix.on_edge) std::sort(list.begin(), list.end());
  }
}

std::pair<int, double> DecisionService::nearest_ugv(int k, const common::UgvState& live,
                                                    const common::ShortestPathTree& tree) const {
  const Policy& p = *policy_;
  const auto& graph = p.world->graph;
  const auto& ix = index_[static_cast<std::size_t>(k)][static_cast<std::size_t>(live.heading_task)];
  // Fast path: every built state away from the live edge is at least `bound` away (a path
  // leaves the edge through one of its ends), so a nearer one on the edge is the nearest.
  int best_g = -1;
  double best = std::numeric_limits<double>::infinity();
  double bound = 0.0;
  auto consider = [&](int g) {
    const double d = tree.distance_to(p.ugv[static_cast<std::size_t>(g)].ugv.position);
    if (d < best || (d == best && g < best_g)) {
      best = d;
      best_g = g;
    }
  };
  if (live.position.at_node()) {
    if (const auto it = ix.at_node.find(live.position.from); it != ix.at_node.end()) consider(it->second);
  } else {
    const auto eo = edge_offset(graph, live.position);
    bound = std::min(eo.offset_m, graph.edge_length(eo.edge.first, eo.edge.second) - eo.offset_m);
    if (const auto it = ix.on_edge.find(eo.edge); it != ix.on_edge.end()) {
      const auto& list = it->second;
      const auto hi = std::lower_bound(list.begin(), list.end(), std::make_pair(eo.offset_m, -1));
      if (hi != list.end()) consider(hi->second);
      if (hi != list.begin()) consider(std::prev(hi)->second);
    }
  }
  if (best_g >= 0 && (best < bound || best == 0.0)) return {best_g, best};
  // Otherwise scan the epoch in g order.
  best_g = -1;
  best = std::numeric_limits<double>::infinity();
  for (int g = p.layer_g_begin[static_cast<std::size_t>(k)]; g < p.layer_g_begin[static_cast<std::size_t>(k) + 1]; ++g) {
    const auto& u = p.ugv[static_cast<std::size_t>(g)].ugv;
    if (u.heading_task != live.heading_task) continue;
    const double dist = tree.distance_to(u.position);
    if (dist < best) {
      best = dist;
      best_g = g;
    }
  }
  return {best_g, best};
}

Decision DecisionService::decide(const Situation& s, common::PathTreeCache* trees) const {
  const Policy& p = *policy_;
  const auto& world = *p.world;
  const auto& sc = world.scenario;
  if (s.k < 0 || s.k >= p.legs)
    throw InputError("k = " + std::to_string(s.k) + " is outside the tour's decision points [0, " + std::to_string(p.legs) + ")");
  if (!std::isfinite(s.energy_j)) throw InputError("energy_j must be finite");
  if (!(s.u >= 0.0 && s.u < 1.0)) throw InputError("u must be in [0, 1)");
  if (s.ugv.heading_task < 0 || s.ugv.heading_task >= static_cast<int>(sc.ugv.task_nodes.size()))
    throw InputError("ugv.heading_task out of range");
  const common::UgvState live{world.graph.normalize(s.ugv.position), s.ugv.heading_task};

  Decision d;
  d.k = s.k;
  d.battery_level = p.battery.level_of(s.energy_j);
  if (p.disc.rounding == common::BatteryRounding::kInterpolate && s.level_u >= 0.0 && d.battery_level + 1 < p.battery.levels) {
    if (!(s.level_u < 1.0)) throw InputError("level_u must be in [0, 1)");
    const double x = std::max(0.0, s.energy_j) / p.battery.step_j();
    if (s.level_u < x - std::floor(x)) ++d.battery_level;
  }

  // Nearest built UGV state of epoch k with the same heading task, by road distance.
  std::optional<common::ShortestPathTree> own_tree;
  const common::ShortestPathTree& tree = common::tree_from(world.graph, live.position, trees, own_tree);
  const auto [match_g, best] = nearest_ugv(s.k, live, tree);
  d.ugv_g = match_g;
  auto use_state = [&](int st, bool min_risk_only) {
    d.state = st;
    if (min_risk_only) {
      d.probabilities = {};
      d.probabilities[p.min_risk_action[static_cast<std::size_t>(st)]] = 1.0;
    } else {
      d.probabilities = p.probs[static_cast<std::size_t>(st)];
    }
  };
  bool chosen = false;
  if (d.ugv_g >= 0) {
    d.ugv_match_m = best;
    const int st = p.state_index(d.ugv_g, d.battery_level);
    if (st >= 0) {
      use_state(st, false);
      chosen = true;
    } else {
      d.off_model = true;
      for (int b = d.battery_level - 1; b >= 0 && !chosen; --b) {
        const int st2 = p.state_index(d.ugv_g, b);
        if (st2 >= 0) {
          use_state(st2, true);
          chosen = true;
        }
      }
    }
  } else {
    d.off_model = true;
  }
  if (!chosen) {
    d.probabilities = {};
    d.probabilities[static_cast<std::size_t>(Action::kRendezvousBe)] = 1.0;
  }
  // Inverse CDF in the fixed action order.
  double acc = 0.0;
  int a = kNumActions - 1;
  while (a > 0 && d.probabilities[static_cast<std::size_t>(a)] == 0.0) --a;  // last action with mass
  for (int i = 0; i < kNumActions; ++i) {
    acc += d.probabilities[static_cast<std::size_t>(i)];
    if (s.u < acc && d.probabilities[static_cast<std::size_t>(i)] > 0.0) {
      a = i;
      break;
    }
  }
  d.action = static_cast<Action>(a);
  if (is_rendezvous(d.action)) {
    const double v = is_best_range(d.action) ? sc.uav.speed_br_mps : sc.uav.speed_be_mps;
    d.rendezvous = common::solve_rendezvous(world.graph, tree, legs_[static_cast<std::size_t>(s.k)], v, sc.ugv.speed_mps);
  }
  return d;
}

namespace {

[[noreturn]] void bad(const std::string& what) { throw InputError(what); }

const json& need(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) bad("missing field " + where + key);
  return j.at(key);
}

/// A JSON integer in [lo, hi], range-checked before it is narrowed (4294967297 is not 1).
int bounded_int(const json& v, const std::string& name, long long lo, long long hi) {
  if (!v.is_number_integer()) bad(name + " must be an integer");
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi))
      bad(name + " = " + std::to_string(u) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < lo || i > hi)
    bad(name + " = " + std::to_string(i) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(i);
}

std::string quoted(const json& id) {
  std::string q(1, '"');
  q += id.get<std::string>();
  q += '"';
  return q;
}

}  // namespace

Situation situation_from_json(const json& j, const common::World& world) {
  if (!j.is_object()) bad("a situation must be a JSON object");
  const auto& sc = world.scenario;
  Situation s;
  s.k = bounded_int(need(j, "k", ""), "k", 0, sc.legs() - 1);
  const json& e = need(j, "energy_j", "");
  if (!e.is_number()) bad("energy_j must be a number");
  s.energy_j = e.get<double>();
  // A measured energy below 0 or above the battery is no state of the model (nor of a vehicle):
  // answering it would be off-model guesswork, so it is rejected with the reason.
  if (!(s.energy_j >= 0.0 && s.energy_j <= sc.uav.battery_j))
    bad("energy_j = " + e.dump() + " J is outside [0, " + json(sc.uav.battery_j).dump() +
        "] J (a measured energy cannot be negative or above the battery's capacity)");
  if (j.contains("u")) {
    if (!j["u"].is_number()) bad("u must be a number");
    s.u = j["u"].get<double>();
    if (!(s.u >= 0.0 && s.u < 1.0)) bad("u = " + j["u"].dump() + " is outside [0, 1)");
  }
  const json& ugv = need(j, "ugv", "");
  if (!ugv.is_object()) bad("ugv must be an object");
  const json& edge = need(ugv, "edge", "ugv.");
  if (!edge.is_array() || edge.size() != 2 || !edge[0].is_string() || !edge[1].is_string())
    bad("ugv.edge must be [from, to] road node ids");
  const int from = sc.node_index(edge[0].get<std::string>());
  const int to = sc.node_index(edge[1].get<std::string>());
  if (from < 0) bad("ugv.edge[0]: unknown road node " + quoted(edge[0]));
  if (to < 0) bad("ugv.edge[1]: unknown road node " + quoted(edge[1]));
  if (from != to && !world.graph.has_edge(from, to))
    bad("ugv.edge: no road joins " + quoted(edge[0]) + " and " + quoted(edge[1]));
  const json& off = need(ugv, "offset_m", "ugv.");
  if (!off.is_number()) bad("ugv.offset_m must be a number");
  const double offset = off.get<double>();
  const double len = from == to ? 0.0 : world.graph.edge_length(from, to);
  if (!(offset >= 0.0 && offset <= len * (1.0 + 1e-12) + 1e-9))
    bad("ugv.offset_m = " + off.dump() + " is outside [0, " + json(len).dump() + "] m, the length of " +
        (from == to ? "a position at node " + quoted(edge[0]) : "road " + quoted(edge[0]) + "-" + quoted(edge[1])));
  s.ugv.heading_task =
      bounded_int(need(ugv, "heading_task", "ugv."), "ugv.heading_task", 0, static_cast<long long>(sc.ugv.task_nodes.size()) - 1);
  try {
    s.ugv.position = world.graph.normalize({from, to, offset});
  } catch (const InputError& ex) {
    bad(std::string("ugv: ") + ex.what());
  }
  return s;
}

json to_json(const Decision& d, const Policy& p) {
  const auto& g = p.world->graph;
  json state = {{"k", d.k}, {"battery_level", d.battery_level}};
  if (d.ugv_g >= 0) {
    const auto& u = p.ugv[static_cast<std::size_t>(d.ugv_g)].ugv;
    const bool near_from = u.position.at_node() || u.position.offset_m <= 0.5 * g.edge_length(u.position.from, u.position.to);
    state["ugv_node"] = g.id(near_from ? u.position.from : u.position.to);
    state["ugv_edge"] = {g.id(u.position.from), g.id(u.position.to)};
    state["ugv_offset_m"] = u.position.offset_m;
    state["ugv_task"] = u.heading_task;
    state["ugv_match_m"] = d.ugv_match_m;
  }
  if (d.state >= 0) state["battery_level_used"] = p.state_b[static_cast<std::size_t>(d.state)];
  json out = {{"action", to_string(d.action)},
              {"probabilities", d.probabilities},
              {"state", state},
              {"off_model", d.off_model},
              {"rendezvous", nullptr}};
  if (d.rendezvous) {
    const auto& r = *d.rendezvous;
    json path = json::array();
    for (int n : r.ugv_path) path.push_back(g.id(n));
    const double recharge = p.world->scenario.recharge_s;
    out["rendezvous"] = {{"node", g.id(r.node)},
                         {"x", r.xy.x},
                         {"y", r.xy.y},
                         {"uav_flight_m", r.uav_flight_m},
                         {"ugv_drive_m", r.ugv_drive_m},
                         {"meet_after_s", r.meet_after_s},
                         {"recharge_s", recharge},
                         {"return_flight_m", r.return_flight_m},
                         {"return_s", r.return_s},
                         {"total_s", r.meet_after_s + recharge + r.return_s},
                         {"ugv_path", path}};
  }
  return out;
}

}  // namespace rdv::planner
