#include "rdv/dds/node_support.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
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

std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::chrono::steady_clock::time_point steady_from_unix_ns(std::int64_t unix_ns) {
  return std::chrono::steady_clock::now() - std::chrono::nanoseconds(unix_now_ns() - unix_ns);
}

Checkpoint::Checkpoint(const std::filesystem::path& state_dir, const std::string& participant_name)
    : file_(state_dir / (participant_name + ".checkpoint.jsonl")) {
  std::error_code ec;
  std::filesystem::create_directories(state_dir, ec);
  if (ec) throw StorageError("cannot create the state folder " + state_dir.string() + ": " + ec.message());
}

Checkpoint::~Checkpoint() = default;

namespace {

/// Applies one checkpoint record to `state`.
void fold(nlohmann::json& state, const nlohmann::json& record) {
  if (record.contains("state")) {
    state = record.at("state");
    return;
  }
  if (!state.is_object()) throw std::invalid_argument("a change before the first state record");
  if (record.contains("set"))
    for (const auto& [key, value] : record.at("set").items()) state[key] = value;
  if (record.contains("push"))
    for (const auto& [key, elements] : record.at("push").items())
      for (const auto& e : elements) state.at(key).push_back(e);
}

}  // namespace

std::optional<nlohmann::json> Checkpoint::load() {
  std::optional<common::JournalContent> content;
  try {
    content = common::read_journal(file_);
  } catch (const InputError& e) {
    throw InputError(std::string("corrupt checkpoint ") + e.what());
  }
  if (!content || content->records.empty()) return std::nullopt;
  nlohmann::json state;
  try {
    for (const auto& r : content->records) fold(state, r);
  } catch (const std::exception& e) {
    throw InputError("corrupt checkpoint " + file_.string() + ": " + e.what());
  }
  saved_ = state;
  return state;
}

void Checkpoint::save(const nlohmann::json& state) {
  const bool same_mission = saved_ && saved_->is_object() && state.is_object() &&
                            saved_->value("mission_id", nlohmann::json()) == state.value("mission_id", nlohmann::json());
  if (!same_mission) {
    journal_.reset();
    journal_ = std::make_unique<common::Journal>(file_, common::Journal::Mode::kTruncate);
    journal_->append(nlohmann::json{{"state", state}});
    saved_ = state;
    return;
  }
  nlohmann::json set = nlohmann::json::object();
  nlohmann::json push = nlohmann::json::object();
  for (const auto& [key, value] : state.items()) {
    const auto old = saved_->find(key);
    if (old != saved_->end() && *old == value) continue;
    // An array that grew at its end (a journal of commands or orders): only the new elements.
    if (old != saved_->end() && old->is_array() && value.is_array() && value.size() > old->size() &&
        std::equal(old->begin(), old->end(), value.begin())) {
      push[key] = nlohmann::json(value.begin() + static_cast<std::ptrdiff_t>(old->size()), value.end());
      continue;
    }
    set[key] = value;
  }
  for (const auto& [key, value] : saved_->items())
    if (!state.contains(key)) set[key] = nullptr;  // (the nodes always save the same keys)
  if (set.empty() && push.empty()) return;
  nlohmann::json record = nlohmann::json::object();
  if (!set.empty()) record["set"] = std::move(set);
  if (!push.empty()) record["push"] = std::move(push);
  if (!journal_) journal_ = std::make_unique<common::Journal>(file_, common::Journal::Mode::kAppend);
  journal_->append(record);
  saved_ = state;
}

void Checkpoint::remove() {
  journal_.reset();
  saved_.reset();
  std::error_code ec;
  std::filesystem::remove(file_, ec);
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
