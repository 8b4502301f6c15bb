#pragma once

// QoS per topic kind. Each helper returns a matching writer/reader pair, so a reader built
// from the same helper and settings always matches the writer.

#include <chrono>
#include <cstdint>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <optional>

#include "rdv/dds/settings.hpp"

namespace rdv::dds {

/// Writer and reader QoS for one topic.
struct QosProfile {
  eprosima::fastdds::dds::DataWriterQos writer;
  eprosima::fastdds::dds::DataReaderQos reader;
};

enum class QosKind {
  kState,    ///< qos_state(): latest values, volatile
  kLatched,  ///< qos_latched(): last value per instance kept for late joiners
  kEvent,    ///< qos_event(): nothing dropped
};

using Seconds = std::chrono::duration<double>;

/// Instances (distinct keys: team x vehicle) one writer or reader can hold.
inline constexpr std::int32_t kMaxInstances = 256;

/// Every helper: RELIABLE, liveliness AUTOMATIC with `settings.liveliness_lease_s`
/// (asserted at a third of the lease), up to kMaxInstances instances, data sharing off
/// (no /dev/shm dependence), heartbeat period 100 ms.

/// State topics (UAV/UGV state): VOLATILE, KEEP_LAST `depth` per instance. With a
/// deadline both sides request/offer it: the reader reports a missed deadline when an
/// instance is not updated within it.
QosProfile qos_state(const DdsSettings& settings, std::int32_t depth = 8,
                     std::optional<Seconds> deadline = std::nullopt);

/// Latched topics (mission announcement, rendezvous plans): TRANSIENT_LOCAL on both sides,
/// KEEP_LAST `depth` per instance, so a reader that joins late receives the last `depth`
/// samples of every live instance.
QosProfile qos_latched(const DdsSettings& settings, std::int32_t depth = 1);

/// Event topics (commands, rendezvous status/requests, mission events): VOLATILE.
/// `depth` 0 means KEEP_ALL bounded at kEventMaxSamplesPerInstance unacknowledged samples
/// per instance (write() then blocks up to 100 ms and fails); depth > 0 means KEEP_LAST.
inline constexpr std::int32_t kEventMaxSamplesPerInstance = 4096;
QosProfile qos_event(const DdsSettings& settings, std::int32_t depth = 0);

/// The helper for `kind` with its default arguments.
QosProfile qos_for(QosKind kind, const DdsSettings& settings);

/// `p` with MANUAL_BY_TOPIC liveliness on both sides (the lease is kept). Fast DDS 2.9 keeps
/// every AUTOMATIC-liveliness reader alive while *any* remote participant asserts AUTOMATIC
/// liveliness (eProsima/Fast-DDS#4373, fixed in 2.10+), so a dead peer is never reported while
/// another peer lives. The topics whose writers are watched (mission announcement, UAV and UGV
/// state) therefore use this on both sides; the writer asserts it with every write and from a
/// EndpointTable heartbeat (rdv/dds/lifecycle.hpp).
QosProfile with_manual_liveliness(QosProfile p);

}  // namespace rdv::dds
