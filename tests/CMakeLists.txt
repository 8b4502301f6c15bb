include(GoogleTest)

# Unit tests: each links only the core library it tests.
add_subdirectory(unit/common)
add_subdirectory(unit/planner)
if(RDV_BUILD_DDS)
  add_subdirectory(unit/dds)
  # The vehicle cores have no DDS, but they are only built with the agents (RDV_BUILD_DDS).
  add_subdirectory(unit/uav_agent)
  add_subdirectory(unit/ugv_agent)
endif()
if(RDV_BUILD_DDS)
  add_subdirectory(integration)
endif()

if(RDV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
