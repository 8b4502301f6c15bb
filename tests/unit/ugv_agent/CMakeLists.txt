# Unit tests of the UGV core (rdv::ugv_core): simulated UGV patrol/detour timeline and the
# UGV executor, no DDS. Named ugv.<Suite>.<Test> in ctest, label `unit`.
add_executable(test_ugv_core
  test_ugv_core.cpp
)
target_link_libraries(test_ugv_core PRIVATE rdv::ugv_core GTest::gtest_main)
target_compile_definitions(test_ugv_core PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
gtest_discover_tests(test_ugv_core
  TEST_PREFIX "ugv."
  PROPERTIES LABELS unit
  DISCOVERY_TIMEOUT 30
)
