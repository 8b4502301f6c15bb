#include "rdv/planner/replan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "rdv/common/error.hpp"
#include "rdv/common/risk_bound.hpp"

namespace rdv::planner {

using nlohmann::json;

namespace {

/// The risk-to-go and time-to-go of every state, flying `probs`: one backward pass over the
/// acyclic model for both, v(s) = sum_a pi(a | s) (own(c) + sum_s' P v(s')) with own = P_fail
/// and the cost, on both cores (backward_layers). The risk is clamped to 1 at the end.
struct ToGo {
  std::vector<double> risk;
  std::vector<double> time;
};
ToGo to_go(const Cmdp& m, const StochasticPolicy& probs) {
  if (probs.size() != static_cast<std::size_t>(m.state_count()))
    throw InputError("replanning: policy and model differ");
  ToGo v{std::vector<double>(probs.size(), 0.0), std::vector<double>(probs.size(), 0.0)};
  backward_layers(m, [&](int s_begin, int s_end) {
    for (int s = s_end - 1; s >= s_begin; --s) {
      double risk = 0.0;
      double time = 0.0;
      for (int a = 0; a < kNumActions; ++a) {
        const double pa = probs[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)];
        if (pa == 0.0) continue;
        const std::int64_t c = static_cast<std::int64_t>(s) * kNumActions + a;
        double ra = m.p_fail[static_cast<std::size_t>(c)];
        double ta = m.cost[static_cast<std::size_t>(c)];
        m.for_each_successor(c, [&](std::int32_t s2, double p) {
          ra += p * v.risk[static_cast<std::size_t>(s2)];
          ta += p * v.time[static_cast<std::size_t>(s2)];
        });
        risk += pa * ra;
        time += pa * ta;
      }
      v.risk[static_cast<std::size_t>(s)] = risk;
      v.time[static_cast<std::size_t>(s)] = time;
    }
  });
  for (double& x : v.risk) x = std::min(1.0, x);
  return v;
}

}  // namespace

std::vector<double> risk_to_go(const Cmdp& m, const StochasticPolicy& probs) { return to_go(m, probs).risk; }

ModelStart model_start(const Situation& s, const common::World& world, const Discretization& disc) {
  const auto& g = world.graph;
  ModelStart st;
  st.k = s.k;
  common::RoadPosition p = g.normalize(s.ugv.position);
  if (!p.at_node()) {
    // On the edge's lower-to-upper orientation, the offset rounded to the resolution (as the
    // model merges positions), so a start is a function of the discrete state.
    if (p.from > p.to) p = {p.to, p.from, g.edge_length(p.from, p.to) - p.offset_m};
    const double len = g.edge_length(p.from, p.to);
    p.offset_m = std::clamp(
        static_cast<double>(std::llround(p.offset_m / disc.ugv_resolution_m)) * disc.ugv_resolution_m, 0.0, len);
    p = g.normalize(p);
  }
  st.ugv = world.patrol.normalize({p, s.ugv.heading_task});
  st.battery_level = BatteryGrid{disc.battery_levels, world.scenario.uav.battery_j}.level_of(s.energy_j);
  return st;
}

ModelStart state_start(const Policy& policy, int state) {
  if (state < 0 || state >= policy.state_count()) throw InputError("state_start: no such state");
  const auto& u = policy.ugv[static_cast<std::size_t>(policy.state_g[static_cast<std::size_t>(state)])];
  // The rest of the tour has at most about as many states as the policy's model from epoch k on
  // (states are numbered by epoch, so their UGV states do not decrease).
  const auto first_g = policy.layer_g_begin[static_cast<std::size_t>(u.k)];
  const auto later = policy.state_g.end() - std::lower_bound(policy.state_g.begin(), policy.state_g.end(), first_g);
  return {u.k, u.ugv, policy.state_b[static_cast<std::size_t>(state)], nullptr, {}, policy.info.lambda, later};
}

PlanContext::PlanContext(std::shared_ptr<const Policy> p, const Cmdp& m) : policy(p), service(p) {
  if (policy->state_count() != m.state_count() || policy->ugv.size() != m.ugv.size())
    throw InputError("replanning: the policy (" + std::to_string(policy->state_count()) +
                     " states) was not solved on this model (" + std::to_string(m.state_count()) + " states)");
  auto v = to_go(m, policy->probs);
  risk_to_go = std::move(v.risk);
  time_to_go = std::move(v.time);
  next_g.resize(m.ugv_steps.size());
  for (std::size_t g = 0; g < m.ugv_steps.size(); ++g)
    for (std::size_t a = 0; a < kNumActions; ++a) next_g[g][a] = m.ugv_steps[g][a].next_g;
}

