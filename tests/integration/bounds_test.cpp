// Every wait is bounded (docs/distributed.md, "Bounds"): a process stopped (SIGSTOP) for
// longer than the lease and continued, a downtime past the recovery timeout, nobody to wait
// for, and bad values of the time options. Each case states the bound every process must
// exit within, and the cause it must give.

#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <string>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ---------------------------------------------------------------- SIGSTOP / SIGCONT

class StoppedLongerThanTheLease : public ::testing::TestWithParam<std::string> {};

TEST_P(StoppedLongerThanTheLease, MissionGoesOnAndEqualsTheUninterruptedOne) {
  const std::string who = GetParam();
  Mission m(spec("toy", 1, 400.0));
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", -1) == 1; }); },
                         30s));
  auto& p = m.process(who);
  p->signal(SIGSTOP);
  // Stopped for lease + 1 s: its peers see it lost, then back (it is within the recovery timeout).
  if (who != "planner") {
    ASSERT_TRUE(wait_until([&] { return m.log_has([&](const json& r) { return r.value("kind", "") == "peer_lost" && r.value("peer", "") == who; }); },
                           std::chrono::milliseconds(static_cast<int>(1000 * (kLease + 1.0)))))
        << "the planner saw no loss within lease + 1 s:\n" << m.planner->output();
  } else {
    ASSERT_TRUE(wait_until([&] { return m.uav->output_contains("planner lost"); },
                           std::chrono::milliseconds(static_cast<int>(1000 * (kLease + 1.0)))))
        << m.uav->output();
  }
  p->signal(SIGCONT);
  m.expect_clean_exit(30s);
  expect_same_mission(m.summary(), simulate("toy", 1, m.dir()));
  if (who != "planner") {
    EXPECT_TRUE(m.log_has([&](const json& r) { return r.value("kind", "") == "peer_back" && r.value("peer", "") == who; }));
  } else {
    EXPECT_TRUE(m.log_has_kind("stalled")) << "the planner knows it did not run";
  }
}

INSTANTIATE_TEST_SUITE_P(Process, StoppedLongerThanTheLease, ::testing::Values("planner", "uav", "ugv"),
                         [](const auto& info) { return info.param; });

// ---------------------------------------------------------------- downtime past the recovery timeout

constexpr double kRecovery = 2.0;  // --recovery-timeout in these cases [s]

class DownPastTheRecoveryTimeout : public ::testing::TestWithParam<std::string> {};

TEST_P(DownPastTheRecoveryTimeout, MissionEndsNamingTheLostProcess) {
  const std::string who = GetParam();
  MissionSpec sp = spec("toy", 1, 200.0);
  sp.planner_extra = {"--recovery-timeout", std::to_string(kRecovery)};
  sp.agent_extra = {"--recovery-timeout", std::to_string(kRecovery)};
  Mission m(sp);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_has([](const json& r) { return r.value("kind", "") == "decision" && r.value("k", -1) == 1; }); },
                         30s));
  m.process(who)->signal(SIGKILL);
  const auto t0 = Clock::now();
  // Bound: lease (loss seen) + recovery timeout + 1 s (finishing and scheduling slack).
  const auto bound = std::chrono::milliseconds(static_cast<int>(1000 * (kLease + kRecovery + 1.0)));
  if (who == "planner") {
    for (Child* c : {m.uav.get(), m.ugv.get()}) {
      const auto rc = c->wait_exit(bound);
      ASSERT_TRUE(rc.has_value()) << c->name() << " still waits " << since(t0) << " s after the planner died:\n" << c->output();
      EXPECT_EQ(*rc, 3) << c->name() << " exit status for planner_lost";
      EXPECT_TRUE(c->output_contains("planner_lost")) << c->output();
    }
    std::printf("[bounds] planner killed: both agents exited (planner_lost) %.2f s later (lease %.1f s, recovery %.1f s)\n",
                since(t0), kLease, kRecovery);
    return;
  }
  ASSERT_TRUE(wait_until([&] { return m.has_summary(); }, bound)) << m.planner->output();
  const double ended_s = since(t0);
  const auto rc = m.planner->wait_exit(5s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), who == "ugv" ? "ugv_lost" : "aborted");
  EXPECT_EQ(s.at("lost_peer"), who);
  EXPECT_TRUE(s.at("reason").get<std::string>().rfind(who + "_lost", 0) == 0) << s.at("reason");
  EXPECT_GE(s.at("down_s").get<double>(), kRecovery);
  EXPECT_TRUE(s.at("lost_at_wall_s").is_number());
  Child* other = who == "ugv" ? m.uav.get() : m.ugv.get();
  const auto orc = other->wait_exit(5s);
  ASSERT_TRUE(orc.has_value()) << other->output();
  EXPECT_EQ(*orc, 0) << "told by the planner's final announcement:\n" << other->output();
  std::printf("[bounds] %s killed: mission ended as %s %.2f s later (lease %.1f s, recovery %.1f s)\n", who.c_str(),
              s["outcome"].get<std::string>().c_str(), ended_s, kLease, kRecovery);
}

INSTANTIATE_TEST_SUITE_P(Process, DownPastTheRecoveryTimeout, ::testing::Values("planner", "uav", "ugv"),
                         [](const auto& info) { return info.param; });

