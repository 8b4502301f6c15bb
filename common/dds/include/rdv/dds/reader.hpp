#pragma once

// Typed DataReader with callbacks.
//
// THREADING: every callback (samples, liveliness, deadline) runs on a Fast DDS thread
// (the transport receive thread or the timed-event thread). Callbacks must return quickly
// and must not block: post the work elsewhere (e.g. boost::asio::post onto the process's
// io_context) and return. Do not destroy the Reader, its Participant, or call blocking DDS
// operations from inside a callback. Anything a callback throws is caught and logged with
// spdlog; no exception ever reaches Fast DDS.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "rdv/dds/detail/endpoint_support.hpp"
#include "rdv/dds/participant.hpp"
#include "rdv/dds/qos.hpp"
#include "rdv/dds/topics.hpp"

namespace rdv::dds {

/// A change in how many matched writers of a reader's topic are alive, caused by `writer`.
struct LivelinessChange {
  EndpointGuid writer{};             ///< the writer whose liveliness changed
  std::int32_t alive_count = 0;      ///< writers alive now
  std::int32_t not_alive_count = 0;  ///< matched writers silent for longer than their lease
  std::int32_t alive_count_change = 0;
  std::int32_t not_alive_count_change = 0;
  /// A writer stopped being alive: its lease expired (crash, lost link) or it left.
  bool writer_lost() const noexcept { return alive_count_change < 0; }
};

struct ReaderOptions {
  /// Empty: TopicTraits<T>::kName. A name in rdv's namespace: the participant's naming mode
  /// maps it to the DDS topic (wire_topic_name: "rt/" prepended for ROS 2 naming).
  std::string topic_name;
  /// Empty: qos_for(TopicTraits<T>::kQos, participant settings). Only `.reader` is used.
  std::optional<QosProfile> qos;
  /// Optional: writers becoming alive / lost. DDS thread, must not block.
  std::function<void(const LivelinessChange&)> on_liveliness;
  /// Optional: a remote writer matched (true) or unmatched (false). DDS thread, must not block.
  std::function<void(const EndpointGuid& writer, bool matched)> on_matched;
  /// Optional: an instance was not updated within the requested deadline; the argument is
  /// the total number of missed deadlines so far. DDS thread, must not block.
  std::function<void(std::int32_t total_count)> on_deadline_missed;
};

/// Subscribes to one topic of T and hands each valid sample to a callback (see THREADING
/// above). The Participant must outlive it. Neither copyable nor movable.
template <class T>
class Reader {
  static_assert(DdsMessage<T>, "T needs a rdv::dds::TopicTraits specialization");

 public:
  using SampleCallback = std::function<void(const T&)>;
  /// The same with the GUID of the writer that sent the sample (who sent it).
  using SampleFromCallback = std::function<void(const T&, const EndpointGuid& writer)>;

  /// Throws DdsError if `on_sample` is empty or the topic/DataReader cannot be created.
  /// Samples may arrive before the constructor returns (e.g. latched data).
  Reader(Participant& participant, SampleCallback on_sample, ReaderOptions options = {})
      : Reader(participant,
               on_sample ? SampleFromCallback([f = std::move(on_sample)](const T& m, const EndpointGuid&) { f(m); })
                         : SampleFromCallback(),
               std::move(options)) {}

  /// As above, with the writer of each sample.
  Reader(Participant& participant, SampleFromCallback on_sample, ReaderOptions options = {})
      : participant_(participant),
        topic_name_(wire_topic_name(options.topic_name.empty() ? TopicTraits<T>::kName
                                                               : std::string_view(options.topic_name),
                                    participant.settings().naming)),
        on_sample_(std::move(on_sample)),
        on_liveliness_(std::move(options.on_liveliness)),
        on_deadline_missed_(std::move(options.on_deadline_missed)),
        on_matched_(std::move(options.on_matched)),
        listener_(*this) {
    if (!on_sample_) throw DdsError("Reader on topic \"" + topic_name_ + "\": no sample callback");
    const QosProfile qos =
        options.qos ? *options.qos : qos_for(TopicTraits<T>::kQos, participant.settings());
    auto& topic = participant.topic(topic_name_, type_support<T>(participant.settings().naming));
    reader_ = participant.subscriber().create_datareader(&topic, qos.reader, &listener_,
                                                         eprosima::fastdds::dds::StatusMask::all());
    if (reader_ == nullptr) {
      throw DdsError("cannot create DataReader on topic \"" + topic_name_ +
                     "\"" + endpoint_refusal_hint(participant.settings()));
    }
    ++participant_.live_endpoints_;
  }

