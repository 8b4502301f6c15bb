# rdv_idl: DDS topic types generated from the .idl files in this folder with
# fastddsgen 2.3 at build time. For X.idl fastddsgen 2.3 writes exactly
#   X.h  X.cxx  XPubSubTypes.h  XPubSubTypes.cxx
# into the -d folder, which must exist before it runs.

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED
  DOC "eProsima Fast DDS IDL code generator (fastddsgen 2.3)")

set(RDV_IDL_FILES
  rdv_msgs.idl
  px4_msgs.idl  # PX4's uORB messages over uXRCE-DDS (docs/px4.md)
)

set(RDV_IDL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
# fastddsgen's own temporary directory (its preprocessed copy of the IDL): one per build tree, so
# two builds generating the same IDL at once (two checkouts on one machine) cannot collide in /tmp.
set(RDV_IDL_TMP_DIR ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp)
file(MAKE_DIRECTORY ${RDV_IDL_GEN_DIR})

set(RDV_IDL_GEN_SOURCES)
set(RDV_IDL_GEN_HEADERS)
foreach(idl IN LISTS RDV_IDL_FILES)
  get_filename_component(stem ${idl} NAME_WE)
  set(outputs
    ${RDV_IDL_GEN_DIR}/${stem}.h
    ${RDV_IDL_GEN_DIR}/${stem}.cxx
    ${RDV_IDL_GEN_DIR}/${stem}PubSubTypes.h
    ${RDV_IDL_GEN_DIR}/${stem}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${RDV_IDL_GEN_DIR} ${RDV_IDL_TMP_DIR}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -d ${RDV_IDL_GEN_DIR} -t ${RDV_IDL_TMP_DIR} -replace
            ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    MAIN_DEPENDENCY ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "fastddsgen: generating C++ type support for ${idl}"
    VERBATIM)
  list(APPEND RDV_IDL_GEN_SOURCES
    ${RDV_IDL_GEN_DIR}/${stem}.cxx
    ${RDV_IDL_GEN_DIR}/${stem}PubSubTypes.cxx)
  list(APPEND RDV_IDL_GEN_HEADERS
    ${RDV_IDL_GEN_DIR}/${stem}.h
    ${RDV_IDL_GEN_DIR}/${stem}PubSubTypes.h)
endforeach()

add_library(rdv_idl ${RDV_IDL_GEN_SOURCES} ${RDV_IDL_GEN_HEADERS})
add_library(rdv::idl ALIAS rdv_idl)

# Consumers include "rdv_msgs.h" / "rdv_msgsPubSubTypes.h" (and "px4_msgs.h" / "px4_msgsPubSubTypes.h"). SYSTEM keeps the
# generated headers' warnings out of the consumers' builds.
target_include_directories(rdv_idl SYSTEM PUBLIC
  $<BUILD_INTERFACE:${RDV_IDL_GEN_DIR}>)
target_link_libraries(rdv_idl PUBLIC fastcdr fastrtps)
set_target_properties(rdv_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Generated code is not ours to fix: silence its warnings for this target only.
target_compile_options(rdv_idl PRIVATE
  -Wno-pedantic -Wno-unused-parameter -Wno-unused-variable -Wno-deprecated-declarations
  $<$<CXX_COMPILER_ID:GNU>:-Wno-unused-but-set-variable -Wno-class-memaccess>)
