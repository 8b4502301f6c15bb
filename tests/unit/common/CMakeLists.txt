# Unit tests of rdv_common (rdv::common). One executable; tests are named common.<Suite>.<Test>
# in ctest and carry the label `unit`.
rdv_add_unit_test(test_common PREFIX "common." LIBS rdv::common
  SOURCES test_energy_model.cpp test_rendezvous.cpp test_rng.cpp test_road_graph.cpp test_scenario.cpp
          test_ugv_motion.cpp test_durable_file.cpp test_disturbance.cpp)
