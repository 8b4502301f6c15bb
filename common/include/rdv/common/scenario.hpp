#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/energy_model.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/geometry.hpp"

namespace rdv::common {

/// The physical range of every scenario number (docs/scenario.md gives the reason for each).
/// Within them no scenario can make a time, an energy or an LP coefficient overflow, or hand
/// CLP a coefficient it refuses (its objective must stay below 1e25).
namespace limits {
inline constexpr double kCoordinateMaxM = 1e7;       ///< |x|, |y|: a planar frame of +-10 000 km
inline constexpr double kMinLengthM = 0.01;          ///< shortest road edge and UAV leg
inline constexpr double kBatteryMinJ = 1.0;
inline constexpr double kBatteryMaxJ = 1e10;         ///< 2.8 MWh
inline constexpr double kUavSpeedMinMps = 0.1;
inline constexpr double kUavSpeedMaxMps = 1000.0;
inline constexpr double kUgvSpeedMinMps = 0.01;
inline constexpr double kUgvSpeedMaxMps = 100.0;
inline constexpr double kRechargeMinS = 0.0;         ///< exclusive: recharge_s > 0
inline constexpr double kRechargeMaxS = 86400.0;     ///< one day
inline constexpr double kPowerCoefficientMax = 1e6;  ///< |b_i|
inline constexpr double kPowerMinW = 1.0;            ///< over the model's airspeeds and weights
inline constexpr double kPowerMaxW = 1e6;
inline constexpr double kWeightMinKg = 1e-3;
inline constexpr double kWeightMaxKg = 1e4;
inline constexpr double kWeightSdMaxFraction = 1.0 / 7.5;  ///< std <= mean / 7.5
inline constexpr double kWindScaleMinMps = 1e-3;
inline constexpr double kWindScaleMaxMps = 100.0;
inline constexpr double kWindShapeMin = 0.5;
inline constexpr double kWindShapeMax = 20.0;
inline constexpr double kResolutionMinM = 1e-3;
inline constexpr double kResolutionMaxM = 1e4;
}  // namespace limits

/// How the CMDP represents the UGV's position (docs/solver.md, "Model as built").
enum class UgvPositionModel {
  kExact,       ///< continuous road position quantized to `ugv_position_resolution_m`
  kSnapToNode,  ///< the paper's choice: snap to the nearest road node after every leg
};

/// How the CMDP maps the energy left after a leg to a battery level (docs/solver.md, "Model as built").
enum class BatteryRounding {
  kFloor,        ///< floor: the model never believes it has more energy than it has (conservative)
  kInterpolate,  ///< split between the two neighbouring levels so the expected energy is exact
  kCell,         ///< level b is the cell [b, b+1) steps with the energy uniform inside it (full = a point)
};

struct RoadNode {
  std::string id;
  Vec2 xy;
};

struct RoadEdge {
  int a = 0;
  int b = 0;
  double length_m = 0.0;
};

struct UavSpec {
  std::vector<Vec2> task_points;
  std::vector<int> tour;  ///< indices into task_points; tour.size() - 1 legs
  double battery_j = 0.0;
  double speed_be_mps = 0.0;  ///< best endurance
  double speed_br_mps = 0.0;  ///< best range
};

struct UgvSpec {
  std::vector<int> task_nodes;  ///< road node indices, cycled in order
  int start_node = 0;
  double speed_mps = 0.0;
};

struct PlanningSpec {
  double delta = 0.1;
  int battery_levels = 101;
  double ugv_position_resolution_m = 1.0;
  UgvPositionModel ugv_position_model = UgvPositionModel::kExact;
  /// Default cell: physical failure rate within [0.8 delta, delta] in every measurement; floor
  /// is safe but loose, interpolate exceeded delta on isr_paper_short (docs/evaluation.md).
  BatteryRounding battery_rounding = BatteryRounding::kCell;
};

/// A validated scenario. Construct only through `parse_scenario` / `load_scenario`.
struct Scenario {
  std::string name;
  std::string description;
  std::vector<RoadNode> road_nodes;
  std::vector<RoadEdge> road_edges;
  UavSpec uav;
  UgvSpec ugv;
  double recharge_s = 0.0;
  EnergyParams energy;
  PlanningSpec planning;
  /// Content hash (hex FNV-1a 64 of the canonical JSON form); policies record it.
  std::string hash;

  int legs() const { return static_cast<int>(uav.tour.size()) - 1; }
  Vec2 tour_point(int k) const { return uav.task_points[static_cast<std::size_t>(uav.tour[static_cast<std::size_t>(k)])]; }
  int node_index(const std::string& id) const;  ///< -1 when unknown
  /// Length of the UAV tour [m].
  double tour_length_m() const;
};

/// Parses and validates. Throws ScenarioError naming the JSON path and the problem.
Scenario parse_scenario(const nlohmann::json& j);
/// Reads a file and parses it. Throws ScenarioError (missing file, bad JSON, invalid content).
Scenario load_scenario(const std::filesystem::path& path);

/// Planning settings given on a command line instead of the scenario's (unset: the scenario's).
struct ScenarioOverrides {
  std::optional<double> delta;
  std::optional<int> battery_levels;
  std::optional<double> ugv_resolution_m;
  std::string ugv_model;         ///< "exact" or "snap_to_node"; empty: the scenario's
  std::string battery_rounding;  ///< "floor", "interpolate" or "cell"; empty: the scenario's
};
/// Applies the overrides that are set to `p` (a scenario's or a fleet's planning settings).
void apply_overrides(PlanningSpec& p, const ScenarioOverrides& a);
/// The grid `battery_rounding` floor takes without `battery_levels` when the scenario's rounding
/// is another: floor's guarantee is loose on the grids the others use (0.2 δ flown at 101 levels
/// on isr_paper, 0.87 δ at 1001, in seconds; docs/solver.md, "Battery rounding").
inline constexpr int kFloorDefaultLevels = 1001;
/// The scenario file with the overrides applied (the programs that solve: rdv_plan, rdv_planner).
Scenario load_with_overrides(const std::filesystem::path& path, const ScenarioOverrides& o);
/// The canonical JSON form (all fields, defaults filled in); parse_scenario(to_json(s)) == s.
nlohmann::json to_json(const Scenario& s);

const char* to_string(UgvPositionModel m);
const char* to_string(BatteryRounding r);
/// Parses "floor" / "interpolate" / "cell"; throws InputError otherwise.
BatteryRounding battery_rounding_from_string(const std::string& s);

}  // namespace rdv::common
