// Unit tests of the PX4 bridge's state machine (rdv::uav::Px4Vehicle, docs/px4.md) with a fake
// link and clock, no DDS: the arming / offboard handshake and its acks, rejected and lost acks,
// lost telemetry, PX4 leaving offboard, legs, landing and take-off, recharge, depletion, the
// replay of a restarted executor's calls, and the mission executor on top of it.
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/px4_vehicle.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::uav {
namespace {

class FakeClock final : public Px4Clock {
 public:
  double wall = 100.0;
  double scale = 10.0;  ///< sim s per wall s
  double origin = 100.0;
  std::deque<std::function<void()>> posted;
  double wall_s() const override { return wall; }
  double sim_s() const override { return (wall - origin) * scale; }
  void post(std::function<void()> fn) override { posted.push_back(std::move(fn)); }
  void run_posted() {
    while (!posted.empty()) {
      auto fn = std::move(posted.front());
      posted.pop_front();
      fn();
    }
  }
};

class FakeLink final : public Px4Link {
 public:
  std::vector<Px4CommandOut> commands;
  std::size_t modes = 0;
  std::vector<Px4Setpoint> setpoints;
  void send_command(const Px4CommandOut& c) override { commands.push_back(c); }
  void send_offboard_mode() override { ++modes; }
  void send_setpoint(const Px4Setpoint& s) override { setpoints.push_back(s); }
  int count(std::uint32_t cmd) const {
    int n = 0;
    for (const auto& c : commands) n += c.command == cmd;
    return n;
  }
};

/// A PX4 of a few lines: answers commands (by default accepted; `results` overrides per command,
/// `drop` never answers), tracks the last position setpoint at `max_speed` (NED m per sim s),
/// climbs and lands, drains the battery by `drain` per sim s while armed, and sends odometry,
/// battery and status to the bridge at every step.
struct FakePx4 {
  Ned pos;
  bool armed = false;
  std::uint8_t nav = px4::kNavAutoLoiter;
  bool failsafe = false;
  double remaining = 1.0;
  double drain = 0.0;
  double max_speed = 30.0;
  std::map<std::uint32_t, std::uint8_t> results;
  std::map<std::uint32_t, bool> drop;
  bool telemetry = true;
  std::size_t commands_seen = 0;
  std::size_t setpoints_seen = 0;
  std::optional<Px4Setpoint> sp;

  void step(Px4Vehicle& v, FakeLink& link, double dt_sim) {
    for (; commands_seen < link.commands.size(); ++commands_seen) {
      const Px4CommandOut c = link.commands[commands_seen];
      if (drop[c.command]) continue;
      const auto it = results.find(c.command);
      const std::uint8_t result = it == results.end() ? px4::kResultAccepted : it->second;
      if (result == px4::kResultAccepted) {
        if (c.command == px4::kCmdDoSetMode) nav = px4::kNavOffboard, failsafe = false;
        if (c.command == px4::kCmdArmDisarm) armed = c.param1 > 0.5f;
        if (c.command == px4::kCmdNavLand) nav = px4::kNavAutoLand;
      }
      v.on_ack({c.command, result});
    }
    if (setpoints_seen < link.setpoints.size()) {
      sp = link.setpoints.back();
      setpoints_seen = link.setpoints.size();
    }
    if (armed && nav == px4::kNavOffboard && sp) {
      const double dn = sp->position.north - pos.north, de = sp->position.east - pos.east,
                   dd = sp->position.down - pos.down;
      const double d = std::sqrt(dn * dn + de * de + dd * dd);
      const double s = std::min(d, max_speed * dt_sim);
      if (d > 0) pos = {pos.north + dn / d * s, pos.east + de / d * s, pos.down + dd / d * s};
    }
    if (armed && nav == px4::kNavAutoLand) {
      pos.down = std::min(0.0, pos.down + 2.0 * dt_sim);
      if (pos.down >= 0.0) armed = false;
    }
    if (armed) remaining = std::max(0.0, remaining - drain * dt_sim);
    if (!telemetry) return;
    v.on_odometry({pos, {}});
    v.on_battery({remaining, 0});
    v.on_status({armed ? px4::kArmingArmed : px4::kArmingDisarmed, nav, failsafe});
  }
};

struct Rig {
  FakeClock clock;
  FakeLink link;
  FakePx4 px4;
  std::vector<Px4Fault> faults;
  std::vector<Px4Step> steps;
  std::vector<std::string> infos;
  std::function<void(const Px4Fault&)> also_on_fault;
  Px4Vehicle v;

  static Px4Config config() {
    Px4Config c;
    c.frame.origin = {0.0, 500.0};
    c.frame.altitude_m = 20.0;
    c.capacity_j = 60000.0;
    c.acceptance_radius_m = 3.0;
    c.warmup_s = 1.0;
    c.stream_timeout_s = 1.0;
    c.ack_timeout_s = 0.5;
    c.command_tries = 3;
    return c;
  }
  explicit Rig(Px4Config c = config())
      : v(c, link, clock,
          {[this](const Px4Fault& f) {
             faults.push_back(f);
             if (also_on_fault) also_on_fault(f);
           },
           [this](const Px4Step& s) { steps.push_back(s); }, [this](const std::string& s) { infos.push_back(s); }}) {}

  /// One tick of `dt` wall seconds: the bridge streams, the fake PX4 answers and moves.
  void tick(double dt = 0.05) {
    clock.wall += dt;
    v.tick();
    px4.step(v, link, dt * clock.scale);
    clock.run_posted();
  }
  /// Ticks until `pred` holds (true) or `max_wall_s` passed (false).
  bool run_until(const std::function<bool()>& pred, double max_wall_s) {
    for (double t = 0; t < max_wall_s; t += 0.05) {
      if (pred()) return true;
      tick();
    }
    return pred();
  }
  void ready() {
    bool r = false;
    v.activate([&] { r = true; });
    tick();
    ASSERT_TRUE(r);
  }
};

TEST(Px4Vehicle, FrameMapsScenarioXToEastAndYToNorth) {
  Px4Frame f;
  f.origin = {100.0, 200.0};
  f.scale = 0.5;
  const Ned n = f.to_ned({300.0, 600.0}, 20.0);
  EXPECT_DOUBLE_EQ(n.north, 200.0);
  EXPECT_DOUBLE_EQ(n.east, 100.0);
  EXPECT_DOUBLE_EQ(n.down, -20.0);
  const common::Vec2 back = f.to_scenario(n);
  EXPECT_DOUBLE_EQ(back.x, 300.0);
  EXPECT_DOUBLE_EQ(back.y, 600.0);
}

TEST(Px4Vehicle, ReadyOnceEveryTelemetryTopicArrivedAndTheStartIsAStep) {
  Rig r;
  bool ready = false;
  r.v.activate([&] { ready = true; });
  EXPECT_FALSE(ready);
  r.tick();
  EXPECT_TRUE(ready);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].kind, "start");
  EXPECT_DOUBLE_EQ(r.v.energy_j(), 60000.0);
  EXPECT_NEAR(r.v.position().x, 0.0, 1e-9);
  EXPECT_NEAR(r.v.position().y, 500.0, 1e-9);
}

