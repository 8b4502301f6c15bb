#pragma once

// Disturbances: changes to the simulated world that the model does not know (docs/simulation.md,
// "Disturbances"). They act on the simulated vehicles — the UGV's patrol (stopped, slower) and
// the UAV's flights (an extra task point, a biased energy draw) — never on the CMDP or the
// policy, which see them only through the vehicles' reported states. One kind is also told to
// the planner: an announced task point (new_task), an operator's tasking change that reaches
// the planner when the UAV is at node K; it replans there with the changed leg
// (docs/solver.md, "Replanning").
//
// One representation and one parser for every program: `rdv_plan simulate | evaluate | render`
// (`--disturbance SPEC`, repeatable), `rdv_uav_agent` / `rdv_ugv_agent` / `rdv_planner` (the same
// option; each applies its own part) and the vehicles' checkpoints (the specs as strings).
//
//   ugv_stop:T:N          the UGV stands still for N s from sim time T (while patrolling)
//   ugv_speed:F           the UGV patrols at F times the scenario's speed, 0 < F <= 1
//   extra_task:K:X:Y      the UAV's flight into tour node K+1 goes through (X, Y) first
//   new_task:K:X:Y        the same flight, announced: the planner learns of it at decision point K
//   uav_energy_bias:F     every leg needs F times the energy the energy model gives, F > 0
//   uav_energy_bias_from:K:F  a headwind from tour node K on: every leg flown after the decision
//                         at tour node K or later needs F times more energy (times uav_energy_bias)

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/geometry.hpp"

namespace rdv::common {

struct Scenario;

struct UgvStop {
  double at_s = 0.0;        ///< sim time the stop begins
  double duration_s = 0.0;  ///< how long the UGV stands still
};

struct ExtraTask {
  int after_k = 0;  ///< the flight into tour node after_k + 1 goes through `xy`
  Vec2 xy;
  bool announced = false;  ///< new_task: the planner is told of it at decision point after_k
  bool operator==(const ExtraTask& o) const {
    return after_k == o.after_k && xy.x == o.xy.x && xy.y == o.xy.y && announced == o.announced;
  }
};

/// uav_energy_bias_from:K:F.
struct EnergyBiasFrom {
  int from_k = 0;       ///< the legs flown from tour node from_k on
  double factor = 1.0;  ///< their energy factor (on top of uav_energy_bias)
};

struct Disturbances {
  std::vector<UgvStop> ugv_stops;     ///< in the order given
  double ugv_speed_factor = 1.0;      ///< patrol speed / scenario speed
  std::vector<ExtraTask> extra_tasks; ///< extra_task and new_task: at most one per tour node, in the order given
  double uav_energy_bias = 1.0;       ///< leg energy factor
  std::optional<EnergyBiasFrom> uav_energy_bias_from;  ///< a bias that starts at a tour node (at most one)
  /// Set by add_disturbance when ugv_speed (uav_energy_bias) was given, so that a second one is
  /// refused even when the first was the neutral 1.
  bool ugv_speed_given = false;
  bool uav_energy_bias_given = false;

  bool affects_ugv() const { return !ugv_stops.empty() || ugv_speed_factor != 1.0; }
  bool affects_uav() const { return !extra_tasks.empty() || uav_energy_bias != 1.0 || uav_energy_bias_from.has_value(); }
  bool empty() const { return !affects_ugv() && !affects_uav(); }

  /// Only the UGV's (the UAV's) disturbances: what the rdv_ugv_agent (rdv_uav_agent) applies.
  Disturbances ugv_part() const;
  Disturbances uav_part() const;
  /// Only what the planner is told of: the announced task points (what rdv_planner applies).
  Disturbances planner_part() const;

  /// The canonical specs (one per disturbance, parse() gives the same value back).
  std::vector<std::string> specs() const;

  /// The UGV's patrol progress between sim times a <= b, in seconds of driving at the scenario's
  /// speed: ugv_speed_factor x (b - a minus the time in [a, b] inside a stop). Exactly b - a
  /// without UGV disturbances.
  double ugv_drive_s(double a_s, double b_s) const;

  /// The energy factor of a leg flown after the decision at tour node k (the forward leg into
  /// k + 1, or both legs of a rendezvous decided at k): uav_energy_bias, times the factor of
  /// uav_energy_bias_from from its node on. Exactly uav_energy_bias without the latter.
  double uav_energy_factor(int k) const {
    return uav_energy_bias_from && k >= uav_energy_bias_from->from_k ? uav_energy_bias * uav_energy_bias_from->factor
                                                                     : uav_energy_bias;
  }

  /// The extra task point (announced or not) of the flight into tour node k + 1, or null.
  const ExtraTask* extra_task_after(int k) const;
  /// The announced task point of the flight into tour node k + 1 (new_task), or null.
  const ExtraTask* announced_task_after(int k) const;

  bool operator==(const Disturbances& o) const { return specs() == o.specs(); }
};

/// Adds one disturbance given as text (the forms above). Throws InputError naming the spec,
/// the field and the problem, e.g. `disturbance "ugv_stop:600:-5": N (stop duration [s]) must
/// be > 0, got -5`.
void add_disturbance(Disturbances& d, const std::string& spec);
Disturbances parse_disturbances(const std::vector<std::string>& specs);

/// Checks the disturbances against the scenario they are used with (extra_task's K is a tour
/// node with a next one: 0 <= K < legs). Throws InputError.
void check_disturbances(const Disturbances& d, const Scenario& s);

/// Specs as one line for messages: comma-separated, "none" when there are none.
std::string specs_text(const std::vector<std::string>& specs);
inline std::string to_text(const Disturbances& d) { return specs_text(d.specs()); }

/// JSON form (checkpoints, summaries): the array of specs.
inline nlohmann::json to_json(const Disturbances& d) { return d.specs(); }
/// Reads the array of specs (InputError on anything else).
Disturbances disturbances_from_json(const nlohmann::json& j);

}  // namespace rdv::common
