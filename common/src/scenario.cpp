#include "rdv/common/scenario.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "rdv/common/error.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/identifier.hpp"
#include "rdv/common/risk_bound.hpp"
#include "rdv/common/road_graph.hpp"

namespace rdv::common {

using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ScenarioError((path.empty() ? std::string("(root)") : path) + ": " + what);
}

std::string type_name(const json& v) {
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_null()) return "null";
  if (v.is_array()) return "an array";
  return "an object";
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// Checks lo <= v <= hi (lo < v with lo_open); the message states the range and its unit.
double in_range(double v, const std::string& path, double lo, double hi, const char* unit, bool lo_open = false) {
  if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi))
    fail(path, std::string("must be in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + "]" + unit + ", got " +
                   json(v).dump());
  return v;
}

std::string child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string elem(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

/// A JSON object being read: every lookup knows its path; unknown keys are reported.
class Obj {
 public:
  Obj(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j.is_object()) fail(path_, "expected an object, got " + type_name(j));
  }
  ~Obj() = default;

  bool has(const std::string& k) const { return j_.contains(k); }
  const json& get(const std::string& k) const {
    used_.insert(k);
    if (!j_.contains(k)) fail(child(path_, k), "missing required field");
    return j_.at(k);
  }
  std::string path(const std::string& k) const { return child(path_, k); }

  double number(const std::string& k) const { return as_number(get(k), path(k)); }
  double number_or(const std::string& k, double dflt) const { return has(k) ? number(k) : dflt; }
  double positive(const std::string& k) const { return as_positive(get(k), path(k)); }
  double positive_or(const std::string& k, double dflt) const { return has(k) ? positive(k) : dflt; }
  /// A positive number that must also be within the physical range of scenario_limits.
  double positive_in(const std::string& k, double lo, double hi, const char* unit) const {
    return in_range(positive(k), path(k), lo, hi, unit, lo == 0.0);
  }
  std::string string(const std::string& k) const { return as_string(get(k), path(k)); }
  std::string string_or(const std::string& k, const std::string& dflt) const { return has(k) ? string(k) : dflt; }
  Obj object(const std::string& k) const { return Obj(get(k), path(k)); }
  const json& array(const std::string& k) const {
    const json& v = get(k);
    if (!v.is_array()) fail(path(k), "expected an array, got " + type_name(v));
    return v;
  }

  void reject_unknown() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail(child(path_, it.key()), "unknown field");
  }

  static double as_number(const json& v, const std::string& path) {
    if (!v.is_number()) fail(path, "expected a number, got " + type_name(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "must be finite");
    return d;
  }
  static double as_positive(const json& v, const std::string& path) {
    const double d = as_number(v, path);
    if (!(d > 0.0)) fail(path, "must be > 0, got " + json(d).dump());
    return d;
  }
  static std::string as_string(const json& v, const std::string& path) {
    if (!v.is_string()) fail(path, "expected a string, got " + type_name(v));
    try {
      (void)v.dump();
    } catch (const json::type_error&) {
      fail(path, "not a valid UTF-8 string");
    }
    return v.get<std::string>();
  }
  static int as_index(const json& v, const std::string& path) {
    if (!v.is_number_integer()) fail(path, "expected an integer, got " + type_name(v));
    const auto i = v.get<std::int64_t>();
    if (i < 0 || i > 1'000'000'000) fail(path, "index out of range: " + std::to_string(i));
    return static_cast<int>(i);
  }

 private:
  const json& j_;
  std::string path_;
  mutable std::set<std::string> used_;
};

double coordinate(const json& v, const std::string& path) {
  return in_range(Obj::as_number(v, path), path, -limits::kCoordinateMaxM, limits::kCoordinateMaxM, " m");
}

Vec2 parse_point(const json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 2) fail(path, "expected a point [x, y]");
  return {coordinate(v[0], elem(path, 0)), coordinate(v[1], elem(path, 1))};
}

