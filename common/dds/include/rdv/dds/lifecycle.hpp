#pragma once

// The node lifecycle the three processes share (docs/distributed.md, "Lifecycle and recovery"):
//
//   configure -> wait for peers -> active -> finishing -> done
//
// and the endpoint table a node declares its topics in (topic type, QoS, handler, the peers an
// endpoint must reach, the peer whose liveliness a reader judges). Peers are the members of
// the node's own team, identified by participant name (member_name(team, id)): endpoints of
// any other participant (another team, a foreign tool) never count for matching, joining or
// liveliness. Every wait is bounded by a LifecycleBounds field (a named option with a default).
// Everything here runs on the node's io_context thread; DDS callbacks only post onto it.

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>

#include "rdv/dds/node_support.hpp"
#include "rdv/dds/participant.hpp"
#include "rdv/dds/qos.hpp"
#include "rdv/dds/reader.hpp"
#include "rdv/dds/writer.hpp"

namespace rdv::dds {

/// Every wait of the lifecycle, in seconds of wall time.
struct LifecycleBounds {
  double peer_wait_s = 60.0;         ///< wait for peers: the named peers' endpoints matched (--peer-wait / --planner-wait)
  double recovery_timeout_s = 30.0;  ///< active: a lost peer must be back within this (--recovery-timeout; 0: end at once)
  double finish_wait_s = 2.0;        ///< finishing: writers' acknowledgments awaited at most this long
  /// done: the process exits with its status at most this long after finish() even when the
  /// middleware's teardown (participant deletion) blocks; its logs and summary are written by
  /// then. A Lifecycle is its process's (the node processes' main loop), not a library object.
  double teardown_s = 2.0;
  /// The option that sets peer_wait_s, for the line that says it expired.
  std::string peer_wait_option = "--peer-wait";
};

enum class NodeState { kConfigure, kWaitPeers, kActive, kFinishing, kDone };
const char* to_string(NodeState s);

/// One member of the node's team: its role ("planner", "uav", "ugv"; a fleet's vehicles by their
/// ids, "uav2", as their certificates name them) and participant name.
struct Peer {
  std::string role;
  std::string participant;
  /// Its name is held by one participant at a time (EndpointTable, "One holder per name"): set
  /// for the planner a vehicle obeys. Without it any participant of that name is the peer (a
  /// foreign UAV bridge beside the UAV agent, docs/interop.md).
  bool one_holder = false;
  /// What it is ("planner", "uav", "ugv"): the endpoints' `reach` and `watch` name kinds, and
  /// every peer of a kind counts (a fleet's planner reaches and watches each of its UAVs).
  /// Empty: its role.
  std::string kind;
};

/// The writer of a sample, as the node's team sees it.
struct Sender {
  std::string role;         ///< "planner", "uav", "ugv"; empty: not a member of this node's team
  std::string participant;  ///< its participant name; empty if unknown
  std::string guid;         ///< the writer's GUID, hex (for the logs)
  EndpointGuid writer{};       ///< the writer (EndpointTable::sender_of(writer) judges it again)
  ParticipantPrefix prefix{};  ///< the writer's participant
  /// Another participant of the same name holds it (EndpointTable, "One holder per name"): this
  /// one is refused while that one lives.
  bool claimant = false;
  bool secure = false;         ///< DDS-Security is on: certified_role says who this is
  std::string certified_role;  ///< with security: the role whose certificate it authenticated with
  /// "participant \"planner@t1\" (writer 0f12…)" or "unknown participant (writer 0f12…)", with
  /// "; authenticated as uav" under security and "; the name is held by another participant"
  /// for a claimant.
  std::string describe() const;
  /// Whether the sample comes from member `member_id` of team `team_id` in role `role` (docs/
  /// security.md): its participant name, the participant holding that name, and under
  /// DDS-Security authenticated with that role's certificate.
  bool is(const std::string& team_id, const std::string& member_id, const std::string& role) const {
    return !participant.empty() && participant == member_name(team_id, member_id) && !claimant &&
           (!secure || certified_role == role);
  }
};

/// How an endpoint of the table is declared.
struct EndpointSpec {
  QosKind qos = QosKind::kEvent;     ///< qos_for(kind)
  bool manual_liveliness = false;    ///< MANUAL_BY_TOPIC (see with_manual_liveliness); writers are asserted by the heartbeat
  std::vector<std::string> reach;    ///< peer kinds whose matching endpoint (each peer's) must be matched before the node is active
  std::string watch;                 ///< readers: the peer kind whose liveliness this topic judges, each peer's by its writers (empty: none)
};

/// Where a Lifecycle's time comes from: the clock its bounds are measured on, one-shot alarms on
/// its io_context, the loop that runs that io_context, and the teardown bound. A process runs on
/// SteadyTime; a test on a manual clock it moves itself (tests/unit/dds/manual_time.hpp), so that
/// every bound is checked to the nanosecond without being waited for.
class TimeSource {
 public:
  using Clock = std::chrono::steady_clock;
  /// A one-shot alarm: set() replaces what was set before; after cancel() or destruction it does
  /// not fire. `fn` runs on the io_context's thread.
  class Alarm {
   public:
    virtual ~Alarm() = default;
    virtual void set(Clock::duration delay, std::function<void()> fn) = 0;
    virtual void cancel() = 0;
  };
  virtual ~TimeSource() = default;
  virtual Clock::time_point now() const = 0;
  virtual std::unique_ptr<Alarm> alarm() = 0;
  /// Runs the io_context (its handlers and the alarms) until it is stopped.
  virtual void run() = 0;
  /// From now on the process ends with status `code` within `bound`, whatever its main thread
  /// then does (the teardown of DDS entities may block).
  virtual void exit_within(Clock::duration bound, int code) = 0;
};

/// The process's time: std::chrono::steady_clock, Asio steady timers on `io`, `io.run()`, and
/// a detached thread that ends the process with std::_Exit (after flushing its output).
class SteadyTime final : public TimeSource {
 public:
  explicit SteadyTime(boost::asio::io_context& io) : io_(io) {}
  Clock::time_point now() const override { return Clock::now(); }
  std::unique_ptr<Alarm> alarm() override;
  void run() override { io_.run(); }
  void exit_within(Clock::duration bound, int code) override;

