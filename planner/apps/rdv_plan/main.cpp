// rdv_plan: validate scenarios, solve the CMDP, answer decisions.
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/huge_pages.hpp"

int main(int argc, char** argv) {
  rdv::common::reexec_with_huge_pages(argv);  // the solver's arrays on huge pages (docs/solver.md)
  CLI::App app{"rdv_plan: risk-aware UAV-UGV rendezvous planning (chance-constrained MDP solved with CLP)"};
  app.require_subcommand(1);
  rdv::cli::register_commands(app);
  try {
    app.parse(argc, argv);
    return rdv::cli::run_selected(app);
  } catch (const CLI::ParseError& e) {
    return rdv::common::usage_exit(app, e);  // CLI11's message; exit 2 (README), 0 for --help
  } catch (const rdv::cli::UsageError& e) {
    std::cerr << "rdv_plan: error: " << e.what() << '\n';
    return rdv::cli::kExitUsage;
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