/// Power is a cubic in the airspeed and linear in the weight: its extremes over a box are at
/// the box's corners or where dP/dv = 0 (at the extreme weights).
std::pair<double, double> power_range(const EnergyParams& e, double v_lo, double v_hi, double w_lo, double w_hi) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const double w : {w_lo, w_hi}) {
    std::vector<double> vs{v_lo, v_hi};
    // dP/dv = (b1 + b5 w) + 2 b2 v + 3 b3 v^2
    const double a = 3.0 * e.b[3];
    const double b = 2.0 * e.b[2];
    const double c = e.b[1] + e.b[5] * w;
    if (a != 0.0) {
      const double disc = b * b - 4.0 * a * c;
      if (disc >= 0.0) {
        vs.push_back((-b + std::sqrt(disc)) / (2.0 * a));
        vs.push_back((-b - std::sqrt(disc)) / (2.0 * a));
      }
    } else if (b != 0.0) {
      vs.push_back(-c / b);
    }
    for (const double v : vs) {
      if (!(v >= v_lo && v <= v_hi)) continue;
      const double p = power_w(e, v, w);
      lo = std::min(lo, p);
      hi = std::max(hi, p);
    }
  }
  return {lo, hi};
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

UgvPositionModel parse_model(const std::string& s, const std::string& path) {
  if (s == "exact") return UgvPositionModel::kExact;
  if (s == "snap_to_node") return UgvPositionModel::kSnapToNode;
  fail(path, "expected \"exact\" or \"snap_to_node\", got \"" + s + "\"");
}

}  // namespace

const char* to_string(UgvPositionModel m) { return m == UgvPositionModel::kExact ? "exact" : "snap_to_node"; }
const char* to_string(BatteryRounding r) {
  switch (r) {
    case BatteryRounding::kFloor: return "floor";
    case BatteryRounding::kInterpolate: return "interpolate";
    case BatteryRounding::kCell: return "cell";
  }
  return "?";
}
BatteryRounding battery_rounding_from_string(const std::string& s) {
  if (s == "floor") return BatteryRounding::kFloor;
  if (s == "interpolate") return BatteryRounding::kInterpolate;
  if (s == "cell") return BatteryRounding::kCell;
  throw InputError("battery rounding must be \"floor\", \"interpolate\" or \"cell\", got \"" + s + "\"");
}

int Scenario::node_index(const std::string& id) const {
  for (std::size_t i = 0; i < road_nodes.size(); ++i)
    if (road_nodes[i].id == id) return static_cast<int>(i);
  return -1;
}

double Scenario::tour_length_m() const {
  double total = 0.0;
  for (int k = 0; k < legs(); ++k) total += distance(tour_point(k), tour_point(k + 1));
  return total;
}

namespace {

/// `road_network`: its nodes and edges.
void parse_road(const Obj& root, std::vector<RoadNode>& road_nodes, std::vector<RoadEdge>& road_edges) {
  const Obj road = root.object("road_network");
  const json& nodes = road.array("nodes");
  if (nodes.empty()) fail(road.path("nodes"), "must not be empty");
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string p = elem(road.path("nodes"), i);
    const Obj n(nodes[i], p);
    RoadNode rn;
    rn.id = n.string("id");
    if (rn.id.empty()) fail(n.path("id"), "must not be empty");
    rn.xy = {coordinate(n.get("x"), n.path("x")), coordinate(n.get("y"), n.path("y"))};
    n.reject_unknown();
    if (!index.emplace(rn.id, static_cast<int>(i)).second) fail(n.path("id"), "duplicate road node id \"" + rn.id + "\"");
    road_nodes.push_back(rn);
  }
  const json& edges = road.array("edges");
  std::set<std::pair<int, int>> seen;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const std::string p = elem(road.path("edges"), i);
    if (!edges[i].is_array() || edges[i].size() != 2) fail(p, "expected a pair of road node ids [\"a\", \"b\"]");
    int ends[2];
    for (std::size_t e = 0; e < 2; ++e) {
      const std::string id = Obj::as_string(edges[i][e], elem(p, e));
      auto it = index.find(id);
      if (it == index.end()) fail(elem(p, e), "unknown road node \"" + id + "\"");
      ends[e] = it->second;
    }
    if (ends[0] == ends[1]) fail(p, "an edge must join two different nodes");
    const auto key = std::minmax(ends[0], ends[1]);
    if (!seen.insert(key).second) fail(p, "duplicate edge");
    const double len = distance(road_nodes[static_cast<std::size_t>(ends[0])].xy,
                                road_nodes[static_cast<std::size_t>(ends[1])].xy);
    if (!(len > 0.0)) fail(p, "edge joins two nodes at the same position");
    if (len < limits::kMinLengthM)
      fail(p, "edge is " + num(len) + " m long, below the shortest road segment of " + num(limits::kMinLengthM) + " m");
    road_edges.push_back({ends[0], ends[1], len});
  }
  road.reject_unknown();
}

