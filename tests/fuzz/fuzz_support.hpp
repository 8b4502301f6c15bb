#pragma once

// Helpers shared by the libFuzzer targets (docs/input_validation.md, "Fuzzing").

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>
#include <nlohmann/json.hpp>

#include "rdv/common/world.hpp"

namespace rdv::fuzz {

/// Any double, including NaN, +-inf, denormals and huge values: the fields of a message
/// arrive as raw bits on the wire.
inline double any_double(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return in.ConsumeFloatingPointInRange<double>(-1e4, 1e5);  // plausible values
    case 4: return static_cast<double>(in.ConsumeIntegralInRange<int>(-10, 100000));
    default: return std::bit_cast<double>(in.ConsumeIntegral<std::uint64_t>());
  }
}

/// A string that is often one of `known` (so that the fuzzer gets past id lookups).
template <class List>
std::string any_id(FuzzedDataProvider& in, const List& known) {
  if (!known.empty() && in.ConsumeBool()) return known[in.ConsumeIntegralInRange<std::size_t>(0, known.size() - 1)];
  return in.ConsumeRandomLengthString(24);
}

/// Integers of a message field: small ones (valid indices) or any value.
template <class T>
T any_int(FuzzedDataProvider& in) {
  return in.ConsumeBool() ? static_cast<T>(in.ConsumeIntegralInRange<int>(0, 40)) : in.ConsumeIntegral<T>();
}

/// The scenario the targets use (the toy scenario of the repository).
inline std::string toy_scenario_path() { return std::string(RDV_SCENARIO_DIR) + "/toy.json"; }

/// The toy world and its road node ids, loaded once.
struct ToyWorld {
  common::World world{common::load_scenario(toy_scenario_path())};
  std::vector<std::string> ids = [this] {
    std::vector<std::string> out;
    for (const auto& n : world.scenario.road_nodes) out.push_back(n.id);
    return out;
  }();
};
inline const ToyWorld& toy_world() {
  static const ToyWorld w;
  return w;
}

/// The input as JSON, or false when it is not JSON (the loaders report that as invalid JSON).
inline bool parse_json(const std::uint8_t* data, std::size_t size, nlohmann::json& out) {
  try {
    out = nlohmann::json::parse(data, data + size);
    return true;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

}  // namespace rdv::fuzz
