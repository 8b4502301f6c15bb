#pragma once

// The CMDP policy with replanning from the live state (docs/solver.md, "Replanning"): the
// MissionPlanner flies the initial policy and, when a decision point is off-model, after a
// vehicle's rendezvous request changed the plan, or every K tour nodes, solves the model of
// the rest of the tour from the live situation with the risk budget of planner/replan.hpp and
// flies the new policy from there. The decider itself holds no mission state (each mission's
// current plan lives in its MissionPlanner), so one ReplanningDecider serves parallel trials;
// its Replanner caches the replans by discrete start state and budget.

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "rdv/mission/decider.hpp"
#include "rdv/planner/energy_estimate.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/trial.hpp"

namespace rdv::mission {

/// --learn-energy on|conservative|off and the rule's constants (docs/solver.md, "Learning the
/// energy model"). The planner learns the UAV's energy multiplier F from the legs it flies
/// (EnergyEstimator) and replans when the estimate rejects the multiplier the current plan was
/// built with: |mu_n - F_plan| > z_trigger tau_n and the new planned multiplier differs from
/// F_plan by at least min_change. The new plan is built with mu_n + z_plan tau_n, rounded up to
/// 1 / kEnergyFactorSteps: the posterior mean (on, z_plan 0) or its one-sided 95 % upper credible
/// bound (conservative, z_plan 1.645).
struct LearnOptions {
  bool on = false;
  planner::EnergyPrior prior;
  double z_trigger = 1.0;    ///< the evidence a replan needs (1 posterior sd)
  double z_plan = 0.0;       ///< the bound the new plan is built with (0: the posterior mean)
  double min_change = 0.01;  ///< replan only for a planned multiplier this far from the current one
};
inline constexpr double kConservativeZ = 1.645;  ///< --learn-energy conservative: the 95 % upper bound
/// The options of --learn-energy `mode` (on, conservative, off; InputError otherwise).
LearnOptions learn_options(const std::string& mode);
inline constexpr double kEnergyFactorSteps = 100.0;

/// --replan on|off and --replan-every K.
struct ReplanOptions {
  int every = 0;                    ///< also replan at tour nodes k = K, 2K, ... (0: never on a schedule)
  std::size_t cache_entries = 256;  ///< plans the Replanner keeps (by discrete start state and budget)
  LearnOptions learn;               ///< learning the energy model (off unless set)
};

/// The multiplier a plan is built with from the estimate `e`: mu_n + z_plan tau_n rounded up to
/// 1 / kEnergyFactorSteps (so replans of similar estimates share the cache; n / 100 is the double
/// of the decimal), clamped to [kMinEnergyFactor, kMaxEnergyFactor] (planner/known_changes.hpp).
double planned_energy_factor(const planner::EnergyEstimator& e, const LearnOptions& o);
/// The multiplier to replan with when the estimate rejects `current` (the current plan's):
/// |mu_n - current| > z_trigger tau_n and |planned - current| >= min_change; empty otherwise.
std::optional<double> energy_replan_factor(const planner::EnergyEstimator& e, double current, const LearnOptions& o);

/// One leg flown between two decision points, as the planner sees it: the energy it took (the
/// UAV's reported energies) beside the energy model's mean for it and its relative per-leg sd.
struct FlownLeg {
  double measured_j = 0.0;
  double predicted_j = 0.0;  ///< mean power(v) l / v
  double model_cv = 0.0;     ///< sd power(v) / mean power(v)
  double length_m = 0.0;
  double speed_mps = 0.0;
};
/// The leg measured at the decision point after decision `last` (at tour node last.k), where
/// the UAV reports `energy_now_j`: a forward action's leg (energy before minus now), or a
/// rendezvous's return leg p -> a' (flown from a full battery: capacity minus now; its first
/// leg ends on the charger and is not seen). `announced`: the announced task point of leg
/// last.k (the UAV flew through it), or null. `power`: the scenario's power distributions at
/// best-endurance and best-range speed. Empty for a rendezvous without its point.
std::optional<FlownLeg> flown_leg(const common::World& w, const std::array<common::PowerDistribution, 2>& power,
                                  const planner::DecisionEvent& last, double energy_now_j,
                                  const common::ExtraTask* announced);

/// The UGV's patrol speed factor estimated from one interval between decision points
/// (docs/solver.md, "Replanning"): its patrol progress from `from` (where its patrol resumed:
/// its state at the last decision point, or the rendezvous node after the departure) to `to`
/// over `patrol_s` seconds of patrol, over what the scenario's speed covers in that time,
/// rounded to 1 / kPatrolFactorSteps (0.01: replans from a uniformly slower UGV share the cache;
/// n / 100 is the double of the decimal "0.nn") and clamped to [0, kMaxPatrolFactor]. Empty when
/// the patrol time is below kMinPatrolS.
inline constexpr double kPatrolFactorSteps = 100.0;
using planner::kMaxPatrolFactor;  // planner/known_changes.hpp
inline constexpr double kMinPatrolS = 1.0;
std::optional<double> estimate_patrol_factor(const common::UgvPatrol& patrol, const common::UgvState& from,
                                             const common::UgvState& to, double patrol_s);

class ReplanningDecider final : public Decider {
 public:
  /// `model`: the model `policy` was solved on; null: built again from the policy's scenario
  /// and discretization (deterministic: the same states, checked).
  ReplanningDecider(std::shared_ptr<const planner::Policy> policy, std::shared_ptr<const planner::Cmdp> model,
                    ReplanOptions opt = {});

  /// The initial policy's decision (the MissionPlanner decides through its current plan).
  planner::Decision decide(const planner::Situation& s) const override { return initial_->service.decide(s); }
  planner::Decision decide(const planner::Situation& s, common::PathTreeCache& trees) const override {
    return initial_->service.decide(s, &trees);
  }
  std::string name() const override;
  const common::World& world() const override { return *initial_->policy->world; }
  const ReplanningDecider* replanning() const override { return this; }

  const std::shared_ptr<const planner::PlanContext>& initial() const { return initial_; }
  planner::Replanner& replanner() const { return *replanner_; }
  const ReplanOptions& options() const { return opt_; }

 private:
  std::shared_ptr<const planner::PlanContext> initial_;
  std::unique_ptr<planner::Replanner> replanner_;  ///< thread-safe; mutable through a const decider
  ReplanOptions opt_;
};

}  // namespace rdv::mission
