// Round trip of every rdv message type through its fastddsgen type support
// (serialize -> deserialize with the PubSubType, key extraction), no network.

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "rdv/dds/topics.hpp"

namespace {

using namespace rdv::msg;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class T>
T round_trip(const T& in) {
  typename rdv::dds::TopicTraits<T>::PubSubType type;
  T copy = in;  // serialize takes a non-const void*
  const uint32_t size = type.getSerializedSizeProvider(&copy)();
  SerializedPayload_t payload(size);
  EXPECT_TRUE(type.serialize(&copy, &payload));
  EXPECT_LE(payload.length, size);
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

template <class T>
InstanceHandle_t key_of(const T& in) {
  typename rdv::dds::TopicTraits<T>::PubSubType type;
  T copy = in;
  InstanceHandle_t handle;
  EXPECT_TRUE(type.getKey(&copy, &handle, false));
  return handle;
}

TEST(TypeSupport, MissionAnnouncement) {
  MissionAnnouncement m;
  m.team_id("team-a");
  m.sim_time_s(12.5);
  m.seq(7);
  m.scenario_name("isr_paper");
  m.scenario_hash("sha256:0123456789abcdef");
  m.delta(0.05);
  m.seed(0xDEADBEEFCAFEull);
  m.time_scale(0.0);
  m.tour_length_k(19);
  m.uav_id("uav1");
  m.ugv_id("ugv1");
  m.planner_id("planner");
  m.state(MISSION_RUNNING);
  const MissionAnnouncement out = round_trip(m);
  EXPECT_EQ(out, m);
  EXPECT_EQ(out.state(), MISSION_RUNNING);
  EXPECT_EQ(out.seed(), 0xDEADBEEFCAFEull);
}

TEST(TypeSupport, UavState) {
  UavState m;
  m.team_id("team-a");
  m.vehicle_id("uav1");
  m.sim_time_s(1234.25);
  m.seq(42);
  m.k(5);
  m.energy_j(123456.75);
  m.x(-1500.5);
  m.y(2500.25);
  m.phase(UAV_FLYING_TO_RENDEZVOUS);
  m.request_id(99);
  const UavState out = round_trip(m);
  EXPECT_EQ(out, m);
  EXPECT_EQ(out.phase(), UAV_FLYING_TO_RENDEZVOUS);
}

TEST(TypeSupport, UgvState) {
  UgvState m;
  m.team_id("team-a");
  m.vehicle_id("ugv1");
  m.sim_time_s(3.0);
  m.seq(1);
  m.edge_from("r12");
  m.edge_to("r13");
  m.offset_m(250.5);
  m.heading_task(2);
  m.x(10.0);
  m.y(-20.0);
  m.phase(UGV_RETURNING);
  EXPECT_EQ(round_trip(m), m);
}

TEST(TypeSupport, UavCommand) {
  UavCommand m;
  m.team_id("team-a");
  m.vehicle_id("uav1");
  m.sim_time_s(600.0);
  m.seq(3);
  m.request_id(99);
  m.k(5);
  m.action(rdv::dds::kActionRendezvousBr);
  m.rendezvous_node("r7");
  m.x(1.5);
  m.y(2.5);
  m.meet_time_s(900.0);
  m.off_model(true);
  m.plan_id(17);
  const UavCommand out = round_trip(m);
  EXPECT_EQ(out, m);
  EXPECT_TRUE(out.off_model());
  EXPECT_EQ(out.action(), 3);
  EXPECT_EQ(out.plan_id(), 17u);
}

TEST(TypeSupport, RendezvousPlanWithLongDetour) {
  RendezvousPlan m;
  m.team_id("team-a");
  m.ugv_id("ugv1");
  m.sim_time_s(600.0);
  m.seq(4);
  m.plan_id(17);
  m.uav_id("uav1");
  m.k(5);
  m.node_id("r7");
  m.x(100.0);
  m.y(200.0);
  m.meet_time_s(900.0);
  m.recharge_s(300.0);
  std::vector<std::string> path;
  for (int i = 0; i < 500; ++i) {  // more than fastddsgen's default bound of 100
    std::string id = "r";
    id += std::to_string(i);  // (not "r" + ...: GCC 12 -Wrestrict false positive)
    path.push_back(std::move(id));
  }
  m.detour_path(path);
  m.ugv_start_edge_from("r1");
  m.ugv_start_edge_to("r2");
  m.ugv_start_offset_m(12.0);
  m.ugv_start_x(5.0);
  m.ugv_start_y(6.0);
  const RendezvousPlan out = round_trip(m);
  EXPECT_EQ(out, m);
  ASSERT_EQ(out.detour_path().size(), 500u);
  EXPECT_EQ(out.detour_path().back(), "r499");
}

TEST(TypeSupport, RendezvousStatus) {
  RendezvousStatus m;
  m.team_id("team-a");
  m.vehicle_id("ugv1");
  m.sim_time_s(905.0);
  m.seq(9);
  m.plan_id(17);
  m.status(RDV_CHARGING);
  EXPECT_EQ(round_trip(m), m);
}

TEST(TypeSupport, RendezvousRequest) {
  RendezvousRequest m;
  m.team_id("team-a");
  m.vehicle_id("uav1");
  m.sim_time_s(700.0);
  m.seq(2);
  m.k(6);
  m.energy_j(40000.0);
  m.reason("battery below model");
  EXPECT_EQ(round_trip(m), m);
}

TEST(TypeSupport, MissionEventWithLargePayload) {
  MissionEvent m;
  m.team_id("team-a");
  m.source_id("planner");
  m.sim_time_s(1.0);
  m.seq(1);
  m.kind("decision");
  m.text("rendezvous at r7");
  m.k(5);
  m.json_payload("{\"blob\":\"" + std::string(20000, 'x') + "\"}");  // > 255 default bound
  const MissionEvent out = round_trip(m);
  EXPECT_EQ(out, m);
  EXPECT_EQ(out.json_payload().size(), m.json_payload().size());
}

TEST(TypeSupport, CheckpointCopyAndRestoreWithLargeRecords) {
  CheckpointCopy c;
  c.team_id("team-a");
  c.vehicle_id("uav1");
  c.seq(9);
  c.mission_id(0x8000000000000001ull);
  c.record_json("{\"commands\":\"" + std::string(50000, 'c') + "\"}");
  EXPECT_EQ(round_trip(c), c);
  CheckpointRestore r;
  r.team_id("team-a");
  r.vehicle_id("ugv1");
  r.seq(2);
  r.request_id(0xfedcba9876543210ull);
  r.found(true);
  r.record_json(c.record_json());
  EXPECT_EQ(round_trip(r), r);
}

TEST(TypeSupport, KeysSeparateTeamsAndVehicles) {
  UavState a;
  a.team_id("team-a");
  a.vehicle_id("uav1");
  UavState same = a;
  same.seq(5);
  same.energy_j(1.0);  // non-key fields do not change the instance
  UavState other_vehicle = a;
  other_vehicle.vehicle_id("uav2");
  UavState other_team = a;
  other_team.team_id("team-b");
  EXPECT_EQ(key_of(a), key_of(same));
  EXPECT_NE(key_of(a), key_of(other_vehicle));
  EXPECT_NE(key_of(a), key_of(other_team));
}

TEST(TypeSupport, TopicNamesAreDistinct) {
  using rdv::dds::TopicTraits;
  const std::vector<std::string_view> names{TopicTraits<MissionAnnouncement>::kName,
                                            TopicTraits<UavState>::kName,
                                            TopicTraits<UgvState>::kName,
                                            TopicTraits<UavCommand>::kName,
                                            TopicTraits<RendezvousPlan>::kName,
                                            TopicTraits<RendezvousStatus>::kName,
                                            TopicTraits<RendezvousRequest>::kName,
                                            TopicTraits<MissionEvent>::kName,
                                            TopicTraits<CheckpointCopy>::kName,
                                            TopicTraits<CheckpointRestore>::kName};
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t j = i + 1; j < names.size(); ++j) EXPECT_NE(names[i], names[j]);
  }
  EXPECT_EQ(TopicTraits<MissionAnnouncement>::kQos, rdv::dds::QosKind::kLatched);
  EXPECT_EQ(TopicTraits<RendezvousPlan>::kQos, rdv::dds::QosKind::kLatched);
  EXPECT_EQ(TopicTraits<UavState>::kQos, rdv::dds::QosKind::kState);
  EXPECT_EQ(TopicTraits<MissionEvent>::kQos, rdv::dds::QosKind::kEvent);
  EXPECT_EQ(TopicTraits<CheckpointCopy>::kQos, rdv::dds::QosKind::kState);
  EXPECT_EQ(TopicTraits<CheckpointRestore>::kQos, rdv::dds::QosKind::kLatched);
}

}  // namespace
