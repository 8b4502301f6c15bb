#include "rdv/dds/detail/endpoint_support.hpp"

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

}  // namespace rdv::dds::detail
