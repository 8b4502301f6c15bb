# libFuzzer targets (configure with -DRDV_FUZZ=ON and clang; launch_scripts/run_fuzz.sh).
# Every target is built with ASan + UBSan; the seed corpora are in corpus/<target>/.
function(rdv_add_fuzzer target)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ${F_LIBS})
  target_compile_definitions(${target} PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endfunction()

rdv_add_fuzzer(fuzz_scenario LIBS rdv::common)
rdv_add_fuzzer(fuzz_policy LIBS rdv::planner_core)
rdv_add_fuzzer(fuzz_decide LIBS rdv::planner_core)
if(RDV_BUILD_DDS)
  rdv_add_fuzzer(fuzz_planner_conversions LIBS rdv::planner_conversions)
  rdv_add_fuzzer(fuzz_uav_conversions LIBS rdv::uav_conversions)
  rdv_add_fuzzer(fuzz_ugv_conversions LIBS rdv::ugv_conversions)
endif()
