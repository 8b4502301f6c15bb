# A foreign DDS in the tests (docs/interop.md): a Cyclone DDS client (C) reads a mission and acts
# as a foreign UAV bridge, in both naming modes, from one source (cyclone_types.h):
#   cyclone_client       types by Cyclone's idlc from the project's idl/rdv_msgs.idl (native);
#   cyclone_client_ros2  types by idlc from the DDS IDL rosidl makes of ros2/rdv_msgs/msg/*.msg,
#                        written at build time by ros2_dds_idl.py (what a ROS 2 node registers).
# Needs Debian's cyclonedds-dev and python3 (launch_scripts/setup.sh).
find_package(CycloneDDS CONFIG REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
enable_language(C)
idlc_generate(TARGET rdv_msgs_cyclone FILES "${PROJECT_SOURCE_DIR}/idl/rdv_msgs.idl" WARNINGS no-implicit-extensibility)
add_executable(cyclone_client cyclone_client.c)
target_link_libraries(cyclone_client PRIVATE rdv_msgs_cyclone CycloneDDS::ddsc)

set(RDV_ROS2_MSGS MissionAnnouncement UavState UgvState UavCommand RendezvousPlan RendezvousStatus
                  RendezvousRequest MissionEvent CheckpointCopy CheckpointRestore)
set(RDV_ROS2_MSG_FILES)
set(RDV_ROS2_DDS_IDL_FILES)
set(RDV_ROS2_DDS_IDL_DIR ${CMAKE_CURRENT_BINARY_DIR}/ros2_dds_idl)
foreach(msg IN LISTS RDV_ROS2_MSGS)
  list(APPEND RDV_ROS2_MSG_FILES ${PROJECT_SOURCE_DIR}/ros2/rdv_msgs/msg/${msg}.msg)
  list(APPEND RDV_ROS2_DDS_IDL_FILES ${RDV_ROS2_DDS_IDL_DIR}/${msg}_.idl)
endforeach()
add_custom_command(
  OUTPUT ${RDV_ROS2_DDS_IDL_FILES}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/ros2_dds_idl.py generate --out ${RDV_ROS2_DDS_IDL_DIR}
          ${RDV_ROS2_MSG_FILES}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros2_dds_idl.py ${RDV_ROS2_MSG_FILES}
  COMMENT "ros2_dds_idl: the DDS IDL rosidl makes of ros2/rdv_msgs/msg/*.msg"
  VERBATIM)
idlc_generate(TARGET rdv_msgs_ros2_cyclone FILES ${RDV_ROS2_DDS_IDL_FILES} WARNINGS no-implicit-extensibility)
add_executable(cyclone_client_ros2 cyclone_client.c)
target_compile_definitions(cyclone_client_ros2 PRIVATE RDV_ROS2_NAMING)
target_link_libraries(cyclone_client_ros2 PRIVATE rdv_msgs_ros2_cyclone CycloneDDS::ddsc)

# The shipped .msg files are the wire form of idl/rdv_msgs.idl (field order, types, enums as int32
# constants), and the check notices broken copies.
foreach(mode check selftest)
  add_test(NAME dds.Ros2Msgs.${mode}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/ros2_dds_idl.py ${mode}
                   --idl ${PROJECT_SOURCE_DIR}/idl/rdv_msgs.idl ${RDV_ROS2_MSG_FILES})
  set_tests_properties(dds.Ros2Msgs.${mode} PROPERTIES LABELS unit)
endforeach()

add_executable(test_interop_integration interop_test.cpp)
target_include_directories(test_interop_integration PRIVATE "${PROJECT_SOURCE_DIR}/tests/integration")
target_link_libraries(test_interop_integration PRIVATE rdv_test_support nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                                                       Threads::Threads)
add_dependencies(test_interop_integration rdv_planner rdv_uav_agent rdv_ugv_agent rdv_plan cyclone_client
                 cyclone_client_ros2)
target_compile_definitions(test_interop_integration PRIVATE
  RDV_PLANNER_EXE="$<TARGET_FILE:rdv_planner>"
  RDV_UAV_EXE="$<TARGET_FILE:rdv_uav_agent>"
  RDV_UGV_EXE="$<TARGET_FILE:rdv_ugv_agent>"
  RDV_PLAN_EXE="$<TARGET_FILE:rdv_plan>"
  RDV_CYCLONE_CLIENT_EXE="$<TARGET_FILE:cyclone_client>"
  RDV_CYCLONE_CLIENT_ROS2_EXE="$<TARGET_FILE:cyclone_client_ros2>"
  RDV_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  RDV_LAUNCH_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/launch_scripts"
  RDV_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
gtest_discover_tests(test_interop_integration
  TEST_PREFIX "integration.interop."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS "integration;interop" TIMEOUT 180)
