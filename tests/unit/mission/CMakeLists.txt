# Unit and property tests of the mission core (rdv::mission): the physical simulator, greedy
# baselines and evaluation (docs/simulation.md), named mission_sim.<Suite>.<Test> in ctest,
# label `unit`.
rdv_add_unit_test(test_mission_sim PREFIX "mission_sim." LIBS rdv::mission SOURCES test_simulation.cpp)

# The mission log's schema against docs/mission_log.md and the records the core writes: mission_log.<Suite>.<Test>.
rdv_add_unit_test(test_mission_log PREFIX "mission_log." LIBS rdv::mission SOURCES test_mission_log.cpp)

# MissionPlanner on its own and the bus-composed mission against the simulator's rules:
# mission.<Suite>.<Test>.
rdv_add_unit_test(test_mission PREFIX "mission." LIBS rdv::mission SOURCES test_mission_planner.cpp test_local_mission.cpp test_replanning.cpp
  test_learning.cpp)

# The fleet's independent-pairs baseline and joint planner flown (mission/fleet_evaluation.hpp):
# The coupled fleet trial (mission/fleet_simulation.hpp) too: mission_fleet.<Suite>.<Test>.
rdv_add_unit_test(test_mission_fleet PREFIX "mission_fleet." LIBS rdv::mission SOURCES test_fleet_evaluation.cpp
  test_fleet_joint.cpp test_fleet_simulation.cpp)
