# Multi-process integration tests: rdv_planner, rdv_uav_agent and rdv_ugv_agent as real
# processes on real Fast DDS (UDP loopback only), a unique domain and team per test.

add_executable(test_mission_integration mission_test.cpp resume_test.cpp bounds_test.cpp teams_test.cpp attacks_test.cpp
                                        disturbance_test.cpp replan_test.cpp storage_test.cpp)
target_link_libraries(test_mission_integration PRIVATE rdv::dds nlohmann_json::nlohmann_json GTest::gtest
                                                       GTest::gtest_main Threads::Threads rdv_test_support)
add_dependencies(test_mission_integration rdv_planner rdv_uav_agent rdv_ugv_agent rdv_plan)
target_compile_definitions(test_mission_integration PRIVATE
  RDV_PLANNER_EXE="$<TARGET_FILE:rdv_planner>"
  RDV_UAV_EXE="$<TARGET_FILE:rdv_uav_agent>"
  RDV_UGV_EXE="$<TARGET_FILE:rdv_ugv_agent>"
  RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>"
  RDV_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  RDV_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")

# Fast DDS 2.9 trips ASan's new-delete-type-mismatch check inside libfastrtps; the children
# inherit the environment.
set(RDV_INTEGRATION_PROPERTIES LABELS integration TIMEOUT 120)
if(RDV_SANITIZE)
  list(APPEND RDV_INTEGRATION_PROPERTIES ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()
gtest_discover_tests(test_mission_integration
  TEST_PREFIX "integration."
  DISCOVERY_TIMEOUT 30
  PROPERTIES ${RDV_INTEGRATION_PROPERTIES})

# The mission in other settings, on the shared fixture (mission_fixture.hpp): across three
# network namespaces (launch_scripts/netns_hosts.sh; needs root and ip netns, skipped with the
# reason otherwise; RUN_SERIAL as they create and cut links), with DDS-Security, and a fleet
# (fleet_test.cpp, its own fixture of one process per vehicle).
foreach(t netns security fleet)
  if(t STREQUAL "netns")
    set(src netns_test.cpp)
  elseif(t STREQUAL "fleet")
    set(src fleet_test.cpp)
  else()
    set(src security_mission_test.cpp)
  endif()
  add_executable(test_${t}_integration ${src})
  target_link_libraries(test_${t}_integration PRIVATE rdv::dds nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                                                      Threads::Threads rdv_test_support)
  add_dependencies(test_${t}_integration rdv_planner rdv_uav_agent rdv_ugv_agent rdv_plan)
  target_compile_definitions(test_${t}_integration PRIVATE
    RDV_PLANNER_EXE="$<TARGET_FILE:rdv_planner>"
    RDV_UAV_EXE="$<TARGET_FILE:rdv_uav_agent>"
    RDV_UGV_EXE="$<TARGET_FILE:rdv_ugv_agent>"
    RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>"
    RDV_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios"
    RDV_LAUNCH_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/launch_scripts"
    RDV_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
endforeach()
gtest_discover_tests(test_netns_integration
  TEST_PREFIX "integration.netns."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS "integration;netns" TIMEOUT 180 RUN_SERIAL TRUE)
# A fleet as processes (fleet_test.cpp): one agent per vehicle, secure with one identity each.
gtest_discover_tests(test_fleet_integration
  TEST_PREFIX "integration."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS "integration;fleet" TIMEOUT 180)
gtest_discover_tests(test_security_integration
  TEST_PREFIX "integration.security."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS "integration;security" TIMEOUT 180)

# Discovery through a Fast DDS Discovery Server (fast-discovery-server, fastdds-tools) the test
# starts: on loopback (discovery_server_test.cpp), and in the planner's network namespace of
# three hosts (discovery_server_netns_test.cpp: root and ip netns, label netns, RUN_SERIAL).
foreach(t discovery_server discovery_server_netns)
  add_executable(test_${t}_integration ${t}_test.cpp)
  target_link_libraries(test_${t}_integration PRIVATE rdv::dds nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                                                      Threads::Threads rdv_test_support)
  add_dependencies(test_${t}_integration rdv_planner rdv_uav_agent rdv_ugv_agent rdv_plan)
  target_compile_definitions(test_${t}_integration PRIVATE
    RDV_PLANNER_EXE="$<TARGET_FILE:rdv_planner>"
    RDV_UAV_EXE="$<TARGET_FILE:rdv_uav_agent>"
    RDV_UGV_EXE="$<TARGET_FILE:rdv_ugv_agent>"
    RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>"
    RDV_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios"
    RDV_LAUNCH_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/launch_scripts"
    RDV_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
endforeach()
gtest_discover_tests(test_discovery_server_integration
  TEST_PREFIX "integration.discovery_server."
  DISCOVERY_TIMEOUT 30
  PROPERTIES ${RDV_INTEGRATION_PROPERTIES})
gtest_discover_tests(test_discovery_server_netns_integration
  TEST_PREFIX "integration.netns."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS "integration;netns" TIMEOUT 180 RUN_SERIAL TRUE)

# rdv_view beside a paced mission, read by headless Chromium (Debian's chromium,
# launch_scripts/setup.sh); screenshots go to build/test-artifacts/view/ (docs/view.md).
add_executable(test_view_integration view_test.cpp)
target_link_libraries(test_view_integration PRIVATE rdv::view_core nlohmann_json::nlohmann_json GTest::gtest
                                                    GTest::gtest_main Threads::Threads rdv_test_support)
add_dependencies(test_view_integration rdv_planner rdv_uav_agent rdv_ugv_agent rdv_plan rdv_view)
target_compile_definitions(test_view_integration PRIVATE
  RDV_PLANNER_EXE="$<TARGET_FILE:rdv_planner>"
  RDV_UAV_EXE="$<TARGET_FILE:rdv_uav_agent>"
  RDV_UGV_EXE="$<TARGET_FILE:rdv_ugv_agent>"
  RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>"
  RDV_VIEW_EXE="$<TARGET_FILE:rdv_view>"
  RDV_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  RDV_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
  RDV_LAUNCH_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/launch_scripts"
  RDV_TEST_ARTIFACTS_DIR="${CMAKE_BINARY_DIR}/test-artifacts/view")
gtest_discover_tests(test_view_integration
  TEST_PREFIX "integration.view."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS integration TIMEOUT 300)

# rdv_uav_agent --vehicle px4 against the PX4 stand-in (tests/px4_standin; docs/px4.md): a toy
# mission, an agent killed mid-flight (the stand-in's failsafe, the restart), a rejected arm, a
# lost PX4, the option checks. Named integration.px4.*.
add_executable(test_px4_integration px4_test.cpp)
target_link_libraries(test_px4_integration PRIVATE rdv::mission nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                                                   Threads::Threads rdv_test_support)
add_dependencies(test_px4_integration rdv_planner rdv_uav_agent rdv_ugv_agent rdv_plan px4_standin)
target_compile_definitions(test_px4_integration PRIVATE
  RDV_PLANNER_EXE="$<TARGET_FILE:rdv_planner>"
  RDV_UAV_EXE="$<TARGET_FILE:rdv_uav_agent>"
  RDV_UGV_EXE="$<TARGET_FILE:rdv_ugv_agent>"
  RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>"
  RDV_PX4_STANDIN_EXE="$<TARGET_FILE:px4_standin>"
  RDV_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  RDV_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
gtest_discover_tests(test_px4_integration
  TEST_PREFIX "integration.px4."
  DISCOVERY_TIMEOUT 30
  PROPERTIES ${RDV_INTEGRATION_PROPERTIES})
