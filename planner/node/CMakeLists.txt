# The rdv_planner process. The mission logic (MissionPlanner, route map) is a library
# without DDS; the node wires it to rdv_dds; conversions.cpp is the one message <-> domain
# conversion file.

add_library(rdv_planner_mission
  mission_planner.cpp
  map_writer.cpp
)
add_library(rdv::planner_mission ALIAS rdv_planner_mission)
target_include_directories(rdv_planner_mission PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdv_planner_mission PUBLIC rdv::planner_core)

find_package(Boost REQUIRED)  # the root finds it only after planner/ is configured
add_executable(rdv_planner
  main.cpp
  planner_node.cpp
  conversions.cpp
)
target_link_libraries(rdv_planner PRIVATE rdv::planner_mission rdv::dds rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                          Threads::Threads)
