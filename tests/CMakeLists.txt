include(GoogleTest)

# Unit tests: each links only the core library it tests.
add_subdirectory(unit/common)
add_subdirectory(unit/planner)
if(RDV_BUILD_DDS)
  add_subdirectory(unit/dds)
endif()
if(RDV_BUILD_DDS)
  add_subdirectory(integration)
endif()

if(RDV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
