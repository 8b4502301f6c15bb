#include "rdv/mission/decider.hpp"

#include <cstdio>

namespace rdv::mission {

CmdpDecider::CmdpDecider(std::shared_ptr<const planner::Policy> policy) : policy_(policy), service_(std::move(policy)) {}

std::string CmdpDecider::name() const {
  const auto& i = service_.policy().info;
  char buf[64];
  std::snprintf(buf, sizeof buf, "cmdp(delta=%g)", i.delta);
  return buf;
}

}  // namespace rdv::mission
