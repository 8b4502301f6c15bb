#include "rdv/uav/px4_vehicle.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::uav {

namespace px4 {

const char* command_name(std::uint32_t command) {
  switch (command) {
    case kCmdNavLand:
      return "VEHICLE_CMD_NAV_LAND";
    case kCmdDoSetMode:
      return "VEHICLE_CMD_DO_SET_MODE";
    case kCmdArmDisarm:
      return "VEHICLE_CMD_COMPONENT_ARM_DISARM";
  }
  return "VEHICLE_CMD_?";
}

const char* result_name(std::uint8_t result) {
  switch (result) {
    case 0:
      return "accepted";
    case 1:
      return "temporarily rejected";
    case 2:
      return "denied";
    case 3:
      return "unsupported";
    case 4:
      return "failed";
    case 5:
      return "in progress";
    case 6:
      return "cancelled";
  }
  return "unknown result";
}

const char* nav_state_name(std::uint8_t nav_state) {
  switch (nav_state) {
    case 0:
      return "manual";
    case 1:
      return "altitude control";
    case 2:
      return "position control";
    case 3:
      return "mission";
    case kNavAutoLoiter:
      return "hold";
    case 5:
      return "return";
    case 12:
      return "descend";
    case 13:
      return "termination";
    case kNavOffboard:
      return "offboard";
    case 17:
      return "takeoff";
    case kNavAutoLand:
      return "land";
  }
  return "other";
}

}  // namespace px4

const char* to_string(Px4Vehicle::Stage s) {
  using S = Px4Vehicle::Stage;
  switch (s) {
    case S::kIdle:
      return "idle";
    case S::kWarmup:
      return "warmup";
    case S::kSetMode:
      return "set_mode";
    case S::kArm:
      return "arm";
    case S::kClimb:
      return "climb";
    case S::kLeg:
      return "leg";
    case S::kLand:
      return "land";
    case S::kDescend:
      return "descend";
    case S::kOnGround:
      return "on_ground";
    case S::kRecharge:
      return "recharge";
    case S::kFaulted:
      return "faulted";
  }
  return "unknown";
}

nlohmann::json to_json(const Px4Step& s) {
  return {{"kind", s.kind},
          {"t_s", s.t_s},
          {"energy_j", s.energy_j},
          {"x", s.xy.x},
          {"y", s.xy.y},
          {"distance_m", s.distance_m},
          {"leg_energy_j", s.leg_energy_j},
          {"depleted", s.depleted}};
}

Px4Step px4_step_from_json(const nlohmann::json& j) {
  Px4Step s;
  try {
    s.kind = j.at("kind").get<std::string>();
    s.t_s = j.at("t_s").get<double>();
    s.energy_j = j.at("energy_j").get<double>();
    s.xy = {j.at("x").get<double>(), j.at("y").get<double>()};
    s.distance_m = j.at("distance_m").get<double>();
    s.leg_energy_j = j.at("leg_energy_j").get<double>();
    s.depleted = j.at("depleted").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("PX4 bridge checkpoint: bad step record: ") + e.what());
  }
  if (s.kind != "start" && s.kind != "fly" && s.kind != "wait" && s.kind != "recharge")
    throw InputError("PX4 bridge checkpoint: unknown step \"" + s.kind + "\"");
  return s;
}

namespace {

double horizontal(const Ned& a, const Ned& b) { return std::hypot(a.north - b.north, a.east - b.east); }

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

}  // namespace

