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

// A watched peer whose participant is deleted is lost at once, not after its 5 s lease. (Fast DDS
// reports this loss itself; the table also drops a writer from the alive ones when it is
// unmatched, for a participant Fast DDS drops without reporting it, which this test cannot make.)
TEST(TeamPeers, AWatchedPeerWhoseParticipantIsDeletedIsLostBeforeItsLeaseEnds) {
  constexpr double kLongLease = 5.0;
  IoThread io;
  DdsSettings ps = loopback(member_name("t1", "planner"));
  ps.liveliness_lease_s = kLongLease;
  Participant planner(ps);
  Events ev;
  EndpointTable table(io.io(), planner);
  table.set_peers({{"uav", member_name("t1", "uav1")}});
  table.on_peer_liveliness = [&](const std::string& role, bool alive) { ev.add((alive ? "alive " : "lost ") + role); };
  table.reader<UavState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {"uav"}, .watch = "uav"},
                         [](const UavState&) {});
  {
    DdsSettings us = loopback(member_name("t1", "uav1"));
    us.liveliness_lease_s = kLongLease;
    Participant ours(us);
    Writer<UavState> writer(ours, {.topic_name = {}, .qos = with_manual_liveliness(qos_state(ours.settings()))});
    ASSERT_TRUE(writer.wait_for_matched(1, 10s));
    ASSERT_TRUE(assert_until(writer, [&] { return ev.has("alive uav"); }, 10s));
  }  // the UAV's writer and participant are deleted
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(ev.wait_for("lost uav", std::chrono::milliseconds(static_cast<int>(1000 * kLongLease))));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), kLongLease / 2);
  EXPECT_FALSE(io.on_io([&] { return table.alive("uav"); }));
}

/// Asserts the liveliness of every writer of `writers` every lease / 4 for `d`.
void keep_alive(std::initializer_list<Writer<UavState>*> writers, std::chrono::milliseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < end) {
    for (auto* w : writers) w->native().assert_liveliness();
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(250 * kLease)));
  }
}

UavState numbered(std::uint64_t seq) {
  UavState s = state("t1");
  s.seq(seq);
  return s;
}

/// The sequence numbers delivered to the table's reader, in order ("got N").
std::vector<std::string> delivered(Events& ev) {
  std::vector<std::string> out;
  for (const auto& e : ev.get())
    if (e.rfind("got ", 0) == 0) out.push_back(e);
  return out;
}

/// A UAV's node whose table holds the planner's name for one participant (one_holder), its
/// reader watching the planner; what it gets ("got N") and the planner's liveliness go to `ev`.
struct HoldingNode {
  IoThread io;
  Participant node{loopback(member_name("t1", "uav1"))};
  Events ev;
  EndpointTable table{io.io(), node};
  HoldingNode() {
    table.set_peers({{"planner", member_name("t1", "planner"), /*one_holder=*/true}});
    table.on_peer_liveliness = [this](const std::string& role, bool alive) { ev.add((alive ? "alive " : "lost ") + role); };
    table.reader<UavState>({.qos = QosKind::kState, .manual_liveliness = true, .reach = {"planner"}, .watch = "planner"},
                           [this](const UavState& s) { ev.add("got " + std::to_string(s.seq())); });
  }
};

// One holder per name (docs/distributed.md, "Peers"): a second participant with the planner's
// name is refused while the one the node took lives, and its samples are held; it takes the
// name over only when the holder's liveliness is lost while its own is alive, and what it sent
// meanwhile is then handed over in order.
TEST(OneHolder, AClaimantTakesTheNameOverOnceTheHolderIsLostAndItsHeldSamplesComeInOrder) {
  HoldingNode n;
  Events& ev = n.ev;
  const auto manual = with_manual_liveliness(qos_state(n.node.settings()));

  Participant second(loopback(member_name("t1", "planner")));
  Writer<UavState> claimant(second, {.topic_name = {}, .qos = manual});
  {
    Participant first(loopback(member_name("t1", "planner")));
    Writer<UavState> holder(first, {.topic_name = {}, .qos = manual});
    ASSERT_TRUE(holder.wait_for_matched(1, 10s));
    ASSERT_TRUE(holder.write(numbered(1)));
    ASSERT_TRUE(ev.wait_for("got 1", 10s)) << "the holder's sample";
    // The claimant matched after the holder was taken (the node took the first sample's sender).
    ASSERT_TRUE(claimant.wait_for_matched(1, 10s));
    ASSERT_TRUE(claimant.write(numbered(100)));
    ASSERT_TRUE(claimant.write(numbered(101)));
    ASSERT_TRUE(holder.write(numbered(2)));
    ASSERT_TRUE(ev.wait_for("got 2", 10s)) << "the holder is still obeyed";
    keep_alive({&holder, &claimant}, std::chrono::milliseconds(static_cast<int>(2000 * kLease)));
    EXPECT_EQ(delivered(ev), (std::vector<std::string>{"got 1", "got 2"})) << "the claimant's samples are held";
  }  // the holder leaves (its participant is deleted)
  const auto left = std::chrono::steady_clock::now();
  bool handed = false;
  while (!handed && std::chrono::steady_clock::now() - left < 10s) {
    keep_alive({&claimant}, std::chrono::milliseconds(static_cast<int>(250 * kLease)));
    handed = delivered(ev).size() >= 4;
  }
  ASSERT_TRUE(handed) << "the claimant never took the name over";
  EXPECT_EQ(delivered(ev), (std::vector<std::string>{"got 1", "got 2", "got 100", "got 101"}));
  ASSERT_TRUE(claimant.write(numbered(102)));
  EXPECT_TRUE(ev.wait_for("got 102", 10s)) << "the new holder is obeyed";
}

// A claimant gone before the holder is lost never takes the name over: what it sent is never
// delivered (a restarted planner must outlive its predecessor's lease to be heard; the planner
// stays 1.5 leases for that: docs/distributed.md, "A vehicle without its state").
TEST(OneHolder, AClaimantGoneBeforeTheHolderIsLostIsNeverHeard) {
  HoldingNode n;
  Events& ev = n.ev;
  const auto manual = with_manual_liveliness(qos_state(n.node.settings()));
  {
    Participant first(loopback(member_name("t1", "planner")));
    Writer<UavState> holder(first, {.topic_name = {}, .qos = manual});
    ASSERT_TRUE(holder.wait_for_matched(1, 10s));
    ASSERT_TRUE(holder.write(numbered(1)));
    ASSERT_TRUE(ev.wait_for("got 1", 10s));
    {
      Participant second(loopback(member_name("t1", "planner")));
      Writer<UavState> claimant(second, {.topic_name = {}, .qos = manual});
      ASSERT_TRUE(claimant.wait_for_matched(1, 10s));
      ASSERT_TRUE(claimant.write(numbered(100)));
      keep_alive({&holder, &claimant}, std::chrono::milliseconds(static_cast<int>(1000 * kLease)));
    }  // the claimant leaves first
    keep_alive({&holder}, std::chrono::milliseconds(static_cast<int>(1000 * kLease)));
  }  // then the holder
  ASSERT_TRUE(ev.wait_for("lost planner", 10s));
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(2000 * kLease)));
  EXPECT_EQ(delivered(ev), (std::vector<std::string>{"got 1"}));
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
