// Unit tests of rdv_ugv_core (rdv::ugv): the simulated UGV's patrol and rendezvous-detour
// timeline on the toy road network, and the UGV executor's decision ordering, rendezvous
// status timeline and input validation. No DDS, no wall-clock timing.
//
// Toy road network (scenarios/toy.json): n0 (0, 0) - n1 (1000, 0) - n2 (2000, 0) - n3 (3000, 0),
// spur n2 - n4 (2000, 1000). The UGV patrols n0 <-> n3 at 4.5 m/s from n0 (so it heads to n3
// first); a rendezvous recharge takes 300 s.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/world.hpp"
#include "rdv/ugv/shared_ugv.hpp"
#include "rdv/ugv/simulated_ugv.hpp"
#include "rdv/ugv/ugv_executor.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::ugv {
namespace {

constexpr double kSpeed = 4.5;
constexpr int kN0 = 0, kN1 = 1, kN2 = 2, kN3 = 3, kN4 = 4;

std::unique_ptr<common::World> toy_world() {
  return std::make_unique<common::World>(common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"));
}

common::Vec2 xy(const common::World& w, const common::UgvState& s) { return w.graph.position_xy(s.position); }

#define EXPECT_AT(world, state, ex, ey, heading) \
  do {                                           \
    const common::Vec2 p_ = xy(world, state);    \
    EXPECT_NEAR(p_.x, ex, 1e-9);                 \
    EXPECT_NEAR(p_.y, ey, 1e-9);                 \
    EXPECT_EQ((state).heading_task, heading);    \
  } while (0)

/// Collects scheduled callbacks with their sim times; run_all() runs them in time order
/// (stable for equal times), like the event-driven pacing of the node.
class ManualScheduler final : public Scheduler {
 public:
  void at_sim_time(double t_s, std::function<void()> fn) override { items_.push_back({t_s, std::move(fn)}); }
  std::vector<double> times() const {
    std::vector<double> t;
    for (const auto& i : items_) t.push_back(i.first);
    return t;
  }
  void run_all() {
    auto items = std::move(items_);
    items_.clear();
    std::stable_sort(items.begin(), items.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& i : items) i.second();
  }

 private:
  std::vector<std::pair<double, std::function<void()>>> items_;
};

// ---------------------------------------------------------------------------------------
// SimulatedUgv

TEST(SimulatedUgv, PatrolsBetweenItsTaskNodesAtConstantSpeed) {
  const auto w = toy_world();
  ASSERT_EQ(w->scenario.ugv.speed_mps, kSpeed);
  SimulatedUgv ugv(*w);
  // Starts on n0 (task 0), so it heads to n3 (task 1).
  EXPECT_AT(*w, ugv.state_at(0.0), 0.0, 0.0, 1);
  EXPECT_AT(*w, ugv.state_at(100.0), 450.0, 0.0, 1);
  EXPECT_AT(*w, ugv.state_at(500.0), 2250.0, 0.0, 1);
  // n3 reached at 3000 / 4.5 s: it turns back toward n0.
  EXPECT_AT(*w, ugv.state_at(1000.0), 1500.0, 0.0, 0);
  // One cycle is 6000 m (1333.3 s): at 1500 s it is 750 m past n0 again.
  EXPECT_AT(*w, ugv.state_at(1500.0), 750.0, 0.0, 1);
  EXPECT_EQ(ugv.phase_at(1500.0), Phase::kPatrolling);
  EXPECT_THROW(ugv.state_at(std::numeric_limits<double>::quiet_NaN()), InputError);
}

TEST(SimulatedUgv, DetourDrivesTheShortestPathWaitsChargesAndResumesThePatrol) {
  const auto w = toy_world();
  SimulatedUgv ugv(*w);
  EXPECT_AT(*w, ugv.state_at(100.0), 450.0, 0.0, 1);
  // Rendezvous at n4 decided at t0 = 100 s: 550 + 1000 + 1000 = 2550 m via n1, n2.
  const double t0 = 100.0;
  const double arrive = t0 + 2550.0 / kSpeed;  // 666.67 s
  const double meet = 800.0;
  const double depart = meet + 300.0;
  ugv.execute({t0, kN4, {kN1, kN2, kN4}, meet, depart});

  EXPECT_EQ(ugv.phase_at(t0 + 50.0), Phase::kDetouring);
  EXPECT_AT(*w, ugv.state_at(200.0), 900.0, 0.0, 1);     // still on n0-n1
  EXPECT_AT(*w, ugv.state_at(300.0), 1350.0, 0.0, 1);    // past n1
  EXPECT_AT(*w, ugv.state_at(500.0), 2000.0, 250.0, 1);  // up the spur
  EXPECT_EQ(ugv.phase_at(arrive - 1.0), Phase::kDetouring);
  EXPECT_EQ(ugv.phase_at(arrive + 1.0), Phase::kWaiting);
  EXPECT_AT(*w, ugv.state_at(700.0), 2000.0, 1000.0, 1);
  EXPECT_EQ(ugv.phase_at(meet), Phase::kCharging);
  EXPECT_EQ(ugv.phase_at(depart), Phase::kCharging);
  EXPECT_AT(*w, ugv.state_at(depart), 2000.0, 1000.0, 1);
  EXPECT_EQ(ugv.phase_at(depart + 1.0), Phase::kPatrolling);  // no return leg: patrol resumes at n4
  // After the recharge it resumes toward n3 (the task it was heading to) from n4.
  EXPECT_AT(*w, ugv.state_at(depart + 100.0), 2000.0, 550.0, 1);
  EXPECT_EQ(ugv.phase_at(depart + 100.0), Phase::kPatrolling);  // the detour is over
  EXPECT_AT(*w, ugv.state_at(depart + 300.0), 2350.0, 0.0, 1);
  // n3 at depart + 2000 / 4.5 s, then back toward n0.
  EXPECT_AT(*w, ugv.state_at(depart + 2000.0 / kSpeed + 100.0), 2550.0, 0.0, 0);
}

TEST(SimulatedUgv, LeavesAtTheOrdersDepartureTimeNotAfterTheScenariosRecharge) {
  const auto w = toy_world();
  ASSERT_EQ(w->scenario.recharge_s, 300.0);
  SimulatedUgv ugv(*w);
  // The plan's recharge (120 s) differs from the scenario's: the order's time wins.
  ugv.execute({100.0, kN4, {kN1, kN2, kN4}, 800.0, 920.0});
  EXPECT_EQ(ugv.phase_at(919.0), Phase::kCharging);
  EXPECT_EQ(ugv.phase_at(921.0), Phase::kPatrolling);
  EXPECT_AT(*w, ugv.state_at(1020.0), 2000.0, 550.0, 1);
}

TEST(SimulatedUgv, AnEmptyPathMeansTheShortestOne) {
  const auto w = toy_world();
  SimulatedUgv ugv(*w);
  ugv.execute({100.0, kN4, {}, 800.0, 1100.0});
  EXPECT_AT(*w, ugv.state_at(500.0), 2000.0, 250.0, 1);
}

TEST(SimulatedUgv, RefusesOrdersItCannotDrive) {
  const auto w = toy_world();
  SimulatedUgv ugv(*w);
  ugv.state_at(100.0);
  // Before a time already reported.
  EXPECT_THROW(ugv.execute({50.0, kN4, {}, 800.0, 1100.0}), InputError);
  EXPECT_THROW(ugv.execute({std::numeric_limits<double>::infinity(), kN4, {}, 800.0, 1100.0}), InputError);
  // Unknown node.
  EXPECT_THROW(ugv.execute({100.0, 5, {}, 800.0, 1100.0}), InputError);
  EXPECT_THROW(ugv.execute({100.0, -1, {}, 800.0, 1100.0}), InputError);
  // Times out of order.
  EXPECT_THROW(ugv.execute({100.0, kN4, {}, 90.0, 1100.0}), InputError);
  EXPECT_THROW(ugv.execute({100.0, kN4, {}, 800.0, 700.0}), InputError);
  // A connected path that is not the shortest (back through n0 first).
  EXPECT_THROW(ugv.execute({100.0, kN4, {kN0, kN1, kN2, kN4}, 800.0, 1100.0}), InputError);
  // 2550 m cannot be driven in 500 s.
  EXPECT_THROW(ugv.execute({100.0, kN4, {kN1, kN2, kN4}, 600.0, 900.0}), InputError);
  // Nothing was taken: the UGV still patrols.
  EXPECT_EQ(ugv.phase_at(300.0), Phase::kPatrolling);
  EXPECT_AT(*w, ugv.state_at(300.0), 1350.0, 0.0, 1);
}

// ---------------------------------------------------------------------------------------
// SimulatedUgv under disturbances (docs/simulation.md, "Disturbances")

TEST(SimulatedUgv, StandsStillDuringAStopAndIsBehindByItsLengthAfterwards) {
  const auto w = toy_world();
  SimulatedUgv ugv(*w, common::parse_disturbances({"ugv_stop:100:50"}));
  EXPECT_AT(*w, ugv.state_at(60.0), 270.0, 0.0, 1);    // as planned before the stop
  EXPECT_AT(*w, ugv.state_at(100.0), 450.0, 0.0, 1);   // the stop begins
  EXPECT_AT(*w, ugv.state_at(130.0), 450.0, 0.0, 1);   // stands still
  EXPECT_AT(*w, ugv.state_at(150.0), 450.0, 0.0, 1);   // the stop ends
  EXPECT_AT(*w, ugv.state_at(250.0), 900.0, 0.0, 1);   // 50 s behind: where the plan has it at 200 s
  // n3 reached at 3000 / 4.5 + 50 s, then back toward n0.
  EXPECT_AT(*w, ugv.state_at(1050.0), 1500.0, 0.0, 0);
  // Asked once, at the end, it is where it is when asked step by step.
  SimulatedUgv once(*w, common::parse_disturbances({"ugv_stop:100:50"}));
  EXPECT_AT(*w, once.state_at(1050.0), 1500.0, 0.0, 0);
}

TEST(SimulatedUgv, PatrolsAtTheSpeedFactor) {
  const auto w = toy_world();
  SimulatedUgv ugv(*w, common::parse_disturbances({"ugv_speed:0.5"}));
  EXPECT_AT(*w, ugv.state_at(100.0), 225.0, 0.0, 1);
  EXPECT_AT(*w, ugv.state_at(1000.0), 2250.0, 0.0, 1);
  // The UAV's disturbances do not move the UGV.
  SimulatedUgv plain(*w, common::parse_disturbances({"extra_task:0:5:5", "uav_energy_bias:2"}));
  EXPECT_AT(*w, plain.state_at(100.0), 450.0, 0.0, 1);
}

TEST(SimulatedUgv, DrivesAnOrderedDetourAsPlannedAndIsDisturbedOnThePatrolAfterIt) {
  const auto w = toy_world();
  // A stop inside the detour (the UGV is committed to the meeting) and one after it.
  SimulatedUgv ugv(*w, common::parse_disturbances({"ugv_stop:300:100", "ugv_stop:1150:100"}));
  EXPECT_AT(*w, ugv.state_at(100.0), 450.0, 0.0, 1);
  ugv.execute({100.0, kN4, {kN1, kN2, kN4}, 800.0, 1100.0});
  EXPECT_AT(*w, ugv.state_at(300.0), 1350.0, 0.0, 1);    // as without disturbances
  EXPECT_AT(*w, ugv.state_at(500.0), 2000.0, 250.0, 1);
  EXPECT_AT(*w, ugv.state_at(1100.0), 2000.0, 1000.0, 1);
  // Resumes from n4 at 1100 s, stands still in [1150, 1250] s.
  EXPECT_AT(*w, ugv.state_at(1200.0), 2000.0, 775.0, 1);
  EXPECT_AT(*w, ugv.state_at(1300.0), 2000.0, 550.0, 1);  // 100 s behind the undisturbed 1200 s
}

// ---------------------------------------------------------------------------------------
// UgvExecutor

struct Harness {
  Harness() : w(toy_world()), ugv(*w) {
    UgvExecutor::Callbacks cb;
    cb.on_state = [this](const StateAnswer& a) { answers.push_back(a); };
    cb.on_rendezvous_status = [this](const StatusReport& s) { statuses.push_back(s); };
    exec = std::make_unique<UgvExecutor>(*w, ugv, sched, cb);
  }

  Plan plan(std::uint64_t id, int k, double t0, int node, std::vector<int> path, double meet) const {
    return {id, k, t0, node, std::move(path), meet, w->scenario.recharge_s};
  }

  std::unique_ptr<common::World> w;
  SimulatedUgv ugv;
  ManualScheduler sched;
  std::unique_ptr<UgvExecutor> exec;
  std::vector<StateAnswer> answers;
  std::vector<StatusReport> statuses;
};

TEST(UgvExecutor, AnswersTheFirstDecisionPointAtOnce) {
  Harness h;
  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  ASSERT_EQ(h.answers.size(), 1u);
  EXPECT_EQ(h.answers[0].k, 0);
  EXPECT_EQ(h.answers[0].t_s, 100.0);
  EXPECT_EQ(h.answers[0].phase, Phase::kPatrolling);
  EXPECT_AT(*h.w, h.answers[0].state, 450.0, 0.0, 1);
  EXPECT_EQ(h.exec->decisions_applied(), 0);
}

TEST(UgvExecutor, HoldsALaterDecisionPointUntilTheEarlierDecisionIsKnown) {
  Harness h;
  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  // The UAV's next decision point overtakes the planner's command for k = 0.
  ASSERT_EQ(h.exec->on_decision_point(1, 500.0, 2), "");
  EXPECT_EQ(h.answers.size(), 1u);
  ASSERT_EQ(h.exec->on_command(0, 1, false), "");
  EXPECT_EQ(h.exec->decisions_applied(), 1);
  ASSERT_EQ(h.answers.size(), 2u);
  EXPECT_EQ(h.answers[1].k, 1);
  EXPECT_EQ(h.answers[1].t_s, 500.0);
  EXPECT_AT(*h.w, h.answers[1].state, 2250.0, 0.0, 1);
  EXPECT_TRUE(h.statuses.empty());
}

TEST(UgvExecutor, CommandForAnotherRequestIdIsNotApplied) {
  Harness h;
  // A command that arrives before the decision point, but answers another request.
  ASSERT_EQ(h.exec->on_command(0, 7, false), "");
  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  EXPECT_EQ(h.exec->decisions_applied(), 0);
  // Now the answered request id is known: a mismatching command is refused outright.
  EXPECT_EQ(h.exec->on_command(0, 8, false), "request id 8 does not match the decision point answered at k = 0");
  ASSERT_EQ(h.exec->on_command(0, 1, false), "");
  EXPECT_EQ(h.exec->decisions_applied(), 1);
  EXPECT_EQ(h.exec->rendezvous_done(), 0);
}

/// What one rendezvous at k = 0 gives (decided at t0 = 100 s, meet at n4 at 800 s, then the
/// decision point k = 1 at 1200 s), with the three inputs after the first answer delivered in
/// the order `order` (0: the rendezvous command, 1: its plan, 2: the decision point k = 1).
struct RendezvousRun {
  std::vector<int> answer_k;
  std::vector<double> answer_t;
  std::vector<common::Vec2> answer_xy;
  std::vector<int> answer_heading;
  std::vector<Phase> answer_phase;
  std::vector<double> scheduled;  ///< sim times of the status reports, as scheduled
  std::vector<StatusReport> statuses;
  int applied = 0;
  int rendezvous = 0;
};

RendezvousRun run_rendezvous(const std::array<int, 3>& order) {
  Harness h;
  EXPECT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  for (int step : order) {
    std::string why;
    if (step == 0) why = h.exec->on_command(0, 1, true);
    if (step == 1) why = h.exec->on_plan(h.plan(1, 0, 100.0, kN4, {kN1, kN2, kN4}, 800.0));
    if (step == 2) why = h.exec->on_decision_point(1, 1200.0, 2);
    EXPECT_EQ(why, "") << "step " << step;
  }
  RendezvousRun r;
  for (const auto& a : h.answers) {
    r.answer_k.push_back(a.k);
    r.answer_t.push_back(a.t_s);
    r.answer_xy.push_back(xy(*h.w, a.state));
    r.answer_heading.push_back(a.state.heading_task);
    r.answer_phase.push_back(a.phase);
  }
  r.scheduled = h.sched.times();
  EXPECT_TRUE(h.statuses.empty()) << "statuses are reported at their sim times, through the scheduler";
  h.sched.run_all();
  r.statuses = h.statuses;
  r.applied = h.exec->decisions_applied();
  r.rendezvous = h.exec->rendezvous_done();
  return r;
}

TEST(UgvExecutor, RendezvousTimelineAndTheNextAnswer) {
  const RendezvousRun r = run_rendezvous({0, 1, 2});
  EXPECT_EQ(r.applied, 1);
  EXPECT_EQ(r.rendezvous, 1);
  ASSERT_EQ(r.answer_k.size(), 2u);
  EXPECT_EQ(r.answer_k[1], 1);
  EXPECT_EQ(r.answer_t[1], 1200.0);
  // 100 s after leaving n4 (800 + 300 s), on the spur back to n2, still heading to n3; the
  // detour is over, so the UGV reports itself patrolling.
  EXPECT_NEAR(r.answer_xy[1].x, 2000.0, 1e-9);
  EXPECT_NEAR(r.answer_xy[1].y, 550.0, 1e-9);
  EXPECT_EQ(r.answer_heading[1], 1);
  EXPECT_EQ(r.answer_phase[1], Phase::kPatrolling);

  // Arrived after the 2550 m drive, charging at the meet time, done after the recharge.
  const double arrive = 100.0 + 2550.0 / kSpeed;
  ASSERT_EQ(r.scheduled.size(), 3u);
  EXPECT_NEAR(r.scheduled[0], arrive, 1e-9);
  EXPECT_EQ(r.scheduled[1], 800.0);
  EXPECT_EQ(r.scheduled[2], 1100.0);
  ASSERT_EQ(r.statuses.size(), 3u);
  const std::array<RendezvousStatus, 3> kinds{RendezvousStatus::kArrived, RendezvousStatus::kCharging,
                                              RendezvousStatus::kDone};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.statuses[i].status, kinds[i]) << i;
    EXPECT_EQ(r.statuses[i].plan_id, 1u);
    EXPECT_EQ(r.statuses[i].k, 0);
    EXPECT_EQ(r.statuses[i].t_s, r.scheduled[i]);
  }
}