  ~Reader() {
    reader_->set_listener(nullptr);
    participant_.subscriber().delete_datareader(reader_);
    --participant_.live_endpoints_;
  }

  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  Reader(Reader&&) = delete;
  Reader& operator=(Reader&&) = delete;

  /// Writers currently matched.
  std::size_t matched_count() const { return matched_.get(); }

  /// Waits until at least `n` writers are matched; false on timeout. For tests and startup.
  bool wait_for_matched(std::size_t n, std::chrono::milliseconds timeout) const {
    return matched_.wait_at_least(n, timeout);
  }

  /// Matched writers currently alive (liveliness).
  std::int32_t alive_writers() const noexcept { return alive_.load(); }

  /// The DDS topic name (with the naming mode's prefix).
  const std::string& topic_name() const noexcept { return topic_name_; }
  eprosima::fastdds::dds::DataReader& native() noexcept { return *reader_; }

 private:
  class Listener final : public eprosima::fastdds::dds::DataReaderListener {
   public:
    explicit Listener(Reader& owner) : owner_(owner) {}

    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      detail::guarded(owner_.topic_name_, "on_data_available", [&] {
        T sample;
        eprosima::fastdds::dds::SampleInfo info;
        while (reader->take_next_sample(&sample, &info) ==
               eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;  // dispose / unregister notifications
          // One failing sample must not stop the others from being delivered.
          detail::guarded(owner_.topic_name_, "sample callback",
                          [&] { owner_.on_sample_(sample, writer_of(info)); });
        }
      });
    }

    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override {
      detail::guarded(owner_.topic_name_, "on_subscription_matched",
                      [&] {
                        owner_.matched_.set(info.current_count);
                        if (owner_.on_matched_ && info.current_count_change != 0)
                          owner_.on_matched_(detail::guid_of(info.last_publication_handle),
                                             info.current_count_change > 0);
                      });
    }

    void on_liveliness_changed(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
      detail::guarded(owner_.topic_name_, "liveliness callback", [&] {
        owner_.alive_.store(status.alive_count);
        if (owner_.on_liveliness_) {
          owner_.on_liveliness_(LivelinessChange{detail::guid_of(status.last_publication_handle),
                                                 status.alive_count, status.not_alive_count,
                                                 status.alive_count_change,
                                                 status.not_alive_count_change});
        }
      });
    }

    void on_requested_deadline_missed(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override {
      detail::guarded(owner_.topic_name_, "deadline callback", [&] {
        if (owner_.on_deadline_missed_) owner_.on_deadline_missed_(status.total_count);
      });
    }

    void on_requested_incompatible_qos(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& status) override {
      detail::log_warning(owner_.topic_name_, detail::incompatible_qos_message("a writer offers an incompatible QoS", status.last_policy_id,
                                                                               status.total_count));
    }

    void on_sample_rejected(eprosima::fastdds::dds::DataReader*,
                            const eprosima::fastrtps::SampleRejectedStatus&) override {
      detail::log_warning(owner_.topic_name_, "sample rejected (reader resource limits)");
    }

   private:
    Reader& owner_;
  };

  Participant& participant_;
  std::string topic_name_;
  static EndpointGuid writer_of(const eprosima::fastdds::dds::SampleInfo& info) {
    EndpointGuid g{};
    const auto& guid = info.sample_identity.writer_guid();
    for (std::size_t i = 0; i < 12; ++i) g[i] = guid.guidPrefix.value[i];
    for (std::size_t i = 0; i < 4; ++i) g[12 + i] = guid.entityId.value[i];
    return g;
  }

  SampleFromCallback on_sample_;
  std::function<void(const LivelinessChange&)> on_liveliness_;
  std::function<void(std::int32_t)> on_deadline_missed_;
  std::function<void(const EndpointGuid&, bool)> on_matched_;
  detail::MatchCounter matched_;
  std::atomic<std::int32_t> alive_{0};
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace rdv::dds
