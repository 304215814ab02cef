# The RealSense D415 through the ROS 2 camera node's topics (realsense2_camera), read with Fast DDS:
# no ROS 2 install. The ROS 2 message types come from drivers/ros_msgs; the protocol emulator
# (sim/ros_camera_emulator) publishes the same types, the contract both sides are written against.
find_package(fastrtps REQUIRED)

# The participant both the driver and the node's emulator join.
add_library(rfgrasp_ros_dds STATIC dds_participant.cpp)
target_link_libraries(rfgrasp_ros_dds PUBLIC rfgrasp::common fastrtps
                      PRIVATE fmt::fmt rfgrasp_build_flags)
add_library(rfgrasp::ros_dds ALIAS rfgrasp_ros_dds)

find_package(spdlog REQUIRED)
add_library(rfgrasp_drivers_ros_camera image_codec.cpp ros_camera.cpp)
target_link_libraries(rfgrasp_drivers_ros_camera
  PUBLIC rfgrasp::hw
  PRIVATE rfgrasp_ros_msgs rfgrasp_ros_dds fmt::fmt spdlog::spdlog Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::drivers_ros_camera ALIAS rfgrasp_drivers_ros_camera)

rfgrasp_test(drivers_ros_camera_test SOURCES test/image_codec_test.cpp test/ros_camera_test.cpp
             LIBS rfgrasp::drivers_ros_camera rfgrasp::sim_ros_camera_emulator rfgrasp::hw_testing)
