#include "ugv_node.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::ugv_node {

namespace asio = boost::asio;
using nlohmann::json;

UgvNode::UgvNode(asio::io_context& io, common::Scenario scenario, UgvOptions opt)
    : io_(io),
      world_(std::make_unique<common::World>(std::move(scenario))),
      opt_(std::move(opt)),
      checkpoint_(opt_.state_dir, dds::member_name(opt_.ids.team_id, opt_.ids.ugv_id)) {
  opt_.disturbances = opt_.disturbances.ugv_part();
  restored_ = checkpoint_.load();
  opt_.dds.participant_name = dds::member_name(opt_.ids.team_id, opt_.ids.ugv_id);
  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  table_ = std::make_unique<dds::EndpointTable>(io_, *participant_);
  using dds::QosKind;
  // The endpoint table (topic type, QoS, peers to reach before answering, watched peer, handler).
  state_writer_ = &table_->writer<msg::UgvState>(
      {.qos = QosKind::kState, .manual_liveliness = true, .reach = {"planner"}, .watch = {}});
  status_writer_ = &table_->writer<msg::RendezvousStatus>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}});
  event_writer_ = &table_->writer<msg::MissionEvent>({});
  table_->reader<msg::MissionAnnouncement>(
      {.qos = QosKind::kLatched, .manual_liveliness = true, .reach = {"planner"}, .watch = "planner"},
      [this](const msg::MissionAnnouncement& m, const dds::Sender& from) { handle(m, from); });
  table_->reader<msg::UavState>({.qos = QosKind::kState, .manual_liveliness = false, .reach = {}, .watch = {}},
                                [this](const msg::UavState& m, const dds::Sender& from) {
                                  if (m.request_id() != 0) handle(Input(m), from);  // phase changes ask nothing
                                });
  table_->reader<msg::UavCommand>({.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}},
                                  [this](const msg::UavCommand& m, const dds::Sender& from) { handle(Input(m), from); });
  table_->reader<msg::RendezvousPlan>(
      {.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {"planner"}, .watch = {}},
      [this](const msg::RendezvousPlan& m, const dds::Sender& from) { handle(Input(m), from); });
  // A (re)started planner may not have our last answer: send it again.
  table_->on_peer_joined = [this](const std::string& role) {
    if (role == "planner" && last_answer_ && !replaying_ && lifecycle_->state() == dds::NodeState::kActive)
      if (!state_writer_->write(to_msg(*last_answer_, *world_, opt_.ids, ++seq_))) spdlog::error("ugv: UgvState not written");
  };

  dds::Lifecycle::Hooks hooks;
  hooks.ready = [this] { return mission_.has_value(); };
  hooks.on_active = [this] { start(); };
  dds::watch_planner(hooks, "ugv", [this](const std::string& line) { progress(line); });
  lifecycle_ = std::make_unique<dds::Lifecycle>(io_, "ugv", opt_.bounds, opt_.dds.liveliness_lease_s, *table_,
                                                std::move(hooks));
}

UgvNode::~UgvNode() = default;

