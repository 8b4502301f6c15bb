// Unit tests of rdv_uav_core (rdv::uav): the simulated UAV's leg physics against
// common/mission_physics and the mission executor's state machine (decision -> command ->
// leg(s) -> next decision, rendezvous sequencing, rejected commands, depletion, stop).
// No DDS, no wall-clock timing: a manual scheduler runs the vehicle's callbacks on demand.
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/simulated_uav.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::uav {
namespace {

common::Scenario toy() { return common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"); }

/// Queues every callback with its sim time; the test runs them one at a time, in the order
/// they were scheduled (the vehicle never has more than one manoeuvre in flight).
class ManualScheduler final : public Scheduler {
 public:
  void at_sim_time(double t_s, std::function<void()> fn) override { queue_.push_back({t_s, std::move(fn)}); }
  std::size_t pending() const { return queue_.size(); }
  /// Runs the oldest callback; returns its sim time.
  double run_one() {
    if (queue_.empty()) throw std::logic_error("ManualScheduler: nothing scheduled");
    auto item = std::move(queue_.front());
    queue_.pop_front();
    item.second();
    return item.first;
  }
  void run_all() {
    while (!queue_.empty()) run_one();
  }

 private:
  std::deque<std::pair<double, std::function<void()>>> queue_;
};

/// The reference for leg j: common::fly_leg with the trial's leg stream j.
common::LegFlight reference_leg(const common::Scenario& sc, std::uint64_t seed, std::uint64_t leg,
                                const common::Vec2& from, const common::Vec2& to, double v, double energy_j) {
  return common::fly_leg(sc.energy, from, to, v, energy_j, common::leg_draw(sc.energy, seed, 0, leg));
}

SimulatedUavConfig config(const common::Scenario& sc, std::uint64_t seed, const common::Disturbances& d = {}) {
  return simulated_uav_config(sc, seed, 0, d);
}

// ---------------------------------------------------------------------------------------
// simulate_leg / SimulatedUav

TEST(SimulatedLeg, EqualsMissionPhysicsForTheSameStream) {
  const auto sc = toy();
  const common::Vec2 a = sc.tour_point(0);
  const common::Vec2 b = sc.tour_point(1);
  for (std::uint64_t leg : {0u, 1u, 7u}) {
    const auto ref = reference_leg(sc, 42, leg, a, b, sc.uav.speed_be_mps, sc.uav.battery_j);
    ASSERT_FALSE(ref.depleted);
    const FlightResult r = simulate_leg(sc.energy, 42, 0, leg, 100.0, sc.uav.battery_j, a, b, sc.uav.speed_be_mps);
    EXPECT_FALSE(r.depleted);
    EXPECT_DOUBLE_EQ(r.leg_energy_j, ref.energy_j);
    EXPECT_DOUBLE_EQ(r.energy_j, sc.uav.battery_j - ref.energy_j);
    EXPECT_DOUBLE_EQ(r.end_time_s, 100.0 + common::distance(a, b) / sc.uav.speed_be_mps);
    EXPECT_DOUBLE_EQ(r.distance_m, common::distance(a, b));
    EXPECT_EQ(r.position.x, b.x);
    EXPECT_EQ(r.position.y, b.y);
  }
  // The leg index selects the stream: two legs of the same geometry draw different energies,
  // and so do two seeds.
  const auto l0 = simulate_leg(sc.energy, 42, 0, 0, 0.0, 1e9, a, b, sc.uav.speed_be_mps);
  const auto l1 = simulate_leg(sc.energy, 42, 0, 1, 0.0, 1e9, a, b, sc.uav.speed_be_mps);
  const auto s43 = simulate_leg(sc.energy, 43, 0, 0, 0.0, 1e9, a, b, sc.uav.speed_be_mps);
  EXPECT_NE(l0.leg_energy_j, l1.leg_energy_j);
  EXPECT_NE(l0.leg_energy_j, s43.leg_energy_j);
}

TEST(SimulatedLeg, DepletionStopsPartWayAtTheEnergyFraction) {
  const auto sc = toy();
  const common::Vec2 a = sc.tour_point(0);
  const common::Vec2 b = sc.tour_point(1);
  const double need = reference_leg(sc, 5, 3, a, b, sc.uav.speed_br_mps, 1e9).energy_j;
  const double left = 0.25 * need;
  const FlightResult r = simulate_leg(sc.energy, 5, 0, 3, 50.0, left, a, b, sc.uav.speed_br_mps);
  ASSERT_TRUE(r.depleted);
  const double length = common::distance(a, b);
  EXPECT_DOUBLE_EQ(r.leg_energy_j, need);
  EXPECT_EQ(r.energy_j, 0.0);
  EXPECT_NEAR(r.end_time_s, 50.0 + 0.25 * length / sc.uav.speed_br_mps, 1e-9);
  EXPECT_NEAR(r.distance_m, 0.25 * length, 1e-9);
  EXPECT_NEAR(r.position.x, a.x + 0.25 * (b.x - a.x), 1e-9);
  EXPECT_NEAR(r.position.y, a.y + 0.25 * (b.y - a.y), 1e-9);
}

TEST(SimulatedUav, LegsDrawConsecutiveStreamsAndCarryTimeEnergyAndPosition) {
  const auto sc = toy();
  ManualScheduler sched;
  SimulatedUav uav(config(sc, 9), sched);
  EXPECT_EQ(uav.sim_time_s(), 0.0);
  EXPECT_EQ(uav.energy_j(), sc.uav.battery_j);
  EXPECT_EQ(uav.position().x, sc.tour_point(0).x);

  double t = 0.0;
  double e = sc.uav.battery_j;
  for (int j = 0; j < 2; ++j) {
    const auto from = sc.tour_point(j);
    const auto to = sc.tour_point(j + 1);
    const auto ref = reference_leg(sc, 9, static_cast<std::uint64_t>(j), from, to, sc.uav.speed_be_mps, e);
    ASSERT_FALSE(ref.depleted);
    bool called = false;
    FlightResult got;
    uav.fly_to(to, sc.uav.speed_be_mps, [&](const FlightResult& r) {
      called = true;
      got = r;
    });
    // The state moves at once; `done` waits for the scheduler, at the leg's end time.
    EXPECT_FALSE(called);
    ASSERT_EQ(sched.pending(), 1u);
    t += ref.duration_s;
    e -= ref.energy_j;
    EXPECT_DOUBLE_EQ(sched.run_one(), t);
    ASSERT_TRUE(called);
    EXPECT_DOUBLE_EQ(got.end_time_s, t);
    EXPECT_DOUBLE_EQ(got.energy_j, e);
    EXPECT_DOUBLE_EQ(uav.sim_time_s(), t);
    EXPECT_DOUBLE_EQ(uav.energy_j(), e);
    EXPECT_EQ(uav.position().x, to.x);
    EXPECT_EQ(uav.position().y, to.y);
    EXPECT_EQ(uav.legs_flown(), static_cast<std::uint64_t>(j + 1));
  }
}

TEST(SimulatedUav, WaitingCostsNothingAndRechargeFillsTheBattery) {
  const auto sc = toy();
  ManualScheduler sched;
  SimulatedUav uav(config(sc, 2), sched);
  uav.fly_to(sc.tour_point(1), sc.uav.speed_be_mps, [](const FlightResult&) {});
  const double t1 = sched.run_one();
  const double e1 = uav.energy_j();
  ASSERT_LT(e1, sc.uav.battery_j);

  int waits = 0;
  uav.wait_until(t1 + 250.0, [&] { ++waits; });
  EXPECT_DOUBLE_EQ(sched.run_one(), t1 + 250.0);
  EXPECT_EQ(waits, 1);
  EXPECT_DOUBLE_EQ(uav.sim_time_s(), t1 + 250.0);
  EXPECT_EQ(uav.energy_j(), e1);
  // Waiting for a time already past does not turn the clock back.
  uav.wait_until(10.0, [&] { ++waits; });
  EXPECT_DOUBLE_EQ(sched.run_one(), t1 + 250.0);
  EXPECT_EQ(waits, 2);

  uav.recharge(sc.recharge_s, [] {});
  EXPECT_DOUBLE_EQ(sched.run_one(), t1 + 250.0 + sc.recharge_s);
  EXPECT_EQ(uav.energy_j(), sc.uav.battery_j);
  EXPECT_EQ(uav.legs_flown(), 1u);
}

TEST(SimulatedUav, RejectsBadInputAndFlyingWhenDepleted) {
  auto sc = toy();
  ManualScheduler sched;
  auto bad = config(sc, 1);
  bad.battery_j = 0.0;
  EXPECT_THROW(SimulatedUav(bad, sched), InputError);

  auto tiny = config(sc, 1);
  tiny.battery_j = 1.0;  // 1 J: empty after a few millimetres
  SimulatedUav uav(tiny, sched);
  EXPECT_THROW(uav.fly_to(sc.tour_point(1), 0.0, [](const FlightResult&) {}), InputError);
  FlightResult r;
  uav.fly_to(sc.tour_point(1), sc.uav.speed_be_mps, [&](const FlightResult& x) { r = x; });
  sched.run_all();
  EXPECT_TRUE(r.depleted);
  EXPECT_EQ(uav.energy_j(), 0.0);
  EXPECT_THROW(uav.fly_to(sc.tour_point(2), sc.uav.speed_be_mps, [](const FlightResult&) {}), InputError);
}

// ---------------------------------------------------------------------------------------
// MissionExecutor

/// One callback of the executor, flattened for comparison.
struct Event {
  enum Kind { kState, kStatus, kFinished } kind;
  double t_s = 0.0;
  int k = 0;
  double energy_j = 0.0;
  Phase phase = Phase::kAtTaskNode;
  RendezvousStatus status = RendezvousStatus::kArrived;
  std::uint64_t request_id = 0;
  std::string node;
};

/// A toy mission with the simulated UAV, recording every callback.
struct Harness {
  explicit Harness(common::Scenario s, std::uint64_t seed = 1, const common::Disturbances& d = {},
                   bool await_charger = false)
      : sc(std::move(s)), uav(config(sc, seed, d), sched) {
    MissionExecutor::Callbacks cb;
    cb.on_state = [this](const StateReport& r) {
      events.push_back({Event::kState, r.t_s, r.k, r.energy_j, r.phase, {}, r.request_id, {}});
      last_xy = r.xy;
    };
    cb.on_rendezvous_status = [this](const StatusReport& r) {
      events.push_back({Event::kStatus, r.t_s, r.k, 0.0, {}, r.status, 0, r.node});
    };
    cb.on_finished = [this](const MissionResult& r) {
      events.push_back({Event::kFinished, r.total_time_s, r.final_k, r.energy_j, {}, {}, 0, r.outcome});
    };
    exec = std::make_unique<MissionExecutor>(sc, uav, cb, await_charger);
  }

  Command forward(Action a = Action::kForwardBe) const {
    Command c;
    c.request_id = exec->pending_request();
    c.k = exec->k();
    c.action = a;
    return c;
  }
  Command rendezvous(const common::Vec2& p, double meet_time_s, const std::string& node,
                     Action a = Action::kRendezvousBe) const {
    Command c = forward(a);
    c.rendezvous_xy = p;
    c.meet_time_s = meet_time_s;
    c.rendezvous_node = node;
    return c;
  }

  common::Scenario sc;
  ManualScheduler sched;
  SimulatedUav uav;
  std::unique_ptr<MissionExecutor> exec;
  std::vector<Event> events;
  common::Vec2 last_xy;
};

void expect_state(const Event& e, Phase phase, int k, double t_s, double energy_j, std::uint64_t request_id = 0) {
  EXPECT_EQ(e.kind, Event::kState);
  EXPECT_EQ(e.phase, phase) << to_string(e.phase) << " instead of " << to_string(phase);
  EXPECT_EQ(e.k, k);
  EXPECT_DOUBLE_EQ(e.t_s, t_s);
  EXPECT_DOUBLE_EQ(e.energy_j, energy_j);
  EXPECT_EQ(e.request_id, request_id);
}

void expect_status(const Event& e, RendezvousStatus s, int k, double t_s, const std::string& node) {
  EXPECT_EQ(e.kind, Event::kStatus);
  EXPECT_EQ(e.status, s) << to_string(e.status) << " instead of " << to_string(s);
  EXPECT_EQ(e.k, k);
  EXPECT_DOUBLE_EQ(e.t_s, t_s);
  EXPECT_EQ(e.node, node);
}

TEST(MissionExecutor, NamesOfActionsPhasesAndStatusesAreTheWireNames) {
  EXPECT_STREQ(to_string(Action::kForwardBe), "forward_be");
  EXPECT_STREQ(to_string(Action::kForwardBr), "forward_br");
  EXPECT_STREQ(to_string(Action::kRendezvousBe), "rendezvous_be");
  EXPECT_STREQ(to_string(Action::kRendezvousBr), "rendezvous_br");
  EXPECT_STREQ(to_string(Phase::kLandedWaiting), "landed_waiting");
  EXPECT_STREQ(to_string(RendezvousStatus::kCharging), "charging");
}

TEST(MissionExecutor, TourWithoutLegsIsRefused) {
  auto sc = toy();
  sc.uav.tour.resize(1);
  ManualScheduler sched;
  SimulatedUav uav(config(sc, 1), sched);
  EXPECT_THROW(MissionExecutor(sc, uav, {}), InputError);
}

TEST(MissionExecutor, StartReportsTheFirstDecisionPointOnce) {
  Harness h(toy());
  EXPECT_FALSE(h.exec->waiting_for_command());
  h.exec->start();
  ASSERT_EQ(h.events.size(), 1u);
  expect_state(h.events[0], Phase::kAtTaskNode, 0, 0.0, h.sc.uav.battery_j, 1);
  EXPECT_EQ(h.last_xy.x, h.sc.tour_point(0).x);
  EXPECT_EQ(h.last_xy.y, h.sc.tour_point(0).y);
  EXPECT_TRUE(h.exec->waiting_for_command());
  EXPECT_EQ(h.exec->pending_request(), 1u);
  EXPECT_EQ(h.sched.pending(), 0u);
  EXPECT_THROW(h.exec->start(), InputError);
}

TEST(MissionExecutor, ForwardCommandFliesOneLegThenAsksForTheNextDecision) {
  Harness h(toy(), 11);
  h.exec->start();
  ASSERT_EQ(h.exec->on_command(h.forward(Action::kForwardBr)), "");
  // Accepted: a phase change at once, nothing pending, the leg's end waits for the clock.
  ASSERT_EQ(h.events.size(), 2u);
  expect_state(h.events[1], Phase::kFlying, 0, 0.0, h.sc.uav.battery_j);
  EXPECT_FALSE(h.exec->waiting_for_command());
  ASSERT_EQ(h.sched.pending(), 1u);

  const auto ref =
      reference_leg(h.sc, 11, 0, h.sc.tour_point(0), h.sc.tour_point(1), h.sc.uav.speed_br_mps, h.sc.uav.battery_j);
  ASSERT_FALSE(ref.depleted);
  EXPECT_DOUBLE_EQ(h.sched.run_one(), ref.duration_s);
  ASSERT_EQ(h.events.size(), 3u);
  expect_state(h.events[2], Phase::kAtTaskNode, 1, ref.duration_s, h.sc.uav.battery_j - ref.energy_j, 2);
  EXPECT_EQ(h.last_xy.x, h.sc.tour_point(1).x);
  EXPECT_EQ(h.exec->k(), 1);
  EXPECT_EQ(h.exec->pending_request(), 2u);
  // Best range: the leg took l / v_br.
  EXPECT_DOUBLE_EQ(ref.duration_s, common::distance(h.sc.tour_point(0), h.sc.tour_point(1)) / h.sc.uav.speed_br_mps);

  const auto& nodes = h.exec->result().nodes;
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].k, 0);
  EXPECT_EQ(nodes[0].t_s, 0.0);
  EXPECT_EQ(nodes[0].energy_j, h.sc.uav.battery_j);
  EXPECT_EQ(nodes[0].action, Action::kForwardBr);
  EXPECT_EQ(h.exec->result().legs_flown, 1u);
  EXPECT_DOUBLE_EQ(h.exec->result().distance_m, ref.length_m);
}

TEST(MissionExecutor, RejectsOutOfOrderAndMalformedCommandsAndChangesNothing) {
  Harness h(toy());
  // Nothing pending before start.
  EXPECT_EQ(h.exec->on_command(Command{1, 0, Action::kForwardBe, {}, {}, 0.0, false}), "no decision is pending");
  h.exec->start();
  const Command good = h.forward();

  Command wrong_id = good;
  wrong_id.request_id = 7;
  EXPECT_EQ(h.exec->on_command(wrong_id), "request id 7 does not match the pending 1");

  Command wrong_k = good;
  wrong_k.k = 2;
  EXPECT_EQ(h.exec->on_command(wrong_k), "k = 2 but the UAV is at tour node 0");

  Command bad_action = good;
  bad_action.action = static_cast<Action>(4);
  EXPECT_EQ(h.exec->on_command(bad_action), "unknown action 4");
  bad_action.action = static_cast<Action>(255);  // Action is one byte (rdv/common/action.hpp)
  EXPECT_EQ(h.exec->on_command(bad_action), "unknown action 255");

  const std::string bad_rdv = "rendezvous command with a non-finite point or a meet time before the decision";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.exec->on_command(h.rendezvous({nan, 0.0}, 100.0, "n1")), bad_rdv);
  EXPECT_EQ(h.exec->on_command(h.rendezvous({0.0, std::numeric_limits<double>::infinity()}, 100.0, "n1")), bad_rdv);
  EXPECT_EQ(h.exec->on_command(h.rendezvous({1000.0, 0.0}, nan, "n1")), bad_rdv);
  EXPECT_EQ(h.exec->on_command(h.rendezvous({1000.0, 0.0}, -1.0, "n1")), bad_rdv);

  // None of that moved the UAV or consumed the decision.
  EXPECT_EQ(h.events.size(), 1u);
  EXPECT_EQ(h.sched.pending(), 0u);
  EXPECT_EQ(h.exec->pending_request(), 1u);
  EXPECT_TRUE(h.exec->result().nodes.empty());

  // The right command is still accepted; a repeat of it (or an old one) is not.
  ASSERT_EQ(h.exec->on_command(good), "");
  EXPECT_EQ(h.exec->on_command(good), "no decision is pending");
  h.sched.run_one();
  ASSERT_EQ(h.exec->pending_request(), 2u);
  EXPECT_EQ(h.exec->on_command(good), "request id 1 does not match the pending 2");
  EXPECT_EQ(h.exec->result().nodes.size(), 1u);
  EXPECT_EQ(h.sched.pending(), 0u);
}

