// Fleet scenarios: the "uavs"/"ugvs" form beside the single form, their validation, canonical
// form and hash, and the single-pair scenarios a fleet builds (common/src/scenario.cpp,
// docs/scenario.md "Fleets").

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "rdv/common/error.hpp"
#include "rdv/common/fleet.hpp"
#include "rdv/common/scenario.hpp"
#include "test_support.hpp"

namespace rdv::common {
namespace {

using nlohmann::json;
using test::scenario_error;
using test::scenario_json;
using test::scenario_path;

/// Runs parse_fleet on `j` and returns the ScenarioError message (a test failure otherwise).
std::string fleet_error(const json& j) {
  try {
    (void)parse_fleet(j);
  } catch (const rdv::ScenarioError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected rdv::ScenarioError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected rdv::ScenarioError, but the fleet was accepted";
  return {};
}

/// toy.json as a fleet: `uavs` copies of its UAV (uav1, uav2, ...) and its UGV as ugv1.
json toy_fleet(int uavs = 2) {
  json t = scenario_json("toy");
  json f = t;
  f.erase("uav");
  f.erase("ugv");
  f["name"] = "toy_fleet";
  f["uavs"] = json::array();
  for (int i = 0; i < uavs; ++i) {
    json u = t["uav"];
    u["id"] = "uav" + std::to_string(i + 1);
    f["uavs"].push_back(u);
  }
  json g = t["ugv"];
  g["id"] = "ugv1";
  f["ugvs"] = json::array({g});
  return f;
}

// ---------------------------------------------------------------------------------------------
// The single form is a fleet of one UAV and one UGV, with the same scenario and hash.

TEST(FleetSingleForm, ShippedSinglePairScenariosHashAsOnMain) {
  // The hashes `rdv_plan validate` printed on main before fleets existed (2026-12-22).
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"toy", "aa89d1d3a0be807a"},
      {"isr_paper", "d1eed3f9ed9b556e"},
      {"isr_paper_short", "7a42cebefa12a7dd"},
      {"grid42", "2a6b396b04b00d86"},
  };
  for (const auto& [name, hash] : expected) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(scenario_path(name));
    EXPECT_EQ(s.hash, hash);
    const Fleet f = load_fleet(scenario_path(name));
    EXPECT_TRUE(f.single_form);
    EXPECT_EQ(f.hash, hash);
    EXPECT_EQ(to_json(f), to_json(s));
    const Scenario p = f.pair(0, 0);
    EXPECT_EQ(p.name, s.name);
    EXPECT_EQ(p.hash, hash);
    EXPECT_EQ(to_json(p), to_json(s));
  }
}

TEST(FleetSingleForm, OneOfEachWithTheDefaultIds) {
  const Fleet f = parse_fleet(scenario_json("toy"));
  ASSERT_EQ(f.uav_count(), 1);
  ASSERT_EQ(f.ugv_count(), 1);
  EXPECT_EQ(f.uavs[0].id, "uav1");
  EXPECT_EQ(f.ugvs[0].id, "ugv1");
  EXPECT_EQ(f.ugvs[0].chargers, 1);
  const Fleet g = fleet_of(parse_scenario(scenario_json("toy")));
  EXPECT_EQ(to_json(g), to_json(f));
  EXPECT_EQ(g.hash, f.hash);
}

TEST(FleetSingleForm, ErrorsAreThoseOfParseScenario) {
  json j = scenario_json("toy");
  j["uav"]["tour"][3] = 9;
  EXPECT_EQ(fleet_error(j), scenario_error(j));
  EXPECT_EQ(fleet_error(j), "uav.tour[3]: unknown task point index 9 (there are 5)");
}

// ---------------------------------------------------------------------------------------------
// The fleet form.