void UgvNode::progress(const std::string& line) const {
  if (opt_.quiet) return;
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

int UgvNode::run() {
  progress("[ugv] " + opt_.ids.ugv_id + " of team " + opt_.ids.team_id + " waiting for a mission announcement on domain " +
           std::to_string(opt_.dds.domain_id) + (opt_.dds.naming == dds::Naming::kRos2 ? " (ROS 2 naming)" : "") +
           (restored_ ? " (checkpoint found: will resume)" : ""));
  return lifecycle_->run();
}

void UgvNode::reject(const std::string& what, const std::string& why, int k) {
  spdlog::warn("ugv: rejected {}: {}", what, why);
  msg::MissionEvent e;
  e.team_id(opt_.ids.team_id);
  e.source_id(opt_.ids.ugv_id);
  e.seq(++seq_);
  e.kind("rejected");
  e.text(what + ": " + why);
  e.k(static_cast<std::uint32_t>(k < 0 ? 0 : k));
  event_writer_->write(e);
}

void UgvNode::handle(const msg::MissionAnnouncement& m, const dds::Sender& from) {
  if (m.team_id() != opt_.ids.team_id) {
    spdlog::info("ugv: ignoring the announcement of team \"{}\"", m.team_id());
    return;
  }
  // Only the planner an announcement names may send it, and a mission keeps its planner
  // (docs/security.md): a forged announcement (e.g. a false abort) changes nothing.
  if (!from.is(m.team_id(), m.planner_id()) || (mission_ && m.planner_id() != mission_->planner_id())) {
    spdlog::warn("ugv: rejected announcement (state {}) naming planner \"{}\": sent by {}", static_cast<int>(m.state()),
                 m.planner_id(), from.describe());
    return;
  }
  if (m.ugv_id() != opt_.ids.ugv_id || m.uav_id() != opt_.ids.uav_id) {
    spdlog::warn("ugv: rejected announcement naming UGV \"{}\" / UAV \"{}\"", m.ugv_id(), m.uav_id());
    return;
  }
  const auto& sc = world_->scenario;
  if (m.scenario_hash() != sc.hash) {
    spdlog::error("ugv: the mission is for scenario \"{}\" (hash {}), this agent loaded \"{}\" (hash {})", m.scenario_name(),
                  m.scenario_hash(), sc.name, sc.hash);
    lifecycle_->finish(dds::kExitError);
    return;
  }
  if (!std::isfinite(m.time_scale()) || m.time_scale() < 0.0) {
    spdlog::warn("ugv: rejected announcement with time scale {}", m.time_scale());
    return;
  }
  if (!dds::supersedes(m, mission_)) return;
  if (mission_ && executor_ && mission_->mission_id() != m.mission_id()) {
    spdlog::warn("ugv: rejected announcement of another mission ({})", m.mission_id());
    return;
  }
  mission_ = m;
  table_->set_peers({{"planner", dds::member_name(m.team_id(), m.planner_id())},
                     {"uav", dds::member_name(m.team_id(), m.uav_id())}});
  if (m.state() == msg::MISSION_FINISHED || m.state() == msg::MISSION_ABORTED) {
    progress(std::string("[ugv] mission ") + (m.state() == msg::MISSION_FINISHED ? "finished" : "aborted") +
             " by the planner: exiting");
    checkpoint_.remove();
    lifecycle_->finish(dds::kExitOk);
    return;
  }
  lifecycle_->poke();
}

void UgvNode::save() {
  checkpoint_.save({{"mission_id", mission_->mission_id()},
                    {"team_id", opt_.ids.team_id},
                    {"ugv_id", opt_.ids.ugv_id},
                    {"scenario_hash", world_->scenario.hash},
                    {"origin_unix_ns", origin_set_ ? json(origin_unix_ns_) : json(nullptr)},
                    {"orders", orders_},
                    {"disturbances", common::to_json(opt_.disturbances)},
                    {"reports_sent", reports_sent_}});
}

void UgvNode::answer(const ugv::StateAnswer& a) {
  last_answer_ = a;
  if (replaying_) return;  // sent before the restart; the last one is sent again after the replay
  if (!state_writer_->write(to_msg(a, *world_, opt_.ids, ++seq_))) spdlog::error("ugv: UgvState not written");
  const auto xy = world_->graph.position_xy(a.state.position);
  char buf[200];
  std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  (%.0f, %.0f) heading to task %d, %s", a.t_s, xy.x, xy.y,
                a.state.heading_task, ugv::to_string(a.phase));
  progress(buf);
}

