#include "mission_planner.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/planner/simulation.hpp"

namespace rdv::planner_node {

using nlohmann::json;

using planner::ugv_json;

MissionPlanner::MissionPlanner(std::shared_ptr<const planner::Policy> policy, MissionConfig cfg, Callbacks cb)
    : policy_(std::move(policy)), service_(policy_), cfg_(std::move(cfg)), cb_(std::move(cb)) {}

std::string MissionPlanner::reject(const std::string& what, const std::string& reason) {
  if (cb_.log) cb_.log({{"kind", "rejected"}, {"message", what}, {"reason", reason}});
  return reason;
}

void MissionPlanner::note(const json& record) {
  if (cb_.log) cb_.log(record);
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
  if (!events_.empty()) events_.back()["end_time_s"] = p.t_s;
  pending_ = p;
  if (cb_.log)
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
  ugv_reports_[r.t_s] = r;
  try_decide();
  return {};
}

std::string MissionPlanner::on_rendezvous_request(int k, double t_s, double energy_j, const std::string& reason) {
  const int K = world().scenario.legs();
  if (finished_) return reject("rendezvous_request", "the mission is over");
  if (k < 0 || k >= K || !std::isfinite(t_s) || !std::isfinite(energy_j))
    return reject("rendezvous_request", "k out of range or non-finite fields");
  const int from = std::max(k, next_k_);
  if (!forced_rendezvous_from_k_ || from < *forced_rendezvous_from_k_) forced_rendezvous_from_k_ = from;
  if (cb_.log)
    cb_.log({{"kind", "rendezvous_request"}, {"t_s", t_s}, {"k", k}, {"energy_j", energy_j}, {"reason", reason},
             {"honoured_at_k", from}});
  return {};
}

void MissionPlanner::try_decide() {
  if (finished_ || !pending_) return;
  auto it = ugv_reports_.find(pending_->t_s);
  if (it == ugv_reports_.end()) return;  // wait for the UGV's state at the decision's sim time
  const DecisionPoint p = *pending_;
  const UgvReport ugv = it->second;
  ugv_reports_.erase(ugv_reports_.begin(), std::next(it));
  pending_.reset();

  const auto& w = world();
  const auto& sc = w.scenario;
  // The same counter-based draws as the in-process simulator (common/streams.hpp).
  const double u = common::decision_uniform(cfg_.seed, cfg_.trial, p.k);
  const double level_u = common::level_uniform(cfg_.seed, cfg_.trial, p.k);
  const auto wall0 = std::chrono::steady_clock::now();
  planner::Decision d;
  try {
    d = service_.decide({p.k, p.energy_j, ugv.state, u, level_u});
  } catch (const Error& e) {
    reject("decision", std::string("the decision service refused the situation: ") + e.what());
    abort("aborted", std::string("decision failed: ") + e.what());
    return;
  }
  bool forced = false;
  if (forced_rendezvous_from_k_ && p.k >= *forced_rendezvous_from_k_ && !planner::is_rendezvous(d.action)) {
    d.action = planner::Action::kRendezvousBe;
    d.rendezvous = common::solve_rendezvous(w.graph, sc.tour_point(p.k), sc.tour_point(p.k + 1), ugv.state.position,
                                            sc.uav.speed_be_mps, sc.ugv.speed_mps);
    forced = true;
  }
  if (forced_rendezvous_from_k_ && p.k >= *forced_rendezvous_from_k_) forced_rendezvous_from_k_.reset();
  decide_wall_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());

