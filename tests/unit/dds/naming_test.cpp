// The two naming modes of the DDS layer (docs/interop.md): topic and type names per mode, and
// the ROS 2 mode's keyless registration with unchanged serialized bytes. No network.

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rdv/dds/topics.hpp"

namespace {

using namespace rdv::msg;
using rdv::dds::Naming;
using rdv::dds::TopicTraits;
using eprosima::fastrtps::rtps::SerializedPayload_t;

/// Checks one message type in both modes; `topic` and `type` are the rdv topic and IDL struct.
template <class T>
void expect_names(const std::string& topic, const std::string& type) {
  SCOPED_TRACE(type);
  EXPECT_EQ(TopicTraits<T>::kName, topic);
  EXPECT_EQ(TopicTraits<T>::kTypeName, type);
  EXPECT_EQ(rdv::dds::wire_topic_name(TopicTraits<T>::kName, Naming::kNative), topic);
  EXPECT_EQ(rdv::dds::wire_topic_name(TopicTraits<T>::kName, Naming::kRos2), "rt/" + topic);

  // Native: the generated type support as fastddsgen made it (scoped IDL name, keyed).
  const auto native = rdv::dds::type_support<T>(Naming::kNative);
  EXPECT_EQ(native.get_type_name(), "rdv::msg::" + type);
  EXPECT_EQ(rdv::dds::wire_type_name(TopicTraits<T>::kTypeName, Naming::kNative), native.get_type_name());
  EXPECT_TRUE(native->m_isGetKeyDefined) << "every rdv IDL type has @key fields";
  EXPECT_EQ(native.get_type_name(), typename TopicTraits<T>::PubSubType().getName());

  // ROS 2: rosidl's DDS name, keyless, same maximum size.
  const auto ros2 = rdv::dds::type_support<T>(Naming::kRos2);
  EXPECT_EQ(ros2.get_type_name(), "rdv_msgs::msg::dds_::" + type + "_");
  EXPECT_EQ(rdv::dds::wire_type_name(TopicTraits<T>::kTypeName, Naming::kRos2), ros2.get_type_name());
  EXPECT_FALSE(ros2->m_isGetKeyDefined);
  EXPECT_EQ(ros2->m_typeSize, native->m_typeSize);
}

TEST(Naming, TopicAndTypeNamesPerMode) {
  expect_names<MissionAnnouncement>("rdv/mission_announcement", "MissionAnnouncement");
  expect_names<UavState>("rdv/uav_state", "UavState");
  expect_names<UgvState>("rdv/ugv_state", "UgvState");
  expect_names<UavCommand>("rdv/uav_command", "UavCommand");
  expect_names<RendezvousPlan>("rdv/rendezvous_plan", "RendezvousPlan");
  expect_names<RendezvousStatus>("rdv/rendezvous_status", "RendezvousStatus");
  expect_names<RendezvousRequest>("rdv/rendezvous_request", "RendezvousRequest");
  expect_names<MissionEvent>("rdv/mission_event", "MissionEvent");
  expect_names<CheckpointCopy>("rdv/checkpoint_copy", "CheckpointCopy");
  expect_names<CheckpointRestore>("rdv/checkpoint_restore", "CheckpointRestore");
}

TEST(Naming, ExplicitTopicNamesGetThePrefixToo) {
  EXPECT_EQ(rdv::dds::wire_topic_name("bench/x", Naming::kRos2), "rt/bench/x");
  EXPECT_EQ(rdv::dds::wire_topic_name("bench/x", Naming::kNative), "bench/x");
}

TEST(Naming, DefaultIsNativeAndNamesPrint) {
  EXPECT_EQ(rdv::dds::DdsSettings{}.naming, Naming::kNative);
  EXPECT_EQ(rdv::dds::to_string(Naming::kNative), "native");
  EXPECT_EQ(rdv::dds::to_string(Naming::kRos2), "ros2");
}

/// The bytes `sample` serializes to through `type`.
template <class T>
std::vector<unsigned char> bytes(eprosima::fastdds::dds::TypeSupport& type, T sample) {
  SerializedPayload_t payload(type->getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

// Dropping the key changes the registration, never the bytes: enum fields stay 32 bits and the
// key fields stay ordinary fields (what the shipped .msg files declare).
TEST(Naming, Ros2TypesSerializeToTheNativeBytes) {
  UavState s;
  s.team_id("team-a");
  s.vehicle_id("uav1");
  s.sim_time_s(1234.25);
  s.seq(42);
  s.k(5);
  s.energy_j(123456.75);
  s.phase(UAV_LANDED_WAITING);
  s.request_id(99);
  auto native = rdv::dds::type_support<UavState>(Naming::kNative);
  auto ros2 = rdv::dds::type_support<UavState>(Naming::kRos2);
  const auto a = bytes(native, s);
  EXPECT_EQ(a, bytes(ros2, s));
  // Plain CDR (XCDR1) little endian: encapsulation 00 01, as a ROS 2 rmw writes it.
  ASSERT_GE(a.size(), 4u);
  EXPECT_EQ(a[0], 0x00);
  EXPECT_EQ(a[1], 0x01);

  RendezvousPlan p;
  p.team_id("team-a");
  p.ugv_id("ugv1");
  p.plan_id(4);
  p.detour_path({"r1", "r4", "r7"});
  auto native_plan = rdv::dds::type_support<RendezvousPlan>(Naming::kNative);
  auto ros2_plan = rdv::dds::type_support<RendezvousPlan>(Naming::kRos2);
  EXPECT_EQ(bytes(native_plan, p), bytes(ros2_plan, p));

  RendezvousPlan back;
  SerializedPayload_t payload(ros2_plan->getSerializedSizeProvider(&p)());
  ASSERT_TRUE(ros2_plan.serialize(&p, &payload));
  ASSERT_TRUE(ros2_plan.deserialize(&payload, &back));
  EXPECT_EQ(back, p);
}

}  // namespace
