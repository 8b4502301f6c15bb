#include "planner_node.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <utility>

#include "conversions.hpp"
#include "map_writer.hpp"
#include "rdv/common/durable_file.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/journal.hpp"
#include "rdv/dds/topics.hpp"
#include "rdv/mission/mission_log.hpp"

namespace rdv::planner_node {

using nlohmann::json;
namespace asio = boost::asio;
namespace mission_log = mission::mission_log;
using namespace std::chrono_literals;

namespace {

/// The most mission-log records re-published at once (half the event topic's limit).
constexpr std::size_t kJournalResendMax = dds::kEventMaxSamplesPerInstance / 2;

void write_json_atomically(const std::filesystem::path& path, const json& j) {
  common::write_file_atomically(path, j.dump(2) + "\n");
}

}  // namespace

std::vector<std::unique_ptr<PlannerNode::Pair>> PlannerNode::make_pairs(std::vector<PairSetup> setups) {
  if (setups.empty()) throw InputError("a mission has at least one UAV");
  std::vector<std::unique_ptr<Pair>> pairs;
  for (std::size_t i = 0; i < setups.size(); ++i) {
    auto p = std::make_unique<Pair>();
    p->setup = std::move(setups[i]);
    Pair* pair = p.get();
    p->planner = std::make_unique<MissionPlanner>(
        *p->setup.decider, p->setup.mission,
        MissionPlanner::Callbacks{
            .send_command = [this, pair](const CommandOut& c) {
              if (!storage_error_.empty()) return;  // not in the log: never sent
              const MissionConfig& m = pair->setup.mission;
              if (!command_writer_->write(to_msg(c, m, pair->planner->world(), ++seq_)))
                spdlog::error("planner: UavCommand for {} k = {} not written", m.uav_id, c.k);
              const std::string who = fleet() ? " " + m.uav_id : std::string();
              char buf[240];
              if (c.rendezvous_node >= 0)
                std::snprintf(buf, sizeof buf, "[planner]                %s -> %s at road node %s, meet at t = %.2f s%s",
                              who.c_str(), planner::to_string(c.action),
                              pair->planner->world().graph.id(c.rendezvous_node).c_str(), c.meet_time_s,
                              c.off_model ? " (off model)" : "");
              else
                std::snprintf(buf, sizeof buf, "[planner]                %s -> %s%s", who.c_str(),
                              planner::to_string(c.action), c.off_model ? " (off model)" : "");
              progress(buf);
            },
            .send_plan = [this, pair](const PlanOut& p) {
              if (!storage_error_.empty()) return;
              if (!plan_writer_->write(to_msg(p, pair->setup.mission, pair->planner->world(), ++seq_)))
                spdlog::error("planner: RendezvousPlan {} not written", p.plan_id);
            },
            .log = [this, pair](const json& r) {
              if (!fleet()) return log(r);
              json tagged = r;
              tagged["fleet_uav"] = pair->setup.mission.uav_id;  // ("uav" is the outcome's own object)
              log(std::move(tagged));
            },
            .finished = [this, i](const json& summary) { on_pair_finished(i, summary); },
        });
    pairs.push_back(std::move(p));
  }
  return pairs;
}

PlannerNode::PlannerNode(asio::io_context& io, PlannerOptions opt, std::vector<PairSetup> pairs)
    : io_(io),
      opt_(std::move(opt)),
      pairs_(make_pairs(std::move(pairs))),
      planner_(*pairs_.front()->planner),
      policy_(pairs_.front()->setup.policy) {
  std::filesystem::create_directories(opt_.out_dir);
  open_log();

  const auto& m = opt_.mission;
  opt_.dds.participant_name = dds::member_name(m.team_id, m.planner_id);
  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  table_ = std::make_unique<dds::EndpointTable>(io_, *participant_);
  if (fleet()) {
    // A fleet's vehicles are peers by their ids (their certificates' roles, docs/security.md),
    // of kind "uav" or "ugv": every endpoint reaches and watches each of its kind.
    std::vector<dds::Peer> peers;
    for (const std::string& id : opt_.fleet->uav_ids) peers.push_back({id, dds::member_name(m.team_id, id), false, "uav"});
    for (const std::string& id : opt_.fleet->all_ugvs) peers.push_back({id, dds::member_name(m.team_id, id), false, "ugv"});
    table_->set_peers(std::move(peers));
  } else {
    table_->set_peers({{"uav", dds::member_name(m.team_id, m.uav_id)}, {"ugv", dds::member_name(m.team_id, m.ugv_id)}});
  }
  using dds::QosKind;
  // The endpoint table: topic (the type), QoS, the peers each endpoint must reach before the
  // mission runs, the peer whose liveliness a reader judges, the handler.
  announce_writer_ = &table_->writer<msg::MissionAnnouncement>(
      {.qos = QosKind::kLatched, .manual_liveliness = true, .reach = {"uav", "ugv"}, .watch = {}});
  command_writer_ = &table_->writer<msg::UavCommand>({.qos = QosKind::kEvent, .manual_liveliness = false,
                                                      .reach = {"uav", "ugv"}, .watch = {}});
  plan_writer_ = &table_->writer<msg::RendezvousPlan>(
      {.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {"ugv"}, .watch = {}});
  // Every mission-log record, also published (kind "log") for read-only watchers such as rdv_view.
  event_writer_ = &table_->writer<msg::MissionEvent>(
      {.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {}, .watch = {}},
      [this](const dds::EndpointGuid&) { publish_journal(); });
  table_->reader<msg::UavState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {"uav"}, .watch = "uav"},
                                [this](const msg::UavState& x, const dds::Sender& from) { handle(x, from); });
  table_->reader<msg::UgvState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {"ugv"}, .watch = "ugv"},
                                [this](const msg::UgvState& x, const dds::Sender& from) { handle(x, from); });
  table_->reader<msg::RendezvousStatus>({.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"uav", "ugv"},
                                         .watch = {}},
                                        [this](const msg::RendezvousStatus& x, const dds::Sender& from) { handle(x, from); });
  table_->reader<msg::RendezvousRequest>({}, [this](const msg::RendezvousRequest& x, const dds::Sender& from) { handle(x, from); });
  table_->reader<msg::MissionEvent>({.qos = QosKind::kEvent, .manual_liveliness = false, .reach = {"uav"}, .watch = {}},
                                    [this](const msg::MissionEvent& x, const dds::Sender& from) { handle(x, from); });
  // The vehicles' checkpoint copies and the answers to a vehicle that rejoins without its own.
  table_->reader<msg::CheckpointCopy>({.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {}, .watch = {}},
                                      [this](const msg::CheckpointCopy& x, const dds::Sender& from) { handle(x, from); });
  restore_writer_ = &table_->writer<msg::CheckpointRestore>(
      {.qos = QosKind::kLatched, .manual_liveliness = false, .reach = {}, .watch = {}});
  // A restarted agent may have missed the last command or plan: send them again.
  table_->on_peer_joined = [this](const std::string& role) {
    log({{"kind", "peer_joined"}, {"peer", role}});
    if (!running_) return;
    for (auto& p : pairs_)
      if (!p->planner->finished()) p->planner->resend_last();
  };

  dds::Lifecycle::Hooks hooks;
  hooks.on_active = [this] { on_active(); };
  hooks.on_peer_wait_expired = [this](const std::string& missing) {
    log({{"kind", "timeout"}, {"reason", "peers missing: " + missing}});
    abort_all("aborted", "peers_missing: the UAV and UGV agents of team " + opt_.mission.team_id +
                             " did not join within --peer-wait " + std::to_string(opt_.bounds.peer_wait_s) + " s (" +
                             missing + ")",
              {{"lost_peer", missing}});
  };
  hooks.on_peer_lost = [this](const std::string& role) {
    lost_at_[role] = lifecycle_->wall_s();
    log({{"kind", "peer_lost"}, {"peer", role},
         {"participant", dds::member_name(opt_.mission.team_id, vehicle_of(role))},
         {"recovery_timeout_s", opt_.bounds.recovery_timeout_s}});
    progress("[planner] " + role + " lost: waiting for it to come back");
  };
  hooks.on_peer_back = [this](const std::string& role, double down_s) {
    log({{"kind", "peer_back"}, {"peer", role}, {"down_s", down_s}});
    progress("[planner] " + role + " back");
  };
  hooks.on_recovery_expired = [this](const std::string& role, double down_s) { peer_timed_out(role, down_s); };
  hooks.on_own_stall = [this](double stalled_s) {
    log({{"kind", "stalled"}, {"stalled_s", stalled_s}});
    if (running_ && stalled_s > opt_.bounds.recovery_timeout_s) {
      // The vehicles gave up on this planner during the stall (after the same recovery
      // timeout): no acknowledgment of the final announcement is awaited from them.
      stalled_ = true;
      abort_all("aborted",
                "planner_stalled: the planner itself did not run for " + std::to_string(stalled_s) +
                    " s, longer than --recovery-timeout",
                {{"lost_peer", "planner"}, {"down_s", stalled_s}, {"lost_at_wall_s", lifecycle_->wall_s() - stalled_s}});
    }
  };
  hooks.on_finishing = [this] {
    announce(exit_code_ == kExitMissionRan ? msg::MISSION_FINISHED : msg::MISSION_ABORTED);
  };
  lifecycle_ = std::make_unique<dds::Lifecycle>(io_, "planner", opt_.bounds, opt_.dds.liveliness_lease_s, *table_,
                                                std::move(hooks));
  timeout_timer_ = std::make_unique<asio::steady_timer>(io_);
  end_timer_ = std::make_unique<asio::steady_timer>(io_);
}

