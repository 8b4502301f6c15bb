#include "uav_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdio>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::uav_node {

namespace asio = boost::asio;
using nlohmann::json;
using namespace std::chrono_literals;

std::pair<double, double> median_p99(std::vector<double> v) {
  if (v.empty()) return {0.0, 0.0};
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
  };
  return {rank(0.5), rank(0.99)};
}

UavNode::UavNode(asio::io_context& io, common::Scenario scenario, UavOptions opt)
    // Its legs draw from the mission seed; it flies once the planner declares the mission running.
    : VehicleNode(io,
                  {.role = dds::VehicleRole::kUav,
                   .team_id = opt.ids.team_id,
                   .vehicle_id = opt.ids.uav_id,
                   .uav_id = opt.ids.uav_id,
                   .seeded = true,
                   .waits_for_running = true},
                  scenario, opt),
      sc_(std::move(scenario)),
      ids_(opt.ids),
      request_rendezvous_below_soc_(opt.request_rendezvous_below_soc),
      charger_wait_s_(opt.charger_wait_s),
      vehicle_kind_(opt.vehicle),
      px4_timer_(io),
      charger_timer_(io) {
  using dds::QosKind;
  // The endpoint table (topic type, QoS, peers to reach before flying, watched peer, handler).
  state_writer_ = &table().writer<msg::UavState>(
      {.qos = QosKind::kState, .manual_liveliness = true, .reach = {"planner", "ugv"}, .watch = {}});
  status_writer_ = &table().writer<msg::RendezvousStatus>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}});
  request_writer_ = &table().writer<msg::RendezvousRequest>({});
  event_writer_ = &table().writer<msg::MissionEvent>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}});
  set_event_writer(*event_writer_);
  declare_mission_endpoints();
  table().reader<msg::UavCommand>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}},
      [this](const msg::UavCommand& m, const dds::Sender& from) { handle(m, from); });
  // The UGV's arrival at the rendezvous: the UAV charges only then (docs/distributed.md, "A
  // charge needs a charger"). The UGV sends its last status again when this UAV (re)joins.
  table().reader<msg::RendezvousStatus>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {}, .watch = {}},
      [this](const msg::RendezvousStatus& m, const dds::Sender& from) { handle(m, from); });
  // A (re)started planner or UGV may not have what the mission waits on: send it again.
  table().on_peer_joined = [this](const std::string&) { resend_pending(); };
  if (vehicle_kind_ == "px4") setup_px4(opt);
}

UavNode::~UavNode() {
  px4_timer_.cancel();
  if (px4_bridge_) px4_bridge_->attach(nullptr);
}

// --vehicle px4 (docs/px4.md): PX4's topics on a participant of their own, the bridge's state
// machine on them, ticked at the setpoint rate from now on, so that the offboard stream is warm
// when the mission starts.
void UavNode::setup_px4(const UavOptions& opt) {
  uav::Px4Config c;
  c.frame.origin = opt.px4.origin.empty() ? sc_.tour_point(0) : parse_origin(opt.px4.origin);
  c.frame.scale = opt.px4.scale;
  c.frame.altitude_m = opt.px4.altitude_m;
  c.capacity_j = opt.px4.battery_capacity_j > 0.0 ? opt.px4.battery_capacity_j : sc_.uav.battery_j;
  c.acceptance_radius_m = opt.px4.acceptance_radius_m;
  c.stream_timeout_s = opt.px4.stream_timeout_s;
  c.ready_timeout_s = opt.px4.ready_timeout_s;
  c.ack_timeout_s = opt.px4.ack_timeout_s;
  c.command_tries = opt.px4.command_tries;
  px4_bridge_ = std::make_unique<Px4Bridge>(io(), opt.dds, opt.px4, dds::member_name(ids_.team_id, ids_.uav_id + "-px4"));
  uav::Px4Vehicle::Callbacks cb;
  cb.on_fault = [this](const uav::Px4Fault& f) { px4_fault(f); };
  cb.on_step = [this](const uav::Px4Step& s) {
    px4_steps_.push_back(uav::to_json(s));  // journaled before the executor hears of it
    save();
  };
  cb.on_info = [this](const std::string& line) {
    spdlog::info("uav: {}", line);
    progress("[uav] " + line);
  };
  px4_ = std::make_unique<uav::Px4Vehicle>(c, *px4_bridge_, *px4_bridge_, cb);
  px4_bridge_->attach(px4_.get());
  px4_period_ = dds::steady_duration(1.0 / opt.px4.setpoint_rate_hz);
  std::string topics;
  for (const std::string& t : px4_bridge_->topic_names()) topics += (topics.empty() ? "" : ", ") + t;
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", opt.px4.setpoint_rate_hz);
  progress("[uav] vehicle px4 on domain " + std::to_string(opt.px4.domain >= 0 ? opt.px4.domain : opt.dds.domain_id) +
           ": " + topics + "; setpoints at " + rate + " Hz");
  px4_tick();
}

