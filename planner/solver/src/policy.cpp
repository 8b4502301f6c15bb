#include "rdv/planner/policy.hpp"

#include <cstdio>
#include <fstream>
#include <unistd.h>

#include "rdv/common/error.hpp"

namespace rdv::planner {

using nlohmann::json;

Policy Policy::from_occupancy(const Cmdp& m, const std::vector<double>& y, const PurePolicy& min_risk, PolicyInfo info,
                              double zero_tol) {
  Policy p;
  p.world = m.world;
  p.disc = m.disc;
  p.battery = m.battery;
  p.legs = m.legs;
  p.ugv = m.ugv;
  p.layer_g_begin = m.layer_g_begin;
  p.state_g = m.state_g;
  p.state_b = m.state_b;
  p.g_level_state = m.g_level_state_;
  p.min_risk_action = min_risk.action;
  const auto n = static_cast<std::size_t>(m.state_count());
  p.probs.assign(n, {});
  p.occupied.assign(n, 0);
  for (std::size_t s = 0; s < n; ++s) {
    double total = 0.0;
    std::array<double, kNumActions> ys{};
    for (std::size_t a = 0; a < kNumActions; ++a) {
      ys[a] = std::max(0.0, y[s * kNumActions + a]);
      total += ys[a];
    }
    if (total > zero_tol) {
      p.occupied[s] = 1;
      for (std::size_t a = 0; a < kNumActions; ++a) p.probs[s][a] = ys[a] / total;
    } else {
      p.probs[s][min_risk.action[s]] = 1.0;
    }
  }
  p.info = std::move(info);
  return p;
}

json to_json(const PolicyInfo& i) {
  return {{"status", i.status},
          {"solver", i.solver},
          {"delta", i.delta},
          {"expected_time_s", i.expected_time_s},
          {"risk", i.risk},
          {"expected_rendezvous", i.expected_rendezvous},
          {"min_risk", i.min_risk},
          {"lambda", i.lambda},
          {"lagrangian_lower_bound", i.lagrangian_lower_bound},
          {"lp_objective", i.lp_objective},
          {"lp_iterations", i.lp_iterations},
          {"lp",
           {{"rows", i.lp.rows},
            {"cols", i.lp.cols},
            {"nonzeros", i.lp.nonzeros},
            {"loaded_cols", i.lp_loaded.cols},
            {"loaded_nonzeros", i.lp_loaded.nonzeros},
            {"pricing_rounds", i.lp_pricing_rounds}}},
          {"timings",
           {{"transitions_s", i.timings.transitions_s},
            {"lp_load_s", i.timings.lp_load_s},
            {"lagrangian_s", i.timings.lagrangian_s},
            {"lp_solve_s", i.timings.lp_solve_s},
            {"total_s", i.timings.total_s}}}};
}

namespace {

/// Field access that names the field in its error.
const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError("policy file: missing field " + where + key);
  return j.at(key);
}
double num(const json& j, const char* key, const std::string& where = "") {
  const json& v = field(j, key, where);
  if (!v.is_number()) throw InputError("policy file: field " + where + key + " must be a number");
  return v.get<double>();
}
std::string str(const json& j, const char* key, const std::string& where = "") {
  const json& v = field(j, key, where);
  if (!v.is_string()) throw InputError("policy file: field " + where + key + " must be a string");
  return v.get<std::string>();
}
/// An integer in [lo, hi], checked before it is narrowed to int.
int bounded(const json& v, long long lo, long long hi, const std::string& what) {
  if (!v.is_number_integer()) throw InputError(what + " must be an integer");
  const bool ok = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi)
                                         : (v.get<std::int64_t>() >= lo && v.get<std::int64_t>() <= hi);
  if (!ok) throw InputError(what + " = " + v.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v.get<std::int64_t>());
}

/// The largest dense (UGV state, level) table a policy file may ask for (4 bytes an entry).
constexpr std::size_t kMaxDenseEntries = 500'000'000;

Policy policy_from_json(const json& j);

}  // namespace

json Policy::to_json() const {
  const auto& sc = world->scenario;
  json ugv_rows = json::array();
  for (const auto& u : ugv)
    ugv_rows.push_back({u.k, world->graph.id(u.ugv.position.from), world->graph.id(u.ugv.position.to),
                        u.ugv.position.offset_m, u.ugv.heading_task});
  json states = json::array();
  for (std::size_t s = 0; s < state_g.size(); ++s) {
    json row = {state_g[s], state_b[s], min_risk_action[s]};
    if (occupied[s])
      for (double q : probs[s]) row.push_back(q);
    states.push_back(std::move(row));
  }
  return {{"format", "rdv-policy"},
          {"version", 1},
          {"scenario_name", sc.name},
          {"scenario_hash", sc.hash},
          {"discretization",
           {{"battery_levels", disc.battery_levels},
            {"ugv_position_resolution_m", disc.ugv_resolution_m},
            {"ugv_position_model", common::to_string(disc.ugv_model)},
            {"battery_rounding", common::to_string(disc.rounding)}}},
          {"info", planner::to_json(info)},
          {"scenario", common::to_json(sc)},
          {"ugv_states", std::move(ugv_rows)},
          {"states", std::move(states)}};
}

