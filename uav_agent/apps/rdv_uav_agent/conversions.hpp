#pragma once

// Message <-> domain conversion for the rdv_uav_agent process. From-message functions
// validate and throw rdv::InputError naming the bad field.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "rdv/uav/mission_executor.hpp"
#include "rdv_msgs.h"

namespace rdv::uav_node {

struct Ids {
  std::string team_id;
  std::string uav_id;
};

msg::UavState to_msg(const uav::StateReport& s, const Ids& ids, std::uint64_t seq);
msg::RendezvousStatus to_msg(const uav::StatusReport& s, std::uint64_t plan_id, const Ids& ids, std::uint64_t seq);

/// UavCommand -> Command. Throws InputError on an unknown action or non-finite fields.
uav::Command to_command(const msg::UavCommand& m);

/// The outcome payload (MissionEvent kind "outcome") the planner reads.
nlohmann::json outcome_payload(const uav::MissionResult& r);
/// A command in the vehicle checkpoint (with the plan id of its rendezvous), and back.
nlohmann::json checkpoint_json(const uav::Command& c, std::uint64_t plan_id);
std::pair<uav::Command, std::uint64_t> command_from_checkpoint(const nlohmann::json& j);
/// The UGV's arrival [sim s] at the rendezvous of plan `plan_id` in the vehicle checkpoint, and
/// the one of `plan_id` in the checkpoint's list `arrivals` (none: the UGV had not reported it).
nlohmann::json charger_arrival_json(std::uint64_t plan_id, double t_s);
std::optional<double> charger_arrival_for(const nlohmann::json& arrivals, std::uint64_t plan_id);

}  // namespace rdv::uav_node