TEST(MissionExecutor, RendezvousLandsWaitsChargesAndLeavesFromAFullBattery) {
  Harness h(toy(), 4);
  const auto& sc = h.sc;
  const double B = sc.uav.battery_j;
  const common::Vec2 p{1000.0, 0.0};  // road node n1
  const double meet = 400.0;
  h.exec->start();
  ASSERT_EQ(h.exec->on_command(h.rendezvous(p, meet, "n1")), "");

  const auto leg0 = reference_leg(sc, 4, 0, sc.tour_point(0), p, sc.uav.speed_be_mps, B);
  const auto leg1 = reference_leg(sc, 4, 1, p, sc.tour_point(1), sc.uav.speed_be_mps, B);
  ASSERT_FALSE(leg0.depleted);
  ASSERT_LT(leg0.duration_s, meet);  // the UAV lands before the meeting time and waits
  const double done_t = meet + sc.recharge_s;

  ASSERT_EQ(h.events.size(), 2u);
  expect_state(h.events[1], Phase::kFlyingToRendezvous, 0, 0.0, B);

  EXPECT_DOUBLE_EQ(h.sched.run_one(), leg0.duration_s);  // a -> p
  ASSERT_EQ(h.events.size(), 4u);
  expect_status(h.events[2], RendezvousStatus::kArrived, 0, leg0.duration_s, "n1");
  expect_state(h.events[3], Phase::kLandedWaiting, 0, leg0.duration_s, B - leg0.energy_j);
  EXPECT_EQ(h.last_xy.x, p.x);
  EXPECT_EQ(h.last_xy.y, p.y);

  EXPECT_DOUBLE_EQ(h.sched.run_one(), meet);  // the UGV is due
  ASSERT_EQ(h.events.size(), 6u);
  expect_status(h.events[4], RendezvousStatus::kCharging, 0, meet, "n1");
  expect_state(h.events[5], Phase::kCharging, 0, meet, B - leg0.energy_j);

  EXPECT_DOUBLE_EQ(h.sched.run_one(), done_t);  // recharged
  ASSERT_EQ(h.events.size(), 8u);
  expect_status(h.events[6], RendezvousStatus::kDone, 0, done_t, "n1");
  expect_state(h.events[7], Phase::kFlying, 0, done_t, B);

  EXPECT_DOUBLE_EQ(h.sched.run_one(), done_t + leg1.duration_s);  // p -> a', leg stream 1
  ASSERT_EQ(h.events.size(), 9u);
  expect_state(h.events[8], Phase::kAtTaskNode, 1, done_t + leg1.duration_s, B - leg1.energy_j, 2);
  EXPECT_EQ(h.sched.pending(), 0u);

  const auto& r = h.exec->result();
  EXPECT_EQ(r.rendezvous_count, 1);
  EXPECT_EQ(r.legs_flown, 2u);
  EXPECT_DOUBLE_EQ(r.distance_m, leg0.length_m + leg1.length_m);
  ASSERT_EQ(r.nodes.size(), 1u);
  EXPECT_EQ(r.nodes[0].action, Action::kRendezvousBe);
  EXPECT_EQ(r.nodes[0].rendezvous_node, "n1");
  EXPECT_EQ(r.nodes[0].meet_time_s, meet);
  EXPECT_EQ(h.uav.legs_flown(), 2u);
}

