add_executable(rdv_uav_agent
  main.cpp
  uav_node.cpp
  conversions.cpp
)
target_link_libraries(rdv_uav_agent PRIVATE rdv::uav_core rdv::dds_node CLI11::CLI11 spdlog::spdlog Boost::boost
                                            Threads::Threads)
