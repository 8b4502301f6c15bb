// The node lifecycle (rdv/dds/lifecycle.hpp) on a manual clock (manual_time.hpp): every bound
// fires at its exact instant (the peer wait, the recovery timeout, the watchdog's own stall, the
// acknowledgment wait of finishing, the teardown), and a peer back in time lets the node go on.
// The endpoints are a fake that the test sets (what is missing, a peer's liveliness, how long
// the acknowledgments take). One death test runs the process's own teardown on the steady clock.

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "manual_time.hpp"
#include "rdv/dds/lifecycle.hpp"

namespace {

using namespace std::chrono_literals;
using rdv::dds::Lifecycle;
using rdv::dds::LifecycleBounds;
using rdv::dds::NodeState;
using rdv::test::ManualTime;
using Clock = rdv::dds::TimeSource::Clock;
using Exits = std::vector<ManualTime::Exit>;
using Lines = std::vector<std::string>;

/// "12.345000000": a duration in seconds, to the nanosecond.
std::string stamp(Clock::duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  char buf[40];
  std::snprintf(buf, sizeof buf, "%lld.%09lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>(ns % 1000000000));
  return buf;
}
std::string stamp(double seconds) {
  return stamp(std::chrono::round<Clock::duration>(std::chrono::duration<double>(seconds)));
}

/// The endpoints as the lifecycle sees them, set by the test.
class FakeEndpoints final : public rdv::dds::PeerEndpoints {
 public:
  /// `time`: the clock a flush blocks on (none: acknowledgments are there at once).
  explicit FakeEndpoints(ManualTime* time) : time_(time) {}
  std::vector<std::string> missing() const override { return missing_; }
  void start_heartbeat(double lease_s) override { heartbeat_lease_s = lease_s; }
  void stop_heartbeat() override { heartbeat_stopped = true; }
  /// Blocks until the acknowledgments come (acks_after) or the timeout passes.
  void flush(std::chrono::milliseconds timeout) override {
    flushes.push_back(timeout);
    if (time_) time_->freeze(std::min<Clock::duration>(timeout, acks_after));
  }
  /// A watched peer's liveliness changes (what the table reports from DDS).
  void peer(const std::string& role, bool alive) { on_peer_liveliness(role, alive); }

  std::vector<std::string> missing_;
  Clock::duration acks_after = 0s;
  std::vector<std::chrono::milliseconds> flushes;
  double heartbeat_lease_s = 0.0;
  bool heartbeat_stopped = false;

 private:
  ManualTime* time_;
};

/// A lifecycle on the manual clock whose hooks log what they are called with, and when.
struct Rig {
  boost::asio::io_context io;
  ManualTime time{io};
  FakeEndpoints table{&time};
  LifecycleBounds bounds;  // the defaults: peer wait 60 s, recovery 30 s, finish wait 2 s, teardown 2 s
  double lease_s = 1.0;
  bool ready = true;
  Lines log;
  std::unique_ptr<Lifecycle> lifecycle;

  void note(const std::string& what) { log.push_back(stamp(time.elapsed()) + " " + what); }

  /// Builds the lifecycle and runs it to its end; returns the exit status.
  int run() {
    Lifecycle::Hooks h;
    h.ready = [this] { return ready; };
    h.on_active = [this] { note("active"); };
    h.on_peer_wait_expired = [this](const std::string& missing) { note("peer wait expired: " + missing); };
    h.on_peer_lost = [this](const std::string& role) { note("lost " + role); };
    h.on_peer_back = [this](const std::string& role, double down_s) {
      note("back " + role + " after " + stamp(down_s));
    };
    h.on_recovery_expired = [this](const std::string& role, double down_s) {
      note("not back " + role + " after " + stamp(down_s));
    };
    h.on_own_stall = [this](double stalled_s) { note("own stall " + stamp(stalled_s)); };
    h.on_finishing = [this] { note("finishing"); };
    lifecycle = std::make_unique<Lifecycle>(io, "uav", bounds, lease_s, table, std::move(h), &time);
    return lifecycle->run();
  }
  /// At `t` the node ends with `code` (flushing or not).
  void finish_at(Clock::duration t, int code, bool flush = true) {
    time.at(t, [this, code, flush] { lifecycle->finish(code, flush); });
  }
};

TEST(Lifecycle, PeerWaitExpiresAtItsBoundNamingWhatIsMissing) {
  Rig r;
  r.table.missing_ = {"endpoint 0 -> planner", "endpoint 3 -> ugv"};
  r.ready = false;
  EXPECT_EQ(r.run(), rdv::dds::kExitPlannerLost);
  EXPECT_EQ(r.log, (Lines{"60.000000000 peer wait expired: endpoint 0 -> planner, endpoint 3 -> ugv, mission not ready",
                          "60.000000000 finishing"}));
  EXPECT_EQ(r.lifecycle->state(), NodeState::kDone);
  EXPECT_EQ(r.table.flushes, (std::vector<std::chrono::milliseconds>{2000ms}));
  EXPECT_EQ(r.table.heartbeat_lease_s, 1.0);
  EXPECT_TRUE(r.table.heartbeat_stopped);
  EXPECT_EQ(r.time.exits, (Exits{{62s, rdv::dds::kExitPlannerLost}}));
}

TEST(Lifecycle, PeerWaitIsTheOptionsBound) {
  Rig r;
  r.bounds.peer_wait_s = 1.5;
  r.ready = false;
  EXPECT_EQ(r.run(), rdv::dds::kExitPlannerLost);
  EXPECT_EQ(r.log, (Lines{"1.500000000 peer wait expired: mission not ready", "1.500000000 finishing"}));
}

TEST(Lifecycle, PeersThereWithinTheWaitMakeTheNodeActiveAndTheBoundNeverFires) {
  Rig r;
  r.table.missing_ = {"endpoint 0 -> planner"};
  // Matching is polled every 10 ms: the endpoints matched at 59.985 s are seen at 59.990 s.
  r.time.at(59985ms, [&] { r.table.missing_.clear(); });
  r.finish_at(100s, rdv::dds::kExitOk);
  EXPECT_EQ(r.run(), rdv::dds::kExitOk);
  EXPECT_EQ(r.log, (Lines{"59.990000000 active", "100.000000000 finishing"}));
  EXPECT_EQ(r.time.exits, (Exits{{102s, rdv::dds::kExitOk}}));
}

TEST(Lifecycle, APokeChecksAtOnce) {
  Rig r;
  r.ready = false;
  r.time.at(12345ms, [&] {
    r.ready = true;  // e.g. the announcement came
    r.lifecycle->poke();
  });
  r.finish_at(20s, rdv::dds::kExitOk);
  EXPECT_EQ(r.run(), rdv::dds::kExitOk);
  EXPECT_EQ(r.log, (Lines{"12.345000000 active", "20.000000000 finishing"}));
}

TEST(Lifecycle, APeerLostAndNotBackWithinTheRecoveryTimeoutEndsTheNode) {
  Rig r;
  r.time.at(5s, [&] { r.table.peer("planner", false); });
  EXPECT_EQ(r.run(), rdv::dds::kExitPlannerLost);
  EXPECT_EQ(r.log, (Lines{"0.000000000 active", "5.000000000 lost planner",
                          "35.000000000 not back planner after 30.000000000", "35.000000000 finishing"}));
  // The peer the acknowledgments are for is gone: no flush.
  EXPECT_TRUE(r.table.flushes.empty());
  EXPECT_EQ(r.time.exits, (Exits{{37s, rdv::dds::kExitPlannerLost}}));
}

TEST(Lifecycle, APeerBackWithinTheRecoveryTimeoutLetsTheNodeGoOn) {
  Rig r;
  r.time.at(5s, [&] { r.table.peer("planner", false); });
  r.time.at(34999ms, [&] { r.table.peer("planner", true); });
  // Lost again: a fresh recovery timeout (not the first one's remaining 1 ms).
  r.time.at(40s, [&] { r.table.peer("planner", false); });
  r.time.at(69s, [&] { r.table.peer("planner", true); });
  r.finish_at(100s, rdv::dds::kExitOk);
  EXPECT_EQ(r.run(), rdv::dds::kExitOk);
  EXPECT_EQ(r.log, (Lines{"0.000000000 active", "5.000000000 lost planner",
                          "34.999000000 back planner after 29.999000000", "40.000000000 lost planner",
                          "69.000000000 back planner after 29.000000000", "100.000000000 finishing"}));
}

TEST(Lifecycle, ARecoveryTimeoutOfZeroEndsTheNodeAtOnce) {
  Rig r;
  r.bounds.recovery_timeout_s = 0.0;
  r.time.at(5s, [&] { r.table.peer("ugv", false); });
  EXPECT_EQ(r.run(), rdv::dds::kExitPlannerLost);
  EXPECT_EQ(r.log, (Lines{"0.000000000 active", "5.000000000 lost ugv", "5.000000000 not back ugv after 0.000000000",
                          "5.000000000 finishing"}));
}

TEST(Lifecycle, LivelinessBeforeTheNodeIsActiveIsNotALoss) {
  Rig r;
  r.ready = false;
  r.time.at(1s, [&] { r.table.peer("planner", false); });
  r.time.at(2s, [&] {
    r.ready = true;
    r.lifecycle->poke();
  });
  r.finish_at(40s, rdv::dds::kExitOk);
  EXPECT_EQ(r.run(), rdv::dds::kExitOk);
  EXPECT_EQ(r.log, (Lines{"2.000000000 active", "40.000000000 finishing"}));
}

TEST(Lifecycle, FinishingWaitsForTheAcknowledgmentsAtMostTheFinishWait) {
  {  // They never come: done after the whole 2 s, the teardown bound runs from there.
    Rig r;
    r.table.acks_after = 1h;
    r.finish_at(10s, rdv::dds::kExitOk);
    EXPECT_EQ(r.run(), rdv::dds::kExitOk);
    EXPECT_EQ(r.log, (Lines{"0.000000000 active", "10.000000000 finishing"}));
    EXPECT_EQ(r.table.flushes, (std::vector<std::chrono::milliseconds>{2000ms}));
    EXPECT_EQ(r.time.elapsed(), 12s);
    EXPECT_EQ(r.lifecycle->state(), NodeState::kDone);
    EXPECT_EQ(r.time.exits, (Exits{{14s, rdv::dds::kExitOk}}));
  }
  {  // They come after 300 ms: done then.
    Rig r;
    r.table.acks_after = 300ms;
    r.finish_at(10s, rdv::dds::kExitOk);
    EXPECT_EQ(r.run(), rdv::dds::kExitOk);
    EXPECT_EQ(r.time.elapsed(), 10300ms);
    EXPECT_EQ(r.time.exits, (Exits{{12300ms, rdv::dds::kExitOk}}));
  }
  {  // The bound is the option's; without flush nothing is awaited.
    Rig r;
    r.bounds.finish_wait_s = 0.25;
    r.table.acks_after = 1h;
    r.finish_at(10s, rdv::dds::kExitOk);
    EXPECT_EQ(r.run(), rdv::dds::kExitOk);
    EXPECT_EQ(r.table.flushes, (std::vector<std::chrono::milliseconds>{250ms}));
    EXPECT_EQ(r.time.elapsed(), 10250ms);
  }
  {
    Rig r;
    r.table.acks_after = 1h;
    r.finish_at(10s, 2, /*flush=*/false);
    EXPECT_EQ(r.run(), 2);
    EXPECT_TRUE(r.table.flushes.empty());
    EXPECT_EQ(r.time.exits, (Exits{{12s, 2}}));
  }
}

TEST(Lifecycle, TheFirstFinishWins) {
  Rig r;
  r.time.at(10s, [&] {
    r.lifecycle->finish(rdv::dds::kExitOk);
    r.lifecycle->finish(rdv::dds::kExitError);
  });
  r.time.at(11s, [&] { r.lifecycle->finish(rdv::dds::kExitPlannerLost); });  // never runs: the loop has ended
  EXPECT_EQ(r.run(), rdv::dds::kExitOk);
  EXPECT_EQ(r.log, (Lines{"0.000000000 active", "10.000000000 finishing"}));
  EXPECT_EQ(r.time.exits, (Exits{{12s, rdv::dds::kExitOk}}));
}

TEST(Lifecycle, TheTeardownBoundIsTheOptions) {
  Rig r;
  r.bounds.teardown_s = 0.5;
  r.finish_at(10s, rdv::dds::kExitPlannerLost, false);
  EXPECT_EQ(r.run(), rdv::dds::kExitPlannerLost);
  EXPECT_EQ(r.time.exits, (Exits{{10500ms, rdv::dds::kExitPlannerLost}}));
}

TEST(Lifecycle, TheWatchdogReportsAStallLongerThanTheLease) {
  Rig r;
  // Ticks every lease / 4 = 250 ms; the last before the stall at 10.000 s, the next due at
  // 10.250 s runs at 15.100 s.
  r.time.at(10100ms, [&] { r.time.freeze(5s); });
  // From the tick at 20.100 s to the next, run at 20.800 s: 0.7 s, within the lease.
  r.time.at(20200ms, [&] { r.time.freeze(600ms); });
  r.finish_at(30s, rdv::dds::kExitOk);
  EXPECT_EQ(r.run(), rdv::dds::kExitOk);
  EXPECT_EQ(r.log, (Lines{"0.000000000 active", "15.100000000 own stall 5.100000000", "30.000000000 finishing"}));
}

TEST(LifecycleDeathTest, TheTeardownBoundEndsAProcessWhoseTeardownBlocks) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        // The process's own time: steady clock, Asio timers, the teardown thread.
        boost::asio::io_context io;
        FakeEndpoints table(nullptr);
        LifecycleBounds bounds;
        bounds.teardown_s = 0.05;
        Lifecycle* lifecycle = nullptr;
        Lifecycle::Hooks hooks;
        hooks.on_active = [&] { lifecycle->finish(rdv::dds::kExitPlannerLost); };
        Lifecycle l(io, "uav", bounds, 1.0, table, std::move(hooks));
        lifecycle = &l;
        if (l.run() != rdv::dds::kExitPlannerLost) std::_Exit(100);
        ::alarm(10);         // were the bound not kept: killed by SIGALRM, not a hang
        for (;;) ::pause();  // a teardown that never returns
      },
      ::testing::ExitedWithCode(rdv::dds::kExitPlannerLost), "");
}

}  // namespace
