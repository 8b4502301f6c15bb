#include "rdv/dds/node_support.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <utility>

#include "rdv/common/durable_file.hpp"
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

std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::chrono::steady_clock::time_point steady_from_unix_ns(std::int64_t unix_ns) {
  return std::chrono::steady_clock::now() - std::chrono::nanoseconds(unix_now_ns() - unix_ns);
}

Checkpoint::Checkpoint(const std::filesystem::path& state_dir, const std::string& participant_name)
    : file_(state_dir / (participant_name + ".checkpoint.json")) {
  std::filesystem::create_directories(state_dir);
}

std::optional<nlohmann::json> Checkpoint::load() const {
  const auto text = common::read_file_if_exists(file_);
  if (!text) return std::nullopt;
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("corrupt checkpoint " + file_.string() + ": " + e.what());
  }
}

void Checkpoint::save(const nlohmann::json& state) { common::write_file_atomically(file_, state.dump()); }

void Checkpoint::remove() {
  std::error_code ec;
  std::filesystem::remove(file_, ec);
}

bool supersedes(const msg::MissionAnnouncement& a, const std::optional<msg::MissionAnnouncement>& b) {
  if (!b) return true;
  if (a.incarnation() != b->incarnation()) return a.incarnation() > b->incarnation();
  return a.seq() > b->seq();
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
