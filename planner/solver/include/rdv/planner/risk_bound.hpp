#pragma once

#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/policy.hpp"

namespace rdv::planner {

/// The smallest delta for which CLP is asked to certify the LP. CLP works to an absolute primal
/// tolerance of 1e-7 on the risk row: below this delta that tolerance is larger than the bound
/// itself (delta = 1e-12 ran for more than 15 minutes and "optimal" could mean a risk of
/// 1e-7 > delta), so the Lagrangian's dual bound certifies instead (docs/input_validation.md).
inline constexpr double kMinClpDelta = 1e-5;

/// Makes a policy's risk <= delta exactly as a forward pass computes it (docs/input_validation.md,
/// "delta at the edges"). A policy that randomizes (the Lagrangian's mix, or CLP's occupancy within
/// its tolerances) can exceed delta by rounding or tolerance; then probability is moved, in the
/// randomized states, from the riskier action to the safer one, by exactly the amount the risk
/// is over (risk is linear in it: the model is acyclic), with a margin doubled until the forward
/// pass agrees. When no randomized state can absorb the excess (a pure policy whose risk is delta
/// to rounding), the same exact shift is made from the single-action states to their min-risk
/// action. Returns the value after the change; `policy.probs` is changed in place. When neither
/// can absorb it the policy becomes the min-risk policy (its own value returned; the caller
/// reports infeasible if even that is above delta).
PolicyValue enforce_risk_bound(const Cmdp& m, double delta, StochasticPolicy& probs,
                               const std::vector<std::uint8_t>& min_risk_action);

}  // namespace rdv::planner
