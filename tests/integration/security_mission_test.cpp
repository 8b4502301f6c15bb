// The distributed mission with DDS-Security (docs/security.md): the three processes started
// with --security on credentials made by launch_scripts/make_credentials.sh fly exactly the
// mission they fly without it, and `rdv_plan simulate`'s.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;


MissionSpec mission(const std::string& scenario_name, std::uint64_t seed, const std::string& security_dir) {
  MissionSpec o = spec(scenario_name, seed);
  if (!security_dir.empty()) o.planner_extra = o.agent_extra = {"--security", security_dir};
  return o;
}

/// Wall seconds from the processes' start to the planner's "mission running".
double start_to_running(Mission& m) {
  const auto t0 = Clock::now();
  m.start_all();
  EXPECT_TRUE(wait_until([&] { return m.planner->output_contains("mission running"); }, 60s)) << m.planner->output();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class SecureMission : public ::testing::TestWithParam<std::pair<const char*, std::uint64_t>> {};

TEST_P(SecureMission, EqualsTheInsecureMissionAndTheSimulator) {
  const auto [scenario, seed] = GetParam();
  const fs::path cred = credentials(test_team());
  Mission plain(mission(scenario, seed, ""), "insecure");  // solves the policy before the clock starts
  const double plain_s = start_to_running(plain);
  plain.expect_clean_exit(120s);
  Mission secure(mission(scenario, seed, cred.string()), "secure");
  const double secure_s = start_to_running(secure);
  secure.expect_clean_exit(120s);
  std::cout << "[security] " << scenario << " seed " << seed << ": start -> mission running " << plain_s
            << " s insecure, " << secure_s << " s secure\n";

  expect_same_mission(secure.summary(), plain.summary());
  expect_same_mission(secure.summary(), simulate(scenario, seed, secure.dir()));
}

INSTANTIATE_TEST_SUITE_P(Seeds, SecureMission,
                         ::testing::Values(std::make_pair("isr_paper", 3), std::make_pair("isr_paper", 33),
                                           std::make_pair("toy", 5)),
                         [](const auto& info) { return std::string(info.param.first) + "_seed" + std::to_string(info.param.second); });

}  // namespace
