#pragma once

// The in-process transport of a mission: a synchronous publish/subscribe bus and an
// event-driven clock. The processes exchange the same messages over Fast DDS and run the
// same cores on a Boost.Asio io_context; here one thread does both, deterministically.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "rdv/uav/vehicle_interface.hpp"
#include "rdv/ugv/ugv_executor.hpp"

namespace rdv::mission {

/// Publish/subscribe over the message types `Ms...`. publish() only queues; drain() delivers
/// the queued messages in publication order, each to every subscriber of its type in
/// subscription order, and each handler runs to completion before the next delivery (as a
/// node's io_context handles one sample at a time), so handlers may publish.
template <class... Ms>
class SyncBus {
 public:
  template <class M>
  void subscribe(std::function<void(const M&)> handler) {
    std::get<Handlers<M>>(handlers_).push_back(std::move(handler));
  }

  template <class M>
  void publish(M message) {
    queue_.emplace_back(std::in_place_type<M>, std::move(message));
  }

  /// Delivers until the queue is empty.
  void drain() {
    while (head_ < queue_.size()) {
      std::variant<Ms...> m = std::move(queue_[head_++]);  // handlers may publish (and grow the queue)
      std::visit([this](const auto& msg) { deliver(msg); }, m);
    }
    queue_.clear();
    head_ = 0;
  }

  bool idle() const { return head_ >= queue_.size(); }

  /// Drops what is queued (the subscriptions stay), for the next mission.
  void restart() {
    queue_.clear();
    head_ = 0;
  }

 private:
  template <class M>
  using Handlers = std::vector<std::function<void(const M&)>>;

  template <class M>
  void deliver(const M& m) {
    for (const auto& h : std::get<Handlers<M>>(handlers_)) h(m);
  }

  std::tuple<Handlers<Ms>...> handlers_;
  std::vector<std::variant<Ms...>> queue_;
  std::size_t head_ = 0;
};

/// The event-driven clock: callbacks run in sim-time order, ties in the order they were
/// scheduled; sim time jumps from one event to the next (no wall-clock pacing). Serves both
/// vehicle cores' Scheduler interfaces.
class EventScheduler final : public uav::Scheduler, public ugv::Scheduler {
 public:
  void at_sim_time(double t_s, std::function<void()> fn) override {
    heap_.push_back({t_s, seq_++, std::move(fn)});
    std::push_heap(heap_.begin(), heap_.end(), Later{});
  }

  /// Runs the earliest callback; false when none is left.
  bool run_next() {
    if (heap_.empty()) return false;
    std::pop_heap(heap_.begin(), heap_.end(), Later{});
    Item item = std::move(heap_.back());
    heap_.pop_back();
    now_ = item.t_s;
    item.fn();
    return true;
  }

  double now() const { return now_; }
  bool empty() const { return heap_.empty(); }

  /// Drops every callback not run yet and goes back to time 0, for the next mission.
  void restart() {
    heap_.clear();
    seq_ = 0;
    now_ = 0.0;
  }

 private:
  struct Item {
    double t_s;
    std::uint64_t seq;
    std::function<void()> fn;
  };
  struct Later {
    bool operator()(const Item& a, const Item& b) const { return a.t_s != b.t_s ? a.t_s > b.t_s : a.seq > b.seq; }
  };
  std::vector<Item> heap_;  ///< a min-heap on (t_s, seq)
  std::uint64_t seq_ = 0;
  double now_ = 0.0;
};

}  // namespace rdv::mission
