#pragma once

// Shared helpers of the rdv_common unit tests.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build (the project's scenarios/ folder)"
#endif

namespace rdv::common::test {

inline std::filesystem::path scenario_path(const std::string& name) {
  return std::filesystem::path(RDV_SCENARIO_DIR) / (name + ".json");
}

/// The raw JSON of a shipped scenario (toy, isr_paper, isr_paper_short).
inline nlohmann::json scenario_json(const std::string& name) {
  std::ifstream in(scenario_path(name));
  if (!in) throw std::runtime_error("cannot open " + scenario_path(name).string());
  return nlohmann::json::parse(in);
}

/// Runs parse_scenario on `j` and returns the ScenarioError message. Records a test failure
/// when it does not throw, or throws anything other than ScenarioError.
inline std::string scenario_error(const nlohmann::json& j) {
  try {
    (void)parse_scenario(j);
  } catch (const rdv::ScenarioError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected rdv::ScenarioError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected rdv::ScenarioError, but the scenario was accepted";
  return {};
}

/// Builds a scenario from a compact description, for hand-made road networks. `nodes` is a
/// JSON array of {"id", "x", "y"}, `edges` an array of id pairs.
inline nlohmann::json make_scenario_json(const nlohmann::json& nodes, const nlohmann::json& edges,
                                         const nlohmann::json& task_nodes, const std::string& start_node,
                                         double ugv_speed_mps = 4.5) {
  nlohmann::json j = scenario_json("toy");
  j["name"] = "hand_made";
  j.erase("description");
  j["road_network"]["nodes"] = nodes;
  j["road_network"]["edges"] = edges;
  j["ugv"]["task_nodes"] = task_nodes;
  j["ugv"]["start_node"] = start_node;
  j["ugv"]["speed_mps"] = ugv_speed_mps;
  return j;
}

/// All-pairs road distances by Floyd-Warshall on the scenario's nodes and edges, with edge
/// lengths recomputed from the node coordinates: an independent check of ShortestPathTree.
inline std::vector<std::vector<double>> floyd_warshall(const Scenario& s) {
  const std::size_t n = s.road_nodes.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> d(n, std::vector<double>(n, inf));
  for (std::size_t i = 0; i < n; ++i) d[i][i] = 0.0;
  for (const auto& e : s.road_edges) {
    const auto a = static_cast<std::size_t>(e.a);
    const auto b = static_cast<std::size_t>(e.b);
    const double len = std::hypot(s.road_nodes[a].xy.x - s.road_nodes[b].xy.x, s.road_nodes[a].xy.y - s.road_nodes[b].xy.y);
    d[a][b] = std::min(d[a][b], len);
    d[b][a] = std::min(d[b][a], len);
  }
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (d[i][k] + d[k][j] < d[i][j]) d[i][j] = d[i][k] + d[k][j];
  return d;
}

}  // namespace rdv::common::test
