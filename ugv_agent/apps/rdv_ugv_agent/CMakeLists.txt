# The conversions are a small library of their own so that a fuzzer can link them alone.
add_library(rdv_ugv_conversions conversions.cpp)
add_library(rdv::ugv_conversions ALIAS rdv_ugv_conversions)
target_include_directories(rdv_ugv_conversions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdv_ugv_conversions PUBLIC rdv::ugv_core rdv::idl)

rdv_add_program(rdv_ugv_agent
  main.cpp
  ugv_node.cpp
)
target_link_libraries(rdv_ugv_agent PRIVATE rdv::ugv_conversions rdv::ugv_core rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                            Threads::Threads)