void UavNode::px4_tick() {
  px4_->tick();
  dds::run_after(px4_timer_, px4_period_, [this] { px4_tick(); });
}

// A fault of the bridge (lost telemetry, a rejected or unanswered command, PX4's failsafe): the
// planner hears of it as a MissionEvent of its kind and the mission ends aborted with it as the
// reason. Before the mission could start (no telemetry at all) the agent ends with an error.
void UavNode::px4_fault(const uav::Px4Fault& f) {
  spdlog::error("uav: {}: {}", f.kind, f.text);
  progress("[uav] " + f.kind + ": " + f.text);
  if (!executor_started_) {
    spdlog::error("uav: no mission without PX4's telemetry (is the Micro XRCE-DDS Agent running on domain and "
                  "namespace of --px4-domain / --px4-namespace?)");
    send_event(f.kind, f.text, 0.0, 0);
    lifecycle().finish(dds::kExitError);
    return;
  }
  if (executor_->finished() || !active()) {
    spdlog::warn("uav: {} after the mission's end: not reported", f.kind);
    return;
  }
  send_event(f.kind, f.text, vehicle_->sim_time_s(), executor_->k());
  const std::string why = executor_->abort(f.kind + ": " + f.text);
  if (!why.empty()) spdlog::warn("uav: {} changes nothing: {}", f.kind, why);
}

void UavNode::send_event(const std::string& kind, const std::string& text, double t_s, int k, const json& payload) {
  if (!event_writer_->write(mission_event(kind, text, t_s, k, payload)))
    spdlog::error("uav: MissionEvent {} not written", kind);
}

void UavNode::stop() {
  charger_timer_.cancel();
  if (executor_) executor_->stop();
}

void UavNode::save() {
  VehicleNode::save({{"vehicle", vehicle_kind_},
                     {"px4_steps", px4_steps_},
                     {"origin_unix_ns", origin_unix_ns_},
                     {"commands", commands_},
                     {"charger_arrivals", charger_arrivals_},
                     {"round_trip_s", round_trip_s_},
                     {"apply_s", apply_s_},
                     {"finished", outcome_.has_value()}});
}

void UavNode::resend_pending() {
  if (!started() || !active()) return;
  if (pending_point_ && replay_next_ >= commands_.size()) {
    if (!state_writer_->write(to_msg(*pending_point_, ids_, next_seq()))) spdlog::error("uav: UavState not written");
  }
  if (outcome_)
    send_event("outcome", (*outcome_)["outcome"].get<std::string>(), (*outcome_)["total_time_s"].get<double>(),
               (*outcome_)["final_k"].get<int>(), *outcome_);
}

