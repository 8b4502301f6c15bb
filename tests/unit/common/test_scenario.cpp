// Scenario parsing, validation, canonical form and hash (common/src/scenario.cpp).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "test_support.hpp"

namespace rdv::common {
namespace {

using nlohmann::json;
using test::scenario_error;
using test::scenario_json;
using test::scenario_path;
using ::testing::HasSubstr;
using ::testing::StartsWith;

/// Expects `j` to be rejected with one ScenarioError whose message is
/// "<path>: ...<problem>...".
void expect_rejected(const json& j, const std::string& path, const std::string& problem) {
  const std::string msg = scenario_error(j);
  EXPECT_THAT(msg, StartsWith(path + ": ")) << "message: " << msg;
  EXPECT_THAT(msg, HasSubstr(problem)) << "message: " << msg;
}

json toy() { return scenario_json("toy"); }

// ---------------------------------------------------------------------------------------------
// Shipped scenarios.

TEST(ScenarioLoad, AllShippedScenariosLoad) {
  for (const char* name : {"toy", "isr_paper", "isr_paper_short"}) {
    SCOPED_TRACE(name);
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario(scenario_path(name)));
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.hash.size(), 16u);
    EXPECT_EQ(s.hash.find_first_not_of("0123456789abcdef"), std::string::npos) << s.hash;
  }
}