TEST(MissionExecutor, RendezvousMeetingWhenTheUavLandsChargesOnArrival) {
  Harness h(toy(), 4);
  const common::Vec2 p{1000.0, 0.0};
  const auto leg0 = reference_leg(h.sc, 4, 0, h.sc.tour_point(0), p, h.sc.uav.speed_br_mps, h.sc.uav.battery_j);
  h.exec->start();
  // The UGV is there first: the meeting is the UAV's arrival, charging starts on landing.
  ASSERT_EQ(h.exec->on_command(h.rendezvous(p, leg0.duration_s, "n1", Action::kRendezvousBr)), "");
  h.sched.run_one();
  EXPECT_DOUBLE_EQ(h.sched.run_one(), leg0.duration_s);
  ASSERT_EQ(h.events.size(), 6u);
  expect_status(h.events[4], RendezvousStatus::kCharging, 0, leg0.duration_s, "n1");
}

// A rendezvous command is checked against the scenario before it is flown (docs/security.md):
// the point must be the road node it names, the meeting neither before the UAV can be there nor
// after the UGV could have driven anywhere.
TEST(MissionExecutor, RendezvousCommandsThePlannerCannotHaveComputedAreRejected) {
  Harness h(toy(), 4);
  const common::Vec2 p{1000.0, 0.0};  // road node n1
  const auto leg0 = reference_leg(h.sc, 4, 0, h.sc.tour_point(0), p, h.sc.uav.speed_be_mps, h.sc.uav.battery_j);
  h.exec->start();
  EXPECT_EQ(h.exec->on_command(h.rendezvous(p, 400.0, "r99")),
            "rendezvous point \"r99\" is not a road node of the scenario");
  EXPECT_EQ(h.exec->on_command(h.rendezvous({5e6, 5e6}, 400.0, "n1")),
            "rendezvous point (5000000.000000, 5000000.000000) is not where road node n1 is");
  const std::string before = h.exec->on_command(h.rendezvous(p, 0.5 * leg0.duration_s, "n1"));
  EXPECT_NE(before.find("is outside what the scenario allows for node n1"), std::string::npos) << before;
  // The roads of toy are 4 km long in all; at 4.5 m/s no UGV drive takes longer than 889 s.
  const std::string after = h.exec->on_command(h.rendezvous(p, 2000.0, "n1"));
  EXPECT_NE(after.find("is outside what the scenario allows for node n1"), std::string::npos) << after;
  EXPECT_EQ(h.exec->pending_request(), 1u);  // nothing was flown
  EXPECT_EQ(h.exec->on_command(h.rendezvous(p, 880.0, "n1")), "");
}