/// A UAV object's fields (`uav`, `uavs[i]`); the caller rejects its unknown fields.
UavSpec parse_uav(const Obj& uav) {
  UavSpec u;
  const json& pts = uav.array("task_points");
  for (std::size_t i = 0; i < pts.size(); ++i) u.task_points.push_back(parse_point(pts[i], elem(uav.path("task_points"), i)));
  const json& tour = uav.array("tour");
  if (tour.size() < 2) fail(uav.path("tour"), "a tour needs at least 2 points, got " + std::to_string(tour.size()));
  for (std::size_t i = 0; i < tour.size(); ++i) {
    const int t = Obj::as_index(tour[i], elem(uav.path("tour"), i));
    if (t >= static_cast<int>(u.task_points.size()))
      fail(elem(uav.path("tour"), i), "unknown task point index " + std::to_string(t) + " (there are " +
                                          std::to_string(u.task_points.size()) + ")");
    u.tour.push_back(t);
    if (i > 0) {
      const double leg = distance(u.task_points[static_cast<std::size_t>(u.tour[i - 1])],
                                  u.task_points[static_cast<std::size_t>(t)]);
      if (!(leg >= limits::kMinLengthM))
        fail(elem(uav.path("tour"), i), "leg " + std::to_string(i - 1) + " is " + num(leg) +
                                            " m long: consecutive tour points must be at least " +
                                            num(limits::kMinLengthM) + " m apart");
    }
  }
  u.battery_j = uav.positive_in("battery_j", limits::kBatteryMinJ, limits::kBatteryMaxJ, " J");
  u.speed_be_mps = uav.positive_in("speed_best_endurance_mps", limits::kUavSpeedMinMps, limits::kUavSpeedMaxMps, " m/s");
  u.speed_br_mps = uav.positive_in("speed_best_range_mps", limits::kUavSpeedMinMps, limits::kUavSpeedMaxMps, " m/s");
  return u;
}

int node_of(const std::vector<RoadNode>& nodes, const std::string& id) {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].id == id) return static_cast<int>(i);
  return -1;
}

/// A UGV object's fields (`ugv`, `ugvs[j]`); the caller rejects its unknown fields.
UgvSpec parse_ugv(const Obj& ugv, const std::vector<RoadNode>& nodes) {
  UgvSpec g;
  g.speed_mps = ugv.positive_in("speed_mps", limits::kUgvSpeedMinMps, limits::kUgvSpeedMaxMps, " m/s");
  const json& tasks = ugv.array("task_nodes");
  if (tasks.empty()) fail(ugv.path("task_nodes"), "must not be empty");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::string p = elem(ugv.path("task_nodes"), i);
    const std::string id = Obj::as_string(tasks[i], p);
    const int n = node_of(nodes, id);
    if (n < 0) fail(p, "unknown road node \"" + id + "\"");
    g.task_nodes.push_back(n);
  }
  if (g.task_nodes.size() > 1) {
    for (std::size_t i = 0; i < g.task_nodes.size(); ++i)
      if (g.task_nodes[i] == g.task_nodes[(i + 1) % g.task_nodes.size()])
        fail(elem(ugv.path("task_nodes"), i), "consecutive task nodes must differ (the patrol is cyclic)");
  }
  const std::string start = ugv.string("start_node");
  g.start_node = node_of(nodes, start);
  if (g.start_node < 0) fail(ugv.path("start_node"), "unknown road node \"" + start + "\"");
  return g;
}

