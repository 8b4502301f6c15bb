#pragma once

// Internals shared by Writer<T> and Reader<T>. Not part of the public API.

#include <array>
#include <chrono>
#include <cstdint>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <cstdint>
#include <string>
#include <string_view>

namespace eprosima::fastrtps::rtps {
struct InstanceHandle_t;
}

namespace rdv::dds::detail {

/// The 16 GUID bytes of an endpoint handle (a remote writer or reader).
std::array<std::uint8_t, 16> guid_of(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) noexcept;

/// Logs (spdlog, error level) an exception caught in a DDS listener callback. Never throws.
void log_callback_exception(std::string_view topic, std::string_view callback,
                            const std::exception* error) noexcept;

/// Logs (spdlog, warning level) a DDS event worth knowing about. Never throws.
void log_warning(std::string_view topic, std::string_view message) noexcept;

/// "a writer offers an incompatible QoS (LIVELINESS; 2 so far)": which policy failed, for the
/// incompatible-QoS warnings (`policy_id` is Fast DDS's QosPolicyId_t, `what` the sentence).
std::string incompatible_qos_message(std::string_view what, std::uint32_t policy_id, std::int32_t total);

/// Runs `fn` and swallows (and logs) anything it throws: a listener callback must never
/// let an exception escape into Fast DDS.
template <class Fn>
void guarded(std::string_view topic, std::string_view callback, Fn&& fn) noexcept {
  try {
    fn();
  } catch (const std::exception& e) {
    log_callback_exception(topic, callback, &e);
  } catch (...) {
    log_callback_exception(topic, callback, nullptr);
  }
}

/// Current match count of an endpoint with a wait-until-at-least helper.
class MatchCounter {
 public:
  void set(int count) {
    {
      std::lock_guard lock(mutex_);
      count_ = count < 0 ? 0 : static_cast<std::size_t>(count);
    }
    cv_.notify_all();
  }
  std::size_t get() const {
    std::lock_guard lock(mutex_);
    return count_;
  }
  bool wait_at_least(std::size_t n, std::chrono::milliseconds timeout) const {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return count_ >= n; });
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::size_t count_ = 0;
};

}  // namespace rdv::dds::detail
