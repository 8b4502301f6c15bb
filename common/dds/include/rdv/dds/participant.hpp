#pragma once

// RAII DomainParticipant with one Publisher and one Subscriber, created in the order of
// eProsima's examples (participant -> type -> topic -> publisher/subscriber -> endpoints)
// and torn down with delete_contained_entities().

#include <array>
#include <atomic>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "rdv/dds/security.hpp"
#include "rdv/dds/settings.hpp"

namespace rdv::dds {

template <class T>
class Writer;
template <class T>
class Reader;

/// A remote DDS endpoint (writer or reader) by its GUID; the first 12 bytes are its
/// participant's GUID prefix.
using EndpointGuid = std::array<std::uint8_t, 16>;
using ParticipantPrefix = std::array<std::uint8_t, 12>;
inline ParticipantPrefix participant_of(const EndpointGuid& g) {
  ParticipantPrefix p{};
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = g[i];
  return p;
}

/// The participants discovered on the domain, by GUID prefix -> participant name (names are
/// how a team's members identify each other: member_name()). Filled from Fast DDS's discovery
/// thread, read from any thread.
class ParticipantDirectory {
 public:
  void discovered(const ParticipantPrefix& prefix, std::string name);
  void removed(const ParticipantPrefix& prefix);
  /// The name of a discovered participant; nullopt if unknown (not discovered, or gone).
  std::optional<std::string> name_of(const ParticipantPrefix& prefix) const;

 private:
  mutable std::mutex mutex_;
  std::map<ParticipantPrefix, std::string> names_;
};

/// The participant name of one member of a team: "<member id>@<team id>" (e.g. "uav1@team1",
/// "planner@team1"). Every rdv process names its participant so; peers are judged by it.
std::string member_name(const std::string& team_id, const std::string& member_id);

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

  /// Discovered participants (names by GUID prefix), this one included.
  const ParticipantDirectory& directory() const noexcept { return directory_; }

  /// With DDS-Security: the role ("planner", "uav", "ugv", "view") whose certificate of the
  /// credentials folder the participant of `prefix` authenticated with (its GUID prefix comes
  /// from the certificate's subject: IdentityKey); empty if none of them (or without security).
  std::string certified_role(const ParticipantPrefix& prefix) const;
  bool secure() const noexcept { return !settings_.security_dir.empty(); }

  eprosima::fastdds::dds::DomainParticipant& native() noexcept { return *participant_; }
  eprosima::fastdds::dds::Publisher& publisher() noexcept { return *publisher_; }
  eprosima::fastdds::dds::Subscriber& subscriber() noexcept { return *subscriber_; }

 private:
  template <class T>
  friend class Writer;
  template <class T>
  friend class Reader;

  class DiscoveryListener final : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    explicit DiscoveryListener(ParticipantDirectory& d) : directory_(d) {}
    void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                  eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

   private:
    ParticipantDirectory& directory_;
  };

  DdsSettings settings_;
  std::map<std::string, IdentityKey> role_keys_;  ///< with security: the roles' certificates
  ParticipantDirectory directory_;
  DiscoveryListener discovery_listener_{directory_};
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
