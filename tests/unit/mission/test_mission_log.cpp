// The mission log's schema (rdv/mission/mission_log.hpp, docs/mission_log.md): every record the
// mission core writes is of a known kind and passes check_record; every kind is documented with
// every field; the builders write exactly their fields; check_record names a missing or ill-typed
// field.

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/mission/local_mission.hpp"
#include "rdv/mission/mission_log.hpp"
#include "rdv/mission/replanning.hpp"
#include "rdv/planner/solve.hpp"

#ifndef RDV_SCENARIO_DIR
#error "RDV_SCENARIO_DIR must be defined by the build"
#endif

namespace rdv::mission {
namespace {

using nlohmann::json;
namespace ml = mission_log;

std::string read_doc() {
  const auto path = std::filesystem::path(RDV_SCENARIO_DIR) / ".." / "docs" / "mission_log.md";
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MissionLog, EveryKindIsDocumentedWithEveryField) {
  const std::string doc = read_doc();
  ASSERT_FALSE(doc.empty()) << "docs/mission_log.md";
  std::set<std::string> names;
  for (const auto& k : ml::kinds()) {
    EXPECT_TRUE(names.insert(k.kind).second) << "kind listed twice: " << k.kind;
    const std::string heading = std::string("### `") + k.kind + "`";
    const auto at = doc.find(heading);
    ASSERT_NE(at, std::string::npos) << "docs/mission_log.md has no section " << heading;
    const auto end = doc.find("\n### ", at + heading.size());
    const std::string section = doc.substr(at, end == std::string::npos ? std::string::npos : end - at);
    for (const auto& f : k.fields)
      EXPECT_NE(section.find(std::string("`") + f.name + "`"), std::string::npos)
          << "docs/mission_log.md, " << k.kind << ": field " << f.name << " not described";
  }
  // And the page documents no kind the schema does not know.
  for (std::size_t at = doc.find("### `"); at != std::string::npos; at = doc.find("### `", at + 1)) {
    const auto close = doc.find('`', at + 5);
    const std::string kind = doc.substr(at + 5, close - at - 5);
    EXPECT_NE(ml::find_kind(kind), nullptr) << "docs/mission_log.md documents unknown kind " << kind;
  }
  EXPECT_EQ(names.size(), 23u);
}

/// Missions of the mission core (the records the planner process writes through the same
/// MissionPlanner), with replanning and disturbances: every record is known and valid.
TEST(MissionLog, EveryRecordOfSimulatedMissionsIsKnownAndValid) {
  std::set<std::string> seen;
  for (const char* name : {"toy", "isr_paper_short"}) {
    const auto world = std::make_shared<const common::World>(
        common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / (std::string(name) + ".json")));
    planner::SolveOptions o;
    o.delta = 0.1;
    o.disc = planner::discretization_of(world->scenario);
    const auto solved = planner::solve(world, o);
    const ReplanningDecider d(solved.policy, solved.model, ReplanOptions{2});
    for (const char* spec : {"ugv_stop:300:120", "ugv_speed:0.5", "new_task:1:2250:2000"}) {
      for (std::uint64_t seed : {1ULL, 5ULL}) {
        std::vector<json> log;
        LocalMissionOptions opt;
        opt.seed = seed;
        opt.disturbances = common::parse_disturbances({spec});
        opt.log = [&](const json& r) { log.push_back(r); };
        LocalMission m(d, opt);
        m.run();
        ASSERT_FALSE(log.empty());
        for (std::size_t i = 0; i < log.size(); ++i) {
          const std::string where = std::string(name) + " " + spec + " seed " + std::to_string(seed) + " record " +
                                    std::to_string(i);
          EXPECT_NO_THROW(ml::check_record(log[i], where)) << log[i].dump();
          const std::string kind = log[i].value("kind", "");
          EXPECT_NE(ml::find_kind(kind), nullptr) << where << ": unknown kind " << kind;
          seen.insert(kind);
          // The line the planner writes parses back to the same record.
          EXPECT_EQ(ml::parse_record(log[i].dump(), where), log[i]);
        }
        EXPECT_EQ(log.back().at("kind"), "outcome");
      }
    }
  }
  // Learning the energy model: its estimates and its replans (isr_paper_short, a 6 % heavier UAV).
  {
    const auto world = std::make_shared<const common::World>(
        common::load_scenario(std::filesystem::path(RDV_SCENARIO_DIR) / "isr_paper_short.json"));
    planner::SolveOptions o;
    o.delta = 0.1;
    o.disc = planner::discretization_of(world->scenario);
    const auto solved = planner::solve(world, o);
    ReplanOptions ro;
    ro.learn = learn_options("on");
    const ReplanningDecider d(solved.policy, solved.model, ro);
    for (std::uint64_t trial : {0ULL, 1ULL, 2ULL}) {
      std::vector<json> log;
      LocalMissionOptions opt;
      opt.trial = trial;
      opt.disturbances = common::parse_disturbances({"uav_energy_bias:1.06"});
      opt.log = [&](const json& r) { log.push_back(r); };
      LocalMission m(d, opt);
      m.run();
      for (std::size_t i = 0; i < log.size(); ++i) {
        const std::string where = "learning trial " + std::to_string(trial) + " record " + std::to_string(i);
        EXPECT_NO_THROW(ml::check_record(log[i], where)) << log[i].dump();
        EXPECT_NE(ml::find_kind(log[i].value("kind", "")), nullptr) << where;
        seen.insert(log[i].value("kind", ""));
        if (log[i].value("kind", "") == "replan") seen.insert("replan:" + log[i].value("reason", ""));
      }
    }
  }
  EXPECT_EQ(seen.count("energy_estimate"), 1u) << "energy_estimate never written";
  EXPECT_EQ(seen.count("replan:energy_estimate"), 1u) << "no replan on the energy estimate";
  for (const char* kind : {"decision_point", "decision", "uav_state", "ugv_state", "rendezvous_status", "replan", "outcome"})
    EXPECT_EQ(seen.count(kind), 1u) << kind << " never written";
}

TEST(MissionLog, BuildersWriteExactlyTheirFields) {
  EXPECT_EQ(ml::uav_state(12.5, 3, 1000.0, 1.0, -2.0, "flying"),
            json({{"kind", "uav_state"}, {"t_s", 12.5}, {"k", 3}, {"energy_j", 1000.0}, {"x", 1.0}, {"y", -2.0},
                  {"phase", "flying"}}));
  EXPECT_EQ(ml::ugv_state(4.0, "n1", "n2", 7.5, 1, "patrolling"),
            json({{"kind", "ugv_state"}, {"t_s", 4.0}, {"edge", {"n1", "n2"}}, {"offset_m", 7.5}, {"heading_task", 1},
                  {"phase", "patrolling"}}));
  EXPECT_EQ(ml::rendezvous_status("ugv1", 9.0, 2, "arrived"),
            json({{"kind", "rendezvous_status"}, {"vehicle", "ugv1"}, {"t_s", 9.0}, {"plan_id", 2}, {"status", "arrived"}}));
  EXPECT_EQ(ml::rejected("uav_state", "why"), json({{"kind", "rejected"}, {"message", "uav_state"}, {"reason", "why"}}));
  for (const json& r : {ml::uav_state(0, 0, 0, 0, 0, "flying"), ml::ugv_state(0, "a", "a", 0, 0, "waiting"),
                        ml::rendezvous_status("u", 0, 1, "done"), ml::rejected("m", "r")})
    EXPECT_NO_THROW(ml::check_record(r, "built")) << r.dump();
}

std::string error_of(const json& r) {
  try {
    ml::check_record(r, "line 9");
  } catch (const ml::RecordError& e) {
    return e.what();
  }
  return "";
}

/// Every required field of every kind: removed, the record is refused naming it.
TEST(MissionLog, AMissingRequiredFieldIsNamed) {
  int checked = 0;
  for (const auto& k : ml::kinds())
    for (const auto& f : k.fields) {
      if (!f.required) continue;
      json r = {{"kind", k.kind}};
      const std::string err = error_of(r);
      if (err.empty()) continue;  // kinds whose fields are all optional
      EXPECT_EQ(err.rfind(std::string("line 9 (") + k.kind + "): \"", 0), 0u) << err;
      ++checked;
    }
  EXPECT_GT(checked, 40);
  EXPECT_EQ(error_of({{"kind", "peer_back"}, {"peer", "uav"}}), "line 9 (peer_back): \"down_s\": expected a finite number");
  EXPECT_EQ(error_of({{"kind", "peer_lost"}, {"peer", "uav"}, {"recovery_timeout_s", "soon"}}),
            "line 9 (peer_lost): \"recovery_timeout_s\": expected a finite number");
  EXPECT_EQ(error_of({{"kind", "resumed"}, {"decisions_restored", -1}, {"next_k", 0}, {"finished", false}}),
            "line 9 (resumed): \"decisions_restored\": expected a non-negative integer");
  EXPECT_EQ(error_of({{"kind", "rejected"}, {"message", "x"}}), "line 9 (rejected): \"reason\": expected a string");
  EXPECT_EQ(error_of({{"kind", "mission_running"}}), "");
  EXPECT_EQ(error_of({{"kind", "a_kind_of_a_newer_planner"}, {"x", 1}}), "") << "unknown kinds pass";
  EXPECT_EQ(error_of({{"kind", 3}}), "line 9: \"kind\": expected a string");
}

}  // namespace
}  // namespace rdv::mission
