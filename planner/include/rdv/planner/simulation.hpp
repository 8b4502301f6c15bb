#pragma once

// Physical Monte Carlo of the mission (DESIGN §3, docs/simulation.md): continuous battery,
// continuous UGV road position, fresh energy draws per leg from the counter-based streams, and
// every decision taken through a Decider (the CMDP's DecisionService, or a greedy baseline).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdv/common/mission_physics.hpp"
#include "rdv/common/world.hpp"
#include "rdv/planner/decision.hpp"

namespace rdv::planner {

/// Anything that answers live situations. Implementations must be pure functions of the
/// situation (const, thread-safe), so trials can run in parallel.
class Decider {
 public:
  virtual ~Decider() = default;
  virtual Decision decide(const Situation& s) const = 0;
  virtual std::string name() const = 0;
  virtual const common::World& world() const = 0;
};

/// The CMDP policy, through the one DecisionService (DESIGN §2).
class CmdpDecider final : public Decider {
 public:
  explicit CmdpDecider(std::shared_ptr<const Policy> policy);
  Decision decide(const Situation& s) const override { return service_.decide(s); }
  std::string name() const override;
  const common::World& world() const override { return *service_.policy().world; }
  const DecisionService& service() const { return service_; }

 private:
  DecisionService service_;
};

enum class TrialOutcome { kCompleted, kUavDepleted };
const char* to_string(TrialOutcome o);

/// One leg the UAV flew, with its stream index j.
struct LegRecord {
  int j = 0;
  common::LegFlight flight;
};

/// What happened at one tour node (and during the action taken there).
struct DecisionEvent {
  int k = 0;
  double time_s = 0.0;    ///< arrival at tour node k (the decision time)
  double energy_j = 0.0;  ///< live battery at the decision
  common::UgvState ugv;   ///< live UGV state at the decision
  double u = 0.0;
  double level_u = -1.0;  ///< common::level_uniform(seed, t, k): battery-level rounding draw
  Decision decision;
  std::vector<LegRecord> legs;              ///< 1 (forward) or up to 2 (rendezvous)
  std::optional<common::UgvDetour> detour;  ///< rendezvous only
  double end_time_s = 0.0;                  ///< arrival at k+1, or depletion time
};

struct TrialResult {
  std::uint64_t trial = 0;
  TrialOutcome outcome = TrialOutcome::kCompleted;
  double total_time_s = 0.0;  ///< arrival at the last tour node, or the depletion time
  double distance_m = 0.0;    ///< UAV flight distance (the part flown when depleted)
  int rendezvous_count = 0;   ///< rendezvous started (decided), including one that failed on the way to p
  int decisions = 0;
  int off_model = 0;  ///< decisions the decider marked off_model
  double ugv_match_sum_m = 0.0;
  int depleted_at_k = -1;  ///< tour index whose action ran out of energy
  double final_energy_j = 0.0;
  std::vector<DecisionEvent> events;  ///< only when recorded
};

/// Flies trial `trial` of `seed` with `decider` (docs/simulation.md gives the exact rules).
/// Leg j uses common::leg_draw(energy, seed, trial, j); the decision at tour node k uses
/// u = common::decision_uniform(seed, trial, k) and level_u = common::level_uniform(seed, trial, k)
/// (used by policies with interpolated battery levels).
TrialResult simulate_trial(const Decider& decider, std::uint64_t seed, std::uint64_t trial, bool record_events = false);

/// Runs trials [first, first + count) on `threads` threads (0: all hardware threads); the
/// results are in trial order and identical for any thread count. `progress(done, total)`
/// is called from the calling thread now and then when set.
struct BatchOptions {
  std::uint64_t seed = 1;
  std::uint64_t first_trial = 0;
  int trials = 1000;
  int threads = 0;
  std::function<void(int, int)> progress;
};
std::vector<TrialResult> simulate_batch(const Decider& decider, const BatchOptions& opt);

/// JSON of one trial (outcome, total_time_s, rendezvous_count, distance_m, events).
nlohmann::json to_json(const TrialResult& r, const common::World& world);
/// A UGV state as in the events of simulate --json: edge, offset, heading task, x, y.
nlohmann::json ugv_json(const common::UgvState& s, const common::World& world);

}  // namespace rdv::planner
