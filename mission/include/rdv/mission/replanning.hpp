#pragma once

// The CMDP policy with replanning from the live state (docs/solver.md, "Replanning"): the
// MissionPlanner flies the initial policy and, when a decision point is off-model, after a
// vehicle's rendezvous request changed the plan, or every K tour nodes, solves the model of
// the rest of the tour from the live situation with the risk budget of planner/replan.hpp and
// flies the new policy from there. The decider itself holds no mission state (each mission's
// current plan lives in its MissionPlanner), so one ReplanningDecider serves parallel trials;
// its Replanner caches the replans by discrete start state and budget.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "rdv/mission/decider.hpp"
#include "rdv/planner/replan.hpp"

namespace rdv::mission {

/// --replan on|off and --replan-every K.
struct ReplanOptions {
  int every = 0;                    ///< also replan at tour nodes k = K, 2K, ... (0: never on a schedule)
  std::size_t cache_entries = 256;  ///< plans the Replanner keeps (by discrete start state and budget)
};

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
