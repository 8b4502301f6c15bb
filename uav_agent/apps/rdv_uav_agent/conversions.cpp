#include "conversions.hpp"

#include <cmath>
#include <limits>

#include "rdv/common/error.hpp"

namespace rdv::uav_node {

namespace {

msg::UavPhase to_msg(uav::Phase p) {
  switch (p) {
    case uav::Phase::kAtTaskNode: return msg::UAV_AT_TASK_NODE;
    case uav::Phase::kFlying: return msg::UAV_FLYING;
    case uav::Phase::kFlyingToRendezvous: return msg::UAV_FLYING_TO_RENDEZVOUS;
    case uav::Phase::kLandedWaiting: return msg::UAV_LANDED_WAITING;
    case uav::Phase::kCharging: return msg::UAV_CHARGING;
    case uav::Phase::kCompleted: return msg::UAV_COMPLETED;
    case uav::Phase::kDepleted: return msg::UAV_DEPLETED;
  }
  return msg::UAV_FLYING;
}

msg::RendezvousStatusKind to_msg(uav::RendezvousStatus s) {
  switch (s) {
    case uav::RendezvousStatus::kArrived: return msg::RDV_ARRIVED;
    case uav::RendezvousStatus::kCharging: return msg::RDV_CHARGING;
    case uav::RendezvousStatus::kDone: return msg::RDV_DONE;
    case uav::RendezvousStatus::kAborted: return msg::RDV_ABORTED;
  }
  return msg::RDV_ABORTED;
}

}  // namespace

msg::UavState to_msg(const uav::StateReport& s, const Ids& ids, std::uint64_t seq) {
  msg::UavState m;
  m.team_id(ids.team_id);
  m.vehicle_id(ids.uav_id);
  m.sim_time_s(s.t_s);
  m.seq(seq);
  m.k(static_cast<std::uint32_t>(s.k));
  m.energy_j(s.energy_j);
  m.x(s.xy.x);
  m.y(s.xy.y);
  m.phase(to_msg(s.phase));
  m.request_id(s.request_id);
  return m;
}

msg::RendezvousStatus to_msg(const uav::StatusReport& s, std::uint64_t plan_id, const Ids& ids, std::uint64_t seq) {
  msg::RendezvousStatus m;
  m.team_id(ids.team_id);
  m.vehicle_id(ids.uav_id);
  m.sim_time_s(s.t_s);
  m.seq(seq);
  m.plan_id(plan_id);
  m.status(to_msg(s.status));
  return m;
}

uav::Command to_command(const msg::UavCommand& m) {
  const auto action = common::action_from_index(m.action());
  if (!action) throw InputError("action = " + std::to_string(m.action()) + " is not an action");
  if (m.k() > 1000000u) throw InputError("k = " + std::to_string(m.k()) + " is out of range");
  uav::Command c;
  c.request_id = m.request_id();
  c.k = static_cast<int>(m.k());
  c.action = *action;
  c.rendezvous_node = m.rendezvous_node();
  c.rendezvous_xy = {m.x(), m.y()};
  c.meet_time_s = m.meet_time_s();
  c.off_model = m.off_model();
  const bool rdv = common::is_rendezvous(c.action);
  if (rdv && (!std::isfinite(m.x()) || !std::isfinite(m.y()) || !std::isfinite(m.meet_time_s())))
    throw InputError("rendezvous command with non-finite x, y or meet_time_s");
  if (rdv && m.rendezvous_node().empty()) throw InputError("rendezvous command without a rendezvous node");
  if (rdv && m.plan_id() == 0) throw InputError("rendezvous command without a plan_id");
  return c;
}

nlohmann::json outcome_payload(const uav::MissionResult& r) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& n : r.nodes)
    nodes.push_back({{"k", n.k}, {"time_s", n.t_s}, {"energy_j", n.energy_j}, {"action", uav::to_string(n.action)},
                     {"rendezvous_node", n.rendezvous_node}});
  nlohmann::json j = {{"outcome", r.outcome},
          {"total_time_s", r.total_time_s},
          {"distance_m", r.distance_m},
          {"final_energy_j", r.energy_j},
          {"rendezvous_count", r.rendezvous_count},
          {"legs_flown", r.legs_flown},
          {"final_k", r.final_k},
          {"final_x", r.xy.x},
          {"final_y", r.xy.y},
          {"nodes", nodes}};
  if (!r.reason.empty()) j["reason"] = r.reason;
  return j;
}

nlohmann::json checkpoint_json(const uav::Command& c, std::uint64_t plan_id) {
  return {{"request_id", c.request_id}, {"k", c.k}, {"action", static_cast<int>(c.action)},
          {"x", c.rendezvous_xy.x}, {"y", c.rendezvous_xy.y}, {"node", c.rendezvous_node},
          {"meet_time_s", c.meet_time_s}, {"off_model", c.off_model}, {"plan_id", plan_id}};
}

