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
    // Deterministic (not seeded); active once the mission is announced (it holds what comes first).
    : VehicleNode(io,
                  {.role = dds::VehicleRole::kUgv,
                   .team_id = opt.ids.team_id,
                   .vehicle_id = opt.ids.ugv_id,
                   .uav_id = opt.ids.uav_id},
                  scenario, opt),
      world_(std::make_unique<common::World>(std::move(scenario))),
      ids_(opt.ids),
      chargers_(opt.fleet_chargers) {
  using dds::QosKind;
  // The endpoint table (topic type, QoS, peers to reach before answering, watched peer, handler).
  state_writer_ = &table().writer<msg::UgvState>(
      {.qos = QosKind::kState, .manual_liveliness = true, .reach = {"planner"}, .watch = {}});
  // The UAV reads it too: it charges only once this UGV reported its arrival.
  status_writer_ = &table().writer<msg::RendezvousStatus>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner", "uav"}, .watch = {}});
  event_writer_ = &table().writer<msg::MissionEvent>({});
  set_event_writer(*event_writer_);
  declare_mission_endpoints();
  table().reader<msg::UavState>({.qos = QosKind::kState, .manual_liveliness = false, .reach = {}, .watch = {}},
                                [this](const msg::UavState& m, const dds::Sender& from) {
                                  // A pair's phase changes ask nothing; a fleet's tell where its UAVs are.
                                  if (m.request_id() != 0 || spec().fleet()) handle(Input(m), from);
                                });
  table().reader<msg::UavCommand>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}},
      [this](const msg::UavCommand& m, const dds::Sender& from) { handle(Input(m), from); });
  table().reader<msg::RendezvousPlan>(
      {.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {"planner"}, .watch = {}},
      [this](const msg::RendezvousPlan& m, const dds::Sender& from) { handle(Input(m), from); });
  // A (re)started planner may not have our last answer: send it again.
  // A (re)started UAV may not have our last arrival (it charges only after it): send it again.
  table().on_peer_joined = [this](const std::string& role) {
    if (replaying_ || !active()) return;
    if (fleet_exec_) {
      for (std::size_t i = 0; i < fleet_uavs_.size(); ++i) {
        Ids ids = ids_;
        ids.uav_id = fleet_uavs_[i];
        if (role == "planner" && fleet_answers_[i])
          if (!state_writer_->write(to_msg(*fleet_answers_[i], *world_, ids, next_seq())))
            spdlog::error("ugv: UgvState not written");
        if (role == fleet_uavs_[i] && fleet_arrivals_[i])
          if (!status_writer_->write(to_msg(*fleet_arrivals_[i], ids, next_seq())))
            spdlog::error("ugv: RendezvousStatus not written");
      }
      return;
    }
    if (role == "planner" && last_answer_)
      if (!state_writer_->write(to_msg(*last_answer_, *world_, ids_, next_seq())))
        spdlog::error("ugv: UgvState not written");
    if (role == "uav" && last_arrival_)
      if (!status_writer_->write(to_msg(*last_arrival_, ids_, next_seq())))
        spdlog::error("ugv: RendezvousStatus not written");
  };
}

UgvNode::~UgvNode() = default;

const char* UgvNode::type_name(const Input& in) {
  return std::holds_alternative<msg::UavState>(in) ? "UavState"
         : std::holds_alternative<msg::UavCommand>(in) ? "UavCommand"
                                                       : "RendezvousPlan";
}

void UgvNode::reject(const std::string& what, const std::string& why, int k) {
  spdlog::warn("ugv: rejected {}: {}", what, why);
  event_writer_->write(mission_event("rejected", what + ": " + why, 0.0, k));
}

void UgvNode::save() {
  VehicleNode::save({{"origin_unix_ns", origin_set_ ? json(origin_unix_ns_) : json(nullptr)}, {"orders", orders_}});
}

void UgvNode::answer(const ugv::StateAnswer& a) {
  last_answer_ = a;
  if (replaying_) return;  // sent before the restart; the last one is sent again after the replay
  if (!state_writer_->write(to_msg(a, *world_, ids_, next_seq()))) spdlog::error("ugv: UgvState not written");
  const auto xy = world_->graph.position_xy(a.state.position);
  char buf[200];
  std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  (%.0f, %.0f) heading to task %d, %s", a.t_s, xy.x, xy.y,
                a.state.heading_task, ugv::to_string(a.phase));
  progress(buf);
}

