#pragma once

// δ, the risk tolerance: every plan keeps P(the UAV runs out of energy) <= δ. Its one range,
// checked wherever a δ comes in: the scenario's planning.delta, the solver's entry points and
// every --delta option (common::risk_bound() in cli_checks.hpp).

#include <string>

#include "rdv/common/error.hpp"

namespace rdv::common {

/// The range of δ, a probability: [kRiskBoundMin, kRiskBoundMax].
inline constexpr double kRiskBoundMin = 0.0;
inline constexpr double kRiskBoundMax = 1.0;
/// What a δ outside the range is told, after the name of what holds it.
inline constexpr const char* kRiskBoundRule = "must be in [0, 1]";

/// True when `delta` is in [0, 1] (NaN is not).
constexpr bool is_risk_bound(double delta) { return delta >= kRiskBoundMin && delta <= kRiskBoundMax; }

/// Throws InputError("<what> must be in [0, 1]") unless is_risk_bound(delta).
inline void check_risk_bound(double delta, const std::string& what) {
  if (!is_risk_bound(delta)) throw InputError(what + " " + kRiskBoundRule);
}

}  // namespace rdv::common