void UgvNode::start() {
  if (executor_) return;
  // Resume only a checkpoint of this very mission.
  if (restored_ && !(restored_->value("mission_id", std::uint64_t{0}) == mission_->mission_id() &&
                     restored_->value("scenario_hash", "") == world_->scenario.hash))
    restored_.reset();
  // The checkpoint replays the orders through the vehicle: only under the same disturbances do
  // they put it where it was (a UGV restarted inside a ugv_stop window is still stopped).
  if (restored_ && common::disturbances_from_json(restored_->value("disturbances", json::array())) != opt_.disturbances) {
    spdlog::error("ugv: the checkpoint was written under disturbances {}, this run has {}: not resuming",
                  restored_->value("disturbances", json::array()).dump(), common::to_json(opt_.disturbances).dump());
    lifecycle_->finish(dds::kExitError);
    return;
  }
  scheduler_ = std::make_unique<AsioScheduler>(io_, mission_->time_scale());
  vehicle_ = std::make_unique<ugv::SimulatedUgv>(*world_, opt_.disturbances);
  ugv::UgvExecutor::Callbacks cb;
  cb.on_state = [this](const ugv::StateAnswer& a) { answer(a); };
  cb.on_rendezvous_status = [this](const ugv::StatusReport& s) {
    if (lifecycle_->state() != dds::NodeState::kActive) return;
    ++reports_seen_;
    if (reports_seen_ <= reports_sent_) return;  // sent before the restart
    reports_sent_ = reports_seen_;
    if (!status_writer_->write(to_msg(s, opt_.ids, ++seq_))) spdlog::error("ugv: RendezvousStatus not written");
    save();
    char buf[160];
    std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  rendezvous %llu: %s", s.t_s,
                  static_cast<unsigned long long>(s.plan_id), ugv::to_string(s.status));
    progress(buf);
  };
  executor_ = std::make_unique<ugv::UgvExecutor>(*world_, *vehicle_, *scheduler_, cb);
  if (restored_) {
    if (!restored_->at("origin_unix_ns").is_null()) {
      origin_unix_ns_ = restored_->at("origin_unix_ns").get<std::int64_t>();
      scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
      origin_set_ = true;
    }
    reports_sent_ = restored_->at("reports_sent").get<std::uint64_t>();
    replaying_ = true;
    for (const json& order : restored_->at("orders")) {
      const std::string why = apply(order);
      if (!why.empty()) {
        spdlog::error("ugv: the checkpoint's order {} no longer applies: {}", order.dump(), why);
        lifecycle_->finish(dds::kExitError);
        return;
      }
    }
    replaying_ = false;
    progress("[ugv] resumed from the checkpoint: " + std::to_string(orders_.size()) + " orders, " +
             std::to_string(executor_->decisions_applied()) + " decisions carried out");
    if (last_answer_) answer(*last_answer_);  // the planner may be waiting for it
  }
  if (!opt_.disturbances.empty()) {
    std::string text;
    for (const auto& spec : opt_.disturbances.specs()) text += (text.empty() ? "" : " ") + spec;
    if (!restored_) {
      // Into the planner's mission log (a vehicle_event): the world this mission drives in.
      msg::MissionEvent e;
      e.team_id(opt_.ids.team_id);
      e.source_id(opt_.ids.ugv_id);
      e.seq(++seq_);
      e.kind("disturbances");
      e.text(text);
      event_writer_->write(e);
    }
    progress("[ugv] disturbances in force: " + text);
  }
  progress("[ugv] mission announced: seed " + std::to_string(mission_->seed()) + ", time scale " +
           std::to_string(mission_->time_scale()));
  while (!before_start_.empty()) {
    const auto [in, from] = before_start_.front();
    before_start_.pop_front();
    dispatch(in, from);
  }
}

void UgvNode::handle(const Input& in, const dds::Sender& from) {
  if (lifecycle_->state() == dds::NodeState::kFinishing || lifecycle_->state() == dds::NodeState::kDone) return;
  if (!executor_) {
    if (before_start_.size() < 10000) before_start_.emplace_back(in, from);
    return;
  }
  dispatch(in, from);
}

std::string UgvNode::apply(const json& order) {
  // Journaled before it is applied (write-ahead): whatever the executor then sends (an answer,
  // a status) is only seen by the peers once the checkpoint holds the order that caused it.
  orders_.push_back(order);
  if (!replaying_) save();
  auto undo = [this] {
    orders_.erase(orders_.size() - 1);
    if (!replaying_) save();
  };
  const std::string kind = order.at("order").get<std::string>();
  std::string why;
  try {
    if (kind == "decision_point") {
      why = executor_->on_decision_point(order.at("k").get<int>(), order.at("t_s").get<double>(),
                                         order.at("request_id").get<std::uint64_t>());
    } else if (kind == "command") {
      why = executor_->on_command(order.at("k").get<int>(), order.at("request_id").get<std::uint64_t>(),
                                  order.at("rendezvous").get<bool>());
    } else if (kind == "plan") {
      why = executor_->on_plan(plan_from_checkpoint(order.at("plan"), *world_));
    } else {
      throw InputError("checkpoint: unknown order \"" + kind + "\"");
    }
  } catch (...) {
    undo();
    throw;
  }
  if (!why.empty()) undo();
  return why;
}

