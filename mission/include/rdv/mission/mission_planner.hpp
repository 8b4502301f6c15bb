#pragma once

// The planner's side of a mission, without DDS: it pairs each UAV decision point with the
// UGV's state at the same sim time, decides through a Decider (the policy's DecisionService
// or a baseline), plans rendezvous, answers rendezvous requests, rejects what this mission
// never asked for, keeps the mission log and builds the summary (the same form as
// `rdv_plan simulate --json`). The rdv_planner process wires it to DDS
// (planner/apps/rdv_planner/planner_node.cpp, conversions in planner/apps/rdv_planner/conversions.cpp); the physical
// simulator wires it to the UAV and UGV executors over the in-process bus (local_mission.hpp).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/planner/decision.hpp"
#include "rdv/planner/energy_estimate.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/trial.hpp"

namespace rdv::mission {

struct MissionConfig {
  std::string team_id = "team1";
  std::string uav_id = "uav1";
  std::string ugv_id = "ugv1";
  std::string planner_id = "planner";
  std::uint64_t seed = 1;
  std::uint64_t trial = 0;  ///< a distributed mission is trial 0 of its seed
  double time_scale = 0.0;
  /// Measure each decision's wall time (decide_wall_s(), which the planner process reports);
  /// the in-process simulator does not (two clock reads per decision).
  bool time_decisions = true;
  /// What the planner is told of (Disturbances::planner_part: the announced task points, new_task):
  /// at decision point K of one a replanning planner replans with the leg through the point.
  common::Disturbances announced;
  /// Plan ids are plan_id_base + 1, + 2, ... (a fleet's UAV i: i << 32, so that the plans of the
  /// UAVs sharing a UGV never share an id; docs/distributed.md, "Fleets").
  std::uint64_t plan_id_base = 0;
};

/// A UAV decision point (UavState with a request id), already validated for types.
struct DecisionPoint {
  std::uint64_t request_id = 0;
  int k = 0;
  double t_s = 0.0;
  double energy_j = 0.0;
  common::Vec2 xy;
};

/// The UGV's state at sim time t_s.
struct UgvReport {
  double t_s = 0.0;
  common::UgvState state;
};

struct CommandOut {
  std::uint64_t request_id = 0;
  int k = 0;
  double t_s = 0.0;  ///< sim time of the decision point it answers
  planner::Action action = planner::Action::kForwardBe;
  int rendezvous_node = -1;
  common::Vec2 xy;
  double meet_time_s = 0.0;
  bool off_model = false;
  std::uint64_t plan_id = 0;  ///< rendezvous: the plan sent to the UGV; forward: 0
};

struct PlanOut {
  std::uint64_t plan_id = 0;
  int k = 0;
  double t_s = 0.0;
  int node = -1;
  common::Vec2 xy;
  double meet_time_s = 0.0;
  double recharge_s = 0.0;
  std::vector<int> path;
  common::UgvState ugv_start;
};

/// The UAV's final report (MissionEvent kind "outcome", JSON payload).
struct UavOutcome {
  std::string outcome;  ///< completed | uav_depleted | aborted (the UAV's charger never came)
  double total_time_s = 0.0;
  double distance_m = 0.0;
  double final_energy_j = 0.0;
  int rendezvous_count = 0;
  nlohmann::json extra;  ///< anything else the UAV reported (latencies, legs)
  std::string reason;    ///< why, when aborted (e.g. "charger_missing: ...")
};

/// A vehicle's report on a rendezvous plan (RendezvousStatus).
struct RendezvousStatusIn {
  std::string vehicle_id;
  std::uint64_t plan_id = 0;
  double t_s = 0.0;
  common::RendezvousStatus status = common::RendezvousStatus::kArrived;
};

/// One decision taken: the live situation, the decision and what the planner sent.
struct DecisionRecord {
  planner::DecisionEvent event;  ///< k, time, energy, UGV state, draws, decision, end time (legs empty)
  std::uint64_t request_id = 0;
  bool forced = false;         ///< a rendezvous the UAV asked for replaced the policy's forward action
  std::uint64_t plan_id = 0;   ///< rendezvous: the plan issued; forward: 0
  double meet_time_s = 0.0;    ///< rendezvous: absolute sim time of the meeting
  bool ended = false;          ///< event.end_time_s is known (the next decision point or the outcome)
};

/// The announcement record's `announced_tasks` (MissionConfig::announced: the new_task specs,
/// by tour node).
nlohmann::json announced_tasks_json(const common::Disturbances& announced);
/// A restart of the mission whose log begins with `announcement` (its mission_announced record),
/// told of the task points `given`: refused (InputError naming the log's announced tasks and the
/// given ones) unless they are the log's, as the replay would otherwise decide differently. A
/// log written before the record had the field announced none. `log_name` names the log.
void check_restart_announced_tasks(const nlohmann::json& announcement, const common::Disturbances& given,
                                   const std::string& log_name);

class MissionPlanner {
 public:
  struct Callbacks {
    std::function<void(const CommandOut&)> send_command;
    std::function<void(const PlanOut&)> send_plan;
    /// One mission-log record (a JSON object with "kind"); the node writes it as a line.
    /// Unset: no record is built at all (the simulator's hot path).
    std::function<void(const nlohmann::json&)> log;
    /// The mission ended: the summary (outcome, total_time_s, ...). Called once. Unset: no
    /// summary is built (summary() builds it on demand).
    std::function<void(const nlohmann::json&)> finished;
  };

