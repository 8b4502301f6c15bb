#pragma once

#include <functional>
#include <map>

#include <CLI/CLI.hpp>

namespace rdv::cli {

/// Registers simulate, evaluate, compare, sweep and render (docs/evaluation.md); each puts
/// its runner into `run` so that run_selected finds it.
void register_eval_commands(CLI::App& app, std::map<const CLI::App*, std::function<int()>>& run);

}  // namespace rdv::cli