/// An `energy_model` object (its unknown fields rejected); the power is checked by check_power.
EnergyParams parse_energy(const Obj& e) {
  EnergyParams energy;
  const json& b = e.array("power_coefficients");
  if (b.size() != 6) fail(e.path("power_coefficients"), "expected 6 coefficients b0..b5, got " + std::to_string(b.size()));
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string pi = elem(e.path("power_coefficients"), i);
    energy.b[i] = in_range(Obj::as_number(b[i], pi), pi, -limits::kPowerCoefficientMax, limits::kPowerCoefficientMax, "");
  }
  const Obj w = e.object("weight_kg");
  energy.weight_mean_kg = w.positive_in("mean", limits::kWeightMinKg, limits::kWeightMaxKg, " kg");
  energy.weight_sd_kg = w.number("std");
  if (energy.weight_sd_kg < 0.0) fail(w.path("std"), "must be >= 0");
  in_range(energy.weight_sd_kg, w.path("std"), 0.0, energy.weight_mean_kg * limits::kWeightSdMaxFraction,
           " kg (mean / 7.5: the weight stays positive within the model's 7.5 sd)");
  w.reject_unknown();
  const Obj wind = e.object("wind_speed_weibull");
  energy.wind_scale_mps = wind.positive_in("scale_mps", limits::kWindScaleMinMps, limits::kWindScaleMaxMps, " m/s");
  energy.wind_shape = wind.positive_in("shape", limits::kWindShapeMin, limits::kWindShapeMax, "");
  wind.reject_unknown();
  e.reject_unknown();
  return energy;
}

/// The power the model can draw: every airspeed the wind can make of either ground speed of
/// `uav` (up to the wind's 1 - 1e-12 quantile), every weight within 7.5 sd of the mean.
/// `path` is the energy model's `power_coefficients`; `whose` follows the message (a fleet's
/// shared model names the UAV whose speeds fail it).
void check_power(const EnergyParams& energy, const UavSpec& uav, const std::string& path, const std::string& whose) {
  const double xi = energy.wind_scale_mps * std::pow(-std::log(1e-12), 1.0 / energy.wind_shape);
  const double v_min = std::min(uav.speed_be_mps, uav.speed_br_mps);
  const double v_max = std::max(uav.speed_be_mps, uav.speed_br_mps);
  const auto [p_lo, p_hi] = power_range(energy, std::max(0.0, v_min - xi), v_max + xi,
                                        energy.weight_mean_kg - 7.5 * energy.weight_sd_kg,
                                        energy.weight_mean_kg + 7.5 * energy.weight_sd_kg);
  if (!(p_lo >= limits::kPowerMinW))
    fail(path, "the power P(v, w) falls to " + num(p_lo) + " W at some airspeed in [" + num(std::max(0.0, v_min - xi)) +
                   ", " + num(v_max + xi) + "] m/s and weight in the model's range; it must stay >= " +
                   num(limits::kPowerMinW) + " W (a flying UAV draws power)" + whose);
  if (!(p_hi <= limits::kPowerMaxW))
    fail(path, "the power P(v, w) reaches " + num(p_hi) + " W at some airspeed in [" + num(std::max(0.0, v_min - xi)) +
                   ", " + num(v_max + xi) + "] m/s; it must stay <= " + num(limits::kPowerMaxW) + " W" + whose);
}