 private:
  boost::asio::io_context& io_;
};

/// A node's endpoints as its Lifecycle sees them (EndpointTable; a test's fake): what is still
/// missing before the node may be active, its watched peers' liveliness, the heartbeat of its
/// own liveliness and the final flush.
class PeerEndpoints {
 public:
  virtual ~PeerEndpoints() = default;
  /// What is still missing, e.g. "endpoint 2 -> ugv" (for logs); empty once every endpoint has
  /// matched an endpoint of every role in its `reach`.
  virtual std::vector<std::string> missing() const = 0;
  bool reaches_all() const { return missing().empty(); }
  virtual void start_heartbeat(double lease_s) = 0;
  virtual void stop_heartbeat() = 0;
  /// Waits (bounded) until every matched reader acknowledged what the writers wrote.
  virtual void flush(std::chrono::milliseconds timeout) = 0;
  /// A watched role's liveliness changed (alive: an alive writer of it exists).
  std::function<void(const std::string& role, bool alive)> on_peer_liveliness;
};

/// The endpoints of a node and what the team's peers look like through them.
class EndpointTable final : public PeerEndpoints {
 public:
  EndpointTable(boost::asio::io_context& io, Participant& participant);
  ~EndpointTable();
  EndpointTable(const EndpointTable&) = delete;
  EndpointTable& operator=(const EndpointTable&) = delete;

  /// The team members this node works with. May be called again (e.g. once the announcement
  /// names them); peers already matched are re-examined.
  void set_peers(std::vector<Peer> peers);

  /// A writer; `on_matched` (if any) is called on the io_context each time a remote reader
  /// matches it (e.g. the planner re-sends its mission-log journal to a reader that joined).
  template <class T>
  Writer<T>& writer(EndpointSpec spec, std::function<void(const EndpointGuid& reader)> on_matched = {}) {
    const std::size_t id = add(spec);
    matched_hooks_[id] = std::move(on_matched);
    WriterOptions o;
    o.qos = qos_of(spec);
    o.on_matched = [this, id](const EndpointGuid& g, bool m) { post_matched(id, g, m); };
    auto w = std::make_shared<Writer<T>>(participant_, std::move(o));
    if (spec.manual_liveliness) manual_writers_.push_back(&w->native());
    flushers_.push_back([w](std::chrono::milliseconds t) { w->wait_for_acknowledgments(t); });
    Writer<T>& ref = *w;
    endpoints_.push_back(std::move(w));
    return ref;
  }

