#pragma once

// Progress of long work (docs/solver.md, "Progress and time estimate"). The algorithm cores
// report to a `Progress*` (null: nothing is reported) and never write to a terminal; the
// programs render it with a ProgressBar, on stderr and only when it is a terminal.

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

namespace rdv::common {

/// What a long computation reports to. One phase at a time (a new one replaces the current
/// one); every method may be called from any thread.
class Progress {
 public:
  virtual ~Progress() = default;
  /// A new phase: its name and its size in `unit`s (total <= 0: unknown).
  virtual void begin(std::string_view phase, double total, std::string_view unit) = 0;
  /// `done` units of the current phase are complete.
  virtual void set(double done) = 0;
  /// `n` more units are complete (from any thread).
  virtual void add(double n) = 0;
  /// The current phase is over.
  virtual void end() = 0;
};

/// The calls of a core that may have no Progress (null).
inline void progress_begin(Progress* p, std::string_view phase, double total, std::string_view unit) {
  if (p) p->begin(phase, total, unit);
}
inline void progress_set(Progress* p, double done) {
  if (p) p->set(done);
}
inline void progress_add(Progress* p, double n) {
  if (p) p->add(n);
}
inline void progress_end(Progress* p) {
  if (p) p->end();
}

/// Seconds left when `done` of `total` units took `elapsed_s`, at the same rate: elapsed *
/// (total - done) / done; negative (unknown) when nothing is done or the total is unknown.
double eta_seconds(double elapsed_s, double done, double total);

/// The same at the rate of a recent window: `window_done` units in the last `window_s` seconds
/// (negative when that rate is unknown).
double eta_at_rate(double window_s, double window_done, double done, double total);

/// "0:07", "2:15", "1:02:03" (rounded down to the second); "?" for a negative or non-finite time.
std::string format_duration(double seconds);

/// A one-line progress bar with the elapsed time and an ETA, redrawn in place ("\r", then the
/// line, then "erase to the end of the line"), at most once per `min_interval_s` (default
/// 0.1 s: at most 10 redraws a second, whoever calls). The ETA is at the rate of the last
/// kEtaWindowS seconds once the phase is that old (a rate that changes, as trials that wait for
/// replans at first, is followed), at the phase's average rate before. A phase of unknown size shows its
/// elapsed time only. An outer step (a sweep's delta values) can be shown in front of the
/// phase, with its own ETA counting the current phase's share. Thread-safe.
class ProgressBar final : public Progress {
 public:
  using Clock = std::function<double()>;              ///< monotone seconds
  using Writer = std::function<void(std::string_view)>;  ///< where the bytes go (a terminal)

  static constexpr double kEtaWindowS = 20.0;

  explicit ProgressBar(Writer write, Clock now = {}, double min_interval_s = 0.1, int width = 100);
  ~ProgressBar() override;  ///< stops the ticker, clears the line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void begin(std::string_view phase, double total, std::string_view unit) override;
  void set(double done) override;
  void add(double n) override;
  void end() override;

  /// The outer step shown before the phase: `label` (e.g. "sweep delta 0.12"), `done` of
  /// `total` steps finished. Its clock starts at the first call.
  void set_outer(std::string_view label, double done, double total);
  void clear_outer();

  /// Clears the line now (before the program prints on the same terminal); the ticker leaves
  /// it cleared until the next report (begin, set, add, set_outer), which redraws it at once.
  void hide();

  /// Redraws when due: the elapsed time moves on in phases without updates (CLP's solve).
  void tick();
  /// Calls tick() every `period_s` on a thread of its own, until destruction.
  void start_ticker(double period_s = 0.5);

  /// The line as it would be drawn now (without the control characters).
  std::string line() const;
  /// How many times the line was drawn (or cleared).
  int draws() const;

 private:
  std::string line_locked(double now) const;
  double eta_locked(double now) const;
  void sample_locked(double now);
  void draw_locked(double now, bool force);
  void clear_locked();

  Writer write_;
  Clock now_;
  double min_interval_s_;
  int width_;
  mutable std::mutex mu_;
  std::string phase_;
  std::string unit_;
  double total_ = 0.0;
  double done_ = 0.0;
  double phase_start_ = 0.0;
  bool active_ = false;
  std::string outer_label_;
  double outer_done_ = 0.0;
  double outer_total_ = 0.0;
  double outer_start_ = -1.0;
  std::deque<std::pair<double, double>> samples_;  ///< (time, done) of the current phase, >= 0.5 s apart
  double last_draw_ = -1e300;
  bool shown_ = false;  ///< something is on the line
  bool hidden_ = false;  ///< hide() was called and nothing was reported since
  int draws_ = 0;
  std::atomic<bool> stop_{false};
  std::thread ticker_;
};

/// A ProgressBar on file descriptor `fd` (stderr) when it is a terminal and `quiet` is false
/// (--json), with a ticker and the terminal's width; null otherwise (nothing is reported).
std::unique_ptr<ProgressBar> terminal_progress(bool quiet, int fd = 2);

}  // namespace rdv::common
