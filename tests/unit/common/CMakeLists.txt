# Unit tests of rdv_common (rdv::common). One executable; tests are named common.<Suite>.<Test>
# in ctest and carry the label `unit`.
rdv_add_unit_test(test_common PREFIX "common." LIBS rdv::common
  SOURCES test_energy_model.cpp test_rendezvous.cpp test_rng.cpp test_road_graph.cpp test_scenario.cpp test_fleet.cpp
          test_ugv_motion.cpp test_durable_file.cpp test_journal.cpp test_disturbance.cpp)

# reexec_with_huge_pages, through a probe program it re-executes (docs/solver.md, "Huge pages").
add_executable(huge_pages_probe huge_pages_probe.cpp)
target_link_libraries(huge_pages_probe PRIVATE rdv::common)
rdv_add_unit_test(test_huge_pages PREFIX "common." LIBS rdv::common SOURCES test_huge_pages.cpp)
target_compile_definitions(test_huge_pages PRIVATE RDV_HUGE_PAGES_PROBE="$<TARGET_FILE:huge_pages_probe>")
add_dependencies(test_huge_pages huge_pages_probe)

# The progress reporter (common/progress.hpp), fake clock only: common.Progress.<Test>.
rdv_add_unit_test(test_progress PREFIX "common." LIBS rdv::common SOURCES test_progress.cpp)