/// The optional `planning` block.
PlanningSpec parse_planning(const Obj& root) {
  PlanningSpec planning;
  if (!root.has("planning")) return planning;
  const Obj p = root.object("planning");
  planning.delta = p.number_or("delta", planning.delta);
  if (!is_risk_bound(planning.delta)) fail(p.path("delta"), kRiskBoundRule);
  if (p.has("battery_levels")) {
    const json& v = p.get("battery_levels");
    if (!v.is_number_integer()) fail(p.path("battery_levels"), "expected an integer, got " + type_name(v));
    const auto n = v.get<std::int64_t>();
    if (n < 2 || n > 100000) fail(p.path("battery_levels"), "must be in [2, 100000]");
    planning.battery_levels = static_cast<int>(n);
  }
  if (p.has("ugv_position_resolution_m"))
    planning.ugv_position_resolution_m =
        p.positive_in("ugv_position_resolution_m", limits::kResolutionMinM, limits::kResolutionMaxM, " m");
  if (p.has("ugv_position_model"))
    planning.ugv_position_model = parse_model(p.string("ugv_position_model"), p.path("ugv_position_model"));
  if (p.has("battery_rounding")) {
    try {
      planning.battery_rounding = battery_rounding_from_string(p.string("battery_rounding"));
    } catch (const InputError& e) {
      fail(p.path("battery_rounding"), e.what());
    }
  }
  p.reject_unknown();
  return planning;
}

/// Connectivity: every task node of `ugv` (at `path`) must be reachable from its start node.
void check_reachable(const Scenario& road, const UgvSpec& ugv, const std::string& path) {
  const RoadGraph graph(road);
  const ShortestPathTree tree(graph, RoadPosition::at(ugv.start_node));
  for (std::size_t i = 0; i < ugv.task_nodes.size(); ++i) {
    const int n = ugv.task_nodes[i];
    if (!std::isfinite(tree.distance_to(n)))
      fail(path + ".task_nodes[" + std::to_string(i) + "]",
           "road node \"" + road.road_nodes[static_cast<std::size_t>(n)].id + "\" is unreachable from the start node \"" +
               road.road_nodes[static_cast<std::size_t>(ugv.start_node)].id + "\" on the road network");
  }
}

