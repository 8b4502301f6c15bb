# Unit tests of rdv_common (rdv::common). One executable; tests are named common.<Suite>.<Test>
# in ctest and carry the label `unit`.
add_executable(test_common
  test_energy_model.cpp
  test_rendezvous.cpp
  test_rng.cpp
  test_road_graph.cpp
  test_scenario.cpp
  test_ugv_motion.cpp
)
target_link_libraries(test_common PRIVATE rdv::common GTest::gtest_main)
target_compile_definitions(test_common PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
gtest_discover_tests(test_common
  TEST_PREFIX "common."
  PROPERTIES LABELS unit
  DISCOVERY_TIMEOUT 30
)
