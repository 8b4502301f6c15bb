#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/planner/cmdp.hpp"
#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/lp.hpp"

namespace rdv::planner {

struct SolveTimings {
  double transitions_s = 0.0;
  double lp_load_s = 0.0;
  double lagrangian_s = 0.0;
  double lp_solve_s = 0.0;
  double total_s = 0.0;
};

/// What a policy knows about itself.
struct PolicyInfo {
  std::string status;  ///< "optimal", or the LP status when CLP did not prove optimality
  std::string solver;  ///< "lagrangian+clp-warm" or "clp-cold"
  double delta = 0.0;
  double expected_time_s = 0.0;
  double risk = 0.0;
  double expected_rendezvous = 0.0;
  double min_risk = 0.0;
  double lambda = 0.0;
  double lagrangian_lower_bound = 0.0;
  double lp_objective = 0.0;
  int lp_iterations = 0;
  LpSize lp;         ///< the LP (every column)
  LpSize lp_loaded;  ///< the columns CLP held (LpColumns::kPriced; the rest priced out)
  int lp_pricing_rounds = 0;
  SolveTimings timings;
};

/// The policy file's "info" object (docs/solver.md): status, solver, delta, the planned values,
/// the Lagrangian's and the LP's results, the LP's size under "lp" and the timings.
nlohmann::json to_json(const PolicyInfo& i);

/// A solved policy: pi(a | s) for every built state, the min-risk action for states the LP
/// left unoccupied, the built UGV states (for matching live situations), and metadata.
struct Policy {
  std::shared_ptr<const common::World> world;
  Discretization disc;
  BatteryGrid battery;
  int legs = 0;
  std::vector<ModelUgvState> ugv;
  std::vector<int> layer_g_begin;
  std::vector<std::int32_t> state_g;
  std::vector<std::int32_t> state_b;
  std::vector<std::int32_t> g_level_state;  ///< dense (g, b) -> state, -1 when not built
  StochasticPolicy probs;                   ///< per state; one-hot min-risk where unoccupied
  std::vector<std::uint8_t> occupied;       ///< 1 where the LP put occupancy on the state
  std::vector<std::uint8_t> min_risk_action;
  PolicyInfo info;

  int state_count() const { return static_cast<int>(state_g.size()); }
  int state_index(int g, int b) const { return g_level_state[static_cast<std::size_t>(g) * battery.levels + b]; }

  /// From an LP solution: pi = y / sum_a y; states with sum_a y <= `zero_tol` take the min-risk action.
  static Policy from_occupancy(const Cmdp& m, const std::vector<double>& y, const PurePolicy& min_risk,
                               PolicyInfo info, double zero_tol = 1e-12);

  nlohmann::json to_json() const;
  /// Throws InputError naming the field when the file is malformed or inconsistent.
  static Policy from_json(const nlohmann::json& j);
  /// Writes atomically (temporary file, then rename): never a half-written file.
  void save(const std::filesystem::path& path) const;
  static Policy load(const std::filesystem::path& path);
};

}  // namespace rdv::planner
