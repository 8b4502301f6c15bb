#include "rdv/common/progress.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace rdv::common {

namespace {

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A count as people read it: 1234, 12.3k, 4.56M.
std::string format_count(double x) {
  char buf[32];
  if (x >= 1e9) std::snprintf(buf, sizeof buf, "%.3gG", x / 1e9);
  else if (x >= 1e6) std::snprintf(buf, sizeof buf, "%.3gM", x / 1e6);
  else if (x >= 1e5) std::snprintf(buf, sizeof buf, "%.0fk", std::floor(x / 1e3));
  else std::snprintf(buf, sizeof buf, "%.0f", std::floor(x));
  return buf;
}

constexpr int kBarWidth = 24;

}  // namespace

double eta_seconds(double elapsed_s, double done, double total) {
  if (!(total > 0.0) || !(done > 0.0) || !(elapsed_s >= 0.0)) return -1.0;
  if (done >= total) return 0.0;
  return elapsed_s * (total - done) / done;
}

double eta_at_rate(double window_s, double window_done, double done, double total) {
  if (!(total > 0.0) || !(window_s > 0.0) || !(window_done > 0.0)) return -1.0;
  if (done >= total) return 0.0;
  return (total - done) * window_s / window_done;
}

std::string format_duration(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds) || seconds > 1e9) return "?";
  const auto s = static_cast<long long>(seconds);
  char buf[48];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  return buf;
}

ProgressBar::ProgressBar(Writer write, Clock now, double min_interval_s, int width)
    : write_(std::move(write)),
      now_(now ? std::move(now) : Clock(steady_seconds)),
      min_interval_s_(min_interval_s),
      width_(std::max(20, width)) {}

ProgressBar::~ProgressBar() {
  stop_ = true;
  if (ticker_.joinable()) ticker_.join();
  std::lock_guard lock(mu_);
  clear_locked();
}

void ProgressBar::begin(std::string_view phase, double total, std::string_view unit) {
  std::lock_guard lock(mu_);
  hidden_ = false;
  const double now = now_();
  phase_ = phase;
  unit_ = unit;
  total_ = total > 0.0 ? total : 0.0;
  done_ = 0.0;
  phase_start_ = now;
  active_ = true;
  samples_.clear();
  samples_.emplace_back(now, 0.0);
  draw_locked(now, false);
}

void ProgressBar::set(double done) {
  std::lock_guard lock(mu_);
  hidden_ = false;
  done_ = done;
  const double now = now_();
  sample_locked(now);
  draw_locked(now, false);
}

void ProgressBar::add(double n) {
  std::lock_guard lock(mu_);
  hidden_ = false;
  done_ += n;
  const double now = now_();
  sample_locked(now);
  draw_locked(now, false);
}

void ProgressBar::sample_locked(double now) {
  if (!samples_.empty() && now - samples_.back().first < 0.5) return;
  samples_.emplace_back(now, done_);
  // Keep one sample at least kEtaWindowS old: the window's start.
  while (samples_.size() > 2 && now - samples_[1].first >= kEtaWindowS) samples_.pop_front();
}

double ProgressBar::eta_locked(double now) const {
  const double elapsed = now - phase_start_;
  if (!samples_.empty() && elapsed >= kEtaWindowS) {
    // The rate since the window's start (the newest sample at least kEtaWindowS old).
    const auto& [t0, d0] = samples_.front();
    const double eta = eta_at_rate(now - t0, done_ - d0, done_, total_);
    if (eta >= 0.0) return eta;
  }
  return eta_seconds(elapsed, done_, total_);
}

void ProgressBar::end() {
  std::lock_guard lock(mu_);
  active_ = false;
  // With an outer step the line stays (it is redrawn by the next phase or set_outer).
  if (outer_label_.empty()) clear_locked();
}

void ProgressBar::set_outer(std::string_view label, double done, double total) {
  std::lock_guard lock(mu_);
  hidden_ = false;
  const double now = now_();
  if (outer_start_ < 0.0) outer_start_ = now;
  outer_label_ = label;
  outer_done_ = done;
  outer_total_ = total;
  draw_locked(now, false);
}

void ProgressBar::clear_outer() {
  std::lock_guard lock(mu_);
  outer_label_.clear();
  outer_start_ = -1.0;
  if (!active_) clear_locked();
}

void ProgressBar::hide() {
  std::lock_guard lock(mu_);
  clear_locked();
  hidden_ = true;       // the ticker does not draw until the next report
  last_draw_ = -1e300;  // which redraws at once
}

