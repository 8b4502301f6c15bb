#pragma once

#include <memory>

#include "rdv/planner/policy.hpp"

namespace rdv::planner {

enum class SolveMethod {
  kWarm,  ///< Lagrangian bisection, then CLP primal simplex warm-started from its basis
  kCold,  ///< CLP from an all-slack basis (cross-check)
};

struct SolveOptions {
  double delta = 0.1;
  Discretization disc;
  SolveMethod method = SolveMethod::kWarm;
};

enum class SolveStatus { kOptimal, kInfeasible, kLpFailed };
const char* to_string(SolveStatus s);

struct SolveResult {
  SolveStatus status = SolveStatus::kLpFailed;
  std::shared_ptr<const Cmdp> model;
  LagrangianResult lagrangian;
  LpStatus lp_status = LpStatus::kError;
  /// The solved policy; when infeasible, the min-risk policy (its info.risk is min_risk).
  std::shared_ptr<const Policy> policy;
};

/// scenario -> CMDP -> Lagrangian -> CLP -> policy, with timings in policy->info.timings.
SolveResult solve(std::shared_ptr<const common::World> world, const SolveOptions& opt);

}  // namespace rdv::planner
