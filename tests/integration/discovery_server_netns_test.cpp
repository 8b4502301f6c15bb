// The mission across three "hosts" (launch_scripts/netns_hosts.sh: a network namespace each,
// UDP unicast over veth links, no loopback, no shared memory, no multicast) discovering through
// a Fast DDS Discovery Server in the planner's namespace (`netns_hosts.sh up --discovery-server`:
// fast-discovery-server -i 0 on the planner host's address, port 11811). Each process has its
// host's profile (--dds-profile) and --discovery-server; as a client it probes none of the
// profile's initial peers, so every participant is found through the server.
//
// Needs root and `ip netns`; skipped with the reason otherwise. The namespaces (tag
// rdvt<pid>n<k>, the form netns_test.cpp removes when left by a killed run) and the server are
// removed when the test ends, also on failure.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "discovery_server.hpp"
#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

const std::string kScript = std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/netns_hosts.sh";

std::string skip_reason() {
  if (::geteuid() != 0) return "needs root for ip netns (CI runs as root)";
  if (!fs::exists("/usr/sbin/ip") && !fs::exists("/sbin/ip") && !fs::exists("/usr/bin/ip"))
    return "the ip command is missing (Debian package iproute2)";
  return {};
}

/// Namespaces of earlier runs whose test process no longer exists.
void remove_stale_namespaces(const fs::path& dir) {
  std::string list;
  run("netns-list", {"/bin/sh", "-c", "ip netns list | awk '{print $1}'"}, dir, &list);
  std::istringstream in(list);
  std::string ns;
  while (std::getline(in, ns)) {
    if (ns.rfind("rdvt", 0) != 0) continue;
    const auto n = ns.find('n', 4);
    if (n == std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::atol(ns.substr(4, n - 4).c_str()));
    if (pid > 0 && pid != ::getpid() && ::kill(pid, 0) != 0)
      run("netns-stale-down", {kScript, "down", "--tag", ns.substr(0, ns.rfind('-'))}, dir);
  }
}

class ThreeHostsWithServer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
    if (!fs::exists(kDiscoveryServerExe)) FAIL() << kDiscoveryServerExe << " is missing: launch_scripts/setup.sh --tests";
    dir_ = work_dir(".hosts");
    tag_ = "rdvt" + std::to_string(::getpid()) + "n50";
    remove_stale_namespaces(dir_);
    std::string out;
    const int rc = run("netns-up", {kScript, "up", "--tag", tag_, "--dir", (dir_ / "profiles").string(), "--discovery-server"},
                       dir_, &out);
    ASSERT_EQ(rc, 0) << out;
    up_ = true;
    ASSERT_NE(out.find("give every process --discovery-server 10.213.0.1:11811"), std::string::npos) << out;
  }
  void TearDown() override {
    if (!up_) return;
    std::string out;
    EXPECT_EQ(run("netns-down", {kScript, "down", "--tag", tag_}, dir_, &out), 0) << out;
    EXPECT_NE(out.find("discovery server (pid"), std::string::npos) << "the server was not stopped:\n" << out;
    std::string list;
    run("netns-list", {"/bin/sh", "-c", "ip netns list"}, dir_, &list);
    EXPECT_EQ(list.find(tag_ + "-"), std::string::npos) << "namespaces left behind:\n" << list;
  }
  MissionSpec across(const std::string& scenario_name, std::uint64_t seed) const {
    MissionSpec o = spec(scenario_name, seed);
    o.lease_s = 1.0;
    o.timeout_s = 120.0;
    o.all_extra = {"--discovery-server", "10.213.0.1:11811"};
    o.wrap = [this](const std::string& role, std::vector<std::string> args) {
      std::vector<std::string> a{kScript, "exec", role, "--tag", tag_, "--"};
      a.insert(a.end(), args.begin(), args.end());
      a.push_back("--dds-profile");
      a.push_back((dir_ / "profiles" / (role + ".xml")).string());
      return a;
    };
    return o;
  }
  fs::path dir_;
  std::string tag_;
  bool up_ = false;
};

TEST_F(ThreeHostsWithServer, IsrPaperMissionThroughTheServerEqualsTheSimulator) {
  const std::uint64_t seed = 3;
  Mission m(across("isr_paper", seed), "across");
  const auto t0 = Clock::now();
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.planner->output_contains("mission running"); }, 60s)) << m.planner->output();
  std::cout << "[netns, discovery server] start -> mission running "
            << std::chrono::duration<double>(Clock::now() - t0).count() << " s\n";
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", seed, m.dir()));
}

}  // namespace
