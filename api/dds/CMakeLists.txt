# DDS (Fast DDS 2.9): the rfgrasp_msgs types from rfgrasp_msgs/msg/*.idl (and the ROS 2 standard
# ones of drivers/ros_msgs for rt/joint_states and rt/tf), generated at build time
# (cmake/RfgraspRosIdl.cmake), and the publishers/subscribers behind bus.hpp, robot_state.hpp,
# camera_topics.hpp and markers.hpp.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(nlohmann_json REQUIRED)
include(RfgraspRosIdl)

# rfgrasp_msgs/ is also a ROS 2 package (package.xml, CMakeLists.txt for colcon); its IDL include
# one another as rfgrasp_msgs/msg/<Name>.idl, and builtin_interfaces from drivers/ros_msgs.
rfgrasp_ros_idl(rfgrasp_dds_msgs
  IDL_ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  INCLUDE_ROOTS ${PROJECT_SOURCE_DIR}/drivers/ros_msgs/msg
  MESSAGES rfgrasp_msgs/msg/TaskEvent rfgrasp_msgs/msg/PluginVersion rfgrasp_msgs/msg/CellState
           rfgrasp_msgs/msg/TagPosition rfgrasp_msgs/msg/TagInventory)
target_link_libraries(rfgrasp_dds_msgs PUBLIC rfgrasp::ros_msgs)

add_library(rfgrasp_api_dds messages.cpp participant.cpp bus.cpp robot_state.cpp camera_topics.cpp
                            markers.cpp)
target_link_libraries(rfgrasp_api_dds PUBLIC rfgrasp::api_codecs rfgrasp::common
                                      PRIVATE rfgrasp_dds_msgs rfgrasp::ros_msgs fmt::fmt
                                              nlohmann_json::nlohmann_json rfgrasp_build_flags)
add_library(rfgrasp::api_dds ALIAS rfgrasp_api_dds)

rfgrasp_test(api_dds_test SOURCES test/messages_test.cpp test/bus_test.cpp test/robot_state_test.cpp
                          test/camera_topics_test.cpp
             LIBS rfgrasp::api_dds Threads::Threads)
