# Unit tests of the UAV core (rdv::uav_core): simulated UAV physics and the mission executor,
# no DDS. Named uav.<Suite>.<Test> in ctest, label `unit`.
rdv_add_unit_test(test_uav_core PREFIX "uav." LIBS rdv::uav_core SOURCES test_uav_core.cpp)
# The PX4 bridge's state machine (uav_agent/include/rdv/uav/px4_vehicle.hpp) with a fake link: uav.Px4Vehicle.*.
rdv_add_unit_test(test_px4_vehicle PREFIX "uav." LIBS rdv::uav_core SOURCES test_px4_vehicle.cpp)
if(RDV_BUILD_DDS)
  # rdv_uav_agent's PX4 conversions and topic names (no network): uav.Px4Conversions.*.
  rdv_add_unit_test(test_px4_conversions PREFIX "uav." LIBS rdv::uav_conversions rdv::dds SOURCES test_px4_conversions.cpp)
endif()
