#include "rdv/planner/solve.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <thread>
#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/risk_bound.hpp"
#include "rdv/planner/lp.hpp"
#include "rdv/planner/lp_checks.hpp"
#include "rdv/planner/model_size.hpp"
#include "rdv/planner/risk_bound.hpp"

namespace rdv::planner {

const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOptimal: return "optimal";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kLpFailed: return "lp_failed";
  }
  return "?";
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The Lagrangian's answer as per-state action probabilities: the min-risk policy when
/// infeasible, else the mixed policy (base, and mix_action with probability theta in
/// mix_state), or the feasible pure policy when nothing is mixed.
StochasticPolicy lagrangian_probs(const Cmdp& m, const LagrangianResult& lag) {
  const auto n = static_cast<std::size_t>(m.state_count());
  StochasticPolicy probs(n, std::array<double, kNumActions>{});
  const bool mixed = lag.status != LagrangianStatus::kInfeasible && lag.mixed.mix_state >= 0;
  const auto& base = lag.status == LagrangianStatus::kInfeasible ? lag.min_risk.action
                     : mixed                                      ? lag.mixed.base
                                                                  : lag.feasible.action;
  for (std::size_t s = 0; s < n; ++s) probs[s][base[s]] = 1.0;
  if (mixed) {
    auto& row = probs[static_cast<std::size_t>(lag.mixed.mix_state)];
    row = {};
    row[base[static_cast<std::size_t>(lag.mixed.mix_state)]] += 1.0 - lag.mixed.theta;
    row[lag.mixed.mix_action] += lag.mixed.theta;
  }
  return probs;
}

/// The occupancy y(s, a) = x(s) pi(a | s) of a stochastic policy, and its value.
std::vector<double> occupancy_columns(const Cmdp& m, const StochasticPolicy& probs, PolicyValue* value) {
  std::vector<double> x;
  const PolicyValue v = evaluate(m, probs, &x);
  if (value) *value = v;
  std::vector<double> y(probs.size() * kNumActions, 0.0);
  for (std::size_t s = 0; s < probs.size(); ++s)
    for (std::size_t a = 0; a < kNumActions; ++a) y[s * kNumActions + a] = x[s] * probs[s][a];
  return y;
}

/// The Lagrangian's mixed (or pure) policy as the result, without CLP.
SolveResult lagrangian_result(std::shared_ptr<const Cmdp> model, LagrangianResult lag, PolicyInfo info,
                              Clock::time_point t0) {
  SolveResult res;
  res.model = model;
  info.min_risk = lag.min_risk.value.risk;
  info.lambda = lag.lambda;
  info.lagrangian_lower_bound = lag.lower_bound;
  const bool infeasible = lag.status == LagrangianStatus::kInfeasible;
  res.status = infeasible ? SolveStatus::kInfeasible : SolveStatus::kOptimal;
  info.status = infeasible ? "infeasible" : "optimal";
  PolicyValue v;
  const auto y = occupancy_columns(*model, lagrangian_probs(*model, lag), &v);
  info.risk = v.risk;
  info.expected_time_s = v.expected_time_s;
  info.expected_rendezvous = v.expected_rendezvous;
  info.timings.total_s = since(t0);
  res.lagrangian = std::move(lag);
  auto policy = std::make_shared<Policy>(Policy::from_occupancy(*model, y, res.lagrangian.min_risk, info));
  if (!infeasible) {  // risk <= delta exactly as computed (risk_bound.hpp)
    v = enforce_risk_bound(*model, info.delta, policy->probs, policy->min_risk_action);
    policy->info.risk = v.risk;
    policy->info.expected_time_s = v.expected_time_s;
    policy->info.expected_rendezvous = v.expected_rendezvous;
    if (v.risk > info.delta) {
      res.status = SolveStatus::kInfeasible;
      policy->info.status = "infeasible";
      policy->info.min_risk = v.risk;
    }
  }
  res.policy = std::move(policy);
  return res;
}