TEST(ScenarioLoad, IsrPaperMatchesThePaper) {
  const Scenario s = load_scenario(scenario_path("isr_paper"));
  EXPECT_EQ(s.legs(), 19);
  EXPECT_NEAR(s.tour_length_m(), 60956.0, 1.0);  // the paper's 61.0 km
  EXPECT_EQ(s.road_nodes.size(), 34u);
  EXPECT_EQ(s.road_edges.size(), 33u);  // a tree
  EXPECT_EQ(s.uav.task_points.size(), 19u);
  EXPECT_EQ(s.uav.tour.front(), s.uav.tour.back());  // closed tour
  EXPECT_DOUBLE_EQ(s.uav.battery_j, 240000.0);
  EXPECT_DOUBLE_EQ(s.uav.speed_be_mps, 9.8);
  EXPECT_DOUBLE_EQ(s.uav.speed_br_mps, 14.0);
  EXPECT_DOUBLE_EQ(s.ugv.speed_mps, 4.5);
  EXPECT_DOUBLE_EQ(s.recharge_s, 300.0);
  ASSERT_EQ(s.ugv.task_nodes.size(), 3u);
  EXPECT_EQ(s.road_nodes[static_cast<std::size_t>(s.ugv.task_nodes[0])].id, "r16");
  EXPECT_EQ(s.road_nodes[static_cast<std::size_t>(s.ugv.task_nodes[1])].id, "r14");
  EXPECT_EQ(s.road_nodes[static_cast<std::size_t>(s.ugv.task_nodes[2])].id, "r32");
  EXPECT_EQ(s.road_nodes[static_cast<std::size_t>(s.ugv.start_node)].id, "r16");
  const EnergyParams dflt;
  for (std::size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(s.energy.b[i], dflt.b[i]) << "b" << i;
  EXPECT_DOUBLE_EQ(s.energy.weight_mean_kg, 2.3);
  EXPECT_DOUBLE_EQ(s.energy.weight_sd_kg, 0.05);
  EXPECT_DOUBLE_EQ(s.energy.wind_scale_mps, 1.5);
  EXPECT_DOUBLE_EQ(s.energy.wind_shape, 3.0);
}

TEST(ScenarioLoad, IsrPaperShortHas11Legs) {
  const Scenario s = load_scenario(scenario_path("isr_paper_short"));
  const Scenario full = load_scenario(scenario_path("isr_paper"));
  EXPECT_EQ(s.legs(), 11);
  EXPECT_EQ(s.road_nodes.size(), full.road_nodes.size());
  EXPECT_NE(s.hash, full.hash);
  // The short tour is a prefix of the long one's points.
  for (int k = 0; k <= s.legs(); ++k) EXPECT_EQ(s.uav.tour[static_cast<std::size_t>(k)], full.uav.tour[static_cast<std::size_t>(k)]);
}

TEST(ScenarioLoad, ToyContents) {
  const Scenario s = load_scenario(scenario_path("toy"));
  EXPECT_EQ(s.legs(), 4);
  EXPECT_EQ(s.road_nodes.size(), 5u);
  EXPECT_EQ(s.node_index("n3"), 3);
  EXPECT_EQ(s.node_index("nope"), -1);
  ASSERT_EQ(s.road_edges.size(), 4u);
  EXPECT_DOUBLE_EQ(s.road_edges[3].length_m, 1000.0);  // n2-n4, a Euclidean length
  EXPECT_EQ(s.planning.battery_levels, 21);
  EXPECT_EQ(s.planning.ugv_position_model, UgvPositionModel::kExact);
  // Tour: (0,500) (1500,1500) (3000,1500) (3000,-500) (1000,-800).
  const double expected = std::hypot(1500.0, 1000.0) + 1500.0 + 2000.0 + std::hypot(2000.0, 300.0);
  EXPECT_NEAR(s.tour_length_m(), expected, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Canonical form and hash.

TEST(ScenarioCanonical, ToJsonRoundTripsWithTheSameHash) {
  for (const char* name : {"toy", "isr_paper", "isr_paper_short"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(scenario_path(name));
    const json canon = to_json(s);
    const Scenario back = parse_scenario(canon);
    EXPECT_EQ(back.hash, s.hash);
    EXPECT_EQ(to_json(back), canon);
    EXPECT_EQ(back.legs(), s.legs());
    EXPECT_EQ(back.ugv.task_nodes, s.ugv.task_nodes);
    EXPECT_EQ(back.ugv.start_node, s.ugv.start_node);
    EXPECT_EQ(back.planning.battery_levels, s.planning.battery_levels);
    EXPECT_DOUBLE_EQ(back.planning.delta, s.planning.delta);
    // The text form survives a dump/parse cycle too (doubles print round-trip exactly).
    EXPECT_EQ(parse_scenario(json::parse(canon.dump())).hash, s.hash);
  }
}

TEST(ScenarioCanonical, HashIgnoresPlanningBlock) {
  const json base = toy();
  const std::string h = parse_scenario(base).hash;

  json no_planning = base;
  no_planning.erase("planning");
  EXPECT_EQ(parse_scenario(no_planning).hash, h);

  json other_planning = base;
  other_planning["planning"] = {{"delta", 0.02},
                                {"battery_levels", 301},
                                {"ugv_position_resolution_m", 5.0},
                                {"ugv_position_model", "snap_to_node"}};
  const Scenario s = parse_scenario(other_planning);
  EXPECT_EQ(s.hash, h);
  EXPECT_DOUBLE_EQ(s.planning.delta, 0.02);
  EXPECT_EQ(s.planning.battery_levels, 301);
  EXPECT_DOUBLE_EQ(s.planning.ugv_position_resolution_m, 5.0);
  EXPECT_EQ(s.planning.ugv_position_model, UgvPositionModel::kSnapToNode);
}

TEST(ScenarioCanonical, HashChangesWithGeometryAndPhysics) {
  const json base = toy();
  const std::string h = parse_scenario(base).hash;

  json moved_node = base;
  moved_node["road_network"]["nodes"][4]["x"] = 2000.5;
  EXPECT_NE(parse_scenario(moved_node).hash, h);

  json moved_point = base;
  moved_point["uav"]["task_points"][2][1] = 1501.0;
  EXPECT_NE(parse_scenario(moved_point).hash, h);

  json other_tour = base;
  other_tour["uav"]["tour"] = {0, 2, 1, 3, 4};
  EXPECT_NE(parse_scenario(other_tour).hash, h);

  json other_battery = base;
  other_battery["uav"]["battery_j"] = 60001.0;
  EXPECT_NE(parse_scenario(other_battery).hash, h);

  json other_tasks = base;
  other_tasks["ugv"]["task_nodes"] = {"n0", "n4"};
  EXPECT_NE(parse_scenario(other_tasks).hash, h);

  // Integer and floating spellings of the same value are the same scenario.
  json int_spelling = base;
  int_spelling["road_network"]["nodes"][1]["x"] = 1000;
  EXPECT_EQ(parse_scenario(int_spelling).hash, h);
}

TEST(ScenarioCanonical, PlanningDefaults) {
  json j = toy();
  j.erase("planning");
  j.erase("description");
  const Scenario s = parse_scenario(j);
  EXPECT_EQ(s.description, "");
  EXPECT_DOUBLE_EQ(s.planning.delta, 0.1);
  EXPECT_EQ(s.planning.battery_levels, 101);
  EXPECT_DOUBLE_EQ(s.planning.ugv_position_resolution_m, 1.0);
  EXPECT_EQ(s.planning.ugv_position_model, UgvPositionModel::kExact);
  EXPECT_STREQ(to_string(UgvPositionModel::kExact), "exact");
  EXPECT_STREQ(to_string(UgvPositionModel::kSnapToNode), "snap_to_node");

  // A partial block keeps the defaults of the fields it leaves out.
  j["planning"] = {{"delta", 0.05}};
  const Scenario p = parse_scenario(j);
  EXPECT_DOUBLE_EQ(p.planning.delta, 0.05);
  EXPECT_EQ(p.planning.battery_levels, 101);
  EXPECT_DOUBLE_EQ(p.planning.ugv_position_resolution_m, 1.0);
  EXPECT_EQ(p.planning.ugv_position_model, UgvPositionModel::kExact);

  // The canonical form fills every default in.
  const json canon = to_json(s);
  EXPECT_EQ(canon.at("planning").at("battery_levels"), 101);
  EXPECT_EQ(canon.at("planning").at("ugv_position_model"), "exact");
  EXPECT_EQ(canon.at("description"), "");
}

TEST(ScenarioCanonical, DeltaBoundsAreInclusive) {
  for (double d : {0.0, 1.0}) {
    json j = toy();
    j["planning"]["delta"] = d;
    EXPECT_DOUBLE_EQ(parse_scenario(j).planning.delta, d);
  }
}

// ---------------------------------------------------------------------------------------------
// Validation: each bad input gives one ScenarioError naming the JSON path and the problem.

TEST(ScenarioValidation, RootMustBeAnObject) {
  expect_rejected(json::array(), "(root)", "expected an object, got an array");
}

TEST(ScenarioValidation, MissingField) {
  {
    json j = toy();
    j.erase("name");
    expect_rejected(j, "name", "missing required field");
  }
  {
    json j = toy();
    j["uav"].erase("battery_j");
    expect_rejected(j, "uav.battery_j", "missing required field");
  }
  {
    json j = toy();
    j["road_network"]["nodes"][1].erase("x");
    expect_rejected(j, "road_network.nodes[1].x", "missing required field");
  }
  {
    json j = toy();
    j["energy_model"]["wind_speed_weibull"].erase("shape");
    expect_rejected(j, "energy_model.wind_speed_weibull.shape", "missing required field");
  }
  {
    json j = toy();
    j.erase("recharge_s");
    expect_rejected(j, "recharge_s", "missing required field");
  }
  {
    json j = toy();
    j["ugv"].erase("start_node");
    expect_rejected(j, "ugv.start_node", "missing required field");
  }
  {
    json j = toy();
    j.erase("energy_model");  // required: there is no default energy model
    expect_rejected(j, "energy_model", "missing required field");
  }
}

TEST(ScenarioValidation, WrongType) {
  {
    json j = toy();
    j["uav"]["battery_j"] = "a lot";
    expect_rejected(j, "uav.battery_j", "expected a number, got a string");
  }
  {
    json j = toy();
    j["ugv"]["task_nodes"] = "n0";
    expect_rejected(j, "ugv.task_nodes", "expected an array, got a string");
  }
  {
    json j = toy();
    j["ugv"]["task_nodes"][1] = 3;
    expect_rejected(j, "ugv.task_nodes[1]", "expected a string, got a number");
  }
  {
    json j = toy();
    j["road_network"]["nodes"][0] = 5;
    expect_rejected(j, "road_network.nodes[0]", "expected an object, got a number");
  }
  {
    json j = toy();
    j["uav"]["tour"][1] = 1.5;
    expect_rejected(j, "uav.tour[1]", "expected an integer, got a number");
  }
  {
    json j = toy();
    j["uav"]["tour"][2] = true;
    expect_rejected(j, "uav.tour[2]", "expected an integer, got a boolean");
  }
  {
    json j = toy();
    j["name"] = nullptr;
    expect_rejected(j, "name", "expected a string, got null");
  }
  {
    json j = toy();
    j["description"] = 42;
    expect_rejected(j, "description", "expected a string, got a number");
  }
  {
    json j = toy();
    j["energy_model"] = "paper";
    expect_rejected(j, "energy_model", "expected an object, got a string");
  }
  {
    json j = toy();
    j["planning"] = json::array();
    expect_rejected(j, "planning", "expected an object, got an array");
  }
  {
    json j = toy();
    j["planning"]["battery_levels"] = 21.5;
    expect_rejected(j, "planning.battery_levels", "expected an integer, got a number");
  }
  {
    json j = toy();
    j["uav"]["task_points"][1] = {1.0, 2.0, 3.0};
    expect_rejected(j, "uav.task_points[1]", "expected a point [x, y]");
  }
  {
    json j = toy();
    j["road_network"]["edges"][0] = "n0-n1";
    expect_rejected(j, "road_network.edges[0]", "expected a pair of road node ids");
  }
}

TEST(ScenarioValidation, NonFiniteNumbers) {
  {
    json j = toy();
    j["uav"]["speed_best_range_mps"] = NAN;
    expect_rejected(j, "uav.speed_best_range_mps", "must be finite");
  }
  {
    json j = toy();
    j["road_network"]["nodes"][2]["x"] = INFINITY;
    expect_rejected(j, "road_network.nodes[2].x", "must be finite");
  }
  {
    json j = toy();
    j["uav"]["task_points"][1][0] = -INFINITY;
    expect_rejected(j, "uav.task_points[1][0]", "must be finite");
  }
  {
    json j = toy();
    j["planning"]["delta"] = NAN;
    expect_rejected(j, "planning.delta", "must be finite");
  }
  {
    json j = toy();
    j["energy_model"]["power_coefficients"][3] = NAN;
    expect_rejected(j, "energy_model.power_coefficients[3]", "must be finite");
  }
  {
    json j = toy();
    j["energy_model"]["weight_kg"]["std"] = INFINITY;
    expect_rejected(j, "energy_model.weight_kg.std", "must be finite");
  }
  {
    json j = toy();
    j["recharge_s"] = INFINITY;
    expect_rejected(j, "recharge_s", "must be finite");
  }
}

TEST(ScenarioValidation, NonPositiveSpeedsBatteryRecharge) {
  struct Case {
    json::json_pointer ptr;
    double value;
    std::string path;
  };
  const Case cases[] = {
      {json::json_pointer("/ugv/speed_mps"), 0.0, "ugv.speed_mps"},
      {json::json_pointer("/ugv/speed_mps"), -4.5, "ugv.speed_mps"},
      {json::json_pointer("/uav/speed_best_endurance_mps"), 0.0, "uav.speed_best_endurance_mps"},
      {json::json_pointer("/uav/speed_best_range_mps"), -14.0, "uav.speed_best_range_mps"},
      {json::json_pointer("/uav/battery_j"), 0.0, "uav.battery_j"},
      {json::json_pointer("/uav/battery_j"), -1.0, "uav.battery_j"},
      {json::json_pointer("/recharge_s"), 0.0, "recharge_s"},
      {json::json_pointer("/recharge_s"), -300.0, "recharge_s"},
      {json::json_pointer("/energy_model/weight_kg/mean"), 0.0, "energy_model.weight_kg.mean"},
      {json::json_pointer("/energy_model/wind_speed_weibull/scale_mps"), -1.5, "energy_model.wind_speed_weibull.scale_mps"},
      {json::json_pointer("/energy_model/wind_speed_weibull/shape"), 0.0, "energy_model.wind_speed_weibull.shape"},
      {json::json_pointer("/planning/ugv_position_resolution_m"), 0.0, "planning.ugv_position_resolution_m"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.path + " = " + std::to_string(c.value));
    json j = toy();
    j[c.ptr] = c.value;
    expect_rejected(j, c.path, "must be > 0, got " + json(c.value).dump());
  }
  json j = toy();
  j["energy_model"]["weight_kg"]["std"] = -0.01;
  expect_rejected(j, "energy_model.weight_kg.std", "must be >= 0");
  j["energy_model"]["weight_kg"]["std"] = 0.0;  // a deterministic weight is allowed
  EXPECT_NO_THROW(parse_scenario(j));
}

TEST(ScenarioValidation, DeltaOutsideUnitInterval) {
  for (double d : {-0.1, 1.5, -1e-12, 1.0 + 1e-12}) {
    SCOPED_TRACE(d);
    json j = toy();
    j["planning"]["delta"] = d;
    expect_rejected(j, "planning.delta", "must be in [0, 1]");
  }
}

TEST(ScenarioValidation, OtherPlanningValues) {
  {
    json j = toy();
    j["planning"]["battery_levels"] = 1;
    expect_rejected(j, "planning.battery_levels", "must be in [2, 100000]");
  }
  {
    json j = toy();
    j["planning"]["battery_levels"] = 100001;
    expect_rejected(j, "planning.battery_levels", "must be in [2, 100000]");
  }
  {
    json j = toy();
    j["planning"]["ugv_position_model"] = "nearest";
    expect_rejected(j, "planning.ugv_position_model", "expected \"exact\" or \"snap_to_node\", got \"nearest\"");
  }
}

TEST(ScenarioValidation, TourOfFewerThanTwoPoints) {
  {
    json j = toy();
    j["uav"]["tour"] = {0};
    expect_rejected(j, "uav.tour", "a tour needs at least 2 points, got 1");
  }
  {
    json j = toy();
    j["uav"]["tour"] = json::array();
    expect_rejected(j, "uav.tour", "a tour needs at least 2 points, got 0");
  }
  json two = toy();
  two["uav"]["tour"] = {0, 1};
  EXPECT_EQ(parse_scenario(two).legs(), 1);
}

TEST(ScenarioValidation, TourIndexOutOfRange) {
  {
    json j = toy();
    j["uav"]["tour"][3] = 5;  // there are 5 task points: 0..4
    expect_rejected(j, "uav.tour[3]", "unknown task point index 5 (there are 5)");
  }
  {
    json j = toy();
    j["uav"]["tour"][0] = -1;
    expect_rejected(j, "uav.tour[0]", "index out of range: -1");
  }
}

TEST(ScenarioValidation, DuplicateRoadNodeId) {
  json j = toy();
  j["road_network"]["nodes"][3]["id"] = "n1";
  expect_rejected(j, "road_network.nodes[3].id", "duplicate road node id \"n1\"");
}

TEST(ScenarioValidation, EmptyNamesAndLists) {
  {
    json j = toy();
    j["name"] = "";
    expect_rejected(j, "name", "must not be empty");
  }
  {
    json j = toy();
    j["road_network"]["nodes"][2]["id"] = "";
    expect_rejected(j, "road_network.nodes[2].id", "must not be empty");
  }
  {
    json j = toy();
    j["road_network"]["nodes"] = json::array();
    expect_rejected(j, "road_network.nodes", "must not be empty");
  }
  {
    json j = toy();
    j["ugv"]["task_nodes"] = json::array();
    expect_rejected(j, "ugv.task_nodes", "must not be empty");
  }
}

TEST(ScenarioValidation, UnknownRoadNodeInEdge) {
  json j = toy();
  j["road_network"]["edges"][1][1] = "zz";
  expect_rejected(j, "road_network.edges[1][1]", "unknown road node \"zz\"");
}

TEST(ScenarioValidation, UnknownRoadNodeInTaskNodes) {
  json j = toy();
  j["ugv"]["task_nodes"] = {"n0", "n3", "r99"};
  expect_rejected(j, "ugv.task_nodes[2]", "unknown road node \"r99\"");
  // The exact message of docs/scenario.md.
  EXPECT_EQ(scenario_error(j), "ugv.task_nodes[2]: unknown road node \"r99\"");
}

TEST(ScenarioValidation, UnknownStartNode) {
  json j = toy();
  j["ugv"]["start_node"] = "nX";
  expect_rejected(j, "ugv.start_node", "unknown road node \"nX\"");
}

TEST(ScenarioValidation, BadEdges) {
  {
    json j = toy();
    j["road_network"]["edges"][0] = {"n1", "n1"};
    expect_rejected(j, "road_network.edges[0]", "an edge must join two different nodes");
  }
  {
    json j = toy();
    j["road_network"]["edges"].push_back({"n1", "n0"});  // same as edges[0], reversed
    expect_rejected(j, "road_network.edges[4]", "duplicate edge");
  }
  {
    json j = toy();
    j["road_network"]["nodes"].push_back({{"id", "n5"}, {"x", 1000.0}, {"y", 0.0}});  // on top of n1
    j["road_network"]["edges"].push_back({"n1", "n5"});
    expect_rejected(j, "road_network.edges[4]", "edge joins two nodes at the same position");
  }
}

TEST(ScenarioValidation, ConsecutiveEqualTaskNodes) {
  json j = toy();
  j["ugv"]["task_nodes"] = {"n0", "n3", "n3"};
  expect_rejected(j, "ugv.task_nodes[1]", "consecutive task nodes must differ");
  j["ugv"]["task_nodes"] = {"n0", "n3", "n0"};  // the last one wraps around to the first
  expect_rejected(j, "ugv.task_nodes[2]", "consecutive task nodes must differ");
}

TEST(ScenarioValidation, UnreachableTaskNode) {
  json j = toy();
  // A second component: n5-n6, far away from the others.
  j["road_network"]["nodes"].push_back({{"id", "n5"}, {"x", 5000.0}, {"y", 5000.0}});
  j["road_network"]["nodes"].push_back({{"id", "n6"}, {"x", 6000.0}, {"y", 5000.0}});
  j["road_network"]["edges"].push_back({"n5", "n6"});
  EXPECT_NO_THROW(parse_scenario(j));  // a disconnected component alone is allowed
  j["ugv"]["task_nodes"] = {"n0", "n3", "n6"};
  expect_rejected(j, "ugv.task_nodes[2]", "road node \"n6\" is unreachable from the start node \"n0\"");
}

TEST(ScenarioValidation, UnknownFields) {
  {
    json j = toy();
    j["extra"] = 1;
    expect_rejected(j, "extra", "unknown field");
  }
  {
    json j = toy();
    j["uav"]["colour"] = "red";
    expect_rejected(j, "uav.colour", "unknown field");
  }
  {
    json j = toy();
    j["road_network"]["nodes"][0]["z"] = 0.0;
    expect_rejected(j, "road_network.nodes[0].z", "unknown field");
  }
  {
    json j = toy();
    j["planning"]["battery_level"] = 21;  // a typo of battery_levels
    expect_rejected(j, "planning.battery_level", "unknown field");
  }
  {
    json j = toy();
    j["energy_model"]["weight_kg"]["var"] = 0.0025;
    expect_rejected(j, "energy_model.weight_kg.var", "unknown field");
  }
  {
    json j = toy();
    j["ugv"]["speed"] = 4.5;
    expect_rejected(j, "ugv.speed", "unknown field");
  }
}

// LIBRARY BUG (left failing on purpose): parse_scenario of a JSON value built in code (not
// parsed from text, which rejects bad UTF-8) with a non-UTF-8 string accepts it, then the
// hash's canon.dump() throws nlohmann::json::type_error (316, "invalid UTF-8 byte"), a
// non-rdv exception that names no field.
TEST(ScenarioValidation, InvalidUtf8StringThrowsScenarioError) {
  json j = toy();
  j["name"] = "toy\xff";
  const std::string msg = scenario_error(j);
  EXPECT_THAT(msg, StartsWith("name")) << "message: " << msg;
}

TEST(ScenarioValidation, WrongNumberOfPowerCoefficients) {
  json j = toy();
  j["energy_model"]["power_coefficients"].erase(5);
  expect_rejected(j, "energy_model.power_coefficients", "expected 6 coefficients b0..b5, got 5");
}

// ---------------------------------------------------------------------------------------------
// Files.

class ScenarioFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("rdv_test_common_" + std::string(info->name()) + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".json");
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  void write(const std::string& text) {
    std::ofstream out(path_);
    out << text;
  }
  std::filesystem::path path_;
};

TEST_F(ScenarioFile, MissingFile) {
  const auto missing = std::filesystem::path(RDV_SCENARIO_DIR) / "no_such_scenario.json";
  try {
    (void)load_scenario(missing);
    FAIL() << "no exception";
  } catch (const rdv::ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing.string()));
    EXPECT_THAT(e.what(), HasSubstr("cannot open scenario file"));
  }
}

TEST_F(ScenarioFile, InvalidJson) {
  write("{ \"name\": \"toy\", ");
  try {
    (void)load_scenario(path_);
    FAIL() << "no exception";
  } catch (const rdv::ScenarioError& e) {
    EXPECT_THAT(e.what(), StartsWith(path_.string() + ": invalid JSON"));
  }
}

TEST_F(ScenarioFile, EmptyFileIsInvalidJson) {
  write("");
  try {
    (void)load_scenario(path_);
    FAIL() << "no exception";
  } catch (const rdv::ScenarioError& e) {
    EXPECT_THAT(e.what(), StartsWith(path_.string() + ": invalid JSON"));
  }
}

// LIBRARY BUG (left failing on purpose): load_scenario on a path that opens but cannot be
// read (a directory; likewise any read error) lets libstdc++'s std::ios_base::failure
// ("basic_filebuf::underflow error reading the file: Is a directory") escape from
// json::parse, instead of a ScenarioError naming the file. load_scenario catches only
// json::parse_error.
TEST_F(ScenarioFile, DirectoryPathThrowsScenarioError) {
  const std::filesystem::path dir(RDV_SCENARIO_DIR);
  try {
    (void)load_scenario(dir);
    FAIL() << "no exception";
  } catch (const rdv::ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir.string()));
  } catch (const std::exception& e) {
    FAIL() << "expected rdv::ScenarioError, got " << typeid(e).name() << ": " << e.what();
  }
}