bool on_model(const Policy& p, const Decision& d) {
  return !d.off_model && d.state >= 0 && d.ugv_match_m <= p.disc.ugv_resolution_m;
}

const char* to_string(BudgetRule r) {
  switch (r) {
    case BudgetRule::kRiskToGo:
      return "risk_to_go";
    case BudgetRule::kPredictedState:
      return "predicted_state";
    case BudgetRule::kPredictedLower:
      return "predicted_state_lower_level";
    case BudgetRule::kMinRisk:
      return "min_risk";
    case BudgetRule::kLearnedFullTour:
      return "learned_full_tour";
  }
  return "?";
}

Budget replan_budget(const PlanContext& plan, const Decision& d, const std::optional<PlanStep>& last) {
  const Policy& p = *plan.policy;
  auto at = [&](BudgetRule rule, int st) {
    const double r = plan.risk_to_go[static_cast<std::size_t>(st)];
    return Budget{rule, r, std::min(1.0, r * (1.0 + kBudgetSlack)), st};
  };
  if (on_model(p, d)) return at(BudgetRule::kRiskToGo, d.state);
  if (last && last->state >= 0 && last->state < p.state_count()) {
    const int g_prev = p.state_g[static_cast<std::size_t>(last->state)];
    const int g = plan.next_g[static_cast<std::size_t>(g_prev)][static_cast<std::size_t>(last->action)];
    if (g >= 0 && p.ugv[static_cast<std::size_t>(g)].k == d.k) {
      for (int b = std::min(d.battery_level, p.battery.levels - 1); b >= 0; --b) {
        const int st = p.state_index(g, b);
        if (st < 0) continue;
        return at(b == d.battery_level ? BudgetRule::kPredictedState : BudgetRule::kPredictedLower, st);
      }
    }
  }
  return {BudgetRule::kMinRisk, 0.0, 0.0, -1};
}

std::optional<ReplanResult> reuse_restriction(const std::shared_ptr<const PlanContext>& plan, const Budget& b) {
  if (b.rule != BudgetRule::kRiskToGo || b.state < 0 || !plan->policy->occupied[static_cast<std::size_t>(b.state)])
    return std::nullopt;
  ReplanResult r;
  r.plan = plan;
  r.risk = plan->risk_to_go[static_cast<std::size_t>(b.state)];
  r.expected_time_s = plan->time_to_go[static_cast<std::size_t>(b.state)];
  r.solver = "restriction of the current policy (optimal from an occupied state)";
  r.reused = true;
  return r;
}

Replanner::Replanner(std::shared_ptr<const common::World> world, SolveOptions base, std::size_t cache_entries)
    : world_(std::move(world)), base_(std::move(base)), cache_entries_(cache_entries) {
  if (!world_) throw InputError("replanner: no scenario");
  const auto& sc = world_->scenario;
  power_ = std::make_shared<const std::array<common::PowerDistribution, 2>>(
      std::array<common::PowerDistribution, 2>{common::PowerDistribution(sc.energy, sc.uav.speed_be_mps),
                                               common::PowerDistribution(sc.energy, sc.uav.speed_br_mps)});
}

std::size_t Replanner::solves() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return solves_;
}

ReplanResult Replanner::solve_now(ModelStart start, double budget) {
  SolveOptions opt = base_;
  opt.delta = budget;
  start.power = power_;
  opt.start = start;
  const auto t0 = std::chrono::steady_clock::now();
  // The Lagrangian alone first: when its dual bound meets its policy's value (1e-9 relative),
  // that is the LP optimum, certified without CLP (as ModelSolver certifies LPs too large for
  // CLP); otherwise the full solve, CLP's certificate included.
  SolveResult res = solve_lagrangian_only(world_, opt);
  bool certified = res.status == SolveStatus::kInfeasible;
  if (res.status == SolveStatus::kOptimal) {
    const double value = res.policy->info.expected_time_s;
    certified = std::abs(value - res.lagrangian.lower_bound) <= 1e-9 * std::abs(value);
  }
  std::string solver = "lagrangian (certified by the dual bound)";
  if (!certified) {
    res = planner::solve(world_, opt);
    solver = res.policy->info.solver;
  }
  if (res.status == SolveStatus::kLpFailed)
    throw Error("replanning: the solve from k = " + std::to_string(start.k) + " did not prove optimality (" +
                res.policy->info.status + ")");
  ReplanResult r;
  r.plan = std::make_shared<const PlanContext>(res.policy, *res.model);
  r.status = res.status;
  r.risk = res.policy->info.risk;
  r.expected_time_s = res.policy->info.expected_time_s;
  r.min_risk = res.policy->info.min_risk;
  r.solver = solver;
  r.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::size_t Replanner::full_tour_solves() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return full_tour_solves_;
}

