// rdv_dds over real Fast DDS on UDP loopback. Every test process uses its own domain
// (100 + pid % 100) and team id, waits on events with condition variables and timeouts
// (never fixed sleeps), and does not need /dev/shm.
//
// The binary doubles as the helper process of the crash test: run as
//   test_dds_loopback --child-writer <domain> <team> <lease_s>
// it publishes one UavState and dies without any DDS cleanup.

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rdv/dds/dds.hpp"
#include "rdv_test/test_domain.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
using namespace rdv::dds;
using rdv::msg::MissionAnnouncement;
using rdv::msg::MissionEvent;
using rdv::msg::RendezvousPlan;
using rdv::msg::UavState;

constexpr auto kTimeout = 15s;

std::uint32_t test_domain() { return rdv::test::unique_test_domain(); }
std::string test_team() { return "team-" + std::to_string(::getpid()); }

DdsSettings loopback(const std::string& name, double lease_s = 2.0,
                     Transport transport = Transport::kUdpLoopback) {
  DdsSettings s;
  s.domain_id = test_domain();
  s.participant_name = name;
  s.liveliness_lease_s = lease_s;
  s.transport = transport;
  return s;
}

/// Thread-safe collector filled from DDS callbacks; tests wait on it with a timeout.
template <class T>
class Inbox {
 public:
  void push(const T& item) {
    {
      std::lock_guard lock(mutex_);
      items_.push_back(item);
    }
    cv_.notify_all();
  }
  /// Waits until some received item satisfies `pred`; returns it (or nullopt on timeout).
  std::optional<T> wait_for(const std::function<bool(const T&)>& pred,
                            std::chrono::milliseconds timeout = kTimeout) {
    std::unique_lock lock(mutex_);
    std::optional<T> found;
    cv_.wait_for(lock, timeout, [&] {
      for (const T& item : items_) {
        if (pred(item)) {
          found = item;
          return true;
        }
      }
      return false;
    });
    return found;
  }
  std::optional<T> wait_first(std::chrono::milliseconds timeout = kTimeout) {
    return wait_for([](const T&) { return true; }, timeout);
  }
  std::vector<T> items() const {
    std::lock_guard lock(mutex_);
    return items_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> items_;
};

UavState make_uav_state(const std::string& team, std::uint64_t seq) {
  UavState m;
  m.team_id(team);
  m.vehicle_id("uav1");
  m.sim_time_s(10.0 * static_cast<double>(seq));
  m.seq(seq);
  m.k(static_cast<std::uint32_t>(seq % 19));
  m.energy_j(240000.0 - 1000.0 * static_cast<double>(seq));
  m.x(100.0);
  m.y(-50.0);
  m.phase(rdv::msg::UAV_AT_TASK_NODE);
  m.request_id(seq);
  return m;
}

/// A reader of T that keeps the samples of this test's team.
template <class T>
std::unique_ptr<Reader<T>> team_reader(Participant& p, Inbox<T>& inbox, ReaderOptions opts = {}) {
  const std::string team = test_team();
  return std::make_unique<Reader<T>>(
      p,
      [&inbox, team](const T& m) {
        if (m.team_id() == team) inbox.push(m);
      },
      std::move(opts));
}

// ---------------------------------------------------------------- discovery + data

TEST(Loopback, TwoParticipantsDiscoverEachOtherAndExchangeUavState) {
  Participant pub(loopback("uav"));
  Participant sub(loopback("planner"));
  Inbox<UavState> inbox;
  auto reader = team_reader(sub, inbox);
  Writer<UavState> writer(pub);

  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout)) << "writer never matched the reader";
  ASSERT_TRUE(reader->wait_for_matched(1, kTimeout)) << "reader never matched the writer";
  EXPECT_EQ(writer.matched_count(), 1u);

  const UavState sent = make_uav_state(test_team(), 3);
  ASSERT_TRUE(writer.write(sent));
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value()) << "no UavState received";
  EXPECT_EQ(*got, sent);
}

TEST(Loopback, LargeMissionEventIsFragmentedAndDelivered) {
  Participant pub(loopback("planner"));
  Participant sub(loopback("logger"));
  Inbox<MissionEvent> inbox;
  auto reader = team_reader(sub, inbox);
  Writer<MissionEvent> writer(pub);
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));

  MissionEvent e;
  e.team_id(test_team());
  e.source_id("planner");
  e.kind("policy");
  e.text("solved policy");
  e.json_payload("{\"pi\":\"" + std::string(200000, 'p') + "\"}");  // > 64 kB UDP datagram
  ASSERT_TRUE(writer.write(e));
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value()) << "large MissionEvent not received";
  EXPECT_EQ(got->json_payload(), e.json_payload());
}