bool UgvNode::replay_checkpoint() {
  if (!restored()->at("origin_unix_ns").is_null()) {
    origin_unix_ns_ = restored()->at("origin_unix_ns").get<std::int64_t>();
    scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
    origin_set_ = true;
  }
  replaying_ = true;
  for (const json& order : restored()->at("orders")) {
    const std::string why = apply(order);
    if (!why.empty()) {
      spdlog::error("ugv: the checkpoint's order {} no longer applies: {}", order.dump(), why);
      lifecycle().finish(dds::kExitError);
      return false;
    }
  }
  replaying_ = false;
  return true;
}

void UgvNode::start() {
  if (spec().fleet()) return start_fleet();
  scheduler_ = std::make_unique<AsioScheduler>(io(), mission()->time_scale());
  vehicle_ = std::make_unique<ugv::SimulatedUgv>(*world_, disturbances());
  ugv::UgvExecutor::Callbacks cb;
  cb.on_state = [this](const ugv::StateAnswer& a) { answer(a); };
  cb.on_rendezvous_status = [this](const ugv::StatusReport& s) {
    if (!active()) return;
    if (s.status == ugv::RendezvousStatus::kArrived) last_arrival_ = s;  // sent or not before a restart
    if (!fresh_report()) return;
    if (!status_writer_->write(to_msg(s, ids_, next_seq()))) spdlog::error("ugv: RendezvousStatus not written");
    save();
    char buf[160];
    std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  rendezvous %llu: %s", s.t_s,
                  static_cast<unsigned long long>(s.plan_id), ugv::to_string(s.status));
    progress(buf);
  };
  executor_ = std::make_unique<ugv::UgvExecutor>(*world_, *vehicle_, *scheduler_, cb);
  if (restored()) {
    if (!replay_checkpoint()) return;
    progress("[ugv] resumed from the checkpoint: " + std::to_string(orders_.size()) + " orders, " +
             std::to_string(executor_->decisions_applied()) + " decisions carried out");
    if (last_answer_) answer(*last_answer_);  // the planner may be waiting for it
  }
  report_disturbances([this](const std::string& text) { event_writer_->write(mission_event("disturbances", text)); });
  progress("[ugv] mission announced: seed " + std::to_string(mission()->seed()) + ", time scale " +
           std::to_string(mission()->time_scale()));
  // Judged again now that the mission names its members: a sample that came before may be a
  // claimant's of the planner's name (dropped: its claim was logged).
  while (!before_start_.empty()) {
    const auto [in, then] = before_start_.front();
    before_start_.pop_front();
    const dds::Sender from = table().sender_of(then.writer);
    if (!from.claimant) dispatch(in, from);
  }
}