TEST(UgvExecutor, ArrivalOrderOfCommandPlanAndNextDecisionPointChangesNothing) {
  const RendezvousRun ref = run_rendezvous({0, 1, 2});
  std::array<int, 3> order{0, 1, 2};
  int permutations = 0;
  do {
    ++permutations;
    const RendezvousRun r = run_rendezvous(order);
    SCOPED_TRACE(testing::Message() << "order " << order[0] << order[1] << order[2]);
    EXPECT_EQ(r.answer_k, ref.answer_k);
    EXPECT_EQ(r.answer_t, ref.answer_t);
    ASSERT_EQ(r.answer_xy.size(), ref.answer_xy.size());
    for (std::size_t i = 0; i < r.answer_xy.size(); ++i) {
      EXPECT_EQ(r.answer_xy[i].x, ref.answer_xy[i].x);
      EXPECT_EQ(r.answer_xy[i].y, ref.answer_xy[i].y);
    }
    EXPECT_EQ(r.answer_heading, ref.answer_heading);
    EXPECT_EQ(r.answer_phase, ref.answer_phase);
    EXPECT_EQ(r.scheduled, ref.scheduled);
    EXPECT_EQ(r.applied, 1);
    EXPECT_EQ(r.rendezvous, 1);
  } while (std::next_permutation(order.begin(), order.end()));
  EXPECT_EQ(permutations, 6);
}