TEST(Loopback, EventsArriveInOrderWithoutLoss) {
  Participant pub(loopback("uav"));
  Participant sub(loopback("planner"));
  Inbox<MissionEvent> inbox;
  auto reader = team_reader(sub, inbox);
  Writer<MissionEvent> writer(pub);
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));

  constexpr int kCount = 500;
  for (int i = 1; i <= kCount; ++i) {
    MissionEvent e;
    e.team_id(test_team());
    e.source_id("uav1");
    e.seq(static_cast<std::uint64_t>(i));
    e.kind("tick");
    ASSERT_TRUE(writer.write(e)) << "write " << i;
  }
  ASSERT_TRUE(inbox.wait_for([](const MissionEvent& e) { return e.seq() == kCount; }));
  const auto items = inbox.items();
  ASSERT_EQ(items.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) EXPECT_EQ(items[i].seq(), static_cast<std::uint64_t>(i + 1));
}

TEST(Loopback, ParticipantsCreatedLateInAProcessAreStillDiscovered) {
  // Fast DDS 2.9 never reuses participant ids within a process; rdv_dds picks the lowest
  // free one so ids stay inside the unicast initial-peer range (max_initial_peers).
  const DdsSettings s = loopback("churn");
  for (std::uint32_t i = 0; i < 2 * s.max_initial_peers; ++i) Participant churn(s);
  Participant pub(loopback("uav"));
  Participant sub(loopback("planner"));
  Inbox<UavState> inbox;
  auto reader = team_reader(sub, inbox);
  Writer<UavState> writer(pub);
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));
  ASSERT_TRUE(writer.write(make_uav_state(test_team(), 5)));
  EXPECT_TRUE(inbox.wait_first().has_value());
}

// ---------------------------------------------------------------- latched topics

TEST(Latched, LateJoiningReaderGetsLatestMissionAnnouncement) {
  Participant planner(loopback("planner"));
  Writer<MissionAnnouncement> writer(planner);

  MissionAnnouncement m;
  m.team_id(test_team());
  m.scenario_name("toy");
  m.scenario_hash("abc123");
  m.delta(0.1);
  m.seed(7);
  m.tour_length_k(5);
  m.uav_id("uav1");
  m.ugv_id("ugv1");
  m.planner_id("planner");
  m.seq(1);
  m.state(rdv::msg::MISSION_ANNOUNCED);
  ASSERT_TRUE(writer.write(m));
  m.seq(2);
  m.state(rdv::msg::MISSION_RUNNING);
  ASSERT_TRUE(writer.write(m));  // same key: replaces the first in the depth-1 history
  EXPECT_EQ(writer.matched_count(), 0u);

  // The reader (and its participant) exist only after both writes.
  Participant late(loopback("uav"));
  Inbox<MissionAnnouncement> inbox;
  auto reader = team_reader(late, inbox);
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value()) << "late joiner did not receive the latched announcement";
  EXPECT_EQ(got->seq(), 2u);
  EXPECT_EQ(got->state(), rdv::msg::MISSION_RUNNING);
  EXPECT_EQ(got->scenario_hash(), "abc123");
}

TEST(Latched, LateJoiningUgvGetsItsCurrentRendezvousPlan) {
  Participant planner(loopback("planner"));
  Writer<RendezvousPlan> writer(planner);
  RendezvousPlan plan;
  plan.team_id(test_team());
  plan.ugv_id("ugv1");
  plan.plan_id(4);
  plan.node_id("r7");
  plan.detour_path({"r1", "r4", "r7"});
  ASSERT_TRUE(writer.write(plan));

  Participant ugv(loopback("ugv"));
  Inbox<RendezvousPlan> inbox;
  auto reader = team_reader(ugv, inbox);
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->plan_id(), 4u);
  EXPECT_EQ(got->detour_path(), (std::vector<std::string>{"r1", "r4", "r7"}));
}

// ---------------------------------------------------------------- liveliness

