// Disturbances (rdv/common/disturbance.hpp): the one parser of every program, its messages
// naming the field, the canonical specs, and the UGV's disturbed driving clock.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"
#include "test_support.hpp"

namespace rdv::common {
namespace {

std::string parse_error(const std::vector<std::string>& specs) {
  try {
    (void)parse_disturbances(specs);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << specs.front();
  return {};
}

TEST(Disturbance, ParsesEveryKindAndGivesTheSpecsBack) {
  const Disturbances d = parse_disturbances(
      {"ugv_stop:600:300", "ugv_speed:0.7", "extra_task:3:1500.5:-200", "uav_energy_bias:1.05", "ugv_stop:2000:50"});
  ASSERT_EQ(d.ugv_stops.size(), 2u);
  EXPECT_EQ(d.ugv_stops[0].at_s, 600.0);
  EXPECT_EQ(d.ugv_stops[0].duration_s, 300.0);
  EXPECT_EQ(d.ugv_speed_factor, 0.7);
  ASSERT_EQ(d.extra_tasks.size(), 1u);
  EXPECT_EQ(d.extra_tasks[0].after_k, 3);
  EXPECT_EQ(d.extra_tasks[0].xy.x, 1500.5);
  EXPECT_EQ(d.extra_tasks[0].xy.y, -200.0);
  EXPECT_EQ(d.uav_energy_bias, 1.05);
  EXPECT_TRUE(d.affects_ugv());
  EXPECT_TRUE(d.affects_uav());
  const std::vector<std::string> specs = d.specs();
  EXPECT_EQ(specs, (std::vector<std::string>{"ugv_stop:600:300", "ugv_stop:2000:50", "ugv_speed:0.7",
                                             "extra_task:3:1500.5:-200", "uav_energy_bias:1.05"}));
  EXPECT_EQ(parse_disturbances(specs), d);
  EXPECT_EQ(disturbances_from_json(to_json(d)), d);
  // Each vehicle's part holds only its own disturbances.
  EXPECT_FALSE(d.ugv_part().affects_uav());
  EXPECT_TRUE(d.ugv_part().affects_ugv());
  EXPECT_FALSE(d.uav_part().affects_ugv());
  EXPECT_EQ(d.uav_part().specs(), (std::vector<std::string>{"extra_task:3:1500.5:-200", "uav_energy_bias:1.05"}));
  EXPECT_TRUE(Disturbances{}.empty());
  EXPECT_TRUE(parse_disturbances({}).specs().empty());
}

TEST(Disturbance, BadSpecsNameTheSpecAndTheField) {
  EXPECT_EQ(parse_error({"ugv_stop:abc:300"}),
            "disturbance \"ugv_stop:abc:300\": T (stop start, sim time [s]) must be a number, got \"abc\"");
  EXPECT_EQ(parse_error({"ugv_stop:600:-5"}), "disturbance \"ugv_stop:600:-5\": N (stop duration [s]) must be > 0, got -5");
  EXPECT_EQ(parse_error({"ugv_stop:-1:5"}), "disturbance \"ugv_stop:-1:5\": T (stop start, sim time [s]) must be >= 0, got -1");
  EXPECT_EQ(parse_error({"ugv_stop:600"}),
            "disturbance \"ugv_stop:600\": expected ugv_stop:T:N (2 fields after \"ugv_stop:\"), got 1");
  EXPECT_EQ(parse_error({"ugv_speed:0"}), "disturbance \"ugv_speed:0\": F (speed factor) must be in (0, 1], got 0");
  EXPECT_EQ(parse_error({"ugv_speed:1.5"}), "disturbance \"ugv_speed:1.5\": F (speed factor) must be in (0, 1], got 1.5");
  EXPECT_EQ(parse_error({"ugv_speed:nan"}), "disturbance \"ugv_speed:nan\": F (speed factor) must be a finite number, got nan");
  EXPECT_EQ(parse_error({"ugv_speed:0.5", "ugv_speed:0.6"}), "disturbance \"ugv_speed:0.6\": ugv_speed is given twice");
  EXPECT_EQ(parse_error({"extra_task:-1:0:0"}),
            "disturbance \"extra_task:-1:0:0\": K (tour node the UAV leaves) must be an integer in [0, 1000000], got \"-1\"");
  EXPECT_EQ(parse_error({"extra_task:2:0:inf"}), "disturbance \"extra_task:2:0:inf\": Y [m] must be a finite number, got inf");
  EXPECT_EQ(parse_error({"extra_task:2:1:1", "extra_task:2:5:5"}),
            "disturbance \"extra_task:2:5:5\": tour node 2 already has an extra task point");
  EXPECT_EQ(parse_error({"uav_energy_bias:0"}),
            "disturbance \"uav_energy_bias:0\": F (energy factor) must be in (0, 10], got 0");
  EXPECT_EQ(parse_error({"wind:3"}), "disturbance \"wind:3\": unknown kind \"wind\" (ugv_stop:T:N, ugv_speed:F, "
                                     "extra_task:K:X:Y, new_task:K:X:Y, uav_energy_bias:F or "
                                     "uav_energy_bias_from:K:F)");
  // "Given twice" does not depend on the first value (the neutral 1 included).
  EXPECT_EQ(parse_error({"ugv_speed:1", "ugv_speed:1"}), "disturbance \"ugv_speed:1\": ugv_speed is given twice");
  EXPECT_EQ(parse_error({"ugv_speed:1", "ugv_speed:0.9"}), "disturbance \"ugv_speed:0.9\": ugv_speed is given twice");
  EXPECT_EQ(parse_error({"uav_energy_bias:1", "uav_energy_bias:1.1"}),
            "disturbance \"uav_energy_bias:1.1\": uav_energy_bias is given twice");
  EXPECT_EQ(parse_error({"new_task:2:0"}),
            "disturbance \"new_task:2:0\": expected new_task:K:X:Y (3 fields after \"new_task:\"), got 2");
  EXPECT_EQ(parse_error({"new_task:x:0:0"}),
            "disturbance \"new_task:x:0:0\": K (tour node the UAV leaves) must be an integer in [0, 1000000], got \"x\"");
  // One task point per tour node, announced or not.
  EXPECT_EQ(parse_error({"extra_task:2:1:1", "new_task:2:5:5"}),
            "disturbance \"new_task:2:5:5\": tour node 2 already has an extra task point");
  EXPECT_EQ(parse_error({"ugv_stop:600:300x"}),
            "disturbance \"ugv_stop:600:300x\": N (stop duration [s]) must be a number, got \"300x\"");
  EXPECT_THROW((void)disturbances_from_json(nlohmann::json{{"a", 1}}), InputError);
  EXPECT_THROW((void)disturbances_from_json(nlohmann::json::array({1})), InputError);
}

TEST(Disturbance, AnAnnouncedTaskIsTheUavsFlightAndThePlannersPart) {
  const Disturbances d = parse_disturbances({"extra_task:1:10:20", "new_task:3:1500.5:-200", "ugv_speed:0.9"});
  ASSERT_EQ(d.extra_tasks.size(), 2u);
  EXPECT_FALSE(d.extra_tasks[0].announced);
  EXPECT_TRUE(d.extra_tasks[1].announced);
  EXPECT_EQ(d.specs(), (std::vector<std::string>{"ugv_speed:0.9", "extra_task:1:10:20", "new_task:3:1500.5:-200"}));
  EXPECT_EQ(parse_disturbances(d.specs()), d);
  // The UAV flies both; the planner is told only of the announced one; the UGV of neither.
  EXPECT_EQ(d.uav_part().specs(), (std::vector<std::string>{"extra_task:1:10:20", "new_task:3:1500.5:-200"}));
  EXPECT_EQ(d.planner_part().specs(), (std::vector<std::string>{"new_task:3:1500.5:-200"}));
  EXPECT_EQ(d.ugv_part().specs(), (std::vector<std::string>{"ugv_speed:0.9"}));
  EXPECT_EQ(d.extra_task_after(3), d.announced_task_after(3));
  ASSERT_NE(d.extra_task_after(1), nullptr);
  EXPECT_EQ(d.announced_task_after(1), nullptr);
  EXPECT_EQ(d.extra_task_after(2), nullptr);
  EXPECT_NE(parse_disturbances({"extra_task:3:1500.5:-200"}), parse_disturbances({"new_task:3:1500.5:-200"}));
  const Scenario sc = load_scenario(test::scenario_path("toy"));
  try {
    check_disturbances(parse_disturbances({"new_task:" + std::to_string(sc.legs()) + ":0:0"}), sc);
    ADD_FAILURE() << "K = legs accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("disturbance \"new_task:" + std::to_string(sc.legs()) + ":0:0\": K", 0), 0u)
        << e.what();
  }
}

TEST(Disturbance, ExtraTaskMustLeaveATourNodeWithANextOne) {
  const Scenario sc = load_scenario(test::scenario_path("toy"));
  const int legs = sc.legs();
  EXPECT_NO_THROW(check_disturbances(parse_disturbances({"extra_task:" + std::to_string(legs - 1) + ":0:0"}), sc));
  try {
    check_disturbances(parse_disturbances({"extra_task:" + std::to_string(legs) + ":0:0"}), sc);
    ADD_FAILURE() << "K = legs accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "disturbance \"extra_task:" + std::to_string(legs) +
                                         ":0:0\": K (tour node the UAV leaves) must be in [0, " +
                                         std::to_string(legs - 1) + "] for scenario \"" + sc.name + "\", got " +
                                         std::to_string(legs));
  }
}

