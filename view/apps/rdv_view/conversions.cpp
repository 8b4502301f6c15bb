#include "conversions.hpp"

#include <string>

#include "rdv/view/mission_view.hpp"
// The planner's conversions name the message enums and write the log records; the view reads
// what the planner writes, through the same functions.
#include "../../../planner/apps/rdv_planner/conversions.hpp"

namespace rdv::view_node {

using nlohmann::json;

std::optional<json> to_record(const msg::MissionEvent& m) {
  if (m.kind() != planner_node::kLogEventKind) return std::nullopt;
  return view::parse_record(m.json_payload(), "mission_event record (seq " + std::to_string(m.seq()) + ")");
}

json to_record(const msg::MissionAnnouncement& m) {
  return {{"kind", "mission_announced"},      {"team_id", m.team_id()},       {"scenario", m.scenario_name()},
          {"scenario_hash", m.scenario_hash()}, {"seed", m.seed()},           {"delta", m.delta()},
          {"time_scale", m.time_scale()},      {"legs", m.tour_length_k()},   {"mission_id", m.mission_id()},
          {"uav_id", m.uav_id()},              {"ugv_id", m.ugv_id()},         {"planner_id", m.planner_id()},
          {"from_topic", true}};
}

json to_record(const msg::UavState& m) { return planner_node::to_json(m); }

json to_record(const msg::UgvState& m) {
  return {{"kind", "ugv_state"},   {"t_s", m.sim_time_s()},          {"edge", {m.edge_from(), m.edge_to()}},
          {"offset_m", m.offset_m()}, {"heading_task", m.heading_task()}, {"x", m.x()},
          {"y", m.y()},             {"phase", planner_node::to_string(m.phase())}};
}

}  // namespace rdv::view_node
