#include "rdv/dds/vehicle_node.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>

#include "rdv/common/fleet.hpp"
#include "rdv/common/identifier.hpp"

namespace rdv::dds {

using nlohmann::json;

const char* to_string(VehicleRole r) { return r == VehicleRole::kUav ? "uav" : "ugv"; }

bool supersedes(const msg::MissionAnnouncement& a, const std::optional<msg::MissionAnnouncement>& b) {
  if (!b) return true;
  if (a.incarnation() != b->incarnation()) return a.incarnation() > b->incarnation();
  return a.seq() > b->seq();
}

// ---------------------------------------------------------------- VehicleMission

namespace {

/// The id announcement `m` gives the vehicle of `role`.
const std::string& announced_id(const msg::MissionAnnouncement& m, VehicleRole role) {
  return role == VehicleRole::kUav ? m.uav_id() : m.ugv_id();
}

}  // namespace

int AnnouncedBinding::uav_index(const std::string& uav_id) const {
  for (std::size_t i = 0; i < uav_ids.size(); ++i)
    if (uav_ids[i] == uav_id) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> AnnouncedBinding::uavs_of(const std::string& ugv_id) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < uav_ids.size() && i < ugv_ids.size(); ++i)
    if (ugv_ids[i] == ugv_id) out.push_back(uav_ids[i]);
  return out;
}

AnnouncedBinding announced_binding(const msg::MissionAnnouncement& m) {
  if (m.fleet_uav_ids().empty()) return {{m.uav_id()}, {m.ugv_id()}, {m.tour_length_k()}};
  return {m.fleet_uav_ids(), m.fleet_ugv_ids(), m.fleet_tour_lengths()};
}

std::string fleet_announcement_problem(const msg::MissionAnnouncement& m) {
  const auto& u = m.fleet_uav_ids();
  if (u.size() != m.fleet_ugv_ids().size() || u.size() != m.fleet_tour_lengths().size())
    return fmt::format("its fleet lists {} UAVs, {} UGVs and {} tour lengths", u.size(), m.fleet_ugv_ids().size(),
                       m.fleet_tour_lengths().size());
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!common::identifier_problem(u[i]).empty() || !common::identifier_problem(m.fleet_ugv_ids()[i]).empty())
      return fmt::format("its fleet's vehicle {} has a bad id", i + 1);
    for (std::size_t j = 0; j < i; ++j)
      if (u[j] == u[i]) return fmt::format("its fleet lists UAV \"{}\" twice", u[i]);
  }
  return {};
}

VehicleMission::VehicleMission(VehicleSpec spec, const common::Scenario& scenario, common::Disturbances disturbances)
    : spec_(std::move(spec)),
      scenario_name_(spec_.fleet() ? spec_.fleet_name : scenario.name),
      scenario_hash_(spec_.fleet() ? spec_.fleet_hash : scenario.hash),
      disturbances_(std::move(disturbances)) {}