/// The Lagrangian's mixed (or pure) policy as the result, without CLP, when its value equals
/// the dual bound (to 1e-9 relative; status kLpFailed and "uncertified" otherwise).
SolveResult certified_by_dual_bound(std::shared_ptr<const Cmdp> model, LagrangianResult lag, PolicyInfo info,
                                    Clock::time_point t0) {
  auto out = lagrangian_result(std::move(model), std::move(lag), std::move(info), t0);
  const double value = out.policy->info.expected_time_s;
  if (out.status == SolveStatus::kOptimal && !(std::abs(value - out.lagrangian.lower_bound) <= 1e-9 * std::abs(value))) {
    out.status = SolveStatus::kLpFailed;
    auto p = std::make_shared<Policy>(*out.policy);
    p->info.status = "uncertified";
    out.policy = std::move(p);
  }
  return out;
}

}  // namespace

SolveResult solve_lagrangian_only(std::shared_ptr<const common::World> world, const SolveOptions& opt) {
  common::check_risk_bound(opt.delta, "delta");
  guard_model_size(world, opt.disc, opt.max_memory_bytes, opt.max_time_s, opt.delta);
  const auto t0 = Clock::now();
  PolicyInfo info;
  info.delta = opt.delta;
  info.solver = "lagrangian";
  auto model =
      std::make_shared<Cmdp>(build_cmdp(world, opt.disc, opt.start, opt.progress, opt.progress_states));
  info.timings.transitions_s = since(t0);
  const auto t1 = Clock::now();
  auto lag = solve_lagrangian(*model, opt.delta, 1e-12, nullptr, opt.progress, opt.progress_passes);
  info.timings.lagrangian_s = since(t1);
  return lagrangian_result(std::move(model), std::move(lag), info, t0);
}

ModelSolver::ModelSolver(std::shared_ptr<const common::World> world, const SolveOptions& opt) : opt_(opt) {
  // Before anything large is allocated.
  guard_model_size(world, opt.disc, opt.max_memory_bytes, opt.max_time_s, opt.delta);
  const auto t = Clock::now();
  model_ = std::make_shared<Cmdp>(build_cmdp(std::move(world), opt.disc, opt.start, opt.progress, opt.progress_states));
  build_s_ = since(t);
  check_lp_coefficients(*model_);  // a clear error instead of CLP's assertion abort
}

ModelSolver::~ModelSolver() = default;

