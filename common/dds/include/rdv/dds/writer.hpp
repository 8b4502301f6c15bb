#pragma once

// Typed DataWriter.

#include <chrono>
#include <cstddef>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "rdv/dds/detail/endpoint_support.hpp"
#include "rdv/dds/participant.hpp"
#include "rdv/dds/qos.hpp"
#include "rdv/dds/topics.hpp"

namespace rdv::dds {

struct WriterOptions {
  /// Empty: TopicTraits<T>::kName. A name in rdv's namespace: the participant's naming mode
  /// maps it to the DDS topic (wire_topic_name: "rt/" prepended for ROS 2 naming).
  std::string topic_name;
  /// Empty: qos_for(TopicTraits<T>::kQos, participant settings). Only `.writer` is used.
  std::optional<QosProfile> qos;
  /// Optional: a remote reader matched (true) or unmatched (false). DDS thread, must not block.
  std::function<void(const EndpointGuid& reader, bool matched)> on_matched = {};
};

/// Publishes samples of T on one topic. Create and destroy it from one thread; write() and
/// the queries are thread-safe. The Participant must outlive it. Neither copyable nor movable.
template <class T>
class Writer {
  static_assert(DdsMessage<T>, "T needs a rdv::dds::TopicTraits specialization");

 public:
  /// Throws DdsError if the topic or the DataWriter cannot be created.
  explicit Writer(Participant& participant, WriterOptions options = {})
      : participant_(participant),
        topic_name_(wire_topic_name(options.topic_name.empty() ? TopicTraits<T>::kName
                                                               : std::string_view(options.topic_name),
                                    participant.settings().naming)),
        on_matched_(std::move(options.on_matched)),
        listener_(*this) {
    const QosProfile qos =
        options.qos ? *options.qos : qos_for(TopicTraits<T>::kQos, participant.settings());
    auto& topic = participant.topic(topic_name_, type_support<T>(participant.settings().naming));
    writer_ = participant.publisher().create_datawriter(&topic, qos.writer, &listener_,
                                                        eprosima::fastdds::dds::StatusMask::all());
    if (writer_ == nullptr) {
      throw DdsError("cannot create DataWriter on topic \"" + topic_name_ +
                     "\"" + endpoint_refusal_hint(participant.settings()));
    }
    ++participant_.live_endpoints_;
  }

  ~Writer() {
    writer_->set_listener(nullptr);
    participant_.publisher().delete_datawriter(writer_);
    --participant_.live_endpoints_;
  }

  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  Writer(Writer&&) = delete;
  Writer& operator=(Writer&&) = delete;

  /// Publishes `sample`. False if Fast DDS refused it (e.g. a reliable history full of
  /// unacknowledged samples for longer than the max blocking time).
  bool write(const T& sample) {
    // Fast DDS takes void* but only reads the sample.
    return writer_->write(const_cast<T*>(&sample));
  }

  /// Readers currently matched.
  std::size_t matched_count() const { return matched_.get(); }

  /// Waits until at least `n` readers are matched; false on timeout. For tests and startup.
  bool wait_for_matched(std::size_t n, std::chrono::milliseconds timeout) const {
    return matched_.wait_at_least(n, timeout);
  }

  /// Waits until every matched reliable reader acknowledged everything written so far.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    const double s = std::chrono::duration<double>(timeout).count();
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(s)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  /// The DDS topic name (with the naming mode's prefix).
  const std::string& topic_name() const noexcept { return topic_name_; }
  eprosima::fastdds::dds::DataWriter& native() noexcept { return *writer_; }

 private:
  class Listener final : public eprosima::fastdds::dds::DataWriterListener {
   public:
    explicit Listener(Writer& owner) : owner_(owner) {}

    void on_publication_matched(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
      detail::guarded(owner_.topic_name_, "on_publication_matched",
                      [&] {
                        owner_.matched_.set(info.current_count);
                        if (owner_.on_matched_ && info.current_count_change != 0)
                          owner_.on_matched_(detail::guid_of(info.last_subscription_handle),
                                             info.current_count_change > 0);
                      });
    }
    void on_offered_deadline_missed(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::OfferedDeadlineMissedStatus&) override {
      detail::log_warning(owner_.topic_name_, "writer missed its offered deadline");
    }
    void on_offered_incompatible_qos(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& status) override {
      detail::log_warning(owner_.topic_name_, detail::incompatible_qos_message("a reader requested an incompatible QoS", status.last_policy_id,
                                                                               status.total_count));
    }
    void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                            const eprosima::fastdds::dds::LivelinessLostStatus&) override {
      detail::log_warning(owner_.topic_name_, "writer failed to assert its liveliness");
    }

   private:
    Writer& owner_;
  };

  Participant& participant_;
  std::string topic_name_;
  std::function<void(const EndpointGuid&, bool)> on_matched_;
  detail::MatchCounter matched_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace rdv::dds
