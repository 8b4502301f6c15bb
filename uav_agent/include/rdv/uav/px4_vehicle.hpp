#pragma once

// The PX4 bridge's state machine (no DDS): a VehicleInterface that flies a PX4 autopilot in
// offboard mode over a small abstract link (docs/px4.md). The link sends PX4's vehicle_command,
// offboard_control_mode and trajectory_setpoint and feeds back vehicle_odometry,
// battery_status, vehicle_status and vehicle_command_ack (rdv_uav_agent's Px4Bridge does it over
// PX4's uXRCE-DDS topics; the unit tests with a fake link). A clock gives wall time (the link's
// timeouts), sim time (the mission's: wall time since the mission's origin times its time
// scale) and posts callbacks onto the executor's thread.
//
//   fly_to     airborne in offboard: the leg at once; otherwise the handshake: setpoints streamed
//              for `warmup_s`, VEHICLE_CMD_DO_SET_MODE (offboard), VEHICLE_CMD_COMPONENT_ARM_DISARM
//              (arm), each acknowledged (retried every `ack_timeout_s`, at most `command_tries`),
//              then the climb to the flight altitude; the leg streams position setpoints along
//              the line at the commanded speed with a velocity feed-forward, and ends when the
//              last setpoint is the target and the vehicle is within `acceptance_radius_m`.
//   wait_until VEHICLE_CMD_NAV_LAND (acknowledged), landed once PX4 disarms; on the ground until
//              the sim time.
//   recharge   on the ground for the duration, then the energy of the next battery_status (a real
//              battery is not charged by waiting: docs/px4.md, "Recharge").
//
// Setpoints are streamed at every tick() (the node ticks at >= 10 Hz) from construction on,
// also on the ground, so PX4's "offboard signal" is always there. What cannot go on becomes a
// fault (on_fault, once; then nothing more is flown, no `done` is called, nothing is streamed):
//   px4_stream_lost       no vehicle_odometry / battery_status / vehicle_status for `stream_timeout_s`
//                         (before the first of each after activate(): `ready_timeout_s`)
//   px4_command_rejected  an ack whose result is not accepted (temporarily rejected: retried)
//   px4_command_timeout   no ack after `command_tries` tries
//   px4_failsafe          PX4 left offboard (another nav_state, the failsafe flag, disarmed) while
//                         the bridge flies it
//   px4_stalled           a climb, leg or landing far past its expected time
//
// Restart: every manoeuvre done is reported as a Px4Step (on_step, journaled by the node);
// replay(steps) makes the same calls of a restarted executor complete at once with the recorded
// results, and the first call past them flies live from where the vehicle is.

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/geometry.hpp"
#include "rdv/uav/vehicle_interface.hpp"