Px4Vehicle::Px4Vehicle(Px4Config cfg, Px4Link& link, Px4Clock& clock, Callbacks cb)
    : cfg_(std::move(cfg)), link_(link), clock_(clock), cb_(std::move(cb)) {
  if (!(cfg_.capacity_j > 0.0) || !std::isfinite(cfg_.capacity_j))
    throw InputError("PX4 bridge: battery capacity must be > 0 J");
  if (!(cfg_.frame.scale > 0.0) || !std::isfinite(cfg_.frame.scale))
    throw InputError("PX4 bridge: frame scale must be > 0");
  if (!(cfg_.frame.altitude_m >= 2.0 * cfg_.altitude_tolerance_m))
    throw InputError("PX4 bridge: the flight altitude must be at least twice the altitude tolerance");
  if (!(cfg_.acceptance_radius_m > 0.0)) throw InputError("PX4 bridge: acceptance radius must be > 0 m");
  if (!(cfg_.stream_timeout_s > 0.0) || !(cfg_.ack_timeout_s > 0.0) || !(cfg_.ready_timeout_s > 0.0) ||
      !(cfg_.warmup_s >= 0.0) || cfg_.command_tries < 1)
    throw InputError("PX4 bridge: timeouts must be > 0 and command tries >= 1");
}

void Px4Vehicle::replay(std::vector<Px4Step> steps) {
  if (steps.empty()) return;
  if (steps.front().kind != "start") throw InputError("PX4 bridge checkpoint: the first step is not \"start\"");
  replay_state_ = steps.front();
  replay_.assign(steps.begin() + 1, steps.end());
}

void Px4Vehicle::activate(std::function<void()> on_ready) {
  active_ = true;
  active_since_ = clock_.wall_s();
  on_ready_ = std::move(on_ready);
  advance();
}

bool Px4Vehicle::airborne() const {
  return status_ && status_->arming_state == px4::kArmingArmed && odom_ &&
         -odom_->position.down > cfg_.altitude_tolerance_m;
}

double Px4Vehicle::sim_time_s() const { return replay_state_ ? replay_state_->t_s : clock_.sim_s(); }
double Px4Vehicle::energy_j() const { return replay_state_ ? replay_state_->energy_j : energy_; }
common::Vec2 Px4Vehicle::position() const {
  if (replay_state_) return replay_state_->xy;
  return odom_ ? cfg_.frame.to_scenario(odom_->position) : cfg_.frame.origin;
}

Px4Step Px4Vehicle::state_step(const char* kind) const {
  Px4Step s;
  s.kind = kind;
  s.t_s = sim_time_s();
  s.energy_j = energy_j();
  s.xy = position();
  return s;
}

void Px4Vehicle::step_done(Px4Step s) {
  if (cb_.on_step) cb_.on_step(s);
}

bool Px4Vehicle::next_replayed(const char* kind, Px4Step& out) {
  if (replay_.empty()) {
    replay_state_.reset();  // live from here on
    return false;
  }
  out = replay_.front();
  if (out.kind != kind)
    throw InputError(std::string("PX4 bridge checkpoint: the executor replays a \"") + kind +
                     "\" where the journal has \"" + out.kind + "\"");
  replay_.pop_front();
  replay_state_ = out;
  return true;
}

void Px4Vehicle::fault(const std::string& kind, const std::string& text) {
  if (stage_ == Stage::kFaulted) return;
  stage_ = Stage::kFaulted;
  ++generation_;  // a `done` posted but not yet run is not called either
  pending_cmd_ = 0;
  fly_done_ = nullptr;
  done_ = nullptr;
  on_ready_ = nullptr;
  if (cb_.on_fault) cb_.on_fault({kind, text});
}

void Px4Vehicle::command(std::uint32_t cmd, float p1, float p2, Stage waiting) {
  pending_cmd_ = cmd;
  pending_p1_ = p1;
  pending_p2_ = p2;
  tries_ = 1;
  sent_wall_ = clock_.wall_s();
  stage_ = waiting;
  link_.send_command({cmd, p1, p2});
}

