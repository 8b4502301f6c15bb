#include "rdv/mission/mission_log.hpp"

#include <algorithm>
#include <cmath>

#include "rdv/common/action.hpp"

namespace rdv::mission::mission_log {

using nlohmann::json;

namespace {

using T = FieldType;
constexpr bool kReq = true;
constexpr bool kOpt = false;

const std::vector<KindSpec> kKinds = {
    // ---- The mission and its lifecycle (planner process).
    {"mission_announced", "planner process (first record of its first run); rdv_view (from the announcement topic)",
     "The mission: scenario, risk bound, seed, pace, naming, the task points announced at the start.",
     {{"scenario_hash", T::kString, kReq, "canonical hash of the scenario (docs/scenario.md)"},
      {"delta", T::kNumber, kReq, "the risk bound of the policy"},
      {"time_scale", T::kNumber, kReq, "0: event-driven; x: x times real time"},
      {"mission_id", T::kIndex, kOpt, "random id of this mission (the vehicles' checkpoints carry it)"},
      {"team_id", T::kString, kOpt, "the team"},
      {"scenario", T::kString, kOpt, "scenario name"},
      {"seed", T::kIndex, kOpt, "seed of the counter-based random streams"},
      {"legs", T::kIndex, kOpt, "tour legs K"},
      {"policy_expected_time_s", T::kNumber, kOpt, "the policy's expected tour time"},
      {"policy_risk", T::kNumber, kOpt, "the policy's risk"},
      {"domain", T::kIndex, kOpt, "DDS domain id"},
      {"naming", T::kString, kOpt, "topic naming: native or ros2"},
      {"security", T::kString, kOpt, "DDS-Security: on or off (a restart must match it)"},
      {"decider", T::kString, kOpt, "the planner's decision options, e.g. \"--replan on --replan-every 0 --learn-energy off\" (a restart must match them)"},
      {"announced_tasks", T::kArray, kOpt, "task points announced at the start (new_task specs)"},
      {"uav_id", T::kString, kOpt, "rdv_view only: the UAV's id"},
      {"ugv_id", T::kString, kOpt, "rdv_view only: the UGV's id"},
      {"planner_id", T::kString, kOpt, "rdv_view only: the planner's id"},
      {"from_topic", T::kBool, kOpt, "rdv_view only: made from the announcement topic, not the log"}}},
    {"restart", "planner process (a run on an existing log)", "The planner was started again on this log.",
     {{"incarnation", T::kIndex, kReq, "run number (1 was the first)"},
      {"previous_records", T::kIndex, kReq, "records of the earlier runs"}}},
    {"resumed", "planner process", "What the restarted planner restored from the earlier records.",
     {{"decisions_restored", T::kIndex, kReq, "decisions replayed"},
      {"next_k", T::kIndex, kReq, "the tour node decided next"},
      {"finished", T::kBool, kReq, "whether the log held an outcome"}}},
    {"peer_joined", "planner process", "A team member's endpoints matched.",
     {{"peer", T::kString, kReq, "uav or ugv"}}},
    {"mission_running", "planner process", "Every peer is there: the mission runs (first run).", {}},
    {"mission_resumed", "planner process", "Every peer is there: the mission runs again (a later run).", {}},
    {"timeout", "planner process", "A bounded wait expired.",
     {{"reason", T::kString, kReq, "what was waited for"}}},
    {"peer_lost", "planner process", "A peer's liveliness was lost: the recovery timeout runs.",
     {{"peer", T::kString, kReq, "uav or ugv"},
      {"participant", T::kString, kOpt, "its participant name"},
      {"recovery_timeout_s", T::kNumber, kOpt, "how long it may stay away"}}},
    {"peer_back", "planner process", "A lost peer is back within the recovery timeout.",
     {{"peer", T::kString, kReq, "uav or ugv"}, {"down_s", T::kNumber, kReq, "how long it was away [s]"}}},
    {"liveliness", "planner process", "A peer stayed away past the recovery timeout.",
     {{"vehicle", T::kString, kReq, "its vehicle id"},
      {"alive", T::kBool, kReq, "false"},
      {"down_s", T::kNumber, kOpt, "how long it was away [s]"}}},
    {"stalled", "planner process", "The planner itself did not run for a while (stopped, starved).",
     {{"stalled_s", T::kNumber, kReq, "how long [s]"}}},
    {"rejected", "planner process and mission core", "A message the planner did not act on, and why.",
     {{"message", T::kString, kReq, "the topic or message kind"},
      {"reason", T::kString, kReq, "why"},
      {"sender", T::kString, kOpt, "who wrote it"},
      {"writer", T::kString, kOpt, "the writer's GUID"}}},
    // ---- What the vehicles report (planner process: the samples it received).
    {"uav_state", "planner process and mission core", "A UAV phase change.",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"energy_j", T::kNumber, kReq, "battery energy"},
      {"x", T::kNumber, kReq, "position [m]"},
      {"y", T::kNumber, kReq, "position [m]"},
      {"k", T::kIndex, kOpt, "tour node it is at or heading to"},
      {"phase", T::kString, kOpt, "at_task_node, flying, flying_to_rendezvous, landed_waiting, charging, completed, depleted"}}},
    {"ugv_state", "planner process and mission core", "The UGV's state at a decision's sim time.",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"edge", T::kEdge, kReq, "[from, to] road node ids"},
      {"offset_m", T::kNumber, kReq, "distance from `from` along the edge"},
      {"heading_task", T::kIndex, kReq, "index of the task node it drives to"},
      {"phase", T::kString, kOpt, "patrolling, detouring, waiting, charging, returning"},
      {"x", T::kNumber, kOpt, "rdv_view only: position [m]"},
      {"y", T::kNumber, kOpt, "rdv_view only: position [m]"}}},
    {"rendezvous_status", "planner process and mission core", "A vehicle's status of a rendezvous plan.",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"status", T::kString, kReq, "arrived, charging, done, aborted"},
      {"vehicle", T::kString, kOpt, "the reporting vehicle's id"},
      {"plan_id", T::kIndex, kOpt, "the plan"}}},
    {"rendezvous_request", "mission core", "The UAV asked for a rendezvous on its own.",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"k", T::kIndex, kReq, "tour node"},
      {"energy_j", T::kNumber, kReq, "battery energy"},
      {"reason", T::kString, kReq, "the UAV's reason"},
      {"honoured_at_k", T::kIndex, kReq, "first tour node whose decision is a rendezvous"},
      {"sender", T::kString, kOpt, "who wrote the request"}}},
    {"vehicle_event", "planner process", "Any other event a vehicle published (e.g. its disturbances).",
     {{"source", T::kString, kReq, "vehicle id"},
      {"event", T::kString, kReq, "the event's kind"},
      {"t_s", T::kNumber, kReq, "sim time"},
      {"text", T::kString, kReq, "the event's text"}}},
    // ---- Decisions (mission core: the planner process and the in-process simulator alike).
    {"decision_point", "mission core", "The UAV is at tour node k and asks for a decision.",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"k", T::kIndex, kReq, "tour node"},
      {"energy_j", T::kNumber, kReq, "battery energy"},
      {"soc", T::kNumber, kOpt, "state of charge"},
      {"request_id", T::kIndex, kOpt, "the request the command answers"}}},
    {"decision", "mission core", "The decision at tour node k, logged before the command is sent.",
     {{"t_s", T::kNumber, kReq, "sim time of the decision point"},
      {"k", T::kIndex, kReq, "tour node"},
      {"energy_j", T::kNumber, kReq, "battery energy"},
      {"action", T::kString, kReq, "forward_be, forward_br, rendezvous_be, rendezvous_br"},
      {"probabilities", T::kProbabilities, kReq, "the policy's probability of each action"},
      {"ugv", T::kObject, kReq, "the UGV's state: edge, offset_m, heading_task, x, y"},
      {"request_id", T::kIndex, kOpt, "the request answered"},
      {"time_s", T::kNumber, kOpt, "sim time (as in simulate --json)"},
      {"soc", T::kNumber, kOpt, "state of charge"},
      {"u", T::kAny, kOpt, "the uniform draw that chose the action"},
      {"level_u", T::kAny, kOpt, "the uniform draw of the battery level (interpolate rounding)"},
      {"off_model", T::kBool, kOpt, "the state was not in the policy's model"},
      {"state", T::kObject, kOpt, "the discrete state: k, battery_level, state, ugv_g, ugv_match_m"},
      {"end_time_s", T::kNumberOrNull, kOpt, "sim time of the next decision point (null until known)"},
      {"rendezvous", T::kObjectOrNull, kOpt, "the rendezvous point and the UGV's detour (rendezvous actions)"},
      {"forced_by_request", T::kBool, kOpt, "a rendezvous the UAV asked for"}}},
    {"replan", "mission core", "The policy was solved again from the live state (docs/solver.md, Replanning).",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"k", T::kIndex, kReq, "tour node"},
      {"reason", T::kString, kReq, "off_model, ugv_off_model, new_task, rendezvous_request, every, energy_estimate"},
      {"budget", T::kNumber, kReq, "the risk budget of the new policy"},
      {"risk", T::kNumber, kReq, "its risk"},
      {"status", T::kString, kReq, "the solve's status"},
      {"state", T::kObject, kOpt, "the live state"},
      {"known", T::kObject, kOpt, "what the replan knew beyond the scenario"},
      {"budget_rule", T::kString, kOpt, "how the budget was carried"},
      {"budget_state", T::kInteger, kOpt, "the old policy's state whose risk-to-go was used (-1: none)"},
      {"old_risk_to_go", T::kNumberOrNull, kOpt, "its risk-to-go"},
      {"excess", T::kNumberOrNull, kOpt, "risk above the budget (an infeasible budget)"},
      {"min_risk", T::kNumberOrNull, kOpt, "the least risk reachable"},
      {"expected_time_s", T::kNumber, kOpt, "expected time to go"},
      {"expected_end_s", T::kNumber, kOpt, "expected end of the tour"},
      {"states", T::kIndex, kOpt, "states of the new model"},
      {"solver", T::kString, kOpt, "lp or lagrangian"},
      {"solve_s", T::kNumber, kOpt, "wall time of the solve"},
      {"cached", T::kBool, kOpt, "the model came from the cache"},
      {"reused", T::kBool, kOpt, "the old policy was kept"},
      {"replan", T::kIndex, kOpt, "replans so far"}}},
    {"energy_estimate", "mission core",
     "Learning the energy model (docs/solver.md): a flown leg's measured energy and the posterior on the UAV's multiplier.",
     {{"t_s", T::kNumber, kReq, "sim time of the decision point that ended the leg"},
      {"k", T::kIndex, kReq, "tour node of that decision point (the leg flew into it)"},
      {"measured_j", T::kNumber, kReq, "the leg's energy from the UAV's reported energies"},
      {"predicted_j", T::kNumber, kReq, "the energy model's mean energy of the leg"},
      {"ratio", T::kNumber, kReq, "measured_j / predicted_j"},
      {"model_cv", T::kNumber, kOpt, "the energy model's relative per-leg sd at the leg's speed"},
      {"mean", T::kNumber, kReq, "posterior mean of the multiplier"},
      {"sd", T::kNumber, kReq, "posterior sd of the multiplier"},
      {"legs", T::kIndex, kReq, "legs observed so far"},
      {"planned_factor", T::kNumber, kOpt, "the multiplier the current plan was built with"}}},
    {"replan_failed", "mission core", "A replan could not be solved: the old policy flies on.",
     {{"t_s", T::kNumber, kReq, "sim time"},
      {"k", T::kIndex, kReq, "tour node"},
      {"reason", T::kString, kReq, "why it was tried"},
      {"message", T::kString, kReq, "the error"}}},
    {"outcome", "mission core", "How the mission ended (last record of a finished mission).",
     {{"outcome", T::kString, kReq, "completed, uav_depleted, aborted, ugv_lost, ..."},
      {"reason", T::kString, kOpt, "why, for an abort"},
      {"total_time_s", T::kNumberOrNull, kOpt, "tour time"},
      {"rendezvous_count", T::kAny, kOpt, "rendezvous flown"},
      {"distance_m", T::kAny, kOpt, "distance flown"},
      {"extra", T::kObject, kOpt, "what the abort or the nodes add"},
      {"uav", T::kObject, kOpt, "the UAV's own outcome event"}}},
};

