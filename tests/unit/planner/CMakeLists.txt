# Unit and property tests of the planning core (rdv::planner_core): CMDP, Lagrangian, CLP, policy,
# decision service. Named planner.<Suite>.<Test> in ctest, label `unit`.
rdv_add_unit_test(test_planner PREFIX "planner." LIBS rdv::planner_core GTest::gmock
  SOURCES test_cmdp.cpp test_solver.cpp test_policy_decision.cpp test_replan.cpp test_known_changes.cpp
          test_energy_estimate.cpp)

# `rdv_plan solve --from` with known changes against the in-process Replanner: planner.SolveFrom.<Test>.
rdv_add_unit_test(test_solve_from PREFIX "planner." LIBS rdv::planner_core SOURCES test_solve_from.cpp)
add_dependencies(test_solve_from rdv_plan)
target_compile_definitions(test_solve_from PRIVATE RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>")

# Input validation behind the parser (docs/input_validation.md): planner.<Suite>.<Test>.
rdv_add_unit_test(test_input_validation PREFIX "planner." LIBS rdv::planner_core SOURCES test_input_validation.cpp)

# The rdv_plan command line: exit codes and one-line errors on bad input.
set(RDV_PLAN $<TARGET_FILE:rdv_plan>)
set(SC ${PROJECT_SOURCE_DIR}/scenarios)
add_test(NAME cli.validate_ok COMMAND ${RDV_PLAN} validate --scenario ${SC}/isr_paper.json)
set_tests_properties(cli.validate_ok PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "valid scenario \"isr_paper\"")
# (A missing file and a bad --delta, with their exact exit codes: tests/cli.)
add_test(NAME cli.cli_checks
  COMMAND ${CMAKE_COMMAND} -DRDV_PLAN=${RDV_PLAN} -DSC=${SC} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks.cmake)
set_tests_properties(cli.cli_checks PROPERTIES LABELS unit)

# The joint fleet planner (planner/fleet_allocation.hpp): allocation, certificate, binding search:
# planner.FleetAllocation.<Test>, planner.FleetBindingSearch.<Test>.
rdv_add_unit_test(test_fleet_allocation PREFIX "planner." LIBS rdv::planner_core SOURCES test_fleet_allocation.cpp)
