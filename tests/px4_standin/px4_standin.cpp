// px4_standin: a STAND-IN for PX4 (not PX4, and not evidence that PX4 works; docs/px4.md,
// "The stand-in"). It speaks PX4's uXRCE-DDS topics, types and QoS the way the Micro XRCE-DDS
// Agent puts them on DDS (uav_agent/apps/rdv_uav_agent/px4_topics.hpp, idl/px4_msgs.idl) and
// behaves as PX4's documentation says an offboard-controlled multicopter does:
//
//   * offboard: DO_SET_MODE (param2 6) is accepted only after offboard_control_mode has come for
//     >= 1 s without a gap > 0.5 s (else "temporarily rejected"); in offboard, a gap > 0.5 s of
//     wall time (PX4: COM_OF_LOSS_T) is an offboard loss: the failsafe (--failsafe hold: hold
//     position in the air, nav_state 4; land: descend and disarm, nav_state 18), with
//     vehicle_status.failsafe set until a mode is commanded again;
//   * arming through VEHICLE_CMD_COMPONENT_ARM_DISARM with acks (denied with an empty battery),
//     NAV_LAND (descend, disarm on touch-down); unknown commands: unsupported; --reject CMD acks
//     CMD "denied", --no-ack CMD never acks it (for tests);
//   * a kinematic vehicle: moves toward the last position setpoint at the setpoint's feed-forward
//     speed plus a catch-up term, at most --max-speed; climbs and descends at fixed rates;
//   * a battery drained by one of two rules (--drain):
//       power (the default): the scenario's power model at the mean weight and no wind,
//         P(|v| / scale, w_mean) (common/energy_model.hpp; hover: P(0)), every sim second
//         armed and in the air: climbs, landings, hovering and lag cost what they would;
//       model: the scenario's energy model at its mean, as the planner's policy prices a leg:
//         every scenario metre flown horizontally at the leg's feed-forward speed v costs
//         E[P(v_air, w)] / v (the mean over the weight and wind draws, PowerDistribution), and
//         nothing else costs energy (climbs, descents, hovering and the wait for a command are
//         not in the model); a leg of l metres then costs E[P] l / v whatever the wall clock did;
//     empty: the motors stop (disarm, on the ground); landed and disarmed within 10 m of a
//     road node of the scenario (where the UGV's charger can be; scenario x = east / scale, y =
//     north / scale from the tour's start, the bridge's default frame) for --recharge-s of sim
//     time (default the scenario's recharge_s): full again (a battery swap or a charge);
//   * --report-every-m D: a line "flown N m, at (n, e, d)" every D metres (the tests' event for
//     "mid-leg");
//   * its physics and timestamps run --speed-factor times faster than wall time (PX4 SITL's
//     PX4_SIM_SPEED_FACTOR); the link's timeouts (offboard loss, the mode switch's warm-up) are
//     in wall time, as a bridge can only stream at a wall-clock rate.
//
// Telemetry: vehicle_odometry at --rate Hz (wall), battery_status at --battery-rate Hz (default 10,
// at most --rate: then with every odometry, as PX4 SITL at a speed factor publishes at its sim-time
// rates), vehicle_status at 5 Hz and at every change. Progress lines on stdout ("px4_standin: ..."). SIGINT / SIGTERM:
// exit 0.

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <variant>

#include <CLI/CLI.hpp>

#include "px4_topics.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/energy_model.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/dds/participant.hpp"
#include "rdv/dds/reader.hpp"
#include "rdv/dds/writer.hpp"
#include "rdv/uav/px4_vehicle.hpp"

