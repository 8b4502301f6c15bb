#include "rdv/dds/lifecycle.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <fastdds/dds/publisher/DataWriter.hpp>

namespace rdv::dds {

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;

const char* to_string(NodeState s) {
  switch (s) {
    case NodeState::kConfigure: return "configure";
    case NodeState::kWaitPeers: return "wait_for_peers";
    case NodeState::kActive: return "active";
    case NodeState::kFinishing: return "finishing";
    case NodeState::kDone: return "done";
  }
  return "unknown";
}

// ---------------------------------------------------------------- EndpointTable

EndpointTable::EndpointTable(asio::io_context& io, Participant& participant) : io_(io), participant_(participant) {}

EndpointTable::~EndpointTable() {
  stop_heartbeat();
  // Readers and writers in reverse order of creation, all before the participant.
  while (!endpoints_.empty()) endpoints_.pop_back();
}

std::size_t EndpointTable::add(const EndpointSpec& spec) {
  specs_.push_back(spec);
  matched_.emplace_back();
  alive_.emplace_back();
  matched_hooks_.emplace_back();
  return specs_.size() - 1;
}

std::optional<QosProfile> EndpointTable::qos_of(const EndpointSpec& spec) const {
  QosProfile p = qos_for(spec.qos, participant_.settings());
  if (spec.manual_liveliness) p = with_manual_liveliness(p);
  return p;
}

void EndpointTable::set_peers(std::vector<Peer> peers) {
  peers_ = std::move(peers);
  examine_joins();
  examine_liveliness();
}

std::string Sender::describe() const {
  std::string notes = "writer " + guid;
  if (secure) notes += certified_role.empty() ? "; authenticated as no role" : "; authenticated as " + certified_role;
  if (claimant) notes += "; the name is held by another participant";
  if (participant.empty()) return "unknown participant (" + notes + ")";
  return "participant \"" + participant + "\" (" + notes + ")";
}

Sender EndpointTable::sender_of(const EndpointGuid& writer) const {
  Sender s;
  const ParticipantPrefix p = participant_of(writer);
  s.writer = writer;
  s.prefix = p;
  s.participant = participant_.directory().name_of(p).value_or("");
  s.role = role_of(p);
  s.secure = participant_.secure();
  if (s.secure) s.certified_role = participant_.certified_role(p);
  // A claimant: a second participant of a one-holder peer's name (one certified for that role,
  // under security; the others are simply not that peer, and their samples are rejected).
  if (!s.participant.empty()) {
    const std::string held = held_role(s.participant);
    s.claimant = !held.empty() && certified_for(p, held) && !holds(p, s.participant);
  }
  static const char* kHex = "0123456789abcdef";
  for (std::size_t i = 0; i < writer.size(); ++i) {
    if (i == 12) s.guid += '.';
    s.guid += kHex[writer[i] >> 4];
    s.guid += kHex[writer[i] & 15];
  }
  return s;
}

std::string EndpointTable::role_of(const ParticipantPrefix& p) const {
  const auto name = participant_.directory().name_of(p);
  if (!name) return {};
  for (const Peer& peer : peers_) {
    if (peer.participant != *name) continue;
    // Under DDS-Security the name must be the certificate's: a valid identity of another role
    // (a compromised UGV naming itself "uav1@t1") is not that peer.
    if (!certified_for(p, peer.role)) {
      if (refused_logged_.insert(p).second)
        spdlog::warn("dds: participant \"{}\" is not authenticated as {} (its certificate is {}'s): refused", *name,
                     peer.role, participant_.certified_role(p).empty() ? "no role" : participant_.certified_role(p));
      return {};
    }
    if (!held_role(*name).empty() && !holds(p, *name)) return {};
    return peer.role;
  }
  return {};
}

std::string EndpointTable::kind_of(const std::string& role) const {
  for (const Peer& peer : peers_)
    if (peer.role == role) return peer.kind.empty() ? peer.role : peer.kind;
  return role;
}

std::string EndpointTable::held_role(const std::string& name) const {
  for (const Peer& peer : peers_) {
    if (peer.participant != name || !peer.one_holder) continue;
    for (const auto& s : specs_)
      if (s.watch == kind_of(peer.role)) return peer.role;
  }
  return {};
}

bool EndpointTable::certified_for(const ParticipantPrefix& p, const std::string& role) const {
  return !participant_.secure() || participant_.certified_role(p) == role;
}

bool EndpointTable::holds(const ParticipantPrefix& p, const std::string& name) const {
  const std::string role = held_role(name);
  if (!certified_for(p, role)) return false;
  auto it = holders_.find(name);
  if (it == holders_.end()) {
    // Nobody holds it yet: the first participant of that name that matched us.
    ParticipantPrefix first = p;
    for (const ParticipantPrefix& q : seen_order_)
      if (participant_.directory().name_of(q) == name && certified_for(q, role)) {
        first = q;
        break;
      }
    it = holders_.emplace(name, first).first;
  }
  if (it->second == p) return true;
  if (refused_logged_.insert(p).second)
    spdlog::warn("dds: a second participant claims the name \"{}\": refused while the one holding it is alive "
                 "(its samples are held)",
                 name);
  return false;
}

void EndpointTable::hold_name(const Sender& from) {
  if (!from.participant.empty() && !holders_.count(from.participant)) holders_.emplace(from.participant, from.prefix);
}

bool EndpointTable::prefix_alive(const ParticipantPrefix& p) const {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    if (specs_[i].watch.empty()) continue;
    for (const EndpointGuid& g : alive_[i])
      if (participant_of(g) == p) return true;
  }
  return false;
}

