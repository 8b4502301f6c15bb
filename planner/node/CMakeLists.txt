# The rdv_planner process: the mission core (MissionPlanner, in rdv_mission) wired to rdv_dds;
# conversions.cpp is the one message <-> domain conversion file, map_writer.cpp the route map.
add_executable(rdv_planner
  main.cpp
  planner_node.cpp
  conversions.cpp
  map_writer.cpp
)
target_link_libraries(rdv_planner PRIVATE rdv::mission rdv::dds rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                          Threads::Threads)
