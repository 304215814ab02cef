# The ROS 2 standard message types rfgrasp speaks (the camera node's Image and CameraInfo, the
# daemon's /joint_states, /tf and its MarkerArray), generated from msg/<package>/msg/<Name>.idl by fastddsgen at
# build time into the build tree (never committed). The IDL follows the published ROS 2
# definitions field for field; -typeros2 names the types <pkg>::msg::dds_::<Name>_, as ROS 2's
# rmw does, so ROS 2 nodes and tools match them without a ROS 2 install here.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(_ros_msgs
    builtin_interfaces/msg/Time std_msgs/msg/Header sensor_msgs/msg/RegionOfInterest
    sensor_msgs/msg/Image sensor_msgs/msg/CameraInfo sensor_msgs/msg/JointState
    geometry_msgs/msg/Vector3 geometry_msgs/msg/Quaternion geometry_msgs/msg/Transform
    geometry_msgs/msg/TransformStamped tf2_msgs/msg/TFMessage builtin_interfaces/msg/Duration
    std_msgs/msg/ColorRGBA geometry_msgs/msg/Point geometry_msgs/msg/Pose
    sensor_msgs/msg/CompressedImage visualization_msgs/msg/UVCoordinate
    visualization_msgs/msg/MeshFile visualization_msgs/msg/Marker
    visualization_msgs/msg/MarkerArray)
set(_idl_root ${CMAKE_CURRENT_SOURCE_DIR}/msg)
set(_gen_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_gen_files "")
foreach(m IN LISTS _ros_msgs)
  get_filename_component(_dir ${m} DIRECTORY)
  get_filename_component(_name ${m} NAME)
  set(_out ${_gen_root}/${_dir})
  set(_files ${_out}/${_name}.cxx ${_out}/${_name}.h ${_out}/${_name}PubSubTypes.cxx
             ${_out}/${_name}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${_files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
    COMMAND ${FASTDDSGEN} -typeros2 -replace -cs -I ${_idl_root} -d ${_out} ${_idl_root}/${m}.idl
    DEPENDS ${_idl_root}/${m}.idl
    COMMENT "fastddsgen: ${m}"
    VERBATIM)
  list(APPEND _gen_files ${_files})
endforeach()
add_library(rfgrasp_ros_msgs STATIC ${_gen_files})
target_include_directories(rfgrasp_ros_msgs SYSTEM PUBLIC ${_gen_root})
target_compile_options(rfgrasp_ros_msgs PRIVATE -w)  # generated code: its warnings are not ours
target_link_libraries(rfgrasp_ros_msgs PUBLIC fastrtps fastcdr)
add_library(rfgrasp::ros_msgs ALIAS rfgrasp_ros_msgs)
