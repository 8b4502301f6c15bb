#pragma once

#include "rdv/planner/cmdp.hpp"

namespace rdv::planner {

/// The largest cost coefficient [s] handed to CLP. The scenario's ranges (docs/scenario.md)
/// keep every action's duration below it; CLP itself aborts (an assertion, SIGABRT) on an
/// objective coefficient of 1e25 or more, and loses all precision far below that.
inline constexpr double kMaxLpCost = 1e15;

/// The second line behind the scenario's ranges: checks every LP coefficient of `m` before it
/// is loaded into CLP (costs finite and in [0, kMaxLpCost], failure and transition
/// probabilities finite and in [0, 1]). Throws InputError naming the state, the action and the
/// value, instead of letting CLP abort the process.
void check_lp_coefficients(const Cmdp& m);

}  // namespace rdv::planner
