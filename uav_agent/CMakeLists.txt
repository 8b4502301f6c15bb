# rdv_uav_core: the UAV mission executor and its VehicleInterface (no DDS).
add_library(rdv_uav_core
  src/mission_executor.cpp
  src/simulated_uav.cpp
  src/px4_vehicle.cpp
)
add_library(rdv::uav_core ALIAS rdv_uav_core)
target_include_directories(rdv_uav_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdv_uav_core PUBLIC rdv::common)

# rdv_uav_agent: the UAV process (DDS wiring).
if(RDV_BUILD_DDS)
  add_subdirectory(apps/rdv_uav_agent)
endif()
