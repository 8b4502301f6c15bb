#pragma once

// What the node processes (rdv_planner, rdv_uav_agent, rdv_ugv_agent) share around their one
// Boost.Asio io_context besides the lifecycle (rdv/dds/lifecycle.hpp): exit statuses, sim-time
// pacing for the vehicle cores' schedulers, the vehicle checkpoint file, signals and the guard
// of main. Library rdv::dds_node; only node/ folders use it
// (docs/distributed.md).
// Every member function is called on the io_context's thread, except where noted.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <memory>
#include <string>
#include <string_view>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include <nlohmann/json.hpp>

#include "rdv/common/journal.hpp"

namespace rdv::dds {

/// Exit statuses of the agents: the mission ended by the planner, an error, the planner lost
/// (or never announced a mission within --planner-wait), SIGINT / SIGTERM.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitPlannerLost = 3;
inline constexpr int kExitSignal = 130;

/// `seconds` as a steady_clock duration (for timers; truncated toward zero).
std::chrono::steady_clock::duration steady_duration(double seconds);

/// Runs `fn` on the io_context after `delay`, unless `timer` is cancelled or re-armed first.
void run_after(boost::asio::steady_timer& timer, std::chrono::steady_clock::duration delay, std::function<void()> fn);

/// Paces sim time on an io_context: time scale 0 posts at once (event-driven, in order),
/// x > 0 fires at wall time origin + t / x.
class SimTimePacer {
 public:
  SimTimePacer(boost::asio::io_context& io, double time_scale) : io_(io), scale_(time_scale) {}
  void set_origin(std::chrono::steady_clock::time_point t0) { origin_ = t0; }
  void at_sim_time(double t_s, std::function<void()> fn);

 private:
  boost::asio::io_context& io_;
  double scale_;
  std::chrono::steady_clock::time_point origin_ = std::chrono::steady_clock::now();
};

/// A vehicle core's Scheduler interface (`virtual void at_sim_time(double, std::function<void()>)`)
/// implemented by a SimTimePacer, e.g. PacedScheduler<uav::Scheduler>.
template <class SchedulerInterface>
class PacedScheduler final : public SchedulerInterface {
 public:
  PacedScheduler(boost::asio::io_context& io, double time_scale) : pacer_(io, time_scale) {}
  void set_origin(std::chrono::steady_clock::time_point t0) { pacer_.set_origin(t0); }
  void at_sim_time(double t_s, std::function<void()> fn) override { pacer_.at_sim_time(t_s, std::move(fn)); }

 private:
  SimTimePacer pacer_;
};

/// Wall-clock time now as nanoseconds since the Unix epoch (survives a process restart,
/// unlike steady_clock): the sim-time origin of a paced mission is stored so.
std::int64_t unix_now_ns();
/// The steady_clock instant of the wall-clock instant `unix_ns` (for a restored origin).
std::chrono::steady_clock::time_point steady_from_unix_ns(std::int64_t unix_ns);

/// The durable state of a vehicle agent (docs/distributed.md, "What is on disk when"): one JSON
/// object, kept as a journal in `<state dir>/<participant name>.checkpoint.jsonl`. The first
/// record holds the whole state (`{"state": {...}}`); each save() appends only what changed
/// (`{"set": {key: value}, "push": {key: [elements appended to an array]}}`), one write of one
/// line, no fsync on the caller's thread (common::Journal: a kill keeps every saved state, the
/// background group commit bounds what a machine crash loses). load() folds the records back
/// into the object the last save() was given.
class Checkpoint {
 public:
  Checkpoint(const std::filesystem::path& state_dir, const std::string& participant_name);
  ~Checkpoint();
  /// The saved state, nullopt when there is none. Throws InputError on a corrupt file.
  std::optional<nlohmann::json> load();
  /// Saves `state`: appends its difference from the last saved (or loaded) state, or starts a
  /// new journal when it belongs to another mission (`mission_id`). Nothing is written when
  /// nothing changed. Throws StorageError when it cannot be written.
  void save(const nlohmann::json& state);
  /// The mission is over: the checkpoint is removed.
  void remove();
  const std::filesystem::path& file() const { return file_; }
  /// The state the file holds now (the last saved or loaded).
  const std::optional<nlohmann::json>& saved() const { return saved_; }

 private:
  std::filesystem::path file_;
  std::optional<nlohmann::json> saved_;          ///< the state the file holds now
  std::unique_ptr<common::Journal> journal_;     ///< open once the first save() wrote
};

/// Stops `io` on SIGINT or SIGTERM. exit_code(rc): kExitSignal after a signal, else rc.
class StopOnSignal {
 public:
  explicit StopOnSignal(boost::asio::io_context& io);
  int exit_code(int rc) const { return signalled_ ? kExitSignal : rc; }

 private:
  boost::asio::signal_set signals_;
  bool signalled_ = false;
};

/// The body of a process's main after argument parsing: returns what `body` returns; an
/// exception that escapes it prints "<program>: error: ..." (rdv::Error) or "<program>:
/// internal error: ..." on stderr and returns kExitError.
int guarded_main(std::string_view program, const std::function<int()>& body);

}  // namespace rdv::dds