/// The hash of a canonical form: it covers the physical scenario, not the planning settings a
/// CLI may override.
std::string hash_of(json canon) {
  canon.erase("planning");
  std::string text;
  try {
    text = canon.dump();
  } catch (const json::type_error&) {
    fail("", "contains a string that is not valid UTF-8");
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return buf;
}

/// A document lists one UAV and one UGV ("uav", "ugv") or a fleet ("uavs", "ugvs"), not both.
void check_form(const json& j) {
  if (is_fleet_document(j) && (j.contains("uav") || j.contains("ugv")))
    fail("", "holds both the single form (\"uav\", \"ugv\") and the fleet form (\"uavs\", \"ugvs\"): a scenario "
             "lists one UAV and one UGV, or a fleet, not both");
}

/// The single form: today's document.
Scenario parse_single(const Obj& root) {
  Scenario s;
  s.name = root.string("name");
  if (s.name.empty()) fail("name", "must not be empty");
  s.description = root.string_or("description", "");
  parse_road(root, s.road_nodes, s.road_edges);
  {
    const Obj uav = root.object("uav");
    s.uav = parse_uav(uav);
    uav.reject_unknown();
  }
  {
    const Obj ugv = root.object("ugv");
    s.ugv = parse_ugv(ugv, s.road_nodes);
    ugv.reject_unknown();
  }
  s.recharge_s = root.positive_in("recharge_s", limits::kRechargeMinS, limits::kRechargeMaxS, " s");
  {
    const Obj e = root.object("energy_model");
    s.energy = parse_energy(e);
    check_power(s.energy, s.uav, e.path("power_coefficients"), "");
  }
  s.planning = parse_planning(root);
  root.reject_unknown();
  check_reachable(s, s.ugv, "ugv");
  s.hash = hash_of(to_json(s));
  return s;
}

/// A vehicle id of a fleet: the identifier rule, unique among all the fleet's vehicles.
std::string vehicle_id(const Obj& o, std::map<std::string, std::string>& seen) {
  std::string id = o.string("id");
  const std::string problem = identifier_problem(id);
  if (!problem.empty()) fail(o.path("id"), problem);
  const auto [it, fresh] = seen.emplace(id, o.path("id"));
  if (!fresh) fail(o.path("id"), "duplicate vehicle id \"" + id + "\" (also " + it->second + ")");
  return id;
}

/// The fleet form: "uavs" and "ugvs" instead of "uav" and "ugv".
Fleet parse_fleet_form(const Obj& root) {
  Fleet f;
  f.single_form = false;
  f.name = root.string("name");
  if (f.name.empty()) fail("name", "must not be empty");
  f.description = root.string_or("description", "");
  parse_road(root, f.road_nodes, f.road_edges);
  std::map<std::string, std::string> ids;
  std::vector<bool> own_energy;
  {
    const json& uavs = root.array("uavs");
    if (uavs.empty()) fail(root.path("uavs"), "must not be empty: a fleet has at least one UAV");
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      const Obj u(uavs[i], elem(root.path("uavs"), i));
      FleetUav fu;
      fu.id = vehicle_id(u, ids);
      fu.uav = parse_uav(u);
      own_energy.push_back(u.has("energy_model"));
      if (own_energy.back()) {
        const Obj e = u.object("energy_model");
        fu.energy = parse_energy(e);
        check_power(fu.energy, fu.uav, e.path("power_coefficients"), "");
      }
      u.reject_unknown();
      f.uavs.push_back(std::move(fu));
    }
  }
  {
    const json& ugvs = root.array("ugvs");
    if (ugvs.empty()) fail(root.path("ugvs"), "must not be empty: a fleet has at least one UGV");
    for (std::size_t j = 0; j < ugvs.size(); ++j) {
      const Obj g(ugvs[j], elem(root.path("ugvs"), j));
      FleetUgv fg;
      fg.id = vehicle_id(g, ids);
      fg.ugv = parse_ugv(g, f.road_nodes);
      if (g.has("chargers")) {
        const json& v = g.get("chargers");
        if (!v.is_number_integer()) fail(g.path("chargers"), "expected an integer, got " + type_name(v));
        const auto n = v.get<std::int64_t>();
        if (n < 1 || n > kMaxChargers) fail(g.path("chargers"), "must be in [1, " + std::to_string(kMaxChargers) + "]");
        fg.chargers = static_cast<int>(n);
      }
      g.reject_unknown();
      f.ugvs.push_back(std::move(fg));
    }
  }
  f.recharge_s = root.positive_in("recharge_s", limits::kRechargeMinS, limits::kRechargeMaxS, " s");
  {
    const Obj e = root.object("energy_model");
    f.energy = parse_energy(e);
    for (std::size_t i = 0; i < f.uavs.size(); ++i) {
      if (own_energy[i]) continue;
      f.uavs[i].energy = f.energy;
      check_power(f.energy, f.uavs[i].uav, e.path("power_coefficients"),
                  " (at the speeds of " + elem(root.path("uavs"), i) + ", which flies this model)");
    }
  }
  f.planning = parse_planning(root);
  root.reject_unknown();
  Scenario road;
  road.road_nodes = f.road_nodes;
  road.road_edges = f.road_edges;
  for (std::size_t j = 0; j < f.ugvs.size(); ++j) check_reachable(road, f.ugvs[j].ugv, elem("ugvs", j));
  f.hash = hash_of(to_json(f));
  return f;
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Reads and parses a JSON file; the errors name the file.
json read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ScenarioError(path.string() + ": cannot open scenario file (not a file)");
  std::ifstream in(path);
  if (!in) throw ScenarioError(path.string() + ": cannot open scenario file");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw ScenarioError(path.string() + ": invalid JSON: " + e.what());
  } catch (const std::exception& e) {
    throw ScenarioError(path.string() + ": cannot read scenario file: " + e.what());
  }
}

}  // namespace

bool is_fleet_document(const json& j) { return j.is_object() && (j.contains("uavs") || j.contains("ugvs")); }

bool is_fleet_file(const std::filesystem::path& path) {
  try {
    return is_fleet_document(read_json_file(path));
  } catch (const std::exception&) {
    return false;
  }
}