[[noreturn]] void bad(const std::string& where, const json& r, const std::string& what) {
  throw record_error(where, r, what);
}

bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

/// The error text for a value of the wrong type ("expected a finite number"), or "" when it fits.
const char* mismatch(const json& v, FieldType t) {
  switch (t) {
    case T::kNumber: return finite_number(v) ? "" : "expected a finite number";
    case T::kIndex:
      return v.is_number_unsigned() || (v.is_number_integer() && v.get<long long>() >= 0) ? ""
                                                                                          : "expected a non-negative integer";
    case T::kInteger: return v.is_number_integer() ? "" : "expected an integer";
    case T::kString: return v.is_string() ? "" : "expected a string";
    case T::kBool: return v.is_boolean() ? "" : "expected true or false";
    case T::kObject: return v.is_object() ? "" : "expected an object";
    case T::kArray: return v.is_array() ? "" : "expected an array";
    case T::kNumberOrNull: return v.is_null() || finite_number(v) ? "" : "expected a finite number or null";
    case T::kObjectOrNull: return v.is_null() || v.is_object() ? "" : "expected an object or null";
    case T::kEdge:
      return v.is_array() && v.size() == 2 && v[0].is_string() && v[1].is_string() ? "" : "expected two road node ids";
    case T::kProbabilities:
      return v.is_array() && v.size() == static_cast<std::size_t>(common::kNumActions) &&
                     std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number() && x.get<double>() >= 0.0; })
                 ? ""
                 : "expected 4 non-negative numbers";
    case T::kAny: return "";
  }
  return "";
}