void ProgressBar::tick() {
  std::lock_guard lock(mu_);
  if (!hidden_ && (active_ || !outer_label_.empty())) draw_locked(now_(), false);
}

void ProgressBar::start_ticker(double period_s) {
  if (ticker_.joinable()) return;
  ticker_ = std::thread([this, period_s] {
    const auto step = std::chrono::duration<double>(std::min(period_s, 0.05));
    double waited = 0.0;
    while (!stop_) {
      std::this_thread::sleep_for(step);
      waited += step.count();
      if (waited >= period_s) {
        waited = 0.0;
        tick();
      }
    }
  });
}

std::string ProgressBar::line() const {
  std::lock_guard lock(mu_);
  return line_locked(now_());
}

int ProgressBar::draws() const {
  std::lock_guard lock(mu_);
  return draws_;
}

std::string ProgressBar::line_locked(double now) const {
  std::string out;
  char buf[160];
  if (!outer_label_.empty()) {
    // The current phase's share of the step counts, when its size is known.
    const double inner = active_ && total_ > 0.0 ? std::clamp(done_ / total_, 0.0, 1.0) : 0.0;
    const double eta = eta_seconds(now - outer_start_, outer_done_ + inner, outer_total_);
    std::snprintf(buf, sizeof buf, "%s (%s/%s, ETA %s)", outer_label_.c_str(), format_count(outer_done_).c_str(),
                  format_count(outer_total_).c_str(), format_duration(eta).c_str());
    out += buf;
    if (active_) out += " | ";
  }
  if (active_) {
    const double elapsed = now - phase_start_;
    out += phase_;
    out += " [";
    if (total_ > 0.0) {
      const double f = std::clamp(done_ / total_, 0.0, 1.0);
      const int fill = static_cast<int>(f * kBarWidth);
      out.append(static_cast<std::size_t>(fill), '#');
      out.append(static_cast<std::size_t>(kBarWidth - fill), '.');
      // Past the expected size (the Lagrangian's passes are an expectation) the ETA is unknown.
      const double eta = done_ > total_ ? -1.0 : eta_locked(now);
      std::snprintf(buf, sizeof buf, "] %3.0f%%  %s/%s %s  %s elapsed, ETA %s", 100.0 * f, format_count(done_).c_str(),
                    format_count(total_).c_str(), unit_.c_str(), format_duration(elapsed).c_str(),
                    format_duration(eta).c_str());
    } else {
      // Unknown size: a block moving once a second across the bar, the count so far.
      const int pos = static_cast<int>(std::max(0.0, elapsed)) % (kBarWidth - 2);
      out.append(static_cast<std::size_t>(pos), ' ');
      out += "===";
      out.append(static_cast<std::size_t>(kBarWidth - 3 - pos), ' ');
      if (done_ > 0.0)
        std::snprintf(buf, sizeof buf, "]  %s %s  %s elapsed", format_count(done_).c_str(), unit_.c_str(),
                      format_duration(elapsed).c_str());
      else
        std::snprintf(buf, sizeof buf, "]  %s elapsed", format_duration(elapsed).c_str());
    }
    out += buf;
  }
  if (static_cast<int>(out.size()) > width_ - 1) out.resize(static_cast<std::size_t>(width_ - 1));
  return out;
}

void ProgressBar::draw_locked(double now, bool force) {
  if (!force && now - last_draw_ < min_interval_s_) return;
  last_draw_ = now;
  const std::string text = line_locked(now);
  if (text.empty()) return;
  write_("\r" + text + "\x1b[K");
  shown_ = true;
  ++draws_;
}

void ProgressBar::clear_locked() {
  if (!shown_) return;
  write_("\r\x1b[K");
  shown_ = false;
  ++draws_;
}

std::unique_ptr<ProgressBar> terminal_progress(bool quiet, int fd) {
  if (quiet || !isatty(fd)) return nullptr;
  int width = 100;
  winsize ws{};
  if (ioctl(fd, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) width = ws.ws_col;
  auto bar = std::make_unique<ProgressBar>(
      [fd](std::string_view s) {
        // One write per redraw, so a line is never interleaved with another thread's.
        std::size_t off = 0;
        while (off < s.size()) {
          const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
          if (n <= 0) return;
          off += static_cast<std::size_t>(n);
        }
      },
      ProgressBar::Clock{}, 0.1, width);
  bar->start_ticker(0.5);
  return bar;
}

}  // namespace rdv::common
