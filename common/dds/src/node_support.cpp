#include "rdv/dds/node_support.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <iostream>
#include <memory>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::dds {

namespace asio = boost::asio;

std::chrono::steady_clock::duration steady_duration(double seconds) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
}

void run_after(asio::steady_timer& timer, std::chrono::steady_clock::duration delay, std::function<void()> fn) {
  timer.expires_after(delay);
  timer.async_wait([fn = std::move(fn)](const boost::system::error_code& ec) {
    if (!ec) fn();
  });
}

void SimTimePacer::at_sim_time(double t_s, std::function<void()> fn) {
  if (scale_ <= 0.0) {
    asio::post(io_, std::move(fn));
    return;
  }
  auto timer = std::make_shared<asio::steady_timer>(io_);
  timer->expires_at(origin_ + steady_duration(t_s / scale_));
  timer->async_wait([timer, fn = std::move(fn)](const boost::system::error_code& ec) {
    if (!ec) fn();
  });
}

LivelinessHeartbeat::LivelinessHeartbeat(asio::io_context& io, eprosima::fastdds::dds::DataWriter& writer,
                                         double lease_s)
    : timer_(io), writer_(writer), period_(steady_duration(lease_s / 4.0)) {}

void LivelinessHeartbeat::start() {
  running_ = true;
  beat();
}

void LivelinessHeartbeat::stop() {
  running_ = false;
  timer_.cancel();
}

void LivelinessHeartbeat::beat() {
  if (!running_) return;
  writer_.assert_liveliness();
  run_after(timer_, period_, [this] { beat(); });
}

AgentLoop::AgentLoop(asio::io_context& io, std::string tag, bool quiet)
    : io_(io), tag_(std::move(tag)), quiet_(quiet), wait_timer_(io) {}

void AgentLoop::progress(const std::string& line) const {
  if (quiet_) return;
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

void AgentLoop::keep_alive(eprosima::fastdds::dds::DataWriter& writer, double lease_s) {
  heartbeat_ = std::make_unique<LivelinessHeartbeat>(io_, writer, lease_s);
}

std::function<void(const LivelinessChange&)> AgentLoop::planner_watch(std::function<bool()> mission_known,
                                                                      std::function<void()> stop_mission) {
  return [this, mission_known = std::move(mission_known),
          stop_mission = std::move(stop_mission)](const LivelinessChange& c) {
    if (!c.writer_lost()) return;
    asio::post(io_, [this, mission_known, stop_mission] {
      if (!mission_known() || over_) return;
      spdlog::error("{}: the planner's liveliness lease expired (planner_lost)", tag_);
      progress("[" + tag_ + "] planner lost: stopping");
      if (stop_mission) stop_mission();
      quit(kExitPlannerLost);
    });
  };
}

int AgentLoop::run(double planner_wait_s, std::function<bool()> mission_known) {
  if (planner_wait_s > 0.0) {
    run_after(wait_timer_, steady_duration(planner_wait_s),
              [this, planner_wait_s, mission_known = std::move(mission_known)] {
                if (mission_known()) return;
                spdlog::error("{}: no mission announced within {} s", tag_, planner_wait_s);
                quit(kExitPlannerLost);
              });
  }
  if (heartbeat_ && !over_) heartbeat_->start();
  io_.run();
  return exit_code_;
}

void AgentLoop::quit(int code) {
  exit_code_ = code;
  over_ = true;
  wait_timer_.cancel();
  if (heartbeat_) heartbeat_->stop();
  if (on_quit_) on_quit_();
  io_.stop();
}

StopOnSignal::StopOnSignal(asio::io_context& io) : signals_(io, SIGINT, SIGTERM) {
  signals_.async_wait([this, &io](const boost::system::error_code& ec, int) {
    if (ec) return;
    signalled_ = true;
    io.stop();
  });
}

int guarded_main(std::string_view program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const rdv::Error& e) {
    std::cerr << program << ": error: " << e.what() << '\n';
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << '\n';
    return kExitError;
  }
}

}  // namespace rdv::dds
