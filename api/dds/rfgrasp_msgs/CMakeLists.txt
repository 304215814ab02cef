# The ROS 2 build of rfgrasp_msgs (colcon, in a ROS 2 workspace). rfgrasp's own build does not
# use this file: api/dds/CMakeLists.txt generates the same IDL with fastddsgen.
cmake_minimum_required(VERSION 3.16)
project(rfgrasp_msgs)

find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/PluginVersion.idl"
  "msg/TagPosition.idl"
  "msg/TaskEvent.idl"
  "msg/CellState.idl"
  "msg/TagInventory.idl"
  DEPENDENCIES builtin_interfaces)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
