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
# The conversions are a small library of their own so that a fuzzer can link them alone.
add_library(rdv_planner_conversions conversions.cpp)
add_library(rdv::planner_conversions ALIAS rdv_planner_conversions)
target_include_directories(rdv_planner_conversions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdv_planner_conversions PUBLIC rdv::planner_mission rdv::idl)

add_executable(rdv_planner
  main.cpp
  planner_node.cpp
)
target_link_libraries(rdv_planner PRIVATE rdv::planner_conversions rdv::planner_mission rdv::dds rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                          Threads::Threads)
