#pragma once

// What the mission planner decides through: the CMDP's DecisionService (CmdpDecider) or a
// baseline (greedy.hpp). The same Decider drives `rdv_plan simulate/evaluate/compare` and can
// drive the planner process.

#include <memory>
#include <string>

#include "rdv/common/world.hpp"
#include "rdv/planner/decision.hpp"

namespace rdv::mission {

class ReplanningDecider;

/// Anything that answers live situations. Implementations must be pure functions of the
/// situation (const, thread-safe), so trials can run in parallel.
class Decider {
 public:
  virtual ~Decider() = default;
  virtual planner::Decision decide(const planner::Situation& s) const = 0;
  /// The same decision, with `trees`, the calling thread's cache of shortest-path trees of
  /// world().graph (common::PathTreeCache: a pure speed-up); by default not used.
  virtual planner::Decision decide(const planner::Situation& s, common::PathTreeCache& trees) const {
    (void)trees;
    return decide(s);
  }
  virtual std::string name() const = 0;
  virtual const common::World& world() const = 0;
  /// A decider whose MissionPlanner replans from the live state (replanning.hpp); null: none.
  virtual const ReplanningDecider* replanning() const { return nullptr; }
};

/// The CMDP policy, through the one DecisionService (docs/solver.md, "Decision service").
class CmdpDecider final : public Decider {
 public:
  explicit CmdpDecider(std::shared_ptr<const planner::Policy> policy);
  planner::Decision decide(const planner::Situation& s) const override { return service_.decide(s); }
  planner::Decision decide(const planner::Situation& s, common::PathTreeCache& trees) const override {
    return service_.decide(s, &trees);
  }
  std::string name() const override;
  const common::World& world() const override { return *service_.policy().world; }
  const planner::DecisionService& service() const { return service_; }
  const std::shared_ptr<const planner::Policy>& policy() const { return policy_; }

 private:
  std::shared_ptr<const planner::Policy> policy_;
  planner::DecisionService service_;
};

}  // namespace rdv::mission
