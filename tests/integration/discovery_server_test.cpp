// Discovery through a Fast DDS Discovery Server (--discovery-server, docs/distributed.md
// "Discovery Server"): the test starts Debian's fast-discovery-server (fastdds-tools) on
// 127.0.0.1 on a free port, the three processes are its clients, and the mission equals
// `rdv_plan simulate`; with no server reachable the processes find nobody (a client probes no
// initial peers) and end on the lifecycle's bounds.

#include "discovery_server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <string>
#include <utility>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

MissionSpec through(const DiscoveryServerProcess& server, const std::string& scenario_name, std::uint64_t seed,
                    double time_scale = 0.0) {
  MissionSpec o = spec(scenario_name, seed, time_scale);
  o.all_extra = {"--discovery-server", server.address()};
  return o;
}

class MissionThroughTheServer : public ::testing::TestWithParam<std::pair<const char*, std::uint64_t>> {};

// A whole mission whose three processes discover each other only through the server: the same
// mission as `rdv_plan simulate` with the seed (and, event-driven, as fast).
TEST_P(MissionThroughTheServer, EqualsTheSimulator) {
  const auto [scenario_name, seed] = GetParam();
  const fs::path dir = work_dir(".server");
  DiscoveryServerProcess server(dir);
  Mission m(through(server, scenario_name, seed));
  const auto t0 = Clock::now();
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.planner->output_contains("mission running"); }, 60s)) << m.planner->output();
  const double running_s = std::chrono::duration<double>(Clock::now() - t0).count();
  m.expect_clean_exit(120s);
  std::cout << "[discovery server] " << scenario_name << " seed " << seed << ": start -> mission running " << running_s
            << " s\n";
  expect_same_mission(m.summary(), simulate(scenario_name, seed, m.dir()));
  EXPECT_TRUE(server.alive()) << "the server ended during the mission:\n" << server.output();
}

INSTANTIATE_TEST_SUITE_P(Seeds, MissionThroughTheServer,
                         ::testing::Values(std::make_pair("toy", 1), std::make_pair("isr_paper", 3)),
                         [](const auto& info) { return std::string(info.param.first) + "_seed" + std::to_string(info.param.second); });

// Clients of a server that is not there: no one is discovered (no initial peers, no multicast),
// so the planner ends on --peer-wait with the lifecycle's line and `peers_missing`, and the
// agents on --planner-wait (exit 3) — bounded, not a hang.
TEST(DiscoveryServerMissing, EveryProcessEndsOnItsPeerWaitWithTheLifecyclesLine) {
  const fs::path dir = work_dir(".none");
  const std::string nobody = "127.0.0.1:" + std::to_string(free_udp_port());
  MissionSpec o = spec("toy", 1);
  o.all_extra = {"--discovery-server", nobody};
  o.planner_extra = {"--peer-wait", "2"};
  o.agent_extra = {"--planner-wait", "2"};
  Mission m(o);
  const auto t0 = Clock::now();
  m.start_all();
  // Bound: the wait (2 s) plus the finishing and teardown bounds (2 s + 2 s) plus start-up slack.
  const auto planner_rc = m.planner->wait_exit(20s);
  ASSERT_TRUE(planner_rc.has_value()) << "the planner did not end:\n" << m.planner->output();
  const double planner_s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(*planner_rc, 2) << m.planner->output();
  EXPECT_TRUE(m.planner->output_contains("peers not there within --peer-wait 2 s")) << m.planner->output();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.value("reason", "").rfind("peers_missing: ", 0), 0u) << s.dump();
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto rc = c->wait_exit(20s);
    ASSERT_TRUE(rc.has_value()) << c->name() << " did not end:\n" << c->output();
    EXPECT_EQ(*rc, 3) << c->name() << ":\n" << c->output();
    EXPECT_TRUE(c->output_contains("peers not there within --planner-wait 2 s")) << c->name() << ":\n" << c->output();
  }
  std::cout << "[discovery server] none at " << nobody << ": planner ended after " << planner_s << " s\n";
  EXPECT_LT(planner_s, 2.0 + 4.0 + 6.0);
  EXPECT_FALSE(m.log_has_kind("mission_running"));
}

}  // namespace