void Px4Vehicle::tick() {
  if (stage_ == Stage::kFaulted) return;
  const double now = clock_.wall_s();
  if (odom_) {
    Px4Setpoint sp;
    if (stage_ == Stage::kLeg) {
      const double v = speed_mps_ * cfg_.frame.scale;
      const double s = std::min(leg_length_, std::max(0.0, v * (clock_.sim_s() - leg_t0_)));
      const double f = leg_length_ > 0.0 ? s / leg_length_ : 1.0;
      sp.position = {leg_from_.north + f * (leg_to_.north - leg_from_.north),
                     leg_from_.east + f * (leg_to_.east - leg_from_.east), leg_to_.down};
      if (s < leg_length_ && leg_length_ > 0.0)
        sp.velocity = Ned{v * (leg_to_.north - leg_from_.north) / leg_length_,
                          v * (leg_to_.east - leg_from_.east) / leg_length_, 0.0};
      else
        sp.velocity = Ned{};
    } else if (hold_set_) {
      sp.position = hold_;
    } else {
      sp.position = odom_->position;  // on the ground (or not flown yet): where it is
    }
    link_.send_offboard_mode();
    link_.send_setpoint(sp);
    ++setpoints_;
    if (stream_since_ < 0.0) stream_since_ = now;
    if (!stream_warm_ && now - stream_since_ >= cfg_.warmup_s) {
      stream_warm_ = true;
      if (cb_.on_info)
        cb_.on_info("px4: setpoint stream warm (" + seconds(cfg_.warmup_s) +
                    " of setpoints): offboard can be switched to");
    }
  }
  if (active_) check_stream(now);
  if (stage_ == Stage::kFaulted) return;
  if (pending_cmd_ != 0 && now - sent_wall_ >= cfg_.ack_timeout_s) {
    if (tries_ >= cfg_.command_tries) {
      fault("px4_command_timeout", std::string("no VehicleCommandAck for ") + px4::command_name(pending_cmd_) + " (" +
                                       std::to_string(pending_cmd_) + ") after " + std::to_string(tries_) +
                                       " tries of " + seconds(cfg_.ack_timeout_s) + " each");
      return;
    }
    ++tries_;
    sent_wall_ = now;
    link_.send_command({pending_cmd_, pending_p1_, pending_p2_});
  }
  advance();
}

void Px4Vehicle::check_stream(double now) {
  auto lost = [&](double last, const char* topic) {
    // Before a topic's first sample since activate(): the ready bound (DDS discovery of a restarted
    // bridge takes seconds), then the stream bound.
    const bool seen = last > active_since_;
    const double bound = seen ? cfg_.stream_timeout_s : cfg_.ready_timeout_s;
    if (now - (seen ? last : active_since_) <= bound) return false;
    fault("px4_stream_lost",
          std::string("no ") + topic + " from PX4 for " + seconds(bound) + " (stage " + to_string(stage_) + ")");
    return true;
  };
  if (lost(odom_ ? odom_wall_ : 0.0, "vehicle_odometry")) return;
  if (lost(battery_ ? battery_wall_ : 0.0, "battery_status")) return;
  lost(status_ ? status_wall_ : 0.0, "vehicle_status");
}

void Px4Vehicle::on_odometry(const Px4Odometry& o) {
  if (stage_ == Stage::kFaulted) return;
  if (stage_ == Stage::kLeg && last_leg_pos_) leg_distance_ += horizontal(*last_leg_pos_, o.position);
  if (stage_ == Stage::kLeg) last_leg_pos_ = o.position;
  odom_ = o;
  odom_wall_ = clock_.wall_s();
  advance();
}

void Px4Vehicle::on_battery(const Px4Battery& b) {
  if (stage_ == Stage::kFaulted) return;
  battery_ = b;
  battery_wall_ = clock_.wall_s();
  if (b.remaining >= 0.0 && b.remaining <= 1.0) energy_ = b.remaining * cfg_.capacity_j;
  advance();
}

void Px4Vehicle::on_status(const Px4Status& s) {
  if (stage_ == Stage::kFaulted) return;
  status_ = s;
  status_wall_ = clock_.wall_s();
  check_offboard(s);
  advance();
}

