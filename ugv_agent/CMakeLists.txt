# rdv_ugv_core: the UGV patrol/detour executor and its VehicleInterface (no DDS).
add_library(rdv_ugv_core
  src/shared_ugv.cpp
  src/simulated_ugv.cpp
  src/ugv_executor.cpp
)
add_library(rdv::ugv_core ALIAS rdv_ugv_core)
target_include_directories(rdv_ugv_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdv_ugv_core PUBLIC rdv::common)

# rdv_ugv_agent: the UGV process (DDS wiring).
if(RDV_BUILD_DDS)
  add_subdirectory(apps/rdv_ugv_agent)
endif()
