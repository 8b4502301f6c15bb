// The distributed mission across three "hosts": rdv_planner, rdv_uav_agent and rdv_ugv_agent
// each in a network namespace of its own (launch_scripts/netns_hosts.sh), joined through a
// bridge namespace, UDP unicast only (no loopback, no shared memory, no multicast), discovery
// through the initial peers of the per-host Fast DDS XML profiles (--dds-profile).
//
// Needs root and `ip netns`; without them every test is skipped with the reason. Each test makes
// its own namespaces (tag rdvt<pid>n<i>) and removes them when it ends, also on failure;
// namespaces left by a test process that was killed are removed by the next run. Link cuts take
// the bridge side of one host's veth down (its cable pulled) and bring it back.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

constexpr double kLease = 1.0;  // [s] liveliness lease of the processes (default of these tests)
const std::string kScript = std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/netns_hosts.sh";

/// Why these tests cannot run here, or empty when they can.
std::string skip_reason() {
  if (::geteuid() != 0) return "needs root for ip netns (CI runs as root)";
  if (!fs::exists("/usr/sbin/ip") && !fs::exists("/sbin/ip") && !fs::exists("/usr/bin/ip"))
    return "the ip command is missing (Debian package iproute2)";
  return {};
}

/// Namespaces of earlier runs whose test process no longer exists (killed by a timeout).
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
    if (pid > 0 && pid != ::getpid() && ::kill(pid, 0) != 0) {
      const std::string tag = ns.substr(0, ns.rfind('-'));
      run("netns-stale-down", {kScript, "down", "--tag", tag}, dir);
    }
  }
}

/// Three hosts for one test: made in the constructor, removed in the destructor.
class ThreeHosts {
 public:
  explicit ThreeHosts(const fs::path& dir) : dir_(dir) {
    static int count = 0;
    tag_ = "rdvt" + std::to_string(::getpid()) + "n" + std::to_string(count++);
    remove_stale_namespaces(dir);
    std::string out;
    const int rc = run("netns-up", {kScript, "up", "--tag", tag_, "--dir", (dir / "profiles").string()}, dir, &out);
    if (rc != 0) throw std::runtime_error("netns_hosts.sh up failed (" + std::to_string(rc) + "): " + out);
  }
  ~ThreeHosts() {
    std::string out;
    if (run("netns-down", {kScript, "down", "--tag", tag_}, dir_, &out) != 0) ADD_FAILURE() << "netns down failed: " << out;
  }
  ThreeHosts(const ThreeHosts&) = delete;
  ThreeHosts& operator=(const ThreeHosts&) = delete;

  /// The command line that runs `args` inside `host`'s namespace with its profile.
  std::vector<std::string> on(const std::string& host, std::vector<std::string> args) const {
    std::vector<std::string> a{kScript, "exec", host, "--tag", tag_, "--"};
    a.insert(a.end(), args.begin(), args.end());
    a.push_back("--dds-profile");
    a.push_back((dir_ / "profiles" / (host + ".xml")).string());
    return a;
  }
  void cut(const std::string& host) { set_link("cut", host); }
  /// Cuts the link for `seconds` (down, wait, up in one command, so the downtime is exact).
  void cut_for(const std::string& host, double seconds) { set_link("cut", host, {"--for", std::to_string(seconds)}); }
  void restore(const std::string& host) { set_link("restore", host); }
  bool exists() const {
    std::string list;
    run("netns-list", {"/bin/sh", "-c", "ip netns list"}, dir_, &list);
    return list.find(tag_ + "-") != std::string::npos;
  }
  const std::string& tag() const { return tag_; }

 private:
  void set_link(const std::string& what, const std::string& host, std::vector<std::string> extra = {}) {
    std::string out;
    std::vector<std::string> a{kScript, what, host, "--tag", tag_};
    a.insert(a.end(), extra.begin(), extra.end());
    ASSERT_EQ(run("netns-" + what, a, dir_, &out), 0) << out;
  }
  fs::path dir_;
  std::string tag_;
};

