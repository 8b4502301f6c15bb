#pragma once

// RAII DomainParticipant with one Publisher and one Subscriber, created in the order of
// eProsima's examples (participant -> type -> topic -> publisher/subscriber -> endpoints)
// and torn down with delete_contained_entities().

#include <atomic>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <string>

#include "rdv/dds/settings.hpp"

namespace rdv::dds {

template <class T>
class Writer;
template <class T>
class Reader;

/// Owns a DomainParticipant and everything created in it. Every Writer/Reader made from a
/// Participant must be destroyed before it (declare the Participant first). Thread-safe:
/// topic() may be called from several threads. Neither copyable nor movable.
class Participant {
 public:
  /// Creates the participant with the transport of `settings`. Throws DdsError if the
  /// settings are invalid or Fast DDS refuses to create it.
  explicit Participant(DdsSettings settings);
  ~Participant();

  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  Participant(Participant&&) = delete;
  Participant& operator=(Participant&&) = delete;

  const DdsSettings& settings() const noexcept { return settings_; }

  /// The topic `name` of `type`: registers the type and creates the topic on first use,
  /// returns the same topic afterwards. Throws DdsError if `name` exists with another type.
  eprosima::fastdds::dds::Topic& topic(const std::string& name,
                                       eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::DomainParticipant& native() noexcept { return *participant_; }
  eprosima::fastdds::dds::Publisher& publisher() noexcept { return *publisher_; }
  eprosima::fastdds::dds::Subscriber& subscriber() noexcept { return *subscriber_; }

 private:
  template <class T>
  friend class Writer;
  template <class T>
  friend class Reader;

  DdsSettings settings_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex topics_mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::atomic<int> live_endpoints_{0};  // Writers/Readers alive; must be 0 at destruction
};

/// Process-wide Fast DDS switch: with `enabled` false, endpoints of one process talk through
/// the transport instead of direct intra-process delivery (tests use this to exercise UDP).
/// Call before creating the first participant.
void set_intraprocess_delivery(bool enabled);

}  // namespace rdv::dds
