// libFuzzer target: the scenario loader (JSON text -> validated Scenario, or one ScenarioError).
// A valid scenario must also survive the canonical round trip with the same hash.
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;
  if (!rdv::fuzz::parse_json(data, size, j)) return 0;
  try {
    const auto s = rdv::common::parse_scenario(j);
    const auto again = rdv::common::parse_scenario(rdv::common::to_json(s));
    if (again.hash != s.hash) std::abort();  // the canonical form must be a fixed point
  } catch (const rdv::ScenarioError&) {
  }
  return 0;
}