std::shared_ptr<const PlanContext> Replanner::full_tour(double energy_factor, double delta) {
  const auto key = std::make_pair(energy_factor, delta);
  std::promise<std::shared_ptr<const PlanContext>> promise;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (const auto it = full_tours_.find(key); it != full_tours_.end()) {
      const auto done = it->second;  // another thread may still be solving it
      lock.unlock();
      return done.get();
    }
    ++full_tour_solves_;
    full_tours_.emplace(key, promise.get_future().share());
  }
  try {
    SolveOptions opt = base_;
    opt.delta = std::clamp(delta, common::kRiskBoundMin, common::kRiskBoundMax);
    opt.start = ModelStart{};
    opt.start.power = power_;
    opt.start.known.energy_factor = energy_factor;
    // As solve_now: the Lagrangian's certificate when its dual bound meets its value, else CLP's.
    SolveResult res = solve_lagrangian_only(world_, opt);
    bool certified = res.status == SolveStatus::kInfeasible;
    if (res.status == SolveStatus::kOptimal) {
      const double value = res.policy->info.expected_time_s;
      certified = std::abs(value - res.lagrangian.lower_bound) <= 1e-9 * std::abs(value);
    }
    if (!certified) res = planner::solve(world_, opt);
    if (res.status == SolveStatus::kLpFailed)
      throw Error("learning: the full-tour solve with energy factor " + std::to_string(energy_factor) +
                  " did not prove optimality (" + res.policy->info.status + ")");
    auto plan = std::make_shared<const PlanContext>(res.policy, *res.model);
    promise.set_value(plan);
    return plan;
  } catch (...) {
    promise.set_exception(std::current_exception());
    std::lock_guard<std::mutex> lock(mutex_);
    full_tours_.erase(key);
    throw;
  }
}

ReplanResult Replanner::solve(const Situation& s, double budget, const KnownChanges& known) {
  ModelStart start = model_start(s, *world_, base_.disc);
  start.known = known;
  return solve(start, budget);
}

ReplanResult Replanner::solve(const ModelStart& start, double budget) {
  if (!std::isfinite(budget)) throw InputError("replanning: the risk budget is not finite");
  if (!start.ugv) throw InputError("replanning: the model start needs the UGV state");
  budget = std::clamp(budget, common::kRiskBoundMin, common::kRiskBoundMax);
  const auto& pos = start.ugv->position;
  // Live starts are quantized (model_start), built ones are the model's own: equal keys, equal models.
  // The known changes from k on: those of earlier legs do not change the model.
  std::vector<double> known{start.known.ugv_patrol_factor, start.known.energy_factor};
  for (const auto& t : start.known.from_node(start.k).tasks) known.insert(known.end(), {double(t.after_k), t.xy.x, t.xy.y});
  const Key key{start.k,       pos.from, pos.to, pos.offset_m, start.ugv->heading_task, start.battery_level, budget,
                start.lambda_hint, known};
  std::promise<ReplanResult> promise;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (const auto it = cache_.find(key); it != cache_.end()) {
      const auto done = it->second;  // another thread may still be solving it
      lock.unlock();
      ReplanResult r = done.get();
      r.solve_s = 0.0;
      r.cached = true;
      return r;
    }
    ++solves_;
    if (cache_entries_ > 0) {
      cache_.emplace(key, promise.get_future().share());
      order_.push_back(key);
      if (order_.size() > cache_entries_) {  // a thread waiting on it holds its own future
        cache_.erase(order_.front());
        order_.erase(order_.begin());
      }
    }
  }
  if (cache_entries_ == 0) return solve_now(start, budget);
  try {
    ReplanResult r = solve_now(start, budget);
    promise.set_value(r);
    return r;
  } catch (...) {
    promise.set_exception(std::current_exception());
    std::lock_guard<std::mutex> lock(mutex_);
    cache_.erase(key);
    order_.erase(std::remove(order_.begin(), order_.end(), key), order_.end());
    throw;
  }
}

