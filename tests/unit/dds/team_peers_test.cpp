// EndpointTable over real Fast DDS on UDP loopback: a node's peers are the participants of its
// own team, named member_name(team, id); another team's or a foreign participant's endpoints on
// the same topics never count for matching, joining or liveliness (docs/distributed.md, "Peers").

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <chrono>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "rdv/dds/dds.hpp"
#include "rdv/dds/lifecycle.hpp"
#include "rdv_test/test_domain.hpp"

namespace {

using namespace std::chrono_literals;
using namespace rdv::dds;
using rdv::msg::UavState;

constexpr double kLease = 0.5;

DdsSettings loopback(const std::string& name) {
  DdsSettings s;
  s.domain_id = rdv::test::unique_test_domain();
  s.participant_name = name;
  s.liveliness_lease_s = kLease;
  return s;
}

/// Runs an io_context on its own thread; `on_io` runs a function there and returns its value.
class IoThread {
 public:
  IoThread() : guard_(boost::asio::make_work_guard(io_)), thread_([this] { io_.run(); }) {}
  ~IoThread() {
    guard_.reset();
    io_.stop();
    thread_.join();
  }
  template <class Fn>
  auto on_io(Fn fn) {
    std::packaged_task<decltype(fn())()> task(std::move(fn));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }
  boost::asio::io_context& io() { return io_; }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> guard_;
  std::thread thread_;
};

struct Events {
  std::mutex mutex;
  std::vector<std::string> log;  ///< "joined uav", "alive uav", "lost uav"
  void add(std::string e) {
    std::lock_guard lock(mutex);
    log.push_back(std::move(e));
  }
  std::vector<std::string> get() {
    std::lock_guard lock(mutex);
    return log;
  }
  bool has(const std::string& e) {
    for (const auto& x : get())
      if (x == e) return true;
    return false;
  }
  bool wait_for(const std::string& e, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      for (const auto& x : get())
        if (x == e) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
};

/// Asserts `writer`'s liveliness every lease / 4 until `seen()` holds; false after `timeout`.
template <class Pred>
bool assert_until(Writer<UavState>& writer, Pred seen, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    writer.native().assert_liveliness();
    for (int i = 0; i < 25; ++i) {  // 25 x 5 ms = lease / 4
      if (seen()) return true;
      std::this_thread::sleep_for(5ms);
    }
  }
  return seen();
}

UavState state(const std::string& team) {
  UavState s;
  s.team_id(team);
  s.vehicle_id("uav1");
  return s;
}

TEST(TeamPeers, OnlyTheTeamsOwnParticipantsCountForMatchingJoiningAndLiveliness) {
  IoThread io;
  Participant planner(loopback(member_name("t1", "planner")));
  Events ev;
  EndpointTable table(io.io(), planner);
  table.set_peers({{"uav", member_name("t1", "uav1")}});
  table.on_peer_joined = [&](const std::string& role) { ev.add("joined " + role); };
  table.on_peer_liveliness = [&](const std::string& role, bool alive) { ev.add((alive ? "alive " : "lost ") + role); };
  table.reader<UavState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {"uav"}, .watch = "uav"},
                         [](const UavState&) {});
  const auto manual = with_manual_liveliness(qos_state(planner.settings()));

  // Another team's UAV (same vehicle id, same topic) and a foreign tool: matched, alive, ignored.
  Participant other_team(loopback(member_name("t2", "uav1")));
  Writer<UavState> other_writer(other_team, {.topic_name = {}, .qos = manual});
  Participant tool(loopback("some-tool"));
  Writer<UavState> tool_writer(tool, {.topic_name = {}, .qos = manual});
  ASSERT_TRUE(other_writer.wait_for_matched(1, 10s));
  ASSERT_TRUE(tool_writer.wait_for_matched(1, 10s));
  ASSERT_TRUE(other_writer.write(state("t2")));
  ASSERT_TRUE(tool_writer.write(state("t1")));
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(500 * kLease)));  // half a lease after the writes: alive
  EXPECT_FALSE(io.on_io([&] { return table.reaches_all(); }));
  EXPECT_FALSE(io.on_io([&] { return table.alive("uav"); }));
  EXPECT_TRUE(ev.get().empty()) << ev.get().front();

  {
    Participant ours(loopback(member_name("t1", "uav1")));
    Writer<UavState> writer(ours, {.topic_name = {}, .qos = manual});
    ASSERT_TRUE(writer.wait_for_matched(1, 10s));
    ASSERT_TRUE(writer.write(state("t1")));
    ASSERT_TRUE(ev.wait_for("joined uav", 10s));
    // Asserted every lease / 4 until seen alive, as a node's heartbeat does: one write is not
    // enough (it may reach the reader before the reader has matched the writer, and then
    // asserts nothing there; this failed 1 run in 100 with the single write).
    ASSERT_TRUE(assert_until(writer, [&] { return ev.has("alive uav"); }, 10s));
    EXPECT_TRUE(io.on_io([&] { return table.reaches_all(); }));
    // Our UAV stops asserting (as if stopped or killed): lost within the lease (+ slack), while
    // the other team's writer is still matched.
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(ev.wait_for("lost uav", std::chrono::milliseconds(static_cast<int>(1000 * (kLease + 1.0)))));
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), kLease + 1.0);
    // It asserts again (every lease / 4, a heartbeat): back. A single assertion was missed in
    // 5 runs of 100.
    EXPECT_TRUE(assert_until(writer, [&] { return io.on_io([&] { return table.alive("uav"); }); }, 10s));
  }
  // Keeping the other team's writer alive never makes our UAV alive.
  for (int i = 0; i < 4; ++i) {
    other_writer.write(state("t2"));
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(250 * kLease)));
  }
  EXPECT_FALSE(io.on_io([&] { return table.alive("uav"); }));
}

}  // namespace

int main(int argc, char** argv) {
  // Four participants in this one process: through UDP loopback as between processes (every
  // rdv process has one participant), not Fast DDS's intra-process delivery, whose paths between
  // two local participants have deadlocked in Fast DDS 2.x releases (eProsima/Fast-DDS#3115, #6193): this test
  // hung until its 60 s timeout once in a full parallel run, with intra-process delivery on.
  rdv::dds::set_intraprocess_delivery(false);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
