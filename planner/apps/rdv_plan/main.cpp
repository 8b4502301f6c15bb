// rdv_plan: validate scenarios, solve the CMDP, answer decisions, evaluate policies.
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/huge_pages.hpp"

int main(int argc, char** argv) {
  namespace cli = rdv::cli;
  rdv::common::reexec_with_huge_pages(argv);  // the solver's arrays on huge pages (docs/solver.md)
  CLI::App app{"rdv_plan: risk-aware UAV-UGV rendezvous planning (chance-constrained MDP solved with CLP)"};
  app.require_subcommand(1);
  cli::ValidateArgs validate;
  cli::SolveArgs solve;
  cli::DecideArgs decide;
  cli::SimulateArgs simulate;
  cli::EvaluateArgs evaluate;
  cli::CompareArgs compare;
  cli::SweepArgs sweep;
  cli::RenderArgs render;
  // Each subcommand and its run, with the options its registration fills.
  const std::vector<std::pair<const CLI::App*, std::function<int()>>> commands = {
      {cli::add_validate(app, validate), [&] { return cli::run_validate(validate); }},
      {cli::add_solve(app, solve), [&] { return cli::run_solve(solve); }},
      {cli::add_decide(app, decide), [&] { return cli::run_decide(decide); }},
      {cli::add_simulate(app, simulate), [&] { return cli::run_simulate(simulate); }},
      {cli::add_evaluate(app, evaluate), [&] { return cli::run_evaluate(evaluate); }},
      {cli::add_compare(app, compare), [&] { return cli::run_compare(compare); }},
      {cli::add_sweep(app, sweep), [&] { return cli::run_sweep(sweep); }},
      {cli::add_render(app, render), [&] { return cli::run_render(render); }},
  };
  try {
    app.parse(argc, argv);
    for (const auto& [cmd, run] : commands)
      if (cmd->parsed()) return run();
    return cli::kExitError;
  } catch (const CLI::ParseError& e) {
    return rdv::common::usage_exit(app, e);  // CLI11's message; exit 2 (README), 0 for --help
  } catch (const cli::UsageError& e) {
    std::cerr << "rdv_plan: error: " << e.what() << '\n';
    return cli::kExitUsage;
  } catch (const cli::Infeasible& e) {
    std::cerr << "rdv_plan: " << e.what() << '\n';
    return cli::kExitInfeasible;
  } catch (const rdv::Error& e) {
    std::cerr << "rdv_plan: error: " << e.what() << '\n';
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "rdv_plan: error: out of memory (see --max-memory and docs/input_validation.md)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rdv_plan: internal error: " << e.what() << '\n';
    return 1;
  }
}