TEST(UgvExecutor, RendezvousCommandWaitsForItsPlan) {
  Harness h;
  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  ASSERT_EQ(h.exec->on_command(0, 1, true), "");
  ASSERT_EQ(h.exec->on_decision_point(1, 1200.0, 2), "");
  EXPECT_EQ(h.exec->decisions_applied(), 0);
  EXPECT_EQ(h.answers.size(), 1u);
  EXPECT_TRUE(h.sched.times().empty());
  // A plan for another tour node does not unblock k = 0.
  ASSERT_EQ(h.exec->on_plan(h.plan(2, 1, 1200.0, kN4, {}, 1800.0)), "");
  EXPECT_EQ(h.exec->decisions_applied(), 0);
  ASSERT_EQ(h.exec->on_plan(h.plan(1, 0, 100.0, kN4, {kN1, kN2, kN4}, 800.0)), "");
  EXPECT_EQ(h.exec->decisions_applied(), 1);
  EXPECT_EQ(h.answers.size(), 2u);
}

TEST(UgvExecutor, RejectsMalformedAndOutOfOrderInput) {
  Harness h;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Decision points (toy: K = 4 legs).
  EXPECT_EQ(h.exec->on_decision_point(-1, 0.0, 1), "k = -1 outside [0, 4)");
  EXPECT_EQ(h.exec->on_decision_point(4, 0.0, 1), "k = 4 outside [0, 4)");
  EXPECT_EQ(h.exec->on_decision_point(0, nan, 1), "non-finite or negative sim time");
  EXPECT_EQ(h.exec->on_decision_point(0, -1.0, 1), "non-finite or negative sim time");
  EXPECT_EQ(h.exec->on_decision_point(0, 0.0, 0), "a decision point needs a non-zero request id");
  // Commands.
  EXPECT_EQ(h.exec->on_command(4, 1, false), "k = 4 outside [0, 4)");
  // Plans.
  EXPECT_EQ(h.exec->on_plan(h.plan(1, 9, 0.0, kN4, {}, 10.0)), "plan k = 9 outside [0, 4)");
  EXPECT_EQ(h.exec->on_plan(h.plan(1, 0, 0.0, 17, {}, 10.0)), "plan names an unknown road node");
  const std::string bad_times = "plan times are not finite or out of order";
  EXPECT_EQ(h.exec->on_plan(h.plan(1, 0, nan, kN4, {}, 10.0)), bad_times);
  EXPECT_EQ(h.exec->on_plan(h.plan(1, 0, 0.0, kN4, {}, nan)), bad_times);
  EXPECT_EQ(h.exec->on_plan(h.plan(1, 0, 20.0, kN4, {}, 10.0)), bad_times);
  Plan negative_recharge = h.plan(1, 0, 0.0, kN4, {}, 10.0);
  negative_recharge.recharge_s = -1.0;
  EXPECT_EQ(h.exec->on_plan(negative_recharge), bad_times);
  EXPECT_TRUE(h.answers.empty());

  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  ASSERT_EQ(h.exec->on_command(0, 1, true), "");
  // The same request with another action, and a second plan for k = 0, are refused.
  EXPECT_EQ(h.exec->on_command(0, 1, false), "a different command for k = 0 was already received");
  ASSERT_EQ(h.exec->on_plan(h.plan(1, 0, 100.0, kN4, {kN1, kN2, kN4}, 800.0)), "");
  EXPECT_EQ(h.exec->decisions_applied(), 1);
  // Decided: k = 0 is closed for commands; a decision point earlier than the last one is refused.
  EXPECT_EQ(h.exec->on_command(0, 1, true), "k = 0 is already decided");
  EXPECT_EQ(h.exec->on_decision_point(1, 50.0, 2), "sim time 50.000000 s is before an earlier decision point");
  ASSERT_EQ(h.exec->on_decision_point(1, 1200.0, 2), "");
  ASSERT_EQ(h.exec->on_plan(h.plan(2, 1, 1200.0, kN4, {}, 1800.0)), "");
  EXPECT_EQ(h.exec->on_plan(h.plan(3, 1, 1200.0, kN4, {}, 1900.0)), "a different plan for k = 1 was already received");
  EXPECT_EQ(h.answers.size(), 2u);
  EXPECT_EQ(h.exec->rendezvous_done(), 1);
}

