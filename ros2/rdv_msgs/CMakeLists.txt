# The ROS 2 interface package of the rdv mission topics (docs/interop.md). Build it in a colcon
# workspace (copy or link this folder into <ws>/src):
#   colcon build --packages-select rdv_msgs && . install/setup.bash
#   ros2 topic echo /rdv/uav_state rdv_msgs/msg/UavState
# The mission's processes must run with --ros2. Not part of the project's own CMake build (which
# only checks the .msg files against idl/rdv_msgs.idl and builds a Cyclone DDS client from the
# DDS IDL rosidl makes of them: tests/interop).
cmake_minimum_required(VERSION 3.8)
project(rdv_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/MissionAnnouncement.msg"
  "msg/UavState.msg"
  "msg/UgvState.msg"
  "msg/UavCommand.msg"
  "msg/RendezvousPlan.msg"
  "msg/RendezvousStatus.msg"
  "msg/RendezvousRequest.msg"
  "msg/MissionEvent.msg"
  "msg/CheckpointCopy.msg"
  "msg/CheckpointRestore.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
