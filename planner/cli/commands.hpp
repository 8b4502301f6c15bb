#pragma once

#include <CLI/CLI.hpp>

namespace rdv::cli {

/// Exit codes of rdv_plan.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitInfeasible = 3;

void register_commands(CLI::App& app);
/// Runs the subcommand that was parsed; returns the exit code.
int run_selected(CLI::App& app);

}  // namespace rdv::cli
