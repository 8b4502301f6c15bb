#pragma once

// One distributed mission for the integration tests that run the three processes in other
// settings (three network namespaces, DDS-Security): its command lines, its outputs, and the
// comparison with `rdv_plan simulate --json`. Needs RDV_PLANNER_EXE, RDV_UAV_EXE, RDV_UGV_EXE,
// RDV_PLAN_EXE, RDV_SCENARIOS_DIR and RDV_TEST_WORK_DIR.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "process.hpp"

namespace rdv::itest {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

/// A fresh folder for the current test: RDV_TEST_WORK_DIR/<prefix>.<suite>.<name>.
inline fs::path test_work_dir(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = prefix + "." + info->test_suite_name() + "." + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  const fs::path d = fs::path(RDV_TEST_WORK_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string scenario_file(const std::string& name) {
  return std::string(RDV_SCENARIOS_DIR) + "/" + name + ".json";
}

/// Runs a command to completion; its exit code (-1: still running at the timeout, then killed).
inline int run(const std::string& name, std::vector<std::string> args, const fs::path& dir, std::string* out = nullptr,
               std::chrono::milliseconds timeout = 60s) {
  Child c(name, std::move(args), dir);
  const auto rc = c.wait_exit(timeout);
  if (out) *out = c.output();
  return rc ? *rc : -1;
}

/// The solved policy of a scenario, solved once per test binary run (written atomically).
inline std::string policy_for(const std::string& name) {
  const fs::path dir = fs::path(RDV_TEST_WORK_DIR) / ("policies-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".json");
  if (fs::exists(p)) return p.string();
  std::string out;
  const fs::path tmp = dir / (name + ".json.tmp");
  if (run("solve-" + name, {RDV_PLAN_EXE, "solve", "--scenario", scenario_file(name), "--out", tmp.string()}, dir, &out,
          120s) != 0)
    throw std::runtime_error("rdv_plan solve failed: " + out);
  fs::rename(tmp, p);
  return p.string();
}

/// `rdv_plan simulate --json` for trial 0 of `seed`.
inline json simulate(const std::string& name, std::uint64_t seed, const fs::path& dir) {
  std::string out;
  if (run("simulate", {RDV_PLAN_EXE, "simulate", "--scenario", scenario_file(name), "--policy", policy_for(name),
                       "--seed", std::to_string(seed), "--json"},
          dir, &out) != 0)
    throw std::runtime_error("rdv_plan simulate failed: " + out);
  return json::parse(out);
}

struct MissionOptions {
  std::string scenario = "toy";
  std::uint64_t seed = 1;
  double time_scale = 0.0;
  double lease_s = 1.0;
  std::string team = "it-" + std::to_string(::getpid());
  std::uint32_t domain = 170u + static_cast<std::uint32_t>(::getpid() % 16);
  /// Extra arguments of each process: role ("planner", "uav", "ugv") -> arguments.
  std::function<std::vector<std::string>(const std::string& role)> extra;
  /// Wraps a role's command line (e.g. to run it in a network namespace); identity if empty.
  std::function<std::vector<std::string>(const std::string& role, std::vector<std::string>)> wrap;
};

/// One mission's three processes.
class Mission {
 public:
  Mission(fs::path dir, MissionOptions o) : dir_(std::move(dir)), o_(std::move(o)) { fs::create_directories(dir_); }

  void start() {
    planner = launch("planner", RDV_PLANNER_EXE,
                     {"--policy", policy_for(o_.scenario), "--seed", std::to_string(o_.seed), "--time-scale",
                      std::to_string(o_.time_scale), "--out", dir_.string(), "--timeout", "120"});
    uav = launch("uav", RDV_UAV_EXE, {"--planner-wait", "60"});
    ugv = launch("ugv", RDV_UGV_EXE, {"--planner-wait", "60"});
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
  /// The number of decisions the planner has logged so far (counts whole lines only).
  int decisions_logged() const {
    int n = 0;
    std::istringstream in(read_file(dir_ / "mission_log.jsonl"));
    std::string line;
    while (std::getline(in, line))
      if (line.find("\"kind\":\"decision\"") != std::string::npos) ++n;
    return n;
  }
  const MissionOptions& options() const { return o_; }
  const fs::path& dir() const { return dir_; }

  std::unique_ptr<Child> planner, uav, ugv;

 private:
  std::unique_ptr<Child> launch(const std::string& role, const std::string& exe, std::vector<std::string> own) {
    std::vector<std::string> a{exe,      "--scenario", scenario_file(o_.scenario), "--team", o_.team, "--domain",
                               std::to_string(o_.domain), "--lease", std::to_string(o_.lease_s)};
    a.insert(a.end(), own.begin(), own.end());
    if (o_.extra) {
      const auto e = o_.extra(role);
      a.insert(a.end(), e.begin(), e.end());
    }
    if (o_.wrap) a = o_.wrap(role, std::move(a));
    return std::make_unique<Child>(role, a, dir_);
  }

  fs::path dir_;
  MissionOptions o_;
};

/// Same outcome, time and distance (1e-6), rendezvous, and the same action, time and
/// rendezvous point at every decision.
inline void expect_same_mission(const json& a, const json& b) {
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

}  // namespace rdv::itest
