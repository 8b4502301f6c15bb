#include "rdv/dds/detail/endpoint_support.hpp"

#include <fastdds/dds/core/policy/QosPolicies.hpp>

#include <spdlog/spdlog.h>

#include <fastdds/rtps/common/InstanceHandle.h>

namespace rdv::dds::detail {

void log_callback_exception(std::string_view topic, std::string_view callback,
                            const std::exception* error) noexcept {
  try {
    spdlog::error("dds: exception in {} on topic \"{}\": {}", callback, topic,
                  error != nullptr ? error->what() : "unknown exception");
  } catch (...) {  // logging itself failed: nothing more can be done in a DDS thread
  }
}

std::array<std::uint8_t, 16> guid_of(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) noexcept {
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(handle);
  std::array<std::uint8_t, 16> out{};
  for (std::size_t i = 0; i < 12; ++i) out[i] = guid.guidPrefix.value[i];
  for (std::size_t i = 0; i < 4; ++i) out[12 + i] = guid.entityId.value[i];
  return out;
}

void log_warning(std::string_view topic, std::string_view message) noexcept {
  try {
    spdlog::warn("dds: topic \"{}\": {}", topic, message);
  } catch (...) {
  }
}

std::string incompatible_qos_message(std::string_view what, std::uint32_t policy_id, std::int32_t total) {
  namespace fdds = eprosima::fastdds::dds;
  const char* name = nullptr;
  switch (static_cast<fdds::QosPolicyId_t>(policy_id)) {
    case fdds::DURABILITY_QOS_POLICY_ID: name = "DURABILITY"; break;
    case fdds::PRESENTATION_QOS_POLICY_ID: name = "PRESENTATION"; break;
    case fdds::DEADLINE_QOS_POLICY_ID: name = "DEADLINE"; break;
    case fdds::LATENCYBUDGET_QOS_POLICY_ID: name = "LATENCY_BUDGET"; break;
    case fdds::OWNERSHIP_QOS_POLICY_ID: name = "OWNERSHIP"; break;
    case fdds::LIVELINESS_QOS_POLICY_ID: name = "LIVELINESS (kind or lease)"; break;
    case fdds::RELIABILITY_QOS_POLICY_ID: name = "RELIABILITY"; break;
    case fdds::DESTINATIONORDER_QOS_POLICY_ID: name = "DESTINATION_ORDER"; break;
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID: name = "DATA_REPRESENTATION"; break;
    case fdds::DISABLEPOSITIVEACKS_QOS_POLICY_ID: name = "DISABLE_POSITIVE_ACKS"; break;
    default: break;
  }
  const std::string policy = name != nullptr ? name : "QoS policy " + std::to_string(policy_id);
  return std::string(what) + " (" + policy + "; " + std::to_string(total) + " so far)";
}

}  // namespace rdv::dds::detail
