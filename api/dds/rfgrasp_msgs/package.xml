<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- The messages rfgraspd publishes on DDS, as a ROS 2 interface package: `colcon build` in a
     ROS 2 workspace holding this folder gives ROS 2 nodes the types that rfgraspd writes on
     /rfgrasp/task_events, /rfgrasp/cell_state and /rfgrasp/tags (rfgraspd itself builds them with
     fastddsgen and needs no ROS 2). -->
<package format="3">
  <name>rfgrasp_msgs</name>
  <version>0.1.0</version>
  <description>rfgraspd's task events, cell state and tag inventory messages</description>
  <maintainer email="maintainers@rfgrasp.invalid">rfgrasp maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
