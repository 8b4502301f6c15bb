<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rdv_msgs</name>
  <version>0.1.0</version>
  <description>
    The message types of the rdv UAV-UGV rendezvous mission (planner, UAV and UGV processes), for
    ROS 2 nodes that read or join a mission whose processes run with --ros2. Wire-compatible with
    the mission's own types (idl/rdv_msgs.idl); see docs/interop.md.
  </description>
  <maintainer email="rdv@example.invalid">rdv</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
