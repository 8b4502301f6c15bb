#pragma once

// Physical Monte Carlo of the mission (docs/simulation.md): continuous battery,
// continuous UGV road position, fresh energy draws per leg from the counter-based streams, and
// every decision taken through a Decider (the CMDP's DecisionService, or a greedy baseline).
// A trial runs the mission cores of the processes over the in-process bus (local_mission.hpp).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/world.hpp"
#include "rdv/mission/decider.hpp"
#include "rdv/planner/trial.hpp"

namespace rdv::uav {
struct MissionResult;
}

namespace rdv::mission {

using planner::DecisionEvent;
using planner::LegRecord;
using planner::TrialOutcome;
using planner::TrialResult;

class MissionPlanner;

/// Runs trials 0..n-1 on `threads` threads (0: the hardware's; at most one per 16 trials), in
/// chunks of 32 taken in turn: each thread calls `make_worker()` once (its own mission, restarted
/// per trial) and the worker with each trial index. With `progress`, the calling thread only
/// reports progress(done, n) every 50 ms. The first exception of any worker is rethrown after
/// every thread is joined. One pool for simulate_batch and the fleet's coupled trials.
void run_trials_in_parallel(int n, int threads, const std::function<void(int done, int n)>& progress,
                            const std::function<std::function<void(int trial_index)>()>& make_worker);

/// The result of trial `trial` from its finished mission: what `planner` decided and `flown` flew
/// (no events). Throws InputError, naming the trial as `which` says it, when the mission did not
/// end as completed or uav_depleted. One rule for the single-pair and the fleet trials.
TrialResult trial_result_of(const MissionPlanner& planner, const uav::MissionResult& flown, std::uint64_t trial,
                            const std::string& which);

/// The decision events of a finished mission into `r.events`: `planner`'s records, each with the
/// legs flown for its decision (`legs[k]`, by tour node) and, for a rendezvous, the UGV's detour
/// planned from the UGV state it saw. One rule for the single-pair and the fleet trials.
void add_trial_events(TrialResult& r, const MissionPlanner& planner,
                      const std::vector<std::vector<planner::LegRecord>>& legs);

/// Flies trial `trial` of `seed` with `decider` (docs/simulation.md gives the exact rules).
/// Leg j uses common::leg_draw(energy, seed, trial, j); the decision at tour node k uses
/// u = common::decision_uniform(seed, trial, k) and level_u = common::level_uniform(seed, trial, k)
/// (used by policies with interpolated battery levels).
/// `disturbances` change the simulated world, never the decider (docs/simulation.md).
TrialResult simulate_trial(const Decider& decider, std::uint64_t seed, std::uint64_t trial, bool record_events = false,
                           const common::Disturbances& disturbances = {});

class LocalMission;

/// Flies trials of one seed one after the other on the calling thread through one in-process
/// mission, restarted for every trial (LocalMission::restart: the cores, their buffers and the
/// shortest-path trees are reused, so a trial allocates almost nothing). run(t) equals
/// simulate_trial(decider, seed, t, false, disturbances). simulate_batch gives each thread one.
class TrialRunner {
 public:
  /// `decider` must outlive the runner.
  TrialRunner(const Decider& decider, std::uint64_t seed, const common::Disturbances& disturbances = {});
  ~TrialRunner();
  TrialRunner(const TrialRunner&) = delete;
  TrialRunner& operator=(const TrialRunner&) = delete;

  TrialResult run(std::uint64_t trial);

 private:
  const Decider& decider_;
  std::uint64_t seed_;
  common::Disturbances disturbances_;
  std::unique_ptr<LocalMission> mission_;  ///< built by the first run
};

/// Runs trials [first, first + count) on `threads` threads (0: all hardware threads); the
/// results are in trial order and identical for any thread count. `progress(done, total)`
/// is called from the calling thread now and then when set.
struct BatchOptions {
  std::uint64_t seed = 1;
  std::uint64_t first_trial = 0;
  int trials = 1000;
  int threads = 0;
  std::function<void(int, int)> progress;
  common::Disturbances disturbances;  ///< applied to every trial
};
std::vector<TrialResult> simulate_batch(const Decider& decider, const BatchOptions& opt);

/// JSON of one trial (outcome, total_time_s, rendezvous_count, distance_m, events with legs; each
/// event is mission_log::decision_event).
nlohmann::json to_json(const TrialResult& r, const common::World& world);

}  // namespace rdv::mission
