// Decision round trip over Fast DDS on UDP loopback: a "UAV" participant publishes a
// UavState decision point, a "planner" participant answers each one with a UavCommand, and
// the UAV side measures state sent -> command received. Two participants in one process
// with intra-process delivery off, so every message goes through the UDP loopback transport.
// Reports the median and the 99th percentile per run (counters median_us, p99_us).
//
// Run: build/tests/bench/bench_dds [--security DIR] [--benchmark_repetitions=3]
// With --security DIR (credentials from launch_scripts/make_credentials.sh) the same round trip
// also runs between a planner and a UAV identity with DDS-Security on (authenticated, access
// controlled, encrypted), in the same run: BM_DecisionRoundTripLoopback/secure.
// With --ros2 each of them also runs with ROS 2 naming (topics rt/rdv/..., keyless types;
// docs/interop.md), in the same run: .../insecure_ros2, .../secure_ros2.
// In-mission variants (`.../insecure_journal`, `.../insecure_rewrite_fsync`): both sides also write
// to disk what the mission writes on that path (docs/distributed.md, "What is on disk when"):
// the planner its decision record before it answers, the UAV its command record on receipt —
// as one Journal append each (today's mission), or as the whole growing state replaced
// atomically with fsync (the checkpoint before the journals), in files under the working folder.
// The wall time of a whole event-driven isr_paper mission (three processes) is measured by the
// integration test integration.Mission.IsrPaperCompletesEventDrivenInSeconds and written to
// summary.json (wall_time_s, uav.decision_round_trip_ms) by every mission.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rdv/common/durable_file.hpp"
#include "rdv/common/journal.hpp"
#include "rdv/dds/dds.hpp"

namespace {

using namespace rdv::dds;
using namespace std::chrono_literals;

std::string g_security_dir;  // --security DIR, empty: the insecure benchmark only
bool g_ros2 = false;         // --ros2: also with ROS 2 naming

DdsSettings settings(const std::string& name, const std::string& identity, bool secure, Naming naming) {
  DdsSettings s;
  s.domain_id = 180u + static_cast<std::uint32_t>(::getpid() % 20);
  s.participant_name = name;
  s.naming = naming;
  if (secure) {
    s.security_dir = g_security_dir;
    s.security_identity = identity;
  }
  return s;
}

/// What each side writes to disk per message.
enum class Disk { kNone, kJournal, kRewriteFsync };

/// One side's durable record of the messages it handled.
class DiskLog {
 public:
  DiskLog(Disk disk, const std::string& name) : disk_(disk), path_(std::filesystem::current_path() / name) {
    if (disk_ == Disk::kJournal) journal_ = std::make_unique<rdv::common::Journal>(path_, rdv::common::Journal::Mode::kTruncate);
  }
  ~DiskLog() {
    journal_.reset();
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  void record(std::uint64_t request) {
    const std::string line = R"({"kind":"decision","request_id":)" + std::to_string(request) +
                             R"(,"action":"forward_be","k":3,"t_s":1234.5,"energy_j":120000.0})";
    if (disk_ == Disk::kJournal) journal_->append(line);
    if (disk_ == Disk::kRewriteFsync) {
      // The whole state, replaced at every event: ~10 kB, an isr_paper UGV checkpoint mid-mission.
      if (state_.empty()) state_.assign(10000, ' ');
      rdv::common::write_file_atomically(path_, state_ + line);
    }
  }

 private:
  Disk disk_;
  std::filesystem::path path_;
  std::unique_ptr<rdv::common::Journal> journal_;
  std::string state_;
};

void BM_DecisionRoundTripLoopback(benchmark::State& state, bool secure, Naming naming, Disk disk) {
  const std::string tag = std::to_string(::getpid());
  DiskLog planner_log(disk, "bench-dds-planner-" + tag + ".jsonl");
  DiskLog uav_log(disk, "bench-dds-uav-" + tag + ".jsonl");
  Participant uav(settings("bench-uav", "uav", secure, naming));
  Participant planner(settings("bench-planner", "planner", secure, naming));
  const std::string team = "bench-" + std::to_string(::getpid());

  // Planner side: answer every decision point at once (a write from the listener: the
  // real planner posts onto its io_context first, which adds a few microseconds).
  Writer<rdv::msg::UavCommand> command_writer(planner);
  Reader<rdv::msg::UavState> state_reader(planner, [&](const rdv::msg::UavState& s) {
    if (s.team_id() != team) return;
    planner_log.record(s.request_id());
    rdv::msg::UavCommand c;
    c.team_id(team);
    c.vehicle_id(s.vehicle_id());
    c.sim_time_s(s.sim_time_s());
    c.request_id(s.request_id());
    c.k(s.k());
    c.action(1);
    command_writer.write(c);
  });

  // UAV side.
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t answered = 0;
  Writer<rdv::msg::UavState> state_writer(uav);
  Reader<rdv::msg::UavCommand> command_reader(uav, [&](const rdv::msg::UavCommand& c) {
    if (c.team_id() != team) return;
    uav_log.record(c.request_id());
    {
      std::lock_guard lock(m);
      answered = std::max(answered, c.request_id());
    }
    cv.notify_all();
  });
  if (!state_writer.wait_for_matched(1, 15s) || !command_writer.wait_for_matched(1, 15s) ||
      !state_reader.wait_for_matched(1, 15s) || !command_reader.wait_for_matched(1, 15s)) {
    state.SkipWithError("participants did not match on UDP loopback");
    return;
  }

  std::vector<double> rtt_us;
  std::uint64_t request = 0;
  for (auto _ : state) {
    rdv::msg::UavState s;
    s.team_id(team);
    s.vehicle_id("uav1");
    s.request_id(++request);
    s.k(static_cast<std::uint32_t>(request % 19));
    s.sim_time_s(static_cast<double>(request));
    s.energy_j(120000.0);
    s.phase(rdv::msg::UAV_AT_TASK_NODE);
    const auto t0 = std::chrono::steady_clock::now();
    state_writer.write(s);
    std::unique_lock lock(m);
    if (!cv.wait_for(lock, 5s, [&] { return answered >= request; })) {
      state.SkipWithError("no command within 5 s");
      return;
    }
    rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(rtt_us.size())));
    return rtt_us[std::min(rtt_us.size() - 1, i == 0 ? 0 : i - 1)];
  };
  if (!rtt_us.empty()) {
    state.counters["median_us"] = rank(0.5);
    state.counters["p99_us"] = rank(0.99);
    state.counters["max_us"] = rtt_us.back();
  }
}

}  // namespace

