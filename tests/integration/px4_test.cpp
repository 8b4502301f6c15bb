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
  std::vector<std::string> a{RDV_PX4_STANDIN_EXE, "--scenario", scenario(m.spec().scenario), "--domain",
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

TEST(Px4, AToyMissionAgainstTheStandInCompletesWithAValidLog) {
  Mission m(px4_spec());
  Child standin("px4_standin", standin_args(m, kSpeed), m.dir());
  const auto t0 = Clock::now();
  m.start_all();
  m.expect_clean_exit(90s);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(m.has_summary()) << m.uav->output();
  const json s = m.summary();
  expect_valid_log(m);
  EXPECT_EQ(s.at("outcome"), "completed") << m.uav->output();
  const json sim = simulate("toy", 1, m.dir());
  // The stand-in's world is not the simulator's: its battery drains at the model's mean power (no
  // weight or wind draw), and it climbs, lands and takes off again. What has to agree: the tour is
  // flown to its end, node by node, through every leg; the times differ by the take-offs and landings.
  EXPECT_EQ(s.at("decisions"), sim.at("decisions"));
  const double dt = s.at("total_time_s").get<double>() - sim.at("total_time_s").get<double>();
  EXPECT_GT(dt, 0.0) << "take-offs and landings take time";
  EXPECT_LT(std::abs(dt), 0.15 * sim.at("total_time_s").get<double>());
  EXPECT_NEAR(s.at("distance_m").get<double>(), sim.at("distance_m").get<double>(), 0.02 * sim.at("distance_m").get<double>());
  const std::string standin_out = standin.output();
  EXPECT_GE(count_of(standin_out, "] offboard\n"), 1 + s.at("rendezvous_count").get<int>()) << standin_out;
  EXPECT_EQ(count_of(standin_out, "landed at"), s.at("rendezvous_count").get<int>()) << standin_out;
  EXPECT_EQ(count_of(standin_out, "offboard lost"), 0) << standin_out;
  const auto [offboard_ms, armed_ms] = handshake_ms(m.uav->output());
  EXPECT_GE(offboard_ms, 0.0) << m.uav->output();
  std::printf("[px4] toy seed 1 at %gx: %s, %.3f s of sim time (simulate %.3f s), %.1f m (simulate %.1f m), %d rendezvous "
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

struct KillCase {
  std::string failsafe;  ///< the stand-in's --failsafe
};

class Px4Kill : public ::testing::TestWithParam<KillCase> {};

TEST_P(Px4Kill, TheStandInTakesItsFailsafeAndTheRestartedAgentResumesTheMission) {
  const std::string failsafe = GetParam().failsafe;
  Mission m(px4_spec());
  Child standin("px4_standin", standin_args(m, kSpeed, {"--failsafe", failsafe}), m.dir());
  m.start_all();
  // Mid-flight: the UAV flies the first leg (decision k = 0 taken, the stand-in in offboard).
  ASSERT_TRUE(wait_until(
      [&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", -1) == 0; }) &&
                   standin.output_contains("] offboard\n"); },
      30s))
      << m.uav->output() << standin.output();
  std::this_thread::sleep_for(300ms);  // well into the leg
  m.uav->signal(SIGKILL);
  ASSERT_TRUE(m.uav->wait_exit(5s).has_value());
  const auto killed = Clock::now();
  ASSERT_TRUE(wait_until([&] { return standin.output_contains("offboard lost"); }, 5s)) << standin.output();
  const double failsafe_after_s = std::chrono::duration<double>(Clock::now() - killed).count();
  EXPECT_TRUE(standin.output_contains("failsafe " + failsafe)) << standin.output();
  if (failsafe == "land") EXPECT_TRUE(wait_until([&] { return standin.output_contains("landed at"); }, 10s)) << standin.output();
  // Restart after the planner saw the loss.
  ASSERT_TRUE(wait_until(
      [&] { return m.log_has([](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == "uav"; }); },
      10s))
      << m.planner->output();
  const double down_s = std::chrono::duration<double>(Clock::now() - killed).count();
  m.restart("uav");
  m.expect_clean_exit(90s);
  ASSERT_TRUE(m.has_summary());
  const json s = m.summary();
  expect_valid_log(m);
  EXPECT_EQ(s.at("outcome"), "completed") << m.uav->output();
  EXPECT_EQ(s.at("decisions"), simulate("toy", 1, m.dir()).at("decisions"));
  EXPECT_TRUE(m.uav->output_contains("resuming from the checkpoint")) << m.uav->output();
  // The restarted bridge took the vehicle back from the failsafe: offboard again.
  EXPECT_GE(count_of(standin.output(), "] offboard\n"), 2) << standin.output();
  std::printf("[px4] agent killed mid-leg, stand-in --failsafe %s after %.2f s, agent down %.2f s: %s, %.3f s, %d rendezvous\n",
              failsafe.c_str(), failsafe_after_s, down_s, s["outcome"].get<std::string>().c_str(),
              s["total_time_s"].get<double>(), s["rendezvous_count"].get<int>());
}

INSTANTIATE_TEST_SUITE_P(Px4, Px4Kill, ::testing::Values(KillCase{"hold"}, KillCase{"land"}),
                         [](const auto& info) { return info.param.failsafe == "hold" ? std::string("Hold") : std::string("Land"); });

TEST(Px4, ARejectedArmEndsTheMissionAbortedNamingIt) {
  Mission m(px4_spec());
  Child standin("px4_standin", standin_args(m, kSpeed, {"--reject", "400"}), m.dir());
  m.start_all();
  ASSERT_TRUE(m.planner->wait_exit(30s).has_value()) << m.uav->output();
  EXPECT_EQ(*m.planner->wait_exit(1s), 2);
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.value("reason", "").rfind("px4_command_rejected: PX4 rejected VEHICLE_CMD_COMPONENT_ARM_DISARM (400): denied", 0), 0u)
      << s.dump();
  EXPECT_TRUE(m.log_has([](const json& r) { return r.value("kind", "") == "vehicle_event" && r.value("event", "") == "px4_command_rejected"; }));
  expect_valid_log(m);
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto rc = c->wait_exit(10s);
    ASSERT_TRUE(rc.has_value()) << c->name();
    EXPECT_EQ(*rc, 0) << c->output();
  }
}

TEST(Px4, ALostPX4MidFlightEndsTheMissionAbortedAsStreamLost) {
  Mission m(px4_spec(kSpeed, {"--px4-stream-timeout", "0.5"}));
  auto standin = std::make_unique<Child>("px4_standin", standin_args(m, kSpeed), m.dir());
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return standin->output_contains("] offboard\n"); }, 30s)) << m.uav->output();
  standin->kill_now();
  const auto killed = Clock::now();
  ASSERT_TRUE(m.planner->wait_exit(20s).has_value()) << m.uav->output();
  const double ended_after_s = std::chrono::duration<double>(Clock::now() - killed).count();
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.value("reason", "").rfind("px4_stream_lost: no vehicle_odometry from PX4 for 0.5 s", 0), 0u) << s.dump();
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
