// libFuzzer target: the UGV node's message -> domain conversions (ugv_agent/apps/rdv_ugv_agent/conversions.cpp):
// RendezvousPlan -> Plan and UavCommand -> rendezvous or not, with every field arbitrary.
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
  using rdv::fuzz::any_double;
  FuzzedDataProvider in(data, size);
  const auto& toy = rdv::fuzz::toy_world();
  try {
    if (in.ConsumeBool()) {
      rdv::msg::RendezvousPlan m;
      m.team_id(in.ConsumeRandomLengthString(16));
      m.ugv_id(in.ConsumeRandomLengthString(16));
      m.sim_time_s(any_double(in));
      m.seq(in.ConsumeIntegral<std::uint64_t>());
      m.plan_id(rdv::fuzz::any_int<std::uint64_t>(in));
      m.uav_id(in.ConsumeRandomLengthString(16));
      m.k(rdv::fuzz::any_int<std::uint32_t>(in));
      m.node_id(rdv::fuzz::any_id(in, toy.ids));
      m.x(any_double(in));
      m.y(any_double(in));
      m.meet_time_s(any_double(in));
      m.recharge_s(any_double(in));
      std::vector<std::string> path;
      const int n = in.ConsumeIntegralInRange<int>(0, 12);
      for (int i = 0; i < n; ++i) path.push_back(rdv::fuzz::any_id(in, toy.ids));
      m.detour_path(path);
      m.ugv_start_edge_from(rdv::fuzz::any_id(in, toy.ids));
      m.ugv_start_edge_to(rdv::fuzz::any_id(in, toy.ids));
      m.ugv_start_offset_m(any_double(in));
      m.ugv_start_x(any_double(in));
      m.ugv_start_y(any_double(in));
      (void)rdv::ugv_node::to_plan(m, toy.world);
    } else {
      rdv::msg::UavCommand m;
      m.action(in.ConsumeIntegral<std::int32_t>());
      m.k(rdv::fuzz::any_int<std::uint32_t>(in));
      m.rendezvous_node(rdv::fuzz::any_id(in, toy.ids));
      (void)rdv::ugv_node::is_rendezvous_command(m);
    }
  } catch (const rdv::Error&) {
  }
  return 0;
}
