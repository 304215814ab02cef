# A RealSense ROS 2 camera node as the daemon sees it: rendered simulated frames published on the
# node's topics and types over Fast DDS. Test equipment for drivers/ros_camera; the ROS 2
# message types (rfgrasp::ros_msgs, generated from their IDL) are the contract both sides use.
add_library(rfgrasp_sim_ros_camera_emulator ros_camera_emulator.cpp)
target_link_libraries(rfgrasp_sim_ros_camera_emulator
  PUBLIC rfgrasp::hw
  PRIVATE rfgrasp::ros_msgs rfgrasp::ros_dds fmt::fmt Threads::Threads rfgrasp_build_flags)
add_library(rfgrasp::sim_ros_camera_emulator ALIAS rfgrasp_sim_ros_camera_emulator)
