#include "rdv/mission/mission_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/mission/mission_log.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/mission/simulation.hpp"

namespace rdv::mission {

using nlohmann::json;

namespace {
/// The announced task points' specs, by tour node (the order they were given in does not change a replay).
std::vector<std::string> announced_specs(const common::Disturbances& d) {
  common::Disturbances tasks = d.planner_part();
  std::sort(tasks.extra_tasks.begin(), tasks.extra_tasks.end(),
            [](const common::ExtraTask& a, const common::ExtraTask& b) { return a.after_k < b.after_k; });
  return tasks.specs();
}

}  // namespace

json announced_tasks_json(const common::Disturbances& announced) { return announced_specs(announced); }

void check_restart_announced_tasks(const json& announcement, const common::Disturbances& given,
                                   const std::string& log_name) {
  common::Disturbances logged;  // a log written before the field: none announced
  if (announcement.contains("announced_tasks")) {
    const std::string bad = "the mission log " + log_name + ": its mission_announced record's announced_tasks ";
    try {
      logged = common::disturbances_from_json(announcement.at("announced_tasks"));
    } catch (const InputError& e) {
      throw InputError(bad + "is malformed: " + e.what());
    }
    if (!(logged.planner_part() == logged))
      throw InputError(bad + "holds " + common::specs_text(logged.specs()) + ": only announced task points (new_task)");
  }
  const auto was = announced_specs(logged);
  const auto now = announced_specs(given);
  if (was == now) return;
  std::string fix;
  for (const auto& s : was) fix += " --disturbance " + s;
  throw InputError("the mission log " + log_name + " was flown with the announced task points " + common::specs_text(was) +
                   ", this planner is told of " + common::specs_text(now) + ": its replay would decide otherwise; restart it " +
                   (was.empty() ? std::string("without --disturbance new_task") : "with" + fix));
}

MissionPlanner::MissionPlanner(std::shared_ptr<const planner::Policy> policy, MissionConfig cfg, Callbacks cb)
    : policy_(std::move(policy)),
      owned_decider_(std::make_unique<const CmdpDecider>(policy_)),
      decider_(owned_decider_.get()),
      cfg_(std::move(cfg)),
      cb_(std::move(cb)) {
  next_plan_id_ = cfg_.plan_id_base + 1;
  records_.reserve(static_cast<std::size_t>(world().scenario.legs()));
}

MissionPlanner::MissionPlanner(const Decider& decider, MissionConfig cfg, Callbacks cb)
    : decider_(&decider), cfg_(std::move(cfg)), cb_(std::move(cb)) {
  next_plan_id_ = cfg_.plan_id_base + 1;
  // The summary names the policy of a CMDP decider.
  if (const ReplanningDecider* rd = decider.replanning()) {
    policy_ = rd->initial()->policy;
    learn_ = rd->options().learn.on;
    energy_ = planner::EnergyEstimator(rd->options().learn.prior);
  }
  else if (const auto* c = dynamic_cast<const CmdpDecider*>(&decider))
    policy_ = c->policy();
  records_.reserve(static_cast<std::size_t>(world().scenario.legs()));
}

void MissionPlanner::restart(std::uint64_t seed, std::uint64_t trial) {
  cfg_.seed = seed;
  cfg_.trial = trial;
  next_k_ = 0;
  last_t_ = 0.0;
  pending_.reset();
  ugv_reports_.clear();
  forced_rendezvous_from_k_.reset();
  last_command_.reset();
  last_plan_.reset();
  replaying_ = false;
  if (!extra_.empty()) extra_ = json::object();
  next_plan_id_ = cfg_.plan_id_base + 1;
  last_request_id_ = 0;
  finished_ = false;
  outcome_.clear();
  reason_.clear();
  uav_outcome_.reset();
  records_.clear();
  rendezvous_ = 0;
  off_model_ = 0;
  decide_wall_s_.clear();
  plan_.reset();
  last_step_.reset();
  last_step_k_ = -1;
  replan_owed_.reset();
  replans_ = 0;
  infeasible_replans_ = 0;
  max_replan_excess_ = 0.0;
  patrol_factor_ = 1.0;
  plan_known_ = planner::KnownChanges{};
  energy_.reset();
  energy_factor_ = 1.0;
  learning_replans_ = 0;
}

void MissionPlanner::observe_leg(const DecisionPoint& p) {
  if (records_.empty() || records_.back().event.k != p.k - 1) return;
  const planner::DecisionEvent& last = records_.back().event;
  const ReplanningDecider& rd = *decider_->replanning();
  const auto leg = flown_leg(world(), rd.replanner().power(), last, p.energy_j, cfg_.announced.announced_task_after(last.k));
  if (!leg || !energy_.observe(leg->measured_j, leg->predicted_j, leg->model_cv)) return;
  if (logs())
    cb_.log({{"kind", "energy_estimate"},
             {"t_s", p.t_s},
             {"k", p.k},
             {"measured_j", leg->measured_j},
             {"predicted_j", leg->predicted_j},
             {"ratio", energy_.last_ratio()},
             {"model_cv", leg->model_cv},
             {"mean", energy_.mean()},
             {"sd", energy_.sd()},
             {"legs", energy_.legs()},
             {"planned_factor", energy_factor_}});
}

std::string MissionPlanner::reject(const std::string& what, const std::string& reason) {
  if (logs()) cb_.log(mission_log::rejected(what, reason));
  return reason;
}

void MissionPlanner::note(const json& record) {
  if (logs()) cb_.log(record);
}

std::string MissionPlanner::on_decision_point(const DecisionPoint& p) {
  const auto& sc = world().scenario;
  const int K = sc.legs();
  if (finished_) return reject("uav_state", "the mission is over");
  if (p.request_id == 0) return reject("uav_state", "a decision point needs a non-zero request id");
  if (pending_ && pending_->request_id == p.request_id) return {};  // duplicate of the pending one
  if (p.request_id == last_request_id_) {
    // Answered already: the UAV asks again after a restart (its or ours), so the answer may
    // not have reached it. Send it again; the UAV and UGV ignore what they already applied.
    resend_last();
    return {};
  }
  if (p.k < 0 || p.k >= K)
    return reject("uav_state", "k = " + std::to_string(p.k) + " outside the decision points [0, " + std::to_string(K) + ")");
  if (!std::isfinite(p.t_s) || p.t_s < last_t_) return reject("uav_state", "sim time not finite or before the last decision");
  if (!std::isfinite(p.energy_j) || p.energy_j < 0.0 || p.energy_j > sc.uav.battery_j * (1.0 + 1e-9))
    return reject("uav_state", "energy_j outside [0, battery]");
  if (!std::isfinite(p.xy.x) || !std::isfinite(p.xy.y)) return reject("uav_state", "position not finite");
  if (pending_) return reject("uav_state", "a decision for request " + std::to_string(pending_->request_id) + " is pending");
  if (p.k != next_k_)
    return reject("uav_state", "k = " + std::to_string(p.k) + " but the next decision is at tour node " + std::to_string(next_k_));
  if (!records_.empty()) {
    records_.back().event.end_time_s = p.t_s;
    records_.back().ended = true;
  }
  pending_ = p;
  if (logs())
    cb_.log({{"kind", "decision_point"}, {"t_s", p.t_s}, {"k", p.k}, {"energy_j", p.energy_j},
             {"soc", p.energy_j / sc.uav.battery_j}, {"request_id", p.request_id}});
  try_decide();
  return {};
}

std::string MissionPlanner::on_ugv_state(const UgvReport& r) {
  if (finished_) return {};
  if (!std::isfinite(r.t_s) || r.t_s < last_t_) return reject("ugv_state", "sim time not finite or before the last decision");
  const auto& sc = world().scenario;
  if (r.state.heading_task < 0 || r.state.heading_task >= static_cast<int>(sc.ugv.task_nodes.size()))
    return reject("ugv_state", "heading_task out of range");
  // Kept by sim time; a report for a time already held replaces it.
  auto it = std::lower_bound(ugv_reports_.begin(), ugv_reports_.end(), r.t_s,
                             [](const UgvReport& a, double t) { return a.t_s < t; });
  if (it != ugv_reports_.end() && it->t_s == r.t_s)
    *it = r;
  else
    ugv_reports_.insert(it, r);
  try_decide();
  return {};
}

std::string MissionPlanner::on_rendezvous_request(int k, double t_s, double energy_j, const std::string& reason,
                                                  const std::string& sender) {
  const int K = world().scenario.legs();
  if (finished_) return reject("rendezvous_request", "the mission is over");
  if (k < 0 || k >= K || !std::isfinite(t_s) || !std::isfinite(energy_j))
    return reject("rendezvous_request", "k out of range or non-finite fields");
  const int from = std::max(k, next_k_);
  if (!forced_rendezvous_from_k_ || from < *forced_rendezvous_from_k_) forced_rendezvous_from_k_ = from;
  if (logs())
    cb_.log({{"kind", "rendezvous_request"}, {"t_s", t_s}, {"k", k}, {"energy_j", energy_j}, {"reason", reason},
             {"honoured_at_k", from}, {"sender", sender}});
  return {};
}

std::string MissionPlanner::on_rendezvous_status(const RendezvousStatusIn& s) {
  if (s.vehicle_id != cfg_.uav_id && s.vehicle_id != cfg_.ugv_id)
    return reject("rendezvous_status", "unknown vehicle id \"" + s.vehicle_id + "\"");
  if (!issued_plan(s.plan_id))
    return reject("rendezvous_status", "plan " + std::to_string(s.plan_id) + " was never issued by this mission");
  if (!std::isfinite(s.t_s)) return reject("rendezvous_status", "sim time not finite");
  if (logs())
    cb_.log(mission_log::rendezvous_status(s.vehicle_id, s.t_s, s.plan_id, common::to_string(s.status)));
  return {};
}

void MissionPlanner::try_decide() {
  if (finished_ || !pending_) return;
  const double t = pending_->t_s;
  auto it = std::find_if(ugv_reports_.begin(), ugv_reports_.end(), [t](const UgvReport& r) { return r.t_s == t; });
  if (it == ugv_reports_.end()) return;  // wait for the UGV's state at the decision's sim time
  const DecisionPoint p = *pending_;
  const UgvReport ugv = *it;
  ugv_reports_.erase(ugv_reports_.begin(), std::next(it));
  pending_.reset();

  const auto& w = world();
  const auto& sc = w.scenario;
  // The same counter-based draws in the in-process simulator and the processes (common/streams.hpp).
  const double u = common::decision_uniform(cfg_.seed, cfg_.trial, p.k);
  const double level_u = common::level_uniform(cfg_.seed, cfg_.trial, p.k);
  const auto wall0 = cfg_.time_decisions ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  planner::Decision d;
  const planner::Situation situation{p.k, p.energy_j, ugv.state, u, level_u};
  try {
    if (const ReplanningDecider* rd = decider_->replanning()) {
      if (!plan_) plan_ = rd->initial();
      if (learn_) observe_leg(p);
      d = plan_->service.decide(situation, trees_);
      maybe_replan(situation, p.t_s, d);
    } else {
      d = trees_ ? decider_->decide(situation, *trees_) : decider_->decide(situation);
    }
  } catch (const Error& e) {
    reject("decision", std::string("the decision service refused the situation: ") + e.what());
    abort("aborted", std::string("decision failed: ") + e.what());
    return;
  }
  bool forced = false;
  if (forced_rendezvous_from_k_ && p.k >= *forced_rendezvous_from_k_ && !planner::is_rendezvous(d.action)) {
    d.action = planner::Action::kRendezvousBe;
    std::optional<common::ShortestPathTree> own;
    d.rendezvous = common::solve_rendezvous(w.graph, common::tree_from(w.graph, ugv.state.position, trees_, own),
                                            sc.tour_point(p.k), sc.tour_point(p.k + 1), sc.uav.speed_be_mps,
                                            sc.ugv.speed_mps);
    forced = true;
  }
  if (forced_rendezvous_from_k_ && p.k >= *forced_rendezvous_from_k_) forced_rendezvous_from_k_.reset();
  if (plan_) {
    // The step flown on the current plan, for the next replan's budget (planner/replan.hpp).
    if (planner::on_model(*plan_->policy, d))
      last_step_ = planner::PlanStep{d.state, d.action};
    else
      last_step_.reset();
    last_step_k_ = p.k;
    if (forced) replan_owed_ = "rendezvous_request";  // the request changed the plan: replan at the next node
  }
  if (cfg_.time_decisions)
    decide_wall_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  if (planner::is_rendezvous(d.action) && (!d.rendezvous || d.rendezvous->node < 0)) {
    abort("aborted", "rendezvous decided without a reachable rendezvous point");
    return;
  }

  DecisionRecord& rec = records_.emplace_back();
  rec.event.k = p.k;
  rec.event.time_s = p.t_s;
  rec.event.energy_j = p.energy_j;
  rec.event.ugv = ugv.state;
  rec.event.u = u;
  rec.event.level_u = level_u;
  rec.event.decision = std::move(d);
  rec.request_id = p.request_id;
  rec.forced = forced;
  const planner::Decision& dec = rec.event.decision;
  if (dec.off_model) ++off_model_;
  last_t_ = p.t_s;
  last_request_id_ = p.request_id;
  next_k_ = p.k + 1;

  CommandOut c;
  c.request_id = p.request_id;
  c.k = p.k;
  c.t_s = p.t_s;
  c.action = dec.action;
  c.off_model = dec.off_model;
  if (planner::is_rendezvous(dec.action)) {
    const auto& rp = *dec.rendezvous;
    ++rendezvous_;
    rec.plan_id = next_plan_id_++;
    rec.meet_time_s = p.t_s + rp.meet_after_s;
    c.rendezvous_node = rp.node;
    c.xy = rp.xy;
    c.meet_time_s = rec.meet_time_s;
    c.plan_id = rec.plan_id;
    if (cb_.send_plan) {  // kept for restarted peers (resend_last)
      PlanOut plan;
      plan.plan_id = rec.plan_id;
      plan.k = p.k;
      plan.t_s = p.t_s;
      plan.node = rp.node;
      plan.xy = rp.xy;
      plan.meet_time_s = rec.meet_time_s;
      plan.recharge_s = sc.recharge_s;
      plan.path = rp.ugv_path;
      plan.ugv_start = ugv.state;
      last_plan_ = std::move(plan);
    }
  } else {
    last_plan_.reset();
  }
  last_command_ = c;
  // Logged before it is sent (write-ahead): what a restarted planner holds was logged.
  if (logs()) cb_.log(decision_record(rec));
  resend_last();
}

json MissionPlanner::decision_record(const DecisionRecord& rec) const {
  json r = record_json(rec);
  r["kind"] = "decision";
  r["t_s"] = rec.event.time_s;
  r["request_id"] = rec.request_id;
  r.erase("type");
  return r;
}

std::optional<double> MissionPlanner::observed_patrol_factor(const planner::Situation& s, double t_s) const {
  if (records_.empty() || records_.back().event.k != s.k - 1) return std::nullopt;
  const DecisionRecord& last = records_.back();
  const planner::DecisionEvent& e = last.event;
  const auto& w = world();
  if (!planner::is_rendezvous(e.decision.action) || !e.decision.rendezvous)
    return estimate_patrol_factor(w.patrol, e.ugv, s.ugv, t_s - e.time_s);
  // Patrol time only: the detour is driven at the scenario's speed, the patrol resumes at the
  // rendezvous node when the UAV departs.
  const common::UgvDetour detour = common::plan_detour(w, e.ugv, *e.decision.rendezvous);
  return estimate_patrol_factor(w.patrol, detour.after, s.ugv, t_s - (last.meet_time_s + w.scenario.recharge_s));
}

void MissionPlanner::maybe_replan(const planner::Situation& s, double t_s, planner::Decision& d) {
  const ReplanningDecider& rd = *decider_->replanning();
  const int every = rd.options().every;
  const bool off = !planner::on_model(*plan_->policy, d);
  const common::ExtraTask* announced = cfg_.announced.announced_task_after(s.k);
  std::string reason;
  if (d.off_model)
    reason = "off_model";
  else if (off)
    reason = "ugv_off_model";  // matched to a built UGV state farther than the model's resolution
  else if (announced)
    reason = "new_task";  // an operator's tasking change reaches the planner at this node
  else if (replan_owed_)
    reason = *replan_owed_;
  else if (every > 0 && s.k > 0 && s.k % every == 0)
    reason = "every";
  // Learning: the estimate rejects the multiplier the plan was built with (the new one also
  // goes into a replan made for another reason).
  const std::optional<double> learned =
      learn_ ? energy_replan_factor(energy_, energy_factor_, rd.options().learn) : std::nullopt;
  if (reason.empty() && learned) reason = "energy_estimate";
  if (reason.empty()) return;
  replan_owed_.reset();
  // What the new model knows: the UGV's patrol speed factor (re-estimated where the UGV is not
  // where the model put it) and the task point announced for the leg from k, if any (those of
  // earlier legs are flown, those of later ones not told yet).
  std::optional<double> estimate;
  if (off && (estimate = observed_patrol_factor(s, t_s))) patrol_factor_ = *estimate;
  const double factor_before = energy_factor_;
  if (learned && !off && !announced && patrol_factor_ == 1.0 && plan_->policy->ugv.front().k == 0 && policy_) {
    // Learning (docs/solver.md, "Learning the energy model"): fly the policy of the whole tour
    // solved with the learned multiplier and the mission's delta from the live state, with its
    // risk-to-go there as the budget (the plan had the mission known the multiplier from the start).
    std::shared_ptr<const planner::PlanContext> full;
    try {
      full = rd.replanner().full_tour(*learned, policy_->info.delta);
    } catch (const Error& e) {  // keep flying the current plan
      if (logs()) cb_.log({{"kind", "replan_failed"}, {"t_s", t_s}, {"k", s.k}, {"reason", reason}, {"message", e.what()}});
      return;
    }
    planner::Decision nd = full->service.decide(s, trees_);
    // Only where that policy goes (an occupied state): elsewhere it holds the min-risk fallback, and
    // the mission replans from the state under the learned multiplier (below).
    if (planner::on_model(*full->policy, nd) && full->policy->occupied[static_cast<std::size_t>(nd.state)]) {
      const planner::Decision old = d;
      const auto st = static_cast<std::size_t>(nd.state);
      plan_ = full;
      plan_known_ = planner::KnownChanges{1.0, {}, *learned};
      energy_factor_ = *learned;
      last_step_.reset();
      d = std::move(nd);
      ++replans_;
      if (reason == "energy_estimate") ++learning_replans_;
      if (!logs()) return;
      const auto& w = world();
      const json state = {{"battery_level", old.battery_level}, {"ugv", mission_log::ugv_position(s.ugv, w)},
                          {"energy_j", s.energy_j}, {"old_state", old.state}, {"old_off_model", old.off_model}};
      const json known_json = {{"ugv_patrol_factor", 1.0},
                               {"patrol_factor_estimate", nullptr},
                               {"tasks", json::array()},
                               {"energy_factor", *learned},
                               {"energy_estimate",
                                {{"mean", energy_.mean()}, {"sd", energy_.sd()}, {"legs", energy_.legs()},
                                 {"factor_before", factor_before}}}};
      cb_.log({{"kind", "replan"},
               {"t_s", t_s},
               {"k", s.k},
               {"reason", reason},
               {"state", state},
               {"known", known_json},
               {"budget_rule", planner::to_string(planner::BudgetRule::kLearnedFullTour)},
               {"budget_state", d.state},
               {"old_risk_to_go", nullptr},
               {"budget", full->risk_to_go[st]},
               {"status", "optimal"},
               {"risk", full->risk_to_go[st]},
               {"excess", nullptr},
               {"min_risk", nullptr},
               {"expected_time_s", full->time_to_go[st]},
               {"expected_end_s", t_s + full->time_to_go[st]},
               {"states", full->policy->state_count()},
               {"solver", "the full-tour policy for the learned multiplier"},
               {"solve_s", 0.0},
               {"cached", true},
               {"reused", false},
               {"replan", replans_}});
      return;
    }
  }
  planner::KnownChanges known{patrol_factor_, {}, learned ? *learned : energy_factor_};
  if (announced) known.tasks.push_back(*announced);
  const std::optional<planner::PlanStep> last = last_step_k_ == s.k - 1 ? last_step_ : std::nullopt;
  const planner::Budget b = planner::replan_budget(*plan_, d, last);
  planner::ReplanResult r;
  try {
    std::optional<planner::ReplanResult> reused;
    if (known == plan_known_.from_node(s.k)) reused = planner::reuse_restriction(plan_, b);
    if (reused) {
      r = std::move(*reused);  // an on-model replan at an occupied state of the same model: the current policy is optimal
    } else if (off) {
      // From the live situation. No multiplier hint: it is part of the cache key, and off-model
      // replans from other plans would then miss each other's solves (isr_paper, ugv_stop:300:120,
      // delta 0.1, 5000 trials: 377 solves and 83 s with it, 311 and 73 s without, same rates).
      r = rd.replanner().solve(s, b.budget, known);
    } else {
      // From the built state decided in (with nothing new known, the new model is the old one's
      // sub-model from it, as the budget rule assumes).
      planner::ModelStart start = planner::state_start(*plan_->policy, d.state);
      start.known = known;
      r = rd.replanner().solve(start, b.budget);
    }
  } catch (const Error& e) {  // keep flying the current plan
    if (logs()) cb_.log({{"kind", "replan_failed"}, {"t_s", t_s}, {"k", s.k}, {"reason", reason}, {"message", e.what()}});
    return;
  }
  const planner::Decision old = d;
  if (!r.reused) {
    plan_ = r.plan;
    plan_known_ = known;
    energy_factor_ = known.energy_factor;
    last_step_.reset();
    d = plan_->service.decide(s, trees_);
  }
  ++replans_;
  if (reason == "energy_estimate") ++learning_replans_;
  // Infeasible: the min-risk policy flies, and its risk exceeds the budget by this much.
  const bool infeasible = r.status == planner::SolveStatus::kInfeasible;
  const double excess = infeasible ? std::max(0.0, r.risk - b.budget) : 0.0;
  if (infeasible) {
    ++infeasible_replans_;
    max_replan_excess_ = std::max(max_replan_excess_, excess);
  }
  if (!logs()) return;
  const auto& w = world();
  json state = {{"battery_level", old.battery_level}, {"ugv", mission_log::ugv_position(s.ugv, w)}, {"energy_j", s.energy_j},
                {"old_state", old.state}, {"old_off_model", old.off_model}};
  common::Disturbances tasks;
  tasks.extra_tasks = known.tasks;
  json known_json = {{"ugv_patrol_factor", known.ugv_patrol_factor},
                     {"patrol_factor_estimate", estimate ? json(*estimate) : json(nullptr)},
                     {"tasks", tasks.specs()}};
  if (learn_) {
    known_json["energy_factor"] = known.energy_factor;
    known_json["energy_estimate"] = {{"mean", energy_.mean()}, {"sd", energy_.sd()}, {"legs", energy_.legs()},
                                     {"factor_before", factor_before}};
  }
  cb_.log({{"kind", "replan"},
           {"t_s", t_s},
           {"k", s.k},
           {"reason", reason},
           {"state", state},
           {"known", known_json},
           {"budget_rule", planner::to_string(b.rule)},
           {"budget_state", b.state},
           {"old_risk_to_go", b.state >= 0 ? json(b.risk_to_go) : json(nullptr)},
           {"budget", b.budget},
           {"status", planner::to_string(r.status)},
           {"risk", r.risk},
           {"excess", infeasible ? json(excess) : json(nullptr)},
           {"min_risk", r.reused ? json(nullptr) : json(r.min_risk)},
           {"expected_time_s", r.expected_time_s},
           {"expected_end_s", t_s + r.expected_time_s},
           {"states", plan_->policy->state_count()},
           {"solver", r.solver},
           {"solve_s", r.solve_s},
           {"cached", r.cached},
           {"reused", r.reused},
           {"replan", replans_}});
}

void MissionPlanner::resend_last() {
  if (!last_command_ || replaying_) return;
  if (last_plan_ && cb_.send_plan) cb_.send_plan(*last_plan_);  // before the command: the UGV needs both anyway
  if (cb_.send_command) cb_.send_command(*last_command_);
}

int MissionPlanner::restore(const std::vector<json>& records) {
  const auto& sc = world().scenario;
  auto node_index = [&sc](const json& id) {
    const std::string name = id.get<std::string>();
    const int n = sc.node_index(name);
    if (n < 0) throw InputError("mission log: unknown road node \"" + name + "\"");
    return n;
  };
  replaying_ = true;
  std::optional<json> outcome;
  std::size_t logged_decisions = 0;
  try {
    for (const json& r : records) {
      const std::string kind = r.value("kind", "");
      if (kind == "decision") ++logged_decisions;
      if (kind == "ugv_state") {
        UgvReport u;
        u.t_s = r.at("t_s").get<double>();
        u.state.position = {node_index(r.at("edge").at(0)), node_index(r.at("edge").at(1)), r.at("offset_m").get<double>()};
        u.state.heading_task = r.at("heading_task").get<int>();
        on_ugv_state(u);
      } else if (kind == "decision_point") {
        DecisionPoint p;
        p.request_id = r.at("request_id").get<std::uint64_t>();
        p.k = r.at("k").get<int>();
        p.t_s = r.at("t_s").get<double>();
        p.energy_j = r.at("energy_j").get<double>();
        on_decision_point(p);
      } else if (kind == "rendezvous_request") {
        on_rendezvous_request(r.at("k").get<int>(), r.at("t_s").get<double>(), r.at("energy_j").get<double>(),
                              r.value("reason", ""));
      } else if (kind == "outcome") {
        outcome = r;
      }
    }
  } catch (const json::exception& e) {
    replaying_ = false;
    throw InputError(std::string("mission log: malformed record: ") + e.what());
  } catch (...) {
    replaying_ = false;
    throw;
  }
  if (outcome) {
    std::optional<UavOutcome> uav;
    if (outcome->contains("uav") && (*outcome)["uav"].is_object()) {
      const json& u = (*outcome)["uav"];
      uav = UavOutcome{u.at("outcome").get<std::string>(), u.at("total_time_s").get<double>(),
                       u.at("distance_m").get<double>(), u.at("final_energy_j").get<double>(),
                       u.at("rendezvous_count").get<int>(), u.value("extra", json()),
                       outcome->value("reason", "")};  // a UAV's own abort is the mission's reason
    }
    finish(outcome->at("outcome").get<std::string>(), outcome->value("reason", ""), uav,
           outcome->value("extra", json::object()));
  }
  replaying_ = false;
  // A run killed between a decision point's record and its decision's leaves the decision
  // unlogged: the replay just made it again (deciding is a function of the logged inputs), so it
  // is logged now, before the restarted planner sends it.
  for (std::size_t i = logged_decisions; i < records_.size(); ++i)
    if (logs()) cb_.log(decision_record(records_[i]));
  return decisions();
}

std::string MissionPlanner::on_uav_outcome(const UavOutcome& o) {
  if (finished_) return {};
  if (o.outcome != "completed" && o.outcome != "uav_depleted" && o.outcome != "aborted")
    return reject("outcome", "unknown outcome \"" + o.outcome + "\"");
  if ((o.outcome == "aborted") == o.reason.empty())
    return reject("outcome", "an aborted outcome states its reason, and only an aborted one");
  if (!std::isfinite(o.total_time_s) || !std::isfinite(o.distance_m) || o.total_time_s < last_t_)
    return reject("outcome", "non-finite or inconsistent outcome fields");
  const int K = world().scenario.legs();
  if (o.outcome == "completed" && next_k_ != K)
    return reject("outcome", "completed reported after " + std::to_string(next_k_) + " of " + std::to_string(K) + " decisions");
  finish(o.outcome, o.reason, o);
  return {};
}

void MissionPlanner::abort(const std::string& outcome, const std::string& reason, const json& extra) {
  if (finished_) return;
  finish(outcome, reason, std::nullopt, extra);
}

void MissionPlanner::finish(const std::string& outcome, const std::string& reason, const std::optional<UavOutcome>& uav,
                            const json& extra) {
  finished_ = true;
  outcome_ = outcome;
  reason_ = reason;
  uav_outcome_ = uav;
  pending_.reset();
  if (!records_.empty() && uav) {
    records_.back().event.end_time_s = uav->total_time_s;
    records_.back().ended = true;
  }
  if (extra.is_object())
    for (const auto& [key, value] : extra.items()) extra_[key] = value;
  if (!cb_.log && !cb_.finished) return;
  const json s = summary();
  if (logs()) {
    json rec = {{"kind", "outcome"}, {"outcome", outcome}, {"reason", reason}, {"total_time_s", s["total_time_s"]},
                {"rendezvous_count", s["rendezvous_count"]}, {"distance_m", s["distance_m"]}};
    if (!extra_.empty()) rec["extra"] = extra_;
    if (uav)
      rec["uav"] = {{"outcome", uav->outcome}, {"total_time_s", uav->total_time_s}, {"distance_m", uav->distance_m},
                    {"final_energy_j", uav->final_energy_j}, {"rendezvous_count", uav->rendezvous_count},
                    {"extra", uav->extra}};
    cb_.log(rec);
  }
  if (cb_.finished) cb_.finished(s);
}

json MissionPlanner::record_json(const DecisionRecord& r) const {
  json ev = mission_log::decision_event(r.event, world());
  if (!r.ended) ev["end_time_s"] = nullptr;
  if (r.forced) ev["forced_by_request"] = true;
  if (r.plan_id != 0) {
    ev["rendezvous"]["meet_time_s"] = r.meet_time_s;
    ev["rendezvous"]["plan_id"] = r.plan_id;
  }
  return ev;
}

json MissionPlanner::summary() const {
  const auto& sc = world().scenario;
  const auto& uav = uav_outcome_;
  json events = json::array();
  for (const auto& r : records_) events.push_back(record_json(r));
  json s = {{"outcome", finished_ ? json(outcome_) : json(nullptr)},
            {"trial", cfg_.trial},
            {"seed", cfg_.seed},
            {"delta", policy_ ? json(policy_->info.delta) : json(nullptr)},
            {"scenario", sc.name},
            {"scenario_hash", sc.hash},
            {"policy_expected_time_s", policy_ ? json(policy_->info.expected_time_s) : json(nullptr)},
            {"policy_risk", policy_ ? json(policy_->info.risk) : json(nullptr)},
            {"time_scale", cfg_.time_scale},
            {"team_id", cfg_.team_id},
            {"total_time_s", uav ? json(uav->total_time_s) : json(last_t_)},
            {"distance_m", uav ? json(uav->distance_m) : json(nullptr)},
            {"rendezvous_count", rendezvous_},
            {"decisions", static_cast<int>(records_.size())},
            {"off_model_decisions", off_model_},
            {"replans", replans_},
            {"infeasible_replans", infeasible_replans_},
            {"max_replan_excess", max_replan_excess_},
            {"final_energy_j", uav ? json(uav->final_energy_j) : json(nullptr)},
            {"events", std::move(events)}};
  if (learn_)
    s["learning"] = {{"energy_mean", energy_.mean()}, {"energy_sd", energy_.sd()}, {"legs", energy_.legs()},
                     {"planned_factor", energy_factor_}, {"learning_replans", learning_replans_}};
  if (!reason_.empty()) s["reason"] = reason_;
  if (uav && outcome_ == "uav_depleted" && !records_.empty()) s["depleted_at_k"] = records_.back().event.k;
  if (uav && !uav->extra.is_null()) s["uav"] = uav->extra;
  for (const auto& [key, value] : extra_.items()) s[key] = value;
  return s;
}

}  // namespace rdv::mission