TEST(UgvExecutor, DuplicatesAreAcceptedAndIgnored) {
  Harness h;
  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  EXPECT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");  // DDS redelivery
  EXPECT_EQ(h.answers.size(), 1u);
  ASSERT_EQ(h.exec->on_command(0, 1, true), "");
  EXPECT_EQ(h.exec->on_command(0, 1, true), "");
  const Plan p = h.plan(1, 0, 100.0, kN4, {kN1, kN2, kN4}, 800.0);
  ASSERT_EQ(h.exec->on_plan(p), "");
  EXPECT_EQ(h.exec->on_plan(p), "");  // the latched plan seen again after it was carried out
  EXPECT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  EXPECT_EQ(h.exec->rendezvous_done(), 1);
  EXPECT_EQ(h.exec->decisions_applied(), 1);
  EXPECT_EQ(h.answers.size(), 1u);
  EXPECT_EQ(h.sched.times().size(), 3u);
}

TEST(UgvExecutor, PlanTheVehicleCannotDriveIsAbortedAndThrows) {
  Harness h;
  ASSERT_EQ(h.exec->on_decision_point(0, 100.0, 1), "");
  ASSERT_EQ(h.exec->on_command(0, 1, true), "");
  // Connected, but not the shortest road path from the UGV's position.
  EXPECT_THROW(h.exec->on_plan(h.plan(5, 0, 100.0, kN4, {kN0, kN1, kN2, kN4}, 800.0)), InputError);
  ASSERT_EQ(h.statuses.size(), 1u);
  EXPECT_EQ(h.statuses[0].status, RendezvousStatus::kAborted);
  EXPECT_EQ(h.statuses[0].plan_id, 5u);
  EXPECT_EQ(h.statuses[0].k, 0);
  EXPECT_EQ(h.statuses[0].t_s, 100.0);
  EXPECT_EQ(h.exec->decisions_applied(), 0);
  EXPECT_EQ(h.exec->rendezvous_done(), 0);
  EXPECT_TRUE(h.sched.times().empty());
  EXPECT_EQ(h.ugv.phase_at(300.0), Phase::kPatrolling);
}