void Px4Vehicle::check_offboard(const Px4Status& s) {
  if (!offboard_accepted_) return;
  const bool offboard = s.nav_state == px4::kNavOffboard && !s.failsafe;
  if (!offboard_seen_) {
    if (offboard) offboard_seen_ = true;
    return;
  }
  if (!offboard) {
    fault("px4_failsafe",
          std::string("PX4 left offboard: nav_state ") + std::to_string(s.nav_state) + " (" +
              px4::nav_state_name(s.nav_state) + ")" + (s.failsafe ? ", failsafe" : "") +
              (battery_ && battery_->warning >= 2 ? ", battery warning " + std::to_string(battery_->warning) : "") +
              " (stage " + to_string(stage_) + ")");
    return;
  }
  if (!arm_accepted_) return;
  if (s.arming_state == px4::kArmingArmed) {
    armed_seen_ = true;  // a status from before the arm may still come: only a disarm after this one counts
  } else if (armed_seen_) {
    fault("px4_failsafe", std::string("PX4 disarmed in flight (stage ") + to_string(stage_) + ")");
  }
}

void Px4Vehicle::on_ack(const Px4Ack& a) {
  if (stage_ == Stage::kFaulted || pending_cmd_ == 0 || a.command != pending_cmd_) return;  // stale or another's
  const std::uint32_t cmd = pending_cmd_;
  if (a.result == px4::kResultAccepted) {
    pending_cmd_ = 0;
    accepted(cmd);
    advance();
    return;
  }
  if (a.result == px4::kResultInProgress) {
    sent_wall_ = clock_.wall_s();
    return;
  }
  if (a.result == px4::kResultTemporarilyRejected && tries_ < cfg_.command_tries) return;  // retried at the ack timeout
  fault("px4_command_rejected", std::string("PX4 rejected ") + px4::command_name(cmd) + " (" + std::to_string(cmd) +
                                    "): " + px4::result_name(a.result) + " (result " + std::to_string(a.result) +
                                    ", try " + std::to_string(tries_) + ")");
}

void Px4Vehicle::accepted(std::uint32_t cmd) {
  const double now = clock_.wall_s();
  if (cmd == px4::kCmdDoSetMode) {
    offboard_accepted_ = true;
    offboard_seen_ = false;
    offboard_ack_wall_ = now;
    offboard_s_ = now - handshake_wall_;
    arm_accepted_ = armed_seen_ = false;
    command(px4::kCmdArmDisarm, 1.0f, 0.0f, Stage::kArm);
    return;
  }
  if (cmd == px4::kCmdArmDisarm) {
    armed_s_ = now - handshake_wall_;
    arm_accepted_ = true;
    armed_seen_ = status_ && status_->arming_state == px4::kArmingArmed && offboard_seen_;
    char buf[160];
    std::snprintf(buf, sizeof buf, "px4: offboard after %.1f ms, armed after %.1f ms (%d setpoints streamed before)",
                  1e3 * offboard_s_, 1e3 * armed_s_, static_cast<int>(setpoints_));
    if (cb_.on_info) cb_.on_info(buf);
    stage_ = Stage::kClimb;
    hold_.down = -cfg_.frame.altitude_m;
    deadline_s_ = clock_.sim_s() + cfg_.frame.altitude_m / 0.3 + 120.0;
    return;
  }
  if (cmd == px4::kCmdNavLand) {
    stage_ = Stage::kDescend;
    deadline_s_ = clock_.sim_s() + cfg_.frame.altitude_m / 0.3 + 120.0;
  }
}

void Px4Vehicle::start_handshake() {
  handshake_wall_ = clock_.wall_s();
  const bool up = airborne();
  hold_ = odom_ ? Ned{odom_->position.north, odom_->position.east, up ? -cfg_.frame.altitude_m : odom_->position.down}
                : Ned{0.0, 0.0, 0.0};
  hold_set_ = true;
  offboard_accepted_ = offboard_seen_ = arm_accepted_ = armed_seen_ = false;
  stage_ = Stage::kWarmup;
}

void Px4Vehicle::start_leg() {
  leg_from_ = {odom_->position.north, odom_->position.east, -cfg_.frame.altitude_m};
  leg_to_ = cfg_.frame.to_ned(target_, cfg_.frame.altitude_m);
  leg_length_ = horizontal(leg_from_, leg_to_);
  leg_t0_ = clock_.sim_s();
  leg_energy0_ = energy_;
  leg_distance_ = 0.0;
  last_leg_pos_ = odom_->position;
  const double v = speed_mps_ * cfg_.frame.scale;
  deadline_s_ = leg_t0_ + 2.0 * leg_length_ / v + 120.0;
  stage_ = Stage::kLeg;
}

