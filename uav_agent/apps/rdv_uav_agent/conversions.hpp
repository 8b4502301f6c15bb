#pragma once

// Message <-> domain conversion for the rdv_uav_agent process. From-message functions
// validate and throw rdv::InputError naming the bad field.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "px4_msgs.h"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/px4_vehicle.hpp"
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

// ---- PX4's uXRCE-DDS messages (idl/px4_msgs.idl) <-> the PX4 bridge's core types (docs/px4.md).
namespace px4m = px4_msgs::msg::dds_;
/// `timestamp_us`: the bridge's clock (system time in microseconds, as PX4's ROS 2 examples);
/// `system_id`: PX4's MAV_SYS_ID, the commands' target.
px4m::VehicleCommand_ to_msg(const uav::Px4CommandOut& c, std::uint64_t timestamp_us, std::uint8_t system_id);
px4m::TrajectorySetpoint_ to_msg(const uav::Px4Setpoint& s, std::uint64_t timestamp_us);
/// Position and velocity control (what the bridge's setpoints carry).
px4m::OffboardControlMode_ offboard_mode_msg(std::uint64_t timestamp_us);
/// From PX4: throws InputError naming the field on what the bridge cannot use (a pose not in NED,
/// a non-finite position, a remaining charge outside [0, 1] and not -1, ...).
uav::Px4Odometry from_msg(const px4m::VehicleOdometry_& m);
uav::Px4Battery from_msg(const px4m::BatteryStatus_& m);
uav::Px4Status from_msg(const px4m::VehicleStatus_& m);
uav::Px4Ack from_msg(const px4m::VehicleCommandAck_& m);

}  // namespace rdv::uav_node