namespace {

namespace px4m = px4_msgs::msg::dds_;
namespace px4 = rdv::uav::px4;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Options {
  std::string scenario;
  std::uint32_t domain = 0;
  rdv::px4_dds::Px4Topics topics;
  double speed_factor = 1.0;
  double scale = 1.0;
  double max_speed = 40.0;
  double climb_rate = 3.0;
  double descent_rate = 1.5;
  std::string failsafe = "hold";
  double recharge_s = -1.0;
  double rate_hz = 50.0;
  double battery_rate_hz = 10.0;
  double low_battery_land = 0.0;
  double report_every_m = 0.0;
  std::string drain = "power";
  std::vector<int> reject;
  std::vector<int> no_ack;
};

struct Ned {
  double n = 0, e = 0, d = 0;
};

class StandIn {
 public:
  explicit StandIn(const Options& o) : o_(o), sc_(rdv::common::load_scenario(o.scenario)) {
    capacity_ = sc_.uav.battery_j;
    energy_ = capacity_;
    recharge_s_ = o.recharge_s >= 0.0 ? o.recharge_s : sc_.recharge_s;
    rdv::dds::DdsSettings s;
    s.domain_id = o.domain;
    s.participant_name = "px4_standin";
    participant_ = std::make_unique<rdv::dds::Participant>(s);
    using rdv::px4_dds::px4_topic_name;
    auto writer = [&](auto& w, auto tag) {
      using M = typename decltype(tag)::type;
      rdv::dds::WriterOptions wo;
      wo.topic_name = px4_topic_name<M>(o.topics);
      wo.qos = rdv::px4_dds::px4_out_qos();
      w = std::make_unique<rdv::dds::Writer<M>>(*participant_, wo);
    };
    writer(odom_w_, std::type_identity<px4m::VehicleOdometry_>{});
    writer(battery_w_, std::type_identity<px4m::BatteryStatus_>{});
    writer(status_w_, std::type_identity<px4m::VehicleStatus_>{});
    writer(ack_w_, std::type_identity<px4m::VehicleCommandAck_>{});
    auto reader = [&](auto& r, auto tag) {
      using M = typename decltype(tag)::type;
      rdv::dds::ReaderOptions ro;
      ro.topic_name = px4_topic_name<M>(o.topics);
      ro.qos = rdv::px4_dds::px4_in_qos();
      r = std::make_unique<rdv::dds::Reader<M>>(
          *participant_,
          [this](const M& m) {
            std::lock_guard<std::mutex> lock(mutex_);
            inbox_.push_back(m);
          },
          ro);
    };
    reader(command_r_, std::type_identity<px4m::VehicleCommand_>{});
    reader(mode_r_, std::type_identity<px4m::OffboardControlMode_>{});
    reader(setpoint_r_, std::type_identity<px4m::TrajectorySetpoint_>{});
    say("ready on domain " + std::to_string(o.domain) + ", " + odom_w_->topic_name() + ", " + battery_w_->topic_name() +
        ", " + status_w_->topic_name() + ", " + ack_w_->topic_name() + ", " + command_r_->topic_name() + ", " +
        mode_r_->topic_name() + ", " + setpoint_r_->topic_name() + "; speed factor " + fmt(o.speed_factor) +
        ", failsafe " + o.failsafe);
  }
  ~StandIn() {
    command_r_.reset();
    mode_r_.reset();
    setpoint_r_.reset();
    odom_w_.reset();
    battery_w_.reset();
    status_w_.reset();
    ack_w_.reset();
    participant_.reset();
  }

  void run() {
    const double period = 1.0 / o_.rate_hz;
    auto next = Clock::now();
    double last_battery = -1.0, last_status = -1.0;
    while (!g_stop) {
      next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
      std::this_thread::sleep_until(next);
      const double now = wall();
      const double dt = std::min(0.2, now - last_wall_) * o_.speed_factor;  // sim s (a stall is not a leap)
      last_wall_ = now;
      sim_ += dt;
      drain_inbox(now);
      physics(now, dt);
      publish_odometry();
      if (o_.battery_rate_hz >= o_.rate_hz || now - last_battery >= 1.0 / o_.battery_rate_hz) {
        publish_battery();
        last_battery = now;
      }
      if (status_dirty_ || now - last_status >= 0.2) {
        publish_status();
        last_status = now;
      }
    }
    say("stopped");
  }

 private:
  using Inbound = std::variant<px4m::VehicleCommand_, px4m::OffboardControlMode_, px4m::TrajectorySetpoint_>;

  static std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  void say(const std::string& s) const {
    std::printf("px4_standin: [t %.2f s] %s\n", sim_, s.c_str());
    std::fflush(stdout);
  }
  static double wall() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }
  std::uint64_t stamp() const { return static_cast<std::uint64_t>(sim_ * 1e6); }
  bool stream_valid(double now) const { return mode_last_ > 0.0 && now - mode_last_ <= 0.5; }
  bool airborne() const { return pos_.d < -0.1; }

