#include "rdv/dds/qos.hpp"

#include <fastrtps/rtps/common/Time_t.h>

namespace rdv::dds {

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

Duration_t to_duration(double seconds) { return Duration_t(static_cast<long double>(seconds)); }

// Settings common to every topic kind, applied identically to writer and reader so that
// each side's requested/offered QoS is compatible with the other.
template <class Qos>
void apply_common(Qos& qos, const DdsSettings& settings) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = to_duration(settings.liveliness_lease_s);
  qos.liveliness().announcement_period = to_duration(settings.liveliness_lease_s / 3.0);
  qos.data_sharing().off();  // never depend on /dev/shm through data sharing
  // Fast DDS 2.9 sizes a KEEP_LAST history as depth * max_instances, so max_instances must
  // be finite (LENGTH_UNLIMITED makes every write fail).
  qos.resource_limits().max_instances = kMaxInstances;
}

template <class Qos>
void apply_history(Qos& qos, std::int32_t depth) {
  if (depth > 0) {
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    qos.resource_limits().max_samples_per_instance = depth;
  } else {
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples_per_instance = kEventMaxSamplesPerInstance;
  }
  // Must be >= max_instances * max_samples_per_instance (Fast DDS consistency rule); samples
  // are allocated on demand, this is only the ceiling.
  qos.resource_limits().max_samples =
      qos.resource_limits().max_instances * qos.resource_limits().max_samples_per_instance;
}

QosProfile make_profile(const DdsSettings& settings, std::int32_t depth,
                        fdds::DurabilityQosPolicyKind durability) {
  QosProfile p;
  apply_common(p.writer, settings);
  apply_common(p.reader, settings);
  apply_history(p.writer, depth);
  apply_history(p.reader, depth);
  p.writer.durability().kind = durability;
  p.reader.durability().kind = durability;
  // Repair losses and serve late joiners quickly instead of after the default 3 s.
  p.writer.reliable_writer_qos().times.heartbeatPeriod = to_duration(0.1);
  return p;
}

}  // namespace

QosProfile qos_state(const DdsSettings& settings, std::int32_t depth,
                     std::optional<Seconds> deadline) {
  QosProfile p = make_profile(settings, depth < 1 ? 1 : depth, fdds::VOLATILE_DURABILITY_QOS);
  if (deadline) {
    p.writer.deadline().period = to_duration(deadline->count());
    p.reader.deadline().period = to_duration(deadline->count());
  }
  return p;
}

QosProfile qos_latched(const DdsSettings& settings, std::int32_t depth) {
  return make_profile(settings, depth < 1 ? 1 : depth, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
}

QosProfile qos_event(const DdsSettings& settings, std::int32_t depth) {
  return make_profile(settings, depth < 0 ? 0 : depth, fdds::VOLATILE_DURABILITY_QOS);
}

QosProfile qos_for(QosKind kind, const DdsSettings& settings) {
  switch (kind) {
    case QosKind::kState:
      return qos_state(settings);
    case QosKind::kLatched:
      return qos_latched(settings);
    case QosKind::kEvent:
      return qos_event(settings);
  }
  return qos_event(settings);
}

QosProfile with_manual_liveliness(QosProfile p) {
  p.writer.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  p.reader.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  return p;
}

}  // namespace rdv::dds
