#pragma once

// A TimeSource for tests (rdv/dds/lifecycle.hpp): a clock that moves only when the test's io_context
// has nothing left to run now, straight to the next alarm. A Lifecycle on it runs its whole
// course (60 s of peer wait, 30 s of recovery timeout, ...) in microseconds, every handler in a
// deterministic order, and every instant is exact: the tests compare durations with ==.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "rdv/dds/lifecycle.hpp"

namespace rdv::test {

class ManualTime final : public dds::TimeSource {
 public:
  /// What exit_within() was asked: the process would end with `code` at `at` after the start.
  struct Exit {
    Clock::duration at;
    int code;
    bool operator==(const Exit&) const = default;
  };

  explicit ManualTime(boost::asio::io_context& io) : io_(io) {}
  ~ManualTime() override = default;

  Clock::time_point now() const override { return now_; }

  std::unique_ptr<Alarm> alarm() override { return std::make_unique<ManualAlarm>(*this); }

  /// Runs what is ready, then moves the clock to the earliest alarm and fires it, until the
  /// io_context is stopped. Throws when nothing is left to happen or the clock passes an hour
  /// (a test whose node never ends fails instead of hanging).
  void run() override {
    const auto guard = boost::asio::make_work_guard(io_);
    for (;;) {
      io_.poll();
      if (io_.stopped()) return;
      if (pending_.empty()) throw std::logic_error("ManualTime: nothing left to happen");
      auto it = pending_.begin();
      if (it->first.first > start_ + std::chrono::hours(1)) throw std::logic_error("ManualTime: past an hour");
      now_ = std::max(now_, it->first.first);
      auto fn = std::move(it->second.fn);
      if (it->second.owner) it->second.owner->entry_.reset();
      pending_.erase(it);
      fn();
    }
  }

  void exit_within(Clock::duration bound, int code) override { exits.push_back({now_ + bound - start_, code}); }

  /// Runs `fn` (the test's script) on the io_context's thread at `t` after the start.
  void at(Clock::duration t, std::function<void()> fn) { add(start_ + t, std::move(fn), nullptr); }
  /// The process does not run for `d` (SIGSTOP, a blocking call): the clock jumps, and what fell
  /// due meanwhile fires late, in order.
  void freeze(Clock::duration d) { now_ += d; }
  /// The time since the start.
  Clock::duration elapsed() const { return now_ - start_; }

  std::vector<Exit> exits;

 private:
  using Key = std::pair<Clock::time_point, std::uint64_t>;  ///< due, then the order set
  class ManualAlarm;
  struct Entry {
    std::function<void()> fn;
    ManualAlarm* owner;  ///< the alarm it was set by (none: the test's script)
  };

  class ManualAlarm final : public Alarm {
   public:
    explicit ManualAlarm(ManualTime& t) : time_(t) {}
    ~ManualAlarm() override { cancel(); }
    void set(Clock::duration delay, std::function<void()> fn) override {
      cancel();
      entry_ = time_.add(time_.now_ + delay, std::move(fn), this);
    }
    void cancel() override {
      if (entry_) time_.pending_.erase(*entry_);
      entry_.reset();
    }
    std::optional<Key> entry_;

   private:
    ManualTime& time_;
  };

  Key add(Clock::time_point due, std::function<void()> fn, ManualAlarm* owner) {
    const Key key{due, next_++};
    pending_.emplace(key, Entry{std::move(fn), owner});
    return key;
  }

  boost::asio::io_context& io_;
  const Clock::time_point start_{std::chrono::hours(24)};  ///< any instant: nothing here reads the real clock
  Clock::time_point now_ = start_;
  std::uint64_t next_ = 0;
  std::map<Key, Entry> pending_;
};

}  // namespace rdv::test
