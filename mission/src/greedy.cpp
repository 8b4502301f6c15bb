#include "rdv/mission/greedy.hpp"

#include <cmath>
#include <cstdio>

#include "rdv/common/error.hpp"

namespace rdv::mission {

GreedyDecider::GreedyDecider(std::shared_ptr<const common::World> world, double threshold)
    : world_(std::move(world)), threshold_(threshold) {
  if (!world_) throw InputError("greedy decider needs a scenario");
  if (!(threshold >= 0.0 && threshold <= 1.0)) throw InputError("greedy threshold must be in [0, 1]");
  const auto& sc = world_->scenario;
  for (int k = 0; k < sc.legs(); ++k)
    legs_.push_back(common::leg_distances(world_->graph, sc.tour_point(k), sc.tour_point(k + 1)));
}

std::string GreedyDecider::name() const {
  char buf[32];
  std::snprintf(buf, sizeof buf, "greedy-%g", std::round(threshold_ * 1000.0) / 10.0);
  return buf;
}

planner::Decision GreedyDecider::decide(const planner::Situation& s) const { return decide_with(s, nullptr); }

planner::Decision GreedyDecider::decide(const planner::Situation& s, common::PathTreeCache& trees) const {
  return decide_with(s, &trees);
}

planner::Decision GreedyDecider::decide_with(const planner::Situation& s, common::PathTreeCache* trees) const {
  using planner::Action;
  const auto& w = *world_;
  const auto& sc = w.scenario;
  if (s.k < 0 || s.k >= sc.legs()) throw InputError("k = " + std::to_string(s.k) + " is outside the tour");
  if (!std::isfinite(s.energy_j)) throw InputError("energy_j must be finite");
  planner::Decision d;
  d.k = s.k;
  const double soc = s.energy_j / sc.uav.battery_j;
  d.action = soc < threshold_ ? Action::kRendezvousBr : Action::kForwardBr;
  d.probabilities[static_cast<std::size_t>(d.action)] = 1.0;
  if (planner::is_rendezvous(d.action)) {
    std::optional<common::ShortestPathTree> own;
    const auto& tree = common::tree_from(w.graph, w.graph.normalize(s.ugv.position), trees, own);
    d.rendezvous =
        common::solve_rendezvous(w.graph, tree, legs_[static_cast<std::size_t>(s.k)], sc.uav.speed_br_mps, sc.ugv.speed_mps);
  }
  return d;
}

}  // namespace rdv::mission
