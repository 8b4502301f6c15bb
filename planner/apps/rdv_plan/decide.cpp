// rdv_plan decide: answer JSON situations from stdin with a policy file's decisions.
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/planner/decide_stream.hpp"
#include "rdv/planner/decision.hpp"

namespace rdv::cli {

namespace pl = rdv::planner;

CLI::App* add_decide(CLI::App& app, DecideArgs& a) {
  auto* cmd = app.add_subcommand("decide", "Answer JSON situations from stdin, one JSON decision per line on stdout");
  cmd->add_option("--policy", a.policy, "Policy file from `rdv_plan solve --out`")->required();
  cmd->add_option("--scenario", a.scenario, "Check that the policy was solved for this scenario");
  return cmd;
}

int run_decide(const DecideArgs& a) {
  auto policy = std::make_shared<const pl::Policy>(pl::Policy::load(a.policy));
  if (!a.scenario.empty()) {
    const auto s = common::load_scenario(a.scenario);
    if (s.hash != policy->world->scenario.hash)
      throw InputError("policy " + a.policy + " was solved for scenario \"" + policy->world->scenario.name + "\" (hash " +
                       policy->world->scenario.hash + "), not for " + a.scenario + " (\"" + s.name + "\", hash " +
                       s.hash + ")");
  }
  const pl::DecisionService service(policy);
  std::string line;
  long line_no = 0;
  while (std::getline(std::cin, line)) {
    const std::string answer = pl::decide_line(service, *policy, line, ++line_no);
    if (!answer.empty()) std::cout << answer << std::endl;
  }
  return kExitOk;
}

}  // namespace rdv::cli
