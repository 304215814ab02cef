#pragma once
// The RealSense D415 behind hw::Camera through the ROS 2 camera node (realsense2_camera): the
// daemon subscribes to the node's colour, aligned depth and camera info topics directly over
// Fast DDS, as a ROS 2 node would (ROS 2 topic and type names, the sensor-data QoS), with no ROS
// 2 install. Fast DDS stays inside ros_camera.cpp.

#include <memory>
#include <string>

#include "core/hw/interfaces.hpp"

namespace rfgrasp::drivers::ros_camera {

struct RosCameraOptions {
  int domain_id = 0;  ///< the camera node's ROS_DOMAIN_ID
  /// UDP on the loopback only (the node runs on this host, or an emulator does); otherwise Fast
  /// DDS's default transports and multicast discovery.
  bool localhost_only = false;
  /// ROS 2 topic names (the realsense2_camera node's defaults, namespace /camera/camera).
  std::string color_topic = "/camera/camera/color/image_raw";
  std::string depth_topic = "/camera/camera/aligned_depth_to_color/image_raw";
  std::string info_topic = "/camera/camera/color/camera_info";
  /// capture() waits this long for a colour and depth pair that arrived after the call.
  double frame_timeout_s = 1.0;
  /// Colour and depth frames pair when their header stamps are this close.
  double pair_tolerance_s = 0.02;
  double depth_unit_m = 0.001;  ///< 16UC1 depth is in millimetres
  /// Until the first camera info arrives (and for its depth range, which CameraInfo lacks).
  hw::CameraIntrinsics intrinsics;
};

/// How many messages arrived on each topic, for start-up checks and logs.
struct RosCameraCounts {
  std::uint64_t color = 0, depth = 0, info = 0;
};

class RosCamera final : public hw::Camera {
 public:
  /// Joins the DDS domain and subscribes to the three topics. Frames need not flow yet (see
  /// waitForFrames()); an error when the participant or a reader cannot be created or a topic
  /// name is not a ROS 2 name.
  static Expected<std::unique_ptr<RosCamera>> connect(const RosCameraOptions& options);
  ~RosCamera() override;
  RosCamera(const RosCamera&) = delete;
  RosCamera& operator=(const RosCamera&) = delete;

  /// The latest camera info's intrinsics (the configured ones before the first).
  [[nodiscard]] hw::CameraIntrinsics intrinsics() const override;
  /// The first colour and depth pair, stamps within the tolerance, that arrives after the call
  /// (so a frame is never older than the motion that ended before it); kUnavailable after
  /// frame_timeout_s, naming the topics and what arrived; kParse for a malformed image.
  Expected<hw::RgbdFrame> capture() override;

  /// Waits until colour, depth and camera info have each arrived once; kUnavailable naming the
  /// silent topics otherwise.
  Expected<void> waitForFrames(double timeout_s);
  [[nodiscard]] RosCameraCounts counts() const;
  /// Seconds since the last colour frame arrived (infinity before the first).
  [[nodiscard]] double secondsSinceLastFrame() const;

  struct Impl;

 private:
  explicit RosCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// A ROS 2 topic name as DDS carries it ("/a/b" -> "rt/a/b"); an error for names ROS 2 refuses.
Expected<std::string> ddsTopicName(const std::string& ros_topic);

}  // namespace rfgrasp::drivers::ros_camera
