#pragma once

// The rdv topics: for each generated message type its type support, topic name and the
// QoS kind it is published with, and how both are named on the wire in each naming mode
// (Naming, docs/interop.md). Specialize TopicTraits to use Writer/Reader with another
// fastddsgen type.

#include <concepts>
#include <cstdint>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <string>
#include <string_view>

#include "rdv/dds/qos.hpp"
#include "rdv_msgs.h"
#include "rdv_msgsPubSubTypes.h"

namespace rdv::dds {

template <class T>
struct TopicTraits;  // no definition: only the specializations below (or the user's) exist

/// A type Writer/Reader accept: generated struct with a TopicTraits specialization.
template <class T>
concept DdsMessage = std::default_initializable<T> && requires {
  typename TopicTraits<T>::PubSubType;
  { TopicTraits<T>::kName } -> std::convertible_to<std::string_view>;
  { TopicTraits<T>::kQos } -> std::convertible_to<QosKind>;
  { TopicTraits<T>::kTypeName } -> std::convertible_to<std::string_view>;
};

/// kName: the topic in rdv's namespace; kTypeName: the IDL struct's own name (no module).
#define RDV_DDS_TOPIC(Type, topic_name, qos_kind)         \
  template <>                                             \
  struct TopicTraits<rdv::msg::Type> {                    \
    using PubSubType = rdv::msg::Type##PubSubType;        \
    static constexpr std::string_view kName = topic_name; \
    static constexpr QosKind kQos = qos_kind;             \
    static constexpr std::string_view kTypeName = #Type;  \
  }

RDV_DDS_TOPIC(MissionAnnouncement, "rdv/mission_announcement", QosKind::kLatched);
RDV_DDS_TOPIC(UavState, "rdv/uav_state", QosKind::kState);
RDV_DDS_TOPIC(UgvState, "rdv/ugv_state", QosKind::kState);
RDV_DDS_TOPIC(UavCommand, "rdv/uav_command", QosKind::kEvent);
RDV_DDS_TOPIC(RendezvousPlan, "rdv/rendezvous_plan", QosKind::kLatched);
RDV_DDS_TOPIC(RendezvousStatus, "rdv/rendezvous_status", QosKind::kEvent);
RDV_DDS_TOPIC(RendezvousRequest, "rdv/rendezvous_request", QosKind::kEvent);
RDV_DDS_TOPIC(MissionEvent, "rdv/mission_event", QosKind::kEvent);
RDV_DDS_TOPIC(CheckpointCopy, "rdv/checkpoint_copy", QosKind::kState);
RDV_DDS_TOPIC(CheckpointRestore, "rdv/checkpoint_restore", QosKind::kLatched);

#undef RDV_DDS_TOPIC

/// rmw's prefix for ROS topics: ROS topic `/rdv/uav_state` is DDS topic `rt/rdv/uav_state`.
inline constexpr std::string_view kRos2TopicPrefix = "rt/";
/// The IDL module of the native type names (`rdv::msg::UavState`).
inline constexpr std::string_view kNativeTypeScope = "rdv::msg::";
/// Where rosidl puts a message's DDS type: package `rdv_msgs` (ros2/rdv_msgs), `msg`, then
/// `dds_`, and the struct name with a trailing underscore (`rdv_msgs::msg::dds_::UavState_`).
inline constexpr std::string_view kRos2TypeScope = "rdv_msgs::msg::dds_::";

/// The DDS topic name of rdv topic `topic` (e.g. "rdv/uav_state") in `naming`.
std::string wire_topic_name(std::string_view topic, Naming naming);

/// The DDS type name of `type_name` (an IDL struct name, e.g. "UavState") in `naming`.
std::string wire_type_name(std::string_view type_name, Naming naming);

/// The names of the message enums, as the mission log writes them (docs/mission_log.md):
/// at_task_node, flying, flying_to_rendezvous, landed_waiting, charging, completed, depleted;
/// arrived, charging, done, aborted; patrolling, detouring, waiting, charging, returning.
/// "unknown" for a value outside the enum.
const char* to_string(msg::UavPhase p);
const char* to_string(msg::RendezvousStatusKind s);
const char* to_string(msg::UgvPhase p);

namespace detail {
/// A fastddsgen type support registered under another name and without a key: ROS 2 types
/// are keyless, and a keyed endpoint never matches a keyless one. The serialized bytes are
/// the generated type's (the key fields stay ordinary fields).
template <class PubSubType>
class KeylessPubSubType final : public PubSubType {
 public:
  explicit KeylessPubSubType(const std::string& name) {
    this->setName(name.c_str());
    this->m_isGetKeyDefined = false;
  }
};
}  // namespace detail

/// The type support Writer<T>/Reader<T> register for T in `naming`: the generated one
/// (native), or the keyless one under the ROS 2 type name.
template <class T>
  requires DdsMessage<T>
eprosima::fastdds::dds::TypeSupport type_support(Naming naming) {
  using Generated = typename TopicTraits<T>::PubSubType;
  if (naming == Naming::kNative) return eprosima::fastdds::dds::TypeSupport(new Generated());
  return eprosima::fastdds::dds::TypeSupport(
      new detail::KeylessPubSubType<Generated>(wire_type_name(TopicTraits<T>::kTypeName, naming)));
}

/// UavCommand.action values (order fixed by the CMDP's action set).
inline constexpr std::int32_t kActionForwardBe = 0;
inline constexpr std::int32_t kActionForwardBr = 1;
inline constexpr std::int32_t kActionRendezvousBe = 2;
inline constexpr std::int32_t kActionRendezvousBr = 3;

}  // namespace rdv::dds