// ---------------------------------------------------------------------------------------
// SharedUgv and FleetUgvExecutor (a UGV shared by several UAVs)

TEST(SharedUgv, OneUavsRendezvousIsTheSimulatedUgvsDetour) {
  const auto w = toy_world();
  SharedUgv shared(*w, {}, 1);
  SimulatedUgv single(*w);
  // At t = 100 the UGV is 450 m along n0 -> n3; meet at n2 at 800 s, charge 300 s.
  EXPECT_AT(*w, shared.answer(100.0), 450.0, 0.0, 1);
  const SharedUgv::Commit c = shared.commit({100.0, kN2, 800.0, 300.0});
  single.execute({100.0, kN2, {}, 800.0, 1100.0});
  EXPECT_FALSE(c.conflict);
  EXPECT_NEAR(c.charger_s, 100.0 + 1550.0 / kSpeed, 1e-9);
  EXPECT_EQ(c.charge_s, 800.0);
  EXPECT_EQ(c.done_s, 1100.0);
  EXPECT_EQ(c.charger_wait_s, 0.0);
  EXPECT_EQ(shared.phase_at(200.0), Phase::kDetouring);
  EXPECT_EQ(shared.phase_at(500.0), Phase::kWaiting);
  EXPECT_EQ(shared.phase_at(900.0), Phase::kCharging);
  // Asked before it left, it answers where it resumes from; after, it is where the single UGV is.
  EXPECT_AT(*w, shared.answer(900.0), 2000.0, 0.0, 1);
  for (const double t : {1100.0, 1200.0, 1500.0}) {
    const common::Vec2 a = xy(*w, shared.answer(t));
    const common::Vec2 b = xy(*w, single.state_at(t));
    EXPECT_NEAR(a.x, b.x, 1e-9) << t;
    EXPECT_NEAR(a.y, b.y, 1e-9) << t;
  }
  EXPECT_EQ(shared.rendezvous(), 1);
}