TEST(FleetForm, ParsesEveryVehicle) {
  json j = toy_fleet(2);
  j["ugvs"][0]["chargers"] = 2;
  const Fleet f = parse_fleet(j);
  EXPECT_FALSE(f.single_form);
  ASSERT_EQ(f.uav_count(), 2);
  ASSERT_EQ(f.ugv_count(), 1);
  EXPECT_EQ(f.uavs[1].id, "uav2");
  EXPECT_EQ(f.uavs[1].uav.tour, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(f.ugvs[0].chargers, 2);
  EXPECT_EQ(f.hash.size(), 16u);
  EXPECT_DOUBLE_EQ(f.uavs[1].energy.weight_mean_kg, 2.3);  // the shared model
}

TEST(FleetForm, ParseScenarioRejectsAFleetAfterValidatingIt) {
  EXPECT_EQ(scenario_error(toy_fleet(2)),
            "(root): a fleet of 2 UAVs and 1 UGV (\"uavs\", \"ugvs\"), where one UAV and one UGV (\"uav\", \"ugv\") are "
            "read: this command takes one pair; fleets are read by rdv_plan validate, simulate, evaluate, compare, "
            "sweep and render, by rdv_planner and by the agents (docs/scenario.md, \"Fleets\")");
  json bad = toy_fleet(2);
  bad["uavs"][1]["battery_j"] = -1.0;
  EXPECT_EQ(scenario_error(bad), "uavs[1].battery_j: must be > 0, got -1.0");
}

TEST(FleetForm, PairIsTheSinglePairScenarioOfOneUavAndOneUgv) {
  json j = toy_fleet(2);
  j["uavs"][1]["battery_j"] = 70000.0;
  j["uavs"][1]["energy_model"] = j["energy_model"];
  j["uavs"][1]["energy_model"]["weight_kg"]["mean"] = 2.0;
  const Fleet f = parse_fleet(j);
  const Scenario p = f.pair(1, 0);
  EXPECT_EQ(p.name, "toy_fleet/uav2+ugv1");
  EXPECT_DOUBLE_EQ(p.uav.battery_j, 70000.0);
  EXPECT_DOUBLE_EQ(p.energy.weight_mean_kg, 2.0);  // its own energy model
  EXPECT_DOUBLE_EQ(f.pair(0, 0).energy.weight_mean_kg, 2.3);
  // A valid single-pair document of its own, with the same hash.
  const Scenario again = parse_scenario(to_json(p));
  EXPECT_EQ(again.hash, p.hash);
  EXPECT_EQ(to_json(again), to_json(p));
  EXPECT_THROW((void)f.pair(2, 0), InputError);
  EXPECT_THROW((void)f.pair(0, 1), InputError);
}

TEST(FleetCanonical, RoundTripsWithTheSameHash) {
  json j = toy_fleet(3);
  j["ugvs"].push_back(j["ugvs"][0]);
  j["ugvs"][1]["id"] = "ugv2";
  j["ugvs"][1]["start_node"] = "n3";
  j["ugvs"][1]["chargers"] = 3;
  j["uavs"][2]["energy_model"] = j["energy_model"];
  j["uavs"][2]["energy_model"]["wind_speed_weibull"]["scale_mps"] = 2.0;
  const Fleet f = parse_fleet(j);
  const Fleet g = parse_fleet(to_json(f));
  EXPECT_EQ(g.hash, f.hash);
  EXPECT_EQ(to_json(g), to_json(f));
  EXPECT_EQ(g.ugvs[1].chargers, 3);
  EXPECT_DOUBLE_EQ(g.uavs[2].energy.wind_scale_mps, 2.0);
}

TEST(FleetCanonical, HashCoversTheFleetButNotPlanning) {
  const std::string base = parse_fleet(toy_fleet(2)).hash;
  auto hash_with = [](const std::function<void(json&)>& change) {
    json j = toy_fleet(2);
    change(j);
    return parse_fleet(j).hash;
  };
  EXPECT_EQ(hash_with([](json& j) { j["planning"]["delta"] = 0.3; }), base);
  EXPECT_EQ(hash_with([](json& j) { j["ugvs"][0]["chargers"] = 1; }), base);  // the default, written out
  // A UAV's own energy model equal to the shared one is the same fleet.
  EXPECT_EQ(hash_with([](json& j) { j["uavs"][0]["energy_model"] = j["energy_model"]; }), base);
  EXPECT_NE(hash_with([](json& j) { j["uavs"][1]["tour"] = {0, 1, 2, 3}; }), base);
  EXPECT_NE(hash_with([](json& j) { j["uavs"][1]["id"] = "uav9"; }), base);
  EXPECT_NE(hash_with([](json& j) { j["ugvs"][0]["chargers"] = 2; }), base);
  EXPECT_NE(hash_with([](json& j) { j["ugvs"][0]["start_node"] = "n3"; }), base);
  EXPECT_NE(hash_with([](json& j) { j["uavs"][1]["energy_model"] = j["energy_model"];
                                    j["uavs"][1]["energy_model"]["weight_kg"]["std"] = 0.1; }),
            base);
  EXPECT_NE(hash_with([](json& j) { j["uavs"].push_back(j["uavs"][0]); j["uavs"][2]["id"] = "uav3"; }), base);
  // A one-UAV one-UGV fleet document is not hashed as its single form (the form is kept).
  EXPECT_NE(parse_fleet(toy_fleet(1)).hash, parse_scenario(scenario_json("toy")).hash);
}

// ---------------------------------------------------------------------------------------------
// Validation: every message names the JSON path.

TEST(FleetValidation, BothForms) {
  json j = toy_fleet(2);
  j["uav"] = scenario_json("toy")["uav"];
  const std::string msg =
      "(root): holds both the single form (\"uav\", \"ugv\") and the fleet form (\"uavs\", \"ugvs\"): a scenario "
      "lists one UAV and one UGV, or a fleet, not both";
  EXPECT_EQ(fleet_error(j), msg);
  EXPECT_EQ(scenario_error(j), msg);
  json k = scenario_json("toy");
  k["ugvs"] = json::array();
  EXPECT_EQ(fleet_error(k), msg);
}

TEST(FleetValidation, DuplicateIds) {
  json j = toy_fleet(2);
  j["uavs"][1]["id"] = "uav1";
  EXPECT_EQ(fleet_error(j), "uavs[1].id: duplicate vehicle id \"uav1\" (also uavs[0].id)");
  json k = toy_fleet(2);
  k["ugvs"][0]["id"] = "uav2";  // ids are unique over the whole fleet
  EXPECT_EQ(fleet_error(k), "ugvs[0].id: duplicate vehicle id \"uav2\" (also uavs[1].id)");
}

TEST(FleetValidation, IdsFollowTheIdentifierRule) {
  json j = toy_fleet(2);
  j["uavs"][1]["id"] = "uav 2";
  EXPECT_EQ(fleet_error(j), "uavs[1].id: may hold only A-Z a-z 0-9 _ . - (got \" \")");
  j["uavs"][1]["id"] = "";
  EXPECT_EQ(fleet_error(j), "uavs[1].id: must be 1 to 64 characters, got 0");
  j["uavs"][1]["id"] = std::string(65, 'a');
  EXPECT_EQ(fleet_error(j), "uavs[1].id: must be 1 to 64 characters, got 65");
  j["uavs"][1]["id"] = std::string(64, 'a');
  EXPECT_NO_THROW((void)parse_fleet(j));
  j["uavs"][1].erase("id");
  EXPECT_EQ(fleet_error(j), "uavs[1].id: missing required field");
  json k = toy_fleet(1);
  k["ugvs"][0]["id"] = 7;
  EXPECT_EQ(fleet_error(k), "ugvs[0].id: expected a string, got a number");
}

TEST(FleetValidation, BadTourIndexInTheSecondUav) {
  json j = toy_fleet(2);
  j["uavs"][1]["tour"][3] = 7;
  EXPECT_EQ(fleet_error(j), "uavs[1].tour[3]: unknown task point index 7 (there are 5)");
}

TEST(FleetValidation, EmptyOrMissingVehicleLists) {
  json j = toy_fleet(2);
  j["uavs"] = json::array();
  EXPECT_EQ(fleet_error(j), "uavs: must not be empty: a fleet has at least one UAV");
  json k = toy_fleet(2);
  k["ugvs"] = json::array();
  EXPECT_EQ(fleet_error(k), "ugvs: must not be empty: a fleet has at least one UGV");
  json m = toy_fleet(2);
  m.erase("ugvs");
  EXPECT_EQ(fleet_error(m), "ugvs: missing required field");
  json n = toy_fleet(2);
  n["uavs"] = json::object();
  EXPECT_EQ(fleet_error(n), "uavs: expected an array, got an object");
  json o = toy_fleet(2);
  o["uavs"][0] = 3;
  EXPECT_EQ(fleet_error(o), "uavs[0]: expected an object, got a number");
}

TEST(FleetValidation, EachUgvRouteOnTheSharedRoadNetwork) {
  json j = toy_fleet(1);
  j["ugvs"].push_back(j["ugvs"][0]);
  j["ugvs"][1]["id"] = "ugv2";
  j["ugvs"][1]["task_nodes"] = {"n1", "r99"};
  EXPECT_EQ(fleet_error(j), "ugvs[1].task_nodes[1]: unknown road node \"r99\"");
  j["ugvs"][1]["task_nodes"] = {"n1", "n1"};
  EXPECT_EQ(fleet_error(j), "ugvs[1].task_nodes[0]: consecutive task nodes must differ (the patrol is cyclic)");
  j["road_network"]["nodes"].push_back({{"id", "n5"}, {"x", 9000.0}, {"y", 9000.0}});
  j["ugvs"][1]["task_nodes"] = {"n1", "n5"};
  EXPECT_EQ(fleet_error(j),
            "ugvs[1].task_nodes[1]: road node \"n5\" is unreachable from the start node \"n0\" on the road network");
}

TEST(FleetValidation, Chargers) {
  json j = toy_fleet(1);
  j["ugvs"][0]["chargers"] = 0;
  EXPECT_EQ(fleet_error(j), "ugvs[0].chargers: must be in [1, 100]");
  j["ugvs"][0]["chargers"] = 101;
  EXPECT_EQ(fleet_error(j), "ugvs[0].chargers: must be in [1, 100]");
  j["ugvs"][0]["chargers"] = 1.5;
  EXPECT_EQ(fleet_error(j), "ugvs[0].chargers: expected an integer, got a number");
  j["ugvs"][0]["chargers"] = 100;
  EXPECT_NO_THROW((void)parse_fleet(j));
}

TEST(FleetValidation, UnknownFieldsAndOwnEnergyModels) {
  json j = toy_fleet(2);
  j["uavs"][1]["colour"] = "red";
  EXPECT_EQ(fleet_error(j), "uavs[1].colour: unknown field");
  json k = toy_fleet(2);
  k["ugvs"][0]["charger"] = 2;
  EXPECT_EQ(fleet_error(k), "ugvs[0].charger: unknown field");
  json m = toy_fleet(2);
  m["uavs"][1]["energy_model"] = m["energy_model"];
  m["uavs"][1]["energy_model"]["weight_kg"].erase("mean");
  EXPECT_EQ(fleet_error(m), "uavs[1].energy_model.weight_kg.mean: missing required field");
  json n = toy_fleet(2);
  n["uavs"][0]["energy_model"] = n["energy_model"];
  n["uavs"][0]["energy_model"]["power_coefficients"] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_EQ(fleet_error(n).rfind("uavs[0].energy_model.power_coefficients: the power P(v, w) falls to 0 W", 0), 0u)
      << fleet_error(n);
  json o = toy_fleet(2);
  o["energy_model"]["power_coefficients"] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const std::string msg = fleet_error(o);
  EXPECT_EQ(msg.rfind("energy_model.power_coefficients: the power P(v, w) falls to 0 W", 0), 0u) << msg;
  EXPECT_NE(msg.find("(at the speeds of uavs[0], which flies this model)"), std::string::npos) << msg;
  json p = toy_fleet(2);
  p.erase("energy_model");
  EXPECT_EQ(fleet_error(p), "energy_model: missing required field");
}

// ---------------------------------------------------------------------------------------------
// The shipped fleet scenarios.

TEST(FleetShipped, IsrFleet3x2SplitsThePapersCaseStudy) {
  const Fleet f = load_fleet(scenario_path("isr_fleet_3x2"));
  const Scenario paper = load_scenario(scenario_path("isr_paper"));
  ASSERT_EQ(f.uav_count(), 3);
  ASSERT_EQ(f.ugv_count(), 2);
  EXPECT_EQ(f.road_nodes.size(), paper.road_nodes.size());
  EXPECT_EQ(f.road_edges.size(), paper.road_edges.size());
  const Vec2 start = paper.tour_point(0);
  // The paper's 18 task points after the start, in contiguous thirds of its tour (uav1 the
  // first, uav2 the last, uav3 the middle one), each from the start and back.
  const int order[3] = {0, 2, 1};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(f.uavs[static_cast<std::size_t>(i)].id);
    const Scenario p = f.pair(i, 0);
    ASSERT_EQ(p.legs(), 7);
    EXPECT_EQ(p.tour_point(0).x, start.x);
    EXPECT_EQ(p.tour_point(0).y, start.y);
    EXPECT_EQ(p.tour_point(7).x, start.x);
    EXPECT_EQ(p.tour_point(7).y, start.y);
    for (int k = 1; k <= 6; ++k) {
      const Vec2 want = paper.tour_point(order[i] * 6 + k);
      EXPECT_EQ(p.tour_point(k).x, want.x) << k;
      EXPECT_EQ(p.tour_point(k).y, want.y) << k;
    }
    EXPECT_DOUBLE_EQ(p.uav.battery_j, paper.uav.battery_j);
  }
  EXPECT_EQ(f.ugvs[0].ugv.task_nodes, paper.ugv.task_nodes);  // the paper's patrol
  EXPECT_EQ(f.ugvs[0].ugv.start_node, paper.ugv.start_node);
  EXPECT_EQ(f.road_nodes[static_cast<std::size_t>(f.ugvs[1].ugv.start_node)].id, "r32");
}

TEST(FleetShipped, Fleet8x3) {
  const Fleet f = load_fleet(scenario_path("fleet_8x3"));
  EXPECT_EQ(f.uav_count(), 8);
  EXPECT_EQ(f.ugv_count(), 3);
  EXPECT_EQ(f.road_nodes.size(), 42u);
  std::set<std::string> ids;
  for (const auto& u : f.uavs) ids.insert(u.id);
  for (const auto& g : f.ugvs) ids.insert(g.id);
  EXPECT_EQ(ids.size(), 11u);
  for (int i = 0; i < 8; ++i) EXPECT_GE(f.pair(i, i % 3).legs(), 6);
}

TEST(FleetShipped, LoadFleetNamesTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("rdv_fleet_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "bad_fleet.json";
  json j = toy_fleet(2);
  j["uavs"][1]["tour"][3] = 7;
  std::ofstream(path) << j.dump();
  try {
    (void)load_fleet(path);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": uavs[1].tour[3]: unknown task point index 7 (there are 5)");
  }
  EXPECT_TRUE(is_fleet_file(path));
  EXPECT_FALSE(is_fleet_file(scenario_path("toy")));
  EXPECT_FALSE(is_fleet_file(dir / "missing.json"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rdv::common