Policy Policy::from_json(const json& j) {
  // Every field is checked by name; a JSON type or range error the checks did not foresee is
  // still one InputError, never an exception of another kind.
  try {
    return policy_from_json(j);
  } catch (const json::exception& e) {
    throw InputError(std::string("policy file: ") + e.what());
  }
}

namespace {

Policy policy_from_json(const json& j) {
  if (!j.is_object() || j.value("format", "") != "rdv-policy") throw InputError("policy file: not an rdv policy (field format)");
  if (j.value("version", 0) != 1) throw InputError("policy file: unsupported version");
  Policy p;
  common::Scenario sc;
  try {
    sc = common::parse_scenario(field(j, "scenario", ""));
  } catch (const ScenarioError& e) {
    throw InputError(std::string("policy file: embedded scenario: ") + e.what());
  }
  if (str(j, "scenario_hash") != sc.hash)
    throw InputError("policy file: scenario_hash " + str(j, "scenario_hash") +
                     " does not match its embedded scenario (" + sc.hash + ")");
  const json& d = field(j, "discretization", "");
  p.disc.battery_levels = bounded(field(d, "battery_levels", "discretization."), 2, 100000,
                                  "policy file: discretization.battery_levels");
  p.disc.ugv_resolution_m = num(d, "ugv_position_resolution_m", "discretization.");
  if (!(p.disc.ugv_resolution_m >= common::limits::kResolutionMinM &&
        p.disc.ugv_resolution_m <= common::limits::kResolutionMaxM))
    throw InputError("policy file: discretization.ugv_position_resolution_m is outside its range (docs/scenario.md)");
  const std::string model = str(d, "ugv_position_model", "discretization.");
  if (model != "exact" && model != "snap_to_node") throw InputError("policy file: discretization.ugv_position_model is invalid");
  p.disc.ugv_model = model == "exact" ? common::UgvPositionModel::kExact : common::UgvPositionModel::kSnapToNode;
  if (p.disc.battery_levels < 2) throw InputError("policy file: discretization.battery_levels must be >= 2");
  try {
    p.disc.rounding = common::battery_rounding_from_string(d.value("battery_rounding", "floor"));
  } catch (const InputError& e) {
    throw InputError(std::string("policy file: discretization.battery_rounding: ") + e.what());
  }
  p.battery = {p.disc.battery_levels, sc.uav.battery_j};
  p.legs = sc.legs();

  const json& inf = field(j, "info", "");
  p.info.status = str(inf, "status", "info.");
  p.info.solver = str(inf, "solver", "info.");
  p.info.delta = num(inf, "delta", "info.");
  if (!(p.info.delta >= 0.0 && p.info.delta <= 1.0))  // a risk tolerance: NaN fails too
    throw InputError("policy file: field info.delta = " + std::to_string(p.info.delta) + " is outside [0, 1]");
  p.info.expected_time_s = num(inf, "expected_time_s", "info.");
  p.info.risk = num(inf, "risk", "info.");
  p.info.expected_rendezvous = num(inf, "expected_rendezvous", "info.");
  p.info.min_risk = num(inf, "min_risk", "info.");
  p.info.lambda = inf.value("lambda", 0.0);
  p.info.lagrangian_lower_bound = inf.value("lagrangian_lower_bound", 0.0);
  p.info.lp_objective = inf.value("lp_objective", 0.0);
  p.info.lp_iterations = inf.value("lp_iterations", 0);
  if (inf.contains("lp")) {
    p.info.lp.rows = inf["lp"].value("rows", 0);
    p.info.lp.cols = inf["lp"].value("cols", 0);
    p.info.lp.nonzeros = inf["lp"].value("nonzeros", std::int64_t{0});
    p.info.lp_loaded.rows = p.info.lp.rows;
    p.info.lp_loaded.cols = inf["lp"].value("loaded_cols", 0);
    p.info.lp_loaded.nonzeros = inf["lp"].value("loaded_nonzeros", std::int64_t{0});
    p.info.lp_pricing_rounds = inf["lp"].value("pricing_rounds", 0);
  }
  if (inf.contains("timings")) {
    const json& t = inf["timings"];
    p.info.timings = {t.value("transitions_s", 0.0), t.value("lp_load_s", 0.0), t.value("lagrangian_s", 0.0),
                      t.value("lp_solve_s", 0.0), t.value("total_s", 0.0)};
  }

  auto world = std::make_shared<common::World>(std::move(sc));
  const auto& graph = world->graph;
  const json& rows = field(j, "ugv_states", "");
  if (!rows.is_array() || rows.empty()) throw InputError("policy file: ugv_states must be a non-empty array");
  p.layer_g_begin.assign(1, 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& r = rows[i];
    const std::string where = "policy file: ugv_states[" + std::to_string(i) + "]";
    if (!r.is_array() || r.size() != 5 || !r[0].is_number_integer() || !r[1].is_string() || !r[2].is_string() ||
        !r[3].is_number() || !r[4].is_number_integer())
      throw InputError(where + ": expected [k, from, to, offset_m, heading_task]");
    ModelUgvState u;
    u.k = bounded(r[0], 0, p.legs - 1, where + ": k");
    const int from = world->scenario.node_index(r[1].get<std::string>());
    const int to = world->scenario.node_index(r[2].get<std::string>());
    if (from < 0 || to < 0) throw InputError(where + ": unknown road node");
    try {
      u.ugv.position = graph.normalize({from, to, r[3].get<double>()});
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
    u.ugv.heading_task =
        bounded(r[4], 0, static_cast<long long>(world->scenario.ugv.task_nodes.size()) - 1, where + ": heading_task");
    const int prev_k = p.ugv.empty() ? 0 : p.ugv.back().k;
    if (u.k < prev_k || u.k >= p.legs) throw InputError(where + ": k must be non-decreasing and in [0, legs)");
    while (static_cast<int>(p.layer_g_begin.size()) <= u.k) p.layer_g_begin.push_back(static_cast<int>(p.ugv.size()));
    p.ugv.push_back(u);
  }
  while (static_cast<int>(p.layer_g_begin.size()) <= p.legs) p.layer_g_begin.push_back(static_cast<int>(p.ugv.size()));

  const int B = p.battery.levels;
  if (p.ugv.size() > kMaxDenseEntries / static_cast<std::size_t>(B))
    throw InputError("policy file: " + std::to_string(p.ugv.size()) + " UGV states at " + std::to_string(B) +
                     " battery levels are more than a policy can index");
  p.g_level_state.assign(p.ugv.size() * static_cast<std::size_t>(B), -1);
  const json& states = field(j, "states", "");
  if (!states.is_array() || states.empty()) throw InputError("policy file: states must be a non-empty array");
  for (std::size_t i = 0; i < states.size(); ++i) {
    const json& r = states[i];
    const std::string where = "policy file: states[" + std::to_string(i) + "]";
    if (!r.is_array() || (r.size() != 3 && r.size() != 7)) throw InputError(where + ": expected [g, b, a] or [g, b, a, p0, p1, p2, p3]");
    for (const auto& v : r)
      if (!v.is_number()) throw InputError(where + ": entries must be numbers");
    const int g = bounded(r[0], 0, static_cast<long long>(p.ugv.size()) - 1, where + ": g");
    const int b = bounded(r[1], 0, B - 1, where + ": b");
    const int a = bounded(r[2], 0, kNumActions - 1, where + ": a");
    auto& slot = p.g_level_state[static_cast<std::size_t>(g) * B + b];
    if (slot >= 0) throw InputError(where + ": duplicate state");
    slot = static_cast<std::int32_t>(p.state_g.size());
    p.state_g.push_back(g);
    p.state_b.push_back(b);
    p.min_risk_action.push_back(static_cast<std::uint8_t>(a));
    std::array<double, kNumActions> q{};
    if (r.size() == 7) {
      double sum = 0.0;
      for (std::size_t x = 0; x < kNumActions; ++x) {
        q[x] = r[3 + x].get<double>();
        if (!(q[x] >= 0.0 && q[x] <= 1.0)) throw InputError(where + ": probabilities must be in [0, 1]");
        sum += q[x];
      }
      if (std::abs(sum - 1.0) > 1e-9) throw InputError(where + ": probabilities must sum to 1");
      p.occupied.push_back(1);
    } else {
      q[static_cast<std::size_t>(a)] = 1.0;
      p.occupied.push_back(0);
    }
    p.probs.push_back(q);
  }
  p.world = std::move(world);
  return p;
}

}  // namespace

void Policy::save(const std::filesystem::path& path) const {
  const std::string text = to_json().dump();
  const auto tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot write policy file");
    out << text << '\n';
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path.string() + ": write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path.string() + ": cannot write policy file: " + ec.message());
  }
}

Policy Policy::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open policy file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number such as 1e400
    throw InputError(path.string() + ": invalid JSON: " + e.what());
  }
  try {
    return from_json(j);
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what());
  }
}

}  // namespace rdv::planner