TEST(SharedUgv, ASecondUavAtTheStopWaitsForTheChargerOrTakesTheSecondOne) {
  const auto w = toy_world();
  for (const int chargers : {1, 2}) {
    SCOPED_TRACE(chargers);
    SharedUgv g(*w, {}, chargers);
    (void)g.commit({100.0, kN2, 800.0, 300.0});
    const SharedUgv::Commit c = g.commit({200.0, kN2, 850.0, 300.0});
    EXPECT_TRUE(c.conflict);
    if (chargers == 1) {
      EXPECT_EQ(c.charger_s, 1100.0);
      EXPECT_EQ(c.charge_s, 1100.0);
      EXPECT_EQ(c.charger_wait_s, 250.0);
      EXPECT_EQ(c.done_s, 1400.0);
    } else {
      EXPECT_NEAR(c.charger_s, 100.0 + 1550.0 / kSpeed, 1e-9);
      EXPECT_EQ(c.charge_s, 850.0);
      EXPECT_EQ(c.charger_wait_s, 0.0);
      EXPECT_EQ(c.done_s, 1150.0);
    }
  }
  // Elsewhere, the UGV drives on from the point once it left: n2 -> n4 is 1000 m.
  SharedUgv g(*w, {}, 1);
  (void)g.commit({100.0, kN2, 800.0, 300.0});
  const SharedUgv::Commit c = g.commit({200.0, kN4, 900.0, 300.0});
  EXPECT_TRUE(c.conflict);
  EXPECT_NEAR(c.charger_s, 1100.0 + 1000.0 / kSpeed, 1e-9);
  EXPECT_EQ(c.charge_s, c.charger_s);
  EXPECT_THROW(SharedUgv(*w, {}, 0), InputError);
}