void Px4Vehicle::finish_leg(bool depleted) {
  FlightResult r;
  r.depleted = depleted;
  r.end_time_s = clock_.sim_s();
  r.energy_j = depleted ? 0.0 : energy_;
  r.distance_m = leg_distance_ / cfg_.frame.scale;
  r.position = position();
  r.leg_energy_j = leg_energy0_ - energy_;
  hold_ = {odom_->position.north, odom_->position.east, -cfg_.frame.altitude_m};
  hold_set_ = !depleted;
  if (depleted)
    offboard_accepted_ = offboard_seen_ = arm_accepted_ = armed_seen_ = false;  // it is down: no failsafe to watch
  last_leg_pos_.reset();
  stage_ = Stage::kIdle;
  step_done({"fly", r.end_time_s, r.energy_j, r.position, r.distance_m, r.leg_energy_j, r.depleted});
  auto done = std::move(fly_done_);
  fly_done_ = nullptr;
  post_done([done = std::move(done), r] {
    if (done) done(r);
  });
}

void Px4Vehicle::post_done(std::function<void()> fn) {
  clock_.post([this, fn = std::move(fn), generation = generation_] {
    if (generation == generation_ && stage_ != Stage::kFaulted) fn();
  });
}

void Px4Vehicle::advance() {
  if (stage_ == Stage::kFaulted) return;
  const double now = clock_.wall_s();
  if (!telemetry_seen_ && odom_ && battery_ && status_) {
    telemetry_seen_ = true;
    if (cb_.on_info) cb_.on_info("px4: telemetry from PX4 (vehicle_odometry, battery_status, vehicle_status)");
  }
  if (on_ready_ && odom_ && battery_ && status_) {
    auto ready = std::move(on_ready_);
    on_ready_ = nullptr;
    if (!replay_state_) step_done(state_step("start"));
    ready();
    if (stage_ == Stage::kFaulted) return;
  }
  if (offboard_accepted_ && !offboard_seen_ && now - offboard_ack_wall_ > cfg_.stream_timeout_s) {
    fault("px4_failsafe",
          "PX4 accepted offboard but its vehicle_status has not shown offboard for " + seconds(cfg_.stream_timeout_s));
    return;
  }
  const double t = clock_.sim_s();
  switch (stage_) {
    case Stage::kWarmup:
      if (stream_since_ >= 0.0 && now - stream_since_ >= cfg_.warmup_s)
        command(px4::kCmdDoSetMode, px4::kModeCustom, px4::kCustomMainModeOffboard, Stage::kSetMode);
      return;
    case Stage::kClimb:
      if (std::abs(odom_->position.down + cfg_.frame.altitude_m) <= cfg_.altitude_tolerance_m) {
        start_leg();
        advance();
      } else if (t > deadline_s_) {
        fault("px4_stalled", "the climb to " + std::to_string(cfg_.frame.altitude_m) + " m did not end in time");
      }
      return;
    case Stage::kLeg: {
      if (battery_ && battery_->remaining >= 0.0 && energy_ <= 0.0) {
        finish_leg(true);
        return;
      }
      const double v = speed_mps_ * cfg_.frame.scale;
      const bool carrot_done = v * (t - leg_t0_) >= leg_length_;
      if (carrot_done && horizontal(odom_->position, leg_to_) <= cfg_.acceptance_radius_m) {
        finish_leg(false);
      } else if (t > deadline_s_) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "the leg of %.0f m at %.2f m/s did not end within %.0f s (%.0f m from the target)", leg_length_,
                      v, deadline_s_ - leg_t0_, horizontal(odom_->position, leg_to_));
        fault("px4_stalled", buf);
      }
      return;
    }
    case Stage::kDescend:
      if (status_ && status_->arming_state == px4::kArmingDisarmed) {
        hold_set_ = false;
        stage_ = Stage::kOnGround;
        advance();
      } else if (t > deadline_s_) {
        fault("px4_stalled", "the landing did not end in time (PX4 did not disarm)");
      }
      return;
    case Stage::kOnGround:
      if (t >= wait_t_) {
        stage_ = Stage::kIdle;
        step_done(state_step("wait"));
        auto done = std::move(done_);
        done_ = nullptr;
        post_done([done = std::move(done)] {
          if (done) done();
        });
      }
      return;
    case Stage::kRecharge:
      if (t < recharge_end_) return;
      if (recharge_mark_wall_ < 0.0) recharge_mark_wall_ = now;
      if (battery_wall_ > recharge_mark_wall_) {
        if (energy_ < cfg_.full_fraction * cfg_.capacity_j && cb_.on_info) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "px4: battery at %.1f %% after the recharge (a real battery is not charged by waiting)",
                        100.0 * energy_ / cfg_.capacity_j);
          cb_.on_info(buf);
        }
        stage_ = Stage::kIdle;
        step_done(state_step("recharge"));
        auto done = std::move(done_);
        done_ = nullptr;
        post_done([done = std::move(done)] {
          if (done) done();
        });
      }
      return;
    default:
      return;
  }
}

