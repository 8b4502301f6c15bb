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

/// Credentials for `team`, made once per test process.
fs::path credentials(const std::string& team) {
  const fs::path dir = fs::path(RDV_TEST_WORK_DIR) / ("credentials-" + std::to_string(::getpid())) / team;
  if (fs::exists(dir / "governance.p7s")) return dir;
  std::string out;
  if (run("make_credentials", {std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/make_credentials.sh", "--out", dir.string(),
                               "--team", team},
          fs::path(RDV_TEST_WORK_DIR), &out) != 0)
    throw std::runtime_error("make_credentials.sh failed: " + out);
  return dir;
}

MissionOptions mission(const std::string& scenario, std::uint64_t seed, const std::string& security_dir) {
  MissionOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.team = "sec-" + std::to_string(::getpid());
  o.domain = 150u + static_cast<std::uint32_t>(::getpid() % 16);
  if (!security_dir.empty())
    o.extra = [security_dir](const std::string&) { return std::vector<std::string>{"--security", security_dir}; };
  return o;
}

/// Wall seconds from the processes' start to the planner's "mission running".
double start_to_running(Mission& m) {
  const auto t0 = Clock::now();
  m.start();
  EXPECT_TRUE(wait_until([&] { return m.planner->output_contains("mission running"); }, 60s)) << m.planner->output();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class SecureMission : public ::testing::TestWithParam<std::pair<const char*, std::uint64_t>> {};

TEST_P(SecureMission, EqualsTheInsecureMissionAndTheSimulator) {
  const auto [scenario, seed] = GetParam();
  const fs::path dir = test_work_dir("security");
  const fs::path cred = credentials("sec-" + std::to_string(::getpid()));
  policy_for(scenario);  // solved before the clock starts

  Mission plain(dir / "insecure", mission(scenario, seed, ""));
  const double plain_s = start_to_running(plain);
  plain.expect_exit(0);
  Mission secure(dir / "secure", mission(scenario, seed, cred.string()));
  const double secure_s = start_to_running(secure);
  secure.expect_exit(0);
  std::cout << "[security] " << scenario << " seed " << seed << ": start -> mission running " << plain_s
            << " s insecure, " << secure_s << " s secure\n";

  expect_same_mission(secure.summary(), plain.summary());
  expect_same_mission(secure.summary(), simulate(scenario, seed, dir));
}

INSTANTIATE_TEST_SUITE_P(Seeds, SecureMission,
                         ::testing::Values(std::make_pair("isr_paper", 3), std::make_pair("isr_paper", 33),
                                           std::make_pair("toy", 5)),
                         [](const auto& info) { return std::string(info.param.first) + "_seed" + std::to_string(info.param.second); });

}  // namespace
