#pragma once

// The rdv_planner process: MissionPlanner wired to DDS on one Boost.Asio io_context through
// the shared node lifecycle (rdv/dds/lifecycle.hpp): its endpoint table, its team's UAV and
// UGV as the peers it waits for and watches, the mission log it appends to and resumes from. A
// fleet (docs/distributed.md, "Fleets"): one MissionPlanner per UAV on the same participant, the
// vehicles as peers by their ids, one announcement, one log, one summary.
// DDS listener callbacks only post the sample onto the io_context; all mission work runs on
// the io_context thread.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "conversions.hpp"
#include "rdv/common/journal.hpp"
#include "rdv/dds/dds.hpp"
#include "rdv/dds/lifecycle.hpp"
#include "rdv/mission/decider.hpp"

namespace rdv::planner_node {

/// A fleet mission (docs/distributed.md, "Fleets"): several UAVs, each bound to one of several
/// UGVs, planned jointly (P(any UAV fails) <= delta) and flown by one MissionPlanner per UAV.
struct FleetInfo {
  std::string name;  ///< the fleet scenario's
  std::string hash;
  double delta = 0.0;                 ///< the joint bound
  std::vector<std::string> uav_ids;   ///< in the scenario's order
  std::vector<std::string> ugv_ids;   ///< per UAV, the UGV it is bound to
  std::vector<std::string> all_ugvs;  ///< every UGV a UAV is bound to, once each
};

/// One UAV's part of the mission: its configuration (uav_id, ugv_id, seed, plan_id_base), its
/// policy and how it decides.
struct PairSetup {
  MissionConfig mission;
  std::shared_ptr<const planner::Policy> policy;
  std::shared_ptr<const mission::Decider> decider;
};

struct PlannerOptions {
  /// The team's configuration (team, planner id, seed, time scale, announced tasks); for a single
  /// pair also its UAV and UGV.
  MissionConfig mission;
  std::optional<FleetInfo> fleet;  ///< set for a fleet mission
  std::string out_dir = ".";      ///< mission_log.jsonl (appended to; resumed from), summary.json, map/
  double timeout_s = 0.0;         ///< wall-clock limit of the whole mission (0: none; every state is bounded anyway)
  dds::LifecycleBounds bounds;    ///< --peer-wait, --recovery-timeout
  bool quiet = false;             ///< no progress lines on stdout
  dds::DdsSettings dds;
  /// How decisions are made beside the policy, as its options say it (e.g. "--replan on
  /// --replan-every 0 --learn-energy off"): logged, and a restart must match it.
  std::string decider_options;
};

/// Exit codes of rdv_planner.
inline constexpr int kExitMissionRan = 0;      ///< completed or uav_depleted
inline constexpr int kExitError = 1;           ///< bad input, DDS failure
inline constexpr int kExitMissionAborted = 2;  ///< ugv_lost, uav lost, timeout, peers missing

class PlannerNode {
 public:
  /// One pair per UAV (a single pair: `pairs` holds opt.mission's); each decider decides for its
  /// policy (a CmdpDecider, or a ReplanningDecider with --replan on).
  PlannerNode(boost::asio::io_context& io, PlannerOptions opt, std::vector<PairSetup> pairs);
  ~PlannerNode();

  /// Announces (or resumes) the mission, runs it to an outcome, writes the summary; returns the exit code.
  int run();

 private:
  void open_log();
  /// A restart (a mission log in --out) is refused, with one line naming the log's value and
  /// this planner's, unless every option that makes the mission is the log's (team, seed, scenario,
  /// delta, time scale, security, domain, naming) and the mission is not finished.
  void check_restart(const std::vector<nlohmann::json>& records, const std::string& log_name) const;
  /// "on" with DDS-Security, "off" without (the mission_announced record's "security").
  std::string security_mode() const;
  void log(nlohmann::json record);
  void vehicle_joined(const msg::MissionEvent& m);
  /// Ends the mission as state_lost (a vehicle without its state the planner holds no copy of).
  void end_state_lost();
  void publish_new_records();
  void publish_journal();
  /// The mission log could not be written: nothing more is sent, the mission ends as aborted.
  void storage_failed(const std::string& what);
  void progress(const std::string& line);
  void announce(msg::MissionState state);
  void on_active();
  void on_finished(const nlohmann::json& summary);
  void peer_timed_out(const std::string& role, double down_s);
  bool our_team(const std::string& team, const char* topic);

  bool from_member(const dds::Sender& from, const std::string& member_id, const char* topic);
  void handle(const msg::UavState& m, const dds::Sender& from);
  void handle(const msg::UgvState& m, const dds::Sender& from);
  void handle(const msg::RendezvousStatus& m, const dds::Sender& from);
  void handle(const msg::RendezvousRequest& m, const dds::Sender& from);
  void handle(const msg::MissionEvent& m, const dds::Sender& from);
  void handle(const msg::CheckpointCopy& m, const dds::Sender& from);

