#pragma once

// What the agent processes (rdv_uav_agent, rdv_ugv_agent) share around their one Boost.Asio
// io_context: sim-time pacing for the vehicle cores' schedulers, the MANUAL_BY_TOPIC
// liveliness heartbeat, the run loop (planner wait, planner lost, quit, exit status) and the
// guard of main. Library rdv::dds_node; only node/ folders use it (docs/distributed.md).
// Every member function is called on the io_context's thread, except where noted.

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include "rdv/dds/reader.hpp"

namespace eprosima::fastdds::dds {
class DataWriter;
}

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

/// Asserts a MANUAL_BY_TOPIC writer's liveliness (see with_manual_liveliness) now and then
/// every lease / 4 until stop(). The writer must outlive the heartbeat.
class LivelinessHeartbeat {
 public:
  LivelinessHeartbeat(boost::asio::io_context& io, eprosima::fastdds::dds::DataWriter& writer, double lease_s);
  LivelinessHeartbeat(const LivelinessHeartbeat&) = delete;
  LivelinessHeartbeat& operator=(const LivelinessHeartbeat&) = delete;

  void start();
  void stop();

 private:
  void beat();

  boost::asio::steady_timer timer_;
  eprosima::fastdds::dds::DataWriter& writer_;
  std::chrono::steady_clock::duration period_;
  bool running_ = false;
};

/// The run loop of an agent process: runs the io_context with the liveliness heartbeat of
/// its watched writer until quit(), gives up when no mission is announced in time, quits when
/// the planner's announcement writer is lost, and returns the exit status.
class AgentLoop {
 public:
  /// `tag` names the process in logs and progress lines ("uav": "uav: ...", "[uav] ...").
  AgentLoop(boost::asio::io_context& io, std::string tag, bool quiet);
  AgentLoop(const AgentLoop&) = delete;
  AgentLoop& operator=(const AgentLoop&) = delete;

  /// Prints `line` on stdout and flushes, unless quiet.
  void progress(const std::string& line) const;

  /// The writer whose liveliness the heartbeat asserts from run() until quit().
  void keep_alive(eprosima::fastdds::dds::DataWriter& writer, double lease_s);

  /// Runs on quit(), before the loop stops: cancel the node's timers, flush its writers.
  void on_quit(std::function<void()> fn) { on_quit_ = std::move(fn); }

  /// Liveliness callback for the reader of the planner's announcements (DDS thread; posts
  /// onto the io_context). When the planner's writer is lost while a mission is known and not
  /// over: logs planner_lost, calls `stop_mission` (if any) and quits with kExitPlannerLost.
  std::function<void(const LivelinessChange&)> planner_watch(std::function<bool()> mission_known,
                                                             std::function<void()> stop_mission = {});

  /// Runs the io_context until quit() (or a signal stops it); returns the exit status given
  /// to quit(), kExitOk if none. With planner_wait_s > 0, quits with kExitPlannerLost when
  /// `mission_known()` is still false after that long.
  int run(double planner_wait_s, std::function<bool()> mission_known);

  /// Ends the run with exit status `code`: heartbeat and planner wait stopped, the on_quit
  /// hook run, the io_context stopped (run() returns once the current handler has finished).
  void quit(int code);

  /// quit() was called: nothing more is published.
  bool over() const { return over_; }

 private:
  boost::asio::io_context& io_;
  std::string tag_;
  bool quiet_;
  boost::asio::steady_timer wait_timer_;
  std::unique_ptr<LivelinessHeartbeat> heartbeat_;
  std::function<void()> on_quit_;
  bool over_ = false;
  int exit_code_ = kExitOk;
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