TEST(MissionExecutor, ForwardOnlyMissionCompletesWithTheTourTotals) {
  auto sc = toy();
  sc.uav.battery_j = 1e8;  // never runs out
  Harness h(sc, 3);
  h.exec->start();
  double t = 0.0;
  double e = sc.uav.battery_j;
  for (int k = 0; k < sc.legs(); ++k) {
    ASSERT_TRUE(h.exec->waiting_for_command());
    ASSERT_EQ(h.exec->on_command(h.forward()), "");
    const auto ref = reference_leg(sc, 3, static_cast<std::uint64_t>(k), sc.tour_point(k), sc.tour_point(k + 1),
                                   sc.uav.speed_be_mps, e);
    t += ref.duration_s;
    e -= ref.energy_j;
    h.sched.run_one();
  }
  EXPECT_TRUE(h.exec->finished());
  EXPECT_FALSE(h.exec->waiting_for_command());
  const auto& r = h.exec->result();
  EXPECT_EQ(r.outcome, "completed");
  EXPECT_DOUBLE_EQ(r.total_time_s, t);
  EXPECT_DOUBLE_EQ(r.energy_j, e);
  EXPECT_NEAR(r.distance_m, sc.tour_length_m(), 1e-9);
  EXPECT_EQ(r.final_k, sc.legs());
  EXPECT_EQ(r.legs_flown, static_cast<std::uint64_t>(sc.legs()));
  EXPECT_EQ(r.rendezvous_count, 0);
  EXPECT_EQ(r.nodes.size(), static_cast<std::size_t>(sc.legs()));
  EXPECT_EQ(r.xy.x, sc.tour_point(sc.legs()).x);

  // Last two callbacks: the completed phase change, then the outcome (once).
  ASSERT_GE(h.events.size(), 2u);
  expect_state(h.events[h.events.size() - 2], Phase::kCompleted, sc.legs(), t, e);
  EXPECT_EQ(h.events.back().kind, Event::kFinished);
  EXPECT_EQ(h.events.back().node, "completed");
  int finished = 0;
  for (const auto& ev : h.events) finished += ev.kind == Event::kFinished;
  EXPECT_EQ(finished, 1);
  EXPECT_EQ(h.exec->on_command(Command{r.nodes.size() + 1, sc.legs(), Action::kForwardBe, {}, {}, 0.0, false}),
            "the mission is over");
}

