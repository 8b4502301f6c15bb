#pragma once

// What the integration tests share: the test's work folder, scenarios and cached policies,
// `rdv_plan simulate` as the reference, the three processes of one mission (started,
// killed, restarted with the very same command line) and the comparison of two missions.
// Every test uses its own DDS domain and team ids; children are killed with their process
// group when a test ends, so no test leaves a process behind.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"
#include "rdv_test/test_domain.hpp"

namespace rdv::itest {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

inline constexpr double kLease = 1.0;  // liveliness lease of every process in these tests [s]

/// This test process's DDS domain, no other test process's (rdv_test/test_domain.hpp).
inline std::uint32_t test_domain() { return rdv::test::unique_test_domain(); }
inline std::string test_team() { return "it-" + std::to_string(::getpid()); }

inline fs::path work_dir(const std::string& suffix = {}) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name() + suffix;
  for (char& c : name)
    if (c == '/') c = '_';
  const fs::path d = fs::path(RDV_TEST_WORK_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs a command to completion; its exit code (-1: still running at the timeout, then killed).
inline int run(const std::string& name, std::vector<std::string> args, const fs::path& dir, std::string* out = nullptr,
               std::chrono::milliseconds timeout = 60s) {
  Child c(name, std::move(args), dir);
  const auto rc = c.wait_exit(timeout);
  if (out) *out = c.output();
  return rc ? *rc : -1;
}

inline std::string scenario(const std::string& name) { return std::string(RDV_SCENARIOS_DIR) + "/" + name + ".json"; }

/// The solved policy of a scenario, solved once and cached (keyed by the scenario's content).
inline std::string policy_for(const std::string& name) {
  const std::string text = read_file(scenario(name));
  const fs::path dir = fs::path(RDV_TEST_WORK_DIR) / "policies";
  fs::create_directories(dir);
  const fs::path p = dir / (name + "-" + std::to_string(std::hash<std::string>{}(text)) + ".json");
  if (fs::exists(p)) return p.string();
  const fs::path tmp = p.string() + "." + std::to_string(::getpid()) + ".tmp";  // tests run in parallel
  Child solve("solve-" + name + "-" + std::to_string(::getpid()),
              {RDV_PLAN_EXE, "solve", "--scenario", scenario(name), "--out", tmp.string()}, dir);
  const auto rc = solve.wait_exit(120s);
  if (!rc || *rc != 0) throw std::runtime_error("rdv_plan solve failed: " + solve.output());
  fs::rename(tmp, p);
  return p.string();
}

#ifdef RDV_LAUNCH_SCRIPTS_DIR
/// DDS-Security credentials for `team` (launch_scripts/make_credentials.sh), made once per test process.
inline fs::path credentials(const std::string& team) {
  const fs::path dir = fs::path(RDV_TEST_WORK_DIR) / ("credentials-" + std::to_string(::getpid())) / team;
  if (fs::exists(dir / "governance.p7s")) return dir;
  std::string out;
  if (run("make_credentials",
          {std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/make_credentials.sh", "--out", dir.string(), "--team", team},
          fs::path(RDV_TEST_WORK_DIR), &out) != 0)
    throw std::runtime_error("make_credentials.sh failed: " + out);
  return dir;
}
#endif

/// `rdv_plan simulate --json` for trial 0 of `seed` (with `extra` arguments, e.g. --disturbance).
inline json simulate(const std::string& name, std::uint64_t seed, const fs::path& dir,
                     const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{RDV_PLAN_EXE, "simulate", "--scenario", scenario(name), "--policy",
                                policy_for(name), "--seed", std::to_string(seed), "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  Child sim("simulate-" + std::to_string(seed) + (extra.empty() ? "" : "-extra"), std::move(args), dir);
  const auto rc = sim.wait_exit(60s);
  if (!rc || *rc != 0) throw std::runtime_error("rdv_plan simulate failed: " + sim.output());
  return json::parse(sim.output());
}

struct MissionSpec {
  std::string scenario = "toy";
  std::uint64_t seed = 1;
  double time_scale = 0.0;
  double timeout_s = 60.0;
  std::vector<std::string> uav_extra;      ///< extra rdv_uav_agent arguments
  std::vector<std::string> ugv_extra;      ///< extra rdv_ugv_agent arguments
  std::vector<std::string> planner_extra;  ///< extra rdv_planner arguments
  std::vector<std::string> agent_extra;    ///< extra arguments of both agents
  std::vector<std::string> all_extra;      ///< extra arguments of every process (e.g. --ros2)
  double lease_s = kLease;                 ///< --lease of every process
  /// Wraps a role's command line ("planner", "uav", "ugv"), e.g. to run it in a network
  /// namespace; the command line as it is when empty.
  std::function<std::vector<std::string>(const std::string& role, std::vector<std::string>)> wrap;
};

inline MissionSpec spec(std::string scenario_name, std::uint64_t seed, double time_scale = 0.0,
                        std::vector<std::string> uav_extra = {}) {
  MissionSpec s;
  s.scenario = std::move(scenario_name);
  s.seed = seed;
  s.time_scale = time_scale;
  s.uav_extra = std::move(uav_extra);
  return s;
}

/// The three processes of one mission. Each is started with a command line fixed at
/// construction; restart_*() starts it again with exactly that command line (its output goes
/// to "<name>.runN.log").
class Mission {
 public:
  explicit Mission(MissionSpec spec, std::string team_suffix = {})
      : spec_(std::move(spec)),
        dir_(work_dir(team_suffix.empty() ? std::string() : "." + team_suffix)),
        policy_(policy_for(spec_.scenario)),
        team_(test_team() + team_suffix) {
    auto common = std::vector<std::string>{"--scenario", scenario(spec_.scenario), "--team", team_, "--domain",
                                           std::to_string(domain_), "--lease", std::to_string(spec_.lease_s)};
    common.insert(common.end(), spec_.all_extra.begin(), spec_.all_extra.end());
    planner_args_ = {RDV_PLANNER_EXE};
    planner_args_.insert(planner_args_.end(), common.begin(), common.end());
    for (const std::string& s : {std::string("--policy"), policy_, std::string("--seed"), std::to_string(spec_.seed),
                                 std::string("--time-scale"), std::to_string(spec_.time_scale), std::string("--out"),
                                 dir_.string(), std::string("--timeout"), std::to_string(spec_.timeout_s)})
      planner_args_.push_back(s);
    planner_args_.insert(planner_args_.end(), spec_.planner_extra.begin(), spec_.planner_extra.end());
    auto agent = common;
    agent.insert(agent.end(), {"--state-dir", (dir_ / "state").string()});
    agent.insert(agent.end(), spec_.agent_extra.begin(), spec_.agent_extra.end());
    uav_args_ = {RDV_UAV_EXE};
    uav_args_.insert(uav_args_.end(), agent.begin(), agent.end());
    uav_args_.insert(uav_args_.end(), spec_.uav_extra.begin(), spec_.uav_extra.end());
    ugv_args_ = {RDV_UGV_EXE};
    ugv_args_.insert(ugv_args_.end(), agent.begin(), agent.end());
    ugv_args_.insert(ugv_args_.end(), spec_.ugv_extra.begin(), spec_.ugv_extra.end());
  }

  void start_planner() { planner = start("planner", planner_args_); }
  void start_uav() { uav = start("uav", uav_args_); }
  void start_ugv() { ugv = start("ugv", ugv_args_); }
  void start_all() {
    start_planner();
    start_uav();
    start_ugv();
  }
  /// The process of `role` ("planner", "uav", "ugv").
  std::unique_ptr<Child>& process(const std::string& role) { return role == "planner" ? planner : role == "uav" ? uav : ugv; }
  /// Starts `role` again with the same command line (the old process must have exited).
  void restart(const std::string& role) {
    auto& p = process(role);
    if (p) previous_.push_back(std::move(p));
    p = start(role, role == "planner" ? planner_args_ : role == "uav" ? uav_args_ : ugv_args_);
  }

  /// Waits for all three to exit; their exit codes (nullopt: still running at the timeout).
  void expect_clean_exit(std::chrono::milliseconds timeout = 60s) { expect_exits(0, timeout); }
  /// The planner ended the mission as aborted (exit 2) and the agents took its word (exit 0).
  void expect_aborted_exit(std::chrono::milliseconds timeout = 10s) { expect_exits(2, timeout); }
  void expect_exits(int planner_rc, std::chrono::milliseconds timeout) {
    for (Child* c : {planner.get(), uav.get(), ugv.get()}) {
      const auto rc = c->wait_exit(timeout);
      ASSERT_TRUE(rc.has_value()) << c->name() << " did not exit; its output:\n" << c->output();
      const int want = c == planner.get() ? planner_rc : 0;
      EXPECT_EQ(*rc, want) << c->name() << " exited with " << *rc << "; its output:\n" << c->output();
    }
  }
  json summary() const { return json::parse(read_file(dir_ / "summary.json")); }
  bool has_summary() const { return fs::exists(dir_ / "summary.json"); }
  /// Every line of the mission log, parsed (throws if a line is not JSON).
  std::vector<json> mission_log() const {
    std::vector<json> out;
    std::istringstream in(read_file(dir_ / "mission_log.jsonl"));
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) out.push_back(json::parse(line));
    return out;
  }
  bool log_has(const std::function<bool(const json&)>& pred) const {
    if (!fs::exists(dir_ / "mission_log.jsonl")) return false;
    try {
      for (const auto& r : mission_log())
        if (pred(r)) return true;
    } catch (const json::exception&) {  // a line being written
    }
    return false;
  }
  bool log_has_kind(const std::string& kind) const {
    return log_has([&](const json& r) { return r.value("kind", "") == kind; });
  }
  /// How many records of `kind` the mission log has so far (whole lines only).
  int log_count(const std::string& kind) const {
    if (!fs::exists(dir_ / "mission_log.jsonl")) return 0;
    int n = 0;
    std::istringstream in(read_file(dir_ / "mission_log.jsonl"));
    std::string line;
    while (std::getline(in, line))
      if (line.find("\"kind\":\"" + kind + "\"") != std::string::npos) ++n;
    return n;
  }

  const MissionSpec& spec() const { return spec_; }
  const fs::path& dir() const { return dir_; }
  const std::string& team() const { return team_; }
  std::uint32_t domain() const { return domain_; }

  std::unique_ptr<Child> planner, uav, ugv;

 private:
  std::unique_ptr<Child> start(const std::string& role, const std::vector<std::string>& args) {
    const int run = ++runs_[role];
    return std::make_unique<Child>(run == 1 ? role : role + ".run" + std::to_string(run),
                                   spec_.wrap ? spec_.wrap(role, args) : args, dir_);
  }

  MissionSpec spec_;
  fs::path dir_;
  std::string policy_;
  std::string team_;
  std::uint32_t domain_ = test_domain();
  std::vector<std::string> planner_args_, uav_args_, ugv_args_;
  std::map<std::string, int> runs_;
  std::vector<std::unique_ptr<Child>> previous_;
};

/// Same actions at every node, same rendezvous points, total time and distance to 1e-6,
/// same outcome.
inline void expect_same_mission(const json& dist, const json& sim) {
  EXPECT_EQ(dist.at("outcome"), sim.at("outcome"));
  EXPECT_NEAR(dist.at("total_time_s").get<double>(), sim.at("total_time_s").get<double>(), 1e-6);
  EXPECT_NEAR(dist.at("distance_m").get<double>(), sim.at("distance_m").get<double>(), 1e-6);
  EXPECT_EQ(dist.at("rendezvous_count"), sim.at("rendezvous_count"));
  EXPECT_EQ(dist.at("decisions"), sim.at("decisions"));
  const auto& de = dist.at("events");
  const auto& se = sim.at("events");
  ASSERT_EQ(de.size(), se.size());
  for (std::size_t i = 0; i < de.size(); ++i) {
    SCOPED_TRACE("tour node " + std::to_string(i));
    EXPECT_EQ(de[i].at("k"), se[i].at("k"));
    EXPECT_EQ(de[i].at("action"), se[i].at("action"));
    EXPECT_EQ(de[i].at("off_model"), se[i].at("off_model"));
    EXPECT_NEAR(de[i].at("time_s").get<double>(), se[i].at("time_s").get<double>(), 1e-6);
    EXPECT_NEAR(de[i].at("energy_j").get<double>(), se[i].at("energy_j").get<double>(), 1e-6);
    EXPECT_EQ(de[i].at("rendezvous").is_null(), se[i].at("rendezvous").is_null());
    if (de[i].at("rendezvous").is_object() && se[i].at("rendezvous").is_object()) {
      EXPECT_EQ(de[i]["rendezvous"].at("node"), se[i]["rendezvous"].at("node"));
      EXPECT_NEAR(de[i]["rendezvous"].at("meet_after_s").get<double>(), se[i]["rendezvous"].at("meet_after_s").get<double>(),
                  1e-6);
      EXPECT_EQ(de[i]["rendezvous"].at("ugv_path"), se[i]["rendezvous"].at("ugv_path"));
    }
  }
}

}  // namespace rdv::itest
