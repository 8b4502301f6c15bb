# rdv_dds: the Fast DDS layer (RAII participant, typed writer/reader, QoS, transports).
# Only this library and the node/ folders include Fast DDS headers.

add_library(rdv_dds
  src/endpoint_support.cpp
  src/participant.cpp
  src/qos.cpp
  src/security.cpp
  src/settings.cpp
  src/topics.cpp
)
add_library(rdv::dds ALIAS rdv_dds)

target_include_directories(rdv_dds PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# Fast DDS types appear in the public headers (QoS, native handles), so rdv::idl (which
# carries fastrtps/fastcdr) is PUBLIC; spdlog is only used in the sources.
target_link_libraries(rdv_dds
  PUBLIC rdv::idl rdv::common
  PRIVATE spdlog::spdlog OpenSSL::Crypto)
target_compile_features(rdv_dds PUBLIC cxx_std_20)

# rdv_dds_node: what the node processes share around their Boost.Asio io_context (the
# lifecycle and endpoint table, sim-time pacing, checkpoint, signals, main guard; see
# include/rdv/dds/lifecycle.hpp and node_support.hpp) and the vehicle agents' node base
# (include/rdv/dds/vehicle_node.hpp). Only the apps/ folders link it.
add_library(rdv_dds_node
  src/lifecycle.cpp
  src/node_support.cpp
  src/vehicle_node.cpp
)
add_library(rdv::dds_node ALIAS rdv_dds_node)
target_link_libraries(rdv_dds_node
  PUBLIC rdv::dds Boost::boost Threads::Threads
  PRIVATE spdlog::spdlog)
