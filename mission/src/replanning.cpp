#include "rdv/mission/replanning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rdv/common/error.hpp"

namespace rdv::mission {

namespace {
std::shared_ptr<const planner::PlanContext> initial_plan(std::shared_ptr<const planner::Policy> policy,
                                                         std::shared_ptr<const planner::Cmdp> model) {
  if (!policy) throw InputError("replanning needs a policy");
  if (!model) {
    // The policy's own start: s0 for a mission's policy, the live state for one of
    // `solve --from` (its first UGV state and its state 0).
    const planner::ModelStart start{policy->ugv.front().k, policy->ugv.front().ugv, policy->state_b.front(), nullptr, {}};
    model = std::make_shared<const planner::Cmdp>(planner::build_cmdp(policy->world, policy->disc, start));
  }
  return std::make_shared<const planner::PlanContext>(policy, *model);
}
}  // namespace

std::optional<double> estimate_patrol_factor(const common::UgvPatrol& patrol, const common::UgvState& from,
                                             const common::UgvState& to, double patrol_s) {
  if (!(patrol_s >= kMinPatrolS)) return std::nullopt;
  const double f = patrol.progress_m(from, to) / (patrol.speed_mps() * patrol_s);
  return std::clamp(static_cast<double>(std::llround(f * kPatrolFactorSteps)) / kPatrolFactorSteps, 0.0, kMaxPatrolFactor);
}

ReplanningDecider::ReplanningDecider(std::shared_ptr<const planner::Policy> policy,
                                     std::shared_ptr<const planner::Cmdp> model, ReplanOptions opt)
    : initial_(initial_plan(policy, std::move(model))), opt_(opt) {
  if (opt_.every < 0) throw InputError("--replan-every must be >= 0");
  planner::SolveOptions base;
  base.disc = policy->disc;
  replanner_ = std::make_unique<planner::Replanner>(policy->world, base, opt_.cache_entries);
}

std::string ReplanningDecider::name() const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "cmdp(delta=%g, replanning%s)", initial_->policy->info.delta,
                opt_.every > 0 ? (", every " + std::to_string(opt_.every)).c_str() : "");
  return buf;
}

}  // namespace rdv::mission
