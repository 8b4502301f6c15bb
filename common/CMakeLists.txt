add_library(rdv_common
  src/action.cpp
  src/disturbance.cpp
  src/durable_file.cpp
  src/journal.cpp
  src/energy_model.cpp
  src/huge_pages.cpp
  src/mission_physics.cpp
  src/progress.cpp
  src/rendezvous.cpp
  src/road_graph.cpp
  src/scenario.cpp
  src/ugv_motion.cpp
)
add_library(rdv::common ALIAS rdv_common)
target_include_directories(rdv_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdv_common PUBLIC nlohmann_json::nlohmann_json PRIVATE Threads::Threads)