  void set_nav(std::uint8_t nav, bool failsafe) {
    if (nav != nav_ || failsafe != failsafe_) status_dirty_ = true;
    nav_ = nav;
    failsafe_ = failsafe;
  }
  void set_armed(bool armed) {
    if (armed != armed_) status_dirty_ = true;
    armed_ = armed;
  }

  void drain_inbox(double now) {
    std::deque<Inbound> in;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      in.swap(inbox_);
    }
    for (const auto& m : in) {
      if (const auto* mode = std::get_if<px4m::OffboardControlMode_>(&m)) {
        (void)mode;
        if (!stream_valid(now)) {  // a new stream (first, or after a gap)
          mode_since_ = now;
          stream_count_ = 0;
          stream_max_gap_ = 0.0;
        } else {
          stream_max_gap_ = std::max(stream_max_gap_, now - mode_last_);
        }
        ++stream_count_;
        mode_last_ = now;
      } else if (const auto* sp = std::get_if<px4m::TrajectorySetpoint_>(&m)) {
        sp_ = *sp;
        has_sp_ = true;
      } else {
        command(std::get<px4m::VehicleCommand_>(m), now);
      }
    }
  }

  void ack(std::uint32_t cmd, std::uint8_t result) {
    publish_status();  // the status the ack's effect made comes first
    for (int c : o_.no_ack)
      if (static_cast<std::uint32_t>(c) == cmd) return;
    px4m::VehicleCommandAck_ a;
    a.timestamp(stamp());
    a.command(cmd);
    a.result(result);
    a.target_system(1);
    a.target_component(1);
    a.from_external(true);
    ack_w_->write(a);
  }

  void command(const px4m::VehicleCommand_& c, double now) {
    const std::uint32_t cmd = c.command();
    for (int r : o_.reject)
      if (static_cast<std::uint32_t>(r) == cmd) {
        say("command " + std::to_string(cmd) + ": denied (--reject)");
        ack(cmd, 2);
        return;
      }
    if (cmd == px4::kCmdDoSetMode) {
      if (c.param2() != px4::kCustomMainModeOffboard) {
        ack(cmd, 3);
        return;
      }
      if (!stream_valid(now) || now - mode_since_ < 1.0) {
        say("offboard refused: the setpoint stream is " + fmt(stream_valid(now) ? now - mode_since_ : 0.0) +
            " s old (needs 1 s)");
        ack(cmd, px4::kResultTemporarilyRejected);
        return;
      }
      set_nav(px4::kNavOffboard, false);
      say("offboard at (" + fmt(pos_.n) + ", " + fmt(pos_.e) + ", " + fmt(pos_.d) + ")" + (armed_ ? " armed" : ""));
      ack(cmd, px4::kResultAccepted);
      return;
    }
    if (cmd == px4::kCmdArmDisarm) {
      if (c.param1() > 0.5f) {
        if (energy_ <= 0.0 || (nav_ == px4::kNavOffboard && !stream_valid(now))) {
          say("arming denied");
          ack(cmd, 2);
          return;
        }
        if (!armed_) say("armed");
        set_armed(true);
        ack(cmd, px4::kResultAccepted);
      } else {
        if (airborne()) {
          ack(cmd, 2);
          return;
        }
        set_armed(false);
        ack(cmd, px4::kResultAccepted);
      }
      return;
    }
    if (cmd == px4::kCmdNavLand) {
      if (armed_) {
        set_nav(px4::kNavAutoLand, false);
        say("landing");
      }
      ack(cmd, px4::kResultAccepted);
      return;
    }
    ack(cmd, 3);
  }

  void physics(double now, double dt) {
    Ned v{};
    // The stream's figures when it ends (a gap > 0.5 s), whatever the mode.
    if (stream_open_ && !stream_valid(now)) {
      stream_open_ = false;
      char buf[160];
      const double span = mode_last_ - mode_since_;
      std::snprintf(buf, sizeof buf,
                    "setpoint stream: %llu offboard_control_mode over %.2f s (%.1f Hz), largest gap %.1f ms",
                    static_cast<unsigned long long>(stream_count_), span,
                    span > 0.0 ? static_cast<double>(stream_count_ - 1) / span : 0.0, 1e3 * stream_max_gap_);
      say(buf);
    }
    if (stream_valid(now)) stream_open_ = true;
    if (armed_ && nav_ == px4::kNavOffboard && !stream_valid(now)) {
      const bool land = o_.failsafe == "land";
      set_nav(land ? px4::kNavAutoLand : px4::kNavAutoLoiter, true);
      say(std::string("offboard lost (no offboard_control_mode for ") + fmt(now - mode_last_) + " s): failsafe " +
          (land ? "land" : "hold") + " at (" + fmt(pos_.n) + ", " + fmt(pos_.e) + ", " + fmt(pos_.d) + ")");
    }
    if (armed_ && o_.low_battery_land > 0.0 && nav_ == px4::kNavOffboard && energy_ < o_.low_battery_land * capacity_) {
      set_nav(px4::kNavAutoLand, true);
      say("battery below " + fmt(100.0 * o_.low_battery_land) + " %: failsafe land");
    }
    if (armed_ && nav_ == px4::kNavOffboard && has_sp_) {
      const auto& p = sp_.position();
      const auto& f = sp_.velocity();
      const bool ff = std::isfinite(f[0]) && std::isfinite(f[1]);
      const double ffs = ff ? std::hypot(f[0], f[1]) : 0.0;
      if (std::isfinite(p[0]) && std::isfinite(p[1])) {
        const double en = p[0] - pos_.n, ee = p[1] - pos_.e, dist = std::hypot(en, ee);
        // At the feed-forward speed along the leg (the speed the energy model is flown at), at the
        // last one to the final setpoint (the bridge's last setpoint has none), else at most max.
        if (ffs > 0.0) cruise_ = ffs;
        const double speed = std::min(o_.max_speed, ffs > 0.0 ? ffs : cruise_);
        const double step = std::min(dist, speed * dt);
        if (dist > 0.0) v = {en / dist * step / dt, ee / dist * step / dt, 0.0};
      }
      if (std::isfinite(p[2])) {
        const double ed = p[2] - pos_.d;
        const double rate = ed < 0 ? o_.climb_rate : o_.descent_rate;
        v.d = std::copysign(std::min(std::abs(ed), rate * dt), ed) / dt;
      }
    } else if (armed_ && nav_ == px4::kNavAutoLand) {
      v.d = std::min(-pos_.d, o_.descent_rate * dt) / dt;
    }
    pos_ = {pos_.n + v.n * dt, pos_.e + v.e * dt, std::min(0.0, pos_.d + v.d * dt)};
    if (o_.report_every_m > 0.0) {
      if (next_report_m_ < 0.0) next_report_m_ = o_.report_every_m;
      flown_m_ += std::hypot(v.n, v.e) * dt;
      if (flown_m_ >= next_report_m_) {
        next_report_m_ += o_.report_every_m;
        say("flown " + fmt(std::floor(flown_m_)) + " m, at (" + fmt(pos_.n) + ", " + fmt(pos_.e) + ", " + fmt(pos_.d) +
            ")");
      }
    }
    vel_ = v;
    if (armed_ && nav_ == px4::kNavAutoLand && pos_.d >= 0.0) {
      set_armed(false);
      say("landed at (" + fmt(pos_.n) + ", " + fmt(pos_.e) + "), disarmed; battery " +
          fmt(100.0 * energy_ / capacity_) + " %");
    }
    // The battery (--drain): power: the scenario's power model at the mean weight, no wind, per
    // sim second in the air; model: the model's mean leg energy per scenario metre flown.
    if (armed_ && airborne()) {
      if (o_.drain == "model") {
        const double metres = std::hypot(v.n, v.e) * dt / o_.scale;
        if (metres > 0.0) energy_ -= mean_joules_per_metre(cruise_ / o_.scale) * metres;
      } else {
        const double air = std::hypot(v.n, v.e) / o_.scale;
        energy_ -= rdv::common::power_w(sc_.energy, air, sc_.energy.weight_mean_kg) * dt;
      }
      if (energy_ <= 0.0) {
        energy_ = 0.0;
        pos_.d = 0.0;
        set_armed(false);
        set_nav(px4::kNavAutoLoiter, false);
        say("battery empty: the motors stop at (" + fmt(pos_.n) + ", " + fmt(pos_.e) + ")");
      }
    }
    if (!armed_ && !airborne() && at_road_node()) {
      landed_s_ += dt;
      if (energy_ < capacity_ && landed_s_ >= recharge_s_) {
        energy_ = capacity_;
        say("battery full after " + fmt(landed_s_) + " s on the ground (the stand-in's swap or charge)");
      }
    } else {
      landed_s_ = 0.0;
    }
  }

  /// E[P(v_air, w)] / v at ground speed v [scenario m/s]: the model's mean energy of a scenario
  /// metre flown at v (cached per speed: a mission flies two).
  double mean_joules_per_metre(double v) {
    const auto it = mean_j_per_m_.find(v);
    if (it != mean_j_per_m_.end()) return it->second;
    const double j = rdv::common::PowerDistribution(sc_.energy, v).mean_w() / v;
    mean_j_per_m_.emplace(v, j);
    say("drain model: " + fmt(j) + " J per metre at " + fmt(v) + " m/s (the model's mean power " + fmt(j * v) + " W)");
    return j;
  }

  /// Within 10 NED metres of a road node (the stand-in's idea of "at the charger").
  bool at_road_node() const {
    const rdv::common::Vec2 start = sc_.tour_point(0);
    const double x = start.x + pos_.e / o_.scale, y = start.y + pos_.n / o_.scale;
    for (const auto& node : sc_.road_nodes)
      if (std::hypot(node.xy.x - x, node.xy.y - y) * o_.scale <= 10.0) return true;
    return false;
  }

  void publish_odometry() {
    px4m::VehicleOdometry_ m;
    m.timestamp(stamp());
    m.timestamp_sample(stamp());
    m.pose_frame(1);
    m.position({static_cast<float>(pos_.n), static_cast<float>(pos_.e), static_cast<float>(pos_.d)});
    m.q({1.0f, 0.0f, 0.0f, 0.0f});
    m.velocity_frame(1);
    m.velocity({static_cast<float>(vel_.n), static_cast<float>(vel_.e), static_cast<float>(vel_.d)});
    m.quality(100);
    odom_w_->write(m);
  }
  void publish_battery() {
    px4m::BatteryStatus_ m;
    m.timestamp(stamp());
    m.connected(true);
    m.remaining(static_cast<float>(energy_ / capacity_));
    m.warning(energy_ < 0.07 * capacity_ ? 2 : energy_ < 0.15 * capacity_ ? 1 : 0);
    m.id(1);
    battery_w_->write(m);
  }
  void publish_status() {
    px4m::VehicleStatus_ m;
    m.timestamp(stamp());
    m.arming_state(armed_ ? px4::kArmingArmed : px4::kArmingDisarmed);
    m.nav_state(nav_);
    m.nav_state_user_intention(nav_);
    m.failsafe(failsafe_);
    m.system_id(1);
    m.component_id(1);
    m.pre_flight_checks_pass(true);
    status_w_->write(m);
    status_dirty_ = false;
  }

  Options o_;
  rdv::common::Scenario sc_;
  double capacity_ = 0.0, energy_ = 0.0, recharge_s_ = 0.0, landed_s_ = 0.0;
  double sim_ = 0.0, last_wall_ = wall();
  Ned pos_, vel_;
  bool armed_ = false, failsafe_ = false, status_dirty_ = true, has_sp_ = false;
  std::uint8_t nav_ = px4::kNavAutoLoiter;
  double mode_last_ = -1.0, mode_since_ = -1.0;
  bool stream_open_ = false;        ///< a stream is coming (its figures are printed when it ends)
  std::uint64_t stream_count_ = 0;  ///< offboard_control_mode messages of the current stream
  double stream_max_gap_ = 0.0;     ///< its largest gap [wall s]
  double cruise_ = 5.0;
  double flown_m_ = 0.0, next_report_m_ = -1.0;  ///< -1: the first report at --report-every-m  ///< horizontal speed
                                                 ///< without a feed-forward: the last one given [NED m/s]
  std::map<double, double> mean_j_per_m_;        ///< --drain model: J per scenario metre, by speed
  px4m::TrajectorySetpoint_ sp_;
  std::mutex mutex_;
  std::deque<Inbound> inbox_;
  std::unique_ptr<rdv::dds::Participant> participant_;
  std::unique_ptr<rdv::dds::Writer<px4m::VehicleOdometry_>> odom_w_;
  std::unique_ptr<rdv::dds::Writer<px4m::BatteryStatus_>> battery_w_;
  std::unique_ptr<rdv::dds::Writer<px4m::VehicleStatus_>> status_w_;
  std::unique_ptr<rdv::dds::Writer<px4m::VehicleCommandAck_>> ack_w_;
  std::unique_ptr<rdv::dds::Reader<px4m::VehicleCommand_>> command_r_;
  std::unique_ptr<rdv::dds::Reader<px4m::OffboardControlMode_>> mode_r_;
  std::unique_ptr<rdv::dds::Reader<px4m::TrajectorySetpoint_>> setpoint_r_;
};

}  // namespace

