// libFuzzer target: the UAV node's message -> domain conversion (uav_agent/apps/rdv_uav_agent/conversions.cpp):
// UavCommand -> Command, with every field arbitrary.
#include <cstdint>
#include <string>

#include <fuzzer/FuzzedDataProvider.h>

#include "conversions.hpp"
#include "fuzz_support.hpp"
#include "rdv/common/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using rdv::fuzz::any_double;
  FuzzedDataProvider in(data, size);
  rdv::msg::UavCommand m;
  m.team_id(in.ConsumeRandomLengthString(16));
  m.vehicle_id(in.ConsumeRandomLengthString(16));
  m.sim_time_s(any_double(in));
  m.seq(in.ConsumeIntegral<std::uint64_t>());
  m.request_id(in.ConsumeIntegral<std::uint64_t>());
  m.k(rdv::fuzz::any_int<std::uint32_t>(in));
  m.action(in.ConsumeBool() ? in.ConsumeIntegralInRange<std::int32_t>(-1, 4) : in.ConsumeIntegral<std::int32_t>());
  m.rendezvous_node(in.ConsumeRandomLengthString(16));
  m.x(any_double(in));
  m.y(any_double(in));
  m.meet_time_s(any_double(in));
  m.off_model(in.ConsumeBool());
  m.plan_id(rdv::fuzz::any_int<std::uint64_t>(in));
  try {
    (void)rdv::uav_node::to_command(m);
  } catch (const rdv::Error&) {
  }
  return 0;
}
