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
    : io_(io),
      sc_(std::move(scenario)),
      opt_(std::move(opt)),
      checkpoint_(opt_.state_dir, dds::member_name(opt_.ids.team_id, opt_.ids.uav_id)) {
  opt_.disturbances = opt_.disturbances.uav_part();
  common::check_disturbances(opt_.disturbances, sc_);
  restored_ = checkpoint_.load();
  opt_.dds.participant_name = dds::member_name(opt_.ids.team_id, opt_.ids.uav_id);
  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  table_ = std::make_unique<dds::EndpointTable>(io_, *participant_);
  using dds::QosKind;
  // The endpoint table (topic type, QoS, peers to reach before flying, watched peer, handler).
  state_writer_ = &table_->writer<msg::UavState>(
      {.qos = QosKind::kState, .manual_liveliness = true, .reach = {"planner", "ugv"}, .watch = {}});
  status_writer_ = &table_->writer<msg::RendezvousStatus>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}});
  request_writer_ = &table_->writer<msg::RendezvousRequest>({});
  event_writer_ = &table_->writer<msg::MissionEvent>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}});
  table_->reader<msg::MissionAnnouncement>(
      {.qos = QosKind::kLatched, .manual_liveliness = true, .reach = {"planner"}, .watch = "planner"},
      [this](const msg::MissionAnnouncement& m, const dds::Sender& from) { handle(m, from); });
  table_->reader<msg::UavCommand>({.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"planner"}, .watch = {}},
                                  [this](const msg::UavCommand& m, const dds::Sender& from) { handle(m, from); });
  // A (re)started planner or UGV may not have what the mission waits on: send it again.
  table_->on_peer_joined = [this](const std::string&) { resend_pending(); };

  dds::Lifecycle::Hooks hooks;
  hooks.ready = [this] { return mission_ && mission_->state() == msg::MISSION_RUNNING; };
  hooks.on_active = [this] { start(); };
  dds::watch_planner(hooks, "uav", [this](const std::string& line) { progress(line); }, [this] {
    if (executor_) executor_->stop();
  });
  lifecycle_ = std::make_unique<dds::Lifecycle>(io_, "uav", opt_.bounds, opt_.dds.liveliness_lease_s, *table_,
                                                std::move(hooks));
}

UavNode::~UavNode() = default;