// LIBRARY BUG (left failing on purpose): a number too large for a double (1e400) makes
// nlohmann::json throw json::out_of_range (406, "number overflow parsing '1e400'"), which
// load_scenario does not catch (it catches only json::parse_error), so it escapes as a
// non-rdv exception instead of "<file>: invalid JSON: ..." or "<file>: uav.battery_j: ...".
TEST_F(ScenarioFile, NumberOverflowThrowsScenarioError) {
  std::string text = toy().dump();
  const std::string key = "\"battery_j\":60000.0";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "\"battery_j\":1e400");
  write(text);
  try {
    (void)load_scenario(path_);
    FAIL() << "no exception";
  } catch (const rdv::ScenarioError& e) {
    EXPECT_THAT(e.what(), StartsWith(path_.string() + ": "));
  } catch (const std::exception& e) {
    FAIL() << "expected rdv::ScenarioError, got " << typeid(e).name() << ": " << e.what();
  }
}

TEST_F(ScenarioFile, InvalidContentNamesFileAndPath) {
  json j = toy();
  j["ugv"]["task_nodes"][1] = "r99";
  write(j.dump(1));
  try {
    (void)load_scenario(path_);
    FAIL() << "no exception";
  } catch (const rdv::ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), path_.string() + ": ugv.task_nodes[1]: unknown road node \"r99\"");
  }
}