TEST(MissionExecutor, DepletionOnAForwardLegEndsTheMissionWhereTheBatteryEmpties) {
  const auto sc = toy();  // 60 kJ: about two and a half forward legs
  const std::uint64_t seed = 1;
  // Reference: forward best-endurance legs from the full battery until one depletes.
  double t = 0.0;
  double e = sc.uav.battery_j;
  double dist = 0.0;
  int depleted_k = -1;
  common::LegFlight last;
  for (int k = 0; k < sc.legs(); ++k) {
    last = reference_leg(sc, seed, static_cast<std::uint64_t>(k), sc.tour_point(k), sc.tour_point(k + 1),
                         sc.uav.speed_be_mps, e);
    dist += last.flown_m;
    if (last.depleted) {
      t += last.flown_s;
      depleted_k = k;
      break;
    }
    t += last.duration_s;
    e -= last.energy_j;
  }
  ASSERT_GE(depleted_k, 1) << "the toy battery is expected to run out after the first leg";
  // The battery empties after the fraction e / leg energy of the leg (constant power).
  EXPECT_NEAR(last.flown_s, e / last.energy_j * last.duration_s, 1e-9);

  Harness h(sc, seed);
  h.exec->start();
  for (int k = 0; k <= depleted_k; ++k) {
    ASSERT_EQ(h.exec->on_command(h.forward()), "") << "k = " << k;
    h.sched.run_one();
  }
  EXPECT_TRUE(h.exec->finished());
  const auto& r = h.exec->result();
  EXPECT_EQ(r.outcome, "uav_depleted");
  EXPECT_DOUBLE_EQ(r.total_time_s, t);
  EXPECT_DOUBLE_EQ(r.distance_m, dist);
  EXPECT_EQ(r.energy_j, 0.0);
  EXPECT_EQ(r.final_k, depleted_k);
  EXPECT_EQ(r.legs_flown, static_cast<std::uint64_t>(depleted_k + 1));
  EXPECT_EQ(r.nodes.size(), static_cast<std::size_t>(depleted_k + 1));
  const auto at = common::lerp(sc.tour_point(depleted_k), sc.tour_point(depleted_k + 1), last.flown_m / last.length_m);
  EXPECT_NEAR(r.xy.x, at.x, 1e-9);
  EXPECT_NEAR(r.xy.y, at.y, 1e-9);

  ASSERT_GE(h.events.size(), 2u);
  expect_state(h.events[h.events.size() - 2], Phase::kDepleted, depleted_k, t, 0.0);
  EXPECT_EQ(h.events.back().kind, Event::kFinished);
  EXPECT_EQ(h.events.back().node, "uav_depleted");
  EXPECT_EQ(h.sched.pending(), 0u);
  EXPECT_EQ(h.exec->on_command(h.forward()), "the mission is over");
}

