# Unit tests of the UAV core (rdv::uav_core): simulated UAV physics and the mission executor,
# no DDS. Named uav.<Suite>.<Test> in ctest, label `unit`.
add_executable(test_uav_core
  test_uav_core.cpp
)
target_link_libraries(test_uav_core PRIVATE rdv::uav_core GTest::gtest_main)
target_compile_definitions(test_uav_core PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
gtest_discover_tests(test_uav_core
  TEST_PREFIX "uav."
  PROPERTIES LABELS unit
  DISCOVERY_TIMEOUT 30
)