Scenario parse_scenario(const json& j) {
  const Obj root(j, "");
  check_form(j);
  if (is_fleet_document(j)) {
    const Fleet f = parse_fleet_form(root);
    fail("", "a fleet of " + plural(f.uavs.size(), "UAV", "UAVs") + " and " + plural(f.ugvs.size(), "UGV", "UGVs") +
                 " (\"uavs\", \"ugvs\"), where one UAV and one UGV (\"uav\", \"ugv\") are read: this command takes one "
                 "pair; fleets are read by rdv_plan validate, simulate, evaluate, compare, sweep and render, by "
                 "rdv_planner and by the agents (docs/scenario.md, \"Fleets\")");
  }
  return parse_single(root);
}

Fleet parse_fleet(const json& j) {
  const Obj root(j, "");
  check_form(j);
  if (!is_fleet_document(j)) return fleet_of(parse_single(root));
  return parse_fleet_form(root);
}

Fleet fleet_of(const Scenario& s) {
  Fleet f;
  f.name = s.name;
  f.description = s.description;
  f.road_nodes = s.road_nodes;
  f.road_edges = s.road_edges;
  f.uavs.push_back({kSingleUavId, s.uav, s.energy});
  f.ugvs.push_back({kSingleUgvId, s.ugv, 1});
  f.recharge_s = s.recharge_s;
  f.energy = s.energy;
  f.planning = s.planning;
  f.single_form = true;
  f.hash = s.hash;
  return f;
}

Scenario Fleet::pair(int uav, int ugv) const {
  if (uav < 0 || uav >= uav_count() || ugv < 0 || ugv >= ugv_count())
    throw InputError("fleet \"" + name + "\": no pair (UAV " + std::to_string(uav) + ", UGV " + std::to_string(ugv) +
                     ") in " + plural(uavs.size(), "UAV", "UAVs") + " and " + plural(ugvs.size(), "UGV", "UGVs"));
  const auto& u = uavs[static_cast<std::size_t>(uav)];
  const auto& g = ugvs[static_cast<std::size_t>(ugv)];
  Scenario s;
  s.name = single_form ? name : name + "/" + u.id + "+" + g.id;
  s.description = description;
  s.road_nodes = road_nodes;
  s.road_edges = road_edges;
  s.uav = u.uav;
  s.ugv = g.ugv;
  s.recharge_s = recharge_s;
  s.energy = u.energy;
  s.planning = planning;
  s.hash = hash_of(to_json(s));
  return s;
}

Fleet load_fleet(const std::filesystem::path& path) {
  const json j = read_json_file(path);
  try {
    return parse_fleet(j);
  } catch (const ScenarioError& e) {
    throw ScenarioError(path.string() + ": " + e.what());
  }
}

Scenario load_scenario(const std::filesystem::path& path) {
  const json j = read_json_file(path);
  try {
    return parse_scenario(j);
  } catch (const ScenarioError& e) {
    throw ScenarioError(path.string() + ": " + e.what());
  }
}

json to_json(const Scenario& s) {
  json nodes = json::array();
  for (const auto& n : s.road_nodes) nodes.push_back({{"id", n.id}, {"x", n.xy.x}, {"y", n.xy.y}});
  json edges = json::array();
  for (const auto& e : s.road_edges)
    edges.push_back({s.road_nodes[static_cast<std::size_t>(e.a)].id, s.road_nodes[static_cast<std::size_t>(e.b)].id});
  json pts = json::array();
  for (const auto& p : s.uav.task_points) pts.push_back({p.x, p.y});
  json tasks = json::array();
  for (int t : s.ugv.task_nodes) tasks.push_back(s.road_nodes[static_cast<std::size_t>(t)].id);
  return {
      {"name", s.name},
      {"description", s.description},
      {"road_network", {{"nodes", nodes}, {"edges", edges}}},
      {"uav",
       {{"task_points", pts},
        {"tour", s.uav.tour},
        {"battery_j", s.uav.battery_j},
        {"speed_best_endurance_mps", s.uav.speed_be_mps},
        {"speed_best_range_mps", s.uav.speed_br_mps}}},
      {"ugv",
       {{"speed_mps", s.ugv.speed_mps},
        {"task_nodes", tasks},
        {"start_node", s.road_nodes[static_cast<std::size_t>(s.ugv.start_node)].id}}},
      {"recharge_s", s.recharge_s},
      {"energy_model",
       {{"power_coefficients", s.energy.b},
        {"weight_kg", {{"mean", s.energy.weight_mean_kg}, {"std", s.energy.weight_sd_kg}}},
        {"wind_speed_weibull", {{"scale_mps", s.energy.wind_scale_mps}, {"shape", s.energy.wind_shape}}}}},
      {"planning",
       {{"delta", s.planning.delta},
        {"battery_levels", s.planning.battery_levels},
        {"ugv_position_resolution_m", s.planning.ugv_position_resolution_m},
        {"ugv_position_model", to_string(s.planning.ugv_position_model)},
        {"battery_rounding", to_string(s.planning.battery_rounding)}}},
  };
}

