#pragma once

// The paper's greedy baselines (§V-C): always best-range speed; rendezvous (at best-range
// speed, at the point of the paper's Problem 2 from the live positions) when the state of
// charge at a task node is below a threshold.

#include <memory>
#include <string>

#include "rdv/mission/simulation.hpp"

namespace rdv::mission {

class GreedyDecider final : public Decider {
 public:
  /// `threshold` is a state of charge in [0, 1]: rendezvous when energy / E < threshold.
  GreedyDecider(std::shared_ptr<const common::World> world, double threshold);

  planner::Decision decide(const planner::Situation& s) const override;
  planner::Decision decide(const planner::Situation& s, common::PathTreeCache& trees) const override;
  std::string name() const override;  ///< "greedy-40" for threshold 0.4
  const common::World& world() const override { return *world_; }
  double threshold() const { return threshold_; }

 private:
  planner::Decision decide_with(const planner::Situation& s, common::PathTreeCache* trees) const;

  std::shared_ptr<const common::World> world_;
  double threshold_;
  std::vector<common::LegDistances> legs_;  ///< [k]: the rendezvous point's UAV distances of leg k
};

}  // namespace rdv::mission