TEST(Px4Vehicle, HandshakeStreamsFirstThenSwitchesToOffboardThenArmsThenFliesTheLeg) {
  Rig r;
  r.ready();
  const double t0 = r.v.sim_time_s();
  std::optional<FlightResult> result;
  r.v.fly_to({1500.0, 1500.0}, 15.0, [&](const FlightResult& f) { result = f; });
  EXPECT_EQ(r.v.stage(), Px4Vehicle::Stage::kWarmup);
  // No mode switch before a second of setpoints (the first was streamed at the first tick).
  r.run_until([&] { return r.link.count(px4::kCmdDoSetMode) > 0; }, 2.0);
  ASSERT_EQ(r.link.count(px4::kCmdDoSetMode), 1);
  EXPECT_GE(r.link.setpoints.size(), 20u) << "at 20 Hz for a second";
  EXPECT_EQ(r.link.modes, r.link.setpoints.size()) << "offboard_control_mode with every setpoint";
  const auto& mode = r.link.commands.front();
  EXPECT_FLOAT_EQ(mode.param1, 1.0f);
  EXPECT_FLOAT_EQ(mode.param2, 6.0f);
  ASSERT_TRUE(r.run_until([&] { return r.link.count(px4::kCmdArmDisarm) > 0; }, 0.2));
  EXPECT_FLOAT_EQ(r.link.commands.back().param1, 1.0f);
  ASSERT_TRUE(r.run_until([&] { return r.v.stage() == Px4Vehicle::Stage::kLeg; }, 5.0));
  EXPECT_GE(r.v.last_armed_s(), r.v.last_offboard_s());
  ASSERT_FALSE(r.infos.empty());
  // The leg: position setpoints along the line at 15 m/s with a velocity feed-forward.
  r.tick();
  const Px4Setpoint sp = r.link.setpoints.back();
  ASSERT_TRUE(sp.velocity.has_value());
  EXPECT_NEAR(std::hypot(sp.velocity->north, sp.velocity->east), 15.0, 1e-9);
  EXPECT_NEAR(sp.position.down, -20.0, 1e-12);
  ASSERT_TRUE(r.run_until([&] { return result.has_value(); }, 30.0));
  EXPECT_FALSE(result->depleted);
  const double length = std::hypot(1500.0, 1000.0);
  EXPECT_NEAR(result->distance_m, length, 10.0);
  // Leg time: the length at 15 m/s (+ the climb, the handshake and the last tick's granularity).
  EXPECT_GT(result->end_time_s - t0, length / 15.0);
  EXPECT_LT(result->end_time_s - t0, length / 15.0 + 20.0);
  EXPECT_NEAR(result->position.x, 1500.0, 3.0);
  EXPECT_NEAR(result->position.y, 1500.0, 3.0);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[1].kind, "fly");
  EXPECT_TRUE(r.faults.empty());
  // Hovering afterwards: the target is held, the stream goes on.
  const std::size_t n = r.link.setpoints.size();
  r.tick();
  EXPECT_EQ(r.link.setpoints.size(), n + 1);
  EXPECT_NEAR(r.link.setpoints.back().position.north, 1000.0, 3.0);
  EXPECT_NEAR(r.link.setpoints.back().position.east, 1500.0, 3.0);
}