namespace {

json energy_json(const EnergyParams& e) {
  return {{"power_coefficients", e.b},
          {"weight_kg", {{"mean", e.weight_mean_kg}, {"std", e.weight_sd_kg}}},
          {"wind_speed_weibull", {{"scale_mps", e.wind_scale_mps}, {"shape", e.wind_shape}}}};
}

}  // namespace

json to_json(const Fleet& f) {
  if (f.single_form) return to_json(f.pair(0, 0));
  json base = to_json(f.pair(0, 0));  // the road network, recharge time and planning block
  const auto id_of = [&](int n) { return f.road_nodes[static_cast<std::size_t>(n)].id; };
  json uavs = json::array();
  for (const auto& u : f.uavs) {
    json pts = json::array();
    for (const auto& p : u.uav.task_points) pts.push_back({p.x, p.y});
    uavs.push_back({{"id", u.id},
                    {"task_points", pts},
                    {"tour", u.uav.tour},
                    {"battery_j", u.uav.battery_j},
                    {"speed_best_endurance_mps", u.uav.speed_be_mps},
                    {"speed_best_range_mps", u.uav.speed_br_mps},
                    {"energy_model", energy_json(u.energy)}});
  }
  json ugvs = json::array();
  for (const auto& g : f.ugvs) {
    json tasks = json::array();
    for (int t : g.ugv.task_nodes) tasks.push_back(id_of(t));
    ugvs.push_back({{"id", g.id},
                    {"speed_mps", g.ugv.speed_mps},
                    {"task_nodes", tasks},
                    {"start_node", id_of(g.ugv.start_node)},
                    {"chargers", g.chargers}});
  }
  return {
      {"name", f.name},
      {"description", f.description},
      {"road_network", base["road_network"]},
      {"uavs", uavs},
      {"ugvs", ugvs},
      {"recharge_s", f.recharge_s},
      {"energy_model", energy_json(f.energy)},
      {"planning", base["planning"]},
  };
}

void apply_overrides(PlanningSpec& p, const ScenarioOverrides& a) {
  if (a.delta) p.delta = *a.delta;
  if (a.battery_levels) p.battery_levels = *a.battery_levels;
  if (a.ugv_resolution_m) p.ugv_position_resolution_m = *a.ugv_resolution_m;
  if (!a.ugv_model.empty())
    p.ugv_position_model = a.ugv_model == "exact" ? UgvPositionModel::kExact : UgvPositionModel::kSnapToNode;
  if (!a.battery_rounding.empty()) {
    const auto rounding = battery_rounding_from_string(a.battery_rounding);
    if (rounding == BatteryRounding::kFloor && p.battery_rounding != rounding && !a.battery_levels)
      p.battery_levels = kFloorDefaultLevels;
    p.battery_rounding = rounding;
  }
}

Scenario load_with_overrides(const std::filesystem::path& path, const ScenarioOverrides& a) {
  Scenario s = load_scenario(path);
  apply_overrides(s.planning, a);
  return s;
}

}  // namespace rdv::common