TEST(StoppedPastTheRecoveryTimeout, PlannerEndsTheMissionAsStalledItself) {
  MissionSpec sp = spec("toy", 1, 200.0);
  sp.planner_extra = {"--recovery-timeout", std::to_string(kRecovery)};
  sp.agent_extra = {"--recovery-timeout", std::to_string(kRecovery)};
  Mission m(sp);
  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_has_kind("decision"); }, 30s));
  m.planner->signal(SIGSTOP);
  const auto bound = std::chrono::milliseconds(static_cast<int>(1000 * (kLease + kRecovery + 1.0)));
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto rc = c->wait_exit(bound);
    ASSERT_TRUE(rc.has_value()) << c->output();
    EXPECT_EQ(*rc, 3);
  }
  m.planner->signal(SIGCONT);
  const auto resumed = Clock::now();
  // Its watchdog sees the stall at its next tick (lease / 4), ends the mission without awaiting
  // acknowledgments from the agents that left (they cannot come), and the DDS teardown is bounded
  // by 2 s (docs/distributed.md, bounds table): 5 s leaves 2.75 s for a loaded machine.
  const auto rc = m.planner->wait_exit(5s);
  ASSERT_TRUE(rc.has_value()) << m.planner->output();
  EXPECT_EQ(*rc, 2);
  std::printf("[bounds] stalled planner exited %.2f s after SIGCONT\n", since(resumed));
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_EQ(s.at("lost_peer"), "planner");
  EXPECT_TRUE(s.at("reason").get<std::string>().rfind("planner_stalled", 0) == 0) << s.at("reason");
}

// ---------------------------------------------------------------- nobody to wait for

TEST(NobodyThere, PlannerAloneEndsAfterThePeerWait) {
  MissionSpec sp = spec("toy", 1);
  sp.planner_extra = {"--peer-wait", "1"};
  Mission m(sp);
  const auto t0 = Clock::now();
  m.start_planner();
  const auto rc = m.planner->wait_exit(10s);
  ASSERT_TRUE(rc.has_value()) << m.planner->output();
  EXPECT_EQ(*rc, 2);
  EXPECT_LT(since(t0), 1.0 + 3.0) << "peer wait + process start";
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  EXPECT_TRUE(s.at("reason").get<std::string>().rfind("peers_missing", 0) == 0) << s.at("reason");
}

TEST(NobodyThere, AgentsAloneExitAfterThePlannerWait) {
  MissionSpec sp = spec("toy", 1);
  sp.agent_extra = {"--planner-wait", "1"};
  Mission m(sp);
  const auto t0 = Clock::now();
  m.start_uav();
  m.start_ugv();
  for (Child* c : {m.uav.get(), m.ugv.get()}) {
    const auto rc = c->wait_exit(10s);
    ASSERT_TRUE(rc.has_value()) << c->output();
    EXPECT_EQ(*rc, 3) << c->output();
    EXPECT_TRUE(c->output_contains(": peers not there within --planner-wait 1 s (")) << c->output();
  }
  EXPECT_LT(since(t0), 1.0 + 3.0);
}

// ---------------------------------------------------------------- bad values

struct BadValue {
  std::string process;  ///< planner | uav | ugv
  std::string option;
  std::string value;
};
void PrintTo(const BadValue& b, std::ostream* os) { *os << b.process << " " << b.option << " " << b.value; }

class BadValues : public ::testing::TestWithParam<BadValue> {};

TEST_P(BadValues, AreRejectedAtOnceWithAClearError) {
  const BadValue b = GetParam();
  Mission m(spec("toy", 1));
  const fs::path dir = m.dir();
  std::vector<std::string> args = {b.process == "planner" ? RDV_PLANNER_EXE : b.process == "uav" ? RDV_UAV_EXE : RDV_UGV_EXE,
                                    "--scenario", scenario("toy"), "--domain", std::to_string(m.domain()), "--team",
                                    m.team(), b.option, b.value};
  if (b.process == "planner") args.insert(args.end(), {"--policy", policy_for("toy"), "--out", dir.string()});
  Child c(b.process, args, dir);
  const auto rc = c.wait_exit(5s);
  ASSERT_TRUE(rc.has_value()) << "still running: " << c.output();
  EXPECT_EQ(*rc, 2) << "a bad command line exits 2 (docs/input_validation.md)";
  EXPECT_TRUE(c.output_contains(b.option)) << "the error names the option:\n" << c.output();
  EXPECT_FALSE(fs::exists(dir / "mission_log.jsonl")) << "nothing started";
}

std::vector<BadValue> bad_values() {
  std::vector<BadValue> out;
  for (const char* v : {"nan", "-1", "inf", "1e12"}) {
    out.push_back({"planner", "--time-scale", v});
    out.push_back({"planner", "--timeout", v});
    out.push_back({"planner", "--peer-wait", v});
    out.push_back({"planner", "--recovery-timeout", v});
    out.push_back({"planner", "--lease", v});
    out.push_back({"uav", "--planner-wait", v});
    out.push_back({"uav", "--lease", v});
    out.push_back({"ugv", "--planner-wait", v});
    out.push_back({"ugv", "--recovery-timeout", v});
  }
  // Zero where it has no meaning (--time-scale 0, --timeout 0 and --recovery-timeout 0 have one).
  out.push_back({"planner", "--lease", "0"});
  out.push_back({"planner", "--peer-wait", "0"});
  out.push_back({"uav", "--planner-wait", "0"});
  out.push_back({"ugv", "--lease", "0"});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Option, BadValues, ::testing::ValuesIn(bad_values()), [](const auto& info) {
  std::string n = info.param.process + "_" + info.param.option.substr(2) + "_" + info.param.value;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

}  // namespace