TEST(Px4Vehicle, TheNextLegInOffboardStartsWithoutAnotherHandshake) {
  Rig r;
  r.ready();
  int legs = 0;
  r.v.fly_to({0.0, 700.0}, 10.0, [&](const FlightResult&) { ++legs; });
  ASSERT_TRUE(r.run_until([&] { return legs == 1; }, 20.0));
  const auto commands = r.link.commands.size();
  r.v.fly_to({0.0, 900.0}, 10.0, [&](const FlightResult&) { ++legs; });
  EXPECT_EQ(r.v.stage(), Px4Vehicle::Stage::kLeg);
  ASSERT_TRUE(r.run_until([&] { return legs == 2; }, 20.0));
  EXPECT_EQ(r.link.commands.size(), commands);
}

TEST(Px4Vehicle, ARejectedArmIsACommandRejectedFaultAndNothingMoreIsDone) {
  Rig r;
  r.px4.results[px4::kCmdArmDisarm] = 2;  // denied
  r.ready();
  bool done = false;
  r.v.fly_to({1500.0, 1500.0}, 15.0, [&](const FlightResult&) { done = true; });
  ASSERT_TRUE(r.run_until([&] { return !r.faults.empty(); }, 3.0));
  EXPECT_EQ(r.faults[0].kind, "px4_command_rejected");
  EXPECT_NE(r.faults[0].text.find("VEHICLE_CMD_COMPONENT_ARM_DISARM (400): denied"), std::string::npos)
      << r.faults[0].text;
  EXPECT_TRUE(r.v.faulted());
  const std::size_t n = r.link.setpoints.size();
  r.run_until([] { return false; }, 1.0);
  EXPECT_EQ(r.link.setpoints.size(), n) << "no stream after a fault";
  EXPECT_FALSE(done);
  EXPECT_EQ(r.faults.size(), 1u);
}

