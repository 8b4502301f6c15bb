#include "rdv/mission/replanning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"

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

LearnOptions learn_options(const std::string& mode) {
  LearnOptions o;
  if (mode == "off") return o;
  if (mode != "on" && mode != "conservative")
    throw InputError("--learn-energy must be on, conservative or off, got \"" + mode + "\"");
  o.on = true;
  if (mode == "conservative") o.z_plan = kConservativeZ;
  return o;
}

double planned_energy_factor(const planner::EnergyEstimator& e, const LearnOptions& o) {
  // Rounded up (a bound): the 1e-9 keeps a bound that is a multiple of 0.01 in its last bits on it.
  const double steps = std::ceil(e.bound(o.z_plan) * kEnergyFactorSteps - 1e-9);
  return std::clamp(steps / kEnergyFactorSteps, planner::kMinEnergyFactor, planner::kMaxEnergyFactor);
}

std::optional<double> energy_replan_factor(const planner::EnergyEstimator& e, double current, const LearnOptions& o) {
  if (!(std::abs(e.mean() - current) > o.z_trigger * e.sd())) return std::nullopt;
  const double f = planned_energy_factor(e, o);
  if (!(std::abs(f - current) >= o.min_change - 1e-12)) return std::nullopt;
  return f;
}

std::optional<FlownLeg> flown_leg(const common::World& w, const std::array<common::PowerDistribution, 2>& power,
                                  const planner::DecisionEvent& last, double energy_now_j,
                                  const common::ExtraTask* announced) {
  const auto& sc = w.scenario;
  const planner::Action a = last.decision.action;
  const bool br = planner::is_best_range(a);
  planner::KnownChanges through;  // the announced task point of leg last.k, which the UAV flew through
  if (announced) through.tasks.push_back(*announced);
  const common::Vec2 to = sc.tour_point(last.k + 1);
  FlownLeg leg;
  leg.speed_mps = common::uav_speed(sc, br);
  if (planner::is_rendezvous(a)) {
    if (!last.decision.rendezvous) return std::nullopt;
    leg.length_m = through.flight_into_m(last.k, last.decision.rendezvous->xy, to);
    leg.measured_j = sc.uav.battery_j - energy_now_j;
  } else {
    leg.length_m = through.flight_into_m(last.k, sc.tour_point(last.k), to);
    leg.measured_j = last.energy_j - energy_now_j;
  }
  const common::PowerDistribution& p = power[br ? 1 : 0];
  leg.predicted_j = p.mean_w() * leg.length_m / leg.speed_mps;
  leg.model_cv = p.sd_w() / p.mean_w();
  return leg;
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
  std::snprintf(buf, sizeof buf, "cmdp(delta=%g, replanning%s%s)", initial_->policy->info.delta,
                opt_.every > 0 ? (", every " + std::to_string(opt_.every)).c_str() : "",
                opt_.learn.on ? ", learning energy" : "");
  return buf;
}

}  // namespace rdv::mission