/// A FleetUgvExecutor on the toy world with `n` UAVs; answers and statuses recorded.
struct FleetHarness {
  explicit FleetHarness(int n, int chargers = 1)
      : w(toy_world()), ugv(*w, {}, chargers),
        exec(*w, ugv, sched, n,
             {.on_state = [this](int uav, const StateAnswer& a) { answers.push_back({uav, a}); },
              .on_rendezvous_status = [this](int uav, const StatusReport& s) { statuses.push_back({uav, s}); }}) {}
  std::vector<int> answered_uavs() const {
    std::vector<int> v;
    for (const auto& a : answers) v.push_back(a.first);
    return v;
  }
  std::unique_ptr<common::World> w;
  SharedUgv ugv;
  ManualScheduler sched;
  FleetUgvExecutor exec;
  std::vector<std::pair<int, StateAnswer>> answers;
  std::vector<std::pair<int, StatusReport>> statuses;
};

TEST(FleetUgvExecutor, AnswersInSimTimeOrderOnceEveryOtherUavIsPastIt) {
  FleetHarness h(2);
  // UAV 1 asks about t = 100 first: UAV 0 has not said where it is.
  EXPECT_EQ(h.exec.on_decision_point(1, 0, 100.0, 11), "");
  EXPECT_TRUE(h.answers.empty());
  // UAV 0 asks about t = 50: the earliest, answered at once; UAV 1 waits for its command.
  EXPECT_EQ(h.exec.on_decision_point(0, 0, 50.0, 21), "");
  ASSERT_EQ(h.answered_uavs(), (std::vector<int>{0}));
  EXPECT_EQ(h.answers[0].second.t_s, 50.0);
  EXPECT_EQ(h.exec.on_command(0, 0, 21, false), "");
  EXPECT_EQ(h.exec.decisions_applied(0), 1);
  // UAV 0 took off at 50 and may be back at a decision point before 100: UAV 1 still waits.
  h.exec.on_progress(0, 50.0);
  EXPECT_EQ(h.answers.size(), 1u);
  h.exec.on_progress(0, 120.0);  // past 100
  ASSERT_EQ(h.answered_uavs(), (std::vector<int>{0, 1}));
  EXPECT_EQ(h.answers[1].second.t_s, 100.0);
  EXPECT_AT(*h.w, h.answers[1].second.state, 450.0, 0.0, 1);
}

TEST(FleetUgvExecutor, EqualTimesGoByIndexAndAnEarlierDecisionPointComesFirst) {
  FleetHarness h(3);
  EXPECT_EQ(h.exec.on_decision_point(2, 0, 0.0, 3), "");
  EXPECT_EQ(h.exec.on_decision_point(1, 0, 0.0, 2), "");
  EXPECT_TRUE(h.answers.empty());
  EXPECT_EQ(h.exec.on_decision_point(0, 0, 0.0, 1), "");
  ASSERT_EQ(h.answered_uavs(), (std::vector<int>{0}));
  EXPECT_EQ(h.exec.on_command(0, 0, 1, false), "");
  ASSERT_EQ(h.answered_uavs(), (std::vector<int>{0, 1}));
  EXPECT_EQ(h.exec.on_command(1, 0, 2, false), "");
  EXPECT_EQ(h.exec.on_command(2, 0, 3, false), "");
  EXPECT_EQ(h.answered_uavs(), (std::vector<int>{0, 1, 2}));
}

