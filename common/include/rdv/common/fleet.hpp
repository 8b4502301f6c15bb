#pragma once

// A fleet scenario: several UAVs and several UGVs on one road network (docs/scenario.md,
// "Fleets"). The single-pair `Scenario` stays what every planner, simulator and process reads;
// a `Fleet` is what a fleet document parses to, and `Fleet::pair` builds the single-pair
// Scenario of one UAV and one UGV from it. Parsing and validation share common/src/scenario.cpp
// with `parse_scenario` (one implementation of each rule).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/energy_model.hpp"
#include "rdv/common/rng.hpp"
#include "rdv/common/scenario.hpp"

namespace rdv::common {

/// The UAV and UGV ids a single-pair document's vehicles take in its Fleet.
inline constexpr const char* kSingleUavId = "uav1";
inline constexpr const char* kSingleUgvId = "ugv1";
/// The range of `ugvs[j].chargers`: how many UAVs the UGV recharges at a time.
inline constexpr int kMaxChargers = 100;

/// The seed of UAV `uav`'s streams in a fleet mission or trial of seed `seed`: UAV 0 flies `seed`
/// itself (a one-UAV fleet flies the single pair's draws), UAV i > 0
/// mix64(seed ^ mix64(i)), so that no two UAVs share an energy or decision stream. The planner,
/// the simulator and each UAV agent derive it alike (docs/distributed.md, "Fleets").
inline std::uint64_t fleet_uav_seed(std::uint64_t seed, int uav) {
  return uav == 0 ? seed : mix64(seed ^ mix64(static_cast<std::uint64_t>(uav)));
}

/// The plan ids of fleet UAV `uav`'s rendezvous are this + 1, + 2, ... (MissionConfig::
/// plan_id_base): the UAVs sharing a UGV never share a plan id, a UAV tells its own plans from the
/// others' by plan_id >> 32, and a one-UAV fleet's ids are the single pair's.
inline std::uint64_t fleet_plan_id_base(int uav) { return static_cast<std::uint64_t>(uav) << 32; }

struct FleetUav {
  std::string id;
  UavSpec uav;
  EnergyParams energy;  ///< its own `energy_model`, or the document's
};

struct FleetUgv {
  std::string id;
  UgvSpec ugv;
  int chargers = 1;  ///< UAVs it recharges at a time
};

/// A validated fleet. Construct only through `parse_fleet` / `load_fleet` / `fleet_of`.
struct Fleet {
  std::string name;
  std::string description;
  std::vector<RoadNode> road_nodes;
  std::vector<RoadEdge> road_edges;
  std::vector<FleetUav> uavs;  ///< at least one
  std::vector<FleetUgv> ugvs;  ///< at least one
  double recharge_s = 0.0;
  EnergyParams energy;  ///< the document's `energy_model` (the default of every UAV)
  PlanningSpec planning;  ///< shared: planning.delta is the joint bound on P(any UAV fails)
  /// True for a document in today's form (`uav`, `ugv`): one of each, its canonical form and
  /// hash those of the Scenario it is.
  bool single_form = true;
  /// Content hash (hex FNV-1a 64 of the canonical JSON form without `planning`).
  std::string hash;

  int uav_count() const { return static_cast<int>(uavs.size()); }
  int ugv_count() const { return static_cast<int>(ugvs.size()); }
  /// The single-pair Scenario of UAV `uav` and UGV `ugv` (indices), with the fleet's road
  /// network, recharge time and planning settings and the UAV's energy model. A single-form
  /// fleet's pair(0, 0) is the Scenario of the document (same name, same hash); a fleet-form
  /// pair is named "<name>/<uav id>+<ugv id>" and hashed as a single-pair document.
  Scenario pair(int uav, int ugv) const;
};

/// Parses and validates either form (docs/scenario.md). Throws ScenarioError naming the JSON
/// path and the problem.
Fleet parse_fleet(const nlohmann::json& j);
/// Reads a file and parses it as parse_fleet (the errors of load_scenario, same words).
Fleet load_fleet(const std::filesystem::path& path);
/// The fleet of a single-pair scenario: one UAV "uav1", one UGV "ugv1" with one charger.
Fleet fleet_of(const Scenario& s);
/// The canonical JSON form; parse_fleet(to_json(f)) has the same hash. A single-form fleet is
/// written in the single form (to_json of its Scenario).
nlohmann::json to_json(const Fleet& f);

/// True when `j` is an object in the fleet form (it has `uavs` or `ugvs`); nothing is validated.
bool is_fleet_document(const nlohmann::json& j);
/// True when the file at `path` holds a JSON object in the fleet form; false when it does not,
/// or cannot be read or parsed (load_scenario then reports why).
bool is_fleet_file(const std::filesystem::path& path);

/// The planning overrides of a command line applied to `p` (load_with_overrides' rule).
void apply_overrides(PlanningSpec& p, const ScenarioOverrides& o);

}  // namespace rdv::common