TEST(Px4Vehicle, ATemporarilyRejectedModeSwitchIsRetriedAtTheAckTimeout) {
  Rig r;
  r.px4.results[px4::kCmdDoSetMode] = px4::kResultTemporarilyRejected;
  r.ready();
  bool done = false;
  r.v.fly_to({0.0, 600.0}, 10.0, [&](const FlightResult&) { done = true; });
  // The first and second tries are answered "temporarily rejected" (PX4's answer while its
  // offboard signal is not yet valid), the third of command_tries = 3 is accepted.
  ASSERT_TRUE(r.run_until([&] { return r.link.count(px4::kCmdDoSetMode) == 2; }, 3.0));
  EXPECT_TRUE(r.faults.empty());
  r.tick();  // the PX4 answers the second
  r.px4.results.erase(px4::kCmdDoSetMode);
  ASSERT_TRUE(r.run_until([&] { return done; }, 20.0));
  EXPECT_TRUE(r.faults.empty());
  EXPECT_EQ(r.link.count(px4::kCmdDoSetMode), 3);
}

TEST(Px4Vehicle, ATemporarilyRejectedModeSwitchOnTheLastTryIsARejectedFault) {
  Rig r;
  r.px4.results[px4::kCmdDoSetMode] = px4::kResultTemporarilyRejected;
  r.ready();
  r.v.fly_to({0.0, 600.0}, 10.0, [](const FlightResult&) {});
  ASSERT_TRUE(r.run_until([&] { return !r.faults.empty(); }, 5.0));
  EXPECT_EQ(r.faults[0].kind, "px4_command_rejected");
  EXPECT_NE(r.faults[0].text.find("temporarily rejected (result 1, try 3)"), std::string::npos) << r.faults[0].text;
  EXPECT_EQ(r.link.count(px4::kCmdDoSetMode), 3);
}

TEST(Px4Vehicle, AnUnansweredCommandIsRetriedAndThenATimeoutFault) {
  Rig r;
  r.px4.drop[px4::kCmdDoSetMode] = true;
  r.ready();
  r.v.fly_to({0.0, 600.0}, 10.0, [](const FlightResult&) {});
  ASSERT_TRUE(r.run_until([&] { return !r.faults.empty(); }, 5.0));
  EXPECT_EQ(r.faults[0].kind, "px4_command_timeout");
  EXPECT_EQ(r.link.count(px4::kCmdDoSetMode), 3) << "command_tries";
}

TEST(Px4Vehicle, LostTelemetryIsAStreamLostFaultAfterTheTimeoutNotBefore) {
  Rig r;
  r.ready();
  r.px4.telemetry = false;
  r.run_until([] { return false; }, 0.9);
  EXPECT_TRUE(r.faults.empty());
  ASSERT_TRUE(r.run_until([&] { return !r.faults.empty(); }, 0.3));
  EXPECT_EQ(r.faults[0].kind, "px4_stream_lost");
  EXPECT_NE(r.faults[0].text.find("vehicle_odometry"), std::string::npos);
}

