// A fleet as processes (docs/distributed.md, "Fleets"): rdv_planner on a fleet scenario, one
// rdv_uav_agent per UAV and one rdv_ugv_agent per UGV, secure by default (one identity per
// vehicle, make_credentials.sh --uavs --ugvs). Each UAV's mission equals its part of
// `rdv_plan simulate` on the fleet (the coupled trial: the same binding, δ_i, seeds, and the
// UGVs shared in the same order) — event-driven, and paced with any one vehicle killed and
// restarted, and the planner too. A vehicle's identity speaks only for itself.
#include <csignal>
#include <string>
#include <vector>

#include "mission_fixture.hpp"

namespace rdv::itest {
namespace {

std::string fleet_scenario(const std::string& name) {
  // The 2 x 1 toy fleet lives with the CLI cases (its UGV serves both UAVs: conflicts).
  if (name == "toy_fleet_2x1") return std::string(RDV_SCENARIOS_DIR) + "/../tests/cli/cases/toy_fleet_2x1.json";
  return scenario(name);
}

struct FleetSpec {
  std::string scenario = "toy_fleet_2x1";
  std::vector<std::string> uavs{"uav1", "uav2"};
  std::vector<std::string> ugvs{"ugv1"};
  std::uint64_t seed = 1;
  double time_scale = 0.0;
  bool secure = true;
  bool ros2 = false;  ///< every process with --ros2 (docs/interop.md)
  std::string team_suffix;  ///< another team of the same test (its own folder and team id, the same domain)
};

/// The processes of one fleet mission, each restartable with its very command line.
class FleetMission {
 public:
  explicit FleetMission(FleetSpec s)
      : spec_(std::move(s)),
        dir_(work_dir(spec_.team_suffix.empty() ? std::string() : "." + spec_.team_suffix)),
        team_(test_team() + spec_.team_suffix) {
    common_ = {"--scenario", fleet_scenario(spec_.scenario), "--team", team_, "--domain", std::to_string(domain_),
               "--lease", std::to_string(kLease)};
    if (spec_.ros2) common_.push_back("--ros2");
    if (spec_.secure) {
      std::string uavs, ugvs;
      for (const auto& u : spec_.uavs) uavs += (uavs.empty() ? "" : " ") + u;
      for (const auto& g : spec_.ugvs) ugvs += (ugvs.empty() ? "" : " ") + g;
      const fs::path cred = dir_ / "credentials";
      std::string out;
      if (run("make_credentials",
              {std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/make_credentials.sh", "--out", cred.string(), "--team", team_,
               "--uavs", uavs, "--ugvs", ugvs},
              dir_, &out) != 0)
        throw std::runtime_error("make_credentials.sh failed: " + out);
      common_.insert(common_.end(), {"--security", cred.string()});
    }
  }

  std::vector<std::string> args(const std::string& id) const {
    std::vector<std::string> a;
    if (id == "planner") {
      a = {RDV_PLANNER_EXE};
      a.insert(a.end(), common_.begin(), common_.end());
      a.insert(a.end(), {"--seed", std::to_string(spec_.seed), "--time-scale", std::to_string(spec_.time_scale), "--out",
                         (dir_ / "out").string(), "--timeout", "90"});
      return a;
    }
    const bool uav = id.rfind("uav", 0) == 0;
    a = {uav ? RDV_UAV_EXE : RDV_UGV_EXE};
    a.insert(a.end(), common_.begin(), common_.end());
    a.insert(a.end(), {uav ? "--uav-id" : "--ugv-id", id, "--state-dir", (dir_ / "state").string()});
    return a;
  }
  void start(const std::string& id) {
    const int run = ++runs_[id];
    if (procs_[id]) old_.push_back(std::move(procs_[id]));
    procs_[id] = std::make_unique<Child>(run == 1 ? id : id + ".run" + std::to_string(run), args(id), dir_);
  }
  void start_all() {
    for (const auto& u : spec_.uavs) start(u);
    for (const auto& g : spec_.ugvs) start(g);
    start("planner");
  }
  Child& proc(const std::string& id) { return *procs_.at(id); }
  /// Every process exits: the planner with `planner_rc`, every agent with 0.
  void expect_exits(int planner_rc = 0, std::chrono::milliseconds timeout = 90s) {
    for (auto& [id, c] : procs_) {
      const auto rc = c->wait_exit(timeout);
      ASSERT_TRUE(rc.has_value()) << id << " did not exit; its output:\n" << c->output();
      EXPECT_EQ(*rc, id == "planner" ? planner_rc : 0) << id << "'s output:\n" << c->output();
    }
  }
  json summary() const { return json::parse(read_file(dir_ / "out" / "summary.json")); }
  /// Whether the mission log has a decision of `uav` at tour node `k`.
  bool decided(const std::string& uav, int k) const {
    const fs::path p = dir_ / "out" / "mission_log.jsonl";
    if (!fs::exists(p)) return false;
    std::istringstream in(read_file(p));
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("\"kind\":\"decision\"") == std::string::npos) continue;
      try {
        const json r = json::parse(line);
        if (r.value("fleet_uav", "") == uav && r.value("k", -1) == k) return true;
      } catch (const json::exception&) {  // a line being written
      }
    }
    return false;
  }
  /// `rdv_plan simulate --json` on the fleet for trial 0 of the seed (the reference).
  json simulate() const {
    Child sim("simulate", {RDV_PLAN_EXE, "simulate", "--scenario", fleet_scenario(spec_.scenario), "--seed",
                           std::to_string(spec_.seed), "--json"},
              dir_);
    const auto rc = sim.wait_exit(60s);
    if (!rc || *rc != 0) throw std::runtime_error("rdv_plan simulate failed: " + sim.output());
    return json::parse(sim.output());
  }
  const FleetSpec& spec() const { return spec_; }
  const fs::path& dir() const { return dir_; }
  const std::string& team() const { return team_; }
  std::uint32_t domain() const { return domain_; }
  const std::vector<std::string>& common() const { return common_; }

