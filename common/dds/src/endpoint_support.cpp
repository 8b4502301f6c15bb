#include "rdv/dds/detail/endpoint_support.hpp"

#include <spdlog/spdlog.h>

namespace rdv::dds::detail {

void log_callback_exception(std::string_view topic, std::string_view callback,
                            const std::exception* error) noexcept {
  try {
    spdlog::error("dds: exception in {} on topic \"{}\": {}", callback, topic,
                  error != nullptr ? error->what() : "unknown exception");
  } catch (...) {  // logging itself failed: nothing more can be done in a DDS thread
  }
}

void log_warning(std::string_view topic, std::string_view message) noexcept {
  try {
    spdlog::warn("dds: topic \"{}\": {}", topic, message);
  } catch (...) {
  }
}

}  // namespace rdv::dds::detail