  /// Decides through the policy's DecisionService; the summary names the policy's delta, risk
  /// and expected time.
  MissionPlanner(std::shared_ptr<const planner::Policy> policy, MissionConfig cfg, Callbacks cb);
  /// Decides through `decider` (which must outlive the planner); the summary's policy fields
  /// are those of a CMDP decider's (initial) policy, null for a baseline.
  MissionPlanner(const Decider& decider, MissionConfig cfg, Callbacks cb);

  /// Decides with `trees`, a cache of the world's shortest-path trees owned by the caller's
  /// thread (the in-process mission shares one with the UGV's core across its trials; the
  /// decisions are the same); null (the default): each tree is built.
  void use_path_trees(common::PathTreeCache* trees) { trees_ = trees; }

  /// Back to the state after construction for trial `trial` of `seed` (the in-process
  /// simulator's next trial; the same configuration otherwise), keeping the memory of its buffers.
  void restart(std::uint64_t seed, std::uint64_t trial);

  /// Each returns an empty string when accepted, otherwise the rejection reason (also logged).
  std::string on_decision_point(const DecisionPoint& p);
  std::string on_ugv_state(const UgvReport& r);
  /// The UAV asks for a rendezvous at tour node k (honoured at the first undecided decision
  /// point at or after k).
  /// `sender` (who wrote the request) goes into the mission log's record.
  std::string on_rendezvous_request(int k, double t_s, double energy_j, const std::string& reason,
                                    const std::string& sender = {});
  /// A vehicle's rendezvous status: rejected unless it comes from this mission's UAV or UGV
  /// and names a plan this planner issued.
  std::string on_rendezvous_status(const RendezvousStatusIn& s);
  std::string on_uav_outcome(const UavOutcome& o);
  /// Informational reports (phase changes, vehicle events): logged.
  void note(const nlohmann::json& record);
  /// Whether records are logged (callers skip building a note when not).
  bool logging() const { return static_cast<bool>(cb_.log); }

  /// Ends the mission with `outcome` (ugv_lost, planner_lost, aborted) and `reason`; `extra`
  /// keys are added to the summary (e.g. which peer was lost and when).
  void abort(const std::string& outcome, const std::string& reason, const nlohmann::json& extra = {});

  /// Resumes from the records of a mission log written by an earlier run of this mission: the
  /// inputs it logged (UGV states, decision points, rendezvous requests) are fed again, in
  /// order, with nothing sent and nothing logged, so the decisions, plan ids, the pending
  /// decision point and the forced-rendezvous state come out exactly as before (deciding is a
  /// function of those inputs and the seed). Call before any message is handled. Returns the
  /// number of decisions restored. A logged outcome finishes the planner again (the finished
  /// callback runs, with the same summary fields). Throws InputError on a malformed record.
  int restore(const std::vector<nlohmann::json>& records);

  /// Whether this mission issued rendezvous plan `plan_id`.
  bool issued_plan(std::uint64_t plan_id) const { return plan_id > cfg_.plan_id_base && plan_id < next_plan_id_; }
  /// Sends the last command again (and its plan): a restarted peer may not have it.
  void resend_last();
  /// Tour node of the next decision.
  int next_k() const { return next_k_; }

