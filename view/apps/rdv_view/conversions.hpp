#pragma once

// Message -> record conversion for the rdv_view process (the only place that knows both the
// DDS types and the view's records). The records have the mission log's own form
// (docs/mission_log.md), so the view model reads a live mission and a
// replayed mission_log.jsonl alike.

#include <optional>

#include <nlohmann/json.hpp>

#include "rdv_msgs.h"

namespace rdv::view_node {

/// The mission-log record a planner's MissionEvent of kind "log" carries, checked
/// (mission_log::check_record); nullopt for events of other kinds. Throws mission_log::RecordError for a
/// malformed payload.
std::optional<nlohmann::json> to_record(const msg::MissionEvent& m);
/// The announcement as a "mission_announced" record (scenario, hash, delta, seed, time scale,
/// team and member ids), for a view that joins after the planner's first log record.
nlohmann::json to_record(const msg::MissionAnnouncement& m);
/// Vehicle state samples as "uav_state" / "ugv_state" records (the planner logs them so).
nlohmann::json to_record(const msg::UavState& m);
nlohmann::json to_record(const msg::UgvState& m);

}  // namespace rdv::view_node
