include(GoogleTest)

# rdv_add_unit_test(<target> PREFIX <ctest prefix> LIBS <libraries...> SOURCES <files...>):
# a GoogleTest executable with the scenarios folder as RDV_SCENARIO_DIR, its tests named
# <prefix><Suite>.<Test> in ctest with the label `unit`.
function(rdv_add_unit_test target)
  cmake_parse_arguments(T "" "PREFIX" "LIBS;SOURCES" ${ARGN})
  add_executable(${target} ${T_SOURCES})
  target_link_libraries(${target} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  gtest_discover_tests(${target} TEST_PREFIX "${T_PREFIX}" PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()

# What the tests share: rdv_test/test_domain.hpp (a DDS domain per test process).
add_library(rdv_test_support INTERFACE)
target_include_directories(rdv_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

# Unit tests: each links only the core library it tests.
add_subdirectory(unit/layout)
add_subdirectory(unit/common)
add_subdirectory(unit/planner)
add_subdirectory(unit/uav_agent)
add_subdirectory(unit/ugv_agent)
add_subdirectory(unit/mission)
add_subdirectory(unit/view)
add_subdirectory(cli)
if(RDV_BUILD_DDS)
  # px4_standin: a stand-in for PX4 on its uXRCE-DDS topics, for the PX4 bridge's integration tests
  # (docs/px4.md, "The stand-in"; not PX4). It shares the topic table of rdv_uav_agent's bridge.
  add_executable(px4_standin px4_standin/px4_standin.cpp)
  target_include_directories(px4_standin PRIVATE ${PROJECT_SOURCE_DIR}/uav_agent/apps/rdv_uav_agent)
  target_link_libraries(px4_standin PRIVATE rdv::dds rdv::uav_core rdv::common CLI11::CLI11 Threads::Threads)
  add_subdirectory(unit/dds)
  add_subdirectory(integration)
  add_subdirectory(interop)
endif()

if(RDV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