// uav_energy_bias_from:K:F, a headwind from tour node K on: the legs decided at K or later need F
// times more energy, on top of uav_energy_bias; it is the UAV's part.
TEST(Disturbance, AnEnergyBiasFromATourNodeOnMultipliesTheLaterLegs) {
  const Disturbances d = parse_disturbances({"uav_energy_bias_from:3:1.05", "uav_energy_bias:1.02"});
  ASSERT_TRUE(d.uav_energy_bias_from.has_value());
  EXPECT_EQ(d.uav_energy_bias_from->from_k, 3);
  EXPECT_EQ(d.uav_energy_bias_from->factor, 1.05);
  EXPECT_EQ(d.uav_energy_factor(0), 1.02);
  EXPECT_EQ(d.uav_energy_factor(2), 1.02);
  EXPECT_EQ(d.uav_energy_factor(3), 1.02 * 1.05);
  EXPECT_EQ(d.uav_energy_factor(10), 1.02 * 1.05);
  EXPECT_TRUE(d.affects_uav());
  EXPECT_FALSE(d.affects_ugv());
  EXPECT_EQ(d.specs(), (std::vector<std::string>{"uav_energy_bias:1.02", "uav_energy_bias_from:3:1.05"}));
  EXPECT_EQ(parse_disturbances(d.specs()), d);
  EXPECT_EQ(d.uav_part(), d);
  EXPECT_TRUE(d.ugv_part().empty());
  EXPECT_TRUE(d.planner_part().empty());
  // A neutral factor is still a disturbance given (and named).
  EXPECT_EQ(parse_disturbances({"uav_energy_bias_from:0:1"}).specs(), std::vector<std::string>{"uav_energy_bias_from:0:1"});
  EXPECT_EQ(Disturbances{}.uav_energy_factor(5), 1.0);
  EXPECT_EQ(parse_error({"uav_energy_bias_from:-1:1.05"}),
            "disturbance \"uav_energy_bias_from:-1:1.05\": K (tour node the bias starts at) must be an integer in [0, "
            "1000000], got \"-1\"");
  EXPECT_EQ(parse_error({"uav_energy_bias_from:2:11"}),
            "disturbance \"uav_energy_bias_from:2:11\": F (energy factor) must be in (0, 10], got 11");
  EXPECT_EQ(parse_error({"uav_energy_bias_from:2:x"}),
            "disturbance \"uav_energy_bias_from:2:x\": F (energy factor) must be a number, got \"x\"");
  EXPECT_EQ(parse_error({"uav_energy_bias_from:2:1.1:3"}),
            "disturbance \"uav_energy_bias_from:2:1.1:3\": expected uav_energy_bias_from:K:F (2 fields after "
            "\"uav_energy_bias_from:\"), got 3");
  EXPECT_EQ(parse_error({"uav_energy_bias_from:1:1.1", "uav_energy_bias_from:2:1.2"}),
            "disturbance \"uav_energy_bias_from:2:1.2\": uav_energy_bias_from is given twice");
  const Scenario sc = load_scenario(test::scenario_path("toy"));
  const int legs = sc.legs();
  EXPECT_NO_THROW(check_disturbances(parse_disturbances({"uav_energy_bias_from:" + std::to_string(legs - 1) + ":1.1"}), sc));
  try {
    check_disturbances(parse_disturbances({"uav_energy_bias_from:" + std::to_string(legs) + ":1.1"}), sc);
    ADD_FAILURE() << "K = legs accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "disturbance \"uav_energy_bias_from:" + std::to_string(legs) +
                                         ":1.1\": K (tour node the bias starts at) must be in [0, " +
                                         std::to_string(legs - 1) + "] for scenario \"" + sc.name + "\", got " +
                                         std::to_string(legs));
  }
}

