#pragma once

// The result of one Monte Carlo trial of the mission, shared by the model Monte Carlo (the
// CMDP's own transitions, model_monte_carlo.hpp) and the physical simulator (rdv_mission,
// docs/simulation.md), so both are summarized by one evaluation.

#include <cstdint>
#include <optional>
#include <vector>

#include "rdv/common/mission_physics.hpp"
#include "rdv/planner/decision.hpp"

namespace rdv::planner {

enum class TrialOutcome { kCompleted, kUavDepleted };

inline const char* to_string(TrialOutcome o) {
  switch (o) {
    case TrialOutcome::kCompleted:
      return "completed";
    case TrialOutcome::kUavDepleted:
      return "uav_depleted";
  }
  return "?";
}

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
  int replans = 0;    ///< replans from the live state (docs/solver.md, "Replanning")
  int infeasible_replans = 0;     ///< of those, replans whose budget was infeasible (the min-risk policy flew)
  double max_replan_excess = 0.0;  ///< the largest excess of their risk over the budget (0: none)
  /// Learning the energy model (docs/solver.md, "Learning the energy model"): whether the planner
  /// learned, its replans on the estimate, and the final posterior on the multiplier (mean, sd,
  /// legs observed) and the multiplier the last plan was built with.
  bool learned = false;
  int learning_replans = 0;
  double energy_mean = 0.0;
  double energy_sd = 0.0;
  int energy_legs = 0;
  double planned_energy_factor = 1.0;
  double ugv_match_sum_m = 0.0;
  int depleted_at_k = -1;  ///< tour index whose action ran out of energy
  double final_energy_j = 0.0;
  std::vector<DecisionEvent> events;  ///< only when recorded
};

}  // namespace rdv::planner