std::pair<uav::Command, std::uint64_t> command_from_checkpoint(const nlohmann::json& j) {
  uav::Command c;
  c.request_id = j.at("request_id").get<std::uint64_t>();
  c.k = j.at("k").get<int>();
  const int a = j.at("action").get<int>();
  const auto action = common::action_from_index(a);
  if (!action) throw InputError("checkpoint: unknown action " + std::to_string(a));
  c.action = *action;
  c.rendezvous_xy = {j.at("x").get<double>(), j.at("y").get<double>()};
  c.rendezvous_node = j.at("node").get<std::string>();
  c.meet_time_s = j.at("meet_time_s").get<double>();
  c.off_model = j.at("off_model").get<bool>();
  return {c, j.at("plan_id").get<std::uint64_t>()};
}

nlohmann::json charger_arrival_json(std::uint64_t plan_id, double t_s) { return {{"plan_id", plan_id}, {"t_s", t_s}}; }

std::optional<double> charger_arrival_for(const nlohmann::json& arrivals, std::uint64_t plan_id) {
  for (const auto& a : arrivals)
    if (a.at("plan_id").get<std::uint64_t>() == plan_id) return a.at("t_s").get<double>();
  return std::nullopt;
}

// ---- PX4

namespace {
constexpr std::uint8_t kPoseFrameNed = 1;      // VehicleOdometry POSE_FRAME_NED
constexpr std::uint8_t kVelocityFrameNed = 1;  // VehicleOdometry VELOCITY_FRAME_NED
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
}  // namespace

px4m::VehicleCommand_ to_msg(const uav::Px4CommandOut& c, std::uint64_t timestamp_us, std::uint8_t system_id) {
  px4m::VehicleCommand_ m;
  m.timestamp(timestamp_us);
  m.param1(c.param1);
  m.param2(c.param2);
  m.param3(0.0f);
  m.param4(0.0f);
  m.param5(0.0);
  m.param6(0.0);
  m.param7(0.0f);
  m.command(c.command);
  m.target_system(system_id);
  m.target_component(1);
  m.source_system(system_id);
  m.source_component(1);
  m.confirmation(0);
  m.from_external(true);
  return m;
}

px4m::TrajectorySetpoint_ to_msg(const uav::Px4Setpoint& s, std::uint64_t timestamp_us) {
  px4m::TrajectorySetpoint_ m;
  m.timestamp(timestamp_us);
  m.position({static_cast<float>(s.position.north), static_cast<float>(s.position.east),
              static_cast<float>(s.position.down)});
  if (s.velocity)
    m.velocity({static_cast<float>(s.velocity->north), static_cast<float>(s.velocity->east),
                static_cast<float>(s.velocity->down)});
  else
    m.velocity({kNaN, kNaN, kNaN});
  m.acceleration({kNaN, kNaN, kNaN});
  m.jerk({kNaN, kNaN, kNaN});
  m.yaw(kNaN);  // not controlled: PX4 keeps its heading
  m.yawspeed(kNaN);
  return m;
}

px4m::OffboardControlMode_ offboard_mode_msg(std::uint64_t timestamp_us) {
  px4m::OffboardControlMode_ m;
  m.timestamp(timestamp_us);
  m.position(true);
  m.velocity(true);
  m.acceleration(false);
  m.attitude(false);
  m.body_rate(false);
  m.thrust_and_torque(false);
  m.direct_actuator(false);
  return m;
}

uav::Px4Odometry from_msg(const px4m::VehicleOdometry_& m) {
  if (m.pose_frame() != kPoseFrameNed)
    throw InputError("vehicle_odometry: pose_frame " + std::to_string(m.pose_frame()) + " is not NED (1)");
  const auto& p = m.position();
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    throw InputError("vehicle_odometry: position is not finite (no position estimate)");
  uav::Px4Odometry o;
  o.position = {p[0], p[1], p[2]};
  const auto& v = m.velocity();
  if (m.velocity_frame() == kVelocityFrameNed && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))
    o.velocity = {v[0], v[1], v[2]};
  return o;
}

uav::Px4Battery from_msg(const px4m::BatteryStatus_& m) {
  const double r = m.remaining();
  if (!std::isfinite(r) || (r != -1.0 && (r < 0.0 || r > 1.0)))
    throw InputError("battery_status: remaining " + std::to_string(r) + " is neither in [0, 1] nor -1 (unknown)");
  return {r, m.warning()};
}

uav::Px4Status from_msg(const px4m::VehicleStatus_& m) {
  if (m.arming_state() != uav::px4::kArmingArmed && m.arming_state() != uav::px4::kArmingDisarmed)
    throw InputError("vehicle_status: arming_state " + std::to_string(m.arming_state()) + " is neither 1 nor 2");
  return {m.arming_state(), m.nav_state(), m.failsafe()};
}

uav::Px4Ack from_msg(const px4m::VehicleCommandAck_& m) { return {m.command(), m.result()}; }

}  // namespace rdv::uav_node
