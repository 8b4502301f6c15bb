# solver/: rdv_planner_core, the solver (CMDP, Lagrangian, CLP LP, policy, decision service, model
# Monte Carlo). Simulation, evaluation and reporting are in rdv_mission (mission/).
add_library(rdv_planner_core
  solver/src/cmdp.cpp
  solver/src/known_changes.cpp
  solver/src/energy_estimate.cpp
  solver/src/decision.cpp
  solver/src/decide_stream.cpp
  solver/src/model_size.cpp
  solver/src/lp_checks.cpp
  solver/src/risk_bound.cpp
  solver/src/lagrangian.cpp
  solver/src/lp.cpp
  solver/src/model_monte_carlo.cpp
  solver/src/policy.cpp
  solver/src/solve.cpp
  solver/src/replan.cpp
  solver/src/fleet_allocation.cpp
)
add_library(rdv::planner_core ALIAS rdv_planner_core)
target_include_directories(rdv_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/solver/include)
target_link_libraries(rdv_planner_core PUBLIC rdv::common Threads::Threads PRIVATE PkgConfig::CLP)

# The programs that use the solver (through the mission core, mission/): rdv_plan and rdv_planner.
add_subdirectory(apps/rdv_plan)
if(RDV_BUILD_DDS)
  add_subdirectory(apps/rdv_planner)
endif()