TEST(Px4Vehicle, NoTelemetryAtAllAfterActivationIsAStreamLostFaultAfterTheReadyTimeout) {
  Px4Config c = Rig::config();
  c.ready_timeout_s = 3.0;
  Rig r(c);
  r.px4.telemetry = false;
  bool ready = false;
  r.v.activate([&] { ready = true; });
  r.run_until([] { return false; }, 2.9);
  EXPECT_TRUE(r.faults.empty()) << "a restarted bridge's DDS discovery may take seconds";
  ASSERT_TRUE(r.run_until([&] { return !r.faults.empty(); }, 0.3));
  EXPECT_FALSE(ready);
  EXPECT_EQ(r.faults[0].kind, "px4_stream_lost");
  EXPECT_NE(r.faults[0].text.find("for 3 s"), std::string::npos) << r.faults[0].text;
}

TEST(Px4Vehicle, PX4LeavingOffboardDuringALegIsAFailsafeFault) {
  Rig r;
  r.ready();
  bool done = false;
  r.v.fly_to({1500.0, 1500.0}, 15.0, [&](const FlightResult&) { done = true; });
  ASSERT_TRUE(r.run_until([&] { return r.v.stage() == Px4Vehicle::Stage::kLeg; }, 5.0));
  r.tick();
  r.px4.nav = px4::kNavAutoLoiter;  // PX4's offboard-loss failsafe: hold
  r.px4.failsafe = true;
  r.tick();
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_EQ(r.faults[0].kind, "px4_failsafe");
  EXPECT_NE(r.faults[0].text.find("hold"), std::string::npos) << r.faults[0].text;
  EXPECT_FALSE(done);
}

TEST(Px4Vehicle, WaitLandsAndHoldsTheGroundUntilTheTimeThenRechargeReadsTheBatteryThenTakesOffAgain) {
  Rig r;
  r.px4.drain = 20.0 / 60000.0;  // 20 W
  r.ready();
  bool flown = false;
  r.v.fly_to({0.0, 700.0}, 10.0, [&](const FlightResult&) { flown = true; });
  ASSERT_TRUE(r.run_until([&] { return flown; }, 20.0));
  const double t_meet = r.v.sim_time_s() + 100.0;
  bool waited = false;
  r.v.wait_until(t_meet, [&] { waited = true; });
  EXPECT_EQ(r.v.stage(), Px4Vehicle::Stage::kLand);
  EXPECT_EQ(r.link.count(px4::kCmdNavLand), 1);
  ASSERT_TRUE(r.run_until([&] { return r.v.stage() == Px4Vehicle::Stage::kOnGround; }, 10.0));
  EXPECT_FALSE(r.px4.armed);
  ASSERT_TRUE(r.run_until([&] { return waited; }, 20.0));
  EXPECT_GE(r.v.sim_time_s(), t_meet);
  EXPECT_LT(r.v.energy_j(), 60000.0);
  // The recharge: the stand-in of a battery swap is the test's own.
  bool charged = false;
  const double t_charge = r.v.sim_time_s();
  r.v.recharge(50.0, [&] { charged = true; });
  r.run_until([] { return false; }, 2.0);  // 20 sim s of 50
  EXPECT_FALSE(charged);
  r.px4.remaining = 1.0;
  ASSERT_TRUE(r.run_until([&] { return charged; }, 10.0));
  EXPECT_GE(r.v.sim_time_s(), t_charge + 50.0);
  EXPECT_DOUBLE_EQ(r.v.energy_j(), 60000.0);
  // Off again: the whole handshake (PX4 left offboard to land).
  const int modes = r.link.count(px4::kCmdDoSetMode), arms = r.link.count(px4::kCmdArmDisarm);
  flown = false;
  r.v.fly_to({0.0, 500.0}, 10.0, [&](const FlightResult&) { flown = true; });
  ASSERT_TRUE(r.run_until([&] { return flown; }, 30.0));
  EXPECT_EQ(r.link.count(px4::kCmdDoSetMode), modes + 1);
  EXPECT_EQ(r.link.count(px4::kCmdArmDisarm), arms + 1);
  EXPECT_TRUE(r.faults.empty());
  std::vector<std::string> kinds;
  for (const auto& s : r.steps) kinds.push_back(s.kind);
  EXPECT_EQ(kinds, (std::vector<std::string>{"start", "fly", "wait", "recharge", "fly"}));
}

