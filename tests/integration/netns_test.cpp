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
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;
using rdv::itest::Child;
using rdv::itest::read_file;
using rdv::itest::wait_until;

constexpr double kLease = 1.0;  // [s] liveliness lease of the processes (default of these tests)
const std::string kScript = std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/netns_hosts.sh";

fs::path work_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(RDV_TEST_WORK_DIR) / (std::string("netns.") + info->test_suite_name() + "." + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string scenario(const std::string& name) { return std::string(RDV_SCENARIOS_DIR) + "/" + name + ".json"; }

/// Runs a command to completion; its exit code (-1: did not end within the timeout).
int run(const std::string& name, std::vector<std::string> args, const fs::path& dir, std::string* out = nullptr,
        std::chrono::milliseconds timeout = 60s) {
  Child c(name, std::move(args), dir);
  const auto rc = c.wait_exit(timeout);
  if (out) *out = c.output();
  return rc ? *rc : -1;
}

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
  void restore(const std::string& host) { set_link("restore", host); }
  bool exists() const {
    std::string list;
    run("netns-list", {"/bin/sh", "-c", "ip netns list"}, dir_, &list);
    return list.find(tag_ + "-") != std::string::npos;
  }
  const std::string& tag() const { return tag_; }

 private:
  void set_link(const std::string& what, const std::string& host) {
    std::string out;
    ASSERT_EQ(run("netns-" + what, {kScript, what, host, "--tag", tag_}, dir_, &out), 0) << out;
  }
  fs::path dir_;
  std::string tag_;
};

/// The solved policy of a scenario (solved once per test binary run).
std::string policy_for(const std::string& name) {
  const fs::path dir = fs::path(RDV_TEST_WORK_DIR) / "netns-policies";
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".json");
  if (fs::exists(p)) return p.string();
  std::string out;
  const fs::path tmp = dir / (name + ".json.tmp");
  if (run("solve-" + name, {RDV_PLAN_EXE, "solve", "--scenario", scenario(name), "--out", tmp.string()}, dir, &out, 120s) != 0)
    throw std::runtime_error("rdv_plan solve failed: " + out);
  fs::rename(tmp, p);
  return p.string();
}

json simulate(const std::string& name, std::uint64_t seed, const fs::path& dir) {
  std::string out;
  if (run("simulate", {RDV_PLAN_EXE, "simulate", "--scenario", scenario(name), "--policy", policy_for(name), "--seed",
                       std::to_string(seed), "--json"},
          dir, &out) != 0)
    throw std::runtime_error("rdv_plan simulate failed: " + out);
  return json::parse(out);
}

/// One mission's three processes, on three hosts or (hosts == nullptr) on loopback.
class Mission {
 public:
  Mission(const fs::path& dir, const ThreeHosts* hosts, std::string scenario_name, std::uint64_t seed, double time_scale,
          double lease_s = kLease)
      : dir_(dir), hosts_(hosts), scenario_(std::move(scenario_name)), seed_(seed), time_scale_(time_scale), lease_s_(lease_s) {
    fs::create_directories(dir_);
  }
  void start() {
    const std::vector<std::string> common{"--scenario", scenario(scenario_), "--team", team_, "--domain",
                                          std::to_string(domain_), "--lease", std::to_string(lease_s_)};
    auto with = [&](std::string exe, std::vector<std::string> extra) {
      std::vector<std::string> a{std::move(exe)};
      a.insert(a.end(), common.begin(), common.end());
      a.insert(a.end(), extra.begin(), extra.end());
      return a;
    };
    auto place = [&](const std::string& host, std::vector<std::string> a) { return hosts_ ? hosts_->on(host, a) : a; };
    planner = std::make_unique<Child>(
        "planner",
        place("planner", with(RDV_PLANNER_EXE, {"--policy", policy_for(scenario_), "--seed", std::to_string(seed_),
                                                "--time-scale", std::to_string(time_scale_), "--out", dir_.string(),
                                                "--timeout", "120"})),
        dir_);
    uav = std::make_unique<Child>("uav", place("uav", with(RDV_UAV_EXE, {"--planner-wait", "60"})), dir_);
    ugv = std::make_unique<Child>("ugv", place("ugv", with(RDV_UGV_EXE, {"--planner-wait", "60"})), dir_);
  }
  /// Every process exits with `code` within `timeout`.
  void expect_exit(int code, std::chrono::milliseconds timeout = 120s) {
    for (Child* c : {planner.get(), uav.get(), ugv.get()}) {
      const auto rc = c->wait_exit(timeout);
      ASSERT_TRUE(rc.has_value()) << c->name() << " did not exit; its output:\n" << c->output();
      EXPECT_EQ(*rc, code) << c->name() << " exited with " << *rc << "; its output:\n" << c->output();
    }
  }
  json summary() const { return json::parse(read_file(dir_ / "summary.json")); }
  std::vector<json> mission_log() const {
    std::vector<json> out;
    std::istringstream in(read_file(dir_ / "mission_log.jsonl"));
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) out.push_back(json::parse(line));
    return out;
  }
  /// The number of decisions the planner has logged so far.
  int decisions_logged() const {
    int n = 0;
    std::istringstream in(read_file(dir_ / "mission_log.jsonl"));
    std::string line;
    while (std::getline(in, line))
      if (line.find("\"kind\":\"decision\"") != std::string::npos) ++n;
    return n;
  }

  std::unique_ptr<Child> planner, uav, ugv;

 private:
  fs::path dir_;
  const ThreeHosts* hosts_;
  std::string scenario_;
  std::uint64_t seed_;
  double time_scale_;
  double lease_s_;
  std::string team_ = "nt-" + std::to_string(::getpid());
  std::uint32_t domain_ = 170u + static_cast<std::uint32_t>(::getpid() % 16);
};

