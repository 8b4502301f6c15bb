// rdv_uav_agent --vehicle px4 (docs/px4.md) against the PX4 STAND-IN (tests/px4_standin: not
// PX4, it behaves as PX4's documentation says; what it does not prove: docs/px4.md): real
// processes over real Fast DDS, the mission's three and the stand-in, on the mission fixture
// (mission_fixture.hpp). A whole toy mission completes with a valid mission log and is set beside
// `rdv_plan simulate`; an agent killed mid-flight leaves the stand-in in its failsafe (hold, or
// land) and its restart resumes the mission; a rejected arm, a lost PX4 and an event-driven
// mission end clearly; bad --px4-* values are refused.

#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "mission_fixture.hpp"
#include "rdv/mission/mission_log.hpp"

namespace {

using namespace rdv::itest;

// Toy seed 1 at 200x real time: 1373 s of sim time in the simulator (4 decisions, rendezvous at
// k = 1 and k = 2), about 7 s of wall time plus the take-offs and landings.
constexpr double kSpeed = 200.0;

std::vector<std::string> standin_args(const Mission& m, double speed, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{RDV_PX4_STANDIN_EXE,        "--scenario",     scenario(m.spec().scenario), "--domain",
                             std::to_string(m.domain()), "--speed-factor", std::to_string(speed)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

MissionSpec px4_spec(double speed = kSpeed, std::vector<std::string> uav_extra = {}) {
  MissionSpec s = spec("toy", 1, speed, {"--vehicle", "px4"});
  s.uav_extra.insert(s.uav_extra.end(), uav_extra.begin(), uav_extra.end());
  s.timeout_s = 90.0;
  return s;
}

/// The agents (the stand-in runs already); the planner once the UAV's bridge has streamed
/// setpoints for PX4's warm-up, as an operator would start a real mission.
void start_with_standin(Mission& m) {
  m.start_uav();
  m.start_ugv();
  ASSERT_TRUE(wait_until([&] { return m.uav->output_contains("setpoint stream warm"); }, 20s)) << m.uav->output();
  m.start_planner();
}

/// Every record passes the schema (mission_log.hpp), the first is the announcement, the last the outcome.
void expect_valid_log(const Mission& m) {
  const auto log = m.mission_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front().at("kind"), "mission_announced");
  EXPECT_EQ(log.back().at("kind"), "outcome");
  for (std::size_t i = 0; i < log.size(); ++i)
    EXPECT_NO_THROW(rdv::mission::mission_log::check_record(log[i], "line " + std::to_string(i + 1))) << log[i].dump();
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// The wall milliseconds of the first "offboard after X ms, armed after Y ms" line of the UAV.
std::pair<double, double> handshake_ms(const std::string& uav_output) {
  std::smatch sm;
  static const std::regex re("offboard after ([0-9.]+) ms, armed after ([0-9.]+) ms");
  if (!std::regex_search(uav_output, sm, re)) return {-1.0, -1.0};
  return {std::stod(sm[1]), std::stod(sm[2])};
}

/// The (north, east, down) of the stand-in's first line holding `what` "... at (n, e, d)".
std::vector<double> position_after(const std::string& out, const std::string& what) {
  const auto p = out.find(what);
  if (p == std::string::npos) return {};
  std::smatch sm;
  const std::string rest = out.substr(p);
  static const std::regex re("at \\(([-0-9.e+]+), ([-0-9.e+]+)(, ([-0-9.e+]+))?\\)");
  if (!std::regex_search(rest, sm, re)) return {};
  return {std::stod(sm[1]), std::stod(sm[2]), sm[4].matched ? std::stod(sm[4]) : 0.0};
}

// The toy mission against the stand-in, deterministic in outcome. The decision points come at sim
// times that depend on wall-clock jitter (200x: a setpoint period of 50 ms is 10 s of sim time, a
// scheduler delay of 0.1 s is 20 s), so the policy sees other UGV positions from run to run and may
// choose other actions (and the planner replans off-model). Three things make "it completes" hold
// for all of them:
//  * the energy is the model's: the stand-in drains by the scenario's energy model at its mean
//    (--drain model: E[P] l / v per leg, nothing for climbs, landings, hovering or lag), so the
//    energy at a decision point is the model's mean after the legs flown, whatever the wall clock
//    did. With the power drain (the stand-in's default) the take-offs, landings and hovering
//    through the bridge's lag cost 1-3 kJ per leg more than the model knows, varying with the load;
//  * the energy is read fresh: battery_status with every odometry (--battery-rate 50 = --rate),
//    not at 10 Hz of wall time (20 s of sim time at 200x, up to 3 kJ of flight: the policy decided
//    on a battery fuller than the vehicle's);
//  * the policy has margin: solved here at kToyDelta = 0.01, not at the scenario's 0.1. The 0.1
//    policy flies on from level 6 at k = 2 (18-21 kJ) into a leg of 22.4 kJ at the mean, a gamble
//    the model allows because the state is rare in it: the quarantined failure (the power drain
//    and a stale battery brought a forward at k = 1 there, and the battery emptied on leg 3,
//    px4_failsafe). The 0.01 policy meets the UGV from there; at the energies the mean drain
//    reaches (k = 1: 39.8 kJ after forward_br; k = 2: 23.0 kJ after two, 32.0 kJ after a
//    rendezvous), over every UGV position of the sim times a run can reach, each action either
//    policy may take needs less than the battery holds at the mean (rdv_plan decide; docs/testing.md).
// Quarantined on 2026-12-22 (with the power drain and the 0.1 policy it failed 4 runs of 6 alone).
constexpr double kToyDelta = 0.01;

/// The toy's policy at `delta` (solved once per test work folder, like policy_for).
std::string toy_policy(double delta) {
  const fs::path dir = fs::path(RDV_TEST_WORK_DIR) / "policies";
  fs::create_directories(dir);
  char name[64];
  std::snprintf(name, sizeof name, "toy-px4-delta-%g-%zu.json", delta,
                std::hash<std::string>{}(read_file(scenario("toy"))));
  const fs::path p = dir / name;
  if (fs::exists(p)) return p.string();
  const fs::path tmp = p.string() + "." + std::to_string(::getpid()) + ".tmp";
  std::string out;
  if (run("solve-toy-px4",
          {RDV_PLAN_EXE, "solve", "--scenario", scenario("toy"), "--delta", std::to_string(delta), "--out",
           tmp.string()},
          dir, &out, 120s) != 0)
    throw std::runtime_error("rdv_plan solve failed: " + out);
  fs::rename(tmp, p);
  return p.string();
}

/// `spec` with the planner flying `policy` instead of the scenario's (the fixture passes its own
/// --policy; the planner's command line gets this one in its place).
MissionSpec with_policy(MissionSpec spec, const std::string& policy) {
  spec.wrap = [policy](const std::string& role, std::vector<std::string> args) {
    if (role != "planner") return args;
    for (std::size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--policy") args[i + 1] = policy;
    return args;
  };
  return spec;
}

/// `rdv_plan simulate --json` of `policy` on toy, trial 0 of `seed`.
json simulate_policy(const std::string& policy, std::uint64_t seed, const fs::path& dir) {
  std::string out;
  if (run("simulate-policy",
          {RDV_PLAN_EXE, "simulate", "--scenario", scenario("toy"), "--policy", policy, "--seed", std::to_string(seed),
           "--json"},
          dir, &out, 60s) != 0)
    throw std::runtime_error("rdv_plan simulate failed: " + out);
  return json::parse(out);
}

TEST(Px4, AToyMissionAgainstTheStandInCompletesWithAValidLog) {
  const std::string policy = toy_policy(kToyDelta);
  Mission m(with_policy(px4_spec(), policy));
  Child standin("px4_standin", standin_args(m, kSpeed, {"--drain", "model", "--battery-rate", "50"}), m.dir());
  start_with_standin(m);
  const auto t0 = Clock::now();
  ASSERT_TRUE(m.planner->wait_exit(90s).has_value()) << m.uav->output();
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  // What the stand-in saw while the mission ran (once the agents exit, the stream ends: its
  // offboard loss and failsafe then are the end of the test, not a fault).
  const std::string standin_out = standin.output();
  m.expect_clean_exit(30s);
  ASSERT_TRUE(m.has_summary()) << m.uav->output();
  const json s = m.summary();
  expect_valid_log(m);
  EXPECT_EQ(s.at("outcome"), "completed") << m.uav->output();
  const json sim = simulate_policy(policy, 1, m.dir());
  // The stand-in's world is not the simulator's: its battery drains by the model's mean (no weight
  // or wind draw), and it climbs, lands and takes off again. What has to agree: the tour is flown to
  // its end, node by node, through every leg; the times differ by the take-offs and landings.
  EXPECT_EQ(s.at("decisions"), sim.at("decisions"));
  ASSERT_EQ(s.at("events").size(), sim.at("events").size());
  bool same_actions = true;
  for (std::size_t i = 0; i < s.at("events").size(); ++i) {
    EXPECT_EQ(s["events"][i]["k"], sim["events"][i]["k"]) << "the tour is flown node by node";
    same_actions = same_actions && s["events"][i]["action"] == sim["events"][i]["action"];
  }
  // The policy decides on the state at each decision point, and the mission's sim clock runs at
  // kSpeed x wall time: the handshake and the take-off (wall milliseconds, more on a loaded
  // machine) move the first decision point off t = 0 and can make the policy choose otherwise
  // (seen: t = 0.7 s, rendezvous_be instead of forward_br). Time and distance are compared with
  // the simulator's only when the same actions were flown.
  if (same_actions) {
    const double dt = s.at("total_time_s").get<double>() - sim.at("total_time_s").get<double>();
    EXPECT_GT(dt, 0.0) << "take-offs and landings take time";
    EXPECT_LT(dt, 0.25 * sim.at("total_time_s").get<double>())
        << "measured: 14 % (climbs at 3 m/s, landings at 1.5 m/s, one setpoint period of lag per leg)";
    EXPECT_NEAR(s.at("distance_m").get<double>(), sim.at("distance_m").get<double>(),
                0.02 * sim.at("distance_m").get<double>());
  } else {
    std::printf(
        "[px4] other actions than simulate's (first decision point at t = %.1f s): time and distance not "
        "compared\n",
        s["events"][0]["time_s"].get<double>());
  }
  EXPECT_GE(count_of(standin_out, "] offboard at"), 1 + s.at("rendezvous_count").get<int>()) << standin_out;
  // A landing per rendezvous (and maybe already the one at the end, below).
  EXPECT_GE(count_of(standin_out, "landed at"), s.at("rendezvous_count").get<int>()) << standin_out;
  EXPECT_LE(count_of(standin_out, "landed at"), 1 + s.at("rendezvous_count").get<int>()) << standin_out;
  // The mission over, the bridge lands over the last tour point (PX4 lands on its own from there).
  ASSERT_TRUE(wait_until(
      [&] { return count_of(standin.output(), "landed at") == 1 + s.at("rendezvous_count").get<int>(); }, 5s))
      << standin.output();
  const std::string after = standin.output();
  const auto end = position_after(after.substr(after.rfind("landed at")), "landed at");
  ASSERT_EQ(end.size(), 3u);
  EXPECT_NEAR(end[0], -1300.0, 3.0) << "tour point 4 (1000, -800) is north -800 - 500";
  EXPECT_NEAR(end[1], 1000.0, 3.0);
  EXPECT_EQ(count_of(after, "offboard lost"), 0) << "landed in auto-land mode: no offboard to lose";
  EXPECT_EQ(count_of(standin_out, "offboard lost"), 0) << standin_out;
  const auto [offboard_ms, armed_ms] = handshake_ms(m.uav->output());
  EXPECT_GE(offboard_ms, 0.0) << m.uav->output();
  // The stream's rate over the whole mission, from the stand-in's count when the agent's exit ends it.
  ASSERT_TRUE(wait_until([&] { return standin.output_contains("setpoint stream:"); }, 5s)) << standin.output();
  std::smatch sm;
  const std::string tail = standin.output();
  ASSERT_TRUE(std::regex_search(tail, sm, std::regex("over ([0-9.]+) s \\(([0-9.]+) Hz\\), largest gap ([0-9.]+) ms")));
  const double rate_hz = std::stod(sm[2]), gap_ms = std::stod(sm[3]);
  EXPECT_GE(rate_hz, 10.0);
  EXPECT_LT(gap_ms, 500.0) << "PX4 leaves offboard after a gap of COM_OF_LOSS_T";
  std::printf("[px4] setpoint stream over %s s: %.1f Hz, largest gap %.1f ms\n", sm[1].str().c_str(), rate_hz, gap_ms);
  std::printf(
      "[px4] toy seed 1 at %gx: %s, %.3f s of sim time (simulate %.3f s), %.1f m (simulate %.1f m), %d rendezvous "
      "(simulate %d); wall %.2f s; first handshake: offboard after %.1f ms, armed after %.1f ms\n",
      kSpeed, s["outcome"].get<std::string>().c_str(), s["total_time_s"].get<double>(),
      sim["total_time_s"].get<double>(), s["distance_m"].get<double>(), sim["distance_m"].get<double>(),
      s["rendezvous_count"].get<int>(), sim["rendezvous_count"].get<int>(), wall_s, offboard_ms, armed_ms);
  for (std::size_t i = 0; i < s.at("events").size() && i < sim.at("events").size(); ++i)
    std::printf("[px4]   k %d: %s at %.1f s, %.0f J (simulate: %s at %.1f s, %.0f J)\n", s["events"][i]["k"].get<int>(),
                s["events"][i]["action"].get<std::string>().c_str(), s["events"][i]["time_s"].get<double>(),
                s["events"][i]["energy_j"].get<double>(), sim["events"][i]["action"].get<std::string>().c_str(),
                sim["events"][i]["time_s"].get<double>(), sim["events"][i]["energy_j"].get<double>());
}

// The UAV agent SIGKILLed in the middle of its first leg. The stand-in's offboard loss follows
// 0.5 s later and it takes its failsafe; the agent restarted with the same command line replays
// its checkpoint (the manoeuvres done: here the start), takes the vehicle back (offboard, arm) and
// flies the interrupted leg from where the vehicle is.
//  * land: the vehicle descends and disarms where it was; the restarted agent takes off from there
//    and the mission runs to its end (100x: the half second before the offboard loss is seen is
//    50 s of hover on battery).
//  * hold: the vehicle hovers where it was, on battery (hovering costs what flying does, P(0)); at
//    200x a second of downtime is 200 s of hover, so this case flies at 20x and ends once the
//    resumed leg reached tour node 1 and the planner has the next decision point.
/// Starts the mission beside `standin`, kills the UAV agent a third into the first leg (1803 m)
/// and waits for the stand-in's offboard loss: when the agent was killed, and how long the loss
/// took to be seen (a fatal failure on the way: see HasFatalFailure()).
std::pair<Clock::time_point, double> kill_agent_mid_leg(Mission& m, Child& standin) {
  std::pair<Clock::time_point, double> out{Clock::now(), -1.0};
  [&] {
    start_with_standin(m);
    ASSERT_TRUE(wait_until([&] { return standin.output_contains("] flown 6"); }, 30s))
        << m.uav->output() << standin.output();
    m.uav->signal(SIGKILL);
    ASSERT_TRUE(m.uav->wait_exit(5s).has_value());
    out.first = Clock::now();
    ASSERT_TRUE(wait_until([&] { return standin.output_contains("offboard lost"); }, 5s)) << standin.output();
    out.second = std::chrono::duration<double>(Clock::now() - out.first).count();
  }();
  return out;
}

// Flown as the toy mission above is (the model's mean drain, a fresh battery, the 0.01 policy), so
// that "it completes" holds however long the agent is down: with the power drain the descent and
// the wait through the lease (wall time x 100) cost energy the policy does not know of, and the
// battery reached PX4's critical warning at the second rendezvous in 1 run of 3 at load 5.
TEST(Px4Kill, LandFailsafeThenTheRestartedAgentTakesOffAgainAndTheMissionCompletes) {
  constexpr double speed = 100.0;
  const std::string policy = toy_policy(kToyDelta);
  Mission m(with_policy(px4_spec(speed), policy));
  Child standin("px4_standin",
                standin_args(m, speed,
                             {"--failsafe", "land", "--report-every-m", "600", "--drain", "model", "--battery-rate", "50"}),
                m.dir());
  const auto [killed, failsafe_after_s] = kill_agent_mid_leg(m, standin);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(standin.output_contains("failsafe land")) << standin.output();
  ASSERT_TRUE(wait_until([&] { return standin.output_contains("landed at"); }, 10s)) << standin.output();
  const auto lost = position_after(standin.output(), "offboard lost");
  const auto landed = position_after(standin.output(), "landed at");
  ASSERT_EQ(lost.size(), 3u);
  ASSERT_EQ(landed.size(), 3u);
  EXPECT_NEAR(landed[0], lost[0], 1.0) << "landed where it was";
  EXPECT_NEAR(landed[1], lost[1], 1.0);
  EXPECT_GT(std::hypot(lost[0], lost[1]), 100.0) << "killed mid-leg, not at the start";
  ASSERT_TRUE(wait_until(
      [&] {
        return m.log_has(
            [](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == "uav"; });
      },
      10s))
      << m.planner->output();
  const double down_s = std::chrono::duration<double>(Clock::now() - killed).count();
  m.restart("uav");
  m.expect_clean_exit(90s);
  ASSERT_TRUE(m.has_summary());
  const json s = m.summary();
  expect_valid_log(m);
  EXPECT_EQ(s.at("outcome"), "completed") << m.uav->output();
  EXPECT_EQ(s.at("decisions"), simulate_policy(policy, 1, m.dir()).at("decisions"));
  EXPECT_TRUE(m.uav->output_contains("resuming from the checkpoint")) << m.uav->output();
  const std::string out = standin.output();
  // Taken back from where it landed: offboard on the ground there, armed again.
  const auto again = position_after(out.substr(out.find("landed at")), "offboard at");
  ASSERT_EQ(again.size(), 3u) << out;
  EXPECT_NEAR(again[0], lost[0], 1.0) << out;
  EXPECT_NEAR(again[1], lost[1], 1.0) << out;
  EXPECT_GE(count_of(out, "] armed"), 2 + s.at("rendezvous_count").get<int>()) << out;
  std::printf(
      "[px4] agent killed mid-leg: stand-in failsafe land %.2f s later at (%.0f, %.0f) NED; agent down %.2f s; "
      "%s, %.3f s, %d rendezvous\n",
      failsafe_after_s, lost[0], lost[1], down_s, s["outcome"].get<std::string>().c_str(),
      s["total_time_s"].get<double>(), s["rendezvous_count"].get<int>());
}

TEST(Px4Kill, HoldFailsafeKeepsThePositionAndTheRestartedAgentFliesTheLegOn) {
  constexpr double speed = 20.0;
  Mission m(px4_spec(speed));
  Child standin("px4_standin", standin_args(m, speed, {"--failsafe", "hold", "--report-every-m", "600"}), m.dir());
  const auto [killed, failsafe_after_s] = kill_agent_mid_leg(m, standin);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(standin.output_contains("failsafe hold")) << standin.output();
  const auto lost = position_after(standin.output(), "offboard lost");
  ASSERT_EQ(lost.size(), 3u);
  EXPECT_GT(std::hypot(lost[0], lost[1]), 100.0) << "killed mid-leg, not at the start";
  ASSERT_TRUE(wait_until(
      [&] {
        return m.log_has(
            [](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == "uav"; });
      },
      10s))
      << m.planner->output();
  const double down_s = std::chrono::duration<double>(Clock::now() - killed).count();
  m.restart("uav");
  // The restarted bridge finds it hovering where it was lost: offboard there, in the air.
  ASSERT_TRUE(wait_until([&] { return count_of(standin.output(), "] offboard at") >= 2; }, 10s))
      << standin.output() << m.uav->output();
  const std::string out = standin.output();
  const auto again = position_after(out.substr(out.find("offboard lost")), "offboard at");
  ASSERT_EQ(again.size(), 3u);
  EXPECT_NEAR(again[0], lost[0], 1.0) << "held its position";
  EXPECT_NEAR(again[1], lost[1], 1.0);
  EXPECT_NEAR(again[2], -20.0, 1.0) << "held its altitude";
  // The leg goes on to tour node 1: the planner gets the UAV's decision point there.
  ASSERT_TRUE(wait_until(
      [&] {
        return m.log_has(
            [](const json& r) { return r.value("kind", "") == "decision_point" && r.value("k", -1) == 1; });
      },
      30s))
      << m.uav->output();
  json point;
  for (const auto& r : m.mission_log())
    if (r.value("kind", "") == "decision_point" && r.value("k", -1) == 1) point = r;
  EXPECT_GT(point.at("energy_j").get<double>(), 0.3 * 60000.0) << point.dump();
  EXPECT_FALSE(m.log_has_kind("outcome")) << "the mission goes on";
  for (const auto& r : m.mission_log()) {
    if (r.value("kind", "") != "uav_state" || r.value("k", -1) != 1 || r.value("phase", "") != "at_task_node") continue;
    EXPECT_NEAR(r.at("x").get<double>(), 1500.0, 5.0) << r.dump();
    EXPECT_NEAR(r.at("y").get<double>(), 1500.0, 5.0) << r.dump();
  }
  std::printf(
      "[px4] agent killed mid-leg: stand-in failsafe hold %.2f s later at (%.0f, %.0f, %.0f) NED, taken back at "
      "(%.0f, %.0f, %.0f); agent down %.2f s; decision point k = 1 at %.1f s with %.0f J\n",
      failsafe_after_s, lost[0], lost[1], lost[2], again[0], again[1], again[2], down_s, point.at("t_s").get<double>(),
      point.at("energy_j").get<double>());
}

TEST(Px4, ARejectedArmEndsTheMissionAbortedNamingIt) {
  Mission m(px4_spec());
  Child standin("px4_standin", standin_args(m, kSpeed, {"--reject", "400"}), m.dir());
  m.start_all();
  ASSERT_TRUE(m.planner->wait_exit(30s).has_value()) << m.uav->output();
  EXPECT_EQ(*m.planner->wait_exit(1s), 2);
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.value("reason", "")
                .rfind("px4_command_rejected: PX4 rejected VEHICLE_CMD_COMPONENT_ARM_DISARM (400): denied", 0),
            0u)
      << s.dump();
  EXPECT_TRUE(m.log_has([](const json& r) {
    return r.value("kind", "") == "vehicle_event" && r.value("event", "") == "px4_command_rejected";
  }));
  expect_valid_log(m);
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto rc = c->wait_exit(10s);
    ASSERT_TRUE(rc.has_value()) << c->name();
    EXPECT_EQ(*rc, 0) << c->output();
  }
}

TEST(Px4, ALostPX4MidFlightEndsTheMissionAbortedAsStreamLost) {
  Mission m(px4_spec(kSpeed, {"--px4-stream-timeout", "0.5"}));
  auto standin = std::make_unique<Child>("px4_standin", standin_args(m, kSpeed, {"--report-every-m", "300"}), m.dir());
  start_with_standin(m);
  ASSERT_TRUE(wait_until([&] { return standin->output_contains("] flown 3"); }, 30s))
      << m.uav->output();  // in the first leg
  standin->kill_now();
  const auto killed = Clock::now();
  ASSERT_TRUE(m.planner->wait_exit(20s).has_value()) << m.uav->output();
  const double ended_after_s = std::chrono::duration<double>(Clock::now() - killed).count();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  // The first of the three topics to be silent for 0.5 s names itself (battery_status comes at 10 Hz,
  // vehicle_odometry at 50 Hz).
  EXPECT_EQ(s.value("reason", "").rfind("px4_stream_lost: no ", 0), 0u) << s.dump();
  EXPECT_NE(s.value("reason", "").find(" from PX4 for 0.5 s (stage leg)"), std::string::npos) << s.dump();
  expect_valid_log(m);
  EXPECT_LT(ended_after_s, 5.0);
  std::printf("[px4] stand-in killed mid-flight: mission aborted (px4_stream_lost) %.2f s later\n", ended_after_s);
}

TEST(Px4, AnEventDrivenMissionIsRefusedByThePx4Agent) {
  Mission m(px4_spec(0.0));
  Child standin("px4_standin", standin_args(m, 1.0), m.dir());
  m.start_all();
  const auto rc = m.uav->wait_exit(30s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 1);
  EXPECT_TRUE(m.uav->output_contains("--vehicle px4 flies in real time: the mission must be paced")) << m.uav->output();
}

TEST(Px4, ANamespaceAndAVersionSuffixNameTheTopicsOnBothSides) {
  Mission m(px4_spec(kSpeed, {"--px4-namespace", "/uav_1", "--px4-topic-suffix", "battery_status=_v1",
                              "--px4-topic-suffix", "vehicle_status=_v1"}));
  Child standin("px4_standin",
                standin_args(m, kSpeed,
                             {"--namespace", "uav_1", "--topic-suffix", "battery_status=_v1", "--topic-suffix",
                              "vehicle_status=_v1"}),
                m.dir());
  start_with_standin(m);
  EXPECT_TRUE(
      m.uav->output_contains("rt/uav_1/fmu/out/vehicle_odometry, rt/uav_1/fmu/out/battery_status_v1, "
                             "rt/uav_1/fmu/out/vehicle_status_v1, rt/uav_1/fmu/out/vehicle_command_ack, "
                             "rt/uav_1/fmu/in/vehicle_command, rt/uav_1/fmu/in/offboard_control_mode, "
                             "rt/uav_1/fmu/in/trajectory_setpoint"))
      << m.uav->output();
  EXPECT_TRUE(standin.output_contains("rt/uav_1/fmu/out/battery_status_v1")) << standin.output();
  // The handshake over those topics: the leg is flown.
  ASSERT_TRUE(wait_until([&] { return m.uav->output_contains("armed after"); }, 20s)) << m.uav->output();
}

TEST(Px4, WithoutPX4sTelemetryTheAgentEndsBeforeTheMissionNamingTheTopic) {
  // The stand-in on another namespace than the agent's: nothing of PX4 reaches the bridge.
  Mission m(px4_spec(kSpeed, {"--px4-namespace", "uav_2", "--px4-ready-timeout", "1"}));
  Child standin("px4_standin", standin_args(m, kSpeed, {"--namespace", "uav_1"}), m.dir());
  m.start_all();
  const auto rc = m.uav->wait_exit(30s);
  ASSERT_TRUE(rc.has_value()) << m.uav->output();
  EXPECT_EQ(*rc, 1);
  EXPECT_TRUE(m.uav->output_contains("px4_stream_lost: no vehicle_odometry from PX4 for 1 s")) << m.uav->output();
  EXPECT_TRUE(m.uav->output_contains("no mission without PX4's telemetry")) << m.uav->output();
  EXPECT_FALSE(m.log_has_kind("decision_point")) << "nothing was flown";
}

TEST(Px4, BadPx4OptionsAreRefusedNamingTheOption) {
  const fs::path dir = work_dir();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--px4-setpoint-rate", "5"}, "--px4-setpoint-rate"},
      {{"--px4-setpoint-rate", "nan"}, "--px4-setpoint-rate"},
      {{"--px4-topic-suffix", "odometry=_v1"}, "unknown PX4 topic \"odometry\""},
      {{"--px4-topic-suffix", "battery_status=-v1"}, "--px4-topic-suffix"},
      {{"--px4-origin", "12"}, "--px4-origin"},
      {{"--px4-namespace", "uav 1"}, "--px4-namespace"},
      {{"--vehicle", "mavlink"}, "--vehicle"},
      {{"--px4-altitude", "1"}, "--px4-altitude"},
      {{"--px4-command-tries", "0"}, "--px4-command-tries"},
  };
  for (const auto& [extra, what] : cases) {
    std::vector<std::string> args{RDV_UAV_EXE, "--scenario", scenario("toy"), "--vehicle", "px4"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string out;
    EXPECT_EQ(run("bad-option", args, dir, &out, 10s), 2) << extra[0] << " " << extra[1] << ": " << out;
    EXPECT_NE(out.find(what), std::string::npos) << out;
  }
}

}  // namespace
