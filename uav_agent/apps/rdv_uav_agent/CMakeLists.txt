# The conversions are a small library of their own so that a fuzzer can link them alone.
add_library(rdv_uav_conversions conversions.cpp)
add_library(rdv::uav_conversions ALIAS rdv_uav_conversions)
target_include_directories(rdv_uav_conversions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdv_uav_conversions PUBLIC rdv::uav_core rdv::idl)

rdv_add_program(rdv_uav_agent
  main.cpp
  uav_node.cpp
  px4_bridge.cpp
)
target_link_libraries(rdv_uav_agent PRIVATE rdv::uav_conversions rdv::uav_core rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                            Threads::Threads)
