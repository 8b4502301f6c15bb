// Unit tests of the mission planner (rdv::mission::MissionPlanner) on its own: pairing a UAV
// decision point with the UGV's report of the same sim time, plans and plan ids, rendezvous
// requests, rejections, outcome, summary and abort. No DDS, no vehicles: the messages are
// written by hand. Toy scenario (scenarios/toy.json): 4 legs, a 60 kJ battery, T = 300 s.
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/mission/greedy.hpp"
#include "rdv/mission/mission_planner.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using nlohmann::json;

std::shared_ptr<const common::World> toy() {
  static const auto w = std::make_shared<const common::World>(
      common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "toy.json"));
  return w;
}

/// A planner with everything it sends and logs captured, in order.
struct Harness {
  explicit Harness(const Decider& d, MissionConfig cfg = {})
      : planner(d, std::move(cfg),
                {.send_command = [this](const CommandOut& c) {
                   commands.push_back(c);
                   order.push_back("command");
                 },
                 .send_plan = [this](const PlanOut& p) {
                   plans.push_back(p);
                   order.push_back("plan");
                 },
                 .log = [this](const json& r) { log.push_back(r); },
                 .finished = [this](const json& s) { summaries.push_back(s); }}) {}

  /// The rejection records logged so far for message `what`.
  std::vector<json> rejected(const std::string& what) const {
    std::vector<json> out;
    for (const auto& r : log)
      if (r.at("kind") == "rejected" && r.at("message") == what) out.push_back(r);
    return out;
  }

  std::vector<CommandOut> commands;
  std::vector<PlanOut> plans;
  std::vector<std::string> order;
  std::vector<json> log;
  std::vector<json> summaries;
  MissionPlanner planner;
};

DecisionPoint point(std::uint64_t request, int k, double t, double energy) {
  return {request, k, t, energy, toy()->scenario.tour_point(k)};
}

UgvReport ugv_at(double t) { return {t, toy()->patrol.advance(toy()->ugv_start(), t)}; }

const double kFull = 60000.0;  // toy battery [J]

