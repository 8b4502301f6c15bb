# Unit tests of the UAV core (rdv::uav_core): simulated UAV physics and the mission executor,
# no DDS. Named uav.<Suite>.<Test> in ctest, label `unit`.
rdv_add_unit_test(test_uav_core PREFIX "uav." LIBS rdv::uav_core SOURCES test_uav_core.cpp)
