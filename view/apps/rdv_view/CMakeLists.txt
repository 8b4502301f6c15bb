# The rdv_view process: MissionView + ViewService, fed by the DDS subscriber (view_node.cpp)
# or by a mission log (--replay). conversions.cpp is its one message <-> record conversion file.
rdv_add_program(rdv_view main.cpp view_node.cpp conversions.cpp)
target_link_libraries(rdv_view PRIVATE rdv::view_server rdv::dds rdv::dds_node CLI11::CLI11
                                       spdlog::spdlog Boost::boost Threads::Threads)