VehicleMission::Decision VehicleMission::consider(const msg::MissionAnnouncement& m, const Sender& from, bool started) {
  const bool uav = spec_.role == VehicleRole::kUav;
  if (m.team_id() != spec_.team_id)
    return {Verdict::kIgnored, fmt::format("ignoring the announcement of team \"{}\"", m.team_id())};
  // Only the planner an announcement names may send it, and a mission keeps its planner
  // (docs/security.md): a forged announcement (e.g. a false abort) changes nothing.
  if (!from.is(m.team_id(), m.planner_id(), "planner") || (mission_ && m.planner_id() != mission_->planner_id()))
    return {Verdict::kRejected, fmt::format("rejected announcement (state {}) naming planner \"{}\": sent by {}",
                                            static_cast<int>(m.state()), m.planner_id(), from.describe())};
  if (spec_.fleet() || !m.fleet_uav_ids().empty()) {
    // A fleet's: it must list this vehicle (and be one, for a fleet's vehicle: a single pair's
    // announcement is for another scenario, below).
    if (!m.fleet_uav_ids().empty()) {
      if (const std::string why = fleet_announcement_problem(m); !why.empty())
        return {Verdict::kRejected, fmt::format("rejected fleet announcement: {}", why)};
      const AnnouncedBinding b = announced_binding(m);
      const bool listed = uav ? b.uav_index(spec_.vehicle_id) >= 0 : !b.uavs_of(spec_.vehicle_id).empty();
      if (!listed)
        return {Verdict::kRejected, uav ? fmt::format("rejected fleet announcement: it lists no UAV \"{}\"", spec_.vehicle_id)
                                        : fmt::format("rejected fleet announcement: it binds no UAV to UGV \"{}\"",
                                                      spec_.vehicle_id)};
    }
  } else if (announced_id(m, spec_.role) != spec_.vehicle_id || m.uav_id() != spec_.uav_id)
    return {
        Verdict::kRejected,
        uav ? fmt::format("rejected announcement: it names UAV \"{}\", this is \"{}\"", m.uav_id(), spec_.vehicle_id)
            : fmt::format("rejected announcement naming UGV \"{}\" / UAV \"{}\"", m.ugv_id(), m.uav_id())};
  if (m.scenario_hash() != scenario_hash_)
    return {Verdict::kWrongScenario,
            fmt::format("the mission is for scenario \"{}\" (hash {}), this agent loaded \"{}\" (hash {})",
                        m.scenario_name(), m.scenario_hash(), scenario_name_, scenario_hash_)};
  if (!std::isfinite(m.time_scale()) || m.time_scale() < 0.0)
    return {Verdict::kRejected, fmt::format("rejected announcement with time scale {}", m.time_scale())};
  if (!supersedes(m, mission_)) return {Verdict::kStale, {}};  // stale or duplicate
  if (mission_ && mission_->mission_id() != m.mission_id() && started)
    return {Verdict::kRejected,
            uav ? fmt::format("rejected announcement of another mission ({}) while flying mission {}", m.mission_id(),
                              mission_->mission_id())
                : fmt::format("rejected announcement of another mission ({})", m.mission_id())};
  mission_ = m;
  return {Verdict::kAccepted, {}};
}

VehicleMission::ResumeDecision VehicleMission::resume(const std::optional<json>& saved) const {
  if (!saved) return {Resume::kNothing, {}};
  // Resume only a checkpoint of this very mission (same mission id, scenario, and seed when the
  // vehicle draws from it).
  if (!(saved->value("mission_id", std::uint64_t{0}) == mission_->mission_id() &&
        (!spec_.seeded || saved->value("seed", std::uint64_t{0}) == mission_->seed()) &&
        saved->value("scenario_hash", "") == scenario_hash_))
    return {Resume::kOtherMission, {}};
  // A checkpoint is the journal of one world: replayed under other disturbances it would not put
  // the vehicle where it was (a UGV restarted inside a ugv_stop window is still stopped).
  const json written = saved->value("disturbances", json::array());
  if (common::disturbances_from_json(written) != disturbances_)
    return {Resume::kRefused,
            fmt::format("the checkpoint was written under disturbances {}, this run has {}: not resuming",
                        written.dump(), common::to_json(disturbances_).dump())};
  return {Resume::kResume, {}};
}

json VehicleMission::record(json own) const {
  own["mission_id"] = mission_->mission_id();
  own["team_id"] = spec_.team_id;
  own[std::string(to_string(spec_.role)) + "_id"] = spec_.vehicle_id;
  own["scenario_hash"] = scenario_hash_;
  if (spec_.seeded) own["seed"] = mission_->seed();
  own["disturbances"] = common::to_json(disturbances_);
  return own;
}

// ---------------------------------------------------------------- VehicleNode

namespace {

common::Disturbances part_of(const common::Disturbances& d, VehicleRole role) {
  return role == VehicleRole::kUav ? d.uav_part() : d.ugv_part();
}

/// The spec with the fleet's identity of `opt` (agent_main's, for a fleet scenario).
VehicleSpec with_fleet(VehicleSpec spec, const VehicleOptions& opt) {
  spec.fleet_name = opt.fleet_name;
  spec.fleet_hash = opt.fleet_hash;
  return spec;
}

}  // namespace