void UavNode::progress(const std::string& line) const {
  if (opt_.quiet) return;
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

int UavNode::run() {
  progress("[uav] " + opt_.ids.uav_id + " of team " + opt_.ids.team_id + " waiting for a mission announcement on domain " +
           std::to_string(opt_.dds.domain_id) + (opt_.dds.naming == dds::Naming::kRos2 ? " (ROS 2 naming)" : "") +
           (restored_ ? " (checkpoint found: will resume)" : ""));
  return lifecycle_->run();
}

void UavNode::event(const std::string& kind, const std::string& text, double t_s, int k, const json& payload) {
  if (!event_writer_->write(to_event(opt_.ids, t_s, ++seq_, kind, text, k, payload)))
    spdlog::error("uav: MissionEvent {} not written", kind);
}

void UavNode::handle(const msg::MissionAnnouncement& m, const dds::Sender& from) {
  if (m.team_id() != opt_.ids.team_id) {
    spdlog::info("uav: ignoring the announcement of team \"{}\"", m.team_id());
    return;
  }
  // Only the planner an announcement names may send it, and a mission keeps its planner
  // (docs/security.md): a forged announcement (e.g. a false abort) changes nothing.
  if (!from.is(m.team_id(), m.planner_id()) || (mission_ && m.planner_id() != mission_->planner_id())) {
    spdlog::warn("uav: rejected announcement (state {}) naming planner \"{}\": sent by {}", static_cast<int>(m.state()),
                 m.planner_id(), from.describe());
    return;
  }
  if (m.uav_id() != opt_.ids.uav_id) {
    spdlog::warn("uav: rejected announcement: it names UAV \"{}\", this is \"{}\"", m.uav_id(), opt_.ids.uav_id);
    return;
  }
  if (m.scenario_hash() != sc_.hash) {
    spdlog::error("uav: the mission is for scenario \"{}\" (hash {}), this agent loaded \"{}\" (hash {})", m.scenario_name(),
                  m.scenario_hash(), sc_.name, sc_.hash);
    lifecycle_->finish(dds::kExitError);
    return;
  }
  if (!std::isfinite(m.time_scale()) || m.time_scale() < 0.0) {
    spdlog::warn("uav: rejected announcement with time scale {}", m.time_scale());
    return;
  }
  if (!dds::supersedes(m, mission_)) return;  // stale or duplicate
  if (mission_ && mission_->mission_id() != m.mission_id() && started_) {
    spdlog::warn("uav: rejected announcement of another mission ({}) while flying mission {}", m.mission_id(),
                 mission_->mission_id());
    return;
  }
  mission_ = m;
  table_->set_peers({{"planner", dds::member_name(m.team_id(), m.planner_id())},
                     {"ugv", dds::member_name(m.team_id(), m.ugv_id())}});
  switch (m.state()) {
    case msg::MISSION_ANNOUNCED:
    case msg::MISSION_RUNNING:
      lifecycle_->poke();
      break;
    case msg::MISSION_FINISHED:
    case msg::MISSION_ABORTED:
      progress(std::string("[uav] mission ") + (m.state() == msg::MISSION_FINISHED ? "finished" : "aborted") +
               " by the planner: exiting");
      if (executor_) executor_->stop();
      checkpoint_.remove();
      lifecycle_->finish(dds::kExitOk);
      break;
  }
}

void UavNode::save() {
  checkpoint_.save({{"mission_id", mission_->mission_id()},
                    {"team_id", opt_.ids.team_id},
                    {"uav_id", opt_.ids.uav_id},
                    {"seed", mission_->seed()},
                    {"scenario_hash", sc_.hash},
                    {"origin_unix_ns", origin_unix_ns_},
                    {"commands", commands_},
                    {"reports_sent", reports_sent_},
                    {"round_trip_s", round_trip_s_},
                    {"disturbances", common::to_json(opt_.disturbances)},
                    {"finished", outcome_.has_value()}});
}

bool UavNode::fresh_report() {
  ++reports_seen_;
  if (reports_seen_ <= reports_sent_) return false;  // sent before the restart
  reports_sent_ = reports_seen_;
  return true;
}

void UavNode::resend_pending() {
  if (!started_ || lifecycle_->state() != dds::NodeState::kActive) return;
  if (pending_point_ && replay_next_ >= commands_.size()) {
    if (!state_writer_->write(to_msg(*pending_point_, opt_.ids, ++seq_))) spdlog::error("uav: UavState not written");
  }
  if (outcome_) event("outcome", (*outcome_)["outcome"].get<std::string>(), (*outcome_)["total_time_s"].get<double>(),
                      (*outcome_)["final_k"].get<int>(), *outcome_);
}

void UavNode::start() {
  if (started_) return;
  started_ = true;
  // Resume only a checkpoint of this very mission (same mission id, team, vehicle, seed).
  if (restored_ && !(restored_->value("mission_id", std::uint64_t{0}) == mission_->mission_id() &&
                     restored_->value("seed", std::uint64_t{0}) == mission_->seed() &&
                     restored_->value("scenario_hash", "") == sc_.hash))
    restored_.reset();
  // A checkpoint is the journal of one world: resumed under other disturbances the replayed
  // flights would not be the ones flown.
  if (restored_ && common::disturbances_from_json(restored_->value("disturbances", json::array())) != opt_.disturbances) {
    spdlog::error("uav: the checkpoint was written under disturbances {}, this run has {}: not resuming",
                  restored_->value("disturbances", json::array()).dump(), common::to_json(opt_.disturbances).dump());
    lifecycle_->finish(dds::kExitError);
    return;
  }
  scheduler_ = std::make_unique<AsioScheduler>(io_, mission_->time_scale());
  if (restored_) {
    origin_unix_ns_ = restored_->at("origin_unix_ns").get<std::int64_t>();
    scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
    commands_ = restored_->at("commands");
    reports_sent_ = restored_->at("reports_sent").get<std::uint64_t>();
    round_trip_s_ = restored_->at("round_trip_s").get<std::vector<double>>();
  } else {
    origin_unix_ns_ = dds::unix_now_ns();
    scheduler_->set_origin(dds::steady_from_unix_ns(origin_unix_ns_));
  }
  vehicle_ = std::make_unique<uav::SimulatedUav>(
      uav::simulated_uav_config(sc_, mission_->seed(), 0, opt_.disturbances), *scheduler_);
  uav::MissionExecutor::Callbacks cb;
  cb.on_state = [this](const uav::StateReport& s) {
    if (s.request_id != 0) {
      pending_point_ = s;
      if (replay_next_ < commands_.size()) {  // answered before the restart: re-apply, do not ask again
        const auto [c, plan_id] = command_from_checkpoint(commands_[replay_next_++]);
        asio::post(io_, [this, c, plan_id] { apply(c, plan_id, true); });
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
      if (!status_writer_->write(to_msg(s, rendezvous_plan_id_, opt_.ids, ++seq_)))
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
    payload["disturbances"] = common::to_json(opt_.disturbances);
    const auto [median, p99] = median_p99(round_trip_s_);
    payload["decision_round_trip_ms"] = {{"n", round_trip_s_.size()}, {"median", 1e3 * median}, {"p99", 1e3 * p99}};
    outcome_ = payload;
    event("outcome", r.outcome, r.total_time_s, r.final_k, payload);  // always: the planner waits for it
    save();
    char buf[200];
    std::snprintf(buf, sizeof buf, "[uav] %s at t = %.3f s, %.1f m flown, %d rendezvous; decision round trip median %.3f ms, p99 %.3f ms",
                  r.outcome.c_str(), r.total_time_s, r.distance_m, r.rendezvous_count, 1e3 * median, 1e3 * p99);
    progress(buf);
    // Stay until the planner announces the end (or is lost).
  };
  executor_ = std::make_unique<uav::MissionExecutor>(sc_, *vehicle_, cb);
  if (!opt_.disturbances.empty()) {
    // Into the planner's mission log (a vehicle_event): the world this mission flies in.
    std::string text;
    for (const auto& spec : opt_.disturbances.specs()) text += (text.empty() ? "" : " ") + spec;
    if (!restored_) event("disturbances", text, 0.0, 0, common::to_json(opt_.disturbances));
    progress("[uav] disturbances in force: " + text);
  }
  progress("[uav] mission running: seed " + std::to_string(mission_->seed()) + ", time scale " +
           std::to_string(mission_->time_scale()) +
           (restored_ ? ", resuming from the checkpoint (" + std::to_string(commands_.size()) + " commands)" : ""));
  executor_->start();
}

void UavNode::apply(const uav::Command& c, std::uint64_t plan_id, bool replayed) {
  if (lifecycle_->state() != dds::NodeState::kActive) return;
  if (!replayed) commands_.push_back(checkpoint_json(c, plan_id));  // before it runs: its reports are counted after it
  if (c.action == uav::Action::kRendezvousBe || c.action == uav::Action::kRendezvousBr) rendezvous_plan_id_ = plan_id;
  pending_point_.reset();
  const std::string why = executor_->on_command(c);
  if (!why.empty()) {
    if (replayed) {
      spdlog::error("uav: the checkpoint's command for request {} no longer applies: {}", c.request_id, why);
      lifecycle_->finish(dds::kExitError);
      return;
    }
    commands_.erase(commands_.size() - 1);
    spdlog::warn("uav: rejected UavCommand (request {}, k {}): {}", c.request_id, c.k, why);
    event("rejected", "UavCommand: " + why, vehicle_->sim_time_s(), c.k);
    return;
  }
  if (!replayed) replay_next_ = commands_.size();
  last_applied_request_ = c.request_id;
  save();
  if (auto it = sent_at_.find(c.request_id); it != sent_at_.end()) {
    round_trip_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second).count());
    sent_at_.erase(it);
  }
  if (replayed) return;
  char buf[200];
  std::snprintf(buf, sizeof buf, "[uav] tour node %2d: %s%s%s", c.k, uav::to_string(c.action),
                c.rendezvous_node.empty() ? "" : " at ", c.rendezvous_node.c_str());
  progress(buf);
}

void UavNode::publish(const uav::StateReport& s) {
  if (s.request_id != 0 && opt_.request_rendezvous_below_soc > 0.0 &&
      s.energy_j < opt_.request_rendezvous_below_soc * sc_.uav.battery_j) {
    msg::RendezvousRequest r;
    r.team_id(opt_.ids.team_id);
    r.vehicle_id(opt_.ids.uav_id);
    r.sim_time_s(s.t_s);
    r.seq(++seq_);
    r.k(static_cast<std::uint32_t>(s.k));
    r.energy_j(s.energy_j);
    r.reason("state of charge below " + std::to_string(opt_.request_rendezvous_below_soc));
    request_writer_->write(r);
  }
  if (s.request_id != 0) sent_at_[s.request_id] = std::chrono::steady_clock::now();
  if (!state_writer_->write(to_msg(s, opt_.ids, ++seq_))) spdlog::error("uav: UavState not written");
  if (s.request_id != 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "[uav] t = %10.2f s  at tour node %2d  state of charge %5.1f %%", s.t_s, s.k,
                  100.0 * s.energy_j / sc_.uav.battery_j);
    progress(buf);
  }
}

void UavNode::handle(const msg::UavCommand& m, const dds::Sender& from) {
  if (m.team_id() != opt_.ids.team_id || m.vehicle_id() != opt_.ids.uav_id) {
    spdlog::warn("uav: rejected UavCommand for team \"{}\" vehicle \"{}\" (this is {} / {})", m.team_id(), m.vehicle_id(),
                 opt_.ids.team_id, opt_.ids.uav_id);
    return;
  }
  // Only the announced planner commands this UAV (docs/security.md).
  if (!mission_ || !from.is(mission_->team_id(), mission_->planner_id())) {
    const std::string why = "not from the team's planner: sent by " + from.describe();
    spdlog::warn("uav: rejected UavCommand (request {}, k {}): {}", m.request_id(), m.k(), why);
    event("rejected", "UavCommand: " + why, executor_ ? vehicle_->sim_time_s() : 0.0,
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
    event("rejected", std::string("UavCommand: ") + e.what(), vehicle_->sim_time_s(),
          static_cast<int>(std::min<std::uint32_t>(m.k(), 1000000u)));
    return;
  }
  apply(c, m.plan_id(), false);
}

}  // namespace rdv::uav_node