TEST(MissionExecutor, DepletionOnTheWayToARendezvousAbortsIt) {
  auto sc = toy();
  const common::Vec2 p{3000.0, 0.0};  // road node n3, far from the first task point
  const auto need = reference_leg(sc, 6, 0, sc.tour_point(0), p, sc.uav.speed_be_mps, 1e9);
  sc.uav.battery_j = 0.5 * need.energy_j;
  Harness h(sc, 6);
  h.exec->start();
  ASSERT_EQ(h.exec->on_command(h.rendezvous(p, 800.0, "n3")), "");
  h.sched.run_one();
  const double t_empty = 0.5 * need.duration_s;
  ASSERT_EQ(h.events.size(), 5u);
  expect_status(h.events[2], RendezvousStatus::kAborted, 0, t_empty, "n3");
  expect_state(h.events[3], Phase::kDepleted, 0, t_empty, 0.0);
  EXPECT_EQ(h.events[4].kind, Event::kFinished);
  EXPECT_EQ(h.exec->result().outcome, "uav_depleted");
  EXPECT_NEAR(h.exec->result().distance_m, 0.5 * need.length_m, 1e-9);
  EXPECT_EQ(h.exec->result().rendezvous_count, 1);
  EXPECT_EQ(h.sched.pending(), 0u);  // no wait, no recharge
}

TEST(MissionExecutor, StopEndsReportingMidLegAndRefusesAPendingDecision) {
  {
    Harness h(toy());
    h.exec->start();
    ASSERT_EQ(h.exec->on_command(h.forward()), "");
    h.exec->stop();
    h.sched.run_all();  // the leg ends, but nothing follows
    EXPECT_EQ(h.events.size(), 2u);
    EXPECT_FALSE(h.exec->finished());
    EXPECT_FALSE(h.exec->waiting_for_command());
  }
  {
    Harness h(toy());
    h.exec->start();
    h.exec->stop();
    EXPECT_EQ(h.exec->on_command(h.forward()), "the mission was stopped");
    EXPECT_EQ(h.sched.pending(), 0u);
    EXPECT_EQ(h.events.size(), 1u);
  }
  {
    // Stopped while landed: the rendezvous goes no further.
    Harness h(toy());
    h.exec->start();
    ASSERT_EQ(h.exec->on_command(h.rendezvous({1000.0, 0.0}, 400.0, "n1")), "");
    h.sched.run_one();  // arrived
    h.exec->stop();
    const auto n = h.events.size();
    h.sched.run_all();
    EXPECT_EQ(h.events.size(), n);
  }
}

// ---------------------------------------------------------------------------------------
// A charge needs a charger (docs/distributed.md): with await_charger, the UAV charges only
// after the UGV it meets has reported its arrival at the rendezvous node.

/// A harness that awaits the charger, commanded to meet at n1 at sim time 400 s, landed there.
struct ChargerHarness : Harness {
  static constexpr double kMeet = 400.0;
  ChargerHarness() : Harness(toy(), 4, {}, true) {
    exec->start();
    EXPECT_EQ(exec->on_command(rendezvous({1000.0, 0.0}, kMeet, "n1")), "");
    sched.run_one();  // landed at n1, before the meet time
  }
  bool charged() const {
    for (const Event& e : events)
      if (e.kind == Event::kStatus && e.status == RendezvousStatus::kCharging) return true;
    return false;
  }
};

TEST(MissionExecutor, AwaitingTheChargerNoChargeBeforeTheUgvArrives) {
  ChargerHarness h;
  EXPECT_FALSE(h.exec->waiting_for_charger());
  EXPECT_DOUBLE_EQ(h.sched.run_one(), ChargerHarness::kMeet);  // the meet time: no UGV
  EXPECT_TRUE(h.exec->waiting_for_charger());
  EXPECT_FALSE(h.charged());
  EXPECT_EQ(h.sched.pending(), 0u);  // landed, waiting: nothing scheduled
  EXPECT_FALSE(h.exec->finished());
  EXPECT_EQ(h.uav.energy_j(), h.sc.uav.battery_j - reference_leg(h.sc, 4, 0, h.sc.tour_point(0), {1000.0, 0.0},
                                                                 h.sc.uav.speed_be_mps, h.sc.uav.battery_j)
                                                       .energy_j);
}

TEST(MissionExecutor, AwaitingTheChargerAnArrivalBeforeTheMeetChargesAtTheMeetExactlyAsWithout) {
  Harness today(toy(), 4);
  today.exec->start();
  ASSERT_EQ(today.exec->on_command(today.rendezvous({1000.0, 0.0}, ChargerHarness::kMeet, "n1")), "");
  today.sched.run_all();
  ChargerHarness h;
  EXPECT_EQ(h.exec->on_charger_arrived("n1", 350.0), "");
  h.sched.run_all();
  ASSERT_EQ(h.events.size(), today.events.size());
  for (std::size_t i = 0; i < h.events.size(); ++i) {
    EXPECT_EQ(h.events[i].kind, today.events[i].kind) << i;
    EXPECT_EQ(h.events[i].t_s, today.events[i].t_s) << i;  // bit-identical
    EXPECT_EQ(h.events[i].energy_j, today.events[i].energy_j) << i;
    EXPECT_EQ(h.events[i].phase, today.events[i].phase) << i;
    EXPECT_EQ(h.events[i].status, today.events[i].status) << i;
  }
  expect_status(h.events[4], RendezvousStatus::kCharging, 0, ChargerHarness::kMeet, "n1");
  EXPECT_FALSE(h.exec->waiting_for_charger());
}

TEST(MissionExecutor, AwaitingTheChargerAnArrivalAfterTheMeetChargesFromTheArrival) {
  ChargerHarness h;
  h.sched.run_one();  // the meet time
  ASSERT_TRUE(h.exec->waiting_for_charger());
  const double arrival = 450.0;
  EXPECT_EQ(h.exec->on_charger_arrived("n1", arrival), "");
  EXPECT_FALSE(h.exec->waiting_for_charger());
  EXPECT_DOUBLE_EQ(h.sched.run_one(), arrival);
  ASSERT_EQ(h.events.size(), 6u);
  expect_status(h.events[4], RendezvousStatus::kCharging, 0, arrival, "n1");
  EXPECT_EQ(h.events[5].phase, Phase::kCharging);
  EXPECT_DOUBLE_EQ(h.sched.run_one(), arrival + h.sc.recharge_s);
  expect_status(h.events[6], RendezvousStatus::kDone, 0, arrival + h.sc.recharge_s, "n1");
  expect_state(h.events[7], Phase::kFlying, 0, arrival + h.sc.recharge_s, h.sc.uav.battery_j);  // full
  // The charge has started: a repeated arrival is ignored.
  EXPECT_EQ(h.exec->on_charger_arrived("n1", arrival), "no rendezvous is under way");
}