  CommandOut c;
  c.request_id = p.request_id;
  c.k = p.k;
  c.t_s = p.t_s;
  c.action = d.action;
  c.off_model = d.off_model;
  json ev = {{"type", "decision"},
             {"k", p.k},
             {"time_s", p.t_s},
             {"energy_j", p.energy_j},
             {"soc", p.energy_j / sc.uav.battery_j},
             {"ugv", ugv_json(ugv.state, w)},
             {"u", u},
             {"level_u", level_u},
             {"action", planner::to_string(d.action)},
             {"probabilities", d.probabilities},
             {"off_model", d.off_model},
             {"state",
              {{"k", d.k}, {"battery_level", d.battery_level}, {"state", d.state}, {"ugv_g", d.ugv_g},
               {"ugv_match_m", d.ugv_match_m}}},
             {"end_time_s", nullptr},
             {"rendezvous", nullptr}};
  if (forced) ev["forced_by_request"] = true;
  if (d.off_model) ++off_model_;
  if (planner::is_rendezvous(d.action)) {
    if (!d.rendezvous || d.rendezvous->node < 0) {
      abort("aborted", "rendezvous decided without a reachable rendezvous point");
      return;
    }
    const auto& rp = *d.rendezvous;
    ++rendezvous_;
    PlanOut plan;
    plan.plan_id = next_plan_id_++;
    plan.k = p.k;
    plan.t_s = p.t_s;
    plan.node = rp.node;
    plan.xy = rp.xy;
    plan.meet_time_s = p.t_s + rp.meet_after_s;
    plan.recharge_s = sc.recharge_s;
    plan.path = rp.ugv_path;
    plan.ugv_start = ugv.state;
    c.rendezvous_node = rp.node;
    c.xy = rp.xy;
    c.meet_time_s = plan.meet_time_s;
    c.plan_id = plan.plan_id;
    json path = json::array();
    for (int n : rp.ugv_path) path.push_back(w.graph.id(n));
    ev["rendezvous"] = {{"node", w.graph.id(rp.node)},
                        {"x", rp.xy.x},
                        {"y", rp.xy.y},
                        {"uav_flight_m", rp.uav_flight_m},
                        {"ugv_drive_m", rp.ugv_drive_m},
                        {"ugv_arrive_s", rp.ugv_drive_m / sc.ugv.speed_mps},
                        {"meet_after_s", rp.meet_after_s},
                        {"meet_time_s", plan.meet_time_s},
                        {"recharge_s", sc.recharge_s},
                        {"depart_after_s", rp.meet_after_s + sc.recharge_s},
                        {"return_flight_m", rp.return_flight_m},
                        {"return_s", rp.return_s},
                        {"ugv_path", path},
                        {"plan_id", plan.plan_id}};
    last_plan_ = plan;
  } else {
    last_plan_.reset();
  }
  last_command_ = c;
  events_.push_back(ev);
  last_t_ = p.t_s;
  last_request_id_ = p.request_id;
  next_k_ = p.k + 1;
  if (cb_.log) {
    // Logged before it is sent (write-ahead): a restarted planner resumes from this record
    // and sends nothing the log does not hold.
    json rec = ev;
    rec["kind"] = "decision";
    rec["t_s"] = p.t_s;
    rec["request_id"] = p.request_id;
    if (last_plan_) {
      const auto& pl = *last_plan_;
      const auto& st = pl.ugv_start;
      rec["resume_plan"] = {{"node", pl.node},
                            {"path", pl.path},
                            {"ugv_start", {st.position.from, st.position.to, st.position.offset_m, st.heading_task}},
                            {"recharge_s", pl.recharge_s}};
    }
    rec.erase("type");
    cb_.log(rec);
  }
  resend_last();
}

void MissionPlanner::resend_last() {
  if (!last_command_) return;
  if (last_plan_ && cb_.send_plan) cb_.send_plan(*last_plan_);  // before the command: the UGV needs both anyway
  if (cb_.send_command) cb_.send_command(*last_command_);
}

int MissionPlanner::restore(const std::vector<json>& records) {
  const auto& w = world();
  int restored = 0;
  std::optional<json> outcome;
  for (const json& r : records) {
    const std::string kind = r.value("kind", "");
    if (kind == "decision_point") {
      DecisionPoint p;
      p.request_id = r.at("request_id").get<std::uint64_t>();
      p.k = r.at("k").get<int>();
      p.t_s = r.at("t_s").get<double>();
      p.energy_j = r.at("energy_j").get<double>();
      if (!events_.empty()) events_.back()["end_time_s"] = p.t_s;
      pending_ = p;
    } else if (kind == "rendezvous_request") {
      const int from = r.at("honoured_at_k").get<int>();
      if (!forced_rendezvous_from_k_ || from < *forced_rendezvous_from_k_) forced_rendezvous_from_k_ = from;
    } else if (kind == "decision") {
      json ev = r;
      for (const char* key : {"kind", "t_s", "wall_s", "request_id", "resume_plan"}) ev.erase(key);
      ev["type"] = "decision";
      CommandOut c;
      c.request_id = r.at("request_id").get<std::uint64_t>();
      c.k = r.at("k").get<int>();
      c.t_s = r.at("time_s").get<double>();
      const std::string action = r.at("action").get<std::string>();
      bool known = false;
      for (auto a : {planner::Action::kForwardBe, planner::Action::kForwardBr, planner::Action::kRendezvousBe,
                     planner::Action::kRendezvousBr})
        if (action == planner::to_string(a)) {
          c.action = a;
          known = true;
        }
      if (!known) throw InputError("mission log: unknown action \"" + action + "\"");
      c.off_model = r.at("off_model").get<bool>();
      last_plan_.reset();
      if (r.at("rendezvous").is_object()) {
        const json& rv = r["rendezvous"];
        const json& rp = r.at("resume_plan");
        PlanOut plan;
        plan.plan_id = rv.at("plan_id").get<std::uint64_t>();
        plan.k = c.k;
        plan.t_s = c.t_s;
        plan.node = rp.at("node").get<int>();
        plan.xy = {rv.at("x").get<double>(), rv.at("y").get<double>()};
        plan.meet_time_s = rv.at("meet_time_s").get<double>();
        plan.recharge_s = rp.at("recharge_s").get<double>();
        plan.path = rp.at("path").get<std::vector<int>>();
        const json& st = rp.at("ugv_start");
        plan.ugv_start.position = {st.at(0).get<int>(), st.at(1).get<int>(), st.at(2).get<double>()};
        plan.ugv_start.heading_task = st.at(3).get<int>();
        if (plan.node < 0 || plan.node >= w.graph.node_count()) throw InputError("mission log: plan node out of range");
        c.rendezvous_node = plan.node;
        c.xy = plan.xy;
        c.meet_time_s = plan.meet_time_s;
        c.plan_id = plan.plan_id;
        next_plan_id_ = std::max(next_plan_id_, plan.plan_id + 1);
        ++rendezvous_;
        last_plan_ = plan;
      }
      if (c.off_model) ++off_model_;
      if (forced_rendezvous_from_k_ && c.k >= *forced_rendezvous_from_k_) forced_rendezvous_from_k_.reset();
      events_.push_back(ev);
      last_command_ = c;
      last_t_ = c.t_s;
      last_request_id_ = c.request_id;
      next_k_ = c.k + 1;
      pending_.reset();
      ++restored;
    } else if (kind == "outcome") {
      outcome = r;
    }
  }
  if (outcome) {
    std::optional<UavOutcome> uav;
    if (outcome->contains("uav") && (*outcome)["uav"].is_object()) {
      const json& u = (*outcome)["uav"];
      uav = UavOutcome{u.at("outcome").get<std::string>(), u.at("total_time_s").get<double>(),
                       u.at("distance_m").get<double>(), u.at("final_energy_j").get<double>(),
                       u.at("rendezvous_count").get<int>(), u.value("extra", json())};
    }
    json extra = outcome->value("extra", json::object());
    const auto saved_log = cb_.log;
    cb_.log = nullptr;  // the outcome record is in the log already
    finish(outcome->at("outcome").get<std::string>(), outcome->value("reason", ""), uav, extra);
    cb_.log = saved_log;
  }
  return restored;
}