TEST_F(ScenarioFile, ValidFileLoadsLikeParse) {
  write(toy().dump());
  EXPECT_EQ(load_scenario(path_).hash, parse_scenario(toy()).hash);
}

// ---------------------------------------------------------------------------------------------
// Physical ranges (docs/scenario.md, "Physical ranges"): each bound, just outside and just inside.

TEST(ScenarioRanges, EveryNumberOutsideItsRangeIsRejectedWithTheRange) {
  struct Case {
    const char* ptr;
    double value;
    const char* path;
    const char* problem;
  };
  const Case cases[] = {
      {"/recharge_s", 1e300, "recharge_s", "must be in (0, 86400] s, got 1e+300"},
      {"/recharge_s", 86400.5, "recharge_s", "must be in (0, 86400] s"},
      {"/uav/speed_best_endurance_mps", 1e-300, "uav.speed_best_endurance_mps", "must be in [0.1, 1000] m/s, got 1e-300"},
      {"/uav/speed_best_range_mps", 1001.0, "uav.speed_best_range_mps", "must be in [0.1, 1000] m/s"},
      {"/uav/battery_j", 0.5, "uav.battery_j", "must be in [1, 1e+10] J"},
      {"/uav/battery_j", 2e10, "uav.battery_j", "must be in [1, 1e+10] J"},
      {"/ugv/speed_mps", 1e-3, "ugv.speed_mps", "must be in [0.01, 100] m/s"},
      {"/ugv/speed_mps", 1e3, "ugv.speed_mps", "must be in [0.01, 100] m/s"},
      {"/road_network/nodes/4/x", 1e300, "road_network.nodes[4].x", "must be in [-1e+07, 1e+07] m, got 1e+300"},
      {"/road_network/nodes/4/y", -2e7, "road_network.nodes[4].y", "must be in [-1e+07, 1e+07] m"},
      {"/uav/task_points/1/0", 1e8, "uav.task_points[1][0]", "must be in [-1e+07, 1e+07] m"},
      {"/energy_model/power_coefficients/2", 2e6, "energy_model.power_coefficients[2]", "must be in [-1e+06, 1e+06]"},
      {"/energy_model/weight_kg/mean", 2e4, "energy_model.weight_kg.mean", "must be in [0.001, 10000] kg"},
      {"/energy_model/weight_kg/std", 0.31, "energy_model.weight_kg.std", "must be in [0, 0.306667] kg"},
      {"/energy_model/wind_speed_weibull/scale_mps", 150.0, "energy_model.wind_speed_weibull.scale_mps", "must be in [0.001, 100] m/s"},
      {"/energy_model/wind_speed_weibull/shape", 0.25, "energy_model.wind_speed_weibull.shape", "must be in [0.5, 20]"},
      {"/energy_model/wind_speed_weibull/shape", 25.0, "energy_model.wind_speed_weibull.shape", "must be in [0.5, 20]"},
      {"/planning/ugv_position_resolution_m", 1e-300, "planning.ugv_position_resolution_m", "must be in [0.001, 10000] m, got 1e-300"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.path) + " = " + std::to_string(c.value));
    json j = toy();
    j[json::json_pointer(c.ptr)] = c.value;
    expect_rejected(j, c.path, c.problem);
  }
}