namespace rdv::uav {

/// A point in PX4's local frame: north, east, down [m].
struct Ned {
  double north = 0.0;
  double east = 0.0;
  double down = 0.0;
};

/// Scenario metres <-> PX4's local NED frame: scenario x is east, y is north; `origin` (scenario
/// metres) is NED (0, 0), where PX4's local frame starts (the vehicle's position at boot); `scale`
/// NED metres per scenario metre (speeds scale alike); flight at `altitude_m` above the origin.
struct Px4Frame {
  common::Vec2 origin;
  double scale = 1.0;
  double altitude_m = 20.0;
  Ned to_ned(const common::Vec2& p, double altitude) const {
    return {(p.y - origin.y) * scale, (p.x - origin.x) * scale, -altitude};
  }
  common::Vec2 to_scenario(const Ned& n) const { return {origin.x + n.east / scale, origin.y + n.north / scale}; }
};

/// PX4's numbers the bridge uses (PX4 v1.15 msg/*.msg).
namespace px4 {
inline constexpr std::uint32_t kCmdNavLand = 21;
inline constexpr std::uint32_t kCmdDoSetMode = 176;
inline constexpr std::uint32_t kCmdArmDisarm = 400;
inline constexpr std::uint8_t kResultAccepted = 0;
inline constexpr std::uint8_t kResultTemporarilyRejected = 1;
inline constexpr std::uint8_t kResultInProgress = 5;
inline constexpr std::uint8_t kArmingDisarmed = 1;
inline constexpr std::uint8_t kArmingArmed = 2;
inline constexpr std::uint8_t kNavOffboard = 14;
inline constexpr std::uint8_t kNavAutoLoiter = 4;
inline constexpr std::uint8_t kNavAutoLand = 18;
/// DO_SET_MODE offboard: param1 1 (MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), param2 6 (PX4 custom main mode offboard).
inline constexpr float kModeCustom = 1.0f;
inline constexpr float kCustomMainModeOffboard = 6.0f;
const char* command_name(std::uint32_t command);
const char* result_name(std::uint8_t result);
const char* nav_state_name(std::uint8_t nav_state);
}  // namespace px4

/// From PX4 (already checked by the link's conversions: finite, in PX4's frames).
struct Px4Odometry {
  Ned position;
  Ned velocity;
};
struct Px4Battery {
  double remaining = -1.0;  ///< 1 .. 0; -1 unknown
  std::uint8_t warning = 0;
};
struct Px4Status {
  std::uint8_t arming_state = px4::kArmingDisarmed;
  std::uint8_t nav_state = 0;
  bool failsafe = false;
};
struct Px4Ack {
  std::uint32_t command = 0;
  std::uint8_t result = 0;
};
/// To PX4.
struct Px4CommandOut {
  std::uint32_t command = 0;
  float param1 = 0.0f;
  float param2 = 0.0f;
};
struct Px4Setpoint {
  Ned position;
  std::optional<Ned> velocity;  ///< feed-forward; none: NaN (not controlled)
};

class Px4Link {
 public:
  virtual ~Px4Link() = default;
  virtual void send_command(const Px4CommandOut& c) = 0;
  /// offboard_control_mode with position (and velocity) control.
  virtual void send_offboard_mode() = 0;
  virtual void send_setpoint(const Px4Setpoint& s) = 0;
};

class Px4Clock {
 public:
  virtual ~Px4Clock() = default;
  virtual double wall_s() const = 0;                ///< monotonic [s]
  virtual double sim_s() const = 0;                 ///< the mission's sim time now
  virtual void post(std::function<void()> fn) = 0;  ///< runs fn soon on the executor's thread
};

struct Px4Config {
  Px4Frame frame;
  double capacity_j = 0.0;           ///< usable battery energy: remaining 1 is this much
  double acceptance_radius_m = 3.0;  ///< NED metres, horizontal
  double altitude_tolerance_m = 1.0;
  double warmup_s = 1.1;          ///< [wall s] setpoints streamed before the switch to offboard (PX4: > 1 s)
  double stream_timeout_s = 1.0;  ///< [wall s] a telemetry topic silent this long is lost
  double ready_timeout_s = 10.0;  ///< [wall s] from activate(): every telemetry topic has come (DDS discovery: 0.2-3 s)
  double ack_timeout_s = 0.5;     ///< [wall s] per command try
  int command_tries = 5;
  double full_fraction = 0.95;  ///< below this after a recharge: a warning (the battery was not charged)
};

/// A manoeuvre the bridge finished (the node journals it for a restart): "start" (the state at
/// the mission's start), "fly", "wait", "recharge"; the state it ended in.
struct Px4Step {
  std::string kind;
  double t_s = 0.0;
  double energy_j = 0.0;
  common::Vec2 xy;
  double distance_m = 0.0;
  double leg_energy_j = 0.0;
  bool depleted = false;
};
nlohmann::json to_json(const Px4Step& s);
Px4Step px4_step_from_json(const nlohmann::json& j);  ///< throws InputError on a bad record

struct Px4Fault {
  std::string kind;  ///< px4_stream_lost, px4_command_rejected, px4_command_timeout, px4_failsafe, px4_stalled
  std::string text;
};

class Px4Vehicle final : public VehicleInterface {
 public:
  enum class Stage {
    kIdle,      ///< no manoeuvre (hovering or on the ground)
    kWarmup,    ///< streaming setpoints before the switch to offboard
    kSetMode,   ///< DO_SET_MODE offboard sent, waiting for its ack
    kArm,       ///< ARM sent, waiting for its ack
    kClimb,     ///< to the flight altitude
    kLeg,       ///< flying a leg
    kLand,      ///< NAV_LAND sent, waiting for its ack
    kDescend,   ///< landing, until PX4 disarms
    kOnGround,  ///< landed, until the wait's sim time
    kRecharge,  ///< landed, until the recharge's end and a fresh battery_status
    kFaulted,
  };
  struct Callbacks {
    std::function<void(const Px4Fault&)> on_fault;
    std::function<void(const Px4Step&)> on_step;
    std::function<void(const std::string&)> on_info;  ///< progress lines (handshake times, warnings)
  };

  Px4Vehicle(Px4Config cfg, Px4Link& link, Px4Clock& clock, Callbacks cb);

