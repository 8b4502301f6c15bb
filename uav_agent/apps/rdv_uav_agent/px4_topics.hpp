#pragma once

// PX4's uXRCE-DDS topics as the Micro XRCE-DDS Agent puts them on DDS (docs/px4.md): the names
// ("rt/" + namespace + "fmu/out/..." or "fmu/in/...", ROS 2 naming; a topic may carry PX4's
// message-version suffix), the types (idl/px4_msgs.idl, px4_msgs::msg::dds_::X_, keyless) and
// PX4's QoS. Shared by rdv_uav_agent's bridge and the tests' PX4 stand-in (tests/px4_standin).

#include <map>
#include <string>
#include <string_view>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "px4_msgs.h"
#include "px4_msgsPubSubTypes.h"
#include "rdv/dds/qos.hpp"
#include "rdv/dds/topics.hpp"

namespace rdv::dds {

// Writer<T> / Reader<T> for the PX4 types. The topic name and QoS are always given explicitly
// (px4_topic_name, px4_out_qos / px4_in_qos); the participant is in native naming, so the type
// keeps the generated name px4_msgs::msg::dds_::X_, which is what PX4's agent registers.
#define RDV_PX4_TOPIC(Type, topic_name)                        \
  template <>                                                  \
  struct TopicTraits<px4_msgs::msg::dds_::Type##_> {           \
    using PubSubType = px4_msgs::msg::dds_::Type##_PubSubType; \
    static constexpr std::string_view kName = topic_name;      \
    static constexpr QosKind kQos = QosKind::kState;           \
    static constexpr std::string_view kTypeName = #Type "_";   \
  }

RDV_PX4_TOPIC(VehicleOdometry, "fmu/out/vehicle_odometry");
RDV_PX4_TOPIC(BatteryStatus, "fmu/out/battery_status");
RDV_PX4_TOPIC(VehicleStatus, "fmu/out/vehicle_status");
RDV_PX4_TOPIC(VehicleCommandAck, "fmu/out/vehicle_command_ack");
RDV_PX4_TOPIC(VehicleCommand, "fmu/in/vehicle_command");
RDV_PX4_TOPIC(OffboardControlMode, "fmu/in/offboard_control_mode");
RDV_PX4_TOPIC(TrajectorySetpoint, "fmu/in/trajectory_setpoint");

#undef RDV_PX4_TOPIC

}  // namespace rdv::dds

namespace rdv::px4_dds {

/// The seven topics, by their PX4 name (what --px4-topic-suffix names).
inline constexpr std::string_view kTopics[] = {"vehicle_odometry",    "battery_status",  "vehicle_status",
                                               "vehicle_command_ack", "vehicle_command", "offboard_control_mode",
                                               "trajectory_setpoint"};

/// Where the topics are: PX4's namespace (uxrce_dds_client -n / PX4_UXRCE_DDS_NS, "" for none)
/// and the suffix of each versioned topic (e.g. battery_status -> "_v1").
struct Px4Topics {
  std::string ns;
  std::map<std::string, std::string> suffix;
};

/// The DDS topic of `topic` of TopicTraits<T>::kName ("fmu/out/vehicle_odometry"):
/// "rt/[ns/]fmu/out/vehicle_odometry[suffix]".
template <class T>
std::string px4_topic_name(const Px4Topics& t) {
  const std::string base(dds::TopicTraits<T>::kName);
  const std::string name = base.substr(base.rfind('/') + 1);
  const auto it = t.suffix.find(name);
  return "rt/" + (t.ns.empty() ? std::string() : t.ns + "/") + base + (it == t.suffix.end() ? "" : it->second);
}

/// PX4's QoS (uxrce_dds_client; PX4's "uXRCE-DDS" docs): best effort, keep last, writers of
/// `writer_durability`; the reader side best effort and volatile, which matches either.
inline dds::QosProfile px4_qos(eprosima::fastdds::dds::DurabilityQosPolicyKind writer_durability) {
  using namespace eprosima::fastdds::dds;
  dds::QosProfile q;
  q.writer.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  q.writer.durability().kind = writer_durability;
  q.writer.history().kind = KEEP_LAST_HISTORY_QOS;
  q.writer.history().depth = 1;
  q.writer.data_sharing().off();
  q.reader.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  q.reader.durability().kind = VOLATILE_DURABILITY_QOS;
  q.reader.history().kind = KEEP_LAST_HISTORY_QOS;
  q.reader.history().depth = 8;
  q.reader.data_sharing().off();
  return q;
}

/// PX4's publishers (fmu/out/*): transient local.
inline dds::QosProfile px4_out_qos() { return px4_qos(eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS); }

/// PX4's subscribers (fmu/in/*): volatile; the bridge's writers alike.
inline dds::QosProfile px4_in_qos() { return px4_qos(eprosima::fastdds::dds::VOLATILE_DURABILITY_QOS); }

}  // namespace rdv::px4_dds