  /// A reader whose samples are posted onto the io_context and handed to `handler` there.
  template <class T>
  void reader(EndpointSpec spec, std::function<void(const T&)> handler) {
    reader<T>(std::move(spec), std::function<void(const T&, const Sender&)>(
                                   [handler = std::move(handler)](const T& m, const Sender&) { handler(m); }));
  }
  /// The same, with who wrote each sample (resolved on the io_context when it is handled). A
  /// sample of a claimant (Sender::claimant) is held, not handed over: it is handed over, in
  /// order, if the claimant comes to hold the name (the holder's liveliness lost), and dropped
  /// otherwise (see "One holder per name" below).
  template <class T>
  void reader(EndpointSpec spec, std::function<void(const T&, const Sender&)> handler) {
    const std::size_t id = add(spec);
    ReaderOptions o;
    o.qos = qos_of(spec);
    o.on_matched = [this, id](const EndpointGuid& g, bool m) { post_matched(id, g, m); };
    if (!spec.watch.empty())
      o.on_liveliness = [this, id](const LivelinessChange& c) { post_liveliness(id, c); };
    auto r = std::make_shared<Reader<T>>(
        participant_,
        typename Reader<T>::SampleFromCallback(
            [this, handler = std::move(handler)](const T& m, const EndpointGuid& writer) {
              boost::asio::post(io_, [this, handler, m, writer] {
                const Sender s = sender_of(writer);
                if (s.claimant)
                  hold(s, [this, handler, m, writer] { handler(m, sender_of(writer)); });
                else
                  handler(m, s);
              });
            }),
        std::move(o));
    endpoints_.push_back(std::move(r));
  }

  /// Who wrote a sample: its role in this node's team (empty: not one of the team's members)
  /// and its participant name (empty: not discovered, e.g. already gone).
  Sender sender_of(const EndpointGuid& writer) const;

  // One holder per name (docs/security.md, "One holder per name"). A participant name is only a
  // claim without DDS-Security, so the name of a watched peer marked one_holder (the planner, for
  // a vehicle) is held by one participant: the first that matched (or the one whose announcement
  // the vehicle accepted: hold_name()). Another participant of that
  // name is a claimant: it is not the peer (no role, not counted alive, not joined) and its
  // samples are held. It comes to hold the name only once the holder's liveliness is lost
  // while its own is alive (a restarted planner after the lease), and its held samples are then
  // handed over in order; a claimant while the holder lives is refused, logged once.
  /// The participant of `from` holds `from.participant`'s name from now on (if nobody does).
  void hold_name(const Sender& from);

  std::vector<std::string> missing() const override;
  /// A watched peer (by its role) has an alive writer now.
  bool alive(const std::string& role) const;

  /// A participant incarnation of `role` matched one of our endpoints for the first time
  /// (a peer started or restarted): nodes re-send what the mission waits on.
  std::function<void(const std::string& role)> on_peer_joined;

  void start_heartbeat(double lease_s) override;
  void stop_heartbeat() override;
  void flush(std::chrono::milliseconds timeout) override;

 private:
  std::size_t add(const EndpointSpec& spec);
  std::optional<QosProfile> qos_of(const EndpointSpec& spec) const;
  void post_matched(std::size_t id, const EndpointGuid& g, bool matched);
  void post_liveliness(std::size_t id, const LivelinessChange& c);
  std::string role_of(const ParticipantPrefix& p) const;
  /// The kind of the peer of role `role` (its role if it has none, or is no peer's).
  std::string kind_of(const std::string& role) const;
  /// The role of the watched one_holder peer named `name`; empty if `name` is no such peer's.
  std::string held_role(const std::string& name) const;
  /// Whether `p` holds `name` (deciding the holder if none does yet).
  bool holds(const ParticipantPrefix& p, const std::string& name) const;
  bool prefix_alive(const ParticipantPrefix& p) const;
  /// Without security: true; with it: `p` authenticated with `role`'s certificate.
  bool certified_for(const ParticipantPrefix& p, const std::string& role) const;
  void hold(const Sender& s, std::function<void()> deliver);
  void examine_holders();
  void examine_joins();
  void examine_liveliness();
  void beat();