void Px4Vehicle::fly_to(const common::Vec2& target, double speed_mps, std::function<void(const FlightResult&)> done) {
  if (stage_ == Stage::kFaulted) return;
  if (!(speed_mps > 0.0) || !std::isfinite(target.x) || !std::isfinite(target.y))
    throw InputError("PX4 bridge: a leg needs a finite target and a speed > 0");
  Px4Step s;
  if (next_replayed("fly", s)) {
    const FlightResult r{s.depleted, s.t_s, s.energy_j, s.distance_m, s.xy, s.leg_energy_j};
    post_done([done = std::move(done), r] { done(r); });
    return;
  }
  if (!odom_) throw InputError("PX4 bridge: no vehicle_odometry yet");
  target_ = target;
  speed_mps_ = speed_mps;
  fly_done_ = std::move(done);
  if (airborne() && offboard_accepted_ && offboard_seen_) {
    stage_ = Stage::kClimb;  // at the altitude already: the leg starts at once
    deadline_s_ = clock_.sim_s() + cfg_.frame.altitude_m / 0.3 + 120.0;
  } else {
    start_handshake();
  }
  advance();
}

void Px4Vehicle::wait_until(double t_s, std::function<void()> done) {
  if (stage_ == Stage::kFaulted) return;
  Px4Step s;
  if (next_replayed("wait", s)) {
    post_done(std::move(done));
    return;
  }
  done_ = std::move(done);
  wait_t_ = t_s;
  if (airborne()) {
    offboard_accepted_ = offboard_seen_ = arm_accepted_ = armed_seen_ = false;  // PX4 leaves offboard to land
    command(px4::kCmdNavLand, 0.0f, 0.0f, Stage::kLand);
    return;
  }
  hold_set_ = false;
  stage_ = Stage::kOnGround;
  advance();
}

void Px4Vehicle::land_at_end() {
  if (stage_ == Stage::kFaulted || replay_state_ || !airborne()) return;
  done_ = nullptr;
  wait_t_ = std::numeric_limits<double>::infinity();  // on the ground for good
  offboard_accepted_ = offboard_seen_ = arm_accepted_ = armed_seen_ = false;
  if (cb_.on_info) cb_.on_info("px4: the mission is over: landing");
  command(px4::kCmdNavLand, 0.0f, 0.0f, Stage::kLand);
}

void Px4Vehicle::recharge(double duration_s, std::function<void()> done) {
  if (stage_ == Stage::kFaulted) return;
  Px4Step s;
  if (next_replayed("recharge", s)) {
    post_done(std::move(done));
    return;
  }
  done_ = std::move(done);
  recharge_end_ = clock_.sim_s() + duration_s;
  recharge_mark_wall_ = -1.0;
  stage_ = Stage::kRecharge;
  advance();
}

}  // namespace rdv::uav