// A fleet's UGV reports at once, before this UAV's meet time, when its charger frees for this UAV
// only after it (another UAV charging first): the charge starts at that later time, not at the meet.
TEST(MissionExecutor, AwaitingTheChargerAnArrivalReportedEarlyForALaterTimeChargesFromThatTime) {
  ChargerHarness h;
  const double free_at = 700.0;  // after the meet time (400 s), reported before it
  EXPECT_EQ(h.exec->on_charger_arrived("n1", free_at), "");
  EXPECT_DOUBLE_EQ(h.sched.run_one(), ChargerHarness::kMeet);
  EXPECT_FALSE(h.charged()) << "not at the meet time: the charger is not free before 700 s";
  EXPECT_DOUBLE_EQ(h.sched.run_one(), free_at);
  ASSERT_EQ(h.events.size(), 6u);
  expect_status(h.events[4], RendezvousStatus::kCharging, 0, free_at, "n1");
  EXPECT_DOUBLE_EQ(h.sched.run_one(), free_at + h.sc.recharge_s);
  expect_status(h.events[6], RendezvousStatus::kDone, 0, free_at + h.sc.recharge_s, "n1");
}

TEST(MissionExecutor, AwaitingTheChargerAnArrivalElsewhereOrWithoutARendezvousIsIgnored) {
  {
    Harness h(toy(), 4, {}, true);
    h.exec->start();
    EXPECT_EQ(h.exec->on_charger_arrived("n1", 0.0), "no rendezvous is under way");
  }
  ChargerHarness h;
  EXPECT_EQ(h.exec->on_charger_arrived("n2", 350.0), "the rendezvous under way is at n1, not n2");
  EXPECT_EQ(h.exec->on_charger_arrived("n1", std::numeric_limits<double>::quiet_NaN()), "non-finite arrival time");
  h.sched.run_all();
  EXPECT_TRUE(h.exec->waiting_for_charger());
  EXPECT_FALSE(h.charged());
  // Without await_charger the executor takes no arrivals.
  Harness today(toy(), 4);
  today.exec->start();
  ASSERT_EQ(today.exec->on_command(today.rendezvous({1000.0, 0.0}, ChargerHarness::kMeet, "n1")), "");
  EXPECT_EQ(today.exec->on_charger_arrived("n1", 350.0), "no rendezvous is under way");
}

TEST(MissionExecutor, ChargerMissingAbortsTheRendezvousAndEndsTheMission) {
  ChargerHarness h;
  EXPECT_EQ(h.exec->charger_missing("charger_missing: too early"), "not waiting for the charger");
  h.sched.run_one();  // the meet time
  const std::string reason = "charger_missing: ugv1 did not report its arrival at n1 within 30 s";
  const auto n = h.events.size();
  EXPECT_EQ(h.exec->charger_missing(reason), "");
  ASSERT_EQ(h.events.size(), n + 2);  // aborted, then the outcome (no phase: it stays landed)
  expect_status(h.events[n], RendezvousStatus::kAborted, 0, ChargerHarness::kMeet, "n1");
  EXPECT_EQ(h.events[n + 1].kind, Event::kFinished);
  EXPECT_EQ(h.events[n + 1].node, "aborted");
  EXPECT_TRUE(h.exec->finished());
  EXPECT_FALSE(h.exec->waiting_for_charger());
  EXPECT_EQ(h.exec->result().outcome, "aborted");
  EXPECT_EQ(h.exec->result().reason, reason);
  EXPECT_DOUBLE_EQ(h.exec->result().total_time_s, ChargerHarness::kMeet);
  EXPECT_EQ(h.exec->charger_missing(reason), "not waiting for the charger");
  EXPECT_EQ(h.exec->on_charger_arrived("n1", 500.0), "no rendezvous is under way");
  EXPECT_EQ(h.sched.pending(), 0u);
  EXPECT_FALSE(h.charged());
}

TEST(MissionExecutor, RestartForgetsTheChargerWait) {
  ChargerHarness h;
  h.sched.run_one();
  ASSERT_TRUE(h.exec->waiting_for_charger());
  h.uav.restart(4, 0);
  h.exec->restart();
  EXPECT_FALSE(h.exec->waiting_for_charger());
  EXPECT_EQ(h.exec->charger_missing("charger_missing: x"), "not waiting for the charger");
  h.exec->start();
  EXPECT_EQ(h.exec->on_charger_arrived("n1", 0.0), "no rendezvous is under way");
}

// ---------------------------------------------------------------------------------------
// SimulatedUav under disturbances (docs/simulation.md, "Disturbances")