PlannerNode::~PlannerNode() = default;

PlannerNode::Pair* PlannerNode::pair_of(const std::string& uav_id) {
  for (auto& p : pairs_)
    if (p->setup.mission.uav_id == uav_id) return p.get();
  return nullptr;
}

PlannerNode::Pair* PlannerNode::pair_of_plan(std::uint64_t plan_id) {
  for (auto& p : pairs_)
    if (p->planner->issued_plan(plan_id)) return p.get();
  return nullptr;
}

bool PlannerNode::all_finished() const {
  for (const auto& p : pairs_)
    if (!p->planner->finished()) return false;
  return true;
}

void PlannerNode::abort_all(const std::string& outcome, const std::string& reason, const json& extra) {
  for (auto& p : pairs_)
    if (!p->planner->finished()) p->planner->abort(outcome, reason, extra);
}

bool PlannerNode::is_uav(const std::string& id) const {
  for (const auto& p : pairs_)
    if (p->setup.mission.uav_id == id) return true;
  return false;
}

bool PlannerNode::is_ugv(const std::string& id) const {
  for (const auto& p : pairs_)
    if (p->setup.mission.ugv_id == id) return true;
  return false;
}

std::string PlannerNode::role_of(const std::string& id) const {
  if (fleet()) return is_uav(id) || is_ugv(id) ? id : std::string();
  return id == opt_.mission.uav_id ? "uav" : id == opt_.mission.ugv_id ? "ugv" : "";
}

std::string PlannerNode::vehicle_of(const std::string& role) const {
  if (fleet()) return role;
  return role == "uav" ? opt_.mission.uav_id : opt_.mission.ugv_id;
}

std::string PlannerNode::security_mode() const { return opt_.dds.security_dir.empty() ? "off" : "on"; }