void need(const json& r, const char* key, FieldType t, const std::string& where) {
  if (!r.contains(key)) bad(where, r, std::string("\"") + key + "\": " + (t == T::kAny ? "missing" : mismatch(json(), t)));
  const char* m = mismatch(r[key], t);
  if (*m) bad(where, r, std::string("\"") + key + "\": " + m);
}

/// A road position: "edge": [from, to] node ids, "offset_m", "heading_task".
void need_road_position(const json& r, const std::string& where) {
  need(r, "edge", T::kEdge, where);
  need(r, "offset_m", T::kNumber, where);
  need(r, "heading_task", T::kIndex, where);
}

void check_decision(const json& r, const std::string& where) {
  const std::string a = r["action"].get<std::string>();
  const auto action = common::action_from_name(a);
  if (!action) bad(where, r, "\"action\": unknown action \"" + a + "\"");
  need_road_position(r["ugv"], where + ": \"ugv\"");
  if (!common::is_rendezvous(*action)) return;
  if (!r.contains("rendezvous") || !r["rendezvous"].is_object())
    bad(where, r, "\"rendezvous\": expected an object for action " + a);
  const json& rp = r["rendezvous"];
  const std::string w = where + ": \"rendezvous\"";
  need(rp, "node", T::kString, w);
  for (const char* key : {"x", "y", "uav_flight_m", "ugv_drive_m", "meet_after_s", "return_flight_m", "return_s"})
    need(rp, key, T::kNumber, w);
  if (!rp.contains("ugv_path") || !rp["ugv_path"].is_array() ||
      !std::all_of(rp["ugv_path"].begin(), rp["ugv_path"].end(), [](const json& x) { return x.is_string(); }))
    bad(w, rp, "\"ugv_path\": expected road node ids");
}

}  // namespace