int main(int argc, char** argv) {
  set_intraprocess_delivery(false);  // through the UDP loopback transport, as between processes
  // --security DIR and --ros2 are ours; the rest goes to Google Benchmark.
  for (int i = 1; i < argc;) {
    const std::string a = argv[i];
    const int used = a == "--security" && i + 1 < argc ? 2 : a == "--ros2" ? 1 : 0;
    if (used == 0) {
      ++i;
      continue;
    }
    if (used == 2) g_security_dir = argv[i + 1];
    if (a == "--ros2") g_ros2 = true;
    for (int j = i; j + used <= argc; ++j) argv[j] = argv[j + used];
    argc -= used;
  }
  for (const bool secure : {false, true}) {
    if (secure && g_security_dir.empty()) continue;
    for (const Naming naming : {Naming::kNative, Naming::kRos2}) {
      if (naming == Naming::kRos2 && !g_ros2) continue;
      for (const Disk disk : {Disk::kNone, Disk::kJournal, Disk::kRewriteFsync}) {
        if (disk != Disk::kNone && naming == Naming::kRos2) continue;
        const std::string name = std::string("BM_DecisionRoundTripLoopback/") + (secure ? "secure" : "insecure") +
                                 (naming == Naming::kRos2 ? "_ros2" : "") +
                                 (disk == Disk::kJournal        ? "_journal"
                                  : disk == Disk::kRewriteFsync ? "_rewrite_fsync"
                                                                : "");
        benchmark::RegisterBenchmark(name.c_str(), BM_DecisionRoundTripLoopback, secure, naming, disk)
            ->Unit(benchmark::kMicrosecond)
            ->Iterations(2000);
      }
    }
  }
  ::benchmark::Initialize(&argc, argv);
  if (::benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ::benchmark::RunSpecifiedBenchmarks();
  ::benchmark::Shutdown();
  return 0;
}
