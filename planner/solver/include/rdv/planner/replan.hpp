#pragma once

// Replanning from the live state (docs/solver.md, "Replanning"): the model of the rest of the
// tour from a live situation (cmdp.hpp's ModelStart), solved with a risk budget, and the
// budget rule that keeps the mission's chance constraint: the conditional risk-to-go of the
// policy being flown at the state where the mission replans.

#include <array>
#include <cstddef>
#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/planner/decision.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::planner {

/// R(s) = sum_a pi(a | s) (P_fail(s, a) + sum_s' P(s' | s, a) R(s')) for every state of `m`:
/// the probability of failing from s on, flying `probs` (one backward pass; R[0] is the
/// policy's risk).
std::vector<double> risk_to_go(const Cmdp& m, const StochasticPolicy& probs);

/// The model's start for a live situation: its tour node, its UGV state (quantized to the
/// model's resolution, so that situations the model cannot tell apart share one start), and
/// its energy's battery level (floored, as the decision service floors it).
ModelStart model_start(const Situation& s, const common::World& world, const Discretization& disc);

/// The model's start at built state `state` of `policy` (a replan at an on-model decision point
/// starts from the state the decision used, so the new model is exactly the old model's
/// sub-model from it), with the policy's multiplier as the Lagrangian's starting point.
ModelStart state_start(const Policy& policy, int state);

/// A policy with what replanning needs from its model: the risk-to-go of every state and the
/// UGV state each action leads to.
struct PlanContext {
  std::shared_ptr<const Policy> policy;
  DecisionService service;
  std::vector<double> risk_to_go;                             ///< per state
  std::vector<double> time_to_go;                             ///< per state [s]
  std::vector<std::array<std::int32_t, kNumActions>> next_g;  ///< per UGV state: after action a (-1: the tour ends)

  /// `m` must be the model `policy` was solved on (same states; checked).
  PlanContext(std::shared_ptr<const Policy> policy, const Cmdp& m);
};

/// The relative slack a risk-to-go budget gets: the model from the replan state sums the same
/// terms in another order, so the old policy's own risk there can exceed R(s) in the last bits,
/// and the solve's exact risk bound (risk_bound.hpp) would then reject the old policy itself and
/// fly the min-risk one. 1e-12 relative per replan, at most K replans: immaterial to delta.
inline constexpr double kBudgetSlack = 1e-12;

/// Which risk budget a replan gets (docs/solver.md, "Replanning", names each rule).
enum class BudgetRule {
  kRiskToGo,        ///< the live situation maps to a built state s: R(s)
  kPredictedState,  ///< off-model: R at the state the model predicted (the last decision's UGV successor, the live
                    ///< level)
  kPredictedLower,  ///< off-model, the live level not built there: R at the highest built level below it
  kMinRisk,         ///< no risk-to-go known: the least risk achievable from the live state
  kLearnedFullTour, ///< learning the energy model: R at the live state of the full-tour policy solved with the
                    ///< learned multiplier and the mission's delta (docs/solver.md, "Learning the energy model")
};
const char* to_string(BudgetRule r);

struct Budget {
  BudgetRule rule = BudgetRule::kMinRisk;
  double risk_to_go = 0.0;  ///< R at `state` (0 for kMinRisk)
  double budget = 0.0;  ///< risk_to_go (1 + kBudgetSlack); 0 for kMinRisk (the solve reports the min risk as infeasible
                        ///< and flies the min-risk policy)
  int state = -1;       ///< the state of plan.policy whose risk-to-go it is
};

/// The last decision taken on a plan: its built state and action.
struct PlanStep {
  int state = -1;
  Action action = Action::kForwardBe;
};

/// Whether decision `d` of `p` stands on a built state: not off-model, and the live UGV within
/// the model's resolution of the built UGV state it was matched to. (The decision service
/// answers a UGV far from every built state through the nearest one, of another time history:
/// for replanning that situation is off the model too.)
bool on_model(const Policy& p, const Decision& d);

/// The budget rule: `d` is plan.service's decision for the live situation, `last` the previous
/// decision on the same plan (if any).
Budget replan_budget(const PlanContext& plan, const Decision& d, const std::optional<PlanStep>& last);