std::string MissionPlanner::on_uav_outcome(const UavOutcome& o) {
  if (finished_) return {};
  if (o.outcome != "completed" && o.outcome != "uav_depleted") return reject("outcome", "unknown outcome \"" + o.outcome + "\"");
  if (!std::isfinite(o.total_time_s) || !std::isfinite(o.distance_m) || o.total_time_s < last_t_)
    return reject("outcome", "non-finite or inconsistent outcome fields");
  const int K = world().scenario.legs();
  if (o.outcome == "completed" && next_k_ != K)
    return reject("outcome", "completed reported after " + std::to_string(next_k_) + " of " + std::to_string(K) + " decisions");
  finish(o.outcome, "", o);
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
  pending_.reset();
  if (!events_.empty() && uav) events_.back()["end_time_s"] = uav->total_time_s;
  json s = summary(outcome, reason, uav);
  if (extra.is_object())
    for (const auto& [key, value] : extra.items()) s[key] = value;
  if (cb_.log) {
    json rec = {{"kind", "outcome"}, {"outcome", outcome}, {"reason", reason}, {"total_time_s", s["total_time_s"]},
                {"rendezvous_count", s["rendezvous_count"]}, {"distance_m", s["distance_m"]}};
    if (extra.is_object() && !extra.empty()) rec["extra"] = extra;
    if (uav)
      rec["uav"] = {{"outcome", uav->outcome}, {"total_time_s", uav->total_time_s}, {"distance_m", uav->distance_m},
                    {"final_energy_j", uav->final_energy_j}, {"rendezvous_count", uav->rendezvous_count},
                    {"extra", uav->extra}};
    cb_.log(rec);
  }
  if (cb_.finished) cb_.finished(s);
}

json MissionPlanner::summary(const std::string& outcome, const std::string& reason, const std::optional<UavOutcome>& uav) const {
  const auto& sc = world().scenario;
  json s = {{"outcome", outcome},
            {"trial", cfg_.trial},
            {"seed", cfg_.seed},
            {"delta", policy_->info.delta},
            {"scenario", sc.name},
            {"scenario_hash", sc.hash},
            {"policy_expected_time_s", policy_->info.expected_time_s},
            {"policy_risk", policy_->info.risk},
            {"time_scale", cfg_.time_scale},
            {"team_id", cfg_.team_id},
            {"total_time_s", uav ? json(uav->total_time_s) : json(last_t_)},
            {"distance_m", uav ? json(uav->distance_m) : json(nullptr)},
            {"rendezvous_count", rendezvous_},
            {"decisions", static_cast<int>(events_.size())},
            {"off_model_decisions", off_model_},
            {"final_energy_j", uav ? json(uav->final_energy_j) : json(nullptr)},
            {"events", events_}};
  if (!reason.empty()) s["reason"] = reason;
  if (uav && outcome == "uav_depleted" && !events_.empty()) s["depleted_at_k"] = events_.back()["k"];
  if (uav && !uav->extra.is_null()) s["uav"] = uav->extra;
  return s;
}

}  // namespace rdv::planner_node