VehicleNode::VehicleNode(boost::asio::io_context& io, VehicleSpec spec, const common::Scenario& scenario,
                         const VehicleOptions& opt)
    : io_(io),
      mission_(with_fleet(spec, opt), scenario, part_of(opt.disturbances, spec.role)),
      quiet_(opt.quiet),
      dds_(opt.dds),
      checkpoint_(opt.state_dir, member_name(spec.team_id, spec.vehicle_id)),
      recovery_timeout_s_(opt.bounds.recovery_timeout_s),
      restore_timer_(io) {
  common::check_disturbances(disturbances(), scenario);
  restored_ = checkpoint_.load();
  dds_.participant_name = member_name(spec.team_id, spec.vehicle_id);
  participant_ = std::make_unique<Participant>(dds_);
  table_ = std::make_unique<EndpointTable>(io_, *participant_);

  Lifecycle::Hooks hooks;
  hooks.ready = [this] {
    return mission() && (!mission_.spec().waits_for_running || mission()->state() == msg::MISSION_RUNNING);
  };
  hooks.on_active = [this] { activate(); };
  // The planner watched: a progress line when it is lost and when it is back; past the recovery
  // timeout the vehicle stops and the lifecycle ends with kExitPlannerLost.
  hooks.on_peer_lost = [this](const std::string&) {
    progress("[" + tag() + "] planner lost: waiting for it to come back");
  };
  hooks.on_peer_back = [this](const std::string&, double) { progress("[" + tag() + "] planner back"); };
  hooks.on_recovery_expired = [this](const std::string&, double down_s) {
    spdlog::error("{}: the planner's liveliness was lost for {:.1f} s (planner_lost)", tag(), down_s);
    progress("[" + tag() + "] planner lost: stopping");
    stop();
  };
  lifecycle_ = std::make_unique<Lifecycle>(io_, tag(), opt.bounds, dds_.liveliness_lease_s, *table_, std::move(hooks));
}

VehicleNode::~VehicleNode() = default;

void VehicleNode::declare_mission_endpoints() {
  table_->reader<msg::MissionAnnouncement>(
      {.qos = QosKind::kLatched, .manual_liveliness = true, .reach = {"planner"}, .watch = "planner"},
      [this](const msg::MissionAnnouncement& m, const Sender& from) { handle(m, from); });
  // Both latched, so neither needs to reach the planner before the node is active (which would
  // delay every start): a planner that matches later (restarted) gets the latest copy from the
  // writer's history, and an answer written before this reader matched comes from the planner's.
  copy_writer_ = &table_->writer<msg::CheckpointCopy>(
      {.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {}, .watch = {}});
  table_->reader<msg::CheckpointRestore>(
      {.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {}, .watch = {}},
      [this](const msg::CheckpointRestore& m, const Sender& from) { handle(m, from); });
}

int VehicleNode::run() {
  const VehicleSpec& s = mission_.spec();
  progress("[" + tag() + "] " + s.vehicle_id + " of team " + s.team_id +
           " waiting for a mission announcement on domain " + std::to_string(dds_.domain_id) +
           (dds_.naming == Naming::kRos2 ? " (ROS 2 naming)" : "") +
           (restored_ ? " (checkpoint found: will resume)" : ""));
  return lifecycle_->run();
}

std::string VehicleNode::bound_ugv() const {
  if (!mission()) return {};
  if (!spec().fleet()) return mission()->ugv_id();
  return mission()->fleet_ugv_ids().at(static_cast<std::size_t>(fleet_index_));
}

std::uint64_t VehicleNode::stream_seed() const {
  return spec().fleet() ? common::fleet_uav_seed(mission()->seed(), fleet_index_) : mission()->seed();
}

std::string VehicleNode::peer_role(const std::string& vehicle_id, VehicleRole kind) const {
  return mission_.spec().fleet() ? vehicle_id : to_string(kind);
}

