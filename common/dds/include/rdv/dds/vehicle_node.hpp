#pragma once

// The base of the vehicle agents (rdv_uav_agent, rdv_ugv_agent), in the spirit of Nav2's
// lifecycle nodes: what a vehicle node does whatever vehicle it drives, written once over the
// shared Lifecycle (docs/distributed.md, "Lifecycle and recovery"):
//
//   configure  its part of the disturbances checked, its checkpoint loaded, its participant
//              (member_name(team, id)) and endpoint table made; the node declares its topics
//   wait       the announcement reader (VehicleMission: which announcement it follows) until
//              the mission is announced (or running, for a vehicle that moves at once) and the
//              table reaches the team's peers; bounded by --planner-wait
//   active     the checkpoint resume guards (no checkpoint: the planner's copy asked for and
//              waited for), then the node's start(); the planner watched (lost, back; past
//              --recovery-timeout: planner_lost, exit 3)
//   finishing  the planner announced the end: the vehicle stops, its checkpoint is removed,
//              exit 0
//
// and what every vehicle reports the same way: the disturbances in force, the reports already
// sent before a restart (not sent again), the identity of its checkpoint record and its copy at
// the planner, its mission events. A node derives from VehicleNode and keeps its executor, its topics and its
// conversions. Everything runs on the node's io_context thread.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/dds/lifecycle.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/dds/participant.hpp"

namespace rdv::dds {

enum class VehicleRole { kUav, kUgv };
/// "uav", "ugv": the node's log tag and its role in the team (EndpointTable peers).
const char* to_string(VehicleRole r);

/// Who a vehicle agent is and what its mission depends on.
struct VehicleSpec {
  VehicleRole role = VehicleRole::kUav;
  std::string team_id;
  std::string vehicle_id;
  /// The team's UAV this vehicle works with: the UAV itself, or the one the UGV serves. An
  /// announcement must name it (and the vehicle under its role).
  std::string uav_id;
  /// The vehicle draws from the mission seed (the UAV's legs): a checkpoint of another seed
  /// is not this vehicle's past.
  bool seeded = false;
  /// Active only once the planner declares the mission RUNNING (the UAV flies at once);
  /// otherwise as soon as it is announced (the UGV holds what comes before it is active).
  bool waits_for_running = false;
  /// A fleet's vehicle (docs/distributed.md, "Fleets"): the fleet scenario's name and hash,
  /// which its announcement must carry and list this vehicle in (uav_id is then unused: the
  /// announcement binds the UAVs to their UGVs). Empty: a single pair.
  std::string fleet_name;
  std::string fleet_hash;
  bool fleet() const { return !fleet_hash.empty(); }
};

/// A fleet announcement's UAVs (fleet_uav_ids) and the UGV each is bound to (fleet_ugv_ids);
/// for a single pair's announcement, its one UAV and UGV.
struct AnnouncedBinding {
  std::vector<std::string> uav_ids;
  std::vector<std::string> ugv_ids;
  std::vector<std::uint32_t> tour_lengths;
  /// The index of UAV `uav_id` (-1: not listed).
  int uav_index(const std::string& uav_id) const;
  /// The UAVs bound to UGV `ugv_id`, in the announcement's order.
  std::vector<std::string> uavs_of(const std::string& ugv_id) const;
};
AnnouncedBinding announced_binding(const msg::MissionAnnouncement& m);
/// Why a fleet announcement is malformed (lists of different lengths, a bad id, a UAV listed
/// twice); empty when it is not.
std::string fleet_announcement_problem(const msg::MissionAnnouncement& m);

/// Whether announcement `a` supersedes `b` (none: yes): a later planner run (incarnation), or
/// a later message of the same run (seq restarts at each run).
bool supersedes(const msg::MissionAnnouncement& a, const std::optional<msg::MissionAnnouncement>& b);

/// The mission a vehicle follows: which announcements it accepts (docs/security.md: only its
/// team's, from the planner they name, one planner per mission) and which checkpoint it resumes.
/// No DDS entities: the rules alone (tests/unit/dds/vehicle_node_test.cpp).
class VehicleMission {
 public:
  enum class Verdict {
    kIgnored,   ///< another team's (logged as info)
    kRejected,  ///< not the team's planner, not naming this vehicle, a bad time scale, another mission once started
                ///< (warning)
    kWrongScenario,  ///< for another scenario than the one loaded: the agent ends (error, exit 1)
    kStale,          ///< not newer than the mission's announcement (silent)
    kAccepted,       ///< now the mission's announcement
  };
  struct Decision {
    Verdict verdict;
    std::string message;  ///< the log line after "<role>: " (empty for kStale and kAccepted)
  };
  enum class Resume {
    kNothing,       ///< no checkpoint: a fresh start
    kOtherMission,  ///< a checkpoint of another mission (mission id, scenario, seed): ignored
    kRefused,       ///< written under other disturbances: not replayed into another world (exit 1)
    kResume,        ///< this mission's: replayed
  };
  struct ResumeDecision {
    Resume resume;
    std::string message;  ///< for kRefused: the log line after "<role>: "
  };