TEST(Liveliness, ReaderSeesWriterLostWhenItsParticipantIsDestroyed) {
  Participant sub(loopback("planner", 1.0));
  Inbox<UavState> samples;
  Inbox<LivelinessChange> changes;
  ReaderOptions opts;
  opts.on_liveliness = [&changes](const LivelinessChange& c) { changes.push(c); };
  auto reader = team_reader(sub, samples, opts);

  auto pub = std::make_unique<Participant>(loopback("uav", 1.0));
  auto writer = std::make_unique<Writer<UavState>>(*pub);
  ASSERT_TRUE(writer->wait_for_matched(1, kTimeout));
  ASSERT_TRUE(writer->write(make_uav_state(test_team(), 1)));
  ASSERT_TRUE(samples.wait_first().has_value());
  ASSERT_TRUE(changes.wait_for([](const LivelinessChange& c) { return c.alive_count == 1; }))
      << "writer never reported alive";
  EXPECT_EQ(reader->alive_writers(), 1);

  writer.reset();
  pub.reset();
  const auto lost = changes.wait_for(
      [](const LivelinessChange& c) { return c.writer_lost() && c.alive_count == 0; });
  ASSERT_TRUE(lost.has_value()) << "reader never reported the writer lost";
  EXPECT_EQ(reader->alive_writers(), 0);
}

std::string self_exe() {
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  return n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
}

TEST(Liveliness, ReaderSeesLeaseExpireWhenWriterProcessDies) {
  const double lease_s = 1.0;
  Participant sub(loopback("planner", lease_s));
  Inbox<UavState> samples;
  Inbox<LivelinessChange> changes;
  ReaderOptions opts;
  opts.on_liveliness = [&changes](const LivelinessChange& c) { changes.push(c); };
  auto reader = team_reader(sub, samples, opts);

  const std::string exe = self_exe();
  ASSERT_FALSE(exe.empty());
  std::vector<std::string> args{exe, "--child-writer", std::to_string(test_domain()), test_team(),
                                std::to_string(lease_s)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = -1;
  ASSERT_EQ(::posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);

  const auto got = samples.wait_first();
  int status = 0;
  ASSERT_TRUE(got.has_value()) << "no sample from the child process";
  EXPECT_EQ(got->seq(), 77u);
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);

  // The child sent no goodbye: only the lease expiry can tell the reader.
  const auto lost = changes.wait_for(
      [](const LivelinessChange& c) { return c.writer_lost() && c.not_alive_count_change > 0; });
  ASSERT_TRUE(lost.has_value()) << "lease expiry of the dead writer never reported";
  EXPECT_EQ(lost->alive_count, 0);
  EXPECT_EQ(lost->not_alive_count, 1);
}

// ---------------------------------------------------------------- callbacks and QoS

TEST(Callbacks, ExceptionInSampleCallbackIsContained) {
  Participant pub(loopback("uav"));
  Participant sub(loopback("planner"));
  Inbox<UavState> inbox;
  const std::string team = test_team();
  Reader<UavState> reader(sub, [&inbox, team](const UavState& m) {
    if (m.team_id() != team) return;
    if (m.seq() == 1) throw std::runtime_error("boom from a callback");
    if (m.seq() == 2) throw 42;  // not even a std::exception
    inbox.push(m);
  });
  Writer<UavState> writer(pub);
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));
  for (std::uint64_t seq = 1; seq <= 3; ++seq) ASSERT_TRUE(writer.write(make_uav_state(team, seq)));
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value()) << "delivery stopped after a throwing callback";
  EXPECT_EQ(got->seq(), 3u);
}

TEST(LoopbackQos, ReaderReportsMissedDeadline) {
  DdsSettings s = loopback("x");
  const QosProfile qos = qos_state(s, 1, Seconds(0.2));
  Participant pub(loopback("uav"));
  Participant sub(loopback("planner"));
  Inbox<UavState> samples;
  Inbox<std::int32_t> missed;
  ReaderOptions opts;
  opts.qos = qos;
  opts.on_deadline_missed = [&missed](std::int32_t total) { missed.push(total); };
  auto reader = team_reader(sub, samples, opts);
  Writer<UavState> writer(pub, WriterOptions{.topic_name = {}, .qos = qos});
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));
  ASSERT_TRUE(writer.write(make_uav_state(test_team(), 1)));
  ASSERT_TRUE(samples.wait_first().has_value());
  EXPECT_TRUE(missed.wait_first().has_value()) << "no deadline-missed report";
}

// ---------------------------------------------------------------- transports

