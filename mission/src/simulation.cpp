#include "rdv/mission/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "rdv/common/error.hpp"
#include "rdv/mission/local_mission.hpp"
#include "rdv/mission/mission_log.hpp"

namespace rdv::mission {

using planner::is_rendezvous;
using planner::to_string;

using nlohmann::json;

TrialResult trial_result_of(const MissionPlanner& pl, const uav::MissionResult& flown, std::uint64_t trial,
                            const std::string& which) {
  if (pl.outcome() != "completed" && pl.outcome() != "uav_depleted")
    throw InputError(which + " " + pl.outcome() + ": " + pl.reason());
  TrialResult r;
  r.trial = trial;
  r.outcome = pl.outcome() == "completed" ? TrialOutcome::kCompleted : TrialOutcome::kUavDepleted;
  r.total_time_s = flown.total_time_s;
  r.distance_m = flown.distance_m;
  r.rendezvous_count = pl.rendezvous_count();
  r.decisions = pl.decisions();
  r.off_model = pl.off_model_count();
  r.replans = pl.replan_count();
  r.infeasible_replans = pl.infeasible_replan_count();
  r.max_replan_excess = pl.max_replan_excess();
  if (pl.learns_energy()) {
    r.learned = true;
    r.learning_replans = pl.learning_replan_count();
    r.energy_mean = pl.energy_estimate().mean();
    r.energy_sd = pl.energy_estimate().sd();
    r.energy_legs = pl.energy_estimate().legs();
    r.planned_energy_factor = pl.planned_energy_factor();
  }
  for (const auto& rec : pl.records()) r.ugv_match_sum_m += rec.event.decision.ugv_match_m;
  if (r.outcome == TrialOutcome::kUavDepleted) {
    r.depleted_at_k = pl.records().back().event.k;
    r.final_energy_j = 0.0;
  } else {
    r.final_energy_j = flown.energy_j;
  }
  return r;
}

void add_trial_events(TrialResult& r, const MissionPlanner& pl, const std::vector<std::vector<LegRecord>>& legs) {
  const common::World& w = pl.world();
  r.events.reserve(pl.records().size());
  for (const auto& rec : pl.records()) {
    DecisionEvent& e = r.events.emplace_back(rec.event);
    e.legs = legs[static_cast<std::size_t>(e.k)];
    if (is_rendezvous(e.decision.action)) e.detour = common::plan_detour(w, e.ugv, *e.decision.rendezvous);
  }
}

namespace {

/// The trial's result from its mission, after run().
TrialResult trial_result(const LocalMission& m, std::uint64_t seed, std::uint64_t trial,
                         bool record_events) {
  const MissionPlanner& pl = m.planner();
  TrialResult r = trial_result_of(pl, m.uav().result(), trial, "trial " + std::to_string(trial) + " of seed " +
                                                                   std::to_string(seed));
  if (record_events) add_trial_events(r, pl, m.legs());
  return r;
}

}  // namespace

TrialResult simulate_trial(const Decider& decider, std::uint64_t seed, std::uint64_t trial, bool record_events,
                           const common::Disturbances& disturbances) {
  LocalMissionOptions opt;
  opt.seed = seed;
  opt.trial = trial;
  opt.record_legs = record_events;
  opt.disturbances = disturbances;
  LocalMission m(decider, std::move(opt));
  m.run();
  return trial_result(m, seed, trial, record_events);
}

TrialRunner::TrialRunner(const Decider& decider, std::uint64_t seed, const common::Disturbances& disturbances)
    : decider_(decider), seed_(seed), disturbances_(disturbances) {}

TrialRunner::~TrialRunner() = default;

TrialResult TrialRunner::run(std::uint64_t trial) {
  if (!mission_) {
    LocalMissionOptions opt;
    opt.seed = seed_;
    opt.trial = trial;
    opt.disturbances = disturbances_;
    mission_ = std::make_unique<LocalMission>(decider_, std::move(opt));
  } else {
    mission_->restart(seed_, trial);
  }
  mission_->run();
  return trial_result(*mission_, seed_, trial, false);
}

void run_trials_in_parallel(int n, int threads, const std::function<void(int, int)>& progress,
                            const std::function<std::function<void(int)>()>& make_worker) {
  threads = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, std::max(1, n / 16)));
  constexpr int kChunk = 32;
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      const std::function<void(int)> run = make_worker();
      for (;;) {
        const int begin = next.fetch_add(kChunk);
        if (begin >= n) return;
        const int end = std::min(n, begin + kChunk);
        for (int i = begin; i < end; ++i) run(i);
        done.fetch_add(end - begin);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next.store(n);
    }
  };
  std::vector<std::thread> pool;
  if (progress) {
    // All workers in the pool; the calling thread only reports progress.
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (;;) {
      const int d = done.load();
      progress(std::min(d, n), n);
      if (d >= n || next.load() >= n + kChunk * threads) break;
      bool any_running = false;
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        any_running = !error;
      }
      if (!any_running) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  } else {
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

std::vector<TrialResult> simulate_batch(const Decider& decider, const BatchOptions& opt) {
  if (opt.trials < 0) throw InputError("trials must be >= 0");
  std::vector<TrialResult> out(static_cast<std::size_t>(opt.trials));
  run_trials_in_parallel(opt.trials, opt.threads, opt.progress, [&]() -> std::function<void(int)> {
    // One mission per thread, restarted per trial.
    auto runner = std::make_shared<TrialRunner>(decider, opt.seed, opt.disturbances);
    return [&out, &opt, runner](int i) {
      out[static_cast<std::size_t>(i)] = runner->run(opt.first_trial + static_cast<std::uint64_t>(i));
    };
  });
  return out;
}

json to_json(const TrialResult& r, const common::World& w) {
  json events = json::array();
  for (const auto& e : r.events) {
    json legs = json::array();
    for (const auto& l : e.legs)
      legs.push_back({{"j", l.j},
                      {"from", {l.flight.from.x, l.flight.from.y}},
                      {"to", {l.flight.to.x, l.flight.to.y}},
                      {"length_m", l.flight.length_m},
                      {"speed_mps", l.flight.speed_mps},
                      {"energy_j", l.flight.energy_j},
                      {"energy_before_j", l.flight.energy_before_j},
                      {"depleted", l.flight.depleted},
                      {"flown_m", l.flight.flown_m},
                      {"flown_s", l.flight.flown_s}});
    json ev = mission_log::decision_event(e, w);
    ev["legs"] = std::move(legs);
    events.push_back(std::move(ev));
  }
  json out = {{"trial", r.trial},
              {"outcome", to_string(r.outcome)},
              {"total_time_s", r.total_time_s},
              {"distance_m", r.distance_m},
              {"rendezvous_count", r.rendezvous_count},
              {"decisions", r.decisions},
              {"off_model_decisions", r.off_model},
              {"replans", r.replans},
              {"infeasible_replans", r.infeasible_replans},
              {"max_replan_excess", r.max_replan_excess},
              {"final_energy_j", r.final_energy_j},
              {"events", events}};
  if (r.outcome == TrialOutcome::kUavDepleted) out["depleted_at_k"] = r.depleted_at_k;
  if (r.learned)
    out["learning"] = {{"energy_mean", r.energy_mean}, {"energy_sd", r.energy_sd}, {"legs", r.energy_legs},
                       {"planned_factor", r.planned_energy_factor}, {"learning_replans", r.learning_replans}};
  return out;
}

}  // namespace rdv::mission