void UgvNode::handle(const Input& in, const dds::Sender& from) {
  if (lifecycle().state() == dds::NodeState::kFinishing || lifecycle().state() == dds::NodeState::kDone) return;
  if (!executor_ && !fleet_exec_) {
    if (before_start_.size() < 10000) before_start_.emplace_back(in, from);
    return;
  }
  if (fleet_exec_) return dispatch_fleet(in, from);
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
    if (fleet_exec_) {
      why = apply_fleet(order);
    } else if (kind == "decision_point") {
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

// ---------------------------------------------------------------- a fleet's UGV

int UgvNode::fleet_index(const std::string& uav_id) const {
  for (std::size_t i = 0; i < fleet_uavs_.size(); ++i)
    if (fleet_uavs_[i] == uav_id) return static_cast<int>(i);
  return -1;
}

void UgvNode::start_fleet() {
  const msg::MissionAnnouncement& m = *mission();
  fleet_uavs_ = dds::announced_binding(m).uavs_of(ids_.ugv_id);
  scheduler_ = std::make_unique<AsioScheduler>(io(), m.time_scale());
  shared_ = std::make_unique<ugv::SharedUgv>(*world_, disturbances(), chargers_);
  fleet_answers_.assign(fleet_uavs_.size(), std::nullopt);
  fleet_arrivals_.assign(fleet_uavs_.size(), std::nullopt);
  ugv::FleetUgvExecutor::Callbacks cb;
  cb.on_state = [this](int uav, const ugv::StateAnswer& a) { fleet_answer(uav, a); };
  cb.on_rendezvous_status = [this](int uav, const ugv::StatusReport& s) { fleet_status(uav, s); };
  fleet_exec_ = std::make_unique<ugv::FleetUgvExecutor>(*world_, *shared_, *scheduler_,
                                                        static_cast<int>(fleet_uavs_.size()), cb);
  if (restored()) {
    if (!replay_checkpoint()) return;
    progress("[ugv] resumed from the checkpoint: " + std::to_string(orders_.size()) + " orders");
    for (std::size_t i = 0; i < fleet_uavs_.size(); ++i)
      if (fleet_answers_[i]) fleet_answer(static_cast<int>(i), *fleet_answers_[i]);  // the planner may be waiting
  }
  report_disturbances([this](const std::string& text) { event_writer_->write(mission_event("disturbances", text)); });
  std::string list;
  for (const auto& u : fleet_uavs_) list += (list.empty() ? "" : ", ") + u;
  progress("[ugv] fleet mission announced: " + ids_.ugv_id + " serves " + list + "; seed " + std::to_string(m.seed()) +
           ", time scale " + std::to_string(m.time_scale()));
  if (m.time_scale() > 0.0) {
    clock_timer_ = std::make_unique<boost::asio::steady_timer>(io());
    fleet_clock();
  }
  while (!before_start_.empty()) {
    const auto [in, then] = before_start_.front();
    before_start_.pop_front();
    const dds::Sender from = table().sender_of(then.writer);
    if (!from.claimant) dispatch_fleet(in, from);
  }
}

// A paced mission: every UAV is past the sim clock less the margin (a message takes less than
// kMarginWallS of wall time), so the executor need not wait for the reports of UAVs in the air.
void UgvNode::fleet_clock() {
  constexpr double kTickWallS = 0.1;
  constexpr double kMarginWallS = 0.5;
  if (origin_set_ && fleet_exec_) {
    const double scale = mission()->time_scale();
    const double now_s =
        static_cast<double>(dds::unix_now_ns() - origin_unix_ns_) * 1e-9 * scale;
    fleet_exec_->on_clock(now_s, kMarginWallS * scale);
  }
  dds::run_after(*clock_timer_, dds::steady_duration(kTickWallS), [this] {
    if (active()) fleet_clock();
  });
}

void UgvNode::fleet_answer(int uav, const ugv::StateAnswer& a) {
  fleet_answers_[static_cast<std::size_t>(uav)] = a;
  if (replaying_) return;
  Ids ids = ids_;
  ids.uav_id = fleet_uavs_[static_cast<std::size_t>(uav)];
  if (!state_writer_->write(to_msg(a, *world_, ids, next_seq()))) spdlog::error("ugv: UgvState not written");
  const auto xy = world_->graph.position_xy(a.state.position);
  char buf[240];
  std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  for %s: (%.0f, %.0f) heading to task %d, %s", a.t_s,
                ids.uav_id.c_str(), xy.x, xy.y, a.state.heading_task, ugv::to_string(a.phase));
  progress(buf);
}

void UgvNode::fleet_status(int uav, const ugv::StatusReport& s) {
  if (!active()) return;
  if (s.status == ugv::RendezvousStatus::kArrived) fleet_arrivals_[static_cast<std::size_t>(uav)] = s;
  if (!fresh_report()) return;
  Ids ids = ids_;
  ids.uav_id = fleet_uavs_[static_cast<std::size_t>(uav)];
  if (!status_writer_->write(to_msg(s, ids, next_seq()))) spdlog::error("ugv: RendezvousStatus not written");
  save();
  char buf[200];
  std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  rendezvous %llu (%s): %s", s.t_s,
                static_cast<unsigned long long>(s.plan_id), ids.uav_id.c_str(), ugv::to_string(s.status));
  progress(buf);
}

std::string UgvNode::apply_fleet(const json& order) {
  const std::string kind = order.at("order").get<std::string>();
  const int uav = fleet_index(order.at("uav").get<std::string>());
  if (uav < 0) throw InputError("checkpoint: an order for a UAV not bound to this UGV");
  if (kind == "decision_point")
    return fleet_exec_->on_decision_point(uav, order.at("k").get<int>(), order.at("t_s").get<double>(),
                                          order.at("request_id").get<std::uint64_t>());
  if (kind == "command")
    return fleet_exec_->on_command(uav, order.at("k").get<int>(), order.at("request_id").get<std::uint64_t>(),
                                   order.at("rendezvous").get<bool>());
  if (kind == "plan") return fleet_exec_->on_plan(uav, plan_from_checkpoint(order.at("plan"), *world_));
  if (kind == "progress") {
    fleet_exec_->on_progress(uav, order.at("t_s").get<double>());
    return {};
  }
  if (kind == "finished") {
    fleet_exec_->on_finished(uav);
    return {};
  }
  throw InputError("checkpoint: unknown order \"" + kind + "\"");
}

