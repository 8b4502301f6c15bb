#include "conversions.hpp"

#include <string>

#include "rdv/dds/topics.hpp"
#include "rdv/mission/mission_log.hpp"

namespace rdv::view_node {

using nlohmann::json;
namespace mission_log = mission::mission_log;

std::optional<json> to_record(const msg::MissionEvent& m) {
  if (m.kind() != mission_log::kMissionEventKind) return std::nullopt;
  return mission_log::parse_record(m.json_payload(), "mission_event record (seq " + std::to_string(m.seq()) + ")");
}

json to_record(const msg::MissionAnnouncement& m) {
  return {{"kind", "mission_announced"},      {"team_id", m.team_id()},       {"scenario", m.scenario_name()},
          {"scenario_hash", m.scenario_hash()}, {"seed", m.seed()},           {"delta", m.delta()},
          {"time_scale", m.time_scale()},      {"legs", m.tour_length_k()},   {"mission_id", m.mission_id()},
          {"uav_id", m.uav_id()},              {"ugv_id", m.ugv_id()},         {"planner_id", m.planner_id()},
          {"from_topic", true}};
}

json to_record(const msg::UavState& m) {
  return mission_log::uav_state(m.sim_time_s(), m.k(), m.energy_j(), m.x(), m.y(), dds::to_string(m.phase()));
}

json to_record(const msg::UgvState& m) {
  json r = mission_log::ugv_state(m.sim_time_s(), m.edge_from(), m.edge_to(), m.offset_m(), m.heading_task(),
                                  dds::to_string(m.phase()));
  r["x"] = m.x();
  r["y"] = m.y();
  return r;
}

}  // namespace rdv::view_node
