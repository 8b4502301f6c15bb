// rdv_plan: validate scenarios, solve the CMDP, answer decisions.
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "rdv/common/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rdv_plan: risk-aware UAV-UGV rendezvous planning (chance-constrained MDP solved with CLP)"};
  app.require_subcommand(1);
  rdv::cli::register_commands(app);
  try {
    app.parse(argc, argv);
    return rdv::cli::run_selected(app);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rdv::Error& e) {
    std::cerr << "rdv_plan: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rdv_plan: internal error: " << e.what() << '\n';
    return 1;
  }
}
