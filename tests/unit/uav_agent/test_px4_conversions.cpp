// rdv_uav_agent's PX4 conversions (uav_agent/apps/rdv_uav_agent/conversions.cpp) and topic names
// (px4_topics.hpp): what the bridge refuses from PX4, what it sends, where, and the wire size of
// two of the types against a hand count of PX4 v1.15's fields in CDR (docs/px4.md).
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "conversions.hpp"
#include "px4_topics.hpp"
#include "rdv/common/error.hpp"

namespace rdv::uav_node {
namespace {

namespace px4m = px4_msgs::msg::dds_;

px4m::VehicleOdometry_ odometry() {
  px4m::VehicleOdometry_ m;
  m.pose_frame(1);
  m.position({10.0f, -5.0f, -20.0f});
  m.velocity_frame(1);
  m.velocity({1.0f, 2.0f, 0.0f});
  return m;
}

TEST(Px4Conversions, OdometryInNedIsTakenOtherFramesAndNoPositionAreNot) {
  const uav::Px4Odometry o = from_msg(odometry());
  EXPECT_DOUBLE_EQ(o.position.north, 10.0);
  EXPECT_DOUBLE_EQ(o.position.east, -5.0);
  EXPECT_DOUBLE_EQ(o.position.down, -20.0);
  EXPECT_DOUBLE_EQ(o.velocity.east, 2.0);
  auto frd = odometry();
  frd.pose_frame(2);
  EXPECT_THROW(from_msg(frd), InputError);
  auto none = odometry();
  none.position({NAN, NAN, NAN});
  EXPECT_THROW(from_msg(none), InputError);
}

TEST(Px4Conversions, BatteryRemainingIsAFractionOrUnknown) {
  px4m::BatteryStatus_ b;
  b.remaining(0.25f);
  b.warning(1);
  EXPECT_DOUBLE_EQ(from_msg(b).remaining, 0.25);
  EXPECT_EQ(from_msg(b).warning, 1);
  b.remaining(-1.0f);
  EXPECT_DOUBLE_EQ(from_msg(b).remaining, -1.0);
  for (float bad : {1.5f, -0.5f, NAN}) {
    b.remaining(bad);
    EXPECT_THROW(from_msg(b), InputError) << bad;
  }
}

TEST(Px4Conversions, StatusNeedsAKnownArmingState) {
  px4m::VehicleStatus_ s;
  s.arming_state(2);
  s.nav_state(14);
  s.failsafe(true);
  const uav::Px4Status st = from_msg(s);
  EXPECT_EQ(st.arming_state, 2);
  EXPECT_EQ(st.nav_state, 14);
  EXPECT_TRUE(st.failsafe);
  s.arming_state(0);
  EXPECT_THROW(from_msg(s), InputError);
}

TEST(Px4Conversions, WhatTheBridgeSends) {
  const px4m::VehicleCommand_ c = to_msg(uav::Px4CommandOut{176, 1.0f, 6.0f}, 1234, 3);
  EXPECT_EQ(c.command(), 176u);
  EXPECT_FLOAT_EQ(c.param1(), 1.0f);
  EXPECT_FLOAT_EQ(c.param2(), 6.0f);
  EXPECT_EQ(c.target_system(), 3);
  EXPECT_EQ(c.target_component(), 1);
  EXPECT_TRUE(c.from_external());
  EXPECT_EQ(c.timestamp(), 1234u);
  const px4m::TrajectorySetpoint_ hold = to_msg(uav::Px4Setpoint{{1.0, 2.0, -20.0}, std::nullopt}, 5);
  EXPECT_FLOAT_EQ(hold.position()[2], -20.0f);
  EXPECT_TRUE(std::isnan(hold.velocity()[0])) << "no feed-forward: not controlled";
  EXPECT_TRUE(std::isnan(hold.yaw()));
  const px4m::TrajectorySetpoint_ leg = to_msg(uav::Px4Setpoint{{1.0, 2.0, -20.0}, uav::Ned{3.0, 4.0, 0.0}}, 5);
  EXPECT_FLOAT_EQ(leg.velocity()[1], 4.0f);
  const px4m::OffboardControlMode_ mode = offboard_mode_msg(7);
  EXPECT_TRUE(mode.position());
  EXPECT_TRUE(mode.velocity());
  EXPECT_FALSE(mode.acceleration() || mode.attitude() || mode.body_rate() || mode.thrust_and_torque() ||
               mode.direct_actuator());
}

TEST(Px4Conversions, TopicNamesWithNamespaceAndSuffix) {
  px4_dds::Px4Topics t;
  EXPECT_EQ(px4_dds::px4_topic_name<px4m::VehicleOdometry_>(t), "rt/fmu/out/vehicle_odometry");
  EXPECT_EQ(px4_dds::px4_topic_name<px4m::TrajectorySetpoint_>(t), "rt/fmu/in/trajectory_setpoint");
  t.ns = "uav_1";
  t.suffix["battery_status"] = "_v1";
  EXPECT_EQ(px4_dds::px4_topic_name<px4m::BatteryStatus_>(t), "rt/uav_1/fmu/out/battery_status_v1");
  EXPECT_EQ(px4_dds::px4_topic_name<px4m::VehicleCommand_>(t), "rt/uav_1/fmu/in/vehicle_command");
}

template <class T>
std::uint32_t wire_size(T sample) {
  typename dds::TopicTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return payload.length;
}

TEST(Px4Conversions, TheTypesHavePx4sWireSize) {
  px4m::VehicleOdometry_ o;
  o.timestamp(1);
  px4m::VehicleCommand_ c;
  c.timestamp(1);
  // 4 bytes of encapsulation, then the fields in PX4's order with CDR alignment:
  // VehicleOdometry: u64 u64 u8 (+3) f[3] f[4] u8 (+3) f[3] f[3] f[3] f[3] f[3] u8 i8 = 114.
  EXPECT_EQ(wire_size(o), 4u + 114u);
  // VehicleCommand: u64 f f f f d d f u32 u8 u8 u8 (+1) u16 u8 bool = 56.
  EXPECT_EQ(wire_size(c), 4u + 56u);
  // Their registered names are the agent's.
  EXPECT_STREQ(dds::TopicTraits<px4m::VehicleOdometry_>::PubSubType().getName(),
               "px4_msgs::msg::dds_::VehicleOdometry_");
}

/// The serialized bytes of `sample` (4 bytes of encapsulation, then the CDR data).
template <class T>
std::vector<std::uint8_t> wire_bytes(T sample) {
  typename dds::TopicTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

// PX4 v1.15.2's own serializers (the uXRCE-DDS client's generated uORB/ucdr/<topic>.h of a PX4
// SITL build, px4_sitl_default at PX4-Autopilot 4817c0618a): ucdr_topic_size_<topic>() and the
// offset of each field the bridge reads, after its explicit padding. BatteryStatus has `scale`
// after `remaining` and VehicleStatus `executor_in_charge` after `nav_state` (both in px4_msgs
// release/1.15 too); without `scale` every BatteryStatus field after `remaining` was 4 bytes off
// (the bridge read `warning` from PX4's `custom_faults`).
TEST(Px4Conversions, EveryTypeHasPx4v115sSizeAndFieldOffsets) {
  EXPECT_EQ(wire_size(px4m::VehicleOdometry_{}), 4u + 114u);
  EXPECT_EQ(wire_size(px4m::BatteryStatus_{}), 4u + 176u);
  EXPECT_EQ(wire_size(px4m::VehicleStatus_{}), 4u + 82u);
  EXPECT_EQ(wire_size(px4m::VehicleCommand_{}), 4u + 56u);
  EXPECT_EQ(wire_size(px4m::VehicleCommandAck_{}), 4u + 25u);
  EXPECT_EQ(wire_size(px4m::OffboardControlMode_{}), 4u + 15u);
  EXPECT_EQ(wire_size(px4m::TrajectorySetpoint_{}), 4u + 64u);
  px4m::BatteryStatus_ b;
  b.remaining(0.5f);
  b.warning(2);
  const auto bb = wire_bytes(b);
  ASSERT_EQ(bb.size(), 4u + 176u);
  float remaining = 0.0f;
  std::memcpy(&remaining, &bb[4 + 36], sizeof remaining);
  EXPECT_EQ(remaining, 0.5f) << "remaining at PX4's offset 36";
  EXPECT_EQ(bb[4 + 144], 2) << "warning at PX4's offset 144";
  px4m::VehicleStatus_ v;
  v.arming_state(2);
  v.nav_state(14);
  v.failsafe(true);
  v.pre_flight_checks_pass(true);
  const auto vb = wire_bytes(v);
  ASSERT_EQ(vb.size(), 4u + 82u);
  EXPECT_EQ(vb[4 + 24], 2) << "arming_state at PX4's offset 24";
  EXPECT_EQ(vb[4 + 41], 14) << "nav_state at PX4's offset 41";
  EXPECT_EQ(vb[4 + 56], 1) << "failsafe at PX4's offset 56";
  EXPECT_EQ(vb[4 + 81], 1) << "pre_flight_checks_pass at PX4's offset 81";
}

}  // namespace
}  // namespace rdv::uav_node