void EndpointTable::hold(const Sender& s, std::function<void()> deliver) {
  constexpr std::size_t kMaxHeld = 256;  // a claimant that never comes to hold the name costs this much
  auto& q = held_[s.prefix];
  if (q.size() >= kMaxHeld) q.erase(q.begin());
  q.push_back(std::move(deliver));
  examine_holders();  // the holder may be gone already
}

void EndpointTable::examine_holders() {
  bool promoted = false;
  for (auto& [name, holder] : holders_) {
    if (prefix_alive(holder)) continue;
    // The holder is not alive: the first claimant of that name (in the order they matched) that
    // is alive takes the name over, and what it sent meanwhile is handed over in order.
    for (const ParticipantPrefix& c : seen_order_) {
      if (c == holder || participant_.directory().name_of(c) != name || !prefix_alive(c) ||
          !certified_for(c, held_role(name)))
        continue;
      holder = c;
      spdlog::info("dds: \"{}\" is now held by another participant (the previous one's liveliness was lost)", name);
      refused_logged_.erase(c);
      auto it = held_.find(c);
      if (it != held_.end()) {
        auto q = std::move(it->second);
        held_.erase(it);
        for (auto& deliver : q) boost::asio::post(io_, std::move(deliver));
      }
      promoted = true;
      break;
    }
  }
  if (promoted) examine_joins();  // the new holder is the peer now: it joins
}

void EndpointTable::post_matched(std::size_t id, const EndpointGuid& g, bool matched) {
  asio::post(io_, [this, id, g, matched] {
    if (matched) {
      matched_[id].insert(g);
      if (seen_.insert(participant_of(g)).second) seen_order_.push_back(participant_of(g));
    } else {
      matched_[id].erase(g);
      // A writer no longer matched (its participant gone or dropped) is not alive, whether or not
      // its liveliness was reported lost first. (At 16 fleet teams in bench_discovery, load ~100,
      // agents whose planner was gone waited for good without a "planner lost": the suspected
      // cause, a participant dropped without a liveliness report, is not reproduced by a test.)
      if (alive_[id].erase(g) > 0) {
        examine_holders();
        examine_liveliness();
      }
    }
    examine_joins();
    if (matched && matched_hooks_[id]) matched_hooks_[id](g);
  });
}

void EndpointTable::post_liveliness(std::size_t id, const LivelinessChange& c) {
  asio::post(io_, [this, id, c] {
    if (c.alive_count_change > 0) alive_[id].insert(c.writer);
    if (c.alive_count_change < 0) alive_[id].erase(c.writer);
    examine_holders();
    examine_liveliness();
  });
}

void EndpointTable::examine_joins() {
  for (const ParticipantPrefix& p : seen_) {
    if (joined_.count(p)) continue;
    const std::string role = role_of(p);
    if (role.empty()) continue;  // not (yet) known as one of our peers
    // Joined once every endpoint that must reach this role has matched this participant's
    // endpoint: only then does what we send it arrive.
    bool complete = true;
    for (std::size_t i = 0; i < specs_.size() && complete; ++i) {
      const auto& reach = specs_[i].reach;
      if (std::find(reach.begin(), reach.end(), kind_of(role)) == reach.end()) continue;
      bool found = false;
      for (const EndpointGuid& g : matched_[i])
        if (participant_of(g) == p) {
          found = true;
          break;
        }
      complete = found;
    }
    if (!complete) continue;
    joined_.insert(p);
    spdlog::info("dds: peer {} joined", role);
    if (on_peer_joined) on_peer_joined(role);
  }
}

bool EndpointTable::alive(const std::string& role) const {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    if (specs_[i].watch != kind_of(role)) continue;
    for (const EndpointGuid& g : alive_[i])
      if (role_of(participant_of(g)) == role) return true;
  }
  return false;
}