TEST(Px4Vehicle, AtTheEndItLandsWhereItIsWithoutAStep) {
  Rig r;
  r.ready();
  bool flown = false;
  r.v.fly_to({0.0, 700.0}, 10.0, [&](const FlightResult&) { flown = true; });
  ASSERT_TRUE(r.run_until([&] { return flown; }, 20.0));
  const std::size_t steps = r.steps.size();
  r.v.land_at_end();
  EXPECT_EQ(r.link.count(px4::kCmdNavLand), 1);
  ASSERT_TRUE(r.run_until([&] { return !r.px4.armed; }, 10.0));
  r.run_until([] { return false; }, 1.0);
  EXPECT_EQ(r.v.stage(), Px4Vehicle::Stage::kOnGround);
  EXPECT_NEAR(r.px4.pos.north, 200.0, 3.0);
  EXPECT_EQ(r.steps.size(), steps);
  EXPECT_TRUE(r.faults.empty());
  r.v.land_at_end();  // on the ground: nothing
  EXPECT_EQ(r.link.count(px4::kCmdNavLand), 1);
}

TEST(Px4Vehicle, ABatteryEmptyInFlightEndsTheLegDepleted) {
  Rig r;
  r.px4.drain = 1.0 / 100.0;  // empty after 100 sim s armed
  r.ready();
  std::optional<FlightResult> result;
  r.v.fly_to({3000.0, 1500.0}, 10.0, [&](const FlightResult& f) { result = f; });
  ASSERT_TRUE(r.run_until([&] { return result.has_value(); }, 30.0));
  EXPECT_TRUE(result->depleted);
  EXPECT_EQ(result->energy_j, 0.0);
  EXPECT_LT(result->distance_m, std::hypot(3000.0, 1000.0));
}

TEST(Px4Vehicle, AReplayedExecutorGetsTheRecordedResultsAtOnceThenFliesLive) {
  Rig first;
  first.ready();
  bool flown = false;
  first.v.fly_to({0.0, 700.0}, 10.0, [&](const FlightResult&) { flown = true; });
  ASSERT_TRUE(first.run_until([&] { return flown; }, 20.0));
  ASSERT_EQ(first.steps.size(), 2u);
  // Through JSON, as the node journals them.
  std::vector<Px4Step> journal;
  for (const auto& s : first.steps) journal.push_back(px4_step_from_json(to_json(s)));

  Rig second;
  second.px4.pos = first.px4.pos;  // the vehicle is where the first run left it
  second.px4.armed = true;
  second.clock.wall = first.clock.wall + 5.0;
  second.v.replay(journal);
  second.ready();
  EXPECT_TRUE(second.v.replaying());
  EXPECT_DOUBLE_EQ(second.v.sim_time_s(), journal[0].t_s);
  std::optional<FlightResult> replayed;
  second.v.fly_to({0.0, 700.0}, 10.0, [&](const FlightResult& f) { replayed = f; });
  second.clock.run_posted();
  ASSERT_TRUE(replayed.has_value());
  EXPECT_DOUBLE_EQ(replayed->end_time_s, journal[1].t_s);
  EXPECT_DOUBLE_EQ(replayed->distance_m, journal[1].distance_m);
  EXPECT_DOUBLE_EQ(second.v.sim_time_s(), journal[1].t_s);
  EXPECT_EQ(second.link.commands.size(), 0u);
  EXPECT_EQ(second.steps.size(), 0u) << "nothing recorded again, not even the start";
  // Past the journal: live, with the handshake (the restarted bridge has not seen offboard).
  bool live = false;
  second.v.fly_to({0.0, 900.0}, 10.0, [&](const FlightResult&) { live = true; });
  EXPECT_FALSE(second.v.replaying());
  ASSERT_TRUE(second.run_until([&] { return live; }, 30.0));
  EXPECT_EQ(second.link.count(px4::kCmdDoSetMode), 1);
  EXPECT_GT(second.v.sim_time_s(), journal[1].t_s + 5.0 * second.clock.scale - 1e-9);
  // A journal that does not match the executor's calls is refused.
  Rig third;
  third.v.replay(journal);
  third.ready();
  EXPECT_THROW(third.v.wait_until(10.0, [] {}), InputError);
}

