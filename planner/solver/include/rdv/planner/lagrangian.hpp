#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "rdv/planner/cmdp.hpp"

namespace rdv::planner {

/// Risk, expected time and expected number of rendezvous of a policy, from one forward pass.
struct PolicyValue {
  double risk = 0.0;
  double expected_time_s = 0.0;
  double expected_rendezvous = 0.0;
};

/// A deterministic policy: one action per state.
struct PurePolicy {
  std::vector<std::uint8_t> action;
  PolicyValue value;
};

/// Per-state action probabilities (rows sum to 1), in the fixed action order.
using StochasticPolicy = std::vector<std::array<double, kNumActions>>;

PolicyValue evaluate(const Cmdp& m, const std::vector<std::uint8_t>& actions);
PolicyValue evaluate(const Cmdp& m, const StochasticPolicy& probs, std::vector<double>* occupancy = nullptr);

/// The policy minimizing expected time + lambda * failure probability (one backward pass over
/// the acyclic model). Ties go to the lower failure probability, then the lower action index.
PurePolicy best_response(const Cmdp& m, double lambda);

/// The policy minimizing the failure probability; ties go to the shorter expected time.
PurePolicy min_risk_policy(const Cmdp& m);

enum class LagrangianStatus {
  kUnconstrained,  ///< the time-optimal policy already has risk <= delta (lambda = 0)
  kConstrained,    ///< lambda* > 0 found by bisection
  kInfeasible,     ///< delta is below the smallest achievable risk
};
const char* to_string(LagrangianStatus s);

/// The Lagrangian optimum as a policy that randomizes in at most one state: `base` everywhere,
/// except that in `mix_state` it takes `mix_action` with probability `theta` (and
/// base[mix_state] otherwise), theta chosen so that the risk equals delta.
struct MixedPolicy {
  std::vector<std::uint8_t> base;
  int mix_state = -1;  ///< -1: no randomization (unconstrained, or infeasible)
  std::uint8_t mix_action = 0;
  double theta = 0.0;
  PolicyValue value;
};

struct LagrangianResult {
  LagrangianStatus status = LagrangianStatus::kInfeasible;
  double lambda = 0.0;        ///< multiplier of the feasible policy
  PurePolicy feasible;        ///< risk <= delta (the min-risk policy when infeasible)
  PurePolicy infeasible;      ///< at the multiplier just below lambda* (constrained only)
  PurePolicy min_risk;
  MixedPolicy mixed;          ///< constrained: found by bisection over the states where the two policies differ
  double lower_bound = 0.0;   ///< max over evaluated lambda of the dual function: <= LP optimum
  int iterations = 0;         ///< best-response passes
};

/// The passes already made on one model. Best responses do not depend on delta: a delta sweep
/// hands one cache to every solve, and each delta starts from the tightest bracket among the
/// responses the earlier ones computed (docs/solver.md). Reset when used with another model.
struct LagrangianCache {
  const Cmdp* model = nullptr;
  std::optional<PurePolicy> min_risk;
  std::map<double, PurePolicy> safe;   ///< lambda -> best response, ties to the lower risk
  std::map<double, PurePolicy> risky;  ///< lambda -> best response, ties to the higher risk
};

/// Finds the multiplier lambda* at which the best response's risk crosses delta (docs/solver.md): intersections of the
/// dual's lines from lambda = 0 and the min-risk policy, or from m.lambda_hint (a replan, docs/solver.md "Replanning").
/// `rel_tol` is the relative tolerance on the dual value at the breakpoint (and on the gap of a response at the hint).
/// `iterations` counts the passes made, not those found in `cache`.
/// `progress`: the phase "lagrangian" in passes (of `expected_passes`, 0: unknown; each pass
/// moves by its epochs), then "lagrangian: mixing state" in forward passes.
LagrangianResult solve_lagrangian(const Cmdp& m, double delta, double rel_tol = 1e-12,
                                  LagrangianCache* cache = nullptr, common::Progress* progress = nullptr,
                                  double expected_passes = 0.0);


}  // namespace rdv::planner