const char* to_string(FieldType t) {
  switch (t) {
    case T::kNumber: return "number";
    case T::kIndex: return "non-negative integer";
    case T::kInteger: return "integer";
    case T::kString: return "string";
    case T::kBool: return "bool";
    case T::kObject: return "object";
    case T::kArray: return "array";
    case T::kNumberOrNull: return "number or null";
    case T::kObjectOrNull: return "object or null";
    case T::kEdge: return "[from, to] road node ids";
    case T::kProbabilities: return "4 non-negative numbers";
    case T::kAny: return "any";
  }
  return "any";
}

const std::vector<KindSpec>& kinds() { return kKinds; }

RecordError record_error(const std::string& where, const json& r, const std::string& what) {
  const std::string kind = r.is_object() && r.contains("kind") && r["kind"].is_string() ? r["kind"].get<std::string>() : "";
  return RecordError(where + (kind.empty() ? "" : " (" + kind + ")") + ": " + what);
}

const KindSpec* find_kind(std::string_view kind) {
  for (const auto& k : kKinds)
    if (kind == k.kind) return &k;
  return nullptr;
}

void check_record(const json& r, const std::string& where) {
  if (!r.is_object()) throw RecordError(where + ": expected a JSON object, got " + std::string(r.type_name()));
  need(r, "kind", T::kString, where);
  const KindSpec* spec = find_kind(r["kind"].get<std::string>());
  if (!spec) return;
  for (const FieldSpec& f : spec->fields) {
    if (f.required || r.contains(f.name)) need(r, f.name, f.type, where);
  }
  const std::string kind = spec->kind;
  if (kind == "mission_announced" && r["time_scale"].get<double>() < 0.0) bad(where, r, "\"time_scale\": negative");
  if (kind == "decision") check_decision(r, where);
}

