# The rdv_planner process: the mission core (MissionPlanner, in rdv_mission) wired to rdv_dds;
# conversions.cpp is the one message <-> domain conversion file (a small library of its own, so
# that a fuzzer can link it alone), map_writer.cpp the route map.
add_library(rdv_planner_conversions conversions.cpp)
add_library(rdv::planner_conversions ALIAS rdv_planner_conversions)
target_include_directories(rdv_planner_conversions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdv_planner_conversions PUBLIC rdv::mission rdv::dds)

rdv_add_program(rdv_planner
  main.cpp
  planner_node.cpp
  map_writer.cpp
)
target_link_libraries(rdv_planner PRIVATE rdv::planner_conversions rdv::mission rdv::dds rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                          Threads::Threads)