TEST(ScenarioRanges, BoundsThemselvesAreAccepted) {
  json j = toy();
  j["recharge_s"] = 86400.0;
  j["ugv"]["speed_mps"] = 0.01;
  j["uav"]["battery_j"] = 1e10;
  j["energy_model"]["weight_kg"]["std"] = 0.1;  // twice the paper's; the power stays positive
  j["planning"]["ugv_position_resolution_m"] = 1e-3;
  EXPECT_NO_THROW(parse_scenario(j));
}

TEST(ScenarioRanges, ZeroLengthLegsAndEdgesAreRejected) {
  json j = toy();
  j["uav"]["tour"] = {0, 1, 1, 2};
  expect_rejected(j, "uav.tour[2]", "leg 1 is 0 m long: consecutive tour points must be at least 0.01 m apart");
  j = toy();
  j["road_network"]["nodes"][4]["x"] = 2000.0;
  j["road_network"]["nodes"][4]["y"] = 0.001;  // 1 mm from n2
  expect_rejected(j, "road_network.edges[3]", "edge is 0.001 m long, below the shortest road segment of 0.01 m");
}

TEST(ScenarioRanges, PowerMustBePositiveWhereTheModelFlies) {
  json j = toy();
  j["energy_model"]["power_coefficients"] = {0, 0, 0, 0, 0, 0};
  expect_rejected(j, "energy_model.power_coefficients",
                  "the power P(v, w) falls to 0 W at some airspeed in [5.26521, 18.5348] m/s");
  // Negative only at high airspeed: the cubic's minimum inside the range is found, not just the ends.
  j["energy_model"]["power_coefficients"] = {200.0, 0.0, 0.0, -0.05, 0.0, 0.0};
  expect_rejected(j, "energy_model.power_coefficients", "falls to");
  j["energy_model"]["power_coefficients"] = {1e6, 0, 0, 100.0, 0, 0};
  expect_rejected(j, "energy_model.power_coefficients", "reaches");
}

}  // namespace
}  // namespace rdv::common
