# The RealSense D415 through the ROS 2 camera node's topics (realsense2_camera), read with Fast DDS:
# no ROS 2 install. The ROS 2 message types are generated from msg/**.idl by fastddsgen at build
# time into the build tree; the protocol emulator (sim/ros_camera_emulator) publishes the same
# types, the contract both sides are written against.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(_ros_msgs builtin_interfaces/msg/Time std_msgs/msg/Header sensor_msgs/msg/RegionOfInterest
              sensor_msgs/msg/Image sensor_msgs/msg/CameraInfo)
set(_idl_root ${CMAKE_CURRENT_SOURCE_DIR}/msg)
set(_gen_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_gen_files "")
foreach(m IN LISTS _ros_msgs)
  get_filename_component(_dir ${m} DIRECTORY)
  get_filename_component(_name ${m} NAME)
  set(_out ${_gen_root}/${_dir})
  set(_files ${_out}/${_name}.cxx ${_out}/${_name}.h ${_out}/${_name}PubSubTypes.cxx
             ${_out}/${_name}PubSubTypes.h)
  # -typeros2 names the types <pkg>::msg::dds_::<Name>_, as ROS 2's rmw does.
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
