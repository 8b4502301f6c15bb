// libFuzzer target: the policy loader (JSON text -> Policy, or one InputError).
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "rdv/common/error.hpp"
#include "rdv/planner/decision.hpp"
#include "rdv/planner/policy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;
  if (!rdv::fuzz::parse_json(data, size, j)) return 0;
  try {
    auto p = std::make_shared<const rdv::planner::Policy>(rdv::planner::Policy::from_json(j));
    // A loaded policy must be usable: the decision service indexes it.
    const rdv::planner::DecisionService service(p);
    (void)p->to_json().dump();
  } catch (const rdv::Error&) {
  }
  return 0;
}
