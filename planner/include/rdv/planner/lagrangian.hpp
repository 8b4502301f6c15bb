#pragma once

#include <array>
#include <cstdint>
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

struct LagrangianResult {
  LagrangianStatus status = LagrangianStatus::kInfeasible;
  double lambda = 0.0;        ///< multiplier of the feasible policy
  PurePolicy feasible;        ///< risk <= delta (the min-risk policy when infeasible)
  PurePolicy infeasible;      ///< at the multiplier just below lambda* (constrained only)
  PurePolicy min_risk;
  double lower_bound = 0.0;   ///< max over evaluated lambda of the dual function: <= LP optimum
  int iterations = 0;         ///< best-response passes
};

/// Bisection on the multiplier (DESIGN §2). `rel_tol` is the relative width of the final
/// bracket [lambda_lo, lambda_hi].
LagrangianResult solve_lagrangian(const Cmdp& m, double delta, double rel_tol = 1e-10);

}  // namespace rdv::planner