SolveResult ModelSolver::solve(double delta) {
  common::check_risk_bound(delta, "delta");
  // The model is built once: its time is reported (and counted in total_s) by the first solve.
  const double build_s = std::exchange(build_s_, 0.0);
  const auto t_start = Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(build_s));
  SolveResult res;
  PolicyInfo info;
  info.delta = delta;
  const auto& model = model_;
  res.model = model;
  info.timings.transitions_s = build_s;

  auto t = Clock::now();
  const bool warm = opt_.method == SolveMethod::kWarm;
  // A cold start holds every column: the limit is on the LP CLP was measured with (kSparseRisk).
  const std::int64_t nnz = warm ? 0 : CmdpLp::nonzeros(*model, LpForm::kSparseRisk);
  if (nnz > CmdpLp::kMaxNonzeros || delta < kMinClpDelta) {
    // Too large for CLP (see kMaxNonzeros), or delta below CLP's tolerance (kMinClpDelta): the
    // Lagrangian's dual bound is the certificate.
    t = Clock::now();
    auto lag = solve_lagrangian(*model, delta, 1e-12, &cache_, opt_.progress, opt_.progress_passes);
    info.timings.lagrangian_s = since(t);
    info.lp = CmdpLp::shape(*model);
    info.solver = nnz > CmdpLp::kMaxNonzeros
                      ? "lagrangian (LP of " + std::to_string(nnz) + " nonzeros: above CLP's limit of " +
                            std::to_string(CmdpLp::kMaxNonzeros) + ", certified by the dual bound)"
                      : "lagrangian (delta below CLP's tolerance, certified by the dual bound)";
    return certified_by_dual_bound(model, std::move(lag), info, t_start);
  }

  // The first solve sets the LP up on a second thread while the Lagrangian runs (both only read
  // the model): the cold LP whole; the warm one's rows and hubs, its columns being the
  // Lagrangian's basis (LpColumns::kPriced: loaded by solve_warm, its time added to lp_load_s).
  // Later solves move the risk row's bound. Each phase's time is its own duration; they
  // overlap, so they add up to more than total_s.
  std::exception_ptr load_error;
  std::thread loader;
  if (!lp_) {
    loader = std::thread([&] {
      try {
        const auto t_load = Clock::now();
        lp_ = std::make_unique<CmdpLp>(*model, delta, LpForm::kHubs, warm ? LpColumns::kPriced : LpColumns::kAll);
        info.timings.lp_load_s = since(t_load);
      } catch (...) {
        load_error = std::current_exception();
      }
    });
  } else {
    lp_->set_delta(delta);
  }
  t = Clock::now();
  try {
    res.lagrangian = solve_lagrangian(*model, delta, 1e-12, &cache_, opt_.progress, opt_.progress_passes);
  } catch (...) {
    if (loader.joinable()) loader.join();
    throw;
  }
  info.timings.lagrangian_s = since(t);
  if (loader.joinable()) loader.join();
  if (load_error) std::rethrow_exception(load_error);
  const auto& lag = res.lagrangian;
  info.min_risk = lag.min_risk.value.risk;
  info.lambda = lag.lambda;
  info.lagrangian_lower_bound = lag.lower_bound;

  if (lag.status == LagrangianStatus::kInfeasible) {
    res.status = SolveStatus::kInfeasible;
    info.status = "infeasible";
    info.solver = "lagrangian";
    const auto& v = lag.min_risk.value;
    info.risk = v.risk;
    info.expected_time_s = v.expected_time_s;
    info.expected_rendezvous = v.expected_rendezvous;
    std::vector<double> y(static_cast<std::size_t>(model->column_count()), 0.0);
    info.timings.total_s = since(t_start);
    // One-hot on the min-risk action everywhere (occupancy is irrelevant for a fallback).
    for (int s = 0; s < model->state_count(); ++s)
      y[static_cast<std::size_t>(s) * kNumActions + lag.min_risk.action[static_cast<std::size_t>(s)]] = 1.0;
    res.policy = std::make_shared<Policy>(Policy::from_occupancy(*model, y, lag.min_risk, info));
    return res;
  }

  info.lp = lp_->size();
  if (warm) {  // a basis CLP cannot factorize (CmdpLp::kMaxBasisSize): the dual bound certifies
    const bool mixed = lag.mixed.mix_state >= 0;
    const std::int64_t basis = lp_->basis_size(mixed ? lag.mixed.base : lag.feasible.action, lag.mixed.mix_state,
                                               lag.mixed.mix_action);
    if (basis > opt_.max_clp_basis) {
      info.solver = "lagrangian (basis of " + std::to_string(basis) + " rows and entries: above CLP's limit of " +
                    std::to_string(opt_.max_clp_basis) + ", certified by the dual bound)";
      return certified_by_dual_bound(model, std::move(res.lagrangian), info, t_start);
    }
  }

  // The Lagrangian's vertex (the policy randomizing in at most one state) is the answer whenever
  // CLP certifies its value, which is every case measured: its policy and that policy's value
  // are built on the second core while CLP runs, and dropped if CLP's optimum differs. The value
  // is that of a forward pass over pi, made <= delta exactly as computed when the mix's rounding
  // left it above (risk_bound.hpp). Both threads only read the model. Declared before the
  // thread, so that they outlive it.
  const bool lag_vertex = warm && (lag.status == LagrangianStatus::kUnconstrained || lag.mixed.mix_state >= 0);
  std::shared_ptr<Policy> vertex_policy;
  PolicyValue vertex_value;
  std::exception_ptr vertex_error;
  std::jthread vertex_builder;  // joined when it goes out of scope, also on an exception
  if (lag_vertex) {
    vertex_builder = std::jthread([&] {
      try {
        const auto y = occupancy_columns(*model, lagrangian_probs(*model, lag), nullptr);
        auto p = std::make_shared<Policy>(Policy::from_occupancy(*model, y, lag.min_risk, PolicyInfo{}));
        vertex_value = enforce_risk_bound(*model, delta, p->probs, p->min_risk_action);
        vertex_policy = std::move(p);
      } catch (...) {
        vertex_error = std::current_exception();
      }
    });
  }

  LpSolution sol;
  lp_->set_progress(opt_.progress);
  if (opt_.method == SolveMethod::kCold)
    sol = lp_->solve_cold();
  else if (lag.mixed.mix_state >= 0)
    sol = lp_->solve_warm(lag.mixed.base, lag.mixed.mix_state, lag.mixed.mix_action);
  else
    sol = lp_->solve_warm(lag.feasible.action);
  info.timings.lp_solve_s = sol.solve_s;
  info.timings.lp_load_s += sol.load_s;
  info.lp_loaded = sol.loaded;
  info.lp_pricing_rounds = sol.pricing_rounds;
  info.lp_iterations = sol.iterations;
  info.lp_objective = sol.objective;
  info.solver = opt_.method == SolveMethod::kWarm ? "lagrangian+clp-warm" : "clp-cold";
  res.lp_status = sol.status;
  if (vertex_builder.joinable()) vertex_builder.join();
  if (sol.status != LpStatus::kOptimal) {
    res.status = SolveStatus::kLpFailed;
    info.status = to_string(sol.status);
    info.timings.total_s = since(t_start);
    res.policy = std::make_shared<Policy>(Policy::from_occupancy(*model, sol.y, lag.min_risk, info));
    return res;
  }
  // CLP has certified the optimum. When it agrees with the Lagrangian's exact vertex, that
  // vertex is the policy: its risk is exactly delta, free of the simplex's tolerances.
  // Otherwise CLP's occupancy is.
  std::shared_ptr<Policy> policy;
  PolicyValue v;
  const double lag_value = lag.status == LagrangianStatus::kUnconstrained ? lag.feasible.value.expected_time_s
                                                                          : lag.mixed.value.expected_time_s;
  const bool lag_exact = lag_vertex && std::abs(sol.objective - lag_value) <= 1e-7 * std::abs(lag_value);
  if (lag_exact) {
    if (vertex_error) std::rethrow_exception(vertex_error);
    info.solver = "lagrangian+clp-warm (certified)";
    policy = std::move(vertex_policy);
    policy->info = info;
    v = vertex_value;
  } else {
    policy = std::make_shared<Policy>(Policy::from_occupancy(*model, sol.y, lag.min_risk, info));
    // The policy's own value, from a forward pass over pi (not the LP's occupancy), made <= delta
    // exactly as computed when CLP's tolerances left it above (risk_bound.hpp).
    v = enforce_risk_bound(*model, delta, policy->probs, policy->min_risk_action);
  }
  policy->info.risk = v.risk;
  policy->info.expected_time_s = v.expected_time_s;
  policy->info.expected_rendezvous = v.expected_rendezvous;
  policy->info.status = "optimal";
  policy->info.timings.total_s = since(t_start);
  res.status = SolveStatus::kOptimal;
  if (v.risk > delta) {  // even the min-risk policy is above delta as computed
    res.status = SolveStatus::kInfeasible;
    policy->info.status = "infeasible";
    policy->info.min_risk = v.risk;
  }
  res.policy = std::move(policy);
  return res;
}

SolveResult solve(std::shared_ptr<const common::World> world, const SolveOptions& opt) {
  common::check_risk_bound(opt.delta, "delta");
  return ModelSolver(std::move(world), opt).solve(opt.delta);
}

}  // namespace rdv::planner
