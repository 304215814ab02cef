# The ROS 2 standard message types rfgrasp speaks (the camera node's Image and CameraInfo, the
# daemon's /joint_states, /tf and its MarkerArray), from msg/<package>/msg/<Name>.idl, which
# follow the published ROS 2 definitions field for field (cmake/RfgraspRosIdl.cmake generates
# them), so ROS 2 nodes and tools match them without a ROS 2 install here.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
include(RfgraspRosIdl)

rfgrasp_ros_idl(rfgrasp_ros_msgs
  IDL_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/msg
  MESSAGES
    builtin_interfaces/msg/Time std_msgs/msg/Header sensor_msgs/msg/RegionOfInterest
    sensor_msgs/msg/Image sensor_msgs/msg/CameraInfo sensor_msgs/msg/JointState
    geometry_msgs/msg/Vector3 geometry_msgs/msg/Quaternion geometry_msgs/msg/Transform
    geometry_msgs/msg/TransformStamped tf2_msgs/msg/TFMessage builtin_interfaces/msg/Duration
    std_msgs/msg/ColorRGBA geometry_msgs/msg/Point geometry_msgs/msg/Pose
    sensor_msgs/msg/CompressedImage visualization_msgs/msg/UVCoordinate
    visualization_msgs/msg/MeshFile visualization_msgs/msg/Marker
    visualization_msgs/msg/MarkerArray)
add_library(rfgrasp::ros_msgs ALIAS rfgrasp_ros_msgs)
