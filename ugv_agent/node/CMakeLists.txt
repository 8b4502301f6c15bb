add_executable(rdv_ugv_agent
  main.cpp
  ugv_node.cpp
  conversions.cpp
)
target_link_libraries(rdv_ugv_agent PRIVATE rdv::ugv_core rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                            Threads::Threads)
