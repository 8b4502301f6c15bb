#include "view_node.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <utility>

#include "conversions.hpp"
#include "rdv/common/error.hpp"

namespace rdv::view_node {

using nlohmann::json;

namespace {
constexpr double kGapWaitS = 3.0;              ///< how long a missing mission-log record is waited for
constexpr std::size_t kMaxHeld = 20000;        ///< records held behind a gap at most
}  // namespace

ViewNode::ViewNode(boost::asio::io_context& io, view::MissionView& model, ViewNodeOptions opt,
                   std::function<double()> wall_s)
    : model_(model), opt_(std::move(opt)), wall_s_(std::move(wall_s)), gap_timer_(io), linger_timer_(io) {
  opt_.dds.participant_name = dds::member_name(opt_.team_id, "view");
  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  table_ = std::make_unique<dds::EndpointTable>(io, *participant_);
  using dds::QosKind;
  // Readers only, with the QoS the team's own readers of these topics request; the view is no
  // peer of anyone (it reaches and watches nobody), so the mission never waits for it.
  table_->reader<msg::MissionAnnouncement>(
      {.qos = QosKind::kLatched, .manual_liveliness = true, .reach = {}, .watch = {}},
      [this](const msg::MissionAnnouncement& m, const dds::Sender& from) { handle(m, from); });
  table_->reader<msg::MissionEvent>({.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {}, .watch = {}},
                                    [this](const msg::MissionEvent& m, const dds::Sender& from) { handle(m, from); });
  table_->reader<msg::UavState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {}, .watch = {}},
                                [this](const msg::UavState& m, const dds::Sender& from) {
                                  observe_vehicle(m, from, uav_id_, "uav", "a UAV state");
                                });
  table_->reader<msg::UgvState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {}, .watch = {}},
                                [this](const msg::UgvState& m, const dds::Sender& from) {
                                  observe_vehicle(m, from, ugv_id_, "ugv", "a UGV state");
                                });
  lifecycle_ = std::make_unique<dds::Lifecycle>(io, "view", dds::LifecycleBounds{}, opt_.dds.liveliness_lease_s,
                                                *table_, dds::Lifecycle::Hooks{});
}

ViewNode::~ViewNode() = default;

int ViewNode::run() { return lifecycle_->run(); }

void ViewNode::progress(const std::string& line) const {
  if (opt_.quiet) return;
  std::printf("rdv_view: %s\n", line.c_str());
  std::fflush(stdout);
}

void ViewNode::reject(const std::string& what, const std::string& why) {
  ++rejected_;
  spdlog::warn("rdv_view: ignored {}: {}", what, why);
}

bool ViewNode::from_member(const dds::Sender& from, const std::string& member_id, const char* role) const {
  return from.is(opt_.team_id, member_id, role);
}

void ViewNode::handle(const msg::MissionAnnouncement& m, const dds::Sender& from) {
  if (m.team_id() != opt_.team_id) return;  // another team's mission
  if (!from_member(from, m.planner_id(), "planner"))
    return reject("a mission announcement", "not from " + dds::member_name(opt_.team_id, m.planner_id()) + ": sent by " +
                                                from.describe());
  planner_id_ = m.planner_id();
  uav_id_ = m.uav_id();
  ugv_id_ = m.ugv_id();
  if (announced_) return;  // the planner's own record (richer) came first
  try {
    model_.observe(to_record(m), wall_s_());
    announced_ = true;
  } catch (const Error& e) {
    // Another scenario than --scenario: nothing the view shows would be right.
    spdlog::error("rdv_view: {}", e.what());
    ++rejected_;
    return;
  }
  progress("mission of team " + m.team_id() + " announced: scenario " + m.scenario_name() + ", time scale " +
             std::to_string(m.time_scale()));
}

void ViewNode::handle(const msg::MissionEvent& m, const dds::Sender& from) {
  if (m.team_id() != opt_.team_id) return;
  if (m.source_id() != planner_id_) return;  // the vehicles' own events reach the view through the planner's log
  if (!from_member(from, planner_id_, "planner"))
    return reject("a mission_event record", "not from " + dds::member_name(opt_.team_id, planner_id_) + ": sent by " +
                                                from.describe());
  std::optional<json> record;
  try {
    record = to_record(m);
  } catch (const Error& e) {
    return reject("a mission_event record", e.what());
  }
  if (record) take(m.seq(), std::move(*record));
}

void ViewNode::take(std::uint64_t seq, json record) {
  if (seq < next_seq_ || held_.count(seq)) return;  // had it already (the journal re-sent)
  held_.emplace(seq, std::move(record));
  flush();
  if (held_.empty() || gap_timer_armed_) return;
  if (held_.size() > kMaxHeld) {
    next_seq_ = held_.begin()->first;
    return flush();
  }
  gap_timer_armed_ = true;
  const std::uint64_t waiting_for = next_seq_;
  gap_timer_.expires_after(dds::steady_duration(kGapWaitS));
  gap_timer_.async_wait([this, waiting_for](const boost::system::error_code& ec) {
    gap_timer_armed_ = false;
    if (ec || held_.empty() || next_seq_ != waiting_for) return flush();
    spdlog::warn("rdv_view: mission-log records {}..{} never arrived; going on without them", next_seq_,
                 held_.begin()->first - 1);
    next_seq_ = held_.begin()->first;
    flush();
  });
}

void ViewNode::flush() {
  while (!held_.empty() && held_.begin()->first == next_seq_) {
    ingest(held_.begin()->second);
    held_.erase(held_.begin());
    ++next_seq_;
  }
}

void ViewNode::ingest(const json& record) {
  const bool first_announcement = !announced_ && record.value("kind", "") == "mission_announced";
  try {
    if (first_announcement) announced_ = true;
    model_.ingest(record, wall_s_());
  } catch (const Error& e) {
    return reject("a mission_event record", e.what());
  }
  // The same line as for the announcement itself, whichever of the two came first.
  if (first_announcement) progress("mission of team " + opt_.team_id + " announced (the planner's mission log)");
  if (model_.finished() && !outcome_reported_) {
    outcome_reported_ = true;
    const json o = model_.state(*model_.end_time())["outcome"];
    progress("outcome " + o.value("outcome", std::string("?")) + " at t = " + std::to_string(*model_.end_time()) +
             " s; the page now replays the mission");
    if (opt_.linger_s)
      dds::run_after(linger_timer_, dds::steady_duration(*opt_.linger_s), [this] { lifecycle_->finish(dds::kExitOk); });
  }
}

template <class VehicleState>
void ViewNode::observe_vehicle(const VehicleState& m, const dds::Sender& from, const std::string& id,
                               const char* role, const char* what) {
  if (m.team_id() != opt_.team_id || m.vehicle_id() != id) return;
  if (!from_member(from, id, role)) return reject(what, "sent by " + from.describe());
  try {
    model_.observe(to_record(m), wall_s_());
  } catch (const Error& e) {
    reject(what, e.what());
  }
}

}  // namespace rdv::view_node