 private:
  FleetSpec spec_;
  fs::path dir_;
  std::string team_;
  std::uint32_t domain_ = test_domain();
  std::vector<std::string> common_;
  std::map<std::string, std::unique_ptr<Child>> procs_;
  std::map<std::string, int> runs_;
  std::vector<std::unique_ptr<Child>> old_;
};

/// Every UAV's mission as the coupled trial flew it (expect_same_mission per UAV) and the
/// fleet's outcome.
void expect_same_fleet(const json& dist, const json& sim) {
  ASSERT_EQ(dist.at("uavs").size(), sim.at("uavs").size());
  for (std::size_t i = 0; i < sim["uavs"].size(); ++i) {
    const json& d = dist["uavs"][i];
    const json& s = sim["uavs"][i];
    SCOPED_TRACE(s.at("uav_id").get<std::string>());
    EXPECT_EQ(d.at("uav_id"), s.at("uav_id"));
    EXPECT_EQ(d.at("ugv_id"), s.at("ugv_id"));
    expect_same_mission(d, s);
  }
  EXPECT_NEAR(dist.at("sum_time_s").get<double>(), sim.at("sum_time_s").get<double>(), 1e-6);
  EXPECT_NEAR(dist.at("makespan_s").get<double>(), sim.at("makespan_s").get<double>(), 1e-6);
}

struct Case {
  std::string scenario;
  std::uint64_t seed;
  bool ros2 = false;
};
std::string name(const Case& c) { return c.scenario + "_seed" + std::to_string(c.seed) + (c.ros2 ? "_Ros2" : ""); }
void PrintTo(const Case& c, std::ostream* os) { *os << name(c); }

class FleetEqualsTheCoupledTrial : public ::testing::TestWithParam<Case> {};

TEST_P(FleetEqualsTheCoupledTrial, EveryUavFliesItsPartOfTheCoupledTrial) {
  FleetSpec s;
  s.scenario = GetParam().scenario;
  s.seed = GetParam().seed;
  s.ros2 = GetParam().ros2;
  if (s.scenario == "isr_fleet_3x2") {
    s.uavs = {"uav1", "uav2", "uav3"};
    s.ugvs = {"ugv1", "ugv2"};
  }
  FleetMission m(s);
  m.start_all();
  m.expect_exits();
  const json dist = m.summary();
  const json sim = m.simulate();
  EXPECT_EQ(dist.at("outcome"), sim.at("joint_outcome"));  // completed, or uav_depleted when one failed
  expect_same_fleet(dist, sim);
}

INSTANTIATE_TEST_SUITE_P(Fleet, FleetEqualsTheCoupledTrial,
                         ::testing::Values(Case{"toy_fleet_2x1", 1}, Case{"toy_fleet_2x1", 2}, Case{"toy_fleet_2x1", 3},
                                           Case{"isr_fleet_3x2", 1}, Case{"isr_fleet_3x2", 2},
                                           Case{"isr_fleet_3x2", 1, true}),
                         [](const auto& info) { return name(info.param); });