  boost::asio::io_context& io_;
  Participant& participant_;
  std::vector<Peer> peers_;
  std::vector<EndpointSpec> specs_;
  std::vector<std::function<void(const EndpointGuid&)>> matched_hooks_;  ///< per endpoint (writer(..., on_matched))
  std::vector<std::set<EndpointGuid>> matched_;  ///< per endpoint: remote endpoints matched
  std::vector<std::set<EndpointGuid>> alive_;    ///< per watched reader: remote writers alive
  std::set<ParticipantPrefix> seen_;             ///< participants that matched us at least once
  std::vector<ParticipantPrefix> seen_order_;    ///< the same, in the order they first matched
  mutable std::map<std::string, ParticipantPrefix> holders_;  ///< watched peer names -> holder
  mutable std::set<ParticipantPrefix> refused_logged_;        ///< claimants and miscertified, logged
  std::map<ParticipantPrefix, std::vector<std::function<void()>>> held_;  ///< claimants' samples
  std::set<ParticipantPrefix> joined_;           ///< of those, the peers already reported as joined
  std::map<std::string, bool> reported_alive_;
  std::vector<eprosima::fastdds::dds::DataWriter*> manual_writers_;
  std::vector<std::function<void(std::chrono::milliseconds)>> flushers_;
  std::unique_ptr<boost::asio::steady_timer> heartbeat_;
  std::chrono::steady_clock::duration beat_period_{};
  bool beating_ = false;
  std::vector<std::shared_ptr<void>> endpoints_;  ///< Writers/Readers; destroyed before the participant
};

/// The lifecycle of one node over its endpoints. The node supplies hooks; the lifecycle owns the
/// states, the bounded timers and the exit status.
class Lifecycle {
 public:
  struct Hooks {
    /// Extra condition to leave wait-for-peers (e.g. "the mission is announced"). Empty: true.
    std::function<bool()> ready;
    std::function<void()> on_active;
    /// Peers not there within peer_wait_s: the node ends the run (finish()).
    std::function<void(const std::string& missing)> on_peer_wait_expired;
    /// Active: a watched peer lost its liveliness / came back.
    std::function<void(const std::string& role)> on_peer_lost;
    std::function<void(const std::string& role, double down_s)> on_peer_back;
    /// A lost peer was not back within recovery_timeout_s: the node ends the run (finish()).
    std::function<void(const std::string& role, double down_s)> on_recovery_expired;
    /// This process itself did not run for `stalled_s` (SIGSTOP, a frozen VM): > lease means
    /// peers saw it as lost; > recovery_timeout_s means they gave up on it.
    std::function<void(double stalled_s)> on_own_stall;
    /// Finishing: flush what must reach the peers (the table's writers are flushed after it).
    std::function<void()> on_finishing;
  };

  /// `time`: where the lifecycle's time comes from (nullptr: the process's, SteadyTime on `io`).
  Lifecycle(boost::asio::io_context& io, std::string tag, LifecycleBounds bounds, double lease_s, PeerEndpoints& table,
            Hooks hooks, TimeSource* time = nullptr);
  Lifecycle(const Lifecycle&) = delete;
  Lifecycle& operator=(const Lifecycle&) = delete;

  /// configure -> wait for peers; runs the io_context until done; returns the exit status.
  int run();
  /// -> finishing -> done with exit status `code` (idempotent: the first call wins). With
  /// `flush` the writers' acknowledgments are awaited (at most finish_wait_s); without, not
  /// (the peer they are for is gone: a dead reader stays matched until its participant lease).
  /// From then on the process ends with `code` within bounds.teardown_s, destructors or not
  /// (TimeSource::exit_within).
  void finish(int code, bool flush = true);
  /// Re-checks the conditions of wait-for-peers at once (e.g. after the announcement came).
  void poke();

  NodeState state() const { return state_; }
  const LifecycleBounds& bounds() const { return bounds_; }
  /// Wall seconds since this process started (for logs).
  double wall_s() const;

 private:
  void check_ready();
  void peer_liveliness(const std::string& role, bool alive);
  void watchdog();

  using Alarm = std::unique_ptr<TimeSource::Alarm>;

  boost::asio::io_context& io_;
  std::string tag_;
  LifecycleBounds bounds_;
  double lease_s_;
  PeerEndpoints& table_;
  Hooks hooks_;
  std::unique_ptr<TimeSource> own_time_;  ///< SteadyTime, unless the caller gave a TimeSource
  TimeSource& time_;
  NodeState state_ = NodeState::kConfigure;
  int exit_code_ = kExitOk;
  TimeSource::Clock::time_point t0_;
  Alarm ready_alarm_;
  Alarm peer_wait_alarm_;
  Alarm watchdog_alarm_;
  TimeSource::Clock::time_point last_tick_;
  struct Lost {
    TimeSource::Clock::time_point since;
    Alarm alarm;
  };
  std::map<std::string, Lost> lost_;
};

}  // namespace rdv::dds