void expect_exchange(const DdsSettings& a, const DdsSettings& b) {
  Participant pub(a);
  Participant sub(b);
  Inbox<UavState> inbox;
  auto reader = team_reader(sub, inbox);
  Writer<UavState> writer(pub);
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));
  const UavState sent = make_uav_state(test_team(), 11);
  ASSERT_TRUE(writer.write(sent));
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, sent);
}

TEST(Transports, UdpShmTalksToUdpLoopback) {
  // Works whether or not /dev/shm is usable: UDP on loopback carries the data either way.
  expect_exchange(loopback("shm", 2.0, Transport::kUdpLoopbackShm), loopback("udp"));
}

TEST(Transports, UdpShmTalksToUdpShm) {
  expect_exchange(loopback("shm1", 2.0, Transport::kUdpLoopbackShm),
                  loopback("shm2", 2.0, Transport::kUdpLoopbackShm));
}

DdsSettings xml_settings(const std::string& file, const std::string& profile) {
  DdsSettings s = loopback("xml");
  s.transport = Transport::kXmlProfile;
  s.xml_profile_file = std::string(RDV_LAUNCH_SCRIPTS_DIR) + "/" + file;
  s.xml_participant_profile = profile;
  return s;
}

DdsSettings xml_loopback() { return xml_settings("fastdds_udp_loopback.xml", "rdv_udp_loopback"); }
DdsSettings xml_shm() { return xml_settings("fastdds_udp_shm.xml", "rdv_udp_shm"); }

TEST(Transports, XmlLoopbackProfileTalksToUdpLoopback) {
  expect_exchange(xml_loopback(), loopback("udp"));
}

TEST(Transports, XmlShmProfileTalksToUdpLoopback) { expect_exchange(loopback("udp"), xml_shm()); }

TEST(Transports, XmlProfilesKeepTheirOwnTransports) {
  // Both files loaded into one process: each profile must still be its own.
  Participant udp(xml_loopback());
  Participant shm(xml_shm());
  const auto udp_qos = udp.native().get_qos();
  const auto shm_qos = shm.native().get_qos();
  EXPECT_FALSE(udp_qos.transport().use_builtin_transports);
  EXPECT_FALSE(shm_qos.transport().use_builtin_transports);
  EXPECT_EQ(udp_qos.transport().user_transports.size(), 1u);
  EXPECT_EQ(shm_qos.transport().user_transports.size(), 2u);
  EXPECT_EQ(udp_qos.wire_protocol().builtin.initialPeersList.size(), 1u);
  EXPECT_EQ(std::string(udp_qos.name()), "xml");  // DdsSettings::participant_name wins
}

TEST(Transports, MissingXmlFileOrProfileThrows) {
  EXPECT_THROW(Participant p(xml_settings("no_such_file.xml", "rdv_udp_loopback")), DdsError);
  EXPECT_THROW(Participant p(xml_settings("fastdds_udp_loopback.xml", "no_such_profile")),
               DdsError);
}

TEST(ParticipantTopics, SameTopicIsSharedAndTypeConflictThrows) {
  Participant p(loopback("p"));
  Inbox<UavState> inbox;
  auto r1 = team_reader(p, inbox);
  auto r2 = team_reader(p, inbox);  // second endpoint on the same topic reuses it
  Writer<UavState> w(p);
  EXPECT_THROW((Writer<rdv::msg::UgvState>(
                   p, WriterOptions{.topic_name = "rdv/uav_state", .qos = std::nullopt})),
               DdsError);
}

// ---------------------------------------------------------------- ROS 2 naming

DdsSettings named(const std::string& name, Naming naming) {
  DdsSettings s = loopback(name);
  s.naming = naming;
  return s;
}

// A --ros2 writer and reader meet on rt/rdv/... with the keyless ROS 2 type (the names per mode
// are checked in naming_test.cpp).
TEST(Ros2Naming, WriterAndReaderExchangeOnTheRtTopic) {
  Participant pub(named("uav", Naming::kRos2));
  Participant sub(named("planner", Naming::kRos2));
  Inbox<UavState> inbox;
  auto reader = team_reader(sub, inbox);
  Writer<UavState> writer(pub);
  EXPECT_EQ(writer.topic_name(), "rt/rdv/uav_state");
  EXPECT_EQ(reader->topic_name(), "rt/rdv/uav_state");
  ASSERT_TRUE(writer.wait_for_matched(1, kTimeout));
  ASSERT_TRUE(writer.write(make_uav_state(test_team(), 3)));
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value()) << "no UavState over ROS 2 naming";
  EXPECT_EQ(*got, make_uav_state(test_team(), 3));
}