void expect_same_mission(const json& a, const json& b) {
  EXPECT_EQ(a.at("outcome"), b.at("outcome"));
  EXPECT_NEAR(a.at("total_time_s").get<double>(), b.at("total_time_s").get<double>(), 1e-6);
  EXPECT_NEAR(a.at("distance_m").get<double>(), b.at("distance_m").get<double>(), 1e-6);
  EXPECT_EQ(a.at("rendezvous_count"), b.at("rendezvous_count"));
  ASSERT_EQ(a.at("events").size(), b.at("events").size());
  for (std::size_t i = 0; i < a.at("events").size(); ++i) {
    const json& x = a["events"][i];
    const json& y = b["events"][i];
    SCOPED_TRACE("decision " + std::to_string(i));
    EXPECT_EQ(x.at("k"), y.at("k"));
    EXPECT_EQ(x.at("action"), y.at("action"));
    EXPECT_NEAR(x.at("time_s").get<double>(), y.at("time_s").get<double>(), 1e-6);
    EXPECT_EQ(x.at("rendezvous").is_null(), y.at("rendezvous").is_null());
    if (x.at("rendezvous").is_object() && y.at("rendezvous").is_object()) {
      EXPECT_EQ(x["rendezvous"].at("node"), y["rendezvous"].at("node"));
      EXPECT_EQ(x["rendezvous"].at("ugv_path"), y["rendezvous"].at("ugv_path"));
    }
  }
}

class ThreeHostsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
    dir_ = work_dir();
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
  Mission across(dir_ / "hosts", hosts_.get(), "isr_paper", seed, 0.0);
  across.start();
  across.expect_exit(0);
  Mission loopback(dir_ / "loopback", nullptr, "isr_paper", seed, 0.0);
  loopback.start();
  loopback.expect_exit(0);
  const json sim = simulate("isr_paper", seed, dir_);
  expect_same_mission(across.summary(), loopback.summary());
  expect_same_mission(across.summary(), sim);
  EXPECT_EQ(across.summary().at("outcome"), "completed");
  // Each participant really ran on its host's address: the profiles pin it there.
  for (const std::string h : {"planner", "uav", "ugv"})
    EXPECT_NE(read_file(dir_ / "profiles" / (h + ".xml")).find("<useBuiltinTransports>false"), std::string::npos);
}

// A cut shorter than the lease: reliable delivery catches up, nothing is declared lost and the
// mission flies exactly as the simulator says. The lease here is the processes' default (2 s);
// the cut lasts 0.5 s, measured from the moment the link is down to the moment it is up again,
// so with liveliness asserted every lease/4 the longest silence a reader sees stays below it.
TEST_F(ThreeHostsTest, CutShorterThanLeaseChangesNothing) {
  const std::uint64_t seed = 3;
  const double lease = 2.0;
  Mission m(dir_ / "m", hosts_.get(), "isr_paper", seed, 400.0, lease);  // ~19 s of wall time
  m.start();
  int decisions = 3;
  for (const std::string host : {"uav", "ugv", "planner"}) {
    ASSERT_TRUE(wait_until([&] { return m.decisions_logged() >= decisions; }, 60s)) << m.planner->output();
    hosts_->cut(host);
    const auto down = rdv::itest::Clock::now();
    std::this_thread::sleep_for(500ms);  // the stimulus: the cable stays out this long
    hosts_->restore(host);
    const double cut_s = std::chrono::duration<double>(rdv::itest::Clock::now() - down).count();
    std::cout << "[netns] " << host << " link down for " << cut_s << " s (lease " << lease << " s)\n";
    EXPECT_LT(cut_s, 0.6 * lease) << "the machine is too loaded to cut the link briefly enough";
    decisions += 3;
  }
  m.expect_exit(0);
  expect_same_mission(m.summary(), simulate("isr_paper", seed, dir_));
  for (const json& r : m.mission_log()) EXPECT_NE(r.value("kind", ""), "liveliness") << r.dump();
}

// A cut longer than the lease: the peer behind the cut link is declared lost within lease + 1 s,
// by its team's planner, with the right cause.
TEST_F(ThreeHostsTest, CutLongerThanLeaseDeclaresThePeerLost) {
  Mission m(dir_ / "m", hosts_.get(), "isr_paper", 3, 400.0);
  m.start();
  ASSERT_TRUE(wait_until([&] { return m.decisions_logged() >= 3; }, 60s)) << m.planner->output();
  hosts_->cut("ugv");
  const auto cut_at = rdv::itest::Clock::now();
  auto lost = [&] {
    for (const json& r : m.mission_log())
      if (r.value("kind", "") == "liveliness" && r.value("vehicle", "") == "ugv1" && !r.value("alive", true)) return true;
    return false;
  };
  ASSERT_TRUE(wait_until(lost, std::chrono::milliseconds(static_cast<int>((kLease + 1.0) * 1000))))
      << "the UGV was not declared lost within lease + 1 s of the cut\n" << m.planner->output();
  const double detect_s = std::chrono::duration<double>(rdv::itest::Clock::now() - cut_at).count();
  std::cout << "[netns] UGV link cut -> declared lost after " << detect_s << " s (lease " << kLease << " s)\n";
  EXPECT_GE(detect_s, kLease * 0.5);
  const auto rc = m.planner->wait_exit(30s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  EXPECT_EQ(m.summary().at("outcome"), "ugv_lost");
  hosts_->restore("ugv");
}

}  // namespace
