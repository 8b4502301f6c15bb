# Unit and property tests of the mission core (rdv::mission): the physical simulator, greedy
# baselines and evaluation (docs/simulation.md), named mission_sim.<Suite>.<Test> in ctest,
# label `unit`.
rdv_add_unit_test(test_mission_sim PREFIX "mission_sim." LIBS rdv::mission SOURCES test_simulation.cpp)