int main(int argc, char** argv) {
  using rdv::common::finite_range;
  Options o;
  CLI::App app{"px4_standin: a stand-in for PX4 on its uXRCE-DDS topics (tests only; not PX4: docs/px4.md)"};
  app.add_option("--scenario", o.scenario, "Scenario JSON (its energy model, battery and recharge time)")->required();
  app.add_option("--domain", o.domain, "DDS domain")->check(rdv::common::count_range(0, 232));
  app.add_option("--namespace", o.topics.ns, "PX4 topic namespace (e.g. uav_1)");
  app.add_option("--topic-suffix", "TOPIC=SUFFIX: a topic's message-version suffix (repeatable)")
      ->each([&o](const std::string& spec) {
        const auto eq = spec.find('=');
        if (eq != std::string::npos) o.topics.suffix[spec.substr(0, eq)] = spec.substr(eq + 1);
      })
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("--speed-factor", o.speed_factor, "Sim seconds per wall second (the mission's --time-scale)")
      ->check(finite_range(1e-3, 1e3));
  app.add_option("--scale", o.scale, "NED metres per scenario metre (the bridge's --px4-scale)")
      ->check(finite_range(1e-4, 1e4));
  app.add_option("--max-speed", o.max_speed, "Horizontal speed limit [NED m/s]")->check(finite_range(0.1, 1e4));
  app.add_option("--climb-rate", o.climb_rate, "[m/s]")->check(finite_range(0.1, 100));
  app.add_option("--descent-rate", o.descent_rate, "[m/s]")->check(finite_range(0.1, 100));
  app.add_option("--failsafe", o.failsafe, "Offboard loss: hold or land")->check(CLI::IsMember({"hold", "land"}));
  app.add_option("--recharge-s", o.recharge_s,
                 "Landed and disarmed this long [sim s]: battery full (default: the scenario's)")
      ->check(finite_range(0.0, 1e6));
  app.add_option("--rate", o.rate_hz, "Physics and odometry rate [Hz, wall]")->check(finite_range(1, 1000));
  app.add_option("--battery-rate", o.battery_rate_hz,
                 "battery_status rate [Hz, wall]; at --rate or above: with every odometry")
      ->check(finite_range(0.1, 1000));
  app.add_option("--low-battery-land", o.low_battery_land,
                 "Failsafe land below this state of charge in offboard (0: off)")
      ->check(finite_range(0.0, 1.0));
  app.add_option("--report-every-m", o.report_every_m,
                 "A progress line each time this much more was flown [NED m] (0: none)")
      ->check(finite_range(0.0, 1e7));
  app.add_option("--drain", o.drain,
                 "Battery drain: power (P(|v|, mean weight) per sim second in the air, hover included) or model "
                 "(the scenario's mean leg energy per metre flown; nothing else costs energy)")
      ->check(CLI::IsMember({"power", "model"}));
  app.add_option("--reject", o.reject, "Ack this vehicle_command id with \"denied\" (repeatable)");
  app.add_option("--no-ack", o.no_ack, "Never ack this vehicle_command id (repeatable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return rdv::common::usage_exit(app, e);
  }
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);
  try {
    StandIn s(o);
    s.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "px4_standin: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