TEST(Disturbance, UgvDrivingClockStopsInsideStopWindowsAndScalesWithTheSpeedFactor) {
  const Disturbances none;
  EXPECT_EQ(none.ugv_drive_s(12.5, 100.25), 100.25 - 12.5);  // exactly b - a: nominal runs unchanged
  const Disturbances stop = parse_disturbances({"ugv_stop:100:50"});
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(0.0, 100.0), 100.0);   // before the stop
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(0.0, 120.0), 100.0);   // inside: stands still
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(0.0, 150.0), 100.0);   // at its end
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(0.0, 200.0), 150.0);   // after: 50 s behind
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(120.0, 130.0), 0.0);
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(130.0, 160.0), 10.0);
  EXPECT_DOUBLE_EQ(stop.ugv_drive_s(200.0, 300.0), 100.0);
  // Overlapping stops count once; the speed factor scales what is left.
  const Disturbances both = parse_disturbances({"ugv_stop:100:50", "ugv_stop:120:60", "ugv_speed:0.5"});
  EXPECT_DOUBLE_EQ(both.ugv_drive_s(0.0, 300.0), 0.5 * (300.0 - 80.0));
  EXPECT_DOUBLE_EQ(both.ugv_drive_s(50.0, 40.0), 0.0);
  // Additive over consecutive intervals (a cursor advanced step by step ends where one step ends).
  EXPECT_DOUBLE_EQ(both.ugv_drive_s(0.0, 110.0) + both.ugv_drive_s(110.0, 175.0) + both.ugv_drive_s(175.0, 300.0),
                   both.ugv_drive_s(0.0, 300.0));
}

}  // namespace
}  // namespace rdv::common
