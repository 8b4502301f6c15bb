# rdv_view: the live mission view (docs/view.md).
#   rdv_view_core    the view model: mission records (rdv/mission/mission_log.hpp) -> mission state,
#                    vehicle positions (no DDS, no HTTP)
#   rdv_view_server  the HTTP server (Boost.Beast) and what it serves, with the page of web/
#                    embedded at build time (no DDS)
#   apps/rdv_view/   the rdv_view process: the DDS subscriber and main
add_library(rdv_view_core src/mission_view.cpp)
add_library(rdv::view_core ALIAS rdv_view_core)
target_include_directories(rdv_view_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdv_view_core PUBLIC rdv::mission nlohmann_json::nlohmann_json)

if(NOT RDV_BUILD_DDS)
  return()
endif()

# Every file of web/ becomes a byte array in rdv_view_assets.hpp (view/cmake/embed_assets.cmake).
set(RDV_VIEW_WEB_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/view.css
  ${CMAKE_CURRENT_SOURCE_DIR}/web/view.js
)
set(RDV_VIEW_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${RDV_VIEW_GEN_DIR})
add_custom_command(
  OUTPUT ${RDV_VIEW_GEN_DIR}/rdv_view_assets.hpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${RDV_VIEW_GEN_DIR}/rdv_view_assets.hpp "-DASSETS=${RDV_VIEW_WEB_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${RDV_VIEW_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "rdv_view: embedding view/web/ into rdv_view_assets.hpp"
  VERBATIM)

add_library(rdv_view_server src/http_server.cpp src/view_service.cpp ${RDV_VIEW_GEN_DIR}/rdv_view_assets.hpp)
add_library(rdv::view_server ALIAS rdv_view_server)
target_include_directories(rdv_view_server PRIVATE ${RDV_VIEW_GEN_DIR})
target_link_libraries(rdv_view_server PUBLIC rdv::view_core Boost::boost Threads::Threads)

add_subdirectory(apps/rdv_view)
