# rdv_planner_core: the solver (CMDP, Lagrangian, CLP LP, policy, decision service, model
# Monte Carlo). Simulation, evaluation and reporting are in rdv_mission (mission/).
add_library(rdv_planner_core
  src/cmdp.cpp
  src/known_changes.cpp
  src/decision.cpp
  src/decide_stream.cpp
  src/model_size.cpp
  src/lp_checks.cpp
  src/risk_bound.cpp
  src/lagrangian.cpp
  src/lp.cpp
  src/model_monte_carlo.cpp
  src/policy.cpp
  src/solve.cpp
  src/replan.cpp
)
add_library(rdv::planner_core ALIAS rdv_planner_core)
target_include_directories(rdv_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdv_planner_core PUBLIC rdv::common Threads::Threads PRIVATE PkgConfig::CLP)

add_subdirectory(cli)
if(RDV_BUILD_DDS)
  add_subdirectory(node)
endif()