void UgvNode::dispatch(const Input& in, const dds::Sender& from) {
  try {
    // Only the announced team members are obeyed (docs/security.md): decision points from the
    // team's UAV, commands and plans from the planner the announcement names.
    const bool from_planner = from.is(mission_->team_id(), mission_->planner_id());
    if (const auto* s = std::get_if<msg::UavState>(&in); s && !from.is(mission_->team_id(), mission_->uav_id()))
      return reject("UavState", "not from the team's UAV: sent by " + from.describe(), -1);
    if (std::holds_alternative<msg::UavCommand>(in) && !from_planner)
      return reject("UavCommand", "not from the team's planner: sent by " + from.describe(), -1);
    if (std::holds_alternative<msg::RendezvousPlan>(in) && !from_planner)
      return reject("RendezvousPlan", "not from the team's planner: sent by " + from.describe(), -1);
    if (const auto* s = std::get_if<msg::UavState>(&in)) {
      if (s->team_id() != opt_.ids.team_id || s->vehicle_id() != opt_.ids.uav_id)
        return reject("UavState", "unknown team \"" + s->team_id() + "\" or vehicle \"" + s->vehicle_id() + "\"", -1);
      if (s->k() > 1000000u) return reject("UavState", "k out of range", -1);
      if (!std::isfinite(s->energy_j()) || !std::isfinite(s->x()) || !std::isfinite(s->y()))
        return reject("UavState", "energy or position not finite", static_cast<int>(s->k()));
      if (static_cast<int>(s->k()) < executor_->decisions_applied()) return;  // asked again after a restart
      if (!origin_set_) {
        const double scale = mission_->time_scale();
        const double behind_s = scale > 0.0 && std::isfinite(s->sim_time_s()) ? s->sim_time_s() / scale : 0.0;
        origin_unix_ns_ = dds::unix_now_ns() - static_cast<std::int64_t>(behind_s * 1e9);
        scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
        origin_set_ = true;
      }
      const std::string why = apply({{"order", "decision_point"}, {"k", s->k()}, {"t_s", s->sim_time_s()},
                                     {"request_id", s->request_id()}});
      if (!why.empty()) reject("UavState", why, static_cast<int>(s->k()));
    } else if (const auto* c = std::get_if<msg::UavCommand>(&in)) {
      if (c->team_id() != opt_.ids.team_id || c->vehicle_id() != opt_.ids.uav_id)
        return reject("UavCommand", "unknown team \"" + c->team_id() + "\" or vehicle \"" + c->vehicle_id() + "\"", -1);
      if (c->k() > 1000000u) return reject("UavCommand", "k out of range", -1);
      // The planner sends its last command again to a (re)joining peer: already carried out.
      if (static_cast<int>(c->k()) < executor_->decisions_applied()) return;
      const std::string why = apply({{"order", "command"}, {"k", c->k()}, {"request_id", c->request_id()},
                                     {"rendezvous", is_rendezvous_command(*c)}});
      if (!why.empty()) reject("UavCommand", why, static_cast<int>(c->k()));
    } else if (const auto* p = std::get_if<msg::RendezvousPlan>(&in)) {
      if (p->team_id() != opt_.ids.team_id || p->ugv_id() != opt_.ids.ugv_id)
        return reject("RendezvousPlan", "unknown team \"" + p->team_id() + "\" or UGV \"" + p->ugv_id() + "\"", -1);
      const ugv::Plan plan = to_plan(*p, *world_);
      if (plan.k < executor_->decisions_applied()) return;  // carried out already (latched copy seen again)
      const std::string why = apply({{"order", "plan"}, {"plan", checkpoint_json(plan)}});
      if (!why.empty()) return reject("RendezvousPlan", why, plan.k);
      char buf[200];
      std::snprintf(buf, sizeof buf, "[ugv] rendezvous plan %llu for tour node %d: meet at %s at t = %.2f s",
                    static_cast<unsigned long long>(plan.plan_id), plan.k, p->node_id().c_str(), plan.meet_time_s);
      progress(buf);
    }
  } catch (const Error& e) {
    reject(std::holds_alternative<msg::UavState>(in) ? "UavState"
           : std::holds_alternative<msg::UavCommand>(in) ? "UavCommand"
                                                         : "RendezvousPlan",
           e.what(), -1);
  }
}

}  // namespace rdv::ugv_node