struct ReplanResult {
  std::shared_ptr<const PlanContext> plan;  ///< the new policy (the min-risk one when the budget is infeasible)
  SolveStatus status = SolveStatus::kOptimal;
  double risk = 0.0;             ///< the new policy's risk from the replan state
  double expected_time_s = 0.0;  ///< and its expected time to the end of the tour
  double min_risk = 0.0;         ///< the least risk achievable from the replan state (solves only)
  std::string solver;            ///< how it was certified
  double solve_s = 0.0;          ///< wall time of the solve (0 when cached or reused)
  bool cached = false;
  bool reused = false;  ///< the current policy's own restriction (reuse_restriction)
};

/// An on-model replan at a state the current policy occupies, with budget = its risk-to-go
/// there, has the current policy's restriction as an optimum (docs/solver.md, "Replanning": the
/// LP's duals certify it from every occupied state), so it needs no solve: the result keeps
/// `plan`. Empty for any other budget rule or an unoccupied state.
std::optional<ReplanResult> reuse_restriction(const std::shared_ptr<const PlanContext>& plan, const Budget& b);

/// Solves models of the rest of the tour, caching them by discrete start state and budget
/// (`evaluate` replans the same states in many trials). Thread-safe; a key being solved by one
/// thread is waited for by the others.
class Replanner {
 public:
  /// `base` gives the discretization and the solve method; its delta and start are replaced.
  /// At most `cache_entries` plans are kept (the oldest dropped first; 0: no cache).
  Replanner(std::shared_ptr<const common::World> world, SolveOptions base, std::size_t cache_entries = 256);

  /// The model from `s` solved with risk budget `budget` (clamped to [0, 1]), built with the
  /// changes `known`. Throws Error when CLP fails to prove optimality.
  ReplanResult solve(const Situation& s, double budget, const KnownChanges& known = {});
  /// The same from a model start (e.g. state_start of an on-model decision; its `known` is used).
  ReplanResult solve(const ModelStart& start, double budget);

  const common::World& world() const { return *world_; }
  const SolveOptions& options() const { return base_; }
  /// The policy of the whole tour from the mission's start, solved with risk bound `delta` and the
  /// energy multiplier `energy_factor` (KnownChanges::energy_factor; nothing else known), with its
  /// risk-to-go: the plan a mission that had known the multiplier from the start would fly.
  /// Cached by (multiplier, delta), thread-safe like solve(). Throws Error when CLP fails.
  std::shared_ptr<const PlanContext> full_tour(double energy_factor, double delta);
  std::size_t full_tour_solves() const;  ///< full-tour solves made (not cache hits)

  /// The scenario's power distributions at best-endurance and best-range speed (computed once).
  const std::array<common::PowerDistribution, 2>& power() const { return *power_; }
  std::size_t solves() const;  ///< solves made (not cache hits)

 private:
  // k, edge, offset, heading, level, budget, lambda hint (the search's start can decide ties),
  // the known changes from k (known_key)
  using Key = std::tuple<int, int, int, double, int, int, double, double, std::vector<double>>;
  ReplanResult solve_now(ModelStart start, double budget);
  std::shared_ptr<const common::World> world_;
  SolveOptions base_;
  std::shared_ptr<const std::array<common::PowerDistribution, 2>> power_;  ///< computed once
  std::size_t cache_entries_;
  mutable std::mutex mutex_;
  std::map<Key, std::shared_future<ReplanResult>> cache_;
  std::vector<Key> order_;  ///< insertion order, for dropping the oldest
  std::size_t solves_ = 0;
  std::map<std::pair<double, double>, std::shared_future<std::shared_ptr<const PlanContext>>> full_tours_;
  std::size_t full_tour_solves_ = 0;
};

/// The situation file of `rdv_plan solve --from`: a `decide` situation plus the sim time and
/// the risk budget, {"k", "energy_j", "ugv", "time_s", "risk_budget"}, and optionally what the
/// model knows beyond the scenario, "known": {"tasks": ["new_task:K:X:Y", ...],
/// "ugv_patrol_factor": F} (the form of a `replan` record's `known`; each field optional, tasks
/// of legs at or after k, F in [0, kMaxPatrolFactor]). Throws InputError naming the field.
struct SituationFile {
  Situation situation;
  double time_s = 0.0;
  double risk_budget = 0.0;
  KnownChanges known;  ///< for ModelStart::known (none without "known")
};
SituationFile situation_file_from_json(const nlohmann::json& j, const common::World& world);
/// The situation file's "known" object for a situation at tour node `k` (InputError naming the
/// field: known.tasks[i], known.ugv_patrol_factor, ...).
KnownChanges known_changes_from_json(const nlohmann::json& j, const common::World& world, int k);

}  // namespace rdv::planner
