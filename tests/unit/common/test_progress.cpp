// The progress reporter (common/progress.hpp): ETA arithmetic, rate limiting and the lines it
// draws, all on a fake clock (no timed test); silent when stderr is not a terminal.
#include <gtest/gtest.h>

#include <unistd.h>

#include <string>
#include <thread>
#include <vector>

#include "rdv/common/progress.hpp"

namespace rdv::common {
namespace {

struct Fake {
  double t = 0.0;
  std::vector<std::string> writes;
  std::unique_ptr<ProgressBar> bar(double min_interval_s = 0.1, int width = 200) {
    return std::make_unique<ProgressBar>([this](std::string_view s) { writes.emplace_back(s); },
                                         [this] { return t; }, min_interval_s, width);
  }
};

TEST(Progress, EtaIsElapsedTimesRemainingOverDone) {
  EXPECT_DOUBLE_EQ(eta_seconds(10.0, 25.0, 100.0), 30.0);  // a quarter in 10 s: 30 s left
  EXPECT_DOUBLE_EQ(eta_seconds(4.0, 1.0, 3.0), 8.0);
  EXPECT_DOUBLE_EQ(eta_seconds(5.0, 100.0, 100.0), 0.0);
  EXPECT_DOUBLE_EQ(eta_seconds(5.0, 120.0, 100.0), 0.0);
  EXPECT_LT(eta_seconds(5.0, 0.0, 100.0), 0.0);  // nothing done: unknown
  EXPECT_LT(eta_seconds(5.0, 3.0, 0.0), 0.0);    // size unknown
}

TEST(Progress, AfterTheWindowTheEtaFollowsTheRecentRate) {
  EXPECT_DOUBLE_EQ(eta_at_rate(20.0, 400.0, 1000.0, 5000.0), 200.0);  // 20/s, 4000 left
  EXPECT_LT(eta_at_rate(20.0, 0.0, 1000.0, 5000.0), 0.0);
  Fake f;
  auto bar = f.bar();
  bar->begin("evaluate", 5000, "trials");
  // Slow at first (1 trial/s for 30 s), then 20 trials/s.
  for (int i = 1; i <= 30; ++i) {
    f.t = i;
    bar->set(i);
  }
  EXPECT_NE(bar->line().find("ETA 1:22:50"), std::string::npos) << bar->line();  // 4970 left at 1/s
  for (int i = 1; i <= 40; ++i) {
    f.t = 30.0 + i;
    bar->set(30 + 20 * i);
  }
  // 830 done at 70 s; the last 20 s ran at 20/s: 4170 left in 3:28, not the average rate's 5:51.
  EXPECT_NE(bar->line().find("1:10 elapsed, ETA 3:28"), std::string::npos) << bar->line();
}

TEST(Progress, Durations) {
  EXPECT_EQ(format_duration(0.0), "0:00");
  EXPECT_EQ(format_duration(7.9), "0:07");
  EXPECT_EQ(format_duration(135.0), "2:15");
  EXPECT_EQ(format_duration(3723.0), "1:02:03");
  EXPECT_EQ(format_duration(-1.0), "?");
}

TEST(Progress, TheLineShowsTheBarTheCountAndTheEta) {
  Fake f;
  auto bar = f.bar();
  bar->begin("evaluate", 1000, "trials");
  f.t = 10.0;
  bar->set(250);
  EXPECT_EQ(bar->line(), "evaluate [######..................]  25%  250/1000 trials  0:10 elapsed, ETA 0:30");
  f.t = 20.0;
  bar->add(250);
  EXPECT_EQ(bar->line(), "evaluate [############............]  50%  500/1000 trials  0:20 elapsed, ETA 0:20");
  ASSERT_FALSE(f.writes.empty());
  const std::string drawn = bar->line();
  EXPECT_EQ(f.writes.back(), std::string("\r").append(drawn).append("\x1b[K"));
  bar->end();
  EXPECT_EQ(f.writes.back(), "\r\x1b[K");  // the line is cleared
}

TEST(Progress, AnUnknownSizeShowsTheElapsedTimeOnly) {
  Fake f;
  auto bar = f.bar();
  bar->begin("CLP certificate", 0, "");
  f.t = 3.0;
  EXPECT_EQ(bar->line(), "CLP certificate [   ===                  ]  0:03 elapsed");
  bar->begin("lagrangian", 4, "passes");
  f.t = 8.0;
  bar->set(5.5);  // more passes than expected: no ETA
  EXPECT_NE(bar->line().find("ETA ?"), std::string::npos);
}

TEST(Progress, RedrawsAtMostTenTimesASecond) {
  Fake f;
  auto bar = f.bar(0.1);
  bar->begin("trials", 1e6, "trials");
  const int before = bar->draws();
  for (int i = 0; i < 100000; ++i) {  // 100 000 updates over 1 s of fake time
    f.t = i * 1e-5;
    bar->add(1);
  }
  EXPECT_LE(bar->draws() - before, 10);
  EXPECT_GE(bar->draws() - before, 9);
  // tick() redraws a phase without updates once its interval has passed, not before.
  f.t = 5.0;
  bar->tick();
  const int n = bar->draws();
  f.t = 5.05;
  bar->tick();
  EXPECT_EQ(bar->draws(), n);
  f.t = 5.11;
  bar->tick();
  EXPECT_EQ(bar->draws(), n + 1);
}

TEST(Progress, TheOuterStepCountsThePhasesShare) {
  Fake f;
  auto bar = f.bar();
  bar->set_outer("sweep delta 0.02", 1, 4);  // clock starts here
  bar->begin("trials", 100, "trials");
  f.t = 15.0;
  bar->set(50);  // 1.5 of 4 steps in 15 s: 25 s left
  EXPECT_EQ(bar->line().substr(0, 40), "sweep delta 0.02 (1/4, ETA 0:25) | trial");
  bar->end();  // the outer step stays on the line
  EXPECT_EQ(bar->line(), "sweep delta 0.02 (1/4, ETA 0:45)");
}

TEST(Progress, HiddenUntilTheNextReport) {
  Fake f;
  auto bar = f.bar();
  bar->begin("trials", 100, "trials");
  f.t = 1.0;
  bar->set(10);
  bar->hide();
  EXPECT_EQ(f.writes.back(), "\r\x1b[K");
  const int n = bar->draws();
  f.t = 5.0;
  bar->tick();  // the ticker does not bring it back while the program prints
  EXPECT_EQ(bar->draws(), n);
  bar->add(1);  // the next report does, at once
  EXPECT_EQ(bar->draws(), n + 1);
}

TEST(Progress, TheLineIsCutToTheWidth) {
  Fake f;
  auto bar = f.bar(0.1, 30);
  bar->begin("a phase with a long name", 10, "units");
  EXPECT_EQ(bar->line().size(), 29u);
}

TEST(Progress, ThreadsAddUpAndNeverInterleave) {
  Fake f;  // the fake clock stands still: one draw at the start, the rest rate-limited away
  auto bar = f.bar(0.0);  // no rate limit: every add draws, under the lock
  bar->begin("trials", 4 * 10000, "trials");
  std::vector<std::thread> ts;
  for (int i = 0; i < 4; ++i)
    ts.emplace_back([&] {
      for (int j = 0; j < 10000; ++j) bar->add(1);
    });
  for (auto& t : ts) t.join();
  EXPECT_NE(bar->line().find("40000/40000"), std::string::npos);
  for (const auto& w : f.writes) EXPECT_EQ(w.rfind('\r'), 0u);  // one whole line per write
}

TEST(Progress, SilentWhenNotATerminal) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  EXPECT_EQ(terminal_progress(false, fds[1]), nullptr);  // a pipe is not a terminal
  EXPECT_EQ(terminal_progress(true, fds[1]), nullptr);   // --json
  close(fds[0]);
  close(fds[1]);
  // A core given no Progress reports nothing (and does not crash).
  progress_begin(nullptr, "x", 1, "u");
  progress_add(nullptr, 1);
  progress_end(nullptr);
}

}  // namespace
}  // namespace rdv::common