  /// Steps recorded before a restart: the executor's calls complete with them, in order.
  void replay(std::vector<Px4Step> steps);
  /// The mission runs: the telemetry is watched from now on; `on_ready` runs once odometry,
  /// battery and status have all arrived (at once if they have), then the start state is a step.
  void activate(std::function<void()> on_ready);
  /// Streams the setpoint and checks the bounds; call at the setpoint rate.
  void tick();
  void on_odometry(const Px4Odometry& o);
  void on_battery(const Px4Battery& b);
  void on_status(const Px4Status& s);
  void on_ack(const Px4Ack& a);

  double sim_time_s() const override;
  double energy_j() const override;
  common::Vec2 position() const override;
  void fly_to(const common::Vec2& target, double speed_mps, std::function<void(const FlightResult&)> done) override;
  void wait_until(double t_s, std::function<void()> done) override;
  void recharge(double duration_s, std::function<void()> done) override;

  /// The mission is over: in the air, land where it is (VEHICLE_CMD_NAV_LAND, acknowledged; PX4
  /// lands on its own from there, so it does even when the agent exits before touch-down). No
  /// step is recorded and nothing is called back; a fault of the landing is reported as any other.
  void land_at_end();

  Stage stage() const { return stage_; }
  bool faulted() const { return stage_ == Stage::kFaulted; }
  bool replaying() const { return replay_state_.has_value(); }
  /// The last handshake: warm-up start -> offboard accepted -> armed [wall s] (NaN before one).
  double last_offboard_s() const { return offboard_s_; }
  double last_armed_s() const { return armed_s_; }
  std::uint64_t setpoints_sent() const { return setpoints_; }

 private:
  bool airborne() const;
  void advance();
  void fault(const std::string& kind, const std::string& text);
  void command(std::uint32_t cmd, float p1, float p2, Stage waiting);
  void accepted(std::uint32_t cmd);
  void start_handshake();
  void start_leg();
  void finish_leg(bool depleted);
  void step_done(Px4Step s);
  void check_stream(double now);
  void check_offboard(const Px4Status& s);
  bool next_replayed(const char* kind, Px4Step& out);
  /// Posts `fn` (a manoeuvre's `done`); it does not run once the vehicle has faulted.
  void post_done(std::function<void()> fn);
  Px4Step state_step(const char* kind) const;

  Px4Config cfg_;
  Px4Link& link_;
  Px4Clock& clock_;
  Callbacks cb_;
  Stage stage_ = Stage::kIdle;
  std::uint64_t generation_ = 0;  ///< +1 at a fault: callbacks posted before do not run
  bool active_ = false;
  std::function<void()> on_ready_;
  double active_since_ = 0.0;
  // Telemetry.
  std::optional<Px4Odometry> odom_;
  std::optional<Px4Battery> battery_;
  std::optional<Px4Status> status_;
  double odom_wall_ = 0.0, battery_wall_ = 0.0, status_wall_ = 0.0;
  double energy_ = 0.0;
  bool telemetry_seen_ = false;
  // Streaming.
  double stream_since_ = -1.0;  ///< wall time of the first setpoint of the current stream
  std::uint64_t setpoints_ = 0;
  bool stream_warm_ = false;
  Ned hold_;  ///< where the vehicle holds when no leg is flown
  bool hold_set_ = false;
  // The command awaiting its ack.
  std::uint32_t pending_cmd_ = 0;
  float pending_p1_ = 0.0f, pending_p2_ = 0.0f;
  int tries_ = 0;
  double sent_wall_ = 0.0;
  // Offboard as PX4 reports it: switched (ack), then seen in vehicle_status.
  bool offboard_accepted_ = false;
  bool offboard_seen_ = false;
  bool arm_accepted_ = false;
  bool armed_seen_ = false;  ///< armed in a vehicle_status after the arm's ack
  double offboard_ack_wall_ = 0.0;
  double handshake_wall_ = 0.0;
  double offboard_s_ = -1.0, armed_s_ = -1.0;
  // The manoeuvre under way.
  common::Vec2 target_;
  double speed_mps_ = 0.0;
  Ned leg_from_, leg_to_;
  double leg_t0_ = 0.0, leg_length_ = 0.0, leg_energy0_ = 0.0, leg_distance_ = 0.0;
  double deadline_s_ = 0.0;  ///< sim time bound of a climb, leg or landing
  std::optional<Ned> last_leg_pos_;
  double wait_t_ = 0.0;
  double recharge_end_ = 0.0;
  double recharge_mark_wall_ = -1.0;  ///< wall time the recharge's end was reached (a fresher battery_status ends it)
  std::function<void(const FlightResult&)> fly_done_;
  std::function<void()> done_;
  // Restart.
  std::deque<Px4Step> replay_;
  std::optional<Px4Step> replay_state_;  ///< what the executor sees while its calls are replayed
};

const char* to_string(Px4Vehicle::Stage s);

}  // namespace rdv::uav