TEST(SimulatedUav, ExtraTaskPointIsFlownOnTheLegIntoTheNextTourNodeWithThatLegsDraw) {
  const auto sc = toy();
  const common::Vec2 a = sc.tour_point(0);
  const common::Vec2 b = sc.tour_point(1);
  const common::Vec2 x{a.x + 300.0, a.y + 400.0};
  const double v = sc.uav.speed_be_mps;
  ManualScheduler sched;
  SimulatedUav uav(config(sc, 9, common::parse_disturbances({"extra_task:0:" + std::to_string(x.x) + ":" +
                                                             std::to_string(x.y)})),
                   sched);
  uav.flying_into_tour_node(1);
  FlightResult got;
  uav.fly_to(b, v, [&](const FlightResult& r) { got = r; });
  sched.run_one();
  // Two straight parts a -> x -> b, both with leg 0's draw (the energy model of one leg).
  const common::LegDraw draw = common::leg_draw(sc.energy, 9, 0, 0);
  const double l1 = common::distance(a, x), l2 = common::distance(x, b);
  const double e1 = common::leg_energy_j(sc.energy, v, l1, draw), e2 = common::leg_energy_j(sc.energy, v, l2, draw);
  ASSERT_EQ(uav.last_leg_parts().size(), 2u);
  EXPECT_FALSE(got.depleted);
  EXPECT_DOUBLE_EQ(got.distance_m, l1 + l2);
  EXPECT_DOUBLE_EQ(got.end_time_s, l1 / v + l2 / v);
  EXPECT_DOUBLE_EQ(got.leg_energy_j, e1 + e2);
  EXPECT_DOUBLE_EQ(uav.energy_j(), sc.uav.battery_j - e1 - e2);
  EXPECT_EQ(uav.position().x, b.x);
  EXPECT_EQ(uav.position().y, b.y);
  // The extra distance over the planned leg, and its time and energy.
  const auto planned = reference_leg(sc, 9, 0, a, b, v, sc.uav.battery_j);
  EXPECT_GT(got.distance_m - planned.length_m, 0.0);
  EXPECT_NEAR((got.end_time_s - planned.duration_s) * v, got.distance_m - planned.length_m, 1e-9);
  EXPECT_NEAR(got.leg_energy_j / got.distance_m, planned.energy_j / planned.length_m, 1e-9);
  // It is still one leg: the next one draws stream 1, as without the disturbance.
  EXPECT_EQ(uav.legs_flown(), 1u);
  uav.flying_into_tour_node(2);
  uav.fly_to(sc.tour_point(2), v, [&](const FlightResult& r) { got = r; });
  sched.run_one();
  EXPECT_EQ(uav.last_leg_parts().size(), 1u);
  EXPECT_DOUBLE_EQ(got.leg_energy_j, reference_leg(sc, 9, 1, b, sc.tour_point(2), v, 1e12).energy_j);
}

TEST(SimulatedUav, ExtraTaskIsNotFlownOnTheWayToARendezvousAndCanDeplete) {
  const auto sc = toy();
  const auto d = common::parse_disturbances({"extra_task:0:0:50000"});
  ManualScheduler sched;
  SimulatedUav uav(config(sc, 3, d), sched);
  const common::Vec2 p{1000.0, 0.0};
  uav.fly_to(p, sc.uav.speed_be_mps, [](const FlightResult&) {});  // no flying_into_tour_node: a meeting point
  sched.run_one();
  EXPECT_EQ(uav.last_leg_parts().size(), 1u);
  EXPECT_EQ(uav.position().x, p.x);
  // From p into tour node 1 through (0, 50 km): empty on the way out, part-way along the first part.
  uav.flying_into_tour_node(1);
  FlightResult got;
  uav.fly_to(sc.tour_point(1), sc.uav.speed_be_mps, [&](const FlightResult& r) { got = r; });
  sched.run_one();
  ASSERT_EQ(uav.last_leg_parts().size(), 1u);
  const auto& part = uav.last_leg_parts()[0];
  EXPECT_TRUE(got.depleted);
  EXPECT_EQ(part.to.y, 50000.0);
  EXPECT_DOUBLE_EQ(got.distance_m, part.flown_m);
  EXPECT_LT(got.distance_m, common::distance(p, part.to));
  EXPECT_EQ(uav.energy_j(), 0.0);
}

TEST(SimulatedUav, EnergyBiasScalesEveryLegsEnergy) {
  const auto sc = toy();
  ManualScheduler sched;
  SimulatedUav uav(config(sc, 5, common::parse_disturbances({"uav_energy_bias:1.25"})), sched);
  const auto ref = reference_leg(sc, 5, 0, sc.tour_point(0), sc.tour_point(1), sc.uav.speed_br_mps, sc.uav.battery_j);
  FlightResult got;
  uav.fly_to(sc.tour_point(1), sc.uav.speed_br_mps, [&](const FlightResult& r) { got = r; });
  sched.run_one();
  EXPECT_DOUBLE_EQ(got.leg_energy_j, 1.25 * ref.energy_j);
  EXPECT_DOUBLE_EQ(got.end_time_s, ref.duration_s);  // time is not disturbed
  // A UGV disturbance does not touch the UAV; an extra task outside the scenario's tour is refused.
  SimulatedUav plain(config(sc, 5, common::parse_disturbances({"ugv_speed:0.5"})), sched);
  plain.fly_to(sc.tour_point(1), sc.uav.speed_br_mps, [&](const FlightResult& r) { got = r; });
  sched.run_one();
  EXPECT_DOUBLE_EQ(got.leg_energy_j, ref.energy_j);
  EXPECT_THROW(config(sc, 5, common::parse_disturbances({"extra_task:" + std::to_string(sc.legs()) + ":0:0"})),
               InputError);
}

TEST(MissionExecutor, TheNextDecisionPointReportsTheExtraTasksTimeAndEnergy) {
  const auto sc = toy();
  const common::Vec2 x{sc.tour_point(1).x, sc.tour_point(1).y + 500.0};
  Harness h(sc, 2, common::parse_disturbances({"extra_task:0:" + std::to_string(x.x) + ":" + std::to_string(x.y)}));
  h.exec->start();
  ASSERT_EQ(h.exec->on_command(h.forward()), "");
  h.sched.run_one();
  const common::LegDraw draw = common::leg_draw(sc.energy, 2, 0, 0);
  const double v = sc.uav.speed_be_mps;
  const double l1 = common::distance(sc.tour_point(0), x), l2 = common::distance(x, sc.tour_point(1));
  ASSERT_TRUE(h.exec->waiting_for_command());
  EXPECT_EQ(h.exec->k(), 1);
  const Event& e = h.events.back();
  EXPECT_EQ(e.k, 1);
  EXPECT_DOUBLE_EQ(e.t_s, l1 / v + l2 / v);
  EXPECT_DOUBLE_EQ(e.energy_j, sc.uav.battery_j - common::leg_energy_j(sc.energy, v, l1, draw) -
                                   common::leg_energy_j(sc.energy, v, l2, draw));
  EXPECT_DOUBLE_EQ(h.exec->result().distance_m, l1 + l2);
}

}  // namespace
}  // namespace rdv::uav