SituationFile situation_file_from_json(const json& j, const common::World& world) {
  SituationFile f;
  f.situation = situation_from_json(j, world);
  if (!j.contains("time_s")) throw InputError("missing field time_s (the sim time of the situation [s])");
  if (!j["time_s"].is_number()) throw InputError("time_s must be a number");
  f.time_s = j["time_s"].get<double>();
  if (!(std::isfinite(f.time_s) && f.time_s >= 0.0))
    throw InputError("time_s = " + j["time_s"].dump() + " must be finite and >= 0");
  if (!j.contains("risk_budget"))
    throw InputError("missing field risk_budget (the risk the rest of the tour may take, in [0, 1])");
  if (!j["risk_budget"].is_number()) throw InputError("risk_budget must be a number");
  f.risk_budget = j["risk_budget"].get<double>();
  if (!common::is_risk_bound(f.risk_budget))
    throw InputError("risk_budget = " + j["risk_budget"].dump() + " is outside [0, 1]");
  if (j.contains("known")) f.known = known_changes_from_json(j["known"], world, f.situation.k);
  return f;
}

KnownChanges known_changes_from_json(const json& j, const common::World& world, int k) {
  if (!j.is_object())
    throw InputError("known must be an object {\"tasks\": [\"new_task:K:X:Y\", ...], \"ugv_patrol_factor\": F}");
  for (const auto& [key, value] : j.items())
    if (key != "tasks" && key != "ugv_patrol_factor" && key != "patrol_factor_estimate" && key != "energy_factor" &&
        key != "energy_estimate")
      throw InputError("known." + key + ": unknown field (known has tasks, ugv_patrol_factor and energy_factor)");
  KnownChanges known;
  if (j.contains("energy_factor")) {
    const json& f = j["energy_factor"];
    if (!f.is_number()) throw InputError("known.energy_factor must be a number");
    known.energy_factor = f.get<double>();
    if (!(known.energy_factor >= kMinEnergyFactor && known.energy_factor <= kMaxEnergyFactor))
      throw InputError("known.energy_factor = " + f.dump() + " is outside [" + json(kMinEnergyFactor).dump() + ", " +
                       json(kMaxEnergyFactor).dump() + "] (the UAV's leg energy over the energy model's)");
  }
  if (j.contains("ugv_patrol_factor")) {
    const json& f = j["ugv_patrol_factor"];
    if (!f.is_number()) throw InputError("known.ugv_patrol_factor must be a number");
    known.ugv_patrol_factor = f.get<double>();
    if (!(known.ugv_patrol_factor >= 0.0 && known.ugv_patrol_factor <= kMaxPatrolFactor))
      throw InputError("known.ugv_patrol_factor = " + f.dump() + " is outside [0, " + json(kMaxPatrolFactor).dump() +
                       "] (the UGV's patrol speed over the scenario's)");
  }
  if (j.contains("tasks")) {
    const json& tasks = j["tasks"];
    if (!tasks.is_array()) throw InputError("known.tasks must be an array of \"new_task:K:X:Y\" specs");
    common::Disturbances d;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const std::string at = "known.tasks[" + std::to_string(i) + "]";
      if (!tasks[i].is_string()) throw InputError(at + " must be a \"new_task:K:X:Y\" spec string");
      const std::string spec = tasks[i].get<std::string>();
      try {
        common::add_disturbance(d, spec);
        common::check_disturbances(d, world.scenario);
      } catch (const InputError& e) {
        throw InputError(at + ": " + e.what());
      }
      const common::ExtraTask t = d.extra_tasks.empty() ? common::ExtraTask{} : d.extra_tasks.back();
      if (d.extra_tasks.size() != i + 1 || !t.announced)
        throw InputError(at + ": \"" + spec + "\" is not an announced task point (new_task:K:X:Y): only those are known");
      if (t.after_k < k)
        throw InputError(at + ": \"" + spec + "\" is on the leg from tour node " + std::to_string(t.after_k) +
                         ", before the situation's k = " + std::to_string(k) + " (a model from k never flies it)");
      known.tasks.push_back(t);
    }
  }
  return known;
}

}  // namespace rdv::planner
