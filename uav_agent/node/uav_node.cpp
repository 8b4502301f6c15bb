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
    : io_(io), sc_(std::move(scenario)), opt_(std::move(opt)), loop_(io, "uav", opt_.quiet), start_timer_(io) {
  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  state_writer_ = std::make_unique<dds::Writer<msg::UavState>>(
      *participant_,
      dds::WriterOptions{.topic_name = {}, .qos = dds::with_manual_liveliness(dds::qos_state(opt_.dds))});
  status_writer_ = std::make_unique<dds::Writer<msg::RendezvousStatus>>(*participant_);
  request_writer_ = std::make_unique<dds::Writer<msg::RendezvousRequest>>(*participant_);
  event_writer_ = std::make_unique<dds::Writer<msg::MissionEvent>>(*participant_);
  dds::ReaderOptions ann_opts;
  ann_opts.qos = dds::with_manual_liveliness(dds::qos_latched(opt_.dds));
  ann_opts.on_liveliness = loop_.planner_watch([this] { return mission_.has_value(); },
                                               [this] {
                                                 if (executor_) executor_->stop();
                                               });
  announce_reader_ = std::make_unique<dds::Reader<msg::MissionAnnouncement>>(
      *participant_, [this](const msg::MissionAnnouncement& m) { asio::post(io_, [this, m] { handle(m); }); },
      std::move(ann_opts));
  command_reader_ = std::make_unique<dds::Reader<msg::UavCommand>>(
      *participant_, [this](const msg::UavCommand& m) { asio::post(io_, [this, m] { handle(m); }); });
  loop_.keep_alive(state_writer_->native(), opt_.dds.liveliness_lease_s);
  loop_.on_quit([this] {
    start_timer_.cancel();
    // Deliver what was written (outcome event, last state) before the participant goes.
    event_writer_->wait_for_acknowledgments(1000ms);
    state_writer_->wait_for_acknowledgments(1000ms);
  });
}

UavNode::~UavNode() = default;

int UavNode::run() {
  progress("[uav] " + opt_.ids.uav_id + " of team " + opt_.ids.team_id + " waiting for a mission announcement on domain " +
           std::to_string(opt_.dds.domain_id));
  return loop_.run(opt_.planner_wait_s, [this] { return mission_.has_value(); });
}

void UavNode::event(const std::string& kind, const std::string& text, double t_s, int k, const json& payload) {
  if (!event_writer_->write(to_event(opt_.ids, t_s, ++seq_, kind, text, k, payload)))
    spdlog::error("uav: MissionEvent {} not written", kind);
}

void UavNode::handle(const msg::MissionAnnouncement& m) {
  if (m.team_id() != opt_.ids.team_id) {
    spdlog::info("uav: ignoring the announcement of team \"{}\"", m.team_id());
    return;
  }
  if (m.uav_id() != opt_.ids.uav_id) {
    spdlog::warn("uav: rejected announcement: it names UAV \"{}\", this is \"{}\"", m.uav_id(), opt_.ids.uav_id);
    return;
  }
  if (m.scenario_hash() != sc_.hash) {
    spdlog::error("uav: the mission is for scenario \"{}\" (hash {}), this agent loaded \"{}\" (hash {})", m.scenario_name(),
                  m.scenario_hash(), sc_.name, sc_.hash);
    quit(dds::kExitError);
    return;
  }
  if (!std::isfinite(m.time_scale()) || m.time_scale() < 0.0) {
    spdlog::warn("uav: rejected announcement with time scale {}", m.time_scale());
    return;
  }
  if (mission_ && mission_->seq() >= m.seq()) return;  // stale or duplicate
  mission_ = m;
  switch (m.state()) {
    case msg::MISSION_ANNOUNCED:
      break;
    case msg::MISSION_RUNNING:
      try_start();
      break;
    case msg::MISSION_FINISHED:
    case msg::MISSION_ABORTED:
      progress(std::string("[uav] mission ") + (m.state() == msg::MISSION_FINISHED ? "finished" : "aborted") +
               " by the planner: exiting");
      if (executor_) executor_->stop();
      quit(dds::kExitOk);
      break;
  }
}