void UavNode::start() {
  const msg::MissionAnnouncement& announced = *mission();
  scheduler_ = std::make_unique<AsioScheduler>(io(), announced.time_scale());
  if (restored()) {
    origin_unix_ns_ = restored()->at("origin_unix_ns").get<std::int64_t>();
    scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
    commands_ = restored()->at("commands");
    charger_arrivals_ = restored()->value("charger_arrivals", json::array());
    round_trip_s_ = restored()->at("round_trip_s").get<std::vector<double>>();
    apply_s_ = restored()->value("apply_s", std::vector<double>{});
  } else {
    origin_unix_ns_ = dds::unix_now_ns();
    scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
  }
  if (restored() && restored()->value("vehicle", std::string("sim")) != vehicle_kind_) {
    spdlog::error("uav: the checkpoint was written with --vehicle {}, this agent has --vehicle {}: restart it with "
                  "--vehicle {}",
                  restored()->value("vehicle", std::string("sim")), vehicle_kind_,
                  restored()->value("vehicle", std::string("sim")));
    lifecycle().finish(dds::kExitError);
    return;
  }
  if (px4_) {
    if (!(announced.time_scale() > 0.0)) {
      spdlog::error("uav: --vehicle px4 flies in real time: the mission must be paced (the planner's --time-scale "
                    "> 0: 1 for a real vehicle, the simulator's speed factor for SITL), it is event-driven");
      lifecycle().finish(dds::kExitError);
      return;
    }
    px4_bridge_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_), announced.time_scale());
    if (restored()) {
      px4_steps_ = restored()->value("px4_steps", json::array());
      std::vector<uav::Px4Step> steps;
      for (const auto& j : px4_steps_) steps.push_back(uav::px4_step_from_json(j));
      px4_->replay(std::move(steps));
    }
    vehicle_ = px4_.get();
  } else {
    sim_ = std::make_unique<uav::SimulatedUav>(uav::simulated_uav_config(sc_, stream_seed(), 0, disturbances()),
                                               *scheduler_);
    vehicle_ = sim_.get();
  }
  uav::MissionExecutor::Callbacks cb;
  cb.on_state = [this](const uav::StateReport& s) {
    if (s.request_id != 0) {
      pending_point_ = s;
      if (replay_next_ < commands_.size()) {  // answered before the restart: re-apply, do not ask again
        const auto [c, plan_id] = command_from_checkpoint(commands_[replay_next_++]);
        // The UGV's arrival it had (journaled): the replay charges where the run did.
        const std::optional<double> arrival = charger_arrival_for(charger_arrivals_, plan_id);
        asio::post(io(), [this, c, plan_id, arrival] {
          apply(c, plan_id, true);
          if (arrival && rendezvous_plan_id_ == plan_id) charger_arrived(*arrival);
        });
        return;
      }
      publish(s);
      save();
      return;
    }
    if (fresh_report()) publish(s);
    save();
  };
  cb.on_rendezvous_status = [this](const uav::StatusReport& s) {
    if (fresh_report()) {
      if (!status_writer_->write(to_msg(s, rendezvous_plan_id_, ids_, next_seq())))
        spdlog::error("uav: RendezvousStatus not written");
      char buf[160];
      std::snprintf(buf, sizeof buf, "[uav] t = %10.2f s  rendezvous at %s: %s", s.t_s, s.node.c_str(),
                    uav::to_string(s.status));
      progress(buf);
    }
    save();
  };
  cb.on_finished = [this](const uav::MissionResult& r) {
    json payload = outcome_payload(r);
    payload["disturbances"] = common::to_json(disturbances());
    const auto [median, p99] = median_p99(round_trip_s_);
    payload["decision_round_trip_ms"] = {{"n", round_trip_s_.size()}, {"median", 1e3 * median}, {"p99", 1e3 * p99}};
    const auto [apply_median, apply_p99] = median_p99(apply_s_);
    payload["decision_apply_ms"] = {{"n", apply_s_.size()}, {"median", 1e3 * apply_median}, {"p99", 1e3 * apply_p99}};
    outcome_ = payload;
    send_event("outcome", r.outcome, r.total_time_s, r.final_k, payload);  // always: the planner waits for it
    if (px4_ && r.outcome == "completed") px4_->land_at_end();  // over the last tour point
    save();
    char buf[200];
    std::snprintf(buf, sizeof buf, "[uav] %s at t = %.3f s, %.1f m flown, %d rendezvous; decision round trip median %.3f ms, p99 %.3f ms",
                  r.outcome.c_str(), r.total_time_s, r.distance_m, r.rendezvous_count, 1e3 * median, 1e3 * p99);
    progress(buf);
    // Stay until the planner announces the end (or is lost).
  };
  cb.on_waiting_for_charger = [this] { wait_for_charger(); };
  executor_ = std::make_unique<uav::MissionExecutor>(sc_, *vehicle_, cb, /*await_charger=*/true);
  for (const auto& [m, from] : std::exchange(early_arrivals_, {})) handle(m, from);  // kept for its command (ugv_arrival_)
  report_disturbances(
      [this](const std::string& text) { send_event("disturbances", text, 0.0, 0, common::to_json(disturbances())); });
  progress("[uav] mission running: seed " + std::to_string(announced.seed()) + ", time scale " +
           std::to_string(announced.time_scale()) +
           (restored() ? ", resuming from the checkpoint (" + std::to_string(commands_.size()) + " commands)" : ""));
  if (!px4_) {
    executor_started_ = true;
    executor_->start();
    return;
  }
  // The first decision point needs PX4's position, battery and status (bounded by --px4-stream-timeout).
  px4_->activate([this] {
    char buf[120];
    std::snprintf(buf, sizeof buf, "[uav] PX4 ready: at (%.1f, %.1f), battery %.1f %%", vehicle_->position().x,
                  vehicle_->position().y, 100.0 * vehicle_->energy_j() / sc_.uav.battery_j);
    progress(buf);
    executor_started_ = true;
    executor_->start();
  });
}