/// A mission of this test's three hosts (hosts == nullptr: on loopback).
MissionSpec on_hosts(const ThreeHosts* hosts, std::string scenario_name, std::uint64_t seed, double time_scale,
                     double lease_s = kLease) {
  MissionSpec o = spec(std::move(scenario_name), seed, time_scale);
  o.lease_s = lease_s;
  o.timeout_s = 120.0;
  if (hosts) o.wrap = [hosts](const std::string& role, std::vector<std::string> a) { return hosts->on(role, a); };
  return o;
}

class ThreeHostsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
    dir_ = work_dir(".hosts");
    hosts_ = std::make_unique<ThreeHosts>(dir_);
  }
  void TearDown() override {
    if (!hosts_) return;
    const std::string tag = hosts_->tag();
    hosts_.reset();
    std::string list;
    run("netns-list", {"/bin/sh", "-c", "ip netns list"}, dir_, &list);
    EXPECT_EQ(list.find(tag + "-"), std::string::npos) << "namespaces left behind:\n" << list;
  }
  fs::path dir_;
  std::unique_ptr<ThreeHosts> hosts_;
};

// ------------------------------------------------------------------------------------------

TEST_F(ThreeHostsTest, IsrPaperMissionEqualsLoopbackAndSimulator) {
  const std::uint64_t seed = 3;
  Mission across(on_hosts(hosts_.get(), "isr_paper", seed, 0.0), "across");
  across.start_all();
  across.expect_clean_exit(120s);
  Mission loopback(on_hosts(nullptr, "isr_paper", seed, 0.0), "loopback");
  loopback.start_all();
  loopback.expect_clean_exit(120s);
  const json sim = simulate("isr_paper", seed, dir_);
  expect_same_mission(across.summary(), loopback.summary());
  expect_same_mission(across.summary(), sim);
  EXPECT_EQ(across.summary().at("outcome"), "completed");
  // Each participant really ran on its host's address: the profiles pin it there.
  for (const std::string h : {"planner", "uav", "ugv"})
    EXPECT_NE(read_file(dir_ / "profiles" / (h + ".xml")).find("<useBuiltinTransports>false"), std::string::npos);
}

// DDS-Security across the three hosts: the secure mission flies exactly the insecure one.
TEST_F(ThreeHostsTest, SecureMissionAcrossThreeHostsEqualsTheSimulator) {
  const std::uint64_t seed = 3;
  MissionSpec o = on_hosts(hosts_.get(), "isr_paper", seed, 0.0);
  const fs::path cred = credentials(test_team());
  o.planner_extra = o.agent_extra = {"--security", cred.string()};
  Mission m(o, "secure");
  m.start_all();
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", seed, dir_));
}

// A cut shorter than the lease: reliable delivery catches up, nothing is declared lost and the
// mission flies exactly as the simulator says. The lease here is the processes' default (2 s);
// each cut lasts lease/4 (down and up in one command), so with liveliness asserted every lease/4
// the longest silence a reader sees stays well below the lease.
TEST_F(ThreeHostsTest, CutShorterThanLeaseChangesNothing) {
  const std::uint64_t seed = 3;
  const double lease = 2.0;
  Mission m(on_hosts(hosts_.get(), "isr_paper", seed, 400.0, lease), "m");  // ~19 s of wall time
  m.start_all();
  int decisions = 3;
  for (const std::string host : {"uav", "ugv", "planner"}) {
    ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= decisions; }, 60s)) << m.planner->output();
    hosts_->cut_for(host, 0.25 * lease);
    decisions += 3;
  }
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", seed, dir_));
  for (const json& r : m.mission_log()) EXPECT_NE(r.value("kind", ""), "peer_lost") << r.dump();
}