  /// `disturbances`: the vehicle's part, in force for this run.
  VehicleMission(VehicleSpec spec, const common::Scenario& scenario, common::Disturbances disturbances);

  /// Takes announcement `m` from `from` (accepted: it becomes mission()); `started`: the vehicle
  /// is active on mission() already.
  Decision consider(const msg::MissionAnnouncement& m, const Sender& from, bool started);
  /// What to do with the checkpoint `saved` found at start, once mission() is active.
  ResumeDecision resume(const std::optional<nlohmann::json>& saved) const;
  /// The checkpoint record: the node's own keys `own` plus the mission's identity (mission id,
  /// team, vehicle id, scenario hash, the seed for a seeded vehicle) and the disturbances.
  nlohmann::json record(nlohmann::json own) const;

  const std::optional<msg::MissionAnnouncement>& mission() const { return mission_; }
  const VehicleSpec& spec() const { return spec_; }
  const common::Disturbances& disturbances() const { return disturbances_; }

 private:
  VehicleSpec spec_;
  std::string scenario_name_;
  std::string scenario_hash_;
  common::Disturbances disturbances_;
  std::optional<msg::MissionAnnouncement> mission_;
};

/// The options every vehicle agent takes (add_agent_options); a node's options derive from it.
struct VehicleOptions {
  common::Disturbances disturbances;  ///< --disturbance: the node applies its vehicle's part
  LifecycleBounds bounds;             ///< --planner-wait (peer wait), --recovery-timeout
  std::string state_dir = "state";    ///< the vehicle checkpoint's folder
  /// A fleet scenario's name and hash (agent_main sets them): VehicleSpec::fleet_name, fleet_hash.
  std::string fleet_name;
  std::string fleet_hash;
  int fleet_chargers = 1;  ///< a fleet UGV's chargers (UAVs it recharges at a time)
  bool quiet = false;
  DdsSettings dds;
};

/// The lifecycle node of a vehicle agent (see the top of this file).
class VehicleNode {
 public:
  virtual ~VehicleNode();
  VehicleNode(const VehicleNode&) = delete;
  VehicleNode& operator=(const VehicleNode&) = delete;

  /// The run loop: the "waiting for a mission announcement" line, then the lifecycle until it
  /// is done; returns the exit status.
  int run();

 protected:
  /// configure (the derived node then declares its endpoints on table()). Throws InputError on
  /// disturbances outside the scenario, on a corrupt checkpoint.
  VehicleNode(boost::asio::io_context& io, VehicleSpec spec, const common::Scenario& scenario,
              const VehicleOptions& opt);

  /// active: the mission starts (or resumes: restored() is this mission's checkpoint).
  virtual void start() = 0;
  /// The vehicle stops: the planner ended the mission, or was lost past the recovery timeout.
  virtual void stop() {}

  /// Declares at this place of the endpoint table the announcement reader (latched,
  /// MANUAL_BY_TOPIC, reaching and watching the planner), the writer of the checkpoint's copy
  /// and the reader of the planner's answer to a restore request (both latched; docs/distributed.md,
  /// "A vehicle without its state").
  void declare_mission_endpoints();

  boost::asio::io_context& io() { return io_; }
  EndpointTable& table() { return *table_; }
  Lifecycle& lifecycle() { return *lifecycle_; }
  bool active() const { return lifecycle_->state() == NodeState::kActive; }
  /// start() has been called.
  bool started() const { return started_; }
  const std::optional<msg::MissionAnnouncement>& mission() const { return mission_.mission(); }
  /// This vehicle's part of the disturbances.
  const common::Disturbances& disturbances() const { return mission_.disturbances(); }
  /// The checkpoint found at start; from start() on only if it is resumed.
  const std::optional<nlohmann::json>& restored() const { return restored_; }