void UavNode::apply(const uav::Command& c, std::uint64_t plan_id, bool replayed) {
  if (!active()) return;
  if (!replayed) commands_.push_back(checkpoint_json(c, plan_id));  // before it runs: its reports are counted after it
  pending_point_.reset();
  const std::string why = executor_->on_command(c);
  if (!why.empty()) {
    if (replayed) {
      spdlog::error("uav: the checkpoint's command for request {} no longer applies: {}", c.request_id, why);
      lifecycle().finish(dds::kExitError);
      return;
    }
    commands_.erase(commands_.size() - 1);
    spdlog::warn("uav: rejected UavCommand (request {}, k {}): {}", c.request_id, c.k, why);
    send_event("rejected", "UavCommand: " + why, vehicle_->sim_time_s(), c.k);
    return;
  }
  if (!replayed) replay_next_ = commands_.size();
  last_applied_request_ = c.request_id;
  if (common::is_rendezvous(c.action)) {
    rendezvous_plan_id_ = plan_id;
    rendezvous_node_ = c.rendezvous_node;
    if (ugv_arrival_ && ugv_arrival_->first == plan_id) {  // the UGV reported it already
      const double t_s = ugv_arrival_->second;
      ugv_arrival_.reset();
      charger_arrived(t_s);
    }
  }
  if (received_) apply_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - *received_).count());
  received_.reset();
  save();
  if (replayed) return;
  char buf[200];
  std::snprintf(buf, sizeof buf, "[uav] tour node %2d: %s%s%s", c.k, uav::to_string(c.action),
                c.rendezvous_node.empty() ? "" : " at ", c.rendezvous_node.c_str());
  progress(buf);
}

void UavNode::handle(const msg::RendezvousStatus& m, const dds::Sender& from) {
  if (m.team_id() != ids_.team_id) return;
  if (!executor_) {  // the UGV sends its last arrival when this UAV joins, maybe before the announcement
    if (m.status() == msg::RDV_ARRIVED && early_arrivals_.size() < 16) early_arrivals_.emplace_back(m, from);
    return;
  }
  const std::string ugv_id = bound_ugv();
  if (m.vehicle_id() != ugv_id) return;  // the UAV's own (the planner reads them), or another UGV's
  // A fleet's UGV reports for every UAV it serves: this UAV's plans are its index's (plan id >> 32).
  if (spec().fleet() && (m.plan_id() >> 32) != static_cast<std::uint64_t>(fleet_index())) return;
  // Only the team's UGV says it is there (docs/security.md).
  if (!from.is(mission()->team_id(), ugv_id, peer_role(ugv_id, dds::VehicleRole::kUgv))) {
    const std::string why = "not from the team's UGV: sent by " + from.describe();
    spdlog::warn("uav: rejected RendezvousStatus (plan {}): {}", m.plan_id(), why);
    send_event("rejected", "RendezvousStatus: " + why, vehicle_->sim_time_s(), 0,
               {{"sender", from.describe()}});
    return;
  }
  if (m.status() != msg::RDV_ARRIVED || !std::isfinite(m.sim_time_s())) return;
  if (m.plan_id() == rendezvous_plan_id_)
    charger_arrived(m.sim_time_s());
  else
    ugv_arrival_ = {m.plan_id(), m.sim_time_s()};  // for a command not applied yet
}

// The UGV's arrival at the rendezvous under way: to the executor, and journaled (charger_arrivals).
void UavNode::charger_arrived(double t_s) {
  const std::string why = executor_->on_charger_arrived(rendezvous_node_, t_s);
  if (!why.empty()) {
    spdlog::debug("uav: the UGV's arrival for plan {} changes nothing: {}", rendezvous_plan_id_, why);
    return;
  }
  charger_timer_.cancel();
  if (charger_arrival_for(charger_arrivals_, rendezvous_plan_id_)) return;  // replayed: journaled already
  charger_arrivals_.push_back(charger_arrival_json(rendezvous_plan_id_, t_s));
  save();
}

