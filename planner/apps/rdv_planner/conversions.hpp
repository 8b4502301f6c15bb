#pragma once

// Message <-> domain conversion for the rdv_planner process (the only place that knows both
// the DDS types and the planner's). Every from-message function validates what it converts
// and throws rdv::InputError naming the bad field.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rdv/mission/mission_planner.hpp"
#include "rdv_msgs.h"

namespace rdv::planner_node {

// The mission core's types (rdv_mission) this node converts to and from.
using mission::CommandOut;
using mission::DecisionPoint;
using mission::MissionConfig;
using mission::MissionPlanner;
using mission::PlanOut;
using mission::UavOutcome;
using mission::UgvReport;

/// UavState at a decision point -> DecisionPoint (request id, k, time, energy, position).
DecisionPoint to_decision_point(const msg::UavState& m);

/// UgvState -> the UGV's road position (node ids resolved, offset checked) and heading task.
UgvReport to_ugv_report(const msg::UgvState& m, const common::World& w);

/// MissionEvent of kind "outcome" from the UAV -> UavOutcome (payload parsed and checked).
UavOutcome to_uav_outcome(const msg::MissionEvent& m);

msg::UavCommand to_msg(const CommandOut& c, const MissionConfig& cfg, const common::World& w, std::uint64_t seq);
msg::RendezvousPlan to_msg(const PlanOut& p, const MissionConfig& cfg, const common::World& w, std::uint64_t seq);

msg::MissionAnnouncement announcement(const MissionConfig& cfg, const common::Scenario& sc, double delta,
                                      msg::MissionState state, double sim_time_s, std::uint64_t seq,
                                      std::uint32_t incarnation, std::uint64_t mission_id);

/// Line `line_no` (1-based, counting earlier runs' lines) of the mission log as a MissionEvent
/// of kind mission_log::kMissionEventKind: seq = line_no, so a reader can order the records and drop the ones it
/// already has when the planner publishes its journal again; sim time and k from the record's
/// "t_s" / "k" when it has them, else 0; text: the record's kind.
msg::MissionEvent log_event(const std::string& line, const MissionConfig& cfg, std::uint64_t line_no);

/// The answer to vehicle `vehicle_id`'s restore request `request_id` (docs/distributed.md, "A
/// vehicle without its state"): the planner's copy of its checkpoint record, or none.
msg::CheckpointRestore restore_msg(const MissionConfig& cfg, const std::string& vehicle_id, std::uint64_t seq,
                                   std::uint64_t request_id, const std::optional<std::string>& copy);

/// The mission-log record of a received message (rdv/mission/mission_log.hpp).
nlohmann::json to_json(const msg::RendezvousStatus& m);
nlohmann::json to_json(const msg::UavState& m);
nlohmann::json to_json(const msg::UgvState& m);

}  // namespace rdv::planner_node