TEST(Px4Vehicle, BadConfigurationIsRefused) {
  FakeClock clock;
  FakeLink link;
  Px4Config c = Rig::config();
  c.capacity_j = 0.0;
  EXPECT_THROW(Px4Vehicle(c, link, clock, {}), InputError);
  c = Rig::config();
  c.frame.scale = -1.0;
  EXPECT_THROW(Px4Vehicle(c, link, clock, {}), InputError);
  c = Rig::config();
  c.frame.altitude_m = 1.0;
  EXPECT_THROW(Px4Vehicle(c, link, clock, {}), InputError);
  EXPECT_THROW(px4_step_from_json({{"kind", "dance"},
                                   {"t_s", 0},
                                   {"energy_j", 0},
                                   {"x", 0},
                                   {"y", 0},
                                   {"distance_m", 0},
                                   {"leg_energy_j", 0},
                                   {"depleted", false}}),
               InputError);
}

common::Scenario toy() { return common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"); }

TEST(Px4Vehicle, TheMissionExecutorFliesAForwardLegAndAbortsOnAFault) {
  const common::Scenario sc = toy();
  Px4Config c = Rig::config();
  c.frame.origin = sc.tour_point(0);
  c.capacity_j = sc.uav.battery_j;
  Rig r(c);
  std::vector<StateReport> states;
  std::optional<MissionResult> finished;
  MissionExecutor::Callbacks cb;
  cb.on_state = [&](const StateReport& s) { states.push_back(s); };
  cb.on_finished = [&](const MissionResult& m) { finished = m; };
  MissionExecutor ex(sc, r.v, cb, true);
  r.v.activate([&] { ex.start(); });
  r.tick();
  ASSERT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0].request_id, 1u);
  Command cmd;
  cmd.request_id = 1;
  cmd.k = 0;
  cmd.action = Action::kForwardBe;
  ASSERT_EQ(ex.on_command(cmd), "");
  ASSERT_TRUE(r.run_until([&] { return ex.waiting_for_command(); }, 60.0));
  EXPECT_EQ(ex.k(), 1);
  const StateReport& at1 = states.back();
  EXPECT_NEAR(at1.xy.x, sc.tour_point(1).x, 3.0);
  EXPECT_NEAR(at1.xy.y, sc.tour_point(1).y, 3.0);
  // Hovering at tour node 1 (the planner's answer not in yet), PX4 stops sending telemetry: the
  // mission ends aborted, naming it, and the executor takes no command afterwards.
  r.also_on_fault = [&](const Px4Fault& f) { EXPECT_EQ(ex.abort(f.kind + ": " + f.text), ""); };
  r.px4.telemetry = false;
  ASSERT_TRUE(r.run_until([&] { return finished.has_value(); }, 2.0));
  EXPECT_EQ(finished->outcome, "aborted");
  EXPECT_EQ(finished->reason.rfind("px4_stream_lost: no vehicle_odometry", 0), 0u) << finished->reason;
  cmd.request_id = 2;
  cmd.k = 1;
  EXPECT_NE(ex.on_command(cmd), "");
  EXPECT_NE(ex.abort("again"), "");
}

}  // namespace
}  // namespace rdv::uav