void UavNode::try_start() {
  if (started_ || loop_.over()) return;
  // Our writers must reach the planner and the UGV before the first decision point.
  if (state_writer_->matched_count() >= 2 && event_writer_->matched_count() >= 1 && status_writer_->matched_count() >= 1) {
    start();
    return;
  }
  dds::run_after(start_timer_, 10ms, [this] { try_start(); });
}

void UavNode::start() {
  started_ = true;
  scheduler_ = std::make_unique<AsioScheduler>(io_, mission_->time_scale());
  scheduler_->set_origin(std::chrono::steady_clock::now());
  uav::SimulatedUavConfig cfg;
  cfg.energy = sc_.energy;
  cfg.battery_j = sc_.uav.battery_j;
  cfg.start = sc_.tour_point(0);
  cfg.seed = mission_->seed();
  cfg.trial = 0;
  vehicle_ = std::make_unique<uav::SimulatedUav>(cfg, *scheduler_);
  uav::MissionExecutor::Callbacks cb;
  cb.on_state = [this](const uav::StateReport& s) { publish(s); };
  cb.on_rendezvous_status = [this](const uav::StatusReport& s) {
    if (!status_writer_->write(to_msg(s, rendezvous_plan_id_, opt_.ids, ++seq_)))
      spdlog::error("uav: RendezvousStatus not written");
    char buf[160];
    std::snprintf(buf, sizeof buf, "[uav] t = %10.2f s  rendezvous at %s: %s", s.t_s, s.node.c_str(), uav::to_string(s.status));
    progress(buf);
  };
  cb.on_finished = [this](const uav::MissionResult& r) {
    json payload = outcome_payload(r);
    const auto [median, p99] = median_p99(round_trip_s_);
    payload["decision_round_trip_ms"] = {{"n", round_trip_s_.size()}, {"median", 1e3 * median}, {"p99", 1e3 * p99}};
    event("outcome", r.outcome, r.total_time_s, r.final_k, payload);
    char buf[200];
    std::snprintf(buf, sizeof buf, "[uav] %s at t = %.3f s, %.1f m flown, %d rendezvous; decision round trip median %.3f ms, p99 %.3f ms",
                  r.outcome.c_str(), r.total_time_s, r.distance_m, r.rendezvous_count, 1e3 * median, 1e3 * p99);
    progress(buf);
    // Stay until the planner announces the end (or is lost).
  };
  executor_ = std::make_unique<uav::MissionExecutor>(sc_, *vehicle_, cb);
  progress("[uav] mission running: seed " + std::to_string(mission_->seed()) + ", time scale " +
           std::to_string(mission_->time_scale()));
  executor_->start();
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

void UavNode::handle(const msg::UavCommand& m) {
  if (m.team_id() != opt_.ids.team_id || m.vehicle_id() != opt_.ids.uav_id) {
    spdlog::warn("uav: rejected UavCommand for team \"{}\" vehicle \"{}\" (this is {} / {})", m.team_id(), m.vehicle_id(),
                 opt_.ids.team_id, opt_.ids.uav_id);
    return;
  }
  if (!executor_) {
    spdlog::warn("uav: rejected UavCommand (request {}): the mission has not started", m.request_id());
    return;
  }
  std::string why;
  uav::Command c;
  try {
    c = to_command(m);
    why = executor_->on_command(c);
  } catch (const Error& e) {
    why = e.what();
  }
  if (!why.empty()) {
    spdlog::warn("uav: rejected UavCommand (request {}, k {}): {}", m.request_id(), m.k(), why);
    event("rejected", "UavCommand: " + why, vehicle_->sim_time_s(), static_cast<int>(std::min<std::uint32_t>(m.k(), 1000000u)));
    return;
  }
  if (auto it = sent_at_.find(c.request_id); it != sent_at_.end()) {
    round_trip_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second).count());
    sent_at_.erase(it);
  }
  if (c.action == uav::Action::kRendezvousBe || c.action == uav::Action::kRendezvousBr) rendezvous_plan_id_ = m.plan_id();
  char buf[200];
  std::snprintf(buf, sizeof buf, "[uav] tour node %2d: %s%s%s", c.k, uav::to_string(c.action),
                c.rendezvous_node.empty() ? "" : " at ", c.rendezvous_node.c_str());
  progress(buf);
}

}  // namespace rdv::uav_node