void UavNode::wait_for_charger() {
  dds::run_after(charger_timer_, dds::steady_duration(charger_wait_s_), [this] {
    if (!active() || !executor_->waiting_for_charger()) return;
    const std::string ugv = bound_ugv();
    char bound[32];
    std::snprintf(bound, sizeof bound, "%g", charger_wait_s_);
    const std::string reason = "charger_missing: " + ugv + " did not report its arrival at " + rendezvous_node_ +
                               " within " + bound + " s";
    spdlog::warn("uav: {} (--charger-wait)", reason);
    executor_->charger_missing(reason);
  });
}

void UavNode::publish(const uav::StateReport& s) {
  if (s.request_id != 0 && request_rendezvous_below_soc_ > 0.0 &&
      s.energy_j < request_rendezvous_below_soc_ * sc_.uav.battery_j) {
    msg::RendezvousRequest r;
    r.team_id(ids_.team_id);
    r.vehicle_id(ids_.uav_id);
    r.sim_time_s(s.t_s);
    r.seq(next_seq());
    r.k(static_cast<std::uint32_t>(s.k));
    r.energy_j(s.energy_j);
    r.reason("state of charge below " + std::to_string(request_rendezvous_below_soc_));
    request_writer_->write(r);
  }
  if (s.request_id != 0) sent_at_[s.request_id] = std::chrono::steady_clock::now();
  if (!state_writer_->write(to_msg(s, ids_, next_seq()))) spdlog::error("uav: UavState not written");
  if (s.request_id != 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "[uav] t = %10.2f s  at tour node %2d  state of charge %5.1f %%", s.t_s, s.k,
                  100.0 * s.energy_j / sc_.uav.battery_j);
    progress(buf);
  }
}

void UavNode::handle(const msg::UavCommand& m, const dds::Sender& from) {
  if (spec().fleet() && m.team_id() == ids_.team_id && m.vehicle_id() != ids_.uav_id) return;  // another UAV's
  if (m.team_id() != ids_.team_id || m.vehicle_id() != ids_.uav_id) {
    spdlog::warn("uav: rejected UavCommand for team \"{}\" vehicle \"{}\" (this is {} / {})", m.team_id(),
                 m.vehicle_id(), ids_.team_id, ids_.uav_id);
    return;
  }
  // Only the announced planner commands this UAV (docs/security.md).
  if (!mission() || !from.is(mission()->team_id(), mission()->planner_id(), "planner")) {
    const std::string why = "not from the team's planner: sent by " + from.describe();
    spdlog::warn("uav: rejected UavCommand (request {}, k {}): {}", m.request_id(), m.k(), why);
    send_event("rejected", "UavCommand: " + why, executor_ ? vehicle_->sim_time_s() : 0.0,
               static_cast<int>(std::min<std::uint32_t>(m.k(), 1000000u)), {{"sender", from.describe()}});
    return;
  }
  if (!executor_) {
    spdlog::warn("uav: rejected UavCommand (request {}): the mission has not started", m.request_id());
    return;
  }
  // The planner sends its last command again to a (re)joining peer: one already applied, or
  // one arriving while the checkpoint is being replayed (asked again at its end), is no news.
  if (m.request_id() == last_applied_request_ || replay_next_ < commands_.size()) return;
  uav::Command c;
  try {
    c = to_command(m);
  } catch (const Error& e) {
    spdlog::warn("uav: rejected UavCommand (request {}, k {}): {}", m.request_id(), m.k(), e.what());
    send_event("rejected", std::string("UavCommand: ") + e.what(), vehicle_->sim_time_s(),
               static_cast<int>(std::min<std::uint32_t>(m.k(), 1000000u)));
    return;
  }
  // The round trip ends here, when the command is in (checked); applying it (the executor and
  // the checkpoint's append) is measured on its own.
  const auto now = std::chrono::steady_clock::now();
  if (auto it = sent_at_.find(c.request_id); it != sent_at_.end()) {
    round_trip_s_.push_back(std::chrono::duration<double>(now - it->second).count());
    sent_at_.erase(it);
    received_ = now;
  }
  apply(c, m.plan_id(), false);
}

}  // namespace rdv::uav_node
