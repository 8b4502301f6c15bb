# Google Benchmark binaries (added below). The solver benchmarks share one main() that
# re-executes with huge pages, as rdv_plan does.
add_library(rdv_bench_huge_pages_main OBJECT huge_pages_main.cpp)
target_link_libraries(rdv_bench_huge_pages_main PRIVATE rdv::common benchmark::benchmark)
add_executable(bench_planner bench_planner.cpp $<TARGET_OBJECTS:rdv_bench_huge_pages_main>)
target_link_libraries(bench_planner PRIVATE rdv::planner_core benchmark::benchmark)
target_compile_definitions(bench_planner PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")

# Physical Monte Carlo throughput (docs/evaluation.md).
add_executable(bench_simulation bench_simulation.cpp)
target_link_libraries(bench_simulation PRIVATE rdv::mission benchmark::benchmark)
target_compile_definitions(bench_simulation PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")

# Decision round trip over Fast DDS on UDP loopback (docs/distributed.md).
if(RDV_BUILD_DDS)
  add_executable(bench_dds bench_dds.cpp)
  target_link_libraries(bench_dds PRIVATE rdv::dds benchmark::benchmark Threads::Threads)
endif()

# Replanning latency: the re-solve from a state at tour node k (docs/solver.md, "Replanning").
add_executable(bench_replan bench_replan.cpp $<TARGET_OBJECTS:rdv_bench_huge_pages_main>)
target_link_libraries(bench_replan PRIVATE rdv::planner_core benchmark::benchmark)
target_compile_definitions(bench_replan PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")

# A fleet's joint plan (allocation and binding search) and one UAV's replan on its pair's world
# (docs/evaluation.md, "Fleets: speed").
add_executable(bench_fleet bench_fleet.cpp $<TARGET_OBJECTS:rdv_bench_huge_pages_main>)
target_link_libraries(bench_fleet PRIVATE rdv::planner_core benchmark::benchmark)
target_compile_definitions(bench_fleet PRIVATE RDV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
