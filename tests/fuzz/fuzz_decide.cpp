// libFuzzer target: one line of `rdv_plan decide` (bytes -> one JSON answer, never an
// exception), against the toy scenario's policy solved once at start-up.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/planner/decide_stream.hpp"
#include "rdv/planner/solve.hpp"

namespace {
std::shared_ptr<const rdv::planner::Policy> g_policy;
std::unique_ptr<rdv::planner::DecisionService> g_service;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  auto world = std::make_shared<const rdv::common::World>(rdv::common::load_scenario(rdv::fuzz::toy_scenario_path()));
  rdv::planner::SolveOptions opt;
  opt.delta = 0.1;
  opt.disc = rdv::planner::discretization_of(world->scenario);
  g_policy = rdv::planner::solve(world, opt).policy;
  g_service = std::make_unique<rdv::planner::DecisionService>(g_policy);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  if (line.find('\n') != std::string_view::npos) return -1;  // one line per call: the CLI splits on '\n'
  const std::string out = rdv::planner::decide_line(*g_service, *g_policy, line, 1);
  if (out.empty()) return 0;
  // The answer is always one valid JSON object with an action or an error.
  const auto j = nlohmann::json::parse(out);
  if (!j.is_object() || (!j.contains("action") && !j.contains("error"))) std::abort();
  return 0;
}
