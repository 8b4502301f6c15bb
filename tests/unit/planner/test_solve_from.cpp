// `rdv_plan solve --from SITUATION` with known changes (docs/solver.md, "Replanning"): the
// situation file's "known" object (announced task points, the UGV's patrol factor) reaches the
// model as ModelStart::known, so the command line solves what the in-process Replanner solves
// for the same start, budget and known changes; a malformed "known" names the field.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/planner/replan.hpp"
#include "rdv/planner/solve.hpp"
#include "test_support.hpp"

#ifndef RDV_PLAN_EXE
#error "RDV_PLAN_EXE must be defined by the build"
#endif

namespace rdv::planner {
namespace {

using nlohmann::json;

/// Runs `rdv_plan solve --scenario <name> --from <situation> --json`: its exit code and stdout.
std::pair<int, std::string> solve_from(const std::string& scenario, const json& situation, const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() / "rdv_test_solve_from";
  std::filesystem::create_directories(dir);
  const auto file = dir / (tag + ".json");
  std::ofstream(file) << situation.dump();
  const std::string cmd = std::string("'") + RDV_PLAN_EXE + "' solve --scenario '" + test::scenario_path(scenario) +
                          "' --from '" + file.string() + "' --json 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, {}};
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// A situation of toy at tour node `k` (the UGV somewhere on its patrol, 30 kJ).
json toy_situation(const common::World& w, int k, double budget) {
  const common::UgvState ugv = w.patrol.advance(w.ugv_start(), 150.0 * k);
  return {{"k", k},
          {"energy_j", 30000.0},
          {"ugv",
           {{"edge", {w.graph.id(ugv.position.from), w.graph.id(ugv.position.to)}},
            {"offset_m", ugv.position.offset_m},
            {"heading_task", ugv.heading_task}}},
          {"time_s", 150.0 * k},
          {"risk_budget", budget}};
}

TEST(SolveFrom, AKnownTaskSolvesWhatTheReplannerSolves) {
  const auto w = test::world("toy");
  SolveOptions base;
  base.disc = discretization_of(w->scenario);
  Replanner rp(w, base, 0);
  struct Case {
    int k;
    json known;
  };
  for (const Case& c : {Case{1, {{"tasks", {"new_task:1:2250:2000"}}}},
                        Case{2, {{"tasks", {"new_task:2:2250:1000", "new_task:3:4000:500"}}, {"ugv_patrol_factor", 0.9}}},
                        Case{1, {{"ugv_patrol_factor", 0.5}}}}) {
    json sit = toy_situation(*w, c.k, 0.2);
    sit["known"] = c.known;
    SCOPED_TRACE(sit.dump());
    const SituationFile f = situation_file_from_json(sit, *w);
    const ReplanResult r = rp.solve(f.situation, f.risk_budget, f.known);
    const auto [code, out] = solve_from("toy", sit, "known" + std::to_string(c.k));
    ASSERT_EQ(code, r.status == SolveStatus::kInfeasible ? 3 : 0) << out;
    const json j = json::parse(out);
    EXPECT_EQ(j.at("status"), to_string(r.status));
    EXPECT_EQ(j.at("states").get<int>(), r.plan->policy->state_count());
    EXPECT_NEAR(j.at("expected_time_s").get<double>(), r.expected_time_s, 1e-9 * r.expected_time_s);
    EXPECT_NEAR(j.at("risk").get<double>(), r.risk, 1e-12);
    EXPECT_NEAR(j.at("min_risk").get<double>(), r.min_risk, 1e-12);
    // The known changes as read, printed back.
    const json& known = j.at("from").at("known");
    EXPECT_EQ(known.at("tasks"), c.known.value("tasks", json::array()));
    EXPECT_EQ(known.at("ugv_patrol_factor"), c.known.value("ugv_patrol_factor", 1.0));
    // They change the model: without them the solve is another one (the scenario's sub-model).
    json plain = sit;
    plain.erase("known");
    const ReplanResult none = rp.solve(f.situation, f.risk_budget);
    const auto [code0, out0] = solve_from("toy", plain, "plain" + std::to_string(c.k));
    ASSERT_EQ(code0, 0) << out0;
    const json j0 = json::parse(out0);
    EXPECT_NEAR(j0.at("expected_time_s").get<double>(), none.expected_time_s, 1e-9 * none.expected_time_s);
    EXPECT_GT(std::abs(j0.at("expected_time_s").get<double>() - j.at("expected_time_s").get<double>()), 1.0);
    EXPECT_EQ(j0.at("from").at("known"), json({{"tasks", json::array()}, {"ugv_patrol_factor", 1.0}}));
  }
}

TEST(SolveFrom, AMalformedKnownNamesTheField) {
  const auto w = test::world("toy");
  auto bad = [&](const json& known, const std::string& needle) {
    json sit = toy_situation(*w, 2, 0.1);
    sit["known"] = known;
    try {
      situation_file_from_json(sit, *w);
      ADD_FAILURE() << known.dump() << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  bad(json::array(), "known must be an object");
  bad({{"ugv_patrol_factr", 0.9}}, "known.ugv_patrol_factr: unknown field");
  bad({{"ugv_patrol_factor", "fast"}}, "known.ugv_patrol_factor must be a number");
  bad({{"ugv_patrol_factor", 2.5}}, "known.ugv_patrol_factor = 2.5 is outside [0, 2.0]");
  bad({{"ugv_patrol_factor", -0.1}}, "known.ugv_patrol_factor = -0.1 is outside");
  bad({{"tasks", "new_task:2:0:0"}}, "known.tasks must be an array");
  bad({{"tasks", {7}}}, "known.tasks[0] must be a");
  bad({{"tasks", {"new_task:2:0"}}}, "known.tasks[0]: disturbance \"new_task:2:0\": expected new_task:K:X:Y");
  bad({{"tasks", {"extra_task:2:0:0"}}}, "known.tasks[0]: \"extra_task:2:0:0\" is not an announced task point");
  bad({{"tasks", {"ugv_speed:0.9"}}}, "known.tasks[0]: \"ugv_speed:0.9\" is not an announced task point");
  bad({{"tasks", {"new_task:3:0:0", "new_task:3:1:1"}}}, "known.tasks[1]: disturbance \"new_task:3:1:1\": tour node 3");
  bad({{"tasks", {"new_task:4:0:0"}}}, "known.tasks[0]: disturbance \"new_task:4:0:0\": K (tour node the UAV leaves) must be in [0, 3]");
  bad({{"tasks", {"new_task:1:0:0"}}}, "known.tasks[0]: \"new_task:1:0:0\" is on the leg from tour node 1, before the situation's k = 2");
  // Accepted: an empty object, and a replan record's `known` as logged (its estimate is not read).
  json sit = toy_situation(*w, 2, 0.1);
  sit["known"] = json::object();
  EXPECT_TRUE(situation_file_from_json(sit, *w).known.empty());
  sit["known"] = {{"ugv_patrol_factor", 0.9}, {"patrol_factor_estimate", nullptr}, {"tasks", {"new_task:2:2250:1000"}}};
  const auto f = situation_file_from_json(sit, *w);
  EXPECT_EQ(f.known.ugv_patrol_factor, 0.9);
  ASSERT_EQ(f.known.tasks.size(), 1u);
  EXPECT_EQ(f.known.tasks[0], (common::ExtraTask{2, {2250.0, 1000.0}, true}));
}

}  // namespace
}  // namespace rdv::planner