bool lost_logged(const Mission& m, const std::string& role) {
  return m.log_has([&](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == role; });
}

// A cut longer than the lease, restored within the recovery timeout: the peer behind it is
// declared lost by its team's planner within lease + 1 s, comes back, and the mission goes on to
// exactly the uninterrupted result.
TEST_F(ThreeHostsTest, CutLongerThanLeaseIsDetectedAndTheMissionResumes) {
  const std::uint64_t seed = 3;
  Mission m(on_hosts(hosts_.get(), "isr_paper", seed, 400.0), "m");
  m.start_all();
  int decisions = 3;
  for (const std::string role : {"ugv", "uav"}) {
    ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= decisions; }, 60s)) << m.planner->output();
    hosts_->cut(role);
    const auto cut_at = Clock::now();
    ASSERT_TRUE(wait_until([&] { return lost_logged(m, role); }, std::chrono::milliseconds(static_cast<int>((kLease + 1.0) * 1000))))
        << "the " << role << " was not declared lost within lease + 1 s of the cut\n" << m.planner->output();
    const double detect_s = std::chrono::duration<double>(Clock::now() - cut_at).count();
    std::cout << "[netns] " << role << " link cut -> peer_lost after " << detect_s << " s (lease " << kLease << " s)\n";
    EXPECT_GE(detect_s, 0.5 * kLease) << "declared lost before its lease could have expired";
    hosts_->restore(role);
    ASSERT_TRUE(wait_until([&] { return m.log_has([&](const json& r) { return r.value("kind", "") == "peer_back" && r.value("peer", "") == role; }); }, 20s))
        << m.planner->output();
    decisions += 4;
  }
  m.expect_clean_exit(120s);
  expect_same_mission(m.summary(), simulate("isr_paper", seed, dir_));
}

// A cut past the recovery timeout ends the mission within lease + recovery timeout + 1 s,
// naming the peer that was lost.
TEST_F(ThreeHostsTest, CutPastTheRecoveryTimeoutEndsTheMissionNamingThePeer) {
  const double recovery = 3.0;
  MissionSpec o = on_hosts(hosts_.get(), "isr_paper", 3, 400.0);
  o.planner_extra = o.agent_extra = {"--recovery-timeout", std::to_string(recovery)};
  Mission m(o, "m");
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 3; }, 60s)) << m.planner->output();
  hosts_->cut("ugv");
  const auto cut_at = Clock::now();
  // The outcome within lease (the loss seen) + recovery timeout + 1 s; the process then exits
  // after its finishing phase (at most 2 s more).
  ASSERT_TRUE(wait_until([&] { return m.has_summary(); },
                         std::chrono::milliseconds(static_cast<int>((kLease + recovery + 1.0) * 1000))))
      << "no outcome within lease + recovery timeout + 1 s\n" << m.planner->output();
  std::cout << "[netns] ugv link cut for good -> outcome after "
            << std::chrono::duration<double>(Clock::now() - cut_at).count() << " s (lease " << kLease << " s, recovery "
            << recovery << " s)\n";
  const auto rc = m.planner->wait_exit(4s);
  ASSERT_TRUE(rc.has_value()) << m.planner->output();
  EXPECT_EQ(*rc, 2);
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "ugv_lost");
  EXPECT_EQ(s.at("lost_peer"), "ugv");
  // The UGV, cut off from its planner, gives up within its own recovery timeout.
  const auto ugv_rc = m.ugv->wait_exit(std::chrono::milliseconds(static_cast<int>((kLease + recovery + 2.0) * 1000)));
  ASSERT_TRUE(ugv_rc.has_value()) << m.ugv->output();
  EXPECT_EQ(*ugv_rc, 3);
  hosts_->restore("ugv");
  const auto uav_rc = m.uav->wait_exit(30s);
  ASSERT_TRUE(uav_rc.has_value()) << m.uav->output();
}

}  // namespace
