cmake_minimum_required(VERSION 3.20)
project(rdv VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RDV_BUILD_TESTS "Build unit and integration tests" ON)
option(RDV_BUILD_BENCH "Build Google Benchmark binaries" ON)
option(RDV_BUILD_DDS "Build the Fast DDS layer and the agent processes" ON)
option(RDV_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(RDV_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan everywhere)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(RDV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RDV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RDV_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++); see launch_scripts/run_fuzz.sh")
  endif()
  # Every library is instrumented for coverage and checked by ASan + UBSan (UBSan findings
  # abort, so the fuzzer reports them); only the fuzz executables link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)

if(RDV_BUILD_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_package(Boost REQUIRED)
  find_package(OpenSSL REQUIRED)
endif()

# rdv_add_program(<name> <sources...>): one of the project's programs (rdv_plan, rdv_planner,
# rdv_uav_agent, rdv_ugv_agent, rdv_view), built into build/bin/. Programs live in an apps/
# folder and no library includes them (docs/code_layout.md).
function(rdv_add_program name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# Libraries (no DDS): common, the solver (planner/solver/), the vehicle executors (uav_agent/,
# ugv_agent/), the mission core with simulation, evaluation and reporting (mission/) and the view
# model (view/). The programs sit in each folder's apps/; those on DDS are built only with
# RDV_BUILD_DDS. What may include what: docs/code_layout.md (checked by the layout test).
add_subdirectory(common)
if(RDV_BUILD_DDS)
  add_subdirectory(idl)
  add_subdirectory(common/dds)
endif()
add_subdirectory(planner)
add_subdirectory(uav_agent)
add_subdirectory(ugv_agent)
add_subdirectory(mission)
add_subdirectory(view)  # the view model always; its server and rdv_view with the DDS build (Boost)

if(RDV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(RDV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
