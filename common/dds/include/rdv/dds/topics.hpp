#pragma once

// The rdv topics: for each generated message type its type support, topic name and the
// QoS kind it is published with. Specialize TopicTraits to use Writer/Reader with another
// fastddsgen type.

#include <concepts>
#include <cstdint>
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
};

#define RDV_DDS_TOPIC(Type, topic_name, qos_kind)         \
  template <>                                             \
  struct TopicTraits<rdv::msg::Type> {                    \
    using PubSubType = rdv::msg::Type##PubSubType;        \
    static constexpr std::string_view kName = topic_name; \
    static constexpr QosKind kQos = qos_kind;             \
  }

RDV_DDS_TOPIC(MissionAnnouncement, "rdv/mission_announcement", QosKind::kLatched);
RDV_DDS_TOPIC(UavState, "rdv/uav_state", QosKind::kState);
RDV_DDS_TOPIC(UgvState, "rdv/ugv_state", QosKind::kState);
RDV_DDS_TOPIC(UavCommand, "rdv/uav_command", QosKind::kEvent);
RDV_DDS_TOPIC(RendezvousPlan, "rdv/rendezvous_plan", QosKind::kLatched);
RDV_DDS_TOPIC(RendezvousStatus, "rdv/rendezvous_status", QosKind::kEvent);
RDV_DDS_TOPIC(RendezvousRequest, "rdv/rendezvous_request", QosKind::kEvent);
RDV_DDS_TOPIC(MissionEvent, "rdv/mission_event", QosKind::kEvent);

#undef RDV_DDS_TOPIC

/// UavCommand.action values (order fixed by the CMDP's action set).
inline constexpr std::int32_t kActionForwardBe = 0;
inline constexpr std::int32_t kActionForwardBr = 1;
inline constexpr std::int32_t kActionRendezvousBe = 2;
inline constexpr std::int32_t kActionRendezvousBr = 3;

}  // namespace rdv::dds