TEST(FleetUgvExecutor, ARendezvousCommittedForOneUavIsInTheNextUavsAnswer) {
  FleetHarness h(2);
  EXPECT_EQ(h.exec.on_decision_point(0, 0, 100.0, 1), "");
  EXPECT_EQ(h.exec.on_decision_point(1, 0, 300.0, 2), "");
  ASSERT_EQ(h.answers.size(), 1u);
  // The plan may come before or after its command.
  EXPECT_EQ(h.exec.on_command(0, 0, 1, true), "");
  EXPECT_EQ(h.answers.size(), 1u) << "a rendezvous is carried out with its plan";
  EXPECT_EQ(h.exec.on_plan(0, {.plan_id = 7, .k = 0, .t0_s = 100.0, .node = kN2, .path = {}, .meet_time_s = 800.0,
                               .recharge_s = 300.0}),
            "");
  EXPECT_EQ(h.exec.rendezvous_done(), 1);
  ASSERT_EQ(h.answers.size(), 2u);
  // UAV 1 at 300: the UGV is on its way to n2, where it resumes from.
  EXPECT_EQ(h.answers[1].first, 1);
  EXPECT_AT(*h.w, h.answers[1].second.state, 2000.0, 0.0, 1);
  EXPECT_EQ(h.answers[1].second.phase, Phase::kDetouring);
  // UAV 0's statuses at their sim times.
  h.sched.run_all();
  ASSERT_EQ(h.statuses.size(), 3u);
  EXPECT_EQ(h.statuses[0].first, 0);
  EXPECT_EQ(h.statuses[0].second.plan_id, 7u);
  EXPECT_EQ(h.statuses[0].second.status, RendezvousStatus::kArrived);
  EXPECT_NEAR(h.statuses[0].second.t_s, 100.0 + 1550.0 / kSpeed, 1e-9);
  EXPECT_EQ(h.statuses[1].second.t_s, 800.0);
  EXPECT_EQ(h.statuses[2].second.t_s, 1100.0);
  // UAV 1 meets it at n2 too: it waits for the one charger.
  EXPECT_EQ(h.exec.on_command(1, 0, 2, true), "");
  EXPECT_EQ(h.exec.on_plan(1, {.plan_id = 8, .k = 0, .t0_s = 300.0, .node = kN2, .path = {}, .meet_time_s = 900.0,
                               .recharge_s = 300.0}),
            "");
  EXPECT_EQ(h.exec.conflicts(), 1);
  EXPECT_EQ(h.exec.charger_waits(), 1);
  EXPECT_EQ(h.exec.charger_wait_s(), 200.0);
  h.sched.run_all();
  ASSERT_EQ(h.statuses.size(), 6u);
  EXPECT_EQ(h.statuses[3].first, 1);
  EXPECT_EQ(h.statuses[3].second.t_s, 1100.0) << "arrived for UAV 1 when the charger is free";
}

TEST(FleetUgvExecutor, AFinishedUavOrAPacedClockHoldsNobody) {
  FleetHarness h(2);
  EXPECT_EQ(h.exec.on_decision_point(1, 0, 100.0, 2), "");
  EXPECT_TRUE(h.answers.empty());
  h.exec.on_clock(100.5, 1.0);  // the clock says every UAV is past 99.5 only
  EXPECT_TRUE(h.answers.empty());
  h.exec.on_clock(101.5, 1.0);
  EXPECT_EQ(h.answered_uavs(), (std::vector<int>{1}));

  FleetHarness f(2);
  EXPECT_EQ(f.exec.on_decision_point(1, 0, 100.0, 2), "");
  f.exec.on_finished(0);
  EXPECT_EQ(f.answered_uavs(), (std::vector<int>{1}));
  EXPECT_EQ(f.exec.on_decision_point(0, 1, 200.0, 5), "the UAV's mission is over");
}

TEST(FleetUgvExecutor, RejectsMalformedInputAndIgnoresDuplicates) {
  FleetHarness h(2);
  EXPECT_EQ(h.exec.on_decision_point(2, 0, 0.0, 1), "unknown UAV index 2");
  EXPECT_EQ(h.exec.on_decision_point(0, 99, 0.0, 1), "k = 99 outside [0, 4)");
  EXPECT_EQ(h.exec.on_decision_point(0, 0, -1.0, 1), "non-finite or negative sim time");
  EXPECT_EQ(h.exec.on_decision_point(0, 0, 0.0, 0), "a decision point needs a non-zero request id");
  EXPECT_EQ(h.exec.on_decision_point(0, 0, 10.0, 1), "");
  EXPECT_EQ(h.exec.on_decision_point(0, 0, 10.0, 1), "") << "a duplicate is ignored";
  EXPECT_EQ(h.exec.on_decision_point(1, 0, 20.0, 2), "");
  ASSERT_EQ(h.answers.size(), 1u);
  EXPECT_EQ(h.exec.on_command(0, 0, 9, false),
            "request id 9 does not match the decision point answered at k = 0");
  EXPECT_EQ(h.exec.on_command(0, 0, 1, false), "");
  EXPECT_EQ(h.exec.on_command(0, 0, 1, false), "k = 0 is already decided");
  EXPECT_EQ(h.exec.on_plan(1, {.plan_id = 3, .k = 0, .t0_s = 20.0, .node = 99, .path = {}, .meet_time_s = 30.0,
                               .recharge_s = 1.0}),
            "plan names an unknown road node");
  EXPECT_EQ(h.exec.on_plan(1, {.plan_id = 3, .k = 0, .t0_s = 20.0, .node = kN2, .path = {}, .meet_time_s = 10.0,
                               .recharge_s = 1.0}),
            "plan times are not finite or out of order");
  // UAV 0 is past 20 once UAV 1 was answered at 20: a decision point before it is a broken rule.
  h.exec.on_progress(0, 30.0);
  ASSERT_EQ(h.answers.size(), 2u);
  EXPECT_EQ(h.exec.on_decision_point(0, 1, 15.0, 4), "sim time 15.000000 s is before a decision point already answered");
}

}  // namespace
}  // namespace rdv::ugv