json parse_record(const std::string& text, const std::string& where) {
  json r;
  try {
    r = json::parse(text);
  } catch (const json::parse_error& e) {
    throw RecordError(where + ": not JSON (" + e.what() + ")");
  }
  check_record(r, where);
  return r;
}

json ugv_position(const common::UgvState& s, const common::World& w) {
  const auto& g = w.graph;
  const auto xy = g.position_xy(s.position);
  return {{"edge", {g.id(s.position.from), g.id(s.position.to)}},
          {"offset_m", s.position.offset_m},
          {"heading_task", s.heading_task},
          {"x", xy.x},
          {"y", xy.y}};
}

json decision_event(const planner::DecisionEvent& e, const common::World& w) {
  const auto& g = w.graph;
  const auto& d = e.decision;
  json state = {{"k", d.k},
                {"battery_level", d.battery_level},
                {"state", d.state},
                {"ugv_g", d.ugv_g},
                {"ugv_match_m", d.ugv_match_m}};
  json ev = {{"type", "decision"},
             {"k", e.k},
             {"time_s", e.time_s},
             {"energy_j", e.energy_j},
             {"soc", e.energy_j / w.scenario.uav.battery_j},
             {"ugv", ugv_position(e.ugv, w)},
             {"u", e.u},
             {"level_u", e.level_u},
             {"action", common::to_string(d.action)},
             {"probabilities", d.probabilities},
             {"off_model", d.off_model},
             {"state", state},
             {"end_time_s", e.end_time_s},
             {"rendezvous", nullptr}};
  if (common::is_rendezvous(d.action) && d.rendezvous) {
    const auto& rp = *d.rendezvous;
    json path = json::array();
    for (int n : rp.ugv_path) path.push_back(g.id(n));
    // The UGV's detour (common::plan_detour): arrival after d_G / v_g, departure after Delta + T.
    ev["rendezvous"] = {{"node", g.id(rp.node)},
                        {"x", rp.xy.x},
                        {"y", rp.xy.y},
                        {"uav_flight_m", rp.uav_flight_m},
                        {"ugv_drive_m", rp.ugv_drive_m},
                        {"ugv_arrive_s", rp.ugv_drive_m / w.scenario.ugv.speed_mps},
                        {"meet_after_s", rp.meet_after_s},
                        {"recharge_s", w.scenario.recharge_s},
                        {"depart_after_s", rp.meet_after_s + w.scenario.recharge_s},
                        {"return_flight_m", rp.return_flight_m},
                        {"return_s", rp.return_s},
                        {"ugv_path", path}};
  }
  return ev;
}

json uav_state(double t_s, std::uint64_t k, double energy_j, double x, double y, const std::string& phase) {
  return {{"kind", "uav_state"}, {"t_s", t_s}, {"k", k}, {"energy_j", energy_j}, {"x", x}, {"y", y}, {"phase", phase}};
}

json ugv_state(double t_s, const std::string& edge_from, const std::string& edge_to, double offset_m,
               std::uint64_t heading_task, const std::string& phase) {
  return {{"kind", "ugv_state"}, {"t_s", t_s},
          {"edge", {edge_from, edge_to}}, {"offset_m", offset_m},
          {"heading_task", heading_task}, {"phase", phase}};
}

json rendezvous_status(const std::string& vehicle, double t_s, std::uint64_t plan_id, const std::string& status) {
  return {{"kind", "rendezvous_status"}, {"vehicle", vehicle}, {"t_s", t_s}, {"plan_id", plan_id}, {"status", status}};
}

json rejected(const std::string& message, const std::string& reason) {
  return {{"kind", "rejected"}, {"message", message}, {"reason", reason}};
}

json vehicle_event(const std::string& source, const std::string& event, double t_s, const std::string& text) {
  return {{"kind", "vehicle_event"}, {"source", source}, {"event", event}, {"t_s", t_s}, {"text", text}};
}

}  // namespace rdv::mission::mission_log