void EndpointTable::examine_liveliness() {
  // Every peer of a watched kind, each by its role (a kind no peer has yet: the kind itself, as
  // before the peers are set).
  std::set<std::string> watched;
  for (const auto& s : specs_) {
    if (s.watch.empty()) continue;
    bool any = false;
    for (const Peer& peer : peers_)
      if (kind_of(peer.role) == s.watch) {
        watched.insert(peer.role);
        any = true;
      }
    if (!any) watched.insert(s.watch);
  }
  for (const std::string& role : watched) {
    const bool now = alive(role);
    auto it = reported_alive_.find(role);
    if (it != reported_alive_.end() && it->second == now) continue;
    if (it == reported_alive_.end() && !now) continue;  // never seen alive: nothing to report
    reported_alive_[role] = now;
    if (on_peer_liveliness) on_peer_liveliness(role, now);
  }
}

std::vector<std::string> EndpointTable::missing() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    for (const std::string& kind : specs_[i].reach) {
      // Every peer of that kind (none set yet: the kind itself, which no participant matches).
      std::vector<std::string> roles;
      for (const Peer& peer : peers_)
        if (kind_of(peer.role) == kind) roles.push_back(peer.role);
      if (roles.empty()) roles.push_back(kind);
      for (const std::string& role : roles) {
        bool found = false;
        for (const EndpointGuid& g : matched_[i])
          if (role_of(participant_of(g)) == role) {
            found = true;
            break;
          }
        if (!found) out.push_back("endpoint " + std::to_string(i) + " -> " + role);
      }
    }
  }
  return out;
}

void EndpointTable::start_heartbeat(double lease_s) {
  if (!heartbeat_) heartbeat_ = std::make_unique<asio::steady_timer>(io_);
  beat_period_ = steady_duration(lease_s / 4.0);
  beating_ = true;
  beat();
}

void EndpointTable::stop_heartbeat() {
  beating_ = false;
  if (heartbeat_) heartbeat_->cancel();
}

void EndpointTable::beat() {
  if (!beating_) return;
  for (auto* w : manual_writers_) w->assert_liveliness();
  run_after(*heartbeat_, beat_period_, [this] { beat(); });
}

void EndpointTable::flush(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (auto& f : flushers_) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) break;
    f(left);
  }
}

// ---------------------------------------------------------------- SteadyTime

namespace {

class SteadyAlarm final : public TimeSource::Alarm {
 public:
  explicit SteadyAlarm(asio::io_context& io) : timer_(io) {}
  void set(TimeSource::Clock::duration delay, std::function<void()> fn) override {
    run_after(timer_, delay, std::move(fn));
  }
  void cancel() override { timer_.cancel(); }

 private:
  asio::steady_timer timer_;
};

}  // namespace

std::unique_ptr<TimeSource::Alarm> SteadyTime::alarm() { return std::make_unique<SteadyAlarm>(io_); }

void SteadyTime::exit_within(Clock::duration bound, int code) {
  // The outcome is written; what is left is the teardown of DDS entities, which has blocked for
  // seconds once with the peers gone (a CI run, integration.StoppedPastTheRecoveryTimeout): the
  // process ends with its status within the bound whether or not it returns.
  std::thread([code, bound] {
    std::this_thread::sleep_for(bound);
    spdlog::default_logger()->flush();
    std::fflush(nullptr);
    std::_Exit(code);
  }).detach();
}

// ---------------------------------------------------------------- Lifecycle

Lifecycle::Lifecycle(asio::io_context& io, std::string tag, LifecycleBounds bounds, double lease_s,
                     PeerEndpoints& table, Hooks hooks, TimeSource* time)
    : io_(io),
      tag_(std::move(tag)),
      bounds_(bounds),
      lease_s_(lease_s),
      table_(table),
      hooks_(std::move(hooks)),
      own_time_(time ? nullptr : std::make_unique<SteadyTime>(io)),
      time_(time ? *time : *own_time_),
      t0_(time_.now()),
      ready_alarm_(time_.alarm()),
      peer_wait_alarm_(time_.alarm()),
      watchdog_alarm_(time_.alarm()) {
  table_.on_peer_liveliness = [this](const std::string& role, bool alive) { peer_liveliness(role, alive); };
}

double Lifecycle::wall_s() const { return std::chrono::duration<double>(time_.now() - t0_).count(); }

