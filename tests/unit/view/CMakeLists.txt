# The view model (rdv::view_core: records -> mission state and vehicle positions), named
# view.<Suite>.<Test>; and its HTTP server over real loopback sockets (rdv::view_server),
# view_server.<Suite>.<Test>. Label `unit`.
rdv_add_unit_test(test_view PREFIX "view." LIBS rdv::view_core SOURCES test_mission_view.cpp)
if(RDV_BUILD_DDS)
  rdv_add_unit_test(test_view_server PREFIX "view_server." LIBS rdv::view_server SOURCES test_view_server.cpp)
endif()