// Paced (200x: the toy fleet's 1588 s in about 8 s), a vehicle or the planner killed (SIGKILL)
// right after a decision of uav2 and restarted at once with its command line: it resumes (a vehicle
// from its checkpoint, the planner from its mission log, every UAV's core replaying its own
// records) and the mission is the uninterrupted one.
class FleetKill : public ::testing::TestWithParam<std::string> {};

TEST_P(FleetKill, AVehicleKilledAndRestartedResumesTheSameMission) {
  const std::string victim = GetParam();
  FleetSpec s;
  s.time_scale = 200.0;
  FleetMission m(s);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.decided("uav2", 1); }, 40s)) << m.proc("planner").output();
  m.proc(victim).signal(SIGKILL);
  const auto rc = m.proc(victim).wait_exit(5s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, -SIGKILL);
  m.start(victim);
  m.expect_exits();
  EXPECT_TRUE(m.proc(victim).output_contains(victim == "planner" ? "restarted (run 2)" : "resum")) << m.proc(victim).output();
  expect_same_fleet(m.summary(), m.simulate());
}

INSTANTIATE_TEST_SUITE_P(Fleet, FleetKill, ::testing::Values("uav1", "uav2", "ugv1", "planner"),
                         [](const auto& info) { return info.param; });

// Under DDS-Security each vehicle authenticates as itself: uav2's identity naming itself uav1 is
// refused by every peer, and the mission is flown by the real uav1 as if the impostor were not there.
TEST(Fleet, AUavsIdentityCannotSpeakForAnotherUav) {
  FleetSpec s;
  // Paced (200x, about 8 s): the impostor's handshake with every peer completes while the mission
  // runs (event-driven, the mission could end before the UGV matched it, and never see it).
  s.time_scale = 200.0;
  FleetMission m(s);
  std::vector<std::string> rogue = m.args("uav1");
  rogue.insert(rogue.end(), {"--security-identity", "uav2", "--planner-wait", "20"});
  for (auto& a : rogue)
    if (a == (m.dir() / "state").string()) a = (m.dir() / "rogue_state").string();
  Child impostor("impostor", rogue, m.dir());
  m.start_all();
  const std::string refused = "participant \"uav1@" + m.team() + "\" is not authenticated as uav1 (its certificate is uav2's): refused";
  EXPECT_TRUE(wait_until([&] { return m.proc("planner").output_contains(refused) && m.proc("ugv1").output_contains(refused); },
                         30s))
      << m.proc("planner").output() << m.proc("ugv1").output();
  m.expect_exits();
  expect_same_fleet(m.summary(), m.simulate());
  impostor.kill_now();
}

// Two fleet teams on one domain (docs/distributed.md, "Teams"), without DDS-Security so that every
// process sees the other team's samples: each flies its own mission, as if alone.
TEST(Fleet, TwoFleetTeamsOnOneDomainFlyTheirOwnMissions) {
  FleetSpec a;
  a.secure = false;
  a.team_suffix = "A";
  FleetSpec b = a;
  b.team_suffix = "B";
  b.seed = 2;
  FleetMission ma(a), mb(b);
  ASSERT_EQ(ma.domain(), mb.domain());
  ma.start_all();
  mb.start_all();
  ma.expect_exits();
  mb.expect_exits();
  expect_same_fleet(ma.summary(), ma.simulate());
  expect_same_fleet(mb.summary(), mb.simulate());
}

// A finished fleet mission has nothing to resume: a second run on the same --out says so in one
// line and exits 1, writing nothing.
TEST(Fleet, AFinishedFleetMissionIsNotFlownAgain) {
  FleetSpec s;
  s.secure = false;
  FleetMission m(s);
  m.start_all();
  m.expect_exits();
  const std::string before = read_file(m.dir() / "out" / "mission_log.jsonl");
  std::string out;
  EXPECT_EQ(run("again", m.args("planner"), m.dir(), &out), 1) << out;
  EXPECT_NE(out.find("mission_log.jsonl holds a finished mission (outcome completed, summary in"), std::string::npos) << out;
  EXPECT_EQ(read_file(m.dir() / "out" / "mission_log.jsonl"), before);
}

}  // namespace
}  // namespace rdv::itest