int Lifecycle::run() {
  if (state_ == NodeState::kDone) return exit_code_;  // finished while configuring
  state_ = NodeState::kWaitPeers;
  spdlog::debug("{}: {}", tag_, to_string(state_));
  table_.start_heartbeat(lease_s_);
  peer_wait_alarm_->set(steady_duration(bounds_.peer_wait_s), [this] {
    if (state_ != NodeState::kWaitPeers) return;
    std::string what;
    for (const auto& m : table_.missing()) what += (what.empty() ? "" : ", ") + m;
    if (hooks_.ready && !hooks_.ready()) what += std::string(what.empty() ? "" : ", ") + "mission not ready";
    spdlog::error("{}: peers not there within {} {} s ({})", tag_, bounds_.peer_wait_option, bounds_.peer_wait_s, what);
    if (hooks_.on_peer_wait_expired) hooks_.on_peer_wait_expired(what);
    finish(kExitPlannerLost);  // no-op if the hook finished already
  });
  last_tick_ = time_.now();
  watchdog();
  check_ready();
  if (state_ != NodeState::kDone) time_.run();
  return exit_code_;
}

void Lifecycle::poke() {
  if (state_ == NodeState::kWaitPeers) check_ready();
}

void Lifecycle::check_ready() {
  if (state_ != NodeState::kWaitPeers) return;
  if (table_.reaches_all() && (!hooks_.ready || hooks_.ready())) {
    state_ = NodeState::kActive;
    peer_wait_alarm_->cancel();
    spdlog::debug("{}: {}", tag_, to_string(state_));
    if (hooks_.on_active) hooks_.on_active();
    return;
  }
  ready_alarm_->set(std::chrono::milliseconds(10), [this] { check_ready(); });
}

void Lifecycle::peer_liveliness(const std::string& role, bool alive) {
  if (state_ != NodeState::kActive) return;
  if (!alive) {
    if (lost_.count(role)) return;
    Lost& l = lost_[role];
    l.since = time_.now();
    l.alarm = time_.alarm();
    spdlog::warn("{}: peer {} lost (liveliness); waiting up to --recovery-timeout {} s", tag_, role,
                 bounds_.recovery_timeout_s);
    if (hooks_.on_peer_lost) hooks_.on_peer_lost(role);
    auto expire = [this, role] {
      auto it = lost_.find(role);
      if (it == lost_.end() || state_ != NodeState::kActive) return;
      const double down = std::chrono::duration<double>(time_.now() - it->second.since).count();
      spdlog::error("{}: peer {} not back within --recovery-timeout {} s", tag_, role, bounds_.recovery_timeout_s);
      if (hooks_.on_recovery_expired) hooks_.on_recovery_expired(role, down);
      finish(kExitPlannerLost, false);  // no-op if the hook finished already
    };
    if (bounds_.recovery_timeout_s <= 0.0) {
      asio::post(io_, expire);
    } else {
      l.alarm->set(steady_duration(bounds_.recovery_timeout_s), expire);
    }
    return;
  }
  auto it = lost_.find(role);
  if (it == lost_.end()) return;
  const double down = std::chrono::duration<double>(time_.now() - it->second.since).count();
  it->second.alarm->cancel();
  lost_.erase(it);
  spdlog::warn("{}: peer {} back after {:.3f} s", tag_, role, down);
  if (hooks_.on_peer_back) hooks_.on_peer_back(role, down);
}

void Lifecycle::watchdog() {
  if (state_ == NodeState::kDone) return;
  const auto now = time_.now();
  const double gap = std::chrono::duration<double>(now - last_tick_).count();
  last_tick_ = now;
  // The watchdog ticks every lease / 4 on this io_context (the thread that also asserts our
  // liveliness): a gap longer than the lease means this process itself did not run.
  if (gap > lease_s_ && hooks_.on_own_stall) {
    spdlog::warn("{}: this process did not run for {:.3f} s", tag_, gap);
    hooks_.on_own_stall(gap);
  }
  watchdog_alarm_->set(steady_duration(lease_s_ / 4.0), [this] { watchdog(); });
}

void Lifecycle::finish(int code, bool flush) {
  if (state_ == NodeState::kFinishing || state_ == NodeState::kDone) return;
  exit_code_ = code;
  state_ = NodeState::kFinishing;
  spdlog::debug("{}: {}", tag_, to_string(state_));
  ready_alarm_->cancel();
  peer_wait_alarm_->cancel();
  for (auto& [role, l] : lost_) l.alarm->cancel();
  if (hooks_.on_finishing) hooks_.on_finishing();
  if (flush)
    table_.flush(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(bounds_.finish_wait_s)));
  table_.stop_heartbeat();
  watchdog_alarm_->cancel();
  state_ = NodeState::kDone;
  io_.stop();
  time_.exit_within(steady_duration(bounds_.teardown_s), code);
}

}  // namespace rdv::dds