void UgvNode::dispatch_fleet(const Input& in, const dds::Sender& from) {
  try {
    // Decision points from the UAVs bound to this UGV (each by its own identity), commands and
    // plans for them from the planner the announcement names (docs/security.md).
    const msg::MissionAnnouncement& m = *mission();
    const bool from_planner = from.is(m.team_id(), m.planner_id(), "planner");
    if (const auto* s = std::get_if<msg::UavState>(&in)) {
      if (s->team_id() != ids_.team_id) return;  // another team's (teams share a domain)
      const int uav = fleet_index(s->vehicle_id());
      if (uav < 0) return;  // a UAV bound to another UGV
      if (!from.is(m.team_id(), s->vehicle_id(), peer_role(s->vehicle_id(), dds::VehicleRole::kUav)))
        return reject("UavState", "not from " + s->vehicle_id() + ": sent by " + from.describe(), -1);
      if (s->k() > 1000000u) return reject("UavState", "k out of range", -1);
      if (!std::isfinite(s->sim_time_s()) || !std::isfinite(s->energy_j()) || !std::isfinite(s->x()) ||
          !std::isfinite(s->y()))
        return reject("UavState", "time, energy or position not finite", static_cast<int>(s->k()));
      if (!origin_set_) {
        const double scale = m.time_scale();
        const double behind_s = scale > 0.0 ? s->sim_time_s() / scale : 0.0;
        origin_unix_ns_ = dds::unix_now_ns() - static_cast<std::int64_t>(behind_s * 1e9);
        scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
        origin_set_ = true;
      }
      if (s->request_id() == 0) {
        // Where the UAV is: journaled only when it tells the executor something new.
        const bool over = s->phase() == msg::UAV_COMPLETED || s->phase() == msg::UAV_DEPLETED;
        if (over) return (void)apply({{"order", "finished"}, {"uav", s->vehicle_id()}});
        return (void)apply({{"order", "progress"}, {"uav", s->vehicle_id()}, {"t_s", s->sim_time_s()}});
      }
      if (static_cast<int>(s->k()) < fleet_exec_->decisions_applied(uav)) return;  // asked again after a restart
      const std::string why = apply({{"order", "decision_point"}, {"uav", s->vehicle_id()}, {"k", s->k()},
                                     {"t_s", s->sim_time_s()}, {"request_id", s->request_id()}});
      if (!why.empty()) reject("UavState", s->vehicle_id() + ": " + why, static_cast<int>(s->k()));
    } else if (const auto* c = std::get_if<msg::UavCommand>(&in)) {
      if (c->team_id() != ids_.team_id) return;  // another team's
      const int uav = fleet_index(c->vehicle_id());
      if (uav < 0) return;  // for a UAV bound to another UGV
      if (!from_planner) return reject("UavCommand", "not from the team's planner: sent by " + from.describe(), -1);
      if (c->k() > 1000000u) return reject("UavCommand", "k out of range", -1);
      if (static_cast<int>(c->k()) < fleet_exec_->decisions_applied(uav)) return;  // sent again to a rejoining peer
      const std::string why = apply({{"order", "command"}, {"uav", c->vehicle_id()}, {"k", c->k()},
                                     {"request_id", c->request_id()}, {"rendezvous", is_rendezvous_command(*c)}});
      if (!why.empty()) reject("UavCommand", c->vehicle_id() + ": " + why, static_cast<int>(c->k()));
    } else if (const auto* p = std::get_if<msg::RendezvousPlan>(&in)) {
      if (p->team_id() != ids_.team_id || p->ugv_id() != ids_.ugv_id) return;  // another team's or UGV's
      const int uav = fleet_index(p->uav_id());
      if (uav < 0) return reject("RendezvousPlan", "for \"" + p->uav_id() + "\", not a UAV bound to this UGV", -1);
      if (!from_planner) return reject("RendezvousPlan", "not from the team's planner: sent by " + from.describe(), -1);
      const ugv::Plan plan = to_plan(*p, *world_);
      if (plan.k < fleet_exec_->decisions_applied(uav)) return;  // carried out already (latched copy seen again)
      const std::string why = apply({{"order", "plan"}, {"uav", p->uav_id()}, {"plan", checkpoint_json(plan)}});
      if (!why.empty()) return reject("RendezvousPlan", p->uav_id() + ": " + why, plan.k);
      char buf[240];
      std::snprintf(buf, sizeof buf, "[ugv] rendezvous plan %llu for %s at tour node %d: meet at %s at t = %.2f s",
                    static_cast<unsigned long long>(plan.plan_id), p->uav_id().c_str(), plan.k, p->node_id().c_str(),
                    plan.meet_time_s);
      progress(buf);
    }
  } catch (const Error& e) {
    reject(type_name(in), e.what(), -1);
  }
}

