// libFuzzer target: the planner node's message -> domain conversions
// (planner/apps/rdv_planner/conversions.cpp): UavState, UgvState and the UAV's outcome event, with every
// field arbitrary (NaN, inf, huge integers, unknown ids, any bytes in strings).
#include <cstdint>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include "conversions.hpp"
#include "fuzz_support.hpp"
#include "rdv/common/error.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)rdv::fuzz::toy_world();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace msg = rdv::msg;
  namespace pn = rdv::planner_node;
  using rdv::fuzz::any_double;
  FuzzedDataProvider in(data, size);
  const auto& toy = rdv::fuzz::toy_world();
  try {
    switch (in.ConsumeIntegralInRange<int>(0, 2)) {
      case 0: {
        msg::UavState m;
        m.team_id(in.ConsumeRandomLengthString(16));
        m.vehicle_id(in.ConsumeRandomLengthString(16));
        m.sim_time_s(any_double(in));
        m.seq(in.ConsumeIntegral<std::uint64_t>());
        m.k(rdv::fuzz::any_int<std::uint32_t>(in));
        m.energy_j(any_double(in));
        m.x(any_double(in));
        m.y(any_double(in));
        m.phase(static_cast<msg::UavPhase>(in.ConsumeIntegral<std::uint32_t>()));
        m.request_id(in.ConsumeIntegral<std::uint64_t>());
        (void)pn::to_decision_point(m);
        (void)pn::to_json(m).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        break;
      }
      case 1: {
        msg::UgvState m;
        m.team_id(in.ConsumeRandomLengthString(16));
        m.vehicle_id(in.ConsumeRandomLengthString(16));
        m.sim_time_s(any_double(in));
        m.seq(in.ConsumeIntegral<std::uint64_t>());
        m.edge_from(rdv::fuzz::any_id(in, toy.ids));
        m.edge_to(rdv::fuzz::any_id(in, toy.ids));
        m.offset_m(any_double(in));
        m.heading_task(rdv::fuzz::any_int<std::uint32_t>(in));
        m.x(any_double(in));
        m.y(any_double(in));
        m.phase(static_cast<msg::UgvPhase>(in.ConsumeIntegral<std::uint32_t>()));
        (void)pn::to_ugv_report(m, toy.world);
        break;
      }
      default: {
        msg::MissionEvent m;
        m.team_id(in.ConsumeRandomLengthString(16));
        m.source_id(in.ConsumeRandomLengthString(16));
        m.sim_time_s(any_double(in));
        m.kind("outcome");
        m.k(rdv::fuzz::any_int<std::uint32_t>(in));
        m.json_payload(in.ConsumeRemainingBytesAsString());
        (void)pn::to_uav_outcome(m);
        break;
      }
    }
  } catch (const rdv::Error&) {
  }
  return 0;
}