  /// One UAV's mission core and what it ended with.
  struct Pair {
    PairSetup setup;
    std::unique_ptr<MissionPlanner> planner;
    std::optional<nlohmann::json> summary;  ///< its summary, once it finished
  };
  std::vector<std::unique_ptr<Pair>> make_pairs(std::vector<PairSetup> setups);
  bool fleet() const { return opt_.fleet.has_value(); }
  /// The pair of UAV `uav_id`; null if none.
  Pair* pair_of(const std::string& uav_id);
  /// The pair whose plan ids hold `plan_id`; null if none.
  Pair* pair_of_plan(std::uint64_t plan_id);
  bool all_finished() const;
  /// Ends every pair still under way with `outcome` and `reason`.
  void abort_all(const std::string& outcome, const std::string& reason, const nlohmann::json& extra = {});
  /// A mission-log record of the team (not of one UAV).
  void note(const nlohmann::json& record) { log(record); }
  /// Whether `id` is one of the mission's UAVs or UGVs.
  bool is_uav(const std::string& id) const;
  bool is_ugv(const std::string& id) const;
  /// The peer role of vehicle `id` (a single pair's "uav" or "ugv"; a fleet's vehicle id).
  std::string role_of(const std::string& id) const;
  /// The vehicle id of peer role `role`.
  std::string vehicle_of(const std::string& role) const;
  void on_pair_finished(std::size_t i, const nlohmann::json& summary);

  boost::asio::io_context& io_;
  PlannerOptions opt_;
  std::vector<std::unique_ptr<Pair>> pairs_;  ///< one per UAV, in the scenario's order
  MissionPlanner& planner_;                   ///< pairs_[0]'s (a single pair's)
  std::shared_ptr<const planner::Policy> policy_;  ///< pairs_[0]'s
  std::unique_ptr<common::Journal> log_;  ///< the mission log (mission_log.jsonl)
  std::string storage_error_;  ///< why the mission log could not be written (then nothing more is sent)
  std::vector<nlohmann::json> previous_;  ///< records of earlier runs of this mission (resume)
  /// Every record of the mission log so far (earlier runs too), as written: published again
  /// (same seq) whenever a reader of rdv/mission_event joins, so a view that joins late or
  /// matched after the first records still gets the whole log (docs/view.md).
  std::vector<std::string> journal_;
  std::size_t unpublished_ = 0;  ///< the last records of journal_ not yet published (publish_new_records)
  std::uint32_t incarnation_ = 1;
  std::uint64_t mission_id_ = 0;
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point running_since_;
  bool running_ = false;
  bool done_ = false;
  bool stalled_ = false;  ///< the mission ended because this process itself did not run
  int exit_code_ = kExitError;
  std::uint64_t seq_ = 0;
  std::set<std::tuple<std::string, std::uint64_t, std::string>> statuses_;  ///< (vehicle, plan, status) logged
  std::map<std::string, double> lost_at_;                           ///< role -> wall_s it was lost
  /// The latest copy of each vehicle's checkpoint record (vehicle id -> JSON), this mission's:
  /// sent back to a vehicle that rejoins without its own (docs/distributed.md, "A vehicle
  /// without its state"). In memory: a restarted planner gets each vehicle's latest copy again
  /// from the vehicle's latched writer.
  std::map<std::string, std::string> copies_;
  std::set<std::pair<std::string, std::uint64_t>> answered_;  ///< (vehicle, request id) answered
  std::set<std::pair<std::string, std::string>> foreign_;  ///< (topic, team) of another team, logged
  std::optional<std::string> state_lost_;  ///< the state_lost reason, once a vehicle is known to have lost its state

  // DDS: declared last so they are destroyed first (endpoints before the participant).
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::EndpointTable> table_;
  dds::Writer<msg::MissionAnnouncement>* announce_writer_ = nullptr;
  dds::Writer<msg::UavCommand>* command_writer_ = nullptr;
  dds::Writer<msg::RendezvousPlan>* plan_writer_ = nullptr;
  dds::Writer<msg::MissionEvent>* event_writer_ = nullptr;  ///< every mission-log record, for rdv_view
  dds::Writer<msg::CheckpointRestore>* restore_writer_ = nullptr;
  std::unique_ptr<dds::Lifecycle> lifecycle_;
  std::unique_ptr<boost::asio::steady_timer> timeout_timer_;
  std::unique_ptr<boost::asio::steady_timer> end_timer_;  ///< the state_lost bound, then a restarted run's linger
};

}  // namespace rdv::planner_node