// Two planners (teams a and b) each latch two announcements before anyone reads; a late joiner
// gets exactly each team's latest. Keyed (native) that is the last sample per instance; keyless
// (ROS 2) it is each writer's own depth-1 history, since a planner writes only its team's.
void expect_latest_announcement_per_team(Naming naming) {
  Participant pa(named("planner-a", naming));
  Participant pb(named("planner-b", naming));
  Writer<MissionAnnouncement> wa(pa);
  Writer<MissionAnnouncement> wb(pb);
  for (auto* w : {&wa, &wb}) {
    MissionAnnouncement m;
    m.team_id(test_team() + (w == &wa ? "-a" : "-b"));
    m.planner_id("planner");
    m.seq(1);
    m.state(rdv::msg::MISSION_ANNOUNCED);
    ASSERT_TRUE(w->write(m));
    m.seq(2);
    m.state(rdv::msg::MISSION_RUNNING);
    ASSERT_TRUE(w->write(m));
  }
  Participant late(named("uav", naming));
  Inbox<MissionAnnouncement> inbox;
  const std::string team = test_team();
  Reader<MissionAnnouncement> reader(late, [&inbox, team](const MissionAnnouncement& m) {
    if (m.team_id().rfind(team + "-", 0) == 0) inbox.push(m);
  });
  for (const char* t : {"-a", "-b"}) {
    const auto got = inbox.wait_for([&](const MissionAnnouncement& m) { return m.team_id() == team + t; });
    ASSERT_TRUE(got.has_value()) << "late joiner missed team " << t;
    EXPECT_EQ(got->seq(), 2u);
    EXPECT_EQ(got->state(), rdv::msg::MISSION_RUNNING);
  }
  EXPECT_TRUE(wa.wait_for_acknowledgments(kTimeout));
  EXPECT_TRUE(wb.wait_for_acknowledgments(kTimeout));
  EXPECT_EQ(inbox.items().size(), 2u) << "a superseded announcement reached the late joiner";
}

TEST(Ros2Naming, LateJoinerGetsEachTeamsLatestAnnouncementNative) {
  expect_latest_announcement_per_team(Naming::kNative);
}
TEST(Ros2Naming, LateJoinerGetsEachTeamsLatestAnnouncementRos2) {
  expect_latest_announcement_per_team(Naming::kRos2);
}

// The planner replans: a UGV (re)joining gets only the current plan, keyless as keyed.
TEST(Ros2Naming, LateJoiningUgvGetsOnlyTheCurrentRendezvousPlan) {
  Participant planner(named("planner", Naming::kRos2));
  Writer<RendezvousPlan> writer(planner);
  RendezvousPlan plan;
  plan.team_id(test_team());
  plan.ugv_id("ugv1");
  for (const std::uint64_t id : {4u, 5u}) {
    plan.plan_id(id);
    ASSERT_TRUE(writer.write(plan));
  }
  Participant ugv(named("ugv", Naming::kRos2));
  Inbox<RendezvousPlan> inbox;
  auto reader = team_reader(ugv, inbox);
  const auto got = inbox.wait_first();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->plan_id(), 5u);
  EXPECT_TRUE(writer.wait_for_acknowledgments(kTimeout));
  EXPECT_EQ(inbox.items().size(), 1u);
}

// ---------------------------------------------------------------- child process

int run_child_writer(int argc, char** argv) {
  if (argc < 5) return 3;
  DdsSettings s;
  s.domain_id = static_cast<std::uint32_t>(std::stoul(argv[2]));
  s.participant_name = "child-uav";
  s.liveliness_lease_s = std::stod(argv[4]);
  const std::string team = argv[3];
  auto* participant = new Participant(s);  // deliberately leaked: the process "crashes"
  auto* writer = new Writer<UavState>(*participant);
  if (!writer->wait_for_matched(1, kTimeout)) std::_Exit(2);
  if (!writer->write(make_uav_state(team, 77))) std::_Exit(4);
  if (!writer->wait_for_acknowledgments(kTimeout)) std::_Exit(5);
  std::_Exit(0);  // no destructors, no DDS goodbye messages
}

}  // namespace

int main(int argc, char** argv) {
  // Endpoints of this process must talk through UDP loopback, not intra-process delivery.
  set_intraprocess_delivery(false);
  if (argc >= 2 && std::string(argv[1]) == "--child-writer") return run_child_writer(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