void VehicleNode::progress(const std::string& line) const {
  if (quiet_) return;
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

void VehicleNode::handle(const msg::MissionAnnouncement& m, const Sender& from) {
  const auto d = mission_.consider(m, from, started_);
  switch (d.verdict) {
    case VehicleMission::Verdict::kIgnored:
      spdlog::info("{}: {}", tag(), d.message);
      return;
    case VehicleMission::Verdict::kRejected:
      spdlog::warn("{}: {}", tag(), d.message);
      return;
    case VehicleMission::Verdict::kWrongScenario:
      spdlog::error("{}: {}", tag(), d.message);
      lifecycle_->finish(kExitError);
      return;
    case VehicleMission::Verdict::kStale:
      return;
    case VehicleMission::Verdict::kAccepted:
      break;
  }
  const VehicleRole other = mission_.spec().role == VehicleRole::kUav ? VehicleRole::kUgv : VehicleRole::kUav;
  // The planner whose announcement is accepted holds the planner's name (EndpointTable: a second
  // participant of that name is refused while this one lives).
  table_->hold_name(from);
  if (mission_.spec().fleet()) {
    // A fleet's vehicles are peers by their ids (their certificates' roles): the UAV's UGV, or
    // every UAV bound to this UGV.
    const AnnouncedBinding b = announced_binding(m);
    std::vector<Peer> peers{{"planner", member_name(m.team_id(), m.planner_id()), /*one_holder=*/true, "planner"}};
    if (mission_.spec().role == VehicleRole::kUav) {
      fleet_index_ = b.uav_index(mission_.spec().vehicle_id);  // listed: VehicleMission::consider checked it
      const std::string& ugv = b.ugv_ids.at(static_cast<std::size_t>(fleet_index_));
      peers.push_back({ugv, member_name(m.team_id(), ugv), false, "ugv"});
    } else {
      for (const std::string& uav : b.uavs_of(mission_.spec().vehicle_id))
        peers.push_back({uav, member_name(m.team_id(), uav), false, "uav"});
    }
    table_->set_peers(std::move(peers));
  } else {
    table_->set_peers({{"planner", member_name(m.team_id(), m.planner_id()), /*one_holder=*/true},
                       {to_string(other), member_name(m.team_id(), announced_id(m, other))}});
  }
  if (m.state() == msg::MISSION_FINISHED || m.state() == msg::MISSION_ABORTED) {
    progress("[" + tag() + "] mission " + (m.state() == msg::MISSION_FINISHED ? "finished" : "aborted") +
             " by the planner: exiting");
    stop();
    checkpoint_.remove();
    lifecycle_->finish(storage_error_.empty() ? kExitOk : kExitError);
    return;
  }
  lifecycle_->poke();
}

void VehicleNode::activate() {
  started_ = true;
  const auto r = mission_.resume(restored_);
  switch (r.resume) {
    case VehicleMission::Resume::kNothing:
    case VehicleMission::Resume::kOtherMission:
      restored_.reset();
      break;
    case VehicleMission::Resume::kRefused:
      spdlog::error("{}: {}", tag(), r.message);
      lifecycle_->finish(kExitError);
      return;
    case VehicleMission::Resume::kResume:
      reports_sent_ = restored_->at("reports_sent").get<std::uint64_t>();
      break;
  }
  if (!restored_) return ask_for_copy();
  if (event_writer_ && !event_writer_->write(mission_event("joined", "resumed from its checkpoint", 0.0, 0,
                                                           json{{"resumed", true}})))
    spdlog::error("{}: MissionEvent joined not written", tag());
  start();
}

// Without a checkpoint the vehicle may still have a past in this mission (its disk replaced, a
// new machine): the planner holds a copy of its last checkpoint record (docs/distributed.md, "A
// vehicle without its state"). The "joined" event asks for it; the answer (the copy, or none for
// a vehicle with no past) is matched by the request id, a random number of this run.
void VehicleNode::ask_for_copy() {
  if (!restore_request_) {
    std::random_device rd;
    std::uint64_t id = 0;
    while (id == 0) id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
    restore_request_ = id;
    restore_asked_s_ = 0.0;
  }
  if (event_writer_ && !event_writer_->write(mission_event("joined", "no checkpoint", 0.0, 0,
                                                           json{{"resumed", false}, {"request_id", *restore_request_}})))
    spdlog::error("{}: MissionEvent joined not written", tag());
  constexpr double kAgainS = 1.0;
  run_after(restore_timer_, steady_duration(kAgainS), [this] {
    if (!restore_request_ || lifecycle_->state() != NodeState::kActive) return;
    restore_asked_s_ += kAgainS;
    if (restore_asked_s_ > recovery_timeout_s_) {
      spdlog::error("{}: no checkpoint, and the planner did not answer its request for its copy within {:.0f} s "
                    "(--recovery-timeout)",
                    tag(), recovery_timeout_s_);
      lifecycle_->finish(kExitError);
      return;
    }
    ask_for_copy();
  });
}

void VehicleNode::handle(const msg::CheckpointRestore& m, const Sender& from) {
  const VehicleSpec& s = mission_.spec();
  if (!mission() || m.team_id() != s.team_id || m.vehicle_id() != s.vehicle_id) return;
  // Judged whether or not a request is pending: a forged answer is logged whenever it comes.
  if (!from.is(s.team_id, mission()->planner_id(), "planner")) {
    spdlog::warn("{}: rejected CheckpointRestore: not from the team's planner: sent by {}", tag(), from.describe());
    return;
  }
  if (!restore_request_ || m.request_id() != *restore_request_) return;  // an earlier request's answer (latched)
  restore_request_.reset();
  restore_timer_.cancel();
  if (!m.found()) {  // no past in this mission: a fresh start
    start();
    return;
  }
  std::optional<json> copy;
  try {
    copy = json::parse(m.record_json());
    const auto r = mission_.resume(copy);
    if (r.resume != VehicleMission::Resume::kResume)
      throw InputError(r.resume == VehicleMission::Resume::kRefused ? r.message : "it is another mission's");
    reports_sent_ = copy->at("reports_sent").get<std::uint64_t>();
  } catch (const std::exception& e) {
    spdlog::error("{}: the planner's copy of its checkpoint cannot be resumed: {}", tag(), e.what());
    lifecycle_->finish(kExitError);
    return;
  }
  restored_ = std::move(copy);
  progress("[" + tag() + "] no checkpoint: resuming from the planner's copy of it");
  write_checkpoint(*restored_);
  start();
}

void VehicleNode::send_copy() {
  copy_pending_ = false;
  if (!storage_error_.empty() || !mission()) return;
  const std::optional<json>& saved = checkpoint_.saved();
  if (!saved) return;
  std::string text = saved->dump();
  if (text == last_copy_) return;
  msg::CheckpointCopy c;
  c.team_id(mission_.spec().team_id);
  c.vehicle_id(mission_.spec().vehicle_id);
  c.seq(next_seq());
  c.mission_id(mission_.mission()->mission_id());
  c.record_json(text);
  if (!copy_writer_->write(c)) spdlog::error("{}: CheckpointCopy not written", tag());
  last_copy_ = std::move(text);
}

msg::MissionEvent VehicleNode::mission_event(const std::string& kind, const std::string& text, double t_s, int k,
                                             const json& payload) {
  msg::MissionEvent e;
  e.team_id(mission_.spec().team_id);
  e.source_id(mission_.spec().vehicle_id);
  e.sim_time_s(t_s);
  e.seq(next_seq());
  e.kind(kind);
  e.text(text);
  e.k(static_cast<std::uint32_t>(k < 0 ? 0 : k));
  e.json_payload(payload.is_null() ? std::string() : payload.dump());
  return e;
}

bool VehicleNode::fresh_report() {
  ++reports_seen_;
  if (reports_seen_ <= reports_sent_) return false;  // sent before the restart
  reports_sent_ = reports_seen_;
  return true;
}

void VehicleNode::save(json own) {
  if (!storage_error_.empty()) return;  // the checkpoint ends at its last whole record
  own["reports_sent"] = reports_sent_;
  write_checkpoint(mission_.record(std::move(own)));
}

void VehicleNode::write_checkpoint(const json& record) {
  if (!storage_error_.empty()) return;
  try {
    checkpoint_.save(record);
    // The planner's copy follows the record (after it: a copy never holds what the vehicle's own
    // checkpoint does not), sent once the handler that saved is done: off the path of what the
    // handler sends, and one copy for several saves of one handler.
    if (copy_writer_ && !std::exchange(copy_pending_, true))
      boost::asio::post(io_, [this] { send_copy(); });
  } catch (const StorageError& e) {
    storage_error_ = e.what();
    spdlog::error("{}: {}: this vehicle cannot resume after a crash; the planner is told and ends the mission", tag(),
                  storage_error_);
    if (event_writer_ && !event_writer_->write(mission_event("storage_failed", storage_error_)))
      spdlog::error("{}: MissionEvent storage_failed not written", tag());
  }
}

void VehicleNode::report_disturbances(const std::function<void(const std::string& text)>& send_event) {
  if (disturbances().empty()) return;
  const std::string text = common::to_text(disturbances());
  // Into the planner's mission log (a vehicle_event): the world this mission runs in.
  if (!restored_) send_event(text);
  progress("[" + tag() + "] disturbances in force: " + text);
}

}  // namespace rdv::dds