  bool finished() const { return finished_; }
  const std::string& outcome() const { return outcome_; }
  const std::string& reason() const { return reason_; }
  int decisions() const { return static_cast<int>(records_.size()); }
  int rendezvous_count() const { return rendezvous_; }
  int off_model_count() const { return off_model_; }
  /// Replans made (deciding through a ReplanningDecider; docs/solver.md, "Replanning").
  int replan_count() const { return replans_; }
  /// Of those, the replans whose budget was infeasible (the min-risk policy flew; the `replan`
  /// record's `excess`), and the largest excess of their risk over the budget (0: none).
  int infeasible_replan_count() const { return infeasible_replans_; }
  double max_replan_excess() const { return max_replan_excess_; }
  /// Whether the planner learns the UAV's energy multiplier (a ReplanningDecider with
  /// LearnOptions::on; docs/solver.md, "Learning the energy model").
  bool learns_energy() const { return learn_; }
  /// The estimate so far (the prior before any leg) and the multiplier the current plan was built with.
  const planner::EnergyEstimator& energy_estimate() const { return energy_; }
  double planned_energy_factor() const { return energy_factor_; }
  /// Replans whose reason was the energy estimate (`energy_estimate`), of replan_count().
  int learning_replan_count() const { return learning_replans_; }
  /// The decisions taken, in order.
  const std::vector<DecisionRecord>& records() const { return records_; }
  /// The summary of the mission so far (the one passed to Callbacks::finished at the end).
  nlohmann::json summary() const;
  const common::World& world() const { return decider_->world(); }
  const MissionConfig& config() const { return cfg_; }
  /// Decision time (wall, planner side) per decision [s] (empty unless MissionConfig::time_decisions).
  const std::vector<double>& decide_wall_s() const { return decide_wall_s_; }

 private:
  void try_decide();
  /// Replans from `s` when the decider replans and a reason holds (off-model decision, a plan
  /// changed by a request, the --replan-every schedule): `d` becomes the new plan's decision.
  void maybe_replan(const planner::Situation& s, double t_s, planner::Decision& d);
  /// The UGV's patrol speed factor over the interval since the last decision point (at k - 1),
  /// from its logged state and the live one (estimate_patrol_factor); empty when unknown.
  std::optional<double> observed_patrol_factor(const planner::Situation& s, double t_s) const;
  /// Learning: feeds the estimator the leg flown since the last decision (at k - 1), if any.
  void observe_leg(const DecisionPoint& p);
  /// Records are built and logged: a log sink is set and restore() is not replaying.
  /// The mission log's "decision" record of `rec`.
  nlohmann::json decision_record(const DecisionRecord& rec) const;
  bool logs() const { return cb_.log && !replaying_; }
  std::string reject(const std::string& what, const std::string& reason);
  void finish(const std::string& outcome, const std::string& reason, const std::optional<UavOutcome>& uav,
              const nlohmann::json& extra = {});
  nlohmann::json record_json(const DecisionRecord& r) const;

  std::shared_ptr<const planner::Policy> policy_;  ///< null when deciding through a Decider
  std::unique_ptr<const CmdpDecider> owned_decider_;
  const Decider* decider_;
  MissionConfig cfg_;
  Callbacks cb_;
  common::PathTreeCache* trees_ = nullptr;
  // The mission's state: restart() resets every member below.
  int next_k_ = 0;       ///< the tour node of the next decision
  double last_t_ = 0.0;  ///< sim time of the last decision
  std::optional<DecisionPoint> pending_;
  std::vector<UgvReport> ugv_reports_;  ///< by increasing sim time, pruned as decisions are made
  std::optional<int> forced_rendezvous_from_k_;
  std::optional<CommandOut> last_command_;  ///< the last decision sent (resent to restarted peers)
  std::optional<PlanOut> last_plan_;        ///< its plan, for a rendezvous
  bool replaying_ = false;                  ///< restore(): nothing is sent or logged
  nlohmann::json extra_ = nlohmann::json::object();  ///< abort()'s extra summary keys
  std::uint64_t next_plan_id_ = 1;
  std::uint64_t last_request_id_ = 0;
  bool finished_ = false;
  std::string outcome_;
  std::string reason_;
  std::optional<UavOutcome> uav_outcome_;
  std::vector<DecisionRecord> records_;
  int rendezvous_ = 0;
  int off_model_ = 0;
  std::vector<double> decide_wall_s_;
  // Replanning (a ReplanningDecider): the plan flown now, the last decision on it (its state
  // and action, at tour node last_step_k_), and a replan owed to a request that changed the plan.
  std::shared_ptr<const planner::PlanContext> plan_;
  std::optional<planner::PlanStep> last_step_;
  int last_step_k_ = -1;
  std::optional<std::string> replan_owed_;
  int replans_ = 0;
  int infeasible_replans_ = 0;
  double max_replan_excess_ = 0.0;
  double patrol_factor_ = 1.0;       ///< the UGV's patrol speed factor as last estimated (1: as planned)
  planner::KnownChanges plan_known_;  ///< the changes plan_ was built with
  // Learning the energy model (fixed by the decider's options; the estimate is mission state).
  bool learn_ = false;
  planner::EnergyEstimator energy_;
  double energy_factor_ = 1.0;  ///< the multiplier the current plan was built with
  int learning_replans_ = 0;
};

}  // namespace rdv::mission