void UgvNode::dispatch(const Input& in, const dds::Sender& from) {
  try {
    // Only the announced team members are obeyed (docs/security.md): decision points from the
    // team's UAV, commands and plans from the planner the announcement names.
    const msg::MissionAnnouncement& m = *mission();
    const bool from_planner = from.is(m.team_id(), m.planner_id(), "planner");
    if (const auto* s = std::get_if<msg::UavState>(&in); s && !from.is(m.team_id(), m.uav_id(), "uav"))
      return reject("UavState", "not from the team's UAV: sent by " + from.describe(), -1);
    if (std::holds_alternative<msg::UavCommand>(in) && !from_planner)
      return reject("UavCommand", "not from the team's planner: sent by " + from.describe(), -1);
    if (std::holds_alternative<msg::RendezvousPlan>(in) && !from_planner)
      return reject("RendezvousPlan", "not from the team's planner: sent by " + from.describe(), -1);
    if (const auto* s = std::get_if<msg::UavState>(&in)) {
      if (s->team_id() != ids_.team_id || s->vehicle_id() != ids_.uav_id)
        return reject("UavState", "unknown team \"" + s->team_id() + "\" or vehicle \"" + s->vehicle_id() + "\"", -1);
      if (s->k() > 1000000u) return reject("UavState", "k out of range", -1);
      if (!std::isfinite(s->energy_j()) || !std::isfinite(s->x()) || !std::isfinite(s->y()))
        return reject("UavState", "energy or position not finite", static_cast<int>(s->k()));
      if (static_cast<int>(s->k()) < executor_->decisions_applied()) return;  // asked again after a restart
      if (!origin_set_) {
        const double scale = m.time_scale();
        const double behind_s = scale > 0.0 && std::isfinite(s->sim_time_s()) ? s->sim_time_s() / scale : 0.0;
        origin_unix_ns_ = dds::unix_now_ns() - static_cast<std::int64_t>(behind_s * 1e9);
        scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
        origin_set_ = true;
      }
      const std::string why = apply({{"order", "decision_point"}, {"k", s->k()}, {"t_s", s->sim_time_s()},
                                     {"request_id", s->request_id()}});
      if (!why.empty()) reject("UavState", why, static_cast<int>(s->k()));
    } else if (const auto* c = std::get_if<msg::UavCommand>(&in)) {
      if (c->team_id() != ids_.team_id || c->vehicle_id() != ids_.uav_id)
        return reject("UavCommand", "unknown team \"" + c->team_id() + "\" or vehicle \"" + c->vehicle_id() + "\"", -1);
      if (c->k() > 1000000u) return reject("UavCommand", "k out of range", -1);
      // The planner sends its last command again to a (re)joining peer: already carried out.
      if (static_cast<int>(c->k()) < executor_->decisions_applied()) return;
      const std::string why = apply({{"order", "command"}, {"k", c->k()}, {"request_id", c->request_id()},
                                     {"rendezvous", is_rendezvous_command(*c)}});
      if (!why.empty()) reject("UavCommand", why, static_cast<int>(c->k()));
    } else if (const auto* p = std::get_if<msg::RendezvousPlan>(&in)) {
      if (p->team_id() != ids_.team_id || p->ugv_id() != ids_.ugv_id)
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
    reject(type_name(in), e.what(), -1);
  }
}

}  // namespace rdv::ugv_node