void PlannerNode::check_restart(const std::vector<json>& records, const std::string& log_name) const {
  const json& first = records.front();
  const std::string head = "the mission log " + log_name;
  if (first.value("kind", "") != "mission_announced")
    throw InputError(head + " does not begin with a mission_announced record: it is not a mission log of rdv_planner; use another --out");
  const auto& m = opt_.mission;
  // The mission's scenario and bound: the pair's, or the fleet's (its joint delta).
  const std::string want_name = fleet() ? opt_.fleet->name : policy_->world->scenario.name;
  const std::string want_hash = fleet() ? opt_.fleet->hash : policy_->world->scenario.hash;
  const double want_delta = fleet() ? opt_.fleet->delta : policy_->info.delta;
  // Each option that makes the mission: the log's value against this planner's, both named.
  auto refuse = [&](const std::string& what, const std::string& logged, const std::string& now, const std::string& fix) {
    throw InputError(head + " was flown with " + what + " " + logged + ", this planner has " + what + " " + now + ": " + fix);
  };
  const std::string team = first.value("team_id", "");
  if (team != m.team_id) refuse("--team", team, m.team_id, "restart it with --team " + team + ", or use another --out");
  const auto seed = first.value("seed", std::uint64_t{0});
  if (seed != m.seed)
    refuse("--seed", std::to_string(seed), std::to_string(m.seed), "restart it with --seed " + std::to_string(seed));
  const std::string hash = first.value("scenario_hash", "");
  if (hash != want_hash)
    refuse("scenario", "\"" + first.value("scenario", std::string("?")) + "\" (hash " + hash + ")",
           "\"" + want_name + "\" (hash " + want_hash + ")", "restart it with the log's scenario file, or use another --out");
  auto exact = [](double v) {  // as given, to the last digit
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  const double delta = first.value("delta", -1.0);
  if (delta != want_delta) refuse("delta", exact(delta), exact(want_delta), "restart it with --delta " + exact(delta));
  const double scale = first.value("time_scale", -1.0);
  if (scale != m.time_scale)
    refuse("--time-scale", exact(scale), exact(m.time_scale), "restart it with --time-scale " + exact(scale));
  // A log written before the record named its security mode is not checked for it.
  if (first.contains("security") && first["security"].is_string() && first["security"] != security_mode()) {
    const bool was_on = first["security"] == "on";
    refuse("DDS-Security", first["security"].get<std::string>(), security_mode(),
           was_on ? "restart it with --security DIR (the mission's credentials)" : "restart it with --insecure");
  }
  // Replanning and learning change what is decided from the same inputs: the log's replay would not
  // be this run's decisions. (A log written before the record named them is not checked.)
  if (first.contains("decider") && first["decider"].is_string() && first["decider"] != opt_.decider_options)
    refuse("decision options", first["decider"].get<std::string>(), opt_.decider_options,
           "restart it with " + first["decider"].get<std::string>());
  // A restart on another domain or in another naming would never reach the vehicles still flying it.
  const std::string naming(dds::to_string(opt_.dds.naming));
  const std::string logged_naming = first.value("naming", naming);
  const auto logged_domain = first.value("domain", opt_.dds.domain_id);
  if (logged_naming != naming || logged_domain != opt_.dds.domain_id)
    throw InputError(head + " was flown on DDS domain " + std::to_string(logged_domain) + " in " + logged_naming +
                     " naming, this planner runs on domain " + std::to_string(opt_.dds.domain_id) + " in " + naming +
                     " naming: restart it with --domain " + std::to_string(logged_domain) +
                     (logged_naming == "ros2" ? " --ros2" : " without --ros2"));
  // A finished mission whose summary was written has nothing to resume: nothing is written,
  // nothing is sent. (Killed between its outcome record and its summary, it resumes to write it.)
  const auto summary = std::filesystem::path(opt_.out_dir) / "summary.json";
  for (const json& r : records)
    if (r.value("kind", "") == "outcome" && std::filesystem::exists(summary))
      throw InputError(head + " holds a finished mission (outcome " + r.value("outcome", std::string("?")) +
                       ", summary in " + summary.string() + "): nothing to resume; use another --out to fly it again");
}

void PlannerNode::open_log() {
  const auto path = std::filesystem::path(opt_.out_dir) / "mission_log.jsonl";
  // Every complete line is a record; a last line without its newline was cut by a crash in the
  // middle of a write: it is dropped (Journal cuts the file back to the last complete line) so
  // the log stays valid JSON lines from the first line to the last.
  std::optional<common::JournalContent> content;
  try {
    content = common::read_journal(path);
  } catch (const InputError& e) {
    throw InputError(std::string("the mission log ") + e.what());
  }
  std::size_t dropped = 0;
  if (content) {
    previous_ = std::move(content->records);
    journal_ = std::move(content->lines);
    dropped = content->torn_bytes;
  }
  if (!previous_.empty()) {
    check_restart(previous_, path.string());
    const json& first = previous_.front();
    const auto& m = opt_.mission;
    // The announced task points are inputs of the replay (the replans at their nodes).
    mission::check_restart_announced_tasks(first, m.announced, path.string());
    mission_id_ = first.value("mission_id", std::uint64_t{0});
    for (const json& r : previous_)
      if (r.value("kind", "") == "restart") incarnation_ = std::max(incarnation_, r.value("incarnation", 1u));
    ++incarnation_;
  }
  if (previous_.empty()) {
    // Names this mission for the vehicles' checkpoints (kept across restarts, in the log).
    std::random_device rd;
    mission_id_ = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
    if (mission_id_ == 0) mission_id_ = 1;
  }
  log_ = std::make_unique<common::Journal>(path, common::Journal::Mode::kAppend);  // only ever appended to
  if (dropped > 0) spdlog::warn("planner: dropped a partial last line ({} bytes) of {}", dropped, path.string());
}

void PlannerNode::log(json record) {
  // The outcome is the log's last record: what comes while the run finishes is not the mission's.
  if (done_) return;
  record["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  if (incarnation_ > 1) record["run"] = incarnation_;
  const std::string line = record.dump();
  // Written (one whole line) before anything it records is sent; no fsync here (docs/distributed.md,
  // "What is on disk when").
  if (storage_error_.empty()) {
    try {
      log_->append(line);
    } catch (const StorageError& e) {
      storage_failed(e.what());
    }
  }
  journal_.push_back(line);
  // Published for the watchers once the handler that logged is done: a decision's command goes
  // out first, not behind the (encrypted, under DDS-Security) copies of its records.
  if (event_writer_ && unpublished_++ == 0) asio::post(io_, [this] { publish_new_records(); });
}

void PlannerNode::publish_new_records() {
  for (std::size_t i = journal_.size() - unpublished_; i < journal_.size(); ++i)
    if (!event_writer_->write(log_event(journal_[i], opt_.mission, i + 1)))
      spdlog::warn("planner: mission-log record {} not published", i + 1);
  unpublished_ = 0;
}

void PlannerNode::storage_failed(const std::string& what) {
  storage_error_ = what;
  spdlog::error("planner: {}: the mission log ends at its last whole record; ending the mission as aborted", what);
  // After the handler that logged: MissionPlanner is between two calls then.
  asio::post(io_, [this] {
    abort_all("aborted", "storage: " + storage_error_);
  });
}

void PlannerNode::publish_journal() {
  // Bounded by the event topic's unacknowledged-sample limit (write() would block past it):
  // a reader joining a very long mission gets its latest records.
  const std::size_t n = journal_.size();
  const std::size_t from = n > kJournalResendMax ? n - kJournalResendMax : 0;
  for (std::size_t i = from; i < n; ++i)
    if (!event_writer_->write(log_event(journal_[i], opt_.mission, i + 1))) {
      spdlog::warn("planner: mission-log journal not re-published from record {}", i + 1);
      return;
    }
}

void PlannerNode::progress(const std::string& line) {
  if (opt_.quiet) return;
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

bool PlannerNode::our_team(const std::string& team, const char* topic) {
  if (team == opt_.mission.team_id) return true;
  // Teams share a domain (docs/distributed.md): another team's samples are ignored, logged once
  // per topic and team (at most kMaxForeign pairs), not once per sample (163 records in a planner's
  // log with 16 teams on one domain).
  constexpr std::size_t kMaxForeign = 1024;
  if (foreign_.size() < kMaxForeign && foreign_.insert({topic, team}).second) {
    log(mission_log::rejected(topic, "unknown team id \"" + team + "\" (its further samples on this topic are not logged)"));
    spdlog::info("planner: ignoring {} of team \"{}\"", topic, team);
  }
  return false;
}

void PlannerNode::announce(msg::MissionState state) {
  msg::MissionAnnouncement a = announcement(opt_.mission, planner_.world().scenario, policy_->info.delta, state, 0.0,
                                            ++seq_, incarnation_, mission_id_);
  if (fleet()) {
    // The fleet's scenario and bound; each UAV, its UGV and its tour instead of the pair's.
    const FleetInfo& f = *opt_.fleet;
    a.scenario_name(f.name);
    a.scenario_hash(f.hash);
    a.delta(f.delta);
    a.uav_id("");
    a.ugv_id("");
    a.tour_length_k(0);
    a.fleet_uav_ids(f.uav_ids);
    a.fleet_ugv_ids(f.ugv_ids);
    std::vector<std::uint32_t> legs;
    for (const auto& p : pairs_) legs.push_back(static_cast<std::uint32_t>(p->planner->world().scenario.legs()));
    a.fleet_tour_lengths(legs);
  }
  if (!announce_writer_->write(a))
    spdlog::error("planner: mission announcement not written");
}

void PlannerNode::on_active() {
  if (all_finished()) return;
  if (state_lost_) return end_state_lost();
  running_ = true;
  running_since_ = std::chrono::steady_clock::now();
  announce(msg::MISSION_RUNNING);
  log({{"kind", incarnation_ > 1 ? "mission_resumed" : "mission_running"}});
  if (fleet())
    progress("[planner] " + std::to_string(opt_.fleet->uav_ids.size()) + " UAV and " +
             std::to_string(opt_.fleet->all_ugvs.size()) + " UGV agents matched: mission running");
  else
    progress(incarnation_ > 1 ? "[planner] UAV and UGV agents matched: mission resumed at tour node " +
                                    std::to_string(planner_.next_k())
                              : std::string("[planner] UAV and UGV agents matched: mission running"));
  for (auto& p : pairs_) p->planner->resend_last();
}

void PlannerNode::peer_timed_out(const std::string& role, double down_s) {
  const auto& m = opt_.mission;
  const std::string vehicle = vehicle_of(role);
  const bool ugv = fleet() ? !is_uav(vehicle) : role == "ugv";
  const std::string who = (ugv ? "the UGV agent " : "the UAV agent ") + dds::member_name(m.team_id, vehicle);
  const double lost_at = lost_at_.count(role) ? lost_at_[role] : lifecycle_->wall_s() - down_s;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s_lost: %s lost its liveliness at wall t = %.3f s of this planner run and was not back within "
                "--recovery-timeout %g s",
                ugv ? "ugv" : "uav", who.c_str(), lost_at, opt_.bounds.recovery_timeout_s);
  const json extra = {{"lost_peer", role}, {"lost_at_wall_s", lost_at}, {"down_s", down_s},
                      {"recovery_timeout_s", opt_.bounds.recovery_timeout_s}};
  log({{"kind", "liveliness"}, {"vehicle", vehicle}, {"alive", false}, {"down_s", down_s}});
  abort_all(ugv ? "ugv_lost" : "aborted", buf, extra);
}

int PlannerNode::run() {
  const auto& sc = planner_.world().scenario;
  const auto& info = policy_->info;
  if (incarnation_ == 1 && fleet()) {
    // The fleet's record: its scenario and bound, then per UAV its UGV, seed, bound and policy.
    const FleetInfo& f = *opt_.fleet;
    json uavs = json::array();
    for (const auto& p : pairs_) {
      const auto& pi = p->setup.policy->info;
      uavs.push_back({{"uav", p->setup.mission.uav_id}, {"ugv", p->setup.mission.ugv_id}, {"seed", p->setup.mission.seed},
                      {"delta", pi.delta}, {"legs", p->planner->world().scenario.legs()},
                      {"policy_expected_time_s", pi.expected_time_s}, {"policy_risk", pi.risk},
                      {"plan_id_base", p->setup.mission.plan_id_base}});
    }
    log({{"kind", "mission_announced"}, {"mission_id", mission_id_}, {"team_id", opt_.mission.team_id},
         {"scenario", f.name}, {"scenario_hash", f.hash}, {"seed", opt_.mission.seed}, {"delta", f.delta},
         {"time_scale", opt_.mission.time_scale}, {"fleet", uavs}, {"domain", opt_.dds.domain_id},
         {"naming", dds::to_string(opt_.dds.naming)}, {"security", security_mode()}, {"decider", opt_.decider_options},
         {"announced_tasks", mission::announced_tasks_json(opt_.mission.announced)}});
  } else if (incarnation_ == 1) {
    log({{"kind", "mission_announced"}, {"mission_id", mission_id_}, {"team_id", opt_.mission.team_id}, {"scenario", sc.name},
         {"scenario_hash", sc.hash}, {"seed", opt_.mission.seed}, {"delta", info.delta},
         {"time_scale", opt_.mission.time_scale}, {"legs", sc.legs()}, {"policy_expected_time_s", info.expected_time_s},
         {"policy_risk", info.risk}, {"domain", opt_.dds.domain_id}, {"naming", dds::to_string(opt_.dds.naming)},
         {"security", security_mode()}, {"decider", opt_.decider_options},
         {"announced_tasks", mission::announced_tasks_json(opt_.mission.announced)}});
  } else {
    const std::size_t n = previous_.size();
    log({{"kind", "restart"}, {"incarnation", incarnation_}, {"previous_records", n}});
    for (const json& r : previous_)
      if (r.value("kind", "") == "rendezvous_status")
        statuses_.insert({r.value("vehicle", ""), r.value("plan_id", std::uint64_t{0}), r.value("status", "")});
    int restored = 0;
    if (fleet()) {
      // Each UAV's mission core replays its own records (the ones that name it).
      json next = json::object();
      for (auto& p : pairs_) {
        std::vector<json> own;
        for (const json& r : previous_)
          if (r.value("fleet_uav", "") == p->setup.mission.uav_id) own.push_back(r);
        restored += p->planner->restore(own);
        next[p->setup.mission.uav_id] = p->planner->next_k();
      }
      previous_.clear();
      log({{"kind", "resumed"}, {"decisions_restored", restored}, {"next_k", next}, {"finished", all_finished()}});
      progress("[planner] restarted (run " + std::to_string(incarnation_) + "): " + std::to_string(restored) +
               " decisions of " + std::to_string(pairs_.size()) + " UAVs restored from the mission log");
    } else {
      restored = planner_.restore(previous_);
      previous_.clear();
      log({{"kind", "resumed"}, {"decisions_restored", restored}, {"next_k", planner_.next_k()},
           {"finished", planner_.finished()}});
      progress("[planner] restarted (run " + std::to_string(incarnation_) + "): " + std::to_string(restored) +
               " decisions restored from the mission log, resuming at tour node " + std::to_string(planner_.next_k()));
    }
  }
  if (all_finished()) return lifecycle_->run();  // restored an outcome: announce it and leave
  announce(msg::MISSION_ANNOUNCED);
  char buf[256];
  if (fleet())
    std::snprintf(buf, sizeof buf,
                  "[planner] mission %s: fleet %s, %zu UAVs, %zu UGVs, joint delta %.4g, seed %llu, domain %u; waiting for "
                  "the UAV and UGV agents",
                  opt_.mission.team_id.c_str(), opt_.fleet->name.c_str(), opt_.fleet->uav_ids.size(),
                  opt_.fleet->all_ugvs.size(), opt_.fleet->delta, static_cast<unsigned long long>(opt_.mission.seed),
                  opt_.dds.domain_id);
  else
  std::snprintf(buf, sizeof buf,
                "[planner] mission %s: scenario %s, %d legs, delta %.4g (policy: %.1f s expected, risk %.4f), seed %llu, "
                "domain %u; waiting for the UAV and UGV agents",
                opt_.mission.team_id.c_str(), sc.name.c_str(), sc.legs(), info.delta, info.expected_time_s, info.risk,
                static_cast<unsigned long long>(opt_.mission.seed), opt_.dds.domain_id);
  progress(std::string(buf) + (opt_.dds.naming == dds::Naming::kRos2
                                   ? " (ROS 2 naming: topics rt/rdv/*, types rdv_msgs::msg::dds_::*_)"
                                   : ""));
  if (opt_.timeout_s > 0.0) {
    dds::run_after(*timeout_timer_, dds::steady_duration(opt_.timeout_s), [this] {
      if (all_finished()) return;
      if (!running_) {
        log({{"kind", "timeout"}, {"reason", "the agents never matched"}});
        abort_all("aborted", "timeout: the UAV and UGV agents did not join within the time limit");
      } else {
        abort_all("aborted", "timeout: the mission did not end within the time limit");
      }
    });
  }
  return lifecycle_->run();
}

void PlannerNode::on_pair_finished(std::size_t i, const json& summary) {
  if (!fleet()) return on_finished(summary);
  Pair& p = *pairs_[i];
  json u = summary;
  u["uav_id"] = p.setup.mission.uav_id;
  u["ugv_id"] = p.setup.mission.ugv_id;
  const auto& d = p.planner->decide_wall_s();
  if (!d.empty()) {
    double sum = 0.0;
    for (double x : d) sum += x;
    u["planner_decide_mean_s"] = sum / static_cast<double>(d.size());
  }
  p.summary = u;
  char buf[320];
  const std::string outcome = u.value("outcome", std::string("?"));
  std::snprintf(buf, sizeof buf, "[planner] %s outcome %s: total time %.3f s, %d rendezvous, %d decisions",
                p.setup.mission.uav_id.c_str(), outcome.c_str(),
                u["total_time_s"].is_number() ? u["total_time_s"].get<double>() : 0.0, u.value("rendezvous_count", 0),
                u.value("decisions", 0));
  progress(buf);
  if (!all_finished()) return;
  // The fleet's summary: per UAV its own (the form of a single pair's), the sums and the makespan.
  // Completed when every UAV completed; uav_depleted when one depleted and none was aborted;
  // otherwise aborted, with the first aborted UAV's reason.
  json s = {{"team_id", opt_.mission.team_id}, {"scenario", opt_.fleet->name}, {"scenario_hash", opt_.fleet->hash},
            {"delta", opt_.fleet->delta}, {"seed", opt_.mission.seed}};
  json uavs = json::array();
  std::string fleet_outcome = "completed";
  double sum = 0.0, makespan = 0.0;
  int rendezvous = 0, decisions = 0;
  for (const auto& q : pairs_) {
    const json& x = *q->summary;
    const std::string o = x.value("outcome", std::string());
    if (o == "uav_depleted" && fleet_outcome == "completed") fleet_outcome = "uav_depleted";
    if (o != "completed" && o != "uav_depleted" && fleet_outcome != "aborted") {
      fleet_outcome = o == "ugv_lost" ? "ugv_lost" : "aborted";
      if (x.contains("reason")) s["reason"] = x["reason"];
    }
    if (x.contains("total_time_s") && x["total_time_s"].is_number()) {
      sum += x["total_time_s"].get<double>();
      makespan = std::max(makespan, x["total_time_s"].get<double>());
    }
    rendezvous += x.value("rendezvous_count", 0);
    decisions += x.value("decisions", 0);
    uavs.push_back(x);
  }
  s["outcome"] = fleet_outcome;
  s["total_time_s"] = makespan;
  s["sum_time_s"] = sum;
  s["makespan_s"] = makespan;
  s["rendezvous_count"] = rendezvous;
  s["decisions"] = decisions;
  s["uavs"] = std::move(uavs);
  on_finished(s);
}

void PlannerNode::on_finished(const json& summary) {
  done_ = true;
  const std::string outcome = summary.at("outcome").get<std::string>();
  exit_code_ = (outcome == "completed" || outcome == "uav_depleted") ? kExitMissionRan : kExitMissionAborted;
  const auto out = std::filesystem::path(opt_.out_dir);
  json s = summary;
  if (running_)
    s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - running_since_).count();
  if (incarnation_ > 1) s["planner_runs"] = incarnation_;
  const auto& d = planner_.decide_wall_s();
  if (!d.empty() && !fleet()) {
    double sum = 0.0;
    for (double x : d) sum += x;
    s["planner_decide_mean_s"] = sum / static_cast<double>(d.size());
  }
  std::string written = "summary in " + (out / "summary.json").string();
  try {
    write_json_atomically(out / "summary.json", s);
  } catch (const std::exception& e) {
    spdlog::error("planner: {}", e.what());
    written = std::string("no summary (") + e.what() + ")";
    exit_code_ = kExitError;
  }
  try {
    if (!fleet()) write_route_map(out / "map", planner_.world(), s);  // a pair's map (docs/distributed.md)
  } catch (const std::exception& e) {
    spdlog::error("planner: {}", e.what());
    exit_code_ = kExitError;
  }
  char buf[320];
  std::snprintf(buf, sizeof buf, "[planner] outcome %s%s%s: total time %.3f s, %d rendezvous, %d decisions; ",
                outcome.c_str(), s.contains("reason") ? " (" : "",
                s.contains("reason") ? (s["reason"].get<std::string>() + ")").c_str() : "",
                s["total_time_s"].is_number() ? s["total_time_s"].get<double>() : 0.0, s["rendezvous_count"].get<int>(),
                s["decisions"].get<int>());
  progress(buf + written);
  timeout_timer_->cancel();
  end_timer_->cancel();
  // Finishing: the final announcement is written and acknowledged (bounded: a dead peer stays
  // matched and never acknowledges until its participant lease ends).
  if (unpublished_ > 0) publish_new_records();  // the outcome too, before the writers are flushed
  // A restarted planner that ends within a lease of its start stays a lease and a half: a vehicle
  // takes it as its planner only once the previous run's liveliness is lost (dds::EndpointTable,
  // one holder per name) and would not hear the end of a run already gone.
  const double up_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  const double linger_s = incarnation_ > 1 && !stalled_ ? 1.5 * opt_.dds.liveliness_lease_s - up_s : 0.0;
  if (linger_s > 0.0) {
    dds::run_after(*end_timer_, dds::steady_duration(linger_s),
                   [this] { lifecycle_->finish(exit_code_, /*flush=*/true); });
    return;
  }
  lifecycle_->finish(exit_code_, /*flush=*/!stalled_);
}

// Statuses, requests and events count only from the team's own vehicles, by the participant
// that wrote them (docs/security.md); anything else is logged with its sender and dropped.
bool PlannerNode::from_member(const dds::Sender& from, const std::string& member_id, const char* topic) {
  const std::string role = role_of(member_id);
  if (!role.empty() && from.is(opt_.mission.team_id, member_id, role)) return true;
  const std::string why = "not from " + dds::member_name(opt_.mission.team_id, member_id) + ": sent by " + from.describe();
  json r = mission_log::rejected(topic, why);
  r["sender"] = from.participant;
  r["writer"] = from.guid;
  note(r);
  spdlog::warn("planner: rejected {}: {}", topic, why);
  return false;
}

void PlannerNode::handle(const msg::UavState& m, const dds::Sender& from) {
  if (!our_team(m.team_id(), "uav_state")) return;
  Pair* pair = pair_of(m.vehicle_id());
  if (!pair) {
    note(mission_log::rejected("uav_state", "unknown vehicle id \"" + m.vehicle_id() + "\""));
    spdlog::warn("planner: rejected UavState from unknown vehicle \"{}\"", m.vehicle_id());
    return;
  }
  if (!from_member(from, m.vehicle_id(), "uav_state")) return;
  MissionPlanner& planner = *pair->planner;
  if (m.request_id() == 0) {  // a phase change: log only
    planner.note(to_json(m));
    return;
  }
  const auto& sc = planner.world().scenario;
  const bool plausible = std::isfinite(m.sim_time_s()) && std::isfinite(m.energy_j()) &&
                         m.k() < static_cast<std::uint32_t>(sc.legs());
  if (plausible) {  // printed first: the decision (and its progress line) may follow at once
    char buf[240];
    std::snprintf(buf, sizeof buf, "[planner] t = %10.2f s %s tour node %2u/%d  state of charge %5.1f %%", m.sim_time_s(),
                  fleet() ? (" " + m.vehicle_id() + " ").c_str() : "", m.k(), sc.legs(),
                  100.0 * m.energy_j() / sc.uav.battery_j);
    progress(buf);
  }
  std::string why;
  try {
    why = planner.on_decision_point(to_decision_point(m));
  } catch (const Error& e) {
    why = e.what();
    planner.note(mission_log::rejected("uav_state", why));
  }
  if (!why.empty())
    spdlog::warn("planner: rejected UavState of {} (request {}, k {}): {}", m.vehicle_id(), m.request_id(), m.k(), why);
}

void PlannerNode::handle(const msg::UgvState& m, const dds::Sender& from) {
  if (!our_team(m.team_id(), "ugv_state")) return;
  if (!is_ugv(m.vehicle_id())) {
    note(mission_log::rejected("ugv_state", "unknown vehicle id \"" + m.vehicle_id() + "\""));
    spdlog::warn("planner: rejected UgvState from unknown vehicle \"{}\"", m.vehicle_id());
    return;
  }
  if (!from_member(from, m.vehicle_id(), "ugv_state")) return;
  // A fleet's UGV answers several UAVs: its answer names the UAV (and the decision point).
  Pair* pair = fleet() ? pair_of(m.uav_id()) : pairs_.front().get();
  if (!pair || pair->setup.mission.ugv_id != m.vehicle_id()) {
    note(mission_log::rejected("ugv_state", m.vehicle_id() + " answered for \"" + m.uav_id() +
                                                "\", not a UAV bound to it"));
    spdlog::warn("planner: rejected UgvState of {} for \"{}\": not a UAV bound to it", m.vehicle_id(), m.uav_id());
    return;
  }
  MissionPlanner& planner = *pair->planner;
  try {
    const UgvReport r = to_ugv_report(m, planner.world());
    planner.note(to_json(m));
    const std::string why = planner.on_ugv_state(r);
    if (!why.empty()) spdlog::warn("planner: rejected UgvState at t = {}: {}", m.sim_time_s(), why);
  } catch (const Error& e) {
    planner.note(mission_log::rejected("ugv_state", e.what()));
    spdlog::warn("planner: rejected UgvState: {}", e.what());
  }
}

void PlannerNode::handle(const msg::RendezvousStatus& m, const dds::Sender& from) {
  if (!our_team(m.team_id(), "rendezvous_status")) return;
  if (!is_uav(m.vehicle_id()) && !is_ugv(m.vehicle_id())) {
    note(mission_log::rejected("rendezvous_status", "unknown vehicle id \"" + m.vehicle_id() + "\""));
    return;
  }
  if (!from_member(from, m.vehicle_id(), "rendezvous_status")) return;
  Pair* pair = pair_of_plan(m.plan_id());
  if (!pair || (m.vehicle_id() != pair->setup.mission.uav_id && m.vehicle_id() != pair->setup.mission.ugv_id)) {
    note(mission_log::rejected("rendezvous_status",
                               "plan id " + std::to_string(m.plan_id()) + " was never issued by this mission" +
                                   (pair ? " to " + m.vehicle_id() : std::string())));
    spdlog::warn("planner: rejected RendezvousStatus for unknown plan {}", m.plan_id());
    return;
  }
  // A restarted vehicle may report a status again: logged once.
  if (!statuses_.insert({m.vehicle_id(), m.plan_id(), dds::to_string(m.status())}).second) return;
  pair->planner->note(to_json(m));
  char buf[200];
  std::snprintf(buf, sizeof buf, "[planner] t = %10.2f s  rendezvous %llu: %s %s", m.sim_time_s(),
                static_cast<unsigned long long>(m.plan_id()), m.vehicle_id().c_str(), dds::to_string(m.status()));
  progress(buf);
}

void PlannerNode::handle(const msg::RendezvousRequest& m, const dds::Sender& from) {
  if (!our_team(m.team_id(), "rendezvous_request")) return;
  Pair* pair = pair_of(m.vehicle_id());
  if (!pair) {
    note(mission_log::rejected("rendezvous_request", "unknown vehicle id \"" + m.vehicle_id() + "\""));
    return;
  }
  if (!from_member(from, m.vehicle_id(), "rendezvous_request")) return;
  const std::string why = pair->planner->on_rendezvous_request(
      static_cast<int>(std::min<std::uint32_t>(m.k(), 1000000u)), m.sim_time_s(), m.energy_j(), m.reason(), from.describe());
  if (!why.empty()) spdlog::warn("planner: rejected RendezvousRequest: {}", why);
}

// A vehicle (re)joined: from its checkpoint, or without one (docs/distributed.md, "A vehicle
// without its state"). Without one it asks for the planner's copy (its "request_id") and waits
// for the answer: the copy when the planner holds one (the vehicle resumes from it as from its
// own), none when the vehicle has no past in this mission (a fresh start). A vehicle that has a
// past the planner holds no copy of (the planner restarted and the vehicle lost its disk before
// its latched copy came again) cannot carry on a mission under way: it would start over from
// the mission's start (the UAV at tour node 0 with a full battery, the UGV at its depot without
// its detours), so from the second decision on the mission ends now, naming it, instead of
// waiting for --timeout. Not logged when it resumed or starts fresh (every start says it).
void PlannerNode::vehicle_joined(const msg::MissionEvent& m) {
  bool resumed = true;
  std::uint64_t request_id = 0;
  try {
    const json payload = nlohmann::json::parse(m.json_payload());
    resumed = payload.at("resumed").get<bool>();
    if (!resumed) request_id = payload.at("request_id").get<std::uint64_t>();
  } catch (const std::exception&) {
    note(mission_log::rejected(
        "mission_event", "a \"joined\" event without a boolean \"resumed\" (and, when false, a \"request_id\")"));
    return;
  }
  if (resumed) return;
  const auto copy = copies_.find(m.source_id());
  // Its past: the decisions of its own mission (a UAV's), or of every UAV it serves (a UGV's).
  int decisions = 0;
  bool under_way = false;
  for (const auto& p : pairs_)
    if (p->setup.mission.uav_id == m.source_id() || p->setup.mission.ugv_id == m.source_id()) {
      decisions += p->planner->decisions();
      under_way = under_way || !p->planner->finished();
    }
  const bool lost = copy == copies_.end() && under_way && decisions >= 2;
  if (lost) {
    if (state_lost_) return;  // asked again
    note(mission_log::vehicle_event(m.source_id(), m.kind(), m.sim_time_s(), m.text()));
    state_lost_ = "state_lost: " + m.source_id() + " rejoined without its checkpoint after " + std::to_string(decisions) +
                  " decisions, and this planner holds no copy of it: it cannot carry on the mission";
    if (running_) return end_state_lost();
    // A restarted planner ends it once every peer is back to hear the end (on_active), at the
    // latest after --recovery-timeout.
    progress("[planner] " + m.source_id() + " has lost its state: ending the mission once the UAV and UGV agents are back");
    dds::run_after(*end_timer_, dds::steady_duration(opt_.bounds.recovery_timeout_s), [this] { end_state_lost(); });
    return;
  }
  const bool first_ask = answered_.insert({m.source_id(), request_id}).second;  // asked again: answered again, logged once
  if (copy != copies_.end() && first_ask) {
    note(mission_log::vehicle_event(
        m.source_id(), "checkpoint_restored", m.sim_time_s(),
        "rejoined without its checkpoint: sent the planner's copy (" + std::to_string(copy->second.size()) + " bytes)"));
    progress("[planner] " + m.source_id() + " rejoined without its checkpoint: sent it the planner's copy");
  }
  const std::optional<std::string> answer =
      copy == copies_.end() ? std::nullopt : std::optional<std::string>(copy->second);
  if (!restore_writer_->write(restore_msg(opt_.mission, m.source_id(), ++seq_, request_id, answer)))
    spdlog::error("planner: CheckpointRestore for {} not written", m.source_id());
}

void PlannerNode::end_state_lost() {
  if (!state_lost_ || all_finished()) return;
  spdlog::error("planner: {}", *state_lost_);
  abort_all("aborted", *state_lost_);
}

// A vehicle's checkpoint copy: kept (the latest per vehicle, this mission's only), not logged.
void PlannerNode::handle(const msg::CheckpointCopy& m, const dds::Sender& from) {
  if (!our_team(m.team_id(), "checkpoint_copy")) return;
  if (!is_uav(m.vehicle_id()) && !is_ugv(m.vehicle_id())) {
    note(mission_log::rejected("checkpoint_copy", "unknown vehicle id \"" + m.vehicle_id() + "\""));
    return;
  }
  if (!from_member(from, m.vehicle_id(), "checkpoint_copy")) return;
  if (m.mission_id() != mission_id_) return;  // a copy of an earlier mission (latched): not this one's past
  copies_[m.vehicle_id()] = m.record_json();
}

void PlannerNode::handle(const msg::MissionEvent& m, const dds::Sender& from) {
  if (m.source_id() == opt_.mission.planner_id) return;  // our own events
  if (!our_team(m.team_id(), "mission_event")) return;
  if (!is_uav(m.source_id()) && !is_ugv(m.source_id())) {
    note(mission_log::rejected("mission_event", "unknown source id \"" + m.source_id() + "\""));
    return;
  }
  if (!from_member(from, m.source_id(), "mission_event")) return;
  if (Pair* pair = pair_of(m.source_id()); pair && m.kind() == "outcome") {
    try {
      const std::string why = pair->planner->on_uav_outcome(to_uav_outcome(m));
      if (!why.empty()) spdlog::warn("planner: rejected the outcome of {}: {}", m.source_id(), why);
    } catch (const Error& e) {
      pair->planner->note(mission_log::rejected("mission_event", e.what()));
    }
    return;
  }
  if (m.kind() == "joined") return vehicle_joined(m);
  note(mission_log::vehicle_event(m.source_id(), m.kind(), m.sim_time_s(), m.text()));
  // A vehicle that cannot write its checkpoint cannot resume after a crash: the mission ends now
  // (not at the global timeout), its outcome naming the vehicle and the file.
  if (m.kind() == "storage_failed" && !all_finished()) {
    spdlog::error("planner: {} cannot write its checkpoint ({}): ending the mission as aborted", m.source_id(), m.text());
    abort_all("aborted", "storage: " + m.source_id() + ": " + m.text());
  }
}

}  // namespace rdv::planner_node