TEST(MissionPlanner, PairsADecisionPointWithTheUgvReportOfTheSameSimTimeInEitherOrder) {
  const GreedyDecider forward(toy(), 0.0);  // always forward at best range
  ASSERT_EQ(toy()->scenario.uav.battery_j, kFull);
  // Decision point first, then reports: an earlier or later UGV time does not pair.
  Harness a(forward);
  EXPECT_EQ(a.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  EXPECT_TRUE(a.commands.empty());
  EXPECT_EQ(a.planner.on_ugv_state(ugv_at(10.0)), "");
  EXPECT_TRUE(a.commands.empty()) << "a UGV report of another sim time must not answer the decision";
  EXPECT_EQ(a.planner.on_ugv_state(ugv_at(0.0)), "");
  ASSERT_EQ(a.commands.size(), 1u);
  // Report first, then the decision point.
  Harness b(forward);
  EXPECT_EQ(b.planner.on_ugv_state(ugv_at(0.0)), "");
  EXPECT_TRUE(b.commands.empty());
  EXPECT_EQ(b.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(b.commands.size(), 1u);
  for (const auto* h : {&a, &b}) {
    const CommandOut& c = h->commands[0];
    EXPECT_EQ(c.request_id, 1u);
    EXPECT_EQ(c.k, 0);
    EXPECT_EQ(c.t_s, 0.0);
    EXPECT_EQ(c.action, planner::Action::kForwardBr);
    EXPECT_EQ(c.plan_id, 0u);
    EXPECT_EQ(c.rendezvous_node, -1);
    ASSERT_EQ(h->planner.records().size(), 1u);
    const auto& e = h->planner.records()[0].event;
    EXPECT_EQ(e.u, common::decision_uniform(1, 0, 0));
    EXPECT_EQ(e.level_u, common::level_uniform(1, 0, 0));
    EXPECT_EQ(e.ugv.position.from, toy()->ugv_start().position.from);
  }
  // The report held for t = 10 answers the next decision point at t = 10 at once.
  EXPECT_EQ(a.planner.on_decision_point(point(2, 1, 10.0, 0.9 * kFull)), "");
  ASSERT_EQ(a.commands.size(), 2u);
  EXPECT_EQ(a.commands[1].k, 1);
  EXPECT_EQ(a.planner.records()[0].event.end_time_s, 10.0);
  EXPECT_TRUE(a.planner.records()[0].ended);
}

TEST(MissionPlanner, RendezvousSendsThePlanBeforeTheCommandWithIncreasingPlanIds) {
  const GreedyDecider always(toy(), 1.0);  // rendezvous whenever the battery is not full
  const auto& w = *toy();
  const auto& sc = w.scenario;
  Harness h(always);
  ASSERT_EQ(h.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(h.planner.on_ugv_state(ugv_at(0.0)), "");
  ASSERT_EQ(h.commands.size(), 1u);
  EXPECT_EQ(h.commands[0].action, planner::Action::kForwardBr);  // full battery: forward
  EXPECT_TRUE(h.plans.empty());
  for (int k = 1; k <= 2; ++k) {
    const double t = 400.0 * k;
    const UgvReport ugv = ugv_at(t);
    ASSERT_EQ(h.planner.on_ugv_state(ugv), "");
    ASSERT_EQ(h.planner.on_decision_point(point(static_cast<std::uint64_t>(k + 1), k, t, 0.5 * kFull)), "");
    ASSERT_EQ(h.plans.size(), static_cast<std::size_t>(k));
    ASSERT_EQ(h.commands.size(), static_cast<std::size_t>(k + 1));
    const PlanOut& p = h.plans.back();
    const CommandOut& c = h.commands.back();
    const auto rp = common::solve_rendezvous(w.graph, sc.tour_point(k), sc.tour_point(k + 1), ugv.state.position,
                                             sc.uav.speed_br_mps, sc.ugv.speed_mps);
    EXPECT_EQ(p.plan_id, static_cast<std::uint64_t>(k));  // 1, 2, ...
    EXPECT_EQ(c.plan_id, p.plan_id);
    EXPECT_EQ(c.action, planner::Action::kRendezvousBr);
    EXPECT_EQ(p.k, k);
    EXPECT_EQ(p.t_s, t);
    EXPECT_EQ(p.node, rp.node);
    EXPECT_EQ(c.rendezvous_node, rp.node);
    EXPECT_EQ(p.path, rp.ugv_path);
    EXPECT_EQ(p.meet_time_s, t + rp.meet_after_s);
    EXPECT_EQ(c.meet_time_s, p.meet_time_s);
    EXPECT_EQ(p.recharge_s, sc.recharge_s);
    EXPECT_EQ(p.ugv_start.position.from, ugv.state.position.from);
    EXPECT_EQ(p.ugv_start.position.offset_m, ugv.state.position.offset_m);
    EXPECT_EQ(h.planner.records().back().plan_id, p.plan_id);
  }
  EXPECT_EQ((std::vector<std::string>{"command", "plan", "command", "plan", "command"}), h.order);
  EXPECT_EQ(h.planner.rendezvous_count(), 2);
  // Statuses for the plans issued are accepted (and logged), from either vehicle.
  EXPECT_EQ(h.planner.on_rendezvous_status({"uav1", 1, 500.0, common::RendezvousStatus::kArrived}), "");
  EXPECT_EQ(h.planner.on_rendezvous_status({"ugv1", 2, 900.0, common::RendezvousStatus::kDone}), "");
  int statuses = 0;
  for (const auto& r : h.log)
    if (r.at("kind") == "rendezvous_status") ++statuses;
  EXPECT_EQ(statuses, 2);
}

TEST(MissionPlanner, RejectsWhatThisMissionNeverAskedFor) {
  const GreedyDecider forward(toy(), 0.0);
  const int K = toy()->scenario.legs();
  Harness h(forward);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(h.planner.on_decision_point(point(0, 0, 0.0, kFull)), "");  // request id 0
  EXPECT_NE(h.planner.on_decision_point({1, -1, 0.0, kFull, {0, 0}}), "");
  EXPECT_NE(h.planner.on_decision_point({1, K, 0.0, kFull, {0, 0}}), "");
  EXPECT_NE(h.planner.on_decision_point(point(1, 1, 0.0, kFull)), "");  // the next decision is at k = 0
  EXPECT_NE(h.planner.on_decision_point(point(1, 0, 0.0, 1.01 * kFull)), "");
  EXPECT_NE(h.planner.on_decision_point(point(1, 0, nan, kFull)), "");
  EXPECT_NE(h.planner.on_decision_point({1, 0, 0.0, kFull, {nan, 0.0}}), "");
  EXPECT_EQ(h.rejected("uav_state").size(), 7u);
  // A UGV report out of range, a rendezvous request for a tour node that does not exist.
  auto bad = ugv_at(0.0);
  bad.state.heading_task = 99;
  EXPECT_NE(h.planner.on_ugv_state(bad), "");
  EXPECT_NE(h.planner.on_rendezvous_request(K, 0.0, kFull, "test"), "");
  EXPECT_NE(h.planner.on_rendezvous_request(-1, 0.0, kFull, "test"), "");
  // Statuses for plans never issued, or from a vehicle that is not in this mission.
  EXPECT_NE(h.planner.on_rendezvous_status({"uav1", 0, 0.0, common::RendezvousStatus::kArrived}), "");
  EXPECT_NE(h.planner.on_rendezvous_status({"uav1", 1, 0.0, common::RendezvousStatus::kArrived}), "");
  EXPECT_NE(h.planner.on_rendezvous_status({"uav7", 1, 0.0, common::RendezvousStatus::kArrived}), "");
  EXPECT_EQ(h.rejected("ugv_state").size(), 1u);
  EXPECT_EQ(h.rejected("rendezvous_request").size(), 2u);
  ASSERT_EQ(h.rejected("rendezvous_status").size(), 3u);
  EXPECT_NE(h.rejected("rendezvous_status")[2].at("reason").get<std::string>().find("uav7"), std::string::npos);
  // None of it changed the mission: the first real decision point is still k = 0.
  EXPECT_TRUE(h.commands.empty());
  ASSERT_EQ(h.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  // A second decision point while one is pending; the pending one again is a duplicate.
  EXPECT_NE(h.planner.on_decision_point(point(2, 0, 0.0, kFull)), "");
  EXPECT_EQ(h.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(h.planner.on_ugv_state(ugv_at(0.0)), "");
  ASSERT_EQ(h.commands.size(), 1u);
  // The decided request again (a restarted UAV asks again): answered with the same command.
  EXPECT_EQ(h.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(h.commands.size(), 2u);
  EXPECT_EQ(h.commands[1].request_id, h.commands[0].request_id);
  EXPECT_EQ(h.commands[1].action, h.commands[0].action);
  // Sim time before the last decision; an outcome that does not fit the mission.
  EXPECT_NE(h.planner.on_ugv_state(ugv_at(-1.0)), "");
  EXPECT_NE(h.planner.on_uav_outcome({"landed", 10.0, 100.0, kFull, 0, {}}), "");
  EXPECT_NE(h.planner.on_uav_outcome({"completed", 10.0, 100.0, kFull, 0, {}}), "");  // 1 of K decisions
  EXPECT_NE(h.planner.on_uav_outcome({"uav_depleted", nan, 100.0, 0.0, 0, {}}), "");
  EXPECT_EQ(h.rejected("outcome").size(), 3u);
  EXPECT_FALSE(h.planner.finished());
  for (const auto& r : h.log) {
    if (r.at("kind") == "rejected") {
      EXPECT_FALSE(r.at("reason").get<std::string>().empty());
    }
  }
}

TEST(MissionPlanner, ARendezvousRequestIsHonouredAtTheFirstUndecidedNodeOnce) {
  const GreedyDecider forward(toy(), 0.0);
  Harness h(forward);
  ASSERT_EQ(h.planner.on_rendezvous_request(1, 0.0, kFull, "low battery"), "");
  for (int k = 0; k < 3; ++k) {
    const double t = 400.0 * k;
    ASSERT_EQ(h.planner.on_ugv_state(ugv_at(t)), "");
    ASSERT_EQ(h.planner.on_decision_point(point(static_cast<std::uint64_t>(k + 1), k, t, kFull * (1.0 - 0.2 * k))), "");
  }
  ASSERT_EQ(h.commands.size(), 3u);
  EXPECT_EQ(h.commands[0].action, planner::Action::kForwardBr);
  EXPECT_EQ(h.commands[1].action, planner::Action::kRendezvousBe);  // forced, at best endurance
  EXPECT_EQ(h.commands[2].action, planner::Action::kForwardBr);     // back to the decider
  ASSERT_EQ(h.plans.size(), 1u);
  EXPECT_TRUE(h.planner.records()[1].forced);
  const json s = h.planner.summary();
  EXPECT_EQ(s.at("events")[1].at("forced_by_request"), true);
  EXPECT_FALSE(s.at("events")[0].contains("forced_by_request"));
  EXPECT_EQ(s.at("events")[1].at("rendezvous").at("plan_id"), 1);
  // A request for a node already decided is honoured at the next undecided one.
  ASSERT_EQ(h.planner.on_rendezvous_request(0, 900.0, 0.3 * kFull, "late"), "");
  ASSERT_EQ(h.planner.on_ugv_state(ugv_at(1300.0)), "");
  ASSERT_EQ(h.planner.on_decision_point(point(4, 3, 1300.0, 0.3 * kFull)), "");
  EXPECT_EQ(h.commands.back().action, planner::Action::kRendezvousBe);
  EXPECT_EQ(h.plans.back().plan_id, 2u);
}

TEST(MissionPlanner, OutcomeEndsTheMissionWithTheSummary) {
  const GreedyDecider forward(toy(), 0.0);
  const int K = toy()->scenario.legs();
  MissionConfig cfg;
  cfg.seed = 9;
  cfg.team_id = "teamX";
  Harness h(forward, cfg);
  for (int k = 0; k < K; ++k) {
    ASSERT_EQ(h.planner.on_decision_point(point(static_cast<std::uint64_t>(10 + k), k, 100.0 * k, kFull - 1000.0 * k)), "");
    ASSERT_EQ(h.planner.on_ugv_state(ugv_at(100.0 * k)), "");
  }
  ASSERT_EQ(h.commands.size(), static_cast<std::size_t>(K));
  EXPECT_EQ(h.commands[1].request_id, 11u);
  EXPECT_EQ(h.planner.on_uav_outcome({"completed", 100.0 * K, 1234.5, 0.5 * kFull, 0, {{"legs_flown", K}}}), "");
  ASSERT_TRUE(h.planner.finished());
  EXPECT_EQ(h.planner.outcome(), "completed");
  ASSERT_EQ(h.summaries.size(), 1u);
  const json& s = h.summaries[0];
  EXPECT_EQ(s, h.planner.summary());
  EXPECT_EQ(s.at("outcome"), "completed");
  EXPECT_EQ(s.at("seed"), 9);
  EXPECT_EQ(s.at("team_id"), "teamX");
  EXPECT_EQ(s.at("total_time_s"), 100.0 * K);
  EXPECT_EQ(s.at("distance_m"), 1234.5);
  EXPECT_EQ(s.at("final_energy_j"), 0.5 * kFull);
  EXPECT_EQ(s.at("decisions"), K);
  EXPECT_EQ(s.at("rendezvous_count"), 0);
  EXPECT_EQ(s.at("uav").at("legs_flown"), K);
  EXPECT_TRUE(s.at("delta").is_null());  // a greedy decider has no policy
  EXPECT_FALSE(s.contains("reason"));
  ASSERT_EQ(s.at("events").size(), static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    const json& e = s.at("events")[static_cast<std::size_t>(k)];
    EXPECT_EQ(e.at("k"), k);
    EXPECT_EQ(e.at("time_s"), 100.0 * k);
    EXPECT_EQ(e.at("end_time_s"), 100.0 * (k + 1));  // the next decision point, the outcome for the last
    EXPECT_EQ(e.at("action"), "forward_br");
  }
  EXPECT_EQ(h.log.back().at("kind"), "outcome");
  // Nothing after the end changes it.
  EXPECT_NE(h.planner.on_decision_point(point(99, 0, 500.0, kFull)), "");
  EXPECT_EQ(h.planner.on_uav_outcome({"uav_depleted", 500.0, 1.0, 0.0, 0, {}}), "");
  h.planner.abort("aborted", "late");
  EXPECT_EQ(h.planner.outcome(), "completed");
  EXPECT_EQ(h.summaries.size(), 1u);
}

TEST(MissionPlanner, DepletedOutcomeNamesTheTourNodeOfTheFailingAction) {
  const GreedyDecider forward(toy(), 0.0);
  Harness h(forward);
  ASSERT_EQ(h.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(h.planner.on_ugv_state(ugv_at(0.0)), "");
  ASSERT_EQ(h.planner.on_decision_point(point(2, 1, 300.0, 0.1 * kFull)), "");
  ASSERT_EQ(h.planner.on_ugv_state(ugv_at(300.0)), "");
  ASSERT_EQ(h.planner.on_uav_outcome({"uav_depleted", 350.0, 2000.0, 0.0, 0, {}}), "");
  const json s = h.planner.summary();
  EXPECT_EQ(s.at("outcome"), "uav_depleted");
  EXPECT_EQ(s.at("depleted_at_k"), 1);
  EXPECT_EQ(s.at("events")[1].at("end_time_s"), 350.0);
}

TEST(MissionPlanner, AbortEndsTheMissionOnceWithTheCauseAndNoVehicleTotals) {
  const GreedyDecider forward(toy(), 0.0);
  Harness h(forward);
  ASSERT_EQ(h.planner.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(h.planner.on_ugv_state(ugv_at(0.0)), "");
  ASSERT_EQ(h.planner.on_decision_point(point(2, 1, 300.0, 0.8 * kFull)), "");  // pending: no UGV report yet
  h.planner.abort("ugv_lost", "the UGV agent's liveliness lease expired");
  ASSERT_TRUE(h.planner.finished());
  EXPECT_EQ(h.planner.outcome(), "ugv_lost");
  EXPECT_EQ(h.planner.reason(), "the UGV agent's liveliness lease expired");
  ASSERT_EQ(h.summaries.size(), 1u);
  const json& s = h.summaries[0];
  EXPECT_EQ(s.at("outcome"), "ugv_lost");
  EXPECT_EQ(s.at("reason"), "the UGV agent's liveliness lease expired");
  EXPECT_EQ(s.at("total_time_s"), 0.0);  // the last decision taken
  EXPECT_TRUE(s.at("distance_m").is_null());
  EXPECT_TRUE(s.at("final_energy_j").is_null());
  EXPECT_EQ(s.at("decisions"), 1);
  EXPECT_EQ(s.at("events")[0].at("end_time_s"), 300.0);
  // The pending decision is dropped; later messages change nothing.
  EXPECT_EQ(h.planner.on_ugv_state(ugv_at(300.0)), "");
  EXPECT_EQ(h.commands.size(), 1u);
  EXPECT_NE(h.planner.on_rendezvous_request(2, 300.0, kFull, "x"), "");
  h.planner.abort("aborted", "again");
  EXPECT_EQ(h.planner.outcome(), "ugv_lost");
  EXPECT_EQ(h.summaries.size(), 1u);
  EXPECT_EQ(h.log.back().at("kind"), "rejected");
}

TEST(MissionPlanner, WithAPolicyTheSummaryNamesItAndDecisionsComeFromItsService) {
  planner::SolveOptions opt;
  opt.delta = 0.1;
  opt.disc = planner::discretization_of(toy()->scenario);
  const auto solved = planner::solve(toy(), opt);
  ASSERT_EQ(solved.status, planner::SolveStatus::kOptimal);
  std::vector<CommandOut> commands;
  MissionPlanner p(solved.policy, {}, {.send_command = [&](const CommandOut& c) { commands.push_back(c); },
                                             .send_plan = {},
                                             .log = {},
                                             .finished = {}});
  ASSERT_EQ(p.on_ugv_state(ugv_at(0.0)), "");
  ASSERT_EQ(p.on_decision_point(point(1, 0, 0.0, kFull)), "");
  ASSERT_EQ(commands.size(), 1u);
  const planner::DecisionService svc(solved.policy);
  const auto d = svc.decide({0, kFull, ugv_at(0.0).state, common::decision_uniform(1, 0, 0), common::level_uniform(1, 0, 0)});
  EXPECT_EQ(commands[0].action, d.action);
  const json s = p.summary();
  EXPECT_EQ(s.at("delta"), 0.1);
  EXPECT_EQ(s.at("policy_risk"), solved.policy->info.risk);
  EXPECT_TRUE(s.at("outcome").is_null());  // not finished
}

TEST(RestartAnnouncedTasks, ARestartMustBeToldTheTaskPointsTheLogWasFlownWith) {
  // The announcement record of a log (mission_announced) names the announced task points; a
  // restart told of others would replay other replans.
  const auto tasks = [](const std::vector<std::string>& specs) { return common::parse_disturbances(specs).planner_part(); };
  const common::Disturbances none;
  const common::Disturbances two = tasks({"new_task:2:100:200", "new_task:1:2250:2000"});
  EXPECT_EQ(announced_tasks_json(two), json::array({"new_task:1:2250:2000", "new_task:2:100:200"})) << "by tour node";
  EXPECT_EQ(announced_tasks_json(none), json::array());
  const json old_log = {{"kind", "mission_announced"}, {"team_id", "team1"}};  // written before the field
  json log = old_log;
  log["announced_tasks"] = announced_tasks_json(two);
  auto refused = [](const json& announcement, const common::Disturbances& given) -> std::string {
    try {
      check_restart_announced_tasks(announcement, given, "L/mission_log.jsonl");
    } catch (const InputError& e) {
      return e.what();
    }
    return {};
  };
  // Accepted: the same tasks (in any order); an old log and none; a new log of none and none.
  EXPECT_EQ(refused(log, two), "");
  EXPECT_EQ(refused(log, tasks({"new_task:1:2250:2000", "new_task:2:100:200"})), "");
  EXPECT_EQ(refused(old_log, none), "");
  json log_none = old_log;
  log_none["announced_tasks"] = announced_tasks_json(none);
  EXPECT_EQ(refused(log_none, none), "");
  // Refused, naming the log's tasks and the given ones.
  EXPECT_EQ(refused(log, tasks({"new_task:1:2250:2000"})),
            "the mission log L/mission_log.jsonl was flown with the announced task points new_task:1:2250:2000, "
            "new_task:2:100:200, this planner is told of new_task:1:2250:2000: its replay would decide otherwise; "
            "restart it with --disturbance new_task:1:2250:2000 --disturbance new_task:2:100:200");
  const std::string moved = refused(log, tasks({"new_task:1:2250:2000", "new_task:2:100:201"}));
  EXPECT_NE(moved.find("told of new_task:1:2250:2000, new_task:2:100:201:"), std::string::npos) << moved;
  EXPECT_EQ(refused(old_log, tasks({"new_task:1:2250:2000"})),
            "the mission log L/mission_log.jsonl was flown with the announced task points none, this planner is told "
            "of new_task:1:2250:2000: its replay would decide otherwise; restart it without --disturbance new_task");
  EXPECT_NE(refused(log, none).find("this planner is told of none"), std::string::npos) << refused(log, none);
  // A malformed field is named.
  json bad = old_log;
  bad["announced_tasks"] = "new_task:1:0:0";
  EXPECT_NE(refused(bad, none).find("announced_tasks is malformed"), std::string::npos) << refused(bad, none);
  bad["announced_tasks"] = json::array({"ugv_speed:0.9"});
  EXPECT_NE(refused(bad, none).find("only announced task points"), std::string::npos) << refused(bad, none);
}

}  // namespace
}  // namespace rdv::mission
