# rdv_mission: the mission core, without DDS. MissionPlanner (pairing, decisions, plans,
# rejections, outcome) composed with the UAV and UGV executors over an in-process synchronous
# bus is the physical simulator (simulate_trial); evaluation, greedy baselines and reporting
# build on it. The rdv_planner process wires the same MissionPlanner to Fast DDS.
add_library(rdv_mission
  src/decider.cpp
  src/evaluation.cpp
  src/fleet_evaluation.cpp
  src/fleet_mission.cpp
  src/fleet_simulation.cpp
  src/greedy.cpp
  src/local_mission.cpp
  src/mission_log.cpp
  src/mission_planner.cpp
  src/replanning.cpp
  src/reporting.cpp
  src/reporting_solve.cpp
  src/reporting_trial.cpp
  src/simulation.cpp
)
add_library(rdv::mission ALIAS rdv_mission)
target_include_directories(rdv_mission PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdv_mission PUBLIC rdv::planner_core rdv::uav_core rdv::ugv_core Threads::Threads)