  /// A progress line on stdout (not with --quiet).
  void progress(const std::string& line) const;
  /// The peer role of team vehicle `vehicle_id` of kind `kind` (Sender::is): the kind for a single
  /// pair ("uav", "ugv"), the vehicle's id in a fleet (its certificate's role, docs/security.md).
  std::string peer_role(const std::string& vehicle_id, VehicleRole kind) const;
  /// This vehicle's spec.
  const VehicleSpec& spec() const { return mission_.spec(); }
  /// The UGV this UAV works with: its announcement's, or in a fleet the one it is bound to.
  std::string bound_ugv() const;
  /// A fleet UAV's index in its accepted announcement (0 for a single pair's).
  int fleet_index() const { return fleet_index_; }
  /// The seed of this vehicle's streams: the announcement's; a fleet UAV's
  /// common::fleet_uav_seed(announced seed, its index), as the planner and the simulator draw it.
  std::uint64_t stream_seed() const;
  /// The next sequence number of this node's messages (one counter for all its writers).
  std::uint64_t next_seq() { return ++seq_; }
  /// A MissionEvent of this vehicle (at sim time `t_s`, tour node `k`, negative: 0).
  msg::MissionEvent mission_event(const std::string& kind, const std::string& text, double t_s = 0.0, int k = 0,
                                  const nlohmann::json& payload = {});
  /// An informational report (phase change, rendezvous status) is due: false while the ones
  /// already sent before a restart come again.
  bool fresh_report();
  /// Saves the checkpoint: the node's keys `own` with the mission's identity, the disturbances
  /// and the count of reports sent; then sends the record to the planner (its copy). A write that fails (a full or read-only --state-dir) is
  /// reported once: an error line, a "storage_failed" MissionEvent to the planner (which ends the
  /// mission as aborted), and the node exits 1 when the mission ends; nothing more is written.
  void save(nlohmann::json own);
  /// The writer of this node's MissionEvents (save() reports a failed write through it).
  void set_event_writer(Writer<msg::MissionEvent>& w) { event_writer_ = &w; }
  /// Why the checkpoint could not be written; empty while it can.
  const std::string& storage_error() const { return storage_error_; }
  /// The disturbances in force, once at start: `send_event(text)` writes them into the planner's
  /// mission log (not on a resume: that run wrote them), and a progress line names them.
  void report_disturbances(const std::function<void(const std::string& text)>& send_event);

 private:
  void handle(const msg::MissionAnnouncement& m, const Sender& from);
  void handle(const msg::CheckpointRestore& m, const Sender& from);
  void activate();
  /// No checkpoint: the "joined" event asks the planner for its copy (again every second until
  /// answered, at most --recovery-timeout).
  void ask_for_copy();
  /// The node's checkpoint is `record` from here (a storage failure as in save()).
  void write_checkpoint(const nlohmann::json& record);
  /// Sends the checkpoint as it is now to the planner (its copy), if it changed since the last.
  void send_copy();
  std::string tag() const { return to_string(mission_.spec().role); }

  boost::asio::io_context& io_;
  VehicleMission mission_;
  bool quiet_;
  DdsSettings dds_;
  Checkpoint checkpoint_;
  std::optional<nlohmann::json> restored_;
  bool started_ = false;
  std::uint64_t seq_ = 0;
  std::uint64_t reports_sent_ = 0;  ///< informational reports sent (this run and the ones before)
  std::uint64_t reports_seen_ = 0;  ///< informational reports produced in this run
  Writer<msg::MissionEvent>* event_writer_ = nullptr;
  Writer<msg::CheckpointCopy>* copy_writer_ = nullptr;
  std::string last_copy_;      ///< the record last sent as the planner's copy
  bool copy_pending_ = false;  ///< a send_copy() is posted
  std::optional<std::uint64_t> restore_request_;  ///< the restore request awaiting the planner's answer
  double restore_asked_s_ = 0.0;                   ///< seconds the request has waited
  double recovery_timeout_s_;
  boost::asio::steady_timer restore_timer_;
  std::string storage_error_;
  int fleet_index_ = 0;  ///< a fleet UAV's index in the announcement it accepted
  std::unique_ptr<Participant> participant_;
  std::unique_ptr<EndpointTable> table_;  ///< endpoints destroyed before the participant
  std::unique_ptr<Lifecycle> lifecycle_;
};

}  // namespace rdv::dds
